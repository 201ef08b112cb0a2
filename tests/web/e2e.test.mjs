// End-to-end test of the hexframe page in Debian's Chromium (playwright-core,
// never a browser download): serves build/web/ on 127.0.0.1 with a tiny Node
// static server, uploads a Gmsh-made subdivision hex mesh of a small CAD part
// (made here with the gmsh CLI), optimizes, downloads, and checks the
// downloaded file independently (tests/web/mesh_check.mjs: own MSH 4.1 parser
// and own Verdict SJ): it parses, has the same connectivity, no inverted hex,
// and its min SJ is the one the page shows. Also: a bad file gives a readable
// message and the error state; the page asks for nothing but its own files;
// the 2D fallback draws when WebGL is off; a drag orbits the 3D view. Screenshots go to
// tests/web/artifacts/ (gitignored).
//
// Needs: scripts/build_web.sh run first, /usr/bin/chromium, gmsh, and
// `npm ci` in tests/web. Run: cd tests/web && node --test
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { createServer } from 'node:http';
import { execFileSync } from 'node:child_process';
import { existsSync, mkdirSync, mkdtempSync, readFileSync, rmSync, statSync, truncateSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { dirname, extname, join, normalize, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';
import { parse_msh41, quality } from './mesh_check.mjs';

const here = dirname(fileURLToPath(import.meta.url));
const site = resolve(here, '../../build/web');
const artifacts = join(here, 'artifacts');
const CHROMIUM = '/usr/bin/chromium';
const LAUNCH_ARGS = ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
  '--disable-background-networking', '--disable-component-update', '--disable-sync'];

const TYPES = {
  '.html': 'text/html; charset=utf-8', '.js': 'text/javascript', '.mjs': 'text/javascript',
  '.wasm': 'application/wasm', '.css': 'text/css', '.json': 'application/json', '.png': 'image/png',
};

let server, origin, work, part_msh, fine_msh;
const served = [];

// isolated: send COOP/COEP so the page is cross-origin isolated and cancels
// through a SharedArrayBuffer flag instead of terminating the worker.
function serve(root, isolated = false) {
  const extra = isolated
    ? { 'Cross-Origin-Opener-Policy': 'same-origin', 'Cross-Origin-Embedder-Policy': 'require-corp' }
    : {};
  return new Promise((ok) => {
    const s = createServer((req, res) => {
      const url = new URL(req.url, 'http://x');
      served.push(url.pathname);
      let path = normalize(join(root, decodeURIComponent(url.pathname)));
      if (!path.startsWith(root)) {
        res.writeHead(403).end();
        return;
      }
      if (existsSync(path) && statSync(path).isDirectory()) path = join(path, 'index.html');
      if (!existsSync(path)) {
        res.writeHead(404).end('not found');
        return;
      }
      res.writeHead(200, { 'Content-Type': TYPES[extname(path)] || 'application/octet-stream', ...extra });
      res.end(readFileSync(path));
    });
    s.listen(0, '127.0.0.1', () => ok(s));
  });
}

function gmsh_part(dir, size = 0.2, name = 'part') {
  // A plate with a hole, tets split into hexes (Gmsh's subdivision): min SJ
  // about 0.14, no inverted hex, curved and planar boundary with features.
  const geo = join(dir, `${name}.geo`);
  writeFileSync(geo, [
    'SetFactory("OpenCASCADE");',
    'Box(1) = {0, 0, 0, 2, 1, 0.5};',
    'Cylinder(2) = {1, 0.5, -0.1, 0, 0, 0.7, 0.25};',
    'BooleanDifference(3) = {Volume{1}; Delete;}{Volume{2}; Delete;};',
    'Mesh.SubdivisionAlgorithm = 2;',
    `Mesh.MeshSizeMax = ${size};`,
    '',
  ].join('\n'));
  const out = join(dir, `${name}.msh`);
  execFileSync('gmsh', [geo, '-3', '-format', 'msh41', '-o', out], { stdio: 'ignore' });
  return out;
}

async function open_page(context, base = origin) {
  const page = await context.newPage();
  const problems = [];
  const requests = [];
  page.on('pageerror', (e) => problems.push(`page error: ${e.message}`));
  page.on('console', (m) => { if (m.type() === 'error') problems.push(`console: ${m.text()}`); });
  page.on('request', (r) => requests.push(r.url()));
  await page.goto(`${base}/`);
  await page.waitForFunction(() => document.getElementById('version').textContent.length > 0,
    null, { timeout: 30000 });
  return { page, problems, requests };
}

async function launch(extra_args = []) {
  const profile = mkdtempSync(join(work, 'profile-'));
  return chromium.launchPersistentContext(profile, {
    executablePath: CHROMIUM, headless: true, acceptDownloads: true,
    args: [...LAUNCH_ARGS, ...extra_args], viewport: { width: 1280, height: 1300 },
  });
}

// Drags from the middle of the view's canvas by (dx, dy) and waits until its
// renderer has drawn a frame after the ones counted before the drag
// (canvas.dataset.drawn).
async function drag_redraws(page, dx = 100, dy = 0, steps = 4) {
  const frames = await page.evaluate(() => Number(document.querySelector('#view canvas').dataset.drawn));
  const box = await page.locator('#view canvas').boundingBox();
  await page.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
  await page.mouse.down();
  await page.mouse.move(box.x + box.width / 2 + dx, box.y + box.height / 2 + dy, { steps });
  await page.mouse.up();
  await page.waitForFunction((n) => Number(document.querySelector('#view canvas').dataset.drawn) > n, frames);
}

const state = (page) => page.evaluate(() => document.body.dataset.state);
const wait_state = (page, wanted, timeout = 120000) =>
  page.waitForFunction((w) => w.includes(document.body.dataset.state), wanted, { timeout });

before(async () => {
  assert.ok(existsSync(join(site, 'index.html')), `${site} is missing: run scripts/build_web.sh first`);
  work = mkdtempSync(join(tmpdir(), 'hexframe-e2e-'));
  mkdirSync(artifacts, { recursive: true });
  part_msh = gmsh_part(work);
  // Finer (about 20k hexes), so that an optimization lasts long enough to cancel.
  fine_msh = gmsh_part(work, 0.1, 'fine');
  server = await serve(site);
  origin = `http://127.0.0.1:${server.address().port}`;
});

after(() => {
  if (server) server.close();
  if (work) rmSync(work, { recursive: true, force: true });
});

test('upload a Gmsh mesh, optimize, download: the file checks out independently', async () => {
  const context = await launch();
  try {
    const { page, problems, requests } = await open_page(context);
    assert.equal(await state(page), 'idle');

    // Quality at once, equal to an independent computation on the file.
    const input = parse_msh41(readFileSync(part_msh, 'utf8'));
    const q_in = quality(input);
    await page.setInputFiles('#file', part_msh);
    await wait_state(page, ['loaded', 'error'], 60000);
    assert.equal(await state(page), 'loaded', await page.textContent('#message'));
    const shown_in = await page.evaluate(() => ({
      nhexes: Number(document.getElementById('in-nhexes').dataset.value),
      min_sj: Number(document.getElementById('in-min-sj').dataset.value),
      mean_sj: Number(document.getElementById('in-mean-sj').dataset.value),
    }));
    assert.equal(shown_in.nhexes, input.hexes.length);
    assert.ok(Math.abs(shown_in.min_sj - q_in.min_sj) < 1e-12, `${shown_in.min_sj} vs ${q_in.min_sj}`);
    assert.ok(Math.abs(shown_in.mean_sj - q_in.mean_sj) < 1e-12);
    await page.waitForFunction(() => document.getElementById('view-kind').textContent.length > 0);
    assert.match(await page.textContent('#view-kind'), /WebGL/);

    // Optimize: watch the progress line while it runs.
    await page.evaluate(() => {
      window.__progress = [];
      new MutationObserver(() => window.__progress.push(document.getElementById('progress-text').textContent))
        .observe(document.getElementById('progress-text'), { childList: true, characterData: true, subtree: true });
    });
    await page.click('#optimize');
    await wait_state(page, ['done', 'error'], 300000);
    const message = await page.textContent('#message');
    assert.equal(await state(page), 'done', message);
    const progress = await page.evaluate(() => window.__progress);
    assert.ok(progress.some((t) => /stage \w+: iteration \d+ of \d+/.test(t)), `progress seen: ${progress}`);

    const shown = await page.evaluate(() => ({
      min_sj: Number(document.getElementById('out-min-sj').dataset.value),
      min_text: document.getElementById('out-min-sj').textContent,
      inverted: Number(document.getElementById('out-inverted').dataset.value),
    }));

    // Download and check the file with our own parser and SJ.
    const [download] = await Promise.all([page.waitForEvent('download'), page.click('#download')]);
    assert.equal(download.suggestedFilename(), 'part_optimized.msh');
    const saved = join(work, 'downloaded.msh');
    await download.saveAs(saved);
    const output = parse_msh41(readFileSync(saved, 'utf8'));
    assert.deepEqual(output.node_order, input.node_order, 'same node tags in the same order');
    assert.deepEqual(output.hexes, input.hexes, 'same hexes, same tags, same vertices');
    assert.deepEqual([...output.elements], [...input.elements], 'same element blocks');
    const q_out = quality(output);
    assert.equal(q_out.inverted, 0, 'no inverted hex in the downloaded file');
    assert.equal(shown.inverted, 0);
    assert.ok(Math.abs(q_out.min_sj - shown.min_sj) < 1e-9, `file ${q_out.min_sj} vs page ${shown.min_sj}`);
    assert.ok(Math.abs(Number(shown.min_text) - q_out.min_sj) <= 5e-5, `page text ${shown.min_text}`);
    assert.ok(q_out.min_sj >= q_in.min_sj, `never worse: ${q_out.min_sj} >= ${q_in.min_sj}`);
    let moved = 0;
    for (const t of input.node_order)
      if (input.nodes.get(t).some((x, k) => x !== output.nodes.get(t)[k])) moved++;
    console.log(`# e2e: ${input.hexes.length} hexes, min SJ ${q_in.min_sj.toFixed(4)} -> ` +
      `${q_out.min_sj.toFixed(4)}, mean ${q_in.mean_sj.toFixed(4)} -> ${q_out.mean_sj.toFixed(4)}, ` +
      `${moved} vertices moved; page said: ${message}`);

    await page.screenshot({ path: join(artifacts, 'e2e_done.png'), fullPage: true });

    // The 3D view (rendered in its worker) follows the mouse: a drag orbits
    // the camera, and a new, different picture reaches the screen.
    const canvas = page.locator('#view canvas');
    const drawn = () => page.evaluate(() => Number(document.querySelector('#view canvas').dataset.drawn || 0));
    assert.ok(await drawn() >= 1, 'the 3D view drew a frame with the mesh');
    const picture = await canvas.screenshot();
    await drag_redraws(page, 150, 40, 6);
    let changed = false;
    for (let i = 0; i < 20 && !changed; i++) {
      changed = !picture.equals(await canvas.screenshot());
      if (!changed) await page.waitForTimeout(100);
    }
    assert.ok(changed, 'orbiting changed the picture');
    // The see-through switch reaches the worker too.
    const opaque = await canvas.screenshot();
    const frames2 = await drawn();
    await page.check('#transparent');
    await page.waitForFunction((n) => Number(document.querySelector('#view canvas').dataset.drawn) > n, frames2);
    changed = false;
    for (let i = 0; i < 20 && !changed; i++) {
      changed = !opaque.equals(await canvas.screenshot());
      if (!changed) await page.waitForTimeout(100);
    }
    assert.ok(changed, 'see-through changed the picture');
    const foreign = requests.filter((u) => !u.startsWith(origin) && !u.startsWith('blob:') && !u.startsWith('data:'));
    assert.deepEqual(foreign, [], 'no request beyond the page\'s own files');
    assert.deepEqual(problems, []);
  } finally {
    await context.close();
  }
});

test('the options form is the option registry, and a bad value gets the core\'s message', async () => {
  const context = await launch();
  try {
    const { page, problems } = await open_page(context);
    const fields = await page.evaluate(() => Object.fromEntries(
      [...document.querySelectorAll('#options input, #options select')].map((el) => [el.name, el.value])));
    for (const k of ['method', 'boundary', 'feature_angle', 'alpha', 'time_limit', 'min_edge_ratio', 'polish_release'])
      assert.ok(k in fields, `the form has ${k}: ${Object.keys(fields)}`);
    assert.ok(!('threads' in fields), 'no threads field in a one-thread build');
    assert.equal(fields.alpha, '100');
    assert.equal(fields.polish_max_iter, '100', 'defaults are the core\'s');
    await page.setInputFiles('#file', part_msh);
    await wait_state(page, ['loaded', 'error'], 60000);
    await page.fill('#options input[name="alpha"]', '-5');
    await page.click('#optimize');
    await wait_state(page, ['error', 'done'], 60000);
    assert.equal(await page.textContent('#message'),
      'Optimization failed: option --alpha: -5 is out of range [0, inf)');
    assert.deepEqual(problems, []);
  } finally {
    await context.close();
  }
});

test('a malformed file gives a readable message and the error state', async () => {
  const context = await launch();
  try {
    const { page, problems } = await open_page(context);
    const bad = join(work, 'broken.msh');
    writeFileSync(bad, '$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n1 2 1 2\n3 1 0 2\n1\n');
    await page.setInputFiles('#file', bad);
    await wait_state(page, ['error', 'loaded'], 30000);
    assert.equal(await state(page), 'error');
    const message = await page.textContent('#message');
    assert.match(message, /broken\.msh/);
    assert.ok(message.length > 20 && !/^\s*\d+\s*$/.test(message), message);
    assert.ok(await page.isDisabled('#optimize'));

    const other = join(work, 'notes.txt');
    writeFileSync(other, 'hello');
    await page.setInputFiles('#file', other);
    await wait_state(page, ['error'], 10000);
    assert.match(await page.textContent('#message'), /unknown mesh format/);

    // Over the size cap: refused before reading (a sparse file, no disk used).
    const huge = join(work, 'huge.msh');
    writeFileSync(huge, '');
    truncateSync(huge, 201 * 1024 * 1024);
    await page.setInputFiles('#file', huge);
    await wait_state(page, ['error'], 10000);
    assert.match(await page.textContent('#message'), /up to 200\.0 MB/);

    // The page recovers: a good file after a bad one loads.
    await page.setInputFiles('#file', part_msh);
    await wait_state(page, ['loaded'], 60000);
    assert.deepEqual(problems, []);
  } finally {
    await context.close();
  }
});

test('without WebGL the page draws the 2D fallback view', async () => {
  const context = await launch(['--disable-webgl', '--disable-webgl2']);
  try {
    const { page, problems } = await open_page(context);
    await page.setInputFiles('#file', part_msh);
    await wait_state(page, ['loaded'], 60000);
    await page.waitForFunction(() => document.getElementById('view-kind').textContent.length > 0);
    assert.match(await page.textContent('#view-kind'), /2D/);
    // Something was drawn: the canvas (drawn in a worker, so read back from a
    // screenshot) is not a single flat color.
    await page.waitForFunction(() => Number(document.querySelector('#view canvas').dataset.drawn || 0) >= 1);
    await page.waitForTimeout(300);
    const png = await page.locator('#view canvas').screenshot();
    const distinct = await page.evaluate(async (bytes) => {
      const img = await createImageBitmap(new Blob([new Uint8Array(bytes)], { type: 'image/png' }));
      const c = document.createElement('canvas');
      c.width = img.width;
      c.height = img.height;
      const g2 = c.getContext('2d');
      g2.drawImage(img, 0, 0);
      const d = g2.getImageData(0, 0, c.width, c.height).data;
      const seen = new Set();
      for (let i = 0; i < d.length; i += 4 * 97) seen.add((d[i] << 16) | (d[i + 1] << 8) | d[i + 2]);
      return seen.size;
    }, [...png]);
    assert.ok(distinct > 10, `2D view colors: ${distinct}`);
    await page.screenshot({ path: join(artifacts, 'e2e_2d_fallback.png'), fullPage: true });
    // A drag rotates it: the worker draws a new frame.
    await drag_redraws(page);
    assert.deepEqual(problems, []);
  } finally {
    await context.close();
  }
});

test('without OffscreenCanvas both views draw on the page (render_channel.js)', async () => {
  for (const [args, kind] of [[[], /WebGL/], [['--disable-webgl', '--disable-webgl2'], /2D/]]) {
    const context = await launch(args);
    try {
      await context.addInitScript(() => { delete HTMLCanvasElement.prototype.transferControlToOffscreen; });
      const { page, problems } = await open_page(context);
      assert.equal(await page.evaluate(() => typeof HTMLCanvasElement.prototype.transferControlToOffscreen),
        'undefined');
      await page.setInputFiles('#file', part_msh);
      await wait_state(page, ['loaded'], 60000);
      await page.waitForFunction(() => document.getElementById('view-kind').textContent.length > 0);
      assert.match(await page.textContent('#view-kind'), kind);
      await page.waitForFunction(() => Number(document.querySelector('#view canvas').dataset.drawn || 0) >= 1,
        null, { timeout: 30000 });
      // A drag draws a new frame there too.
      await drag_redraws(page);
      assert.deepEqual(problems, []);
    } finally {
      await context.close();
    }
  }
});

async function cancel_test(base) {
  const context = await launch();
  try {
    const { page, problems } = await open_page(context, base);
    await page.setInputFiles('#file', fine_msh);
    await wait_state(page, ['loaded'], 60000);
    const min_before = await page.evaluate(() => document.getElementById('in-min-sj').dataset.value);
    await page.click('#optimize');
    await wait_state(page, ['running'], 10000);
    await page.waitForFunction(() => /stage/.test(document.getElementById('progress-text').textContent),
      null, { timeout: 60000 });
    assert.ok(await page.isVisible('#cancel'));
    await page.click('#cancel');
    await wait_state(page, ['loaded'], 60000);
    assert.match(await page.textContent('#message'), /Cancelled/);
    assert.equal(await page.getAttribute('#download', 'aria-disabled'), 'true');
    assert.equal(await page.evaluate(() => document.getElementById('in-min-sj').dataset.value), min_before);
    // The worker (new or kept) accepts a new run.
    await page.waitForFunction(() => !document.getElementById('optimize').disabled, null, { timeout: 60000 });
    const isolated = await page.evaluate(() => self.crossOriginIsolated);
    assert.deepEqual(problems, []);
    return isolated;
  } finally {
    await context.close();
  }
}

test('cancel stops a running optimization and keeps the input', async () => {
  assert.equal(await cancel_test(origin), false);
});

test('cancel through a SharedArrayBuffer flag when the page is cross-origin isolated', async () => {
  const isolated_server = await serve(site, true);
  try {
    assert.equal(await cancel_test(`http://127.0.0.1:${isolated_server.address().port}`), true);
  } finally {
    isolated_server.close();
  }
});
