// Avatars for the web page: a glTF / VRM file (three.js's GLTFLoader; VRM 0.x through @pixiv/three-vrm)
// posed by the canonical humanoid the server's dance BVH is written on (rt/motion/humanoid: the VRM /
// Unity bone set, T-pose rest, facing +Z). The same retarget as the native viewer (viewer/character):
// whatever the file's rest pose (an A-pose, bones with rest rotations, a VRM 0.x model facing -Z),
// the avatar is first put in the canonical T-pose, facing +Z, each humanoid bone swung to point where
// the T-pose says; a dance pose's world rotations are then applied on top of that T-pose, so rest-pose
// differences are retargeted, not ignored. Nodes that are not humanoid bones keep their rest.
import * as THREE from '/vendor/three/build/three.module.js';
import { GLTFLoader } from '/vendor/three/examples/jsm/loaders/GLTFLoader.js';
import { SkeletonUtils } from '/vendor/three/examples/jsm/utils/SkeletonUtils.js';

// rt/motion/humanoid's table: name, canonical parent, VRM-required, rest direction (towards the next
// bone down the chain).
const FOOT = [0, -0.5, 0.866];
const TABLE = [
  ['Hips', -1, true, [0, 1, 0]], ['Spine', 0, true, [0, 1, 0]], ['Chest', 1, false, [0, 1, 0]],
  ['UpperChest', 2, false, [0, 1, 0]], ['Neck', 3, false, [0, 1, 0]], ['Head', 4, true, [0, 1, 0]],
  ['LeftShoulder', 3, false, [1, 0, 0]], ['LeftUpperArm', 6, true, [1, 0, 0]], ['LeftLowerArm', 7, true, [1, 0, 0]],
  ['LeftHand', 8, true, [1, 0, 0]],
  ['RightShoulder', 3, false, [-1, 0, 0]], ['RightUpperArm', 10, true, [-1, 0, 0]], ['RightLowerArm', 11, true, [-1, 0, 0]],
  ['RightHand', 12, true, [-1, 0, 0]],
  ['LeftUpperLeg', 0, true, [0, -1, 0]], ['LeftLowerLeg', 14, true, [0, -1, 0]], ['LeftFoot', 15, true, FOOT],
  ['LeftToes', 16, false, [0, 0, 1]],
  ['RightUpperLeg', 0, true, [0, -1, 0]], ['RightLowerLeg', 18, true, [0, -1, 0]], ['RightFoot', 19, true, FOOT],
  ['RightToes', 20, false, [0, 0, 1]],
];
export const BONE_NAMES = TABLE.map((b) => b[0]);
export const BONE_COUNT = TABLE.length;
const PARENT = TABLE.map((b) => b[1]);
const REQUIRED = TABLE.map((b) => b[2]);
const REST_DIR = TABLE.map((b) => new THREE.Vector3(...b[3]).normalize());
const CHAIN_NEXT = [1, 2, 3, 4, 5, -1, 7, 8, 9, -1, 11, 12, 13, -1, 15, 16, 17, -1, 19, 20, 21, -1];
const bone = (name) => BONE_NAMES.indexOf(name);
const HIPS = 0;
// VRM's lowerCamelCase names ("leftUpperArm") are these with a small first letter.
const vrmName = (b) => BONE_NAMES[b][0].toLowerCase() + BONE_NAMES[b].slice(1);

// ---- bone names (rt/motion/humanoid_map's guesses, for rigs that are not VRM) ----------------------

function parseName(name) {
  let n = name;
  for (const prefix of ['CC_Base_', 'mixamorig:', 'mixamorig_', 'Bip01_', 'Bip001_'])
    if (n.startsWith(prefix)) n = n.slice(prefix.length);
  const l = n.toLowerCase();
  let side = '';
  if (l.startsWith('left')) side = 'L', n = n.slice(4);
  else if (l.startsWith('right')) side = 'R', n = n.slice(5);
  else if (l.length > 2 && (l.startsWith('l_') || l.startsWith('r_'))) side = l[0].toUpperCase(), n = n.slice(2);
  else if (l.length > 2 && (l.endsWith('_l') || l.endsWith('_r'))) side = l[l.length - 1].toUpperCase(), n = n.slice(0, -2);
  else if (n.length > 1 && 'lrLR'.includes(n[0]) && /[A-Z]/.test(n[1])) side = n[0].toUpperCase(), n = n.slice(1);  // lShldr, rThigh
  return { side, core: n.toLowerCase() };
}

const HELPERS = ['twist', 'share', 'thumb', 'index', 'mid', 'ring', 'pinky', 'eye', 'jaw', 'teeth', 'tongue', 'breast',
  'ribs', 'facial', 'nub', 'end', 'hipjoint', 'buttock'];

// One entry per node (parents first): a humanoid bone name, or ''.
function guessHumanoid(nodes) {
  const out = nodes.map(() => '');
  const has = (s, part) => s.includes(part);
  const haveChestWord = nodes.some((j) => parseName(j.name).core === 'chest');
  let spineCount = 0, haveNeck = false, haveHead = false;
  nodes.forEach((j, i) => {
    const p = parseName(j.name), c = p.core;
    if (HELPERS.some((h) => has(c, h))) return;
    if (p.side) {
      let part = '';
      if (has(c, 'thigh') || has(c, 'upleg') || has(c, 'upperleg')) part = 'UpperLeg';
      else if (has(c, 'shin') || has(c, 'calf') || has(c, 'lowerleg') || has(c, 'knee') || c === 'leg' || c === 'lowleg') part = 'LowerLeg';
      else if (has(c, 'foot') || has(c, 'ankle')) part = 'Foot';
      else if (has(c, 'toe')) part = 'Toes';
      else if (has(c, 'collar') || has(c, 'clavicle') || c === 'shoulder') part = 'Shoulder';
      else if (has(c, 'forearm') || has(c, 'lowerarm') || has(c, 'lowarm') || has(c, 'elbow')) part = 'LowerArm';
      else if (has(c, 'shldr') || has(c, 'upperarm') || has(c, 'uparm') || c === 'arm') part = 'UpperArm';
      else if (has(c, 'hand') || has(c, 'wrist')) part = 'Hand';
      const name = (p.side === 'L' ? 'Left' : 'Right') + part;
      if (part && !out.includes(name)) out[i] = name;
      return;
    }
    if (c === 'chest' && haveChestWord) {
      out[i] = 'Chest';
    } else if (has(c, 'spine') || has(c, 'abdomen') || has(c, 'waist') || has(c, 'lowerback') || c === 'chest') {
      // Up the spine: Spine, then Chest (unless a node is called chest), then UpperChest.
      let k = spineCount++;
      if (haveChestWord && k >= 1) k = 2;
      const chain = ['Spine', 'Chest', 'UpperChest'];
      if (k < 3 && !out.includes(chain[k])) out[i] = chain[k];
    } else if (has(c, 'neck') && !haveNeck) {
      out[i] = 'Neck', haveNeck = true;
    } else if (has(c, 'head') && !haveHead) {
      out[i] = 'Head', haveHead = true;
    }
  });
  // The hips by structure: the lowest node the legs and the spine share.
  const ancestors = (i) => { const a = []; for (; i >= 0; i = nodes[i].parent) a.push(i); return a; };
  const l = out.indexOf('LeftUpperLeg'), r = out.indexOf('RightUpperLeg');
  let top = out.indexOf('Spine');
  if (top < 0) top = out.indexOf('Neck');
  if (top < 0) top = out.indexOf('Head');
  if (l >= 0 && r >= 0) {
    let common = ancestors(l);
    for (const other of [r, top]) {
      if (other < 0) continue;
      const a = ancestors(other);
      common = common.filter((j) => a.includes(j));
    }
    if (common.length) out[common[0]] = 'Hips';
  }
  return out;
}

// ---- loading -------------------------------------------------------------------------------------

// Thrown with a message for the page: the file is not an avatar.
export class AvatarError extends Error {}

// three-vrm 0.x's lib/three-vrm.module.js is a UMD bundle: it takes three.js from `window.three` and
// leaves itself on `window.vrm`.
let threeVrm = null;
export function loadThreeVrm(url) {
  if (threeVrm) return threeVrm;
  window.three = THREE;
  threeVrm = new Promise((resolve, reject) => {
    const s = document.createElement('script');
    s.src = url;
    s.onload = () => (window.vrm && window.vrm.VRM ? resolve(window.vrm) : reject(new Error('three-vrm did not start')));
    s.onerror = () => reject(new Error(`cannot load ${url}`));
    document.head.appendChild(s);
  });
  return threeVrm;
}

// three-vrm 0.x's MToon shader declares its variables inside its light loops, and three.js r111 unrolls
// those loops without braces: with more than one light (the stage has a key and a rim) the shader
// would not compile. Declared once, before the loops, it does, and draws the same.
function fixMToonLightLoops(material) {
  const f = material.fragmentShader;
  if (typeof f !== 'string' || !f.includes('vec3 lightingSum = vec3( 0.0 );')) return;
  material.fragmentShader = f
    .replace('vec3 lightingSum = vec3( 0.0 );', 'vec3 lightingSum = vec3( 0.0 );\n  float atten, shadow, lightIntensity;\n  vec3 lighting;')
    .split('float atten = 1.0;').join('atten = 1.0;')
    .split('float shadow = 1.0 - receiveShadow').join('shadow = 1.0 - receiveShadow')
    .split('float lightIntensity = getLightIntensity(').join('lightIntensity = getLightIntensity(')
    .split('vec3 lighting = getLighting( directLight.color );').join('lighting = getLighting( directLight.color );');
  material.needsUpdate = true;
}

function parseGltf(data) {
  return new Promise((resolve, reject) => {
    try {
      new GLTFLoader().parse(data, '', resolve, (e) => reject(e instanceof Error ? e : new Error(String(e && e.message || e))));
    } catch (e) {
      reject(e);
    }
  });
}

// An avatar from a file's bytes. `name` is for messages; `vrmUrl` the three-vrm bundle ('' when the
// server has none). Resolves to a rig (below); rejects with AvatarError and the reason.
export async function loadAvatar(data, name, vrmUrl) {
  const head = new Uint8Array(data, 0, Math.min(4, data.byteLength));
  const binary = String.fromCharCode(...head) === 'glTF';
  if (!binary && head[0] !== 0x7b /* { */) throw new AvatarError(`${name}: not a glTF 2.0 or VRM file (neither a .glb/.vrm binary nor glTF JSON)`);
  let gltf;
  try {
    gltf = await parseGltf(data);
  } catch (e) {
    throw new AvatarError(`${name}: not a readable glTF file: ${String(e.message || e).slice(0, 300)}`);
  }
  const json = gltf.parser.json;
  const nn = (json.nodes || []).length;
  const nodes = await Promise.all([...Array(nn).keys()].map((i) => gltf.parser.getDependency('node', i)));
  const bones = new Array(BONE_COUNT).fill(null);
  const assign = (b, i) => { if (b >= 0 && Number.isInteger(i) && i >= 0 && i < nn && !bones[b]) bones[b] = nodes[i]; };
  const ext = json.extensions || {};
  let source = 'node names', vrm = null;
  if (ext.VRMC_vrm) {
    // VRM 1.0: three-vrm 0.x reads only VRM 0.x, so its bone map is read here (its materials fall
    // back to the glTF ones the MToon extension sits on).
    source = 'VRM 1.0 humanoid';
    const hb = (ext.VRMC_vrm.humanoid || {}).humanBones || {};
    for (const [k, v] of Object.entries(hb)) assign(bone(k[0].toUpperCase() + k.slice(1)), v && v.node);
  } else if (ext.VRM) {
    source = 'VRM 0.x humanoid';
    if (!vrmUrl) throw new AvatarError(`${name}: a VRM 0.x avatar, and this server has no three-vrm to read it (scripts/setup.sh installs it)`);
    const lib = await loadThreeVrm(vrmUrl);
    try {
      vrm = await lib.VRM.from(gltf);
    } catch (e) {
      throw new AvatarError(`${name}: three-vrm cannot read it: ${String(e.message || e).slice(0, 300)}`);
    }
    for (const m of vrm.materials || []) fixMToonLightLoops(m);
    for (let b = 0; b < BONE_COUNT; ++b) {
      const node = vrm.humanoid ? vrm.humanoid.getBoneNode(vrmName(b)) : null;
      if (node && !bones[b]) bones[b] = node;
    }
  } else {
    const parentOf = new Map();
    nodes.forEach((o, i) => (json.nodes[i].children || []).forEach((c) => parentOf.set(c, i)));
    // Parents first, so that the spine is named from the hips up.
    const order = [];
    for (let i = 0; i < nn; ++i) if (!parentOf.has(i)) order.push(i);
    for (let k = 0; k < order.length; ++k) for (const c of json.nodes[order[k]].children || []) if (c >= 0 && c < nn) order.push(c);
    const rank = new Map(order.map((i, k) => [i, k]));
    const named = order.map((i) => ({ name: json.nodes[i].name || '', parent: parentOf.has(i) ? rank.get(parentOf.get(i)) : -1 }));
    const guessed = guessHumanoid(named);
    order.forEach((i, k) => {
      const n = (json.nodes[i].name || '').toLowerCase();
      let b = BONE_NAMES.findIndex((x) => x.toLowerCase() === n);
      if (b < 0 && guessed[k]) b = bone(guessed[k]);
      assign(b, i);
    });
  }
  let found = 0;
  for (let b = 1; b < BONE_COUNT; ++b) found += bones[b] ? 1 : 0;
  if (!found) throw new AvatarError(`${name}: no humanoid bones (no VRM humanoid, and no node is named like a hip, spine, arm or leg)`);
  const missing = BONE_NAMES.filter((n, b) => REQUIRED[b] && !bones[b]);
  if (missing.length) throw new AvatarError(`${name}: its ${source} lacks the humanoid bones ${missing.join(', ')}`);
  let meshes = 0;
  gltf.scene.traverse((o) => {
    if (!o.isMesh) return;
    ++meshes;
    o.frustumCulled = false;  // a skinned mesh's bounds are its rest pose's
  });
  if (!meshes) throw new AvatarError(`${name}: no mesh to draw`);
  const rig = makeRig(gltf.scene, bones);
  rig.vrm = vrm;
  rig.source = source;
  rig.name = name;
  return rig;
}

// ---- the rig: T-pose on load, then posed by the canonical humanoid ---------------------------------

const UP = new THREE.Vector3(0, 1, 0);

// The world rotation turning the frame (left, up) onto (+X, +Y) (rt/motion/humanoid_retarget's align_frame).
function alignFrame(left, up) {
  if (up.length() < 1e-9) return new THREE.Quaternion();
  const y = up.clone().normalize();
  const x = left.clone().addScaledVector(y, -left.dot(y));
  if (x.length() < 1e-9) return new THREE.Quaternion().setFromUnitVectors(y, UP);
  x.normalize();
  const z = x.clone().cross(y);
  const f = new THREE.Matrix4().makeBasis(x, y, z).transpose();
  return new THREE.Quaternion().setFromRotationMatrix(f).normalize();
}

// A node's rotation relative to `top` (the dancer's holder): the product of the local rotations, as
// the native viewer takes it (scale left out).
function rotationIn(node, top, out) {
  out.set(0, 0, 0, 1);
  for (let o = node; o && o !== top; o = o.parent) out.premultiply(o.quaternion);
  return out;
}

// Every vertex where skinning puts it, in the holder's frame: the lowest and highest (the stance and
// the height). Up to a few thousand vertices a mesh are enough for that.
function skinnedExtent(holder) {
  holder.updateMatrixWorld(true);
  let lo = Infinity, hi = -Infinity;
  const v = new THREE.Vector3(), acc = new THREE.Vector3(), t = new THREE.Vector3(), m = new THREE.Matrix4();
  holder.traverse((o) => {
    if (!o.isMesh || !o.geometry || !o.geometry.attributes || !o.geometry.attributes.position) return;
    const pos = o.geometry.attributes.position;
    const si = o.geometry.attributes.skinIndex, sw = o.geometry.attributes.skinWeight;
    const step = Math.max(1, Math.floor(pos.count / 4000));
    for (let i = 0; i < pos.count; i += step) {
      v.fromBufferAttribute(pos, i);
      if (o.isSkinnedMesh && si && sw) {
        v.applyMatrix4(o.bindMatrix);
        acc.set(0, 0, 0);
        const idx = [si.getX(i), si.getY(i), si.getZ(i), si.getW(i)], w = [sw.getX(i), sw.getY(i), sw.getZ(i), sw.getW(i)];
        for (let k = 0; k < 4; ++k) {
          const b = o.skeleton.bones[idx[k]];
          if (!w[k] || !b) continue;
          m.multiplyMatrices(b.matrixWorld, o.skeleton.boneInverses[idx[k]]);
          acc.add(t.copy(v).applyMatrix4(m).multiplyScalar(w[k]));
        }
        v.copy(acc).applyMatrix4(o.bindMatrixInverse).applyMatrix4(o.matrixWorld);  // as three.js's skinning shader
      } else {
        v.applyMatrix4(o.matrixWorld);
      }
      lo = Math.min(lo, v.y), hi = Math.max(hi, v.y);
    }
  });
  return { lo, hi };
}

function makeRig(sceneRoot, bones) {
  const holder = new THREE.Group();  // the dancer's place on the stage
  const facing = new THREE.Group();  // turns the file's model to face +Z; lifts its soles to y 0
  holder.add(facing);
  facing.add(sceneRoot);
  const rig = { holder, facing, bones };
  const at = (b) => { holder.updateMatrixWorld(true); return bones[b].getWorldPosition(new THREE.Vector3()); };
  const left = (l, r) => { const v = at(bone(l)).sub(at(bone(r))); v.y = 0; return v; };
  // Facing: the model's left (left arm minus right arm, or left leg minus right leg) turned onto +X,
  // about +Y only (a model facing -Z, as VRM 0.x, turns round rather than over).
  let side = left('LeftUpperArm', 'RightUpperArm');
  if (side.length() < 1e-9) side = left('LeftUpperLeg', 'RightUpperLeg');
  if (side.length() > 1e-9) facing.quaternion.setFromAxisAngle(UP, Math.atan2(side.z, side.x));
  // Bone by bone from the hips outwards, each swung to point the way the T-pose says; the hips and the
  // highest spine bone also turned so that hip-to-hip and shoulder-to-shoulder lie along +X.
  const pr = new THREE.Quaternion(), w = new THREE.Quaternion();
  const rotateWorld = (node, delta) => {
    rotationIn(node.parent, holder, pr);
    rotationIn(node, holder, w);
    node.quaternion.copy(pr.inverse()).multiply(delta).multiply(w).normalize();
  };
  let topSpine = bone('Spine');
  for (const n of ['Chest', 'UpperChest']) if (bones[bone(n)]) topSpine = bone(n);
  for (let b = 0; b < BONE_COUNT; ++b) {
    if (!bones[b]) continue;
    let target = -1;
    for (let t = CHAIN_NEXT[b]; t >= 0 && target < 0; t = CHAIN_NEXT[t]) if (bones[t]) target = t;
    const dir = target >= 0 ? at(target).sub(at(b)) : new THREE.Vector3();
    if (b === HIPS) rotateWorld(bones[b], alignFrame(at(bone('LeftUpperLeg')).sub(at(bone('RightUpperLeg'))), dir));
    else if (b === topSpine) rotateWorld(bones[b], alignFrame(at(bone('LeftUpperArm')).sub(at(bone('RightUpperArm'))), dir));
    else if (dir.length() > 1e-9) rotateWorld(bones[b], new THREE.Quaternion().setFromUnitVectors(dir.normalize(), REST_DIR[b]));
  }
  rig.tposeWorld = bones.map((n) => (n ? rotationIn(n, holder, new THREE.Quaternion()) : new THREE.Quaternion()));
  // Size and stance from the skinned vertices in the T-pose; then the soles onto y 0, the hips over the origin.
  const { lo, hi } = skinnedExtent(holder);
  const hips = at(HIPS);
  const foot = at(bone('LeftFoot'));
  rig.height = Math.max(1e-3, hi - lo);
  rig.hipHeight = Math.max(1e-3, hips.y - lo);
  rig.legs = Math.max(1e-3, hips.y - foot.y);  // the hips above the ankles (feet differ more between rigs)
  facing.position.set(-hips.x, -lo, -hips.z);
  holder.updateMatrixWorld(true);
  rig.boneCount = bones.filter(Boolean).length;
  return rig;
}

// Another dancer of the same avatar: meshes, materials and textures shared, its own bones. (Only the
// lead keeps the VRM's spring bones.)
export function cloneRig(rig) {
  const holder = SkeletonUtils.clone(rig.holder);
  const from = [], to = [];
  rig.holder.traverse((o) => from.push(o));
  holder.traverse((o) => to.push(o));
  const map = new Map(from.map((o, i) => [o, to[i]]));
  return { ...rig, holder, facing: map.get(rig.facing), bones: rig.bones.map((b) => (b ? map.get(b) : null)), vrm: null };
}

// ---- a pose of the canonical humanoid: local rotations and the hips, in metres -----------------------

export function newPose() {
  return { local: BONE_NAMES.map(() => new THREE.Quaternion()), hips: new THREE.Vector3() };
}

const MIRROR_OF = BONE_NAMES.map((n) => (n.startsWith('Left') ? bone('Right' + n.slice(4)) : n.startsWith('Right') ? bone('Left' + n.slice(5)) : -1));

// The pose seen in a mirror across the body's middle plane (x = 0): left and right bones swap, and each
// rotation is reflected (its axis's x stays, y and z turn round). As the native troupe's.
export function mirrorPose(p) {
  const reflect = (q) => q.set(q.x, -q.y, -q.z, q.w);
  for (let b = 0; b < BONE_COUNT; ++b) {
    const o = MIRROR_OF[b];
    if (o < 0) reflect(p.local[b]);
    else if (o > b) {
      const t = p.local[b].clone();
      p.local[b].copy(p.local[o]);
      p.local[o].copy(t);
      reflect(p.local[b]);
      reflect(p.local[o]);
    }
  }
  p.hips.x = -p.hips.x;
}

const canon = BONE_NAMES.map(() => new THREE.Quaternion());
const wq = new THREE.Quaternion(), pq = new THREE.Quaternion(), hv = new THREE.Vector3();

// Each bone's world rotation: the pose's canonical world rotation on top of the bone's own T-pose one;
// the hips where the pose puts them (metres, in the dancer's place).
export function poseRig(rig, pose) {
  for (let b = 0; b < BONE_COUNT; ++b) {
    if (PARENT[b] < 0) canon[b].copy(pose.local[b]);
    else canon[b].copy(canon[PARENT[b]]).multiply(pose.local[b]);
    const n = rig.bones[b];
    if (!n) continue;
    wq.copy(canon[b]).multiply(rig.tposeWorld[b]);
    rotationIn(n.parent, rig.holder, pq);
    n.quaternion.copy(pq.inverse()).multiply(wq).normalize();
  }
  const hips = rig.bones[HIPS];
  hips.parent.updateWorldMatrix(true, false);  // and the holder's, above it
  hv.copy(pose.hips).applyMatrix4(rig.holder.matrixWorld);
  hips.parent.worldToLocal(hv);
  hips.position.copy(hv);
}

// ---- the fallback without a character: the dance's own skeleton, a capsule along each bone ----------

// `root`: the BVH skeleton's root bone (a copy per dancer). Its rest is the canonical T-pose already
// (the server's BVH is written on the humanoid), so its T-pose rotations are all identity.
export function makeStickRig(root, radius) {
  const holder = new THREE.Group(), facing = new THREE.Group();
  holder.add(facing);
  facing.add(root);
  const byName = {};
  root.traverse((o) => { if (o.isBone) byName[o.name] = o; });
  const skin = new THREE.MeshStandardMaterial({ color: 0xff8c3a, roughness: 0.6 });
  const joint = new THREE.MeshStandardMaterial({ color: 0xffc890, roughness: 0.5 });
  const limb = new THREE.CylinderBufferGeometry(1, 1, 1, 10);
  const ball = new THREE.SphereBufferGeometry(1, 12, 8);
  const bones = [];
  root.traverse((o) => { if (o.isBone) bones.push(o); });
  for (const b of bones) {
    const j = new THREE.Mesh(ball, joint);
    j.scale.setScalar(radius * 1.25);
    b.add(j);
    for (const child of b.children) {
      if (!child.isBone) continue;
      const v = child.position.clone();
      const len = v.length();
      if (len < 1e-6) continue;
      const m = new THREE.Mesh(limb, skin);
      m.scale.set(radius, len, radius);
      m.position.copy(v).multiplyScalar(0.5);
      m.quaternion.setFromUnitVectors(UP, v.normalize());
      b.add(m);
    }
  }
  const rigBones = BONE_NAMES.map((n) => byName[n] || null);
  const legs = ['LeftUpperLeg', 'LeftLowerLeg', 'LeftFoot'].reduce((s, n) => s - (byName[n] ? byName[n].position.y : 0), 0);
  return { holder, facing, bones: rigBones, tposeWorld: BONE_NAMES.map(() => new THREE.Quaternion()), legs, height: legs * 1.9,
    hipHeight: legs, boneCount: rigBones.filter(Boolean).length, vrm: null, source: 'the dance skeleton', name: 'sticks' };
}
