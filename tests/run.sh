#!/bin/sh
# The whole test suite: C tests (release build, then an AddressSanitizer + UBSan build), the
# reliability suite (fuzzers, valgrind) and the headless Blender tests on blend_fixtures/.
# Run after tools/setup.sh. Exits non-zero on a failure.
set -eu
cd "$(dirname "$0")/.."
jobs="$(nproc)"

echo "== C tests (build/)"
cmake --build build -j"$jobs"
ctest --test-dir build --output-on-failure

echo "== C tests under AddressSanitizer and UndefinedBehaviorSanitizer (build-asan/)"
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=Debug -DANIMRAD_SANITIZE=ON >/dev/null
cmake --build build-asan -j"$jobs"
# Embree's own allocations are outside our control: leak checking covers the library through
# valgrind in the reliability suite, not here.
ASAN_OPTIONS=detect_leaks=0 UBSAN_OPTIONS=print_stacktrace=1 ctest --test-dir build-asan --output-on-failure

echo "== Reliability: fuzz regressions, fuzzers 30 s each, valgrind of the CLI (build-fuzz/)"
sh tests/reliability.sh

echo "== Blender tests"
ANIMRAD_LIBRARY="$PWD/build/libanimrad.so" /usr/bin/python3 -m pytest -q tests/blender
