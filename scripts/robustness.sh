#!/usr/bin/env bash
# Robustness set of README "What it measures today": fourteen patient/pace variants, each walked
# with OP and with TR (10 steps) for every sensor-noise seed in SEEDS (default "1"), one line per
# walk and a count per strategy.
#   [SEEDS="1 2 3"] [EXTRA="--sim-config FILE ..."] scripts/robustness.sh [EXOREHAB_BIN] [OUT_DIR]
# EXTRA: more `exorehab walk` options for every walk (e.g. another simulator or controller YAML).
# Walks run two at a time; every walk is deterministic, so the table is reproducible.
set -euo pipefail
bin="${1:-build/exorehab}"
out="${2:-runs/robustness}"
[[ -x "$bin" ]] || { echo "robustness.sh: no executable at $bin (make build first)" >&2; exit 2; }
mkdir -p "$out"
variants=(
  "nominal|"
  "mass65|--mass 65"
  "mass85|--mass 85"
  "height165|--height 1.65"
  "height185|--height 1.85"
  "plant85|--plant-mass 85"
  "help20|--help-force 20"
  "pace40|--pace square:0.4,900"
  "pace60|--pace square:0.6,900"
  "pace80|--pace square:0.8,600"
  "mass85_pace60|--mass 85 --pace square:0.6,900"
  "height165_pace60|--height 1.65 --pace square:0.6,900"
  "pace130|--pace square:1.3,400"
  "pace160|--pace square:1.6,300"
)
seeds=(${SEEDS:-1})
jobs=()
for seed in "${seeds[@]}"; do
  for strategy in op tr; do
    for v in "${variants[@]}"; do
      jobs+=("$seed|$strategy|$v")
    done
  done
done
run_one() {
  IFS='|' read -r seed strategy name flags <<<"$1"
  local dir="$out/${strategy}_${name}_seed${seed}"
  # shellcheck disable=SC2086
  "$bin" walk --strategy "$strategy" $flags ${EXTRA:-} --seed "$seed" -o "$dir" >"$dir.stdout" 2>&1 || true
}
export -f run_one
export bin out EXTRA
printf '%s\n' "${jobs[@]}" | xargs -P 2 -I{} bash -c 'run_one "$@"' _ {}
for strategy in op tr; do
  done_count=0
  total=0
  for seed in "${seeds[@]}"; do
  for v in "${variants[@]}"; do
    name="${v%%|*}"
    total=$((total + 1))
    summary="$out/${strategy}_${name}_seed${seed}/summary.json"
    if [[ -f "$summary" ]]; then
      line=$(/usr/bin/python3 -c 'import json,sys; s=json.load(open(sys.argv[1])); print(s["outcome"], s["steps_completed"], "u*_out=%.3f" % s["max_reference_cop_outside_m"])' "$summary")
    else
      line="error (see $out/${strategy}_${name}_seed${seed}.stdout)"
    fi
    [[ "$line" == completed* ]] && done_count=$((done_count + 1))
    printf '%-3s %-18s seed %-3s %s\n' "$strategy" "$name" "$seed" "$line"
  done
  done
  echo "$strategy: $done_count of $total completed"
done
