"""The must-reject vectors: one defect each, written with every checksum that covers the defective
bytes recomputed (so a reader must find the defect itself, not a checksum mismatch), except where
the defect IS the checksum or the framing."""

import struct

import numpy as np
import zstandard

import t3dvfile
from t3dvfile import NONE, Model


def _zstd(data):
    return zstandard.ZstdCompressor(level=19, write_content_size=True).compress(bytes(data))


def _unzstd(data):
    return zstandard.ZstdDecompressor().decompress(bytes(data))


def _skin_planes(c):
    bones, v, bits, packed = struct.unpack_from("<4I", c.payload)
    head = bytes(c.payload[:16 + 12 * bones])
    planes = bytearray(_unzstd(c.payload[16 + 12 * bones:]))
    return bones, v, head, planes


def _set_skin(c, head, planes, declared=None):
    packed = _zstd(planes)
    if declared is not None:
        packed = _zstd(declared)
    c.payload = bytearray(head[:12] + struct.pack("<I", len(packed)) + head[16:] + packed)


def _first_stored(m, min_frame=0):
    for i, fr in enumerate(m.frames):
        if i >= min_frame and m.record_bytes(i, 0)[0] == 0:
            return i
    raise RuntimeError("no stored transform record")


def _resd(m, kind):
    for i, fr in enumerate(m.frames):
        if fr.records[1] is not None and m.record_bytes(i, 1)[0] == kind:
            return i
    return None


def truncated(data):
    cut = (len(data) * 3 // 5) // 8 * 8 + 3
    return data[:cut], 0, "parse", "file cut at 60 %: no valid trailer"


def payload_checksum(data):
    m = Model(data)
    k = m.frames[0].keyframe
    off = t3dvfile.chunk_offset(data, b"KFRM", k) + 32 + 200
    b = bytearray(data)
    b[off] ^= 0x10
    return t3dvfile.refinish(b), 0, "corrupt", "one bit flipped in keyframe 0's KFRM payload"


def unknown_critical(data):
    m = Model(data)
    m.chunks.insert(1, t3dvfile.Chunk(b"QQQQ", 0, b"critical data a reader cannot know"))
    return m.write(), 0, "unsupported", "an unknown critical chunk QQQQ after HEAD"


def keyframe_out_of_range(data):
    m = Model(data)
    m.frames[1].keyframe = len(m.of_type(b"KFRM"))
    return m.write(), 1, "corrupt", "frame 1's keyframe reference equals the keyframe count"


def record_offset_overflow(data):
    m = Model(data)

    def hook(ip, offsets):
        slot0 = 16 + 24 * len(m.chunks) + 16  # frame 0's record reference in slot 0
        struct.pack_into("<Q", ip, slot0 + 8, (1 << 64) - 8)  # offset + bytes wraps past 2^64

    return m.write(indx_hook=hook), 0, "corrupt", \
        "frame 0's transform record at payload offset 2^64 - 8 (offset + bytes overflows)"


def submesh_count(data):
    m = Model(data)
    c = m.of_type(b"KFRM")[m.frames[0].keyframe]
    struct.pack_into("<I", c.payload, 0, 0xFFFFFFFF)
    return m.write(), 0, "limit", "keyframe 0's submesh_count is 2^32 - 1 (the table would " \
        "need 206 GB)"


def skin_bone_past_set(data):
    m = Model(data)
    c = m.of_type(b"SKIN")[m.frames[0].keyframe]
    bones, v, head, planes = _skin_planes(c)
    w = np.frombuffer(bytes(planes), np.uint8).reshape(10, v)
    others = w[4:7].astype(np.int32) | (w[7:10].astype(np.int32) << 8)
    weights = np.concatenate([(1 << 15) - others.sum(axis=0, keepdims=True), others])
    zero = np.argwhere(weights == 0)  # prefer an unused slot: its id must still be valid
    slot, vtx = (int(zero[0][0]), int(zero[0][1])) if len(zero) else (0, 0)
    planes[slot * v + vtx] = bones
    _set_skin(c, head, planes)
    return m.write(), 0, "corrupt", f"SKIN: vertex {vtx} slot {slot} (weight " \
        f"{int(weights[slot, vtx])}) names bone {bones} of {bones}"


def skin_weight_sum(data):
    m = Model(data)
    c = m.of_type(b"SKIN")[m.frames[0].keyframe]
    bones, v, head, planes = _skin_planes(c)
    planes[4 * v + 5] = 0x01  # slot 1 of vertex 5: 2^15 + 1 on its own
    planes[7 * v + 5] = 0x80
    _set_skin(c, head, planes)
    return m.write(), 0, "corrupt", "SKIN: vertex 5's stored weights (slots 1-3) sum over 2^15"


def skin_zstd_size(data):
    m = Model(data)
    c = m.of_type(b"SKIN")[m.frames[0].keyframe]
    bones, v, head, planes = _skin_planes(c)
    _set_skin(c, head, planes, declared=bytes(planes) + bytes(10))
    return m.write(), 0, "corrupt", "SKIN: the zstd frame declares 10 V + 10 bytes"


def xfrm_nan_step(data):
    m = Model(data)
    i = _first_stored(m)
    rec = bytearray(m.record_bytes(i, 0))
    rec[8:12] = struct.pack("<I", 0x7FC00000)
    m.replace_record(i, 0, bytes(rec))
    return m.write(), i, "corrupt", f"XFRM: frame {i}'s translation_step is NaN"


def xfrm_rotation_code(data):
    m = Model(data)
    i = _first_stored(m)
    rec = m.record_bytes(i, 0)
    raw = bytearray(_unzstd(rec[16:]))
    raw[5] |= 0x80  # bit 47 of bone 0's 48-bit code
    packed = _zstd(raw)
    new = rec[:12] + struct.pack("<I", len(packed)) + packed
    m.replace_record(i, 0, new)
    return m.write(), i, "corrupt", f"XFRM: frame {i}, bone 0: rotation code with bit 47 set"


def xfrm_interp_anchor(data):
    m = Model(data)
    i = 1
    new = struct.pack("<B3xIII", 1, i, i + 1, 0)
    m.replace_record(i, 0, new)
    return m.write(), i, "corrupt", f"XFRM: frame {i} interpolated from frame {i} (from < i fails)"


def resd_value_range(data):
    m = Model(data)
    i = _resd(m, 0)
    rec = m.record_bytes(i, 1)
    v = struct.unpack_from("<I", rec, 4)[0]
    planes = bytearray(_unzstd(rec[24:]))
    planes[3], planes[v + 3] = 0xFF, 0xFF  # z = 65535: value -32768
    packed = _zstd(planes)
    new = rec[:16] + struct.pack("<I", len(packed)) + rec[20:24] + packed
    m.replace_record(i, 1, new)
    return m.write(), i, "corrupt", f"RESD: frame {i} (intra), vertex 3's value is -32768"


def resd_base_not_preceding(data):
    m = Model(data)
    i = _resd(m, 1)
    rec = bytearray(m.record_bytes(i, 1))
    struct.pack_into("<I", rec, 12, i)
    m.replace_record(i, 1, bytes(rec))
    return m.write(), i, "corrupt", f"RESD: frame {i}'s predicted record names itself as base"


def residual_intra_not_intra(data):
    m = Model(data)
    for i, fr in enumerate(m.frames):
        if fr.records[1] is None:
            continue
        js = [j for j in range(i + 1) if m.frames[j].intra != j]
        if js:
            j = js[-1]
            fr.intra = j
            return m.write(), i, "corrupt", f"INDX: frame {i}'s residual_intra names frame " \
                f"{j}, which is not an intra frame"
    raise RuntimeError("no suitable frame")


def draco_method(data):
    m = Model(data)
    c = m.of_type(b"KFRM")[m.frames[0].keyframe]
    doff = struct.unpack_from("<Q", c.payload, 16 + 32)[0]
    assert bytes(c.payload[doff:doff + 5]) == b"DRACO"
    c.payload[doff + 8] = 0  # encoder method: sequential instead of Edgebreaker
    return m.write(), 0, "unsupported", "KFRM: submesh 0's Draco header says method 0 " \
        "(sequential), not Edgebreaker"


def kfrm_texture_ref(data):
    m = Model(data)
    c = m.of_type(b"KFRM")[m.frames[0].keyframe]
    struct.pack_into("<I", c.payload, 16, len(m.of_type(b"TEXR")))
    return m.write(), 0, "corrupt", "KFRM: submesh 0 references a texture past the TEXR count"


def overlap(data):
    m = Model(data)

    def hook(ip, offsets):
        e = 16 + 24 * 2  # chunk entry 2 starts 8 bytes before chunk 1 ends
        struct.pack_into("<Q", ip, e + 8, offsets[2] - 8)

    return m.write(indx_hook=hook), 0, "corrupt", "INDX: chunk 2 listed 8 bytes before chunk 1 " \
        "ends (overlap)"


def nonzero_padding(data):
    m = Model(data)
    out = bytearray(m.write())
    pos = 16
    while True:
        nb = struct.unpack_from("<Q", out, pos + 8)[0]
        if nb % 8:
            out[pos + 32 + nb] = 0x5A
            break
        pos += 32 + nb + t3dvfile.pad(nb)
    return t3dvfile.refinish(out), 0, "parse", f"a non-zero padding byte after the chunk at " \
        f"byte {pos}"


def newer_major(data):
    m = Model(data)
    m.major = 2
    return m.write(), 0, "unsupported", "version_major 2"


def xfrm_bone_count(data):
    m = Model(data)
    i = _first_stored(m)
    rec = bytearray(m.record_bytes(i, 0))
    struct.pack_into("<I", rec, 4, struct.unpack_from("<I", rec, 4)[0] + 1)
    m.replace_record(i, 0, bytes(rec))
    return m.write(), i, "corrupt", f"XFRM: frame {i}'s bone_count exceeds its keyframe's"


# name -> (function, source vector)
REJECTS = [
    ("r01_truncated", truncated, "paper"),
    ("r02_payload_checksum", payload_checksum, "paper"),
    ("r03_unknown_critical", unknown_critical, "paper"),
    ("r04_keyframe_out_of_range", keyframe_out_of_range, "paper"),
    ("r05_record_offset_overflow", record_offset_overflow, "paper"),
    ("r06_submesh_count_limit", submesh_count, "paper"),
    ("r07_skin_bone_past_set", skin_bone_past_set, "paper"),
    ("r08_skin_weight_sum", skin_weight_sum, "paper"),
    ("r09_skin_zstd_declared_size", skin_zstd_size, "paper"),
    ("r10_xfrm_nan_step", xfrm_nan_step, "paper"),
    ("r11_xfrm_rotation_code", xfrm_rotation_code, "paper"),
    ("r12_xfrm_interp_anchor", xfrm_interp_anchor, "paper"),
    ("r13_xfrm_bone_count", xfrm_bone_count, "paper"),
    ("r14_resd_value_range", resd_value_range, "residual_q5"),
    ("r15_resd_base_not_preceding", resd_base_not_preceding, "residual_q5"),
    ("r16_residual_intra_not_intra", residual_intra_not_intra, "residual_q5"),
    ("r17_draco_header_method", draco_method, "paper"),
    ("r18_kfrm_texture_ref", kfrm_texture_ref, "paper"),
    ("r19_overlapping_chunks", overlap, "paper"),
    ("r20_nonzero_padding", nonzero_padding, "paper"),
    ("r21_newer_major", newer_major, "paper"),
]


# --- suite 2 (conformance/extend): MUSTs that had no must-reject vector ------------------------
def _resd_values(rec):
    v = struct.unpack_from("<I", rec, 4)[0]
    packed = struct.unpack_from("<I", rec, 16)[0]
    planes = np.frombuffer(_unzstd(rec[24:24 + packed]), np.uint8).reshape(2, v)
    z = planes[0].astype(np.int64) | (planes[1].astype(np.int64) << 8)
    return (z >> 1) ^ -(z & 1), packed


def _with_values(rec, values):
    """A plain or subdivided RESD record with its vertex values replaced."""
    _, packed = _resd_values(rec)
    z = np.where(values >= 0, 2 * values, -2 * values - 1).astype(np.uint16)
    new = _zstd(np.concatenate([(z & 0xFF).astype(np.uint8), (z >> 8).astype(np.uint8)]))
    return rec[:16] + struct.pack("<I", len(new)) + rec[20:24] + new + rec[24 + packed:]


def _predicted_on_intra(m):
    """A frame with a predicted record whose base has an intra record."""
    for i, fr in enumerate(m.frames):
        if fr.records[1] is not None and m.record_bytes(i, 1)[0] == 1:
            base = struct.unpack_from("<I", m.record_bytes(i, 1), 12)[0]
            if m.record_bytes(base, 1)[0] == 0:
                return i, base
    raise RuntimeError("no predicted record on an intra one")


def resd_chain_range(data):
    m = Model(data)
    i, j = _predicted_on_intra(m)
    for frame, value in ((j, 30000), (i, 30000)):
        rec = m.record_bytes(frame, 1)
        vals, _ = _resd_values(rec)
        vals = vals.copy()
        vals[0] = value
        m.replace_record(frame, 1, _with_values(rec, vals))
    return m.write(), i, "corrupt", f"RESD: frame {i}'s value at vertex 0 (30000) adds to its " \
        f"base frame {j}'s (30000): the decoded residual 60000 is out of [-32767, 32767]"


def resd_step_mismatch(data):
    m = Model(data)
    i, j = _predicted_on_intra(m)
    rec = bytearray(m.record_bytes(i, 1))
    step = np.frombuffer(bytes(rec[8:12]), "<f4")[0]
    rec[8:12] = np.float32(step * np.float32(2)).tobytes()
    m.replace_record(i, 1, bytes(rec))
    return m.write(), i, "corrupt", f"RESD: frame {i}'s predicted record has twice the step " \
        f"of its base frame {j}"


def _copy_keyframe(m, from_frame):
    """Keyframe 1 becomes a copy of keyframe 0 (KFRM and SKIN), used from `from_frame` on: the
    same vertex and bone counts, so only the keyframe rule itself tells the frames apart."""
    k, sk = m.of_type(b"KFRM")[0], m.of_type(b"SKIN")[0]
    m.chunks.insert(m.chunks.index(k) + 1, t3dvfile.Chunk(b"KFRM", 0, bytes(k.payload)))
    m.chunks.insert(m.chunks.index(sk) + 1, t3dvfile.Chunk(b"SKIN", 0, bytes(sk.payload)))
    for fr in m.frames[from_frame:]:
        fr.keyframe = 1


def resd_base_other_keyframe(data):
    m = Model(data)
    _copy_keyframe(m, 7)
    for i, fr in enumerate(m.frames):
        if fr.records[1] is None or m.record_bytes(i, 1)[0] != 1:
            continue
        base = struct.unpack_from("<I", m.record_bytes(i, 1), 12)[0]
        if m.frames[base].keyframe != fr.keyframe:
            return m.write(), i, "corrupt", f"RESD: frame {i}'s base frame {base} uses " \
                "keyframe 0, the frame keyframe 1 (an identical copy: same vertex count)"
    raise RuntimeError("no suitable frame")


def resd_chain_other_intra(data):
    m = Model(data)
    for i, fr in enumerate(m.frames):
        if fr.records[1] is None or m.record_bytes(i, 1)[0] != 1:
            continue
        others = [x for x in range(i + 1) if m.frames[x].intra == x and x != fr.intra]
        if others:
            j = fr.intra
            fr.intra = others[0]
            return m.write(), i, "corrupt", f"INDX: frame {i}'s residual_intra names intra " \
                f"frame {others[0]}; its chain ends at intra frame {j}"
    raise RuntimeError("no suitable frame")


def xfrm_anchor_other_keyframe(data):
    m = Model(data)
    _copy_keyframe(m, 8)
    for i, fr in enumerate(m.frames):
        rec = m.record_bytes(i, 0)
        if rec[0] == 1:
            a, b = struct.unpack_from("<II", rec, 4)
            if m.frames[a].keyframe != fr.keyframe:
                return m.write(), i, "corrupt", f"XFRM: frame {i} (keyframe 1) interpolated " \
                    f"from frame {a}, which uses keyframe 0 (an identical copy: same bones)"
    raise RuntimeError("no suitable frame")


def xfrm_anchor_interpolated(data):
    m = Model(data)
    for i in range(2, len(m.frames) - 1):
        if m.record_bytes(i - 1, 0)[0] == 1:
            b = next(x for x in range(i + 1, len(m.frames)) if m.record_bytes(x, 0)[0] == 0)
            m.replace_record(i, 0, struct.pack("<B3xIII", 1, i - 1, b, 0))
            return m.write(), i, "corrupt", f"XFRM: frame {i} interpolated from frame " \
                f"{i - 1}, whose own record is interpolated"
    raise RuntimeError("no suitable frame")


def xfrm_anchors_before(data):
    m = Model(data)
    for i in range(2, len(m.frames)):
        if m.record_bytes(i - 1, 0)[0] == 0 and m.record_bytes(i - 2, 0)[0] == 0 and \
                m.frames[i - 1].keyframe == m.frames[i].keyframe == m.frames[i - 2].keyframe:
            m.replace_record(i, 0, struct.pack("<B3xIII", 1, i - 2, i - 1, 0))
            return m.write(), i, "corrupt", f"XFRM: frame {i} interpolated between frames " \
                f"{i - 2} and {i - 1}, both before it (from < i < to fails)"
    raise RuntimeError("no suitable frame")


def resd_midpoint_count(data):
    m = Model(data)
    for i, fr in enumerate(m.frames):
        if fr.records[1] is None or m.record_bytes(i, 1)[1] != 1:
            continue
        rec = m.record_bytes(i, 1)
        q = 24 + struct.unpack_from("<I", rec, 16)[0]
        count, mstep, mpacked, mres = struct.unpack_from("<IfII", rec, q)
        planes = np.frombuffer(_unzstd(rec[q + 16:q + 16 + mpacked]), np.uint8).reshape(2, count)
        new = _zstd(planes[:, :count - 1].reshape(-1))
        m.replace_record(i, 1, rec[:q] + struct.pack("<IfII", count - 1, mstep, len(new), mres)
                         + new)
        return m.write(), i, "corrupt", f"RESD: frame {i}'s midpoint block has {count - 1} " \
            f"values, the keyframe has {count} weld edges"
    raise RuntimeError("no subdivided record")


def kfrm_diffuse_checksum(data):
    m = Model(data)
    k = m.frames[0].keyframe
    off = t3dvfile.chunk_offset(data, b"KFRM", k) + 32 + 16 + 16  # submesh 0's diffuse
    b = bytearray(data)
    b[off + 2] ^= 0x80  # bit 23 of the red component: 1.0 becomes 0.5, still in [0, 1]
    assert 0 <= struct.unpack_from("<f", b, off)[0] <= 1
    return t3dvfile.refinish(b), 0, "corrupt", "one bit flipped in keyframe 0's KFRM payload " \
        "(bit 23 of submesh 0's diffuse red: every field still valid)"


REJECTS_2 = [
    ("r22_resd_chain_range", resd_chain_range, "seam_residual"),
    ("r23_resd_step_mismatch", resd_step_mismatch, "seam_residual"),
    ("r24_resd_base_other_keyframe", resd_base_other_keyframe, "seam_residual"),
    ("r25_resd_chain_other_intra", resd_chain_other_intra, "seam_residual"),
    ("r26_xfrm_anchor_other_keyframe", xfrm_anchor_other_keyframe, "interp_long"),
    ("r27_xfrm_anchor_interpolated", xfrm_anchor_interpolated, "interp_long"),
    ("r28_xfrm_anchors_before", xfrm_anchors_before, "interp_long"),
    ("r29_resd_midpoint_count", resd_midpoint_count, "seam_residual"),
    ("r30_kfrm_payload_checksum", kfrm_diffuse_checksum, "single_mesh"),
]


# --- suite 2: one vector per remaining MUST of t3dv-format.md, from the small single_mesh ----
def _hook_at(m, fn):
    """m.write() with fn(ip, frame_base) altering the INDX payload before its checksums."""
    return m.write(indx_hook=lambda ip, offsets: fn(ip, 16 + 24 * len(m.chunks)))


def _raw(data, fn):
    """Raw bytes altered by fn(bytearray), the trailer recomputed."""
    b = bytearray(data)
    fn(b)
    return t3dvfile.refinish(b)


def _payload(m, ctype, k=0):
    return m.of_type(ctype)[k].payload


def _defect(what, kind, frame=0):
    def wrap(fn):
        def run(data):
            m = Model(data)
            out = fn(m, data)
            return out, frame, kind, what
        run.__doc__ = what
        return run
    return wrap


@_defect("a non-zero reserved byte (XFRM record byte 1) in a version 1.0 file", "parse")
def reserved_nonzero(m, data):
    rec = bytearray(m.record_bytes(0, 0))
    rec[1] = 0x5A
    m.replace_record(0, 0, bytes(rec))
    return m.write()


@_defect("the signature's second byte is 'U' instead of 'T'", "parse")
def bad_signature(m, data):
    return m.write(preamble_hook=lambda p: p.__setitem__(1, 0x55))


@_defect("preamble_check does not match bytes 0-11", "corrupt")
def preamble_check(m, data):
    return _raw(m.write(), lambda b: b.__setitem__(12, b[12] ^ 0x01))


@_defect("a second HEAD chunk before INDX", "parse")
def second_head(m, data):
    m.chunks.insert(len(m.chunks) - 2, t3dvfile.Chunk(b"HEAD", 0, bytes(m.head().payload)))
    return m.write()


@_defect("HEAD flag faststart set, INDX in the standard place (not chunk 1)", "parse")
def faststart_not_chunk1(m, data):
    struct.pack_into("<I", m.head().payload, 0, 1)
    return m.write()


@_defect("two skim chunks", "parse")
def two_skim(m, data):
    sk = m.of_type(b"skim")[0]
    m.chunks.insert(m.chunks.index(sk) + 1, t3dvfile.Chunk(b"skim", 0, bytes(sk.payload)))
    return m.write()


@_defect("KFRM chunk header: header_xxh3 does not match its bytes 0-23", "corrupt")
def header_checksum(m, data):
    out = m.write()
    off = t3dvfile.chunk_offset(out, b"KFRM") + 24
    return _raw(out, lambda b: b.__setitem__(off, b[off] ^ 0x01))


@_defect("an ancillary chunk whose type starts with a digit ('1abc')", "parse")
def invalid_type(m, data):
    m.chunks.insert(1, t3dvfile.Chunk(b"1abc", 0, b"invalid type"))
    return m.write()


@_defect("a 56-byte HEAD payload in a version 1.0 file", "parse")
def head_56(m, data):
    m.head().payload += bytes(8)
    return m.write()


@_defect("HEAD fps_num 0", "parse")
def fps_zero(m, data):
    struct.pack_into("<I", m.head().payload, 8, 0)
    return m.write()


@_defect("HEAD profile 2 (unknown)", "unsupported")
def unknown_profile(m, data):
    struct.pack_into("<I", m.head().payload, 4, 2)
    return m.write()


@_defect("HEAD frame_count 2^20 + 1, above max_frames", "limit")
def frame_count_limit(m, data):
    struct.pack_into("<I", m.head().payload, 16, (1 << 20) + 1)
    return m.write()


@_defect("TEXR format 3 (unknown)", "unsupported")
def texture_format(m, data):
    struct.pack_into("<I", _payload(m, b"TEXR"), 0, 3)
    return m.write()


@_defect("TEXR width 8193, above max_texture_width", "limit")
def texture_width(m, data):
    struct.pack_into("<I", _payload(m, b"TEXR"), 4, 8193)
    return m.write()


@_defect("TEXR format 1 (PNG) with a JPEG signature", "corrupt")
def texture_signature(m, data):
    p = _payload(m, b"TEXR")
    p[16:19] = b"\xff\xd8\xff"
    return m.write()


@_defect("INDX frame_count 2, HEAD's 1", "corrupt")
def indx_frame_count(m, data):
    return _hook_at(m, lambda ip, fb: struct.pack_into("<I", ip, 4, 2))


@_defect("INDX record_slots 9, above max_record_slots", "limit")
def record_slots_limit(m, data):
    return _hook_at(m, lambda ip, fb: struct.pack_into("<I", ip, 8, 9))


@_defect("frame 0's absent slot 1 has a non-zero xxh3", "corrupt")
def absent_record_nonzero(m, data):
    m.frames[0].records[1] = None
    m.frames[0].intra = NONE
    return _hook_at(m, lambda ip, fb: struct.pack_into("<Q", ip, fb + 16 + 24 + 16, 1))


@_defect("INDX: chunk 2 listed 8 bytes after chunk 1 ends (gap)", "corrupt")
def gap(m, data):
    def hook(ip, offsets):
        struct.pack_into("<Q", ip, 16 + 24 * 2 + 8, offsets[2] + 8)
    return m.write(indx_hook=hook)


@_defect("frame 0's residual_intra is 1, after the frame", "corrupt")
def intra_after_frame(m, data):
    m.frames[0].intra = 1
    return m.write()


@_defect("frame 0's slot 0 names chunk index chunk_count", "corrupt")
def record_chunk_range(m, data):
    return _hook_at(m, lambda ip, fb: struct.pack_into("<I", ip, fb + 16, len(m.chunks)))


@_defect("frame 0's slot 0 record xxh3 does not match the record", "corrupt")
def record_checksum(m, data):
    def hook(ip, fb):
        x = struct.unpack_from("<Q", ip, fb + 16 + 16)[0]
        struct.pack_into("<Q", ip, fb + 16 + 16, x ^ 1)
    return _hook_at(m, hook)


@_defect("frame 0's slot 1 (residual) references the XFRM chunk", "corrupt")
def slot_type(m, data):
    m.frames[0].records[1] = list(m.frames[0].records[0])
    return m.write()


@_defect("frame 0's slot 0 absent: no node-transform record", "corrupt")
def no_transform_record(m, data):
    m.frames[0].records[0] = None
    return m.write()


@_defect("KFRM vertex_count one more than the submeshes' sum", "corrupt")
def kfrm_vertex_sum(m, data):
    p = _payload(m, b"KFRM")
    struct.pack_into("<I", p, 4, struct.unpack_from("<I", p, 4)[0] + 1)
    return m.write()


@_defect("KFRM vertex_count 2^20 + 1, above max_vertices_per_keyframe", "limit")
def kfrm_vertex_limit(m, data):
    struct.pack_into("<I", _payload(m, b"KFRM"), 4, (1 << 20) + 1)
    return m.write()


@_defect("KFRM submesh 1's bitstream starts 1 byte after submesh 0's ends", "corrupt")
def kfrm_bitstream_gap(m, data):
    p = _payload(m, b"KFRM")
    e = 16 + 48
    struct.pack_into("<Q", p, e + 32, struct.unpack_from("<Q", p, e + 32)[0] + 1)
    struct.pack_into("<Q", p, e + 40, struct.unpack_from("<Q", p, e + 40)[0] - 1)
    return m.write()


@_defect("KFRM submesh 0 (and the total) declares one triangle more than its Draco header", 
         "corrupt")
def draco_faces(m, data):
    p = _payload(m, b"KFRM")
    struct.pack_into("<I", p, 8, struct.unpack_from("<I", p, 8)[0] + 1)
    struct.pack_into("<I", p, 16 + 8, struct.unpack_from("<I", p, 16 + 8)[0] + 1)
    return m.write()


@_defect("KFRM submesh 0's diffuse red is 1.5, outside [0, 1]", "corrupt")
def diffuse_range(m, data):
    struct.pack_into("<f", _payload(m, b"KFRM"), 16 + 16, 1.5)
    return m.write()


@_defect("no SKIN chunk for the file's one keyframe", "corrupt")
def skin_missing(m, data):
    m.chunks.remove(m.of_type(b"SKIN")[0])
    return m.write()


@_defect("SKIN bone_count 257, above max_bones", "limit")
def skin_bone_limit(m, data):
    struct.pack_into("<I", _payload(m, b"SKIN"), 0, 257)
    return m.write()


@_defect("SKIN vertex_count one more than the keyframe's", "corrupt")
def skin_vertex_count(m, data):
    p = _payload(m, b"SKIN")
    struct.pack_into("<I", p, 4, struct.unpack_from("<I", p, 4)[0] + 1)
    return m.write()


@_defect("SKIN weight_bits 16", "unsupported")
def skin_weight_bits(m, data):
    struct.pack_into("<I", _payload(m, b"SKIN"), 8, 16)
    return m.write()


@_defect("SKIN payload one byte longer than 16 + 12 B + packed_bytes", "parse")
def skin_payload_size(m, data):
    _payload(m, b"SKIN").append(0)
    return m.write()


@_defect("SKIN: a byte after the zstd frame, counted in packed_bytes", "corrupt")
def skin_zstd_trailing(m, data):
    p = _payload(m, b"SKIN")
    p.append(0)
    struct.pack_into("<I", p, 12, struct.unpack_from("<I", p, 12)[0] + 1)
    return m.write()


@_defect("SKIN: bone 0's pivot x is NaN", "corrupt")
def skin_pivot_nan(m, data):
    struct.pack_into("<I", _payload(m, b"SKIN"), 16, 0x7FC00000)
    return m.write()


def _xfrm0(m):
    return bytearray(m.record_bytes(0, 0))


@_defect("XFRM: frame 0's record one byte longer than 16 + packed_bytes", "parse")
def xfrm_record_size(m, data):
    m.replace_record(0, 0, bytes(_xfrm0(m)) + b"\0")
    return m.write()


@_defect("XFRM: frame 0's zstd frame declares 18 B + 18 bytes", "corrupt")
def xfrm_zstd_size(m, data):
    rec = _xfrm0(m)
    raw = _unzstd(rec[16:])
    packed = _zstd(raw + bytes(18))
    m.replace_record(0, 0, bytes(rec[:12]) + struct.pack("<I", len(packed)) + packed)
    return m.write()


@_defect("XFRM: frame 0's record kind 2 (undefined)", "parse")
def xfrm_kind(m, data):
    rec = _xfrm0(m)
    rec[0] = 2
    m.replace_record(0, 0, bytes(rec))
    return m.write()


@_defect("XFRM: frame 0's translation_step is 0", "corrupt")
def xfrm_step_zero(m, data):
    rec = _xfrm0(m)
    rec[8:12] = bytes(4)
    m.replace_record(0, 0, bytes(rec))
    return m.write()


def _resd0(m):
    return bytearray(m.record_bytes(0, 1))


@_defect("RESD: frame 0's vertex_count one more than the keyframe's", "corrupt")
def resd_vertex_count(m, data):
    rec = _resd0(m)
    struct.pack_into("<I", rec, 4, struct.unpack_from("<I", rec, 4)[0] + 1)
    m.replace_record(0, 1, bytes(rec))
    return m.write()


@_defect("RESD: frame 0's step is negative (-step)", "corrupt")
def resd_step_negative(m, data):
    rec = _resd0(m)
    rec[11] |= 0x80
    m.replace_record(0, 1, bytes(rec))
    return m.write()


@_defect("RESD: frame 0's record one byte longer than 24 + packed_bytes", "parse")
def resd_record_size(m, data):
    m.replace_record(0, 1, bytes(_resd0(m)) + b"\0")
    return m.write()


@_defect("RESD: frame 0's subdivision level 2 (undefined)", "parse")
def resd_level(m, data):
    rec = _resd0(m)
    rec[1] = 2
    m.replace_record(0, 1, bytes(rec))
    return m.write()


@_defect("RESD: frame 0's intra record has a base frame (0)", "corrupt")
def resd_intra_base(m, data):
    rec = _resd0(m)
    struct.pack_into("<I", rec, 12, 0)
    m.replace_record(0, 1, bytes(rec))
    return m.write()


@_defect("RESD: frame 0's record kind 2 (undefined)", "parse")
def resd_kind(m, data):
    rec = _resd0(m)
    rec[0] = 2
    m.replace_record(0, 1, bytes(rec))
    return m.write()


@_defect("frame 0 has a residual record and residual_intra none", "corrupt")
def residual_without_intra(m, data):
    m.frames[0].intra = NONE
    return m.write()


@_defect("a TRLR chunk before INDX (TRLR is only the last chunk)", "parse")
def trlr_inside(m, data):
    m.chunks.insert(len(m.chunks) - 2, t3dvfile.Chunk(b"TRLR", 0, bytes(40)))
    return m.write()


@_defect("a second INDX chunk (a copy of the INDX payload) before the real one", "parse")
def second_indx(m, data):
    m.chunks.insert(len(m.chunks) - 2, t3dvfile.Chunk(b"INDX", 0, bytes(m.index_chunk().payload)))
    return m.write()


@_defect("TRLR: end marker 'T3DVEND1'", "parse")
def trailer_marker(m, data):
    out = bytearray(m.write())
    out[-1] = 0x31
    # the trailer's payload checksum and header checksum are recomputed around the bad marker
    p = bytes(out[-40:])
    h = b"TRLR" + struct.pack("<IQQ", 0, 40, t3dvfile.xxh3(p))
    return bytes(out[:-72]) + h + struct.pack("<Q", t3dvfile.xxh3(h)) + p


@_defect("TRLR: file_bytes one less than the file's size", "parse")
def trailer_file_bytes(m, data):
    out = bytearray(m.write())
    p = bytearray(out[-40:])
    struct.pack_into("<Q", p, 16, len(out) - 1)
    h = b"TRLR" + struct.pack("<IQQ", 0, 40, t3dvfile.xxh3(p))
    return bytes(out[:-72]) + h + struct.pack("<Q", t3dvfile.xxh3(h)) + bytes(p)


@_defect("TRLR: index_offset 4 bytes past the INDX header (not a multiple of 8)", "parse")
def trailer_index_offset(m, data):
    out = bytearray(m.write())
    p = bytearray(out[-40:])
    struct.pack_into("<Q", p, 0, struct.unpack_from("<Q", p, 0)[0] + 4)
    h = b"TRLR" + struct.pack("<IQQ", 0, 40, t3dvfile.xxh3(p))
    return bytes(out[:-72]) + h + struct.pack("<Q", t3dvfile.xxh3(h)) + bytes(p)


REJECTS_2 += [
    ("r31_reserved_nonzero", reserved_nonzero, "single_mesh"),
    ("r32_bad_signature", bad_signature, "single_mesh"),
    ("r33_preamble_check", preamble_check, "single_mesh"),
    ("r34_second_head", second_head, "single_mesh"),
    ("r35_faststart_not_chunk1", faststart_not_chunk1, "single_mesh"),
    ("r36_two_skim", two_skim, "single_mesh"),
    ("r37_header_checksum", header_checksum, "single_mesh"),
    ("r38_invalid_type", invalid_type, "single_mesh"),
    ("r39_head_56_bytes", head_56, "single_mesh"),
    ("r40_fps_zero", fps_zero, "single_mesh"),
    ("r41_unknown_profile", unknown_profile, "single_mesh"),
    ("r42_frame_count_limit", frame_count_limit, "single_mesh"),
    ("r43_texture_format", texture_format, "single_mesh"),
    ("r44_texture_width", texture_width, "single_mesh"),
    ("r45_texture_signature", texture_signature, "single_mesh"),
    ("r46_indx_frame_count", indx_frame_count, "single_mesh"),
    ("r47_record_slots_limit", record_slots_limit, "single_mesh"),
    ("r48_absent_record_nonzero", absent_record_nonzero, "single_mesh"),
    ("r49_chunk_gap", gap, "single_mesh"),
    ("r50_intra_after_frame", intra_after_frame, "single_mesh"),
    ("r51_record_chunk_range", record_chunk_range, "single_mesh"),
    ("r52_record_checksum", record_checksum, "single_mesh"),
    ("r53_slot_type", slot_type, "single_mesh"),
    ("r54_no_transform_record", no_transform_record, "single_mesh"),
    ("r55_kfrm_vertex_sum", kfrm_vertex_sum, "single_mesh"),
    ("r56_kfrm_vertex_limit", kfrm_vertex_limit, "single_mesh"),
    ("r57_kfrm_bitstream_gap", kfrm_bitstream_gap, "single_mesh"),
    ("r58_draco_faces", draco_faces, "single_mesh"),
    ("r59_diffuse_range", diffuse_range, "single_mesh"),
    ("r60_skin_missing", skin_missing, "single_mesh"),
    ("r61_skin_bone_limit", skin_bone_limit, "single_mesh"),
    ("r62_skin_vertex_count", skin_vertex_count, "single_mesh"),
    ("r63_skin_weight_bits", skin_weight_bits, "single_mesh"),
    ("r64_skin_payload_size", skin_payload_size, "single_mesh"),
    ("r65_skin_zstd_trailing", skin_zstd_trailing, "single_mesh"),
    ("r66_skin_pivot_nan", skin_pivot_nan, "single_mesh"),
    ("r67_xfrm_record_size", xfrm_record_size, "single_mesh"),
    ("r68_xfrm_zstd_size", xfrm_zstd_size, "single_mesh"),
    ("r69_xfrm_kind", xfrm_kind, "single_mesh"),
    ("r70_xfrm_step_zero", xfrm_step_zero, "single_mesh"),
    ("r71_resd_vertex_count", resd_vertex_count, "single_mesh"),
    ("r72_resd_step_negative", resd_step_negative, "single_mesh"),
    ("r73_resd_record_size", resd_record_size, "single_mesh"),
    ("r74_resd_level", resd_level, "single_mesh"),
    ("r75_resd_intra_base", resd_intra_base, "single_mesh"),
    ("r76_resd_kind", resd_kind, "single_mesh"),
    ("r77_trailer_marker", trailer_marker, "single_mesh"),
    ("r78_trailer_file_bytes", trailer_file_bytes, "single_mesh"),
    ("r79_trailer_index_offset", trailer_index_offset, "single_mesh"),
    ("r80_residual_without_intra", residual_without_intra, "single_mesh"),
    ("r81_trlr_inside", trlr_inside, "single_mesh"),
    ("r82_second_indx", second_indx, "single_mesh"),
]
