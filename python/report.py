#!/usr/bin/python3
"""One self-contained HTML report of a walk, a stability map or a campaign (`exorehab report`).

Usage:  /usr/bin/python3 python/report.py DIR -o REPORT_DIR [--version V] [--command C]

DIR is what `exorehab walk -o DIR` (summary.json, log.csv), `exorehab map -o DIR` (map.csv,
map.yaml) or `exorehab campaign SPEC -o DIR` (cases.csv, summary.json, spec.yaml) wrote; the
kind is recognised from those files. REPORT_DIR/index.html is written (atomically): an
explanation of what was run for a reader who never ran the tool, the figures (drawn by the
python/plot_*.py scripts beside this one, embedded as PNG data, so the page is one file), the
tables of the results, the settings that made them (the YAML files of DIR) and the version.

Exit status: 0 on success, 2 on a usage error (DIR missing or of no known kind, a plot script
failing on it). Needs Debian's python3-matplotlib; Agg backend.
"""
import argparse
import base64
import csv
import datetime
import html
import json
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
STRATEGIES = {"op": "OP, online planning", "tr": "TR, time rescaling"}
STYLE = """
body { font-family: sans-serif; max-width: 1100px; margin: 2em auto; color: #222; line-height: 1.45; }
h1 { font-size: 1.6em; } h2 { border-bottom: 1px solid #ccc; padding-bottom: .2em; margin-top: 2em; }
table { border-collapse: collapse; margin: 1em 0; } td, th { border: 1px solid #bbb; padding: .25em .6em; }
th { background: #eee; text-align: left; } td.num { text-align: right; font-variant-numeric: tabular-nums; }
figure { margin: 1.5em 0; } figure img { max-width: 100%; border: 1px solid #ddd; }
figcaption { font-size: .92em; color: #444; } pre { background: #f6f6f6; padding: .8em; overflow-x: auto; }
.outcome-completed, .outcome-stable { color: #2e7d32; font-weight: bold; }
.outcome-fell, .outcome-fall { color: #c62828; font-weight: bold; }
dl dt { font-weight: bold; } footer { margin-top: 3em; font-size: .85em; color: #666; }
"""
GLOSSARY = [
    ("Single support", "the phase of a step when one foot carries the robot and the other swings."),
    ("Patient's pace v_t", "how fast the patient drives the swing leg along its nominal path "
     "[rad/s of path progress]; 1x nominal is the pace of the pre-planned gait."),
    ("Granted velocity sigma*'", "the pace the controller lets the leg go at. Equal to v_t when "
     "the patient's wish is safe (granted); slower or faster when it is not (overridden)."),
    ("CoM, DCM", "the centre of mass of patient and robot, and its divergent component of "
     "motion (CoM + velocity / omega): where the CoP must be for the robot to come to rest."),
    ("CoP u*, u_d", "centre of pressure under the feet: u* the reference the balance planner "
     "chose, u_d what the balance controller commanded; both must stay inside the support "
     "polygon (the sole, or the soles, on the ground)."),
    ("OP, TR", "the two ways of following the patient: OP re-plans the balance every millisecond "
     "for the pace asked (this project); TR replays the pre-planned balance faster or slower "
     "(the naive baseline)."),
]


def fail(message):
    print(f"report.py: {message}", file=sys.stderr)
    sys.exit(2)


def esc(value):
    return html.escape(str(value))


def number(value, digits=3):
    if value is None:
        return "-"
    if isinstance(value, float):
        return f"{value:.{digits}f}"
    return str(value)


def table(header, rows, numeric=None):
    """An HTML table; `numeric` lists the column indices aligned right."""
    numeric = set(numeric or [])
    out = ["<table><tr>" + "".join(f"<th>{esc(h)}</th>" for h in header) + "</tr>"]
    for row in rows:
        cells = []
        for i, value in enumerate(row):
            css = ' class="num"' if i in numeric else ""
            cells.append(f"<td{css}>{value}</td>")
        out.append("<tr>" + "".join(cells) + "</tr>")
    return "\n".join(out) + "</table>"


def figure(script, args, caption, name):
    """Runs python/SCRIPT ARGS -o a temporary PNG and returns its embedded <figure>."""
    with tempfile.TemporaryDirectory() as work:
        png = os.path.join(work, name + ".png")
        command = [sys.executable, os.path.join(HERE, script)] + args + ["-o", png]
        result = subprocess.run(command, capture_output=True, text=True)
        if result.returncode != 0 or not os.path.isfile(png):
            fail(f"{script} failed on {' '.join(args)}: {result.stderr.strip()}")
        with open(png, "rb") as f:
            data = base64.b64encode(f.read()).decode("ascii")
    return (f'<figure id="{esc(name)}"><img alt="{esc(caption)}" data-figure="{esc(name)}" '
            f'src="data:image/png;base64,{data}"><figcaption>{caption}</figcaption></figure>')


def read_text(path):
    with open(path) as f:
        return f.read()


def settings_section(directory, names, intro):
    parts = [f"<h2>Settings</h2><p>{intro}</p>"]
    for name in names:
        path = os.path.join(directory, name)
        if os.path.isfile(path):
            parts.append(f"<details><summary>{esc(name)}</summary><pre>{esc(read_text(path))}"
                         "</pre></details>")
    return "\n".join(parts)


def glossary():
    items = "".join(f"<dt>{esc(term)}</dt><dd>{esc(text)}</dd>" for term, text in GLOSSARY)
    return f"<h2>Words used</h2><dl>{items}</dl>"


# ---------------------------------------------------------------------------------------------
# A walk
def walk_outcome_table(summary):
    setup = summary.get("setup", {})
    ss = summary.get("single_support_durations_s") or []
    errors = summary.get("end_of_step_com_error_m") or []
    outcome = summary["outcome"]
    fell = ""
    if summary.get("fall_reason"):
        fell = f" ({esc(summary['fall_reason'])} at {number(summary.get('fall_time_s'))} s)"
    rows = [
        ("Outcome", f'<span class="outcome-{esc(outcome)}">{esc(outcome)}</span>{fell}'),
        ("Strategy", esc(STRATEGIES.get(summary.get("strategy"), summary.get("strategy")))),
        ("Patient's pace (--pace)", esc(summary.get("pace"))),
        ("Steps completed", f"{summary.get('steps_completed')} of {summary.get('steps_planned')}"),
        ("Single support [s]", f"{number(min(ss))} to {number(max(ss))}" if ss else "-"),
        ("Largest end-of-step CoM error [m]", number(max(errors), 4) if errors else "-"),
        ("Largest distance of u* outside the sole [m]",
         number(summary.get("max_reference_cop_outside_m"), 4)),
        ("Practitioner's largest help force [N]", number(summary.get("max_help_force_N"), 1)),
        ("Controller tick mean / p99 [us]",
         f"{number(summary['tick_us']['mean'], 1)} / {number(summary['tick_us']['p99'], 1)}"),
        ("Simulated time [s], real-time factor",
         f"{number(summary.get('simulated_time_s'))}, {number(summary.get('realtime_factor'), 1)}x"),
        ("Patient (controller's model)", f"{setup.get('patient_mass_kg')} kg, "
         f"{setup.get('patient_height_m')} m"),
        ("Patient (simulated plant)", f"{setup.get('plant_mass_kg')} kg, "
         f"{setup.get('plant_height_m')} m"),
        ("Sensor-noise seed", esc(setup.get("seed"))),
    ]
    return table(["", "value"], rows)


def walk_steps_table(summary):
    ss = summary.get("single_support_durations_s") or []
    errors = summary.get("end_of_step_com_error_m") or []
    rows = []
    for k in range(max(len(ss), len(errors))):
        rows.append((k, number(ss[k]) if k < len(ss) else "-",
                     number(errors[k], 4) if k < len(errors) else "-"))
    return table(["step", "single support [s]", "end-of-step CoM error [m]"], rows, [0, 1, 2])


def walk_report(directory):
    summary = json.loads(read_text(os.path.join(directory, "summary.json")))
    for key in ("outcome", "tick_us"):
        if key not in summary:
            fail(f"{directory}/summary.json has no '{key}': not a walk of exorehab walk")
    title = (f"Walk: {STRATEGIES.get(summary.get('strategy'), summary.get('strategy'))}, "
             f"pace {summary.get('pace')}")
    body = [
        "<p>One simulated walk of a patient in a self-balanced lower-limb exoskeleton "
        "(12 motorised joints, no crutches). The patient drives the swing leg along its "
        "pre-planned path at their own pace; the controller keeps the robot balanced and "
        "decides, every millisecond, how much of that pace it can safely grant. The simulation "
        "(MuJoCo) has real foot contacts and noisy sensors; the controller sees the sensors only.</p>",
        "<h2>Result</h2>", walk_outcome_table(summary),
        "<h2>Balance over the walk</h2>",
        figure("plot_walk.py", [directory],
               "Top: the reference CoP u* (should stay inside the support polygon) and the "
               "measured CoP. Then the CoM, reference dashed and measured solid, forward (x) and "
               "sideways (y), single supports shaded. For OP, the granted velocity against the "
               "patient's pace inside the band of feasible velocities.", "walk"),
        figure("plot_e6.py", [directory],
               "Top: the simulated patient's pace v_t and the granted velocity sigma*' over the "
               "walk, double supports shaded, each step labelled with its effort. Bottom: each "
               "step's single-support duration against the effort.", "steps")
        if str(summary.get("pace", "")).startswith("patient:") else "",
        figure("plot_transfer.py", [directory, "--last", "3"],
               "The last three seconds: sideways DCM and its reference, commanded and measured "
               "CoP with the support polygon, and each sole's normal force.", "transfer"),
        "<h2>Steps</h2>", walk_steps_table(summary),
        "<h2>Set-up</h2><p>How the walk was set up (summary.json, \"setup\").</p>",
        table(["key", "value"], [(esc(k), esc(v)) for k, v in summary.get("setup", {}).items()]),
        settings_section(directory, ["controller.yaml", "simulator.yaml"],
                         "The configuration files of this run, every key as used: the controller "
                         "and the simulated plant (noise, practitioner, patient, fall criteria)."),
    ]
    return title, body


# ---------------------------------------------------------------------------------------------
# A stability map
def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def map_tables(rows):
    parts = []
    for strategy in sorted({r["strategy"] for r in rows}, reverse=True):
        cells = [r for r in rows if r["strategy"] == strategy]
        counts = {}
        for r in cells:
            counts[r["outcome"]] = counts.get(r["outcome"], 0) + 1
        parts.append(f"<h3>{esc(STRATEGIES.get(strategy, strategy))}</h3>")
        parts.append(table(["outcome", "cells"], sorted(counts.items()), [1]))
        durations = sorted({float(r["duration_ms"]) for r in cells})
        magnitudes = sorted({float(r["magnitude"]) for r in cells})
        grid = {(float(r["magnitude"]), float(r["duration_ms"])): r for r in cells}
        lines = []
        for m in magnitudes:
            line = [f"{m:.2f}"]
            for d in durations:
                r = grid.get((m, d))
                out = r["outcome"] if r else "-"
                line.append(f'<span class="outcome-{esc(out)}">{esc(out)}</span>'
                            + (f" ({esc(r['steps_completed'])})" if r else ""))
            lines.append(line)
        parts.append(table(["pace ratio \\ duration [ms]"] + [f"{d:g}" for d in durations], lines))
    return "\n".join(parts)


def map_report(directory):
    rows = read_csv(os.path.join(directory, "map.csv"))
    if not rows:
        fail(f"{directory}/map.csv has no cell")
    body = [
        "<p>A stability map: many short simulated walks, each with a patient who asks for a "
        "different pace (a ratio to the nominal pace) during the first part of every step "
        "(the duration). A cell is stable when the walk completes, stable with help when it "
        "completes only with a practitioner's light hand at the pelvis, fall otherwise; "
        "infeasible cells (the patient would finish the step before the pace ends) are not "
        "walked. Numbers in brackets: steps completed.</p>",
        figure("plot_map.py", [directory], "The map: one panel per strategy, duration of the "
               "changed pace on x, pace ratio on y; green stable, orange stable with help, red "
               "fall, hatched infeasible.", "map"),
        "<h2>Cells</h2>", map_tables(rows),
        settings_section(directory, ["map.yaml"],
                         "The grid, the practitioner's help cap and the fingerprint of the walks' "
                         "configuration."),
    ]
    return "Stability map", body


# ---------------------------------------------------------------------------------------------
# A campaign
def rate_row(name, stats):
    low, high = stats.get("wilson95", [None, None])
    return (esc(name), stats.get("walks"), stats.get("completed"), stats.get("fell"),
            f"{100 * stats.get('completion_rate', 0):.1f} %",
            f"[{100 * low:.1f}, {100 * high:.1f}] %" if low is not None else "-")


def campaign_figure(summary):
    """Completion rates with their 95 % intervals, per strategy and effort class (drawn here)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    strategies = list(summary["strategies"].keys())
    groups = ["overall"] + list(summary["strategies"][strategies[0]].get("classes", {})
                                .get("effort", {}).keys())
    fig, ax = plt.subplots(figsize=(8, 3.8))
    width = 0.8 / max(1, len(strategies))
    for i, s in enumerate(strategies):
        data = summary["strategies"][s]
        stats = [data["overall"]] + [data["classes"]["effort"][g] for g in groups[1:]]
        rates = [100 * st["completion_rate"] for st in stats]
        low = [r - 100 * st["wilson95"][0] for r, st in zip(rates, stats)]
        high = [100 * st["wilson95"][1] - r for r, st in zip(rates, stats)]
        xs = [k + (i - (len(strategies) - 1) / 2) * width for k in range(len(groups))]
        ax.bar(xs, rates, width, yerr=[low, high], capsize=3, label=STRATEGIES.get(s, s))
    ax.set_xticks(range(len(groups)), [g.replace("_", " ") for g in groups])
    ax.set_ylabel("walks completed [%]")
    ax.set_ylim(0, 100)
    ax.legend()
    ax.set_title(f"Campaign {summary.get('campaign')}: completion with 95 % Wilson intervals")
    fig.tight_layout()
    with tempfile.TemporaryDirectory() as work:
        png = os.path.join(work, "rates.png")
        fig.savefig(png, dpi=110)
        with open(png, "rb") as f:
            data = base64.b64encode(f.read()).decode("ascii")
    caption = ("Share of walks completed, per strategy, over all cases and per effort class "
               "(holding back, near nominal, pushing); bars: 95 % Wilson intervals.")
    return (f'<figure id="rates"><img alt="{esc(caption)}" data-figure="rates" '
            f'src="data:image/png;base64,{data}"><figcaption>{caption}</figcaption></figure>')


def campaign_report(directory):
    summary = json.loads(read_text(os.path.join(directory, "summary.json")))
    if "strategies" not in summary:
        fail(f"{directory}/summary.json has no 'strategies': not a campaign summary")
    tables = []
    for strategy, data in summary["strategies"].items():
        rows = [rate_row("all cases", data["overall"])]
        for kind, classes in data.get("classes", {}).items():
            for name, stats in classes.items():
                rows.append(rate_row(f"{kind}: {name}", stats))
        tables.append(f"<h3>{esc(STRATEGIES.get(strategy, strategy))}</h3>")
        tables.append(table(["cases", "walks", "completed", "fell", "completion",
                             "95 % interval"], rows, [1, 2, 3, 4, 5]))
    done = f"{summary.get('cases_done')} of {summary.get('cases_expected')} cases"
    body = [
        f"<p>A campaign: {esc(done)} drawn at random from a specification (patients' size, "
        "effort and behaviour, sensor noise, pushes), each walked by every strategy on the same "
        "patient. The completion rate of each strategy comes with its 95 % Wilson interval: "
        "the range the true rate lies in with 95 % confidence given the number of walks.</p>",
        campaign_figure(summary),
        "<h2>Completion rates</h2>", "\n".join(tables),
        settings_section(directory, ["spec.yaml", "controller.yaml", "simulator.yaml"],
                         "The campaign specification (the distributions the cases were drawn "
                         "from) and the configurations every case started from. Each case's "
                         "parameters are in cases.csv next to them."),
    ]
    return f"Campaign {summary.get('campaign')}", body


# ---------------------------------------------------------------------------------------------
def source_commit():
    """The commit of the source tree this script is in (and whether it has local changes)."""
    try:
        commit = subprocess.run(["git", "-C", HERE, "describe", "--always", "--dirty"],
                                capture_output=True, text=True, timeout=10)
    except (OSError, subprocess.TimeoutExpired):
        return ""
    return commit.stdout.strip() if commit.returncode == 0 else ""


def kind_of(directory):
    has = lambda name: os.path.isfile(os.path.join(directory, name))
    if has("map.csv"):
        return "map"
    if has("cases.csv") and has("summary.json"):
        return "campaign"
    if has("summary.json") and has("log.csv"):
        return "walk"
    return None


def write_atomically(path, text):
    directory = os.path.dirname(path) or "."
    fd, temporary = tempfile.mkstemp(dir=directory, suffix=".tmp")
    try:
        with os.fdopen(fd, "w") as f:
            f.write(text)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(temporary, 0o666 & ~umask)  # mkstemp makes it 0600; a report is for reading
        os.replace(temporary, path)
    except BaseException:
        os.unlink(temporary)
        raise


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("directory", metavar="DIR", help="a walk, map or campaign directory")
    parser.add_argument("-o", "--output", required=True, help="report directory to write")
    parser.add_argument("--version", default="unknown", help="exorehab version to print")
    parser.add_argument("--command", default="", help="the command that made DIR, if known")
    args = parser.parse_args()
    directory = os.path.abspath(args.directory)
    if not os.path.isdir(directory):
        fail(f"{args.directory}: no such directory")
    kind = kind_of(directory)
    if kind is None:
        fail(f"{args.directory}: neither a walk (summary.json, log.csv), a map (map.csv) nor a "
             "campaign (cases.csv, summary.json)")
    title, body = {"walk": walk_report, "map": map_report, "campaign": campaign_report}[kind](directory)
    version = args.version + (f", source {source_commit()}" if source_commit() else "")
    now = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    page = (f"<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            f"<title>{esc(title)}</title><style>{STYLE}</style></head><body>\n"
            f"<h1>{esc(title)}</h1>\n" + "\n".join(body) + "\n" + glossary() +
            f"\n<footer>exorehab {esc(version)}; report of {esc(directory)} ({kind}), "
            f"written {now}.</footer>\n</body></html>\n")
    os.makedirs(args.output, exist_ok=True)
    index = os.path.join(args.output, "index.html")
    write_atomically(index, page)
    print(f"report: wrote {index} ({kind}, {len(page) // 1024} KiB)")


if __name__ == "__main__":
    main()
