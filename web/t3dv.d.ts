// Types of t3dv.js (hand-written; kept accurate to it, checked by the ctest web.types).

/** The status codes of t3dv/t3dv.h. */
export declare const Status: Readonly<{
  OK: 0;
  INVALID_ARGUMENT: 1;
  NOT_FOUND: 2;
  IO: 3;
  PARSE: 4;
  CORRUPT: 5;
  UNSUPPORTED: 6;
  LIMIT_EXCEEDED: 7;
  INTERNAL: 8;
  OUT_OF_MEMORY: 9;
  NEED_MORE_INPUT: 10;
}>;

/** A t3dv_status code. */
export type StatusCode = (typeof Status)[keyof typeof Status];

/**
 * A failed call: `status` is a t3dv_status code, `message` the decoder's message (naming the
 * file: the `name` given to open/openStream). OUT_OF_MEMORY with `fatal` true: the WebAssembly
 * instance aborted, so every file of that T3dv is unusable; load a new one with loadT3dv.
 */
export declare class T3dvError extends Error {
  constructor(status: number, message: string);
  readonly name: 'T3dvError';
  status: number;
  fatal: boolean;
}

export interface LoadOptions {
  /** Where the module's files are (default: this module's URL). */
  base?: string | URL;
  /** Keyframe cache budget in MiB (default: the library's, 64). */
  cacheMiB?: number;
}

/** Loads the decoder (WASM, Draco and zstd). One instance serves any number of files. */
export declare function loadT3dv(options?: LoadOptions): Promise<T3dv>;

/** The draco3d decoder module alone, as loadT3dv installs it (draco3d's DecoderModule). */
export declare function loadDracoDecoder(options?: LoadOptions): Promise<any>;

export interface OpenOptions {
  /** The file's name or URL, used in error messages. */
  name?: string;
}

/** A loaded decoder. */
export declare class T3dv {
  private constructor(m: unknown, cacheMiB: number);
  /** The SDK version ("0.1.0"). */
  readonly version: string;
  /** Set when the instance aborted (out of memory): the fatal T3dvError's message. */
  failed: string | null;
  /** Opens a whole .t3dv file held in memory (copied into the decoder's heap). */
  open(bytes: Uint8Array | ArrayBuffer, options?: OpenOptions): T3dvFile;
  /**
   * Opens an empty push stream: push() the file's bytes in order as they arrive, then end().
   * `info` is null until the index has arrived.
   */
  openStream(options?: OpenOptions): T3dvFile;
}

export interface FileInfo {
  versionMajor: number;
  versionMinor: number;
  profile: number;
  /** Frames of the full timeline. */
  frameCount: number;
  fpsNum: number;
  fpsDen: number;
  fps: number;
  keyframeCount: number;
  textureCount: number;
  hasDictionary: boolean;
  hasSkims: boolean;
  fileBytes: number;
}

export interface Submesh {
  firstTriangle: number;
  triangleCount: number;
  /** The texture number (T3dvFile.texture), or null. */
  texture: number | null;
  /** Linear RGB in [0, 1]. */
  diffuse: [number, number, number];
}

export interface DecodedFrame {
  /** The frame (of the full timeline). */
  frame: number;
  keyframe: number;
  vertexCount: number;
  triangleCount: number;
  /** 3 per vertex. */
  positions: Float32Array;
  /** 3 per vertex, when decoded with normals. */
  normals: Float32Array | null;
  /** 2 per vertex, or null. */
  uvs: Float32Array | null;
  /** 3 per triangle. */
  indices: Uint32Array;
  submeshes: Submesh[];
  interpolated: boolean;
  residual: boolean;
  subdivided: boolean;
  /** Wall time of the decode call, ms. */
  decodeMs: number;
  /** True when the arrays are views over the decoder's memory (DecodeOptions.view). */
  view: boolean;
}

export interface DecodeOptions {
  /** Compute per-vertex normals (default true). */
  normals?: boolean;
  /**
   * Return views over the decoder's memory instead of copies (default false): no copy, valid
   * only until the next call on any file of the same T3dv.
   */
  view?: boolean;
}

export interface Texture {
  format: 'png' | 'jpeg';
  mime: string;
  width: number;
  height: number;
  /** The image file's bytes, for the browser's image decoder. */
  bytes: Uint8Array;
}

/** An open .t3dv file. Calls must not overlap. */
export declare class T3dvFile {
  private constructor();
  /** True for a push stream (T3dv.openStream). */
  readonly streaming: boolean;
  /** The name or URL given when opening ('' when none). */
  readonly name: string;
  /** True once end() has been called on a push stream. */
  readonly ended?: boolean;
  /** The file's header and index, or null while a push stream's index has not arrived. */
  readonly info: FileInfo | null;
  /** The bytes a push stream has received (the file size for other inputs). */
  readonly bytesReceived: number;
  /** Appends bytes to a push stream (copied). */
  push(bytes: Uint8Array | ArrayBuffer): void;
  /** Ends a push stream (throws when the file has not fully arrived: truncated). */
  end(): void;
  /** Whether frame `frame` can be decoded now. */
  ready(frame: number): boolean;
  /** Decodes the keyframes of frames [first, first + count) not cached; returns how many. */
  prefetch(first: number, count: number): number;
  /** Decodes frame `frame` (0-based, full timeline). */
  decode(frame: number, options?: DecodeOptions): DecodedFrame;
  /** Texture `texture` as stored (checksum verified). */
  texture(texture: number): Texture;
  /** The dictionary's sizes, or null when the file has none. */
  dictionaryInfo(): { frameCount: number; classCount: number; labelCount: number } | null;
  /** The class and label of `frame`, or null when the file has no dictionary. */
  frameClass(frame: number): { classId: number; label: string | null } | null;
  /** The skim levels stored (0 is the full timeline); [] when the file has none. */
  skimLevels(): number[];
  /** Skim level `level`'s timeline (frames of the full timeline, increasing). */
  skimTimeline(level: number): { timeline: Uint32Array; stored: Uint32Array };
  /** Frees the decoder handle and the input. */
  close(): void;
}

/** The canonical bytes of a decoded frame's geometry (spec/conformance.md 2.1). */
export declare function canonicalBytes(f: DecodedFrame): Uint8Array;

/** SHA-256 (hex) of canonicalBytes(f): the conformance manifest's frame digest. */
export declare function canonicalDigest(f: DecodedFrame): Promise<string>;
