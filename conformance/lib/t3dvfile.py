"""A small .t3dv container rewriter for the conformance generator (spec/t3dv-format.md 2-6, 8).

It parses a VALID file into chunks and frame entries, lets the generator change them, and writes
the file again with every offset and checksum recomputed: chunk headers, payloads, the INDX chunk
table and record checksums (recomputed from the bytes the records reference), the preamble check
and the trailer with its file checksum. It trusts its input (files written by `t3dv encode`)."""

import struct

import xxhash

SIGNATURE = bytes([0x89, 0x54, 0x33, 0x44, 0x56, 0x0D, 0x0A, 0x1A])
NONE = 0xFFFFFFFF


def xxh3(b):
    return xxhash.xxh3_64_intdigest(bytes(b))


def pad(n):
    return (8 - n % 8) % 8


class Chunk:
    def __init__(self, ctype, flags, payload):
        self.type = ctype
        self.flags = flags
        self.payload = bytearray(payload)

    def __repr__(self):
        return f"Chunk({self.type!r}, {len(self.payload)} bytes)"


class Frame:
    def __init__(self, keyframe, intra, flags, reserved, records):
        self.keyframe = keyframe
        self.intra = intra
        self.flags = flags
        self.reserved = reserved
        self.records = records  # per slot: None or [chunk, offset, size]


class Model:
    def __init__(self, data):
        self.major, self.minor = struct.unpack_from("<HH", data, 8)
        index_offset = struct.unpack_from("<Q", data, len(data) - 40)[0]
        self.chunks = []
        pos = 16
        by_offset = {}
        while pos < len(data):
            ctype = bytes(data[pos:pos + 4])
            flags, nbytes = struct.unpack_from("<IQ", data, pos + 4)
            c = Chunk(ctype, flags, data[pos + 32:pos + 32 + nbytes])
            by_offset[pos] = c
            self.chunks.append(c)
            pos += 32 + nbytes + pad(nbytes)
        ip = by_offset[index_offset].payload
        n, frames, self.slots, _ = struct.unpack_from("<4I", ip)
        assert n == len(self.chunks)
        self.frames = []
        base = 16 + 24 * n
        size = 16 + 24 * self.slots
        for i in range(frames):
            e = base + size * i
            k, intra, fl, res = struct.unpack_from("<4I", ip, e)
            recs = []
            for s in range(self.slots):
                ci, nb, off, _ = struct.unpack_from("<IIQQ", ip, e + 16 + 24 * s)
                recs.append(None if ci == NONE else [self.chunks[ci], off, nb])
            self.frames.append(Frame(k, intra, fl, res, recs))

    # --- access --------------------------------------------------------------------------
    def of_type(self, t):
        return [c for c in self.chunks if c.type == t]

    def head(self):
        return self.of_type(b"HEAD")[0]

    def index_chunk(self):
        return self.of_type(b"INDX")[0]

    def record_bytes(self, frame, slot):
        c, off, nb = self.frames[frame].records[slot]
        return bytes(c.payload[off:off + nb])

    def replace_record(self, frame, slot, new):
        """Frame's record becomes `new`, appended to its chunk (other frames keep theirs)."""
        rec = self.frames[frame].records[slot]
        c = rec[0]
        rec[1] = len(c.payload)
        rec[2] = len(new)
        c.payload += new

    def patch_record(self, frame, slot, at, new):
        """Overwrites bytes of frame's record in place (same size; shared copies change too)."""
        c, off, nb = self.frames[frame].records[slot]
        assert at + len(new) <= nb
        c.payload[off + at:off + at + len(new)] = new

    # --- writing -------------------------------------------------------------------------
    def write(self, indx_hook=None, preamble_hook=None):
        """The file's bytes. indx_hook(payload, offsets) may alter the INDX payload before its
        checksums are computed (for must-reject vectors)."""
        n = len(self.chunks)
        ic = self.index_chunk()
        indx_size = 16 + 24 * n + (16 + 24 * self.slots) * len(self.frames)
        offsets = []
        pos = 16
        for c in self.chunks:
            offsets.append(pos)
            size = indx_size if c is ic else len(c.payload)
            pos += 32 + size + pad(size)
        index_of = {id(c): i for i, c in enumerate(self.chunks)}
        ip = bytearray(struct.pack("<4I", n, len(self.frames), self.slots, 0))
        for c, off in zip(self.chunks, offsets):
            size = indx_size if c is ic else len(c.payload)
            ip += c.type + struct.pack("<IQQ", c.flags, off, size)
        entries = {}  # a frame entry's bytes, once per Frame object (the limit vector repeats)
        for fr in self.frames:
            if id(fr) in entries:
                continue
            e = struct.pack("<4I", fr.keyframe, fr.intra, fr.flags, fr.reserved)
            for s in range(self.slots):
                r = fr.records[s] if s < len(fr.records) else None
                if r is None:
                    e += struct.pack("<IIQQ", NONE, 0, 0, 0)
                else:
                    c, off, nb = r
                    e += struct.pack("<IIQQ", index_of[id(c)], nb, off,
                                     xxh3(c.payload[off:off + nb]))
            entries[id(fr)] = e
        ip += b"".join(entries[id(fr)] for fr in self.frames)
        assert len(ip) == indx_size
        if indx_hook:
            indx_hook(ip, offsets)
        ic.payload = ip
        pre = bytearray(SIGNATURE + struct.pack("<HH", self.major, self.minor))
        if preamble_hook:
            preamble_hook(pre)
        out = bytearray(pre + struct.pack("<I", xxh3(pre[:12]) & 0xFFFFFFFF))
        trlr = self.chunks[-1]  # the last chunk: the trailer (a must-reject file may hold another)
        for c in self.chunks:
            if c is trlr:
                break
            out += chunk_bytes(c.type, c.flags, c.payload)
        index_offset = offsets[self.chunks.index(ic)]
        return finish(out, index_offset, n)


def chunk_bytes(ctype, flags, payload):
    h = ctype + struct.pack("<IQQ", flags, len(payload), xxh3(payload))
    return h + struct.pack("<Q", xxh3(h)) + bytes(payload) + bytes(pad(len(payload)))


def finish(body, index_offset, chunk_count):
    """Appends the trailer to everything before it."""
    size = len(body) + 72
    p = struct.pack("<QQQQ", index_offset, chunk_count, size, xxh3(body)) + b"T3DVEND\0"
    return bytes(body) + chunk_bytes(b"TRLR", 0, p)


def refinish(data):
    """Recomputes the trailer of raw bytes whose body was altered (same size)."""
    index_offset, chunk_count = struct.unpack_from("<QQ", data, len(data) - 40)
    return finish(data[:len(data) - 72], index_offset, chunk_count)


def chunk_offset(data, ordinal_type, k=0):
    """File offset of the k-th chunk of a type in raw bytes."""
    pos = 16
    seen = 0
    while pos < len(data):
        ctype = bytes(data[pos:pos + 4])
        nbytes = struct.unpack_from("<Q", data, pos + 8)[0]
        if ctype == ordinal_type:
            if seen == k:
                return pos
            seen += 1
        pos += 32 + nbytes + pad(nbytes)
    raise KeyError(ordinal_type)
