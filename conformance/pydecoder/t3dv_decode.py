#!/usr/bin/python3
"""A minimal .t3dv decoder written from spec/ alone (the conformance suite's second decoder).

usage: t3dv_decode.py IN FRAME OUT.ply [--skim L]

Reads format 1.x files and the 2.0 draft's (spec/t3dv-format-2.md: derived keyframes, KDRV).
Writes frame FRAME of the output timeline (the full timeline, or skim level L's) as a binary
little-endian PLY (vertex x y z [s t] nx ny nz, faces as uchar/uint lists); the normals are
those of reconstruction.md section 4 over the output (section 5 item 5). On any defect it prints the
error, writes nothing and exits 1 (2 for a usage error, 3 for an internal error: a defect that
no check of this decoder caught before Python did)."""

import argparse
import os
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import numpy as np  # noqa: E402

import chunks  # noqa: E402
import recon  # noqa: E402
from container import File  # noqa: E402
from decoder import Decoder  # noqa: E402
from errors import DecodeError  # noqa: E402


def write_ply(path, P, uvs, tris, normals=None):
    v = len(P)
    header = ["ply", "format binary_little_endian 1.0", "comment written by t3dv_decode.py",
              f"element vertex {v}", "property float x", "property float y", "property float z"]
    if uvs is not None:
        header += ["property float s", "property float t"]
    if normals is not None:
        header += ["property float nx", "property float ny", "property float nz"]
    header += [f"element face {len(tris)}", "property list uchar uint vertex_indices",
               "end_header"]
    cols = [P.astype("<f4")] + ([uvs.astype("<f4")] if uvs is not None else []) + \
        ([normals.astype("<f4")] if normals is not None else [])
    verts = np.ascontiguousarray(np.concatenate(cols, axis=1))
    faces = np.zeros(len(tris), dtype=np.dtype([("n", "u1"), ("i", "<u4", (3,))]))
    faces["n"] = 3
    faces["i"] = tris
    tmp = path + ".part"
    with open(tmp, "wb") as out:
        out.write(("\n".join(header) + "\n").encode("ascii"))
        out.write(verts.tobytes())
        out.write(faces.tobytes())
    os.replace(tmp, path)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("input")
    ap.add_argument("frame", type=int)
    ap.add_argument("output")
    ap.add_argument("--skim", type=int, default=None)
    args = ap.parse_args()
    try:
        f = File(args.input)
        if args.skim is None:
            timeline_len = f.frame_count
            source = args.frame
        else:
            if f.skim_chunk is None:
                raise DecodeError("parse", args.input, "no skim chunk: cannot decode --skim")
            levels = chunks.parse_skim(f)
            if args.skim not in levels:
                raise DecodeError("parse", args.input, f"no skim level {args.skim}")
            tl = levels[args.skim]
            timeline_len = len(tl)
            source = tl[args.frame] if 0 <= args.frame < len(tl) else None
        if not 0 <= args.frame < timeline_len:
            print(f"t3dv_decode: frame {args.frame} outside the timeline of {timeline_len} "
                  "frames", file=sys.stderr)
            return 2
        with tempfile.TemporaryDirectory(prefix="t3dvpy") as tmp:
            P, uvs, tris, weld = Decoder(f, tmp).frame(source)
        write_ply(args.output, P, uvs, tris, recon.normals(P, tris, weld))
    except DecodeError as e:
        print(f"t3dv_decode: {e.kind}: {e}", file=sys.stderr)
        return 1
    except Exception as e:  # noqa: BLE001 - a check this decoder lacks: still write nothing
        print(f"t3dv_decode: internal error (a missing check of this decoder): "
              f"{type(e).__name__}: {e}", file=sys.stderr)
        return 3
    return 0


if __name__ == "__main__":
    sys.exit(main())
