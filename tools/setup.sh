#!/usr/bin/env bash
# Installs every Debian package t3dv needs to build, test and benchmark.
# Idempotent and quiet: runs `apt-get update` only when something is missing.
set -euo pipefail

packages=(
  build-essential cmake pkg-config ninja-build
  libeigen3-dev libdraco-dev draco libzstd-dev libopenimageio-dev openimageio-tools
  libgtest-dev libgmock-dev libxxhash-dev
  libcli11-dev nlohmann-json3-dev libtbb-dev
  libmeshoptimizer-dev libnanoflann-dev libtinyobjloader-dev libembree-dev
  python3 python3-numpy python3-xxhash python3-zstandard
  graphviz chromium fonts-dejavu-core abigail-tools clang
  emscripten
)
# The web parts (web/) run on Node with npm: Debian's, unless a Node is already installed (a
# NodeSource nodejs ships its own npm and conflicts with Debian's npm package).
if ! command -v node >/dev/null 2>&1; then packages+=(nodejs); fi
if ! command -v npm >/dev/null 2>&1; then packages+=(npm); fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "setup: installing ${missing[*]}" >&2
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
