// wasm (Node) against native on the same meshes, measured in one run.
//
// Usage: node bench/wasm_bench.mjs [SIZE ...]   (Gmsh mesh sizes, default 6 3 1.8)
// Makes a plate with a hole, all-hex by subdivision, at each mesh size with
// the gmsh CLI; optimizes it with the native CLI (build/bin/hexframe,
// --threads 1) and with the wasm module (build/wasm/bin) in this process;
// compares the optimizer's own time (Report.seconds, read and write
// excluded) and prints a markdown table with the ratio wasm / native.
// A warm-up call runs first, since the first long wasm call is slower.
import { execFileSync, spawnSync } from 'node:child_process';
import { mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

const repo = resolve(dirname(fileURLToPath(import.meta.url)), '..');
const wasm_dir = process.env.HEXFRAME_WASM_DIR || join(repo, 'build/wasm/bin');
const cli = process.env.HEXFRAME_CLI || join(repo, 'build/bin/hexframe');
const sizes = process.argv.slice(2).map(Number);
if (sizes.length === 0) sizes.push(6, 3, 1.8);

globalThis.__dirname = wasm_dir;
const { default: create } = await import(join(wasm_dir, 'hexframe.mjs'));
const hexframe = await create({ wasmBinary: readFileSync(join(wasm_dir, 'hexframe.wasm')) });
const work = mkdtempSync(join(tmpdir(), 'hexframe-wasm-bench-'));

function part(size) {
  const geo = join(work, `plate_${size}.geo`);
  writeFileSync(geo, [
    'SetFactory("OpenCASCADE");',
    'Box(1) = {0, 0, 0, 100, 60, 12};',
    'Cylinder(2) = {50, 30, -1, 0, 0, 14, 15};',
    'BooleanDifference{ Volume{1}; Delete; }{ Volume{2}; Delete; }',
    `Mesh.MeshSizeMax = ${size};`,
    'Mesh.SubdivisionAlgorithm = 2;',
  ].join('\n') + '\n');
  const msh = join(work, `plate_${size}.msh`);
  execFileSync('gmsh', [geo, '-3', '-format', 'msh41', '-o', msh], { stdio: 'ignore' });
  return msh;
}

function wasm_optimize(path) {
  const info = hexframe.load(readFileSync(path), 'mesh.msh');
  if (info.error) throw new Error(info.error);
  const report = hexframe.optimize(info.handle, {}, null);
  if (report.error) throw new Error(report.error);
  hexframe.release(info.handle);
  return report;
}

function native_optimize(path) {
  const out = join(work, 'native_out.msh'), rep = join(work, 'native.json');
  const r = spawnSync(cli, ['optimize', path, '-o', out, '--quiet', '--threads', '1', '--report', rep]);
  if (r.status !== 0 && r.status !== 3) throw new Error(`native: ${r.stderr}`);
  return JSON.parse(readFileSync(rep, 'utf8'));
}

wasm_optimize(part(20));  // warm-up: the baseline compiler's first long call
console.log('| mesh size | hexes | native s | wasm (Node) s | ratio | min SJ native / wasm |');
console.log('|---|---|---|---|---|---|');
for (const size of sizes) {
  const msh = part(size);
  const n = native_optimize(msh);
  const w = wasm_optimize(msh);
  console.log(`| ${size} | ${n.hexes} | ${n.seconds.toFixed(2)} | ${w.seconds.toFixed(2)} | ` +
    `${(w.seconds / n.seconds).toFixed(2)} | ${n.output.min_sj.toFixed(4)} / ${w.output.min_sj.toFixed(4)} |`);
}
rmSync(work, { recursive: true, force: true });
