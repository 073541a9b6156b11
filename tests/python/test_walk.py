"""Walks from Python: the same summary and log as `exorehab walk` on the same inputs, with every
option of the command."""
import numpy as np
import pytest

import exorehab
from conftest import assert_same_log, read_log_csv, read_summary, without_timing


def cli_walk(run_cli, directory, strategy, pace, *flags):
    run_cli("walk", "--strategy", strategy, "--pace", pace, *flags, "-o", directory)
    return read_summary(directory / "summary.json"), read_log_csv(directory / "log.csv")


def test_a_walk_equals_the_commands(run_cli, tmp_path):
    summary, log = cli_walk(run_cli, tmp_path / "cli", "op", "square:0.6,900", "--steps", 2,
                            "--seed", 3)
    run = exorehab.walk("op", "square:0.6,900", steps=2, seed=3)
    assert without_timing(run.summary) == without_timing(summary)
    assert_same_log(run.log, log)
    assert run.outcome == summary["outcome"] and run.ticks == len(log["time"])
    records = run.log_records()
    assert records.dtype.names == tuple(exorehab.WalkRun.columns)
    assert np.array_equal(records["sigma"], log["sigma"])
    assert records["phase"].tolist() == log["phase"].tolist()


def test_every_walk_option_gives_the_commands_walk(run_cli, source_dir, tmp_path):
    configs = source_dir / "configs"
    options = dict(steps=2, mass=70.0, height=1.72, plant_mass=73.0, plant_height=1.74,
                   help_force=15.0, planning_start="estimated",
                   config=str(configs / "controller.yaml"), gait_config=str(configs / "gait.yaml"),
                   model_config=str(configs / "model.yaml"),
                   sim_config=str(configs / "simulator.yaml"), set=["exo.sole.friction=0.9"],
                   seed=5, step_push=["1,0.4,0.1,30,-10", (0, 0.6, 0.05, -20, 0)])
    flags = ["--steps", 2, "--mass", 70.0, "--height", 1.72, "--plant-mass", 73.0,
             "--plant-height", 1.74, "--help-force", 15.0, "--planning-start", "estimated",
             "--config", options["config"], "--gait-config", options["gait_config"],
             "--model-config", options["model_config"], "--sim-config", options["sim_config"],
             "--set", "exo.sole.friction=0.9", "--seed", 5,
             "--step-push", "1,0.4,0.1,30,-10", "--step-push", "0,0.6,0.05,-20,0"]
    summary, log = cli_walk(run_cli, tmp_path / "cli", "op", "patient:1.2,0.9", *flags)
    run = exorehab.walk("op", "patient:1.2,0.9", output=str(tmp_path / "py"), **options)
    assert without_timing(run.summary) == without_timing(summary)
    assert_same_log(run.log, log)
    # The run directory written from Python is the command's, timing aside.
    assert_same_log(read_log_csv(tmp_path / "py" / "log.csv"), log)
    for name in ("controller.yaml", "simulator.yaml"):
        assert (tmp_path / "py" / name).read_text() == (tmp_path / "cli" / name).read_text()
    # The options reached the walk: the setup records them, the log shows the patient.
    setup = summary["setup"]
    assert setup["plant_mass_kg"] == 73.0 and setup["patient_mass_kg"] == 70.0
    assert setup["planning_start"] == "estimated" and setup["seed"] == 5
    assert setup["help_force_cap_N"] == 15.0
    assert np.max(run.log["patient_torque"]) > 0

    # noiseless, with the time-rescaling baseline.
    summary, log = cli_walk(run_cli, tmp_path / "quiet", "tr", "nominal", "--steps", 2,
                            "--noiseless")
    run = exorehab.walk("tr", steps=2, noiseless=True)
    assert without_timing(run.summary) == without_timing(summary)
    assert_same_log(run.log, log)


def test_bad_options_are_refused_before_the_walk(tmp_path):
    with pytest.raises(ValueError, match="unknown walk option 'stepz'"):
        exorehab.walk("op", stepz=2)
    with pytest.raises(ValueError, match="--pace"):
        exorehab.walk("op", "sqare:0.6,900", steps=2)
    with pytest.raises(ValueError, match="--strategy"):
        exorehab.walk("xx", steps=2)
    with pytest.raises(ValueError, match="steps: expected 1..1000"):
        exorehab.walk("op", steps=0)
    with pytest.raises(ValueError, match="STEP must be a whole number"):
        exorehab.walk("op", steps=2, step_push=["5,0.5,0.1,10,0"])
    with pytest.raises(ValueError, match="planning_start"):
        exorehab.walk("op", steps=2, planning_start="later")
    blocker = tmp_path / "file"
    blocker.write_text("")
    with pytest.raises(ValueError, match="not a directory"):
        exorehab.walk("op", steps=2, output=str(blocker))
