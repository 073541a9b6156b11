#!/usr/bin/python3
"""Plot experiment E6: a walk whose simulated patient varies their effort per step.

The experiments are listed in docs/design.md, "Purpose".

Usage:  /usr/bin/python3 python/plot_e6.py RUN_DIR [-o e6.png] [--title T] [--nominal S]

RUN_DIR is written by `exorehab walk --pace patient:R1,R2,... -o RUN_DIR` (log.csv and
summary.json); the patient's effort in step k is R_(k mod n), read from the summary's `pace`.

Draws, top to bottom:
  (a) over time, the patient's requested path velocity v_t and the granted sigma*'
      (sigma_ref_rate), in single support; double supports shaded; each single support labelled
      above the axis with its step number and the patient's effort ratio; the fall, if any;
  (b) per step, the single-support duration against the patient's effort (points numbered by
      step), with the nominal single-support duration, the +-50 % band around it and the
      patient's own duration (nominal / effort); the right axis reads in % of nominal. The step
      in progress at a fall is drawn as an open red marker at its duration so far. The title
      gives the outcome and the measured range.

The nominal single support is `timing.single_support` of configs/gait.yaml next to this script
(the walk's default gait); give --nominal S when the run used another gait configuration.

Exit status: 0 on success, 2 on a usage error: RUN_DIR without log.csv or summary.json, a missing
column or summary key, a pace that is not `patient:R1,R2,...`, no nominal duration.
Needs Debian's python3-matplotlib, python3-numpy (and python3-yaml unless --nominal is given);
Agg backend; the PNG is written atomically (a temporary file next to it, then renamed).
"""
import argparse
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402

from walk_data import UsageError, read_run, save_atomically, spans  # noqa: E402

PROG = "plot_e6"
NUMERIC_COLUMNS = ("v_t", "sigma_ref_rate")
SUMMARY_KEYS = ("single_support_durations_s",)
GAIT_CONFIG = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "configs",
                           "gait.yaml")
STRATEGY_COLOURS = {"op": "tab:blue", "tr": "tab:orange"}
FALL_COLOUR = "tab:red"
DS_COLOUR = "0.55"
BAND = 0.5  # the +-50 % of E6


# ----------------------------------------------------------------------------------------------
# Inputs


def patient_efforts(run):
    """[R1, R2, ...] of the run's `--pace patient:R1,R2,...` (summary `pace`, else setup.pace)."""
    pace = run.summary.get("pace") or run.summary.get("setup", {}).get("pace")
    text = str(pace)
    if not text.startswith("patient:"):
        raise UsageError(f"{run.path}: pace '{text}' is not a simulated patient; E6 needs a run "
                         "of `exorehab walk --pace patient:R1,R2,...`")
    try:
        efforts = [float(r) for r in text[len("patient:"):].split(",")]
    except ValueError:
        raise UsageError(f"{run.path}: cannot read the efforts of pace '{text}'") from None
    if not efforts or not all(r > 0.0 for r in efforts):
        raise UsageError(f"{run.path}: pace '{text}': efforts must be positive ratios")
    return efforts


def nominal_single_support(path=GAIT_CONFIG):
    """timing.single_support [s] of the gait YAML."""
    try:
        import yaml
    except ImportError:
        raise UsageError("python3-yaml is missing: give the nominal duration with --nominal S") \
            from None
    try:
        with open(path) as f:
            value = yaml.safe_load(f)["timing"]["single_support"]
    except (OSError, yaml.YAMLError, KeyError, TypeError) as error:
        raise UsageError(f"{path}: no timing.single_support ({error}); give --nominal S") \
            from None
    return float(value)


def step_durations(run):
    """Single-support duration [s] of each completed step, from the summary."""
    durations = run.summary["single_support_durations_s"]
    if not isinstance(durations, list) or not all(isinstance(d, (int, float)) for d in durations):
        raise UsageError(f"{run.path}: single_support_durations_s is not a list of numbers")
    return [float(d) for d in durations]


def step_spans(run):
    """{step k: (t0, t1)} of each single support in the log (the last one maybe cut by a fall)."""
    single = run.col["phase"] == "single_support"
    result = {}
    for k in np.unique(run.col["step"][single]).astype(int):
        (t0, t1), *_ = spans(single & (run.col["step"] == k), run.time)
        result[int(k)] = (t0, t1)
    return result


def fall_in_step(run, n_completed):
    """(k, duration so far) of the single support in progress at the fall, else None."""
    fall = run.fall_time()
    span = step_spans(run).get(n_completed)
    if fall is None or span is None or span[0] > fall:
        return None
    return n_completed, min(span[1], fall) - span[0]


def outcome_text(run, n_completed):
    s = run.summary
    done = f"{n_completed}/{s['steps_planned']} steps"
    if s["outcome"] == "completed":
        return f"completed {done}"
    fall = run.fall_time()
    if s["outcome"] == "fell" and fall is not None:
        where = (f"during step {n_completed}" if fall_in_step(run, n_completed)
                 else f"before step {n_completed}")
        reason = f", {s['fall_reason']}" if s.get("fall_reason") else ""
        return f"fell {where} (at {fall:.2f} s{reason}), {done} completed"
    return f"{s['outcome']}, {done} completed"


def range_text(durations, nominal):
    if not durations:
        return "no single support completed"
    lo, hi = min(durations), max(durations)
    return (f"single support {lo:.2f}–{hi:.2f} s = {signed(percent(lo, nominal))} % to "
            f"{signed(percent(hi, nominal))} % of nominal {nominal:.2f} s")


def signed(value):
    return f"{value:+.0f}".replace("-", "−")


def percent(duration, nominal):
    return 100.0 * (duration / nominal - 1.0)


# ----------------------------------------------------------------------------------------------
# Drawing


def in_single_support(run, values):
    out = values.astype(float).copy()
    out[run.col["phase"] != "single_support"] = np.nan
    return out


def draw_velocities(ax, run, colour):
    """(a): v_t and the granted sigma*' in single support, double supports shaded."""
    t = run.time
    for t0, t1 in spans(run.col["phase"] == "double_support", t):
        ax.axvspan(t0, t1, color=DS_COLOUR, alpha=0.18, linewidth=0, zorder=0)
    v_t = in_single_support(run, run.col["v_t"])
    granted = in_single_support(run, run.col["sigma_ref_rate"])
    ax.plot(t, granted, color=colour, linewidth=2.2, alpha=0.85, zorder=2)
    ax.plot(t, v_t, color="0.15", linewidth=0.7, zorder=3)  # on top: visible where granted
    finite = np.concatenate([v_t[np.isfinite(v_t)], granted[np.isfinite(granted)]])
    top = float(np.percentile(finite, 99.8)) if finite.size else 1.0
    ax.set_ylim(0.0, 1.22 * top)  # headroom for the legend; take-off spikes of v_t run off
    ax.set_xlim(float(t[0]), float(t[-1]) + 0.01 * float(t[-1] - t[0]))
    ax.set_ylabel("path velocity [rad/s]")
    ax.set_xlabel("time [s]")


def label_efforts(ax, run, efforts):
    """Step number and effort ratio above each single support."""
    for k, (t0, t1) in step_spans(run).items():
        ax.text(0.5 * (t0 + t1), 1.01, f"{k}\n×{ratio_text(efforts[k % len(efforts)])}",
                transform=ax.get_xaxis_transform(), ha="center", va="bottom", fontsize=8.5,
                linespacing=1.1, clip_on=False)
    ax.text(0.0, 1.01, "step\neffort", transform=ax.transAxes, ha="right", va="bottom",
            fontsize=8, color="0.35", linespacing=1.1)


def ratio_text(r):
    return f"{r:.1f}" if abs(10.0 * r - round(10.0 * r)) < 1e-9 else f"{r:g}"


def draw_fall(ax, run):
    fall = run.fall_time()
    if fall is not None:
        ax.axvline(fall, color=FALL_COLOUR, linestyle=":", linewidth=1.8, zorder=5)


def velocity_legend(ax, colour, fell):
    handles = [Line2D([], [], color="0.15", linewidth=0.7, label="patient's requested v_t"),
               Line2D([], [], color=colour, linewidth=2.2, alpha=0.85,
                      label="granted σ*' (sigma_ref_rate)"),
               Patch(color=DS_COLOUR, alpha=0.18, label="double support")]
    if fell:
        handles.append(Line2D([], [], color=FALL_COLOUR, linestyle=":", linewidth=1.8,
                              label="fall"))
    ax.legend(handles=handles, loc="upper center", fontsize=8.5, ncol=len(handles),
              framealpha=0.9)


def draw_reference(ax, nominal, efforts):
    """Nominal single support, its +-50 % band and the patient's own duration nominal / R."""
    ax.axhspan((1 - BAND) * nominal, (1 + BAND) * nominal, color="tab:green", alpha=0.10,
               linewidth=0, label="nominal ±50 %")
    ax.axhline(nominal, color="tab:green", linestyle="--", linewidth=1.3,
               label=f"nominal single support {nominal:.2f} s")
    r = np.linspace(0.9 * min(efforts), 1.1 * max(efforts), 200)
    ax.plot(r, nominal / r, color="0.45", linestyle=":", linewidth=1.3,
            label="patient's own pace: nominal / effort")


def draw_durations(ax, efforts, durations, colour, strategy):
    """One numbered point per completed step: (effort, single-support duration)."""
    x = [efforts[k % len(efforts)] for k in range(len(durations))]
    ax.scatter(x, durations, s=36, color=colour, edgecolor="k", linewidth=0.5, zorder=4,
               label=f"{strategy.upper()}: completed step k")
    for k, (xk, yk) in enumerate(zip(x, durations)):
        ax.annotate(str(k), (xk, yk), xytext=(5, 3), textcoords="offset points", fontsize=8.5)


def draw_fall_step(ax, efforts, fall_step):
    k, so_far = fall_step
    r = efforts[k % len(efforts)]
    ax.scatter([r], [so_far], s=60, facecolor="none", edgecolor=FALL_COLOUR, linewidth=1.5,
               zorder=5, label=f"step {k}: fell after {so_far:.2f} s")
    ax.annotate(str(k), (r, so_far), xytext=(5, 3), textcoords="offset points", fontsize=8.5,
                color=FALL_COLOUR)


def percent_axis(ax, nominal):
    right = ax.secondary_yaxis("right", functions=(lambda y: percent(y, nominal),
                                                   lambda p: nominal * (1.0 + p / 100.0)))
    right.set_ylabel("% of nominal")


def build_figure(run, efforts, nominal, title):
    colour = STRATEGY_COLOURS.get(run.strategy, "tab:purple")
    durations = step_durations(run)
    fall_step = fall_in_step(run, len(durations))
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(12, 9),
                                      gridspec_kw={"height_ratios": [1.0, 1.15], "hspace": 0.42})
    fig.subplots_adjust(left=0.07, right=0.92, top=0.87, bottom=0.07)
    draw_velocities(top, run, colour)
    label_efforts(top, run, efforts)
    draw_fall(top, run)
    velocity_legend(top, colour, run.fall_time() is not None)
    top.set_title("(a) patient's requested v_t and granted σ*' over the walk", loc="left",
                  fontsize=10, pad=30)
    draw_reference(bottom, nominal, efforts)
    draw_durations(bottom, efforts, durations, colour, run.strategy)
    if fall_step:
        draw_fall_step(bottom, efforts, fall_step)
    bottom.set_xlim(0.9 * min(efforts) - 0.05, 1.1 * max(efforts) + 0.05)
    bottom.set_ylim(0.0, max([(1 + BAND) * nominal * 1.12] + [1.08 * d for d in durations]))
    percent_axis(bottom, nominal)
    bottom.set_xlabel("patient's effort in the step (× nominal pace)")
    bottom.set_ylabel("single-support duration [s]")
    bottom.set_title(f"(b) single support per step vs effort — {run.strategy.upper()} "
                     f"{outcome_text(run, len(durations))}\n{range_text(durations, nominal)}",
                     loc="left", fontsize=10)
    bottom.legend(loc="upper right", fontsize=8.5, framealpha=0.9)
    for ax in (top, bottom):
        ax.grid(True, linewidth=0.4, alpha=0.5)
    fig.suptitle(title, x=0.07, ha="left", fontsize=12.5)
    return fig


def default_title(run):
    return (f"E6: {run.strategy.upper()}, simulated patient varying effort per step "
            f"({run.summary['pace']}, seed {run.summary.get('setup', {}).get('seed', '?')})")


def main(argv=None):
    parser = argparse.ArgumentParser(
        prog="plot_e6.py",
        description="Plot E6: granted velocity over a walk with a simulated patient varying "
                    "effort, and the single-support durations against the effort.")
    parser.add_argument("run", metavar="RUN_DIR",
                        help="run directory of `exorehab walk --pace patient:...`")
    parser.add_argument("-o", "--output", default="e6.png", help="PNG file (default e6.png)")
    parser.add_argument("--title", metavar="T", help="figure title")
    parser.add_argument("--nominal", type=float, metavar="S",
                        help="nominal single-support duration [s] (default: timing."
                             "single_support of configs/gait.yaml)")
    args = parser.parse_args(argv)
    try:
        run = read_run(args.run, NUMERIC_COLUMNS, summary_keys=SUMMARY_KEYS)
        if run.dropped_rows:
            print(f"{PROG}: {run.path}: skipped {run.dropped_rows} malformed log row(s)",
                  file=sys.stderr)
        efforts = patient_efforts(run)
        nominal = args.nominal if args.nominal is not None else nominal_single_support()
        if not nominal > 0.0:
            raise UsageError(f"nominal single-support duration {nominal} s is not positive")
        fig = build_figure(run, efforts, nominal, args.title or default_title(run))
        save_atomically(fig, args.output)
        plt.close(fig)
    except UsageError as error:
        print(f"{PROG}: error: {error}", file=sys.stderr)
        return 2
    durations = step_durations(run)
    print(f"{PROG}: wrote {args.output} ({run.strategy.upper()} "
          f"{outcome_text(run, len(durations))}; {range_text(durations, nominal)})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
