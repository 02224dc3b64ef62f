#!/usr/bin/env python3
"""Runs DECODER IN FRAME [SKIM] (writing canonical frame bytes to stdout) on every valid
conformance vector's check frames and compares their SHA-256 with the manifest.
Usage: check_digests.py VECTORS_DIR DECODER..."""
import hashlib
import json
import os
import subprocess
import sys

vectors, decoder = sys.argv[1], sys.argv[2:]
manifest = json.load(open(os.path.join(vectors, "manifest.json")))
checked = failed = 0
for v in manifest["vectors"]:
    path = os.path.join(vectors, v["file"])
    for frame in v["check_frames"]:
        want = v["frame_sha256"][frame]  # one digest per frame of the (skim) timeline
        args = decoder + [path, str(frame)] + ([str(v["skim"])] if v.get("skim") is not None else [])
        run = subprocess.run(args, capture_output=True)
        got = hashlib.sha256(run.stdout).hexdigest() if run.returncode == 0 else None
        checked += 1
        if got != want:
            failed += 1
            print(f"FAIL {v['name']} frame {frame}: {run.stderr.decode().strip() or got}")
print(f"{checked - failed} of {checked} frame digests match ({' '.join(decoder)})")
sys.exit(1 if failed or checked == 0 else 0)
