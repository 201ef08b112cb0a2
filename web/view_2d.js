// View2D: the fallback view when WebGL is missing: the boundary quads drawn
// on a 2D canvas (orthographic, painter's algorithm, shaded by the angle to
// the viewer), colored by their hex's scaled Jacobian, with the worst hexes'
// edges on top. Drag rotates, the wheel zooms. Same interface as ThreeView:
// set_mesh(geometry, sj, worst), update(positions, sj, worst),
// set_transparent(bool). Cost per frame O(q log q) for q boundary quads.
import { sj_color } from './colors.js';
import { bounds, hex_edge_segments, worst_hexes } from './surface_arrays.js';

export class View2D {
  constructor(container) {
    this.kind = '2d';
    this.container = container;
    this.canvas = document.createElement('canvas');
    this.canvas.className = 'view-2d';
    container.appendChild(this.canvas);
    this.yaw = -0.5;
    this.pitch = 0.45;
    this.zoom = 1;
    this.transparent = false;
    let drag = null;
    this.canvas.addEventListener('pointerdown', (e) => {
      drag = { x: e.clientX, y: e.clientY };
      this.canvas.setPointerCapture(e.pointerId);
    });
    this.canvas.addEventListener('pointermove', (e) => {
      if (!drag) return;
      this.yaw += (e.clientX - drag.x) * 0.01;
      this.pitch = Math.max(-1.5, Math.min(1.5, this.pitch + (e.clientY - drag.y) * 0.01));
      drag = { x: e.clientX, y: e.clientY };
      this.schedule();
    });
    this.canvas.addEventListener('pointerup', () => { drag = null; });
    this.canvas.addEventListener('wheel', (e) => {
      e.preventDefault();
      this.zoom *= Math.exp(-e.deltaY * 0.001);
      this.schedule();
    }, { passive: false });
    new ResizeObserver(() => this.schedule()).observe(container);
  }

  schedule() {
    if (this.pending) return;
    this.pending = true;
    requestAnimationFrame(() => { this.pending = false; this.render(); });
  }

  set_transparent(on) {
    this.transparent = on;
    this.schedule();
  }

  set_mesh(geometry, sj, worst) {
    this.geometry = geometry;
    const b = geometry.bounds || bounds(geometry.positions, geometry.boundary);
    this.center = b.center;
    this.radius = b.radius;
    this.update(geometry.positions, sj, worst);
  }

  update(positions, sj, worst) {
    this.positions = positions;
    this.sj = sj;
    this.worst_segments = hex_edge_segments(positions, this.geometry.hexes, worst_hexes(sj, worst), this.center);
    this.schedule();
  }

  render() {
    if (!this.geometry) return;
    const dpr = window.devicePixelRatio || 1;
    const w = this.container.clientWidth || 400, h = this.container.clientHeight || 300;
    this.canvas.width = Math.round(w * dpr);
    this.canvas.height = Math.round(h * dpr);
    this.canvas.style.width = `${w}px`;
    this.canvas.style.height = `${h}px`;
    const g = this.canvas.getContext('2d');
    g.setTransform(dpr, 0, 0, dpr, 0, 0);
    g.fillStyle = '#f7f7f7';
    g.fillRect(0, 0, w, h);
    const cy = Math.cos(this.yaw), sy = Math.sin(this.yaw), cp = Math.cos(this.pitch), sp = Math.sin(this.pitch);
    const s = (0.45 * Math.min(w, h) * this.zoom) / this.radius;
    const c = this.center;
    // z up: turn about z (yaw), then look from the front (-y), raised by
    // `pitch`; the third coordinate grows toward the viewer.
    const project = (x, y, z) => {
      const x1 = cy * x - sy * y, y1 = sy * x + cy * y;
      const up = sp * y1 + cp * z, toward = -cp * y1 + sp * z;
      return [w / 2 + s * x1, h / 2 - s * up, toward];
    };
    const { boundary, boundary_hex } = this.geometry;
    const P = this.positions;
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
    g.globalAlpha = this.transparent ? 0.3 : 1;
    g.lineWidth = 0.5;
    g.strokeStyle = 'rgba(40,40,40,0.35)';
    for (const q of order) {
      const [r, gr, b] = sj_color(this.sj[boundary_hex[q]]);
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
    const seg = this.worst_segments;
    for (let i = 0; i < seg.length; i += 6) {
      const a = project(seg[i], seg[i + 1], seg[i + 2]), b = project(seg[i + 3], seg[i + 4], seg[i + 5]);
      g.moveTo(a[0], a[1]);
      g.lineTo(b[0], b[1]);
    }
    g.stroke();
  }
}
