"""Shared fixtures of the Python module's tests: the `exorehab` command to compare with, the
source tree, and readers of what the command writes."""
import csv
import json
import os
import pathlib
import subprocess

import numpy as np
import pytest

# Columns and keys that measure the computer, not the walk: they differ between two runs.
TIMING_COLUMNS = {"solve_us", "tick_us"}
TIMING_KEYS = {"wall_time_s", "realtime_factor", "tick_us"}


@pytest.fixture(scope="session")
def exorehab_bin():
    path = os.environ.get("EXOREHAB_BIN")
    assert path and os.access(path, os.X_OK), "EXOREHAB_BIN must name the exorehab executable"
    return path


@pytest.fixture(scope="session")
def source_dir():
    return pathlib.Path(os.environ.get("EXOREHAB_SOURCE_DIR",
                                       pathlib.Path(__file__).resolve().parents[2]))


@pytest.fixture(scope="session")
def run_cli(exorehab_bin):
    """Runs `exorehab ARGS...`, returns its stdout; fails the test on a non-zero exit."""
    def run(*args, stdin=None):
        done = subprocess.run([exorehab_bin, *map(str, args)], input=stdin, capture_output=True,
                              text=True, check=False)
        assert done.returncode == 0, f"exorehab {' '.join(map(str, args))}:\n{done.stderr}"
        return done.stdout
    return run


def read_log_csv(path):
    """log.csv as column -> array, parsed like the module builds them (numbers as float64 from
    their shortest round-trip text, step, fallen, hazards, fall_warning and band_count as int64,
    words as str)."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    columns = {}
    for i, name in enumerate(header):
        cells = [row[i] for row in body]
        if name in ("step", "fallen", "hazards", "fall_warning", "band_count"):
            columns[name] = np.array([int(c) for c in cells], dtype=np.int64)
        elif name in ("phase", "support", "planner_status", "tick_status"):
            columns[name] = np.array(cells, dtype=str)
        else:
            columns[name] = np.array([float(c) for c in cells])
    return columns


def without_timing(summary):
    return {k: v for k, v in summary.items() if k not in TIMING_KEYS}


def read_summary(path):
    return json.loads(pathlib.Path(path).read_text())


def assert_same_log(python_log, cli_log):
    """Every column equal, element by element (NaN equal to NaN), except the timing columns."""
    assert list(python_log) == list(cli_log)
    for name in cli_log:
        if name in TIMING_COLUMNS:
            continue
        a, b = python_log[name], cli_log[name]
        assert a.dtype.kind == b.dtype.kind, name
        assert a.shape == b.shape, name
        if a.dtype.kind == "f":
            assert np.array_equal(a, b, equal_nan=True), f"column {name} differs"
        else:
            assert np.array_equal(a, b), f"column {name} differs"
