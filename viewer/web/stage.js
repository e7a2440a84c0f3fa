// The page's 3D stage: the dance drawn on a character, or on a troupe of them, clocked by the song's
// audio element (every frame each dancer is posed at audio.currentTime, so pause, seek and rate
// changes move them with the music). The character is the server's default (data/characters/
// mannequin.glb, the native viewer's) or an avatar the user picks from their own disk: it is read in
// the browser, never uploaded.
import * as THREE from '/vendor/three/build/three.module.js';
import { BVHLoader } from '/vendor/three/examples/jsm/loaders/BVHLoader.js';
import { OrbitControls } from '/vendor/three/examples/jsm/controls/OrbitControls.js';
import { loadAvatar, cloneRig, makeStickRig, newPose, mirrorPose, poseRig, AvatarError, BONE_NAMES } from './avatar.js';
import { place, assign, danceOf, readerOf, floorTrack } from './troupe.js';

const $ = (id) => document.getElementById(id);

const stage = {
  renderer: null, scene: null, camera: null, controls: null, floor: null,
  job: null, canonStep: 4, lead: 1, dances: new Map(),
  characters: [],   // [{key, label, rig (the lead's body), clones: []}]; key 'default' is the server's
  chosen: 'default',
  dancers: [],      // [{rig, read, dance, offset, mirror, scale}]
  count: 1, unison: false, framedFor: '', build: 0, vrmUrl: '',
};
const pose = newPose();

// `onFrame` runs after each frame is drawn (the page's playhead).
export function initStage(onFrame) {
  const canvas = $('viewer');
  const renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0x0d0f14);
  // The native viewer's stage lights: a warm key from the front, a cool rim from behind.
  scene.add(new THREE.HemisphereLight(0xdfe6ff, 0x202028, 0.6));
  const key = new THREE.DirectionalLight(0xfff0dc, 0.9);
  key.position.set(-1, 2, 1.8);
  scene.add(key);
  const rim = new THREE.DirectionalLight(0x8cb4ff, 0.8);
  rim.position.set(0.5, 1.5, -2);
  scene.add(rim);
  const camera = new THREE.PerspectiveCamera(40, 16 / 9, 0.01, 1e5);
  const controls = new OrbitControls(camera, canvas);
  Object.assign(stage, { renderer, scene, camera, controls });
  const resize = () => {
    const w = canvas.clientWidth, h = canvas.clientHeight;
    if (w && h && (canvas.width !== Math.floor(w * renderer.getPixelRatio()))) {
      renderer.setSize(w, h, false);
      camera.aspect = w / h;
      camera.updateProjectionMatrix();
    }
  };
  const clock = new THREE.Clock();
  const frame = () => {
    resize();
    poseDancers($('audio').currentTime, Math.min(clock.getDelta(), 0.1));
    controls.update();
    renderer.render(scene, camera);
    onFrame();
    requestAnimationFrame(frame);
  };
  requestAnimationFrame(frame);
}

function poseDancers(t, dt) {
  for (const d of stage.dancers) {
    const len = d.dance.duration;
    d.read(d.offset > 0 && len > 0 ? (t + d.offset) % len : t, pose);
    if (d.mirror) mirrorPose(pose);
    pose.hips.multiplyScalar(d.scale);
    poseRig(d.rig, pose);
  }
  // The lead's VRM keeps its spring bones (hair, clothes) and material animation.
  const lead = stage.dancers[0];
  if (lead && lead.rig.vrm) lead.rig.vrm.update(dt);
  // The camera follows the lead across the floor (orbit and zoom stay the user's).
  if (lead && stage.aim && stage.aim.track) {
    const c = stage.aim.track(t, aimAt).multiplyScalar(lead.scale);
    c.y = stage.aim.y;
    c.z += stage.aim.dz;
    const delta = c.sub(stage.controls.target);
    stage.controls.target.add(delta);
    stage.camera.position.add(delta);
    // The floor under it, moved in whole grid cells so that its lines stay where they are.
    const cell = stage.floor.userData.height / 2;
    const at = stage.controls.target;
    stage.floor.position.set(Math.round(at.x / cell) * cell, 0, Math.round(at.z / cell) * cell);
  }
}
const aimAt = new THREE.Vector3();

// For the page's tests (and the curious, from the console): where dancer i's humanoid bones are now.
window.d2mStage = {
  bones(i = 0) {
    const d = stage.dancers[i];
    if (!d) return null;
    const out = {};
    d.rig.bones.forEach((b, k) => { if (b) out[BONE_NAMES[k]] = b.getWorldPosition(new THREE.Vector3()).toArray(); });
    return out;
  },
};

// ---- the controls: character, dancers, unison --------------------------------------------------------

function setStatus(text, isError) {
  const e = $('avatar-status');
  e.textContent = text;
  e.classList.toggle('error', !!isError);
  $('viewer').dataset.avatarError = isError ? text : '';
}

// `health`: /api/health (the default character's URL, the three-vrm bundle's or '').
export function initStageControls(health) {
  stage.vrmUrl = health.three_vrm || '';
  const input = $('avatar-input');
  if (!stage.vrmUrl) {
    input.disabled = true;
    $('avatar-upload').title = 'This server has no three-vrm (@pixiv/three-vrm; scripts/setup.sh installs it, d2m serve --three-vrm)';
    setStatus('Your own avatar: not on this server (it has no three-vrm).', false);
  }
  stage.defaultUrl = health.character || '';
  input.addEventListener('change', () => {
    const f = input.files[0];
    if (f) addAvatarFile(f);
  });
  $('avatar-pick').addEventListener('change', () => choose($('avatar-pick').value));
  $('dancers').addEventListener('change', () => {
    if ($('dancers').value === '') return;  // being retyped
    const n = Math.round(Number($('dancers').value));
    stage.count = Number.isFinite(n) ? Math.min(8, Math.max(1, n)) : 1;
    $('dancers').value = String(stage.count);
    rebuild();
  });
  $('unison').addEventListener('change', () => { stage.unison = $('unison').checked; rebuild(); });
}

async function addAvatarFile(file) {
  setStatus(`Reading ${file.name} …`, false);
  let rig;
  try {
    rig = await loadAvatar(await file.arrayBuffer(), file.name, stage.vrmUrl);
  } catch (e) {
    // The character on the stage stays as it was.
    setStatus(e instanceof AvatarError ? e.message : `${file.name}: cannot load it: ${e.message || e}`, true);
    $('avatar-input').value = '';
    return;
  }
  const key = `upload-${stage.characters.length}`;
  stage.characters.push({ key, label: file.name, rig, clones: [] });
  const o = document.createElement('option');
  o.value = key;
  o.textContent = file.name;
  $('avatar-pick').appendChild(o);
  $('avatar-pick').value = key;
  await choose(key);
}

async function choose(key) {
  stage.chosen = key;
  const c = stage.characters.find((x) => x.key === key);
  setStatus(c && c.rig && key !== 'default' ? `${c.label}: ${c.rig.boneCount} humanoid bones from its ${c.rig.source}.` : '', false);
  await rebuild();
}

// The server's character, loaded once through the same loader as any avatar.
async function defaultCharacter() {
  let c = stage.characters.find((x) => x.key === 'default');
  if (c) return c;
  c = { key: 'default', label: 'default', rig: null, clones: [] };
  stage.characters.unshift(c);
  if (!stage.defaultUrl) return c;
  try {
    const r = await fetch(stage.defaultUrl);
    if (!r.ok) throw new Error(`${r.status}`);
    c.rig = await loadAvatar(await r.arrayBuffer(), stage.defaultUrl, stage.vrmUrl);
  } catch (e) {
    setStatus(`The default character did not load (${e.message || e}): the dance is drawn on its skeleton.`, true);
  }
  return c;
}

// ---- the dances and the troupe -------------------------------------------------------------------------

function loadDance(k) {
  if (!stage.dances.has(k)) {
    const url = stage.job.files.dances[k - 1];
    stage.dances.set(k, new Promise((resolve, reject) => {
      new BVHLoader().load(url, (bvh) => resolve({ ...danceOf(bvh), url }), undefined,
        (err) => { stage.dances.delete(k); reject(new Error(`cannot load the dance: ${err && err.message || err}`)); });
    }));
  }
  return stage.dances.get(k);
}

export function setJob(job, analysis) {
  if (stage.job && stage.job.id !== job.id) stage.dances.clear();
  stage.job = job;
  // A canon's step, two bars of four, as the native troupe's.
  stage.canonStep = analysis && analysis.tempo_bpm > 0 ? 8 * 60 / analysis.tempo_bpm : 4;
}

// Variation k leads; resolves once the troupe dances it.
export function showVariation(k) {
  stage.lead = k;
  return rebuild();
}

function bodyFor(character, i, dance) {
  if (!character.rig) {  // no character: the dance's own skeleton, dressed
    const root = dance.root.clone();
    return makeStickRig(root, dance.legs * 0.06);
  }
  if (i === 0) return character.rig;
  while (character.clones.length < i) character.clones.push(cloneRig(character.rig));
  return character.clones[i - 1];
}

async function rebuild() {
  if (!stage.job || !stage.renderer) return;
  const build = ++stage.build;
  const roles = assign(stage.count, stage.job.variations, stage.lead, stage.unison, stage.canonStep);
  const [character, ...dances] = await Promise.all([
    stage.characters.find((c) => c.key === stage.chosen) || defaultCharacter(),
    ...roles.map((r) => loadDance(r.variation)),
  ]);
  if (build !== stage.build) return;  // a later choice overtook this one
  for (const d of stage.dancers) stage.scene.remove(d.rig.holder);
  stage.dancers = roles.map((r, i) => {
    const rig = bodyFor(character, i, dances[i]);
    const height = character.rig ? rig.height : dances[i].legs * 1.9;
    rig.holder.position.copy(place(i)).multiplyScalar(height);
    stage.scene.add(rig.holder);
    return { rig, read: readerOf(dances[i]), dance: dances[i], offset: r.offset, mirror: r.mirror, scale: rig.legs / Math.max(1e-6, dances[i].legs) };
  });
  const lead = stage.dancers[0];
  const height = character.rig ? lead.rig.height : lead.dance.legs * 1.9;
  if (!stage.floor || stage.floor.userData.height !== height) {
    if (stage.floor) stage.scene.remove(stage.floor);
    stage.floor = new THREE.GridHelper(height * 10, 20, 0x555a66, 0x2c303a);
    stage.floor.userData.height = height;
    stage.scene.add(stage.floor);
  }
  if (stage.framedFor !== `${stage.count} ${character.key}`) {  // a new troupe, or a body of another size
    frame(height, stage.count);
    stage.framedFor = `${stage.count} ${character.key}`;
  }
  stage.aim.track = floorTrack(lead.dance);
  const v = $('viewer').dataset;
  v.character = character.rig ? (character.key === 'default' ? stage.defaultUrl : character.label) : '';
  v.avatarBones = character.rig ? String(character.rig.boneCount) : '0';
  v.avatarSource = character.rig ? character.rig.source : '';
  v.avatarHeight = character.rig ? character.rig.height.toFixed(3) : '';
  v.figures = String(stage.dancers.length);
  let skinned = 0;
  stage.scene.traverse((o) => { if (o.isSkinnedMesh) ++skinned; });
  v.skinnedMeshes = String(skinned);
  v.dancerVariations = roles.map((r) => r.variation).join(',');
  v.dance = lead.dance.url;
  const shared = stage.count > stage.job.variations && !stage.unison;
  $('troupe-hint').textContent = shared
    ? `${stage.count} dancers, ${stage.job.variations} variation${stage.job.variations > 1 ? 's' : ''}: those sharing one dance it a few bars apart, every other one mirrored (ask for more variations to give each their own).`
    : '';
}

// The camera on the troupe: the lead's height in view, and everyone's places.
// (The frame follows the lead from then on: poseDancers.)
function frame(height, count) {
  const rows = (count >> 1);
  const halfWidth = (0.75 * rows + 0.45) * height, depth = 0.7 * rows * height;
  stage.aim = { y: 0.5 * height, dz: -depth / 2, track: null };
  // (1.85 heights away: the figure as large as when the page framed the dance's joints, 2.1 of their height)
  const dist = Math.max(1.85 * height, 1.75 * halfWidth) + depth / 2;
  const target = new THREE.Vector3(0, stage.aim.y, stage.aim.dz);
  stage.camera.position.set(0, target.y + height * 0.1, target.z + dist);
  stage.controls.target.copy(target);
  stage.camera.near = height * 0.01;
  stage.camera.far = height * 100;
  stage.camera.updateProjectionMatrix();
}
