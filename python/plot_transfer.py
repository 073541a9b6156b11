#!/usr/bin/python3
"""Plot the transfers of a walk: where the lateral DCM goes, and when each sole carries load.

Usage:  /usr/bin/python3 python/plot_transfer.py RUN_DIR [-o transfer.png] [--last SECONDS]

RUN_DIR is written by `exorehab walk ... -o RUN_DIR` (log.csv and summary.json). Draws the last
--last seconds of the walk (default 3; the whole walk when shorter), top to bottom:
  (a) lateral positions [m]: the measured DCM xi_y and its reference xi*_y, the commanded CoP
      u_d_y and the measured CoP, and the support polygon's lateral edges; double supports shaded;
  (b) the measured normal force of each sole [N] (log columns force_left, force_right).
The title gives the outcome. It shows the failure README's "The pushing patient" describes: a
double support that starts before the landing sole carries load, a measured CoP that stays on
the other sole while u_d moves, and the DCM that ends the transfer at the new sole's outer edge.

Exit status: 0 on success, 2 on a usage error (a missing file or column, --last <= 0).
Needs Debian's python3-matplotlib and python3-numpy; Agg backend; the PNG is written atomically.
"""
import argparse
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from walk_data import UsageError, read_run, save_atomically, spans  # noqa: E402

PROG = "plot_transfer"
NUMERIC_COLUMNS = ("xi_y", "xi_ref_y", "u_d_y", "cop_y", "polygon_y_min", "polygon_y_max",
                   "force_left", "force_right")
DS_COLOUR = "0.85"
PACE_CHARACTERS = 60  # a campaign's pace lists ten ratios in full precision: cut for the title


def draw(run, last, out_path):
    time = run.time
    keep = time >= time[-1] - last
    t = time[keep]
    c = {name: run.col[name][keep] for name in NUMERIC_COLUMNS}
    fig, (lateral, forces) = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    for start, end in spans(run.col["phase"][keep] == "double_support", t):
        for axis in (lateral, forces):
            axis.axvspan(start, end, color=DS_COLOUR, lw=0)
    lateral.plot(t, c["xi_y"], color="tab:red", label="DCM xi_y (measured)")
    lateral.plot(t, c["xi_ref_y"], color="tab:red", ls="--", label="xi*_y")
    lateral.plot(t, c["u_d_y"], color="tab:blue", label="u_d_y (commanded CoP)")
    lateral.plot(t, c["cop_y"], color="tab:cyan", lw=0.8, label="measured CoP")
    lateral.plot(t, c["polygon_y_min"], color="k", lw=0.6, label="support polygon")
    lateral.plot(t, c["polygon_y_max"], color="k", lw=0.6)
    lateral.set_ylabel("lateral position y [m]")
    lateral.legend(loc="upper left", fontsize=8, ncol=2)
    forces.plot(t, c["force_left"], color="tab:green", label="left sole")
    forces.plot(t, c["force_right"], color="tab:purple", label="right sole")
    forces.set_ylabel("normal force [N]")
    forces.set_xlabel("time [s] (double supports shaded)")
    forces.legend(loc="upper left", fontsize=8)
    summary = run.summary
    pace = str(summary["pace"])
    pace = pace if len(pace) <= PACE_CHARACTERS else pace[:PACE_CHARACTERS] + "..."
    fig.suptitle(f"{summary['strategy']}, {pace}: {summary['outcome']} "
                 f"({summary['steps_completed']} of {summary['steps_planned']} steps)", fontsize=9)
    fig.tight_layout()
    save_atomically(fig, out_path)
    plt.close(fig)


def main():
    parser = argparse.ArgumentParser(prog=PROG, description=__doc__.splitlines()[0])
    parser.add_argument("run_dir")
    parser.add_argument("-o", "--output", default="transfer.png")
    parser.add_argument("--last", type=float, default=3.0, help="seconds drawn, at the end [s]")
    args = parser.parse_args()
    try:
        if not args.last > 0.0:
            raise UsageError(f"--last must be positive, got {args.last}")
        run = read_run(args.run_dir, numeric_columns=NUMERIC_COLUMNS)
        draw(run, args.last, args.output)
    except UsageError as e:
        print(f"{PROG}: {e}", file=sys.stderr)
        return 2
    print(f"wrote {args.output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
