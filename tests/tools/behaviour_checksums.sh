#!/usr/bin/env bash
# Behaviour checksums of the walk controller: md5 of what a set of walks and a small stability
# map write, with every timing figure removed (those change from run to run; nothing else does,
# the walks being deterministic for a seed). Run it before and after a change to the controller
# and compare with tests/tools/behaviour_checksums.txt: a refactoring must leave every line equal.
# That file holds the shipped defaults' checksums; behaviour_checksums_paper_settings.txt holds
# those of the controller YAML with the paper's `target_time: path_speed` and no take-off wait
# (`take_off.max_wait: 0`), recorded before the walk controller was restructured and equal after
# it, with the 1 cm polygon margin of that time (`polygon_margin: {forward: 0.01, lateral: 0.01}`;
# not re-checked since the default became 3 cm, nor since `pace_max` became 1.4 (it was 3.0):
# the walks read the binary's configs/).
#
#   tests/tools/behaviour_checksums.sh [EXOREHAB_BIN] > checksums.txt
#
# Not a ctest (tests/scripts/*.sh are): it takes a few minutes and runs at most two walks at a time.
# Covers both strategies on every pace of README's walk table (seed 1, 10 steps), two simulated
# patients (6 steps), OP with the planned double support and OP planning from the estimate on two
# paces, and `exorehab map` on a 2 x 2 grid of 4-step walks.
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
source_dir=$(cd "$here/../.." && pwd)
bin=${1:-${EXOREHAB_BIN:-$source_dir/build/exorehab}}
bin=$(cd "$(dirname "$bin")" && pwd)/$(basename "$bin")
# Columns the log gained after the baseline was recorded (state the controller already had, now
# written out): left out of the log's checksum so that the baseline still applies.
added_columns="force_left force_right sole_left_z sole_right_z hazards fall_warning band_count
band_gap_min band_gap_max step_offset_x step_offset_y observed_torque observed_hip_torque
patient_hip_torque"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
max_jobs=2  # the machine's two cores are shared: never more than two walks at a time

# md5 of a CSV without the named columns (matched by the header).
csv_md5_without() {
  local file=$1
  shift
  awk -F, -v drop="$*" '
    NR == 1 { n = split(drop, names, " "); for (i = 1; i <= NF; ++i) for (j = 1; j <= n; ++j)
                if ($i == names[j]) skip[i] = 1 }
    { line = ""; first = 1
      for (i = 1; i <= NF; ++i) if (!(i in skip)) { line = line (first ? "" : ",") $i; first = 0 }
      print line }' "$file" | md5sum | cut -d' ' -f1
}

# Outcome and steps completed of a summary.json (what a changed checksum did to the walk).
summary_outcome() {
  /usr/bin/python3 -c 'import json, sys; s = json.load(open(sys.argv[1]))
print("%s %d/%d" % (s["outcome"], s["steps_completed"], s["steps_planned"]))' "$1"
}

# md5 of summary.json without its timing keys.
summary_md5() {
  /usr/bin/python3 - "$1" <<'PY' | md5sum | cut -d' ' -f1
import json, sys
summary = json.load(open(sys.argv[1]))
for key in ("wall_time_s", "realtime_factor", "tick_us"):
    summary.pop(key, None)
print(json.dumps(summary, sort_keys=True, indent=1))
PY
}

# Controller YAML variants: the shipped file with one key changed.
sed 's/^double_support: nominal /double_support: planned /' \
  "$source_dir/configs/controller.yaml" > "$work/planned_ds.yaml"
grep -q '^double_support: planned' "$work/planned_ds.yaml"

# name|arguments of `exorehab walk` (seed 1 everywhere).
walks=()
for strategy in op tr; do
  for pace in nominal square:0.8,600 square:0.6,900 square:0.4,900 square:1.3,400 \
    square:1.6,300; do
    walks+=("$strategy $pace|--strategy $strategy --pace $pace --steps 10")
  done
  walks+=("$strategy patient:1.2|--strategy $strategy --pace patient:1.2 --steps 6")
  walks+=("$strategy patient:0.7,1.1|--strategy $strategy --pace patient:0.7,1.1 --steps 6")
done
for pace in nominal square:0.6,900; do
  walks+=("op $pace planned-ds|--strategy op --pace $pace --steps 10 --config $work/planned_ds.yaml")
  walks+=("op $pace estimated-start|--strategy op --pace $pace --steps 10 --planning-start estimated")
done

run_walk() {
  local index=$1 spec=$2
  local args=${spec#*|}
  # shellcheck disable=SC2086
  "$bin" walk $args --seed 1 -o "$work/walk-$index" > "$work/walk-$index.out" 2>&1 ||
    { echo "walk $index failed: $args" >&2; cat "$work/walk-$index.out" >&2; return 1; }
}

pids=()
for i in "${!walks[@]}"; do
  run_walk "$i" "${walks[$i]}" &
  pids+=($!)
  if ((${#pids[@]} >= max_jobs)); then
    wait "${pids[0]}"
    pids=("${pids[@]:1}")
  fi
done
for pid in "${pids[@]}"; do wait "$pid"; done

for i in "${!walks[@]}"; do
  name=${walks[$i]%%|*}
  printf '%-40s log.csv      %s\n' "walk $name" \
    "$(csv_md5_without "$work/walk-$i/log.csv" solve_us tick_us $added_columns)"
  printf '%-40s summary.json %s  %s\n' "walk $name" "$(summary_md5 "$work/walk-$i/summary.json")" \
    "$(summary_outcome "$work/walk-$i/summary.json")"
done

"$bin" map --magnitudes 0.6,1.3 --durations 300,600 --steps 4 --seed 1 --jobs "$max_jobs" \
  -o "$work/map" > "$work/map.out" 2>&1 || { cat "$work/map.out" >&2; exit 1; }
printf '%-40s map.csv      %s\n' "map 0.6,1.3 x 300,600 ms, 4 steps" \
  "$(md5sum < "$work/map/map.csv" | cut -d' ' -f1)"
