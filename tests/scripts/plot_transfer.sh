#!/usr/bin/env bash
# python/plot_transfer.py on a short walk: it writes a PNG that is not blank (several distinct
# colours), and refuses with exit status 2 and a message a missing run directory and --last 0.
set -euo pipefail

bin="${EXOREHAB_BIN:?EXOREHAB_BIN must point to the exorehab executable}"
source_dir="${EXOREHAB_SOURCE_DIR:?EXOREHAB_SOURCE_DIR must point to the repository}"
python=/usr/bin/python3
script="$source_dir/python/plot_transfer.py"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

if ! "$python" -c "import matplotlib, numpy" 2>/dev/null; then
  echo "SKIP: $python lacks matplotlib or numpy (Debian: python3-matplotlib python3-numpy)"
  exit 0
fi

run="$work/walk"
"$bin" walk --strategy op --steps 3 --pace patient:1.2 -o "$run" >"$work/walk.txt"
"$python" "$script" "$run" -o "$work/transfer.png" --last 2 >"$work/out.txt" 2>&1 \
  || { echo "plot_transfer.py failed:"; cat "$work/out.txt"; exit 1; }
"$python" - "$work/transfer.png" <<'PY' || exit 1
import sys
import matplotlib.image
import numpy as np
image = matplotlib.image.imread(sys.argv[1])
colours = np.unique((image[..., :3] * 255).round().astype(np.uint8).reshape(-1, 3), axis=0)
if image.shape[0] < 300 or image.shape[1] < 300 or len(colours) < 8:
    sys.exit(f"{sys.argv[1]}: {image.shape[1]}x{image.shape[0]} px, {len(colours)} colours: blank?")
PY
for args in "$work/none" "$run --last 0"; do
  rc=0
  # shellcheck disable=SC2086
  "$python" "$script" $args -o "$work/x.png" >"$work/err.txt" 2>&1 || rc=$?
  if [ "$rc" -ne 2 ] || ! grep -q "^plot_transfer: " "$work/err.txt"; then
    echo "'$args': exit status $rc, expected 2 with a message:"; cat "$work/err.txt"; exit 1
  fi
done
echo "plot_transfer.sh: ok"
