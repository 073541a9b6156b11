"""One `exorehab walk` and its outcome, for the measurement scripts of this folder
(segment_lengths.py), which runs many of them in parallel threads."""
import json
import os
import subprocess
import sys
import tempfile


def require_binary(exorehab, tool):
    """Whether `exorehab` is an executable; prints the usage error of `tool` when not."""
    if os.access(exorehab, os.X_OK):
        return True
    print(f"{tool}: no exorehab binary at {exorehab} (give --exorehab)", file=sys.stderr)
    return False


def walk_outcome(exorehab, walk_args, tool):
    """The `outcome` of summary.json after `exorehab walk WALK_ARGS -o TMP` (completed,
    stopped_safely, fell, incomplete). A walk that errors (an exit status other than 0 and 1, 1
    being a walk that did not complete, or no summary.json: a bad option or configuration) ends
    the script with exit status 2 and the walk's message."""
    with tempfile.TemporaryDirectory() as out:
        command = [exorehab, "walk", *walk_args, "-o", out]
        done = subprocess.run(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                              text=True)
        summary = os.path.join(out, "summary.json")
        if done.returncode not in (0, 1) or not os.path.exists(summary):
            print(f"{tool}: {' '.join(command)} failed: {done.stderr.strip()}", file=sys.stderr)
            sys.exit(2)
        with open(summary, encoding="utf-8") as f:
            return json.load(f)["outcome"]
