#!/usr/bin/env bash
# `exorehab campaign` with every fault family on (a tiny variant of configs/campaigns/faults.yaml):
# cases.csv carries the drawn faults, summary.json counts each family apart, and a case's
# replay.sh carries its faults (the replayed walk's log equals the campaign's).
set -euo pipefail
bin=${EXOREHAB_BIN:?}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "campaign_faults: $*" >&2; exit 1; }

cat >"$work/spec.yaml" <<'YAML'
name: faults-tiny
cases: 6
seed: 11
steps: 3
strategies: [op]
faults:
  sensor: {probability: 1, start_time: {uniform: [0.5, 2]}}
  actuator: {probability: 0.5, start_time: {uniform: [0.5, 2]}}
  ground: {probability: 0.5, bump_step: {uniform: [1, 2]}}
  model: {probability: 0.5}
YAML
"$bin" campaign "$work/spec.yaml" -o "$work/out" --jobs 2 --keep-logs >"$work/out.txt" 2>&1 \
  || { cat "$work/out.txt"; fail "campaign failed"; }
grep -q "^faults: sensor" "$work/out.txt" || { cat "$work/out.txt"; fail "no fault rows"; }

/usr/bin/python3 - "$work/out" <<'PY'
import csv, json, sys
d = sys.argv[1]
rows = list(csv.DictReader(open(d + "/cases.csv")))
assert len(rows) == 6, len(rows)
assert all(r["sensor_fault"] != "none" for r in rows), "probability 1: every case has a sensor fault"
kinds = {r["sensor_fault"] for r in rows}
assert len(kinds) >= 2, kinds
for r in rows:
    if r["ground_fault"] == "bump":
        assert 0.01 <= float(r["bump_height_m"]) <= 0.02, r["bump_height_m"]
    if r["model_fault"] == "1":
        assert abs(float(r["thigh_length_change"])) <= 0.05
s = json.load(open(d + "/summary.json"))
faults = s["strategies"]["op"]["classes"]["faults"]
assert faults["sensor"]["walks"] == 6, faults["sensor"]
for family in ("none", "sensor", "actuator", "ground", "model", "push"):
    t = faults[family]
    assert t["completed"] + t["stopped_safely"] + t["fell"] + t["incomplete"] + t["errors"] == t["walks"], t
    assert sum(t["outcomes"].values()) == t["walks"], t
PY

# Each case's run directory (--keep-logs) replays alone with its faults, bit for bit.
replayed=0
for run in "$work"/out/runs/case-*; do
  [ -s "$run/log.csv" ] || continue
  grep -q "faults:" "$run/simulator.yaml" || fail "$run/simulator.yaml has no faults"
  PATH="$(dirname "$bin"):$PATH" sh "$run/replay.sh" >/dev/null || fail "replay.sh of $run failed"
  cut -d, -f1-33,36- "$run/log.csv" >"$work/a.csv"
  cut -d, -f1-33,36- "$run/replay/log.csv" >"$work/b.csv"
  cmp -s "$work/a.csv" "$work/b.csv" || fail "replay of $run differs from the campaign's walk"
  replayed=$((replayed + 1))
  [ "$replayed" -ge 2 ] && break
done
[ "$replayed" -ge 1 ] || fail "no run directory replayed"

# Bad fault keys: refused, naming the key.
printf 'cases: 2\nfaults: {sensor: {kind: gps}}\n' >"$work/bad.yaml"
if "$bin" campaign "$work/bad.yaml" -o "$work/bad" >"$work/bad.out" 2>&1; then fail "accepted kind gps"; fi
grep -q "faults.sensor.kind" "$work/bad.out" || { cat "$work/bad.out"; fail "no key in message"; }
echo "campaign_faults: ok"
