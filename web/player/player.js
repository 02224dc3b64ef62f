// The t3dv player page: opens ?src=URL or a local file, decodes in a Web Worker (worker.js,
// the WASM decoder) and renders the textured frames with three.js at the file's fps.
// window.t3dvTest is the hook the browser tests (web/test/) drive. ?render=0 (for
// bench/web_bench.mjs) does everything but the WebGL draw: the frames are decoded, received and
// put into the scene's buffers at the file's fps, never drawn (nor uploaded to the GPU).
// ?tick=timer advances the play clock also on a timer set to each position's due time, so that
// frames are shown when due even where the page repaints seldom (software WebGL). ?ahead=N: the
// frames requested ahead of the play head, in frame intervals at 1x (default 3; 0: each frame is
// requested only once it is due, the player before issue 22's pipeline, for comparison).
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';

import { canonicalDigest } from './t3dv.js';

const params = new URLSearchParams(location.search);
const drawing = params.get('render') !== '0';
const timerTicks = params.get('tick') === 'timer';
const aheadFrames = Math.max(0, Math.min(16, Number(params.get('ahead') ?? 3) | 0));
const $ = (id) => document.getElementById(id);
const ui = {
  canvas: $('canvas'), status: $('status'), error: $('error'), timeline: $('timeline'),
  play: $('play'), seek: $('seek'), speed: $('speed'), loop: $('loop'), skim: $('skim'),
  frame: $('frame'), cls: $('class'), label: $('label'), decode: $('decode'), fps: $('fps'),
  fileinfo: $('fileinfo'), source: $('source'), file: $('file'),
};

// --- the decoder thread -------------------------------------------------------------------
const worker = new Worker(new URL('./worker.js', import.meta.url), { type: 'module' });
let nextId = 1;
const pending = new Map();
worker.onmessage = (e) => {
  const m = e.data;
  if (m.type === 'meta') {
    applyMeta(m);
    return;
  }
  const p = pending.get(m.id);
  if (!p) {
    if (m.type === 'error') showError(m.message);
    return;
  }
  pending.delete(m.id);
  if (m.type === 'error') {
    p.reject(Object.assign(new Error(m.message), { status: m.status, fatal: !!m.fatal }));
  }
  else p.resolve(m);
};
worker.onerror = (e) => showError(`decoder thread failed: ${e.message || 'could not start'}`);
function request(msg, transfer = []) {
  const id = nextId++;
  return new Promise((resolve, reject) => {
    pending.set(id, { resolve, reject });
    worker.postMessage({ ...msg, id }, transfer);
  });
}

// --- three.js scene -----------------------------------------------------------------------
const renderer = new THREE.WebGLRenderer({ canvas: ui.canvas, antialias: true,
                                           preserveDrawingBuffer: true });
renderer.setPixelRatio(Math.min(2, window.devicePixelRatio || 1));
renderer.setClearColor(0x2a2f36);
const scene = new THREE.Scene();
scene.add(new THREE.HemisphereLight(0xffffff, 0x444444, 1.6));
const sun = new THREE.DirectionalLight(0xffffff, 1.4);
sun.position.set(1, 2, 3);
scene.add(sun);
const camera = new THREE.PerspectiveCamera(35, 1, 0.01, 100);
camera.position.set(0, 1, 4);
const controls = new OrbitControls(camera, ui.canvas);
controls.enableDamping = true;
let mesh = null;
let materials = [];
let fitted = false;

function resize() {
  const w = ui.canvas.clientWidth || 640, h = ui.canvas.clientHeight || 480;
  if (ui.canvas.width !== Math.floor(w * renderer.getPixelRatio()) ||
      ui.canvas.height !== Math.floor(h * renderer.getPixelRatio())) {
    renderer.setSize(w, h, false);
    camera.aspect = w / h;
    camera.updateProjectionMatrix();
  }
}

// --- state ----------------------------------------------------------------------------------
const st = {
  state: 'loading', error: null, info: null, levels: [0], timelines: {}, classes: null,
  labels: [], classCount: 0, textures: [], timeline: null, level: 0,
  playing: false, posF: 0, shownPos: -1, lastFrame: null, shownCount: 0, waiters: [],
  shownTimes: [],
  // The frame pipeline (see "frames" below): decoded frames waiting for their position (pos ->
  // frame, or {error}), the requests on their way (pos -> token), how many replies are
  // outstanding, the generation (changes on a seek or level change: older replies are dropped),
  // the connectivity received (topology key -> {indices, uvs}).
  queue: new Map(), asked: new Map(), outstanding: 0, gen: 1, topologies: new Map(),
  streamed: false, bytesPushed: 0, firstShownBytes: null, fileBytes: 0, streamDone: false,
  // Playback timing (t3dvTest.playStats): when each position fell due, frames shown while
  // playing, those shown more than one frame interval after they fell due, and positions
  // skipped (fell due but never shown: the player was behind).
  due: new Map(), played: 0, late: 0, skipped: 0, lastDuePos: -1,
  // Per position shown while playing (t3dvTest.playLog): when it fell due, was requested, was
  // received from the worker and was shown (ready), and the worker's timings.
  log: [],
};

function showError(message) {
  st.state = 'error';
  st.error = message;
  st.playing = false;
  ui.error.textContent = message;
  ui.error.hidden = false;
  ui.status.textContent = '';
  ui.play.disabled = true;
  ui.seek.disabled = true;
}

function setStatus(text) {
  ui.status.textContent = text;
}

// The class colours of `t3dv report` (tools/report/html.cpp: splitmix64 of the class id, HSL).
function mix64(x) {
  const M = (1n << 64n) - 1n;
  x = (BigInt(x) + 0x9E3779B97F4A7C15n) & M;
  x = ((x ^ (x >> 30n)) * 0xBF58476D1CE4E5B9n) & M;
  x = ((x ^ (x >> 27n)) * 0x94D049BB133111EBn) & M;
  return x ^ (x >> 31n);
}
function classColor(c) {
  const h = mix64(c);
  const hue = Number(h % 3600n) / 10;
  const sat = 0.55 + 0.1 * Number((h >> 16n) % 4n);
  const light = 0.38 + 0.08 * Number((h >> 24n) % 4n);
  return `hsl(${hue} ${(sat * 100).toFixed(0)}% ${(light * 100).toFixed(0)}%)`;
}

function drawTimeline() {
  const c = ui.timeline;
  const w = (c.width = c.clientWidth || 600);
  // A CPU canvas (willReadFrequently: not accelerated): it is redrawn for every frame shown, and
  // an accelerated 2D canvas on software GL (SwiftShader) stalls the page's main thread by up
  // to ~0.5 s at a time, which made frames late (bench/web_bench.mjs's decode pass).
  const g = c.getContext('2d', { willReadFrequently: true });
  g.clearRect(0, 0, w, c.height);
  if (!st.timeline) return;
  const n = st.timeline.length;
  for (let x = 0; x < w; ++x) {
    const i = Math.min(n - 1, Math.floor((x / w) * n));
    const cls = st.classes ? st.classes[st.timeline[i]] : -1;
    g.fillStyle = cls >= 0 ? classColor(cls) : '#555';
    g.fillRect(x, 0, 1, c.height);
  }
  if (st.shownPos >= 0) {
    g.fillStyle = '#fff';
    g.fillRect(Math.floor((st.shownPos / n) * w), 0, 2, c.height);
  }
}

// --- opening --------------------------------------------------------------------------------
async function openBuffer(buffer, name) {
  ui.error.hidden = true;
  st.state = 'loading';
  st.playing = false;
  setStatus(`decoding ${name}…`);
  ui.source.textContent = name;
  st.streamed = false;
  const r = await request({ type: 'open', buffer, name }, [buffer]);
  await applyOpened(r);
}

// Shows a file the worker has opened (whole, or a stream whose index has arrived).
async function applyOpened(r) {
  st.info = r.info;
  st.topologies.clear();
  if (mesh) mesh.userData.topology = null;
  await makeMaterials(r.textures);
  applyMeta(r);
  fitted = false;
  setLevel(0);
  st.state = 'ready';
  ui.play.disabled = false;
  ui.seek.disabled = false;
  setStatus(st.streamed && !st.streamDone ? 'streaming…' : '');
  await seek(0);
}

// The dictionary and skims (with the file, or later for a stream).
function applyMeta(r) {
  st.levels = r.levels.length ? r.levels : [0];
  st.timelines = r.timelines;
  st.classes = r.info && !r.info.hasDictionary ? null : r.classes;
  st.labels = r.labels;
  st.classCount = r.classCount;
  ui.skim.innerHTML = '';
  for (const l of st.levels) {
    const o = document.createElement('option');
    o.value = String(l);
    const n = st.timelines[l] ? st.timelines[l].length : st.info.frameCount;
    o.textContent = l === 0 ? `0 (all ${n} frames)` : `${l} (${n} frames)`;
    ui.skim.append(o);
  }
  ui.skim.value = String(st.level);
  const info = st.info;
  ui.fileinfo.textContent =
    `${info.frameCount} frames at ${info.fps.toFixed(2)} fps, ${info.keyframeCount} ` +
    `keyframes, ${st.classCount} classes, format ${info.versionMajor}.${info.versionMinor}`;
  drawTimeline();
}

async function makeMaterials(textures) {
  for (const m of materials) {
    if (m.map) m.map.dispose();
    m.dispose();
  }
  st.textures = [];
  for (const t of textures) {
    const bitmap = await createImageBitmap(new Blob([t.bytes], { type: t.mime }),
                                           { imageOrientation: 'flipY' });
    const tex = new THREE.Texture(bitmap);
    tex.colorSpace = THREE.SRGBColorSpace;
    tex.flipY = false;
    tex.needsUpdate = true;
    st.textures.push(tex);
  }
  materials = [];
}

function materialFor(sub) {
  const key = `${sub.texture}:${sub.diffuse.join(',')}`;
  let m = materials.find((x) => x.userData.key === key);
  if (!m) {
    const map = sub.texture !== null ? st.textures[sub.texture] : null;
    m = new THREE.MeshLambertMaterial({
      map, color: map ? 0xffffff : new THREE.Color().setRGB(...sub.diffuse),
      side: THREE.DoubleSide,
    });
    m.userData.key = key;
    materials.push(m);
  }
  return m;
}

function setLevel(level) {
  st.level = level;
  flush();
  st.shownPos = -1;  // a position of the other timeline
  const tl = st.timelines[level];
  st.timeline = tl && tl.length ? tl : Uint32Array.from({ length: st.info.frameCount }, (_, i) => i);
  ui.seek.max = String(st.timeline.length - 1);
  ui.skim.value = String(level);
  drawTimeline();
}

// --- frames ---------------------------------------------------------------------------------
// The pipeline: while playing, the frames of the current position and of the next ones in play
// order (a window of `aheadFrames` frame intervals, wider at faster speeds, at most 16
// positions) are requested from the worker ahead of the play head; each decoded frame waits in
// st.queue until its position falls due and is shown then (present). Paused, only the current
// position is wanted. At most the window + 2 requests are outstanding, so the queue and the
// worker's backlog stay bounded; frames dropped from the window and the previous shown frame
// hand their position and normal buffers back to the worker ('recycle'). A seek or a level
// change flushes everything (a new generation: replies of older ones are dropped, and the
// worker skips their queued requests); a speed or loop change only reshapes the window.
const curPos = () => Math.max(0, Math.min(st.timeline.length - 1, Math.floor(st.posF)));

function wanted() {
  const n = st.timeline.length, pos = curPos(), out = [pos];
  const w = st.playing ?
    Math.min(n - 1, 16, Math.ceil(aheadFrames * Math.max(1, Number(ui.speed.value)))) : 0;
  for (let k = 1; k <= w; ++k) {
    let p = pos + k;
    if (p >= n) {
      if (!ui.loop.checked) break;
      p -= n;
    }
    out.push(p);
  }
  return out;
}

function recycleFrame(f) {
  const buffers = [];
  if (f.positions && f.positions.byteLength) buffers.push(f.positions.buffer);
  if (f.normals && f.normals.byteLength) buffers.push(f.normals.buffer);
  if (buffers.length) worker.postMessage({ type: 'recycle', buffers }, buffers);
}

function flush() {
  st.gen++;
  worker.postMessage({ type: 'gen', gen: st.gen });  // the worker skips older requests from now
  for (const f of st.queue.values()) recycleFrame(f);
  st.queue.clear();
  st.asked.clear();
}

// Requests what the window wants and is neither shown, queued nor on its way; drops the rest.
function refill() {
  if (st.state !== 'ready' || !st.timeline) return;
  const want = wanted();
  const keep = new Set(want);
  for (const [p, f] of st.queue) {
    if (!keep.has(p)) {
      st.queue.delete(p);
      recycleFrame(f);
    }
  }
  for (const p of [...st.asked.keys()]) if (!keep.has(p)) st.asked.delete(p);
  for (const p of want) {
    if (st.outstanding >= want.length + 2) break;
    if (p !== st.shownPos && !st.queue.has(p) && !st.asked.has(p)) ask(p);
  }
}

function ask(pos) {
  const token = {};
  st.asked.set(pos, token);
  st.outstanding++;
  const requested = performance.now();
  const frame = st.timeline[pos];
  // When playing: the frame half a second after this one, for the worker to warm its keyframe
  // cache when it has nothing else to do.
  const n = st.timeline.length;
  const step = Math.max(1, Math.round(0.5 * st.info.fps * Number(ui.speed.value)));
  const aheadPos = pos + step < n ? pos + step : ui.loop.checked ? (pos + step) % n : null;
  const ahead = st.playing && aheadPos !== null ? st.timeline[aheadPos] : undefined;
  request({ type: 'decode', frame, gen: st.gen, ahead })
    .then((f) => received(pos, token, f, requested),
          (e) => received(pos, token, { frame, error: e }, requested));
}

function frameError(f) {
  const e = f.error;
  showError(/ of |frame \d/.test(e.message) ? e.message : `frame ${f.frame}: ${e.message}`);
}

function received(pos, token, f, requested) {
  st.outstanding--;
  if (f.indices) {
    // Kept whether or not this frame is shown: the next frames of its topology come without.
    st.topologies.delete(f.topology);
    st.topologies.set(f.topology, { indices: f.indices, uvs: f.uvs });
    if (st.topologies.size > 4) st.topologies.delete(st.topologies.keys().next().value);
  }
  const mine = st.asked.get(pos) === token;
  if (mine) st.asked.delete(pos);
  if (f.error && f.error.fatal) {
    if (st.state === 'ready') frameError(f);  // the stream failed: at once, wherever it was
    return;
  }
  if (!mine || f.stale || st.state !== 'ready') {
    recycleFrame(f);
  } else {
    f.requested = requested;
    f.received = performance.now();
    st.queue.set(pos, f);
    present();
  }
  refill();
}

// Shows the current position's frame if it has arrived.
function present() {
  if (st.state !== 'ready') return;
  const pos = curPos();
  if (pos === st.shownPos) {
    resolveWaiters(pos);
    return;
  }
  const f = st.queue.get(pos);
  if (!f) return;  // on its way
  st.queue.delete(pos);
  if (f.error) frameError(f);
  else show(pos, f);
}

let attrs = null;  // the shown geometry's position and normal attributes, refilled per frame
function show(pos, f) {
  const ready = performance.now();
  const due = st.due.get(pos);
  if (due !== undefined) {
    if (st.log.length < 100000) {
      st.log.push({ pos, frame: f.frame, keyframe: f.keyframe, due, requested: f.requested,
                    received: f.received, ready, decodeMs: f.decodeMs, workerMs: f.workerMs,
                    load: f.load });
    }
    st.due.delete(pos);
    // Positions that fell due before this one and were never shown: dropped, so late.
    for (const [k, t] of st.due) {
      if (t < due) {
        st.due.delete(k);
        st.skipped++;
      }
    }
    st.played++;
    if (ready - due > 1000 / (st.info.fps * Number(ui.speed.value))) st.late++;
  }
  const t = st.topologies.get(f.topology);
  if (!t) {
    showError(`frame ${f.frame}: its connectivity was not received`);
    return;
  }
  f.indices = t.indices;
  f.uvs = t.uvs;
  if (mesh && mesh.userData.topology === f.topology && !!f.normals === !!attrs.normal) {
    // Same connectivity: the new positions and normals into the existing buffers.
    attrs.position.array.set(f.positions);
    attrs.position.needsUpdate = true;
    if (f.normals) {
      attrs.normal.array.set(f.normals);
      attrs.normal.needsUpdate = true;
    }
  } else {
    const g = new THREE.BufferGeometry();
    attrs = { position: new THREE.BufferAttribute(f.positions.slice(), 3),
              normal: f.normals ? new THREE.BufferAttribute(f.normals.slice(), 3) : null };
    attrs.position.setUsage(THREE.DynamicDrawUsage);
    g.setAttribute('position', attrs.position);
    if (attrs.normal) {
      attrs.normal.setUsage(THREE.DynamicDrawUsage);
      g.setAttribute('normal', attrs.normal);
    }
    if (f.uvs) g.setAttribute('uv', new THREE.BufferAttribute(f.uvs, 2));
    g.setIndex(new THREE.BufferAttribute(f.indices, 1));
    const mats = [];
    f.submeshes.forEach((s, i) => {
      g.addGroup(3 * s.firstTriangle, 3 * s.triangleCount, i);
      mats.push(materialFor(s));
    });
    if (!mesh) {
      mesh = new THREE.Mesh(g, mats);
      scene.add(mesh);
    } else {
      mesh.geometry.dispose();
      mesh.geometry = g;
      mesh.material = mats;
    }
    mesh.userData.topology = f.topology;
  }
  const g = mesh.geometry;
  if (!fitted) {
    g.computeBoundingSphere();
    const s = g.boundingSphere;
    controls.target.copy(s.center);
    camera.position.copy(s.center).add(new THREE.Vector3(0, s.radius * 0.3, s.radius * 3.2));
    camera.near = s.radius / 100;
    camera.far = s.radius * 100;
    camera.updateProjectionMatrix();
    controls.update();
    fitted = true;
  }
  if (st.lastFrame && st.lastFrame !== f) recycleFrame(st.lastFrame);
  st.lastFrame = f;
  st.shownPos = pos;
  st.shownCount++;
  if (st.firstShownBytes === null) st.firstShownBytes = st.streamed ? st.bytesPushed : null;
  const now = performance.now();
  st.shownTimes.push(now);
  while (st.shownTimes.length && now - st.shownTimes[0] > 1000) st.shownTimes.shift();
  ui.frame.textContent = `${f.frame} (${pos + 1}/${st.timeline.length})`;
  ui.cls.textContent = f.classId === null ? '–' : String(f.classId);
  ui.label.textContent = f.label === null ? '–' : f.label;
  ui.decode.textContent = f.decodeMs.toFixed(1);
  ui.seek.value = String(pos);
  drawTimeline();
  resolveWaiters(pos);
}

function resolveWaiters(pos) {
  st.waiters = st.waiters.filter((w) => (w.pos === pos ? (w.resolve(), false) : true));
}

// Resolves once position `pos` is shown (or at once when a later seek replaces it).
function seek(pos) {
  pos = Math.max(0, Math.min(st.timeline.length - 1, pos | 0));
  for (const w of st.waiters) w.resolve();
  st.waiters = [];
  const done = new Promise((resolve) => st.waiters.push({ pos, resolve }));
  st.posF = pos;
  flush();
  present();
  refill();
  return done;
}

function setPlaying(on) {
  const started = !st.playing && on && st.state === 'ready';
  st.playing = on && st.state === 'ready';
  ui.play.textContent = st.playing ? 'pause' : 'play';
  if (st.playing && st.shownPos >= st.timeline.length - 1 && !ui.loop.checked) st.posF = 0;
  refill();
  if (started) {
    // The clock starts now: the time since the last tick (a repaint interval, or much more
    // where the page repaints seldom) is not played, or the first positions would be skipped.
    last = performance.now();
    advance(last);
  }
}

let last = performance.now();
let clockTimer = 0;
// The play clock: advances the position, notes when it fell due, shows its frame if it is there
// and moves the window of requests on.
function advance(now) {
  const dt = Math.max(0, Math.min(0.25, (now - last) / 1000));
  last = Math.max(last, now);
  if (st.playing && st.state === 'ready') {
    const n = st.timeline.length;
    st.posF += dt * st.info.fps * Number(ui.speed.value);
    if (st.posF >= n) {
      if (ui.loop.checked) st.posF %= n;
      else {
        st.posF = n - 1;
        setPlaying(false);
      }
    }
    const pos = Math.floor(st.posF);
    if (pos !== st.lastDuePos) {
      // The moment pos fell due: when posF crossed it, within this tick.
      const rate = st.info.fps * Number(ui.speed.value);
      st.due.set(pos, now - ((st.posF - pos) / rate) * 1000);
      if (st.lastDuePos >= 0 && pos > st.lastDuePos + 1) st.skipped += pos - st.lastDuePos - 1;
      if (st.due.size > 64) st.due.delete(st.due.keys().next().value);
      st.lastDuePos = pos;
      present();
      refill();
    }
  }
  if (timerTicks) {
    clearTimeout(clockTimer);
    if (st.playing && st.state === 'ready') {
      const rate = st.info.fps * Number(ui.speed.value);
      const wait = ((Math.floor(st.posF) + 1 - st.posF) / rate) * 1000;
      clockTimer = setTimeout(() => advance(performance.now()), wait);
    }
  }
}

function tick(now) {
  resize();
  advance(now);
  const fps = st.shownTimes.length > 1 ?
    ((st.shownTimes.length - 1) * 1000) / (st.shownTimes.at(-1) - st.shownTimes[0]) : 0;
  ui.fps.textContent = st.playing ? fps.toFixed(1) : '–';
  controls.update();
  if (drawing) renderer.render(scene, camera);
  requestAnimationFrame(tick);
}
requestAnimationFrame(tick);

// --- controls -------------------------------------------------------------------------------
ui.play.onclick = () => setPlaying(!st.playing);
ui.speed.onchange = () => refill();
ui.loop.onchange = () => refill();
ui.seek.oninput = () => seek(Number(ui.seek.value));
ui.skim.onchange = () => {
  setLevel(Number(ui.skim.value));
  seek(0);
};
ui.timeline.onclick = (e) => {
  if (!st.timeline) return;
  const r = ui.timeline.getBoundingClientRect();
  seek(Math.floor(((e.clientX - r.left) / r.width) * st.timeline.length));
};
ui.file.onchange = async () => {
  const f = ui.file.files[0];
  if (!f) return;
  try {
    await openBuffer(await f.arrayBuffer(), f.name);
  } catch (e) {
    showError(`${f.name}: ${e.message}`);
  }
};
window.addEventListener('resize', drawTimeline);

async function openUrl(src) {
  ui.source.textContent = src;
  setStatus(`fetching ${src}…`);
  let r;
  try {
    r = await fetch(src);
  } catch (e) {
    throw new Error(`cannot fetch ${src}: ${e.message}`);
  }
  if (!r.ok) throw new Error(`cannot fetch ${src}: HTTP ${r.status} ${r.statusText}`);
  if (!r.body || new URLSearchParams(location.search).get('stream') === '0') {
    await openBuffer(await r.arrayBuffer(), src);
    return;
  }
  // Streaming: the bytes go to the worker's push stream as they arrive; a faststart file
  // plays before it has fully arrived.
  ui.error.hidden = true;
  st.streamed = true;
  st.streamDone = false;
  st.bytesPushed = 0;
  st.firstShownBytes = null;
  st.fileBytes = Number(r.headers.get('content-length')) || 0;
  const opening = request({ type: 'stream', name: src });
  const reader = r.body.getReader();
  const pump = (async () => {
    for (;;) {
      const { done, value } = await reader.read();
      if (done) break;
      const chunk = value.byteOffset === 0 && value.byteLength === value.buffer.byteLength ?
        value : value.slice();
      st.bytesPushed += chunk.byteLength;
      worker.postMessage({ type: 'chunk', buffer: chunk.buffer }, [chunk.buffer]);
      if (st.state === 'loading' || !st.streamDone) {
        setStatus(st.state === 'ready' ? `streaming: ${kb(st.bytesPushed)} of ${kb(st.fileBytes)}` :
                                         `fetching: ${kb(st.bytesPushed)} of ${kb(st.fileBytes)}`);
      }
    }
    worker.postMessage({ type: 'end' });
    st.streamDone = true;
    if (st.state === 'ready') setStatus('');
  })();
  pump.catch((e) => showError(`cannot fetch ${src}: ${e.message}`));
  await applyOpened(await opening);
}

const kb = (n) => `${(n / 1024).toFixed(0)} kB`;

const src = new URLSearchParams(location.search).get('src');
if (src) {
  openUrl(src).catch((e) => showError(e.message));
} else {
  st.state = 'idle';
  setStatus('open a .t3dv file (or give ?src=URL)');
}

// --- the test hook ----------------------------------------------------------------------------
window.t3dvTest = {
  get state() { return st.state; },
  get error() { return st.error; },
  get info() { return st.info; },
  get shownCount() { return st.shownCount; },
  get shown() {
    return st.lastFrame ? { pos: st.shownPos, frame: st.lastFrame.frame } : null;
  },
  get timeline() { return st.timeline ? Array.from(st.timeline) : null; },
  get levels() { return st.levels; },
  /** Streaming: whether the page streamed the file, the bytes it had received when the first
   * frame was shown, and the file's size. */
  get stream() {
    return { streamed: st.streamed, firstShownBytes: st.firstShownBytes, fileBytes: st.fileBytes,
             done: st.streamDone };
  },
  /** SHA-256 of the displayed frame's canonical geometry bytes (the conformance digest). */
  digest: () => (st.lastFrame ? canonicalDigest(st.lastFrame) : Promise.resolve(null)),
  seek: (pos) => seek(pos),
  play: () => setPlaying(true),
  pause: () => setPlaying(false),
  get playing() { return st.playing; },
  /** Whether the page draws (false with ?render=0). */
  get drawing() { return drawing; },
  /** Playback timing since resetPlayStats: frames shown while playing, those shown more than
   * one frame interval after they fell due, positions skipped. */
  get playStats() { return { played: st.played, late: st.late, skipped: st.skipped }; },
  /** The frame pipeline now: decoded frames queued, requests outstanding, and the window (the
   * positions wanted ahead of the current one). */
  get pipeline() {
    return { queued: st.queue.size, outstanding: st.outstanding,
             window: st.timeline ? wanted().length - 1 : 0 };
  },
  /** Per position shown while playing since resetPlayStats: {pos, frame, keyframe, due,
   * requested, received, ready (shown; performance.now() ms on this page), decodeMs (the decode
   * call), workerMs (the worker's time for the request), load (a keyframe load)}. */
  get playLog() { return st.log; },
  /** The worker's keyframe prefetches (decodes of the `ahead` hints) since the file opened. */
  prefetchLog: () => request({ type: 'prefetchLog' }).then((r) => r.log),
  resetPlayStats: () => {
    st.log = [];
    st.due.clear();
    st.played = st.late = st.skipped = 0;
    st.lastDuePos = -1;
  },
  /** Memory of the page's decoder thread: its WebAssembly heaps (bytes). */
  workerMemory: () => request({ type: 'memory' }),
  setLevel: (l) => {
    setLevel(l);
    return seek(0);
  },
  /** Pixel statistics of the canvas: mean luminance, its standard deviation, and the share
   * of pixels that differ from the clear colour. */
  pixelStats: () => {
    const c = document.createElement('canvas');
    c.width = ui.canvas.width;
    c.height = ui.canvas.height;
    const g = c.getContext('2d');
    g.drawImage(ui.canvas, 0, 0);
    const d = g.getImageData(0, 0, c.width, c.height).data;
    let sum = 0, sum2 = 0, differ = 0;
    const n = d.length / 4;
    for (let i = 0; i < d.length; i += 4) {
      const y = 0.2126 * d[i] + 0.7152 * d[i + 1] + 0.0722 * d[i + 2];
      sum += y;
      sum2 += y * y;
      if (Math.abs(d[i] - 0x2a) + Math.abs(d[i + 1] - 0x2f) + Math.abs(d[i + 2] - 0x36) > 24) {
        ++differ;
      }
    }
    const mean = sum / n;
    return { mean, std: Math.sqrt(Math.max(0, sum2 / n - mean * mean)), nonBackground: differ / n,
             width: c.width, height: c.height };
  },
};
