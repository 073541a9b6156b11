#!/usr/bin/env bash
# exorehab bench push on a coarse grid (--max 1200 --resolution 600 --sweep 600): the sweep
# agrees with the bisection, which walks the same pushes (a walk is deterministic: the same push,
# the same outcome); the text and the JSON report the same margins; a bad --config is refused
# with a message naming the file.
set -euo pipefail

bin="${EXOREHAB_BIN:?EXOREHAB_BIN must point to the exorehab executable}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

"$bin" bench push --max 1200 --resolution 600 --sweep 600 --jobs 2 --json >"$work/push.json" \
  || { echo "bench push --json failed"; exit 1; }
"$bin" bench push --max 1200 --resolution 600 --jobs 2 >"$work/push.txt" \
  || { echo "bench push failed"; exit 1; }
/usr/bin/python3 - "$work/push.json" "$work/push.txt" <<'PY'
import json, sys
result = json.load(open(sys.argv[1]))
text = open(sys.argv[2]).read().splitlines()
assert text[1] == "strategy | forward | backward | left | right", text
rows = {line.split(" | ")[0]: line.split(" | ")[1:] for line in text[2:4]}
margins = result["margins_N"]
assert set(margins) == set(rows) == {"op", "tr"}, (margins.keys(), rows.keys())
for strategy, cells in margins.items():
    assert list(cells) == ["backward", "forward", "left", "right"], cells.keys()
    for i, direction in enumerate(["forward", "backward", "left", "right"]):
        cell = cells[direction]
        swept = cell["swept_completed"]
        assert set(swept) == {"600", "1200"}, swept
        # The bisection walks 0 N, then 1200 N, then 600 N when 1200 N does not complete.
        if cell["completes_at_max"]:
            assert swept["1200"], (strategy, direction, cell)
            assert rows[strategy][i] == ">= 1200"
        elif cell["falls_unpushed"]:
            assert rows[strategy][i] == "falls unpushed"
        else:
            assert not swept["1200"], (strategy, direction, cell)
            assert cell["bisected_N"] == (600 if swept["600"] else 0), (strategy, direction, cell)
            assert rows[strategy][i] == "%d" % cell["bisected_N"], (rows[strategy][i], cell)
PY

rc=0
"$bin" bench push --config "$work/missing.yaml" >"$work/err.txt" 2>&1 || rc=$?
[ "$rc" -ne 0 ] || { echo "a missing --config was accepted"; exit 1; }
grep -q "missing.yaml" "$work/err.txt" || { echo "no mention of the file:"; cat "$work/err.txt"; exit 1; }
echo "bench push: sweep and bisection agree"
