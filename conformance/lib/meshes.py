"""Hand-built captures for the conformance vectors: two textured components (a UV sphere with a
seam and a subdivided box), each its own material and PNG texture, moving rigidly."""

import math
import os
import struct
import zlib


def png(path, w, h, rgb):
    """Writes an 8-bit RGB PNG; rgb(x, y) -> (r, g, b)."""
    raw = b"".join(b"\0" + bytes(c for x in range(w) for c in rgb(x, y)) for y in range(h))

    def chunk(t, d):
        return struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d))

    data = (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
            + chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b""))
    with open(path, "wb") as f:
        f.write(data)


def sphere(r, seg, rings):
    v, vt, faces = [], [], []
    for j in range(rings + 1):
        th = math.pi * j / rings
        for i in range(seg + 1):  # column seg duplicates column 0: a UV seam
            ph = 2 * math.pi * i / seg
            v.append((r * math.sin(th) * math.cos(ph), r * math.cos(th),
                      r * math.sin(th) * math.sin(ph)))
            vt.append((i / seg, 1 - j / rings))
    # weld the seam's positions so the surface is closed (same position, other UV)
    pos_index = {}
    vid = []
    upos = []
    for p in v:
        key = tuple(round(c, 9) for c in p)
        if key not in pos_index:
            pos_index[key] = len(upos)
            upos.append(p)
        vid.append(pos_index[key])
    for j in range(rings):
        for i in range(seg):
            a = j * (seg + 1) + i
            b, c, d = a + 1, a + seg + 1, a + seg + 2
            for tri in ((a, c, b), (b, c, d)):
                if len({vid[t] for t in tri}) == 3:
                    faces.append([(vid[t], t) for t in tri])
    return upos, vt, faces


def box(s, n):
    """A cube of side s, each face an n x n grid (shared positions along edges)."""
    pos_index, upos, vt, faces = {}, [], [], []

    def vert(p):
        key = tuple(round(c, 9) for c in p)
        if key not in pos_index:
            pos_index[key] = len(upos)
            upos.append(p)
        return pos_index[key]

    axes = [(0, 1, 2, 1), (0, 1, 2, -1), (1, 2, 0, 1), (1, 2, 0, -1), (2, 0, 1, 1), (2, 0, 1, -1)]
    for f, (u, w, nrm, sign) in enumerate(axes):
        ids = {}
        for j in range(n + 1):
            for i in range(n + 1):
                p = [0.0, 0.0, 0.0]
                p[u] = s * (i / n - 0.5)
                p[w] = s * (j / n - 0.5)
                p[nrm] = sign * s / 2
                ids[i, j] = (vert(tuple(p)), len(vt))
                vt.append(((f % 3) / 3 + i / n / 3.2, (f // 3) / 2 + j / n / 2.2))
        for j in range(n):
            for i in range(n):
                a, b, c, d = ids[i, j], ids[i + 1, j], ids[i, j + 1], ids[i + 1, j + 1]
                quad = ((a, b, d), (a, d, c)) if sign > 0 else ((a, d, b), (a, c, d))
                faces.extend([list(t) for t in quad])
    return upos, vt, faces


def write_capture(out, frames, with_box=True, sphere_seg=24):
    """Writes OUT/frame_%05d.obj, capture.mtl and two textures; returns the frame paths."""
    os.makedirs(out, exist_ok=True)
    png(os.path.join(out, "red.png"), 32, 32,
        lambda x, y: (200, 40 + 6 * x, 40) if (x // 4 + y // 4) % 2 else (90, 20, 20))
    png(os.path.join(out, "blue.png"), 32, 32,
        lambda x, y: (30, 60, 120 + 4 * y) if (x // 8 + y // 8) % 2 else (200, 220, 250))
    with open(os.path.join(out, "capture.mtl"), "w") as f:
        f.write("newmtl red\nKd 1 0.8 0.8\nmap_Kd red.png\n\n"
                "newmtl blue\nKd 0.7 0.8 1\nmap_Kd blue.png\n")
    sp = sphere(0.25, sphere_seg, sphere_seg * 2 // 3)
    bx = box(0.3, 10)
    paths = []
    for k in range(frames):
        ang = math.radians(3.0 * k)
        parts = [("red", sp, lambda p: (p[0] - 0.35 + 0.004 * k, p[1] + 1.0, p[2]))]
        if with_box:
            parts.append(("blue", bx, lambda p: (
                math.cos(ang) * p[0] + math.sin(ang) * p[2] + 0.35, p[1] + 1.0,
                -math.sin(ang) * p[0] + math.cos(ang) * p[2])))
        lines = ["# conformance hand-built capture", "mtllib capture.mtl"]
        vbase = tbase = 0
        body = []
        for mat, (upos, vt, faces), xf in parts:
            lines += ["v %.7f %.7f %.7f" % xf(p) for p in upos]
            lines += ["vt %.6f %.6f" % t for t in vt]
            body.append("usemtl " + mat)
            body += ["f " + " ".join(f"{a + 1 + vbase}/{b + 1 + tbase}" for a, b in tri)
                     for tri in faces]
            vbase += len(upos)
            tbase += len(vt)
        path = os.path.join(out, "frame_%05d.obj" % k)
        with open(path, "w") as f:
            f.write("\n".join(lines + body) + "\n")
        paths.append(path)
    return paths
