"""Payloads of the codec's chunks: TEXR (section 5), KFRM (7.1), SKIN (7.2), XFRM (7.3),
RESD (7.4), the skim tables (dictionary.md 13.2) and the 2.0 draft's KDRV
(t3dv-format-2.md section 3)."""

import os
import struct
import subprocess
import tempfile

import numpy as np
import zstandard

from container import MAX_BONES, MAX_SUBMESHES, MAX_TEXTURE_SIDE, MAX_VERTICES, NONE
from errors import corrupt, limit, parse, unsupported

F32 = np.float32


def zstd_exact(data, size, where, kind=corrupt):
    """Decompresses one zstd frame that MUST declare content size `size` and fill `data`.

    kind: the error of a frame that does not declare exactly `size` or does not fill `data`
    (corrupt in 1.0's chunks; a parse error for KDRV's displacement, 2.0 section 8)."""
    try:
        params = zstandard.get_frame_parameters(bytes(data[:18]))
    except zstandard.ZstdError as e:
        raise kind(where, f"zstd frame header: {e}")
    if params.content_size != size or (size == 0 and params.content_size != 0):
        raise kind(where, f"zstd frame declares {params.content_size} bytes, {size} expected")
    try:
        dobj = zstandard.ZstdDecompressor().decompressobj()
        out = dobj.decompress(bytes(data))
        if not dobj.eof or dobj.unused_data:
            raise kind(where, "zstd frame does not occupy its field exactly")
    except zstandard.ZstdError as e:
        raise corrupt(where, f"zstd: {e}")
    if len(out) != size:
        raise corrupt(where, f"zstd frame decoded to {len(out)} bytes, {size} declared")
    return out


def check_texture(payload, where):
    if len(payload) < 16:
        raise parse(where, "TEXR payload shorter than 16 bytes")
    fmt, w, h, reserved = struct.unpack_from("<4I", payload)
    if fmt not in (1, 2):
        raise unsupported(where, f"unknown texture format {fmt}")
    if not (1 <= w <= MAX_TEXTURE_SIDE and 1 <= h <= MAX_TEXTURE_SIDE):
        raise limit(where, f"texture of {w} x {h} pixels")
    sig = bytes(payload[16:24]) if fmt == 1 else bytes(payload[16:19])
    if sig != (b"\x89PNG\r\n\x1a\n" if fmt == 1 else b"\xff\xd8\xff"):
        raise corrupt(where, "image signature does not match the format")
    return reserved


# --- KFRM --------------------------------------------------------------------------------
def _varint(b, pos, where):
    v = 0
    for k in range(5):
        if pos >= len(b):
            raise parse(where, "Draco header truncated")
        c = b[pos]
        pos += 1
        v |= (c & 0x7F) << (7 * k)
        if not c & 0x80:
            return v, pos
    raise parse(where, "Draco varint too long")


def draco_preparse(b, where, vertex_count, triangle_count):
    """Checks a Draco bitstream's header before Draco sees it (7.1)."""
    if len(b) < 12 or bytes(b[0:5]) != b"DRACO":
        raise parse(where, "not a Draco bitstream (magic)")
    major, minor, geometry, method = b[5], b[6], b[7], b[8]
    flags = struct.unpack_from("<H", b, 9)[0]
    if (major, minor) != (2, 2):
        raise unsupported(where, f"Draco bitstream version {major}.{minor} (2.2 required)")
    if geometry != 1:
        raise unsupported(where, f"Draco geometry type {geometry} (triangle mesh required)")
    if method != 1:
        raise unsupported(where, f"Draco method {method} (Edgebreaker required)")
    if flags != 0:
        raise unsupported(where, f"Draco flags {flags:#x} (no metadata allowed)")
    traversal = b[11]
    if traversal not in (0, 2):
        raise unsupported(where, f"Draco Edgebreaker traversal {traversal}")
    nv, pos = _varint(b, 12, where)
    nf, pos = _varint(b, pos, where)
    if nv > MAX_VERTICES or nv > vertex_count:
        raise limit(where, f"Draco header: {nv} encoded vertices ({vertex_count} declared)")
    if nf != triangle_count:
        raise corrupt(where, f"Draco header: {nf} faces, {triangle_count} declared")


def read_ply(path):
    """Parses draco_decoder's binary little-endian PLY: positions, faces, per-corner UVs."""
    with open(path, "rb") as f:
        data = f.read()
    end = data.find(b"end_header\n")
    if end < 0:
        raise ValueError("no PLY header")
    lines = data[:end].decode("ascii").split("\n")
    if lines[0] != "ply" or lines[1] != "format binary_little_endian 1.0":
        raise ValueError("not a binary little-endian PLY")
    elements = []
    for ln in lines[2:]:
        w = ln.split()
        if not w or w[0] == "comment":
            continue
        if w[0] == "element":
            elements.append((w[1], int(w[2]), []))
        elif w[0] == "property":
            elements[-1][2].append(w[1:])
    types = {"float": "<f4", "float32": "<f4", "int": "<i4", "int32": "<i4", "uint": "<u4",
             "uint32": "<u4", "uchar": "u1", "uint8": "u1", "char": "i1", "short": "<i2",
             "ushort": "<u2", "double": "<f8"}
    pos = end + len(b"end_header\n")
    out = {}
    for name, count, props in elements:
        if all(p[0] != "list" for p in props):
            dt = np.dtype([(p[1], types[p[0]]) for p in props])
            out[name] = np.frombuffer(data, dtype=dt, count=count, offset=pos)
            pos += dt.itemsize * count
            continue
        # lists: only a fixed length of 3 (vertex_indices) or 6 (texcoord) is expected
        cols = {}
        recs = []
        for p in props:
            if p[0] == "list":
                n = data[pos] if count else 0
                recs.append(("n_" + p[3], types[p[1]]))
                k = 3 if p[3] == "vertex_indices" else 6
                recs.append((p[3], types[p[2]], (k,)))
            else:
                recs.append((p[1], types[p[0]]))
        dt = np.dtype(recs)
        arr = np.frombuffer(data, dtype=dt, count=count, offset=pos)
        for p in props:
            if p[0] == "list":
                k = 3 if p[3] == "vertex_indices" else 6
                if count and not (arr["n_" + p[3]] == k).all():
                    raise ValueError(f"PLY list {p[3]} with a length other than {k}")
                cols[p[3]] = arr[p[3]]
        pos += dt.itemsize * count
        out[name] = cols
    if pos != len(data):
        raise ValueError("PLY size does not match its header")
    return out


def decode_draco(bitstream, where, tmpdir):
    src = os.path.join(tmpdir, "k.drc")
    dst = os.path.join(tmpdir, "k.ply")
    with open(src, "wb") as f:
        f.write(bitstream)
    if os.path.exists(dst):
        os.unlink(dst)
    try:
        r = subprocess.run(["draco_decoder", "-i", src, "-o", dst], capture_output=True,
                           timeout=60)
    except (OSError, subprocess.TimeoutExpired) as e:
        raise corrupt(where, f"draco_decoder: {e}")
    if r.returncode != 0 or not os.path.exists(dst):
        raise corrupt(where, "Draco failed to decode the bitstream: "
                      + r.stdout.decode(errors="replace").strip()[-200:])
    try:
        ply = read_ply(dst)
    except (ValueError, KeyError, IndexError) as e:
        raise corrupt(where, f"Draco output: {e}")
    v = ply.get("vertex")
    faces = ply.get("face", {})
    if v is None or "vertex_indices" not in faces:
        raise corrupt(where, "Draco output without vertices or faces")
    pos = np.stack([v["x"], v["y"], v["z"]], axis=1).astype(np.float32)
    tri = np.asarray(faces["vertex_indices"]).astype(np.int64)
    if tri.size and (tri.min() < 0 or tri.max() >= len(pos)):
        raise corrupt(where, "Draco face index out of range")
    uv = None
    if "texcoord" in faces:
        corners = np.asarray(faces["texcoord"], dtype=np.float32).reshape(-1, 2)
        flat = tri.reshape(-1)
        uv = np.zeros((len(pos), 2), dtype=np.float32)
        seen = np.zeros(len(pos), dtype=bool)
        uv[flat] = corners
        seen[flat] = True
        if not seen.all():
            raise corrupt(where, "a Draco point is used by no face: its UV is undefined")
        # every corner of a point carries that point's UV
        if not (uv[flat].view(np.uint32) == corners.view(np.uint32)).all():
            raise corrupt(where, "inconsistent UVs at a Draco point")
    return pos, uv, tri


class Keyframe:
    pass


def parse_keyframe(f, k, tmpdir):
    """Coded keyframe k (a KFRM chunk: f.keyframes[k], the f.coded[k]-th KFRM)."""
    c = f.keyframes[k]
    p = f.payload(c)
    w = f.where(c.payload_offset, b"KFRM") + f": keyframe {k}"
    if len(p) < 16:
        raise parse(w, "payload shorter than 16 bytes")
    n, vcount, tcount, reserved = struct.unpack_from("<4I", p)
    if reserved and not f.newer:
        raise parse(w, "non-zero reserved field")
    if not 1 <= n <= MAX_SUBMESHES:
        raise limit(w, f"{n} submeshes")
    if vcount > MAX_VERTICES:
        raise limit(w, f"{vcount} vertices")
    if 16 + 48 * n > len(p):
        raise parse(w, "submesh table past the payload")
    subs = []
    expect = 16 + 48 * n
    vsum = tsum = 0
    for j in range(n):
        e = 16 + 48 * j
        tex, sv, st, r0 = struct.unpack_from("<4I", p, e)
        diffuse = np.frombuffer(p, dtype="<f4", count=3, offset=e + 16)
        r1, doff, dbytes = struct.unpack_from("<IQQ", p, e + 28)
        ws = w + f": submesh {j}"
        if (r0 or r1) and not f.newer:
            raise parse(ws, "non-zero reserved field")
        if tex != NONE and tex >= len(f.texr):
            raise corrupt(ws, f"texture reference {tex} out of range ({len(f.texr)} textures)")
        if sv < 3 or st < 1:
            raise corrupt(ws, f"{sv} vertices, {st} triangles")
        if not ((diffuse >= 0) & (diffuse <= 1)).all():
            raise corrupt(ws, "diffuse colour outside [0, 1]")
        if doff != expect or dbytes < 1 or dbytes > len(p) - doff:
            raise corrupt(ws, f"bitstream at {doff} ({dbytes} bytes), expected at {expect}")
        expect = doff + dbytes
        vsum += sv
        tsum += st
        subs.append((tex, sv, st, doff, dbytes))
    if expect != len(p):
        raise corrupt(w, "the bitstreams do not end the payload")
    if vsum != vcount or tsum != tcount:
        raise corrupt(w, "submesh counts do not sum to the totals")
    for tex, *_ in subs:
        if tex != NONE:
            t = f.texr[tex]
            reserved = check_texture(f.payload(t), f.where(t.payload_offset, b"TEXR"))
            if reserved and not f.newer:
                raise parse(f.where(t.payload_offset + 12, b"TEXR"), "non-zero reserved field")
    positions, uvs, tris = [], [], []
    base = 0
    for j, (tex, sv, st, doff, dbytes) in enumerate(subs):
        ws = f.where(c.payload_offset + doff, b"KFRM") + f": keyframe {k}: submesh {j}"
        bs = bytes(p[doff:doff + dbytes])
        draco_preparse(bs, ws, sv, st)
        pos, uv, tri = decode_draco(bs, ws, tmpdir)
        if len(pos) != sv or len(tri) != st:
            raise corrupt(ws, f"Draco decoded {len(pos)} points and {len(tri)} faces, "
                          f"the table says {sv} and {st}")
        positions.append(pos)
        uvs.append(uv)
        tris.append(tri + base)
        base += sv
    if any(u is None for u in uvs) and not all(u is None for u in uvs):
        raise corrupt(w, "texture coordinates in some submeshes only")
    kf = Keyframe()
    kf.positions = np.concatenate(positions).astype(np.float32)
    kf.uvs = None if uvs[0] is None else np.concatenate(uvs).astype(np.float32)
    kf.triangles = np.concatenate(tris).astype(np.int64)
    kf.vertex_count = vcount
    return kf


# --- SKIN --------------------------------------------------------------------------------
def parse_skin(f, k, vertex_count):
    """The SKIN of coded keyframe k: the j-th SKIN belongs to the j-th KFRM (2.0 section 2)."""
    c = f.skin[f.coded[k]]
    p = f.payload(c)
    w = f.where(c.payload_offset, b"SKIN") + f": keyframe {k}"
    if len(p) < 16:
        raise parse(w, "payload shorter than 16 bytes")
    bones, v, bits, packed = struct.unpack_from("<4I", p)
    if not 1 <= bones <= MAX_BONES:
        raise limit(w, f"{bones} bones")
    if v != vertex_count:
        raise corrupt(w, f"{v} vertices, the keyframe has {vertex_count}")
    if bits != 15:
        raise unsupported(w, f"weight_bits {bits}")
    if len(p) != 16 + 12 * bones + packed:
        raise parse(w, "payload size differs from 16 + 12 B + packed_bytes")
    pivots = np.frombuffer(p, dtype="<f4", count=3 * bones, offset=16).reshape(bones, 3)
    if not np.isfinite(pivots).all():
        raise corrupt(w, "non-finite pivot")
    planes = zstd_exact(p[16 + 12 * bones:], 10 * v, w)
    a = np.frombuffer(planes, dtype=np.uint8).reshape(10, v)
    ids = a[0:4].T.astype(np.int64)
    others = (a[4:7].astype(np.uint32) | (a[7:10].astype(np.uint32) << 8)).T
    if (ids >= bones).any():
        vtx = int(np.flatnonzero((ids >= bones).any(axis=1))[0])
        raise corrupt(w, f"vertex {vtx}: bone id past the bone set ({bones} bones)")
    sums = others.sum(axis=1)
    if (sums > 1 << 15).any():
        vtx = int(np.flatnonzero(sums > 1 << 15)[0])
        raise corrupt(w, f"vertex {vtx}: weights of slots 1-3 sum to {sums[vtx]}, over 32768")
    weights = np.concatenate([((1 << 15) - sums)[:, None], others], axis=1).astype(np.uint32)
    return pivots.astype(np.float32), ids, weights


# --- XFRM --------------------------------------------------------------------------------
def parse_xfrm(f, frame, record, bones):
    """('stored', codes u64[B], translations i32[B,3], step f32) or ('interp', from, to)."""
    b, off = record
    return _transform_record(f, b, f.where(off, b"XFRM") + f": frame {frame}", bones)


def _transform_record(f, b, w, bones):
    """An XFRM record's bytes b (also KDRV's transforms, 2.0 section 3.1); w: the error prefix."""
    if len(b) < 16:
        raise parse(w, "record shorter than 16 bytes")
    kind = b[0]
    if any(b[1:4]) and not f.newer:
        raise parse(w, "non-zero reserved bytes")
    if kind == 1:
        if len(b) != 16:
            raise parse(w, "interpolated record of other than 16 bytes")
        a, z, reserved = struct.unpack_from("<3I", b, 4)
        if reserved and not f.newer:
            raise parse(w, "non-zero reserved field")
        return ("interp", a, z)
    if kind != 0:
        raise parse(w, f"unknown record kind {kind}")
    n, packed = struct.unpack_from("<I", b, 4)[0], struct.unpack_from("<I", b, 12)[0]
    step = np.frombuffer(b, dtype="<f4", count=1, offset=8)[0]
    if n != bones:
        raise corrupt(w, f"{n} bones, the keyframe has {bones}")
    if not (np.isfinite(step) and step > 0):
        raise corrupt(w, f"translation_step {step} not finite and positive")
    if len(b) != 16 + packed:
        raise parse(w, "record size differs from 16 + packed_bytes")
    raw = np.frombuffer(zstd_exact(b[16:], 18 * bones, w), dtype=np.uint8).reshape(bones, 18)
    codes = np.zeros(bones, dtype=np.uint64)
    for i in range(6):
        codes |= raw[:, i].astype(np.uint64) << np.uint64(8 * i)
    if (codes >> np.uint64(47)).any():
        bone = int(np.flatnonzero(codes >> np.uint64(47))[0])
        raise corrupt(w, f"bone {bone}: rotation code with bits above 47 set")
    trans = raw[:, 6:18].copy().view("<i4").reshape(bones, 3)
    return ("stored", codes, trans, F32(step))


# --- RESD --------------------------------------------------------------------------------
def _zigzag_planes(data, n, w):
    planes = np.frombuffer(zstd_exact(data, 2 * n, w), dtype=np.uint8).reshape(2, n)
    z = planes[0].astype(np.int64) | (planes[1].astype(np.int64) << 8)
    values = (z >> 1) ^ -(z & 1)
    if (np.abs(values) > 32767).any():
        raise corrupt(w, "residual value out of [-32767, 32767]")
    return values


def parse_resd(f, frame, record, vertex_count, max_midpoints=0):
    """(kind, step f32, base_frame, values int64[V], subdivision) where subdivision is None or
    (midpoint_step f32, midpoint values int64[M]); M is checked against the keyframe by the
    caller (here only bounded by max_midpoints)."""
    b, off = record
    w = f.where(off, b"RESD") + f": frame {frame}"
    if len(b) < 24:
        raise parse(w, "record shorter than 24 bytes")
    kind = b[0]
    level = b[1]
    if (any(b[2:4]) or any(b[20:24])) and not f.newer:
        raise parse(w, "non-zero reserved field")
    if level > 1:
        raise parse(w, f"subdivision level {level} (0 and 1 are defined)")
    v, base, packed = struct.unpack_from("<I", b, 4)[0], *struct.unpack_from("<II", b, 12)
    step = np.frombuffer(b, dtype="<f4", count=1, offset=8)[0]
    if kind not in (0, 1):
        raise parse(w, f"unknown record kind {kind}")
    if v != vertex_count:
        raise corrupt(w, f"{v} vertices, the keyframe has {vertex_count}")
    if not (np.isfinite(step) and step > 0):
        raise corrupt(w, f"step {step} not finite and positive")
    if kind == 0 and base != NONE:
        raise corrupt(w, "intra record with a base frame")
    if level == 0:
        if len(b) != 24 + packed:
            raise parse(w, "record size differs from 24 + packed_bytes")
        return kind, F32(step), base, _zigzag_planes(b[24:], v, w), None
    q = 24 + packed
    if len(b) < q + 16:
        raise parse(w, "record too short for its midpoint block")
    values = _zigzag_planes(b[24:q], v, w)
    m, mpacked, mres = struct.unpack_from("<I", b, q)[0], *struct.unpack_from("<II", b, q + 8)
    mstep = np.frombuffer(b, dtype="<f4", count=1, offset=q + 4)[0]
    if m > max_midpoints:
        raise corrupt(w, f"{m} midpoints, the keyframe has at most {max_midpoints}")
    if not (np.isfinite(mstep) and mstep > 0):
        raise corrupt(w, f"midpoint step {mstep} not finite and positive")
    if mres and not f.newer:
        raise parse(w, "non-zero reserved field")
    if len(b) != q + 16 + mpacked:
        raise parse(w, "record size differs from its fields")
    return kind, F32(step), base, values, (F32(mstep), _zigzag_planes(b[q + 16:], m, w))


# --- KDRV (t3dv-format-2.md section 3) -----------------------------------------------------
def _kdrv_where(f, k, at=0):
    c = f.keyframes[k]
    return f.where(c.payload_offset + at, b"KDRV") + f": keyframe {k}"


def kdrv_base(f, k):
    """base_keyframe of derived keyframe k (the fixed prefix, 2.0 section 6), checked < k."""
    p = f.payload(f.keyframes[k])
    w = _kdrv_where(f, k)
    if len(p) < 16:
        raise parse(w, "payload shorter than 16 bytes")
    base = struct.unpack_from("<I", p, 0)[0]
    if base >= k:
        raise corrupt(w, f"base_keyframe {base} is not below the keyframe's number")
    return base


class Derivation:
    pass


def parse_kdrv(f, k, vertex_count, bones):
    """The KDRV payload of derived keyframe k whose base has vertex_count V and `bones` B, in the
    order of the checks of 2.0 section 8: a Derivation with base, step (f32), transforms (a
    parse_xfrm 'stored' tuple), pivots f32[B, 3] and differences int64[V, 3] (the zigzag d of
    section 3.2, not range-checked)."""
    p = f.payload(f.keyframes[k])
    base = kdrv_base(f, k)
    w = _kdrv_where(f, k)
    v, t_bytes = struct.unpack_from("<I", p, 4)[0], struct.unpack_from("<I", p, 12)[0]
    step = np.frombuffer(p, dtype="<f4", count=1, offset=8)[0]
    if v != vertex_count:
        raise corrupt(_kdrv_where(f, k, 4), f"vertex_count {v}, the base keyframe {base} has "
                      f"{vertex_count}")
    if not (np.isfinite(step) and step > 0 and step <= 1):
        raise corrupt(_kdrv_where(f, k, 8), f"step {step} not finite, > 0 and <= 1")
    end = 16 + t_bytes + 12 * bones  # Python integers: no overflow
    if end > len(p):
        raise parse(_kdrv_where(f, k, 12), f"transforms_bytes {t_bytes}: the record and {bones} "
                    f"pivots run past the payload of {len(p)} bytes")
    wt = _kdrv_where(f, k, 16) + ": transforms"
    # every check of an XFRM record applies (a kind-1 record of other than 16 bytes is a parse
    # error, as in 1.0 section 7.3); a well-formed interpolated record is corrupt here
    transforms = _transform_record(f, bytes(p[16:16 + t_bytes]), wt, bones)
    if transforms[0] != "stored":
        raise corrupt(wt, "an interpolated record (kind 1): a derived keyframe names no frames")
    pivots = np.frombuffer(bytes(p[16 + t_bytes:end]), dtype="<f4").reshape(bones, 3)
    if not np.isfinite(pivots).all():
        bone = int(np.flatnonzero(~np.isfinite(pivots).all(axis=1))[0])
        raise corrupt(_kdrv_where(f, k, 16 + t_bytes + 12 * bone), f"bone {bone}: non-finite "
                      "pivot")
    planes = zstd_exact(p[end:], 6 * vertex_count, _kdrv_where(f, k, end) + ": displacement",
                        kind=parse)
    a = np.frombuffer(planes, dtype=np.uint8).reshape(6, vertex_count).astype(np.int64)
    z = a[0::2] | (a[1::2] << 8)  # planes x lo, x hi, y lo, y hi, z lo, z hi -> [3, V]
    d = Derivation()
    d.base = base
    d.step = F32(step)
    d.transforms = transforms
    d.pivots = pivots.astype(np.float32)
    d.differences = np.ascontiguousarray(((z >> 1) ^ -(z & 1)).T)
    d.where = w
    return d


# --- skim --------------------------------------------------------------------------------
def parse_skim(f):
    """{level: timeline (list of frames)} from the skim chunk."""
    c = f.skim_chunk
    p = bytes(f.payload(c))
    w0 = c.payload_offset

    def err(kind, pos, what):
        return kind(f.where(w0 + pos, b"skim"), f"skim payload: byte {pos}: {what}")

    if len(p) < 16 or p[0:4] != b"TSKM":
        raise err(parse, 0, "bad magic")
    version, flags, t, s = struct.unpack_from("<HHII", p, 4)
    if version != 1 or flags != 0:
        raise err(unsupported, 4, f"version {version}, flags {flags}")
    if t != f.frame_count:
        raise err(corrupt, 8, f"frame count {t} != the file's {f.frame_count}")
    if s > 8:
        raise err(limit, 12, f"{s} levels")
    pos = 16

    def varint():
        nonlocal pos
        v = 0
        for k in range(5):
            if pos >= len(p):
                raise err(parse, pos, "truncated")
            b = p[pos]
            pos += 1
            v |= (b & 0x7F) << (7 * k)
            if not b & 0x80:
                if v >= 1 << 32:
                    raise err(corrupt, pos, "varint value >= 2^32")
                return v
        raise err(corrupt, pos, "varint longer than 5 bytes")

    def runs():
        k = varint()
        if 2 * k > len(p) - pos:
            raise err(parse, pos, f"{k} runs do not fit")
        frames = []
        end = 0
        for i in range(k):
            g, ln = varint(), varint()
            start = g if i == 0 else end + 1 + g
            end = start + ln + 1
            if end > t:
                raise err(corrupt, pos, "run past the frame count")
            frames.extend(range(start, end))
        return frames

    levels = {}
    last = -1
    total = 0
    for _ in range(s):
        if pos + 4 > len(p):
            raise err(parse, pos, "truncated")
        lvl = struct.unpack_from("<I", p, pos)[0]
        pos += 4
        if lvl <= last:
            raise err(corrupt, pos - 4, "level numbers not increasing")
        last = lvl
        runs()  # stored frames: decoding uses the index's records
        tl = runs()
        total += len(tl)
        if total > 1 << 25:
            raise err(limit, pos, "too many skim frames")
        levels[lvl] = tl
    if pos != len(p):
        raise err(parse, pos, "trailing bytes")
    for lvl in (0, 1, 2, 3):
        if lvl not in levels:
            raise err(corrupt, 16, f"level {lvl} missing")
    if levels[0] != list(range(t)):
        raise err(corrupt, 16, "level 0's timeline is not every frame")
    return levels
