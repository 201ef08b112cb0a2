// ThreeView: the WebGL view of a hex mesh (three.js, OrbitControls): the
// boundary quads flat-shaded and colored by their hex's scaled Jacobian, the
// quad edges, and the worst hexes' edges drawn on top of everything so they
// show through the surface. Renders on demand (orbit, zoom, resize, update).
//
// new ThreeView(container) throws when WebGL cannot start (the caller falls
// back to View2D). set_mesh(geometry, sj, worst) with geometry = {positions:
// Float64Array, hexes, boundary, boundary_hex: Int32Array} as the worker
// sends them; update(positions, sj, worst) after optimizing (same
// connectivity); set_transparent(bool). Cost: O(boundary quads) per update.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { sj_color } from './colors.js';
import { bounds, hex_edge_segments, worst_hexes } from './surface_arrays.js';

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

export class ThreeView {
  constructor(container) {
    this.kind = 'webgl';
    this.container = container;
    this.renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(window.devicePixelRatio || 1);
    this.renderer.setClearColor(0xf7f7f7);
    container.appendChild(this.renderer.domElement);
    this.scene = new THREE.Scene();
    this.camera = new THREE.PerspectiveCamera(35, 1, 0.01, 100);
    this.scene.add(new THREE.AmbientLight(0xffffff, 1.2));
    const light = new THREE.DirectionalLight(0xffffff, 2.0);
    light.position.set(0.5, 0.8, 1.0);
    this.camera.add(light);
    this.scene.add(this.camera);
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.addEventListener('change', () => this.render());
    this.surface_material = new THREE.MeshLambertMaterial({
      vertexColors: true, side: THREE.DoubleSide,
      polygonOffset: true, polygonOffsetFactor: 1, polygonOffsetUnits: 1,
    });
    this.edge_material = new THREE.LineBasicMaterial({ color: 0x333333, transparent: true, opacity: 0.35 });
    this.worst_material = new THREE.LineBasicMaterial({ color: 0x1030ff, depthTest: false, transparent: true });
    this.group = new THREE.Group();
    this.scene.add(this.group);
    this.resize_observer = new ResizeObserver(() => this.resize());
    this.resize_observer.observe(container);
    this.resize();
  }

  resize() {
    const w = this.container.clientWidth || 400, h = this.container.clientHeight || 300;
    this.renderer.setSize(w, h);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    this.render();
  }

  render() {
    this.renderer.render(this.scene, this.camera);
  }

  set_transparent(on) {
    this.surface_material.transparent = on;
    this.surface_material.opacity = on ? 0.3 : 1;
    this.surface_material.depthWrite = !on;
    this.surface_material.needsUpdate = true;
    this.render();
  }

  set_mesh(geometry, sj, worst) {
    this.geometry = geometry;
    const { center, radius } = bounds(geometry.positions, geometry.boundary);
    this.center = center;
    this.radius = radius;
    this.camera.near = radius / 100;
    this.camera.far = radius * 100;
    // z up, seen from the front-right and above (Gmsh's and most CAD's habit).
    this.camera.up.set(0, 0, 1);
    this.camera.position.set(1.0 * radius, -1.9 * radius, 1.25 * radius);
    this.camera.updateProjectionMatrix();
    this.controls.target.set(0, 0, 0);
    this.controls.update();
    this.update(geometry.positions, sj, worst);
  }

  update(positions, sj, worst) {
    const { boundary, boundary_hex, hexes } = this.geometry;
    const c = this.center;
    const nq = boundary.length / 4;
    const pos = new Float32Array(nq * 18), col = new Float32Array(nq * 18);
    const edges = new Float32Array(nq * 24);
    const tri = [0, 1, 2, 0, 2, 3];
    for (let q = 0; q < nq; q++) {
      const li = 3 * lut_index(sj[boundary_hex[q]]);
      for (let k = 0; k < 6; k++) {
        const v = boundary[4 * q + tri[k]];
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
    for (const child of [...this.group.children]) {
      this.group.remove(child);
      child.geometry.dispose();
    }
    const surface = new THREE.BufferGeometry();
    surface.setAttribute('position', new THREE.BufferAttribute(pos, 3));
    surface.setAttribute('color', new THREE.BufferAttribute(col, 3));
    surface.computeVertexNormals();
    this.group.add(new THREE.Mesh(surface, this.surface_material));
    if (nq <= 400000) {
      const edge_geometry = new THREE.BufferGeometry();
      edge_geometry.setAttribute('position', new THREE.BufferAttribute(edges, 3));
      this.group.add(new THREE.LineSegments(edge_geometry, this.edge_material));
    }
    const list = worst_hexes(sj, worst);
    const worst_geometry = new THREE.BufferGeometry();
    worst_geometry.setAttribute('position',
      new THREE.BufferAttribute(hex_edge_segments(positions, hexes, list, c), 3));
    const worst_lines = new THREE.LineSegments(worst_geometry, this.worst_material);
    worst_lines.renderOrder = 10;
    this.group.add(worst_lines);
    this.render();
  }
}
