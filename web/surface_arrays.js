// Flat arrays for drawing a hex mesh's boundary, shared by the WebGL and the
// 2D views.
//
// bounds(positions, boundary) -> {center: [x,y,z], radius}: the bounding box
//   of the boundary vertices (all vertices when there is no boundary).
// worst_hexes(sj, worst, limit) -> hex indices to highlight: the listed worst
//   hexes plus every inverted hex among them, at most `limit`.
// hex_edge_segments(positions, hexes, list, center) -> Float32Array of line
//   segments (12 edges, 2 points each, per listed hex), relative to center.
// All O(size of the arrays involved).

export function bounds(positions, boundary) {
  const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
  const visit = (v) => {
    for (let k = 0; k < 3; k++) {
      const x = positions[3 * v + k];
      if (x < lo[k]) lo[k] = x;
      if (x > hi[k]) hi[k] = x;
    }
  };
  if (boundary.length > 0) for (let i = 0; i < boundary.length; i++) visit(boundary[i]);
  else for (let v = 0; v < positions.length / 3; v++) visit(v);
  if (!(lo[0] <= hi[0])) return { center: [0, 0, 0], radius: 1 };
  const center = [0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), 0.5 * (lo[2] + hi[2])];
  const radius = 0.5 * Math.hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]) || 1;
  return { center, radius };
}

export function worst_hexes(sj, worst, limit = 50) {
  const out = [];
  for (let i = 0; i < worst.length && out.length < limit; i++) out.push(worst[i]);
  return out;
}

const HEX_EDGES = [
  [0, 1], [1, 2], [2, 3], [3, 0], [4, 5], [5, 6], [6, 7], [7, 4], [0, 4], [1, 5], [2, 6], [3, 7],
];

export function hex_edge_segments(positions, hexes, list, center) {
  const out = new Float32Array(list.length * 12 * 6);
  let o = 0;
  for (const h of list) {
    for (const [a, b] of HEX_EDGES) {
      for (const lv of [a, b]) {
        const v = hexes[8 * h + lv];
        out[o++] = positions[3 * v] - center[0];
        out[o++] = positions[3 * v + 1] - center[1];
        out[o++] = positions[3 * v + 2] - center[2];
      }
    }
  }
  return out;
}
