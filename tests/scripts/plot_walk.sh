#!/usr/bin/env bash
# python/plot_walk.py on a short `exorehab walk` run: it writes a non-empty PNG (whole walk and
# --step 0), leaves no temporary file next to it, and refuses a missing run directory, a run
# directory without summary.json and a step no run reaches with exit status 2.
set -euo pipefail

bin="${EXOREHAB_BIN:?EXOREHAB_BIN must point to the exorehab executable}"
source_dir="${EXOREHAB_SOURCE_DIR:?EXOREHAB_SOURCE_DIR must point to the repository}"
python=/usr/bin/python3
script="$source_dir/python/plot_walk.py"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

if ! "$python" -c "import matplotlib, numpy" 2>/dev/null; then
  echo "SKIP: $python lacks matplotlib or numpy (Debian: python3-matplotlib python3-numpy)"
  exit 0
fi

run="$work/op"
"$bin" walk --strategy op --steps 2 -o "$run" >"$work/walk.txt"

is_png() {  # non-empty, starts with the PNG signature
  test -s "$1" && [ "$(head -c 8 "$1" | od -An -tx1 | tr -d ' \n')" = "89504e470d0a1a0a" ]
}

"$python" "$script" "$run" -o "$work/walk.png" >"$work/out.txt" 2>&1 \
  || { echo "plot_walk.py failed:"; cat "$work/out.txt"; exit 1; }
is_png "$work/walk.png" || { echo "no PNG written to $work/walk.png"; ls -la "$work"; exit 1; }

"$python" "$script" "$run" -o "$work/step0.png" --step 0 --title "step 0" >"$work/out.txt" 2>&1 \
  || { echo "plot_walk.py --step 0 failed:"; cat "$work/out.txt"; exit 1; }
is_png "$work/step0.png" || { echo "no PNG written to $work/step0.png"; exit 1; }

if ls -A "$work" | grep -q '\.tmp$'; then echo "temporary file left in $work:"; ls -A "$work"; exit 1; fi

expect_usage_error() {  # expect_usage_error DESCRIPTION ARGS...: exit status 2, a message
  local what="$1"; shift
  local rc=0
  "$python" "$script" "$@" >"$work/err.txt" 2>&1 || rc=$?
  if [ "$rc" -ne 2 ]; then echo "$what: exit status $rc, expected 2"; cat "$work/err.txt"; exit 1; fi
  grep -q "plot_walk" "$work/err.txt" || { echo "$what: no message"; cat "$work/err.txt"; exit 1; }
}

expect_usage_error "missing run dir" "$work/no-such-run" -o "$work/missing.png"
test ! -e "$work/missing.png" || { echo "a PNG was written for a missing run dir"; exit 1; }

mkdir "$work/no-summary"
cp "$run/log.csv" "$work/no-summary/"
expect_usage_error "run dir without summary.json" "$work/no-summary" -o "$work/bad.png"
expect_usage_error "step beyond the walk" "$run" -o "$work/bad.png" --step 50
test ! -e "$work/bad.png" || { echo "a PNG was written for a refused input"; exit 1; }

echo "plot_walk: ok"
