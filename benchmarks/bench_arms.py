"""Every method on every robot: the cost of one control step against the number
of joints (the planar chains, the mobile manipulator, the UR5, the Panda, the
Panda on the platform), and the real-time factor of each scenario.

    python benchmarks/bench_arms.py [--duration 1]

A control step is what the controller's diagram computes once per period:
RANNC's (EGPM resolver update, which pulls the planner and the objectives,
plus the RANNC update), DLS-GPM's update, the multi-priority resolver's
resolution plus the Theorem 1/2 controller's update, the hierarchical QP's update. Each scenario runs warm
(a first 0.05 s run loads the compiled kernels), shortened to --duration; a
scenario that is not shipped (or whose robot package is absent) is left out.
"""

import argparse
import statistics

import numpy as np

from bench_mobile_control import Timed
from common import machine
from diagrams.loading.scenario_io import load_scenario, scenario_ids, with_duration
from diagrams.running.run import SCHEMAS, build
from diagrams.running.simulate import simulate
from systems.controllers.adaptive_neural_controller import AdaptiveNeuralController
from systems.controllers.dls_gpm_controller import DlsGpmController
from systems.controllers.hierarchical_qp_controller import HierarchicalQpController
from systems.controllers.multipriority_controller import MultiPriorityController
from systems.resolvers.egpm_resolver import EgpmResolver
from systems.resolvers.multipriority_resolver import MultiPriorityResolver

METHODS = ("multipriority_nonlinear", "multipriority_adaptive", "egpm_fuzzy_nn", "dls_gpm",
           "hqp")
# (robot, n reduced speeds, scenario id of each method).
ROBOTS = (
    ("planar arm", 4, ("planar_nonlinear", "planar_adaptive", "planar_egpm_fuzzy_nn",
                       "planar_dls_gpm", "planar_hqp")),
    ("planar chain", 6, (None, "planar_adaptive_6link", None, None, None)),
    ("planar chain (tree regressor)", 8, (None, "planar_adaptive_8link_tree", None, None, None)),
    ("mobile manipulator", 5, ("mm_multipriority_nonlinear", "mm_multipriority_adaptive",
                               "mm_egpm_fuzzy_nn_learning", "mm_dls_gpm_tuned", "mm_hqp")),
    ("UR5", 6, tuple(f"ur5_{m}" for m in METHODS)),
    ("Franka Panda", 7, tuple(f"panda_{m}" for m in METHODS)),
    ("Panda on the platform", 9, tuple(f"mm_panda_{m}" for m in METHODS)),  # ζ ∈ R¹²
)


def run(name, duration):
    scenario_id, scenario = load_scenario(name, SCHEMAS)
    return simulate(build(with_duration(scenario, duration)), scenario_id, quiet=True)


def step_times(name, duration):
    """(control-step times in s, the run's meta)."""
    with Timed(EgpmResolver) as egpm, Timed(AdaptiveNeuralController) as rannc, \
            Timed(DlsGpmController) as dls, Timed(MultiPriorityController) as mp, \
            Timed(MultiPriorityResolver, "_calc_resolution") as resolver, \
            Timed(HierarchicalQpController) as hqp:
        _, meta = run(name, duration)
    if hqp.samples:
        return np.asarray(hqp.samples), meta
    if rannc.samples:
        k = min(len(egpm.samples), len(rannc.samples))
        return np.add(egpm.samples[:k], rannc.samples[:k]), meta
    if mp.samples:
        # The resolution is computed once per step (cached), pulled by the controller.
        k = min(len(resolver.samples), len(mp.samples))
        return np.add(resolver.samples[:k], mp.samples[:k]), meta
    return np.asarray(dls.samples), meta


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--duration", type=float, default=1.0, help="simulated s per run")
    args = parser.parse_args()
    shipped = set(scenario_ids())
    print(f"machine: {machine()}\n")
    print("Control step, median µs (real-time factor of the whole run):\n")
    print("| robot | n | " + " | ".join(METHODS) + " |")
    print("|---|---|" + "---|" * len(METHODS))
    for robot, n, names in ROBOTS:
        cells = []
        for name in names:
            if name is None or name not in shipped:
                cells.append("—")
                continue
            try:
                run(name, 0.05)  # warm-up
            except Exception as e:  # e.g. the robot package is not installed
                cells.append(f"not run ({str(e).splitlines()[0][:60]})")
                continue
            steps, meta = step_times(name, args.duration)
            cells.append(f"{1e6 * statistics.median(steps):.0f} "
                         f"({meta['real_time_factor']:.2f})")
        print(f"| {robot} | {n} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
