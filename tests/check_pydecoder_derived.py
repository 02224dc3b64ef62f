#!/usr/bin/python3
"""The conformance suite's Python decoder (conformance/pydecoder/, written from spec/ alone)
against `t3dv decode` on a format 2.0 file with derived keyframes (spec/t3dv-format-2.md).

usage: check_pydecoder_derived.py T3DV SCRATCH_DIR [--input FILE.t3dv] [--all]

1. `t3dv synth`: 24 frames, 30000 triangles, seed 2, the script dance / spin / jump;
2. `t3dv encode CAPTURE -o F.t3dv --derive-keyframes -j 2`;
3. fails unless F.t3dv says version_major 2 and holds at least one KDRV chunk;
4. decodes frame 0, the last frame and every frame whose keyframe is derived (a KDRV chunk)
   with both decoders and compares what the conformance runner compares (conformance/run and
   conformance/lib/canon.py): the canonical bytes of spec/reconstruction.md section 5 rebuilt
   from each PLY (positions, UVs, triangles, bit for bit) and the output normals; every
   difference is printed.

--input skips steps 1-2 and checks an existing file; --all compares every frame. The file's
version, chunk table and frame index are read here with struct, not with the decoder under
test. Exit status 0 only when every compared frame is identical; the capture (~50 MB) is then
removed, F.t3dv kept."""

import argparse
import hashlib
import os
import shutil
import struct
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
PYDECODER = os.path.join(ROOT, "conformance", "pydecoder", "t3dv_decode.py")
sys.path.insert(0, os.path.join(ROOT, "conformance", "lib"))

import numpy as np  # noqa: E402

import canon  # noqa: E402

SCRIPT = ["dance 0.8 speed=1.3 blend=0.3", "spin 0.6 blend=0.3", "jump 0.6 speed=1.2 blend=0.3"]
SIGNATURE = bytes([0x89, 0x54, 0x33, 0x44, 0x56, 0x0D, 0x0A, 0x1A])


class Failure(Exception):
    pass


def run(cmd, what):
    t0 = time.monotonic()
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        raise Failure(f"{what} failed (exit {r.returncode}): {' '.join(cmd)}\n"
                      f"{(r.stderr or r.stdout).strip()[-2000:]}")
    return time.monotonic() - t0


def layout(path):
    """(version_major, version_minor, chunk types in file order, each frame's keyframe)."""
    with open(path, "rb") as f:
        data = f.read()
    if len(data) < 16 + 72 or data[:8] != SIGNATURE:
        raise Failure(f"{path}: not a .t3dv file")
    major, minor = struct.unpack_from("<HH", data, 8)
    index_offset = struct.unpack_from("<Q", data, len(data) - 40)[0]
    if data[index_offset:index_offset + 4] != b"INDX":
        raise Failure(f"{path}: no INDX at the trailer's index_offset {index_offset}")
    p = index_offset + 32
    chunk_count, frame_count, slots, _ = struct.unpack_from("<4I", data, p)
    types = [bytes(data[p + 16 + 24 * i:p + 20 + 24 * i]) for i in range(chunk_count)]
    fbase = p + 16 + 24 * chunk_count
    entry = 16 + 24 * slots
    keyframes = [struct.unpack_from("<I", data, fbase + entry * i)[0] for i in range(frame_count)]
    return major, minor, types, keyframes


def describe_difference(name, a, b):
    """One line per difference of two arrays (None: absent), compared bit for bit."""
    if a is None or b is None:
        return [] if a is None and b is None else [
            f"{name}: present in {'t3dv' if a is not None else 'pydecoder'} only"]
    if a.shape != b.shape:
        return [f"{name}: shape {a.shape} (t3dv) vs {b.shape} (pydecoder)"]
    if a.dtype.kind == "f":
        ab, bb = a.view(np.uint32), b.view(np.uint32)
    else:
        ab, bb = a, b
    diff = (ab != bb).reshape(len(a), -1).any(axis=1)
    if not diff.any():
        return []
    rows = np.flatnonzero(diff)
    out = [f"{name}: {len(rows)} of {len(a)} rows differ"]
    for r in rows[:5]:
        extra = ""
        if a.dtype.kind == "f":
            extra = f" (max |diff| {np.max(np.abs(a[r].astype(np.float64) - b[r])):.3g})"
        out.append(f"  row {r}: t3dv {a[r].tolist()} pydecoder {b[r].tolist()}{extra}")
    return out


def compare(path, frame, tmp, tool):
    """(identical, lines, seconds of t3dv, seconds of the pydecoder) for one frame."""
    cc = os.path.join(tmp, f"t3dv_{frame}.ply")
    py = os.path.join(tmp, f"py_{frame}.ply")
    t_cc = run([tool, "decode", path, "--frames", str(frame), "-o", cc, "-q", "-j1", "--normals"],
               f"t3dv decode frame {frame}")
    t_py = run([sys.executable, PYDECODER, path, str(frame), py], f"pydecoder frame {frame}")
    arrays = []
    for ply in (cc, py):
        with open(ply, "rb") as f:
            arrays.append(canon.parse_ply_normals(f.read()))
    lines = []
    for name, a, b in zip(("positions", "uvs", "triangles", "normals"), *arrays):
        lines += describe_difference(name, a, b)
    digests = [hashlib.sha256(canon.canonical_bytes(*x[:3])).hexdigest() for x in arrays]
    if digests[0] != digests[1]:
        lines.append(f"canonical bytes: SHA-256 {digests[0][:16]}… (t3dv) vs "
                     f"{digests[1][:16]}… (pydecoder)")
    for ply in (cc, py):
        os.unlink(ply)
    return not lines, lines, digests[0], t_cc, t_py


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("tool", help="the built t3dv command line tool")
    ap.add_argument("scratch", help="a scratch directory (created; its files are replaced)")
    ap.add_argument("--input", default=None, help="check this .t3dv instead of synth + encode")
    ap.add_argument("--all", action="store_true", help="compare every frame")
    args = ap.parse_args()
    t_all = time.monotonic()
    os.makedirs(args.scratch, exist_ok=True)
    tmp = os.path.join(args.scratch, "frames")
    shutil.rmtree(tmp, ignore_errors=True)
    os.makedirs(tmp)
    try:
        if args.input:
            path = args.input
        else:
            capture = os.path.join(args.scratch, "capture")
            shutil.rmtree(capture, ignore_errors=True)
            script = os.path.join(args.scratch, "script.txt")
            with open(script, "w") as f:
                f.write("\n".join(SCRIPT) + "\n")
            dt = run([args.tool, "synth", "-o", capture, "--script", script, "--frames", "24",
                      "--triangles", "30000", "--seed", "2", "-q", "-j", "2"], "t3dv synth")
            print(f"synth: 24 frames in {dt:.1f} s", flush=True)
            path = os.path.join(args.scratch, "F.t3dv")
            dt = run([args.tool, "encode", capture, "-o", path, "--derive-keyframes", "-j", "2",
                      "-q"], "t3dv encode")
            print(f"encode --derive-keyframes: {os.path.getsize(path)} bytes in {dt:.1f} s",
                  flush=True)
        major, minor, types, kf_of = layout(path)
        keyframes = [t for t in types if t in (b"KFRM", b"KDRV")]
        derived = [k for k, t in enumerate(keyframes) if t == b"KDRV"]
        print(f"{path}: version {major}.{minor}, {len(kf_of)} frames, {len(keyframes)} "
              f"keyframes, derived {derived}", flush=True)
        if major != 2 or not derived:
            raise Failure(f"expected a format 2.x file with at least one KDRV chunk, got version "
                          f"{major}.{minor} with {len(derived)} KDRV chunks")
        if args.all:
            frames = list(range(len(kf_of)))
        else:
            frames = sorted({0, len(kf_of) - 1} | {i for i, k in enumerate(kf_of)
                                                    if k in derived})
        if not any(kf_of[i] in derived for i in frames):
            raise Failure("no frame uses a derived keyframe: nothing derived to compare")
        failed = 0
        for i in frames:
            ok, lines, digest, t_cc, t_py = compare(path, i, tmp, args.tool)
            kind = "derived" if kf_of[i] in derived else "coded"
            print(f"{'SAME' if ok else 'DIFF'}  frame {i:4d}  keyframe {kf_of[i]:3d} ({kind})  "
                  f"{digest[:16]}…  t3dv {t_cc:.2f} s, pydecoder {t_py:.2f} s", flush=True)
            for ln in lines:
                print("      " + ln)
            failed += not ok
        print(f"{len(frames) - failed} of {len(frames)} frames identical "
              f"({sum(kf_of[i] in derived for i in frames)} with a derived keyframe), "
              f"{time.monotonic() - t_all:.1f} s")
        if not failed and not args.input:
            shutil.rmtree(os.path.join(args.scratch, "capture"), ignore_errors=True)
        return 1 if failed else 0
    except Failure as e:
        print(f"FAIL: {e}")
        return 1
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
