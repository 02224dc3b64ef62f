#!/usr/bin/env node
// Streaming playback in headless Chromium (ctest web.stream, tests/web.cmake):
//
//   node stream_test.mjs --web DIR --deps DIR --t3dv BIN --c-decode BIN --source ROOT
//
// Encodes a short capture of six actions with --faststart (at least five keyframes), serves it
// throttled (web/serve.mjs --rate) and asserts: the page streams it (fetch body → the worker's
// push stream), opens it (index and textures, controls live) before half of its bytes have been
// sent, shows the first frame with at most half of them received and the C decoder's digest,
// and plays and seeks once the stream has ended.
// It prints the share of the file received when the first frame was on screen against the
// issue's target (at most half): with the writer's current faststart layout (every keyframe
// before the XFRM and RESD streams) frame 0 needs ~95 % of the file, so that target is reported,
// not asserted, until the writer interleaves the streams.
import { readFileSync, rmSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';

import { startServer } from '../serve.mjs';
import { launchBrowser, makeTemp, nativeDigest as digestOf, parseOptions, run, tally }
  from './common.mjs';

const opt = parseOptions('stream_test.mjs');
const { check, elapsed, finish } = tally();
const pct = (a, b) => `${((100 * a) / b).toFixed(1)} %`;

const tmp = makeTemp('web-stream');
writeFileSync(join(tmp, 'script.txt'),
              'stand 0.5\nraise_arms 0.5\nsquat 0.5\nbow 0.5\nkick 0.5\nturn 0.5\n');
run(opt.t3dv, ['synth', '-o', join(tmp, 'cap'), '--script', join(tmp, 'script.txt'), '--frames',
               '75', '--triangles', '8000', '-q', '-j', '2']);
run(opt.t3dv, ['encode', join(tmp, 'cap'), '-o', join(tmp, 'fast.t3dv'), '--faststart', '-q',
               '-j', '2']);
const size = readFileSync(join(tmp, 'fast.t3dv')).length;
console.log(`fast.t3dv: ${size} bytes (${elapsed()})`);

const nativeDigest = (frame) => digestOf(opt, join(tmp, 'fast.t3dv'), frame);

const rate = 128 * 1024;  // bytes per second: the file takes ~8 s
const server = await startServer({ root: opt.web, data: tmp, rate });
const browser = await launchBrowser(opt.deps);
try {
  const page = await browser.newPage();
  const errors = [];
  page.on('pageerror', (e) => errors.push(String(e)));
  // The decoder and page load unthrottled; then the file at `rate`.
  await page.goto(`${server.url}index.html?src=/data/fast.t3dv`);
  let openedAt = null, shownAt = null;
  const deadline = Date.now() + 60000;
  while (Date.now() < deadline) {
    const s = await page.evaluate(() => [window.t3dvTest.state, window.t3dvTest.shownCount]);
    const sent = server.sent.get('/data/fast.t3dv') || 0;
    if (s[0] === 'error') break;
    if (s[0] === 'ready' && openedAt === null) openedAt = sent;
    if (s[1] > 0) {
      shownAt = sent;
      break;
    }
    await new Promise((r) => setTimeout(r, 20));
  }
  const st = await page.evaluate(() => ({ state: window.t3dvTest.state, error: window.t3dvTest.error,
                                          stream: window.t3dvTest.stream,
                                          info: window.t3dvTest.info }));
  check(st.state === 'ready' && st.stream.streamed,
        `the page streams the file (${st.state}${st.error ? ': ' + st.error : ''})`);
  check(st.info && st.info.keyframeCount >= 5, `the file has ${st.info && st.info.keyframeCount} ` +
        'keyframes (at least 5)');
  check(openedAt !== null && openedAt <= size / 2,
        `opened (index and textures) with ${openedAt} bytes sent (${pct(openedAt, size)})`);
  const got = st.stream.firstShownBytes;
  check(shownAt !== null && got !== null,
        `first frame on screen with ${got} bytes received (${pct(got, size)}), ${shownAt} sent ` +
        `(${elapsed()})`);
  check(got !== null && got <= size / 2,
        `first frame on screen with at most half of the file received (${pct(got, size)})`);
  const d0 = await page.evaluate(() => window.t3dvTest.digest());
  check(d0 === nativeDigest(0), `frame 0 from the stream: digest ${d0.slice(0, 16)}… = C decoder`);
  await page.waitForFunction(() => window.t3dvTest.stream.done, { timeout: 60000 });
  await page.evaluate(() => window.t3dvTest.play());
  await page.waitForFunction(() => window.t3dvTest.shownCount >= 10, { timeout: 30000 });
  const k = 60;
  await page.evaluate(() => window.t3dvTest.pause());
  await page.evaluate((p) => window.t3dvTest.seek(p), k);
  const dk = await page.evaluate(() => window.t3dvTest.digest());
  check(dk === nativeDigest(k), `after the stream: plays, frame ${k}'s digest = C decoder`);
  check(errors.length === 0, `no script errors${errors.length ? ': ' + errors.join(' | ') : ''}`);
} catch (e) {
  check(false, `exception: ${e && e.stack ? e.stack : e}`);
} finally {
  await browser.close();
  await server.close();
  rmSync(tmp, { recursive: true, force: true });
}
finish();
