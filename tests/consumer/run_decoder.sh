#!/usr/bin/env bash
# The decoder-only shared package, as a player gets it: configures this source tree with
# -DT3DV_BUILD_ENCODER=OFF -DBUILD_SHARED_LIBS=ON (RelWithDebInfo, for abidw) in a temporary
# directory, builds it, and checks
#   - libt3dv_decoder.so exports the C interface only (t3dv_*), has its SOVERSION, and holds no
#     encoder, recognizer or writer code (check_decoder_symbols.sh);
#   - its ABI equals the committed baseline libcodec/abi/t3dv_decoder.abi (abidiff; after a
#     deliberate change, tools/update_abi.sh regenerates it);
#   - the installed prefix holds the decoder alone (no libt3dv_codec, no encoder headers);
#   - a C99 program (-std=c99 -pedantic -Werror) built against the installed header, linked by
#     the CMake package (find_package(t3dv COMPONENTS decoder)) and by pkg-config, decodes the
#     conformance vectors' check frames to their manifest digests; so do the Python ctypes
#     binding (examples/python/) and the installed t3dv_c_decode.
# Usage: run_decoder.sh SOURCE_DIR [WORK_DIR]
set -euo pipefail
src=$1
tmp=${2:-$(mktemp -d)}
[ $# -ge 2 ] || trap 'rm -rf "$tmp"' EXIT
build=$tmp/build
prefix=$tmp/prefix
rm -rf "$prefix" "$tmp/consumer"
cmake -S "$src" -B "$build" -DT3DV_BUILD_ENCODER=OFF -DBUILD_SHARED_LIBS=ON \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build "$build" -j2 >/dev/null
lib=$(ls "$build"/lib/libt3dv_decoder.so.*.*.* | head -n1)

# Exports, SONAME, no encoder code.
"$src/tests/consumer/check_decoder_symbols.sh" "$lib" shared
soname=$(readelf -d "$lib" | sed -n 's/.*(SONAME).*\[\(.*\)\]/\1/p')
abi=$(sed -n 's/^#define T3DV_ABI_VERSION \([0-9]*\)/\1/p' "$build/generated/include/t3dv/version.h")
[ "$soname" = "libt3dv_decoder.so.$abi" ] || { echo "SONAME $soname, want libt3dv_decoder.so.$abi"; exit 1; }

# ABI against the committed baseline: any difference fails (abidiff exit 4: a changed ABI,
# 8: an incompatible one, 1/2: an error). A deliberate compatible change regenerates the
# baseline (tools/update_abi.sh); an incompatible one also raises T3DV_ABI_VERSION.
command -v abidiff >/dev/null || { echo "abidiff missing (Debian abigail-tools, tools/setup.sh)"; exit 1; }
set +e
abidiff --exported-interfaces-only --suppressions "$src/libcodec/abi/t3dv_decoder.suppr" \
  "$src/libcodec/abi/t3dv_decoder.abi" "$lib" >"$tmp/abidiff.txt"
rc=$?
set -e
if [ $rc -ne 0 ]; then
  cat "$tmp/abidiff.txt"
  echo "abidiff: the ABI differs from libcodec/abi/t3dv_decoder.abi (exit $rc)"
  exit 1
fi
echo "abidiff: ABI identical to the baseline libcodec/abi/t3dv_decoder.abi"

# The installed decoder-only package.
cmake --install "$build" --prefix "$prefix" >/dev/null
libdir=$(dirname "$(find "$prefix" -name 'libt3dv_decoder.so' | head -n1)")
if find "$prefix" -name 'libt3dv_codec*' -o -name encoder.h -o -name recognition.h | grep -q .; then
  echo "the decoder-only install holds codec files:"; find "$prefix" -name 'libt3dv_codec*'; exit 1
fi
[ -x "$prefix/bin/t3dv_c_decode" ] || { echo "t3dv_c_decode not installed"; exit 1; }

# The C consumer by CMake package (a C-only project) and by pkg-config.
cmake -S "$src/tests/consumer/c" -B "$tmp/consumer" -DCMAKE_PREFIX_PATH="$prefix" \
  -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$tmp/consumer" >/dev/null
export PKG_CONFIG_PATH="$libdir/pkgconfig"
pkg-config --exists t3dv-decoder
cc -std=c99 -pedantic -Wall -Wextra -Werror "$src/tests/consumer/c/decode_digest.c" \
  -o "$tmp/pc_decode_digest" $(pkg-config --cflags t3dv-decoder) \
  $(pkg-config --libs t3dv-decoder) -Wl,-rpath,"$libdir"
vectors=$src/conformance/vectors
/usr/bin/python3 "$src/tests/consumer/check_digests.py" "$vectors" "$tmp/consumer/decode_digest"
/usr/bin/python3 "$src/tests/consumer/check_digests.py" "$vectors" "$tmp/pc_decode_digest"
# A second language through the C interface: the Python ctypes binding (examples/python/).
/usr/bin/python3 "$src/examples/python/test_t3dv.py" "$vectors" "$libdir/libt3dv_decoder.so"
# The installed example is a conformance decoder too (the ctest conformance_c_api runs all).
LD_LIBRARY_PATH="$libdir" /usr/bin/python3 "$src/conformance/run" --no-limits --only 'paper|subdivision|r0[1-5]' \
  --decoder "$prefix/bin/t3dv_c_decode {in} {frame} {out} [--skim {skim}]" | tail -n1
echo "decoder-only shared package: ok"
