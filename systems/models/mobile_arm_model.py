"""The model of the platform carrying any arm (systems.plants.mobile_arm): the
interface of systems.models.mobile_manipulator_model.MobileManipulatorModel for
ζ ∈ R^(5 + n_a), q̇ ∈ R^(2 + n_a), from the plant's own calculations (Drake
calls from Python: the reference robot keeps its compiled fast path).

At a state (ζ, q̇), ζ̇ = S̄(ζ) q̇ (systems.models.nonholonomic_kinematics):

- the task x = p_WE (3), J = J_ζ S̄ (3×n), J̇ q̇ = J̇_ζ ζ̇ + J_ζ Ṡ̄ q̇ (J_ζ the
  translational Jacobian of E's origin with respect to ζ̇, J̇_ζ ζ̇ Drake's bias
  acceleration);
- M̄ = S̄ᵀ M S̄, V̄ q̇ = S̄ᵀ (M Ṡ̄ q̇ + C ζ̇ + D ζ̇), Ḡ = −S̄ᵀ τ_g, and V̄ w by
  polarisation of the bias term (the reference model's formulas);
- the centre of mass in P and its Jacobian over q̇;
- kinematics(ζ) → (x, J) and jacobian_derivatives(ζ) (∂J/∂q_k by central
  differences along ζ̇ = S̄ e_k, as the closed-form model's), at any ζ in a
  second context: the main task of the resolvers and objectives.
"""

import numpy as np
from pydrake.multibody.tree import JacobianWrtVariable

from systems.models.model_queries import ModelQueries, PlatformQueries
from systems.models.nonholonomic_kinematics import (fill_reduced_velocity_matrix, reduce_dynamics,
                                                    reduced_velocity_matrix_rate_times,
                                                    reduced_velocity_product_into)
from systems.models.rigid_body_tree import joint_damping
from systems.plants.mobile_arm import end_effector_name
from systems.plants.mobile_manipulator import (PHI, PLATFORM_BODY, MakeMobileManipulatorPlant,
                                               RobotDataError)

# Step of the central differences of jacobian_derivatives (rad or m): error ≈ 1e-10 relative.
DIFFERENCE_STEP = 1e-6


class MobileArmModel(PlatformQueries, ModelQueries):
    """The platform-and-arm plant with contexts of its own, evaluated at a
    state (MobileManipulatorModel's interface and sizes as attributes:
    num_positions = num_velocities = nζ, num_reduced n = nζ − 3, task_dim 3,
    reduced_speed_indices 3…nζ−1). Not thread-safe.

    Args:
        params: MobileManipulatorParameters with an `arm` (systems.plants.mobile_arm).
        plant: a finalized plant of that robot (default: a new one).
    """

    task_dim = 3

    def __init__(self, params, plant=None):
        if params.arm is None:
            raise RobotDataError("arm", "is None: the reference robot's model is "
                                 "MobileManipulatorModel")
        self.params = params
        self.plant = plant if plant is not None else MakeMobileManipulatorPlant(params)
        nq = self.plant.num_positions()
        if self.plant.num_velocities() != nq:
            raise RobotDataError("arm", "gives a plant with ζ̇ not of ζ's size")
        self.num_positions = self.num_velocities = nq
        self.num_reduced = nq - 3
        self.reduced_speed_indices = np.arange(3, nq)
        self._r, self._b = float(params.wheel_radius), float(params.half_track)
        self.end_effector = self.plant.GetFrameByName(end_effector_name(params.arm))
        self._P = self.plant.GetBodyByName(PLATFORM_BODY).body_frame()
        self._W = self.plant.world_frame()
        self._origin = np.zeros(3)
        self._damping = joint_damping(self.plant)
        self._context = self.plant.CreateDefaultContext()
        self._query_context = self.plant.CreateDefaultContext()
        n = self.num_reduced
        self._zeta, self._qdot, self._v = np.zeros(nq), np.zeros(n), np.zeros(nq)
        self._S_bar = np.zeros((nq, n))
        self._Sdot_qdot = np.zeros(nq)
        self._V_bar_w = np.zeros(n)
        self.set_state(np.zeros(nq))

    # -- state --------------------------------------------------------------------------

    def set_state(self, zeta, qdot=None):
        """Sets ζ (nζ) and ζ̇ = S̄(ζ) q̇ (q̇ (n) or 0)."""
        self._zeta[:] = zeta
        self._qdot[:] = 0.0 if qdot is None else qdot
        fill_reduced_velocity_matrix(self._zeta[PHI], self._r, self._b, self._S_bar)
        self._v[:] = self._S_bar @ self._qdot
        reduced_velocity_matrix_rate_times(self._zeta[PHI], self._qdot, self._qdot, self._r,
                                           self._b, self._Sdot_qdot)
        self.plant.SetPositions(self._context, self._zeta)
        self.plant.SetVelocities(self._context, self._v)
        self._M = None
        self._task = None

    @property
    def context(self):
        """The plant's context (private) at the state set last."""
        return self._context

    @property
    def S_bar(self):
        """S̄(ζ) (nζ×n)."""
        return self._S_bar

    # -- task -----------------------------------------------------------------------------

    def _jacobian_zeta(self, context):
        return self.plant.CalcJacobianTranslationalVelocity(
            context, JacobianWrtVariable.kV, self.end_effector, self._origin, self._W, self._W)

    def calc_task_kinematics(self):
        """(x (3), J (3×n), J̇ q̇ (3)) at the state set."""
        if self._task is None:
            ctx = self._context
            x = self.end_effector.CalcPoseInWorld(ctx).translation().copy()
            J_zeta = self._jacobian_zeta(ctx)
            bias = self.plant.CalcBiasTranslationalAcceleration(
                ctx, JacobianWrtVariable.kV, self.end_effector, self._origin, self._W,
                self._W)[:, 0]
            self._task = (x, J_zeta @ self._S_bar, bias + J_zeta @ self._Sdot_qdot)
        return self._task

    def calc_end_effector_position(self):
        """x = p_WE (3), m."""
        return self.calc_task_kinematics()[0]

    def calc_reduced_jacobian(self):
        """J = J_ζ S̄ (3×n): ẋ = J q̇."""
        return self.calc_task_kinematics()[1]

    def calc_reduced_jacobian_bias(self):
        """J̇ q̇ (3), m/s²."""
        return self.calc_task_kinematics()[2]

    # -- dynamics -----------------------------------------------------------------------

    def calc_reduced_dynamics(self):
        """(M̄ (n×n), V̄ q̇ (n), Ḡ (n)), new arrays: M̄ q̈ + V̄ q̇ + Ḡ = τ (N m)."""
        n = self.num_reduced
        M_bar, V_bar_qdot, G_bar = np.empty((n, n)), np.empty(n), np.empty(n)
        reduce_dynamics(self.calc_mass_matrix(), self.plant.CalcBiasTerm(self._context),
                        self.calc_gravity_generalized_forces(), self._damping, self._S_bar,
                        self._Sdot_qdot, self._v, M_bar, V_bar_qdot, G_bar)
        return M_bar, V_bar_qdot, G_bar

    def calc_reduced_velocity_product(self, w):
        """V̄(ζ, q̇) w (n; the model's buffer), by polarisation of the bias at v ± S̄ w."""
        w = np.asarray(w, dtype=float)
        plant, ctx = self.plant, self._context
        M = self.calc_mass_matrix()
        u = self._S_bar @ w
        Sdot_w = np.empty(self.num_positions)
        reduced_velocity_matrix_rate_times(self._zeta[PHI], self._qdot, w, self._r, self._b,
                                           Sdot_w)
        plant.SetVelocities(ctx, self._v + u)
        b_plus = plant.CalcBiasTerm(ctx)
        plant.SetVelocities(ctx, self._v - u)
        b_minus = plant.CalcBiasTerm(ctx)
        plant.SetVelocities(ctx, self._v)
        reduced_velocity_product_into(M, self._S_bar, Sdot_w, b_plus, b_minus, self._damping,
                                      u, self._V_bar_w)
        return self._V_bar_w

    # -- centre of mass -----------------------------------------------------------------

    def calc_centre_of_mass_in_platform(self):
        """The whole robot's centre of mass p_PoCm in P (3), m."""
        p_WCm = self.plant.CalcCenterOfMassPositionInWorld(self._context)
        return self._P.CalcPoseInWorld(self._context).inverse() @ p_WCm

    def calc_centre_of_mass_jacobian_in_platform(self):
        """∂p_PoCm/∂q (3×n), expressed in P (wheel columns zero)."""
        J = self.plant.CalcJacobianCenterOfMassTranslationalVelocity(
            self._context, JacobianWrtVariable.kV, self._P, self._P)
        return np.ascontiguousarray(J[:, 3:])

    # -- at any ζ (the query context) ---------------------------------------------------

    def reduced_velocity_matrix(self, zeta):
        """S̄(ζ) (nζ×n), a new array."""
        S = np.zeros((self.num_positions, self.num_reduced))
        fill_reduced_velocity_matrix(float(zeta[PHI]), self._r, self._b, S)
        return S

    def zeta_dot(self, zeta, qdot):
        """ζ̇ = S̄(ζ) q̇."""
        return self.reduced_velocity_matrix(zeta) @ qdot

    def kinematics(self, zeta):
        """(x (3), J = J_ζ S̄ (3×n)) at ζ, new arrays."""
        ctx = self._query_context
        self.plant.SetPositions(ctx, zeta)
        x = self.end_effector.CalcPoseInWorld(ctx).translation().copy()
        return x, self._jacobian_zeta(ctx) @ self.reduced_velocity_matrix(zeta)

    __call__ = kinematics

    def jacobian_derivatives(self, zeta, step=DIFFERENCE_STEP):
        """dJ (n, 3, n), dJ[k] = ∂J/∂q_k: the derivative of J along ζ̇ = S̄ e_k
        (central differences)."""
        zeta = np.asarray(zeta, dtype=float)
        S = self.reduced_velocity_matrix(zeta)
        dJ = np.empty((self.num_reduced, 3, self.num_reduced))
        for k in range(self.num_reduced):
            J_plus = self.kinematics(zeta + step * S[:, k])[1]
            J_minus = self.kinematics(zeta - step * S[:, k])[1]
            dJ[k] = (J_plus - J_minus) / (2.0 * step)
        return dJ


class ModelCentreOfMass:
    """ζ → (p_PoCm, ∂p_PoCm/∂q) of a model (its own copy), with `mass` (kg):
    the ClosedFormCentreOfMass interface for any arm."""

    def __init__(self, params):
        self._model = MobileArmModel(params)
        self.mass = self._model.plant.CalcTotalMass(self._model.context)

    def __call__(self, zeta):
        return self._model.centre_of_mass_and_jacobian_in_platform(zeta)
