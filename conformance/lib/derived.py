"""Format 2.0 (spec/t3dv-format-2.md, derived keyframes) for the conformance generator: KDRV
payloads, the writer's side of the displacement predictor, and a builder of whole 2.0 files from
the coded keyframes of 1.0 vectors (conformance/extend2, suite 4).

The builder takes coded keyframes (a KFRM with its SKIN and the TEXR chunks it references) from
committed vectors, adds KDRV chunks whose transforms, pivots, steps and codes the caller chooses,
and frames whose records follow spec/t3dv-format.md 7.3-7.4 (lib/crafted.py). Where a record
depends on a decoded keyframe (a subdivided RESD record's midpoint count is the keyframe's number
of weld edges, t3dv-format-2.md 4 step 5), the file is first written with plain frames and its
keyframes decoded by the Python decoder (conformance/pydecoder, written from spec/); the vectors'
digests are `t3dv decode`'s and the Python decoder must agree (extend2 checks it)."""

import os
import struct
import tempfile

import numpy as np
import zstandard

import crafted
from t3dvfile import NONE, Chunk, Frame, Model

MAJOR_2 = 2
CODE_BOUND = 1 << 24  # t3dv-format-2.md 4 step 4: |code| <= 2^24
F32 = np.float32


def _zstd(data, content_size=True):
    return zstandard.ZstdCompressor(level=19, write_content_size=content_size).compress(
        bytes(data))


def f32(x):
    return float(np.float32(x))


# --- KDRV payloads (t3dv-format-2.md 3) ------------------------------------------------------
def zigzag(d):
    """u16 zigzag codes of differences d in [-32768, 32767] (the inverse of 3.2's decoding)."""
    d = np.asarray(d, dtype=np.int64)
    assert (d >= -32768).all() and (d <= 32767).all(), "difference outside the u16 zigzag"
    return np.where(d >= 0, 2 * d, -2 * d - 1).astype(np.uint16)


def displacement_planes(d):
    """The six planes of 3.2 (x lo, x hi, y lo, y hi, z lo, z hi) of differences int[V, 3]."""
    z = zigzag(d)
    return np.concatenate([np.concatenate([(z[:, c] & 0xFF).astype(np.uint8),
                                           (z[:, c] >> 8).astype(np.uint8)])
                           for c in range(3)]).tobytes()


def kdrv(base, vertex_count, step, transforms, pivots, differences=None, planes=None,
         packed=None):
    """A KDRV payload: base_keyframe, vertex_count, step (f32), the stored transform record
    `transforms` (bytes, crafted.stored), pivots f32[B, 3], then one zstd frame of the planes of
    `differences` (int[V, 3]); `planes` (raw bytes) or `packed` (the zstd bytes) replace them for
    defects."""
    if packed is None:
        if planes is None:
            planes = displacement_planes(differences)
        packed = _zstd(planes)
    piv = np.ascontiguousarray(pivots, dtype="<f4").reshape(-1, 3)
    return (struct.pack("<IIfI", base, vertex_count, np.float32(step), len(transforms))
            + bytes(transforms) + piv.tobytes() + bytes(packed))


def lower_neighbours(triangles, V):
    """L(v) of 4 step 3 as lists: the vertices u < v sharing a triangle with v, each once."""
    low = [set() for _ in range(V)]
    for tri in np.asarray(triangles, dtype=np.int64).reshape(-1, 3).tolist():
        for a in tri:
            for b in tri:
                if b < a:
                    low[a].add(b)
    return [sorted(s) for s in low]


def predict(codes, low, c):
    """p of 4 step 4 for one vertex and axis: floor((2 sum + n) / (2 n)), 0 without neighbours."""
    n = len(low)
    if n == 0:
        return 0
    s = sum(codes[u][c] for u in low)
    return (2 * s + n) // (2 * n)


def encode_codes(lower, choose):
    """The writer's side of 4 step 4: codes chosen vertex by vertex in increasing order (a code
    may depend on the predictions and the codes before it), returned with their differences.
    choose(v, c, p, codes) gives vertex v's code on axis c, p its prediction; the difference
    code - p MUST fit the u16 zigzag and |code| <= 2^24."""
    V = len(lower)
    codes = [[0, 0, 0] for _ in range(V)]
    diff = np.zeros((V, 3), dtype=np.int64)
    for v in range(V):
        for c in range(3):
            p = predict(codes, lower[v], c)
            k = int(choose(v, c, p, codes))
            assert abs(k) <= CODE_BOUND and -32768 <= k - p <= 32767, (v, c, k, p)
            codes[v][c] = k
            diff[v, c] = k - p
    return np.array(codes, dtype=np.int64), diff


def random_walk(rng, spread):
    """A `choose` for encode_codes: the prediction plus a uniform difference in +-spread."""
    def choose(v, c, p, codes):
        return p + int(rng.integers(-spread, spread + 1))
    return choose


def moderate_record(rng, bones, angle=0.15, spread=300, step=1.0e-4):
    """A stored transform record (kind 0) of moderate random rotations and translations."""
    qs = np.concatenate([np.ones((bones, 1)), angle * rng.standard_normal((bones, 3))], 1)
    codes = np.array([crafted.quantize(q) for q in qs], dtype=np.uint64)
    return crafted.stored(codes, rng.integers(-spread, spread + 1, size=(bones, 3)), step)


# --- coded keyframes of 1.0 vectors ------------------------------------------------------------
class Coded:
    """Coded keyframe 0 of a 1.0 vector: its KFRM, SKIN and referenced TEXR payloads, and, from
    the Python decoder, V, B, triangles, rest positions and (per vertex) bone ids and weights."""

    def __init__(self, data, tmp, skin_payload=None):
        import chunks
        from container import File
        m = Model(data)
        self.kfrm = bytes(m.of_type(b"KFRM")[0].payload)
        self.skin = bytes(skin_payload if skin_payload is not None
                          else m.of_type(b"SKIN")[0].payload)
        sc = struct.unpack_from("<I", self.kfrm, 0)[0]
        self.textures = sorted({struct.unpack_from("<I", self.kfrm, 16 + 48 * j)[0]
                                for j in range(sc)} - {NONE})
        self.texr = [bytes(c.payload) for c in m.of_type(b"TEXR")]
        # a one-frame 1.0 file of this keyframe and skin, read by the Python decoder
        one = crafted.rebuild(data, 1, self.skin,
                              [moderate_record(np.random.default_rng(0), self.bones_of())],
                              [None], [NONE])
        path = os.path.join(tmp, "coded.t3dv")
        with open(path, "wb") as f:
            f.write(one)
        pf = File(path)
        kf = chunks.parse_keyframe(pf, 0, tmp)
        self.V = kf.vertex_count
        self.triangles = kf.triangles
        self.positions = kf.positions
        self.has_uvs = kf.uvs is not None
        self.pivots, self.ids, self.weights = chunks.parse_skin(pf, 0, self.V)
        self.B = len(self.pivots)
        self.lower = lower_neighbours(self.triangles, self.V)

    def bones_of(self):
        return struct.unpack_from("<I", self.skin, 0)[0]

    def copies(self):
        """Groups of vertices with bit-identical rest positions and bone ids and weights (the
        copies of a UV seam), smallest index first."""
        bits = np.ascontiguousarray(self.positions, dtype=np.float32).view(np.uint32)
        key = {}
        for v in range(self.V):
            k = (tuple(bits[v].tolist()), tuple(self.ids[v].tolist()),
                 tuple(self.weights[v].tolist()))
            key.setdefault(k, []).append(v)
        return [g for g in key.values() if len(g) > 1]


# --- whole files -------------------------------------------------------------------------------
class Key:
    """One keyframe of a file being built: ('kfrm', Coded) or ('kdrv', payload, root Coded)."""

    def __init__(self, kind, coded, payload=None):
        self.kind = kind
        self.coded = coded
        self.payload = payload


def assemble(template, order, frames, head_flags=0, minor=0, skim=None, xfrm_split=(),
             resd_split=(), streams_at=None):
    """A 2.0 file. template: a 1.0 vector's bytes (its HEAD is copied). order: the chunks in file
    order, each ('TEXR', payload), ('KFRM', payload), ('SKIN', payload), ('KDRV', payload),
    ('STREAMS', None) where the stream chunks go (default: after the last of the others),
    ('SEG', n): the n-th group of stream chunks (segments, with xfrm_split/resd_split: a new
    chunk before each listed frame) or ('INDX', None). frames: per frame (keyframe, XFRM record,
    RESD record or None, residual_intra). head_flags: HEAD flags (bit 0 faststart); skim: a skim
    payload (ancillary, after the streams)."""
    m = Model(template)
    m.major, m.minor = MAJOR_2, minor
    head = Chunk(b"HEAD", 0, bytes(m.head().payload))
    struct.pack_into("<II", head.payload, 0, head_flags, 1)
    struct.pack_into("<I", head.payload, 16, len(frames))
    indx = Chunk(b"INDX", 0, b"")
    trlr = m.of_type(b"TRLR")[0]

    xc, xr = crafted.record_streams(b"XFRM", [f[1] for f in frames], set(xfrm_split))
    rc, rr = crafted.record_streams(b"RESD", [f[2] for f in frames], set(resd_split))
    segs = []
    for a in range(max(len(xc), len(rc))):
        segs.append([c for c in xc[a:a + 1] + rc[a:a + 1] if len(c.payload)])
    chunks = [head]
    placed = False
    for kind, payload in order:
        if kind == "STREAMS":
            chunks += [c for s in segs for c in s]
            placed = True
        elif kind == "SEG":
            chunks += segs[payload]
            placed = True
        elif kind == "INDX":
            chunks.append(indx)
        else:
            chunks.append(Chunk(kind.encode(), 0, payload))
    if not placed:
        chunks += [c for s in segs for c in s]
    if skim is not None:
        chunks.append(Chunk(b"skim", 0, skim))
    if indx not in chunks:
        chunks.append(indx)
    chunks.append(trlr)
    m.chunks = chunks
    m.slots = 2
    m.frames = [Frame(f[0], f[3], 0, 0, [xr[i], rr[i]]) for i, f in enumerate(frames)]
    return m.write()


def decoded_keyframes(data, ks, tmp):
    """Keyframes ks of a 2.0 file decoded by the Python decoder: {k: (rest f32[V, 3], number of
    weld edges of its weld classes, t3dv-format-2.md 4 step 5)}."""
    import recon
    import subdivision
    from container import File
    from decoder import Decoder
    path = os.path.join(tmp, "phase1.t3dv")
    with open(path, "wb") as f:
        f.write(data)
    dec = Decoder(File(path), tmp)
    out = {}
    for k in ks:
        kf = dec.keyframe(k)
        st = subdivision.topology(kf.triangles, recon.weld_classes(kf.positions))
        out[k] = (kf.positions.copy(), len(st.weld_edges))
    return out


def skim_payload(frame_count, levels):
    """A skim payload (spec/dictionary.md 13.2, version 1): levels {level: (stored, timeline)},
    each a sorted list of frames; levels 0-3 present, level 0's timeline every frame."""
    def varint(v):
        out = bytearray()
        while True:
            b = v & 0x7F
            v >>= 7
            out.append(b | (0x80 if v else 0))
            if not v:
                return bytes(out)

    def runs(frames):
        rs = []
        for x in frames:
            if rs and x == rs[-1][1]:
                rs[-1][1] = x + 1
            else:
                rs.append([x, x + 1])
        out = bytearray(varint(len(rs)))
        end = 0
        for i, (a, b) in enumerate(rs):
            out += varint(a if i == 0 else a - end - 1) + varint(b - a - 1)
            end = b
        return bytes(out)

    p = bytearray(b"TSKM" + struct.pack("<HHII", 1, 0, frame_count, len(levels)))
    for lvl in sorted(levels):
        stored, timeline = levels[lvl]
        p += struct.pack("<I", lvl) + runs(stored) + runs(timeline)
    return bytes(p)


def tempdir():
    return tempfile.mkdtemp(prefix="t3dv-derived-")
