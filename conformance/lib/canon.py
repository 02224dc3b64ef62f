"""Canonical bytes of a decoded frame (spec/reconstruction.md section 5) from a decoder's PLY.

The PLY is parsed from its header (any property order, comments, binary little-endian or ASCII),
so decoders may write extra vertex properties or comments: only x y z, the UVs (s t, or u v /
texture_u texture_v) and the triangles enter the hash; vertex normals (nx ny nz), when present,
have a digest of their own (normals_bytes)."""

import hashlib
import struct

import numpy as np

_TYPES = {"char": "i1", "int8": "i1", "uchar": "u1", "uint8": "u1", "short": "<i2",
          "int16": "<i2", "ushort": "<u2", "uint16": "<u2", "int": "<i4", "int32": "<i4",
          "uint": "<u4", "uint32": "<u4", "float": "<f4", "float32": "<f4", "double": "<f8",
          "float64": "<f8"}
_UV_NAMES = (("s", "t"), ("u", "v"), ("texture_u", "texture_v"))


class PlyError(Exception):
    pass


def _header(data):
    end = data.find(b"end_header")
    if not data.startswith(b"ply") or end < 0:
        raise PlyError("not a PLY file")
    nl = data.find(b"\n", end)
    if nl < 0:
        raise PlyError("truncated PLY header")
    lines = data[:end].decode("ascii", "replace").replace("\r", "").split("\n")
    fmt = None
    elements = []
    for ln in lines[1:]:
        w = ln.split()
        if not w or w[0] in ("comment", "obj_info"):
            continue
        if w[0] == "format":
            fmt = w[1]
        elif w[0] == "element":
            elements.append([w[1], int(w[2]), []])
        elif w[0] == "property":
            if not elements:
                raise PlyError("property before any element")
            elements[-1][2].append(w[1:])
    return fmt, elements, nl + 1


def _read_binary(data, pos, elements):
    out = {}
    for name, count, props in elements:
        if all(p[0] != "list" for p in props):
            dt = np.dtype([(p[-1], _TYPES[p[0]]) for p in props])
            if pos + dt.itemsize * count > len(data):
                raise PlyError(f"truncated {name} data")
            out[name] = np.frombuffer(data, dtype=dt, count=count, offset=pos)
            pos += dt.itemsize * count
            continue
        rows = []
        for _ in range(count):
            row = {}
            for p in props:
                if p[0] == "list":
                    cdt, idt = np.dtype(_TYPES[p[1]]), np.dtype(_TYPES[p[2]])
                    n = int(np.frombuffer(data, cdt, 1, pos)[0])
                    pos += cdt.itemsize
                    row[p[3]] = np.frombuffer(data, idt, n, pos)
                    pos += idt.itemsize * n
                else:
                    dt = np.dtype(_TYPES[p[0]])
                    row[p[1]] = np.frombuffer(data, dt, 1, pos)[0]
                    pos += dt.itemsize
            rows.append(row)
        out[name] = rows
    return out, pos


def _faces_fast(data, pos, count, props):
    """The common layout: a single 'uchar uint|int vertex_indices' list of triangles."""
    if len(props) != 1 or props[0][0] != "list" or props[0][1] not in ("uchar", "uint8") \
            or props[0][2] not in ("uint", "int", "uint32", "int32"):
        return None
    dt = np.dtype([("n", "u1"), ("i", _TYPES[props[0][2]], (3,))])
    if pos + dt.itemsize * count > len(data):
        return None
    arr = np.frombuffer(data, dtype=dt, count=count, offset=pos)
    if not (arr["n"] == 3).all():
        return None
    return arr["i"].astype(np.int64), pos + dt.itemsize * count


def parse_ply(data):
    """(positions float32[V,3], uvs float32[V,2] or None, triangles int64[T,3])."""
    return parse_ply_normals(data)[:3]


def parse_ply_normals(data):
    """parse_ply's three arrays and the vertex normals float32[V,3] (nx ny nz) or None."""
    fmt, elements, pos = _header(data)
    names = [e[0] for e in elements]
    if "vertex" not in names or "face" not in names:
        raise PlyError("PLY without vertex or face element")
    if fmt == "binary_little_endian":
        parsed = {}
        for e in elements:
            if e[0] == "face":
                fast = _faces_fast(data, pos, e[1], e[2])
                if fast is not None:
                    parsed["face"], pos = fast
                    continue
            sub, pos = _read_binary(data, pos, [e])
            parsed.update(sub)
    elif fmt == "ascii":
        parsed = _read_ascii(data[pos:], elements)
    else:
        raise PlyError(f"unsupported PLY format {fmt}")
    v = parsed["vertex"]
    vprops = [p[-1] for p in elements[names.index("vertex")][2]]
    for c in ("x", "y", "z"):
        if c not in vprops:
            raise PlyError("vertex without x, y, z")
    pos_arr = np.stack([np.asarray(v["x"], np.float32), np.asarray(v["y"], np.float32),
                        np.asarray(v["z"], np.float32)], axis=1)
    uvs = None
    for a, b in _UV_NAMES:
        if a in vprops and b in vprops:
            uvs = np.stack([np.asarray(v[a], np.float32), np.asarray(v[b], np.float32)], axis=1)
            break
    normals = None
    if all(c in vprops for c in ("nx", "ny", "nz")):
        normals = np.stack([np.asarray(v[c], np.float32) for c in ("nx", "ny", "nz")], axis=1)
    f = parsed["face"]
    if isinstance(f, np.ndarray):
        tris = f
    else:
        key = "vertex_indices" if f and "vertex_indices" in f[0] else "vertex_index"
        if any(len(r[key]) != 3 for r in f):
            raise PlyError("a face that is not a triangle")
        tris = np.array([r[key] for r in f], dtype=np.int64).reshape(-1, 3)
    return pos_arr, uvs, tris, normals


def _read_ascii(body, elements):
    toks = body.split()
    i = 0
    out = {}
    for name, count, props in elements:
        if all(p[0] != "list" for p in props):
            k = len(props)
            vals = np.array(toks[i:i + k * count], dtype=np.float64).reshape(count, k)
            i += k * count
            out[name] = {p[-1]: vals[:, j] for j, p in enumerate(props)}
            continue
        rows = []
        for _ in range(count):
            row = {}
            for p in props:
                if p[0] == "list":
                    n = int(toks[i])
                    row[p[3]] = [int(t) for t in toks[i + 1:i + 1 + n]]
                    i += 1 + n
                else:
                    row[p[1]] = float(toks[i])
                    i += 1
            rows.append(row)
        out[name] = rows
    return out


def canonical_bytes(positions, uvs, tris):
    v, t = len(positions), len(tris)
    parts = [struct.pack("<4I", v, t, 0 if uvs is None else 1, 0),
             np.ascontiguousarray(positions, dtype="<f4").tobytes()]
    if uvs is not None:
        parts.append(np.ascontiguousarray(uvs, dtype="<f4").tobytes())
    if t and (tris.min() < 0 or tris.max() >= v):
        raise PlyError("face index out of range")
    parts.append(np.ascontiguousarray(tris, dtype="<u4").tobytes())
    return b"".join(parts)


def normals_bytes(normals):
    """Canonical bytes of a frame's normals (spec/conformance.md 2.1): V u32, then V x
    (nx, ny, nz) f32, little-endian."""
    return struct.pack("<I", len(normals)) + np.ascontiguousarray(normals, dtype="<f4").tobytes()


def ply_digests(path):
    """(SHA-256 of the canonical bytes, SHA-256 of the canonical normals bytes or None)."""
    with open(path, "rb") as f:
        data = f.read()
    P, uvs, tris, normals = parse_ply_normals(data)
    nd = None if normals is None else hashlib.sha256(normals_bytes(normals)).hexdigest()
    return hashlib.sha256(canonical_bytes(P, uvs, tris)).hexdigest(), nd


def ply_sha256(path):
    with open(path, "rb") as f:
        data = f.read()
    return hashlib.sha256(canonical_bytes(*parse_ply(data))).hexdigest()
