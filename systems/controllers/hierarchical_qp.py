"""Task-space inverse dynamics as a hierarchy of QPs in the accelerations
(a modern peer of seed 000's methods; docs/methods/hierarchical_qp.md).

At the state (q, q̇) of a robot model (reduced speeds q̇, n of them), with
M̄ q̈ + V̄ q̇ + Ḡ = τ (so τ = M̄ q̈ + b, b = V̄ q̇ + Ḡ), each level k solves

    q̈_k* = argmin_q̈  Σ_{t ∈ level k} w_t ‖A_t q̈ − r_t‖² + ε ‖q̈‖²
           subject to   A_j q̈ = A_j q̈_j*              every level j < k (its optimum kept)
                        −τ_max ≤ M̄ q̈ + b ≤ τ_max      torque limits (N m)
                        N_min ≤ N0 + B_N q̈            support forces (N; mobile robot)
                        (−v_max − q̇)/h ≤ q̈ ≤ (v_max − q̇)/h                      speed limits
                        q_lo ≤ q + T q̇ + ½ T² q̈ ≤ q_hi                           position limits

with T the position horizon (≥ h: ours, the one-period bound q + h q̇ + ½h² q̈
lets the joint arrive at its limit at full speed). The tasks (rows A_t, targets r_t):

    end effector   J q̈ = ẍ_d − J̇q̇ − K_D (J q̇ − ẋ_d) − K_P (x − x_d)        (m rows)
    objective i    ĝ_i q̈ = K_s (α_i ‖g_i‖ − ĝ_i q̇),  ĝ_i = g_i/‖g_i‖, g_i = ∂w_i/∂q   (1 row)
    damping        q̈ = −K_q q̇                                                (n rows)

"strict" puts each task on its own level in that order; "weighted" puts them
all on one level with their weights (TSID's formulation; tests/test_hierarchical_qp.py).

Infeasibility (the relaxation rule): the constraints are in groups of
priority torque > support > speed > position. When level 1 is infeasible,
the lowest group still hard becomes soft (DAQP's soft constraints: least
violation, weight 1/ρ_soft), then the next, until a solution exists (torque
limits alone always have one: M̄ is invertible); the violation found at
level 1 is then fixed (the soft bounds widened by it) for the lower levels.
A lower level the solver cannot solve is skipped (its optimum and those
below it taken from the level above). `relaxation` records both: the number
of groups relaxed (0–3) and the first level skipped (0: none). The
solver is DAQP (a dense dual active-set solver; benchmarks/bench_hierarchical_qp.py
compares it with OSQP, Clarabel and ProxQP); torques are never NaN: if
every level fails, q̈ = 0 clamped into the torque limits.
"""

import math

import numpy as np
import daqp
from numba import njit

# DAQP's infinity.
INF = 1e30
# Relaxable constraint groups, lowest priority last (torque limits are never relaxed).
GROUPS = ("support", "speed", "position")
# Exit flags of DAQP: ≥ 1 solved (1 optimal, 2 soft optimal), −1 infeasible.
_SOFT = 8
_EQUALITY = 5
# How far (in the constraints' units) a lower level's y = 0 is kept inside its bounds.
_SLACK = 1e-7
PRIORITIES = ("strict", "weighted")


def end_effector_task(x, J, Jdot_qdot, qdot, references, K_P, K_D, out_r):
    """out_r (m) = ẍ_d − J̇q̇ − K_D (J q̇ − ẋ_d) − K_P (x − x_d), the target
    of the rows J; references = [x_d; ẋ_d; ẍ_d] (3m)."""
    m = x.shape[0]
    np.subtract(references[2 * m:], Jdot_qdot, out=out_r)
    out_r -= K_D * (J @ qdot - references[m:2 * m])
    out_r -= K_P * (x - references[:m])
    return out_r


def objective_task(gradient, qdot, alpha, K_s, out_row):
    """(target, True) of the row ĝ q̈ = K_s (α ‖g‖ − ĝ q̇) climbing the objective
    whose gradient is g (n), ĝ = g/‖g‖ written in out_row; (0, False) and a
    zero row where ‖g‖ < 1e-12 (no direction to climb)."""
    norm = math.sqrt(float(gradient @ gradient))
    if norm < 1e-12:
        out_row[:] = 0.0
        return 0.0, False
    np.divide(gradient, norm, out=out_row)
    return K_s * (alpha * norm - float(out_row @ qdot)), True


def acceleration_bounds(q, qdot, q_lower, q_upper, v_max, h, horizon, speed, position):
    """Bounds on q̈ (n each, written in place): speed (2, n) from q̇ + h q̈ ∈
    [−v_max, v_max], position (2, n) from q + T q̇ + ½T² q̈ ∈ [q_lo, q_hi]
    (T = horizon; infinite limits give ±INF)."""
    np.subtract(-v_max, qdot, out=speed[0])
    np.subtract(v_max, qdot, out=speed[1])
    speed /= h
    c = 2.0 / (horizon * horizon)
    drift = q + horizon * qdot
    np.multiply(c, q_lower - drift, out=position[0])
    np.multiply(c, q_upper - drift, out=position[1])
    np.clip(position, -INF, INF, out=position)
    np.clip(speed, -INF, INF, out=speed)


@njit(cache=True)
def level_cost_into(A_tasks, r_tasks, starts, weights, active, tasks, eps, H, f):
    """H = Σ_t w_t A_tᵀ A_t + ε I and f = −Σ_t w_t A_tᵀ r_t over the active tasks t."""
    n = H.shape[0]
    H[:, :] = 0.0
    f[:] = 0.0
    for i in range(n):
        H[i, i] = eps
    for t in tasks:
        if not active[t]:
            continue
        w = weights[t]
        for r in range(starts[t], starts[t + 1]):
            for i in range(n):
                a = w * A_tasks[r, i]
                f[i] -= a * r_tasks[r]
                for j in range(n):
                    H[i, j] += a * A_tasks[r, j]


@njit(cache=True)
def null_space_level(A, num_hard, kept, H, f, x0, upper, lower, slack):
    """A lower level in y, q̈ = x0 + Z y (HierarchicalQp._solve_in_null_space):
    (Z (n, d), Zᵀ H Z, Zᵀ (H x0 + f), C Z with C = [I; hard rows], and the
    bounds minus C x0, widened to hold 0 inside by slack; ±INF kept)."""
    n = H.shape[0]
    d = n
    Vt = np.eye(n)
    if kept > 0:
        _, sigma, Vt = np.linalg.svd(A[num_hard:num_hard + kept].copy())
        tol = 1e-9 * max(sigma[0], 1.0)
        rank = 0
        for k in range(sigma.shape[0]):
            if sigma[k] > tol:
                rank += 1
        d = n - rank
    Z = np.ascontiguousarray(Vt[n - d:].T)
    m = n + num_hard
    C = np.empty((m, n))
    C[:n] = np.eye(n)
    C[n:] = A[:num_hard]
    CZ = C @ Z
    value = C @ x0
    up = np.empty(m)
    lo = np.empty(m)
    for i in range(m):
        up[i] = INF if upper[i] >= INF else max(upper[i] - value[i], slack)
        lo[i] = -INF if lower[i] <= -INF else min(lower[i] - value[i], -slack)
    Hz = Z.T @ H @ Z
    fz = Z.T @ (H @ x0 + f)
    return Z, Hz, fz, CZ, up, lo


class HierarchicalQp:
    """The levels above for a robot of n reduced speeds, m task rows and n_s
    objectives, with its buffers made once; `solve` fills them in place at
    each step.

    Args:
        n, m, n_s: sizes; num_support: support forces constrained (0: none).
        priorities: "strict" (one level per task) or "weighted" (one level).
        weights: (w_ee, w_objective (n_s), w_damping), the weights of the tasks.
        regularization: ε ≥ 0 (with "weighted" and w_damping > 0, 0 is fine).
        damping: whether the damping task is present.
        solver_settings: DAQP settings (dict).
    """

    def __init__(self, n, m, n_s, num_support=0, priorities="strict", weights=None,
                 regularization=1e-8, damping=True, solver_settings=None,
                 lower_regularization=None):
        self.n, self.m, self.n_s, self.nc = n, m, n_s, num_support
        self.priorities = priorities
        w = weights if weights is not None else (1.0, [1.0] * n_s, 1.0)
        self.task_rows = [m] + [1] * n_s + ([n] if damping else [])
        self.task_weights = [float(w[0])] + [float(v) for v in w[1]] + (
            [float(w[2])] if damping else [])
        self.eps = float(regularization)
        # ε of the levels below the first (damped least squares on the null-space
        # projected tasks: near an algorithmic singularity, where a lower task's
        # rows nearly lie in the span of those above, it bounds q̈); default ε.
        self.eps_lower = self.eps if lower_regularization is None else float(
            lower_regularization)
        # Proximal iterations (DAQP's eps_prox > 0): a level's Hessian may be
        # nearly singular (a one-row task plus ε I); without them DAQP can report
        # such a level infeasible.
        self.settings = {"eps_prox": 1e-6, **(solver_settings or {})}
        self.A_tasks = np.zeros((sum(self.task_rows), n))  # the stacked task rows
        self.r_tasks = np.zeros(sum(self.task_rows))
        self.active = np.ones(len(self.task_rows), dtype=bool)  # objective rows may be void
        if damping:
            self.A_tasks[-n:] = np.eye(n)
        self.starts = np.concatenate([[0], np.cumsum(self.task_rows)]).astype(int)
        levels = [[t] for t in range(len(self.task_rows))] if priorities == "strict" else [
            list(range(len(self.task_rows)))]
        levels = [np.array(level, dtype=np.int64) for level in levels]
        self._weights = np.array(self.task_weights)
        self.levels = levels
        # Constraint rows after the n simple (speed) bounds: torque (n), support (nc),
        # position (n), then the kept optima of the levels above.
        self.num_hard = 2 * n + num_support
        rows = self.num_hard + sum(self.task_rows)
        self.A = np.zeros((rows, n))
        self.upper = np.zeros(n + rows)
        self.lower = np.zeros(n + rows)
        self.sense = np.zeros(n + rows, dtype=np.int32)
        self.A[n + num_support:2 * n + num_support] = np.eye(n)  # position rows: q̈ itself
        self.speed = np.zeros((2, n))
        self.position = np.zeros((2, n))
        self.qddot = np.zeros(n)
        self.tau = np.zeros(n)
        self.b = np.zeros(n)
        self.relaxation = np.zeros(2)  # [groups relaxed, first level skipped]
        self.iterations = 0
        self._H = np.zeros((n, n))
        self._f = np.zeros(n)

    # ---- the step -----------------------------------------------------------------

    def set_constraints(self, M_bar, b, tau_max, N0=None, B_N=None, N_min=0.0):
        """Torque rows M̄ (n) with bounds ±τ_max − b, and the support rows
        B_N q̈ ≥ N_min − N0 (N0, B_N in q̈) when the problem has them; the
        speed and position bounds are `acceleration_bounds`' (self.speed,
        self.position, to be filled by the caller)."""
        n, nc = self.n, self.nc
        self.b[:] = b
        A, up, lo = self.A, self.upper, self.lower
        A[:n] = M_bar
        np.subtract(tau_max, b, out=up[n:2 * n])
        np.subtract(-tau_max, b, out=lo[n:2 * n])
        if nc:
            A[n:n + nc] = B_N
            np.subtract(N_min, N0, out=lo[2 * n:2 * n + nc])
            up[2 * n:2 * n + nc] = INF

    def _bounds(self, relaxed):
        """The hard bounds with `relaxed` groups (lowest first) soft."""
        n, nc, up, lo, sense = self.n, self.nc, self.upper, self.lower, self.sense
        lo[:n], up[:n] = self.speed
        p = 2 * n + nc  # the position rows' bounds
        lo[p:p + n], up[p:p + n] = self.position
        sense[:n + self.num_hard] = 0
        soft = GROUPS[len(GROUPS) - relaxed:] if relaxed else ()
        if "position" in soft:
            sense[p:p + n] = _SOFT
        if "speed" in soft:
            sense[:n] = _SOFT
        if "support" in soft and nc:
            sense[2 * n:2 * n + nc] = _SOFT

    def _level_cost(self, tasks, eps=None):
        level_cost_into(self.A_tasks, self.r_tasks, self.starts, self._weights, self.active,
                        tasks, self.eps if eps is None else eps, self._H, self._f)
        return self._H, self._f

    def _solve(self, tasks, kept):
        """One level's QP with the kept optima's `kept` rows as equalities."""
        n, rows = self.n, self.num_hard + kept
        H, f = self._level_cost(tasks)
        x, _, flag, info = daqp.solve(H, f, self.A[:rows], self.upper[:n + rows],
                                      self.lower[:n + rows], self.sense[:n + rows],
                                      **self.settings)
        self.iterations += int(info["iterations"])
        return x, flag

    def _solve_in_null_space(self, tasks, kept, x0):
        """A lower level as a QP in y, q̈ = x0 + Z y, Z a basis of the null
        space of the kept rows (their optima A_j x0 hold exactly; no equality
        constraints for the solver). The hard constraints' bounds are those
        minus their value at x0, widened to hold y = 0 inside by _SLACK (x0
        may sit on them within the solver's tolerance; a start on a
        degenerate vertex can make DAQP report infeasibility). Returns (q̈, flag): (None, None) when
        the kept rows leave no freedom, (None, flag) when the solver fails."""
        H, f = self._level_cost(tasks, self.eps_lower)
        Z, Hz, fz, CZ, upper, lower = null_space_level(self.A, self.num_hard, kept, H, f, x0,
                                                       self.upper, self.lower, _SLACK)
        if Z.shape[1] == 0:
            return None, None
        y, _, flag, info = daqp.solve(Hz, fz, CZ, upper, lower, **self.settings)
        self.iterations += int(info["iterations"])
        if flag < 1 or not np.all(np.isfinite(y)):
            return None, flag
        return x0 + Z @ y, flag

    def solve(self):
        """q̈ and τ (self.qddot, self.tau) of the hierarchy at the constraints and
        the tasks set (A_tasks, r_tasks, active); returns τ."""
        n, A, up, lo, sense = self.n, self.A, self.upper, self.lower, self.sense
        self.iterations = 0
        self.relaxation[:] = 0.0
        x = None
        for relaxed in range(len(GROUPS) + 1):
            self._bounds(relaxed)
            x, flag = self._solve(self.levels[0], 0)
            if flag >= 1 and np.all(np.isfinite(x)):
                break
            x = None
        if x is None:  # torque limits alone: q̈ = 0 clamped (never NaN)
            self.qddot[:] = 0.0
            np.clip(self.b, lo[n:2 * n] + self.b, up[n:2 * n] + self.b, out=self.tau)
            self.relaxation[:] = (len(GROUPS) + 1, 1)
            return self.tau
        self.relaxation[0] = relaxed
        if relaxed:  # fix the violation found: widen the soft bounds by it, hard again
            value = np.concatenate([x, A[:self.num_hard] @ x])
            k = n + self.num_hard
            soft = sense[:k] == _SOFT
            up[:k][soft] = np.maximum(up[:k][soft], value[soft] + 1e-9)
            lo[:k][soft] = np.minimum(lo[:k][soft], value[soft] - 1e-9)
            sense[:k] = 0
        kept = 0
        for k, tasks in enumerate(self.levels):
            if k > 0:
                y, flag = self._solve_in_null_space(tasks, kept, x)
                if y is not None:
                    x = y
                elif flag is not None and self.relaxation[1] == 0:
                    self.relaxation[1] = k + 1
            if k + 1 < len(self.levels):  # keep this level's optimum: its rows
                for t in tasks:
                    if self.active[t]:
                        a, z = self.starts[t], self.starts[t + 1]
                        A[self.num_hard + kept:self.num_hard + kept + z - a] = self.A_tasks[a:z]
                        kept += z - a
        self.qddot[:] = x
        np.matmul(A[:n], x, out=self.tau)
        self.tau += self.b
        return self.tau


def affine_support_map(N_of_tau, n):
    """(N0, B_τ) with N(τ) = N0 + B_τ τ from n + 1 evaluations of an affine
    N_of_tau (τ (n) → N): at τ = 0 and the unit torques."""
    N0 = np.array(N_of_tau(np.zeros(n)), dtype=float)
    B = np.empty((N0.shape[0], n))
    for j in range(n):
        e = np.zeros(n)
        e[j] = 1.0
        B[:, j] = np.asarray(N_of_tau(e)) - N0
    return N0, B
