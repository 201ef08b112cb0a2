// The page's controller: file intake, the worker that runs the wasm module,
// the quality tables and histograms, the 3D view and the download.
//
// State (document.body.dataset.state): idle (no mesh, or reading one),
// loaded (a mesh is ready to optimize), running (the worker is optimizing),
// done (optimized; #download holds the result), error (the last action
// failed; the message says why). Bad files, oversized files, worker crashes
// and wasm failures all end in `error` with a readable #message.
// Cancel terminates the worker (instant whatever the stage) and reloads the
// input in a fresh one; when the page is cross-origin isolated it instead
// raises a SharedArrayBuffer flag that the progress callback checks.
// The page makes no network request beyond its own files.
import { css_color } from './colors.js';
import { draw_histogram } from './histogram.js';

const MAX_BYTES = 200 * 1024 * 1024;
const FORMATS = ['.msh', '.mesh', '.vtk', '.vtu', '.inp'];
const $ = (id) => document.getElementById(id);

const page = {
  worker: null,
  worker_ready: false,
  cancel_flag: null,
  input: null,        // {name, file: File}: the worker reads it (again after a cancel)
  loaded: null,       // {info, quality, geometry}
  result: null,       // {report, quality, positions}
  view: null,
  view_failed: false,
  download_url: null,
  silent_reload: false,
  form_built: false,  // the options form, built once from the first worker's registry
};

function set_state(state) {
  document.body.dataset.state = state;
  const running = state === 'running';
  $('optimize').disabled = running || !page.loaded || !page.worker_ready;
  $('cancel').hidden = !running;
  $('progress').hidden = !running;
  $('file').disabled = running;
}

function say(text, kind = '') {
  const m = $('message');
  m.textContent = text;
  m.className = kind;
}

function fail(text) {
  say(text, 'error');
  set_state('error');
}

function fmt_sj(x) {
  return Number.isFinite(x) ? x.toFixed(4) : '–';
}

function fmt_bytes(n) {
  return n >= 1 << 20 ? `${(n / (1 << 20)).toFixed(1)} MB` : `${Math.max(1, Math.round(n / 1024))} kB`;
}

// ---------------------------------------------------------------- worker

function start_worker() {
  page.worker_ready = false;
  const worker = new Worker(new URL('./worker.js', import.meta.url), { type: 'module' });
  worker.onmessage = (e) => on_worker_message(e.data);
  worker.onerror = (e) => {
    e.preventDefault();
    on_worker_crash(e.message || 'the worker stopped');
  };
  worker.onmessageerror = () => on_worker_crash('a message from the worker could not be read');
  if (self.crossOriginIsolated && typeof SharedArrayBuffer === 'function') {
    page.cancel_flag = new Int32Array(new SharedArrayBuffer(4));
    worker.postMessage({ type: 'cancel_flag', flag: page.cancel_flag.buffer });
  } else {
    page.cancel_flag = null;
  }
  page.worker = worker;
}

function restart_worker_with_input() {
  if (page.worker) page.worker.terminate();
  start_worker();
  if (page.input) {
    page.silent_reload = true;
    post_load();
  }
}

function on_worker_crash(why) {
  const was_running = document.body.dataset.state === 'running';
  if (page.silent_reload) {
    // The reload itself crashed: do not loop; the user must pick a file again.
    page.input = null;
    page.loaded = null;
    page.silent_reload = false;
  }
  restart_worker_with_input();
  fail(`The optimizer stopped unexpectedly (${why}).` +
    (was_running ? ' The input mesh is unchanged; you can try again with other options.' : ''));
}

function post_load() {
  // The File goes by reference; the worker reads it, so that the page never
  // copies a large file (that alone blocked the page for 0.1 s at 22 MB).
  page.worker.postMessage({ type: 'load', name: page.input.name, file: page.input.file });
}

function on_worker_message(msg) {
  switch (msg.type) {
    case 'ready':
      page.worker_ready = true;
      if (!page.form_built) build_options_form(msg.options);
      $('version').textContent = `version ${msg.version}`;
      set_state(document.body.dataset.state);
      break;
    case 'loaded':
      on_loaded(msg);
      break;
    case 'progress':
      on_progress(msg);
      break;
    case 'optimized':
      on_optimized(msg);
      break;
    case 'error':
      if (msg.fatal) {
        on_worker_crash(msg.message);
      } else if (msg.during === 'load') {
        page.loaded = null;
        page.silent_reload = false;
        fail(`Could not read ${page.input ? page.input.name : 'the file'}: ${msg.message}`);
      } else {
        fail(`Optimization failed: ${msg.message}`);
      }
      break;
    default:
      break;
  }
}

// ---------------------------------------------------------------- input

async function take_file(file) {
  if (!file) return;
  if (document.body.dataset.state === 'running') return;
  clear_result();
  page.loaded = null;
  page.input = null;
  $('file-name').textContent = `${file.name} (${fmt_bytes(file.size)})`;
  const lower = file.name.toLowerCase();
  if (!FORMATS.some((ext) => lower.endsWith(ext))) {
    fail(`${file.name}: unknown mesh format. Use a .msh (Gmsh), .mesh (MEDIT), .vtk (legacy VTK), .vtu (VTK XML) or .inp (Abaqus) file.`);
    return;
  }
  if (file.size > MAX_BYTES) {
    fail(`${file.name} is ${fmt_bytes(file.size)}; this page takes files up to ${fmt_bytes(MAX_BYTES)}. ` +
      'Use the command-line tool (hexframe optimize) for larger meshes.');
    return;
  }
  if (file.size === 0) {
    fail(`${file.name} is empty.`);
    return;
  }
  set_state('idle');
  say(`Reading ${file.name}…`);
  page.input = { name: file.name, file };
  page.silent_reload = false;
  post_load();
}

function on_loaded(msg) {
  page.loaded = msg;
  if (page.silent_reload) {
    // A reload after a cancel or crash: the page already shows this mesh.
    page.silent_reload = false;
    set_state(document.body.dataset.state);
    return;
  }
  const { info, quality } = msg;
  show_quality('in', quality);
  draw_histograms();
  $('report').textContent = '';
  say(`${page.input.name}: ${info.nhexes.toLocaleString()} hexes, ${info.nverts.toLocaleString()} vertices, ` +
    `${info.nboundary.toLocaleString()} boundary quads (${info.format}).`, 'ok');
  set_state('loaded');
  show_view(msg.geometry, quality);
}

function show_quality(col, q) {
  const set = (id, text, value) => {
    const el = $(`${col}-${id}`);
    el.textContent = text;
    if (value !== undefined) el.dataset.value = String(value);
  };
  if (!q) {
    for (const id of ['nhexes', 'nverts', 'min-sj', 'mean-sj', 'inverted', 'below-0-2', 'below-0-5']) {
      set(id, '–');
      delete $(`${col}-${id}`).dataset.value;
    }
    return;
  }
  set('nhexes', q.nhexes.toLocaleString(), q.nhexes);
  set('nverts', q.nverts.toLocaleString(), q.nverts);
  set('min-sj', fmt_sj(q.min_sj), q.min_sj);
  set('mean-sj', fmt_sj(q.mean_sj), q.mean_sj);
  set('inverted', q.inverted.toLocaleString(), q.inverted);
  set('below-0-2', q.below_0_2.toLocaleString(), q.below_0_2);
  set('below-0-5', q.below_0_5.toLocaleString(), q.below_0_5);
  $(`${col}-min-sj`).style.color = q.min_sj <= 0 ? '#a11' : '';
}

function draw_histograms() {
  const before = page.loaded && page.loaded.quality;
  const after = page.result && page.result.quality;
  const max_count = Math.max(1, ...(before ? before.histogram : []), ...(after ? after.histogram : []));
  draw_histogram($('hist-before'), before ? before.histogram : new Array(20).fill(0),
    { title: 'input', max_count, min_sj: before ? before.min_sj : NaN });
  draw_histogram($('hist-after'), after ? after.histogram : new Array(20).fill(0),
    { title: after ? 'optimized' : 'optimized (not yet)', max_count, min_sj: after ? after.min_sj : NaN });
}

function clear_result() {
  page.result = null;
  show_quality('out', null);
  $('report').textContent = '';
  const a = $('download');
  a.removeAttribute('href');
  a.removeAttribute('download');
  a.setAttribute('aria-disabled', 'true');
  if (page.download_url) URL.revokeObjectURL(page.download_url);
  page.download_url = null;
  draw_histograms();
}

// ---------------------------------------------------------------- options

// The form lists the option registry (hexframe.options(), the same list as
// `hexframe optimize --help`): basic options in view, the rest under "More
// options". Field names are the registry's keywords, initial values its
// defaults; the core checks ranges and its message is shown as it is.
// threads is left out: this build runs on one thread.
function build_options_form(options) {
  const form = $('options');
  form.textContent = '';
  const more = document.createElement('details');
  const summary = document.createElement('summary');
  summary.textContent = 'More options';
  more.append(summary);
  for (const o of options) {
    if (o.keyword === 'threads') continue;
    const label = document.createElement('label');
    label.title = option_title(o);
    label.append(o.name);
    let field;
    if (o.type === 'choice' || o.type === 'bool') {
      field = document.createElement('select');
      for (const c of o.type === 'choice' ? o.choices : ['true', 'false']) {
        const opt = document.createElement('option');
        opt.value = opt.textContent = c;
        field.append(opt);
      }
      field.value = String(o.default);
    } else {
      field = document.createElement('input');
      field.type = 'number';
      field.step = o.type === 'integer' ? '1' : 'any';
      if (o.min !== null && !o.min_open) field.min = String(o.min);
      if (o.max !== null && !o.max_open) field.max = String(o.max);
      field.value = String(o.default);
    }
    field.name = o.keyword;
    field.dataset.type = o.type;
    label.append(field);
    (o.basic ? form : more).append(label);
  }
  form.append(more);
  page.form_built = true;
}

function option_title(o) {
  let range = '';
  if (o.type === 'number' || o.type === 'integer') {
    range = `; range ${o.min_open ? '(' : '['}${o.min === null ? '-inf' : o.min}, ` +
      `${o.max === null ? 'inf' : o.max}${o.max_open || o.max === null ? ')' : ']'}`;
  }
  return `${o.help} (default ${o.default}${range})`;
}

function read_options() {
  const form = $('options');
  const options = {};
  for (const el of form.querySelectorAll('input, select')) {
    if (el.tagName === 'SELECT') {
      options[el.name] = el.dataset.type === 'bool' ? el.value === 'true' : el.value;
      continue;
    }
    const x = Number(el.value);
    if (el.value.trim() === '' || !Number.isFinite(x)) throw new Error(`${el.name} must be a number`);
    options[el.name] = x;
  }
  return options;
}

// ---------------------------------------------------------------- optimize

function start_optimize() {
  if (!page.loaded || document.body.dataset.state === 'running') return;
  let options;
  try {
    options = read_options();
  } catch (e) {
    fail(`Options: ${e.message}.`);
    return;
  }
  clear_result();
  $('progress-bar').value = 0;
  $('progress-bar').removeAttribute('value');
  $('progress-text').textContent = 'starting…';
  say(`Optimizing ${page.input.name}…`);
  set_state('running');
  if (page.cancel_flag) Atomics.store(page.cancel_flag, 0, 0);
  page.worker.postMessage({ type: 'optimize', options });
}

function on_progress(p) {
  const bar = $('progress-bar');
  bar.value = p.max_iter > 0 ? Math.min(1, p.iteration / p.max_iter) : 0;
  $('progress-text').textContent = `stage ${p.stage}: iteration ${p.iteration} of ${p.max_iter} · ` +
    `min SJ ${fmt_sj(p.min_sj)} · inverted ${p.inverted} · ${p.seconds.toFixed(1)} s`;
  $('progress-text').dataset.stage = p.stage;
}

function cancel() {
  if (document.body.dataset.state !== 'running') return;
  if (page.cancel_flag) {
    Atomics.store(page.cancel_flag, 0, 1);
    $('progress-text').textContent = 'cancelling…';
    page.cancelling = true;
    return;
  }
  restart_worker_with_input();
  say('Cancelled. The input mesh is unchanged.');
  set_state('loaded');
}

function output_name(name) {
  const dot = name.lastIndexOf('.');
  return dot > 0 ? `${name.slice(0, dot)}_optimized${name.slice(dot)}` : `${name}_optimized`;
}

function on_optimized(msg) {
  const { report } = msg;
  if (page.cancelling) {
    page.cancelling = false;
    say('Cancelled. The input mesh is unchanged.');
    set_state('loaded');
    return;
  }
  page.result = msg;
  show_quality('out', msg.quality);
  draw_histograms();
  show_report(report);
  if (msg.blob) {
    const a = $('download');
    page.download_url = URL.createObjectURL(msg.blob);
    a.href = page.download_url;
    a.download = output_name(page.input.name);
    a.textContent = `Download ${a.download}`;
    a.setAttribute('aria-disabled', 'false');
  }
  if (page.view) page.view.update(msg.positions, msg.quality.sj, msg.quality.worst);
  const q = msg.quality;
  let text = `Done in ${report.wall_seconds.toFixed(2)} s: min SJ ${fmt_sj(report.input.min_sj)} → ` +
    `${fmt_sj(q.min_sj)}, mean ${fmt_sj(report.input.mean_sj)} → ${fmt_sj(q.mean_sj)}, inverted ` +
    `${report.input.inverted} → ${q.inverted}.`;
  if (report.kept_input) text += ' The optimizer could not improve this mesh, so the input is kept.';
  if (report.cancelled) text += ' Stopped at the time limit.';
  if (msg.save_error) {
    fail(`${text} But the result could not be written: ${msg.save_error}`);
    return;
  }
  say(text, q.inverted > 0 ? 'error' : 'ok');
  set_state('done');
}

function show_report(report) {
  const box = $('report');
  box.textContent = report.message || '';
  const table = document.createElement('table');
  table.innerHTML = '<thead><tr><th>stage</th><th>iterations</th><th>seconds</th><th>min SJ</th>' +
    '<th>mean SJ</th><th>inverted</th><th>boundary dev.</th><th>note</th></tr></thead>';
  const body = document.createElement('tbody');
  for (const s of report.stages) {
    const tr = document.createElement('tr');
    const cells = [s.name, s.iterations, s.seconds.toFixed(2), fmt_sj(s.quality.min_sj),
      fmt_sj(s.quality.mean_sj), s.quality.inverted, s.boundary_deviation.toExponential(2), s.note];
    for (const c of cells) {
      const td = document.createElement(tr.children.length ? 'td' : 'th');
      td.textContent = String(c);
      tr.appendChild(td);
    }
    body.appendChild(tr);
  }
  table.appendChild(body);
  box.appendChild(table);
}

// ---------------------------------------------------------------- view

// Above this many boundary quads the WebGL view draws without multisampling:
// the quads are a few pixels wide, and a software GL (SwiftShader) spends about
// half its frame time on it, CPU that the page then lacks.
const ANTIALIAS_MAX_QUADS = 20000;

async function make_view(nquads) {
  const container = $('view');
  const probe = document.createElement('canvas');
  const has_webgl = !!(probe.getContext('webgl2') || probe.getContext('webgl'));
  if (has_webgl) {
    let view = null;
    try {
      const { ThreeView } = await import('./view_three.js');
      view = new ThreeView(container, { antialias: nquads <= ANTIALIAS_MAX_QUADS });
      await view.ready;
      return view;
    } catch (e) {
      if (view) view.dispose();
      console.warn('WebGL view unavailable, using the 2D view:', e);
      container.textContent = '';
    }
  }
  const { View2D } = await import('./view_2d.js');
  const view = new View2D(container);
  await view.ready;
  return view;
}

async function show_view(geometry, quality) {
  try {
    if (!page.view && !page.view_failed) {
      page.view = await make_view(geometry.boundary.length / 4);
      $('view-kind').textContent = page.view.kind === 'webgl' ? '(WebGL)' : '(2D view: WebGL is not available)';
      page.view.set_transparent($('transparent').checked);
    }
    if (page.view) page.view.set_mesh(geometry, quality.sj, quality.worst);
  } catch (e) {
    page.view_failed = true;
    $('view-kind').textContent = `(no view: ${e.message || e})`;
  }
}

function draw_legend() {
  const legend = $('legend');
  legend.textContent = 'SJ:';
  for (const [sj, label] of [[-0.5, '≤ 0'], [0.1, '0.1'], [0.3, '0.3'], [0.5, '0.5'], [0.7, '0.7'], [0.9, '0.9'], [1, '1']]) {
    const i = document.createElement('i');
    i.style.background = css_color(sj);
    legend.appendChild(i);
    legend.appendChild(document.createTextNode(label));
  }
}

// ---------------------------------------------------------------- wiring

function wire() {
  $('file').addEventListener('change', (e) => {
    take_file(e.target.files[0]);
    e.target.value = '';  // choosing the same file again fires 'change' again
  });
  const drop = $('drop');
  drop.addEventListener('dragover', (e) => { e.preventDefault(); drop.classList.add('over'); });
  drop.addEventListener('dragleave', () => drop.classList.remove('over'));
  drop.addEventListener('drop', (e) => {
    e.preventDefault();
    drop.classList.remove('over');
    take_file(e.dataTransfer.files[0]);
  });
  // A file dropped anywhere else must not make the browser navigate away.
  window.addEventListener('dragover', (e) => e.preventDefault());
  window.addEventListener('drop', (e) => e.preventDefault());
  $('optimize').addEventListener('click', start_optimize);
  $('cancel').addEventListener('click', cancel);
  $('transparent').addEventListener('change', (e) => page.view && page.view.set_transparent(e.target.checked));
  window.addEventListener('resize', draw_histograms);
  draw_legend();
  draw_histograms();
  start_worker();
  set_state('idle');
}

wire();
