#!/usr/bin/env bash
# Videos of a walk, headless (OSMesa): `exorehab walk --video` and `exorehab render RUN_DIR`.
# ffprobe measures each video: H.264 at the asked size and frame rate, as many frames as the walk
# lasts at the asked speed (duration / speed x fps, to one frame). Decoded, no frame is blank,
# and the picture of the robot changes as it walks (the centre of the frame, where the tracked
# pelvis and the legs are, differs between frames half a second apart); the overlay colours are
# on the ground. Bad settings and a run without replay.csv are refused with a message.
set -euo pipefail

bin="${EXOREHAB_BIN:?EXOREHAB_BIN must point to the exorehab executable}"
python=/usr/bin/python3
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

for tool in ffmpeg ffprobe; do
  command -v "$tool" >/dev/null || { echo "SKIP: no $tool (Debian: ffmpeg; scripts/setup-deps.sh)"; exit 77; }
done
"$python" -c "import numpy" 2>/dev/null || { echo "SKIP: $python lacks numpy"; exit 77; }

width=320 height=240 fps=30
run="$work/walk"
if ! "$bin" walk --strategy op --steps 2 -o "$run" --video "$work/walk.mp4" --video-width $width \
  --video-height $height >"$work/walk.txt" 2>&1; then
  if grep -q "OSMesa could not" "$work/walk.txt"; then
    echo "SKIP: no OpenGL context from OSMesa here:"; cat "$work/walk.txt"; exit 77
  fi
  echo "walk --video failed:"; cat "$work/walk.txt"; exit 1
fi
for f in plant.xml replay.csv log.csv summary.json; do
  test -s "$run/$f" || { echo "walk did not write $f"; exit 1; }
done
"$bin" render "$run" -o "$work/slow.mp4" --speed 0.5 --width $width --height $height --fps 24 \
  >"$work/render.txt" 2>&1 || { echo "render failed:"; cat "$work/render.txt"; exit 1; }
if ls -A "$work" | grep -q 'tmp\|ffmpeg.log'; then echo "temporary file left:"; ls -A "$work"; exit 1; fi

# check_video FILE SPEED FPS
check_video() {
  local video="$1" speed="$2" rate="$3"
  ffprobe -v error -count_frames -select_streams v:0 -of json \
    -show_entries stream=codec_name,width,height,nb_read_frames,avg_frame_rate "$video" >"$work/probe.json"
  ffmpeg -v error -i "$video" -f rawvideo -pix_fmt rgb24 - >"$work/frames.rgb"
  "$python" - "$work/probe.json" "$work/frames.rgb" "$run/summary.json" "$run/replay.csv" \
    "$speed" "$rate" $width $height <<'PY'
import json, sys
import numpy as np
probe_path, frames_path, summary_path, replay_path, speed, rate, width, height = sys.argv[1:]
speed, rate, width, height = float(speed), float(rate), int(width), int(height)
stream = json.load(open(probe_path))["streams"][0]
if stream["codec_name"] != "h264" or (stream["width"], stream["height"]) != (width, height):
    sys.exit(f"video: {stream}, expected h264 {width} x {height}")
num, den = map(int, stream["avg_frame_rate"].split("/"))
if abs(num / den - rate) > 1e-6:
    sys.exit(f"frame rate {num}/{den}, expected {rate}")
# The walk's duration from its own replay (first to last sample) and, independently, summary.json.
times = np.loadtxt(replay_path, delimiter=",", skiprows=1, usecols=0)
walk = times[-1] - times[0]
simulated = json.load(open(summary_path))["simulated_time_s"]
if abs(walk - simulated) > 0.002:
    sys.exit(f"replay covers {walk:.3f} s, the walk lasted {simulated:.3f} s")
frames = int(stream["nb_read_frames"])
expected = simulated / speed * rate
if abs(frames - expected) > 1.5:
    sys.exit(f"{frames} frames, expected {expected:.1f} ({simulated:.3f} s at speed {speed}, {rate} fps)")
video = np.fromfile(frames_path, dtype=np.uint8).reshape(-1, height, width, 3).astype(float)
if video.shape[0] != frames:
    sys.exit(f"decoded {video.shape[0]} frames, ffprobe counted {frames}")
spread = video.reshape(frames, -1).std(axis=1)
if spread.min() < 10:
    sys.exit(f"frame {int(spread.argmin())} is blank (pixel standard deviation {spread.min():.1f})")
centre = video[:, height // 4: 3 * height // 4, width // 4: 3 * width // 4]
# Frame k shows the walk at times[0] + k * speed / rate; compare frames half a second of video
# apart where both show a single support (the legs swing there; the robot stands still at the end).
import csv
with open(sys.argv[3].replace("summary.json", "log.csv")) as f:
    ticks = [(float(row["time"]), row["phase"]) for row in csv.DictReader(f)]
tick_times = np.array([t for t, _ in ticks])
def swinging(k):
    i = min(int(np.searchsorted(tick_times, times[0] + k * speed / rate)), len(ticks) - 1)
    return ticks[i][1] == "single_support"
gap = max(1, int(0.5 * rate))
changes = [np.abs(centre[k + gap] - centre[k]).mean() for k in range(0, frames - gap)
           if swinging(k) and swinging(k + gap)]
moving = sum(c > 1.0 for c in changes)
if not changes or moving < 0.9 * len(changes):
    sys.exit(f"the robot's picture barely changes in single support: {np.round(changes, 2)}")
# The overlays: red (measured CoP) and green (u*) discs somewhere in the video. The measured CoP
# lies under a sole most of the walk (the foot hides its disc): seen between the feet in double
# support, and shaded there, so red is counted from r > 100 (about 60 pixels in the 2-step walk).
r, g, b = video[..., 0], video[..., 1], video[..., 2]
red = ((r > 100) & (r > g + 40) & (r > b + 40)).sum()
green = ((g > 120) & (g > r + 60) & (g > b + 60)).sum()
if red == 0 or green == 0:
    sys.exit(f"no overlay colour: {red} red and {green} green pixels")
print(f"{frames} frames (expected {expected:.1f}), spread >= {spread.min():.1f}, "
      f"{moving} of {len(changes)} half-second gaps in single support changed")
PY
}
check_video "$work/walk.mp4" 1 $fps || { echo "walk --video: bad video"; exit 1; }
check_video "$work/slow.mp4" 0.5 24 || { echo "render --speed 0.5: bad video"; exit 1; }

expect_refused() {  # expect_refused MESSAGE ARGS...
  local message="$1"; shift
  if "$bin" "$@" >"$work/err.txt" 2>&1; then echo "accepted: $*"; exit 1; fi
  grep -q "$message" "$work/err.txt" || { echo "no '$message' for $*:"; cat "$work/err.txt"; exit 1; }
}
expect_refused "speed must be" render "$run" -o "$work/bad.mp4" --speed 0
expect_refused "must be even" render "$run" -o "$work/bad.mp4" --width 321
expect_refused "does not exist" render "$work/none" -o "$work/bad.mp4"
mkdir "$work/old" && cp "$run/log.csv" "$run/summary.json" "$run/plant.xml" "$work/old/"
expect_refused "replay.csv" render "$work/old" -o "$work/bad.mp4"
test ! -e "$work/bad.mp4" || { echo "a video was written for a refused input"; exit 1; }
echo "render_video: ok"
