#!/usr/bin/env bash
# Installs the built t3dv into a temporary prefix and builds tests/consumer against it with
# find_package(t3dv), then compiles a file through pkg-config. Usage: run.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1
src=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cmake --install "$build" --prefix "$tmp/prefix" >/dev/null
cmake -S "$src/tests/consumer" -B "$tmp/build" -DCMAKE_PREFIX_PATH="$tmp/prefix" \
  -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$tmp/build" -j2 >/dev/null
"$tmp/build/uses_decoder"
"$tmp/build/uses_codec"
# pkg-config: the decoder alone.
export PKG_CONFIG_PATH="$tmp/prefix/lib/pkgconfig:$tmp/prefix/lib/x86_64-linux-gnu/pkgconfig"
c++ -std=c++20 "$src/tests/consumer/uses_decoder.cpp" -o "$tmp/pc_decoder" \
  $(pkg-config --cflags t3dv-decoder) $(pkg-config --libs t3dv-decoder)
"$tmp/pc_decoder"
# Only the stable API is installed, and each installed header compiles on its own (includes only
# installed headers): no internal/ directory, with the decoder's pkg-config flags (Eigen).
if [ -e "$tmp/prefix/include/t3dv/internal" ]; then
  echo "installed: include/t3dv/internal (internal headers must not be installed)"
  exit 1
fi
for h in "$tmp/prefix/include/t3dv/"*.h; do
  name=$(basename "$h")
  printf '#include <t3dv/%s>\n' "$name" >"$tmp/header.cpp"
  c++ -std=c++20 -fsyntax-only "$tmp/header.cpp" \
    $(pkg-config --cflags t3dv-decoder) || { echo "installed header t3dv/$name: does not compile alone"; exit 1; }
done
echo "installed headers: $(ls "$tmp/prefix/include/t3dv" | tr '\n' ' ')"
echo "install + consumer: ok"
