#!/usr/bin/env node
// decode.mjs: the WASM decoder's command line, the Node twin of t3dv_c_decode
// (examples/decode_frame.c), so that conformance/run can drive it:
//
//   node decode.mjs IN.t3dv FRAME OUT.ply [--skim L]
//
// FRAME is 0-based on the output timeline (the full one, or skim level L's). Writes a binary
// PLY with vertex x y z nx ny nz (and s t when the file has texture coordinates) and face
// vertex_indices in the canonical order; the frame's textures are read (and so verified) as a
// player would. Exit status: 0 written, 1 the input cannot be decoded (message on stderr, no
// OUT left behind), 2 usage or output errors.
import { readFileSync, renameSync, rmSync, writeFileSync } from 'node:fs';

import { loadT3dv } from './t3dv.js';

function usage() {
  process.stderr.write('usage: decode.mjs IN.t3dv FRAME OUT.ply [--skim L]\n');
  process.exit(2);
}

function u32(s) {
  if (!/^[0-9]{1,10}$/.test(s)) return null;
  const v = Number(s);
  return v <= 0xffffffff ? v : null;
}

const args = process.argv.slice(2);
if (args.length !== 3 && args.length !== 5) usage();
const [input, frameText, out] = args;
const frame = u32(frameText);
if (frame === null) usage();
let skim = null;
if (args.length === 5) {
  if (args[3] !== '--skim') usage();
  skim = u32(args[4]);
  if (skim === null) usage();
}

function fail(message) {
  process.stderr.write(`decode.mjs: ${message}\n`);
  process.exit(1);
}

let bytes;
try {
  bytes = readFileSync(input);
} catch (e) {
  fail(`${input}: ${e.message}`);
}

const t3dv = await loadT3dv();
let file, f;
try {
  file = t3dv.open(bytes, { name: input });
  let target = frame;
  if (skim !== null) {
    const { timeline } = file.skimTimeline(skim);
    if (frame >= timeline.length) {
      fail(`${input}: frame ${frame} outside skim level ${skim}'s ${timeline.length} frames`);
    }
    target = timeline[frame];
  }
  f = file.decode(target, { normals: true });
  for (const s of f.submeshes) if (s.texture !== null) file.texture(s.texture);
} catch (e) {
  if (e && e.name === 'T3dvError') fail(e.message);
  fail(`internal error: ${e && e.stack ? e.stack : e}`);
}

const nv = f.vertexCount, nt = f.triangleCount;
const uv = f.uvs !== null;
const header =
  'ply\nformat binary_little_endian 1.0\n' +
  `comment t3dv decode.mjs (WebAssembly) frame ${f.frame}\n` +
  `element vertex ${nv}\nproperty float x\nproperty float y\nproperty float z\n` +
  'property float nx\nproperty float ny\nproperty float nz\n' +
  (uv ? 'property float s\nproperty float t\n' : '') +
  `element face ${nt}\nproperty list uchar uint vertex_indices\nend_header\n`;
const stride = uv ? 8 : 6;
const vert = new Float32Array(nv * stride);
for (let i = 0; i < nv; ++i) {
  const o = i * stride;
  vert[o] = f.positions[3 * i];
  vert[o + 1] = f.positions[3 * i + 1];
  vert[o + 2] = f.positions[3 * i + 2];
  vert[o + 3] = f.normals[3 * i];
  vert[o + 4] = f.normals[3 * i + 1];
  vert[o + 5] = f.normals[3 * i + 2];
  if (uv) {
    vert[o + 6] = f.uvs[2 * i];
    vert[o + 7] = f.uvs[2 * i + 1];
  }
}
const faces = Buffer.alloc(13 * nt);
for (let t = 0; t < nt; ++t) {
  faces[13 * t] = 3;
  faces.writeUInt32LE(f.indices[3 * t], 13 * t + 1);
  faces.writeUInt32LE(f.indices[3 * t + 1], 13 * t + 5);
  faces.writeUInt32LE(f.indices[3 * t + 2], 13 * t + 9);
}
const tmp = `${out}.tmp`;
try {
  writeFileSync(tmp, Buffer.concat([Buffer.from(header, 'latin1'),
                                    Buffer.from(vert.buffer, vert.byteOffset, vert.byteLength),
                                    faces]));
  renameSync(tmp, out);
} catch (e) {
  rmSync(tmp, { force: true });
  process.stderr.write(`decode.mjs: ${out}: cannot write (${e.message})\n`);
  process.exit(2);
}
file.close();
