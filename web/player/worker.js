// The player's decoder thread: owns the WASM decoder and the open file, answers the page's
// requests in order, and transfers the decoded arrays: the frame is decoded in place (views
// over the decoder's memory), its positions and normals copied once into buffers that are
// transferred (buffers the page hands back with 'recycle' are reused); its connectivity
// (indices, UVs) only when it differs from the last frame sent (a new keyframe, or subdivision
// on or off), otherwise null with the same `topology` key.
//
// Requests:  {type: 'open', id, buffer, name}   -> {type: 'opened', id, info, ...}
//            {type: 'decode', id, frame, gen, ahead}
//                                               -> {type: 'frame', id, frame, topology...}, or
//                                                  {type: 'frame', id, stale: true} when a
//                                                  request of a newer `gen` came meanwhile
// `ahead` (optional) is a frame the play head reaches soon: decoded when no request is waiting
// and thrown away, so that its keyframe is in the decoder's cache before it is needed (keyframe
// loads are ~30x a cached frame's decode); a request that needs an uncached keyframe loads it.
//            {type: 'gen', gen}                 (no reply: the page's generation changed, the
//                                                  older requests still queued are stale)
//            {type: 'recycle', buffers}         (no reply: transferred buffers of frames the
//                                                  page is done with, for the next frames)
//            {type: 'stream', id, name}         -> {type: 'opened', id, ...} once the index and
//                                                  the textures have arrived
//            {type: 'chunk', buffer}            (push stream bytes, in file order; no reply)
//            {type: 'end'}                      (the transfer is complete)
// A decode request on a stream waits for its frame's chunks; the dictionary and skims of a
// stream follow in {type: 'meta', ...} when they arrive.
//            {type: 'prefetchLog', id}          -> {type: 'prefetchLog', id, log: [{frame,
//                                                  keyframe, ms, load}]}: the hinted decodes
//                                                  since the file was opened (the bench's)
// Any failure -> {type: 'error', id, message, status} (id 0: the stream failed).
// A frame reply also carries `workerMs` (this thread's time for the request: decode, copies,
// post) and `load` (its keyframe had not been decoded by this thread before: a keyframe load,
// unless the cache evicted it since; bench/web_bench.mjs separates these).
import { loadT3dv } from './t3dv.js';

const ready = loadT3dv();
let decoder = null;  // the loaded T3dv, for the memory request
ready.then((t) => { decoder = t; }, () => {});
let file = null;

const NEED_MORE_INPUT = 10;
const later = (e) => e && e.status === NEED_MORE_INPUT;

// The dictionary and skim tables, or null while a stream has not received them.
function meta() {
  const info = file.info;
  let levels = [], timelines = {}, dict = null;
  try {
    levels = file.skimLevels();
    for (const l of levels) timelines[l] = file.skimTimeline(l).timeline;
    dict = file.dictionaryInfo();
  } catch (e) {
    if (later(e)) return null;
    throw e;
  }
  const classes = new Int32Array(info.frameCount).fill(-1);
  const labels = [];
  if (dict) {
    for (let i = 0; i < info.frameCount; ++i) {
      const c = file.frameClass(i);
      classes[i] = c.classId;
      labels.push(c.label);
    }
  }
  return { levels, timelines, classes, labels, classCount: dict ? dict.classCount : 0,
           transfer: [classes.buffer, ...Object.values(timelines).map((t) => t.buffer)] };
}

// The textures, or null while a stream has not received them all.
function textures() {
  const out = [];
  try {
    for (let t = 0; t < file.info.textureCount; ++t) {
      const x = file.texture(t);
      out.push({ mime: x.mime, width: x.width, height: x.height, bytes: x.bytes });
    }
  } catch (e) {
    if (later(e)) return null;
    throw e;
  }
  return out;
}

let metaSent = false;
function opened(id) {
  const tex = textures();
  if (!tex) return false;
  const m = meta();
  metaSent = m !== null;
  const empty = { levels: [], timelines: {}, classes: null, labels: [], classCount: 0,
                  transfer: [] };
  const { transfer, ...rest } = m || empty;
  postMessage({ type: 'opened', id, info: file.info, textures: tex, ...rest, complete: !!m,
                streamed: file.streaming },
              [...transfer, ...tex.map((t) => t.bytes.buffer)]);
  return true;
}

let sentTopology = null;  // the topology key of the last frame sent
const decodedKeyframes = new Set();  // keyframes this thread has decoded (frames or prefetch)
let prefetchLog = [];

// Buffers the page has finished with ({type: 'recycle'}), by byte length: a frame's positions
// and normals are copied into one of these when one of the right size is at hand (no
// allocation), else into a new one. At most 4 sizes of at most 4 buffers each are kept.
const pool = new Map();
function recycle(buffers) {
  for (const b of buffers) {
    if (!(b instanceof ArrayBuffer) || !b.byteLength) continue;
    let list = pool.get(b.byteLength);
    if (!list) {
      if (pool.size >= 4) pool.delete(pool.keys().next().value);  // the oldest size
      pool.set(b.byteLength, (list = []));
    }
    if (list.length < 4) list.push(b);
  }
}
function copyOut(view) {
  const list = pool.get(view.byteLength);
  const b = list && list.pop();
  if (!b) return view.slice();
  const a = new view.constructor(b);
  a.set(view);
  return a;
}

function decode(id, frame) {
  const t0 = performance.now();
  const v = file.decode(frame, { normals: true, view: true });
  const load = !decodedKeyframes.has(v.keyframe);
  decodedKeyframes.add(v.keyframe);
  const topology = `${v.keyframe}:${v.subdivided}:${v.vertexCount}:${v.triangleCount}`;
  const fresh = topology !== sentTopology;
  const f = {
    ...v, view: false, topology,
    positions: copyOut(v.positions), normals: v.normals ? copyOut(v.normals) : null,
    uvs: fresh && v.uvs ? v.uvs.slice() : null, indices: fresh ? v.indices.slice() : null,
  };
  sentTopology = topology;
  let c = null;
  try {
    c = file.info.hasDictionary ? file.frameClass(frame) : null;
  } catch (e) {
    if (!later(e)) throw e;  // a stream's dictionary comes last
  }
  const transfer = [f.positions.buffer];
  if (f.indices) transfer.push(f.indices.buffer);
  if (f.normals) transfer.push(f.normals.buffer);
  if (f.uvs) transfer.push(f.uvs.buffer);
  postMessage({ type: 'frame', id, ...f, classId: c ? c.classId : null,
                label: c ? c.label : null, load, workerMs: performance.now() - t0 }, transfer);
}

// The keyframe prefetch: the latest `ahead` hint, decoded (its keyframe loaded) only when no
// request is waiting, one frame per task, so that a frame request arriving meanwhile waits at
// most for one keyframe load.
let prefetchFrame = null;
const prefetched = new Set();
function prefetchWanted() {
  try {
    return file !== null && prefetchFrame !== null && !prefetched.has(prefetchFrame) &&
           prefetchFrame < file.info.frameCount && (!file.streaming || file.ready(prefetchFrame));
  } catch {
    return false;  // a stream that ended short: the frame's request reports it
  }
}
function prefetchOne() {
  const frame = prefetchFrame;
  prefetchFrame = null;
  try {
    const v = file.decode(frame, { normals: false, view: true });
    const load = !decodedKeyframes.has(v.keyframe);
    decodedKeyframes.add(v.keyframe);
    if (prefetchLog.length < 100000) {
      prefetchLog.push({ frame, keyframe: v.keyframe, ms: v.decodeMs, load });
    }
    prefetched.add(frame);
    if (prefetched.size > 64) prefetched.clear();
  } catch {
    // A damaged frame is reported when it is requested.
  }
}

let streamId = 0;  // the pending 'stream' request, until 'opened'
let waiting = [];  // decode requests whose frames have not arrived, in order
function afterPush() {
  if (streamId && file.info && opened(streamId)) streamId = 0;
  if (!streamId && !metaSent) {
    const m = meta();
    if (m) {
      metaSent = true;
      const { transfer, ...rest } = m;
      postMessage({ type: 'meta', ...rest }, transfer);
    }
  }
  while (waiting.length && file && file.ready(waiting[0].frame)) {
    const w = waiting.shift();
    if (w.gen < latestGen) stale(w.id);
    else decode(w.id, w.frame);
  }
}

// Requests wait in `inbox` and are handled in order, one per task (chunks may arrive while the
// decoder still loads); prefetch work runs only when the inbox is empty. A decode request
// carries the page's generation `gen` (it changes on a seek or a skim level change): one older
// than the newest seen when its turn comes is answered {type: 'frame', id, stale: true}
// without decoding, so that a run of seeks costs one decode, not one each.
const inbox = [];
let latestGen = 0;
let pumping = false;
const wake = new MessageChannel();  // a task per step (setTimeout(0) is clamped when nested)
wake.port1.onmessage = () => pump();
function schedule() {
  if (!pumping) {
    pumping = true;
    wake.port2.postMessage(0);
  }
}
self.onmessage = (e) => {
  const msg = e.data;
  if (msg.type === 'recycle') {
    recycle(msg.buffers);
    return;
  }
  if ((msg.type === 'decode' || msg.type === 'gen') && msg.gen > latestGen) latestGen = msg.gen;
  if (msg.type === 'gen') return;
  inbox.push(msg);
  schedule();
};
async function pump() {
  try {
    if (inbox.length) {
      await handle(inbox.shift());
    } else if (prefetchWanted()) {
      prefetchOne();
    } else {
      pumping = false;
      return;
    }
  } catch (err) {
    // handle() answers its own failures; this is a bug in this thread. Report it and go on, so
    // that one exception does not leave `pumping` set and the thread deaf to every request.
    postMessage({ type: 'error', id: 0, message: `decoder thread: ${err && err.message || err}`,
                  status: null });
  }
  wake.port2.postMessage(0);
}
const stale = (id) => postMessage({ type: 'frame', id, stale: true });

async function handle(msg) {
  if (msg.type === 'chunk' || msg.type === 'end') {
    try {
      await ready;
      if (!file || !file.streaming) return;
      if (msg.type === 'chunk') file.push(new Uint8Array(msg.buffer));
      else file.end();
      afterPush();
      if (msg.type === 'end' && streamId) file.loadInfo();  // throws: no index
      if (msg.type === 'end' && streamId) throw new Error('truncated: textures missing');
    } catch (err) {
      const id = streamId || (waiting.length && waiting[0].id) || 0;
      streamId = 0;
      waiting = [];
      if (file) file.close();
      file = null;
      postMessage({ type: 'error', id, request: msg.type, fatal: true,
                    message: String(err && err.message ? err.message : err),
                    status: err && err.status !== undefined ? err.status : null });
    }
    return;
  }
  try {
    const t3dv = await ready;
    if (msg.type === 'open' || msg.type === 'stream') {
      if (file) file.close();
      file = null;
      prefetched.clear();
      prefetchFrame = null;
      decodedKeyframes.clear();
      prefetchLog = [];
      metaSent = false;
      waiting = [];
      sentTopology = null;
      if (msg.type === 'open') {
        file = t3dv.open(new Uint8Array(msg.buffer), { name: msg.name });
        opened(msg.id);
      } else {
        file = t3dv.openStream({ name: msg.name });
        streamId = msg.id;
      }
    } else if (msg.type === 'prefetchLog') {
      postMessage({ type: 'prefetchLog', id: msg.id, log: prefetchLog });
    } else if (msg.type === 'memory') {
      postMessage({ type: 'memory', id: msg.id, core: decoder.m.HEAPU8.length,
                    draco: decoder.m.t3dvDraco.HEAPU8.length });
    } else if (msg.type === 'decode') {
      if (!file) throw new Error('no file open');
      if (msg.gen < latestGen) {
        stale(msg.id);
        return;
      }
      if (msg.ahead !== undefined && msg.ahead !== null) prefetchFrame = msg.ahead;
      if (file.streaming && (waiting.length || !file.ready(msg.frame))) {
        waiting.push({ id: msg.id, frame: msg.frame, gen: msg.gen });
        return;
      }
      decode(msg.id, msg.frame);
    }
  } catch (err) {
    postMessage({ type: 'error', id: msg.id, request: msg.type,
                  message: String(err && err.message ? err.message : err),
                  status: err && err.status !== undefined ? err.status : null });
  }
}
