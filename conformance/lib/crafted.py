"""Hand-built valid vectors: an encoded keyframe with its skin binding, node transforms and
residuals written by hand, where t3dv's encoder would not produce the case (conformance/README.md
"Discriminating vectors"). Each builder is deterministic (seeded) and returns (bytes, check
frames). Records follow spec/t3dv-format.md 7.2-7.4; the rotation codes are those of
reconstruction.md 1.1."""

import struct

import numpy as np
import zstandard

from t3dvfile import NONE, Chunk, Frame, Model

H64 = float(np.array([0x3F3504F3], dtype=np.uint32).view(np.float32)[0])
S64 = float(np.array([0x3835065D], dtype=np.uint32).view(np.float32)[0])
TINY = float(np.array([1], dtype=np.uint32).view(np.float32)[0])  # 2^-149, the least subnormal


def _zstd(data):
    return zstandard.ZstdCompressor(level=19, write_content_size=True).compress(bytes(data))


def code(i, k0, k1, k2):
    """A 47-bit rotation code from its fields (reconstruction.md 1.1)."""
    return (i << 45) | (k0 << 30) | (k1 << 15) | k2


def quantize(q):
    """The informative encoder of reconstruction.md 1.1 (double precision)."""
    q = np.asarray(q, dtype=np.float64)
    q = q / np.sqrt((q * q).sum())
    i = int(np.argmax(np.abs(q)))
    if q[i] < 0:
        q = -q
    ks = [int(min(max(round((q[j] + H64) / S64), 0), 32767)) for j in range(4) if j != i]
    return code(i, *ks)


def stored(codes, trans, step):
    """A stored XFRM record (kind 0): codes u64[B], translations int[B, 3], step float32."""
    codes = np.asarray(codes, dtype=np.uint64)
    trans = np.asarray(trans, dtype="<i4").reshape(-1, 3)
    raw = bytearray()
    for c, t in zip(codes.tolist(), trans):
        raw += int(c).to_bytes(6, "little") + t.tobytes()
    packed = _zstd(raw)
    return struct.pack("<B3xIfI", 0, len(codes), np.float32(step), len(packed)) + packed


def interpolated(a, b):
    return struct.pack("<B3xIII", 1, a, b, 0)


def _planes(values):
    v = np.asarray(values, dtype=np.int64)
    assert (np.abs(v) <= 32767).all()
    z = np.where(v >= 0, 2 * v, -2 * v - 1).astype(np.uint16)
    return _zstd(np.concatenate([(z & 0xFF).astype(np.uint8), (z >> 8).astype(np.uint8)]))


def residual(kind, values, step, base=NONE, midpoints=None):
    """A RESD record; midpoints = (midpoint_step, values) makes it a subdivided one."""
    packed = _planes(values)
    rec = struct.pack("<BBxxIfIII", kind, 0 if midpoints is None else 1, len(values),
                      np.float32(step), base, len(packed), 0) + packed
    if midpoints is not None:
        mstep, mvalues = midpoints
        mp = _planes(mvalues)
        rec += struct.pack("<IfII", len(mvalues), np.float32(mstep), len(mp), 0) + mp
    return rec


def skin(pivots, ids, weights):
    """A SKIN payload: pivots float32[B, 3], ids u8[V, 4], weights of slots 1-3 u16[V, 3]."""
    pivots = np.asarray(pivots, dtype="<f4").reshape(-1, 3)
    ids = np.asarray(ids, dtype=np.uint8)
    w = np.asarray(weights, dtype=np.uint16)
    assert (w.astype(np.int64).sum(axis=1) <= 1 << 15).all()
    planes = np.concatenate([ids.T.reshape(-1), (w & 0xFF).astype(np.uint8).T.reshape(-1),
                             (w >> 8).astype(np.uint8).T.reshape(-1)])
    packed = _zstd(planes.tobytes())
    return (struct.pack("<4I", len(pivots), len(ids), 15, len(packed)) + pivots.tobytes()
            + packed)



def record_streams(ctype, recs, split):
    """Records laid into stream chunks of `ctype`, a new chunk at each index in `split` (and at
    the first record): the chunks, and per record [chunk, offset, bytes] (None for no record)."""
    chunks, refs, cur = [], [], None
    for i, r in enumerate(recs):
        if cur is None or i in split:
            cur = Chunk(ctype, 0, b"")
            chunks.append(cur)
        if r is None:
            refs.append(None)
            continue
        refs.append([cur, len(cur.payload), len(r)])
        cur.payload += r
    return chunks, refs


def rebuild(data, frame_count, skin_payload, xfrm, resd, intra, xfrm_split=(), resd_split=()):
    """The file of `data`'s keyframes (keyframe 0 for every frame) with a new SKIN, one XFRM
    record per frame (xfrm[i]) and optional RESD records (resd[i] or None), residual_intra per
    frame; a stream chunk is closed before each frame number listed in its *_split."""
    m = Model(data)
    assert len(m.of_type(b"KFRM")) == 1
    keep = [c for c in m.chunks if c.type in (b"HEAD", b"TEXR", b"KFRM")]
    m.of_type(b"SKIN")[0].payload = bytearray(skin_payload)
    sk = m.of_type(b"SKIN")[0]
    streams = []

    xc, xr = record_streams(b"XFRM", xfrm, set(xfrm_split))
    rc, rr = record_streams(b"RESD", resd, set(resd_split))
    xc, rc = [c for c in xc if len(c.payload)], [c for c in rc if len(c.payload)]
    # interleave the stream chunks as a writer closing them would
    for a in range(max(len(xc), len(rc))):
        streams += xc[a:a + 1] + rc[a:a + 1]
    m.chunks = keep + [sk] + streams + [m.index_chunk(), m.of_type(b"TRLR")[0]]
    struct.pack_into("<I", m.head().payload, 16, frame_count)
    m.slots = 2
    m.frames = [Frame(0, intra[i], 0, 0, [xr[i], rr[i]]) for i in range(frame_count)]
    return m.write()


def _random_quaternions(rng, n):
    q = rng.standard_normal((n, 4))
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def interp_long(data):
    """Keyframe 0 of single_mesh.t3dv with 128 bones bound four to a vertex (random weights,
    zero-weight slots too), 40 frames of which 9 are stored and 31 interpolated over gaps of 2
    to 26 frames; per bone families of rotations: independent random (large angles, both
    hemispheres), near-identical anchors (codes 1-3 units apart), identical anchors (d may
    exceed 1 in float32), a kept-component sum above 1 (d = 0), and moderate angles. XFRM split
    over three chunks."""
    rng = np.random.default_rng(18)
    m = Model(data)
    bones, V = struct.unpack_from("<II", m.of_type(b"SKIN")[0].payload)
    pivots = np.frombuffer(bytes(m.of_type(b"SKIN")[0].payload), "<f4", 3 * bones,
                           16).reshape(bones, 3)
    ids = rng.integers(0, bones, size=(V, 4))
    w = np.zeros((V, 3), dtype=np.int64)
    for v in range(V):
        kind = v % 4
        if kind == 0:  # four non-zero weights
            cut = np.sort(rng.integers(1, 1 << 15, size=3))
            w[v] = [cut[1] - cut[0], cut[2] - cut[1], (1 << 15) - cut[2]]
        elif kind == 1:  # two slots, the others weight 0
            w[v] = [int(rng.integers(1, 1 << 15)), 0, 0]
        elif kind == 2:  # slot 0 weight 0
            a = int(rng.integers(1, 1 << 15))
            w[v] = [a, (1 << 15) - a, 0]
        else:  # slot 0 alone
            w[v] = [0, 0, 0]
    sk = skin(pivots, ids, w)
    F = 40
    anchors = [0, 1, 4, 12, 13, 21, 26, 39]
    fam = np.arange(bones) % 5
    rec_codes = {}
    prev = None
    for a in anchors:
        qs = _random_quaternions(rng, bones)
        codes = np.array([quantize(q) for q in qs], dtype=np.uint64)
        if prev is not None:
            for b in range(bones):
                if fam[b] == 1:  # near-identical: a few code units from the previous anchor
                    c = int(prev[b])
                    k = [(c >> 30) & 0x7FFF, (c >> 15) & 0x7FFF, c & 0x7FFF]
                    k = [min(max(x + int(rng.integers(-3, 4)), 0), 32767) for x in k]
                    codes[b] = code(c >> 45, *k)
                elif fam[b] == 2:  # identical anchors
                    codes[b] = prev[b]
                elif fam[b] == 4:  # moderate: 20-60 degrees from the previous anchor
                    c = int(prev[b])
                    codes[b] = code(c >> 45, *[min(max(((c >> s) & 0x7FFF) + int(
                        rng.integers(-2500, 2500)), 0), 32767) for s in (30, 15, 0)])
        for b in range(0, bones, 2):  # kept components whose squares sum past 1: d = 0
            if fam[b] == 3:
                codes[b] = code(int(rng.integers(0, 4)), 32767 - int(rng.integers(0, 3)),
                                int(rng.integers(0, 2)), 32767)
        rec_codes[a] = codes
        prev = codes
    xfrm = [None] * F
    for a in anchors:
        trans = rng.integers(-3000, 3000, size=(bones, 3))
        xfrm[a] = stored(rec_codes[a], trans, 1.0e-4)
    for i in range(F):
        if xfrm[i] is None:
            lo = max(x for x in anchors if x < i)
            hi = min(x for x in anchors if x > i)
            xfrm[i] = interpolated(lo, hi)
    out = rebuild(data, F, sk, xfrm, [None] * F, [NONE] * F, xfrm_split=(12, 26))
    return out, [0, 2, 9, 14, 27, 29, 38, 39]


def seam_residual(data, weld_edges):
    """Keyframe 0 of single_mesh.t3dv (UV seams: copies of a position with other UVs) with its
    own skin binding, 12 stored frames and residual records whose values are drawn per vertex,
    so the copies at a seam are displaced differently: intra and predicted records, chains of
    up to four, subdivided (midpoint blocks) and plain; RESD split over two chunks, XFRM over
    two."""
    rng = np.random.default_rng(1812)
    m = Model(data)
    sp = m.of_type(b"SKIN")[0].payload
    bones, V = struct.unpack_from("<II", sp)
    sk = bytes(sp)
    F = 12
    xfrm = []
    for i in range(F):
        qs = np.concatenate([np.ones((bones, 1)), 0.15 * rng.standard_normal((bones, 3))], 1)
        codes = np.array([quantize(q) for q in qs], dtype=np.uint64)
        xfrm.append(stored(codes, rng.integers(-200, 200, size=(bones, 3)), 1.0e-4))
    # frame: (kind, base, subdivided)
    plan = [(0, None, 1), (1, 0, 1), (1, 1, 0), (1, 2, 1), (0, None, 0), (1, 4, 1),
            (None, None, 0), (0, None, 1), (1, 7, 0), (1, 8, 1), (1, 5, 1), (1, 10, 0)]
    resd, intra = [], []
    for i, (kind, base, sub) in enumerate(plan):
        if kind is None:
            resd.append(None)
            intra.append(NONE)
            continue
        vals = rng.integers(-1500 if kind == 0 else -300, 1501 if kind == 0 else 301, size=V)
        mid = (4.0e-5, rng.integers(-900, 901, size=weld_edges)) if sub else None
        resd.append(residual(kind, vals, 3.0e-5, NONE if base is None else base, mid))
        intra.append(i if kind == 0 else intra[base])
    out = rebuild(data, F, sk, xfrm, resd, intra, xfrm_split=(6,), resd_split=(5,))
    return out, [0, 1, 3, 5, 9, 10, 11]


def origin_box_obj(path, n=6, side=0.4):
    """An OBJ without texture coordinates: a closed box of n x n quads per face whose lowest
    corner is the origin (every coordinate >= 0, so Draco's quantisation minimum is 0 and the
    corner decodes to exactly (+0, +0, +0))."""
    pos, idx, faces = [], {}, []

    def vert(p):
        key = tuple(round(c, 9) for c in p)
        if key not in idx:
            idx[key] = len(pos)
            pos.append(key)
        return idx[key]

    for axis in range(3):
        u, w = (axis + 1) % 3, (axis + 2) % 3
        for side_v, flip in ((0.0, True), (side, False)):
            g = {}
            for j in range(n + 1):
                for i in range(n + 1):
                    p = [0.0, 0.0, 0.0]
                    p[axis], p[u], p[w] = side_v, side * i / n, side * j / n
                    g[i, j] = vert(p)
            for j in range(n):
                for i in range(n):
                    a, b, c, d = g[i, j], g[i + 1, j], g[i, j + 1], g[i + 1, j + 1]
                    quad = ((a, c, d), (a, d, b)) if flip else ((a, b, d), (a, d, c))
                    faces.extend(quad)
    with open(path, "w") as f:
        f.write("# conformance hand-built mesh without texture coordinates\n")
        f.write("".join("v %.7f %.7f %.7f\n" % p for p in pos))
        f.write("".join("f %d %d %d\n" % (a + 1, b + 1, c + 1) for a, b, c in faces))


def _row0_negative(rng):
    """A rotation code whose matrix has an all-negative first row (reconstruction.md 2)."""
    while True:
        q = _random_quaternions(rng, 1)[0]
        w, x, y, z = q
        row = (1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y))
        if max(row) < -0.45:
            return quantize(q)


def no_uvs(data, positions, weld_edges):
    """An encoded keyframe without texture coordinates (has_uvs = 0) with a hand-made skin
    binding of 4 bones, transforms and residuals. Frame 2 is interpolated halfway between two
    stored frames whose translation_step is the least subnormal 2^-149: bone 0 (pivot -0, a
    rotation whose first matrix row is negative, translations -1 unit) moves the corner at the
    origin to x = -0 exactly (s*t_a + t*t_b = -0), and slot 0 carries it alone; slots 1-3 name
    bone 1 with weight 0, whose x there is positive, so that evaluating them (0 * x = +0) makes
    the sum +0 (reconstruction.md 2, "Slots with weight 0 are evaluated too"). Residual records
    (intra, predicted, subdivided) on other frames."""
    rng = np.random.default_rng(1803)
    V = len(positions)
    bits = np.ascontiguousarray(positions, dtype=np.float32).view(np.uint32)
    origin = np.flatnonzero((bits == 0).all(axis=1))
    assert len(origin) == 1, "the keyframe has no vertex at (+0, +0, +0)"
    B = 4
    pivots = rng.uniform(0.0, 0.4, size=(B, 3)).astype(np.float32)
    pivots[0] = np.float32(-0.0)
    pivots[1] = np.float32(0.0)
    ids = rng.integers(0, B, size=(V, 4))
    w = np.zeros((V, 3), dtype=np.int64)
    for v in range(V):
        a = int(rng.integers(0, 1 << 15))
        b = int(rng.integers(0, (1 << 15) - a + 1))
        w[v] = [a, b, 0] if v % 3 else [0, 0, 0]
    ids[origin[0]] = [0, 1, 1, 1]
    w[origin[0]] = [0, 0, 0]
    sk = skin(pivots, ids, w)
    code_a = _row0_negative(rng)

    def moderate():
        qs = np.concatenate([np.ones((B, 1)), 0.3 * rng.standard_normal((B, 3))], 1)
        return np.array([quantize(q) for q in qs], dtype=np.uint64)

    F = 8
    xfrm = [None] * F
    for i in (0, 4, 7):
        xfrm[i] = stored(moderate(), rng.integers(-2000, 2000, size=(B, 3)), 1.0e-4)
    for i in (1, 3):
        codes = moderate()
        codes[0] = code_a
        trans = rng.integers(-5000, 5000, size=(B, 3))
        trans[0] = (-1, -1, -1)
        trans[1] = (1000, 1000, 1000)
        xfrm[i] = stored(codes, trans, TINY)
    xfrm[2] = interpolated(1, 3)
    xfrm[5] = interpolated(4, 7)
    xfrm[6] = interpolated(4, 7)
    plan = {0: (0, None, 1), 4: (0, None, 1), 5: (1, 4, 1), 6: (1, 5, 0), 7: (1, 4, 0)}
    resd, intra = [None] * F, [NONE] * F
    for i in range(F):
        if i not in plan:
            continue
        kind, base, sub = plan[i]
        vals = rng.integers(-1500 if kind == 0 else -300, 1501 if kind == 0 else 301, size=V)
        mid = (4.0e-5, rng.integers(-900, 901, size=weld_edges)) if sub else None
        resd[i] = residual(kind, vals, 3.0e-5, NONE if base is None else base, mid)
        intra[i] = i if kind == 0 else intra[base]
    out = rebuild(data, F, sk, xfrm, resd, intra)
    return out, [0, 2, 4, 5, 7]


def index_inside(data):
    """single_mesh.t3dv with its INDX moved between the data chunks (after the first KFRM), the
    standard layout (faststart not set): a reader checks INDX's position only against the
    trailer's index_offset and, for faststart files, chunk 1 (t3dv-format.md 2.2)."""
    m = Model(data)
    ic = m.index_chunk()
    m.chunks.remove(ic)
    m.chunks.insert(m.chunks.index(m.of_type(b"KFRM")[0]) + 1, ic)
    return m.write(), [0]
