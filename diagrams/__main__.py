"""Runs a scenario of the project (or every paper scenario) and writes its
results file, figures and a summary.

  python -m diagrams planar_adaptive --out out
  python -m diagrams my_scenario.yaml --duration 2 --no-plots
  python -m diagrams planar_adaptive_damped --meshcat
  python -m diagrams reproduce --out out
"""

import argparse
import sys

from diagrams.scenario_io import ScenarioError, scenario_ids


def main(argv=None):
    parser = argparse.ArgumentParser(
        prog="python -m diagrams", description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("scenario", help="a scenario id (" + ", ".join(scenario_ids())
                        + "), a path to a scenario YAML file, or 'reproduce'")
    parser.add_argument("--out", default="out", help="output folder (default: out)")
    parser.add_argument("--duration", type=float, default=None,
                        help="simulated time in s (default: the scenario's)")
    parser.add_argument("--no-plots", action="store_true", help="skip the figures")
    parser.add_argument("--meshcat", action="store_true",
                        help="show the run live in Meshcat (at real time) and save a replay "
                             "HTML next to the results")
    args = parser.parse_args(argv)

    from diagrams.run import run_scenario, summary_lines  # after --help: Drake imports slowly

    try:
        if args.scenario == "reproduce":
            if args.duration is not None or args.meshcat:
                raise ScenarioError("--duration and --meshcat apply to one scenario; "
                                    "reproduce runs the papers' scenarios as they are")
            from diagrams.report import reproduce
            report = reproduce(args.out, plots=not args.no_plots)
            print(f"report: {report}")
            return 0
        scenario_id, arrays, meta, results, figures = run_scenario(
            args.scenario, args.out, args.duration, plots=not args.no_plots,
            meshcat=args.meshcat)
    except ScenarioError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    print("\n".join(summary_lines(scenario_id, arrays, meta)))
    print(f"  results: {results}")
    if figures:
        print(f"  figures: {len(figures)} in {figures[0].parent}")
    return 0 if meta["completed"] else 1


if __name__ == "__main__":
    sys.exit(main())
