#!/usr/bin/env node
// The web decoder in headless Chromium against per-frame Draco (issue 22), run on demand:
//
//   node bench/web_bench.mjs [--frames 60] [--triangles 30000] [--build build/release]
//
// Makes a capture (t3dv synth), encodes it with t3dv (default quality) and every frame with
// Debian's draco_encoder (cl 7, qp 11, qt 10: the README's Draco baseline), then in one
// Chromium page, on the same frames: t3dv decode ms per frame with the keyframe cached,
// keyframe load ms (the first frame of each keyframe in a fresh handle), and draco3d's WASM
// decode ms per frame (arrays extracted, as the t3dv decode returns them). Prints medians and
// the shipped sizes.
import { execFileSync } from 'node:child_process';
import { mkdtempSync, readdirSync, rmSync, statSync } from 'node:fs';
import { createRequire } from 'node:module';
import { tmpdir } from 'node:os';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

const here = dirname(fileURLToPath(import.meta.url));
const opt = { frames: '60', triangles: '30000', build: join(here, '..', 'build', 'release') };
for (let i = 2; i < process.argv.length; i += 2) opt[process.argv[i].slice(2)] = process.argv[i + 1];
const build = resolve(opt.build);
const web = join(build, 'web');
const { startServer } = await import(join(here, '..', 'web', 'serve.mjs'));
const puppeteer = createRequire(join(build, 'web-deps', 'package.json'))('puppeteer-core');

const tmp = mkdtempSync(join(tmpdir(), 't3dv-web-bench-'));
const run = (cmd, args) => execFileSync(cmd, args, { stdio: ['ignore', 'pipe', 'inherit'] });
const t3dv = join(build, 'bin', 't3dv');
run(t3dv, ['synth', '-o', join(tmp, 'cap'), '--frames', opt.frames, '--triangles', opt.triangles,
           '-q', '-j', '2']);
run(t3dv, ['encode', join(tmp, 'cap'), '-o', join(tmp, 'clip.t3dv'), '-q', '-j', '2']);
const objs = readdirSync(join(tmp, 'cap')).filter((f) => f.endsWith('.obj')).sort();
for (const f of objs) {
  run('draco_encoder', ['-i', join(tmp, 'cap', f), '-o', join(tmp, f.replace('.obj', '.drc')),
                        '-cl', '7', '-qp', '11', '-qt', '10']);
}
const drcBytes = objs.reduce((s, f) => s + statSync(join(tmp, f.replace('.obj', '.drc'))).size, 0);

const server = await startServer({ root: web, data: tmp });
const browser = await puppeteer.launch({
  executablePath: '/usr/bin/chromium', headless: true,
  args: ['--no-sandbox', '--headless=new', '--use-angle=swiftshader', '--enable-unsafe-swiftshader'],
});
try {
  const page = await browser.newPage();
  await page.goto(`${server.url}index.html`);
  const r = await page.evaluate(async (names) => {
    const { loadT3dv, loadDracoDecoder } = await import('./t3dv.js');
    const med = (a) => { const b = [...a].sort((x, y) => x - y); return b[b.length >> 1]; };
    const t3dv = await loadT3dv();
    const bytes = new Uint8Array(await (await fetch('/data/clip.t3dv')).arrayBuffer());
    const file = t3dv.open(bytes);
    const n = file.info.frameCount;
    // Passes of sequential decoding; a pass's time over its frames whose keyframe was the
    // previous frame's (page timers are coarse: whole passes, not single calls, are timed).
    const first = {};
    const pass = (normals) => {
      let prev = -1, cachedMs = 0, cachedN = 0;
      for (let i = 0; i < n; ++i) {
        const t0 = performance.now();
        const f = file.decode(i, { normals });
        const dt = performance.now() - t0;
        if (f.keyframe === prev) {
          cachedMs += dt;
          ++cachedN;
        }
        prev = f.keyframe;
        if (!(f.keyframe in first)) first[f.keyframe] = i;
      }
      return cachedMs / cachedN;
    };
    pass(true);
    const cached = [], cachedOff = [];
    for (let p = 0; p < 5; ++p) {
      cached.push(pass(true));
      cachedOff.push(pass(false));
    }
    file.close();
    const loads = [];
    for (let rep = 0; rep < 3; ++rep) {
      for (const k of Object.keys(first)) {
        const h = t3dv.open(bytes);
        loads.push(h.decode(first[k], { normals: true }).decodeMs);
        h.close();
      }
    }
    const draco = await loadDracoDecoder();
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
    return { n, keyframes: Object.keys(first).length, cached: med(cached), cachedN: cached.length,
             cachedOff: med(cachedOff),
             load: med(loads), loadN: loads.length, draco: med(dms), dracoN: dms.length,
             fileBytes: bytes.length, ua: navigator.userAgent };
  }, objs.map((f) => f.replace('.obj', '.drc')));
  const size = (f) => statSync(join(web, f)).size;
  const core = size('t3dv_core.wasm') + size('t3dv_core.js') + size('t3dv.js');
  const deps = size('vendor/draco/draco_decoder.wasm') + size('vendor/draco/draco_decoder.cjs') +
               size('vendor/fzstd.mjs');
  console.log(`${r.ua.match(/Chrome\/\S+/)[0]}, ${r.n} frames of ~${opt.triangles} triangles, ` +
              `${r.keyframes} keyframes`);
  console.log(`t3dv decode, keyframe cached (median of ${r.cachedN} passes): ` +
              `${r.cached.toFixed(3)} ms/frame with normals, ${r.cachedOff.toFixed(3)} without`);
  console.log(`t3dv keyframe load (median of ${r.loadN}):             ${r.load.toFixed(2)} ms`);
  console.log(`draco3d decode per frame (median of ${r.dracoN}):       ${r.draco.toFixed(2)} ms/frame`);
  console.log(`bytes per frame: t3dv ${(r.fileBytes / r.n).toFixed(0)} (texture included), ` +
              `Draco ${(drcBytes / objs.length).toFixed(0)} (geometry only)`);
  console.log(`shipped: t3dv_core.wasm + t3dv_core.js + t3dv.js ${core} bytes; with draco3d and ` +
              `fzstd ${core + deps} bytes`);
  const native = join(build, 'bin', 'bench_capi');
  if (statSync(native, { throwIfNoEntry: false })) {
    console.log('native, same file (bench_capi, normals off):');
    console.log(run(native, [join(tmp, 'clip.t3dv'), '5']).toString().trim());
  } else {
    console.log(`(build bench_capi for the native figures: ${native} not found)`);
  }
} finally {
  await browser.close();
  await server.close();
  rmSync(tmp, { recursive: true, force: true });
}
