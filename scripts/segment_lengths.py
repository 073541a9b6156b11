#!/usr/bin/python3
"""Segment lengths set wrong: the outcome of nominal walks over a grid of thigh and shank errors.

Usage:  /usr/bin/python3 scripts/segment_lengths.py [--exorehab BIN] [--config CONTROLLER.yaml]
                                                    [--strategy op] [--errors -5,-2.5,0,2.5,5]
                                                    [--seeds 6] [--jobs 2]

The plant's exoskeleton thigh and shank (exo.thigh_length, exo.shank_length in the model YAML)
are lengthened by each pair of relative errors [%] of --errors, while the controller keeps the
configured lengths: what a practitioner who sets a telescopic segment wrong does to the walk.
Each cell runs one 10-step `exorehab walk` (default patient, nominal pace, default noise) per
noise seed 1..--seeds and prints the count of each outcome (completed / stopped safely / fell /
incomplete).

Exit status: 0 on success, 2 on a usage error (no exorehab binary, a walk that errors).
"""
import argparse
import os
import sys
from concurrent.futures import ThreadPoolExecutor

from walk_runs import require_binary, walk_outcome

HERE = os.path.dirname(os.path.abspath(__file__))
THIGH_LENGTH_M = 0.432  # configs/model.yaml, exo.thigh_length at the reference height
SHANK_LENGTH_M = 0.426  # configs/model.yaml, exo.shank_length
OUTCOMES = ("completed", "stopped_safely", "fell", "incomplete")


def outcome(args, thigh_error, shank_error, seed):
    """The walk's outcome with the plant's segments lengthened by these errors [%]."""
    thigh = THIGH_LENGTH_M * (1.0 + thigh_error / 100.0)
    shank = SHANK_LENGTH_M * (1.0 + shank_error / 100.0)
    walk_args = ["--strategy", args.strategy, "--steps", "10", "--seed", str(seed),
                 "--plant-set", f"exo.thigh_length={thigh:.6f}",
                 "--plant-set", f"exo.shank_length={shank:.6f}"]
    if args.config:
        walk_args += ["--config", args.config]
    return walk_outcome(args.exorehab, walk_args, "segment_lengths")


def parse_errors(text):
    """The relative errors [%] of --errors, or None when it is not a list of numbers."""
    try:
        return [float(x) for x in text.split(",")]
    except ValueError:
        return None


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--exorehab", default=os.path.join(HERE, "..", "build", "exorehab"))
    parser.add_argument("--config", help="controller YAML (default: the built-in defaults)")
    parser.add_argument("--strategy", choices=("op", "tr"), default="op")
    parser.add_argument("--errors", default="-5,-2.5,0,2.5,5", help="relative errors [%%]")
    parser.add_argument("--seeds", type=int, default=6)
    parser.add_argument("--jobs", type=int, default=2)
    args = parser.parse_args()
    if not require_binary(args.exorehab, "segment_lengths"):
        return 2
    if args.seeds < 1:
        print("segment_lengths: --seeds must be at least 1", file=sys.stderr)
        return 2
    errors = parse_errors(args.errors)
    if not errors:
        print(f"segment_lengths: --errors wants numbers separated by commas, got '{args.errors}'",
              file=sys.stderr)
        return 2
    runs = [(t, s, seed) for t in errors for s in errors for seed in range(1, args.seeds + 1)]
    with ThreadPoolExecutor(max_workers=max(args.jobs, 1)) as pool:
        results = list(pool.map(lambda run: outcome(args, *run), runs))
    print(f"{args.strategy}, 10-step nominal walks, {args.seeds} noise seeds per cell: "
          "completed / stopped safely / fell / incomplete")
    print("thigh error [%] \\ shank error [%] | " + " | ".join(f"{s:+g}" for s in errors))
    for i, thigh_error in enumerate(errors):
        cells = []
        for j in range(len(errors)):
            first = (i * len(errors) + j) * args.seeds
            cell = results[first:first + args.seeds]
            cells.append("/".join(str(cell.count(o)) for o in OUTCOMES))
        print(f"{thigh_error:+g} | " + " | ".join(cells))
    return 0


if __name__ == "__main__":
    sys.exit(main())
