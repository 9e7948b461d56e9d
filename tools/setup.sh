#!/bin/sh
# Installs what Animated Radiosity needs on Debian 12 (as root) and builds the library, the CLI
# and the C tests into build/ (where the add-on loads build/libanimrad.so from).
set -eu
cd "$(dirname "$0")/.."
packages="blender libembree-dev cmake gcc make clang libclang-rt-14-dev valgrind xvfb xauth libgl1-mesa-dri python3-numpy python3-pytest python3-matplotlib openmpi-bin libopenmpi-dev"
missing=""
for p in $packages; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
done
if [ -n "$missing" ]; then
  apt-get update
  DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends $missing
fi
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)"
