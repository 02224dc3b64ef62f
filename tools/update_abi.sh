#!/usr/bin/env bash
# Regenerates the committed ABI baseline of the shared decoder library,
# libcodec/abi/t3dv_decoder.abi, which the ctest install.decoder_package compares the built
# library with (abidiff). Run it after a deliberate change of t3dv/t3dv.h: a compatible one
# (new functions, new fields taken from reserved space) keeps T3DV_ABI_VERSION; an incompatible
# one needs T3DV_ABI_VERSION (the SOVERSION, top-level CMakeLists.txt) raised.
# Usage: tools/update_abi.sh [WORK_DIR]   (needs abigail-tools, tools/setup.sh)
set -euo pipefail
src=$(cd "$(dirname "$0")/.." && pwd)
work=${1:-$src/build/abi}
cmake -S "$src" -B "$work" -DT3DV_BUILD_ENCODER=OFF -DBUILD_SHARED_LIBS=ON \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build "$work" -j2 --target t3dv_lib_decoder >/dev/null
lib=$(ls "$work"/lib/libt3dv_decoder.so.*.*.* | head -n1)
mkdir -p "$src/libcodec/abi"
# The C interface only: the types reachable from the exported t3dv_* functions, as t3dv/t3dv.h
# declares them (t3dv_decoder stays opaque: libcodec/abi/t3dv_decoder.suppr).
abidw --no-corpus-path --no-show-locs --exported-interfaces-only --drop-private-types \
  --headers-dir "$src/libcodec/include" --suppressions "$src/libcodec/abi/t3dv_decoder.suppr" \
  "$lib" >"$src/libcodec/abi/t3dv_decoder.abi"
echo "wrote libcodec/abi/t3dv_decoder.abi from $lib"
