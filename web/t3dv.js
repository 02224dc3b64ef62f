// t3dv.js: the .t3dv decoder in WebAssembly, as an ES module (browsers, workers and Node 18+).
//
// The decoder is the library's own C++ (the decoder modules and the C interface, t3dv/t3dv.h)
// compiled with emscripten, so it decodes bit-exactly; its Draco and zstd hooks call the
// draco3d npm package's WASM decoder and zstddec's (the zstd library's decoder in WebAssembly;
// see web/src/t3dv_web.cpp). Types: t3dv.d.ts beside this file.
//
//   import { loadT3dv } from './t3dv.js';
//   const t3dv = await loadT3dv();                  // fetches t3dv_core.wasm etc. beside this file
//   const file = t3dv.open(new Uint8Array(buffer));  // throws T3dvError on a damaged file
//   const f = file.decode(0);                       // positions, normals, uvs, indices, submeshes
//   file.close();
//
// Files this module loads, relative to its own URL (or `options.base`): t3dv_core.js,
// t3dv_core.wasm, vendor/draco/draco_decoder.cjs, vendor/draco/draco_decoder.wasm,
// vendor/zstddec.mjs.

/** The status codes of t3dv/t3dv.h. */
export const Status = Object.freeze({
  OK: 0,
  INVALID_ARGUMENT: 1,
  NOT_FOUND: 2,
  IO: 3,
  PARSE: 4,
  CORRUPT: 5,
  UNSUPPORTED: 6,
  LIMIT_EXCEEDED: 7,
  INTERNAL: 8,
  OUT_OF_MEMORY: 9,
  NEED_MORE_INPUT: 10,
});

const NONE = 0xffffffff;
const DECODE_NORMALS = 1;

/**
 * A failed call: `status` is a t3dv_status code, `message` the decoder's message (naming the
 * file: the `name` given to open/openStream). OUT_OF_MEMORY with `fatal` true: the WebAssembly
 * instance aborted (its heap could not grow), so every file of that T3dv is unusable; load a
 * new one with loadT3dv.
 */
export class T3dvError extends Error {
  /** @param {number} status @param {string} message */
  constructor(status, message) {
    super(message);
    this.name = 'T3dvError';
    /** @type {number} */
    this.status = status;
    /** @type {boolean} */
    this.fatal = false;
  }
}

// Names the file in a decoder message: the C interface calls inputs from memory "<memory>" and
// push streams "<stream>".
const named = (message, name) =>
  name ? message.replace(/<memory>|<stream>/, () => name) : message;

const isNode = typeof process !== 'undefined' && !!(process.versions && process.versions.node);

async function readBytes(url) {
  if (isNode && url.protocol === 'file:') {
    const fs = await import('node:fs/promises');
    return new Uint8Array(await fs.readFile(url));
  }
  const r = await fetch(url);
  if (!r.ok) throw new Error(`cannot load ${url}: HTTP ${r.status}`);
  return new Uint8Array(await r.arrayBuffer());
}

async function readText(url) {
  return new TextDecoder().decode(await readBytes(url));
}

// Evaluates a classic (UMD) emscripten glue script and returns its factory.
async function loadFactory(url, name) {
  const text = await readText(url);
  let req, dir, file;
  if (isNode) {
    const { createRequire } = await import('node:module');
    const { fileURLToPath } = await import('node:url');
    const path = await import('node:path');
    file = url.protocol === 'file:' ? fileURLToPath(url) : undefined;
    dir = file ? path.dirname(file) : undefined;
    req = createRequire(file || import.meta.url);
  }
  // eslint-disable-next-line no-new-func
  const f = new Function('require', '__dirname', '__filename', 'module', 'exports',
                         `${text}\nreturn ${name};`);
  return f(req, dir, file, undefined, undefined);
}

/**
 * @typedef {object} LoadOptions
 * @property {string|URL} [base] where the module's files are (default: this module's URL)
 * @property {number} [cacheMiB] keyframe cache budget in MiB (default: the library's, 64)
 */

/**
 * Loads the decoder (WASM, Draco and zstd). One instance serves any number of files.
 * @param {LoadOptions} [options]
 * @returns {Promise<T3dv>}
 */
export async function loadT3dv(options = {}) {
  const base = new URL(options.base ? String(options.base) : '.', import.meta.url);
  const u = (p) => new URL(p, base);
  const [coreFactory, coreWasm, dracoFactory, dracoWasm, zstddec] = await Promise.all([
    loadFactory(u('t3dv_core.js'), 'createT3dvCore'),
    readBytes(u('t3dv_core.wasm')),
    loadFactory(u('vendor/draco/draco_decoder.cjs'), 'DracoDecoderModule'),
    readBytes(u('vendor/draco/draco_decoder.wasm')),
    import(u('vendor/zstddec.mjs').href),
  ]);
  const zstd = new zstddec.ZSTDDecoder();
  const [draco] = await Promise.all([dracoFactory({ wasmBinary: dracoWasm }), zstd.init()]);
  const m = await coreFactory({
    wasmBinary: coreWasm,
    print: (s) => console.log(s),
    // emscripten prints "Aborted(...)" before it throws: T3dv.guard reports it instead.
    printErr: (s) => { if (!/^Aborted\(/.test(s)) console.error(s); },
  });
  m.t3dvDraco = draco;
  m.t3dvZstd = (bytes, capacity) => zstd.decode(bytes, capacity);
  return new T3dv(m, options.cacheMiB || 0);
}

/**
 * The draco3d decoder module alone, as loadT3dv installs it (for comparisons: bench/web_bench.mjs).
 * @param {LoadOptions} [options]
 * @returns {Promise<object>} draco3d's DecoderModule
 */
export async function loadDracoDecoder(options = {}) {
  const base = new URL(options.base ? String(options.base) : '.', import.meta.url);
  const [factory, wasm] = await Promise.all([
    loadFactory(new URL('vendor/draco/draco_decoder.cjs', base), 'DracoDecoderModule'),
    readBytes(new URL('vendor/draco/draco_decoder.wasm', base)),
  ]);
  return factory({ wasmBinary: wasm });
}

/** A loaded decoder. */
export class T3dv {
  constructor(m, cacheMiB) {
    this.m = m;
    this.cacheMiB = cacheMiB;
    /** The SDK version ("0.1.0"). */
    this.version = m.UTF8ToString(m._t3dv_version_string());
    /** Set when the instance aborted (out of memory): the fatal T3dvError's message. */
    this.failed = null;
  }

  /**
   * Runs `fn` (calls into the WebAssembly instance). An abort of the instance (with C++
   * exceptions off, a failed allocation aborts it) becomes a fatal T3dvError OUT_OF_MEMORY
   * naming `what`, and every later call on this T3dv throws it again.
   */
  guard(what, fn) {
    if (this.failed) throw this.fatalError(this.failed);
    try {
      return fn();
    } catch (e) {
      if (!(e instanceof WebAssembly.RuntimeError)) throw e;
      const heapMiB = (this.m.HEAPU8.length / 1048576).toFixed(0);
      const aborted = /^Aborted\(/.test(String(e.message));
      this.failed = aborted ?
        `out of memory ${what} (the WebAssembly heap could not grow past ${heapMiB} MiB; ` +
        'the decoder is unusable: reload it)' :
        `the WebAssembly decoder crashed ${what} (${e.message}); the decoder is unusable: ` +
        'reload it';
      throw this.fatalError(this.failed);
    }
  }

  fatalError(message) {
    const e = new T3dvError(Status.OUT_OF_MEMORY, message);
    e.fatal = true;
    return e;
  }

  /**
   * Opens a whole .t3dv file held in memory (copied into the decoder's heap).
   * @param {Uint8Array|ArrayBuffer} bytes
   * @param {{name?: string}} [options] the file's name or URL, for messages
   * @returns {T3dvFile}
   */
  open(bytes, options = {}) {
    const name = options.name || '';
    return this.guard(`opening ${name || 'a file'}`, () => this.openNow(bytes, name));
  }

  openNow(bytes, name) {
    const data = bytes instanceof Uint8Array ? bytes : new Uint8Array(bytes);
    const m = this.m;
    const dec = m._t3dvw_create(this.cacheMiB);
    if (!dec) throw new T3dvError(Status.OUT_OF_MEMORY, 'out of memory: decoder handle');
    const ptr = m._malloc(Math.max(1, data.length));
    if (!ptr) {
      m._t3dv_decoder_destroy(dec);
      throw new T3dvError(Status.OUT_OF_MEMORY, `out of memory: ${data.length} bytes of input`);
    }
    m.HEAPU8.set(data, ptr);
    const s = m._t3dv_decoder_open_memory(dec, ptr, data.length, 0);
    if (s !== Status.OK) {
      const msg = m.UTF8ToString(m._t3dv_decoder_error(dec));
      m._t3dv_decoder_destroy(dec);
      m._free(ptr);
      throw new T3dvError(s, named(msg, name));
    }
    return new T3dvFile(this, dec, ptr, false, name);
  }

  /**
   * Opens an empty push stream: append the file's bytes in order with push() as they arrive,
   * then end(). `info` is null until the index has arrived (a faststart file's first chunks);
   * ready(frame) says when a frame can be decoded; other calls throw T3dvError with status
   * NEED_MORE_INPUT until the chunks they read have arrived.
   * @param {{name?: string}} [options] the stream's URL or name, for messages
   * @returns {T3dvFile}
   */
  openStream(options = {}) {
    const name = options.name || '';
    return this.guard(`opening ${name || 'a stream'}`, () => this.openStreamNow(name));
  }

  openStreamNow(name) {
    const m = this.m;
    const dec = m._t3dvw_create(this.cacheMiB);
    if (!dec) throw new T3dvError(Status.OUT_OF_MEMORY, 'out of memory: decoder handle');
    const s = m._t3dv_decoder_open_stream(dec);
    if (s !== Status.OK) {
      const msg = m.UTF8ToString(m._t3dv_decoder_error(dec));
      m._t3dv_decoder_destroy(dec);
      throw new T3dvError(s, named(msg, name));
    }
    return new T3dvFile(this, dec, 0, true, name);
  }
}

/**
 * @typedef {object} FileInfo
 * @property {number} versionMajor
 * @property {number} versionMinor
 * @property {number} profile
 * @property {number} frameCount frames of the full timeline
 * @property {number} fpsNum
 * @property {number} fpsDen
 * @property {number} fps
 * @property {number} keyframeCount
 * @property {number} textureCount
 * @property {boolean} hasDictionary
 * @property {boolean} hasSkims
 * @property {number} fileBytes
 */

/**
 * @typedef {object} Submesh
 * @property {number} firstTriangle
 * @property {number} triangleCount
 * @property {number|null} texture the texture number (T3dvFile.texture), or null
 * @property {number[]} diffuse linear RGB in [0, 1]
 */

/**
 * @typedef {object} DecodedFrame
 * @property {number} frame the frame (of the full timeline)
 * @property {number} keyframe
 * @property {number} vertexCount
 * @property {number} triangleCount
 * @property {Float32Array} positions 3 per vertex
 * @property {Float32Array|null} normals 3 per vertex (when decoded with normals)
 * @property {Float32Array|null} uvs 2 per vertex, or null
 * @property {Uint32Array} indices 3 per triangle
 * @property {Submesh[]} submeshes
 * @property {boolean} interpolated
 * @property {boolean} residual
 * @property {boolean} subdivided
 * @property {number} decodeMs wall time of the decode call
 * @property {boolean} view true when the arrays are views over the decoder's memory
 */

/**
 * An open .t3dv file. Calls must not overlap (one thread, as in the C interface). Every method
 * throws the fatal T3dvError once the instance has aborted (T3dv.failed).
 */
export class T3dvFile {
  constructor(t3dv, dec, ptr, streaming, name = '') {
    this.t3dv = t3dv;
    this.m = t3dv.m;
    this.dec = dec;
    this.ptr = ptr;
    /** True for a push stream (T3dv.openStream). */
    this.streaming = streaming;
    /** The name or URL given when opening ('' when none), used in messages. */
    this.name = name;
    this.scratch = this.m._malloc(128);
    this._info = null;
    if (!streaming) this.loadInfo();
  }

  guard(what, fn) {
    return this.t3dv.guard(`${what} of ${this.name || (this.streaming ? 'the stream' : 'the file')}`,
                           fn);
  }

  /**
   * The file's header and index, or null while a push stream's index has not arrived.
   * @type {FileInfo|null}
   */
  get info() {
    return this._info || this.loadInfo();
  }

  loadInfo() {
    return this.guard('reading the index', () => this.loadInfoNow());
  }

  loadInfoNow() {
    const d = this.m._malloc(12 * 8);
    const s = this.m._t3dvw_file_info(this.dec, d);
    const v = Array.from(new Float64Array(this.m.HEAPU8.buffer, d, 12));
    this.m._free(d);
    if (s === Status.NEED_MORE_INPUT && this.streaming && !this.ended) return null;
    if (s === Status.NEED_MORE_INPUT) {
      throw new T3dvError(Status.PARSE, `truncated: ${this.name || 'the stream'} ended before ` +
                          `the file's index arrived (${this.bytesReceived} bytes received)`);
    }
    this.check(s);
    this._info = {
      versionMajor: v[0], versionMinor: v[1], profile: v[2], frameCount: v[3], fpsNum: v[4],
      fpsDen: v[5], fps: v[6], keyframeCount: v[7], textureCount: v[8],
      hasDictionary: v[9] === 1, hasSkims: v[10] === 1, fileBytes: v[11],
    };
    return this._info;
  }

  /**
   * Appends bytes to a push stream (copied). Throws T3dvError when they complete a damaged
   * chunk (the stream then stays failed).
   * @param {Uint8Array|ArrayBuffer} bytes
   */
  push(bytes) {
    const data = bytes instanceof Uint8Array ? bytes : new Uint8Array(bytes);
    this.guard(`receiving byte ${this.bytesReceived}`, () => {
      const m = this.m;
      const p = m._malloc(Math.max(1, data.length));
      if (!p) {
        throw new T3dvError(Status.OUT_OF_MEMORY, `out of memory: ${data.length} bytes of ` +
                            `${this.name || 'the stream'}`);
      }
      m.HEAPU8.set(data, p);
      const s = m._t3dv_decoder_push(this.dec, p, data.length);
      m._free(p);
      this.check(s);
    });
  }

  /** Ends a push stream (throws when the file has not fully arrived: truncated). */
  end() {
    this.guard('ending', () => this.check(this.m._t3dv_decoder_push_end(this.dec)));
    this.ended = true;
  }

  /**
   * Whether frame `frame` can be decoded now (always true once the file has arrived).
   * Throws the error of a damaged chunk the frame needs.
   * @param {number} frame
   * @returns {boolean}
   */
  ready(frame) {
    const s = this.guard(`checking frame ${frame}`,
                         () => this.m._t3dv_frame_ready(this.dec, frame >>> 0));
    if (s === Status.NEED_MORE_INPUT && !this.ended) return false;
    if (s === Status.NEED_MORE_INPUT) {
      throw new T3dvError(Status.PARSE, `truncated: frame ${frame}'s chunks never arrived ` +
                          `(${this.name || 'the stream'})`);
    }
    this.check(s);
    return true;
  }

  /** The bytes a push stream has received (the file size for other inputs). */
  get bytesReceived() {
    return this.t3dv.failed ? 0 : this.m._t3dvw_stream_bytes(this.dec);
  }

  /**
   * Decodes now the keyframes of frames [first, first + count) that are not cached and have
   * arrived (t3dv_prefetch); returns how many were decoded.
   * @param {number} first
   * @param {number} count
   * @returns {number}
   */
  prefetch(first, count) {
    return this.guard(`prefetching keyframes for frame ${first}`, () => {
      this.check(this.m._t3dv_prefetch(this.dec, first >>> 0, count >>> 0, this.scratch));
      return this.u32(0);
    });
  }

  check(status) {
    if (status !== Status.OK) {
      throw new T3dvError(status, named(this.m.UTF8ToString(this.m._t3dv_decoder_error(this.dec)),
                                        this.name));
    }
  }

  u32(i) {
    return this.m.HEAPU32[(this.scratch >> 2) + i];
  }

  /**
   * Decodes frame `frame` (0-based, full timeline). The arrays are copies (transferable), or
   * with `view: true` views over the decoder's memory (no copy: the fastest, as
   * t3dv_get_frame_view), valid only until the next call on any file of this T3dv (a later call
   * may move the memory; copy what must outlive it).
   * @param {number} frame
   * @param {{normals?: boolean, view?: boolean}} [options] normals default true, view false
   * @returns {DecodedFrame}
   */
  decode(frame, options = {}) {
    const m = this.m;
    const normals = options.normals !== false;
    const view = options.view === true;
    const t0 = performance.now();
    this.guard(`decoding frame ${frame}`, () => this.check(
      m._t3dvw_decode(this.dec, frame >>> 0, normals ? DECODE_NORMALS : 0, this.scratch)));
    const decodeMs = performance.now() - t0;
    const nv = this.u32(2), nt = this.u32(3), ns = this.u32(4);
    const buffer = m.HEAPU8.buffer;
    // Copies are new arrays filled with set(): in Chromium about 3x faster than slice() of a
    // view over the WebAssembly memory.
    const copy = (a) => {
      const c = new a.constructor(a.length);
      c.set(a);
      return c;
    };
    const f32 = view ? (p, n) => new Float32Array(buffer, p, n) :
      (p, n) => copy(new Float32Array(buffer, p, n));
    const indices = new Uint32Array(buffer, this.u32(13), 3 * nt);
    const out = {
      frame: this.u32(0), keyframe: this.u32(1), vertexCount: nv, triangleCount: nt,
      positions: f32(this.u32(10), 3 * nv),
      normals: this.u32(6) ? f32(this.u32(11), 3 * nv) : null,
      uvs: this.u32(5) ? f32(this.u32(12), 2 * nv) : null,
      indices: view ? indices : copy(indices),
      submeshes: [],
      interpolated: this.u32(7) === 1, residual: this.u32(8) === 1, subdivided: this.u32(9) === 1,
      decodeMs, view,
    };
    const words = new Uint32Array(buffer, this.u32(14), 6 * ns);
    const floats = new Float32Array(buffer, this.u32(14), 6 * ns);
    for (let i = 0; i < ns; ++i) {
      out.submeshes.push({
        firstTriangle: words[6 * i], triangleCount: words[6 * i + 1],
        texture: words[6 * i + 2] === NONE ? null : words[6 * i + 2],
        diffuse: [floats[6 * i + 3], floats[6 * i + 4], floats[6 * i + 5]],
      });
    }
    return out;
  }

  /**
   * Texture `texture` as stored (checksum verified): image file bytes for the browser's decoder.
   * @param {number} texture
   * @returns {{format: 'png'|'jpeg', mime: string, width: number, height: number, bytes: Uint8Array}}
   */
  texture(texture) {
    const m = this.m;
    this.guard(`reading texture ${texture}`,
               () => this.check(m._t3dvw_texture(this.dec, texture >>> 0, this.scratch)));
    const format = this.u32(0) === 2 ? 'jpeg' : 'png';
    return {
      format, mime: `image/${format}`, width: this.u32(1), height: this.u32(2),
      bytes: m.HEAPU8.slice(this.u32(3), this.u32(3) + this.u32(4)),
    };
  }

  /**
   * The dictionary's sizes, or null when the file has none.
   * @returns {{frameCount: number, classCount: number, labelCount: number}|null}
   */
  dictionaryInfo() {
    const s = this.guard('reading the dictionary',
                         () => this.m._t3dvw_dictionary_info(this.dec, this.scratch));
    if (s === Status.NOT_FOUND) return null;
    this.check(s);
    return { frameCount: this.u32(0), classCount: this.u32(1), labelCount: this.u32(2) };
  }

  /**
   * The class and label of `frame`, or null when the file has no dictionary.
   * @param {number} frame
   * @returns {{classId: number, label: string|null}|null}
   */
  frameClass(frame) {
    const m = this.m;
    const s = this.guard(`reading frame ${frame}'s class`, () =>
      m._t3dv_get_frame_class(this.dec, frame >>> 0, this.scratch, this.scratch + 4));
    if (s === Status.NOT_FOUND) return null;
    this.check(s);
    const classId = this.u32(0), label = this.u32(1);
    const text = label === NONE ? 0 : m._t3dv_label_text(this.dec, label);
    return { classId, label: text ? m.UTF8ToString(text) : null };
  }

  /**
   * The skim levels stored (0 is the full timeline); [] when the file has none.
   * @returns {number[]}
   */
  skimLevels() {
    const s = this.guard('reading the skims', () => this.m._t3dvw_skim_levels(this.dec, this.scratch));
    if (s === Status.NOT_FOUND) return [];
    this.check(s);
    return Array.from(new Uint32Array(this.m.HEAPU8.buffer, this.u32(0), this.u32(1)));
  }

  /**
   * Skim level `level`'s timeline (frames of the full timeline, increasing).
   * @param {number} level
   * @returns {{timeline: Uint32Array, stored: Uint32Array}}
   */
  skimTimeline(level) {
    const m = this.m;
    this.guard(`reading skim level ${level}`,
               () => this.check(m._t3dvw_skim_timeline(this.dec, level >>> 0, this.scratch)));
    return {
      timeline: new Uint32Array(m.HEAPU8.buffer, this.u32(0), this.u32(1)).slice(),
      stored: new Uint32Array(m.HEAPU8.buffer, this.u32(2), this.u32(3)).slice(),
    };
  }

  /** Frees the decoder handle and the input. */
  close() {
    if (!this.dec) return;
    if (this.t3dv.failed) {  // the instance is gone: nothing to free
      this.dec = 0;
      return;
    }
    this.m._t3dv_decoder_destroy(this.dec);
    if (this.ptr) this.m._free(this.ptr);
    this.m._free(this.scratch);
    this.dec = 0;
  }
}

/**
 * The canonical bytes of a decoded frame's geometry (spec/conformance.md 2.1, what the
 * conformance digests hash): V, T, has_uvs, 0 as uint32, positions, [uvs], indices, LE.
 * @param {DecodedFrame} f
 * @returns {Uint8Array}
 */
export function canonicalBytes(f) {
  const nv = f.vertexCount, nt = f.triangleCount;
  const bytes = 16 + 12 * nv + (f.uvs ? 8 * nv : 0) + 12 * nt;
  const out = new Uint8Array(bytes);
  const dv = new DataView(out.buffer);
  dv.setUint32(0, nv, true);
  dv.setUint32(4, nt, true);
  dv.setUint32(8, f.uvs ? 1 : 0, true);
  dv.setUint32(12, 0, true);
  let o = 16;
  const put = (arr) => {
    out.set(new Uint8Array(arr.buffer, arr.byteOffset, arr.byteLength), o);
    o += arr.byteLength;
  };
  put(f.positions);  // little-endian hosts only (every WebAssembly host is)
  if (f.uvs) put(f.uvs);
  put(f.indices);
  return out;
}

/**
 * SHA-256 (hex) of canonicalBytes(f): equal to the conformance manifest's frame digest.
 * @param {DecodedFrame} f
 * @returns {Promise<string>}
 */
export async function canonicalDigest(f) {
  const d = await crypto.subtle.digest('SHA-256', canonicalBytes(f));
  return Array.from(new Uint8Array(d), (b) => b.toString(16).padStart(2, '0')).join('');
}
