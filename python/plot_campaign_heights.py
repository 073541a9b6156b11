#!/usr/bin/python3
"""Plot a campaign's completion rate per patient height band, one line per campaign directory.

Usage:  /usr/bin/python3 python/plot_campaign_heights.py DIR[=LABEL] ... -o figure.png
            [--strategy op] [--band 0.05]

Each DIR holds the cases.csv of `exorehab campaign` (columns strategy, height_m, outcome). The
cases of the chosen strategy are binned by the patient's height (bands of --band metres); each
band's completion rate is drawn with its 95 % Wilson interval as an error bar and the band's
case count under it. Used for README's diagnosis of who fell (tall patients after fast swings).

Exit status: 0 on success, 2 on a usage error (no cases.csv, a missing column, no case of the
strategy, no output directory). Needs Debian's python3-matplotlib and python3-numpy (through
walk_data); Agg backend; the PNG is written atomically (walk_data.save_atomically).
"""
import argparse
import csv
import math
import os
import sys

from walk_data import UsageError, save_atomically

COLUMNS = ["strategy", "height_m", "outcome"]
WILSON_Z = 1.959963984540054  # two-sided 95 % normal quantile


def wilson(successes, n):
    """95 % Wilson score interval of a binomial proportion: (centre +- half-width) / (1 + z^2/n)."""
    if n == 0:
        return (0.0, 1.0)
    p = successes / n
    z2 = WILSON_Z * WILSON_Z
    centre = p + z2 / (2 * n)
    half = WILSON_Z * math.sqrt(p * (1 - p) / n + z2 / (4 * n * n))
    return ((centre - half) / (1 + z2 / n), (centre + half) / (1 + z2 / n))


def read_bands(path, strategy, band):
    """{band start [m]: [completed, cases]} of one campaign's cases.csv."""
    name = os.path.join(path, "cases.csv")
    if not os.path.isfile(name):
        raise UsageError(f"{name}: no such file (a campaign directory holds cases.csv)")
    with open(name, newline="") as f:
        reader = csv.DictReader(f)
        missing = [c for c in COLUMNS if c not in (reader.fieldnames or [])]
        if missing:
            raise UsageError(f"{name}: missing column(s) {', '.join(missing)}")
        bands = {}
        for row in reader:
            if row["strategy"] != strategy:
                continue
            start = round(math.floor(float(row["height_m"]) / band + 1e-9) * band, 6)
            counts = bands.setdefault(start, [0, 0])
            counts[0] += row["outcome"] == "completed"
            counts[1] += 1
    if not bands:
        raise UsageError(f"{name}: no case of strategy '{strategy}'")
    return bands


def plot(campaigns, band, strategy, output):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7.5, 4.2))
    for k, (label, bands) in enumerate(campaigns):
        starts = sorted(bands)
        x = [s + band / 2 + (k - (len(campaigns) - 1) / 2) * band * 0.12 for s in starts]
        rate = [100.0 * bands[s][0] / bands[s][1] for s in starts]
        ci = [wilson(*bands[s]) for s in starts]
        low = [max(r - 100.0 * c[0], 0.0) for r, c in zip(rate, ci)]
        high = [max(100.0 * c[1] - r, 0.0) for r, c in zip(rate, ci)]
        ax.errorbar(x, rate, yerr=[low, high], marker="o", capsize=3, label=label)
        if k == 0:
            for xi, s in zip(x, starts):
                ax.annotate(f"n={bands[s][1]}", (xi, 0), textcoords="offset points",
                            xytext=(0, 4), ha="center", fontsize=8)
    ax.set_xlabel("patient height [m]")
    ax.set_ylabel(f"{strategy.upper()} walks completed [%] (95 % Wilson interval)")
    ax.set_ylim(0, 105)
    ax.grid(alpha=0.3)
    ax.legend(loc="center left")
    fig.tight_layout()
    save_atomically(fig, output)


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("campaigns", nargs="+", help="campaign directory, optionally =LABEL")
    parser.add_argument("-o", "--output", required=True, help="PNG to write")
    parser.add_argument("--strategy", default="op", help="op or tr (default op)")
    parser.add_argument("--band", type=float, default=0.05, help="height band [m] (default 0.05)")
    args = parser.parse_args(argv)
    if not args.band > 0:
        print(f"--band must be > 0, got {args.band}", file=sys.stderr)
        return 2
    try:
        campaigns = []
        for item in args.campaigns:
            path, _, label = item.partition("=")
            campaigns.append((label or path, read_bands(path, args.strategy, args.band)))
        plot(campaigns, args.band, args.strategy, args.output)
    except (UsageError, ValueError, OSError) as error:
        print(error, file=sys.stderr)
        return 2
    print(f"wrote {args.output}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
