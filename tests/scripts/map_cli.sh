#!/usr/bin/env bash
# `exorehab map` on a tiny grid (OP, 2 steps): map.csv has the documented columns and one row
# per cell, the infeasible cell is classified without a walk, no temporary file is left, the
# grid is printed, python/plot_map.py draws it; bad lists and strategies are refused with a
# message and write nothing.
set -euo pipefail

bin="${EXOREHAB_BIN:?EXOREHAB_BIN must point to the exorehab executable}"
source_dir="${EXOREHAB_SOURCE_DIR:?EXOREHAB_SOURCE_DIR must point to the repository}"
python=/usr/bin/python3
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

out="$work/map"
"$bin" map --strategy op --magnitudes 1.0,2.0 --durations 600 --steps 2 -o "$out" \
  >"$work/stdout.txt" 2>"$work/stderr.txt" \
  || { echo "map failed:"; cat "$work/stdout.txt" "$work/stderr.txt"; exit 1; }
grep -q "^op: S stable" "$work/stdout.txt" || { echo "no grid printed:"; cat "$work/stdout.txt"; exit 1; }
if ls -a "$out" | grep -q '\.tmp'; then echo "temporary file left:"; ls -a "$out"; exit 1; fi

"$python" - "$out/map.csv" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
header = ["strategy", "magnitude", "duration_ms", "outcome", "steps_completed",
          "steps_completed_alone", "max_help_force_N", "mean_single_support_s",
          "max_reference_cop_outside_m"]
assert list(rows[0].keys()) == header, list(rows[0].keys())
assert len(rows) == 2, rows
by = {float(r["magnitude"]): r for r in rows}
assert by[2.0]["outcome"] == "infeasible", by[2.0]   # 2.0 x 0.6 s > 0.9 s of path
assert by[2.0]["steps_completed"] == "0"
assert by[1.0]["outcome"] in ("stable", "stable_with_help", "fall"), by[1.0]
assert all(r["strategy"] == "op" and float(r["duration_ms"]) == 600 for r in rows)
PY

if "$python" -c "import matplotlib" 2>/dev/null; then
  "$python" "$source_dir/python/plot_map.py" "$out" -o "$work/map.png" >/dev/null
  test -s "$work/map.png" || { echo "plot_map.py wrote no PNG"; exit 1; }
  if "$python" "$source_dir/python/plot_map.py" "$work/nowhere" -o "$work/x.png" 2>/dev/null; then
    echo "plot_map.py accepted a missing map"; exit 1
  fi
fi

refuse() {  # refuse DESCRIPTION ARGS...: non-zero exit, a message naming it, nothing written
  local what="$1"; shift
  local dir="$work/refused"
  rm -rf "$dir"
  if "$bin" map "$@" -o "$dir" >"$work/out.txt" 2>&1; then
    echo "accepted $what: $*"; cat "$work/out.txt"; exit 1
  fi
  test -s "$work/out.txt" || { echo "no message for $what"; exit 1; }
  if [ -e "$dir/map.csv" ]; then echo "$what wrote map.csv"; exit 1; fi
}
refuse "a word in the magnitudes" --magnitudes 1.0,abc
refuse "a negative duration" --durations 600,-300
refuse "an empty list" --magnitudes ""
refuse "an unknown strategy" --strategy sometimes
refuse "a zero help cap" --help-force 0
refuse "a bad shard" --shard 2/2

# The map is a campaign over its grid: shards merged give the map of one run; a rerun on the
# same directory resumes (nothing left to do); another grid in that directory is refused.
grid=(--strategy both --magnitudes 0.6,1.0,2.0 --durations 300,600 --steps 2)
"$bin" map "${grid[@]}" -o "$work/whole" --jobs 2 >/dev/null 2>&1 || { echo "whole map failed"; exit 1; }
for i in 0 1 2; do
  "$bin" map "${grid[@]}" -o "$work/part$i" --shard "$i/3" --jobs 1 >"$work/part$i.txt" 2>&1 \
    || { echo "shard $i/3 failed"; cat "$work/part$i.txt"; exit 1; }
done
grep -q "? not run here" "$work/part0.txt" || { echo "a shard's grid does not mark others' cells"; exit 1; }
"$bin" map merge "$work/part0" "$work/part1" "$work/part2" -o "$work/merged" >/dev/null \
  || { echo "map merge failed"; exit 1; }
cmp "$work/whole/map.csv" "$work/merged/map.csv" || { echo "shards + merge differ from one map"; exit 1; }
"$bin" map "${grid[@]}" -o "$work/whole" --jobs 2 >"$work/again.txt" 2>&1
grep -q "resumed: 12 of 12 cells were already done" "$work/again.txt" \
  || { echo "no resume:"; cat "$work/again.txt"; exit 1; }
if "$bin" map --strategy op --magnitudes 0.8 --durations 300 --steps 2 -o "$work/whole" \
     >"$work/other.txt" 2>&1; then
  echo "a map of another grid was accepted into an existing map directory"; exit 1
fi
grep -q "holds another map" "$work/other.txt" || { cat "$work/other.txt"; exit 1; }
echo "map_cli: ok"
