// node --test for the wasm module (build/wasm/bin/hexframe.mjs): load,
// quality, optimize and save agree with the native CLI (build/bin/hexframe)
// on the same Gmsh-made inputs, every format loads, and bad input comes back
// as an {error} message, never a throw, a bare number or an abort.
//
// Environment: HEXFRAME_WASM_DIR (default <repo>/build/wasm/bin) and
// HEXFRAME_CLI (default <repo>/build/bin/hexframe); tests that need the CLI
// are skipped when it is missing. Inputs are made here with the gmsh CLI.
// Both builds use scalar Eigen (EIGEN_DONT_VECTORIZE on hexframe_core: Eigen's
// SSE kernels sum in another order than wasm's scalar code) and the core's own
// portable_cbrt, portable_exp and portable_log (glibc's and musl's differ in
// the last bit, and glibc's again between CPUs with and without FMA), so every
// optimize here must give the native CLI's bytes. Before 34ca7f6 the native
// build differed by up to 4.4e-16 on the small inputs, and untangle grew the
// difference to 2e-2 of the diagonal on tangled meshes.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync, spawnSync } from 'node:child_process';
import { existsSync, mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { parse_msh41, quality as own_quality } from '../web/mesh_check.mjs';

const here = dirname(fileURLToPath(import.meta.url));
const repo = resolve(here, '../..');
const wasm_dir = process.env.HEXFRAME_WASM_DIR || join(repo, 'build/wasm/bin');
const cli = process.env.HEXFRAME_CLI || join(repo, 'build/bin/hexframe');
const have_cli = existsSync(cli);

let hexframe, work;
const files = {};

async function load_module() {
  // A web,worker,node build reads __dirname when it runs under Node.
  globalThis.__dirname = wasm_dir;
  const { default: create } = await import(join(wasm_dir, 'hexframe.mjs'));
  return create({ wasmBinary: readFileSync(join(wasm_dir, 'hexframe.wasm')) });
}

function gmsh(name, lines) {
  const geo = join(work, `${name}.geo`);
  writeFileSync(geo, lines.join('\n') + '\n');
  const out = join(work, `${name}.msh`);
  execFileSync('gmsh', [geo, '-3', '-format', 'msh41', '-o', out], { stdio: 'ignore' });
  return out;
}

// No libm pin: glibc picks FMA variants of exp and log on CPUs that have
// FMA, and the core calls its own portable_exp/portable_log instead, so the
// bytes must agree with whatever variants this CPU would pick.
const cli_env = process.env;

function run_cli(args) {
  const r = spawnSync(cli, args, { encoding: 'utf8', env: cli_env });
  return { status: r.status, stdout: r.stdout, stderr: r.stderr };
}

function load_file(path) {
  const info = hexframe.load(readFileSync(path), path.split('/').pop());
  assert.equal(info.error, undefined, `load ${path}: ${info.error}`);
  return info;
}

function coords_of(path) {
  const mesh = parse_msh41(readFileSync(path, 'utf8'));
  return mesh.node_order.map((t) => mesh.nodes.get(t));
}

function max_coord_diff(a, b) {
  assert.equal(a.length, b.length);
  let d = 0;
  for (let i = 0; i < a.length; i++) for (let k = 0; k < 3; k++) d = Math.max(d, Math.abs(a[i][k] - b[i][k]));
  return d;
}

before(async () => {
  hexframe = await load_module();
  work = mkdtempSync(join(tmpdir(), 'hexframe-wasm-'));
  // A transfinite box (perfect hexes) and a plate with a hole made of split
  // tets (min SJ about 0.14), as Gmsh makes them.
  files.box = gmsh('box', [
    'SetFactory("OpenCASCADE");', 'Box(1) = {0, 0, 0, 1, 0.8, 0.6};', 'Transfinite Curve{:} = 7;',
    'Transfinite Surface{:};', 'Recombine Surface{:};', 'Transfinite Volume{1};',
  ]);
  files.part = gmsh('part', [
    'SetFactory("OpenCASCADE");', 'Box(1) = {0, 0, 0, 2, 1, 0.5};',
    'Cylinder(2) = {1, 0.5, -0.1, 0, 0, 0.7, 0.25};',
    'BooleanDifference(3) = {Volume{1}; Delete;}{Volume{2}; Delete;};',
    'Mesh.SubdivisionAlgorithm = 2;', 'Mesh.MeshSizeMax = 0.25;',
  ]);
});

after(() => {
  if (work) rmSync(work, { recursive: true, force: true });
});

test('version is a string', () => {
  assert.match(hexframe.version(), /^\d+\.\d+\.\d+$/);
});

test('malformed input gives an error message, never a throw', () => {
  const cases = [
    [new Uint8Array([1, 2, 3]), 'bytes.msh'],
    ['$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n1 8 1 8\n3 1 0 8\n1\n', 'truncated.msh'],
    ['$MeshFormat\n9.9 0 8\n$EndMeshFormat\n', 'version.msh'],
    ['MeshVersionFormatted 2\nDimension 3\nVertices\n2\n0 0 0 0\n', 'short.mesh'],
    ['# vtk DataFile Version 3.0\nx\nASCII\nDATASET POLYDATA\n', 'poly.vtk'],
    ['', 'empty.msh'],
    ['hello', 'notes.txt'],
  ];
  for (const [bytes, name] of cases) {
    const r = hexframe.load(bytes, name);
    assert.equal(typeof r.error, 'string', `${name}: ${JSON.stringify(r)}`);
    assert.ok(r.error.includes(name), `${name}: message names the file: ${r.error}`);
    assert.equal(r.handle, undefined);
  }
  assert.match(hexframe.load(42, 'x.msh').error, /Uint8Array/);
  assert.match(hexframe.quality(987654, undefined).error, /no mesh/);
  assert.match(hexframe.save(987654, undefined).error, /no mesh/);
  assert.match(hexframe.release(987654).error, /no mesh/);
  const info = load_file(files.box);
  assert.match(hexframe.optimize(info.handle, { no_such_option: 1 }, null).error, /^unknown option "no_such_option" \(closest: /);
  assert.match(hexframe.optimize(info.handle, { method: 'magic' }, null).error, /method/);
  assert.match(hexframe.optimize(info.handle, { alpha: 'big' }, null).error, /alpha/);
  assert.match(hexframe.optimize(info.handle, { max_iter: 2.5 }, null).error, /integer/);
  assert.match(hexframe.save(info.handle, { msh_version: 99 }).error || '', /./);
  hexframe.release(info.handle);
});

// The option registry (hexframe/optimize/option_registry.h) is the one
// source of names, ranges and messages: wasm refuses the same bad values
// as the native CLI with the same words, lists every option, and takes the
// deprecated keywords.
test('options come from the registry: same names and messages as the CLI', { skip: !have_cli && 'no native CLI' }, () => {
  const listed = hexframe.options();
  const by_keyword = Object.fromEntries(listed.map((o) => [o.keyword, o]));
  for (const k of ['alpha', 'feature_angle', 'time_limit', 'min_edge_ratio', 'polish_release', 'boundary'])
    assert.ok(by_keyword[k], `options() lists ${k}`);
  assert.equal(by_keyword.alpha.default, 100);
  assert.equal(by_keyword.alpha.min, 0);
  assert.equal(by_keyword.alpha.max, null);
  assert.deepEqual(by_keyword.method.choices, ['auto', 'frame', 'untangle', 'polish']);
  const help = run_cli(['optimize', '--help']).stdout;
  for (const o of listed) assert.ok(help.includes(`  --${o.name} `), `--help lists --${o.name}`);

  const info = load_file(files.box);
  const cases = [
    [{ alpha: -5 }, ['--alpha', '-5']],
    [{ feature_angle: 180 }, ['--feature-angle', '180']],
    [{ time_limit: -1 }, ['--time-limit', '-1']],
    [{ feature_angle_deg: 0 }, ['--feature-angle-deg', '0']],
    [{ max_iter: 2.5 }, ['--max-iter', '2.5']],
    [{ polish_release: 'maybe' }, ['--polish-release', 'maybe']],
    [{ boundary: 'loose' }, ['--boundary', 'loose']],
  ];
  for (const [options, flags] of cases) {
    const mine = hexframe.optimize(info.handle, options, null).error;
    const native = run_cli(['optimize', files.box, '-o', join(work, 'never.msh'), ...flags]);
    assert.equal(native.status, 2);
    assert.equal(`hexframe: ${mine}\n`, native.stderr, JSON.stringify(options));
  }
  assert.equal(hexframe.optimize(info.handle, { alpha: -5 }, null).error,
    'option --alpha: -5 is out of range [0, inf)');
  assert.equal(hexframe.optimize(info.handle, { time_limit: -1 }, null).error,
    'option --time-limit: -1 is out of range [0, inf)');
  // Every option at its default is accepted; the old keywords still work.
  const defaults = Object.fromEntries(listed.map((o) => [o.keyword, o.default]));
  assert.equal(hexframe.optimize(info.handle, defaults, null).error, undefined);
  assert.equal(hexframe.reset(info.handle).error, undefined);
  assert.equal(hexframe.optimize(info.handle, { time_limit_s: 100, feature_angle_deg: 40, max_iter: 1 }, null).error, undefined);
  hexframe.release(info.handle);
  // Fractional values reach the core as the same doubles as the CLI's text
  // (on a perturbed box, so that they steer the result).
  const perturbed = join(work, 'box_perturbed_options.msh');
  assert.equal(run_cli(['perturb', files.box, '-o', perturbed, '--amount', '0.4', '--seed', '5']).status, 0);
  const r = optimize_both(perturbed, { feature_angle: 50.5, polish_step: 0.3, w_regularization: 0.002 },
    ['--feature-angle', '50.5', '--polish-step', '0.3', '--w-regularization', '0.002'], 'box_fractional_options');
  assert.ok(r.identical, `fractional options: files differ (max coordinate difference ${r.diff})`);
});

test('load and quality agree with an independent computation', () => {
  const info = load_file(files.part);
  const mesh = parse_msh41(readFileSync(files.part, 'utf8'));
  assert.equal(info.nhexes, mesh.hexes.length);
  assert.equal(info.nverts, mesh.nodes.size);
  assert.match(info.format, /MSH/);
  const q = hexframe.quality(info.handle, 5);
  const own = own_quality(mesh);
  assert.ok(q.sj instanceof Float64Array && q.sj.length === info.nhexes);
  for (let h = 0; h < q.sj.length; h++) assert.ok(Math.abs(q.sj[h] - own.sj[h]) < 1e-12, `hex ${h}`);
  assert.ok(Math.abs(q.min_sj - own.min_sj) < 1e-12);
  assert.ok(Math.abs(q.mean_sj - own.mean_sj) < 1e-12);
  assert.equal(q.inverted, own.inverted);
  assert.equal(q.histogram.reduce((a, b) => a + b, 0), info.nhexes);
  assert.equal(q.worst.length, 5);
  assert.equal(q.sj[q.worst[0]], q.min_sj);

  const g = hexframe.geometry(info.handle);
  assert.equal(g.positions.length, 3 * info.nverts);
  assert.equal(g.hexes.length, 8 * info.nhexes);
  assert.equal(g.boundary.length, 4 * info.nboundary);
  assert.equal(g.boundary_hex.length, info.nboundary);
  // Dense 0-based vertices in file order, hexes in file order.
  const tag_index = new Map(mesh.node_order.map((t, i) => [t, i]));
  mesh.hexes.forEach((h, k) => h.nodes.forEach((t, lv) => assert.equal(g.hexes[8 * k + lv], tag_index.get(t))));
  // Every boundary quad is a face of its hex.
  for (let b = 0; b < info.nboundary; b++) {
    const hv = new Set(g.hexes.subarray(8 * g.boundary_hex[b], 8 * g.boundary_hex[b] + 8));
    for (let k = 0; k < 4; k++) assert.ok(hv.has(g.boundary[4 * b + k]));
  }
  hexframe.release(info.handle);
});

test('quality agrees with the native CLI on every format', { skip: !have_cli && 'no native CLI' }, () => {
  const variants = [
    ['part.msh', []],
    ['part22.msh', ['--msh-version', '22']],
    ['part22b.msh', ['--msh-version', '22', '--binary']],
    ['part41b.msh', ['--msh-version', '41', '--binary']],
    // Gmsh's file holds points and lines too, which the other formats
    // cannot hold: convert refuses unless asked to drop them.
    ['part.mesh', ['--drop-unsupported']],
    ['part.vtk', ['--drop-unsupported']],
    ['partb.vtk', ['--binary', '--drop-unsupported']],
    ['part.vtu', ['--drop-unsupported']],
    ['parta.vtu', ['--ascii', '--drop-unsupported']],
    ['part.inp', ['--drop-unsupported']],
  ];
  for (const [name, flags] of variants) {
    const path = join(work, name);
    if (name !== 'part.msh') {
      const c = run_cli(['convert', files.part, path, ...flags]);
      assert.equal(c.status, 0, `convert to ${name}: ${c.stderr}`);
    } else {
      writeFileSync(path, readFileSync(files.part));
    }
    const native = JSON.parse(run_cli(['quality', path, '--json', '--worst', '10']).stdout);
    const info = load_file(path);
    const q = hexframe.quality(info.handle, 10);
    assert.equal(q.nhexes, native.hexes, name);
    assert.equal(q.nverts, native.vertices, name);
    assert.equal(q.min_sj, native.min_sj, name);
    assert.ok(Math.abs(q.mean_sj - native.avg_sj) <= 1e-15, name);
    assert.equal(q.inverted, native.inverted, name);
    assert.deepEqual(q.histogram, native.histogram, name);
    assert.deepEqual([...q.worst].map((h) => h + 1), native.worst.map((w) => w.hex), name);
    // Saving an unmoved mesh gives back the file's own bytes (lossless).
    const saved = hexframe.save(info.handle, undefined);
    assert.equal(saved.error, undefined, `${name}: ${saved.error}`);
    assert.ok(Buffer.from(saved.bytes).equals(readFileSync(path)), `${name}: save is byte-identical`);
    hexframe.release(info.handle);
  }
});

function optimize_both(input, options, flags, label) {
  const native_out = join(work, `${label}_native.msh`);
  const r = run_cli(['optimize', input, '-o', native_out, '--quiet', ...flags]);
  assert.ok(r.status === 0 || r.status === 3, `native optimize ${label}: ${r.status} ${r.stderr}`);
  const info = load_file(input);
  const stages = [];
  const report = hexframe.optimize(info.handle, options, (p) => { stages.push(p.stage); return true; });
  assert.equal(report.error, undefined, `wasm optimize ${label}: ${report.error}`);
  const saved = hexframe.save(info.handle, undefined);
  assert.equal(saved.error, undefined);
  const wasm_out = join(work, `${label}_wasm.msh`);
  writeFileSync(wasm_out, saved.bytes);
  const diff = max_coord_diff(coords_of(native_out), coords_of(wasm_out));
  const identical = readFileSync(native_out).equals(Buffer.from(saved.bytes));
  const q = hexframe.quality(info.handle, undefined);
  hexframe.release(info.handle);
  console.log(`# ${label}: wasm vs native max |dx| = ${diff.toExponential(2)}, files ` +
    `${identical ? 'byte-identical' : 'differ'}; min SJ ${report.input.min_sj.toFixed(4)} -> ` +
    `${q.min_sj.toFixed(4)}, inverted ${report.input.inverted} -> ${q.inverted}, stages ${[...new Set(stages)]}`);
  return { diff, identical, report, q, stages };
}

test('optimize gives the native CLI\'s coordinates (defaults, subdivision part)', { skip: !have_cli && 'no native CLI' }, () => {
  const r = optimize_both(files.part, {}, [], 'part_default');
  assert.ok(r.identical, `output files differ (max coordinate difference ${r.diff})`);
  assert.ok(r.q.min_sj >= r.report.input.min_sj);
  assert.ok(r.stages.length > 0, 'progress was reported');
});

test('perturb gives the native CLI\'s mesh', { skip: !have_cli && 'no native CLI' }, () => {
  const perturbed = join(work, 'box_perturbed_cli.msh');
  const p = run_cli(['perturb', files.box, '-o', perturbed, '--amount', '0.6', '--seed', '3']);
  assert.equal(p.status, 0, p.stderr);
  const info = load_file(files.box);
  assert.equal(hexframe.perturb(info.handle, 0.6, 3).error, undefined);
  const mine = hexframe.save(info.handle, undefined);
  hexframe.release(info.handle);
  // Same random draws in a fixed order on both sides: the same bytes.
  const wasm_out = join(work, 'box_perturbed_wasm.msh');
  writeFileSync(wasm_out, mine.bytes);
  const diff = max_coord_diff(coords_of(perturbed), coords_of(wasm_out));
  assert.ok(readFileSync(perturbed).equals(Buffer.from(mine.bytes)), `perturb: files differ (max coordinate difference ${diff})`);
});

test('optimize gives the native CLI\'s coordinates (perturbed box with inverted hexes, options)', { skip: !have_cli && 'no native CLI' }, () => {
  // The CLI perturbs, so both sides start from the same file.
  const perturbed = join(work, 'box_perturbed.msh');
  const p = run_cli(['perturb', files.box, '-o', perturbed, '--amount', '0.6', '--seed', '3']);
  assert.equal(p.status, 0, p.stderr);
  const input_q = own_quality(parse_msh41(readFileSync(perturbed, 'utf8')));
  assert.ok(input_q.inverted > 0, 'the perturbed box has inverted hexes');

  const a = optimize_both(perturbed, {}, [], 'box_default');
  assert.ok(a.identical, `defaults: files differ (max coordinate difference ${a.diff})`);
  const b = optimize_both(perturbed, { method: 'frame', boundary: 'corners', alpha: 1000, max_iter: 4 },
    ['--method', 'frame', '--boundary', 'corners', '--alpha', '1000', '--max-iter', '4'], 'box_frame_corners');
  assert.ok(b.identical, `frame/corners: files differ (max coordinate difference ${b.diff})`);
  assert.deepEqual([...new Set(b.stages)], ['frame']);
  const c = optimize_both(perturbed, { method: 'untangle', boundary: 'fixed' },
    ['--method', 'untangle', '--boundary', 'fixed'], 'box_untangle_fixed');
  assert.ok(c.identical, `untangle/fixed: files differ (max coordinate difference ${c.diff})`);
});

// A hub on a disk with a root fillet (a torus), split into hexes by Gmsh's
// subdivision: the split tets along the fillet give inverted hexes that the
// frame stage cannot fix alone (2888 hexes, 12 inverted, min SJ -0.78), so
// the run goes through several frame iterations, many untangle iterations
// and polish. This is where native and wasm used to part (Eigen's SSE sums
// and glibc's cbrt against scalar Eigen and musl's cbrt, last bits only,
// grown by untangle into different iteration counts).
const hub_script = `
import sys, gmsh
gmsh.initialize(); gmsh.option.setNumber("General.Terminal", 0)
occ = gmsh.model.occ
body, _ = occ.fuse([(3, occ.addCylinder(0, 0, 0, 0, 0, 12, 30))], [(3, occ.addCylinder(0, 0, 12, 0, 0, 18, 22))])
occ.synchronize()
def is_root(t):
    x0, y0, z0, x1, y1, z1 = gmsh.model.getBoundingBox(1, t)
    return abs(z0 - 12) < 1e-6 and abs(z1 - 12) < 1e-6 and abs(x1 - x0 - 44) < 1e-3
vol = occ.fillet([body[0][1]], [t for d, t in gmsh.model.getEntities(1) if is_root(t)], [4.0])[0][1]
occ.cut([(3, vol)], [(3, occ.addCylinder(0, 0, -1, 0, 0, 32, 11))])
occ.synchronize()
gmsh.option.setNumber("Mesh.SubdivisionAlgorithm", 2)
gmsh.option.setNumber("Mesh.MeshSizeMax", 12)
gmsh.model.mesh.generate(3)
gmsh.write(sys.argv[1])
gmsh.finalize()
`;
const python = '/usr/bin/python3';
const have_python_gmsh = existsSync(python) && spawnSync(python, ['-c', 'import gmsh']).status === 0;

test('optimize writes the native CLI\'s bytes on a tangled Gmsh mesh (frame, untangle, polish)',
  { skip: (!have_cli && 'no native CLI') || (!have_python_gmsh && 'no python3-gmsh') }, () => {
    const input = join(work, 'hub.msh');
    execFileSync(python, ['-c', hub_script, input], { stdio: 'ignore' });
    const input_q = own_quality(parse_msh41(readFileSync(input, 'utf8')));
    assert.ok(input_q.inverted > 0, 'the hub mesh has inverted hexes');
    // Fewer untangle and polish iterations than the defaults keep the test
    // short; the stages still run long enough for last bits to grow.
    const options = { untangle_max_iter: 40, polish_max_iter: 10 };
    const flags = ['--untangle-max-iter', '40', '--polish-max-iter', '10'];
    const native_report_path = join(work, 'hub_native_report.json');
    const r = optimize_both(input, options, [...flags, '--report', native_report_path], 'hub_tangled');
    const native_report = JSON.parse(readFileSync(native_report_path, 'utf8'));
    const its = (rep) => rep.stages.map((st) => `${st.name} ${st.iterations}`).join(', ');
    console.log(`# hub_tangled: native stages ${its(native_report)}; wasm ${its(r.report)}`);
    assert.equal(its(r.report), its(native_report), 'same stages and iteration counts');
    const frame = r.report.stages.find((st) => st.name === 'frame');
    const untangle = r.report.stages.find((st) => st.name === 'untangle');
    assert.ok(frame.iterations >= 3, `frame ran ${frame.iterations} iterations`);
    assert.ok(untangle.iterations >= 10, `untangle ran ${untangle.iterations} iterations`);
    assert.ok(r.identical, `output files differ (max coordinate difference ${r.diff})`);
  });

test('a progress callback returning false cancels', () => {
  const perturbed_info = load_file(files.part);
  hexframe.perturb(perturbed_info.handle, 0.8, 7);
  const before = hexframe.positions(perturbed_info.handle);
  let calls = 0;
  const report = hexframe.optimize(perturbed_info.handle, {}, () => { calls++; return false; });
  assert.equal(report.error, undefined, report.error);
  assert.equal(calls, 1, 'no progress call after the cancel');
  assert.equal(report.cancelled, true);
  assert.ok(before instanceof Float64Array);
  // reset() restores the loaded positions whatever happened.
  assert.equal(hexframe.reset(perturbed_info.handle).ok, true);
  const q = hexframe.quality(perturbed_info.handle, undefined);
  const own = own_quality(parse_msh41(readFileSync(files.part, 'utf8')));
  assert.equal(q.min_sj, own.min_sj);
  hexframe.release(perturbed_info.handle);
});
