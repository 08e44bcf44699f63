"""Are this tree's results the same as another commit's? Every array, every metric.

    python3 benchmarks/compare_results.py c012665 --duration 2
    python3 benchmarks/compare_results.py --against-dir /tmp/ref --duration 2

Runs every shipped scenario (or `--scenarios`) for `--duration` s in this tree
and in the other one (a commit checked out into a temporary git worktree, or
a folder of results files written earlier with `--keep`), each run a fresh
process with its tree first on PYTHONPATH, and compares the results files:
for each array the largest absolute difference (0 means bit-identical), and
for each per-step metric in meta the same. Wall time and the real-time
factor are not compared. Exit code 1 when any difference exceeds
`--tolerance` (0 by default: bit-identical).
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent


def scenario_ids(tree):
    return sorted(p.stem for p in (tree / "diagrams" / "scenarios").glob("*.yaml"))


def run_all(tree, scenarios, duration, out):
    env = dict(os.environ, PYTHONPATH=str(tree))
    for scenario in scenarios:
        subprocess.run([sys.executable, "-m", "diagrams", scenario, "--duration", str(duration),
                        "--no-plots", "--out", str(out)], cwd=tree, env=env,
                       capture_output=True, text=True)


def load(path):
    with np.load(path) as data:
        arrays = {k: data[k] for k in data.files if k != "meta"}
        meta = json.loads(str(data["meta"]))
    return arrays, meta


def differences(mine, theirs):
    """{name: largest |difference|} over arrays and metrics; inf for a missing
    name or a shape change."""
    (a, ma), (b, mb) = mine, theirs
    out = {}
    for k in sorted(set(a) | set(b)):
        if k not in a or k not in b or a[k].shape != b[k].shape:
            out[k] = float("inf")
        elif a[k].size:
            d = np.abs(a[k].astype(float) - b[k].astype(float))
            out[k] = float(np.nanmax(np.where(np.isnan(a[k]) & np.isnan(b[k]), 0.0, d)))
    for k in sorted(set(ma.get("metrics", {})) | set(mb.get("metrics", {}))):
        x, y = ma.get("metrics", {}).get(k), mb.get("metrics", {}).get(k)
        if isinstance(x, (int, float)) and isinstance(y, (int, float)):
            same = x == y or (np.isnan(x) and np.isnan(y))
            out[f"metrics.{k}"] = 0.0 if same else abs(float(x) - float(y))
        elif x != y:
            out[f"metrics.{k}"] = float("inf")
    events = [[(e["type"], e.get("time")) for e in m["events"]] for m in (ma, mb)]
    out["events"] = 0.0 if events[0] == events[1] else float("inf")
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("commit", nargs="?", help="the commit to compare against")
    parser.add_argument("--against-dir", type=Path, help="results files written earlier")
    parser.add_argument("--scenarios", nargs="+")
    parser.add_argument("--duration", type=float, default=2.0, help="s simulated per run")
    parser.add_argument("--tolerance", type=float, default=0.0)
    parser.add_argument("--keep", type=Path, help="write this tree's results files here")
    args = parser.parse_args()
    if (args.commit is None) == (args.against_dir is None):
        parser.error("give a commit or --against-dir")
    scenarios = args.scenarios or scenario_ids(ROOT)
    with tempfile.TemporaryDirectory() as tmp:
        mine_dir = args.keep or Path(tmp) / "mine"
        run_all(ROOT, scenarios, args.duration, mine_dir)
        if args.against_dir is not None:
            theirs_dir = args.against_dir
        else:
            other = Path(tmp) / "other"
            subprocess.run(["git", "worktree", "add", "--detach", str(other), args.commit],
                           cwd=ROOT, check=True, capture_output=True)
            try:
                theirs_dir = Path(tmp) / "theirs"
                run_all(other, scenarios, args.duration, theirs_dir)
            finally:
                subprocess.run(["git", "worktree", "remove", "--force", str(other)], cwd=ROOT,
                               capture_output=True)
        worst = 0.0
        for scenario in scenarios:
            paths = [d / f"{scenario}.npz" for d in (mine_dir, theirs_dir)]
            if not all(p.exists() for p in paths):
                print(f"{scenario}: missing results ({', '.join(str(p) for p in paths if not p.exists())})")
                worst = float("inf")
                continue
            diff = differences(load(paths[0]), load(paths[1]))
            bad = {k: v for k, v in diff.items() if v > args.tolerance}
            worst = max([worst, *diff.values()])
            status = "identical" if not any(diff.values()) else (
                f"max difference {max(diff.values()):.3g}" + (
                    ": " + ", ".join(f"{k} {v:.3g}" for k, v in bad.items()) if bad else ""))
            print(f"{scenario}: {status}")
    sys.exit(1 if worst > args.tolerance else 0)


if __name__ == "__main__":
    main()
