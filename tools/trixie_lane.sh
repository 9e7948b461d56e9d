#!/bin/sh
# The second CI lane: Debian 13 "trixie" (Blender 4.3, Embree 4, numpy 2) in a chroot under
# build-trixie/, next to the host's Debian 12 (Blender 3.4, Embree 3). Builds the chroot on first
# use (debootstrap and apt from the Debian mirror, about 3 minutes) and reuses it after; copies the
# working tree in, builds it there and runs the C tests and the Blender tests (but the door's
# library check, test_accuracy_door, which the host runs). The sanitizer build,
# fuzzers and valgrind stay on the host lane (tests/run.sh). Then the host's add-on package (Embree 3
# inside) bakes in the chroot's Blender, on a system without Embree 3, as on the host (tests/package).
# Last, the host's and the chroot's animrad solve one scene file and the results must agree to float
# rounding.
# Run as root after tools/setup.sh. Exits non-zero on a failure.
#   BUILD          the host's release build, for the comparison [build]
#   TRIXIE_MIRROR  the Debian mirror [http://deb.debian.org/debian]
#   ANIMRAD_STORE_CYCLES=1  Cycles references baked in the lane are stored into the working tree's
#                  tests/cycles_references/ (tests/blender/stored_cycles.py)
set -eu
cd "$(dirname "$0")/.."
repo="$PWD"
lane="$repo/build-trixie"
root="$lane/root"
packages="blender libembree-dev python3-numpy python3-pytest cmake gcc libc6-dev make xvfb xauth libgl1-mesa-dri e2fsprogs openmpi-bin libopenmpi-dev"
mirror="${TRIXIE_MIRROR:-http://deb.debian.org/debian}"
build="${BUILD:-build}"

# The lane's mounts (/proc, /dev/shm) and any debootstrap left behind, deepest first. Nothing else
# is mounted under the chroot, and it is never deleted while anything is, so rm -rf stays inside it.
unmount_lane() {
    for point in "$root/dev/shm" "$root/dev/pts" "$root/sys" "$root/proc"; do
        if mountpoint -q "$point" 2>/dev/null; then umount "$point" || umount -l "$point"; fi
    done
}
trap unmount_lane EXIT
trap 'exit 130' INT TERM
in_chroot() {
    chroot "$root" /usr/bin/env -i PATH=/usr/sbin:/usr/bin:/sbin:/bin HOME=/root LANG=C.UTF-8 \
        DEBIAN_FRONTEND=noninteractive "$@"
}

# The marker names the package list the chroot was completed with: a missing or different marker
# (first run, an interrupted bootstrap, a changed list) rebuilds it from scratch.
marker="$root/.animrad-packages"
if [ "$(cat "$marker" 2>/dev/null)" != "$packages" ]; then
    echo "== trixie lane: building the chroot in $root"
    command -v debootstrap >/dev/null || {
        apt-get update && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends debootstrap; }
    unmount_lane # debootstrap mounts /proc and /sys itself and may leave them when it fails
    if grep -q " $root/" /proc/mounts; then
        echo "trixie lane: something is still mounted under $root; not deleting it" >&2
        exit 1
    fi
    rm -rf --one-file-system "$root"
    mkdir -p "$lane"
    debootstrap --variant=minbase trixie "$root" "$mirror"
    in_chroot apt-get update
    in_chroot apt-get install -y --no-install-recommends $packages
    in_chroot apt-get clean
    echo "$packages" >"$marker"
fi

echo "== trixie lane: $(in_chroot blender --version 2>/dev/null | head -n 1), Embree $(in_chroot dpkg-query -W -f='${Version}' libembree-dev)"
# The working tree as it is (committed or not), without build trees or caches. Extraction keeps
# the files' times, so the chroot's build/ rebuilds only what changed.
src="$root/animrad"
mkdir -p "$src"
find "$src" -mindepth 1 -maxdepth 1 ! -name build -exec rm -rf {} +
tar -C "$repo" --exclude='./build*' --exclude=./.git --exclude=.pytest_cache --exclude=__pycache__ -cf - . |
    tar -C "$src" -xf -

mount -t proc proc "$root/proc"
mount -t tmpfs -o mode=1777 tmpfs "$root/dev/shm"
tests_status=0
in_chroot env ANIMRAD_STORE_CYCLES="${ANIMRAD_STORE_CYCLES:-}" sh -ec '
    cd /animrad
    jobs="$(nproc)"
    echo "== C tests (trixie: build/)"
    cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
    cmake --build build -j"$jobs"
    ctest --test-dir build --output-on-failure
    echo "== Blender tests (trixie)"
    # test_accuracy_door checks the library on an exported scene for ten minutes: the host runs it;
    # here the C tests check the same equivalences and the lane ends comparing Embree 4 with 3.
    ANIMRAD_LIBRARY=/animrad/build/libanimrad.so python3 -m pytest -q -p no:cacheprovider tests/blender \
        --deselect tests/blender/test_accuracy_door.py
' || tests_status=$?

# Cycles references the tests stored for Blender 4.3 (ANIMRAD_STORE_CYCLES=1, tests/blender/stored_cycles.py)
# go back into the working tree, to be committed with the host's, even when a test failed.
if [ "${ANIMRAD_STORE_CYCLES:-}" = 1 ] && [ -d "$src/tests/cycles_references" ]; then
    mkdir -p "$repo/tests/cycles_references"
    for stored in "$src/tests/cycles_references"/*.npz; do
        [ -f "$stored" ] || continue
        name="$(basename "$stored")"
        [ -e "$repo/tests/cycles_references/$name" ] && continue
        rm -f "$repo/tests/cycles_references/${name%-*}"-*.npz # the older one it replaces
        cp "$stored" "$repo/tests/cycles_references/"
    done
fi
[ "$tests_status" -eq 0 ] || exit "$tests_status"

echo "== The host's add-on package in Blender 4.3 on Debian 13, a system without Embree 3"
foreign="$src/foreign"
mkdir -p "$foreign"
cmake --build "$build" --target addon_zip >/dev/null
cp "$build/animated_radiosity.zip" "$foreign/"
/usr/bin/python3 tests/package/package_bake.py "$foreign/animated_radiosity.zip" "$foreign/host.npz"
in_chroot sh -ec '
    cd /animrad
    ANIMRAD_FOREIGN_PACKAGE=/animrad/foreign/animated_radiosity.zip ANIMRAD_FOREIGN_VALUES=/animrad/foreign/host.npz \
        python3 -m pytest -q -p no:cacheprovider tests/package
'

echo "== Embree 3 (host) and Embree 4 (trixie) solve the same scene"
compare="$lane/compare"
rm -rf "$compare"
mkdir -p "$compare"
"$build"/bench_solver --wall 6 --frames 8 --write-scene "$compare/door.animrad" >/dev/null
solve="--max-shots 200 --samples 16 --quiet"
"$build"/animrad "$compare/door.animrad" $solve --results "$compare/host.bin"
cp "$compare/door.animrad" "$src/door.animrad"
in_chroot /animrad/build/animrad /animrad/door.animrad $solve --results /animrad/trixie.bin
cp "$src/trixie.bin" "$compare/trixie.bin"
/usr/bin/python3 tools/compare_results.py "$compare/host.bin" "$compare/trixie.bin"
echo "trixie lane: all checks passed"
