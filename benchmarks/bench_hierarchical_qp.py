"""Hierarchical QP benchmark: what a control step of the !HierarchicalQp
controller costs inside a simulation, where the time goes, and the same
sequence of QPs on other maintained solvers.

    python benchmarks/bench_hierarchical_qp.py [--scenario mm_hqp_tipping] [--duration 1]

The controller's QPs (every level of every control step) are recorded along
a run of the scenario, then solved again by each solver: DAQP (daqp.solve,
as the controller calls it, and daqp.Model: set up once per problem shape,
updated after), ProxQP (proxsuite dense: one QP object per shape, updated
and warm-started from the previous solution of that shape), and OSQP and
Clarabel through Drake's MathematicalProgram (one program per shape, built
once; its cost and constraint coefficients updated each time; OSQP
warm-started from the previous solution). Printed: µs per control step
(the sum over its levels) and the largest difference from DAQP's solution.
"""

import argparse
import time

import numpy as np

from common import machine
from diagrams.loading.scenario_io import load_scenario, with_duration
from diagrams.running.run import KINDS
from diagrams.running.simulate import simulate
import systems.controllers.hierarchical_qp as hqp_module
from systems.controllers.hierarchical_qp_controller import HierarchicalQpController

INF = hqp_module.INF


def record(name, duration):
    """(steps: list of lists of QPs (H, f, A, upper, lower), µs per step of
    the whole controller update, µs per step in DAQP) along a run."""
    steps, solve_time, update_times = [], [0.0], []
    original_solve, original_update = hqp_module.daqp.solve, HierarchicalQpController._step

    def solve(H, f, A, upper, lower, sense=None, **settings):
        steps[-1].append((H.copy(), f.copy(), A.copy(), upper.copy(), lower.copy()))
        start = time.perf_counter()
        out = original_solve(H, f, A, upper, lower, sense, **settings) if sense is not None \
            else original_solve(H, f, A, upper, lower, **settings)
        solve_time[0] += time.perf_counter() - start
        return out

    def update(system, context, state):
        steps.append([])
        start = time.perf_counter()
        original_update(system, context, state)
        update_times.append(time.perf_counter() - start)

    scenario_id, scenario = load_scenario(name, {k: v.schema for k, v in KINDS.items()})
    scenario = with_duration(scenario, duration)
    hqp_module.daqp.solve, HierarchicalQpController._step = solve, update
    try:
        simulate(KINDS[scenario.kind].build(scenario), scenario_id, quiet=True)
    finally:
        hqp_module.daqp.solve, HierarchicalQpController._step = original_solve, original_update
    k = len(steps)
    return steps, 1e6 * float(np.median(update_times)), 1e6 * solve_time[0] / k


def full_rows(H, A, upper):
    """C = [I_k 0; A] with DAQP's k = len(upper) − rows(A) simple bounds first."""
    n, k = H.shape[0], len(upper) - A.shape[0]
    C = np.zeros((len(upper), n))
    C[np.arange(k), np.arange(k)] = 1.0
    C[k:] = A
    return C


def _finite(b):
    b = b.copy()
    b[b >= INF] = np.inf
    b[b <= -INF] = -np.inf
    return b


class DaqpPlain:
    name = "DAQP (daqp.solve)"

    def __init__(self):
        import daqp
        self.daqp = daqp

    def __call__(self, H, f, A, upper, lower):
        return self.daqp.solve(H, f, A, upper, lower, eps_prox=1e-6)[0]


class DaqpModel:
    name = "DAQP (daqp.Model, set up once per shape)"

    def __init__(self):
        import daqp
        self.daqp, self.models = daqp, {}

    def __call__(self, H, f, A, upper, lower):
        key = (H.shape[0], A.shape[0], len(upper))
        model = self.models.get(key)
        if model is None:
            model = self.models[key] = self.daqp.Model()
            model.settings = {"eps_prox": 1e-6}
            model.setup(H, f, A, upper, lower)
        else:
            model.update(H=H, f=f, A=A, bupper=upper, blower=lower)
        return model.solve()[0]


class ProxQp:
    name = "ProxQP (proxsuite dense, warm start)"

    def __init__(self):
        from proxsuite import proxqp
        self.proxqp, self.qps = proxqp, {}

    def __call__(self, H, f, A, upper, lower):
        C = full_rows(H, A, upper)
        key = C.shape
        qp = self.qps.get(key)
        lo, up = np.maximum(_finite(lower), -1e20), np.minimum(_finite(upper), 1e20)
        if qp is None:
            qp = self.qps[key] = self.proxqp.dense.QP(C.shape[1], 0, C.shape[0])
            qp.settings.eps_abs = 1e-7
            qp.init(H, f, None, None, C, lo, up)
        else:
            qp.settings.initial_guess = \
                self.proxqp.InitialGuess.WARM_START_WITH_PREVIOUS_RESULT
            qp.update(H, f, None, None, C, lo, up)
        qp.solve()
        return qp.results.x.copy()


class DrakeProgram:
    """One MathematicalProgram per shape, coefficients updated per solve."""

    def __init__(self, solver, name, warm_start):
        self.solver, self.name, self.warm_start, self.programs = solver, name, warm_start, {}

    def __call__(self, H, f, A, upper, lower):
        from pydrake.solvers import MathematicalProgram
        C = full_rows(H, A, upper)
        lo, up = _finite(lower), _finite(upper)
        key = C.shape
        entry = self.programs.get(key)
        if entry is None:
            prog = MathematicalProgram()
            x = prog.NewContinuousVariables(C.shape[1], "x")
            cost = prog.AddQuadraticCost(H, f, x, is_convex=True)
            rows = prog.AddLinearConstraint(C, lo, up, x)
            entry = self.programs[key] = [prog, x, cost, rows, None]
        else:
            prog, x, cost, rows, guess = entry
            cost.evaluator().UpdateCoefficients(H, f, is_convex=True)
            rows.evaluator().UpdateCoefficients(C, lo, up)
        prog, x, _, _, guess = entry
        result = self.solver.Solve(prog, guess if self.warm_start else None, None)
        solution = result.GetSolution(x)
        entry[4] = solution
        return solution


def gap_and_violation(qp, x, x_ref):
    """(objective gap ½xᵀHx + fᵀx − that of x_ref, relative to 1 + |its value|;
    largest constraint violation) of a solution x."""
    H, f, A, upper, lower = qp
    value = lambda z: 0.5 * z @ H @ z + f @ z  # noqa: E731
    ref = value(x_ref)
    c = full_rows(H, A, upper) @ x
    return (value(x) - ref) / (1.0 + abs(ref)), float(max(
        np.max(np.where(upper < INF, c - upper, -np.inf), initial=0.0),
        np.max(np.where(lower > -INF, lower - c, -np.inf), initial=0.0)))


def solvers():
    from pydrake.solvers import ClarabelSolver, OsqpSolver
    out = [DaqpPlain(), DaqpModel()]
    try:
        out.append(ProxQp())
    except ImportError:
        print("proxsuite not installed: ProxQP skipped")
    out += [DrakeProgram(OsqpSolver(), "OSQP (Drake MathematicalProgram, warm start)", True),
            DrakeProgram(ClarabelSolver(), "Clarabel (Drake MathematicalProgram)", False)]
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--scenario", default="mm_hqp_tipping")
    parser.add_argument("--duration", type=float, default=1.0)
    args = parser.parse_args()
    print(machine())
    record(args.scenario, 0.05)  # warm-up: compiled kernels
    steps, update_us, daqp_us = record(args.scenario, args.duration)
    qps = sum(len(s) for s in steps)
    print(f"{args.scenario}, {args.duration:g} s: {len(steps)} control steps, {qps} QPs "
          f"({qps / len(steps):.2f} a step)")
    print(f"  whole controller update (median): {update_us:7.1f} µs a step, of which DAQP "
          f"{daqp_us:.1f} µs (mean); the rest is the model (x, J, J̇q̇, M̄, V̄q̇, Ḡ), the "
          f"support-force map and building the levels in numpy")
    reference = [[daqp_x for daqp_x in (DaqpPlain()(*qp) for qp in s)] for s in steps]
    print(f"  {'solver':48s} {'µs / control step':>18s} {'objective gap':>14s} "
          f"{'violation':>10s}")
    for solver in solvers():
        solver(*steps[0][0])  # build / load once
        total, gap, violation = 0.0, 0.0, 0.0
        for i, s in enumerate(steps):
            for j, qp in enumerate(s):
                t0 = time.perf_counter()
                x = solver(*qp)
                total += time.perf_counter() - t0
                g, v = gap_and_violation(qp, x, reference[i][j])
                gap, violation = max(gap, abs(g)), max(violation, v)
        print(f"  {solver.name:48s} {1e6 * total / len(steps):18.1f} {gap:14.2e} "
              f"{violation:10.2e}")
    print("  (objective gap: the largest |f(x) − f(x_DAQP)| / (1 + |f(x_DAQP)|) over the QPs; "
          "the levels' Hessians are nearly singular, so solutions may differ where costs agree)")


if __name__ == "__main__":
    main()
