#!/usr/bin/env python3
"""Tests the ctypes binding (examples/python/t3dv.py) on the conformance vectors: every check
frame's digest equals the manifest's (skim vectors through skim_timeline), bytes and path inputs
agree, a damaged file raises t3dv.Error with its status, dictionary and textures are readable.
Usage: test_t3dv.py VECTORS_DIR [LIBRARY]   (LIBRARY: libt3dv_decoder.so, else T3DV_LIBRARY)"""
import hashlib
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import numpy as np  # noqa: E402

import t3dv  # noqa: E402

vectors = sys.argv[1]
library = sys.argv[2] if len(sys.argv) > 2 else None
t3dv.load_library(library)
sdk, fmt = t3dv.version()
manifest = json.load(open(os.path.join(vectors, "manifest.json")))
checked = 0
for v in manifest["vectors"]:
    path = os.path.join(vectors, v["file"])
    with t3dv.Decoder(path) as d:
        timeline = (d.skim_timeline(v["skim"]) if v.get("skim") is not None
                    else np.arange(d.frame_count, dtype=np.uint32))
        for k in v["check_frames"]:
            want = v["frame_sha256"][k]  # one digest per frame of the (skim) timeline
            f = d.frame(int(timeline[k]), normals=True)
            got = hashlib.sha256(t3dv.canonical_bytes(f)).hexdigest()
            assert got == want, f"{v['name']} frame {k}: {got} != {want}"
            assert f.positions.dtype == np.float32 and f.positions.shape[1] == 3
            assert f.normals.shape == f.positions.shape
            assert f.submeshes["triangle_count"].sum() == len(f.indices)
            checked += 1
        if d.texture_count:
            tex = d.texture(0)
            assert tex.format in ("png", "jpeg") and len(tex.data) > 0
        if d.has_dictionary:
            classes, labels = d.frame_classes()
            assert len(classes) == d.frame_count

# Bytes input decodes the same frames; a damaged file raises t3dv.Error naming the byte.
paper = os.path.join(vectors, "paper.t3dv")
with open(paper, "rb") as fh:
    data = fh.read()
with t3dv.Decoder(paper) as a, t3dv.Decoder(data) as b:
    for i in range(a.frame_count):
        assert t3dv.canonical_bytes(a.frame(i)) == t3dv.canonical_bytes(b.frame(i))
with t3dv.Decoder(os.path.join(vectors, "reject", "r02_payload_checksum.t3dv")) as d:
    try:
        d.frame(0)
        raise AssertionError("a damaged keyframe decoded")
    except t3dv.Error as e:
        assert e.name == "corrupt data" and "byte" in str(e), (e.name, str(e))
try:
    t3dv.Decoder(os.path.join(vectors, "reject", "r21_newer_major.t3dv"))
    raise AssertionError("a newer major version opened")
except t3dv.Error as e:
    assert e.name == "unsupported", e.name
print(f"python ctypes binding (SDK {sdk}, format {fmt[0]}.{fmt[1]}): {checked} frame digests ok")
