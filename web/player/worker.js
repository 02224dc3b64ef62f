// The player's decoder thread: owns the WASM decoder and the open file, answers the page's
// requests in order, and transfers the decoded arrays (no per-frame copy on the way back).
//
// Requests:  {type: 'open', id, buffer}         -> {type: 'opened', id, info, ...}
//            {type: 'decode', id, frame}        -> {type: 'frame', id, frame...}
// Any failure -> {type: 'error', id, message, status}.
import { loadT3dv } from './t3dv.js';

const ready = loadT3dv();
let file = null;

function opened(id) {
  const info = file.info;
  const levels = file.skimLevels();
  const timelines = {};
  for (const l of levels) timelines[l] = file.skimTimeline(l).timeline;
  const dict = file.dictionaryInfo();
  const classes = new Int32Array(info.frameCount).fill(-1);
  const labels = [];
  if (dict) {
    for (let i = 0; i < info.frameCount; ++i) {
      const c = file.frameClass(i);
      classes[i] = c.classId;
      labels.push(c.label);
    }
  }
  const textures = [];
  for (let t = 0; t < info.textureCount; ++t) {
    const x = file.texture(t);
    textures.push({ mime: x.mime, width: x.width, height: x.height, bytes: x.bytes });
  }
  const transfer = [classes.buffer, ...textures.map((t) => t.bytes.buffer),
                    ...Object.values(timelines).map((t) => t.buffer)];
  postMessage({ type: 'opened', id, info, levels, timelines, classes, labels, textures,
                classCount: dict ? dict.classCount : 0 }, transfer);
}

function decode(id, frame) {
  const f = file.decode(frame, { normals: true });
  const c = file.info.hasDictionary ? file.frameClass(frame) : null;
  const transfer = [f.positions.buffer, f.indices.buffer];
  if (f.normals) transfer.push(f.normals.buffer);
  if (f.uvs) transfer.push(f.uvs.buffer);
  postMessage({ type: 'frame', id, ...f, classId: c ? c.classId : null,
                label: c ? c.label : null }, transfer);
}

self.onmessage = async (e) => {
  const msg = e.data;
  try {
    const t3dv = await ready;
    if (msg.type === 'open') {
      if (file) file.close();
      file = null;
      file = t3dv.open(new Uint8Array(msg.buffer));
      opened(msg.id);
    } else if (msg.type === 'decode') {
      if (!file) throw new Error('no file open');
      decode(msg.id, msg.frame);
    }
  } catch (err) {
    postMessage({ type: 'error', id: msg.id, request: msg.type,
                  message: String(err && err.message ? err.message : err),
                  status: err && err.status !== undefined ? err.status : null });
  }
};
