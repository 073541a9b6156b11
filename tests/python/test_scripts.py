"""The measurement scripts of scripts/: push_margin.py's sweep against its own bisection, which
walks the same pushes (a walk is deterministic: the same push, the same outcome)."""
import re
import subprocess
import sys


def swept_forces(ranges, step=600):
    """[600, 1200] from "600-1200" (runs of forces `step` apart, as the script prints them)."""
    forces = []
    for item in ranges.split(", "):
        low, _, high = item.partition("-")
        forces += list(range(int(low), int(high or low) + 1, step))
    return forces


def test_the_push_sweep_agrees_with_the_bisection(exorehab_bin, source_dir):
    done = subprocess.run(
        [sys.executable, str(source_dir / "scripts" / "push_margin.py"), "--exorehab",
         exorehab_bin, "--max", "1200", "--resolution", "600", "--sweep", "600", "--jobs", "2"],
        capture_output=True, text=True, check=False)
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    sweep_at = next(i for i, line in enumerate(lines) if line.startswith("swept every"))
    bisected = {line.split(" | ")[0]: line.split(" | ")[1:] for line in lines[2:4]}
    swept = {line.split(" | ")[0]: line.split(" | ")[1:] for line in lines[sweep_at + 2:]}
    assert set(bisected) == set(swept) == {"op", "tr"}
    for strategy, cells in swept.items():
        assert len(cells) == 4
        for cell, margin in zip(cells, bisected[strategy]):
            match = re.fullmatch(r"(\d+) \((\d+)/2(?:; ([\d, -]+))?\)", cell)
            assert match, cell
            holds, completed = int(match[1]), int(match[2])
            failed = swept_forces(match[3]) if match[3] else []
            assert completed == 2 - len(failed)
            assert holds == max([0] + [f for f in (600, 1200) if not failed or f < failed[0]])
            # The bisection walks 1200 N, then 600 N when 1200 N does not complete.
            if margin == ">= 1200":
                assert not failed
            else:
                assert 1200 in failed
                assert (600 in failed) == (margin == "0"), (cell, margin)
