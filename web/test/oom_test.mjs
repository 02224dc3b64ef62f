#!/usr/bin/env node
// Out of memory in the WebAssembly decoder (ctest web.oom, tests/web.cmake):
//
//   node oom_test.mjs --web DIR --vector FILE.t3dv
//
// The WASM build has C++ exceptions off, so a failed allocation aborts the instance. With the
// shipped build (its 2 GiB heap limit), the test takes the heap itself: it allocates from the
// instance (its exported malloc) until nothing more fits, then decodes a frame, whose keyframe
// needs memory. It asserts that the decode throws a fatal T3dvError OUT_OF_MEMORY naming the
// frame and the file, that every later call on that instance throws it again, and that a new
// instance (loadT3dv) decodes the frame. The heap pages are reserved, not written: the test
// needs little real memory.
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { pathToFileURL } from 'node:url';

import { parseOptions, tally } from './common.mjs';

const opt = parseOptions('oom_test.mjs', ['web', 'vector']);
const { check, finish } = tally();
const { loadT3dv, Status, T3dvError } = await import(pathToFileURL(join(opt.web, 't3dv.js')).href);
const bytes = readFileSync(opt.vector);
const name = 'oom-test.t3dv';

try {
  const t3dv = await loadT3dv();
  const file = t3dv.open(bytes, { name });
  // Take the heap: blocks from 256 MiB down to 16 bytes, each size until malloc returns 0.
  let taken = 0;
  for (let size = 256 << 20; size >= 16; size >>= 2) {
    while (t3dv.m._malloc(size)) taken += size;
  }
  check(taken > 1 << 30, `the heap is taken (${(taken / 1048576).toFixed(0)} MiB allocated)`);
  let err = null;
  try {
    file.decode(0);
  } catch (e) {
    err = e;
  }
  check(err instanceof T3dvError && err.status === Status.OUT_OF_MEMORY && err.fatal,
        `decoding then fails with a fatal OUT_OF_MEMORY (${err && err.name}: ${err && err.status})`);
  check(err && /^out of memory decoding frame 0 of oom-test\.t3dv/.test(err.message),
        `the message names the frame and the file: "${err && err.message}"`);
  check(t3dv.failed !== null, 'the instance is marked unusable');
  let again = null;
  try {
    file.info.frameCount;
    file.decode(1);
  } catch (e) {
    again = e;
  }
  check(again instanceof T3dvError && again.fatal && again.message === err.message,
        'a later call throws the same fatal error');
  let reopen = null;
  try {
    t3dv.open(bytes, { name });
  } catch (e) {
    reopen = e;
  }
  check(reopen instanceof T3dvError && reopen.fatal, 'opening another file on it throws too');
  file.close();
  const fresh = await loadT3dv();
  const f = fresh.open(bytes, { name }).decode(0);
  check(f.vertexCount > 0, `a new instance decodes the frame (${f.vertexCount} vertices)`);
} catch (e) {
  check(false, `exception: ${e && e.stack ? e.stack : e}`);
}
finish();
