#!/usr/bin/env node
// The player page in headless Chromium (ctest web.player, tests/web.cmake):
//
//   node player_test.mjs --web DIR --deps DIR --t3dv BIN --c-decode BIN --source ROOT
//
// Makes a short capture and encodes it (t3dv synth + encode), serves DIR (build/<preset>/web)
// on 127.0.0.1, and asserts in the page:
// - the clip plays: the frame counter advances, the canvas is not blank (pixel statistics);
// - frame k's geometry digest in the page (window.t3dvTest.digest) equals the C decoder's
//   (t3dv_c_decode → PLY → conformance/lib/canon.py), reached by sequential play and by a seek;
// - the frame pipeline (frames requested ahead of the play head, buffers recycled): while
//   playing through a loop its queue and outstanding requests stay within their bounds, the
//   frame shown after playing and after a burst of seeks (not awaited) has the C decoder's
//   digest;
// - a damaged file, a newer major version and a failed fetch show their error text.
import { copyFileSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';

import { startServer } from '../serve.mjs';
import { launchBrowser, makeTemp, nativeDigest as digestOf, parseOptions, run, tally }
  from './common.mjs';

const opt = parseOptions('player_test.mjs');
const { check, elapsed, finish } = tally();

// --- the clip -------------------------------------------------------------------------------
const tmp = makeTemp('web-test');
run(opt.t3dv, ['synth', '-o', join(tmp, 'cap'), '--frames', '40', '--triangles', '6000', '-q',
               '-j', '2']);
run(opt.t3dv, ['encode', join(tmp, 'cap'), '-o', join(tmp, 'clip.t3dv'), '-q', '-j', '2']);
const clip = readFileSync(join(tmp, 'clip.t3dv'));
// Damaged: cut short (as by an interrupted download).
writeFileSync(join(tmp, 'damaged.t3dv'), clip.subarray(0, clip.length - 1000));
copyFileSync(join(opt.source, 'conformance/vectors/reject/r21_newer_major.t3dv'),
             join(tmp, 'major.t3dv'));
console.log(`clip: ${clip.length} bytes (${elapsed()})`);

const nativeDigest = (frame, skim = null) => digestOf(opt, join(tmp, 'clip.t3dv'), frame, skim);

// --- the browser ----------------------------------------------------------------------------
const server = await startServer({ root: opt.web, data: tmp });
const browser = await launchBrowser(opt.deps, ['--ignore-gpu-blocklist', '--window-size=800,600']);
const pageErrors = [];
async function openPage(src) {
  const page = await browser.newPage();
  await page.setViewport({ width: 800, height: 600 });
  page.on('pageerror', (e) => pageErrors.push(String(e)));
  page.on('console', (m) => {
    if (m.type() === 'error' && !/Failed to load resource/.test(m.text())) pageErrors.push(m.text());
  });
  await page.goto(`${server.url}index.html?src=${encodeURIComponent(src)}`);
  return page;
}
const waitState = (page, timeout = 30000) => waitReady(page, timeout).catch(async (e) => {
  const s = await page.evaluate(() => [window.t3dvTest && window.t3dvTest.state,
    document.getElementById('status').textContent, document.getElementById('error').textContent]);
  throw new Error(`${e.message}; page state ${s.join(' | ')}`);
});
const waitReady = (page, timeout) =>
  page.waitForFunction(() => window.t3dvTest && ['ready', 'error'].includes(window.t3dvTest.state) &&
                       (window.t3dvTest.state === 'error' || window.t3dvTest.shownCount > 0),
                       { timeout, polling: 50 });

try {
  // Plays.
  const page = await openPage('/data/clip.t3dv');
  await waitState(page);
  const state = await page.evaluate(() => [window.t3dvTest.state, window.t3dvTest.error]);
  check(state[0] === 'ready', `the clip opens (${state.join(': ')}; ${elapsed()})`);
  const frames = await page.evaluate(() => window.t3dvTest.info.frameCount);
  await page.evaluate(() => window.t3dvTest.play());
  const first = await page.evaluate(() => window.t3dvTest.shown.pos);
  // Under load the player drops frames to keep the file's fps and loops, so a later sample can
  // land on the first position again: wait for a shown frame at another position.
  await page.waitForFunction((f) => window.t3dvTest.shownCount >= 12 && window.t3dvTest.shown.pos !== f,
                             { timeout: 30000, polling: 10 }, first).catch(() => {});
  const later = await page.evaluate(() => [window.t3dvTest.shown.pos, window.t3dvTest.shownCount]);
  check(later[0] !== first, `the frame counter advances while playing (shown ${later[1]} frames, ` +
        `at timeline position ${later[0]} of ${frames})`);
  const text = await page.$eval('#frame', (e) => e.textContent);
  check(/^\d+ \(\d+\/\d+\)$/.test(text), `the page shows the frame number ("${text}")`);
  // Through the loop's end and on (the queue wraps): its bounds sampled meanwhile.
  const bounds = await page.evaluate(async (n) => {
    const t = window.t3dvTest;
    const start = t.shownCount, worst = { queued: 0, outstanding: 0, window: 0 };
    const t0 = performance.now();
    while (t.shownCount < start + n + 10 && performance.now() - t0 < 30000) {
      const q = t.pipeline;
      for (const k of Object.keys(worst)) worst[k] = Math.max(worst[k], q[k]);
      await new Promise((r) => setTimeout(r, 5));
    }
    return { ...worst, shown: t.shownCount - start };
  }, frames);
  check(bounds.queued <= bounds.window + 1 && bounds.outstanding <= bounds.window + 3 &&
        bounds.window >= 1,
        `while playing ${bounds.shown} frames: at most ${bounds.queued} decoded frames queued ` +
        `and ${bounds.outstanding} requests outstanding (window ${bounds.window} positions ahead)`);
  await page.evaluate(() => window.t3dvTest.pause());
  const played = await page.evaluate(() => window.t3dvTest.shown);
  const playedDigest = await page.evaluate(() => window.t3dvTest.digest());
  check(playedDigest === nativeDigest(played.frame),
        `after playing, the frame shown (${played.frame}) has the C decoder's digest`);
  const px = await page.evaluate(() => window.t3dvTest.pixelStats());
  if (process.env.T3DV_SCREENSHOT) await page.screenshot({ path: process.env.T3DV_SCREENSHOT });
  check(px.nonBackground > 0.02 && px.std > 4,
        `the canvas is not blank (${(100 * px.nonBackground).toFixed(1)} % non-background ` +
        `pixels, luminance mean ${px.mean.toFixed(1)} sd ${px.std.toFixed(1)})`);

  // Sequential play to k, then a seek from elsewhere to k: the same digest as the C decoder.
  const k = Math.min(frames - 1, 27);
  for (let i = 0; i <= k; ++i) await page.evaluate((p) => window.t3dvTest.seek(p), i);
  const seqDigest = await page.evaluate(() => window.t3dvTest.digest());
  const nat = nativeDigest(k);
  check(seqDigest === nat, `frame ${k} after sequential play: page ${seqDigest.slice(0, 16)}… ` +
        `C decoder ${nat.slice(0, 16)}…`);
  await page.evaluate((p) => window.t3dvTest.seek(p), frames - 1);
  await page.evaluate((p) => window.t3dvTest.seek(p), 3);
  await page.evaluate((p) => window.t3dvTest.seek(p), k);
  const seekDigest = await page.evaluate(() => window.t3dvTest.digest());
  check(seekDigest === seqDigest, `frame ${k} after a seek: ${seekDigest.slice(0, 16)}…`);
  // A burst of seeks, only the last awaited: the earlier ones' requests are dropped.
  const burst = await page.evaluate(async (n) => {
    const t = window.t3dvTest;
    let last = null;
    for (let i = 1; i <= 10; ++i) last = t.seek((i * 7) % n);
    await last;
    return t.shown;
  }, frames);
  const burstDigest = await page.evaluate(() => window.t3dvTest.digest());
  check(burst.pos === (10 * 7) % frames && burstDigest === nativeDigest(burst.frame),
        `after a burst of 10 seeks: position ${burst.pos}, the C decoder's digest`);
  const n0 = nativeDigest(0);
  await page.evaluate(() => window.t3dvTest.seek(0));
  check(await page.evaluate(() => window.t3dvTest.digest()) === n0, 'frame 0 after a seek back');
  const cls = await page.$eval('#class', (e) => e.textContent);
  check(/^\d+$/.test(cls), `the page shows the frame's class (${cls})`);
  // The highest skim level plays its own timeline.
  const levels = await page.evaluate(() => window.t3dvTest.levels);
  const top = levels[levels.length - 1];
  if (top > 0) {
    await page.evaluate((l) => window.t3dvTest.setLevel(l), top);
    const tl = await page.evaluate(() => window.t3dvTest.timeline);
    const pos = Math.min(1, tl.length - 1);
    await page.evaluate((p) => window.t3dvTest.seek(p), pos);
    const d = await page.evaluate(() => window.t3dvTest.digest());
    check(tl.length <= frames && d === nativeDigest(pos, top),
          `skim level ${top}: ${tl.length} of ${frames} frames, position ${pos}'s digest equals ` +
          `t3dv_c_decode --skim ${top}`);
  } else {
    check(false, `the clip has no skim level above 0 (levels ${levels})`);
  }
  await page.close();

  // Errors are shown on the page.
  for (const [src, want, what] of [
    ['/data/damaged.t3dv', /(truncated|corrupt|parse).*\/data\/damaged\.t3dv/i,
     'a damaged file (naming its URL)'],
    ['/data/major.t3dv', /unsupported.*\/data\/major\.t3dv/i, 'a newer major version (naming its URL)'],
    ['/data/missing.t3dv', /cannot fetch .*404/i, 'a failed fetch'],
  ]) {
    const p = await openPage(src);
    await waitState(p);
    const [st, shown] = await p.evaluate(() => [window.t3dvTest.state,
      !document.getElementById('error').hidden ? document.getElementById('error').textContent : '']);
    check(st === 'error' && want.test(shown), `${what} shows its error: "${shown.slice(0, 120)}"`);
    await p.close();
  }
  check(pageErrors.length === 0, `no script errors on the pages${pageErrors.length ? ': ' +
        pageErrors.join(' | ') : ''}`);
} catch (e) {
  check(false, `exception: ${e && e.stack ? e.stack : e}`);
} finally {
  await browser.close();
  await server.close();
  rmSync(tmp, { recursive: true, force: true });
}
finish();
