#!/usr/bin/python3
"""Plot a nominal gait written by `exorehab gait`: CoM, CoP and footprints.

Usage:  /usr/bin/python3 python/plot_gait.py gait.csv -o gait.png

Draws, from the CSV (one row per sample):
  - top view: the footprints (sole rectangles where a foot rests on the ground), the CoM path
    and the CoP path;
  - x and y against time: CoM and CoP, with the single-support phases shaded (left / right
    support in two colours).
Needs matplotlib (Debian: python3-matplotlib); writes a PNG (Agg backend, no display needed).
"""
import argparse
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import Rectangle  # noqa: E402

SUPPORT_COLOURS = {"left": "tab:blue", "right": "tab:red"}


def read_gait(path):
    """Columns of the CSV as lists (numbers as floats, phase/support as strings)."""
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        text_columns = {"phase", "support"}
        columns = {name: [] for name in reader.fieldnames}
        for row in reader:
            for name, value in row.items():
                columns[name].append(value if name in text_columns else float(value))
    for name in ("time", "phase", "support", "com_x", "com_y", "cop_x", "cop_y"):
        if name not in columns:
            sys.exit(f"plot_gait: {path} has no column '{name}' (not a gait CSV?)")
    return columns


def footprints(gait, side):
    """Distinct resting positions (x, y) of one foot: where it stays still on the ground."""
    xs, ys, zs = gait[f"{side}_foot_x"], gait[f"{side}_foot_y"], gait[f"{side}_foot_z"]
    prints = []
    for i in range(1, len(xs)):
        still = abs(xs[i] - xs[i - 1]) < 1e-9 and abs(ys[i] - ys[i - 1]) < 1e-9
        if still and abs(zs[i]) < 1e-9 and (
                not prints or abs(prints[-1][0] - xs[i]) > 1e-3 or abs(prints[-1][1] - ys[i]) > 1e-3):
            prints.append((xs[i], ys[i]))
    return prints


def single_support_spans(gait):
    """(start, end, support side) of each single-support phase."""
    spans = []
    start = None
    for i, (t, phase) in enumerate(zip(gait["time"], gait["phase"])):
        if phase == "ss" and start is None:
            start = t
            side = gait["support"][i]
        elif phase != "ss" and start is not None:
            spans.append((start, t, side))
            start = None
    if start is not None:
        spans.append((start, gait["time"][-1], side))
    return spans


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("csv", help="gait CSV written by `exorehab gait`")
    parser.add_argument("-o", "--output", default="gait.png", help="PNG to write")
    parser.add_argument("--sole-back", type=float, default=0.057,
                        help="sole extent behind the ankle axis [m]")
    parser.add_argument("--sole-front", type=float, default=0.293,
                        help="sole extent ahead of the ankle axis [m]")
    parser.add_argument("--sole-width", type=float, default=0.122, help="sole width [m]")
    args = parser.parse_args()

    gait = read_gait(args.csv)
    t = gait["time"]
    fig = plt.figure(figsize=(11, 8.5), constrained_layout=True)
    grid = fig.add_gridspec(3, 1, height_ratios=[1.3, 1, 1])

    top = fig.add_subplot(grid[0])
    for side in ("left", "right"):
        for i, (x, y) in enumerate(footprints(gait, side)):
            top.add_patch(Rectangle((x - args.sole_back, y - args.sole_width / 2),
                                    args.sole_back + args.sole_front, args.sole_width,
                                    facecolor=SUPPORT_COLOURS[side], alpha=0.15,
                                    edgecolor=SUPPORT_COLOURS[side],
                                    label=f"{side} footprints" if i == 0 else None))
            top.plot(x, y, "+", color=SUPPORT_COLOURS[side], markersize=6)
    top.plot(gait["cop_x"], gait["cop_y"], color="tab:orange", lw=1.2, label="CoP")
    top.plot(gait["com_x"], gait["com_y"], color="black", lw=1.6, label="CoM")
    top.set_aspect("equal")
    top.set_xlabel("x [m]")
    top.set_ylabel("y [m]")
    top.set_title(f"Nominal gait, top view ({args.csv}); + marks the ankle axis")
    top.legend(loc="upper left", fontsize=8, ncol=4)
    top.grid(alpha=0.3)

    spans = single_support_spans(gait)
    for row, axis in ((1, "x"), (2, "y")):
        ax = fig.add_subplot(grid[row])
        for start, end, side in spans:
            ax.axvspan(start, end, color=SUPPORT_COLOURS.get(side, "grey"), alpha=0.08, lw=0)
        ax.plot(t, gait[f"cop_{axis}"], color="tab:orange", lw=1.2, label=f"CoP {axis}")
        ax.plot(t, gait[f"com_{axis}"], color="black", lw=1.6, label=f"CoM {axis}")
        ax.set_xlabel("time [s]")
        ax.set_ylabel(f"{axis} [m]")
        ax.grid(alpha=0.3)
        ax.legend(loc="upper left", fontsize=8)
        if row == 1:
            ax.set_title("shaded: single support (blue: left support, red: right support)")
    fig.savefig(args.output, dpi=110)
    print(f"wrote {args.output}")


if __name__ == "__main__":
    main()
