#!/usr/bin/env bash
# `exorehab plan`: a stream of JSON lines in, one answer per problem out, in order, flushed per
# line; malformed lines answered "invalid" with a message, the stream going on.
set -euo pipefail

bin="${EXOREHAB_BIN:?EXOREHAB_BIN must point to the exorehab executable}"
python=/usr/bin/python3
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

sole='"polygon": [-0.057, 0.293, -0.061, 0.061]'
# A nominal LIP step with the CoP at the ankle: c(t) = C sinh(omega (t - T/2)), T = 0.9 s.
step='"omega": 3.4, "x0": [-0.1, 0.0, 0.37345, 0.0], "xf": [0.1, 0.0, 0.37345, 0.0]'

cat >"$work/in.jsonl" <<EOF
{"omega": 3.4, "x0": [0, 0, 0, 0], "xf": [0, 0, 0, 0], $sole, "target_time": 0.8, "samples": 5}
this is not json

{$step, $sole, "target_time": 0.05}
{$step, $sole, "target_time": 0.9, "remaining_path": 0.6, "horizon": 3}
{"omega": 3.4, "x0": [0.5, 0, 2.0, 0], "xf": [0.1, 0, 0.2, 0], $sole, "target_time": 0.8}
{"omega": 3.4, "x0": [0, 0, 0, 0], $sole, "target_time": 0.8}
{"omega": 3.4, "x0": [0, 0, 0], "xf": [0, 0, 0, 0], $sole, "target_time": 0.8}
{"omega": 3.4, "x0": [0, 0, 0, 0], "xf": [0, 0, 0, 0], $sole, "target_time": 0.8, "speed": 1}
{"omega": NaN, "x0": [0, 0, 0, 0], "xf": [0, 0, 0, 0], $sole, "target_time": 0.8}
{"omega": -1.0, "x0": [0, 0, 0, 0], "xf": [0, 0, 0, 0], $sole, "target_time": 0.8}
{"omega": 3.4, "x0": [0, 0, 0, 0], "xf": [0, 0, 0, 0], $sole, "target_time": 0.8, "samples": 1}
{$step, $sole, "target_time": 2.0, "samples": 9}
EOF

"$bin" plan <"$work/in.jsonl" >"$work/out.jsonl"

"$python" - "$work/out.jsonl" <<'EOF'
import json, math, sys

lines = open(sys.argv[1]).read().splitlines()
answers = [json.loads(line) for line in lines]  # every line is one JSON object
assert len(answers) == 12, f"expected 12 answers (empty line skipped), got {len(answers)}"

STATUSES = {"granted", "overridden", "infeasible", "invalid"}
for i, a in enumerate(answers):
    for key in ("status", "time", "intervals", "cost", "message"):
        assert key in a, f"answer {i} lacks {key}: {a}"
    assert a["status"] in STATUSES, a
    assert math.isfinite(a["time"]) and math.isfinite(a["cost"]), a

def check_plan(a, n):
    assert a["status"] in ("granted", "overridden"), a
    T = a["time"]
    assert any(lo - 1e-9 <= T <= hi + 1e-9 for lo, hi in a["intervals"]), a
    assert a["cost"] >= 0.0, a
    assert len(a["t"]) == len(a["u"]) == len(a["c"]) == n, a
    assert a["t"][0] == 0.0 and a["t"][-1] == T, a["t"]
    assert all(b > x for x, b in zip(a["t"], a["t"][1:])), a["t"]
    for ux, uy in a["u"]:
        assert -0.057 - 1e-9 <= ux <= 0.293 + 1e-9 and -0.061 - 1e-9 <= uy <= 0.061 + 1e-9, a["u"]

# 0: standing still at the ankle, granted, with 5 samples at rest.
a = answers[0]
assert a["status"] == "granted", a
assert abs(a["time"] - 0.8) < 1e-12 and a["message"] == "", a
check_plan(a, 5)
assert all(abs(v) < 1e-9 for c in a["c"] for v in c), a["c"]

# 1: not JSON.
assert answers[1]["status"] == "invalid" and "not JSON" in answers[1]["message"], answers[1]

# 2: the step asked in 0.05 s: too fast, overridden to the nearest feasible duration.
a = answers[2]
assert a["status"] == "overridden", a
assert a["time"] > 0.05 and a["message"], a
assert not any(lo <= 0.05 <= hi for lo, hi in a["intervals"]), a

# 3: the nominal step in its nominal time, with the velocity band v = 0.6 / T over TT.
a = answers[3]
assert a["status"] == "granted" and abs(a["time"] - 0.9) < 1e-12, a
assert all(hi <= 3.0 + 1e-9 for _, hi in a["intervals"]), a
assert "band" in a and len(a["band"]) >= 1, a
for vlo, vhi in a["band"]:
    assert 0.0 < vlo <= vhi, a["band"]
assert any(vlo - 1e-9 <= 0.6 / 0.9 <= vhi + 1e-9 for vlo, vhi in a["band"]), a["band"]
assert "t" not in a, a

# 4: DCM far ahead of the sole: the CoM cannot be brought back.
a = answers[4]
assert a["status"] == "infeasible" and a["intervals"] == [] and a["time"] == 0.0, a

# 5-8: malformed lines name what is wrong.
expect = {5: 'missing key "xf"', 6: '"x0" must be an array of 4 numbers, got 3 elements',
          7: 'unknown key "speed"', 8: "NaN", 10: '"samples"'}
for i, text in expect.items():
    assert answers[i]["status"] == "invalid", answers[i]
    assert text in answers[i]["message"], (text, answers[i])

# 9: well-formed but omega <= 0: the planner says invalid, with a message.
assert answers[9]["status"] == "invalid" and answers[9]["message"], answers[9]

# 11: the step with samples, at a slower pace than nominal.
a = answers[11]
check_plan(a, 9)
(cx0, cy0), (cxf, cyf) = a["c"][0], a["c"][-1]
assert abs(cx0 + 0.1) < 1e-9 and abs(cy0) < 1e-9, a["c"]   # starts at x0
assert abs(cxf - 0.1) < 1e-6 and abs(cyf) < 1e-6, a["c"]   # ends at xf
EOF

# One answer per line, flushed at once: an interactive client gets its answer before sending
# the next problem (a buffered writer would block here until stdin closes).
"$python" - "$bin" <<'EOF'
import json, select, subprocess, sys

line = ('{"omega": 3.4, "x0": [0, 0, 0, 0], "xf": [0, 0, 0, 0], '
        '"polygon": [-0.057, 0.293, -0.061, 0.061], "target_time": 0.8}\n')
p = subprocess.Popen([sys.argv[1], "plan"], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                     text=True)
try:
    for _ in range(3):
        p.stdin.write(line)
        p.stdin.flush()
        ready, _, _ = select.select([p.stdout], [], [], 30)
        assert ready, "no answer within 30 s: output is not flushed per line"
        assert json.loads(p.stdout.readline())["status"] == "granted"
finally:
    p.stdin.close()
    assert p.wait(timeout=30) == 0
EOF

echo "plan_cli: ok"
