"""Mobile task-space benchmark: real-time factor of each mobile control scenario
and the cost of one full control step inside the simulation.

    python benchmarks/bench_mobile_control.py [--duration 3]

A RANNC control step is the EGPM resolver's update (which pulls the fuzzy
planner, the secondary objectives and the support forces through their ports)
plus the RANNC update; a DLS step is the DlsGpmController update. Runs are warm
(a short first run loads the compiled kernels) and shortened to --duration.
"""

import argparse
import statistics
import time

import numpy as np

from common import machine
from diagrams.run import KINDS
from diagrams.scenario_io import load_scenario, with_duration
from diagrams.simulate import simulate
from systems.adaptive_neural_controller import AdaptiveNeuralController
from systems.dls_gpm_controller import DlsGpmController
from systems.egpm_resolver import EgpmResolver

SCENARIOS = ["mm_egpm_fuzzy_nn_tuned", "mm_dls_gpm_tuned", "mm_egpm_fuzzy_nn", "mm_dls_gpm"]


class Timed:
    """Records the duration of every call of cls._update while active."""

    def __init__(self, cls):
        self.cls, self.samples, self._original = cls, [], cls._update

    def __enter__(self):
        original, samples = self._original, self.samples

        def timed(system, *args, **kwargs):
            start = time.perf_counter()
            original(system, *args, **kwargs)
            samples.append(time.perf_counter() - start)
        self.cls._update = timed
        return self

    def __exit__(self, *exc):
        self.cls._update = self._original


def run(name, duration):
    scenario_id, scenario = load_scenario(name, {k: v.schema for k, v in KINDS.items()})
    scenario = with_duration(scenario, duration)
    return simulate(KINDS[scenario.kind].build(scenario), scenario, scenario_id, quiet=True)


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--duration", type=float, default=3.0, help="simulated s per run")
    args = parser.parse_args()
    print(f"machine: {machine()}\n")
    for name in SCENARIOS[:2]:
        run(name, 0.05)  # warm-up
    print("| scenario | simulated (s) | real-time factor | control step, median µs | p99 µs |")
    print("|---|---|---|---|---|")
    for name in SCENARIOS:
        with Timed(EgpmResolver) as egpm, Timed(AdaptiveNeuralController) as rannc, \
                Timed(DlsGpmController) as dls:
            _, meta = run(name, args.duration)
        if rannc.samples:
            k = min(len(egpm.samples), len(rannc.samples))
            steps = np.add(egpm.samples[:k], rannc.samples[:k])
        else:
            steps = np.asarray(dls.samples)
        print(f"| {name} | {meta['simulated_time']:.2f} | {meta['real_time_factor']:.2f} | "
              f"{1e6 * statistics.median(steps):.0f} | {1e6 * np.percentile(steps, 99):.0f} |")


if __name__ == "__main__":
    main()
