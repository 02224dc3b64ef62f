"""The must-reject vectors of format 2.0 (spec/t3dv-format-2.md; suite 4, conformance/extend2):
one defect each, one per MUST of 2.0 that a vector can test (its section 8 table and the
MUSTs of sections 1-7), written with every checksum recomputed (payload, record, INDX, trailer),
so that a reader must find the defect itself.

Most start from the smallest 2.0 file (crafted2.small: no_uvs' box as keyframe 0 and keyframe 1
derived from it; frame 0 uses keyframe 1, frame 1 keyframe 0). Each function takes the context
(ctx.small, ctx.box, ctx.chain, ctx.codes: bytes; ctx.tmp) and returns (bytes, frame, expected
error kind, defect)."""

import struct

import numpy as np
import zstandard

import crafted
import crafted2
import derived
from derived import CODE_BOUND, assemble
from t3dvfile import NONE, Chunk, Model

F32 = np.float32


def _kdrv_fields(p):
    """(base, V, step bytes, T, transforms, pivots bytes, packed) of a KDRV payload; B from the
    record."""
    base, V, T = struct.unpack_from("<II", p, 0) + (struct.unpack_from("<I", p, 12)[0],)
    rec = bytes(p[16:16 + T])
    B = struct.unpack_from("<I", rec, 4)[0]
    piv = bytes(p[16 + T:16 + T + 12 * B])
    return base, V, bytes(p[8:12]), T, rec, piv, bytes(p[16 + T + 12 * B:])


def _small_kdrv(ctx, edit, what, kind="corrupt", frame=0):
    """The small file with its KDRV payload replaced by edit(payload bytearray)."""
    m = Model(ctx.small)
    c = m.of_type(b"KDRV")[0]
    p = bytearray(c.payload)
    new = edit(p)
    c.payload = bytearray(p if new is None else new)
    return m.write(), frame, kind, what


def _set(fmt, at, value):
    def edit(p):
        struct.pack_into(fmt, p, at, value)
    return edit


def _record(p, fn):
    """The payload with its transform record replaced by fn(record) (T updated)."""
    base, V, step, T, rec, piv, packed = _kdrv_fields(p)
    new = fn(bytearray(rec))
    return (struct.pack("<II", base, V) + step + struct.pack("<I", len(new)) + bytes(new)
            + piv + packed)


def _record_codes(rec):
    """(codes u64[B], translations i32[B, 3], step) of a stored record."""
    B, step = struct.unpack_from("<If", rec, 4)
    raw = np.frombuffer(zstandard.ZstdDecompressor().decompress(bytes(rec[16:])),
                        np.uint8).reshape(B, 18)
    codes = [int.from_bytes(bytes(r[:6]), "little") for r in raw]
    trans = raw[:, 6:].copy().view("<i4").reshape(B, 3)
    return codes, trans, step


def _planes_of(p):
    return bytearray(zstandard.ZstdDecompressor().decompress(_kdrv_fields(p)[6]))


def _packed(p, packed):
    base, V, step, T, rec, piv, _ = _kdrv_fields(p)
    return bytes(p[:16 + T]) + piv + packed


def payload_short(ctx):
    return _small_kdrv(ctx, lambda p: p[:12], "KDRV: payload of 12 bytes, shorter than its "
                       "16-byte prefix", "parse")


def base_not_below(ctx):
    return _small_kdrv(ctx, _set("<I", 0, 1), "KDRV: keyframe 1's base_keyframe is 1, not "
                       "below its own number")


def base_none(ctx):
    return _small_kdrv(ctx, _set("<I", 0, NONE), "KDRV: keyframe 1's base_keyframe is "
                       "2^32 - 1 (the value 'none' elsewhere)")


def vertex_count(ctx):
    return _small_kdrv(ctx, lambda p: struct.pack_into("<I", p, 4, struct.unpack_from(
        "<I", p, 4)[0] + 1), "KDRV: vertex_count one more than the base's")


def _step(value, what):
    def edit(p):
        p[8:12] = np.float32(value).tobytes()

    def fn(ctx):
        return _small_kdrv(ctx, edit, f"KDRV: step {what}")
    return fn


def transforms_past_payload(ctx):
    return _small_kdrv(ctx, lambda p: struct.pack_into("<I", p, 12, len(p) - 15),
                       "KDRV: transforms_bytes runs 1 byte past the payload", "parse")


def pivots_past_payload(ctx):
    def edit(p):
        base, V, step, T, rec, piv, packed = _kdrv_fields(p)
        return bytes(p[:16 + T]) + piv[:-4]
    return _small_kdrv(ctx, edit, "KDRV: the payload ends 4 bytes before the last pivot "
                       "(16 + T + 12 B > payload_bytes; no displacement)", "parse")


def transforms_bytes_overflow(ctx):
    return _small_kdrv(ctx, _set("<I", 12, 0xFFFFFFFF), "KDRV: transforms_bytes 2^32 - 1 "
                       "(16 + T overflows 32 bits)", "parse")


def bone_count(ctx):
    def edit(p):
        def fn(rec):
            codes, trans, step = _record_codes(rec)
            return crafted.stored(codes + [codes[0]], np.concatenate([trans, trans[:1]]), step)
        return _record(p, fn)
    return _small_kdrv(ctx, edit, "KDRV: its transform record has 5 bones, the base 4")


def interpolated(ctx):
    return _small_kdrv(ctx, lambda p: _record(p, lambda rec: crafted.interpolated(0, 1)),
                       "KDRV: its transform record is interpolated (kind 1, frames 0 and 1)")


def translation_step_nan(ctx):
    return _small_kdrv(ctx, lambda p: _record(p, lambda rec: rec[:8] + np.float32(
        np.nan).tobytes() + rec[12:]), "KDRV: its transform record's translation_step is NaN")


def rotation_code(ctx):
    def fn(rec):
        codes, trans, step = _record_codes(rec)
        codes[1] |= 1 << 47
        return crafted.stored(codes, trans, step)
    return _small_kdrv(ctx, lambda p: _record(p, fn), "KDRV: bone 1's rotation code in its "
                       "transform record has bit 47 set")


def record_size(ctx):
    return _small_kdrv(ctx, lambda p: _record(p, lambda rec: rec + b"\0"),
                       "KDRV: its transform record is one byte longer than 16 + packed_bytes "
                       "(T counts it)", "parse")


def record_zstd_size(ctx):
    def fn(rec):
        raw = zstandard.ZstdDecompressor().decompress(bytes(rec[16:])) + bytes(18)
        packed = derived._zstd(raw)
        return rec[:12] + struct.pack("<I", len(packed)) + packed
    return _small_kdrv(ctx, lambda p: _record(p, fn), "KDRV: its transform record's zstd "
                       "frame declares 18 B + 18 bytes")


def record_reserved(ctx):
    return _small_kdrv(ctx, lambda p: _record(p, lambda rec: rec[:2] + b"\x01" + rec[3:]),
                       "KDRV: a non-zero reserved byte (byte 2) of its transform record in a "
                       "2.0 file", "parse")


def pivot_nan(ctx):
    def edit(p):
        T = struct.unpack_from("<I", p, 12)[0]
        p[16 + T:20 + T] = np.float32(np.nan).tobytes()
    return _small_kdrv(ctx, edit, "KDRV: bone 0's pivot x is NaN")


def pivot_inf(ctx):
    def edit(p):
        base, V, step, T, rec, piv, packed = _kdrv_fields(p)
        at = 16 + T + len(piv) - 4
        p[at:at + 4] = np.float32(np.inf).tobytes()
    return _small_kdrv(ctx, edit, "KDRV: the last bone's pivot z is +inf")


def zstd_declared(ctx):
    return _small_kdrv(ctx, lambda p: _packed(p, derived._zstd(_planes_of(p) + bytes(6))),
                       "KDRV: the displacement's zstd frame declares 6 V + 6 bytes", "parse")


def zstd_no_size(ctx):
    return _small_kdrv(ctx, lambda p: _packed(p, derived._zstd(_planes_of(p), False)),
                       "KDRV: the displacement's zstd frame does not declare its content size",
                       "parse")


def zstd_trailing(ctx):
    return _small_kdrv(ctx, lambda p: bytes(p) + b"\0", "KDRV: a byte after the "
                       "displacement's zstd frame (counted in payload_bytes)", "parse")


def code_bound(ctx):
    """kdrv_codes' keyframe 1 with the first x code that reached +2^24 made 2^24 + 1."""
    m = Model(ctx.codes)
    c = m.of_type(b"KDRV")[0]
    p = bytes(c.payload)
    V = struct.unpack_from("<I", p, 4)[0]
    z = np.frombuffer(bytes(_planes_of(p)), np.uint8).reshape(6, V).astype(np.int64)
    z = z[0::2] | (z[1::2] << 8)
    d = ((z >> 1) ^ -(z & 1)).T.copy()
    codes = [[0, 0, 0] for _ in range(V)]
    hit = None
    for v in range(V):
        for ax in range(3):
            codes[v][ax] = derived.predict(codes, ctx.codes_lower[v], ax) + int(d[v, ax])
        if hit is None and codes[v][0] == CODE_BOUND and d[v, 0] < 32767:
            hit = v
            d[v, 0] += 1
            codes[v][0] += 1
    assert hit is not None, "kdrv_codes reaches no +2^24 code"
    c.payload = bytearray(_packed(p, derived._zstd(derived.displacement_planes(d))))
    return m.write(), 0, "corrupt", f"KDRV: vertex {hit}'s x code is 2^24 + 1 (its " \
        "prediction plus a difference one larger than kdrv_codes')"


def depth_65(ctx):
    data, _ = crafted2.depth64(ctx.box, ctx.tmp, links=65)
    return data, 0, "limit", "a chain of 65 KDRV links (keyframe 65 back to its coded root 0), " \
        "one more than max_derivation_depth"


def in_major1(ctx):
    m = Model(ctx.small)
    m.major = 1
    return m.write(), 0, "unsupported", "a KDRV chunk in a file that says version 1.0 (an " \
        "unknown critical chunk there)"


def major3(ctx):
    m = Model(ctx.small)
    m.major = 3
    return m.write(), 0, "unsupported", "version_major 3 (neither 1 nor 2) in a file with a KDRV " \
        "chunk"


def major2_without_kdrv(ctx):
    m = Model(ctx.small)
    m.chunks.remove(m.of_type(b"KDRV")[0])
    for fr in m.frames:
        fr.keyframe = 0
    return m.write(), 0, "unsupported", "a file that says version 2.0 and holds no KDRV chunk " \
        "(its frames use keyframe 0)"


def skin_per_keyframe(ctx):
    m = Model(ctx.small)
    sk = m.of_type(b"SKIN")[0]
    kd = m.of_type(b"KDRV")[0]
    m.chunks.insert(m.chunks.index(kd) + 1, Chunk(b"SKIN", 0, bytes(sk.payload)))
    return m.write(), 0, "corrupt", "two SKIN chunks for one KFRM (a copy of SKIN 0 after the " \
        "KDRV, as if one SKIN per keyframe)"


def kdrv_flags(ctx):
    m = Model(ctx.small)
    m.of_type(b"KDRV")[0].flags = 1
    return m.write(), 0, "unsupported", "KDRV chunk flags 1 (a flag bit the reader does not " \
        "know: a critical chunk of unknown type)"


def keyframe_out_of_range(ctx):
    m = Model(ctx.small)
    m.frames[0].keyframe = 2
    return m.write(), 0, "corrupt", "frame 0's keyframe reference 2 equals the number of KFRM " \
        "and KDRV chunks"


def _small_vertex_count(ctx):
    """V of kdrv_small's keyframes (its KDRV's vertex_count, the box's)."""
    return struct.unpack_from("<I", Model(ctx.small).of_type(b"KDRV")[0].payload, 4)[0]


def _small_with(ctx, frames):
    """The small file's chunks with other frames: per frame (keyframe, XFRM record, RESD record
    or None, residual_intra)."""
    m = Model(ctx.small)
    order = [(c.type.decode(), bytes(c.payload)) for c in m.chunks
             if c.type in (b"KFRM", b"SKIN", b"KDRV")]
    return assemble(ctx.box, order, frames)


def xfrm_bone_count(ctx):
    rng = np.random.default_rng(2101)
    frames = [(1, derived.moderate_record(rng, 5), None, NONE),
              (0, derived.moderate_record(rng, 4), None, NONE)]
    return _small_with(ctx, frames), 0, "corrupt", "XFRM: frame 0 (derived keyframe 1, 4 " \
        "bones) has a stored record of 5 bones"


def resd_vertex_count(ctx):
    rng = np.random.default_rng(2102)
    V = _small_vertex_count(ctx)
    rec = crafted.residual(0, rng.integers(-500, 501, size=V + 1), 3.0e-5)
    frames = [(1, derived.moderate_record(rng, 4), rec, 0),
              (0, derived.moderate_record(rng, 4), None, NONE)]
    return _small_with(ctx, frames), 0, "corrupt", "RESD: frame 0 (derived keyframe 1) has an " \
        "intra record of V + 1 values"


def resd_midpoints_base(ctx):
    """kdrv_chain's frame 0 (keyframe 3, derived: its seams partly opened) with a midpoint block
    of the root's number of weld edges instead of its own."""
    m = Model(ctx.chain)
    kf = derived.decoded_keyframes(ctx.chain, [0, 3], ctx.tmp)
    root_edges, own = kf[0][1], kf[3][1]
    assert root_edges != own
    rec = m.record_bytes(0, 1)
    packed = struct.unpack_from("<I", rec, 16)[0]
    assert rec[1] == 1 and len(rec) > 24 + packed
    mp = crafted._planes(np.random.default_rng(2103).integers(-900, 901, size=root_edges))
    m.replace_record(0, 1, rec[:24 + packed] + struct.pack("<IfII", root_edges, F32(4.0e-5),
                                                           len(mp), 0) + mp)
    return m.write(), 0, "corrupt", f"RESD: frame 0 (derived keyframe 3, {own} weld edges) " \
        f"has {root_edges} midpoints, the weld edges of its coded root (weld classes taken " \
        "from the base instead of R_k)"


def anchor_base_keyframe(ctx):
    rng = np.random.default_rng(2104)
    frames = [(1, derived.moderate_record(rng, 4), None, NONE),
              (1, crafted.interpolated(0, 2), None, NONE),
              (0, derived.moderate_record(rng, 4), None, NONE)]
    return _small_with(ctx, frames), 1, "corrupt", "XFRM: frame 1 (derived keyframe 1) " \
        "interpolated between frames 0 (keyframe 1) and 2 (keyframe 0, its base)"


def resd_base_base_keyframe(ctx):
    rng = np.random.default_rng(2105)
    V = _small_vertex_count(ctx)
    intra = crafted.residual(0, rng.integers(-500, 501, size=V), 3.0e-5)
    pred = crafted.residual(1, rng.integers(-100, 101, size=V), 3.0e-5, 0)
    frames = [(0, derived.moderate_record(rng, 4), intra, 0),
              (1, derived.moderate_record(rng, 4), pred, 0)]
    return _small_with(ctx, frames), 1, "corrupt", "RESD: frame 1 (derived keyframe 1) " \
        "predicted on frame 0, which uses keyframe 0 (its base: the same vertex count)"


REJECTS_4 = [
    ("r83_kdrv_payload_short", payload_short, "kdrv_small"),
    ("r84_kdrv_base_not_below", base_not_below, "kdrv_small"),
    ("r85_kdrv_base_none", base_none, "kdrv_small"),
    ("r86_kdrv_vertex_count", vertex_count, "kdrv_small"),
    ("r87_kdrv_step_zero", _step(0.0, "0"), "kdrv_small"),
    ("r88_kdrv_step_negative", _step(-6.7e-4, "-6.7e-4 (negative)"), "kdrv_small"),
    ("r89_kdrv_step_above_one", _step(np.nextafter(F32(1), F32(2)), "1 + 2^-23 (above 1.0)"),
     "kdrv_small"),
    ("r90_kdrv_step_nan", _step(np.nan, "NaN"), "kdrv_small"),
    ("r91_kdrv_step_inf", _step(np.inf, "+inf"), "kdrv_small"),
    ("r92_kdrv_transforms_past_payload", transforms_past_payload, "kdrv_small"),
    ("r93_kdrv_pivots_past_payload", pivots_past_payload, "kdrv_small"),
    ("r94_kdrv_transforms_bytes_overflow", transforms_bytes_overflow, "kdrv_small"),
    ("r95_kdrv_bone_count", bone_count, "kdrv_small"),
    ("r96_kdrv_interpolated_record", interpolated, "kdrv_small"),
    ("r97_kdrv_translation_step_nan", translation_step_nan, "kdrv_small"),
    ("r98_kdrv_rotation_code", rotation_code, "kdrv_small"),
    ("r99_kdrv_record_size", record_size, "kdrv_small"),
    ("r100_kdrv_record_zstd_size", record_zstd_size, "kdrv_small"),
    ("r101_kdrv_record_reserved", record_reserved, "kdrv_small"),
    ("r102_kdrv_pivot_nan", pivot_nan, "kdrv_small"),
    ("r103_kdrv_pivot_inf", pivot_inf, "kdrv_small"),
    ("r104_kdrv_zstd_declared_size", zstd_declared, "kdrv_small"),
    ("r105_kdrv_zstd_no_size", zstd_no_size, "kdrv_small"),
    ("r106_kdrv_zstd_trailing", zstd_trailing, "kdrv_small"),
    ("r107_kdrv_code_bound", code_bound, "kdrv_codes"),
    ("r108_kdrv_depth_65", depth_65, "kdrv_depth64"),
    ("r109_kdrv_in_major1", in_major1, "kdrv_small"),
    ("r110_major2_without_kdrv", major2_without_kdrv, "kdrv_small"),
    ("r111_skin_per_keyframe", skin_per_keyframe, "kdrv_small"),
    ("r112_kdrv_flags", kdrv_flags, "kdrv_small"),
    ("r113_keyframe_out_of_range", keyframe_out_of_range, "kdrv_small"),
    ("r114_xfrm_bone_count_derived", xfrm_bone_count, "kdrv_small"),
    ("r115_resd_vertex_count_derived", resd_vertex_count, "kdrv_small"),
    ("r116_resd_midpoints_base_weld", resd_midpoints_base, "kdrv_chain"),
    ("r117_xfrm_anchor_base_keyframe", anchor_base_keyframe, "kdrv_small"),
    ("r118_resd_base_base_keyframe", resd_base_base_keyframe, "kdrv_small"),
    ("r119_major3", major3, "kdrv_small"),
]
