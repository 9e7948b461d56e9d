#!/bin/sh
# The benchmark suite of docs/BENCHMARKS.md in one command, from the repository root:
#
#   sh bench/run_all.sh            # full run (about 50 minutes on 2 idle cores): rewrites the results
#                                  # section of docs/BENCHMARKS.md and docs/images/bench_*.png
#   sh bench/run_all.sh --quick    # everything at tiny budgets (a few minutes), to check the suite:
#                                  # writes build-bench/quick/BENCHMARKS.md and its images only
#
# Builds a Release tree in build-bench/build, generates and exports the scenes into
# build-bench/scenes (kept between runs), caches the converged references and the Cycles bakes
# in build-bench (delete build-bench/ref or build-bench/cycles after changing the solver's
# discretisation or the scenes), and leaves every measurement as JSON in the output folder.
# Benchmarks, not tests: nothing here asserts a timing.
set -eu
cd "$(dirname "$0")/.."
ROOT=$(pwd)
MODE=full
case "${1:-}" in
  --quick) MODE=quick ;;
  "") ;;
  *) echo "usage: sh bench/run_all.sh [--quick]" >&2; exit 2 ;;
esac
BENCH=$ROOT/build-bench
BUILD=$BENCH/build
SCENES=$BENCH/scenes
if [ "$MODE" = quick ]; then OUT=$BENCH/quick; else OUT=$BENCH; fi
mkdir -p "$OUT" "$SCENES"
PY=/usr/bin/python3
STARTED=$(date +%s)
step() { echo "== $(date +%H:%M:%S) $*"; }
# logged LOG COMMAND...: runs COMMAND with its output in LOG, shown only when it fails.
logged() {
  log=$1; shift
  "$@" >"$log" 2>&1 || { cat "$log"; exit 1; }
}

step "build (Release) in $BUILD"
cmake -S "$ROOT" -B "$BUILD" -DCMAKE_BUILD_TYPE=Release -DANIMRAD_TESTS=OFF >/dev/null
cmake --build "$BUILD" -j2 --target animrad animrad_cli bench_solver bench_ceiling >/dev/null
export ANIMRAD_LIBRARY="$BUILD/libanimrad.so"

# export BLEND OUT.animrad [bake.py options]: the scene file of a .blend, unless it exists.
export_scene() {
  blend=$1 target=$2; shift 2
  [ -f "$target" ] && return 0
  logged "$target.log" blender -b "$blend" --python-exit-code 1 -P bake.py -- --export-scene "$target" \
    --export-only "$@"
}
# variant NAME STEP FRAMES: the door fixture's generator at another grid step / frame count.
variant() {
  [ -f "$SCENES/$1.animrad" ] && return 0
  logged "$SCENES/$1.blend.log" blender -b --factory-startup --python-exit-code 1 -P bench/make_variant.py \
    -- door STEP="$2" FRAMES="$3" "$SCENES/$1.blend"
  export_scene "$SCENES/$1.blend" "$SCENES/$1.animrad"
}
synthetic() { # synthetic FRAMES: bench_solver's door room with a sliding door
  [ -f "$SCENES/synthetic_f$1.animrad" ] || "$BUILD/bench_solver" --wall 40 --frames "$1" \
    --write-scene "$SCENES/synthetic_f$1.animrad"
}

step "scenes in $SCENES"
export_scene blend_fixtures/door.blend "$SCENES/door.animrad"
export_scene blend_fixtures/door.blend "$SCENES/door_f1.animrad" --frames 1:1
export_scene blend_fixtures/cornell.blend "$SCENES/cornell.animrad"
variant door_f10 0.1 10
variant door_5k 0.2 40
for frames in 1 10 40; do synthetic $frames; done
if [ "$MODE" = full ]; then
  variant door_f100 0.1 100
  variant door_f250 0.1 250
  variant door_80k 0.05 40
  variant door_320k 0.025 40
  synthetic 100
fi

if [ "$MODE" = quick ]; then
  REFERENCE=max_shots=30  # quick: a rough stand-in for the converged reference, to exercise the scripts
  DOOR_BUDGETS=3,10 DOOR_PF=1 CORNELL_BUDGETS=10,40 CORNELL_PF=10,40 REPEATS=1
  SYNTHETIC_BUDGETS=3,10 SYNTHETIC_PF=1
  EXTRA_SHOTS=5 CEILING_SHOTS=5 SCALING_SHOTS=3 WHERE_SHOTS=5 PROFILE_SHOTS=2
  EXTRA_SCENES="1=$SCENES/door_f1.animrad,10=$SCENES/door_f10.animrad,40=$SCENES/door.animrad"
  SYNTHETIC_SCENES="1=$SCENES/synthetic_f1.animrad,10=$SCENES/synthetic_f10.animrad"
  SCALING_SCENES="5k=$SCENES/door_5k.animrad,20k=$SCENES/door.animrad"
  FRAMES_SCENES="10=$SCENES/door_f10.animrad,40=$SCENES/door.animrad"
  DOOR_CYCLES="--bake 8:20:7 --bake 2:20+21:0"
  CORNELL_CYCLES="--bake 32:1:7 --bake 8:1:0"
else
  REFERENCE=tolerance=1e-4,overshoot=1  # see "Converged reference" in docs/BENCHMARKS.md
  DOOR_BUDGETS=25,50,100,200,400,800 DOOR_PF=2,5,10,20 CORNELL_BUDGETS=25,50,100,200,400,800
  CORNELL_PF=25,50,100,200,400,800 REPEATS=3
  SYNTHETIC_BUDGETS=25,50,100,200,400 SYNTHETIC_PF=1,2,5,10,20,40
  EXTRA_SHOTS=200 CEILING_SHOTS=30 SCALING_SHOTS=20 WHERE_SHOTS=200 PROFILE_SHOTS=10
  EXTRA_SCENES="1=$SCENES/door_f1.animrad,10=$SCENES/door_f10.animrad,40=$SCENES/door.animrad,100=$SCENES/door_f100.animrad"
  SYNTHETIC_SCENES="1=$SCENES/synthetic_f1.animrad,10=$SCENES/synthetic_f10.animrad,40=$SCENES/synthetic_f40.animrad,100=$SCENES/synthetic_f100.animrad"
  SCALING_SCENES="5k=$SCENES/door_5k.animrad,20k=$SCENES/door.animrad,80k=$SCENES/door_80k.animrad,320k=$SCENES/door_320k.animrad"
  FRAMES_SCENES="40=$SCENES/door.animrad,100=$SCENES/door_f100.animrad,250=$SCENES/door_f250.animrad"
  # Cycles on the door's 80k corners costs about 1 s a sample and frame on 2 cores: its reference is
  # one frame at 256 samples, its curves two consecutive frames (for flicker) at 16 and 64 samples.
  DOOR_CYCLES="--bake 256:20:7 --bake 16:20+21:0 --bake 64:20+21:0"
  CORNELL_CYCLES="--bake 1024:1:7 --bake 16:1:0 --bake 64:1:0 --bake 256:1:0"
fi

step "3: extra-frame cost"
$PY bench/sweep.py --build "$BUILD" --out "$OUT" --name extra_frames --scenes "$EXTRA_SCENES" --shots $EXTRA_SHOTS \
  --repeats $REPEATS
$PY bench/sweep.py --build "$BUILD" --out "$OUT" --name extra_frames_synthetic --scenes "$SYNTHETIC_SCENES" \
  --shots $EXTRA_SHOTS --repeats $REPEATS

step "4: ray throughput against the Embree packet ceiling"
$PY bench/ceiling.py --build "$BUILD" --out "$OUT" --shots $CEILING_SHOTS --repeats $REPEATS \
  --scenes "door 1 frame=$SCENES/door_f1.animrad,door 40 frames=$SCENES/door.animrad"

step "5: scaling with faces and frames"
$PY bench/sweep.py --build "$BUILD" --out "$OUT" --name scaling --scenes "$SCALING_SCENES" --shots $SCALING_SHOTS \
  --repeats $REPEATS
$PY bench/sweep.py --build "$BUILD" --out "$OUT" --name memory_frames --scenes "$FRAMES_SCENES" \
  --shots $SCALING_SHOTS --repeats 1

step "6: where the time goes (bake.py, CLI split, callgrind profile)"
$PY bench/where_time.py --build "$BUILD" --out "$OUT" --blend blend_fixtures/door.blend \
  --scene "$SCENES/door.animrad" --shots $WHERE_SHOTS --repeats $REPEATS
valgrind --tool=callgrind --callgrind-out-file="$OUT/callgrind.out" "$BUILD/animrad" "$SCENES/door_5k.animrad" \
  --max-shots $PROFILE_SHOTS --threads 1 --quiet 2>"$OUT/callgrind.log"
callgrind_annotate "$OUT/callgrind.out" 2>/dev/null | $PY bench/callgrind_top.py 15 >"$OUT/callgrind_top.txt"

step "1, 2: error and flicker against time (door, Cornell room)"
# Frames 20 and 21 of the door (0-based 19, 20) are kept for the comparison with Cycles.
$PY bench/error_time.py --build "$BUILD" --out "$OUT" --name door --scene "$SCENES/door.animrad" --patch-faces 64 \
  --reference $REFERENCE --budgets $DOOR_BUDGETS --per-frame-budgets $DOOR_PF --keep-frames 19,20
$PY bench/error_time.py --build "$BUILD" --out "$OUT" --name cornell --scene "$SCENES/cornell.animrad" \
  --patch-faces 16 --reference $REFERENCE --budgets $CORNELL_BUDGETS --per-frame-budgets $CORNELL_PF --keep-frames 0
# Flicker where only geometry moves (the door fixture's TV changes color every frame).
$PY bench/error_time.py --build "$BUILD" --out "$OUT" --name synthetic --scene "$SCENES/synthetic_f40.animrad" \
  --patch-faces 64 --reference $REFERENCE --budgets $SYNTHETIC_BUDGETS --per-frame-budgets $SYNTHETIC_PF \
  --methods sim,sim_ambient,perframe
if [ "$MODE" = full ]; then
  $PY bench/error_time.py --build "$BUILD" --out "$OUT" --name door_5k --scene "$SCENES/door_5k.animrad" \
    --patch-faces 64 --budgets 25,50,100,200,400 --methods sim,sim_ambient,sim_ambient_overshoot
fi

step "1, 2 with Cycles: bakes (cached) and comparison"
logged "$OUT/cycles_door.log" blender -b blend_fixtures/door.blend --python-exit-code 1 -P bench/cycles_runs.py -- \
  --out "$OUT" --name door --interior-frame 20 $DOOR_CYCLES
logged "$OUT/cycles_cornell.log" blender -b blend_fixtures/cornell.blend --python-exit-code 1 -P bench/cycles_runs.py \
  -- --out "$OUT" --name cornell --interior-frame 1 $CORNELL_CYCLES
grep -h '^cycles' "$OUT/cycles_door.log" "$OUT/cycles_cornell.log"
$PY bench/cycles_compare.py --out "$OUT" --name door --scene "$SCENES/door.animrad"
$PY bench/cycles_compare.py --out "$OUT" --name cornell --scene "$SCENES/cornell.animrad"

ELAPSED=$(( $(date +%s) - STARTED ))
$PY -c "import json, sys; json.dump({'mode': sys.argv[1], 'duration': '%d min %d s' % divmod(int(sys.argv[2]), 60)}, open(sys.argv[3], 'w'))" \
  "$MODE" "$ELAPSED" "$OUT/run_info.json"
step "report"
if [ "$MODE" = quick ]; then
  mkdir -p "$OUT/images"
  [ -f "$OUT/BENCHMARKS.md" ] || cp docs/BENCHMARKS.md "$OUT/BENCHMARKS.md"
  $PY bench/report.py --out "$OUT" --doc "$OUT/BENCHMARKS.md" --images "$OUT/images"
else
  $PY bench/report.py --out "$OUT"
fi
step "done in $((ELAPSED / 60)) min $((ELAPSED % 60)) s"
