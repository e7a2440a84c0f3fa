// d2m's web page: upload a song, follow the job, then play the dance in sync with the song. The audio
// element is the clock: every frame the dancer is posed at audio.currentTime, so pause, seek and rate
// changes move it with the music.
import * as THREE from '/vendor/three/build/three.module.js';
import { BVHLoader } from '/vendor/three/examples/jsm/loaders/BVHLoader.js';
import { OrbitControls } from '/vendor/three/examples/jsm/controls/OrbitControls.js';
import { GLTFLoader } from '/vendor/three/examples/jsm/loaders/GLTFLoader.js';

const $ = (id) => document.getElementById(id);
const state = { job: null, analysis: null, variation: 1, mixer: null, figure: null, pollTimer: null, character: null, bvhBones: null, scale: 1 };
const setPageState = (s) => { document.body.dataset.state = s; };

function showError(message) {
  const e = $('error');
  e.textContent = message;
  e.hidden = !message;
  if (message) setPageState('failed');
}

async function fetchJson(url, options) {
  const r = await fetch(url, options);
  const body = await r.json().catch(() => ({}));
  if (!r.ok) throw new Error(body.error || `${r.status} ${r.statusText}`);
  return body;
}

// ---- the form ----------------------------------------------------------------------------------

async function initForm() {
  const [health, motions] = await Promise.all([fetchJson('/api/health'), fetchJson('/api/motions')]);
  $('formats').textContent = `Formats: ${health.formats.join(', ')}. Up to ${health.max_upload_mb} MB and ${Math.round(health.max_song_s / 60)} minutes.`;
  $('variations').max = health.max_variations;
  for (const m of motions) {
    const o = document.createElement('option');
    o.value = m.name;
    o.textContent = `${m.name} (${m.clips} clips, ${Math.round(m.seconds)} s)`;
    o.selected = m.default;
    $('motions').appendChild(o);
  }
  const input = $('audio-input');
  const zone = $('drop-zone');
  const chosen = () => {
    const f = input.files[0];
    $('drop-text').textContent = f ? f.name : 'Drop a song here, or click to choose one';
    $('submit').disabled = !f;
  };
  input.addEventListener('change', chosen);
  zone.addEventListener('dragover', (ev) => { ev.preventDefault(); zone.classList.add('over'); });
  zone.addEventListener('dragleave', () => zone.classList.remove('over'));
  zone.addEventListener('drop', (ev) => {
    ev.preventDefault();
    zone.classList.remove('over');
    if (ev.dataTransfer.files.length) { input.files = ev.dataTransfer.files; chosen(); }
  });
  $('upload-form').addEventListener('submit', (ev) => { ev.preventDefault(); upload(); });
}

function upload() {
  const data = new FormData();
  data.append('audio', $('audio-input').files[0]);
  data.append('motions', $('motions').value);
  data.append('seed', $('seed').value);
  data.append('variations', $('variations').value);
  // Left empty, the tracker's own range.
  if ($('min-bpm').value) data.append('min_bpm', $('min-bpm').value);
  if ($('max-bpm').value) data.append('max_bpm', $('max-bpm').value);
  showError('');
  $('submit').disabled = true;
  setProgress(0, 'uploading');
  setPageState('working');
  const xhr = new XMLHttpRequest();
  xhr.open('POST', '/api/jobs');
  xhr.upload.onprogress = (ev) => { if (ev.lengthComputable) setProgress(ev.loaded / ev.total, 'uploading'); };
  xhr.onload = () => {
    $('submit').disabled = false;
    let body = {};
    try { body = JSON.parse(xhr.responseText); } catch (e) { /* not JSON */ }
    if (xhr.status !== 202) {
      $('progress').hidden = true;
      showError(body.error || `upload failed: ${xhr.status}`);
      return;
    }
    history.pushState({}, '', body.page_url);
    remember(body.id, $('audio-input').files[0].name);
    follow(body.id);
  };
  xhr.onerror = () => { $('submit').disabled = false; showError('the upload did not reach the server'); };
  xhr.send(data);
}

function setProgress(fraction, text) {
  $('progress').hidden = false;
  $('progress-bar').value = fraction;
  $('progress-text').textContent = `${text} ${Math.round(fraction * 100)} %`;
}

// ---- following a job -----------------------------------------------------------------------------

async function follow(id) {
  clearTimeout(state.pollTimer);
  let job;
  try {
    job = await fetchJson(`/api/jobs/${id}`);
  } catch (e) {
    showError(`This dance is not on the server: ${e.message}`);
    return;
  }
  if (job.state === 'queued') setProgress(0, job.queue_position ? `queued, number ${job.queue_position}` : 'queued');
  else if (job.state === 'running') setProgress(job.progress, job.stage);
  if (job.state === 'failed') {
    $('progress').hidden = true;
    showError(`The dance failed: ${job.error}`);
    return;
  }
  if (job.state !== 'done') {
    setPageState('working');
    state.pollTimer = setTimeout(() => follow(id), 400);
    return;
  }
  $('progress').hidden = true;
  await showResult(job);
}

async function showResult(job) {
  state.job = job;
  state.analysis = await fetchJson(job.files.analysis);
  $('result').hidden = false;
  $('result-title').textContent = `${job.song_name} — ${job.motions}, seed ${job.seed}`;
  $('share-link').href = job.page_url;
  $('share-link').textContent = location.origin + job.page_url;
  const audio = $('audio');
  if (!audio.src.endsWith(job.song_url)) audio.src = job.song_url;
  const buttons = $('variation-buttons');
  buttons.textContent = '';
  for (let k = 1; k <= job.variations; ++k) {
    const b = document.createElement('button');
    b.type = 'button';
    b.className = 'secondary';
    b.textContent = String(k);
    b.dataset.variation = String(k);
    b.addEventListener('click', () => loadVariation(k));
    buttons.appendChild(b);
  }
  drawTimeline();
  await loadVariation(1);
  setPageState('ready');
}

function updateDownloads() {
  const job = state.job, k = state.variation;
  const d = $('downloads');
  d.textContent = '';
  const link = (href, text, download) => {
    const a = document.createElement('a');
    a.href = href;
    a.textContent = text;
    if (download) a.download = download;
    d.appendChild(a);
    return a;
  };
  const stem = job.song_name.replace(/\.[^.]*$/, '').replace(/[^A-Za-z0-9_-]/g, '_');
  link(job.files.dances[k - 1], `BVH (variation ${k})`, `${stem}-dance-${k}.bvh`).id = 'download-bvh';
  link(job.files.reports[k - 1], 'report JSON', `${stem}-report-${k}.json`);
  link(job.files.analysis, 'analysis JSON', `${stem}-analysis.json`);
  for (const f of job.files.figures) link(f.url, `${f.name}.png`, `${stem}-${f.name}.png`);
}

// ---- the 3D viewer ---------------------------------------------------------------------------------

let renderer = null, scene, camera, controls;

function initViewer() {
  const canvas = $('viewer');
  renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  scene = new THREE.Scene();
  scene.background = new THREE.Color(0x0d0f14);
  // The native viewer's stage lights: a warm key from the front, a cool rim from behind.
  scene.add(new THREE.HemisphereLight(0xdfe6ff, 0x202028, 0.6));
  const key = new THREE.DirectionalLight(0xfff0dc, 0.9);
  key.position.set(-1, 2, 1.8);
  scene.add(key);
  const rim = new THREE.DirectionalLight(0x8cb4ff, 0.8);
  rim.position.set(0.5, 1.5, -2);
  scene.add(rim);
  camera = new THREE.PerspectiveCamera(40, 16 / 9, 0.01, 1e5);
  controls = new OrbitControls(camera, canvas);
  const resize = () => {
    const w = canvas.clientWidth, h = canvas.clientHeight;
    if (w && h && (canvas.width !== Math.floor(w * renderer.getPixelRatio()))) {
      renderer.setSize(w, h, false);
      camera.aspect = w / h;
      camera.updateProjectionMatrix();
    }
  };
  const frame = () => {
    resize();
    if (state.mixer) state.mixer.setTime($('audio').currentTime);
    poseCharacter();
    controls.update();
    renderer.render(scene, camera);
    drawPlayhead();
    requestAnimationFrame(frame);
  };
  requestAnimationFrame(frame);
}

// A bone is a capsule from its joint to each child joint, parented to the bone so it moves with it.
function dress(skeleton, radius) {
  const skin = new THREE.MeshStandardMaterial({ color: 0xff8c3a, roughness: 0.6 });
  const joint = new THREE.MeshStandardMaterial({ color: 0xffc890, roughness: 0.5 });
  const up = new THREE.Vector3(0, 1, 0);
  const limb = new THREE.CylinderBufferGeometry(1, 1, 1, 10);
  const ball = new THREE.SphereBufferGeometry(1, 12, 8);
  for (const bone of skeleton.bones) {
    const j = new THREE.Mesh(ball, joint);
    j.scale.setScalar(radius * 1.25);
    bone.add(j);
    for (const child of bone.children) {
      if (!child.isBone) continue;
      const v = child.position.clone();
      const len = v.length();
      if (len < 1e-6) continue;
      const m = new THREE.Mesh(limb, skin);
      m.scale.set(radius, len, radius);
      m.position.copy(v).multiplyScalar(0.5);
      m.quaternion.setFromUnitVectors(up, v.normalize());
      bone.add(m);
    }
  }
}

// ---- the character ---------------------------------------------------------------------------------
// d2m's default character (data/characters/mannequin.glb, the file the native viewer draws), a glTF
// skinned to the canonical humanoid: its bones have the humanoid's names and rest in the T-pose, as
// the dance BVH the server writes does, so each bone takes the BVH bone's rotation as it is; the hips
// take its position scaled from the dance's legs to the character's.

const legLength = (byName) => ['LeftUpperLeg', 'LeftLowerLeg', 'LeftFoot']
  .reduce((sum, n) => sum + (byName[n] ? byName[n].position.length() : 0), 0);

function loadCharacter(url) {
  return new Promise((resolve) => {
    new GLTFLoader().load(url, (gltf) => {
      const bones = {};
      gltf.scene.traverse((o) => {
        if (o.isBone) bones[o.name] = o;
        if (o.isSkinnedMesh) o.frustumCulled = false;  // its bounds are the rest pose's
      });
      if (!bones.Hips) { resolve(null); return; }
      resolve({ root: gltf.scene, bones, legs: legLength(bones) });
    }, undefined, () => resolve(null));
  });
}

function poseCharacter() {
  const c = state.character, src = state.bvhBones;
  if (!c || !src || !c.root.parent) return;
  for (const [name, bone] of Object.entries(c.bones)) {
    const s = src[name];
    if (s) bone.quaternion.copy(s.quaternion);
  }
  if (src.Hips) c.bones.Hips.position.copy(src.Hips.position).multiplyScalar(state.scale);
}

function loadVariation(k) {
  state.variation = k;
  for (const b of $('variation-buttons').children) b.classList.toggle('active', b.dataset.variation === String(k));
  updateDownloads();
  if (!renderer) return Promise.resolve();
  const url = state.job.files.dances[k - 1];
  return new Promise((resolve, reject) => {
    new BVHLoader().load(url, async (result) => {
      if (state.characterUrl === undefined) state.characterUrl = (await fetchJson('/api/health').catch(() => ({}))).character || '';
      if (state.character === null && state.characterUrl) state.character = await loadCharacter(state.characterUrl);
      if (state.figure) scene.remove(state.figure);
      const root = result.skeleton.bones[0];
      const group = new THREE.Group();
      group.add(root);
      scene.add(group);
      // The skeleton helper carries the skeleton the clip's ".bones[NAME]" tracks bind to, as in
      // three.js's own BVH example.
      const helper = new THREE.SkeletonHelper(root);
      helper.skeleton = result.skeleton;
      group.add(helper);
      const firstFigure = !state.figure;
      state.figure = group;
      state.mixer = new THREE.AnimationMixer(helper);
      const action = state.mixer.clipAction(result.clip);
      action.setLoop(THREE.LoopOnce);
      action.clampWhenFinished = true;
      action.play();
      // Framed on the first frame's pose (the rest pose may stand anywhere).
      state.mixer.setTime(0);
      group.updateMatrixWorld(true);
      const box = new THREE.Box3();
      const p = new THREE.Vector3();
      for (const b of result.skeleton.bones) box.expandByPoint(b.getWorldPosition(p));
      const size = box.getSize(new THREE.Vector3());
      const height = Math.max(size.y, 1e-3);
      const byName = {};
      for (const b of result.skeleton.bones) byName[b.name] = b;
      const c = state.character;
      if (c && byName.Hips && legLength(byName) > 0) {
        // The character dances; the BVH skeleton only drives it.
        state.bvhBones = byName;
        state.scale = c.legs / legLength(byName);
        group.add(c.root);
        helper.visible = false;  // its lines would show through the body
        poseCharacter();
        $('viewer').dataset.character = state.characterUrl;
      } else {
        state.bvhBones = null;
        dress(result.skeleton, height * 0.03);
        $('viewer').dataset.character = '';
      }
      const floor = new THREE.GridHelper(height * 10, 20, 0x555a66, 0x2c303a);
      floor.position.y = box.min.y;
      group.add(floor);
      const center = box.getCenter(new THREE.Vector3());
      if (firstFigure) {
        camera.position.set(center.x, center.y + height * 0.1, center.z + height * 2.1);
        controls.target.copy(center);
        camera.near = height * 0.01;
        camera.far = height * 100;
        camera.updateProjectionMatrix();
      }
      $('viewer').dataset.dance = url;
      resolve();
    }, undefined, (err) => { showError(`cannot load the dance: ${err}`); reject(err); });
  });
}

// ---- the timeline ----------------------------------------------------------------------------------

let timelineLayer = null;

function drawTimeline() {
  const a = state.analysis;
  const canvas = $('timeline');
  const w = canvas.clientWidth || 1000, h = canvas.height;
  canvas.width = w;
  const layer = document.createElement('canvas');
  layer.width = w;
  layer.height = h;
  const g = layer.getContext('2d');
  const x = (t) => (t / a.duration_s) * w;
  g.fillStyle = '#0d0f14';
  g.fillRect(0, 0, w, h);
  const hues = {};
  for (const s of a.segments) {
    if (!(s.label in hues)) hues[s.label] = (Object.keys(hues).length * 67) % 360;
    g.fillStyle = `hsla(${hues[s.label]}, 55%, 45%, 0.35)`;
    g.fillRect(x(s.start_s), 0, x(s.end_s) - x(s.start_s), 22);
    g.fillStyle = '#e8e8ee';
    g.font = '12px system-ui, sans-serif';
    g.fillText(`${s.label} ${Math.round(s.intensity_db)} dB`, x(s.start_s) + 4, 15);
  }
  const v = a.intensity_curve.values;
  if (v.length > 1) {
    const sorted = [...v].sort((p, q) => p - q);
    const lo = sorted[Math.floor(sorted.length * 0.05)], hi = sorted[sorted.length - 1];
    g.beginPath();
    g.moveTo(0, h);
    v.forEach((db, i) => g.lineTo(x(i * a.intensity_curve.hop_s), h - 4 - (h - 34) * Math.min(1, Math.max(0, (db - lo) / Math.max(1e-6, hi - lo)))));
    g.lineTo(x((v.length - 1) * a.intensity_curve.hop_s), h);
    g.closePath();
    g.fillStyle = 'rgba(255, 140, 58, 0.25)';
    g.fill();
  }
  const downbeats = new Set(a.downbeats.map((t) => t.toFixed(4)));
  let ticks = 0, bars = 0;
  for (const t of a.beats) {
    const down = downbeats.has(t.toFixed(4));
    g.fillStyle = down ? '#ffffff' : '#8a91a0';
    g.fillRect(Math.round(x(t)), down ? 24 : 40, 1, down ? 28 : 12);
    ++ticks;
    bars += down;
  }
  canvas.dataset.beats = String(ticks);
  canvas.dataset.downbeats = String(bars);
  canvas.dataset.segments = String(a.segments.length);
  timelineLayer = layer;
  canvas.onclick = (ev) => {
    const r = canvas.getBoundingClientRect();
    $('audio').currentTime = ((ev.clientX - r.left) / r.width) * a.duration_s;
  };
  drawPlayhead();
}

function drawPlayhead() {
  if (!timelineLayer || !state.analysis) return;
  const canvas = $('timeline');
  const g = canvas.getContext('2d');
  g.drawImage(timelineLayer, 0, 0);
  const px = ($('audio').currentTime / state.analysis.duration_s) * canvas.width;
  g.fillStyle = '#ff8c3a';
  g.fillRect(Math.round(px) - 1, 0, 2, canvas.height);
}

// ---- recent jobs (kept in this browser only: job ids are the only key to a dance) ------------------

function remember(id, name) {
  const list = JSON.parse(localStorage.getItem('d2m.recent') || '[]').filter((j) => j.id !== id);
  list.unshift({ id, name, at: Date.now() });
  localStorage.setItem('d2m.recent', JSON.stringify(list.slice(0, 20)));
  showRecent();
}

function showRecent() {
  const ul = $('recent');
  ul.textContent = '';
  const list = JSON.parse(localStorage.getItem('d2m.recent') || '[]');
  if (!list.length) ul.innerHTML = '<li class="hint">none yet</li>';
  for (const j of list) {
    const li = document.createElement('li');
    const a = document.createElement('a');
    a.href = `/jobs/${j.id}`;
    a.textContent = j.name;
    li.appendChild(a);
    li.append(` — ${new Date(j.at).toLocaleString()}`);
    ul.appendChild(li);
  }
}

// ---- start -------------------------------------------------------------------------------------------

window.addEventListener('resize', () => { if (state.analysis) drawTimeline(); });
window.addEventListener('popstate', () => route());

function route() {
  const m = location.pathname.match(/^\/jobs\/([0-9a-f]{32})$/);
  if (m) follow(m[1]);
}

setPageState('idle');
try {
  initViewer();
} catch (e) {
  renderer = null;
  $('viewer-missing').hidden = false;
  $('viewer-missing').textContent = `No 3D viewer: ${e.message}`;
}
showRecent();
initForm().catch((e) => showError(`The server did not answer: ${e.message}`));
route();
