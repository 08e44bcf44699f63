"""Secondary objectives w_i(q) and their gradients (seed 000, Eq. 4), all maximised.

- ``manipulability``: w1 = sqrt(det(J Jᵀ)) (Yoshikawa);
- ``tip_over``: w2 = −(1/3) Σ (N_i − N̄)² — a hook only (below);
- ``joint_limits``: −(1/2k) Σ_i ((q_i − q̄_i)/(q_iM − q_im))² over k given joints,
  q̄ the middle of the range;
- ``obstacle_distance``: min_{i,j} ||x_ci − x_oj|| between critical points on the
  robot and point obstacles;
- ``joint_angle``: w = q_j, a joint-angle task for the multi-priority resolver's
  rows (with a target; not maximised).

"Gradient with respect to the reduced coordinates q" means the row g with
ẇ = g q̇ for the reduced speeds q̇ (for a nonholonomic base q is not a set of
coordinates; g = ∂w/∂ζ S̄(ζ) with ζ̇ = S̄ q̇). Positions come in as ζ.

Gradients:
- manipulability: exact given ∂J/∂q_j, ∂w1/∂q_j = w1 ⟨J^†ᵀ, ∂J/∂q_j⟩_F (from
  d sqrt(det A) = ½ sqrt(det A) tr(A⁻¹ dA), A = J Jᵀ). ∂J/∂q_j, the derivative
  of J(ζ) along ζ̇ = S̄ e_j, comes from a `jacobian_derivatives` callable when the
  robot has one, otherwise from central differences of the kinematics callable
  along the columns of S̄ (step 1e-5: error ≈ 1e-10 relative). At w1 = 0 the
  gradient is not defined; it is returned as zero.
- joint limits, obstacles: analytic (the obstacle term from the critical
  points' Jacobians; at a switch of the closest pair it is one-sided, at zero
  distance it is returned as zero).

Each objective owns its safety margin u ∈ [0, 1] (1 = safe), the fuzzy
planner's input (systems.planners.fuzzy_self_motion_planner): u1 = min(w1 / w1_safe, 1)
and u2 = max(min(N) / N̄, 0) are the spec's readings (`singularity_margin`,
`tip_over_margin`); for joint limits u = 1 − max_i |q_i − q̄_i| / ((q_iM − q_im)/2)
and for obstacles u = min(d / d_safe, 1) are ours.

Every objective follows one protocol (`Objective`): ``name``,
``needs_support_forces``, ``value(ζ, N) → w``, ``gradient(ζ, N) → ∂w/∂q (n,)``,
``margin(ζ, w, N) → u``, and ``__call__(ζ, N) → (w, ∂w/∂q)`` for both in one
pass (the base class derives the pair from the two methods or the two
methods from the pair, whichever the objective writes).
"""

import numpy as np
from numba import njit

from systems.primitives.small_linalg import cholesky_solve

JACOBIAN_FD_STEP = 1e-5


# --------------------------------------------------------------------------------------
# Plain functions

def manipulability(J):
    """w1 = sqrt(det(J Jᵀ)); 0 where round-off makes the determinant ≤ 0."""
    return manipulability_and_gradient(J, np.zeros((0,) + J.shape))[0]


def manipulability_gradient(J, dJ):
    """∂w1/∂q_j = w1 Σ_ab (J^†)_ba (∂J/∂q_j)_ab, for dJ (n, m, n) with dJ[j] = ∂J/∂q_j.
    Zero where w1 = 0."""
    return manipulability_and_gradient(J, dJ)[1]


def manipulability_and_gradient(J, dJ):
    """(w1, ∂w1/∂q) in one compiled pass ((J^†)ᵀ = (JJᵀ)⁻¹J by Cholesky)."""
    J = np.ascontiguousarray(J, dtype=float)
    gradient = np.empty(dJ.shape[0])
    w = _manipulability_kernel(J, np.ascontiguousarray(dJ, dtype=float), gradient)
    return w, gradient


@njit(cache=True)
def _manipulability_kernel(J, dJ, gradient):
    m, n = J.shape
    A = J @ J.T
    X = np.empty((m, n))
    gradient[:] = 0.0
    det = np.linalg.det(A)
    if not det > 0.0 or not cholesky_solve(A, J, X):  # (J^†)ᵀ = A⁻¹ J
        return 0.0
    w = np.sqrt(det)
    for j in range(dJ.shape[0]):
        s = 0.0
        for a in range(m):
            for b in range(n):
                s += X[a, b] * dJ[j, a, b]
        gradient[j] = w * s
    return w


def singularity_margin(w1, w1_safe):
    """u1 = min(w1 / w1_safe, 1) (ours): 0 at a singularity, 1 once the
    manipulability reaches w1_safe > 0."""
    return min(max(w1, 0.0) / w1_safe, 1.0)


def tip_over_margin(support_forces):
    """u2 = max(min(N) / N̄, 0) (ours): 1 when the wheels share the load evenly,
    0 when one is about to lift off (or the mean load N̄ is not positive)."""
    N = np.asarray(support_forces, dtype=float).tolist()
    mean = sum(N) / len(N)
    if not mean > 0.0:
        return 0.0
    return max(min(N) / mean, 0.0)


def jacobian_derivatives_fd(kinematics, zeta, tangent=None, step=JACOBIAN_FD_STEP):
    """dJ (n, m, n): central differences of J(ζ) along the columns of S̄ (tangent,
    (nζ, n); identity by default)."""
    zeta = np.asarray(zeta, dtype=float)
    S = np.eye(zeta.shape[0]) if tangent is None else np.asarray(tangent, dtype=float)
    out = []
    for j in range(S.shape[1]):
        _, Jp = kinematics(zeta + step * S[:, j])
        _, Jm = kinematics(zeta - step * S[:, j])
        out.append((np.asarray(Jp) - np.asarray(Jm)) / (2.0 * step))
    return np.array(out)


def joint_limit_objective(q, lower, upper):
    """(w, ∂w/∂q) of −(1/2k) Σ ((q_i − q̄_i)/(q_iM − q_im))² over the k joints q."""
    q, lower, upper = (np.asarray(a, dtype=float) for a in (q, lower, upper))
    k = q.shape[0]
    span = upper - lower
    s = (q - 0.5 * (lower + upper)) / span
    return -0.5 / k * float(s @ s), -(1.0 / k) * s / span


def obstacle_distance_objective(points, point_jacobians, obstacles):
    """(w, ∂w/∂q) of min_{i,j} ||x_ci − x_oj||.

    Args:
        points: critical points x_ci (k, d).
        point_jacobians: their Jacobians ∂ẋ_ci/∂q̇ (k, d, n).
        obstacles: point obstacles x_oj (o, d).
    """
    diff = points[:, None, :] - obstacles[None, :, :]
    dist = np.linalg.norm(diff, axis=-1)
    i, j = np.unravel_index(np.argmin(dist), dist.shape)
    d = float(dist[i, j])
    if not d > 0.0:
        return d, np.zeros(point_jacobians.shape[-1])
    return d, (diff[i, j] / d) @ point_jacobians[i]


# --------------------------------------------------------------------------------------
# Objectives

class Objective:
    """The protocol of a secondary objective w(ζ) (maximised); N, the support
    forces, is passed to every method and read only if needs_support_forces.

    A subclass sets ``name`` and writes ``margin`` and either ``value`` and
    ``gradient`` or ``__call__`` (then the other two come from it); one that
    can share work between w and ∂w/∂q writes all three.
    """

    # The objective's name (a key of OBJECTIVES for the built-in ones).
    name = ""
    # True if value or margin read the support forces N.
    needs_support_forces = False

    def value(self, zeta, support_forces=None):
        """w at ζ."""
        return self(zeta, support_forces)[0]

    def gradient(self, zeta, support_forces=None):
        """∂w/∂q (n,), over the reduced speeds (module doc)."""
        return self(zeta, support_forces)[1]

    def __call__(self, zeta, support_forces=None):
        """(w, ∂w/∂q) at ζ."""
        if type(self).value is Objective.value or type(self).gradient is Objective.gradient:
            raise NotImplementedError(f"objective {self.name!r} writes neither __call__ nor "
                                      f"value and gradient")
        return self.value(zeta, support_forces), self.gradient(zeta, support_forces)

    def margin(self, zeta, w, support_forces=None):
        """Safety margin u ∈ [0, 1] (1 = safe) at ζ, with w = value(ζ, N)."""
        raise NotImplementedError(f"objective {self.name!r} has no margin")


class Manipulability(Objective):
    """w1 = sqrt(det(J Jᵀ)) and its gradient (module doc)."""

    name = "manipulability"
    needs_support_forces = False

    def __init__(self, kinematics, w1_safe, tangent=None, jacobian_derivatives=None):
        if not w1_safe > 0.0:
            raise ValueError(f"objective 'manipulability': w1_safe = {w1_safe} is not positive")
        self._kinematics = kinematics
        self._tangent = tangent
        self._dJ = jacobian_derivatives
        self.w1_safe = float(w1_safe)
        # dJ and ∂w1/∂q with no entries, for `value` (reshaped to J's shape on first use).
        self._no_derivatives, self._no_gradient = np.zeros((0, 0, 0)), np.zeros(0)

    def __call__(self, zeta, support_forces=None):
        _, J = self._kinematics(zeta)
        J = np.asarray(J, dtype=float)
        if self._dJ is not None:
            dJ = np.asarray(self._dJ(zeta), dtype=float)
        else:
            S = self._tangent(zeta) if self._tangent is not None else None
            dJ = jacobian_derivatives_fd(self._kinematics, zeta, S)
        return manipulability_and_gradient(J, dJ)

    def value(self, zeta, support_forces=None):
        """w1 alone (no ∂J/∂q)."""
        J = np.ascontiguousarray(self._kinematics(zeta)[1], dtype=float)
        if self._no_derivatives.shape[1:] != J.shape:
            self._no_derivatives = np.zeros((0,) + J.shape)
        return _manipulability_kernel(J, self._no_derivatives, self._no_gradient)

    def margin(self, zeta, w, support_forces=None):
        return singularity_margin(w, self.w1_safe)


class JointLimits(Objective):
    """The joint-limit objective over the joints at ζ[position_indices], whose
    reduced speeds are q̇[reduced_indices]."""

    name = "joint_limits"
    needs_support_forces = False

    def __init__(self, position_indices, reduced_indices, lower, upper, num_reduced):
        self._pos = np.asarray(position_indices, dtype=np.int64)
        self._red = np.asarray(reduced_indices, dtype=np.int64)
        self._lower = np.asarray(lower, dtype=float)
        self._upper = np.asarray(upper, dtype=float)
        k = len(self._pos)
        if k == 0 or not (len(self._red) == len(self._lower) == len(self._upper) == k):
            raise ValueError(f"objective 'joint_limits': position_indices ({k}), reduced_indices "
                             f"({len(self._red)}), lower ({len(self._lower)}) and upper "
                             f"({len(self._upper)}) must have the same non-zero length")
        if np.any(~(self._lower < self._upper)):
            raise ValueError(f"objective 'joint_limits': limits need lower < upper, got "
                             f"{self._lower.tolist()} and {self._upper.tolist()}")
        self._n = int(num_reduced)

    def __call__(self, zeta, support_forces=None):
        w, g_joints = joint_limit_objective(np.asarray(zeta)[self._pos], self._lower,
                                            self._upper)
        g = np.zeros(self._n)
        g[self._red] = g_joints
        return w, g

    def margin(self, zeta, w, support_forces=None):
        q = np.asarray(zeta)[self._pos]
        half = 0.5 * (self._upper - self._lower)
        return float(np.clip(1.0 - np.max(np.abs(q - 0.5 * (self._lower + self._upper)) / half),
                             0.0, 1.0))


class JointAngle(Objective):
    """A joint-angle task w = q_j (rad) as an objective row: the joint at
    ζ[position_index], its reduced speed q̇[reduced_index], gradient e_j. It
    is a task with a target (the multi-priority resolver's row
    ẇ_c = Λ (w_d − w)), not a quantity to raise: its margin is always 1."""

    name = "joint_angle"
    needs_support_forces = False

    def __init__(self, position_index, reduced_index, num_reduced):
        self._pos, self._gradient = int(position_index), np.zeros(int(num_reduced))
        self._gradient[int(reduced_index)] = 1.0

    def __call__(self, zeta, support_forces=None):
        return float(np.asarray(zeta)[self._pos]), self._gradient.copy()

    def margin(self, zeta, w, support_forces=None):
        return 1.0


class ObstacleDistance(Objective):
    """min distance between critical points (callable ζ → (points (k, d),
    Jacobians (k, d, n))) and point obstacles (o, d)."""

    name = "obstacle_distance"
    needs_support_forces = False

    def __init__(self, critical_points, obstacles, d_safe):
        self._points = critical_points
        self._obstacles = np.atleast_2d(np.asarray(obstacles, dtype=float))
        if self._obstacles.size == 0:
            raise ValueError("objective 'obstacle_distance': no obstacles given")
        if not d_safe > 0.0:
            raise ValueError(f"objective 'obstacle_distance': d_safe = {d_safe} is not positive")
        self.d_safe = float(d_safe)

    def __call__(self, zeta, support_forces=None):
        P, JP = self._points(zeta)
        return obstacle_distance_objective(np.asarray(P, dtype=float),
                                           np.asarray(JP, dtype=float), self._obstacles)

    def margin(self, zeta, w, support_forces=None):
        return min(max(w, 0.0) / self.d_safe, 1.0)


class TipOver(Objective):
    """The w2 hook: value(N) and gradient(ζ) come from the plant
    (systems.objectives.objective_specs)."""

    name = "tip_over"
    needs_support_forces = True

    def __init__(self, value, gradient):
        self._value, self._gradient = value, gradient

    def value(self, zeta, support_forces=None):
        """w2 of the support forces N."""
        if support_forces is None:
            raise ValueError("objective 'tip_over' needs the support forces N")
        return float(self._value(support_forces))

    def gradient(self, zeta, support_forces=None):
        """∂w2/∂q of the plant's quasi-static model at ζ (N not read)."""
        return np.asarray(self._gradient(zeta), dtype=float)

    def margin(self, zeta, w, support_forces=None):
        return tip_over_margin(support_forces)
