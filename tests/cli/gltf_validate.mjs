// `generate -o OUT.glb` and `export -o OUT.glb` checked by Khronos' glTF validator (npm
// gltf-validator, web/node_modules): no errors, no warnings. The generated file is then posed with
// forward kinematics written here from the glTF spec and compared with the `.json` joints of the
// same request: the .glb must be the same motion, not merely a valid file.
//   node gltf_validate.mjs --binary build/phasefusion --out DIR
import { execFileSync } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';
import { createRequire } from 'node:module';

const args = Object.fromEntries(process.argv.slice(2).reduce((acc, v, i, a) => (i % 2 ? acc : [...acc, [a[i].replace(/^--/, ''), a[i + 1]]]), []));
const here = path.dirname(new URL(import.meta.url).pathname);
const require = createRequire(path.join(here, '../../web/package.json'));
let validator;
try {
  validator = require('gltf-validator');
} catch (e) {
  console.error('gltf_validate: web/node_modules has no gltf-validator: run scripts/install-deps.sh (npm ci in web/)');
  process.exit(1);
}
fs.mkdirSync(args.out, { recursive: true });
const run = (...a) => execFileSync(args.binary, a, { stdio: ['ignore', 'pipe', 'pipe'] });
const glb = path.join(args.out, 'take.glb'), js = path.join(args.out, 'take.json'), npy = path.join(args.out, 'take_joints.npy');
const take = ['generate', 'a person walks forward', '--seconds', '3', '--then', 'a person jumps', '--seconds', '2', '--seed', '4', '--threads', '1', '--no-progress'];
run(...take, '-o', glb);
run(...take, '-o', js, '--joints', npy);
const exported = path.join(args.out, 'exported.glb');
run('export', '--in', npy, '-o', exported);

let failures = 0;
const fail = (m) => { console.error('FAIL: ' + m); failures++; };
for (const file of [glb, exported]) {
  const report = await validator.validateBytes(new Uint8Array(fs.readFileSync(file)));
  const { numErrors, numWarnings } = report.issues;
  console.log(`${path.basename(file)}: ${numErrors} errors, ${numWarnings} warnings, ${report.issues.numInfos} infos`);
  if (numErrors || numWarnings) fail(`${file}: ${JSON.stringify(report.issues.messages.slice(0, 5))}`);
}

// Parse the GLB: header, JSON chunk, BIN chunk.
function parseGlb(bytes) {
  const dv = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  const jsonLen = dv.getUint32(12, true);
  const doc = JSON.parse(new TextDecoder().decode(bytes.subarray(20, 20 + jsonLen)));
  const binLen = dv.getUint32(20 + jsonLen, true);
  const bin = bytes.subarray(28 + jsonLen, 28 + jsonLen + binLen);
  const acc = (i) => {
    const a = doc.accessors[i], v = doc.bufferViews[a.bufferView];
    const width = { SCALAR: 1, VEC3: 3, VEC4: 4, MAT4: 16 }[a.type];
    const start = bin.byteOffset + (v.byteOffset || 0) + (a.byteOffset || 0);
    return new Float32Array(bin.buffer.slice(start, start + a.count * width * 4));
  };
  return { doc, acc };
}
const qmul = (a, b) => [ // (x, y, z, w)
  a[3] * b[0] + a[0] * b[3] + a[1] * b[2] - a[2] * b[1],
  a[3] * b[1] - a[0] * b[2] + a[1] * b[3] + a[2] * b[0],
  a[3] * b[2] + a[0] * b[1] - a[1] * b[0] + a[2] * b[3],
  a[3] * b[3] - a[0] * b[0] - a[1] * b[1] - a[2] * b[2]];
const qrot = (q, v) => {
  const r = qmul(qmul(q, [v[0], v[1], v[2], 0]), [-q[0], -q[1], -q[2], q[3]]);
  return [r[0], r[1], r[2]];
};
const { doc, acc } = parseGlb(new Uint8Array(fs.readFileSync(glb)));
const motion = JSON.parse(fs.readFileSync(js, 'utf8'));
const J = doc.nodes.length, T = motion.joints.length;
if (J !== 22) fail(`${J} nodes, expected 22`);
if (JSON.stringify(doc.nodes.map((n) => n.name)) !== JSON.stringify(motion.skeleton.joints)) fail('node names differ from the skeleton joints');
const parent = new Array(J).fill(-1);
doc.nodes.forEach((n, i) => (n.children || []).forEach((c) => (parent[c] = i)));
const rot = new Array(J), anim = doc.animations[0];
let root = null, times = null;
for (const ch of anim.channels) {
  const s = anim.samplers[ch.sampler];
  times = acc(s.input);
  if (ch.target.path === 'rotation') rot[ch.target.node] = acc(s.output);
  else root = acc(s.output);
}
if (times.length !== T) fail(`${times.length} keyframes, the .json has ${T} frames`);
if (Math.abs(times[T - 1] - (T - 1) / motion.fps) > 1e-5) fail(`last key at ${times[T - 1]} s`);
if (JSON.stringify(doc.asset.extras.request.segments.map((s) => s.text)) !== JSON.stringify(['a person walks forward', 'a person jumps'])) fail('asset.extras is not the provenance');
let worst = 0;
for (let t = 0; t < T; t++) {
  const g = new Array(J), p = new Array(J);
  for (let j = 0; j < J; j++) {
    const q = Array.from(rot[j].subarray(t * 4, t * 4 + 4));
    if (parent[j] < 0) { g[j] = q; p[j] = Array.from(root.subarray(t * 3, t * 3 + 3)); }
    else {
      g[j] = qmul(g[parent[j]], q);
      const o = qrot(g[parent[j]], doc.nodes[j].translation);
      p[j] = [0, 1, 2].map((c) => p[parent[j]][c] + o[c]);
    }
    for (let c = 0; c < 3; c++) worst = Math.max(worst, Math.abs(p[j][c] - motion.joints[t][j][c]));
  }
}
console.log(`take.glb posed against take.json: ${T} frames, max joint difference ${(worst * 1000).toFixed(4)} mm`);
if (!(worst < 1e-4)) fail(`the .glb's pose differs from the .json joints by ${worst} m`);
process.exit(failures ? 1 : 0);
