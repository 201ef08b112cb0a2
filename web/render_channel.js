// open_render_channel(canvas, {label, init, local}): the page side of a
// view's renderer, shared by ThreeView and View2D. Where the browser can move
// a canvas to a worker (OffscreenCanvas), it does: render_worker.js gets
// `init` plus the canvas and draws there. Elsewhere `local()` loads the same
// scene code on the page and returns a (canvas, reply) => handle(msg)
// function; messages posted before it has loaded are queued.
// Returns {ready, where, post(msg, transfer), dispose()}: ready resolves on
// the renderer's 'ready' and rejects on its first 'error' (a failing worker
// becomes an error naming `label`); every 'drawn' reply bumps
// canvas.dataset.drawn (the e2e test waits on it). transfer_buffers(...)
// lists the ArrayBuffers of typed arrays for postMessage's transfer list.
export const transfer_buffers = (...arrays) =>
  arrays.filter((a) => a && a.buffer instanceof ArrayBuffer).map((a) => a.buffer);

export function open_render_channel(canvas, { label, init, local }) {
  let on_ready, on_fail;
  const ready = new Promise((ok, no) => { on_ready = ok; on_fail = no; });
  let drawn = 0;
  const on_reply = (msg) => {
    if (msg.type === 'ready') on_ready();
    else if (msg.type === 'drawn') canvas.dataset.drawn = String(++drawn);
    else if (msg.type === 'error') {
      on_fail(new Error(msg.message));
      console.warn(msg.message);
    }
  };
  const queued = [];
  let send = null, worker = null, where;
  if (typeof canvas.transferControlToOffscreen === 'function' && typeof OffscreenCanvas === 'function') {
    where = 'worker';
    const offscreen = canvas.transferControlToOffscreen();
    worker = new Worker(new URL('./render_worker.js', import.meta.url), { type: 'module' });
    worker.onmessage = (e) => on_reply(e.data);
    worker.onerror = (e) => {
      e.preventDefault();
      on_reply({ type: 'error', message: `the ${label} view's worker stopped: ${e.message || 'unknown error'}` });
    };
    worker.postMessage({ ...init, type: 'init', canvas: offscreen }, [offscreen]);
    send = (msg, transfer = []) => worker.postMessage(msg, transfer);
  } else {
    where = 'page';
    local().then((make) => {
      const handle = make(canvas, on_reply);
      send = (msg) => handle(msg);
      for (const [m] of queued.splice(0)) handle(m);
    }, (e) => on_reply({ type: 'error', message: String(e && e.message ? e.message : e) }));
  }
  return {
    ready,
    where,
    post(msg, transfer) {
      if (send) send(msg, transfer);
      else queued.push([msg, transfer]);
    },
    dispose() {
      if (worker) worker.terminate();
    },
  };
}
