"""Each script of examples/python runs to its end (exit 0) and prints what it says it prints."""
import os
import pathlib
import subprocess
import sys

import pytest

EXAMPLES = pathlib.Path(__file__).resolve().parents[2] / "examples" / "python"
# A word each example's output must hold (what the script is about).
EXPECTED = {
    "plan_step.py": "overridden: T_opt = 0.4975 s",
    "model_and_gait.py": "left_hip_flexion",
    "walk_summary_and_log.py": "outcome: completed",
    "step_by_step.py": "patient torques:",
    "campaign_cases.py": "case 1 op",
}


def test_every_example_is_listed():
    assert sorted(p.name for p in EXAMPLES.glob("*.py")) == sorted(EXPECTED)


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_example_runs(name):
    done = subprocess.run([sys.executable, str(EXAMPLES / name)], capture_output=True, text=True,
                          env=dict(os.environ), check=False, timeout=600)
    assert done.returncode == 0, done.stderr
    assert EXPECTED[name] in done.stdout, done.stdout
