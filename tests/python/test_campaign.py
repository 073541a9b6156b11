"""Campaigns from Python: the same cases and results as `exorehab campaign` on the same spec."""
import csv
import json

import numpy as np

import exorehab

SPEC = """name: python-test
cases: 3
seed: 11
steps: 2
strategies: [op, tr]
patient:
  mass: {uniform: [60, 90]}
  effort: {uniform: [0.7, 1.3]}
push:
  probability: 0.5
  step: 1
"""
TIMING_COLUMNS = {"solve_p99_us", "wall_time_s"}


def test_the_cases_are_the_commands(run_cli, tmp_path):
    spec = tmp_path / "spec.yaml"
    spec.write_text(SPEC)
    run_cli("campaign", spec, "-o", tmp_path / "cli", "--jobs", 2)
    result = exorehab.run_campaign(str(spec), str(tmp_path / "py"), jobs=2)
    assert result["cases_run"] == 3 and result["cases_skipped"] == 0 and not result["failures"]
    with open(tmp_path / "cli" / "cases.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    cases = result["cases"]
    assert list(cases) == list(rows[0])
    assert all(len(column) == 3 * 2 for column in cases.values())
    for name, column in cases.items():
        if name in TIMING_COLUMNS:
            continue
        expected = [row[name] for row in rows]
        if column.dtype.kind == "f":
            assert np.array_equal(column, np.array([float(x) for x in expected])), name
        else:
            assert column.tolist() == expected, name
    assert cases["strategy"].tolist() == ["op", "tr"] * 3
    assert set(cases["outcome"]) <= {"completed", "fell", "incomplete"}
    cli_summary = json.loads((tmp_path / "cli" / "summary.json").read_text())
    for summary in (cli_summary, result["summary"]):
        summary.pop("timing")
    assert result["summary"] == cli_summary
    # Completions per strategy are the cases' completed outcomes.
    for strategy in ("op", "tr"):
        mine = cases["strategy"] == strategy
        overall = result["summary"]["strategies"][strategy]["overall"]
        assert overall["walks"] == np.sum(mine)
        assert overall["completed"] == np.sum(mine & (cases["outcome"] == "completed"))


def test_a_second_run_resumes(tmp_path):
    spec = tmp_path / "spec.yaml"
    spec.write_text(SPEC.replace("cases: 3", "cases: 1"))
    first = exorehab.run_campaign(str(spec), str(tmp_path / "run"))
    again = exorehab.run_campaign(str(spec), str(tmp_path / "run"))
    assert first["cases_run"] == 1 and again["cases_run"] == 0 and again["cases_skipped"] == 1
    assert np.array_equal(first["cases"]["mass_kg"], again["cases"]["mass_kg"])


def test_bad_specs_are_named(tmp_path):
    spec = tmp_path / "spec.yaml"
    spec.write_text("name: x\ncases: 0\n")
    try:
        exorehab.run_campaign(str(spec), str(tmp_path / "run"))
    except ValueError as error:
        assert "cases" in str(error)
    else:
        raise AssertionError("a spec of 0 cases was accepted")
