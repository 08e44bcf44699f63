"""Mobile task-space benchmark: real-time factor of each mobile control scenario
and the cost of one full control step inside the simulation; the same runs
with Drake's default integrator; and how the RANNC step grows with the
networks' size.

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

from pydrake.systems.analysis import SimulatorConfig

from common import machine
from diagrams.running.run import KINDS
from diagrams.loading.scenario_io import load_scenario, with_duration
from diagrams.running.simulate import simulate
from systems.controllers.adaptive_neural_controller import AdaptiveNeuralController, rannc_step
from systems.controllers.neural_networks import NetworkInputs, NetworkWeights
from systems.controllers.dls_gpm_controller import DlsGpmController
from systems.resolvers.egpm_resolver import EgpmResolver

SCENARIOS = ["mm_egpm_fuzzy_nn_learning", "mm_dls_gpm_tuned", "mm_egpm_fuzzy_nn", "mm_dls_gpm"]


class Timed:
    """Records the duration of every call of cls.<method> (default _update) while active."""

    def __init__(self, cls, method="_update"):
        self.cls, self.method, self.samples = cls, method, []
        self._original = getattr(cls, method)

    def __enter__(self):
        original, samples = self._original, self.samples

        def timed(system, *args, **kwargs):
            start = time.perf_counter()
            original(system, *args, **kwargs)
            samples.append(time.perf_counter() - start)
        setattr(self.cls, self.method, timed)
        return self

    def __exit__(self, *exc):
        setattr(self.cls, self.method, self._original)


def run(name, duration, simulator_config=None, num_hidden=None):
    scenario_id, scenario = load_scenario(name, {k: v.schema for k, v in KINDS.items()})
    scenario = with_duration(scenario, duration)
    if simulator_config is not None:
        scenario.simulator_config = simulator_config
    if num_hidden is not None:
        scenario.controller.num_hidden = num_hidden
    return simulate(KINDS[scenario.kind].build(scenario), scenario_id, quiet=True)


def rannc_kernel_us(num_hidden, repeats=3000):
    """Median µs of one compiled RANNC step (forward, control law, Eq. 28) for
    five networks of num_hidden units on the 28 inputs."""
    n, nq = 5, 8
    rng = np.random.default_rng(0)
    inputs = NetworkInputs.paper(nq, np.arange(3, 8), n)
    weights = NetworkWeights.random(n, num_hidden, inputs.size, 0.05, 0).flat()
    args = (weights, weights.copy(), rng.normal(size=2 * nq), inputs.source, inputs.scale,
            rng.normal(size=5 * n + n * n),  # x_E, ẋ_E, x_Ed, ẋ_Ed, ẍ_Ed, J_E
            np.ones((4, n)), np.eye(n),  # Λ, K_P, K_I, K, (S̄ᵀB)⁻¹
            1e-3, 0.01, 0.0, False, 0.05, True,  # h, Γ, σ, normalised, φ, adapt
            np.zeros(4 * n), np.zeros(n), np.empty((n, num_hidden)), np.empty(inputs.size))
    rannc_step(*args)
    samples = []
    for _ in range(repeats):
        start = time.perf_counter()
        rannc_step(*args)
        samples.append(time.perf_counter() - start)
    return 1e6 * statistics.median(samples)


def real_time_factors(name, duration, repeats, simulator_config=None):
    """(median, min, max) real-time factor over `repeats` runs, and the last meta."""
    factors = []
    for _ in range(repeats):
        _, meta = run(name, duration, simulator_config)
        factors.append(meta["real_time_factor"])
    return statistics.median(factors), min(factors), max(factors), meta


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--duration", type=float, default=3.0, help="simulated s per run")
    parser.add_argument("--repeats", type=int, default=3, help="runs per real-time factor")
    args = parser.parse_args()
    print(f"machine: {machine()}\n")
    for name in SCENARIOS[:2]:
        run(name, 0.05)  # warm-up
    print(f"Real-time factor: median (min–max) of {args.repeats} runs, with the scenario's "
          f"integrator (one RK2 step per control period) and with Drake's default (RK3, "
          f"error control, accuracy 1e-4). Control step: one more run, timed per step.\n")
    print("| scenario | simulated (s) | real-time factor | with RK3 | control step, median µs "
          "| p99 µs |")
    print("|---|---|---|---|---|---|")
    for name in SCENARIOS:
        median, low, high, meta = real_time_factors(name, args.duration, args.repeats)
        rk3 = real_time_factors(name, args.duration, args.repeats, SimulatorConfig())
        with Timed(EgpmResolver) as egpm, Timed(AdaptiveNeuralController) as rannc, \
                Timed(DlsGpmController) as dls:
            run(name, args.duration)
        if rannc.samples:
            k = min(len(egpm.samples), len(rannc.samples))
            steps = np.add(egpm.samples[:k], rannc.samples[:k])
        else:
            steps = np.asarray(dls.samples)
        print(f"| {name} | {meta['simulated_time']:.2f} | {median:.2f} ({low:.2f}–{high:.2f}) | "
              f"{rk3[0]:.2f} ({rk3[1]:.2f}–{rk3[2]:.2f}) | {1e6 * statistics.median(steps):.0f} "
              f"| {1e6 * np.percentile(steps, 99):.0f} |")

    print("\nRANNC by network size N_h (five networks, 28 inputs): the compiled step alone,"
          "\nand the real-time factor of mm_egpm_fuzzy_nn_learning (1 s runs):\n")
    print("| N_h | weights | kernel, median µs | real-time factor |")
    print("|---|---|---|---|")
    for num_hidden in (25, 50, 100, 200, 400, 800):
        rtf = run(SCENARIOS[0], min(args.duration, 1.0), num_hidden=num_hidden)[1][
            "real_time_factor"]
        print(f"| {num_hidden} | {5 * num_hidden * 30} | {rannc_kernel_us(num_hidden):.1f} | "
              f"{rtf:.2f} |")


if __name__ == "__main__":
    main()
