#!/usr/bin/python3
"""Checks that a walk or campaign directory holds no file that looks complete but is not.

Used by the SIGKILL tests of walk_cli.sh and campaign_cli.sh after every kill, on whatever the
killed process left. A file under its final name must be whole:
  - *.json parses, *.csv has a header and rows of as many fields as the header, every text file
    ends with a newline (each is written in one piece, then renamed);
  - a walk's summary.json (written last) belongs to the log.csv next to it: one row per tick of
    its tick period, the last at its simulated time;
  - a campaign's summary.json and cases.csv (written last) count every case record.
Temporary files (NAME.tmp.PID) may be left by a kill; they do not look complete and are counted.

Usage: run_files_check.py DIR [--complete]   (--complete: DIR must be a finished run)
Prints "temporaries=N" and exits 1 with a message on the first broken file.
"""
import csv
import json
import re
import sys
from pathlib import Path

TEMPORARY = re.compile(r"\.tmp\.\d+$")
TEXT_SUFFIXES = {".json", ".csv", ".yaml", ".sh", ".txt"}


def fail(message):
    print(f"run_files_check: {message}")
    sys.exit(1)


def check_text(path):
    data = path.read_bytes()
    if data and not data.endswith(b"\n"):
        fail(f"{path} does not end with a newline (cut short?)")
    if path.suffix == ".json":
        try:
            json.loads(data)
        except ValueError as error:
            fail(f"{path} is not whole JSON: {error}")
    if path.suffix == ".csv":
        rows = list(csv.reader(data.decode().splitlines()))
        if not rows:
            fail(f"{path} is empty")
        width = len(rows[0])
        for number, row in enumerate(rows[1:], start=2):
            if len(row) != width:
                fail(f"{path}:{number} has {len(row)} fields, the header {width}")


def check_walk(run):
    """A walk run directory whose summary.json exists: its log (if any) must be the whole walk."""
    summary = json.loads((run / "summary.json").read_text())
    log = run / "log.csv"
    if not log.exists():
        return
    rows = list(csv.DictReader(log.read_text().splitlines()))
    if len(rows) < 2:
        fail(f"{log} has {len(rows)} rows next to a summary")
    times = [float(r["time"]) for r in rows]
    period = times[1] - times[0]
    for earlier, later in zip(times, times[1:]):
        if abs(later - earlier - period) > 1e-6:
            fail(f"{log}: ticks not evenly spaced near t={earlier}")
    end = summary["simulated_time_s"]
    # The walk's last tick ends at its simulated time: within one tick period of the last row.
    if abs(times[-1] - end) > period * 1.5:
        fail(f"{log} ends at t={times[-1]}, its summary at {end}: the log is not the whole walk")


def check_campaign(root):
    """A campaign directory whose summary.json exists: it counts every case record."""
    summary = json.loads((root / "summary.json").read_text())
    records = sorted((root / "cases").glob("case-*.json"))
    if summary["cases_done"] != len(records):
        fail(f"{root}/summary.json counts {summary['cases_done']} cases, {len(records)} records")
    if not (root / "cases.csv").exists():
        fail(f"{root} has summary.json but no cases.csv (written before it)")
    rows = list(csv.DictReader((root / "cases.csv").read_text().splitlines()))
    strategies = len(summary["strategies"])
    if len(rows) != strategies * len(records):
        fail(f"{root}/cases.csv has {len(rows)} rows for {len(records)} cases x {strategies}")


def main():
    root = Path(sys.argv[1])
    complete = "--complete" in sys.argv[2:]
    temporaries = 0
    for path in sorted(p for p in root.rglob("*") if p.is_file()):
        if TEMPORARY.search(path.name):
            temporaries += 1
        elif path.suffix in TEXT_SUFFIXES:
            check_text(path)
    for summary in root.rglob("summary.json"):
        if TEMPORARY.search(summary.name):
            continue
        if (summary.parent / "spec.yaml").exists():
            check_campaign(summary.parent)
        else:
            check_walk(summary.parent)
    if complete and not (root / "summary.json").exists():
        fail(f"{root} is not finished: no summary.json")
    if complete and temporaries:
        fail(f"{root} is finished but still holds {temporaries} temporary files")
    print(f"temporaries={temporaries}")


if __name__ == "__main__":
    main()
