#!/usr/bin/env node
// The web decoder in headless Chromium against the native decoder and per-frame Draco (issue
// 22), run on demand:
//
//   node bench/web_bench.mjs [--frames 300] [--triangles 30000] [--play-seconds S]
//                            [--viewport 800x600] [--build build/release]
//                            [--native-bin DIR] [--file IN.t3dv] [--decode-render 0|1]
//                            [--decode-tick timer|raf] [--decode-ahead N[,N...]]
//                            [--decode-pass-only 1]
//
// Makes a capture (t3dv synth), encodes it with t3dv (default quality) and every frame with
// Debian's draco_encoder (cl 7, qp 11, qt 10: the README's Draco baseline), or with --file
// benches that file instead (no Draco baseline then: its frames are not at hand as meshes).
// --build is where the web parts are (BUILD/web, BUILD/web-deps); --native-bin where t3dv and
// bench_capi are (default BUILD/bin). Then, in one run:
// - in a Chromium page (cross-origin isolated: 5 µs timers), on the same frames: t3dv decode ms
//   per frame with the keyframe cached (medians over every such frame of 5 passes), in place
//   (views over the decoder's memory, as t3dv_get_frame_view) and copied out, with and without
//   normals; keyframe load ms (the first frame of each keyframe in a fresh handle); draco3d's
//   WASM decode ms per frame (arrays extracted);
// - the native decoder on the same file (bench_capi, normals off), and the ratios;
// - the player page playing the file at its fps (looping, for --play-seconds, default one pass
//   of the file): frames shown per second, frames shown more than one frame interval after they
//   fell due, positions skipped; the page's memory (JS heaps of the page and its decoder
//   thread, the WebAssembly heaps);
// - the shipped sizes;
// - the decode side of playback, apart from the renderer: the player page with ?render=0 (all
//   but the WebGL draw: its worker decodes, copies and transfers each frame, with the keyframe
//   prefetch hints the player sends, the page puts it into the scene's buffers) plays one whole
//   pass of the file at its fps, and for every position the page logs when it fell due, when
//   it was requested, when the frame was received from the worker and when it was shown (put
//   into the scene's buffers: "ready"). The player requests frames ahead of the play head (3
//   frame intervals by default); --decode-ahead N runs the pass with ?ahead=N, a list (3,0) runs
//   one pass per value in the same run (0: each frame requested only once it is due).
//   Printed: frames shown within their own frame interval, shown more than one interval after
//   they fell due, never ready (skipped: the player was behind), the median, p99 and worst
//   lateness, and the worker's decode ms per frame (median, p99, max), keyframe loads apart.
//   The page's play clock ticks on requestAnimationFrame and, with ?tick=timer (the default
//   here, --decode-tick raf: not), also on a timer at each position's due time: the page
//   repaints only ~8-19 times a second on this machine's software compositing, which would
//   otherwise delay each request by up to a repaint interval. --decode-render 1 runs that pass
//   with the renderer on; --decode-pass-only 1 skips everything else.
import { execFileSync } from 'node:child_process';
import { mkdtempSync, readdirSync, rmSync, statSync, symlinkSync } from 'node:fs';
import { createRequire } from 'node:module';
import { cpus, loadavg, tmpdir } from 'node:os';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

const here = dirname(fileURLToPath(import.meta.url));
const opt = { frames: '300', triangles: '30000', build: join(here, '..', 'build', 'release') };
for (let i = 2; i < process.argv.length; i += 2) opt[process.argv[i].slice(2)] = process.argv[i + 1];
const build = resolve(opt.build);
const web = join(build, 'web');
const nativeBin = resolve(opt['native-bin'] || join(build, 'bin'));
const only = opt['decode-pass-only'] === '1';
const { startServer } = await import(join(here, '..', 'web', 'serve.mjs'));
const puppeteer = createRequire(join(build, 'web-deps', 'package.json'))('puppeteer-core');

const tmp = mkdtempSync(join(tmpdir(), 't3dv-web-bench-'));
const run = (cmd, args) => execFileSync(cmd, args, { stdio: ['ignore', 'pipe', 'inherit'] });
const t3dv = join(nativeBin, 't3dv');
let objs = [];
if (opt.file) {
  symlinkSync(resolve(opt.file), join(tmp, 'clip.t3dv'));
} else {
  run(t3dv, ['synth', '-o', join(tmp, 'cap'), '--frames', opt.frames, '--triangles',
             opt.triangles, '-q', '-j', '2']);
  run(t3dv, ['encode', join(tmp, 'cap'), '-o', join(tmp, 'clip.t3dv'), '-q', '-j', '2']);
  objs = readdirSync(join(tmp, 'cap')).filter((f) => f.endsWith('.obj')).sort();
  if (!only) {
    for (const f of objs) {
      run('draco_encoder', ['-i', join(tmp, 'cap', f), '-o', join(tmp, f.replace('.obj', '.drc')),
                            '-cl', '7', '-qp', '11', '-qt', '10']);
    }
  }
}
const drcBytes = only ? 0 :
  objs.reduce((s, f) => s + statSync(join(tmp, f.replace('.obj', '.drc'))).size, 0);

// One pass of the file at its fps on a player page (the decode side of playback, see the
// header): from position 0 to the last, not looping, every position logged by the page.
async function decodePass(p) {
  const loadStart = loadavg()[0];
  const info = await p.evaluate(async () => {
    const t = window.t3dvTest;
    document.getElementById('loop').checked = false;
    const n = t.timeline.length;
    // Shown at the end, playing restarts at 0: position 0 is requested like the others.
    await t.seek(n - 1);
    t.resetPlayStats();
    window.benchRaf = 0;
    const count = () => { window.benchRaf++; requestAnimationFrame(count); };
    requestAnimationFrame(count);
    // The page's main thread: tasks of 50 ms or more (what delays its clock and the frames'
    // arrival, whatever it is doing).
    window.benchLong = [];
    new PerformanceObserver((l) => {
      for (const e of l.getEntries()) window.benchLong.push(e.duration);
    }).observe({ type: 'longtask' });
    window.benchT0 = performance.now();
    t.play();
    const ahead = new URLSearchParams(location.search).get('ahead');
    return { n, fps: t.info.fps, drawing: t.drawing, ahead: ahead === null ? 3 : Number(ahead),
             timer: location.search.includes('tick=timer') };
  });
  await p.waitForFunction(() => !window.t3dvTest.playing,
                          { timeout: (info.n / info.fps + 120) * 1000, polling: 100 });
  // The last position's frame may still be on its way.
  await p.waitForFunction((n) => window.t3dvTest.playLog.at(-1)?.pos === n - 1,
                          { timeout: 5000 }, info.n).catch(() => {});
  const r = await p.evaluate(async () => ({
    log: window.t3dvTest.playLog, stats: window.t3dvTest.playStats, raf: window.benchRaf,
    long: window.benchLong,
    ms: performance.now() - window.benchT0, prefetch: await window.t3dvTest.prefetchLog(),
    error: window.t3dvTest.error,
  }));
  r.load = loadavg()[0];
  r.loadStart = loadStart;
  await p.close();
  if (r.error) throw new Error(`decode pass: the page failed: ${r.error}`);
  return { ...info, ...r };
}

function printPass(p) {
  const interval = 1000 / p.fps;
  const sorted = (a) => [...a].sort((x, y) => x - y);
  const q = (a, f) => (a.length ? sorted(a)[Math.max(0, Math.ceil(f * a.length) - 1)] : NaN);
  const max = (a) => (a.length ? Math.max(...a) : NaN);
  const f1 = (x) => x.toFixed(1), f2 = (x) => x.toFixed(2);
  const trio = (a) => `median ${f2(q(a, 0.5))}, p99 ${f2(q(a, 0.99))}, max ${f2(max(a))}`;
  const log = p.log;
  const late = log.map((e) => e.ready - e.due);
  // The player's schedule is its own clock (posF, advanced per tick); against the wall clock's
  // (position 0's due time + pos intervals) as well, in case the player's clock slipped.
  const first = log.length ? log[0].due - log[0].pos * interval : 0;
  const wall = log.map((e) => e.ready - (first + e.pos * interval));
  const onTime = late.filter((x) => x <= interval).length;
  const cached = log.filter((e) => !e.load), loads = log.filter((e) => e.load);
  const pf = p.prefetch.filter((e) => e.load);
  console.log(`decode side of playback: player page ${p.drawing ? 'rendering (WebGL)' :
              '?render=0 (no WebGL draw)'}, clock on ${p.timer ? 'a timer at each due time' :
              'requestAnimationFrame only'}, frames requested ${p.ahead ? `${p.ahead} ` +
              'intervals ahead' : 'when due (ahead=0)'}, one pass of ${p.n} positions at ` +
              `${f2(p.fps)} fps ` +
              `(interval ${f1(interval)} ms) in ${f1(p.ms / 1000)} s; the page repainted ` +
              `${f1((1000 * p.raf) / p.ms)} times/s; load average ${f2(p.loadStart)} -> ` +
              `${f2(p.load)} (start -> end) on ` +
              `${cpus().length} CPUs`);
  console.log(`  shown on the page within one interval of falling due: ${onTime}; more than one ` +
              `interval late: ${log.length - onTime} (player's own count ${p.stats.late}); ` +
              `never ready (skipped, the player behind): ${p.n - log.length}`);
  if (log.length < p.n) {
    // Where the skipped positions are, and the play clock's step over them (the time between
    // the due times of the positions shown either side): a step of two intervals or more is a
    // clock tick that came late (the page's main thread), a short one a frame that did not.
    const byPos = new Map(log.map((e) => [e.pos, e]));
    const skipped = [];
    for (let pos = 0; pos < p.n && skipped.length < 10; ++pos) {
      if (byPos.has(pos)) continue;
      let a = pos - 1, b = pos + 1;
      while (a >= 0 && !byPos.has(a)) --a;
      while (b < p.n && !byPos.has(b)) ++b;
      const step = a >= 0 && b < p.n ?
        `, clock step ${f1(byPos.get(b).due - byPos.get(a).due)} ms from ${a} to ${b}` : '';
      skipped.push(`${pos}${step}`);
    }
    console.log(`    skipped positions (the first 10): ${skipped.join('; ')}`);
  }
  console.log(`  lateness (shown - due), ms: ${trio(late)}; against the wall-clock schedule: ` +
              `p99 ${f2(q(wall, 0.99))}, max ${f2(max(wall))}`);
  console.log(`    requested -> received (worker round trip): ` +
              `${trio(log.map((e) => e.received - e.requested))}`);
  console.log(`    received -> due (the frame's margin; negative: it came after falling due): ` +
              `${trio(log.map((e) => e.due - e.received))}, ` +
              `${log.filter((e) => e.received > e.due).length} came after falling due`);
  console.log(`    max(due, received) -> shown (the page's tick and the buffer fill): ` +
              `${trio(log.map((e) => e.ready - Math.max(e.due, e.received)))}`);
  console.log(`    the page's main thread: ${p.long.length} tasks of 50 ms or more ` +
              `(${p.long.length ? `max ${f1(max(p.long))}, total ` +
                `${f1(p.long.reduce((a, b) => a + b, 0))} ms` : 'none'})`);
  console.log(`  worker decode call, ms/frame: keyframe cached (${cached.length} frames) ` +
              `${trio(cached.map((e) => e.decodeMs))}; keyframe loaded in the frame's own ` +
              `request (${loads.length}) ` +
              `${loads.length ? trio(loads.map((e) => e.decodeMs)) : '-'}`);
  console.log(`  worker per request (decode + copies + post), ms: ` +
              `${trio(log.map((e) => e.workerMs))}`);
  console.log(`  keyframe prefetch (the player's 'ahead' hints, decoded when idle): ` +
              `${p.prefetch.length} decodes, ${pf.length} keyframe loads ` +
              `${pf.length ? trio(pf.map((e) => e.ms)) : ''}`);
}

const server = await startServer({ root: web, data: tmp, isolated: true });
const browser = await puppeteer.launch({
  executablePath: '/usr/bin/chromium', headless: true,
  args: ['--no-sandbox', '--headless=new', '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
         '--enable-precise-memory-info', '--window-size=800,600'],
});
try {
  const page = await browser.newPage();
  await page.goto(`${server.url}index.html`);
  const r = only ? null : await page.evaluate(async (names) => {
    const { loadT3dv, loadDracoDecoder } = await import('./t3dv.js');
    const med = (a) => { const b = [...a].sort((x, y) => x - y); return b[b.length >> 1]; };
    const t3dv = await loadT3dv();
    const bytes = new Uint8Array(await (await fetch('/data/clip.t3dv')).arrayBuffer());
    const file = t3dv.open(bytes);
    const n = file.info.frameCount;
    // Passes of sequential decoding: every call timed (5 µs timers when isolated), the frames
    // whose keyframe was the previous frame's kept.
    const first = {};
    let triangles = 0;
    const pass = (options, into) => {
      let prev = -1;
      for (let i = 0; i < n; ++i) {
        const t0 = performance.now();
        const f = file.decode(i, options);
        const dt = performance.now() - t0;
        triangles = Math.max(triangles, f.triangleCount);
        if (f.keyframe === prev) into.push(dt);
        prev = f.keyframe;
        if (!(f.keyframe in first)) first[f.keyframe] = i;
      }
    };
    const modes = {
      view: { normals: false, view: true }, copy: { normals: false },
      viewNormals: { normals: true, view: true }, copyNormals: { normals: true },
    };
    const cached = {};
    for (const k of Object.keys(modes)) cached[k] = [];
    cached.into = [];
    // In place, then copied into the caller's own arrays, reused from frame to frame (as
    // bench_capi's decode+copies and a player refilling its vertex buffers do).
    const own = {};
    const into = (i) => {
      const f = file.decode(i, modes.view);
      for (const a of ['positions', 'uvs', 'indices']) {
        if (!f[a]) continue;
        if (!own[a] || own[a].length !== f[a].length) own[a] = new f[a].constructor(f[a].length);
        own[a].set(f[a]);
      }
      return f;
    };
    const passInto = (out) => {
      let prev = -1;
      for (let i = 0; i < n; ++i) {
        const t0 = performance.now();
        const f = into(i);
        const dt = performance.now() - t0;
        if (f.keyframe === prev) out.push(dt);
        prev = f.keyframe;
      }
    };
    pass(modes.copy, []);
    for (let p = 0; p < 5; ++p) {
      for (const [k, o] of Object.entries(modes)) pass(o, cached[k]);
      passInto(cached.into);
    }
    const cachedN = cached.view.length;
    for (const k of Object.keys(cached)) cached[k] = med(cached[k]);
    file.close();
    const loads = [];
    for (let rep = 0; rep < 3; ++rep) {
      for (const k of Object.keys(first)) {
        const h = t3dv.open(bytes);
        loads.push(h.decode(first[k], { normals: true }).decodeMs);
        h.close();
      }
    }
    const draco = names.length ? await loadDracoDecoder() : null;
    const drc = [];
    for (const name of names) {
      drc.push(new Int8Array(await (await fetch(`/data/${name}`)).arrayBuffer()));
    }
    const dms = [];
    for (let pass = 0; pass < 3; ++pass) {
      for (const b of drc) {
        const t0 = performance.now();
        const dec = new draco.Decoder();
        const mesh = new draco.Mesh();
        const st = dec.DecodeArrayToMesh(b, b.length, mesh);
        if (!st.ok()) throw new Error(st.error_msg());
        const np = mesh.num_points(), nf = mesh.num_faces();
        for (let a = 0; a < mesh.num_attributes(); ++a) {
          const attr = dec.GetAttribute(mesh, a);
          const c = attr.num_components();
          const p = draco._malloc(np * c * 4);
          dec.GetAttributeDataArrayForAllPoints(mesh, attr, draco.DT_FLOAT32, np * c * 4, p);
          new Float32Array(draco.HEAPF32.buffer, p, np * c).slice();
          draco._free(p);
        }
        const p = draco._malloc(nf * 12);
        dec.GetTrianglesUInt32Array(mesh, nf * 12, p);
        new Uint32Array(draco.HEAPU32.buffer, p, nf * 3).slice();
        draco._free(p);
        draco.destroy(st); draco.destroy(mesh); draco.destroy(dec);
        if (pass > 0) dms.push(performance.now() - t0);
      }
    }
    return { n, keyframes: Object.keys(first).length, cached, cachedN, triangles,
             load: med(loads), loadN: loads.length, draco: dms.length ? med(dms) : null,
             dracoN: dms.length,
             fileBytes: bytes.length, ua: navigator.userAgent, isolated: crossOriginIsolated };
  }, objs.map((f) => f.replace('.obj', '.drc')));
  await page.close();
  const native = join(nativeBin, 'bench_capi');
  let nat = null;
  if (!only && statSync(native, { throwIfNoEntry: false })) {
    const text = run(native, [join(tmp, 'clip.t3dv'), '5']).toString().trim();
    const m = text.match(/C decode\+view ([0-9.]+).*C decode\+copies ([0-9.]+)/);
    nat = { text, view: Number(m[1]), copy: Number(m[2]) };
  }

  // The player page playing the file at its fps.
  const [vw, vh] = (opt.viewport || '800x600').split('x').map(Number);
  const openPlayer = async (query) => {
    const p = await browser.newPage();
    await p.setViewport({ width: vw, height: vh });
    await p.goto(`${server.url}index.html?src=/data/clip.t3dv${query}`);
    await p.waitForFunction(() => window.t3dvTest && window.t3dvTest.state === 'ready' &&
                            window.t3dvTest.shownCount > 0 && window.t3dvTest.stream.done,
                            { timeout: 120000 });
    return p;
  };
  const decodeRender = opt['decode-render'] === '1';
  const decodeTick = opt['decode-tick'] || 'timer';
  const passes = [];
  for (const ahead of (opt['decode-ahead'] || '3').split(',')) {
    passes.push(await decodePass(await openPlayer((decodeRender ? '' : '&render=0') +
                                                  (decodeTick === 'timer' ? '&tick=timer' : '') +
                                                  `&ahead=${Number(ahead)}`)));
  }
  if (only) {
    for (const pass of passes) printPass(pass);
  } else {
    const player = await openPlayer('');
    const fps = await player.evaluate(() => window.t3dvTest.info.fps);
    const seconds = Number(opt['play-seconds'] || r.n / fps);
    await player.evaluate(() => {
      document.getElementById('loop').checked = true;
      window.t3dvTest.resetPlayStats();
      // The page's own frame rate (requestAnimationFrame callbacks: each renders the scene).
      window.benchRaf = 0;
      const count = () => { window.benchRaf++; requestAnimationFrame(count); };
      requestAnimationFrame(count);
      window.t3dvTest.play();
    });
    const t0 = Date.now();
    await new Promise((ok) => setTimeout(ok, 1000 * seconds));
    const play = await player.evaluate(() => {
      window.t3dvTest.pause();
      return { ...window.t3dvTest.playStats, raf: window.benchRaf,
               decodeMs: Number(document.getElementById('decode').textContent) };
    });
    const playS = (Date.now() - t0) / 1000;
    const cdp = await player.target().createCDPSession();
    const pageHeap = await cdp.send('Runtime.getHeapUsage');
    const workers = player.workers();
    const workerHeap = workers.length ?
      await workers[0].client.send('Runtime.getHeapUsage') : null;
    const wasm = await player.evaluate(() => window.t3dvTest.workerMemory());
    await player.close();

    const size = (f) => statSync(join(web, f)).size;
    const core = size('t3dv_core.wasm') + size('t3dv_core.js') + size('t3dv.js');
    const deps = size('vendor/draco/draco_decoder.wasm') + size('vendor/draco/draco_decoder.cjs') +
                 size('vendor/zstddec.mjs');
    const mib = (b) => `${(b / 1048576).toFixed(1)} MiB`;
    const c = r.cached;
    console.log(`${r.ua.match(/Chrome\/\S+/)[0]}, ${opt.file || 'synth'}: ${r.n} frames of ` +
                `~${r.triangles} triangles, ` +
                `${r.keyframes} keyframes, ${(r.fileBytes / 1048576).toFixed(2)} MiB` +
                (r.isolated ? '' : ' (page not cross-origin isolated: 100 µs timers)'));
    console.log(`t3dv decode, keyframe cached (median of ${r.cachedN} frames, 5 passes), ` +
                `ms/frame:`);
    console.log(`  in place (views):  ${c.view.toFixed(3)} without normals, ` +
                `${c.viewNormals.toFixed(3)} with`);
    console.log(`  copied out:        ${c.copy.toFixed(3)} without normals, ` +
                `${c.copyNormals.toFixed(3)} with (new arrays per frame)`);
    console.log(`  in place + copied into reused arrays: ${c.into.toFixed(3)} without normals`);
    if (nat) {
      console.log(`native, same file, same run (bench_capi, normals off): C decode+view ` +
                  `${nat.view.toFixed(4)} ms, C decode+copies ${nat.copy.toFixed(4)} ms`);
      console.log(`  ratio WASM/native: in place ${(c.view / nat.view).toFixed(2)}x, into ` +
                  `reused arrays ${(c.into / nat.copy).toFixed(2)}x (target: at most 2x); new ` +
                  `arrays ` +
                  `${(c.copy / nat.copy).toFixed(2)}x`);
    } else {
      console.log(`(build bench_capi for the native figures: ${native} not found)`);
    }
    console.log(`t3dv keyframe load (median of ${r.loadN}):  ${r.load.toFixed(2)} ms`);
    if (r.draco !== null) {
      console.log(`draco3d decode per frame (median of ${r.dracoN}): ${r.draco.toFixed(2)} ` +
                  `ms/frame`);
    } else {
      console.log('draco3d: no baseline for --file (its frames are not at hand as meshes)');
    }
    console.log(`player (${vw}x${vh}) at ${fps.toFixed(2)} fps for ${playS.toFixed(1)} s: ` +
                `${play.played} frames ` +
                `shown (${(play.played / playS).toFixed(1)} fps), ${play.late} late by more than ` +
                `one frame interval, ${play.skipped} skipped; the page rendered ` +
                `${(play.raf / playS).toFixed(1)} times per second (WebGL on SwiftShader, CPU)`);
    console.log(`page memory: JS heap ${mib(pageHeap.usedSize)} (page) + ` +
                `${workerHeap ? mib(workerHeap.usedSize) : '?'} (decoder thread); WebAssembly ` +
                `${mib(wasm.core)} (t3dv) + ${mib(wasm.draco)} (draco3d)`);
    console.log(`bytes per frame: t3dv ${(r.fileBytes / r.n).toFixed(0)} (texture included)` +
                (objs.length ? `, Draco ${(drcBytes / objs.length).toFixed(0)} (geometry only)` :
                               ''));
    console.log(`shipped: t3dv_core.wasm + t3dv_core.js + t3dv.js ${core} bytes; with draco3d ` +
                `and zstddec ${core + deps} bytes`);
    for (const pass of passes) printPass(pass);
  }
} finally {
  await browser.close();
  await server.close();
  rmSync(tmp, { recursive: true, force: true });
}
