#!/usr/bin/env bash
# `exorehab view` live under a virtual X display (Xvfb, started here when there is no DISPLAY):
# it opens its window, runs the walk for --duration simulated seconds at real time (the wall
# clock it took is at least that long), draws frames at about the asked rate, and handles the
# keys pressed at given times (+ twice: effort x1.20; an arrow: one push). Without a display it
# refuses with a message saying how to get one.
set -euo pipefail

bin="${EXOREHAB_BIN:?EXOREHAB_BIN must point to the exorehab executable}"
work="$(mktemp -d)"
xvfb_pid=""
cleanup() {
  if [ -n "$xvfb_pid" ]; then kill "$xvfb_pid" 2>/dev/null || true; fi
  rm -rf "$work"
}
trap cleanup EXIT

if ! env -u DISPLAY "$bin" view --duration 1 >"$work/err.txt" 2>&1; then
  grep -q "xvfb-run" "$work/err.txt" || { echo "no display: no message"; cat "$work/err.txt"; exit 1; }
else
  echo "view ran without a display"; exit 1
fi

if [ -z "${DISPLAY:-}" ]; then
  command -v Xvfb >/dev/null || { echo "SKIP: no DISPLAY and no Xvfb (Debian: xvfb)"; exit 77; }
  for n in $(seq 90 120); do  # a free display number
    if [ ! -e "/tmp/.X$n-lock" ] && [ ! -e "/tmp/.X11-unix/X$n" ]; then break; fi
  done
  Xvfb ":$n" -screen 0 1024x768x24 -nolisten tcp >"$work/xvfb.txt" 2>&1 &
  xvfb_pid=$!
  export DISPLAY=":$n"
  for _ in $(seq 50); do [ -e "/tmp/.X11-unix/X$n" ] && break; sleep 0.1; done
  [ -e "/tmp/.X11-unix/X$n" ] || { echo "Xvfb did not start:"; cat "$work/xvfb.txt"; exit 1; }
fi

duration=3 fps=20
start=$(date +%s.%N)
"$bin" view --strategy op --steps 2 --duration $duration --fps $fps --window-width 480 --window-height 320 \
  --press 1.0:plus --press 1.1:plus --press 1.5:left >"$work/view.txt" 2>&1 \
  || { echo "view failed:"; cat "$work/view.txt"; exit 1; }
end=$(date +%s.%N)
cat "$work/view.txt"
summary="$(grep '^view: op, ' "$work/view.txt")" || { echo "no summary line"; exit 1; }
/usr/bin/python3 - "$summary" "$duration" "$fps" "$start" "$end" <<'PY'
import re, sys
line, duration, fps, start, end = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4]), float(sys.argv[5])
m = re.search(r"([\d.]+) s simulated in ([\d.]+) s, (\d+) frames, (\d+) pushes, effort x([\d.]+)", line)
if not m:
    sys.exit(f"unreadable summary: {line}")
simulated, wall, frames, pushes, effort = float(m[1]), float(m[2]), int(m[3]), int(m[4]), float(m[5])
if abs(simulated - duration) > 0.01:
    sys.exit(f"simulated {simulated} s, asked {duration} s")
if wall < 0.95 * simulated or float(end) - float(start) < simulated:
    sys.exit(f"faster than real time: {simulated} s simulated in {wall} s")
# One frame per 1/fps of simulated time at most; a loaded machine may draw fewer, but not < 1/4.
if not (0.25 * duration * fps <= frames <= duration * fps + 1):
    sys.exit(f"{frames} frames for {duration} s at {fps} frames/s")
if pushes != 1 or abs(effort - 1.2) > 1e-9:
    sys.exit(f"keys: {pushes} pushes (expected 1), effort x{effort} (expected x1.20)")
print(f"view_live: ok ({frames} frames, {wall} s wall for {simulated} s)")
PY
