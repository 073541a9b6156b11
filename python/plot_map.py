#!/usr/bin/python3
"""Plot the stability map written by `exorehab map` (experiment E2).

The experiments are listed in docs/design.md, "Purpose".

Usage:  /usr/bin/python3 python/plot_map.py MAP_DIR -o figure.png [--title T]

MAP_DIR holds map.csv, one row per cell: strategy, magnitude (ratio to the nominal path speed),
duration_ms (of the square wave from each take-off), outcome (stable, stable_with_help, fall,
infeasible), steps_completed, ... One panel per strategy (TR left, OP right when both are
there): duration on x, magnitude on y, each cell coloured by its outcome (stable green, stable
only with the practitioner's help orange, fall red, infeasible blank) and labelled with the
steps completed.

Exit status: 0 on success, 2 on a usage error (no map.csv, a missing column, an unknown
outcome, no rows). Needs Debian's python3-matplotlib; Agg backend; the PNG is written
atomically (a temporary file in the output directory, then renamed).
"""
import argparse
import csv
import os
import sys
import tempfile

COLUMNS = ["strategy", "magnitude", "duration_ms", "outcome", "steps_completed"]
COLOURS = {"stable": "#4caf50", "stable_with_help": "#ff9800", "fall": "#e53935",
           "infeasible": None}
NAMES = {"tr": "TR (time rescaling)", "op": "OP (online planning)"}


def fail(message):
    print(f"plot_map.py: {message}", file=sys.stderr)
    sys.exit(2)


def read_map(directory):
    path = os.path.join(directory, "map.csv")
    if not os.path.isfile(path):
        fail(f"{path}: no such file (write it with `exorehab map -o {directory}`)")
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        missing = [c for c in COLUMNS if c not in (reader.fieldnames or [])]
        if missing:
            fail(f"{path}: missing column(s) {', '.join(missing)}")
        rows = list(reader)
    if not rows:
        fail(f"{path}: no cells")
    for n, row in enumerate(rows, start=2):
        if row["outcome"] not in COLOURS:
            fail(f"{path} line {n}: unknown outcome '{row['outcome']}'")
        try:
            row["magnitude"] = float(row["magnitude"])
            row["duration_ms"] = float(row["duration_ms"])
            row["steps_completed"] = int(row["steps_completed"])
        except ValueError as e:
            fail(f"{path} line {n}: {e}")
    return rows


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("map_dir")
    parser.add_argument("-o", "--output", required=True)
    parser.add_argument("--title", default="E2 stability map")
    args = parser.parse_args()
    rows = read_map(args.map_dir)

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.patches as patches
    import matplotlib.pyplot as plt

    strategies = [s for s in ("tr", "op") if any(r["strategy"] == s for r in rows)]
    strategies += sorted({r["strategy"] for r in rows} - set(strategies))
    magnitudes = sorted({r["magnitude"] for r in rows})
    durations = sorted({r["duration_ms"] for r in rows})
    fig, axes = plt.subplots(1, len(strategies), figsize=(4.2 * len(strategies), 4.4),
                             squeeze=False)
    for ax, strategy in zip(axes[0], strategies):
        for r in rows:
            if r["strategy"] != strategy:
                continue
            i = durations.index(r["duration_ms"])
            j = magnitudes.index(r["magnitude"])
            colour = COLOURS[r["outcome"]]
            if colour is None:
                ax.add_patch(patches.Rectangle((i - 0.5, j - 0.5), 1, 1, fill=False,
                                               edgecolor="#dddddd", hatch="//"))
                continue
            ax.add_patch(patches.Rectangle((i - 0.5, j - 0.5), 1, 1, facecolor=colour,
                                           edgecolor="white"))
            ax.text(i, j, str(r["steps_completed"]), ha="center", va="center", fontsize=9)
        ax.set_xlim(-0.5, len(durations) - 0.5)
        ax.set_ylim(-0.5, len(magnitudes) - 0.5)
        ax.set_xticks(range(len(durations)), [f"{d:g}" for d in durations])
        ax.set_yticks(range(len(magnitudes)), [f"{m:g}" for m in magnitudes])
        ax.set_xlabel("square-wave duration from take-off [ms]")
        ax.set_ylabel("pace ratio to nominal [-]")
        ax.set_title(NAMES.get(strategy, strategy))
    legend = [patches.Patch(facecolor=COLOURS[k], label=k.replace("_", " "))
              for k in ("stable", "stable_with_help", "fall")]
    legend.append(patches.Patch(facecolor="white", edgecolor="#bbbbbb", hatch="//",
                                label="infeasible"))
    fig.legend(handles=legend, loc="lower center", ncol=4, frameon=False)
    fig.suptitle(f"{args.title} (numbers: steps completed)")
    fig.tight_layout(rect=(0, 0.07, 1, 0.95))

    out_path = os.path.abspath(args.output)
    directory = os.path.dirname(out_path)
    fd, tmp = tempfile.mkstemp(dir=directory, prefix="." + os.path.basename(out_path) + ".",
                               suffix=".png")
    os.close(fd)
    try:
        fig.savefig(tmp, dpi=120)
        os.replace(tmp, out_path)
    except BaseException:
        if os.path.exists(tmp):
            os.remove(tmp)
        raise
    print(f"wrote {args.output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
