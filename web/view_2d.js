// View2D: the fallback view when WebGL is missing: the boundary quads drawn
// on a 2D canvas (orthographic, painter's algorithm, shaded by the angle to
// the viewer), colored by their hex's scaled Jacobian, with the worst hexes'
// edges on top (the drawing itself: scene_2d.js). Drag rotates, the wheel
// zooms. The page keeps only the pointer handling; the canvas moves to a
// module worker (render_worker.js, OffscreenCanvas) that draws, so a large
// mesh never blocks the page. Where a canvas cannot move to a worker,
// scene_2d.js draws on the page instead.
//
// Same interface as ThreeView: await view.ready, set_mesh(geometry, sj,
// worst), update(positions, sj, worst), set_transparent(bool), dispose(). The
// arrays are transferred to the worker: the caller must not use them
// afterwards. Cost on the page: constant per call and per pointer event.
import { open_render_channel, transfer_buffers } from './render_channel.js';
import { bounds } from './surface_arrays.js';

export class View2D {
  constructor(container) {
    this.kind = '2d';
    this.container = container;
    this.canvas = document.createElement('canvas');
    this.canvas.className = 'view-2d';
    container.appendChild(this.canvas);
    this.camera = { yaw: -0.5, pitch: 0.45, zoom: 1 };
    this.channel = open_render_channel(this.canvas, {
      label: '2D',
      init: { kind: '2d' },
      local: () => import('./scene_2d.js').then(({ scene2d_handler }) => scene2d_handler),
    });
    this.ready = this.channel.ready;
    let drag = null;
    this.canvas.addEventListener('pointerdown', (e) => {
      drag = { x: e.clientX, y: e.clientY };
      this.canvas.setPointerCapture(e.pointerId);
    });
    this.canvas.addEventListener('pointermove', (e) => {
      if (!drag) return;
      this.camera.yaw += (e.clientX - drag.x) * 0.01;
      this.camera.pitch = Math.max(-1.5, Math.min(1.5, this.camera.pitch + (e.clientY - drag.y) * 0.01));
      drag = { x: e.clientX, y: e.clientY };
      this.send_camera();
    });
    this.canvas.addEventListener('pointerup', () => { drag = null; });
    this.canvas.addEventListener('wheel', (e) => {
      e.preventDefault();
      this.camera.zoom *= Math.exp(-e.deltaY * 0.001);
      this.send_camera();
    }, { passive: false });
    this.resize_observer = new ResizeObserver(() => this.resize());
    this.resize_observer.observe(container);
    this.resize();
    this.send_camera();
  }

  post(msg, transfer) {
    this.channel.post(msg, transfer);
  }

  send_camera() {
    this.post({ type: 'camera', ...this.camera });
  }

  resize() {
    const w = this.container.clientWidth || 400, h = this.container.clientHeight || 300;
    this.canvas.style.width = `${w}px`;
    this.canvas.style.height = `${h}px`;
    this.post({ type: 'size', width: w, height: h, dpr: window.devicePixelRatio || 1 });
  }

  set_transparent(on) {
    this.post({ type: 'transparent', on });
  }

  set_mesh(geometry, sj, worst) {
    const { center, radius } = geometry.bounds || bounds(geometry.positions, geometry.boundary);
    const { positions, hexes, boundary, boundary_hex } = geometry;
    this.post({ type: 'mesh', geometry: { positions, hexes, boundary, boundary_hex }, sj, worst, center, radius },
      transfer_buffers(positions, hexes, boundary, boundary_hex, sj, worst));
  }

  update(positions, sj, worst) {
    this.post({ type: 'update', positions, sj, worst }, transfer_buffers(positions, sj, worst));
  }

  dispose() {
    this.resize_observer.disconnect();
    this.channel.dispose();
  }
}
