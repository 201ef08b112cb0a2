// wasm against native, in Node and in headless Chromium, on the same meshes,
// measured in one run; and the page's responsiveness on the largest mesh.
//
// Usage (from any directory; relative paths are relative to this repo):
//   node bench/wasm_bench.mjs [--native DIR] [--wasm DIR] [--web DIR]
//       [--sizes 10k=7,50k=3.5,200k=2.18] [--options JSON] [--repeat N]
//       [--no-browser] [--no-responsive] [--update-docs] [--docs FILE] [--meshes-only]
//       [--render JSON] [--responsive-into JSON]
//   --native DIR   native CMake build dir with bin/hexframe          (build)
//   --wasm DIR     emcmake build dir with bin/hexframe.{mjs,wasm}    (build/wasm)
//   --web DIR      the site made by scripts/build_web.sh             (build/web)
//   --sizes        label=Gmsh mesh size pairs for the flange part
//   --options      optimizer options, the wasm API's keys, e.g.
//                  '{"polish_max_iter":20}'; the same go to the CLI as flags
//                  (default {}: the core's defaults everywhere)
//   --repeat N     rounds over all meshes (each round alternates per mesh)
//   --update-docs  rewrite the part of FILE (docs/BENCHMARKS.md) between
//                  <!-- wasm:begin --> and <!-- wasm:end -->
//   --meshes-only  make the meshes and stop
//   --render JSON  no measuring: the markdown of an earlier run's raw figures
//   --responsive-into JSON  measure only the page's responsiveness, into JSON
//
// Meshes: the flange of bench/make_scale_meshes.py (its build_flange), all-hex
// by Gmsh's subdivision, binary MSH 4.1, made with /usr/bin/python3 + gmsh
// into bench/work/wasm_flange_<label>_<size>.msh (kept; remade only if absent).
//
// Per mesh, in this order so that load drift hits all three alike:
//   native    `hexframe quality` (timed end to end: load + quality), then
//             `hexframe optimize --threads 1 --report` under /usr/bin/time
//             (peak RSS); the optimizer's own time is the report's seconds.
//   node      a fresh module instance in this process, warmed up on a small
//             grid (the first long wasm call is slower), then load, quality,
//             optimize (progress callback null), save.
//   chromium  the same code (run_wasm below, serialized) in a module Web
//             Worker of a page served on 127.0.0.1 by this script, in
//             /usr/bin/chromium headless via playwright-core (no download);
//             the worker fetches the mesh bytes from the same server.
// Ratio = wasm Report.seconds / native Report.seconds (read/write excluded).
// Same result: min/mean SJ and inverted count of each output, and whether the
// output files are byte-identical (SHA-256 of the written MSH), else the
// largest coordinate difference (Node's output against the native file).
// wasm memory: the module's linear memory size after the run (it only grows,
// so this is the peak of that instance).
//
// Responsiveness (largest mesh): the real page from --web, loaded in Chromium;
// a requestAnimationFrame loop and a 10 ms setInterval heartbeat record
// main-thread gaps while the page reads the file (#file), shows its quality,
// optimizes with the page's default options and shows the result; the run
// records its own date, commit (of web/) and load average, since with
// --responsive-into it comes later than the timings it is stored with.
//
// Writes bench/work/wasm_bench.json (raw figures) and prints markdown.
// Cost: about 4x the native optimizer time of all meshes (native + node +
// chromium + the page run on the largest).
import { execFileSync, spawnSync } from 'node:child_process';
import { createHash } from 'node:crypto';
import { existsSync, mkdirSync, mkdtempSync, readFileSync, rmSync, statSync, writeFileSync } from 'node:fs';
import { createServer } from 'node:http';
import { loadavg, tmpdir } from 'node:os';
import { basename, dirname, extname, isAbsolute, join, normalize, resolve } from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';

const repo = resolve(dirname(fileURLToPath(import.meta.url)), '..');
const CHROMIUM = '/usr/bin/chromium';
const LAUNCH_ARGS = ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
  '--disable-background-networking', '--disable-component-update', '--disable-sync'];
const TYPES = {
  '.html': 'text/html; charset=utf-8', '.js': 'text/javascript', '.mjs': 'text/javascript',
  '.wasm': 'application/wasm', '.css': 'text/css', '.json': 'application/json',
};
// "Responsive": no main-thread gap longer than this (the RAIL response budget).
const RESPONSIVE_MS = 100;
const TARGET_RATIO = 1.5;

function parse_args(argv) {
  const a = {
    native: 'build', wasm: 'build/wasm', web: 'build/web', sizes: '10k=7,50k=3.5,200k=2.18',
    options: '{}', repeat: 1, browser: true, responsive: true, update_docs: false,
    docs: 'docs/BENCHMARKS.md',
  };
  for (let i = 0; i < argv.length; i++) {
    const k = argv[i];
    const value = () => {
      if (i + 1 >= argv.length) throw new Error(`${k} needs a value`);
      return argv[++i];
    };
    if (k === '--native') a.native = value();
    else if (k === '--wasm') a.wasm = value();
    else if (k === '--web') a.web = value();
    else if (k === '--sizes') a.sizes = value();
    else if (k === '--options') a.options = value();
    else if (k === '--repeat') a.repeat = Number(value());
    else if (k === '--docs') a.docs = value();
    else if (k === '--no-browser') a.browser = false;
    else if (k === '--no-responsive') a.responsive = false;
    else if (k === '--update-docs') a.update_docs = true;
    else if (k === '--meshes-only') a.meshes_only = true;
    else if (k === '--render') a.render = value();
    else if (k === '--responsive-into') a.responsive_into = value();
    else throw new Error(`unknown argument ${k} (see the header of bench/wasm_bench.mjs)`);
  }
  const at = (p) => (isAbsolute(p) ? p : resolve(repo, p));
  a.native = at(a.native);
  a.wasm = at(a.wasm);
  a.web = at(a.web);
  a.docs = at(a.docs);
  a.cli = join(a.native, 'bin/hexframe');
  a.options = JSON.parse(a.options);
  a.sizes = a.sizes.split(',').map((s) => {
    const [label, size] = s.split('=');
    if (!label || !(Number(size) > 0)) throw new Error(`--sizes: bad entry '${s}'`);
    return { label, size: Number(size) };
  });
  if (!(Number.isInteger(a.repeat) && a.repeat >= 1)) throw new Error('--repeat must be a positive integer');
  if (!a.browser) a.responsive = false;
  return a;
}

// ------------------------------------------------------------------ meshes

const MESH_PY = `
import os, sys, time
bench, work = sys.argv[1], sys.argv[2]
sys.path.insert(0, bench)
import gmsh
from make_scale_meshes import build_flange, count_hexes
gmsh.initialize()
try:
    gmsh.option.setNumber("General.Terminal", 0)
    gmsh.option.setNumber("General.AbortOnError", 0)
    gmsh.option.setNumber("General.NumThreads", 1)
    gmsh.option.setNumber("Mesh.MshFileVersion", 4.1)
    gmsh.option.setNumber("Mesh.Binary", 1)
    for spec in sys.argv[3:]:
        path, size = spec.rsplit("=", 1)
        gmsh.model.add(os.path.basename(path))
        build_flange()
        gmsh.option.setNumber("Mesh.SubdivisionAlgorithm", 2)
        gmsh.option.setNumber("Mesh.MeshSizeMax", float(size))
        t0 = time.time()
        gmsh.model.mesh.generate(3)
        gmsh.write(path + ".tmp.msh")
        os.replace(path + ".tmp.msh", path)
        print("%s: %d hexes, generated in %.1f s" % (path, count_hexes(), time.time() - t0), flush=True)
        gmsh.model.remove()
finally:
    gmsh.finalize()
`;

function make_meshes(sizes) {
  const work = join(repo, 'bench/work');
  mkdirSync(work, { recursive: true });
  const todo = [];
  for (const s of sizes) {
    s.path = join(work, `wasm_flange_${s.label}_${s.size}.msh`);
    if (!existsSync(s.path)) todo.push(`${s.path}=${s.size}`);
  }
  if (todo.length) {
    execFileSync('/usr/bin/python3', ['-c', MESH_PY, join(repo, 'bench'), work, ...todo],
      { stdio: ['ignore', 'inherit', 'inherit'] });
  }
}

// ------------------------------------------------------------------ native

// wasm keywords to CLI flags: the option registry's one rule, _ for -.
function cli_flags(options) {
  const flags = [];
  for (const [k, v] of Object.entries(options)) flags.push(`--${k.replace(/_/g, '-')}`, String(v));
  return flags;
}

function run_native(a, mesh, work) {
  let t = process.hrtime.bigint();
  const q = spawnSync(a.cli, ['quality', mesh], { encoding: 'utf8' });
  const load_s = Number(process.hrtime.bigint() - t) / 1e9;
  if (q.status !== 0) throw new Error(`native quality: ${q.stderr}`);
  const out = join(work, 'native_out.msh'), rep = join(work, 'native.json'), rss = join(work, 'native.rss');
  t = process.hrtime.bigint();
  const r = spawnSync('/usr/bin/time', ['-f', '%M', '-o', rss, a.cli, 'optimize', mesh, '-o', out, '--quiet',
    '--threads', '1', '--report', rep, ...cli_flags(a.options)], { encoding: 'utf8' });
  const wall_s = Number(process.hrtime.bigint() - t) / 1e9;
  if (r.status !== 0 && r.status !== 3) throw new Error(`native optimize: ${r.stderr}`);
  const report = JSON.parse(readFileSync(rep, 'utf8'));
  return {
    load_s, wall_s, report: slim_report(report),
    peak_mb: Number(readFileSync(rss, 'utf8').trim().split('\n').pop()) / 1024,
    sha256: createHash('sha256').update(readFileSync(out)).digest('hex'),
  };
}

// ------------------------------------------------------------------ wasm (shared by Node and the worker)
// These functions are serialized with toString() into the browser's worker:
// they must use only their arguments and globals present in both places.

function slim_report(r) {
  // The CLI's JSON says hexes/avg_sj where the wasm API says nhexes/mean_sj.
  const q = (s) => ({ min_sj: s.min_sj, mean_sj: s.mean_sj === undefined ? s.avg_sj : s.mean_sj, inverted: s.inverted });
  return {
    nhexes: r.nhexes === undefined ? r.hexes : r.nhexes, seconds: r.seconds, input: q(r.input), output: q(r.output),
    stages: r.stages.map((s) => ({ name: s.name, iterations: s.iterations, seconds: s.seconds, min_sj: s.quality.min_sj })),
    kept_input: r.kept_input, cancelled: r.cancelled,
  };
}

function warm_up_mesh(n) {
  // A distorted n^3 grid in MEDIT text.
  const id = (i, j, k) => 1 + i + (n + 1) * (j + (n + 1) * k);
  const lines = ['MeshVersionFormatted 2', 'Dimension 3', 'Vertices', String((n + 1) ** 3)];
  for (let k = 0; k <= n; k++)
    for (let j = 0; j <= n; j++)
      for (let i = 0; i <= n; i++) {
        const inner = i > 0 && i < n && j > 0 && j < n && k > 0 && k < n;
        const d = inner ? 0.3 * Math.sin(i * 7 + j * 3 + k * 5) : 0;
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

function warm_up(hexframe, options) {
  const info = hexframe.load(warm_up_mesh(6), 'warm-up.mesh');
  if (info.error) throw new Error(`warm-up: ${info.error}`);
  hexframe.quality(info.handle, 20);
  const r = hexframe.optimize(info.handle, options, null);
  if (r.error) throw new Error(`warm-up: ${r.error}`);
  hexframe.release(info.handle);
}

async function run_wasm(hexframe, bytes, name, options, want_positions = false) {
  const t0 = performance.now();
  const info = hexframe.load(bytes, name);
  if (info.error) throw new Error(`load: ${info.error}`);
  const q = hexframe.quality(info.handle, 20);
  if (q.error) throw new Error(`quality: ${q.error}`);
  const t1 = performance.now();
  const report = hexframe.optimize(info.handle, options, null);
  if (report.error) throw new Error(`optimize: ${report.error}`);
  const t2 = performance.now();
  const saved = hexframe.save(info.handle, undefined);
  if (saved.error) throw new Error(`save: ${saved.error}`);
  const digest = new Uint8Array(await crypto.subtle.digest('SHA-256', saved.bytes));
  const heap_bytes = hexframe.HEAP8.buffer.byteLength;
  const positions = want_positions ? hexframe.positions(info.handle) : null;
  hexframe.release(info.handle);
  return {
    positions,
    load_s: (t1 - t0) / 1000, wall_s: (t2 - t1) / 1000, report: slim_report(report),
    peak_mb: heap_bytes / (1 << 20),
    sha256: Array.from(digest, (b) => b.toString(16).padStart(2, '0')).join(''),
  };
}

async function node_module(a) {
  globalThis.__dirname = join(a.wasm, 'bin');
  const { default: create } = await import(pathToFileURL(join(a.wasm, 'bin/hexframe.mjs')).href);
  const binary = readFileSync(join(a.wasm, 'bin/hexframe.wasm'));
  // Also: the largest coordinate difference between this output and the
  // native one (native_out, read back with this module), over the bounding
  // box diagonal of the output.
  return async (mesh, native_out) => {
    const hexframe = await create({ wasmBinary: binary });
    warm_up(hexframe, a.options);
    const r = await run_wasm(hexframe, readFileSync(mesh), basename(mesh), a.options, true);
    const info = hexframe.load(readFileSync(native_out), basename(native_out));
    if (info.error) throw new Error(`reading the native output: ${info.error}`);
    const theirs = hexframe.positions(info.handle), ours = r.positions;
    hexframe.release(info.handle);
    let diff = 0;
    const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
    for (let i = 0; i < ours.length; i++) {
      diff = Math.max(diff, Math.abs(ours[i] - theirs[i]));
      lo[i % 3] = Math.min(lo[i % 3], ours[i]);
      hi[i % 3] = Math.max(hi[i % 3], ours[i]);
    }
    if (theirs.length !== ours.length) diff = Infinity;
    r.max_diff_native = diff / Math.hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]);
    delete r.positions;
    return r;
  };
}

// ------------------------------------------------------------------ browser

const WORKER_JS = (options) => `import create from './hexframe.mjs';
${slim_report}
${warm_up_mesh}
${warm_up}
${run_wasm}
onmessage = async (e) => {
  try {
    const hexframe = await create();
    warm_up(hexframe, ${JSON.stringify(options)});
    const bytes = new Uint8Array(await (await fetch(e.data.url)).arrayBuffer());
    postMessage({ result: await run_wasm(hexframe, bytes, e.data.name, ${JSON.stringify(options)}) });
  } catch (err) {
    postMessage({ error: String(err && err.message ? err.message : err) });
  }
};
`;

const PAGE_HTML = `<!doctype html><meta charset="utf-8"><title>hexframe wasm bench</title>
<script type="module">
window.bench = (msg) => new Promise((done) => {
  const w = new Worker('./bench_worker.js', { type: 'module' });
  w.onmessage = (e) => { w.terminate(); done(e.data); };
  w.onerror = (e) => { e.preventDefault(); w.terminate(); done({ error: e.message || 'worker error' }); };
  w.postMessage(msg);
});
document.title = 'ready';
</script>`;

// Serves `files` (url path -> absolute file or {body, type}) or, if root is
// given, any file under root; 127.0.0.1 only.
function serve({ files = {}, root = null }) {
  return new Promise((ok) => {
    const s = createServer((req, res) => {
      const path = decodeURIComponent(new URL(req.url, 'http://x').pathname);
      let entry = files[path];
      if (!entry && root) {
        let p = normalize(join(root, path));
        if (p.startsWith(root) && existsSync(p) && statSync(p).isDirectory()) p = join(p, 'index.html');
        if (p.startsWith(root) && existsSync(p)) entry = p;
      }
      if (!entry) {
        res.writeHead(404).end('not found');
        return;
      }
      if (typeof entry === 'string') {
        res.writeHead(200, { 'Content-Type': TYPES[extname(entry)] || 'application/octet-stream' });
        res.end(readFileSync(entry));
      } else {
        res.writeHead(200, { 'Content-Type': entry.type });
        res.end(entry.body);
      }
    });
    s.listen(0, '127.0.0.1', () => ok(s));
  });
}

async function load_playwright() {
  const mod = join(repo, 'tests/web/node_modules/playwright-core/index.mjs');
  if (!existsSync(mod)) throw new Error(`${mod} is missing: run npm ci in tests/web (scripts/setup.sh does)`);
  return (await import(pathToFileURL(mod).href)).chromium;
}

async function browser_runner(a, chromium, meshes, profile_root) {
  const files = {
    '/': { body: PAGE_HTML, type: TYPES['.html'] },
    '/bench_worker.js': { body: WORKER_JS(a.options), type: TYPES['.js'] },
    '/hexframe.mjs': join(a.wasm, 'bin/hexframe.mjs'),
    '/hexframe.wasm': join(a.wasm, 'bin/hexframe.wasm'),
  };
  for (const m of meshes) files[`/mesh/${basename(m.path)}`] = m.path;
  const server = await serve({ files });
  const origin = `http://127.0.0.1:${server.address().port}`;
  const context = await chromium.launchPersistentContext(mkdtempSync(join(profile_root, 'profile-')), {
    executablePath: CHROMIUM, headless: true, args: LAUNCH_ARGS,
  });
  const run = async (mesh) => {
    const page = await context.newPage();
    try {
      await page.goto(`${origin}/`);
      await page.waitForFunction(() => document.title === 'ready');
      const r = await page.evaluate((msg) => window.bench(msg),
        { url: `/mesh/${basename(mesh)}`, name: basename(mesh) });
      if (r.error) throw new Error(`chromium: ${r.error}`);
      return r.result;
    } finally {
      await page.close();
    }
  };
  run.close = async () => {
    await context.close();
    server.close();
  };
  run.version = context.browser() ? context.browser().version() : '';
  return run;
}

// The real page (a.web) on the largest mesh: main-thread gaps while it loads,
// optimizes (its default options) and shows the result.
async function responsiveness(a, chromium, mesh, profile_root) {
  if (!existsSync(join(a.web, 'index.html'))) throw new Error(`${a.web}/index.html is missing: run scripts/build_web.sh`);
  // The page's own commit and the machine's load: this run may come later than the timings above.
  const page_dirty = git(['status', '--porcelain', '--', 'web']) !== '';
  const page_commit = git(['rev-parse', '--short', 'HEAD']) + (page_dirty ? ' + uncommitted web/ changes' : '');
  const load_before = loadavg()[0];
  const server = await serve({ root: a.web });
  const origin = `http://127.0.0.1:${server.address().port}`;
  const context = await chromium.launchPersistentContext(mkdtempSync(join(profile_root, 'profile-')), {
    executablePath: CHROMIUM, headless: true, args: LAUNCH_ARGS, viewport: { width: 1280, height: 1300 },
  });
  try {
    const page = await context.newPage();
    const problems = [];
    page.on('pageerror', (e) => problems.push(e.message));
    await page.addInitScript(() => {
      const r = window.__resp = { frames: [], beats: [], states: [], tasks: [], change_at: null, q_dom: null,
        q_shown: null };
      try {
        // Long tasks (over 50 ms) on the main thread, with their start and duration.
        new PerformanceObserver((list) => {
          for (const e of list.getEntries()) r.tasks.push([e.startTime, e.duration]);
        }).observe({ type: 'longtask', buffered: true });
      } catch (e) { /* no longtask support: the gaps still tell */ }
      const frame = () => { r.frames.push(performance.now()); requestAnimationFrame(frame); };
      requestAnimationFrame(frame);
      setInterval(() => r.beats.push(performance.now()), 10);
      document.addEventListener('change', (e) => {
        if (e.target && e.target.id === 'file') r.change_at = performance.now();
      }, true);
      document.addEventListener('DOMContentLoaded', () => {
        new MutationObserver(() => r.states.push([document.body.dataset.state, performance.now()]))
          .observe(document.body, { attributes: true, attributeFilter: ['data-state'] });
        new MutationObserver(() => { r.last_progress = performance.now(); })
          .observe(document.getElementById('progress-text'), { childList: true, characterData: true, subtree: true });
        const m = document.getElementById('in-min-sj');
        new MutationObserver(() => {
          if (r.q_dom === null && m.dataset.value) {
            r.q_dom = performance.now();
            requestAnimationFrame(() => { r.q_shown = performance.now(); });
          }
        }).observe(m, { attributes: true, childList: true, characterData: true, subtree: true });
      });
    });
    await page.goto(`${origin}/`);
    await page.waitForFunction(() => document.getElementById('version').textContent.length > 0, null,
      { timeout: 60000 });
    // Idle baseline: the same probes with nothing to do, so that gaps caused by
    // the shared machine (scheduling) can be told from gaps the page causes.
    const idle_from = await page.evaluate(() => performance.now());
    await page.waitForTimeout(3000);
    const idle_to = await page.evaluate(() => performance.now());
    await page.setInputFiles('#file', mesh);
    await page.waitForFunction(() => ['loaded', 'error'].includes(document.body.dataset.state), null,
      { timeout: 600000 });
    await page.waitForFunction(() => document.getElementById('view-kind').textContent.length > 0, null,
      { timeout: 600000 });
    await page.waitForTimeout(2000);
    const loaded_message = await page.textContent('#message');
    if (await page.evaluate(() => document.body.dataset.state) !== 'loaded') throw new Error(`page: ${loaded_message}`);
    await page.click('#optimize');
    await page.waitForFunction(() => ['done', 'error'].includes(document.body.dataset.state), null,
      { timeout: 3600000 });
    await page.waitForTimeout(3000);
    const message = await page.textContent('#message');
    const r = await page.evaluate(() => ({ ...window.__resp, view: document.getElementById('view-kind').textContent,
      min_sj: Number(document.getElementById('out-min-sj').dataset.value),
      inverted: Number(document.getElementById('out-inverted').dataset.value) }));
    if (!message.startsWith('Done')) throw new Error(`page: ${message}`);
    const at = (state, after = 0) => (r.states.find(([s, t]) => s === state && t >= after) || [null, NaN])[1];
    const t_loaded = at('loaded', r.change_at), t_running = at('running', t_loaded), t_done = at('done', t_running);
    const gaps = (times, from, to, at = null) => {
      const g = [];
      for (let i = 1; i < times.length; i++)
        if (times[i] > from && times[i - 1] < to) {
          g.push(times[i] - times[i - 1]);
          if (at && times[i] - times[i - 1] > RESPONSIVE_MS) at.push([times[i - 1], times[i] - times[i - 1]]);
        }
      return g;
    };
    // Where in the phase (seconds from its start) the long gaps and tasks were.
    const where = (from, list) => list.map(([t, d]) => `${t >= from ? '+' : '−'}${(Math.abs(t - from) / 1000).toFixed(1)} s: ${d.toFixed(0)} ms`);
    const phase = (from, to) => {
      const long_gaps = [];
      const fg = gaps(r.frames, from, to, long_gaps), bg = gaps(r.beats, from, to);
      const in_phase = r.tasks.filter(([t, d]) => t + d > from && t < to);
      const tasks = in_phase.map(([, d]) => d);
      return {
        seconds: (to - from) / 1000, frame_gap_ms: Math.max(0, ...fg), beat_gap_ms: Math.max(0, ...bg),
        frames: fg.length, frame_gaps_over: fg.filter((g) => g > RESPONSIVE_MS).length,
        frame_p99_ms: fg.length ? [...fg].sort((p, q) => p - q)[Math.floor(0.99 * (fg.length - 1))] : 0,
        long_tasks: tasks.length, long_task_max_ms: Math.max(0, ...tasks),
        frame_gaps_at: where(from, long_gaps), long_tasks_at: where(from, in_phase),
        // Late frames with no main-thread task over 50 ms in them: the page was
        // not busy; the frame came late for other reasons (a shared CPU).
        gaps_without_task: long_gaps.filter(([t, d]) => !in_phase.some(([u, e]) => u < t + d && u + e > t)).length,
      };
    };
    return {
      hexes_message: loaded_message, message, view: r.view, min_sj: r.min_sj, inverted: r.inverted, problems,
      first_quality_s: (r.q_shown - r.change_at) / 1000,
      loaded_s: (t_loaded - r.change_at) / 1000,
      idle: phase(idle_from, idle_to),
      load: phase(r.change_at, t_loaded + 2000),
      // The worker's last progress message ends the optimization proper; the
      // result (quality, positions, file) arrives after it.
      optimize: phase(t_running, r.last_progress),
      result: phase(r.last_progress, t_done + 3000),
      date: new Date().toISOString().slice(0, 16).replace('T', ' ') + ' UTC',
      commit: page_commit, load_before, load_after: loadavg()[0],
      web: a.web.startsWith(repo + '/') ? a.web.slice(repo.length + 1) : a.web,
    };
  } finally {
    await context.close();
    server.close();
  }
}

// ------------------------------------------------------------------ report

const f2 = (x) => x.toFixed(2), f4 = (x) => x.toFixed(4);
// Over rounds, the fastest: contention from other jobs only ever adds time.
const best = (xs) => Math.min(...xs);

const a_web_label = (r) => r.web || 'build/web';

function git(args) {
  return spawnSync('git', ['-C', repo, ...args], { encoding: 'utf8' }).stdout.trim();
}

function markdown(res) {
  const L = [];
  const repeat = res.repeat || res.meshes[0].native.length;
  const opts = Object.keys(res.options).length ? `options \`${JSON.stringify(res.options)}\` (the same on all three)`
    : 'default options (the core\'s defaults, the same on all three)';
  const command = res.command || `node bench/wasm_bench.mjs${repeat > 1 ? ` --repeat ${repeat}` : ''} --update-docs`;
  L.push(`\`${command}\` (after \`cmake --build build --target hexframe\` and ` +
    '`scripts/build_web.sh`, which also builds `build/wasm`; other build dirs with `--native`, `--wasm`, `--web`) ' +
    'makes all-hex Gmsh subdivision meshes of the flange of `bench/make_scale_meshes.py` (binary MSH 4.1) and, ' +
    'mesh by mesh, optimizes each with the native CLI (`--threads 1`), with the wasm module in Node, and with ' +
    'the same wasm code in a module Web Worker of a page in headless Chromium (served on 127.0.0.1), in this ' +
    `order, with ${opts}. Time is the optimizer's own (\`Report.seconds\`: read, topology and write excluded); ` +
    'load = read + topology + quality (native: `hexframe quality` end to end, process start included). ' +
    'Each wasm instance is fresh and warmed up on a small grid first.');
  L.push('');
  L.push(`Run ${res.date} at commit ${res.commit} (native and wasm built from that one tree), ` +
    `Node ${process.version}, Chromium ${res.chromium || 'not run'}, 2 cores shared with other jobs, ` +
    `load average ${res.load_before.toFixed(1)} before, ${res.load_after.toFixed(1)} after` +
    (repeat > 1 ? `; ${repeat} rounds, each time the fastest of its ${repeat} runs ` +
      '(contention only adds time; the quality columns are from the first round).' : '.'));
  L.push('');
  L.push('| hexes | native s | wasm Node s | wasm Chromium s | ratio Node | ratio Chromium | load s native / Node / Chromium | ' +
    'min SJ in → out (native / Node / Chromium) | mean SJ out | inverted out | outputs: wasm vs native | peak MB native RSS / wasm heap |');
  L.push('|---:|---:|---:|---:|---:|---:|---|---|---|---|---|---|');
  for (const m of res.meshes) {
    const k = ['native', 'node', 'chromium'].filter((p) => m[p]);
    const sec = (p) => (m[p] ? best(m[p].map((r) => r.report.seconds)) : NaN);
    const first = (p) => m[p] && m[p][0];
    const ratio = (p) => (m[p] ? f2(sec(p) / sec('native')) : '–');
    const wasm_runs = ['node', 'chromium'].filter((p) => m[p]).flatMap((p) => m[p]);
    const wasm_same = wasm_runs.every((r) => r.sha256 === wasm_runs[0].sha256);
    const same_files = wasm_runs.every((r) => r.sha256 === m.native[0].sha256);
    const diff = Math.max(...m.node.map((r) => r.max_diff_native));
    const files = same_files ? 'identical bytes (all three)'
      : `max coordinate Δ ${diff.toExponential(1)} of the diagonal; wasm runs ${wasm_same ? 'byte-identical' : 'DIFFER'}`;
    const peak = `${first('native').peak_mb.toFixed(0)} / ${Math.max(...['node', 'chromium'].filter((p) => m[p])
      .flatMap((p) => m[p].map((r) => r.peak_mb))).toFixed(0)}`;
    L.push(`| ${first('native').report.nhexes} | ${f2(sec('native'))} | ${m.node ? f2(sec('node')) : '–'} | ` +
      `${m.chromium ? f2(sec('chromium')) : '–'} | ${ratio('node')} | ${ratio('chromium')} | ` +
      `${k.map((p) => f2(first(p).load_s)).join(' / ')} | ${f4(first('native').report.input.min_sj)} → ` +
      `${k.map((p) => f4(first(p).report.output.min_sj)).join(' / ')} | ` +
      `${k.map((p) => f4(first(p).report.output.mean_sj)).join(' / ')} | ` +
      `${k.map((p) => first(p).report.output.inverted).join(' / ')} | ${files} | ${peak} |`);
  }
  L.push('');
  for (const m of res.meshes) {
    const n = m.native[0].report;
    const k = ['native', 'node', 'chromium'].filter((p) => m[p]);
    // Sums may round differently (Eigen's SSE on native): 1e-12 is the issue's bound.
    const close = (x, y) => Math.abs(x - y) <= 1e-12;
    const same_in = k.every((p) => close(m[p][0].report.input.min_sj, n.input.min_sj) &&
      close(m[p][0].report.input.mean_sj, n.input.mean_sj) && m[p][0].report.input.inverted === n.input.inverted);
    const stages = (p) => m[p][0].report.stages.map((s) => `${s.name} ${s.iterations} it. ${f2(s.seconds)} s ` +
      `(min SJ ${f4(s.min_sj)})`).join(', ');
    L.push(`- ${n.nhexes} hexes (${basename(m.path)}, load average ${m.load.toFixed(1)} at start): input quality ` +
      `${same_in ? 'the same on all three (to 1e-12)' : 'DIFFERS'} (min SJ ${f4(n.input.min_sj)}, mean ${f4(n.input.mean_sj)}, ` +
      `${n.input.inverted} inverted)${n.kept_input ? '; input kept' : ''}. Stages: ` +
      k.map((p) => `${p}: ${stages(p)}`).join('; '));
  }
  L.push('');
  for (const m of res.meshes) {
    const diff = Math.max(...m.node.map((r) => r.max_diff_native));
    if (!(diff > 1e-12)) continue;
    const ns = m.native[0].report.stages, ws = m.node[0].report.stages;
    const i = ns.findIndex((s, j) => !ws[j] || s.iterations !== ws[j].iterations ||
      Math.abs(s.min_sj - ws[j].min_sj) > 1e-9);
    L.push(`- ${m.native[0].report.nhexes} hexes: the outputs differ beyond rounding (${diff.toExponential(1)} of the ` +
      'diagonal). ' + (i < 0 ? 'Every stage has the same iterations and min SJ.'
      : `The first stage whose result differs (iterations, or min SJ by more than 1e-9) is ${ns[i].name}: ` +
        `native ${ns[i].iterations} it., min SJ ${ns[i].min_sj.toPrecision(10)}; wasm ` +
        `${ws[i] ? ws[i].iterations : '–'} it., min SJ ${ws[i] ? ws[i].min_sj.toPrecision(10) : '–'}. ` +
        'The later stages start from those different positions.'));
  }
  if (repeat > 1) {
    let spread = 0;
    for (const m of res.meshes)
      for (const p of ['native', 'node', 'chromium']) {
        if (!m[p]) continue;
        const t = m[p].map((r) => r.report.seconds);
        spread = Math.max(spread, Math.max(...t) / Math.min(...t) - 1);
      }
    L.push(`- The same run differed by up to ${(100 * spread).toFixed(0)}% between rounds (load from other jobs), ` +
      'so ratios are good to about that.');
  }
  L.push('');
  L.push('"outputs": the SHA-256 of the MSH the CLI writes against the bytes the wasm `save` returns (Node and ' +
    'Chromium, every round); when they differ, the largest coordinate difference between the Node and native ' +
    'outputs over the bounding-box diagonal. ' +
    'wasm heap = the module\'s linear memory after the run (it only grows; `ALLOW_MEMORY_GROWTH`, ' +
    '64 MB initial, 4 GB maximum).');
  if (res.responsive) {
    const r = res.responsive;
    L.push('');
    const when = r.commit ? ` (run ${r.date} at commit ${r.commit}, the site in ${a_web_label(r)}; load average ` +
      `${r.load_before.toFixed(1)} before, ${r.load_after.toFixed(1)} after)` : r.date ? ` (run ${r.date}, same build)` : '';
    L.push(`Responsiveness${when}, the real page (\`build/web\`, module Web Worker) in headless Chromium on ` +
      `${res.meshes[res.meshes.length - 1].native[0].report.nhexes} hexes, its default options: a ` +
      'requestAnimationFrame loop and a 10 ms setInterval heartbeat on the main thread record the longest gap.');
    L.push('');
    L.push(`| phase | seconds | longest frame gap ms | longest heartbeat gap ms | frames | frame gaps > ${RESPONSIVE_MS} ms | ` +
      '99th pct. frame gap ms | long tasks (longest ms) |');
    L.push('|---|---:|---:|---:|---:|---:|---:|---|');
    for (const [name, p] of [['idle page, before the file (baseline)', r.idle],
      ['load: #file change → loaded, + 2 s', r.load], ['optimize: running → last progress message', r.optimize],
      ['result: last progress → done, + 3 s', r.result]])
      L.push(`| ${name} | ${f2(p.seconds)} | ${p.frame_gap_ms.toFixed(0)} | ${p.beat_gap_ms.toFixed(0)} | ${p.frames} | ` +
        `${p.frame_gaps_over} | ${p.frame_p99_ms.toFixed(0)} | ${p.long_tasks} (${p.long_task_max_ms.toFixed(0)}) |`);
    L.push('');
    for (const [name, p] of [['load', r.load], ['optimize', r.optimize], ['result', r.result]])
      if (p.long_tasks_at.length || p.frame_gaps_at.length)
        L.push(`- ${name}: long tasks at ${p.long_tasks_at.join(', ') || 'none'}; frame gaps over ` +
          `${RESPONSIVE_MS} ms at ${p.frame_gaps_at.join(', ') || 'none'} (from the phase's start)`);
    const q_at = r.first_quality_s * 1000;
    const after_q = r.load.long_tasks_at ? r.load.long_tasks_at.filter((x) => {
      const t = Number(x.replace('−', '-').split(' s')[0]) * 1000;
      return t >= q_at;
    }).length : 0;
    L.push(`- load: ${after_q} of the ${r.load.long_tasks} long tasks start after the quality is on screen ` +
      '(the page builds its 3D view then)');
    L.push('');
    L.push(`Time from choosing the file to its quality on screen: ${f2(r.first_quality_s)} s ` +
      `(state \`loaded\` after ${f2(r.loaded_s)} s). The page said: "${r.message}"`);
  }
  L.push('');
  L.push('Targets:');
  for (const m of res.meshes) {
    const nat = best(m.native.map((r) => r.report.seconds));
    for (const p of ['node', 'chromium']) {
      if (!m[p]) continue;
      const ratio = best(m[p].map((r) => r.report.seconds)) / nat;
      L.push(`- wasm (${p === 'node' ? 'Node' : 'Chromium'}) at most ${TARGET_RATIO}x native, ` +
        `${m.native[0].report.nhexes} hexes: ${ratio <= TARGET_RATIO ? 'met' : 'NOT met'} (${f2(ratio)}x)`);
    }
  }
  if (res.responsive) {
    const r = res.responsive;
    const gap = (p) => Math.max(p.frame_gap_ms, p.beat_gap_ms);
    const tasks = (p) => `${p.long_tasks} main-thread task${p.long_tasks === 1 ? '' : 's'} over 50 ms, ` +
      `longest ${p.long_task_max_ms.toFixed(0)} ms`;
    L.push(`- no main-thread task over ${RESPONSIVE_MS} ms while optimizing (the page's own blocking): ` +
      `${r.optimize.long_task_max_ms <= RESPONSIVE_MS ? 'met' : 'NOT met'} (${tasks(r.optimize)})`);
    L.push(`- responsive while optimizing (no main-thread gap over ${RESPONSIVE_MS} ms): ` +
      `${gap(r.optimize) <= RESPONSIVE_MS ? 'met' : 'NOT met'} (longest gap ${gap(r.optimize).toFixed(0)} ms, ` +
      `${r.optimize.frame_gaps_over} frame gaps over ${RESPONSIVE_MS} ms in ${r.optimize.frames}, ` +
      `${r.optimize.gaps_without_task} of them with no main-thread task over 50 ms; ${tasks(r.optimize)}; ` +
      `idle baseline: longest gap ${gap(r.idle).toFixed(0)} ms)`);
    L.push(`- responsive while loading and showing the mesh and the result (same bound): ` +
      `${Math.max(gap(r.load), gap(r.result)) <= RESPONSIVE_MS ? 'met' : 'NOT met'} ` +
      `(longest gap ${gap(r.load).toFixed(0)} ms loading, ${tasks(r.load)}; ${gap(r.result).toFixed(0)} ms ` +
      `showing the result, ${tasks(r.result)})`);
  } else {
    L.push('- responsiveness on the page: not measured in this run');
  }
  const big = res.meshes[res.meshes.length - 1];
  const heap = Math.max(...['node', 'chromium'].filter((p) => big[p]).flatMap((p) => big[p].map((r) => r.peak_mb)));
  L.push(`- wasm memory growth at ${big.native[0].report.nhexes} hexes: works in Node and Chromium, peak linear ` +
    `memory ${heap.toFixed(0)} MB (${heap < 2048 ? 'under the 2 GB' : 'over 2 GB, under the 4 GB'} limit)`);
  return L.join('\n');
}

function update_docs(file, text) {
  const doc = readFileSync(file, 'utf8');
  const begin = '<!-- wasm:begin -->', end = '<!-- wasm:end -->';
  const i = doc.indexOf(begin), j = doc.indexOf(end);
  if (i < 0 || j < i) throw new Error(`${file}: no ${begin} ... ${end} markers`);
  writeFileSync(file, `${doc.slice(0, i + begin.length)}\n${text}\n${doc.slice(j)}`);
}

// ------------------------------------------------------------------ main

const a = parse_args(process.argv.slice(2));
if (a.responsive_into) {
  // Only the page's responsiveness, into an earlier run's raw figures.
  const res = JSON.parse(readFileSync(a.responsive_into, 'utf8'));
  const work = mkdtempSync(join(tmpdir(), 'hexframe-wasm-bench-'));
  res.responsive = await responsiveness(a, await load_playwright(), res.meshes[res.meshes.length - 1].path, work);
  rmSync(work, { recursive: true, force: true });
  writeFileSync(a.responsive_into, JSON.stringify(res, null, 1));
  a.render = a.responsive_into;
}
if (a.render) {
  // Only the text, from the raw figures of an earlier run.
  const text = markdown(JSON.parse(readFileSync(a.render, 'utf8')));
  console.log(text);
  if (a.update_docs) update_docs(a.docs, text);
  process.exit(0);
}
if (!existsSync(a.cli)) throw new Error(`${a.cli} is missing: build the native CLI (target hexframe)`);
if (!existsSync(join(a.wasm, 'bin/hexframe.wasm'))) throw new Error(`${a.wasm}/bin/hexframe.wasm is missing: run scripts/build_wasm.sh`);
make_meshes(a.sizes);
if (a.meshes_only) process.exit(0);
const work = mkdtempSync(join(tmpdir(), 'hexframe-wasm-bench-'));
const node_run = await node_module(a);
const chromium = a.browser ? await load_playwright() : null;
const browser_run = chromium ? await browser_runner(a, chromium, a.sizes, work) : null;
const dirty = git(['status', '--porcelain', '--', 'core', 'wasm', 'web']) !== '';
const res = {
  date: new Date().toISOString().slice(0, 16).replace('T', ' ') + ' UTC',
  commit: git(['rev-parse', '--short', 'HEAD']) + (dirty ? ' + uncommitted changes' : ''),
  chromium: browser_run ? browser_run.version : null,
  load_before: loadavg()[0],
  options: a.options,
  repeat: a.repeat,
  command: ['node bench/wasm_bench.mjs', ...process.argv.slice(2).filter((x, i, all) =>
    x !== '--docs' && all[i - 1] !== '--docs')].join(' '),
  meshes: a.sizes.map((s) => ({ path: s.path, label: s.label, native: [], node: [], chromium: browser_run ? [] : null })),
};
try {
  for (let round = 0; round < a.repeat; round++) {
    for (const m of res.meshes) {
      if (round === 0) m.load = loadavg()[0];
      m.native.push(run_native(a, m.path, work));
      console.error(`${basename(m.path)}: native ${f2(m.native.at(-1).report.seconds)} s`);
      m.node.push(await node_run(m.path, join(work, 'native_out.msh')));
      console.error(`${basename(m.path)}: node ${f2(m.node.at(-1).report.seconds)} s`);
      if (browser_run) {
        m.chromium.push(await browser_run(m.path));
        console.error(`${basename(m.path)}: chromium ${f2(m.chromium.at(-1).report.seconds)} s`);
      }
    }
  }
} finally {
  if (browser_run) await browser_run.close();
}
if (a.responsive) {
  res.responsive = await responsiveness(a, chromium, res.meshes[res.meshes.length - 1].path, work);
  console.error(`responsiveness: ${JSON.stringify(res.responsive)}`);
}
res.load_after = loadavg()[0];
writeFileSync(join(repo, 'bench/work/wasm_bench.json'), JSON.stringify(res, null, 1));
const text = markdown(res);
console.log(text);
if (a.update_docs) update_docs(a.docs, text);
rmSync(work, { recursive: true, force: true });
