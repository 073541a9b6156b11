"""Reading `exorehab walk` run directories, shared by the figure scripts (plot_walk.py, plot_e6.py).

    from walk_data import UsageError, read_run, save_atomically, spans
    run = read_run("runs/op", numeric_columns=("v_t",), text_columns=("planner_status",))
    run.col["v_t"], run.time, run.summary["outcome"], run.fall_time()

A run directory holds log.csv (one row per control tick, columns documented in
include/exorehab/io/walk_log.hpp) and summary.json. Only the requested columns are kept, as
numpy arrays (float for numeric columns, str for text ones); "time", "step", "fallen" and
"phase" are always read. A log row that does not parse (a truncated last line) is dropped and
counted. Every problem with the inputs raises UsageError, whose message names the file and what
is wrong: the scripts print it and exit with status 2.
"""
import csv
import json
import math
import os
import tempfile

import numpy as np

BASE_NUMERIC_COLUMNS = ("time", "step", "fallen")
BASE_TEXT_COLUMNS = ("phase",)
BASE_SUMMARY_KEYS = ("outcome", "strategy", "pace", "steps_completed", "steps_planned")


class UsageError(Exception):
    """A problem with the inputs: reported on stderr, exit status 2."""


class Run:
    """One run directory: its log columns (numpy arrays) and its summary."""

    def __init__(self, path, columns, summary, dropped_rows):
        self.path = path
        self.col = columns
        self.summary = summary
        self.dropped_rows = dropped_rows

    @property
    def strategy(self):
        return str(self.summary["strategy"]).lower()

    @property
    def time(self):
        return self.col["time"]

    def fall_time(self):
        """Time of the fall [s] from the summary (or the log's `fallen` flag), else None."""
        if self.summary.get("outcome") != "fell" and not np.any(self.col["fallen"] > 0.5):
            return None
        value = self.summary.get("fall_time_s")
        if isinstance(value, (int, float)) and math.isfinite(value):
            return float(value)
        fallen = np.nonzero(self.col["fallen"] > 0.5)[0]
        if fallen.size:
            return float(self.time[fallen[0]])
        return float(self.time[-1]) if self.time.size else None

    def label(self):
        s = self.summary
        parts = [f"{self.strategy.upper()}", f"pace {s['pace']}", str(s["outcome"])]
        fall = self.fall_time()
        if fall is not None:
            reason = s.get("fall_reason")
            parts[-1] += f" at {fall:.2f} s" + (f" ({reason})" if reason else "")
        parts.append(f"{s['steps_completed']}/{s['steps_planned']} steps")
        errors = s.get("end_of_step_com_error_m")
        if isinstance(errors, list) and errors:
            parts.append(f"end-of-step CoM error ≤ {1000.0 * max(errors):.1f} mm")
        outside = s.get("max_reference_cop_outside_m")
        if isinstance(outside, (int, float)):
            parts.append(f"u* outside polygon ≤ {1000.0 * outside:.1f} mm")
        return "  ·  ".join(parts)

    def short_label(self):
        return f"{self.strategy.upper()} ({os.path.basename(os.path.normpath(self.path))})"


def read_run(path, numeric_columns=(), text_columns=(), summary_keys=()):
    """The run directory `path`: the listed log columns and the summary (with the listed keys)."""
    if not os.path.isdir(path):
        raise UsageError(f"{path}: not a run directory (no such directory)")
    log_path = os.path.join(path, "log.csv")
    summary_path = os.path.join(path, "summary.json")
    for needed in (log_path, summary_path):
        if not os.path.isfile(needed):
            raise UsageError(f"{path}: no {os.path.basename(needed)} (not an `exorehab walk` run "
                             "directory?)")
    summary = read_summary(summary_path, BASE_SUMMARY_KEYS + tuple(summary_keys))
    numeric = _unique(BASE_NUMERIC_COLUMNS + tuple(numeric_columns))
    text = _unique(BASE_TEXT_COLUMNS + tuple(text_columns))
    columns, dropped = read_log(log_path, numeric, text)
    return Run(path, columns, summary, dropped)


def _unique(names):
    return tuple(dict.fromkeys(names))


def read_summary(summary_path, keys):
    """summary.json as a dict; UsageError if it does not parse or lacks one of `keys`."""
    try:
        with open(summary_path) as f:
            summary = json.load(f)
    except (OSError, ValueError) as error:
        raise UsageError(f"{summary_path}: cannot read: {error}") from None
    if not isinstance(summary, dict):
        raise UsageError(f"{summary_path}: not a JSON object")
    missing = [key for key in keys if key not in summary]
    if missing:
        raise UsageError(f"{summary_path}: missing key(s) {', '.join(missing)}")
    return summary


def read_log(log_path, numeric_columns, text_columns):
    """The needed columns of log.csv; rows that do not parse (a truncated last line) are dropped."""
    try:
        with open(log_path, newline="") as f:
            reader = csv.reader(f)
            header = next(reader, None)
            if header is None:
                raise UsageError(f"{log_path}: empty file (no header)")
            header = [name.strip() for name in header]
            index = {name: i for i, name in enumerate(header)}
            missing = [c for c in numeric_columns + text_columns if c not in index]
            if missing:
                raise UsageError(f"{log_path}: missing column(s) {', '.join(missing)}")
            numeric = [(c, index[c]) for c in numeric_columns]
            text = [(c, index[c]) for c in text_columns]
            values = {c: [] for c in numeric_columns + text_columns}
            dropped = 0
            for row in reader:
                if len(row) != len(header):
                    dropped += 1
                    continue
                try:
                    parsed = [float(row[i]) for _, i in numeric]
                except ValueError:
                    dropped += 1
                    continue
                for (c, _), v in zip(numeric, parsed):
                    values[c].append(v)
                for c, i in text:
                    values[c].append(row[i].strip())
    except OSError as error:
        raise UsageError(f"{log_path}: cannot read: {error}") from None
    except csv.Error as error:
        raise UsageError(f"{log_path}: malformed CSV: {error}") from None
    if not values["time"]:
        raise UsageError(f"{log_path}: no tick rows")
    columns = {c: np.asarray(values[c], dtype=float) for c in numeric_columns}
    columns.update({c: np.asarray(values[c]) for c in text_columns})
    return columns, dropped


def spans(mask, time):
    """(start, end) times of the runs of True in `mask`; a span ends at the next tick."""
    if not mask.any():
        return []
    dt = float(np.median(np.diff(time))) if time.size > 1 else 0.001
    edges = np.diff(np.concatenate(([0], mask.astype(np.int8), [0])))
    starts = np.nonzero(edges == 1)[0]
    ends = np.nonzero(edges == -1)[0] - 1
    return [(float(time[s]), float(time[e]) + dt) for s, e in zip(starts, ends)]


def save_atomically(fig, out_path, dpi=110):
    """Write the matplotlib figure as PNG to a temporary file next to `out_path`, then rename."""
    directory = os.path.dirname(os.path.abspath(out_path))
    if not os.path.isdir(directory):
        raise UsageError(f"{out_path}: output directory {directory} does not exist")
    fd, tmp = tempfile.mkstemp(dir=directory, prefix="." + os.path.basename(out_path) + ".",
                               suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            fig.savefig(f, format="png", dpi=dpi)
        os.chmod(tmp, 0o644)
        os.replace(tmp, out_path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
