#!/usr/bin/env bash
# The decoder on another compiler and without SIMD: configures the decoder-only build
# (T3DV_BUILD_ENCODER=OFF) with clang/clang++ and -DT3DV_SIMD=OFF (the scalar paths of
# skinning and normals), builds it, and runs the conformance suite with its t3dv_c_decode: the
# scalar paths must give the SIMD paths' digests bit for bit, and clang g++'s.
# Usage: run_decoder_portable.sh SOURCE_DIR WORK_DIR
set -euo pipefail
src=$1
work=$2
command -v clang >/dev/null && command -v clang++ >/dev/null ||
  { echo "clang missing (tools/setup.sh)"; exit 1; }
cmake -S "$src" -B "$work" -DT3DV_BUILD_ENCODER=OFF -DT3DV_SIMD=OFF -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ >/dev/null
cmake --build "$work" -j2 2>&1 | { grep -E "warning:|error:" || true; }
[ -x "$work/bin/t3dv_c_decode" ] || { echo "build failed"; exit 1; }
/usr/bin/python3 "$src/conformance/run" \
  --decoder "$work/bin/t3dv_c_decode {in} {frame} {out} [--skim {skim}]" | tail -n 3
