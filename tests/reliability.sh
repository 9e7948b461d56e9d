#!/bin/sh
# Reliability suite (docs/RELIABILITY.md): the known crash inputs under tests/fuzz/regressions, a
# bounded libFuzzer run of each target from its seed corpus, and a valgrind memcheck of the animrad
# CLI solving a fixture scene file. Exits non-zero on any finding.
#   FUZZ_SECONDS  seconds per fuzzer [30]
#   BUILD         the release build holding the animrad CLI [build]
set -eu
cd "$(dirname "$0")/.."
jobs="$(nproc)"
fuzz_seconds="${FUZZ_SECONDS:-30}"
build="${BUILD:-build}"

echo "== fuzzers (build-fuzz/, clang, ASan + UBSan)"
cmake -S tests/fuzz -B build-fuzz -DCMAKE_C_COMPILER=clang -DANIMRAD_FUZZ=ON >/dev/null
cmake --build build-fuzz -j"$jobs"
corpus=build-fuzz/corpus
rm -rf "$corpus"
mkdir -p "$corpus/scene_file" "$corpus/api"
build-fuzz/make_corpus "$corpus"

status=0
for target in scene_file api; do
    # Every regression input once: a fixed crash must stay fixed.
    for input in tests/fuzz/regressions/"$target"-*; do
        [ -e "$input" ] || continue
        if ! build-fuzz/fuzz_"$target" "$input" >build-fuzz/regression.log 2>&1; then
            echo "FAIL: regression input $input:"
            grep -E "contract broken|ERROR|Assertion|SUMMARY" build-fuzz/regression.log || tail -n 20 build-fuzz/regression.log
            status=1
        fi
    done
    # Findings land in build-fuzz/findings-TARGET; minimise one with -minimize_crash=1 and add it to
    # tests/fuzz/regressions as TARGET-NAME.
    findings="build-fuzz/findings-$target"
    rm -rf "$findings"
    mkdir -p "$findings"
    echo "-- fuzz_$target for ${fuzz_seconds}s"
    if ! build-fuzz/fuzz_"$target" -max_total_time="$fuzz_seconds" -timeout=10 -rss_limit_mb=4096 \
        -artifact_prefix="$findings/" "$corpus/$target" >build-fuzz/fuzz_"$target".log 2>&1; then
        echo "FAIL: fuzz_$target found a crash, hang or leak (build-fuzz/fuzz_$target.log):"
        grep -E "contract broken|ERROR|Assertion|SUMMARY|Test unit written" build-fuzz/fuzz_"$target".log || true
        status=1
    fi
    tail -n 1 build-fuzz/fuzz_"$target".log
done

echo "== valgrind memcheck of the animrad CLI ($build/)"
cmake --build "$build" -j"$jobs" --target animrad_cli
# One thread and a few shots: valgrind serialises threads, and the point is memory, not speed.
if ! valgrind --error-exitcode=1 --leak-check=full --errors-for-leak-kinds=definite --show-leak-kinds=definite --quiet \
    "$build/animrad" "$corpus/scene_file/room_moving.animrad" --max-shots 5 --samples 4 --threads 1 \
    --results build-fuzz/valgrind-results.bin --quiet; then
    echo "FAIL: valgrind memcheck of the animrad CLI"
    status=1
fi

[ "$status" -eq 0 ] && echo "reliability: no findings"
exit "$status"
