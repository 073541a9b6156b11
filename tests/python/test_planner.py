"""The planner from Python: the same answers as `exorehab plan`, and plans that obey the
pendulum they plan for."""
import json
import math

import numpy as np
import pytest

import exorehab

SOLE = [-0.057, 0.293, -0.061, 0.061]  # support polygon [m]
# (x0, xf, polygon, target_time, omega, remaining_path): overridden (README's example), granted,
# a lateral step, infeasible (the end state lies beyond what any duration reaches), invalid.
PROBLEMS = [
    ([-0.1, 0.0, 0.37345, 0.0], [0.1, 0.0, 0.37345, 0.0], SOLE, 0.3, 3.4, 0.6),
    ([-0.1, 0.0, 0.37345, 0.0], [0.1, 0.0, 0.37345, 0.0], SOLE, 0.8, 3.4, 0.6),
    ([-0.05, 0.03, 0.3, -0.1], [0.12, -0.02, 0.35, 0.05], SOLE, 0.6, 3.1, None),
    ([-0.1, 0.0, 0.37345, 0.0], [3.0, 0.0, 0.0, 0.0], SOLE, 0.8, 3.4, 0.6),
    ([-0.1, 0.0, 0.37345, 0.0], [0.1, 0.0, 0.37345, 0.0], SOLE, 0.8, -1.0, None),
]
SAMPLES = 7


def problem_line(x0, xf, polygon, target_time, omega, remaining_path):
    problem = {"omega": omega, "x0": x0, "xf": xf, "polygon": polygon,
               "target_time": target_time, "samples": SAMPLES}
    if remaining_path is not None:
        problem["remaining_path"] = remaining_path
    return json.dumps(problem)


def solve(x0, xf, polygon, target_time, omega, remaining_path):
    return exorehab.plan(x0, xf, polygon, target_time, omega=omega,
                         remaining_path=remaining_path)


def test_answers_equal_those_of_the_command(run_cli):
    lines = "\n".join(problem_line(*p) for p in PROBLEMS) + "\n"
    answers = [json.loads(a) for a in run_cli("plan", stdin=lines).splitlines()]
    assert len(answers) == len(PROBLEMS)
    statuses = set()
    for problem, answer in zip(PROBLEMS, answers):
        plan = solve(*problem)
        statuses.add(plan.status)
        assert plan.as_dict(samples=SAMPLES) == answer  # floats bit-exact
        assert plan.status == answer["status"]
        assert plan.time == answer["time"]
        assert plan.intervals.tolist() == answer["intervals"]
        if "band" in answer:
            assert plan.band.tolist() == answer["band"]
        if answer["t"]:
            even = plan.sample_evenly(SAMPLES)
            assert even["t"].tolist() == answer["t"]
            assert even["u"].tolist() == answer["u"] and even["c"].tolist() == answer["c"]
        assert exorehab.answer_plan_line(problem_line(*problem)) == json.dumps(
            answer, separators=(",", ":"), ensure_ascii=False)
    assert statuses == {"granted", "overridden", "infeasible", "invalid"}


def test_the_plan_starts_at_x0_ends_at_xf_and_obeys_the_pendulum():
    x0, xf, polygon, target_time, omega, _ = PROBLEMS[2]
    plan = solve(*PROBLEMS[2])
    assert plan.status in ("granted", "overridden")
    t = np.linspace(0.0, plan.time, 2001)
    s = plan.sample(t)
    assert np.allclose(s["com"][0], x0[:2], atol=1e-12)
    assert np.allclose(s["com_velocity"][0], x0[2:], atol=1e-12)
    assert np.allclose(s["com"][-1], xf[:2], atol=plan.terminal_error + 1e-9)
    assert np.allclose(s["com_velocity"][-1], xf[2:], atol=1e-6)
    # LIP: c'' = omega^2 (c - u), by central differences of the sampled velocity.
    dt = t[1] - t[0]
    acceleration = (s["com_velocity"][2:] - s["com_velocity"][:-2]) / (2 * dt)
    expected = omega**2 * (s["com"][1:-1] - s["cop"][1:-1])
    # u* may jump where a bang-bang piece switches: skip the samples next to a jump.
    jump = np.any(np.abs(s["cop"][2:] - s["cop"][:-2]) > 1e-3, axis=1)
    assert jump.sum() <= 4
    assert np.allclose(acceleration[~jump], expected[~jump], atol=1e-5)
    # DCM: xi = c + c' / omega.
    assert np.allclose(s["dcm"], s["com"] + s["com_velocity"] / omega, atol=1e-12)
    # u* stays in the support polygon.
    assert np.all(s["cop"][:, 0] >= polygon[0] - 1e-12) and np.all(s["cop"][:, 0] <= polygon[1] + 1e-12)
    assert np.all(s["cop"][:, 1] >= polygon[2] - 1e-12) and np.all(s["cop"][:, 1] <= polygon[3] + 1e-12)


def test_the_band_is_the_remaining_path_over_the_feasible_durations():
    plan = solve(*PROBLEMS[0])
    remaining = PROBLEMS[0][5]
    expected = sorted([remaining / hi, remaining / lo] for lo, hi in plan.intervals)
    assert np.allclose(plan.band, expected, rtol=1e-12)
    # T_opt is the feasible duration nearest to the wish: the lower bound of TT here.
    assert plan.status == "overridden" and plan.time == plan.intervals[0, 0] > PROBLEMS[0][3]
    assert solve(*PROBLEMS[2]).band.shape == (0, 2)  # no remaining_path, no band


def test_a_granted_wish_is_planned_at_that_duration():
    plan = solve(*PROBLEMS[1])
    assert plan.status == "granted" and plan.time == PROBLEMS[1][3] and plan.message == ""


def test_bad_requests_name_the_field():
    with pytest.raises(ValueError, match=r'x0"\[1\] is not finite'):
        exorehab.plan([0.0, math.nan, 0.0, 0.0], [0.1, 0, 0, 0], SOLE, 0.5)
    with pytest.raises(ValueError, match="polygon: expected 4 numbers"):
        exorehab.plan([0.0] * 4, [0.1, 0, 0, 0], SOLE[:3], 0.5)
    with pytest.raises(ValueError, match="horizon"):
        exorehab.plan([0.0] * 4, [0.1, 0, 0, 0], SOLE, 0.5, horizon=-1.0)
    invalid = solve(*PROBLEMS[4])
    assert invalid.status == "invalid" and "omega" in invalid.message
    with pytest.raises(ValueError, match="no plan"):
        invalid.sample(0.0)
    with pytest.raises(ValueError, match=r"t must be in \[0, T_opt"):
        solve(*PROBLEMS[1]).sample(10.0)
