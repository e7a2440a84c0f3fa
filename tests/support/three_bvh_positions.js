// A real importer as judge: three.js's BVHLoader (Debian's libjs-three) loads a BVH file, its
// AnimationMixer poses the skeleton at the given frames, and every joint's world position is printed
// as JSON: {"names": [...], "frames": [[x, y, z, x, y, z, ...], ...]}.
// Usage: node three_bvh_positions.js FILE.bvh THREE_DIR FRAME...
'use strict';
const fs = require('fs');
const path = require('path');
const vm = require('vm');

const [file, threeDir, ...frames] = process.argv.slice(2);
global.THREE = require(path.join(threeDir, 'three.js'));
// The loader's UMD wrapper, run in the global scope, attaches itself to global.THREE.
vm.runInThisContext(fs.readFileSync(path.join(threeDir, 'examples/js/loaders/BVHLoader.js'), 'utf8'));
const text = fs.readFileSync(file, 'utf8');
const frameTime = parseFloat(/Frame Time:\s*([0-9.eE+-]+)/.exec(text)[1]);
const result = new THREE.BVHLoader().parse(text);
const holder = new THREE.Object3D();
holder.add(result.skeleton.bones[0]);
holder.skeleton = result.skeleton;
const mixer = new THREE.AnimationMixer(holder);
mixer.clipAction(result.clip).play();
const bones = result.skeleton.bones.filter((b) => b.name !== 'ENDSITE');
const out = { names: bones.map((b) => b.name), frames: [] };
const v = new THREE.Vector3();
for (const f of frames) {
  mixer.setTime(Number(f) * frameTime);
  holder.updateMatrixWorld(true);
  const row = [];
  for (const b of bones) {
    b.getWorldPosition(v);
    row.push(v.x, v.y, v.z);
  }
  out.frames.push(row);
}
process.stdout.write(JSON.stringify(out));
