// The studio page: upload a picture, pick a template, follow the job (server-sent events), look at
// the result in a three.js viewer (textured / wireframe / triangle quality, the guide overlaid) and
// pull the garment around in a cloth simulation that runs in the server and streams frames here.
// Uses only the JSON API of docs/SERVE.md.
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';
import { OBJLoader } from 'three/examples/jsm/loaders/OBJLoader.js';

const $ = (id) => document.getElementById(id);

// State the browser tests read (and nothing else depends on).
const studio = {
  jobId: null, status: null, mode: 'textured', webgl: false, meshLoaded: false, framesRendered: 0,
  cloth: null, // {session, framesReceived, framesRendered, started, moving, lastFrame}
};
window.studio = studio;

// ---------------------------------------------------------------- upload form
let imageFile = null;
let templateChoice = 'auto';

function setImage(file) {
  if (!file) return;
  imageFile = file;
  const img = $('drop-preview');
  img.src = URL.createObjectURL(file);
  img.hidden = false;
  $('drop-text').hidden = true;
  $('generate').disabled = false;
}
$('image-input').addEventListener('change', (e) => setImage(e.target.files[0]));
const drop = $('drop');
drop.addEventListener('dragover', (e) => { e.preventDefault(); drop.classList.add('over'); });
drop.addEventListener('dragleave', () => drop.classList.remove('over'));
drop.addEventListener('drop', (e) => {
  e.preventDefault();
  drop.classList.remove('over');
  if (e.dataTransfer.files.length) setImage(e.dataTransfer.files[0]);
});

async function loadTemplates() {
  const list = await (await fetch('/api/templates')).json();
  const box = $('templates');
  box.textContent = '';
  for (const t of list) {
    const b = document.createElement('button');
    b.className = 'template' + (t.name === templateChoice ? ' selected' : '');
    b.dataset.template = t.name;
    b.setAttribute('role', 'radio');
    b.title = t.description || `${t.name}: ${t.vertices} vertices, ${t.faces} faces`;
    if (t.thumbnail) {
      const img = document.createElement('img');
      img.src = t.thumbnail;
      img.alt = t.name;
      b.appendChild(img);
    } else {
      const a = document.createElement('div');
      a.className = 'auto';
      a.textContent = 'auto';
      b.appendChild(a);
    }
    b.appendChild(document.createTextNode(t.name));
    b.addEventListener('click', () => {
      templateChoice = t.name;
      $('template-input').value = '';
      for (const o of box.children) o.classList.toggle('selected', o === b);
    });
    box.appendChild(b);
  }
}

function optionsJson() {
  let o = {};
  const text = $('opt-json').value.trim();
  if (text) o = JSON.parse(text);
  const it = $('opt-iterations').value;
  if (it) o.iterations = Number(it);
  const tex = $('opt-texture').value;
  if (tex) o.texture_size = Number(tex);
  if ($('opt-sketch').checked) o.sketch = true;
  if (!('body' in o)) o.body = $('opt-body').checked ? 'default' : 'none';
  return o;
}

$('generate').addEventListener('click', async () => {
  const err = $('submit-error');
  err.hidden = true;
  const form = new FormData();
  form.append('image', imageFile, imageFile.name);
  const tfile = $('template-input').files[0];
  if (tfile) form.append('template', tfile, tfile.name); else form.append('template', templateChoice);
  try {
    form.append('options', JSON.stringify(optionsJson()));
  } catch (e) {
    err.textContent = `options: ${e.message}`;
    err.hidden = false;
    return;
  }
  const res = await fetch('/api/jobs', { method: 'POST', body: form });
  const body = await res.json();
  if (!res.ok) {
    err.textContent = body.error;
    err.hidden = false;
    return;
  }
  await refreshJobs();
  openJob(body.id);
});

// ---------------------------------------------------------------- jobs
async function refreshJobs() {
  const list = await (await fetch('/api/jobs')).json();
  const ul = $('jobs');
  ul.textContent = '';
  for (const j of list) {
    const li = document.createElement('li');
    li.dataset.id = j.id;
    if (j.id === studio.jobId) li.className = 'current';
    const name = document.createElement('span');
    name.textContent = `${new Date(j.created * 1000).toLocaleTimeString()} ${j.template}`;
    const st = document.createElement('span');
    st.className = `status-${j.status}`;
    st.textContent = j.status;
    const del = document.createElement('button');
    del.textContent = '×';
    del.title = 'delete this job';
    del.addEventListener('click', async (e) => {
      e.stopPropagation();
      await fetch(`/api/jobs/${j.id}`, { method: 'DELETE' });
      if (studio.jobId === j.id) closeJob();
      refreshJobs();
    });
    li.append(name, st, del);
    li.addEventListener('click', () => openJob(j.id));
    ul.appendChild(li);
  }
}

let events = null;
function closeJob() {
  if (events) events.close();
  events = null;
  stopCloth();
  studio.jobId = null;
  $('progress').hidden = true;
  $('viewer-block').hidden = true;
}

function openJob(id) {
  closeJob();
  studio.jobId = id;
  studio.status = null;
  $('progress').hidden = false;
  $('job-title').textContent = `job ${id}`;
  events = new EventSource(`/api/jobs/${id}/events`);
  events.addEventListener('job', (e) => showJob(JSON.parse(e.data)));
  events.addEventListener('deleted', () => closeJob());
  for (const li of $('jobs').children) li.classList.toggle('current', li.dataset.id === id);
}

let lastPreviews = -1;
function showJob(j) {
  if (j.id !== studio.jobId) return;
  const previous = studio.status;
  studio.status = j.status;
  $('job-status').textContent = j.status;
  $('job-status').className = `status-${j.status}`;
  $('job-stage').textContent = j.stage + (j.iteration > 0 ? ` — iteration ${j.iteration}/${j.iterations}` : '');
  $('job-progress').value = j.progress;
  const err = $('job-error');
  err.hidden = !j.error;
  err.textContent = j.error || '';
  const terms = $('job-terms');
  terms.textContent = '';
  for (const [k, v] of Object.entries(j.terms || {})) {
    const tr = terms.insertRow();
    tr.insertCell().textContent = k;
    tr.insertCell().textContent = Number(v).toPrecision(4);
  }
  if (j.previews > 0 && j.previews !== lastPreviews && j.status !== 'done') {
    lastPreviews = j.previews;
    const img = $('job-preview');
    img.src = `/api/jobs/${j.id}/files/preview.png?v=${j.previews}`;
    img.hidden = false;
  }
  if (j.status === 'done' || j.status === 'failed') {
    events.close();
    events = null;
    if (previous !== j.status) refreshJobs();
    if (j.status === 'done') showResult(j);
  }
}

// ---------------------------------------------------------------- viewer
const canvas = $('viewer');
// Multisampling only on a real GPU: a software renderer (SwiftShader) draws several times slower with it.
function softwareGL() {
  const gl = document.createElement('canvas').getContext('webgl2');
  const info = gl && gl.getExtension('WEBGL_debug_renderer_info');
  const name = info ? String(gl.getParameter(info.UNMASKED_RENDERER_WEBGL)) : '';
  if (gl) gl.getExtension('WEBGL_lose_context')?.loseContext();
  return /swiftshader|llvmpipe|software/i.test(name);
}
const renderer = new THREE.WebGLRenderer({ canvas, antialias: !softwareGL(), preserveDrawingBuffer: true });
studio.webgl = !!renderer.getContext();
renderer.setPixelRatio(1);
const scene = new THREE.Scene();
scene.background = new THREE.Color(0xdfe4ea);
const camera = new THREE.PerspectiveCamera(35, canvas.width / canvas.height, 0.01, 100);
camera.position.set(0, 0, 3);
const controls = new OrbitControls(camera, canvas);
scene.add(new THREE.HemisphereLight(0xffffff, 0x667788, 1.6));
const sun = new THREE.DirectionalLight(0xffffff, 1.4);
sun.position.set(1, 2, 3);
scene.add(sun);

const view = { group: null, mesh: null, textured: null, guide: null, job: null };

function frameObject(obj) {
  const box = new THREE.Box3().setFromObject(obj);
  const size = box.getSize(new THREE.Vector3()).length() || 1;
  const c = box.getCenter(new THREE.Vector3());
  controls.target.copy(c);
  camera.position.copy(c).add(new THREE.Vector3(0, size * 0.1, size * 1.6));
  camera.near = size / 100;
  camera.far = size * 100;
  camera.updateProjectionMatrix();
  controls.update();
}

// Per-face minimum angle as colours (green >= 40 degrees, red <= 10), on a non-indexed copy.
function qualityMaterialGeometry(geometry) {
  const g = geometry.index ? geometry.toNonIndexed() : geometry.clone();
  const p = g.attributes.position;
  const colors = new Float32Array(p.count * 3);
  const a = new THREE.Vector3(), b = new THREE.Vector3(), c = new THREE.Vector3();
  const angle = (u, v, w) => new THREE.Vector3().subVectors(v, u).angleTo(new THREE.Vector3().subVectors(w, u));
  const good = new THREE.Color(0x2ecc40), bad = new THREE.Color(0xff2020), col = new THREE.Color();
  for (let i = 0; i < p.count; i += 3) {
    a.fromBufferAttribute(p, i); b.fromBufferAttribute(p, i + 1); c.fromBufferAttribute(p, i + 2);
    const m = Math.min(angle(a, b, c), angle(b, c, a), angle(c, a, b)) * 180 / Math.PI;
    const t = Math.min(1, Math.max(0, (m - 10) / 30));
    col.copy(bad).lerp(good, t);
    for (let k = 0; k < 3; ++k) col.toArray(colors, 3 * (i + k));
  }
  g.setAttribute('color', new THREE.BufferAttribute(colors, 3));
  return g;
}

function applyMode() {
  if (!view.mesh) return;
  const m = view.mesh;
  if (studio.mode === 'textured') {
    m.geometry = view.textured.geometry;
    m.material = view.textured.material;
  } else if (studio.mode === 'wireframe') {
    m.geometry = view.textured.geometry;
    m.material = new THREE.MeshBasicMaterial({ color: 0x1f2d3d, wireframe: true });
  } else {
    if (!view.quality) view.quality = qualityMaterialGeometry(view.textured.geometry);
    m.geometry = view.quality;
    m.material = new THREE.MeshLambertMaterial({ vertexColors: true, side: THREE.DoubleSide });
  }
  for (const b of document.querySelectorAll('button.mode')) b.classList.toggle('active', b.dataset.mode === studio.mode);
}
for (const b of document.querySelectorAll('button.mode')) {
  b.addEventListener('click', () => { studio.mode = b.dataset.mode; applyMode(); });
}
$('show-guide').addEventListener('change', () => { if (view.guide) view.guide.visible = $('show-guide').checked; });

function clearView() {
  if (view.group) scene.remove(view.group);
  Object.assign(view, { group: null, mesh: null, textured: null, guide: null, quality: null });
  studio.meshLoaded = false;
}

async function showResult(j) {
  stopCloth();
  clearView();
  view.job = j;
  $('viewer-block').hidden = false;
  const files = `/api/jobs/${j.id}/files`;
  $('input-image').src = `${files}/input.png`;
  $('loss-plot').src = `${files}/loss.svg`;
  const dl = $('downloads');
  dl.textContent = 'Download: ';
  for (const f of ['garment.glb', 'garment.obj', 'garment.mtl', 'texture.png', 'report.json', 'report.html']) {
    if (!j.files.includes(f)) continue;
    const a = document.createElement('a');
    a.href = `${files}/${f}`;
    a.download = f;
    a.textContent = f;
    dl.appendChild(a);
  }
  const gltf = await new GLTFLoader().loadAsync(`${files}/garment.glb`);
  if (studio.jobId !== j.id) return;
  let mesh = null;
  gltf.scene.traverse((o) => { if (o.isMesh && !mesh) mesh = o; });
  mesh.material.side = THREE.DoubleSide;
  view.group = new THREE.Group();
  view.mesh = new THREE.Mesh(mesh.geometry, mesh.material);
  view.textured = { geometry: mesh.geometry, material: mesh.material };
  view.group.add(view.mesh);
  if (j.files.includes('guide.obj')) {
    const guide = await new OBJLoader().loadAsync(`${files}/guide.obj`);
    guide.traverse((o) => {
      if (o.isMesh) o.material = new THREE.MeshBasicMaterial({ color: 0xe67e22, wireframe: true, transparent: true, opacity: 0.35 });
    });
    guide.visible = $('show-guide').checked;
    view.guide = guide;
    view.group.add(guide);
  }
  scene.add(view.group);
  applyMode();
  frameObject(view.mesh);
  studio.meshLoaded = true;
  const report = await (await fetch(`${files}/report.json`)).json();
  const rows = [
    ['template', report.template],
    ['silhouette IoU', report.fit && report.fit.silhouette_iou],
    ['texture MAE', report.fit && report.fit.texture_mae],
    ['stop', report.stop_reason],
    ['mask', report.mask_method],
  ];
  const t = $('report');
  t.textContent = '';
  for (const [k, v] of rows) {
    if (v === undefined || v === null) continue;
    const tr = t.insertRow();
    tr.insertCell().textContent = k;
    tr.insertCell().textContent = typeof v === 'number' ? v.toFixed(3) : String(v);
  }
}

// ---------------------------------------------------------------- touch the cloth
// The simulation runs in the server; frames arrive as binary chunks on one streamed response:
// uint32 frame, uint32 vertex count, float32 step ms, uint32 moving vertices, then 3 float32 per
// vertex. The page shows the garment's corners (UV seams kept) and maps them to welded vertices.
const cloth = { session: null, abort: null, geometry: null, corner: null, mesh: null, positions: null,
  dragging: -1, plane: new THREE.Plane(), lastPost: 0 };

async function startCloth() {
  const j = view.job;
  const res = await fetch(`/api/jobs/${j.id}/cloth`, { method: 'POST' });
  const s = await res.json();
  if (!res.ok) { $('cloth-info').textContent = s.error; return; }
  cloth.session = s.session;
  cloth.corner = Int32Array.from(s.corners);
  const n = cloth.corner.length;
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.BufferAttribute(new Float32Array(n * 3), 3));
  if (s.uvs) g.setAttribute('uv', new THREE.BufferAttribute(Float32Array.from(s.uvs), 2));
  cloth.geometry = g;
  cloth.positions = Float32Array.from(s.positions);
  updateClothGeometry();
  const mat = view.textured.material.clone();
  mat.side = THREE.DoubleSide;
  cloth.mesh = new THREE.Mesh(g, mat);
  view.group.visible = false;
  scene.add(cloth.mesh);
  if (s.body) {
    const bg = new THREE.BufferGeometry();
    bg.setAttribute('position', new THREE.BufferAttribute(Float32Array.from(s.body.positions), 3));
    bg.setIndex(s.body.faces);
    bg.computeVertexNormals();
    cloth.body = new THREE.Mesh(bg, new THREE.MeshLambertMaterial({ color: 0xc8b4a0 }));
    scene.add(cloth.body);
  }
  frameObject(cloth.mesh);
  studio.cloth = { session: s.session, framesReceived: 0, framesRendered: 0, started: performance.now(), moving: -1,
    lastFrame: -1, vertices: s.vertices, body: !!s.body, pinned: s.pinned.length };
  $('touch').classList.add('active');
  streamFrames(s.session);
}

function updateClothGeometry() {
  const p = cloth.geometry.attributes.position.array, q = cloth.positions, c = cloth.corner;
  for (let i = 0; i < c.length; ++i) {
    const w = 3 * c[i];
    p[3 * i] = q[w]; p[3 * i + 1] = q[w + 1]; p[3 * i + 2] = q[w + 2];
  }
  cloth.geometry.attributes.position.needsUpdate = true;
  cloth.geometry.computeVertexNormals();
  cloth.geometry.computeBoundingSphere();
  cloth.dirty = true;
}

async function streamFrames(session) {
  cloth.abort = new AbortController();
  let res;
  try {
    res = await fetch(`/api/cloth/${session}/frames`, { signal: cloth.abort.signal });
  } catch (e) { return; }
  const reader = res.body.getReader();
  let buf = new Uint8Array(0);
  try {
    for (;;) {
      const { value, done } = await reader.read();
      if (done) break;
      const merged = new Uint8Array(buf.length + value.length);
      merged.set(buf); merged.set(value, buf.length);
      buf = merged;
      let off = 0;
      let latest = null;
      while (buf.length - off >= 16) {
        const dv = new DataView(buf.buffer, buf.byteOffset + off);
        const n = dv.getUint32(4, true);
        const size = 16 + 12 * n;
        if (buf.length - off < size) break;
        latest = { frame: dv.getUint32(0, true), ms: dv.getFloat32(8, true), moving: dv.getUint32(12, true), off, n };
        studio.cloth.framesReceived++;
        off += size;
      }
      if (latest) {
        // Only the newest complete frame is drawn.
        const start = latest.off + 16;
        cloth.positions = new Float32Array(buf.slice(start, start + 12 * latest.n).buffer);
        studio.cloth.lastFrame = latest.frame;
        studio.cloth.moving = latest.moving;
        studio.cloth.stepMs = latest.ms;
        updateClothGeometry();
      }
      buf = buf.slice(off);
    }
  } catch (e) { /* aborted */ }
}

function stopCloth() {
  if (!cloth.session) return;
  if (cloth.abort) cloth.abort.abort();
  fetch(`/api/cloth/${cloth.session}`, { method: 'DELETE' });
  scene.remove(cloth.mesh);
  if (cloth.body) scene.remove(cloth.body);
  cloth.session = null; cloth.mesh = null; cloth.body = null;
  if (view.group) view.group.visible = true;
  $('touch').classList.remove('active');
  $('cloth-info').textContent = '';
}

$('touch').addEventListener('click', () => { if (cloth.session) stopCloth(); else startCloth(); });

const raycaster = new THREE.Raycaster();
function pointerRay(e) {
  const r = canvas.getBoundingClientRect();
  const ndc = new THREE.Vector2(((e.clientX - r.left) / r.width) * 2 - 1, -((e.clientY - r.top) / r.height) * 2 + 1);
  raycaster.setFromCamera(ndc, camera);
}
function postGrab(target) {
  const now = performance.now();
  if (now - cloth.lastPost < 25) return;
  cloth.lastPost = now;
  fetch(`/api/cloth/${cloth.session}/grab`, { method: 'POST', headers: { 'Content-Type': 'application/json' },
    body: JSON.stringify({ vertex: cloth.dragging, target: [target.x, target.y, target.z] }) });
}
canvas.addEventListener('pointerdown', (e) => {
  if (!cloth.session) return;
  pointerRay(e);
  const hit = raycaster.intersectObject(cloth.mesh)[0];
  if (!hit) return;
  // The nearest corner of the hit face, as a welded vertex.
  const f = hit.face;
  let best = f.a, bestD = Infinity;
  for (const k of [f.a, f.b, f.c]) {
    const w = cloth.corner[k];
    const d = new THREE.Vector3(cloth.positions[3 * w], cloth.positions[3 * w + 1], cloth.positions[3 * w + 2]).distanceTo(hit.point);
    if (d < bestD) { bestD = d; best = k; }
  }
  cloth.dragging = cloth.corner[best];
  cloth.plane.setFromNormalAndCoplanarPoint(camera.getWorldDirection(new THREE.Vector3()).negate(), hit.point);
  controls.enabled = false;
  canvas.setPointerCapture(e.pointerId);
  cloth.lastPost = 0;
  postGrab(hit.point);
});
canvas.addEventListener('pointermove', (e) => {
  if (cloth.dragging < 0) return;
  pointerRay(e);
  const p = new THREE.Vector3();
  if (raycaster.ray.intersectPlane(cloth.plane, p)) postGrab(p);
});
function endDrag() {
  if (cloth.dragging < 0) return;
  cloth.dragging = -1;
  controls.enabled = true;
  fetch(`/api/cloth/${cloth.session}/release`, { method: 'POST' });
}
canvas.addEventListener('pointerup', endDrag);
canvas.addEventListener('pointercancel', endDrag);

function animate() {
  requestAnimationFrame(animate);
  controls.update();
  renderer.render(scene, camera);
  studio.framesRendered++;
  if (cloth.session && cloth.dirty) {
    cloth.dirty = false;
    studio.cloth.framesRendered++;
    const secs = (performance.now() - studio.cloth.started) / 1000;
    $('cloth-info').textContent = `${studio.cloth.vertices} vertices, ${(studio.cloth.framesReceived / secs).toFixed(0)} frames/s`;
  }
}
animate();

// Helpers for the browser tests: screen position of a welded vertex and current positions.
studio.clothPositions = () => (cloth.positions ? Array.from(cloth.positions) : null);
studio.screenOf = (w) => {
  const v = new THREE.Vector3(cloth.positions[3 * w], cloth.positions[3 * w + 1], cloth.positions[3 * w + 2]).project(camera);
  const r = canvas.getBoundingClientRect();
  return { x: r.left + (v.x + 1) / 2 * r.width, y: r.top + (1 - v.y) / 2 * r.height };
};

loadTemplates();
refreshJobs();
