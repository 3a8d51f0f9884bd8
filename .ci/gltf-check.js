// Checks exported .glb files: the Khronos glTF validator (npm `gltf-validator`, found
// through NODE_PATH) must report no errors, and, given an `eval --json` report, the
// volume the `W_free` surface encloses must equal the reported W_free within its error.
//
//   NODE_PATH=DIR/node_modules node .ci/gltf-check.js FILE.glb [REPORT.json]
'use strict';
const fs = require('fs');
const validator = require('gltf-validator');

function chunks(bytes) {
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  if (view.getUint32(0, true) !== 0x46546c67) throw new Error('not a binary glTF');
  let at = 12;
  const out = {};
  while (at < bytes.length) {
    const length = view.getUint32(at, true);
    const type = view.getUint32(at + 4, true);
    out[type] = bytes.subarray(at + 8, at + 8 + length);
    at += 8 + length;
  }
  return { json: JSON.parse(Buffer.from(out[0x4e4f534a]).toString('utf8')), bin: out[0x004e4942] };
}

// Volume enclosed by a mesh node's triangles (divergence theorem, in double).
function enclosedVolume(doc, bin, name) {
  const node = doc.nodes.find((n) => n.name === name && n.mesh !== undefined);
  if (!node) return null;
  const prim = doc.meshes[node.mesh].primitives[0];
  const read = (a, Kind) => {
    const acc = doc.accessors[a];
    const v = doc.bufferViews[acc.bufferView];
    const width = acc.type === 'VEC3' ? 3 : 1;
    const buf = bin.buffer.slice(bin.byteOffset + (v.byteOffset || 0), bin.byteOffset + (v.byteOffset || 0) + v.byteLength);
    return new Kind(buf, 0, acc.count * width);
  };
  const p = read(prim.attributes.POSITION, Float32Array);
  const idx = read(prim.indices, Uint32Array);
  let vol = 0;
  for (let t = 0; t < idx.length; t += 3) {
    const [a, b, c] = [idx[t] * 3, idx[t + 1] * 3, idx[t + 2] * 3];
    const [ax, ay, az, bx, by, bz, cx, cy, cz] = [p[a], p[a + 1], p[a + 2], p[b], p[b + 1], p[b + 2], p[c], p[c + 1], p[c + 2]];
    vol += (ax * (by * cz - bz * cy) - ay * (bx * cz - bz * cx) + az * (bx * cy - by * cx)) / 6;
  }
  return vol;
}

async function main() {
  const [file, reportFile] = process.argv.slice(2);
  const bytes = new Uint8Array(fs.readFileSync(file));
  const report = await validator.validateBytes(bytes, { maxIssues: 50 });
  const i = report.issues;
  console.log(`${file}: ${bytes.length} bytes, ${i.numErrors} errors, ${i.numWarnings} warnings, ${i.numInfos} infos, ${i.numHints} hints (gltf-validator ${report.validatorVersion})`);
  for (const m of i.messages) console.log(`  ${m.severity === 0 ? 'error' : 'note'} ${m.code} at ${m.pointer || ''}: ${m.message}`);
  let ok = i.numErrors === 0;
  if (reportFile) {
    const fom = JSON.parse(fs.readFileSync(reportFile, 'utf8')).figures.w_free;
    const { json, bin } = chunks(bytes);
    const vol = enclosedVolume(json, bin, 'W_free');
    if (vol === null) {
      console.log('  no W_free surface');
      ok = false;
    } else {
      const within = Math.abs(vol - fom.value) <= fom.error;
      console.log(`  W_free encloses ${vol.toFixed(6)} m^3; reported ${fom.value.toFixed(6)} +- ${fom.error.toFixed(6)} m^3: ${within ? 'within' : 'NOT within'} its error`);
      ok = ok && within;
    }
  }
  process.exit(ok ? 0 : 1);
}

main().catch((e) => {
  console.error(e);
  process.exit(1);
});
