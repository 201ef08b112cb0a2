// The WebGL view's module worker: owns the OffscreenCanvas that ThreeView
// (view_three.js) moved here and runs scene_three.js on it, so that building
// the surface, uploading it and rendering it (a software GL makes the thread
// wait for every frame) never block the page.
//
// Messages in: {type: 'init', canvas: OffscreenCanvas} first (transferred),
// then those of scene_three.js (typed arrays transferred). Messages out: those
// of scene_three.js ('ready', 'error', 'drawn'). Cost: that of scene_three.js.
import { scene_handler } from './scene_three.js';

let handle = null;
const queue = [];

onmessage = (event) => {
  const msg = event.data;
  if (msg.type === 'init') {
    handle = scene_handler(msg.canvas, (reply) => postMessage(reply));
    for (const m of queue.splice(0)) handle(m);
  } else if (handle) {
    handle(msg);
  } else {
    queue.push(msg);
  }
};
