"""Valid vectors t3dv cannot write, derived from encoded ones by the rewriter."""

import struct

import t3dvfile
from t3dvfile import Frame, Model


def with_ancillary(data):
    """An unknown ancillary chunk after HEAD (shifts every chunk index), one with an unknown
    flag bit before the trailer (an ancillary chunk with unknown flags is skipped too), and the
    maximum of 8 record slots, slot 2 of every frame referencing bytes of the unknown chunk."""
    m = Model(data)
    anc = t3dvfile.Chunk(b"zaNc", 0, b"an ancillary chunk no reader knows")
    m.chunks.insert(1, anc)
    # the maximum record slots: slots 2..7 of a future minor, slot 2 pointing into the chunk
    m.slots = 8
    for fr in m.frames:
        fr.records = fr.records[:2] + [[anc, 3, 9]] + [None] * 5
    m.chunks.insert(len(m.chunks) - 1, t3dvfile.Chunk(b"zflg", 0x1, b"unknown flags: skip"))
    return m.write()


def newer_minor(data):
    """version_minor 1 (newer than the reader's 0) with a longer HEAD (56 bytes), non-zero HEAD
    reserved bytes and non-zero reserved fields in every KFRM, TEXR, XFRM and RESD payload: a
    reader ignores what it does not know."""
    m = Model(data)
    m.minor = 1
    for c in m.of_type(b"KFRM") + m.of_type(b"TEXR"):
        c.payload[12:16] = b"fut1"  # the prefix's reserved u32 (both layouts)
    for i, fr in enumerate(m.frames):
        m.patch_record(i, 0, 1, b"\x5a")  # XFRM byte 1 (reserved)
        if fr.records[1] is not None:
            m.patch_record(i, 1, 2, b"\x5a\x5a")  # RESD bytes 2-3 (reserved)
            m.patch_record(i, 1, 20, b"fut2")  # RESD's reserved u32
    h = m.head()
    h.payload[40:48] = b"future\0\0"
    h.payload += struct.pack("<Q", 0x0123456789ABCDEF)
    return m.write()


def at_limits(data, frames=1 << 20, slots=2):
    """The profile's limits: max_frames frames (entry j repeats entry j mod F of the source: its
    records coincide, which 6.3 allows) and max_record_slots slots. The source must store every
    frame's transforms (no interpolated records) and the dict/skim chunks are dropped (their
    frame counts would differ)."""
    m = Model(data)
    src = m.frames
    m.chunks = [c for c in m.chunks if c.type not in (b"dict", b"skim")]
    for i in range(len(src)):
        assert m.record_bytes(i, 0)[0] == 0, "source with an interpolated record"
        assert src[i].records[1] is None, "source with residuals"
    struct.pack_into("<I", m.head().payload, 16, frames)
    m.slots = slots
    m.frames = [src[j % len(src)] for j in range(frames)]
    return m.write()
