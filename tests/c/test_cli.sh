#!/bin/sh
# The animrad CLI end to end: a scene file written through the library is solved, and the
# statistics and results it writes have the documented shape; bad input exits 1, bad usage 2.
set -eu
bench="$1" cli="$2"
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
"$bench" --wall 4 --frames 3 --write-scene "$dir/door.animrad"
"$cli" "$dir/door.animrad" --max-shots 20 --samples 4 --quiet --stats "$dir/stats.json" --results "$dir/results.bin"
/usr/bin/python3 - "$dir" <<'PY'
import json, os, sys
folder = sys.argv[1]
stats = json.load(open(os.path.join(folder, "stats.json")))
assert stats["shots"] == 20, stats["shots"]
assert stats["frames"] == 3, stats["frames"]
assert len(stats["history"]) == 20
assert stats["rays"] > 0 and stats["dynamic_rays"] > 0
assert os.path.getsize(os.path.join(folder, "results.bin")) > 0
assert stats["options"]["whole_faces"] is False
PY
"$cli" "$dir/door.animrad" --max-shots 5 --samples 4 --whole-faces --quiet --stats "$dir/whole.json"
/usr/bin/python3 - "$dir" <<'PY'
import json, os, sys
folder = sys.argv[1]
whole, split = (json.load(open(os.path.join(folder, name))) for name in ("whole.json", "stats.json"))
assert whole["options"]["whole_faces"] is True and whole["shots"] == 5
assert whole["faces"] <= split["faces"], (whole["faces"], split["faces"])
PY
"$cli" --help >/dev/null
status=0; "$cli" "$dir/missing.animrad" --quiet 2>/dev/null || status=$?
[ "$status" -eq 1 ] || { echo "missing file: exit $status, expected 1"; exit 1; }
status=0; "$cli" "$dir/door.animrad" --samples banana 2>/dev/null || status=$?
[ "$status" -eq 2 ] || { echo "bad number: exit $status, expected 2"; exit 1; }
head -c 100 "$dir/door.animrad" > "$dir/truncated.animrad"
status=0; "$cli" "$dir/truncated.animrad" --quiet 2>/dev/null || status=$?
[ "$status" -eq 1 ] || { echo "truncated file: exit $status, expected 1"; exit 1; }
echo "test_cli: all checks passed"
