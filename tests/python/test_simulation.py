"""A walk stepped from Python: with no action it is `exorehab walk`'s walk bit for bit; a pace
ratio set from Python reproduces the command's pre-recorded pace; the patient's joint torques
move the leg as physics says they should."""
import numpy as np
import pytest

import exorehab
from conftest import assert_same_log, read_log_csv, without_timing

STEPS = 2
SEED = 2


def run_to_the_end(sim, action=lambda obs: {}):
    obs, info = sim.reset()
    while True:
        obs, terminated, truncated, info = sim.step(**action(obs))
        if terminated or truncated:
            return obs, terminated, truncated, info


def test_without_action_the_steps_are_the_commands_walk(run_cli, tmp_path):
    run_cli("walk", "--strategy", "op", "--pace", "square:1.3,400", "--steps", STEPS,
            "--seed", SEED, "-o", tmp_path)
    sim = exorehab.Simulation("op", "square:1.3,400", steps=STEPS, seed=SEED)
    obs, terminated, truncated, info = run_to_the_end(sim)
    log = read_log_csv(tmp_path / "log.csv")
    assert terminated and not truncated and not obs["fallen"]
    assert info["steps_completed"] == STEPS and sim.ticks == len(log["time"])
    result = sim.result()
    assert_same_log(result.log, log)
    assert without_timing(result.summary)["outcome"] == "completed"
    with pytest.raises(RuntimeError, match="call reset"):
        sim.step()


def test_a_pace_set_from_python_is_the_commands_pace(run_cli):
    """The square pace of `--pace square:0.6,900`, computed in Python each tick: 0.6 during the
    first 900 ms after each take-off (the tick at which the step index changes), 1 otherwise."""
    magnitude, duration = 0.6, 0.9
    reference = exorehab.walk("op", f"square:{magnitude},{duration * 1e3:g}", steps=STEPS,
                              seed=SEED)
    state = {"step": -1, "take_off": 0.0}

    def square(obs):
        ratio = magnitude if obs["time"] - state["take_off"] < duration else 1.0
        return {"pace_ratio": ratio}

    sim = exorehab.Simulation("op", "nominal", steps=STEPS, seed=SEED)
    obs, info = sim.reset()
    while sim.running:
        # The ratio is computed from the sensors' time before the tick, the take-off time
        # updated from the tick's log after it (the order of the walk loop).
        obs, terminated, truncated, info = sim.step(**square(obs))
        if obs["step"] != state["step"] and obs["step"] >= 0:
            state["take_off"] = obs["tick_time"]
        state["step"] = obs["step"]
    assert_same_log(sim.result().log, reference.log)
    # And it differs from the nominal pace: the action was used.
    nominal = exorehab.walk("op", steps=STEPS, seed=SEED)
    assert len(nominal.log["time"]) != len(reference.log["time"])


def swing_hip(obs, names):
    swing = "right" if obs["support"] == "left" else "left"
    return names.index(f"{swing}_hip_flexion")


def test_patient_torques_drive_the_swing_leg():
    """Pace 'estimate': eq. (2) reads v_t from the swing leg. A patient who pushes the swing hip
    forward (flexion) makes v_t larger than one who holds it back (extension)."""
    names = exorehab.Simulation.joint_names
    mean_v_t = {}
    for torque in (+12.0, -12.0):
        sim = exorehab.Simulation("op", "estimate", steps=1, seed=SEED)
        obs, info = sim.reset()
        v_t, applied = [], []
        while sim.running and len(v_t) < 500:  # the first 0.5 s of the single support
            tau = np.zeros(12)
            if obs["phase"] == "single_support":
                tau[swing_hip(obs, names)] = torque
            obs, terminated, truncated, info = sim.step(patient_torques=tau)
            if obs["phase"] == "single_support":
                v_t.append(obs["v_t"])
                applied.append(obs["patient_torque"])
        assert len(v_t) == 500
        assert np.array_equal(applied[-1], tau)  # the torques of the last tick were applied
        row = sim.result().log
        assert row["patient_torque"][-1] == abs(torque)  # the log records their largest
        mean_v_t[torque] = np.mean(v_t)
    assert mean_v_t[+12.0] > mean_v_t[-12.0] + 0.05


def test_reset_replays_the_walk_and_the_seed_changes_the_noise():
    sim = exorehab.Simulation("tr", "nominal", steps=1, seed=SEED)

    def first_ticks(**reset):
        obs, info = sim.reset(**reset)
        readings = [obs["joint_position"].copy()]
        for _ in range(20):
            obs, *_ = sim.step()
            readings.append(obs["joint_position"].copy())
        return np.array(readings)

    first = first_ticks()
    assert np.array_equal(first_ticks(), first)
    assert np.array_equal(first_ticks(seed=SEED), first)
    assert not np.array_equal(first_ticks(seed=SEED + 1), first)
    assert sim.ticks == 20 and sim.time == pytest.approx(20 * sim.control_period)


def test_bad_actions_are_named():
    sim = exorehab.Simulation("op", steps=1)
    sim.reset()
    with pytest.raises(ValueError, match="patient_torques: expected 12 numbers"):
        sim.step(patient_torques=np.zeros(6))
    with pytest.raises(ValueError, match="not finite"):
        sim.step(patient_torques=np.full(12, np.nan))
