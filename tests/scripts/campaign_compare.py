#!/usr/bin/env python3
"""Compare the results of two campaign directories, timing apart.

usage: campaign_compare.py DIR_A DIR_B

Exit 0 when DIR_A and DIR_B hold the same results: cases.csv equal row by row once the timing
columns (solve_p99_us, wall_time_s) are left out, and summary.json equal once its "timing"
object is left out. Otherwise print the first differences and exit 1 (2 on unreadable input).
"""
import csv
import json
import sys
from pathlib import Path

TIMING_COLUMNS = {"solve_p99_us", "wall_time_s"}


def cases(directory):
    with open(Path(directory) / "cases.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    return [{k: v for k, v in row.items() if k not in TIMING_COLUMNS} for row in rows]


def summary(directory):
    with open(Path(directory) / "summary.json") as f:
        data = json.load(f)
    data.pop("timing", None)
    return data


def main(argv):
    if len(argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    a, b = argv[1], argv[2]
    try:
        rows_a, rows_b = cases(a), cases(b)
        sum_a, sum_b = summary(a), summary(b)
    except (OSError, ValueError) as e:
        print(f"campaign_compare: {e}", file=sys.stderr)
        return 2
    differences = []
    if len(rows_a) != len(rows_b):
        differences.append(f"cases.csv: {len(rows_a)} rows in {a}, {len(rows_b)} in {b}")
    for i, (ra, rb) in enumerate(zip(rows_a, rows_b)):
        for key in ra:
            if ra[key] != rb.get(key):
                differences.append(f"cases.csv row {i + 1} ({key}): {ra[key]!r} != {rb.get(key)!r}")
    if sum_a != sum_b:
        differences.append("summary.json differs (timing apart)")
    for line in differences[:20]:
        print(line)
    if differences:
        print(f"campaign_compare: {a} and {b} differ ({len(differences)} differences)")
        return 1
    print(f"campaign_compare: {a} and {b} hold the same results ({len(rows_a)} rows)")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
