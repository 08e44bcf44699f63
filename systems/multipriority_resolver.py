"""Multi-priority inverse kinematics (seed 001, Eqs. 9, 10, 14, 16).

The reference joint velocity q̇_r of k prioritised tasks, by the recursion of
Siciliano and Slotine,

    q̇⁽ⁱ⁾ = q̇⁽ⁱ⁻¹⁾ + J̃_i^† (ẋ_ic − J_i q̇⁽ⁱ⁻¹⁾),  J̃_i = J_i N_{i−1},
    N_i = N_{i−1} − J̃_i^† J̃_i,                    ẋ_ic = ẋ_id + Λ_i (x_id − x_i),

with an optional damped pseudo-inverse J̃ᵀ(J̃J̃ᵀ + λ_i² I)⁻¹ per task in the
q̇ update (and, optionally, in the projector N_i: a row whose J̃_i fades to
zero then frees the rows below it continuously, where the exact J̃_i^† J̃_i
jumps), or Chiaverini's singularity-robust form q̇ = Σ_i N_{i−1} J_i^† ẋ_ic
(N the projector onto the common null space of the higher tasks). q̈_r is the
time derivative of q̇_r(q(t), t) along the motion, by a central difference in
the direction (q̇, ẋ_d, ẍ_d): both sides are evaluated in the same batched call.
"""

import numpy as np
from numba import njit
from pydrake.systems.framework import LeafSystem

from systems.cached_outputs import DeclareCachedOutputs
from systems.small_linalg import damped_right_pinv, matmul_into

RESOLVER_METHODS = ("recursive", "chiaverini")

# Step of the directional central difference for q̈_r (s): truncation error
# O(h²) ≈ 1e-12 and round-off O(eps/h) ≈ 1e-10 relative.
_DIFF_STEP = 1e-6


@njit(cache=True)
def resolve_recursive(J, xdot_c, offsets, damping_sq, qd_r, projector_damping_sq=None):
    """Siciliano–Slotine recursion for a batch of configurations.

    Args:
        J: stacked task Jacobians (B, Σm, n), highest priority first.
        xdot_c: stacked commanded task velocities ẋ_c (B, Σm).
        offsets: row offsets of the tasks (k + 1,), task i is rows
            offsets[i]:offsets[i+1].
        damping_sq: λ_i² per task (0 for the exact pseudo-inverse).
        qd_r: output, q̇_r (B, n).
        projector_damping_sq: λ_i² per task in N_i = N_{i−1} − J̃_i^♯ J̃_i
            (None: 0, the exact projector).
    """
    B, M, n = J.shape
    k = offsets.shape[0] - 1
    N = np.empty((n, n))
    Jt = np.empty((M, n))
    P = np.empty((n, M))
    P_exact = np.empty((n, M))
    proj = np.empty((n, n))
    residual = np.empty(M)
    for b in range(B):
        qd = qd_r[b]
        qd[:] = 0.0
        N[:, :] = 0.0
        for a in range(n):
            N[a, a] = 1.0
        for i in range(k):
            r0, r1 = offsets[i], offsets[i + 1]
            m = r1 - r0
            Ji = J[b, r0:r1]
            matmul_into(Ji, N, Jt[:m])  # J̃_i = J_i N_{i−1}
            for a in range(m):  # ẋ_ic − J_i q̇⁽ⁱ⁻¹⁾
                s = xdot_c[b, r0 + a]
                for p in range(n):
                    s -= Ji[a, p] * qd[p]
                residual[a] = s
            damped_right_pinv(Jt[:m], damping_sq[i], P[:, :m])
            for c in range(n):
                for a in range(m):
                    qd[c] += P[c, a] * residual[a]
            if i < k - 1:  # N_i = N_{i−1} − J̃_i^♯ J̃_i (the exact J̃_i^† by default)
                lam_sq = 0.0 if projector_damping_sq is None else projector_damping_sq[i]
                if damping_sq[i] == lam_sq:
                    matmul_into(P[:, :m], Jt[:m], proj)
                else:
                    damped_right_pinv(Jt[:m], lam_sq, P_exact[:, :m])
                    matmul_into(P_exact[:, :m], Jt[:m], proj)
                N -= proj


@njit(cache=True)
def resolve_chiaverini(J, xdot_c, offsets, damping_sq, qd_r):
    """Chiaverini's singularity-robust priority (Eq. 14) generalised to k
    tasks: q̇_r = Σ_i N_{i−1} J_i^† ẋ_ic, with N_{i−1} = I − J_{1..i−1}^† J_{1..i−1}
    the null-space projector of the stacked higher tasks (no projected
    Jacobians; the projector is always exact: one λ for the stacked rows
    would damp the main task's too). Same arguments as `resolve_recursive`
    (without projector_damping_sq)."""
    B, M, n = J.shape
    k = offsets.shape[0] - 1
    P = np.empty((n, M))
    N = np.empty((n, n))
    step = np.empty(n)
    for b in range(B):
        qd = qd_r[b]
        qd[:] = 0.0
        for i in range(k):
            r0, r1 = offsets[i], offsets[i + 1]
            m = r1 - r0
            damped_right_pinv(J[b, r0:r1], damping_sq[i], P[:, :m])
            for c in range(n):
                s = 0.0
                for a in range(m):
                    s += P[c, a] * xdot_c[b, r0 + a]
                step[c] = s
            if i > 0:  # step ← (I − J_H^† J_H) step, J_H = rows 0:r0
                damped_right_pinv(J[b, :r0], 0.0, P[:, :r0])
                matmul_into(P[:, :r0], J[b, :r0], N)
                projected = step - N @ step
                step[:] = projected
            qd += step


_RESOLVERS = {"recursive": resolve_recursive, "chiaverini": resolve_chiaverini}


class MultiPriorityResolver(LeafSystem):
    """Reference joint velocity and acceleration of k prioritised tasks.

    Args:
        kinematics: callable q (B, n) → (x (B, Σm), J (B, Σm, n)), the stacked
            task values and Jacobians, highest priority first.
        task_dims: m_i of each task.
        gains: Λ_i of each task (diagonal, m_i entries or a scalar), 1/s.
        num_joints: n, the speeds q̇ the tasks are resolved in (J_i is m_i × n).
        damping: λ_i of each task (0: exact pseudo-inverse).
        damping_start_times: time from which each λ_i applies (s).
        method: "recursive" (Eq. 10) or "chiaverini" (Eq. 14).
        projector_damping: λ_i of each task in its null-space projector
            (None: the exact projector, as the paper); recursive method only.
        num_positions: n_q, the plant's positions (default n). The kinematics
            callable takes positions q (B, n_q); q̈_r differentiates along the
            plant's velocities v, so q̇ = v must hold for the positions (as
            for revolute, prismatic and planar joints). A robot whose speeds
            are a reduction of v (the mobile manipulator, ζ̇ = S̄(ζ) q̇, n_q = 8,
            n = 5) passes its positions ζ here and J = J_ζ S̄ from the callable.

    .. pydrake_system::

        name: MultiPriorityResolver
        input_ports:
        - plant_state
        - x_d
        - xdot_d
        - xddot_d
        output_ports:
        - qdot_r
        - qddot_r
        - task_error
        - main_task_error
        - main_task_jacobian

    ``plant_state`` is [q; v] (2 n_q); ``x_d``, ``xdot_d``, ``xddot_d`` the stacked
    desired tasks (Σm); ``task_error`` is x − x_d (Σm), ``main_task_error`` its
    first m_1 entries, ``main_task_jacobian`` J_1 row-major (m_1 n).
    """

    def __init__(self, kinematics, task_dims, gains, num_joints, damping=None,
                 damping_start_times=None, method="recursive", projector_damping=None,
                 num_positions=None):
        super().__init__()
        if method not in _RESOLVERS:
            raise ValueError(f"resolver method {method!r} is not one of {RESOLVER_METHODS}")
        if projector_damping is not None and method != "recursive":
            raise ValueError(f"resolver method {method!r} has no projector_damping (its "
                             f"projector is that of the stacked higher tasks; use 'recursive')")
        k = len(task_dims)
        m_total = int(sum(task_dims))
        self._resolution = TaskResolution(
            kinematics, _RESOLVERS[method], task_dims,
            np.concatenate([np.broadcast_to(np.asarray(g, float), (m,))
                            for g, m in zip(gains, task_dims)]),
            projector_damping_sq=None if projector_damping is None else np.square(
                np.asarray(projector_damping, dtype=float)))
        self._damping_sq = np.square(np.asarray(damping if damping is not None else np.zeros(k),
                                                dtype=float))
        self._damping_start = np.asarray(
            damping_start_times if damping_start_times is not None else np.zeros(k), dtype=float)
        self._damping_scheduled = bool(np.any(self._damping_start > 0.0))
        self._nq = num_joints if num_positions is None else int(num_positions)
        m1 = task_dims[0]

        self._state_port = self.DeclareVectorInputPort("plant_state", 2 * self._nq)
        self._xd_port = self.DeclareVectorInputPort("x_d", m_total)
        self._xdd_port = self.DeclareVectorInputPort("xdot_d", m_total)
        self._xddd_port = self.DeclareVectorInputPort("xddot_d", m_total)
        DeclareCachedOutputs(
            self, "resolution", self._calc_resolution,
            {self.all_input_ports_ticket(), self.time_ticket()},
            [(name, size, name) for name, size in (
                ("qdot_r", num_joints), ("qddot_r", num_joints), ("task_error", m_total),
                ("main_task_error", m1), ("main_task_jacobian", m1 * num_joints))])

    def _calc_resolution(self, context, abstract_value):
        state = self._state_port.Eval(context)
        n = self._nq
        damping_sq = self._damping_sq
        if self._damping_scheduled:
            damping_sq = np.where(context.get_time() >= self._damping_start, damping_sq, 0.0)
        abstract_value.set_value(self._resolution(
            state[:n], state[n:], self._xd_port.Eval(context), self._xdd_port.Eval(context),
            self._xddd_port.Eval(context), damping_sq))


class TaskResolution:
    """q̇_r and q̈_r = d/dt q̇_r(q(t), t) at one instant (plain function object).

    Evaluates the resolution at (q, x_d, ẋ_d) and at ± h along (q̇, ẋ_d, ẍ_d) in
    one batch of three; q̈_r is the central difference. q has n_q entries and
    q̇ is its rate; q̇_r has the n columns of the kinematics' J.
    """

    def __init__(self, kinematics, resolve, task_dims, gain, h=_DIFF_STEP,
                 projector_damping_sq=None):
        self._kinematics = kinematics
        self._projector_damping_sq = projector_damping_sq
        self._resolve = resolve
        self._offsets = np.cumsum([0, *task_dims]).astype(np.int64)
        self._m1 = int(task_dims[0])
        self._gain = gain
        self._h = h

    def __call__(self, q, qd, x_d, xd_d, xdd_d, damping_sq):
        """Returns a dict: qdot_r, qddot_r, task_error, main_task_error and
        main_task_jacobian (row-major)."""
        qb = np.empty((3, q.shape[0]))
        perturb_along(q, qd, self._h, qb)
        x, J = self._kinematics(qb)
        xdot_c = np.empty((3, x_d.shape[0]))
        commanded_task_velocities(x, x_d, xd_d, xdd_d, self._gain, self._h, xdot_c)
        qd_r = np.empty((3, J.shape[2]))
        if self._projector_damping_sq is None:
            self._resolve(J, xdot_c, self._offsets, damping_sq, qd_r)
        else:
            self._resolve(J, xdot_c, self._offsets, damping_sq, qd_r,
                          self._projector_damping_sq)
        error = x[0] - x_d
        m1 = self._m1
        return {
            "qdot_r": qd_r[0],
            "qddot_r": (qd_r[1] - qd_r[2]) * (0.5 / self._h),
            "task_error": error,
            "main_task_error": error[:m1],
            "main_task_jacobian": J[0, :m1].ravel(),
        }


@njit(cache=True)
def perturb_along(y, y_dot, h, out):
    """out = [y, y + h ẏ, y − h ẏ] (3, len(y))."""
    for i in range(y.shape[0]):
        out[0, i] = y[i]
        out[1, i] = y[i] + h * y_dot[i]
        out[2, i] = y[i] - h * y_dot[i]


@njit(cache=True)
def commanded_task_velocities(x, x_d, xd_d, xdd_d, gain, h, out):
    """ẋ_c = ẋ_d + Λ (x_d − x) for the batch [t, t + h, t − h] of
    `perturb_along`, with x_d and ẋ_d advanced by ± h along ẋ_d and ẍ_d."""
    for b, sign in ((0, 0.0), (1, 1.0), (2, -1.0)):
        for i in range(x_d.shape[0]):
            out[b, i] = (xd_d[i] + sign * h * xdd_d[i]
                         + gain[i] * (x_d[i] + sign * h * xd_d[i] - x[b, i]))


def task_singular_values(J, task_dims, projected=True):
    """The smallest singular value of each task's Jacobian at one
    configuration: of J_i N_{i−1}, the rows the recursive resolver inverts
    (N_{i−1} the projector onto the null space of the tasks above), or of J_i
    alone (projected=False, as Chiaverini's form inverts). J is (Σm, n)."""
    n = J.shape[1]
    N = np.eye(n)
    sigma = []
    start = 0
    for m in task_dims:
        Ji = J[start:start + m] @ N if projected else J[start:start + m]
        sigma.append(float(np.linalg.svd(Ji, compute_uv=False)[-1]))
        if projected:
            N = N - np.linalg.pinv(Ji) @ Ji
        start += m
    return sigma
