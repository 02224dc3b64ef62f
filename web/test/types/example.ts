// Type-checked against web/t3dv.d.ts by the ctest web.types (tsc --noEmit --strict): the
// README's embedding example, streaming, views and the error fields. Not run.
import {
  canonicalDigest, loadT3dv, Status, T3dvError, type DecodedFrame, type FileInfo, type T3dvFile,
} from '../../t3dv.js';

export async function play(url: string): Promise<string> {
  const t3dv = await loadT3dv({ cacheMiB: 32 });
  const file: T3dvFile = t3dv.open(await (await fetch(url)).arrayBuffer(), { name: url });
  const info: FileInfo | null = file.info;
  if (!info) throw new Error('no index');
  const f: DecodedFrame = file.decode(0, { normals: true });
  const first: number = f.submeshes[0].firstTriangle;
  const tex = f.submeshes[0].texture;
  if (tex !== null) {
    const png = file.texture(tex);
    const mime: string = png.mime;
    const size: number = png.bytes.byteLength + png.width * png.height;
    console.log(mime, size);
  }
  const v = file.decode(1, { view: true, normals: false });
  const n: number = v.positions.length + (v.normals ? v.normals.length : 0) + v.indices.length;
  const cls = file.frameClass(0);
  const label: string | null = cls ? cls.label : null;
  const levels: number[] = file.skimLevels();
  const { timeline } = file.skimTimeline(levels[levels.length - 1]);
  console.log(info.frameCount, info.fps, first, n, label, timeline[0], file.dictionaryInfo());
  file.close();
  return canonicalDigest(f);
}

export function stream(chunks: Uint8Array[], t3dv: Awaited<ReturnType<typeof loadT3dv>>): number {
  const s = t3dv.openStream({ name: 'clip.t3dv' });
  try {
    for (const c of chunks) s.push(c);
    s.end();
    return s.ready(0) ? s.prefetch(0, 10) + s.bytesReceived : 0;
  } catch (e) {
    if (e instanceof T3dvError && e.status === Status.OUT_OF_MEMORY && e.fatal) return -1;
    throw e;
  }
}
