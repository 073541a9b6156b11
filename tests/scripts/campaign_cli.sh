#!/usr/bin/env bash
# `exorehab campaign` on the smoke spec: one run with 2 workers is the reference; then
#   - three shards merged give the same results (campaign_compare.py, timing apart);
#   - a run killed with SIGKILL at random moments, three times over, leaves no file that looks
#     complete but is not, and the rerun on the same directory ends with the reference's results;
#   - SIGINT stops a run with exit 130 and a message saying how to resume;
#   - on a pseudo-terminal the progress is a bar, elsewhere plain lines;
#   - a failed walk's run directory replays bit for bit with its replay.sh;
#   - bad specs and options are refused with a message naming what is wrong, writing nothing.
set -euo pipefail

bin="${EXOREHAB_BIN:?EXOREHAB_BIN must point to the exorehab executable}"
source_dir="${EXOREHAB_SOURCE_DIR:?EXOREHAB_SOURCE_DIR must point to the repository}"
python=/usr/bin/python3
spec="$source_dir/configs/campaigns/smoke.yaml"
compare="$source_dir/tests/scripts/campaign_compare.py"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

# Reference run (not a terminal: plain progress lines on stderr).
"$bin" campaign "$spec" -o "$work/ref" --jobs 2 >"$work/ref.out" 2>"$work/ref.err" \
  || { cat "$work/ref.out" "$work/ref.err"; fail "reference run"; }
grep -q "^campaign: 20/20 cases" "$work/ref.err" || { cat "$work/ref.err"; fail "no plain progress"; }
grep -q "^all " "$work/ref.out" || { cat "$work/ref.out"; fail "no summary table"; }
for f in spec.yaml controller.yaml simulator.yaml cases.csv summary.json; do
  test -s "$work/ref/$f" || fail "reference has no $f"
done
test "$(ls "$work/ref/cases" | wc -l)" -eq 20 || fail "expected 20 case records"
"$python" - "$work/ref" <<'PY'
import csv, json, sys
d = sys.argv[1]
rows = list(csv.DictReader(open(d + "/cases.csv")))
assert len(rows) == 40, len(rows)                       # 20 cases x (op, tr)
assert [r["strategy"] for r in rows[:2]] == ["op", "tr"]
for r in rows:
    assert r["outcome"] in ("completed", "stopped_safely", "fell", "incomplete"), r
    assert 60 <= float(r["mass_kg"]) <= 90 and 1.6 <= float(r["height_m"]) <= 1.9, r
    assert len(r["efforts"].split(";")) == 3, r
s = json.load(open(d + "/summary.json"))
assert s["cases_done"] == 20 and s["complete"], s
for name in ("op", "tr"):
    o = s["strategies"][name]["overall"]
    assert o["walks"] == 20 and o["completed"] + o["stopped_safely"] + o["fell"] + o["incomplete"] + o["errors"] == 20
    lo, hi = o["wilson95"]
    assert lo <= o["completion_rate"] <= hi, o
    effort = s["strategies"][name]["classes"]["effort"]
    assert sum(c["walks"] for c in effort.values()) == 20, effort
assert s["timing"]["walks_run"] == 40, s["timing"]
# Throughput in ten-step walks counts the steps the walks completed, from cases.csv.
t = s["timing"]
steps = sum(int(r["steps_completed"]) for r in rows)
assert t["steps_run"] == steps, (t, steps)
minutes = t["wall_time_s"] * t["jobs"] / 60.0
assert abs(t["ten_step_walks_per_core_minute"] - steps / 10.0 / minutes) < 1e-6 * (1 + steps), t
# The balance threshold: OP completes 19 of these 20 walks with the shipped controller YAML
# (TR 14; 20 and 15 before the noise generator changed: case 13, a plant 6 % heavier than the
# belief, falls warned in its third step); fewer than 19 is a regression of the controller, not
# noise (the walks are deterministic for the spec's seed).
op = s["strategies"]["op"]["overall"]["completed"]
assert op >= 19, f"OP completed {op} of 20 smoke walks (threshold 19)"
PY

# Shards 0/3, 1/3, 2/3, then merge: the same results as one run.
for i in 0 1 2; do
  "$bin" campaign "$spec" -o "$work/shard$i" --jobs 1 --shard "$i/3" >/dev/null 2>&1 \
    || fail "shard $i/3"
done
"$bin" campaign merge "$work/shard0" "$work/shard1" "$work/shard2" -o "$work/merged" \
  >"$work/merge.out" || fail "merge"
"$python" "$compare" "$work/ref" "$work/merged" || fail "shards + merge differ from one run"

# SIGKILL at random moments, each resumed run killed again, then a last resume: after every kill
# no file looks complete unless it is (run_files_check.py: case records, the failed walks' run
# directories, cases.csv and summary.json), no worker outlives its parent, and the last resume
# ends with the reference's results and no temporary left.
check="$source_dir/tests/scripts/run_files_check.py"
kept=0
for attempt in 1 2 3; do
  "$bin" campaign "$spec" -o "$work/killed" --jobs 2 >/dev/null 2>&1 &
  pid=$!
  sleep "$(( RANDOM % 4 + 1 )).$(( RANDOM % 10 ))"
  kill -9 "$pid" 2>/dev/null || true
  wait "$pid" 2>/dev/null || true
  sleep 0.5
  pgrep -f "campaign $spec -o $work/killed" >/dev/null && fail "workers outlived their parent"
  left=$("$python" "$check" "$work/killed") || fail "kill $attempt left a broken file"
  kept=$(ls "$work/killed/cases" 2>/dev/null | grep -c '^case-[0-9]*\.json$' || true)
  echo "kill $attempt: $kept of 20 cases kept ($left)"
done
"$bin" campaign "$spec" -o "$work/killed" --jobs 2 >"$work/resume.out" 2>/dev/null \
  || fail "resume"
if [ "$kept" -gt 0 ]; then
  grep -q "resumed: $kept of 20 cases were already done" "$work/resume.out" \
    || { cat "$work/resume.out"; fail "resume did not skip the kept cases"; }
fi
"$python" "$check" "$work/killed" --complete >/dev/null || fail "the resumed run is not clean"
"$python" "$compare" "$work/ref" "$work/killed" || fail "resumed run differs from one run"

# SIGINT: exit 130 and how to resume.
"$bin" campaign "$spec" -o "$work/interrupted" --jobs 2 >/dev/null 2>"$work/int.err" &
pid=$!
sleep 2
kill -INT "$pid"
status=0
wait "$pid" || status=$?
if [ "$status" -ne 130 ]; then
  grep -q "20/20" "$work/int.err" || { cat "$work/int.err"; fail "SIGINT gave exit $status"; }
else
  grep -q "run the same command again to resume" "$work/int.err" || fail "no resume message"
fi

# A pseudo-terminal gets the progress bar.
script -qec "'$bin' campaign '$spec' -o '$work/tty' --jobs 2" /dev/null >"$work/tty.txt" 2>&1 \
  || { cat "$work/tty.txt"; fail "run on a pseudo-terminal"; }
grep -q $'\r\[#' "$work/tty.txt" || { cat -A "$work/tty.txt" | head; fail "no progress bar on a tty"; }
grep -q "falls: op" "$work/tty.txt" || fail "the progress bar does not count falls"

# A failed walk's run directory replays bit for bit (timing columns apart).
for dir in "$work"/ref/runs/case-*; do
  [ -e "$dir" ] || continue
  test -s "$dir/summary.json" -a -s "$dir/replay.sh" -a -s "$dir/simulator.yaml" \
    || fail "$dir lacks its summary, replay.sh or simulator.yaml"
  index=$(basename "$dir" | cut -d- -f2)
  # --logged-cases 10 of 20 cases: every second case keeps its failed walks' tick logs.
  if (( 10#$index % 2 == 0 )); then test -s "$dir/log.csv" || fail "$dir has no log.csv"
  else test ! -e "$dir/log.csv" || fail "$dir should have no log.csv"; fi
done
run=$(dirname "$(ls "$work"/ref/runs/case-*/log.csv 2>/dev/null | head -1)" 2>/dev/null || true)
if [ -n "$run" ] && [ "$run" != . ]; then
  PATH="$(dirname "$bin"):$PATH" sh "$run/replay.sh" >/dev/null || fail "replay.sh failed"
  cut -d, -f1-33,36- "$run/log.csv" >"$work/a.csv"
  cut -d, -f1-33,36- "$run/replay/log.csv" >"$work/b.csv"
  cmp -s "$work/a.csv" "$work/b.csv" || fail "replay of $run differs from the campaign's walk"
else
  echo "no failed walk in the smoke campaign: replay not checked"
fi

# Bad input: a message naming the problem, nothing written.
expect_refused() {
  local pattern="$1"; shift
  if "$bin" "$@" >"$work/bad.out" 2>&1; then fail "accepted: $*"; fi
  grep -q -- "$pattern" "$work/bad.out" || { cat "$work/bad.out"; fail "no '$pattern' for: $*"; }
}
printf 'cases: 5\npatient: {mass: {uniform: [90, 60]}}\n' >"$work/bad.yaml"
expect_refused "patient.mass.uniform" campaign "$work/bad.yaml" -o "$work/bad"
printf 'cases: 5\nsteps: 2\npush: {step: 4}\n' >"$work/bad2.yaml"
expect_refused "push.step" campaign "$work/bad2.yaml" -o "$work/bad"
expect_refused "cannot read" campaign "$work/missing.yaml" -o "$work/bad"
expect_refused "shard" campaign "$spec" -o "$work/bad" --shard 3/3
test ! -e "$work/bad" || fail "a refused campaign wrote $work/bad"
# Resuming into a directory of another campaign is refused.
sed 's/^seed: 7/seed: 8/' "$spec" >"$work/other.yaml"
expect_refused "holds another campaign" campaign "$work/other.yaml" -o "$work/ref"
# python/plot_campaign_heights.py: its bands count every OP case of the run, its Wilson interval
# matches the closed form at a known point, and a missing campaign is refused.
"$python" - "$source_dir/python" "$work/ref" <<'PY' || fail "plot_campaign_heights.py bands"
import csv, sys
sys.path.insert(0, sys.argv[1])
import plot_campaign_heights as p
bands = p.read_bands(sys.argv[2], "op", 0.05)
rows = [r for r in csv.DictReader(open(sys.argv[2] + "/cases.csv")) if r["strategy"] == "op"]
assert sum(n for _, n in bands.values()) == len(rows), bands
assert sum(c for c, _ in bands.values()) == sum(r["outcome"] == "completed" for r in rows)
low, high = p.wilson(8, 10)  # 8 of 10: [0.490, 0.943] (Wilson 1927, z = 1.96)
assert abs(low - 0.4902) < 1e-3 and abs(high - 0.9433) < 1e-3, (low, high)
PY
"$python" "$source_dir/python/plot_campaign_heights.py" "$work/ref=smoke" -o "$work/h.png" >/dev/null \
  || fail "plot_campaign_heights.py"
test -s "$work/h.png" || fail "plot_campaign_heights.py wrote no PNG"
if "$python" "$source_dir/python/plot_campaign_heights.py" "$work/nowhere" -o "$work/x.png" 2>/dev/null; then
  fail "plot_campaign_heights.py accepted a missing campaign"
fi
echo "campaign_cli: ok"
