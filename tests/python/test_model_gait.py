"""The model generator and the nominal gait from Python: the same MJCF as `exorehab model`, the
same samples as `exorehab gait`, and figures that agree with each other."""
import csv

import numpy as np
import pytest

import exorehab

PATIENT = dict(mass=68.0, height=1.70)


def test_the_mjcf_is_the_one_the_command_writes(run_cli, tmp_path):
    path = tmp_path / "model.xml"
    run_cli("model", "--mass", PATIENT["mass"], "--height", PATIENT["height"],
            "--set", "exo.sole.friction=0.8", "-o", path)
    model = exorehab.generate_model(**PATIENT, set=["exo.sole.friction=0.8"])
    assert model.mjcf == path.read_text()
    assert model.mass == PATIENT["mass"] and model.height == PATIENT["height"]
    written = tmp_path / "again.xml"
    model.write(str(written))
    assert written.read_text() == model.mjcf


def test_the_summary_adds_up():
    summary = exorehab.generate_model(**PATIENT).summary()
    assert summary["total_mass_kg"] == pytest.approx(
        summary["exoskeleton_mass_kg"] + summary["patient_mass_kg"], rel=1e-12)
    assert summary["patient_mass_kg"] == pytest.approx(PATIENT["mass"], rel=1e-6)
    # The exoskeleton's segments are adjusted to the patient's.
    assert summary["thigh_length_m"] == pytest.approx(summary["patient_thigh_length_m"], rel=0.1)
    heavier = exorehab.generate_model(mass=PATIENT["mass"] + 10, height=PATIENT["height"]).summary()
    assert heavier["patient_mass_kg"] - summary["patient_mass_kg"] == pytest.approx(10, rel=1e-6)


def test_bad_model_keys_are_named():
    with pytest.raises(ValueError, match="no.such.key"):
        exorehab.generate_model(set=["no.such.key=1"])


def read_gait_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def test_the_gait_is_the_one_the_command_writes(run_cli, tmp_path):
    path = tmp_path / "gait.csv"
    run_cli("gait", "--steps", 2, "--step-length", 0.25, "--single-support", 0.9,
            "--mass", PATIENT["mass"], "--height", PATIENT["height"],
            "--set", "swing.clearance=0.05", "-o", path)
    gait = exorehab.nominal_gait(steps=2, step_length=0.25, single_support=0.9, **PATIENT,
                                 set=["swing.clearance=0.05"])
    header, rows = read_gait_csv(path)
    samples = gait.samples
    assert len(rows) == len(samples["time"]) == gait.configurations.shape[0]
    column = {name: i for i, name in enumerate(header)}

    def numbers(name):
        return np.array([float(r[column[name]]) for r in rows])

    # The CSV prints time with 6 decimals and the rest with 9 significant digits.
    assert np.allclose(samples["time"], numbers("time"), rtol=0, atol=5e-7)
    assert [r[column["phase"]] for r in rows] == samples["phase"].tolist()
    assert [r[column["support"]] for r in rows] == samples["support"].tolist()
    assert [int(r[column["step"]]) for r in rows] == samples["step"].tolist()
    for name, array in (("com", samples["com"]), ("left_foot", samples["left_foot"]),
                        ("right_foot", samples["right_foot"])):
        for i, axis in enumerate("xyz"):
            assert np.allclose(array[:, i], numbers(f"{name}_{axis}"), rtol=1e-8, atol=1e-12)
    for i, axis in enumerate("xy"):
        assert np.allclose(samples["cop"][:, i], numbers(f"cop_{axis}"), rtol=1e-8, atol=1e-12)
    for j, name in enumerate(gait.joint_names):
        assert np.allclose(samples["joints"][:, j], numbers(name), rtol=1e-8, atol=1e-12)
    # The joints of the configurations are the joint columns.
    assert np.array_equal(gait.configurations[:, 7:], samples["joints"])
    written = tmp_path / "again.csv"
    gait.write_csv(str(written))
    assert written.read_text() == path.read_text()


def test_the_gait_keeps_its_timing():
    gait = exorehab.nominal_gait(steps=3, single_support=0.8, **PATIENT)
    steps = gait.steps
    assert len(steps) == 3
    for step in steps:
        assert step["touch_down_s"] - step["take_off_s"] == pytest.approx(0.8, abs=1e-9)
        assert step["path_length_rad"] > 0
    assert [s["support"] for s in steps[:2]] in (["left", "right"], ["right", "left"])
    samples = gait.samples
    assert np.all(np.diff(samples["time"]) == pytest.approx(gait.sample_period))
    single = samples["phase"] == "ss"
    assert np.sum(single) * gait.sample_period == pytest.approx(3 * 0.8, abs=3 * gait.sample_period)
    assert gait.omega == pytest.approx(np.sqrt(9.81 / gait.com_height), rel=1e-3)
    # The planned CoM keeps its height (the LIP's constant c_z).
    assert np.allclose(samples["com"][:, 2], gait.com_height, atol=1e-9)


def test_bad_gait_options_are_named():
    with pytest.raises(ValueError, match="swing.nope"):
        exorehab.nominal_gait(steps=2, set=["swing.nope=1"])
