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
