// The garment viewer: a three.js scene that shows one GLB (from a URL or an ArrayBuffer) with orbit
// controls, in textured or wireframe mode. Shared by report.html and the studio page; bundled by
// esbuild into one IIFE file (window.GarmentViewer) so pages work from file:// without a CDN.
import * as THREE from 'three';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';

// Decodes base64 (e.g. a GLB inlined in a page) into an ArrayBuffer.
export function base64ToArrayBuffer(text) {
  const bin = atob(text);
  const bytes = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; ++i) bytes[i] = bin.charCodeAt(i);
  return bytes.buffer;
}

// A viewer in `container` (a block element; the canvas fills it). Options:
//   background: CSS colour of the canvas (default '#f4f4f4')
//   mode: 'textured' (default) or 'wireframe'
//   grid: show a 1 m floor grid at y = 0 (default true)
// Methods: load(source) with a URL string or an ArrayBuffer (returns a Promise of the loaded scene
// info: {meshes, vertices, triangles, size: [x, y, z] in metres}), setMode(mode), frame(), dispose().
export class Viewer {
  constructor(container, options = {}) {
    this.container = container;
    this.mode = options.mode || 'textured';
    this.renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(window.devicePixelRatio || 1);
    this.renderer.outputColorSpace = THREE.SRGBColorSpace;
    container.appendChild(this.renderer.domElement);
    this.renderer.domElement.style.display = 'block';
    this.renderer.domElement.style.width = '100%';
    this.renderer.domElement.style.height = '100%';

    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(options.background || '#f4f4f4');
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x666666, 2.0));
    const sun = new THREE.DirectionalLight(0xffffff, 1.5);
    sun.position.set(1, 2, 3);
    this.scene.add(sun);
    if (options.grid !== false) {
      this.grid = new THREE.GridHelper(2, 20, 0x999999, 0xcccccc);  // 2 m, 10 cm cells
      this.scene.add(this.grid);
    }
    this.camera = new THREE.PerspectiveCamera(35, 1, 0.01, 100);
    this.camera.position.set(0, 1, 3);
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.enableDamping = true;
    this.root = null;

    this._resize = () => this.resize();
    window.addEventListener('resize', this._resize);
    this.resize();
    this._running = true;
    const tick = () => {
      if (!this._running) return;
      this.controls.update();
      this.renderer.render(this.scene, this.camera);
      requestAnimationFrame(tick);
    };
    requestAnimationFrame(tick);
  }

  resize() {
    const w = this.container.clientWidth || 400, h = this.container.clientHeight || 300;
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
  }

  // source: a URL (string) or an ArrayBuffer holding a GLB.
  load(source) {
    const loader = new GLTFLoader();
    const done = (gltf) => {
      if (this.root) this.scene.remove(this.root);
      this.root = gltf.scene;
      this.scene.add(this.root);
      let vertices = 0, triangles = 0, meshes = 0;
      this.root.traverse((o) => {
        if (!o.isMesh) return;
        meshes += 1;
        vertices += o.geometry.attributes.position.count;
        triangles += (o.geometry.index ? o.geometry.index.count : o.geometry.attributes.position.count) / 3;
        o.userData.texturedMaterial = o.material;
      });
      this.setMode(this.mode);
      const size = this.frame();
      return { meshes, vertices, triangles, size, gltf };
    };
    if (typeof source === 'string') {
      return loader.loadAsync(source).then(done);
    }
    return new Promise((resolve, reject) => loader.parse(source, '', (g) => resolve(done(g)), reject));
  }

  // 'textured': the file's materials; 'wireframe': dark edges over a light surface.
  setMode(mode) {
    if (mode !== 'textured' && mode !== 'wireframe') throw new Error(`unknown viewer mode '${mode}'`);
    this.mode = mode;
    if (!this.root) return;
    if (!this._wire) {
      this._wire = new THREE.MeshBasicMaterial({ color: 0x223344, wireframe: true });
      this._fill = new THREE.MeshStandardMaterial({ color: 0xdddddd, side: THREE.DoubleSide,
        polygonOffset: true, polygonOffsetFactor: 1, polygonOffsetUnits: 1 });
    }
    this.root.traverse((o) => {
      if (!o.isMesh) return;
      if (o.userData.wireOverlay) { o.remove(o.userData.wireOverlay); o.userData.wireOverlay = null; }
      if (mode === 'textured') {
        o.material = o.userData.texturedMaterial;
      } else {
        o.material = this._fill;
        const overlay = new THREE.Mesh(o.geometry, this._wire);
        o.add(overlay);
        o.userData.wireOverlay = overlay;
      }
    });
  }

  // Points the camera at the loaded garment; returns its bounding-box size [x, y, z].
  frame() {
    if (!this.root) return [0, 0, 0];
    const box = new THREE.Box3().setFromObject(this.root);
    const size = box.getSize(new THREE.Vector3()), centre = box.getCenter(new THREE.Vector3());
    const radius = Math.max(size.length() / 2, 1e-3);
    const dist = radius / Math.sin(THREE.MathUtils.degToRad(this.camera.fov / 2));
    this.controls.target.copy(centre);
    this.camera.position.set(centre.x, centre.y + 0.2 * radius, centre.z + dist);
    this.camera.near = dist / 100;
    this.camera.far = dist * 100;
    this.camera.updateProjectionMatrix();
    this.controls.update();
    return [size.x, size.y, size.z];
  }

  dispose() {
    this._running = false;
    window.removeEventListener('resize', this._resize);
    this.controls.dispose();
    this.renderer.dispose();
    this.renderer.domElement.remove();
  }
}

export function createViewer(container, options) {
  return new Viewer(container, options);
}
