"""A campaign from a spec, its cases as arrays.

A two-case campaign of 2-step walks of randomised patients (written next to the output), run on
one worker; prints the completion rate and each case's patient and outcome.
"""
import pathlib
import sys
import tempfile

import exorehab

SPEC = """name: example
cases: 2
seed: 3
steps: 2
strategies: [op]
patient:
  mass: {uniform: [60, 90]}
  effort: {uniform: [0.8, 1.2]}
push:
  step: 1
"""

with tempfile.TemporaryDirectory() as work:
    spec = pathlib.Path(work) / "spec.yaml"
    spec.write_text(SPEC)
    result = exorehab.run_campaign(str(spec), str(pathlib.Path(work) / "campaign"), jobs=1)
    print(result["table"], end="")
    cases = result["cases"]  # column -> array, one element per case and strategy
    for i in range(len(cases["case"])):
        print(f"case {int(cases['case'][i])} {cases['strategy'][i]}: "
              f"{cases['mass_kg'][i]:.1f} kg, effort {cases['mean_effort'][i]:.2f}: "
              f"{cases['outcome'][i]}")
    sys.exit(0 if result["cases_run"] == 2 else 1)
