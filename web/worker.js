// The optimizer's module Web Worker: owns the wasm module and the loaded
// mesh, so parsing, quality and optimization never block the page.
//
// Messages in (from app.js):
//   {type: 'load', file: File (or bytes: ArrayBuffer), name}
//   {type: 'optimize', options}        always from the input positions
//   {type: 'cancel_flag', flag: SharedArrayBuffer}  optional: when the page is
//       cross-origin isolated, a nonzero Int32 at index 0 cancels at the next
//       progress callback. Otherwise the page cancels by terminating us.
// Messages out:
//   {type: 'ready', version, options}  options: the option registry
//       (hexframe.options(): name, keyword, type, default, range, help), from
//       which the page builds its form
//   {type: 'loaded', info, quality, geometry}      typed arrays transferred;
//       geometry.bounds = {center, radius} of the boundary (surface_arrays.js)
//   {type: 'progress', stage, iteration, max_iter, min_sj, inverted, seconds}
//   {type: 'optimized', report, quality, positions, blob, save_error}  blob: the
//       saved file (a Blob, null when saving failed)
//   {type: 'error', during, message, fatal}  fatal: the module is unusable
//       (a wasm trap or abort), the page must start a new worker.
// Cost: that of the wasm calls; arrays cross without copies (transferables).
import createHexframe from './hexframe.mjs';
import { bounds } from './surface_arrays.js';

let hexframe = null;
let handle = 0;
let cancel_flag = null;

// A small distorted grid in MEDIT text, optimized once so that the wasm
// engine has compiled the hot code before the user's first (long) call.
function warm_up_mesh(n) {
  const id = (i, j, k) => 1 + i + (n + 1) * (j + (n + 1) * k);
  const lines = ['MeshVersionFormatted 2', 'Dimension 3', 'Vertices', String((n + 1) ** 3)];
  for (let k = 0; k <= n; k++)
    for (let j = 0; j <= n; j++)
      for (let i = 0; i <= n; i++) {
        const inner = i > 0 && i < n && j > 0 && j < n && k > 0 && k < n;
        const d = inner ? 0.2 * Math.sin(i * 7 + j * 3 + k * 5) : 0;
        lines.push(`${i + d} ${j - d} ${k + d} 0`);
      }
  lines.push('Hexahedra', String(n ** 3));
  for (let k = 0; k < n; k++)
    for (let j = 0; j < n; j++)
      for (let i = 0; i < n; i++)
        lines.push([id(i, j, k), id(i + 1, j, k), id(i + 1, j + 1, k), id(i, j + 1, k),
          id(i, j, k + 1), id(i + 1, j, k + 1), id(i + 1, j + 1, k + 1), id(i, j + 1, k + 1), 0].join(' '));
  lines.push('End', '');
  return lines.join('\n');
}

function warm_up() {
  const r = hexframe.load(warm_up_mesh(4), 'warm-up.mesh');
  if (r.error) return;
  hexframe.quality(r.handle, undefined);
  hexframe.optimize(r.handle, { max_iter: 2 }, null);
  hexframe.release(r.handle);
}

const ready = createHexframe().then((module) => {
  hexframe = module;
  try { warm_up(); } catch (e) { /* a warm-up failure only costs speed */ }
  postMessage({ type: 'ready', version: hexframe.version(), options: hexframe.options() });
}, (e) => {
  postMessage({ type: 'error', during: 'start', fatal: true,
    message: `the WebAssembly module could not start: ${e && e.message ? e.message : String(e)}` });
});

function transfer_list(...arrays) {
  return arrays.filter((a) => a && a.buffer).map((a) => a.buffer);
}

async function on_load(msg) {
  let bytes = msg.bytes;
  if (!bytes) {
    try {
      bytes = await msg.file.arrayBuffer();
    } catch (e) {
      return postMessage({ type: 'error', during: 'load', message: `the file could not be read from disk (${e && e.message ? e.message : String(e)})` });
    }
  }
  const info = hexframe.load(new Uint8Array(bytes), msg.name);
  bytes = null;
  if (info.error) return postMessage({ type: 'error', during: 'load', message: info.error });
  if (handle) hexframe.release(handle);
  handle = info.handle;
  const quality = hexframe.quality(handle, 50);
  const geometry = hexframe.geometry(handle);
  const failed = quality.error || geometry.error;
  if (failed) return postMessage({ type: 'error', during: 'load', message: failed });
  // The view's framing, here rather than on the page.
  geometry.bounds = bounds(geometry.positions, geometry.boundary);
  postMessage({ type: 'loaded', info, quality, geometry },
    transfer_list(quality.sj, quality.worst, geometry.positions, geometry.hexes, geometry.boundary,
      geometry.boundary_hex));
}

function on_optimize(msg) {
  if (!handle) return postMessage({ type: 'error', during: 'optimize', message: 'no mesh is loaded' });
  if (cancel_flag) Atomics.store(cancel_flag, 0, 0);
  hexframe.reset(handle);
  const t0 = performance.now();
  const report = hexframe.optimize(handle, msg.options, (p) => {
    postMessage({ type: 'progress', ...p, seconds: (performance.now() - t0) / 1000 });
    return !(cancel_flag && Atomics.load(cancel_flag, 0) !== 0);
  });
  if (report.error) return postMessage({ type: 'error', during: 'optimize', message: report.error });
  report.wall_seconds = (performance.now() - t0) / 1000;
  const quality = hexframe.quality(handle, 50);
  const positions = hexframe.positions(handle);
  const saved = hexframe.save(handle, undefined);
  // The file goes as a Blob made here: the page only links it (making a Blob
  // of a large file copies it, which would block the page).
  const blob = saved.bytes ? new Blob([saved.bytes], { type: 'application/octet-stream' }) : null;
  postMessage({ type: 'optimized', report, quality, positions, blob, save_error: saved.error || null },
    transfer_list(quality.sj, quality.worst, positions));
}

onmessage = async (event) => {
  const msg = event.data;
  await ready;
  if (!hexframe) return;  // start failed, already reported
  try {
    if (msg.type === 'load') await on_load(msg);
    else if (msg.type === 'optimize') on_optimize(msg);
    else if (msg.type === 'cancel_flag') cancel_flag = new Int32Array(msg.flag);
  } catch (e) {
    // Only a wasm trap or abort gets here (the module returns errors as values).
    postMessage({ type: 'error', during: msg.type, fatal: true,
      message: `the optimizer failed: ${e && e.message ? e.message : String(e)}` });
  }
};
