// A troupe on the web page, as the native viewer's `--dancers N` / `--unison` (viewer/troupe): dancer i
// dances the i-th of the job's variations (the chosen one leads), in turn; dancers sharing a variation
// dance it as a canon, each two bars further on, wrapping round, every other one mirrored. In unison
// all dance the chosen variation together. The places are the native viewer's formation.
import * as THREE from '/vendor/three/build/three.module.js';
import { BONE_NAMES, BONE_COUNT } from './avatar.js';

// Formation places in body heights: the lead in front, the others in a widening V behind.
export function place(i) {
  if (i === 0) return new THREE.Vector3();
  const row = (i + 1) >> 1;
  return new THREE.Vector3((i % 2 ? -1 : 1) * 0.75 * row, 0, -0.7 * row);
}

// What each of `dancers` dances: {variation (1-based), offset_s, mirror}.
export function assign(dancers, variations, lead, unison, canonStep) {
  const order = [];
  for (let k = 0; k < variations; ++k) order.push(((lead - 1 + k) % variations) + 1);
  const out = [];
  for (let i = 0; i < dancers; ++i) {
    if (unison) { out.push({ variation: lead, offset: 0, mirror: false }); continue; }
    const turn = Math.floor(i / variations);  // how many dancers before this one share its variation
    out.push({ variation: order[i % variations], offset: turn * canonStep, mirror: turn % 2 === 1 });
  }
  return out;
}

// A dance from three.js's BVHLoader: its tracks by bone, its legs (hips above the ankles at rest, as
// the avatars measure theirs), and readers that sample it.
export function danceOf(bvh) {
  const tracks = {};
  for (const tr of bvh.clip.tracks) {
    const m = /^\.bones\[([^\]]+)\]\.(quaternion|position)$/.exec(tr.name);
    if (m) (tracks[m[1]] = tracks[m[1]] || {})[m[2]] = tr;
  }
  const byName = {};
  for (const b of bvh.skeleton.bones) byName[b.name] = b;
  const legs = ['LeftUpperLeg', 'LeftLowerLeg', 'LeftFoot'].reduce((s, n) => s - (byName[n] ? byName[n].position.y : 0), 0);
  return { tracks, byName, legs, duration: bvh.clip.duration, root: bvh.skeleton.bones[0] };
}

// One dancer's reader (interpolants keep a cursor each, so every dancer has its own).
export function readerOf(dance) {
  const q = BONE_NAMES.map((n) => (dance.tracks[n] && dance.tracks[n].quaternion ? dance.tracks[n].quaternion.createInterpolant() : null));
  const hips = dance.tracks.Hips && dance.tracks.Hips.position ? dance.tracks.Hips.position.createInterpolant() : null;
  const rest = dance.byName.Hips ? dance.byName.Hips.position.clone() : new THREE.Vector3();
  return (t, pose) => {
    const at = Math.min(Math.max(t, 0), dance.duration);
    for (let b = 0; b < BONE_COUNT; ++b) {
      if (q[b]) pose.local[b].fromArray(q[b].evaluate(at)).normalize();
      else pose.local[b].set(0, 0, 0, 1);
    }
    if (hips) pose.hips.fromArray(hips.evaluate(at));
    else pose.hips.copy(rest);
  };
}

// Where the dance's hips are on the floor, smoothed over two seconds round `t` (a function of the time
// only: paused, it holds still), for a camera that follows the dancers without their sway.
export function floorTrack(dance) {
  const track = dance.tracks.Hips && dance.tracks.Hips.position ? dance.tracks.Hips.position.createInterpolant() : null;
  return (t, out) => {
    out.set(0, 0, 0);
    if (!track) return out;
    for (const dt of [-1, -0.5, 0, 0.5, 1]) {
      const v = track.evaluate(Math.min(Math.max(t + dt, 0), dance.duration));
      out.x += v[0] / 5, out.z += v[2] / 5;
    }
    return out;
  };
}
