#!/bin/sh
# A solve shared by MPI processes gives bitwise the results of one process with the same options
# (docs/ALGORITHM.md §13a), the same shot history and residuals, and at least the rays (receivers on
# the edge of two processes' shares are traced by both): 1, 2 and 3 processes on one
# machine (--oversubscribe), both modes, single faces and patches, the ambient term and
# overshooting, a stop by tolerance, on a scene with a moving door and lights.
set -eu
bench="$1" cli="$2" cli_mpi="$3" mpiexec="$4"
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
# Open MPI refuses to start as root unless told that it is meant (CI runs as root).
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
"$bench" --wall 6 --frames 4 --write-scene "$dir/door.animrad" >/dev/null
strip_times() { /usr/bin/python3 - "$1" <<'PY'
import json, sys
stats = json.load(open(sys.argv[1]))
for key in [k for k in stats if k.startswith("seconds")] + ["processes", "threads", "exchange_calls", "exchange_bytes",
                                                            "largest_process_rays", "link_bytes", "linked_shots"]:
    stats.pop(key)
work = {key: stats.pop(key) for key in ("rays", "dynamic_rays", "filter_calls", "form_factors")}
json.dump(work, open(sys.argv[1] + ".work", "w"))
for shot in stats["history"]:
    shot.pop("seconds")
print(json.dumps(stats, sort_keys=True))
PY
}
check() {
  "$cli" "$dir/door.animrad" --threads 1 --quiet --results "$dir/alone.bin" --stats "$dir/alone.json" "$@"
  strip_times "$dir/alone.json" > "$dir/alone.txt"
  for n in 1 2 3; do
    "$mpiexec" --oversubscribe -np "$n" "$cli_mpi" "$dir/door.animrad" --threads 1 --quiet \
      --results "$dir/shared.bin" --stats "$dir/shared.json" "$@"
    cmp "$dir/alone.bin" "$dir/shared.bin" || { echo "results differ with $n processes: $*"; exit 1; }
    strip_times "$dir/shared.json" > "$dir/shared.txt"
    cmp "$dir/alone.txt" "$dir/shared.txt" || { echo "statistics differ with $n processes: $*"; exit 1; }
    grep -q "\"processes\": $n," "$dir/shared.json" || { echo "stats do not say $n processes"; exit 1; }
    /usr/bin/python3 - "$dir/alone.json.work" "$dir/shared.json.work" "$n" <<'PY'
import json, sys
alone, shared, n = json.load(open(sys.argv[1])), json.load(open(sys.argv[2])), int(sys.argv[3])
for key in alone:
    assert shared[key] >= alone[key], (key, shared[key], alone[key])
    assert n > 1 or shared[key] == alone[key], (key, shared[key], alone[key])
PY
  done
  echo "same with 1, 2 and 3 processes: $*"
}
check --patch-faces 1 --max-shots 80
check --max-shots 40 --ambient --overshoot
check --mode per-frame --max-shots 12 --patch-faces 4
check --tolerance 0.05
echo "test_mpi: all checks passed"
