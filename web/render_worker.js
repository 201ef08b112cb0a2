// The view's module worker: owns the OffscreenCanvas that ThreeView
// (view_three.js) or View2D (view_2d.js) moved here and runs the scene on it
// (scene_three.js for WebGL, scene_2d.js for the 2D fallback), so that
// building the surface, uploading it and drawing it (a software GL makes the
// thread wait for every frame; the 2D view sorts and fills every quad) never
// block the page.
//
// Messages in: {type: 'init', canvas: OffscreenCanvas, kind: 'webgl'|'2d', options}
// first (transferred), then those of the scene module (typed arrays
// transferred). Messages out: those of the scene module ('ready', 'error',
// 'drawn'). Cost: that of the scene module.
let handle = null;
const queue = [];

async function init(msg) {
  try {
    if (msg.kind === '2d') {
      const { scene2d_handler } = await import('./scene_2d.js');
      handle = scene2d_handler(msg.canvas, (reply) => postMessage(reply));
    } else {
      const { scene_handler } = await import('./scene_three.js');
      handle = scene_handler(msg.canvas, (reply) => postMessage(reply), msg.options);
    }
  } catch (e) {
    postMessage({ type: 'error', message: `the view could not start: ${e && e.message ? e.message : String(e)}` });
    return;
  }
  for (const m of queue.splice(0)) handle(m);
}

onmessage = (event) => {
  const msg = event.data;
  if (msg.type === 'init') init(msg);
  else if (handle) handle(msg);
  else queue.push(msg);
};
