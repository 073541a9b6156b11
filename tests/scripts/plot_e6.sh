#!/usr/bin/env bash
# python/plot_e6.py on a short `exorehab walk --pace patient:...` run: it writes a PNG that is
# not blank (several distinct colours), leaves no temporary file next to it, and refuses with
# exit status 2 and a message a run without a simulated patient, a missing run directory and a
# run directory without log.csv.
set -euo pipefail

bin="${EXOREHAB_BIN:?EXOREHAB_BIN must point to the exorehab executable}"
source_dir="${EXOREHAB_SOURCE_DIR:?EXOREHAB_SOURCE_DIR must point to the repository}"
python=/usr/bin/python3
script="$source_dir/python/plot_e6.py"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

if ! "$python" -c "import matplotlib, numpy, yaml" 2>/dev/null; then
  echo "SKIP: $python lacks matplotlib, numpy or yaml (Debian: python3-matplotlib python3-numpy" \
       "python3-yaml)"
  exit 0
fi

run="$work/patient"
"$bin" walk --strategy op --steps 4 --pace patient:0.7,1.2 -o "$run" >"$work/walk.txt"

"$python" "$script" "$run" -o "$work/e6.png" --title "E6 test" >"$work/out.txt" 2>&1 \
  || { echo "plot_e6.py failed:"; cat "$work/out.txt"; exit 1; }
grep -q "wrote $work/e6.png" "$work/out.txt" || { echo "no 'wrote' line:"; cat "$work/out.txt"; exit 1; }

# A PNG with at least 8 distinct colours (a blank or failed drawing has one or two).
"$python" - "$work/e6.png" <<'EOF' || exit 1
import sys
import matplotlib.image
import numpy as np
path = sys.argv[1]
with open(path, "rb") as f:
    if f.read(8) != b"\x89PNG\r\n\x1a\n":
        sys.exit(f"{path}: not a PNG")
image = matplotlib.image.imread(path)
colours = np.unique((image[..., :3] * 255).round().astype(np.uint8).reshape(-1, 3), axis=0)
if image.shape[0] < 300 or image.shape[1] < 300 or len(colours) < 8:
    sys.exit(f"{path}: {image.shape[1]}x{image.shape[0]} px, {len(colours)} colour(s): blank?")
EOF

if ls -A "$work" | grep -q '\.tmp$'; then echo "temporary file left in $work:"; ls -A "$work"; exit 1; fi

expect_usage_error() {  # expect_usage_error DESCRIPTION PATTERN ARGS...: exit 2, message matches
  local what="$1" pattern="$2"; shift 2
  local rc=0
  "$python" "$script" "$@" >"$work/err.txt" 2>&1 || rc=$?
  if [ "$rc" -ne 2 ]; then echo "$what: exit status $rc, expected 2"; cat "$work/err.txt"; exit 1; fi
  grep -q "plot_e6: error: .*$pattern" "$work/err.txt" \
    || { echo "$what: no message matching '$pattern'"; cat "$work/err.txt"; exit 1; }
}

nominal="$work/nominal"
"$bin" walk --strategy op --steps 1 -o "$nominal" >"$work/walk.txt"
expect_usage_error "run without a patient pace" "not a simulated patient" "$nominal" -o "$work/bad.png"
expect_usage_error "missing run dir" "no such directory" "$work/no-such-run" -o "$work/bad.png"
mkdir "$work/no-log"
cp "$run/summary.json" "$work/no-log/"
expect_usage_error "run dir without log.csv" "no log.csv" "$work/no-log" -o "$work/bad.png"
test ! -e "$work/bad.png" || { echo "a PNG was written for a refused input"; exit 1; }

echo "plot_e6: ok"
