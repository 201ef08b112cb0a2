// The three.js scene of the WebGL view, driven by messages so that it runs in
// the render worker (render_worker.js, on an OffscreenCanvas) and, where a
// canvas cannot be moved to a worker, on the page itself. Everything heavy of
// the view happens here: the boundary quads as flat-shaded triangles colored
// by their hex's scaled Jacobian, the quad edges, the worst hexes' edges drawn
// on top of everything (so they show through the surface), the GPU upload and
// the rendering (a software GL waits for the frame on this thread).
//
// scene_handler(canvas, post, {antialias: bool, default true}) -> handle(msg).
// canvas: an OffscreenCanvas or a canvas element; post(msg): how replies go
// back ({type: 'ready'} once WebGL runs, {type: 'error', message} when it
// cannot start or a message fails, {type: 'drawn'} after each frame with a
// mesh). antialias: multisampling (a software GL pays about 2x for it).
// Messages in:
//   {type: 'size', width, height, dpr}         CSS pixels
//   {type: 'camera', position: [x,y,z], quaternion: [x,y,z,w], near, far, fov}
//   {type: 'mesh', geometry: {positions, hexes, boundary, boundary_hex}, sj, worst, center}
//   {type: 'update', positions, sj, worst}     same connectivity as the mesh
//   {type: 'transparent', on}
// Renders on demand, at most once per animation frame. Cost: O(boundary quads)
// per mesh or update message, one frame per camera change.
import * as THREE from './vendor/three/three.module.js';
import { sj_color } from './colors.js';
import { hex_edge_segments, worst_hexes } from './surface_arrays.js';

// Linear-space colors for 256 SJ levels in [-1, 1] (vertex colors are linear).
const LUT = (() => {
  const lut = new Float32Array(256 * 3);
  const c = new THREE.Color();
  for (let i = 0; i < 256; i++) {
    const [r, g, b] = sj_color(-1 + (2 * i) / 255);
    c.setRGB(r, g, b, THREE.SRGBColorSpace);
    lut[3 * i] = c.r;
    lut[3 * i + 1] = c.g;
    lut[3 * i + 2] = c.b;
  }
  return lut;
})();
const lut_index = (sj) => Math.max(0, Math.min(255, Math.round(((sj + 1) / 2) * 255)));
const TRI = [0, 1, 2, 0, 2, 3];

// Triangle positions, their colors and the quad edges, relative to center.
export function surface_arrays(positions, boundary, boundary_hex, sj, c) {
  const nq = boundary.length / 4;
  const pos = new Float32Array(nq * 18), col = new Float32Array(nq * 18);
  const edges = new Float32Array(nq * 24);
  for (let q = 0; q < nq; q++) {
    const li = 3 * lut_index(sj[boundary_hex[q]]);
    for (let k = 0; k < 6; k++) {
      const v = boundary[4 * q + TRI[k]];
      const o = 18 * q + 3 * k;
      pos[o] = positions[3 * v] - c[0];
      pos[o + 1] = positions[3 * v + 1] - c[1];
      pos[o + 2] = positions[3 * v + 2] - c[2];
      col[o] = LUT[li];
      col[o + 1] = LUT[li + 1];
      col[o + 2] = LUT[li + 2];
    }
    for (let k = 0; k < 4; k++) {
      const a = boundary[4 * q + k], b = boundary[4 * q + ((k + 1) % 4)];
      const o = 24 * q + 6 * k;
      for (let d = 0; d < 3; d++) {
        edges[o + d] = positions[3 * a + d] - c[d];
        edges[o + 3 + d] = positions[3 * b + d] - c[d];
      }
    }
  }
  return { pos, col, edges, nq };
}

const next_frame = (f) => (typeof requestAnimationFrame === 'function' ? requestAnimationFrame(f) : setTimeout(f, 16));

export function scene_handler(canvas, post, options = {}) {
  const antialias = options.antialias !== false;
  let renderer;
  try {
    // Asked here first so that a missing WebGL is a message, not three.js's console error.
    const attributes = { alpha: false, depth: true, stencil: false, antialias, premultipliedAlpha: true,
      preserveDrawingBuffer: true };
    const context = canvas.getContext('webgl2', attributes);
    if (!context) throw new Error('no WebGL2 context');
    renderer = new THREE.WebGLRenderer({ canvas, context, antialias, preserveDrawingBuffer: true });
  } catch (e) {
    post({ type: 'error', message: `WebGL could not start: ${e && e.message ? e.message : String(e)}` });
    return () => {};
  }
  renderer.setClearColor(0xf7f7f7);
  const scene = new THREE.Scene();
  const camera = new THREE.PerspectiveCamera(35, 1, 0.01, 100);
  scene.add(new THREE.AmbientLight(0xffffff, 1.2));
  const light = new THREE.DirectionalLight(0xffffff, 2.0);
  light.position.set(0.5, 0.8, 1.0);
  camera.add(light);
  scene.add(camera);
  const surface_material = new THREE.MeshLambertMaterial({
    vertexColors: true, side: THREE.DoubleSide,
    polygonOffset: true, polygonOffsetFactor: 1, polygonOffsetUnits: 1,
  });
  const edge_material = new THREE.LineBasicMaterial({ color: 0x333333, transparent: true, opacity: 0.35 });
  const worst_material = new THREE.LineBasicMaterial({ color: 0x1030ff, depthTest: false, transparent: true });
  const group = new THREE.Group();
  scene.add(group);
  let mesh = null;  // {boundary, boundary_hex, hexes, center}
  let pending = false;

  const render = () => {
    pending = false;
    renderer.render(scene, camera);
    if (mesh) post({ type: 'drawn' });
  };
  const schedule = () => {
    if (pending) return;
    pending = true;
    next_frame(render);
  };

  const rebuild = (positions, sj, worst) => {
    const { boundary, boundary_hex, hexes, center } = mesh;
    const { pos, col, edges, nq } = surface_arrays(positions, boundary, boundary_hex, sj, center);
    for (const child of [...group.children]) {
      group.remove(child);
      child.geometry.dispose();
    }
    const surface = new THREE.BufferGeometry();
    surface.setAttribute('position', new THREE.BufferAttribute(pos, 3));
    surface.setAttribute('color', new THREE.BufferAttribute(col, 3));
    surface.computeVertexNormals();
    group.add(new THREE.Mesh(surface, surface_material));
    if (nq <= 400000) {
      const edge_geometry = new THREE.BufferGeometry();
      edge_geometry.setAttribute('position', new THREE.BufferAttribute(edges, 3));
      group.add(new THREE.LineSegments(edge_geometry, edge_material));
    }
    const worst_geometry = new THREE.BufferGeometry();
    worst_geometry.setAttribute('position',
      new THREE.BufferAttribute(hex_edge_segments(positions, hexes, worst_hexes(sj, worst), center), 3));
    const worst_lines = new THREE.LineSegments(worst_geometry, worst_material);
    worst_lines.renderOrder = 10;
    group.add(worst_lines);
    schedule();
  };

  post({ type: 'ready' });
  return (msg) => {
    try {
      if (msg.type === 'size') {
        renderer.setPixelRatio(msg.dpr || 1);
        renderer.setSize(msg.width, msg.height, false);
        camera.aspect = msg.width / msg.height;
        camera.updateProjectionMatrix();
        schedule();
      } else if (msg.type === 'camera') {
        camera.position.fromArray(msg.position);
        camera.quaternion.fromArray(msg.quaternion);
        camera.near = msg.near;
        camera.far = msg.far;
        camera.fov = msg.fov;
        camera.updateProjectionMatrix();
        schedule();
      } else if (msg.type === 'mesh') {
        const { boundary, boundary_hex, hexes } = msg.geometry;
        mesh = { boundary, boundary_hex, hexes, center: msg.center };
        rebuild(msg.geometry.positions, msg.sj, msg.worst);
      } else if (msg.type === 'update') {
        if (mesh) rebuild(msg.positions, msg.sj, msg.worst);
      } else if (msg.type === 'transparent') {
        surface_material.transparent = msg.on;
        surface_material.opacity = msg.on ? 0.3 : 1;
        surface_material.depthWrite = !msg.on;
        surface_material.needsUpdate = true;
        schedule();
      }
    } catch (e) {
      post({ type: 'error', message: `the 3D view failed: ${e && e.message ? e.message : String(e)}` });
    }
  };
}
