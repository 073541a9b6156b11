#!/usr/bin/python3
"""The push margin: the largest pelvis push a nominal walk survives, per strategy and direction.

Usage:  /usr/bin/python3 scripts/push_margin.py [--exorehab BIN] [--config CONTROLLER.yaml]
                                                [--step 3] [--phase 0.5] [--duration 0.1]
                                                [--max 800] [--resolution 5] [--jobs 2]
                                                [--sweep 15]

For each strategy (op, tr) and direction (forward, backward, left, right), bisects the force
magnitude [N] of one `exorehab walk --step-push STEP,PHASE,DURATION,FX,FY` (10 steps, default
patient, noise and seed) between 0 and --max until the bracket is narrower than --resolution,
and prints the largest force at which the walk still completed. A walk that completes at --max
is reported as ">= MAX"; one that falls without a push as "falls unpushed".

The bisection assumes that a walk surviving a force survives every smaller one. Walks are not
always so (a push may fall at 195 N and complete at 330 N): --sweep S also walks every S N from S
to --max and prints, per strategy and direction, the largest force below which every swept force
completed, how many of them completed, and the forces that did not.

Exit status: 0 on success, 2 on a usage error (no exorehab binary, a walk that errors).
"""
import argparse
import os
import sys
from concurrent.futures import ThreadPoolExecutor

from walk_runs import require_binary, walk_outcome

DIRECTIONS = {"forward": (1.0, 0.0), "backward": (-1.0, 0.0), "left": (0.0, 1.0),
              "right": (0.0, -1.0)}
STRATEGIES = ("op", "tr")
HERE = os.path.dirname(os.path.abspath(__file__))


def completes(args, strategy, direction, force):
    """Whether the 10-step walk with this push completes."""
    fx, fy = (force * c for c in DIRECTIONS[direction])
    walk_args = ["--strategy", strategy, "--steps", "10",
                 "--step-push", f"{args.step},{args.phase},{args.duration},{fx},{fy}"]
    if args.config:
        walk_args += ["--config", args.config]
    return walk_outcome(args.exorehab, walk_args, "push_margin") == "completed"


def margin(args, strategy, direction):
    """Largest surviving force [N], bisected (a string for the table)."""
    if not completes(args, strategy, direction, 0.0):
        return "falls unpushed"
    if completes(args, strategy, direction, args.max):
        return f">= {args.max:g}"
    low, high = 0.0, args.max
    while high - low > args.resolution:
        middle = 0.5 * (low + high)
        if completes(args, strategy, direction, middle):
            low = middle
        else:
            high = middle
    return f"{low:.0f}"


def sweep(args, cells):
    """Per cell: (largest force with every swept force up to it completed, completed, swept,
    the forces that did not complete), walking the cells' forces in parallel."""
    forces = [args.sweep * k for k in range(1, int(args.max / args.sweep + 1e-9) + 1)]
    walks = [(cell, force) for cell in cells for force in forces]
    with ThreadPoolExecutor(max_workers=max(args.jobs, 1)) as pool:
        done = list(pool.map(lambda walk: completes(args, *walk[0], walk[1]), walks))
    rows = []
    for i in range(len(cells)):
        outcomes = done[i * len(forces):(i + 1) * len(forces)]
        failed = [f for f, ok in zip(forces, outcomes) if not ok]
        holds = max([0.0] + [f for f in forces if not failed or f < failed[0]])
        rows.append((holds, len(forces) - len(failed), len(forces), failed))
    return rows


def force_ranges(forces, step):
    """"105-120, 150, 240-450" for consecutive runs of swept forces `step` apart [N]."""
    runs = []
    for f in forces:
        if runs and abs(f - runs[-1][1] - step) < 1e-9:
            runs[-1][1] = f
        else:
            runs.append([f, f])
    return ", ".join(f"{a:g}" if a == b else f"{a:g}-{b:g}" for a, b in runs)


def print_sweep(args, cells):
    print(f"swept every {args.sweep:g} N to {args.max:g} N: every force completed up to [N] "
          "(completed / swept; the forces that did not)")
    print("strategy | " + " | ".join(DIRECTIONS))
    rows = sweep(args, cells)
    for i, strategy in enumerate(STRATEGIES):
        cell_rows = rows[i * len(DIRECTIONS):(i + 1) * len(DIRECTIONS)]
        texts = [f"{holds:.0f} ({ok}/{n}" + (f"; {force_ranges(failed, args.sweep)})"
                                             if failed else ")")
                 for holds, ok, n, failed in cell_rows]
        print(f"{strategy} | " + " | ".join(texts))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--exorehab", default=os.path.join(HERE, "..", "build", "exorehab"))
    parser.add_argument("--config", help="controller YAML (default: the built-in defaults)")
    parser.add_argument("--step", type=int, default=3)
    parser.add_argument("--phase", type=float, default=0.5)
    parser.add_argument("--duration", type=float, default=0.1, help="[s]")
    parser.add_argument("--max", type=float, default=800.0, help="[N]")
    parser.add_argument("--resolution", type=float, default=5.0, help="[N]")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--sweep", type=float, default=0.0,
                        help="also walk every SWEEP N up to --max (0: bisection only) [N]")
    args = parser.parse_args()
    if args.sweep < 0.0 or args.max <= 0.0 or args.resolution <= 0.0:
        parser.error("--sweep must be >= 0, --max and --resolution > 0")
    if not require_binary(args.exorehab, "push_margin"):
        return 2
    cells = [(s, d) for s in STRATEGIES for d in DIRECTIONS]
    with ThreadPoolExecutor(max_workers=max(args.jobs, 1)) as pool:
        results = list(pool.map(lambda cell: margin(args, *cell), cells))
    print(f"largest {args.duration * 1000:.0f} ms pelvis push survived at phase {args.phase} of "
          f"step {args.step} [N]")
    print("strategy | " + " | ".join(DIRECTIONS))
    for i, strategy in enumerate(STRATEGIES):
        row = results[i * len(DIRECTIONS):(i + 1) * len(DIRECTIONS)]
        print(f"{strategy} | " + " | ".join(row))
    if args.sweep > 0.0:
        print_sweep(args, cells)
    return 0


if __name__ == "__main__":
    sys.exit(main())
