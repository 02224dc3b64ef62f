"""The .t3dv framing: preamble, chunks, INDX, TRLR (spec/t3dv-format.md sections 1-6, 8, 9),
for format 1.x and the 2.0 draft (spec/t3dv-format-2.md sections 1, 2, 5 and 7).

Everything section 6.2 lists is checked at open; payload and record checksums are checked when
those bytes are read (and nothing unverified is ever used). A major-1 file is read by
t3dv-format.md alone: KDRV is then an unknown critical chunk and keyframes are the KFRM chunks;
in a major-2 file keyframe k is the k-th KFRM or KDRV chunk (2.0 section 2)."""

import mmap
import struct

import numpy as np
import xxhash

from errors import corrupt, limit, parse, unsupported

SIGNATURE = bytes([0x89, 0x54, 0x33, 0x44, 0x56, 0x0D, 0x0A, 0x1A])
END_MARKER = b"T3DVEND\0"
MAJOR = 1
MAJOR_2 = 2  # the 2.0 draft: derived keyframes (spec/t3dv-format-2.md)
MINOR = 0  # the newest minor this reader knows, in either major
NONE = 0xFFFFFFFF
U64 = (1 << 64) - 1

# Baseline profile (section 9).
MAX_FRAMES = 1 << 20
MAX_VERTICES = 1 << 20
MAX_BONES = 256
MAX_TEXTURE_SIDE = 8192
MAX_CHUNK_BYTES = 1 << 28
MAX_CHUNK_COUNT = 65536
MAX_RECORD_SLOTS = 8
MAX_SUBMESHES = 256
MAX_DERIVATION_DEPTH = 64  # 2.0 section 7: KDRV links from a keyframe back to its coded root

KNOWN = {b"HEAD", b"TEXR", b"KFRM", b"SKIN", b"XFRM", b"RESD", b"dict", b"skim", b"INDX",
         b"TRLR"}
KNOWN_2 = KNOWN | {b"KDRV"}  # KDRV is known in major-2 files only (2.0 section 1)
SLOT_TYPES = {0: b"XFRM", 1: b"RESD"}


def xxh3(data):
    return xxhash.xxh3_64_intdigest(data)


def pad(n):
    return (8 - n % 8) % 8


def type_name(t):
    return t.decode("latin-1") if all(32 <= c < 127 for c in t) else t.hex()


def valid_type(t):
    def letter(c):
        return 65 <= c <= 90 or 97 <= c <= 122
    return letter(t[0]) and all(letter(c) or 48 <= c <= 57 for c in t[1:])


class Chunk:
    def __init__(self, index, ctype, flags, offset, payload_bytes, payload_xxh3, known=KNOWN):
        self.index = index
        self.type = ctype
        self.flags = flags
        self.offset = offset
        self.payload_bytes = payload_bytes
        self.payload_xxh3 = payload_xxh3
        self.known = ctype in known and flags == 0

    @property
    def payload_offset(self):
        return self.offset + 32

    @property
    def end(self):
        return self.offset + 32 + self.payload_bytes + pad(self.payload_bytes)


class File:
    """An opened, framing-checked .t3dv file."""

    def __init__(self, path):
        self.path = path
        with open(path, "rb") as f:
            size = f.seek(0, 2)
            if size == 0:
                raise parse(path, "not a .t3dv file (empty)")
            self.data = mmap.mmap(f.fileno(), 0, access=mmap.ACCESS_READ)
        self.size = size
        self._verified = {}
        self._open()

    # --- helpers -------------------------------------------------------------------------
    def where(self, byte, chunk=None):
        s = f"{self.path}: byte {byte}"
        return s + (f": {type_name(chunk)} chunk" if chunk is not None else "")

    def _header(self, offset):
        """Reads and checks a chunk header (header_xxh3) at offset."""
        if offset % 8 or offset + 32 > self.size:
            raise parse(self.where(offset), "chunk header outside the file")
        h = self.data[offset:offset + 32]
        ctype = bytes(h[0:4])
        flags, payload_bytes, payload_x, header_x = struct.unpack_from("<IQQQ", h, 4)
        if xxh3(h[0:24]) != header_x:
            raise corrupt(self.where(offset), "chunk header checksum mismatch")
        if not valid_type(ctype):
            raise parse(self.where(offset), f"invalid chunk type {ctype.hex()}")
        return ctype, flags, payload_bytes, payload_x

    def _payload_checked(self, offset, payload_bytes, payload_x, ctype):
        p = self.data[offset + 32:offset + 32 + payload_bytes]
        if xxh3(p) != payload_x:
            raise corrupt(self.where(offset, ctype), "payload checksum mismatch")
        return p

    # --- open ----------------------------------------------------------------------------
    def _open(self):
        path, d, size = self.path, self.data, self.size
        if size < 16 or d[0:8] != SIGNATURE:
            raise parse(path, "not a .t3dv file (signature)")
        if struct.unpack_from("<I", d, 12)[0] != (xxh3(d[0:12]) & 0xFFFFFFFF):
            raise corrupt(self.where(12), "preamble checksum mismatch")
        major, minor = struct.unpack_from("<HH", d, 8)
        self.major = MAJOR  # read by t3dv-format.md alone unless the file says major 2
        if major != MAJOR:
            if major != MAJOR_2:
                raise unsupported(self.where(8), f"format version {major}.{minor} (this reader: "
                                  f"{MAJOR}.x and {MAJOR_2}.x)")
            self.major = major
        known_types = KNOWN_2 if self.major == MAJOR_2 else KNOWN
        self.minor = minor
        self.newer = minor > MINOR

        # Trailer (section 8).
        smallest = 16 + 80 + 32 + 16 + 72 + 72
        if size < smallest or (size - 72) % 8:
            raise parse(path, f"file size {size}: no valid trailer (truncated?)")
        toff = size - 72
        ctype, flags, pb, px = self._header(toff)
        if ctype != b"TRLR" or flags != 0 or pb != 40:
            raise parse(self.where(toff), "no valid trailer (truncated?)")
        tp = self._payload_checked(toff, pb, px, ctype)
        index_offset, t_chunk_count, file_bytes, self.file_xxh3 = struct.unpack_from("<QQQQ", tp)
        if bytes(tp[32:40]) != END_MARKER:
            raise parse(self.where(toff + 64, b"TRLR"), "bad end marker")
        if file_bytes != size:
            raise parse(self.where(toff + 48, b"TRLR"), f"file_bytes {file_bytes} != size {size}")
        if not 3 <= t_chunk_count <= MAX_CHUNK_COUNT:
            raise limit(self.where(toff + 40, b"TRLR"), f"chunk_count {t_chunk_count}")

        # HEAD (section 4).
        ctype, flags, pb, px = self._header(16)
        if ctype != b"HEAD":
            raise parse(self.where(16), "chunk 0 is not HEAD")
        if flags != 0:
            raise unsupported(self.where(16, ctype), f"unknown chunk flags {flags:#x}")
        if pb < 48 or pb > 4096 or (not self.newer and pb != 48):
            raise parse(self.where(16, ctype), f"HEAD payload of {pb} bytes")
        if 16 + 32 + pb > toff:
            raise parse(self.where(16, ctype), "HEAD runs past the trailer")
        hp = self._payload_checked(16, pb, px, ctype)
        hflags, profile, self.fps_num, self.fps_den, self.frame_count = struct.unpack_from(
            "<5I", hp)
        if not self.newer:
            if hflags & ~1:
                raise parse(self.where(48, b"HEAD"), f"undefined HEAD flags {hflags:#x}")
            if any(hp[20:48]):
                raise parse(self.where(68, b"HEAD"), "non-zero reserved bytes")
        self.faststart = bool(hflags & 1)
        if profile != 1:
            raise unsupported(self.where(52, b"HEAD"), f"unknown profile {profile}")
        if self.fps_num == 0 or self.fps_den == 0:
            raise parse(self.where(56, b"HEAD"), "zero frame rate")
        if self.frame_count > MAX_FRAMES:
            raise limit(self.where(64, b"HEAD"), f"frame_count {self.frame_count}")
        head_end = 16 + 32 + pb + pad(pb)
        if index_offset % 8 or index_offset < head_end or index_offset >= toff:
            raise parse(self.where(toff + 32, b"TRLR"), f"index_offset {index_offset}")

        # INDX (section 6).
        ctype, flags, pb, px = self._header(index_offset)
        if ctype != b"INDX" or flags != 0:
            raise parse(self.where(index_offset), "no INDX chunk at the trailer's index_offset")
        if pb > MAX_CHUNK_BYTES:
            raise limit(self.where(index_offset, ctype), f"payload of {pb} bytes")
        if index_offset + 32 + pb > toff or pb < 16:
            raise parse(self.where(index_offset, ctype), "INDX runs past the trailer")
        ip = self._payload_checked(index_offset, pb, px, ctype)
        chunk_count, frame_count, slots, reserved = struct.unpack_from("<4I", ip)
        w = self.where(index_offset + 32, b"INDX")
        if chunk_count != t_chunk_count:
            raise corrupt(w, f"chunk_count {chunk_count} != trailer's {t_chunk_count}")
        if frame_count != self.frame_count:
            raise corrupt(w, f"frame_count {frame_count} != HEAD's {self.frame_count}")
        if not 2 <= slots <= MAX_RECORD_SLOTS:
            raise limit(w, f"record_slots {slots}")
        if reserved and not self.newer:
            raise parse(w, "non-zero reserved field")
        expect = 16 + 24 * chunk_count + (16 + 24 * slots) * frame_count  # Python ints: exact
        if expect > U64 or expect != pb:
            raise parse(w, f"payload of {pb} bytes, the counts need {expect}")
        self.record_slots = slots

        # Chunk table (6.2 item 3 and 4).
        table = np.frombuffer(ip, dtype=np.dtype([("type", "S4"), ("flags", "<u4"),
                                                  ("offset", "<u8"), ("bytes", "<u8")]),
                              count=chunk_count, offset=16)
        self.chunks = []
        pos = 16
        for i in range(chunk_count):
            ctype = bytes(ip[16 + 24 * i:20 + 24 * i])
            cflags, coff, cbytes = int(table["flags"][i]), int(table["offset"][i]), int(
                table["bytes"][i])
            we = self.where(index_offset + 32 + 16 + 24 * i, b"INDX") + f": chunk entry {i}"
            if coff < pos:
                raise corrupt(we, f"chunk at {coff} overlaps the previous chunk (ends at {pos})")
            if coff > pos:
                raise corrupt(we, f"gap: chunk at {coff}, previous ends at {pos}")
            if not valid_type(ctype):
                raise parse(we, f"invalid chunk type {ctype.hex()}")
            if cbytes > MAX_CHUNK_BYTES:
                raise limit(we, f"payload of {cbytes} bytes")
            c = Chunk(i, ctype, cflags, coff, cbytes, 0, known_types)
            if c.end > size:
                raise parse(we, "chunk runs past the end of the file")
            if not c.known and 65 <= ctype[0] <= 90:
                raise unsupported(self.where(coff), f"unknown critical chunk {type_name(ctype)}"
                                  f" at byte {coff}" + (f" (flags {cflags:#x})" if cflags else ""))
            htype, hflags, hbytes, hx = self._header(coff)
            if (htype, hflags, hbytes) != (ctype, cflags, cbytes):
                raise corrupt(self.where(coff), "chunk header differs from its INDX entry")
            c.payload_xxh3 = hx
            p0 = coff + 32 + cbytes
            if any(d[p0:p0 + pad(cbytes)]):
                raise parse(self.where(p0, ctype), "non-zero padding")
            self.chunks.append(c)
            pos = c.end
        if pos != size:
            raise parse(self.where(pos), "the chunks do not end at the end of the file")
        ch = self.chunks
        if ch[0].type != b"HEAD" or ch[0].offset != 16 or ch[-1].type != b"TRLR" \
                or ch[-1].offset != toff:
            raise parse(path, "chunk table: first chunk must be HEAD and the last TRLR")
        types = [c.type for c in ch]
        for t, msg in ((b"HEAD", "exactly one HEAD"), (b"TRLR", "exactly one TRLR"),
                       (b"INDX", "exactly one INDX")):
            if types.count(t) != 1:
                raise parse(path, f"chunk table: {msg}")
        self.index_chunk = types.index(b"INDX")
        if ch[self.index_chunk].offset != index_offset:
            raise parse(path, "INDX is not at the trailer's index_offset")
        if self.faststart and self.index_chunk != 1:
            raise parse(path, "faststart file whose INDX is not chunk 1")
        known = [c for c in ch if c.known]
        self.kfrm = [c for c in known if c.type == b"KFRM"]
        self.skin = [c for c in known if c.type == b"SKIN"]
        self.kdrv = [c for c in known if c.type == b"KDRV"]  # empty in a major-1 file
        if self.major == MAJOR_2 and not self.kdrv:
            raise unsupported(self.where(8), f"format version {major}.{minor} without a KDRV "
                              "chunk: not a 2.0 file")
        # keyframe k: the k-th KFRM (or, in a major-2 file, KDRV) chunk in file order; coded[k]
        # is the KFRM ordinal j of a coded keyframe (its SKIN is the j-th), None for a KDRV
        self.keyframes = [c for c in known if c.type in (b"KFRM", b"KDRV")]
        self.coded = []
        j = 0
        for c in self.keyframes:
            self.coded.append(j if c.type == b"KFRM" else None)
            j += c.type == b"KFRM"
        self.texr = [c for c in known if c.type == b"TEXR"]
        for t in (b"dict", b"skim"):
            if sum(1 for c in known if c.type == t) > 1:
                raise parse(path, f"more than one {t.decode()} chunk")
        skims = [c for c in known if c.type == b"skim"]
        self.skim_chunk = skims[0] if skims else None
        if len(self.skin) != len(self.kfrm):
            raise corrupt(path, f"{len(self.skin)} SKIN chunks for {len(self.kfrm)} KFRM chunks")

        # Frame table (6.2 item 5), vectorised: a frame count may reach 2^20.
        rec = [("chunk", "<u4"), ("bytes", "<u4"), ("offset", "<u8"), ("xxh3", "<u8")]
        fdt = np.dtype([("keyframe", "<u4"), ("intra", "<u4"), ("flags", "<u4"),
                        ("reserved", "<u4"), ("rec", rec, (slots,))])
        fbase = 16 + 24 * chunk_count
        fr = np.frombuffer(ip, dtype=fdt, count=frame_count, offset=fbase)
        self.frames = fr
        self.frame_table_offset = index_offset + 32 + fbase
        n = frame_count
        idx = np.arange(n, dtype=np.int64)

        def bad(mask, what):
            if mask.any():
                i = int(np.flatnonzero(mask)[0])
                raise corrupt(self.where(self.frame_table_offset + fdt.itemsize * i, b"INDX")
                              + f": frame {i}", what(i))

        bad(fr["keyframe"] >= len(self.keyframes), lambda i: f"keyframe reference "
            f"{fr['keyframe'][i]} out of range (the file has {len(self.keyframes)} keyframes)")
        if not self.newer:
            bad((fr["flags"] != 0) | (fr["reserved"] != 0),
                lambda i: "undefined frame flags or non-zero reserved field")
        intra = fr["intra"].astype(np.int64)
        has_intra = intra != NONE
        bad(has_intra & (intra > idx), lambda i: f"residual_intra {intra[i]} after the frame")
        safe = np.where(has_intra, intra, 0)
        bad(has_intra & (intra[safe] != safe),
            lambda i: f"residual_intra {intra[i]} is not an intra frame")
        ctypes = np.array([c.type for c in ch], dtype="S4")
        cbytes = np.array([c.payload_bytes for c in ch], dtype=np.uint64)
        for s in range(slots):
            r = fr["rec"][:, s]
            absent = r["chunk"] == NONE
            bad(absent & ((r["bytes"] != 0) | (r["offset"] != 0) | (r["xxh3"] != 0)),
                lambda i, s=s: f"slot {s}: absent record with non-zero fields")
            bad(~absent & (r["chunk"] >= chunk_count),
                lambda i, s=s: f"slot {s}: chunk reference {r['chunk'][i]} out of range")
            ci = np.where(absent, 0, np.minimum(r["chunk"], chunk_count - 1)).astype(np.int64)
            t = ctypes[ci]
            if s in SLOT_TYPES:
                wrong = t != SLOT_TYPES[s]
            else:
                wrong = (t == b"HEAD") | (t == b"INDX") | (t == b"TRLR")
            # a record inside a chunk of a known type only (flags set: unknown, not the slot's)
            unknown_flags = np.array([c.flags != 0 for c in ch])[ci]
            bad(~absent & (wrong | (unknown_flags & (s in SLOT_TYPES))),
                lambda i, s=s: f"slot {s}: record in a chunk of the wrong type")
            limit_bytes = cbytes[ci]
            off = r["offset"]
            over = (off > limit_bytes) | (r["bytes"].astype(np.uint64) > limit_bytes - np.minimum(
                off, limit_bytes))
            bad(~absent & over, lambda i, s=s: f"slot {s}: record (offset {r['offset'][i]}, "
                f"{r['bytes'][i]} bytes) outside its chunk's payload")
        bad(fr["rec"][:, 0]["chunk"] == NONE, lambda i: "no node-transform record (slot 0)")
        bad((fr["rec"][:, 1]["chunk"] != NONE) & ~has_intra,
            lambda i: "residual record without a residual_intra")

    # --- lazy reads ----------------------------------------------------------------------
    def payload(self, c):
        """The payload of chunk c, checked against its payload_xxh3."""
        if c.index not in self._verified:
            self._verified[c.index] = self._payload_checked(c.offset, c.payload_bytes,
                                                            c.payload_xxh3, c.type)
        return self._verified[c.index]

    def record(self, frame, slot):
        """(bytes, file offset) of frame's record in slot, or None; checked against its xxh3."""
        r = self.frames[frame]["rec"][slot]
        if int(r["chunk"]) == NONE:
            return None
        c = self.chunks[int(r["chunk"])]
        start = c.payload_offset + int(r["offset"])
        b = self.data[start:start + int(r["bytes"])]
        if xxh3(b) != int(r["xxh3"]):
            raise corrupt(self.where(start, c.type), f"frame {frame}: record checksum mismatch")
        return b, start
