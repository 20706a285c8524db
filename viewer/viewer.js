// priortrack 3D viewer (track/viewer.h): skeletons on a ground grid, a timeline, the camera view
// with the 2D observations (and video), the latent trajectory and the per-frame error.
// Inlined into view.html as an ES module; three.js comes from the two base64 script elements
// as blob-URL modules, so that the page works from file:// with no network.

function decodeText(id) {
  const b64 = document.getElementById(id).textContent.trim();
  const bin = atob(b64);
  const bytes = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; ++i) bytes[i] = bin.charCodeAt(i);
  return new TextDecoder().decode(bytes);
}

async function loadThree() {
  const coreUrl = URL.createObjectURL(new Blob([decodeText('three-core')], { type: 'text/javascript' }));
  const moduleText = decodeText('three-module').split('./three.core.js').join(coreUrl);
  const moduleUrl = URL.createObjectURL(new Blob([moduleText], { type: 'text/javascript' }));
  return import(moduleUrl);
}

function setStatus(text) {
  if (window.__priortrackErrors.length) return;  // the first error stays visible
  document.title = 'priortrack-viewer: ' + text;
  document.getElementById('status').textContent = document.title;
}

const data = JSON.parse(document.getElementById('priortrack-data').textContent);
const THREE = await loadThree();

// ---- world frame: mm with data.up as up -> metres with +Y up ---------------------------------
const up = new THREE.Vector3(...data.up).normalize();
const toPage = new THREE.Quaternion().setFromUnitVectors(up, new THREE.Vector3(0, 1, 0));
const tmp = new THREE.Vector3();
function pagePoint(flat, offset, out) {
  return out.set(flat[offset], flat[offset + 1], flat[offset + 2]).multiplyScalar(0.001).applyQuaternion(toPage);
}

const motions = data.motions;
const duration = Math.max(...motions.map((m) => m.frames / m.fps));
const frameOf = (m, t) => Math.max(0, Math.min(m.frames - 1, Math.floor(t * m.fps + 1e-6)));

// Ground height and horizontal centre of every motion (its lowest joint over all frames).
for (const m of motions) {
  const J = m.parents.length;
  let low = Infinity;
  const centre = new THREE.Vector3();
  for (let f = 0; f < m.frames; ++f) {
    for (let j = 0; j < J; ++j) low = Math.min(low, pagePoint(m.positions, (f * J + j) * 3, tmp).y);
    centre.add(pagePoint(m.positions, f * J * 3, tmp));
  }
  m.ground = low;
  m.centre = centre.multiplyScalar(1 / m.frames);
}
const ground = Math.min(...motions.map((m) => m.ground));

// ---- scene -------------------------------------------------------------------------------------
const host = document.getElementById('view3d');
const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
renderer.setPixelRatio(window.devicePixelRatio || 1);
host.appendChild(renderer.domElement);
const scene = new THREE.Scene();
scene.background = new THREE.Color(0x15181d);
const camera = new THREE.PerspectiveCamera(45, 1, 0.01, 200);
const grid = new THREE.GridHelper(20, 40, 0x4b5563, 0x2d3440);
grid.position.y = ground;
scene.add(grid);

for (const m of motions) {
  const J = m.parents.length;
  const bones = [];
  for (let j = 0; j < J; ++j) if (m.parents[j] >= 0) bones.push([m.parents[j], j]);
  m.bones = bones;
  const color = new THREE.Color(m.color);
  const lineGeometry = new THREE.BufferGeometry();
  lineGeometry.setAttribute('position', new THREE.BufferAttribute(new Float32Array(bones.length * 6), 3));
  m.lines = new THREE.LineSegments(lineGeometry, new THREE.LineBasicMaterial({ color }));
  const pointGeometry = new THREE.BufferGeometry();
  pointGeometry.setAttribute('position', new THREE.BufferAttribute(new Float32Array(J * 3), 3));
  m.points = new THREE.Points(pointGeometry, new THREE.PointsMaterial({ color, size: 7, sizeAttenuation: false }));
  // Bones as tubes: visible at any screen size (WebGL lines are one pixel wide).
  m.tubes = [];
  const tubeMaterial = new THREE.MeshBasicMaterial({ color });
  const tubeGeometry = new THREE.CylinderGeometry(0.018, 0.018, 1, 8, 1);
  tubeGeometry.translate(0, 0.5, 0);
  for (let b = 0; b < bones.length; ++b) {
    const tube = new THREE.Mesh(tubeGeometry, tubeMaterial);
    m.tubes.push(tube);
    scene.add(tube);
  }
  m.offset = new THREE.Vector3();
  scene.add(m.lines, m.points);
}

const initialAzimuth = 0.9;
function layout(sideBySide) {
  // Overlaid: every motion in its own place; side by side: centres 1.2 m apart across the
  // initial view direction, around the first motion's centre.
  const across = new THREE.Vector3(Math.cos(initialAzimuth), 0, -Math.sin(initialAzimuth));
  motions.forEach((m, i) => {
    m.offset.set(0, 0, 0);
    if (sideBySide) {
      m.offset.copy(motions[0].centre).sub(m.centre).addScaledVector(across, (i - (motions.length - 1) / 2) * 1.2);
      m.offset.y = 0;
    }
  });
}
const layoutSelect = document.getElementById('layout');
layoutSelect.value = data.side_by_side ? 'side' : 'overlay';
layout(data.side_by_side);
layoutSelect.addEventListener('change', () => { layout(layoutSelect.value === 'side'); draw(); });

const yAxis = new THREE.Vector3(0, 1, 0);
const a = new THREE.Vector3(), b = new THREE.Vector3();
function poseSkeleton(m, f) {
  const J = m.parents.length;
  const pos = m.points.geometry.attributes.position;
  for (let j = 0; j < J; ++j) {
    pagePoint(m.positions, (f * J + j) * 3, a).add(m.offset);
    pos.setXYZ(j, a.x, a.y, a.z);
  }
  pos.needsUpdate = true;
  const line = m.lines.geometry.attributes.position;
  m.bones.forEach(([p, c], k) => {
    a.fromBufferAttribute(pos, p);
    b.fromBufferAttribute(pos, c);
    line.setXYZ(2 * k, a.x, a.y, a.z);
    line.setXYZ(2 * k + 1, b.x, b.y, b.z);
    const tube = m.tubes[k];
    const length = a.distanceTo(b);
    tube.visible = length > 1e-6;
    if (tube.visible) {
      tube.position.copy(a);
      tube.quaternion.setFromUnitVectors(yAxis, b.clone().sub(a).divideScalar(length));
      tube.scale.set(1, length, 1);
    }
  });
  line.needsUpdate = true;
  m.lines.geometry.computeBoundingSphere();
  m.points.geometry.computeBoundingSphere();
}

// ---- orbit camera --------------------------------------------------------------------------
const orbit = { azimuth: initialAzimuth, elevation: 0.25, distance: 4.5, target: new THREE.Vector3() };
function placeCamera() {
  const ce = Math.cos(orbit.elevation);
  camera.position.set(
    orbit.target.x + orbit.distance * ce * Math.sin(orbit.azimuth),
    orbit.target.y + orbit.distance * Math.sin(orbit.elevation),
    orbit.target.z + orbit.distance * ce * Math.cos(orbit.azimuth));
  camera.lookAt(orbit.target);
}
let drag = null;
renderer.domElement.addEventListener('pointerdown', (e) => { drag = { x: e.clientX, y: e.clientY }; });
window.addEventListener('pointerup', () => { drag = null; });
window.addEventListener('pointermove', (e) => {
  if (!drag) return;
  orbit.azimuth -= (e.clientX - drag.x) * 0.01;
  orbit.elevation = Math.max(-0.2, Math.min(1.45, orbit.elevation + (e.clientY - drag.y) * 0.01));
  drag = { x: e.clientX, y: e.clientY };
  draw();
});
renderer.domElement.addEventListener('wheel', (e) => {
  e.preventDefault();
  orbit.distance = Math.max(0.5, Math.min(40, orbit.distance * Math.exp(e.deltaY * 0.001)));
  draw();
}, { passive: false });

// ---- legend and error ----------------------------------------------------------------------
const legend = document.getElementById('legend');
for (const m of motions) {
  const row = document.createElement('div');
  row.innerHTML = '<span class="swatch"></span><span class="label"></span> <span class="err"></span>';
  row.querySelector('.swatch').style.background = m.color;
  row.querySelector('.label').textContent = m.label + (motions.indexOf(m) === data.truth ? ' (truth)' : '');
  m.errorText = row.querySelector('.err');
  legend.appendChild(row);
}

// ---- camera view: 2D observations, projected skeletons, video ---------------------------
const obs = data.observations;
const camView = document.getElementById('camview');
const camCanvas = document.getElementById('camcanvas');
const video = document.getElementById('video');
if (obs) {
  const c = obs.camera;
  const w = 320, h = Math.round(320 * c.height / c.width);
  camView.hidden = false;
  camView.style.width = w + 'px';
  camView.style.height = h + 'px';
  camCanvas.width = w;
  camCanvas.height = h;
  if (data.video) {
    video.src = data.video;
    video.hidden = false;
    video.addEventListener('seeked', () => drawCamera());
  }
}
function project(c, flat, offset) {
  const x = flat[offset], y = flat[offset + 1], z = flat[offset + 2];
  const R = c.R;
  const xc = R[0] * x + R[1] * y + R[2] * z + c.t[0];
  const yc = R[3] * x + R[4] * y + R[5] * z + c.t[1];
  const zc = R[6] * x + R[7] * y + R[8] * z + c.t[2];
  if (zc <= 1) return null;
  return [c.fx * xc / zc + c.cx, c.fy * yc / zc + c.cy];
}
function drawCamera() {
  if (!obs) return;
  const c = obs.camera;
  const ctx = camCanvas.getContext('2d');
  const s = camCanvas.width / c.width;
  ctx.clearRect(0, 0, camCanvas.width, camCanvas.height);
  if (!data.video) {
    ctx.fillStyle = 'rgba(0,0,0,0.35)';
    ctx.fillRect(0, 0, camCanvas.width, camCanvas.height);
  }
  for (const m of motions) {
    const f = frameOf(m, time), J = m.parents.length;
    ctx.strokeStyle = m.color;
    ctx.lineWidth = 2;
    ctx.beginPath();
    for (const [p, q] of m.bones) {
      const u = project(c, m.positions, (f * J + p) * 3), v = project(c, m.positions, (f * J + q) * 3);
      if (!u || !v) continue;
      ctx.moveTo(u[0] * s, u[1] * s);
      ctx.lineTo(v[0] * s, v[1] * s);
    }
    ctx.stroke();
  }
  const f = Math.max(0, Math.min(obs.frames - 1, Math.floor(time * obs.fps + 1e-6)));
  const J = obs.joints.length;
  ctx.fillStyle = '#facc15';
  for (let j = 0; j < J; ++j) {
    const k = (f * J + j) * 3;
    if (obs.points[k + 2] <= 0) continue;
    ctx.beginPath();
    ctx.arc(obs.points[k] * s, obs.points[k + 1] * s, 3, 0, 2 * Math.PI);
    ctx.fill();
  }
}

// ---- latent inset ----------------------------------------------------------------------------
const latent = data.latent;
const latentCanvas = document.getElementById('latentcanvas');
let latentMap = null;
if (latent && latent.training.length && latent.training[0].length >= 1) {
  document.getElementById('latentview').hidden = false;
  const all = latent.training.concat(latent.tracked || []);
  const dim = (r, k) => (k < r.length ? r[k] : 0);
  const xs = all.map((r) => dim(r, 0)), ys = all.map((r) => dim(r, 1));
  const x0 = Math.min(...xs), x1 = Math.max(...xs), y0 = Math.min(...ys), y1 = Math.max(...ys);
  const W = latentCanvas.width, H = latentCanvas.height, pad = 16;
  const scale = Math.min((W - 2 * pad) / Math.max(x1 - x0, 1e-9), (H - 2 * pad) / Math.max(y1 - y0, 1e-9));
  latentMap = (r) => [W / 2 + (dim(r, 0) - (x0 + x1) / 2) * scale, H / 2 - (dim(r, 1) - (y0 + y1) / 2) * scale];
}
function drawLatent() {
  if (!latentMap) return;
  const ctx = latentCanvas.getContext('2d');
  ctx.clearRect(0, 0, latentCanvas.width, latentCanvas.height);
  let row = 0;
  ctx.strokeStyle = '#9ca3af';
  ctx.lineWidth = 1;
  for (const n of latent.lengths) {
    ctx.beginPath();
    for (let i = 0; i < n; ++i) {
      const [x, y] = latentMap(latent.training[row + i]);
      if (i === 0) ctx.moveTo(x, y); else ctx.lineTo(x, y);
    }
    ctx.stroke();
    row += n;
  }
  if (latent.tracked && latent.tracked.length) {
    const m = motions[0];
    ctx.strokeStyle = m.color;
    ctx.lineWidth = 2;
    ctx.beginPath();
    latent.tracked.forEach((r, i) => { const [x, y] = latentMap(r); if (i === 0) ctx.moveTo(x, y); else ctx.lineTo(x, y); });
    ctx.stroke();
    const f = Math.min(latent.tracked.length - 1, frameOf(m, time));
    const [x, y] = latentMap(latent.tracked[f]);
    ctx.fillStyle = '#ffffff';
    ctx.beginPath();
    ctx.arc(x, y, 4, 0, 2 * Math.PI);
    ctx.fill();
  }
}

// ---- timeline --------------------------------------------------------------------------------
let time = 0, playing = true, speed = 1, last = null;
const slider = document.getElementById('time');
const clock = document.getElementById('clock');
const playButton = document.getElementById('play');
const stepSeconds = 1 / Math.max(...motions.map((m) => m.fps));
function setPlaying(p) { playing = p; playButton.innerHTML = p ? '&#10074;&#10074;' : '&#9654;'; last = null; }
function setTime(t) { time = Math.max(0, Math.min(duration, t)); draw(); }
playButton.addEventListener('click', () => setPlaying(!playing));
document.getElementById('step').addEventListener('click', () => { setPlaying(false); setTime(time + stepSeconds); });
document.getElementById('back').addEventListener('click', () => { setPlaying(false); setTime(time - stepSeconds); });
document.getElementById('speed').addEventListener('change', (e) => { speed = Number(e.target.value); });
slider.addEventListener('input', () => { setPlaying(false); setTime(duration * slider.value / 1000); });
window.addEventListener('keydown', (e) => {
  if (e.key === ' ') { setPlaying(!playing); e.preventDefault(); }
  if (e.key === 'ArrowRight') { setPlaying(false); setTime(time + stepSeconds); }
  if (e.key === 'ArrowLeft') { setPlaying(false); setTime(time - stepSeconds); }
});
function readHash() {
  const match = /(?:^#|&)t=([0-9.]+)/.exec(window.location.hash);
  if (match) { setPlaying(false); setTime(Math.min(1, Number(match[1])) * duration); }
}
window.addEventListener('hashchange', readHash);

function resize() {
  const w = host.clientWidth || window.innerWidth, h = host.clientHeight || window.innerHeight - 64;
  renderer.setSize(w, h, false);
  camera.aspect = w / h;
  camera.updateProjectionMatrix();
}
window.addEventListener('resize', () => { resize(); draw(); });

let frames = 0;
function draw() {
  for (const m of motions) poseSkeleton(m, frameOf(m, time));
  // The orbit follows the mean root of the motions as shown, 0.9 m above the ground.
  const m0 = motions[0];
  orbit.target.set(0, 0, 0);
  for (const m of motions) orbit.target.add(pagePoint(m.positions, frameOf(m, time) * m.parents.length * 3, tmp).add(m.offset));
  orbit.target.multiplyScalar(1 / motions.length);
  orbit.target.y = ground + 0.9;
  placeCamera();
  renderer.render(scene, camera);
  slider.value = String(Math.round(1000 * time / duration));
  const parts = [];
  for (const m of motions) {
    if (!m.error_mm) continue;
    const f = frameOf(m, time);
    const e = f < m.error_mm.length ? m.error_mm[f] : NaN;
    m.errorText.textContent = Number.isFinite(e) ? `${e.toFixed(1)} mm (mean ${m.mpjpe_mm.toFixed(1)})` : '';
    parts.push(e);
  }
  clock.textContent = `${time.toFixed(2)} / ${duration.toFixed(2)} s  frame ${frameOf(m0, time)}`;
  if (video && data.video && Math.abs(video.currentTime - time) > 0.02 && video.readyState > 0) video.currentTime = time;
  drawCamera();
  drawLatent();
  ++frames;
  setStatus(`ok frame=${frameOf(m0, time)} time=${time.toFixed(3)} draws=${frames}`);
}

function tick(now) {
  if (playing) {
    if (last !== null) {
      time += (now - last) / 1000 * speed;
      if (time > duration) time = 0;
    }
    last = now;
  }
  draw();
  requestAnimationFrame(tick);
}
resize();
readHash();
draw();
requestAnimationFrame(tick);
