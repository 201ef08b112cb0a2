// Independent checks of a mesh file for the tests (no hexframe code): a small
// Gmsh MSH 4.1 ASCII parser and Verdict's hex scaled Jacobian.
//
// parse_msh41(text) -> {nodes: Map<tag, [x, y, z]>, node_order: tag[],
//   hexes: [{tag, nodes: tag[8]}], elements: Map<type, count>}. Throws Error
//   on anything it does not understand (other versions, binary, bad counts).
// hex_sj(p[8]) -> number: min over the 8 corner frames and the centre frame
//   of det[a, b, c] / (|a| |b| |c|); a zero-length edge or axis gives -1.
// quality(mesh) -> {min_sj, mean_sj, inverted, nhexes, sj: Float64Array}.
// Cost: linear in the file size.

export function parse_msh41(text) {
  const lines = text.split(/\r?\n/);
  let i = 0;
  const next = () => {
    if (i >= lines.length) throw new Error('unexpected end of file');
    return lines[i++].trim();
  };
  const nums = (line) => line.split(/\s+/).filter((s) => s.length).map(Number);
  const nodes = new Map(), node_order = [], hexes = [], elements = new Map();
  let saw_format = false, saw_nodes = false, saw_elements = false;
  while (i < lines.length) {
    const line = lines[i++].trim();
    if (line === '$MeshFormat') {
      const [version, file_type] = nums(next());
      if (version !== 4.1 || file_type !== 0) throw new Error(`not MSH 4.1 ASCII: ${version} ${file_type}`);
      saw_format = true;
    } else if (line === '$Nodes') {
      const [nblocks, nnodes] = nums(next());
      for (let b = 0; b < nblocks; b++) {
        const [, , parametric, n] = nums(next());
        const tags = [];
        for (let k = 0; k < n; k++) tags.push(nums(next())[0]);
        for (let k = 0; k < n; k++) {
          const c = nums(next());
          if (c.length < 3 + (parametric ? 1 : 0)) throw new Error(`bad node line ${i}`);
          if (nodes.has(tags[k])) throw new Error(`node ${tags[k]} twice`);
          nodes.set(tags[k], [c[0], c[1], c[2]]);
          node_order.push(tags[k]);
        }
      }
      if (nodes.size !== nnodes) throw new Error(`$Nodes says ${nnodes}, found ${nodes.size}`);
      saw_nodes = true;
    } else if (line === '$Elements') {
      const [nblocks, nelems] = nums(next());
      let count = 0;
      for (let b = 0; b < nblocks; b++) {
        const [, , type, n] = nums(next());
        elements.set(type, (elements.get(type) || 0) + n);
        for (let k = 0; k < n; k++) {
          const e = nums(next());
          if (type === 5) {
            if (e.length !== 9) throw new Error(`hex line ${i} has ${e.length - 1} nodes`);
            hexes.push({ tag: e[0], nodes: e.slice(1) });
          }
          count++;
        }
      }
      if (count !== nelems) throw new Error(`$Elements says ${nelems}, found ${count}`);
      saw_elements = true;
    }
  }
  if (!saw_format || !saw_nodes || !saw_elements) throw new Error('missing $MeshFormat, $Nodes or $Elements');
  for (const h of hexes) for (const t of h.nodes) if (!nodes.has(t)) throw new Error(`hex ${h.tag}: no node ${t}`);
  return { nodes, node_order, hexes, elements };
}

const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
const add = (a, b) => [a[0] + b[0], a[1] + b[1], a[2] + b[2]];

function normalized_det(a, b, c) {
  const la = a[0] * a[0] + a[1] * a[1] + a[2] * a[2];
  const lb = b[0] * b[0] + b[1] * b[1] + b[2] * b[2];
  const lc = c[0] * c[0] + c[1] * c[1] + c[2] * c[2];
  if (la <= Number.MIN_VALUE || lb <= Number.MIN_VALUE || lc <= Number.MIN_VALUE) return null;
  const det = a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) +
    a[2] * (b[0] * c[1] - b[1] * c[0]);
  return det / Math.sqrt(la * lb * lc);
}

// Corner k's frame: the edges to these three neighbours, in this order.
const CORNER_FRAMES = [[1, 3, 4], [2, 0, 5], [3, 1, 6], [0, 2, 7], [7, 5, 0], [4, 6, 1], [5, 7, 2], [6, 4, 3]];

export function hex_sj(p) {
  const x1 = add(add(sub(p[1], p[0]), sub(p[2], p[3])), add(sub(p[5], p[4]), sub(p[6], p[7])));
  const x2 = add(add(sub(p[3], p[0]), sub(p[2], p[1])), add(sub(p[7], p[4]), sub(p[6], p[5])));
  const x3 = add(add(sub(p[4], p[0]), sub(p[5], p[1])), add(sub(p[6], p[2]), sub(p[7], p[3])));
  let sj = normalized_det(x1, x2, x3);
  if (sj === null) return -1;
  for (let k = 0; k < 8; k++) {
    const [a, b, c] = CORNER_FRAMES[k];
    const d = normalized_det(sub(p[a], p[k]), sub(p[b], p[k]), sub(p[c], p[k]));
    if (d === null) return -1;
    sj = Math.min(sj, d);
  }
  return Math.max(-1, Math.min(1, sj));
}

export function quality(mesh) {
  const sj = new Float64Array(mesh.hexes.length);
  let min_sj = Infinity, sum = 0, inverted = 0;
  mesh.hexes.forEach((h, k) => {
    const q = hex_sj(h.nodes.map((t) => mesh.nodes.get(t)));
    sj[k] = q;
    min_sj = Math.min(min_sj, q);
    sum += q;
    if (q <= 0) inverted++;
  });
  return { nhexes: sj.length, min_sj, mean_sj: sum / Math.max(1, sj.length), inverted, sj };
}
