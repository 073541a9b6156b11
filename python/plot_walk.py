#!/usr/bin/python3
"""Plot one or more walks written by `exorehab walk` (experiments E1, E4, E5).

The experiments are listed in docs/design.md, "Purpose".

Usage:  /usr/bin/python3 python/plot_walk.py RUN_DIR [RUN_DIR ...] -o figure.png
                                            [--step K] [--title T]

Each RUN_DIR holds log.csv (one row per 1 ms control tick) and summary.json, as written by
`exorehab walk --strategy op|tr ... -o RUN_DIR`. Typically two runs, TR and OP at the same pace.

Draws, top to bottom:
  (a) E1, one row per run: the reference CoP u* (u_ref) in x and in y against time, inside the
      support polygon (shaded band between its min and max bound on that axis), with the
      measured CoP; a vertical line marks the fall, if the run fell;
  (b) E5: the CoM in x and in y against time, reference (com_ref, dashed) and measured (com,
      solid), every run in its own colour, single-support phases shaded (one horizontal strip
      of the axis per run when there are several);
  (c) E4, one row per OP run: the granted path velocity sigma*' (sigma_ref_rate) against the
      patient's target velocity v_t and the feasible-velocity band [band_min, band_max], during
      single support (double support left blank).
The legend names each run from its summary.json (strategy, pace, outcome, steps completed,
worst end-of-step CoM error and how far u* left the polygon).

--step K restricts the time axis to step K (0-based, the log's `step` column) and the double
supports around it (the union of that window over the runs that reach step K).

The y limits of (a) follow the polygon and u*; a measured CoP far outside (e.g. while falling)
runs off the axis rather than squashing the plot.

Exit status: 0 on success, 2 on a usage error: a RUN_DIR without log.csv or summary.json, a
missing column or summary key, a log without ticks, or a step no run reaches.
Needs Debian's python3-matplotlib and python3-numpy; Agg backend; the PNG is written atomically
(a temporary file in the output directory, then renamed). Runs are read by walk_data.py (next to
this script), shared with plot_e6.py.
"""
import argparse
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402

from walk_data import UsageError, read_run, save_atomically, spans  # noqa: E402

PROG = "plot_walk"

NUMERIC_COLUMNS = (
    "sigma_ref_rate", "v_t", "band_min", "band_max",
    "com_x", "com_y", "com_ref_x", "com_ref_y", "cop_x", "cop_y", "u_ref_x", "u_ref_y",
    "polygon_x_min", "polygon_x_max", "polygon_y_min", "polygon_y_max",
)  # besides walk_data's time, step, fallen and phase
TEXT_COLUMNS = ("support", "planner_status")

RUN_COLOURS = ("tab:blue", "tab:orange", "tab:green", "tab:purple", "tab:brown", "tab:pink",
               "tab:olive", "tab:cyan")
POLYGON_COLOUR = "0.80"
MEASURED_COP_COLOUR = "0.25"
FALL_COLOUR = "tab:red"


# ----------------------------------------------------------------------------------------------
# Time handling


def step_window(run, k):
    """[t0, t1] of step k's single support with the double supports on either side, or None."""
    time = run.time
    in_step = np.nonzero((run.col["step"] == k) & (run.col["phase"] == "single_support"))[0]
    if in_step.size == 0:
        return None
    first, last = in_step[0], in_step[-1]
    single = run.col["phase"] == "single_support"
    # Back over the double support before the step, forward over the one after it.
    start = first
    while start > 0 and not single[start - 1]:
        start -= 1
    if start == first and first > 0:  # no double support in between: keep a margin
        start = first - 1
    end = last
    while end + 1 < time.size and not single[end + 1]:
        end += 1
    return float(time[start]), float(time[end])


def restrict(run, window):
    """A shallow copy of the run's columns limited to the time window (all of it if None)."""
    if window is None:
        return run.col
    keep = (run.time >= window[0]) & (run.time <= window[1])
    return {c: v[keep] for c, v in run.col.items()}


# ----------------------------------------------------------------------------------------------
# Drawing


def draw_fall(ax, run, xrange_, colour=FALL_COLOUR, label=True):
    """A vertical line at the run's fall time, if it falls inside the plotted time range."""
    fall = run.fall_time()
    if fall is None or not xrange_[0] <= fall <= xrange_[1]:
        return
    ax.axvline(fall, color=colour, linestyle=":", linewidth=1.6, zorder=5)
    if label:
        near_right = fall > xrange_[0] + 0.9 * (xrange_[1] - xrange_[0])
        ax.annotate("fall", xy=(fall, 1.0), xycoords=("data", "axes fraction"),
                    xytext=(-3 if near_right else 3, -3), textcoords="offset points",
                    ha="right" if near_right else "left", va="top", color=colour, fontsize=8)


def note_no_data(ax, run, col):
    """Say so on an axis left empty because the run has no tick in the plotted window."""
    if col["time"].size:
        return False
    ax.text(0.5, 0.5, f"no data in this window (the log ends at {float(run.time[-1]):.2f} s)",
            transform=ax.transAxes, ha="center", va="center", fontsize=9, color="0.4")
    ax.set_yticks([])
    return True


def robust_limits(*arrays, margin=0.08):
    values = np.concatenate([a[np.isfinite(a)] for a in arrays])
    if values.size == 0:
        return None
    lo, hi = float(values.min()), float(values.max())
    pad = margin * (hi - lo) if hi > lo else 0.01
    return lo - pad, hi + pad


def draw_cop(ax, run, col, axis, xrange_):
    """(a): reference CoP u* on one axis against the support polygon, with the measured CoP."""
    ax.set_ylabel(f"CoP {axis} [m]")
    ax.set_title(f"(a) {run.short_label()}: reference CoP u* vs support polygon, {axis}",
                 fontsize=10, loc="left")
    if note_no_data(ax, run, col):
        return
    t = col["time"]
    lo, hi = col[f"polygon_{axis}_min"], col[f"polygon_{axis}_max"]
    ax.fill_between(t, lo, hi, color=POLYGON_COLOUR, alpha=0.7, linewidth=0, step="post",
                    zorder=1)
    ax.plot(t, col[f"cop_{axis}"], color=MEASURED_COP_COLOUR, linewidth=0.6, alpha=0.8, zorder=2)
    ax.plot(t, col[f"u_ref_{axis}"], color=run.colour, linewidth=1.5, zorder=3)
    limits = robust_limits(lo, hi, col[f"u_ref_{axis}"])
    if limits:
        ax.set_ylim(*limits)
    draw_fall(ax, run, xrange_)


def shade_single_support(ax, runs_cols):
    """Single-support phases; with several runs each gets a horizontal strip of the axis."""
    n = len(runs_cols)
    for i, (run, col) in enumerate(runs_cols):
        lo, hi = (1.0 - (i + 1) / n, 1.0 - i / n) if n > 1 else (0.0, 1.0)
        for t0, t1 in spans(col["phase"] == "single_support", col["time"]):
            ax.axvspan(t0, t1, ymin=lo, ymax=hi, color=run.colour, alpha=0.10, linewidth=0,
                       zorder=0)


def draw_com(ax, runs_cols, axis, xrange_):
    """(b): reference and measured CoM on one axis, every run in its colour."""
    shade_single_support(ax, runs_cols)
    for run, col in runs_cols:
        t = col["time"]
        ax.plot(t, col[f"com_ref_{axis}"], color=run.colour, linestyle="--", linewidth=1.4)
        ax.plot(t, col[f"com_{axis}"], color=run.colour, linewidth=1.0)
        draw_fall(ax, run, xrange_, colour=run.colour, label=False)
    ax.set_ylabel(f"CoM {axis} [m]")
    ax.set_title(f"(b) CoM {axis}: reference (dashed) and measured (solid)", fontsize=10,
                 loc="left")


def draw_velocity(ax, run, col, xrange_):
    """(c): granted sigma*' against v_t and the feasible-velocity band, single support only."""
    ax.set_ylabel("path velocity [rad/s]")
    ax.set_title(f"(c) {run.short_label()}: granted σ*' vs patient's v_t, single support",
                 fontsize=10, loc="left")
    if note_no_data(ax, run, col):
        return
    t = col["time"]
    single = col["phase"] == "single_support"
    band_ok = single & ~((col["band_min"] == 0.0) & (col["band_max"] == 0.0))

    def masked(values, mask):
        out = values.astype(float).copy()
        out[~mask] = np.nan
        return out

    ax.fill_between(t, masked(col["band_min"], band_ok), masked(col["band_max"], band_ok),
                    color=run.colour, alpha=0.18, linewidth=0, zorder=1)
    ax.plot(t, masked(col["v_t"], single), color="0.3", linewidth=1.0, zorder=2)
    ax.plot(t, masked(col["sigma_ref_rate"], single), color=run.colour, linewidth=1.6, zorder=3)
    infeasible = single & (col["planner_status"] == "infeasible")
    for t0, t1 in spans(infeasible, t):
        ax.axvspan(t0, t1, color="tab:red", alpha=0.10, linewidth=0, zorder=0)
    limits = robust_limits(masked(col["v_t"], single), masked(col["sigma_ref_rate"], single),
                           masked(col["band_min"], band_ok), masked(col["band_max"], band_ok),
                           margin=0.05)
    if limits:
        ax.set_ylim(max(0.0, limits[0]) if limits[0] > -0.05 else limits[0], limits[1])
    draw_fall(ax, run, xrange_)


def build_figure(runs, window, title):
    op_runs = [r for r in runs if r.strategy == "op"]
    runs_cols = [(r, restrict(r, window)) for r in runs]
    cols = dict((id(r), c) for r, c in runs_cols)
    if window is not None:
        xrange_ = window
    else:
        t0 = min(float(r.time[0]) for r in runs)
        t1 = max(float(r.time[-1]) for r in runs)
        xrange_ = (t0, t1 + 0.01 * (t1 - t0))
    heights = [1.0] * len(runs) + [1.0] + [0.85] * len(op_runs)
    n_rows = len(heights)
    title_in = 0.45                        # suptitle
    runs_in = 0.25 * len(runs) + 0.35      # legend naming the runs, under the title
    key_in = 1.05                          # key of the line styles, at the bottom
    fig_h = 2.5 * sum(heights) + title_in + runs_in + key_in + 0.35
    fig = plt.figure(figsize=(14, fig_h))
    top = 1.0 - (title_in + runs_in + 0.25) / fig_h
    bottom = (key_in + 0.45) / fig_h
    grid = fig.add_gridspec(n_rows, 2, height_ratios=heights, hspace=0.6, wspace=0.16,
                            left=0.06, right=0.985, bottom=bottom, top=top)
    axes = []
    shared = None

    def new_axes(spec):
        nonlocal shared
        ax = fig.add_subplot(spec, sharex=shared)
        shared = shared or ax
        ax.grid(True, linewidth=0.4, alpha=0.5)
        axes.append(ax)
        return ax

    row = 0
    for run in runs:
        for c, axis in enumerate("xy"):
            draw_cop(new_axes(grid[row, c]), run, cols[id(run)], axis, xrange_)
        row += 1
    for c, axis in enumerate("xy"):
        draw_com(new_axes(grid[row, c]), runs_cols, axis, xrange_)
    row += 1
    for run in op_runs:
        draw_velocity(new_axes(grid[row, :]), run, cols[id(run)], xrange_)
        row += 1

    for ax in axes:
        ax.set_xlabel("time [s]", fontsize=9)
        ax.tick_params(labelsize=8)
    shared.set_xlim(*xrange_)

    handles = [Line2D([], [], color=r.colour, linewidth=2.5, label=r.label()) for r in runs]
    fig.legend(handles=handles, loc="upper left", ncol=1, fontsize=9, frameon=False,
               bbox_to_anchor=(0.055, 1.0 - title_in / fig_h))
    keys = [
        Patch(color=POLYGON_COLOUR, alpha=0.7, label="(a) support polygon"),
        Line2D([], [], color="k", linewidth=1.5, label="(a) reference CoP u* (run colour)"),
        Line2D([], [], color=MEASURED_COP_COLOUR, linewidth=0.8, label="(a) measured CoP"),
        Line2D([], [], color="k", linestyle="--", linewidth=1.4,
               label="(b) CoM reference (run colour)"),
        Line2D([], [], color="k", linewidth=1.0, label="(b) CoM measured (run colour)"),
        Patch(color="k", alpha=0.12,
              label="(b) single support" + (", one strip per run, first on top"
                                            if len(runs) > 1 else "")),
        Line2D([], [], color="k", linewidth=1.6, label="(c) granted σ*' (run colour)"),
        Line2D([], [], color="0.3", linewidth=1.0, label="(c) patient's target velocity v_t"),
        Patch(color="k", alpha=0.18, label="(c) feasible-velocity band"),
        Patch(color="tab:red", alpha=0.15, label="(c) planner infeasible"),
        Line2D([], [], color=FALL_COLOUR, linestyle=":", linewidth=1.6,
               label="fall (run colour in (b))"),
    ]
    if not op_runs:
        keys = [k for k in keys if not k.get_label().startswith("(c)")]
    fig.legend(handles=keys, loc="lower left", bbox_to_anchor=(0.055, 0.1 / fig_h), ncol=4,
               fontsize=8.5, frameon=True, framealpha=0.9, edgecolor="0.8")
    fig.suptitle(title, fontsize=13, x=0.06, ha="left", y=1.0 - 0.12 / fig_h, va="top")
    return fig


def default_title(runs, step):
    paces = sorted({str(r.summary["pace"]) for r in runs})
    names = " vs ".join(r.strategy.upper() for r in runs)
    title = f"exorehab walk: {names}"
    if len(paces) == 1:
        title += f", pace {paces[0]}"
    if step is not None:
        title += f" — step {step}"
    return title


def main(argv=None):
    parser = argparse.ArgumentParser(
        prog="plot_walk.py",
        description="Plot `exorehab walk` runs: CoP reference vs support polygon (E1), CoM "
                    "reference vs measured (E5), granted velocity vs v_t and the feasible band "
                    "(E4, OP runs).")
    parser.add_argument("runs", nargs="+", metavar="RUN_DIR",
                        help="run directory with log.csv and summary.json")
    parser.add_argument("-o", "--output", required=True, help="PNG file to write")
    parser.add_argument("--step", type=int, metavar="K",
                        help="restrict the time axis to step K (0-based) and its neighbouring "
                             "double supports")
    parser.add_argument("--title", metavar="T", help="figure title")
    args = parser.parse_args(argv)

    try:
        runs = [read_run(path, NUMERIC_COLUMNS, TEXT_COLUMNS) for path in args.runs]
        for i, run in enumerate(runs):
            run.colour = RUN_COLOURS[i % len(RUN_COLOURS)]
            if run.dropped_rows:
                print(f"{PROG}: {run.path}: skipped {run.dropped_rows} malformed log row(s) "
                      "(truncated log?)", file=sys.stderr)
        window = None
        if args.step is not None:
            windows = [w for w in (step_window(r, args.step) for r in runs) if w is not None]
            if not windows:
                raise UsageError(f"no run reaches step {args.step}")
            window = (min(w[0] for w in windows), max(w[1] for w in windows))
        fig = build_figure(runs, window, args.title or default_title(runs, args.step))
        save_atomically(fig, args.output)
        plt.close(fig)
    except UsageError as error:
        print(f"{PROG}: error: {error}", file=sys.stderr)
        return 2
    print(f"{PROG}: wrote {args.output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
