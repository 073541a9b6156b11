#!/usr/bin/env bash
# scripts/segment_lengths.py on a 1 x 1 grid (no error, one noise seed): the table has its header,
# one row and one cell, the walk with the configured segment lengths completes (1/0/0/0), and a
# bad --errors, --seeds, binary or walk (an unreadable --config) is refused with exit status 2
# and a message naming it.
set -euo pipefail

bin="${EXOREHAB_BIN:?EXOREHAB_BIN must point to the exorehab executable}"
source_dir="${EXOREHAB_SOURCE_DIR:?EXOREHAB_SOURCE_DIR must point to the repository}"
python=/usr/bin/python3
script="$source_dir/scripts/segment_lengths.py"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

"$python" "$script" --exorehab "$bin" --errors 0 --seeds 1 --jobs 1 >"$work/out.txt" 2>&1 \
  || { echo "segment_lengths.py failed:"; cat "$work/out.txt"; exit 1; }
grep -q '^op, 10-step nominal walks, 1 noise seeds per cell' "$work/out.txt" \
  || { echo "no header line:"; cat "$work/out.txt"; exit 1; }
grep -qx '+0 | 1/0/0/0' "$work/out.txt" \
  || { echo "the walk without segment error did not complete alone:"; cat "$work/out.txt"; exit 1; }
[ "$(wc -l <"$work/out.txt")" -eq 3 ] || { echo "expected 3 lines:"; cat "$work/out.txt"; exit 1; }

expect_usage_error() {  # expect_usage_error DESCRIPTION WORD ARGS...: exit status 2, WORD said
  local what="$1" word="$2"; shift 2
  local rc=0
  "$python" "$script" "$@" >"$work/err.txt" 2>&1 || rc=$?
  if [ "$rc" -ne 2 ]; then echo "$what: exit status $rc, expected 2"; cat "$work/err.txt"; exit 1; fi
  grep -q -- "$word" "$work/err.txt" || { echo "$what: no mention of $word"; cat "$work/err.txt"; exit 1; }
}
expect_usage_error "errors not numbers" "--errors" --exorehab "$bin" --errors a,b
expect_usage_error "no seed" "--seeds" --exorehab "$bin" --seeds 0
expect_usage_error "no binary" "no exorehab binary" --exorehab "$work/missing"
expect_usage_error "a walk that errors" "cannot read" --exorehab "$bin" --errors 0 --seeds 1 \
  --config "$work/missing.yaml"
echo "segment_lengths.py: table and usage errors as documented"
