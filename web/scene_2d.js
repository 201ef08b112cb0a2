// The 2D fallback view's drawing (no WebGL), driven by messages so that it
// runs in the render worker (render_worker.js, on an OffscreenCanvas) and,
// where a canvas cannot move to a worker, on the page itself: the boundary
// quads on a 2D canvas (orthographic, painter's algorithm, shaded by the
// angle to the viewer), colored by their hex's scaled Jacobian, with the
// worst hexes' edges on top.
//
// scene2d_handler(canvas, post) -> handle(msg); post({type: 'ready'}) at once,
// {type: 'drawn'} after each frame with a mesh, {type: 'error', message}.
// Messages in:
//   {type: 'size', width, height, dpr}       CSS pixels
//   {type: 'camera', yaw, pitch, zoom}       radians, radians, factor
//   {type: 'mesh', geometry: {positions, hexes, boundary, boundary_hex}, sj, worst, center, radius}
//   {type: 'update', positions, sj, worst}   same connectivity
//   {type: 'transparent', on}
// Draws at most once per animation frame. Cost per frame O(q log q) for q
// boundary quads.
import { sj_color } from './colors.js';
import { hex_edge_segments, worst_hexes } from './surface_arrays.js';

const next_frame = (f) => (typeof requestAnimationFrame === 'function' ? requestAnimationFrame(f) : setTimeout(f, 16));

export function scene2d_handler(canvas, post) {
  const s = { width: 400, height: 300, dpr: 1, yaw: -0.5, pitch: 0.45, zoom: 1, transparent: false };
  let mesh = null;  // {boundary, boundary_hex, hexes, center, radius, positions, sj, worst_segments}
  let pending = false;

  const render = () => {
    pending = false;
    if (!mesh) return;
    const { dpr } = s, w = s.width, h = s.height;
    canvas.width = Math.round(w * dpr);
    canvas.height = Math.round(h * dpr);
    const g = canvas.getContext('2d');
    g.setTransform(dpr, 0, 0, dpr, 0, 0);
    g.fillStyle = '#f7f7f7';
    g.fillRect(0, 0, w, h);
    const cy = Math.cos(s.yaw), sy = Math.sin(s.yaw), cp = Math.cos(s.pitch), sp = Math.sin(s.pitch);
    const scale = (0.45 * Math.min(w, h) * s.zoom) / mesh.radius;
    const c = mesh.center;
    // z up: turn about z (yaw), then look from the front (-y), raised by
    // `pitch`; the third coordinate grows toward the viewer.
    const project = (x, y, z) => {
      const x1 = cy * x - sy * y, y1 = sy * x + cy * y;
      const up = sp * y1 + cp * z, toward = -cp * y1 + sp * z;
      return [w / 2 + scale * x1, h / 2 - scale * up, toward];
    };
    const { boundary, boundary_hex, positions: P, sj } = mesh;
    const nq = boundary.length / 4;
    const screen = new Float32Array(nq * 8), depth = new Float32Array(nq), shade = new Float32Array(nq);
    for (let q = 0; q < nq; q++) {
      const p = [];
      for (let k = 0; k < 4; k++) {
        const v = boundary[4 * q + k];
        p.push(project(P[3 * v] - c[0], P[3 * v + 1] - c[1], P[3 * v + 2] - c[2]));
        screen[8 * q + 2 * k] = p[k][0];
        screen[8 * q + 2 * k + 1] = p[k][1];
      }
      depth[q] = (p[0][2] + p[1][2] + p[2][2] + p[3][2]) / 4;
      // screen-space normal z from the diagonals' cross product (y is flipped)
      const ax = p[2][0] - p[0][0], ay = p[2][1] - p[0][1], az = p[2][2] - p[0][2];
      const bx = p[3][0] - p[1][0], by = p[3][1] - p[1][1], bz = p[3][2] - p[1][2];
      const nx = ay * bz - az * by, ny = az * bx - ax * bz, nz = -(ax * by - ay * bx);
      shade[q] = Math.abs(nz) / (Math.hypot(nx, ny, nz) || 1);
    }
    const order = new Uint32Array(nq).map((_, i) => i).sort((a, b) => depth[a] - depth[b]);
    g.globalAlpha = s.transparent ? 0.3 : 1;
    g.lineWidth = 0.5;
    g.strokeStyle = 'rgba(40,40,40,0.35)';
    for (const q of order) {
      const [r, gr, b] = sj_color(sj[boundary_hex[q]]);
      const f = 0.45 + 0.55 * shade[q];
      g.fillStyle = `rgb(${Math.round(255 * r * f)}, ${Math.round(255 * gr * f)}, ${Math.round(255 * b * f)})`;
      g.beginPath();
      g.moveTo(screen[8 * q], screen[8 * q + 1]);
      for (let k = 1; k < 4; k++) g.lineTo(screen[8 * q + 2 * k], screen[8 * q + 2 * k + 1]);
      g.closePath();
      g.fill();
      if (nq < 50000) g.stroke();
    }
    g.globalAlpha = 1;
    g.strokeStyle = '#1030ff';
    g.lineWidth = 1.5;
    g.beginPath();
    const seg = mesh.worst_segments;
    for (let i = 0; i < seg.length; i += 6) {
      const a = project(seg[i], seg[i + 1], seg[i + 2]), b = project(seg[i + 3], seg[i + 4], seg[i + 5]);
      g.moveTo(a[0], a[1]);
      g.lineTo(b[0], b[1]);
    }
    g.stroke();
    post({ type: 'drawn' });
  };
  const schedule = () => {
    if (pending) return;
    pending = true;
    next_frame(render);
  };
  const set_positions = (positions, sj, worst) => {
    mesh.positions = positions;
    mesh.sj = sj;
    mesh.worst_segments = hex_edge_segments(positions, mesh.hexes, worst_hexes(sj, worst), mesh.center);
  };

  post({ type: 'ready' });
  return (msg) => {
    try {
      if (msg.type === 'size') {
        s.width = msg.width;
        s.height = msg.height;
        s.dpr = msg.dpr || 1;
      } else if (msg.type === 'camera') {
        s.yaw = msg.yaw;
        s.pitch = msg.pitch;
        s.zoom = msg.zoom;
      } else if (msg.type === 'mesh') {
        const { boundary, boundary_hex, hexes } = msg.geometry;
        mesh = { boundary, boundary_hex, hexes, center: msg.center, radius: msg.radius };
        set_positions(msg.geometry.positions, msg.sj, msg.worst);
      } else if (msg.type === 'update') {
        if (!mesh) return;
        set_positions(msg.positions, msg.sj, msg.worst);
      } else if (msg.type === 'transparent') {
        s.transparent = msg.on;
      }
      schedule();
    } catch (e) {
      post({ type: 'error', message: `the 2D view failed: ${e && e.message ? e.message : String(e)}` });
    }
  };
}
