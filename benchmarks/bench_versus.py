"""Real-time factors of this tree against another commit, side by side.

    python3 benchmarks/bench_versus.py c012665 --scenarios planar_adaptive mm_dls_gpm_tuned

Checks the commit out into a temporary git worktree, then runs each scenario
in both trees in turn (A B A B …, `--repeats` times, each run a fresh
process with its tree first on PYTHONPATH, `--duration` s simulated, no
plots), and prints the median and range of each tree's real-time factor and
their ratio. Interleaving keeps the load of a shared machine the same for
both. Each tree's first run of a scenario compiles or loads its numba
kernels; a warm-up run per tree and scenario is not counted.
"""

import argparse
import os
import re
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

from common import machine

ROOT = Path(__file__).resolve().parent.parent
FACTOR = re.compile(r"real-time factor ([0-9.]+)")


def real_time_factor(tree, scenario, duration, out):
    """One run of `python -m diagrams` in `tree`; its printed real-time factor."""
    env = dict(os.environ, PYTHONPATH=str(tree))
    done = subprocess.run([sys.executable, "-m", "diagrams", scenario, "--duration", str(duration),
                           "--no-plots", "--out", str(out)], cwd=tree, env=env,
                          capture_output=True, text=True)
    match = FACTOR.search(done.stdout)
    if match is None:
        raise RuntimeError(f"{tree.name}: {scenario}: no real-time factor in its output:\n"
                           f"{done.stdout}{done.stderr}")
    return float(match.group(1))


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("commit", help="the commit to compare against (e.g. c012665)")
    parser.add_argument("--scenarios", nargs="+", default=["planar_adaptive", "mm_egpm_fuzzy_nn",
                                                           "mm_dls_gpm_tuned"])
    parser.add_argument("--duration", type=float, default=3.0, help="s simulated per run")
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    print(machine())
    with tempfile.TemporaryDirectory() as tmp:
        other = Path(tmp) / "other"
        subprocess.run(["git", "worktree", "add", "--detach", str(other), args.commit],
                       cwd=ROOT, check=True, capture_output=True)
        try:
            trees = {"this tree": ROOT, args.commit: other}
            rows = []
            for scenario in args.scenarios:
                factors = {name: [] for name in trees}
                for name, tree in trees.items():  # warm-up: numba's cache
                    real_time_factor(tree, scenario, 0.05, Path(tmp) / "out")
                for _ in range(args.repeats):
                    for name, tree in trees.items():
                        factors[name].append(real_time_factor(tree, scenario, args.duration,
                                                              Path(tmp) / "out"))
                rows.append((scenario, factors))
        finally:
            subprocess.run(["git", "worktree", "remove", "--force", str(other)], cwd=ROOT,
                           capture_output=True)
    print(f"\nreal-time factor, median (range) of {args.repeats} interleaved runs of "
          f"{args.duration:g} s\n")
    print(f"| scenario | this tree | {args.commit} | ratio |")
    print("|---|---|---|---|")
    for scenario, factors in rows:
        mine, theirs = factors["this tree"], factors[args.commit]
        cell = [f"{statistics.median(f):.2f} ({min(f):.2f}–{max(f):.2f})" for f in (mine, theirs)]
        print(f"| {scenario} | {cell[0]} | {cell[1]} | "
              f"{statistics.median(mine) / statistics.median(theirs):.2f} |")


if __name__ == "__main__":
    main()
