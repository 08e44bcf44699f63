"""The planar arm's model for the task-space controllers of seed 000 (EGPM,
RANNC, DLS-GPM): the interface of systems.models.mobile_manipulator_model
.MobileManipulatorModel, on a fixed base.

On the planar arm the reduced speeds are the joint speeds (q̇ = v, S̄ = I,
Ṡ̄ = 0) and the main task is the tip position x = [x, y] (m) of
systems.plants.planar_arm.end_effector_position:

    x = Σ_i l_i [cos θ_i, sin θ_i],   θ_i = q_1 + … + q_i,
    J_{:,j} = [−Y_j, X_j],   X_j = Σ_{i≥j} l_i cos θ_i,  Y_j = Σ_{i≥j} l_i sin θ_i,
    ∂J_{:,j}/∂q_k = −[X_s, Y_s],   s = max(j, k),
    J̇ q̇ = Σ_k ∂J/∂q_k q̇_k q̇.

Kinematics are closed form (above); M, C v and τ_g come from the arm's own
MultibodyPlant (its private context), so M̄ = M, V̄ q̇ = C q̇ + D q̇ (D the
joint friction), Ḡ = −τ_g (0: the joint axes are parallel to gravity).
"""

import numpy as np
from numba import njit

from systems.models.model_queries import FixedBaseDynamics, ModelQueries
from systems.plants.planar_arm import PAPER_ARM, MakePlanarArmPlant
from systems.models.rigid_body_tree import joint_damping

TASK_DIM = 2


@njit(cache=True)
def planar_tip_kinematics(q, lengths, x, J, dJ):
    """x (2), J (2, n) and dJ (n, 2, n), dJ[k] = ∂J/∂q_k, in place (module doc)."""
    n = q.shape[0]
    X = np.empty(n + 1)
    Y = np.empty(n + 1)
    theta = np.empty(n)
    t = 0.0
    for j in range(n):
        t += q[j]
        theta[j] = t
    X[n] = 0.0
    Y[n] = 0.0
    for j in range(n - 1, -1, -1):
        X[j] = X[j + 1] + lengths[j] * np.cos(theta[j])
        Y[j] = Y[j + 1] + lengths[j] * np.sin(theta[j])
    x[0], x[1] = X[0], Y[0]
    for j in range(n):
        J[0, j], J[1, j] = -Y[j], X[j]
        for k in range(n):
            s = max(j, k)
            dJ[k, 0, j], dJ[k, 1, j] = -X[s], -Y[s]


@njit(cache=True)
def jacobian_bias_into(dJ, qdot, out):
    """out (2) = J̇ q̇ = Σ_k ∂J/∂q_k q̇_k q̇, summed as numpy's
    einsum("kaj,k,j->a", dJ, q̇, q̇): over k outside, each row's partial
    sum over j, (∂J/∂q_k)_aj q̇_k q̇_j from the left."""
    n = qdot.shape[0]
    out[:] = 0.0
    for k in range(n):
        for a in range(out.shape[0]):
            s = 0.0
            for j in range(n):
                s += dJ[k, a, j] * qdot[k] * qdot[j]
            out[a] += s


class PlanarArmModel(FixedBaseDynamics, ModelQueries):
    """The planar arm (a PlanarArmParameters) evaluated at a state (q, q̇),
    with MobileManipulatorModel's methods; sizes as attributes
    (num_positions = num_velocities = num_reduced = n, task_dim = 2,
    reduced_speed_indices = 0..n−1). Not thread-safe."""

    task_dim = TASK_DIM

    def __init__(self, arm=PAPER_ARM, plant=None):
        self.arm = arm
        self.plant = plant if plant is not None else MakePlanarArmPlant(arm)
        n = self.plant.num_velocities()
        if n != arm.num_links or self.plant.num_positions() != n:
            raise ValueError(f"PlanarArmModel: the plant has {self.plant.num_positions()} "
                             f"positions and {n} velocities, expected {arm.num_links} each")
        self.num_positions = self.num_velocities = self.num_reduced = n
        self.reduced_speed_indices = np.arange(n)
        self.context = self.plant.CreateDefaultContext()
        self._lengths = np.asarray(arm.lengths, dtype=float)
        self._damping = joint_damping(self.plant)
        self._S_bar = np.eye(n)
        self._zero = np.zeros(n)
        self._q, self._qdot = np.zeros(n), np.zeros(n)
        self._x, self._J, self._dJ = np.empty(2), np.empty((2, n)), np.empty((n, 2, n))
        self._kinematics_set = False
        self._M = None
        self._V_bar_w = np.empty(n)
        self._Jdot_qdot = np.empty(TASK_DIM)

    # -- closed-form kinematics at any q ------------------------------------------------

    def kinematics(self, q):
        """(x (2), J (2, n)), new arrays: the main task for EgpmResolver and the objectives."""
        x, J, dJ = np.empty(2), np.empty((2, len(q))), np.empty((len(q), 2, len(q)))
        planar_tip_kinematics(np.ascontiguousarray(q, dtype=float), self._lengths, x, J, dJ)
        return x, J

    def jacobian_derivatives(self, q):
        """dJ (n, 2, n), dJ[k] = ∂J/∂q_k (exact)."""
        n = len(q)
        x, J, dJ = np.empty(2), np.empty((2, n)), np.empty((n, 2, n))
        planar_tip_kinematics(np.ascontiguousarray(q, dtype=float), self._lengths, x, J, dJ)
        return dJ

    # -- state --------------------------------------------------------------------------

    def _forget_task(self):
        self._kinematics_set = False

    def _tip(self):
        if not self._kinematics_set:
            planar_tip_kinematics(self._q, self._lengths, self._x, self._J, self._dJ)
            self._kinematics_set = True

    # -- at the state set last ----------------------------------------------------------

    @property
    def S_bar(self):
        """S̄ = I (n×n)."""
        return self._S_bar

    def calc_end_effector_position(self):
        """x = [x, y] (2), m."""
        self._tip()
        return self._x

    def calc_reduced_jacobian(self):
        """J (2×n): ẋ = J q̇."""
        self._tip()
        return self._J

    def calc_reduced_jacobian_bias(self):
        """J̇ q̇ (2), m/s²."""
        self._tip()
        jacobian_bias_into(self._dJ, self._qdot, self._Jdot_qdot)
        return self._Jdot_qdot

    # -- at a given q (and q̇); the rest in ModelQueries ---------------------------------

