"""The mobile manipulator's model: one object that evaluates the robot at a
state (ζ, q̇) from its MultibodyPlant (coordinates in systems.mobile_manipulator,
the reduction in systems.nonholonomic_kinematics):

- the task: x = p_WE (3), J = J_ζ S̄ (3×5) with ẋ = J q̇, and J̇ q̇ (3) with
  ẍ = J q̈ + J̇ q̇, J̇ q̇ = J̇_ζ ζ̇ + J_ζ Ṡ̄ q̇ (J_ζ the plant's translational
  Jacobian of frame E with respect to ζ̇);
- the dynamics: M, τ_g, and M̄, V̄ q̇, Ḡ; V̄(ζ, q̇) w for any w;
- S̄(ζ), and the centre of mass in the platform frame P.
"""

import numpy as np
from numba import njit
from pydrake.multibody.tree import JacobianWrtVariable

from systems.mobile_manipulator import (END_EFFECTOR_FRAME, NUM_POSITIONS, NUM_REDUCED, PHI,
                                        PLATFORM_BODY, REFERENCE_ROBOT, MakeMobileManipulatorPlant,
                                        RobotDataError)
from systems.model_queries import ModelQueries
from systems.nonholonomic_kinematics import (fill_reduced_velocity_matrix, reduce_dynamics,
                                             reduced_velocity_matrix,
                                             reduced_velocity_matrix_rate_times,
                                             reduced_velocity_product_into)
from systems.rigid_body_tree import joint_damping


# -- compiled steps of the state-set hot path -------------------------------------------

@njit(cache=True)
def load_plant_state(state, r, b, x, qdot, S_bar):
    """From the plant state [ζ; ζ̇] (16): q̇ = ζ̇[3:8] (5), S̄(ζ) (8, 5) and
    x = [ζ; S̄ q̇] (16), in place."""
    for i in range(NUM_POSITIONS):
        x[i] = state[i]
    for i in range(NUM_REDUCED):
        qdot[i] = state[2 * NUM_POSITIONS - NUM_REDUCED + i]
    fill_reduced_velocity_matrix(state[PHI], r, b, S_bar)
    x[NUM_POSITIONS:] = np.dot(S_bar, qdot)


@njit(cache=True)
def task_kinematics_into(J_zeta, bias_acceleration, S_bar, phi, qdot, r, b, Sdot_qdot, J,
                         Jdot_qdot):
    """J = J_ζ S̄ (3, 5) and J̇ q̇ = J̇_ζ ζ̇ + J_ζ Ṡ̄ q̇ (3), in place, from the
    plant's J_ζ (3, 8) and bias acceleration J̇_ζ ζ̇ (3, 1)."""
    J[:, :] = np.dot(J_zeta, S_bar)
    reduced_velocity_matrix_rate_times(phi, qdot, qdot, r, b, Sdot_qdot)
    term = np.dot(J_zeta, Sdot_qdot)
    for a in range(3):
        Jdot_qdot[a] = bias_acceleration[a, 0] + term[a]


@njit(cache=True)
def polarisation_velocities(S_bar, w, v, u, v_plus, v_minus):
    """u = S̄ w, v ± u (8 each), in place: where the bias is evaluated for V̄ w."""
    u[:] = np.dot(S_bar, w)
    for i in range(v.shape[0]):
        v_plus[i] = v[i] + u[i]
        v_minus[i] = v[i] - u[i]


@njit(cache=True)
def reduced_velocity_product_at(phi, qdot, w, r, b, M, S_bar, b_plus, b_minus, damping, u,
                                Sdot_w, out):
    """out = V̄(ζ, q̇) w (reduced_velocity_product_into with Ṡ̄(ζ, q̇) w)."""
    reduced_velocity_matrix_rate_times(phi, qdot, w, r, b, Sdot_w)
    reduced_velocity_product_into(M, S_bar, Sdot_w, b_plus, b_minus, damping, u, out)


class MobileManipulatorModel(ModelQueries):
    """The robot's plant with its own context, evaluated at a state.

    Args:
        params: the robot's data (validated).
        plant: a finalized plant of the robot alone (default: a new one from
            params.urdf_path). Its context is private to this object.

    Two ways in:

    - `set_state(ζ, q̇)`, then the `calc_*` methods: all at that state, the
      plant's position kinematics computed once for all of them (a control
      step's hot path);
    - the methods that take ζ (and q̇): each sets the state, then evaluates.

    The context holds the state last set: ζ and ζ̇ = S̄ q̇. The one exception
    is `calc_reduced_velocity_product`, which evaluates the plant's bias at
    the velocities v ± S̄w; the methods that read velocities afterwards put
    ζ̇ = S̄ q̇ back first, so every method answers at the state that was set.
    Not thread-safe.

    Sizes, the interface the task-space controllers read (shared with
    systems.planar_arm_model.PlanarArmModel): num_positions nζ = 8,
    num_velocities 8, num_reduced n = 5, task_dim m = 3 (x = p_WE),
    reduced_speed_indices (q̇ = ζ̇[indices]).
    """

    num_positions = num_velocities = NUM_POSITIONS
    num_reduced = NUM_REDUCED
    task_dim = 3
    # q̇ = [φ̇_L, φ̇_R, q̇1, q̇2, q̇3] = ζ̇[3:8].
    reduced_speed_indices = np.arange(NUM_POSITIONS - NUM_REDUCED, NUM_POSITIONS)

    def __init__(self, params=REFERENCE_ROBOT, plant=None):
        params.validate()
        self.params = params
        self.plant = plant if plant is not None else MakeMobileManipulatorPlant(params)
        if (self.plant.num_positions(), self.plant.num_velocities()) != (NUM_POSITIONS,) * 2:
            raise RobotDataError("urdf_path", f"gives a plant with {self.plant.num_positions()} "
                                 f"positions, expected ζ ∈ R^{NUM_POSITIONS}")
        self.context = self.plant.CreateDefaultContext()
        self._E = self.plant.GetFrameByName(END_EFFECTOR_FRAME)
        self._W = self.plant.world_frame()
        self._P = self.plant.GetBodyByName(PLATFORM_BODY).body_frame()
        self._damping = joint_damping(self.plant)
        self._r = float(params.wheel_radius)
        self._b = float(params.half_track)
        self._zero3 = np.zeros(3)
        # The state last set: [ζ; ζ̇] (v = ζ̇ = S̄ q̇ is a view), φ, q̇ and S̄.
        self._x = np.zeros(2 * NUM_POSITIONS)
        self._v = self._x[NUM_POSITIONS:]
        self._phi = 0.0
        self._qdot = np.zeros(NUM_REDUCED)
        self._S_bar = np.empty((NUM_POSITIONS, NUM_REDUCED))
        self._velocities_set = True  # False while the context holds v ± S̄w
        self._J_zeta = None  # J_ζ and M at the state, once computed
        self._M = None
        # Scratch (the calc_* methods' buffers).
        self._Sdot_w = np.empty(NUM_POSITIONS)
        self._V_bar_w = np.empty(NUM_REDUCED)
        self._J = np.empty((3, NUM_REDUCED))
        self._Jdot_qdot = np.empty(3)
        self._u = np.empty(NUM_POSITIONS)
        self._v_plus = np.empty(NUM_POSITIONS)
        self._v_minus = np.empty(NUM_POSITIONS)

    # -- state --------------------------------------------------------------------------

    def set_state(self, zeta, qdot=None):
        """Sets ζ (8) and ζ̇ = S̄(ζ) q̇ (q̇ (5) or 0) in the private context."""
        x = self._x
        x[:NUM_POSITIONS] = zeta
        self._phi = float(zeta[PHI])
        fill_reduced_velocity_matrix(self._phi, self._r, self._b, self._S_bar)
        if qdot is None:
            self._qdot[:] = 0.0
            self._v[:] = 0.0
        else:
            self._qdot[:] = qdot
            self._v[:] = self._S_bar @ self._qdot
        self.plant.SetPositionsAndVelocities(self.context, x)
        self._velocities_set = True
        self._J_zeta = None
        self._M = None

    def set_plant_state(self, state):
        """Sets ζ and ζ̇ = S̄(ζ) q̇ from the plant state [ζ; ζ̇] (16), q̇ = ζ̇[3:8]
        (the projection of ζ̇ on the reduced speeds, as set_state(ζ, ζ̇[3:8]))."""
        load_plant_state(state, self._r, self._b, self._x, self._qdot, self._S_bar)
        self._phi = float(self._x[PHI])
        self.plant.SetPositionsAndVelocities(self.context, self._x)
        self._velocities_set = True
        self._J_zeta = None
        self._M = None

    def _restore_velocities(self):
        if not self._velocities_set:
            self.plant.SetVelocities(self.context, self._v)
            self._velocities_set = True

    # -- at the state set last ----------------------------------------------------------

    @property
    def S_bar(self):
        """S̄(ζ) (8×5) at the state (the model's buffer: read, do not keep)."""
        return self._S_bar

    def calc_end_effector_position(self):
        """x = p_WE (3), m."""
        return self._E.CalcPoseInWorld(self.context).translation()

    def _translational_jacobian(self):
        if self._J_zeta is None:
            self._J_zeta = self.plant.CalcJacobianTranslationalVelocity(
                self.context, JacobianWrtVariable.kV, self._E, self._zero3, self._W, self._W)
        return self._J_zeta

    def calc_reduced_jacobian(self):
        """J = J_ζ S̄ (3×5): ẋ = J q̇."""
        return self._translational_jacobian() @ self._S_bar

    def calc_reduced_jacobian_bias(self):
        """J̇ q̇ (3), m/s²: ẍ = J q̈ + J̇ q̇, J̇ q̇ = J̇_ζ ζ̇ + J_ζ Ṡ̄ q̇ (the model's buffer)."""
        return self.calc_task_kinematics()[2]

    def calc_task_kinematics(self):
        """(x (3), J (3×5), J̇ q̇ (3)) at the state, one pass (the model's
        buffers: read, do not keep)."""
        self._restore_velocities()
        J_zeta = self._translational_jacobian()
        bias = self.plant.CalcBiasTranslationalAcceleration(
            self.context, JacobianWrtVariable.kV, self._E, self._zero3, self._W, self._W)
        task_kinematics_into(J_zeta, bias, self._S_bar, self._phi, self._qdot, self._r, self._b,
                             self._Sdot_w, self._J, self._Jdot_qdot)
        return self.calc_end_effector_position(), self._J, self._Jdot_qdot

    def calc_reduced_dynamics(self):
        """(M̄ (5×5), V̄ q̇ (5), Ḡ (5)): M̄ q̈ + V̄ q̇ + Ḡ = τ."""
        self._restore_velocities()
        plant, ctx = self.plant, self.context
        M = self.calc_mass_matrix()
        bias = plant.CalcBiasTerm(ctx)
        gravity = plant.CalcGravityGeneralizedForces(ctx)
        reduced_velocity_matrix_rate_times(self._phi, self._qdot, self._qdot, self._r, self._b,
                                           self._Sdot_w)
        M_bar = np.empty((NUM_REDUCED, NUM_REDUCED))
        V_bar_qdot = np.empty(NUM_REDUCED)
        G_bar = np.empty(NUM_REDUCED)
        reduce_dynamics(M, bias, gravity, self._damping, self._S_bar, self._Sdot_w,
                        np.ascontiguousarray(self._v), M_bar, V_bar_qdot, G_bar)
        return M_bar, V_bar_qdot, G_bar

    def calc_reduced_velocity_product(self, w):
        """V̄(ζ, q̇) w (5; the model's buffer: read, do not keep), the Christoffel
        form by polarisation of the plant's bias at v ± S̄w
        (systems.nonholonomic_kinematics)."""
        plant, ctx = self.plant, self.context
        M = self.calc_mass_matrix()
        polarisation_velocities(self._S_bar, w, self._v, self._u, self._v_plus, self._v_minus)
        self._velocities_set = False
        plant.SetVelocities(ctx, self._v_plus)
        b_plus = plant.CalcBiasTerm(ctx)
        plant.SetVelocities(ctx, self._v_minus)
        b_minus = plant.CalcBiasTerm(ctx)
        reduced_velocity_product_at(self._phi, self._qdot, w, self._r, self._b, M, self._S_bar,
                                    b_plus, b_minus, self._damping, self._u, self._Sdot_w,
                                    self._V_bar_w)
        return self._V_bar_w

    def calc_centre_of_mass_in_platform(self):
        """The whole robot's centre of mass p_PoCm in P (3), m."""
        p_WCm = self.plant.CalcCenterOfMassPositionInWorld(self.context)
        return self._P.CalcPoseInWorld(self.context).inverse() @ p_WCm

    def calc_centre_of_mass_jacobian_in_platform(self):
        """∂p_PoCm/∂q (3×5), expressed in P (the wheel columns are zero: the
        wheels are symmetric discs)."""
        J = self.plant.CalcJacobianCenterOfMassTranslationalVelocity(
            self.context, JacobianWrtVariable.kV, self._P, self._P)
        # Velocity of Cm measured in P: the platform's own motion (the first
        # three columns) does not move Cm in P; the joints' columns do.
        return np.ascontiguousarray(J[:, 3:])

    # -- at a given ζ (and q̇): set the state, then evaluate (also ModelQueries) -------

    def reduced_velocity_matrix(self, zeta):
        """S̄(ζ) (8×5), a new array (the context is not touched)."""
        return reduced_velocity_matrix(zeta, self._r, self._b)

    def zeta_dot(self, zeta, qdot):
        """ζ̇ = S̄(ζ) q̇ (8)."""
        return self.reduced_velocity_matrix(zeta) @ qdot

    def centre_of_mass_in_platform(self, zeta):
        """The whole robot's centre of mass p_PoCm in P (3), m."""
        self.set_state(zeta)
        return self.calc_centre_of_mass_in_platform()

    def centre_of_mass_jacobian_in_platform(self, zeta):
        """∂p_PoCm/∂q (3×5), expressed in P."""
        self.set_state(zeta)
        return self.calc_centre_of_mass_jacobian_in_platform()

    def centre_of_mass_and_jacobian_in_platform(self, zeta):
        """(p_PoCm (3), ∂p_PoCm/∂q (3×5)) with one setting of the state."""
        self.set_state(zeta)
        return (self.calc_centre_of_mass_in_platform(),
                self.calc_centre_of_mass_jacobian_in_platform())
