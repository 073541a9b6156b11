#!/usr/bin/env bash
# `exorehab walk`: a short walk writes RUN_DIR/log.csv (header with the documented columns, one
# well-formed row per tick) and RUN_DIR/summary.json (parses, has the documented keys), with no
# temporary file left; a bad flag, pace or YAML is refused with a message and writes nothing; a
# walk killed (SIGKILL) at random moments leaves no file that looks complete but is not.
# Whether the walk completes is not asserted here (the controller's own tests do that).
set -euo pipefail

bin="${EXOREHAB_BIN:?EXOREHAB_BIN must point to the exorehab executable}"
python=/usr/bin/python3
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

run="$(mktemp -d -p "$work")"
"$bin" walk --strategy op --steps 2 -o "$run" >"$work/stdout.txt"
grep -q "outcome:" "$work/stdout.txt" || { echo "no human summary:"; cat "$work/stdout.txt"; exit 1; }
test -s "$run/log.csv" || { echo "log.csv missing or empty"; exit 1; }
test -s "$run/summary.json" || { echo "summary.json missing or empty"; exit 1; }
if ls "$run" | grep -q '\.tmp'; then echo "temporary file left in $run:"; ls "$run"; exit 1; fi

"$python" - "$run" <<'EOF'
import csv, json, math, os, sys

run = sys.argv[1]
with open(os.path.join(run, "log.csv"), newline="") as f:
    rows = list(csv.reader(f))
header, body = rows[0], rows[1:]
required = ["time", "phase", "support", "step", "sigma", "sigma_ref", "v_t", "sigma_ref_rate",
            "T_t", "T_opt", "band_min", "band_max", "com_x", "com_y", "com_vx", "com_vy",
            "xi_x", "xi_y", "xi_ref_x", "xi_ref_y", "com_ref_x", "com_ref_y", "cop_x", "cop_y",
            "u_d_x", "u_d_y", "u_ref_x", "u_ref_y", "polygon_x_min", "polygon_x_max",
            "polygon_y_min", "polygon_y_max", "planner_status", "solve_us", "tick_us",
            "help_force", "fallen"]
missing = [c for c in required if c not in header]
assert not missing, f"log.csv header lacks {missing}: {header}"
assert header[:len(required)] == required, f"columns out of order: {header}"
assert len(body) > 100, f"only {len(body)} ticks"
col = {name: i for i, name in enumerate(header)}
words = {"phase", "support", "planner_status", "tick_status"}
for n, row in enumerate(body, start=2):
    assert len(row) == len(header), f"log.csv line {n}: {len(row)} fields, header has {len(header)}"
    for name, i in col.items():
        if name not in words:
            float(row[i])  # every other field is a number
    assert row[col["phase"]] in ("single_support", "double_support"), row
    assert row[col["support"]] in ("left", "right"), row
    assert row[col["planner_status"]] in ("granted", "overridden", "infeasible", "invalid",
                                          "none"), row
    if row[col["phase"]] == "single_support":
        assert row[col["planner_status"]] != "none", f"line {n}: a single support planned nothing"
    assert row[col["fallen"]] in ("0", "1"), row
times = [float(r[col["time"]]) for r in body]
assert all(b > a for a, b in zip(times, times[1:])), "time does not increase"

with open(os.path.join(run, "summary.json")) as f:
    s = json.load(f)
for key in ("outcome", "strategy", "pace", "steps_completed", "steps_planned",
            "single_support_durations_s", "max_reference_cop_outside_m",
            "end_of_step_com_error_m", "tick_us", "fall_reason", "fall_time_s",
            "simulated_time_s", "wall_time_s", "realtime_factor", "max_help_force_N"):
    assert key in s, f"summary.json lacks {key}: {s}"
assert s["outcome"] in ("completed", "fell", "incomplete"), s
assert s["strategy"] == "op" and s["pace"] == "nominal", s
assert s["steps_planned"] == 2, s
assert 0 <= s["steps_completed"] <= 2, s
for key in ("min", "mean", "p99", "max"):
    assert isinstance(s["tick_us"][key], (int, float)), s["tick_us"]
assert s["tick_us"]["min"] <= s["tick_us"]["mean"] <= s["tick_us"]["max"], s["tick_us"]
assert (s["fall_reason"] is None) == (s["outcome"] != "fell"), s
assert math.isclose(s["simulated_time_s"], times[-1] + 0.001, abs_tol=0.01), (s, times[-1])
assert s["max_help_force_N"] == 0.0, s  # help is off by default
EOF

# Refused before anything runs: non-zero exit, a message on stderr, nothing written.
refuse() {
  local what="$1"
  shift
  local out="$work/refused"
  rm -rf "$out"
  if "$bin" walk "$@" -o "$out" >"$work/r.out" 2>"$work/r.err"; then
    echo "accepted $what: $*"
    exit 1
  fi
  if ! test -s "$work/r.err"; then
    echo "no message for $what"
    exit 1
  fi
  if test -e "$out"; then
    echo "$what wrote $out"
    exit 1
  fi
}
refuse "a bad strategy" --strategy xx
refuse "a missing strategy" --steps 2
refuse "a bad square pace" --strategy op --pace square:abc
refuse "a square pace without duration" --strategy op --pace square:0.5
refuse "a missing pace file" --strategy op --pace /nonexistent
printf 'time_s,ratio\n0,1\n0.5,zero\n' >"$work/pace.csv"
refuse "a malformed pace file" --strategy op --pace "$work/pace.csv"
printf 'time_s,ratio\n0,1\n0.5,0.8abc\n' >"$work/pace_trailing.csv"  # read as 0.8 before
refuse "a pace row with trailing characters" --strategy op --pace "$work/pace_trailing.csv"
grep -q "0.8abc" "$work/r.err" || { echo "message does not quote the row:"; cat "$work/r.err"; exit 1; }
refuse "a bad planning start" --strategy op --planning-start sometimes
refuse "a negative help force" --strategy op --help-force -1
refuse "an unknown flag" --strategy op --speed 2
refuse "zero steps" --strategy op --steps 0
refuse "a bad model override" --strategy op --set patient.mas=70
refuse "an out-of-range mass" --strategy op --mass -5
refuse "an unknown fault key" --strategy op --fault sensors.gps=1
grep -q "faults.sensors.gps" "$work/r.err" || { echo "message does not name the fault key:"; cat "$work/r.err"; exit 1; }
refuse "a fault out of range" --strategy op --fault sensors.latency_ticks=5
refuse "a fault on no joint" --strategy op --fault actuators.torque_loss.joint=left_elbow
refuse "a plant override of no key" --strategy op --plant-set exo.thigh=0.4
refuse "a stop before the walk" --strategy op --stop-at -1
printf 'admittance_x:\n  kq: 1\n' >"$work/bad_controller.yaml"
refuse "an unknown controller key" --strategy op --config "$work/bad_controller.yaml"
grep -q "admittance_x.kq" "$work/r.err" || { echo "message does not name the key:"; cat "$work/r.err"; exit 1; }
printf 'pace_min: -1\n' >"$work/bad_range.yaml"
refuse "an out-of-range controller value" --strategy op --config "$work/bad_range.yaml"
grep -q "pace_min" "$work/r.err" || { echo "message does not name the key:"; cat "$work/r.err"; exit 1; }
refuse "a missing controller file" --strategy op --config "$work/none.yaml"
refuse "a missing gait file" --strategy op --gait-config "$work/none.yaml"
touch "$work/a_file"
if "$bin" walk --strategy op --steps 1 -o "$work/a_file" >/dev/null 2>"$work/r.err"; then
  echo "accepted a file as RUN_DIR"
  exit 1
fi

# The existing directory of the first run is left as it was by a refused run into it.
before="$(ls "$run")"
if "$bin" walk --strategy op --pace square:abc -o "$run" >/dev/null 2>&1; then
  echo "accepted square:abc"
  exit 1
fi
test "$(ls "$run")" = "$before" || { echo "a refused run changed $run"; exit 1; }

# SIGKILL at random moments: whatever a killed walk leaves never looks complete unless it is
# (run_files_check.py), and an uninterrupted walk over the debris is the fresh walk. The kills
# fall between 80 % of a walk and a bit past its end, where its files are written.
check="$(dirname "$0")/run_files_check.py"
killed="$work/killed"
start_ns=$(date +%s%N)
"$bin" walk --strategy op --steps 2 -o "$work/fresh" >/dev/null
walk_ms=$(( ($(date +%s%N) - start_ns) / 1000000 ))
for attempt in 1 2 3 4 5 6; do
  delay_ms=$(( walk_ms * (80 + RANDOM % 26) / 100 ))
  "$bin" walk --strategy op --steps 2 -o "$killed" >/dev/null 2>&1 &
  pid=$!
  sleep "$(( delay_ms / 1000 )).$(printf '%03d' $(( delay_ms % 1000 )))"
  kill -9 "$pid" 2>/dev/null || true
  wait "$pid" 2>/dev/null || true
  left=$("$python" "$check" "$killed") || { ls -l "$killed"; echo "kill $attempt after $delay_ms ms"; exit 1; }
  echo "walk killed after $delay_ms of $walk_ms ms: $(ls "$killed" 2>/dev/null | tr '\n' ' ')($left)"
done
"$bin" walk --strategy op --steps 2 -o "$killed" >/dev/null
"$python" "$check" "$killed" --complete >/dev/null || { ls -l "$killed"; exit 1; }
# Timing columns apart (solve_us, tick_us), the same walk.
cut -d, -f1-33,36- "$work/fresh/log.csv" >"$work/fresh.csv"
cut -d, -f1-33,36- "$killed/log.csv" >"$work/resumed.csv"
cmp -s "$work/fresh.csv" "$work/resumed.csv" || { echo "walk after kills differs from a fresh one"; exit 1; }
echo "walk_cli: ok"
