// The 3D view of the installation: optics, target, deformed sculpture,
// viewer, workspace, the deformed sculpture's box and, with stereo
// placement, the target's vertices in or out of the realisable volume.
// World frame: mm, +Z up.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/OrbitControls.js';
import { PLYLoader } from 'three/addons/PLYLoader.js';

const plyLoader = new PLYLoader();

// The studio's meshes are binary PLY files (vertices and triangles).
export function parseMesh(buffer) {
  const geometry = plyLoader.parse(buffer);
  if (!geometry.index) throw new Error('a studio mesh without triangles');
  geometry.computeVertexNormals();
  geometry.computeBoundingBox();
  return geometry;
}

// "vertices faces" of a mesh in the scene, kept on the view's element for
// the browser tests: the meshes arrived and parsed.
const counts = (geometry) => `${geometry.attributes.position.count} ${geometry.index.count / 3}`;

export class View3D {
  constructor(container) {
    this.container = container;
    this.renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(window.devicePixelRatio || 1);
    container.appendChild(this.renderer.domElement);
    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(0x202328);
    THREE.Object3D.DEFAULT_UP.set(0, 0, 1);
    this.camera = new THREE.PerspectiveCamera(40, 1, 1, 1e6);
    this.camera.up.set(0, 0, 1);
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.addEventListener('change', () => this.render());
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x404050, 2.2));
    const sun = new THREE.DirectionalLight(0xffffff, 1.5);
    sun.position.set(1, -2, 3);
    this.scene.add(sun);
    this.materials = {
      // Translucent, so the target behind a mirror (where the viewer perceives it) shows through.
      optic: new THREE.MeshStandardMaterial({ color: 0xb8c0cc, metalness: 0.5, roughness: 0.3, side: THREE.DoubleSide,
                                              transparent: true, opacity: 0.55, depthWrite: false }),
      target: new THREE.MeshStandardMaterial({ color: 0x5b8def, transparent: true, opacity: 0.45, side: THREE.DoubleSide }),
      deformed: new THREE.MeshStandardMaterial({ color: 0xf08a3c, roughness: 0.6, side: THREE.DoubleSide }),
    };
    this.meshes = { optics: [], target: null, deformed: null, stereo: [] };
    this.helpers = {};
    this.framed = false;
    new ResizeObserver(() => this.resize()).observe(container);
    this.resize();
  }

  resize() {
    const w = this.container.clientWidth || 400, h = this.container.clientHeight || 300;
    this.renderer.setSize(w, h, false);
    this.renderer.domElement.style.width = '100%';
    this.renderer.domElement.style.height = '100%';
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    this.render();
  }

  replace(slot, geometry, material) {
    const old = this.meshes[slot];
    if (old) {
      this.scene.remove(old);
      old.geometry.dispose();
    }
    const mesh = new THREE.Mesh(geometry, material);
    this.scene.add(mesh);
    this.meshes[slot] = mesh;
    this.container.dataset[slot] = counts(geometry);
  }

  setOptics(geometries) {
    for (const m of this.meshes.optics) {
      this.scene.remove(m);
      m.geometry.dispose();
    }
    this.meshes.optics = geometries.map((g) => {
      const m = new THREE.Mesh(g, this.materials.optic);
      this.scene.add(m);
      return m;
    });
    this.container.dataset.optics = geometries.map(counts).join(',');
  }

  setTarget(geometry) { this.replace('target', geometry, this.materials.target); }

  // The realisable volume, as side_view.png draws it: the target's vertices
  // as dots, flags[v] 1 (placed for both eyes) in colours.placed, 2 (no
  // position serves both) in colours.unrealisable, 0 not drawn. Null flags
  // remove them. The counts drawn stay on the view's element for the tests.
  setStereoPoints(flags, colours) {
    for (const p of this.meshes.stereo || []) {
      this.scene.remove(p);
      p.geometry.dispose();
      p.material.dispose();
    }
    this.meshes.stereo = [];
    delete this.container.dataset.stereoPlaced;
    delete this.container.dataset.stereoUnrealisable;
    const target = this.meshes.target && this.meshes.target.geometry.attributes.position;
    if (!flags || !target || target.count !== flags.length) return false;
    for (const [flag, key, colour] of [[1, 'stereoPlaced', colours.placed], [2, 'stereoUnrealisable', colours.unrealisable]]) {
      const xyz = [];
      for (let v = 0; v < flags.length; ++v) if (flags[v] === flag) xyz.push(target.getX(v), target.getY(v), target.getZ(v));
      this.container.dataset[key] = xyz.length / 3;
      if (!xyz.length) continue;
      const geometry = new THREE.BufferGeometry();
      geometry.setAttribute('position', new THREE.Float32BufferAttribute(xyz, 3));
      // Drawn last and on top, so neither the translucent target nor an optic tints them.
      const material = new THREE.PointsMaterial({ color: colour, size: 3, sizeAttenuation: false, depthTest: false, transparent: true });
      const points = new THREE.Points(geometry, material);
      points.renderOrder = 10;
      this.scene.add(points);
      this.meshes.stereo.push(points);
    }
    return true;
  }
  setDeformed(geometry) { this.replace('deformed', geometry, this.materials.deformed); }

  setHelper(name, object) {
    if (this.helpers[name]) this.scene.remove(this.helpers[name]);
    this.helpers[name] = object;
    if (object) this.scene.add(object);
  }

  setBox(name, box, color) {
    if (!box) return this.setHelper(name, null);
    const b = new THREE.Box3(new THREE.Vector3(...box.min), new THREE.Vector3(...box.max));
    this.setHelper(name, new THREE.Box3Helper(b, color));
  }

  setViewer(eye, lookAt) {
    const group = new THREE.Group();
    const size = Math.max(20, new THREE.Vector3(...eye).distanceTo(new THREE.Vector3(...lookAt)) / 60);
    const ball = new THREE.Mesh(new THREE.SphereGeometry(size, 16, 12), new THREE.MeshBasicMaterial({ color: 0xffd84a }));
    ball.position.set(...eye);
    group.add(ball);
    const line = new THREE.BufferGeometry().setFromPoints([new THREE.Vector3(...eye), new THREE.Vector3(...lookAt)]);
    group.add(new THREE.Line(line, new THREE.LineBasicMaterial({ color: 0xffd84a })));
    this.setHelper('viewer', group);
  }

  // Frames everything once, so the artist's own orbit is kept afterwards.
  frame() {
    if (this.framed) return;
    const box = new THREE.Box3();
    for (const o of this.scene.children) if (o.isMesh || o.isGroup) box.expandByObject(o);
    if (box.isEmpty()) return;
    this.framed = true;
    const centre = box.getCenter(new THREE.Vector3());
    const radius = box.getSize(new THREE.Vector3()).length() / 2;
    this.controls.target.copy(centre);
    this.camera.position.copy(centre).add(new THREE.Vector3(1.2, -1.6, 0.9).normalize().multiplyScalar(radius * 2.4));
    this.camera.near = radius / 100;
    this.camera.far = radius * 100;
    this.camera.updateProjectionMatrix();
    this.controls.update();
  }

  render() { this.renderer.render(this.scene, this.camera); }
}
