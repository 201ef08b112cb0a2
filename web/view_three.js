// ThreeView: the WebGL view of a hex mesh: the boundary quads flat-shaded and
// colored by their hex's scaled Jacobian, the quad edges, and the worst hexes'
// edges drawn on top of everything so they show through the surface (the
// scene itself: scene_three.js). The page keeps only the camera and its
// OrbitControls (orbit, zoom, pan on a camera that is never rendered here);
// the canvas moves to a module worker (render_worker.js, OffscreenCanvas)
// that builds, uploads and renders the scene, so a large mesh never blocks
// the page. Where a canvas cannot move to a worker, scene_three.js runs on the
// page instead (same picture, but the page then waits for every frame).
//
// new ThreeView(container, {antialias: bool, default true}); await view.ready
// (rejects when WebGL cannot start: the caller falls back to View2D).
// set_mesh(geometry, sj, worst) with geometry = {positions: Float64Array,
// hexes, boundary, boundary_hex: Int32Array, bounds?} as the worker sends
// them; update(positions, sj, worst) after optimizing (same connectivity);
// set_transparent(bool); dispose(). The arrays are transferred to the render
// worker: the caller must not use them afterwards. Cost on the page: constant
// per call and per camera move (O(boundary vertices) when geometry.bounds is
// missing).
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { open_render_channel, transfer_buffers } from './render_channel.js';
import { bounds } from './surface_arrays.js';

export class ThreeView {
  constructor(container, options = {}) {
    this.kind = 'webgl';
    this.container = container;
    const canvas = document.createElement('canvas');
    container.appendChild(canvas);
    this.canvas = canvas;
    this.channel = open_render_channel(canvas, {
      label: '3D',
      init: { options },
      local: () => import('./scene_three.js').then(({ scene_handler }) =>
        (c, reply) => scene_handler(c, reply, options)),
    });
    this.ready = this.channel.ready;
    this.where = this.channel.where;
    this.camera = new THREE.PerspectiveCamera(35, 1, 0.01, 100);
    // z up (Gmsh's and most CAD's habit); OrbitControls reads it when made.
    this.camera.up.set(0, 0, 1);
    this.controls = new OrbitControls(this.camera, canvas);
    this.controls.addEventListener('change', () => this.send_camera());
    this.resize_observer = new ResizeObserver(() => this.resize());
    this.resize_observer.observe(container);
    this.resize();
  }

  post(msg, transfer) {
    this.channel.post(msg, transfer);
  }

  send_camera() {
    const c = this.camera;
    this.post({ type: 'camera', position: c.position.toArray(), quaternion: c.quaternion.toArray(),
      near: c.near, far: c.far, fov: c.fov });
  }

  resize() {
    const w = this.container.clientWidth || 400, h = this.container.clientHeight || 300;
    this.canvas.style.width = `${w}px`;
    this.canvas.style.height = `${h}px`;
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    this.post({ type: 'size', width: w, height: h, dpr: window.devicePixelRatio || 1 });
  }

  set_transparent(on) {
    this.post({ type: 'transparent', on });
  }

  set_mesh(geometry, sj, worst) {
    const { center, radius } = geometry.bounds || bounds(geometry.positions, geometry.boundary);
    this.camera.near = radius / 100;
    this.camera.far = radius * 100;
    // Seen from the front-right and above.
    this.camera.position.set(1.0 * radius, -1.9 * radius, 1.25 * radius);
    this.camera.updateProjectionMatrix();
    this.controls.target.set(0, 0, 0);
    this.controls.update();
    this.send_camera();
    const { positions, hexes, boundary, boundary_hex } = geometry;
    this.post({ type: 'mesh', geometry: { positions, hexes, boundary, boundary_hex }, sj, worst, center },
      transfer_buffers(positions, hexes, boundary, boundary_hex, sj, worst));
  }

  dispose() {
    this.resize_observer.disconnect();
    this.controls.dispose();
    this.channel.dispose();
  }

  update(positions, sj, worst) {
    this.post({ type: 'update', positions, sj, worst }, transfer_buffers(positions, sj, worst));
  }
}
