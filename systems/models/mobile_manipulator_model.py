"""The mobile manipulator's model: one object that evaluates the robot at a
state (ζ, q̇) (coordinates in systems.plants.mobile_manipulator, the reduction in
systems.models.nonholonomic_kinematics):

- the task: x = p_WE (3), J = J_ζ S̄ (3×5) with ẋ = J q̇, and J̇ q̇ (3) with
  ẍ = J q̈ + J̇ q̇, J̇ q̇ = J̇_ζ ζ̇ + J_ζ Ṡ̄ q̇ (J_ζ the translational Jacobian of
  frame E with respect to ζ̇);
- the dynamics: M, τ_g, and M̄, V̄ q̇, Ḡ; V̄(ζ, q̇) w for any w;
- S̄(ζ), and the centre of mass in the platform frame P.

The task and the dynamics come from the plant's tree in compiled code
(systems.models.rigid_body_tree's kernels, checked against the plant's own
calculations in the tests): setting the state is one compiled call that
computes every term of the state, V̄ w one more, where each plant call from
Python costs microseconds. The centre of mass comes from the plant.
"""

import numpy as np
from numba import njit
from pydrake.multibody.tree import JacobianWrtVariable

from systems.plants.mobile_manipulator import (END_EFFECTOR_FRAME, NUM_POSITIONS, NUM_REDUCED, PHI,
                                               PLATFORM_BODY, REFERENCE_ROBOT,
                                               MakeMobileManipulatorPlant, RobotDataError)
from systems.models.model_queries import ModelQueries, PlatformQueries
from systems.models.nonholonomic_kinematics import (fill_reduced_velocity_matrix, reduce_dynamics,
                                                    reduced_velocity_matrix,
                                                    reduced_velocity_matrix_rate_times,
                                                    reduced_velocity_product_into)
from systems.models.rigid_body_tree import (TreeModel, tree_bias_term, tree_gravity_forces,
                                            tree_kinematics, tree_mass_matrix,
                                            tree_point_kinematics)


# -- the compiled state: a workspace with the state set last and its terms --------------

_N, _K = NUM_POSITIONS, NUM_REDUCED
WORKSPACE_SIZE = _N * _N + _N * _K + 40 * _N + 5 * _K + 9
# Entries of the `constants` vector: r, b (m), E's link in the tree, p_LE (3, m),
# g (3, m/s²), then the joint damping diagonal D (8).
_R, _B, _LINK, _P_LE, _GRAVITY, _DAMPING = 0, 1, 2, 3, 6, 9


@njit(cache=True, inline="always")
def model_workspace(work):
    """The named parts of a model's workspace (WORKSPACE_SIZE), as views in
    four groups: the state (x = [ζ; ζ̇] (16), q̇ (5), S̄ (8, 5)); the tree's
    kinematics (R, o, z, c, inertia of `tree_kinematics`); the state's terms
    (M (8, 8), τ_g (8), p_WE (3), J_ζ (3, 8), J̇_ζ ζ̇ (3), Ṡ̄ q̇ (8), J (3, 5),
    J̇ q̇ (3)); V̄ w's (Ṡ̄ w, u = S̄ w, v + u, v − u, the bias at v + u and at
    v − u (8 each), V̄ w (5))."""
    k = 0
    x, k = work[k:k + 2 * _N], k + 2 * _N
    qdot, k = work[k:k + _K], k + _K
    S_bar, k = work[k:k + _N * _K].reshape((_N, _K)), k + _N * _K
    R, k = work[k:k + 9 * _N].reshape((_N, 3, 3)), k + 9 * _N
    o, k = work[k:k + 3 * _N].reshape((_N, 3)), k + 3 * _N
    z, k = work[k:k + 3 * _N].reshape((_N, 3)), k + 3 * _N
    c, k = work[k:k + 3 * _N].reshape((_N, 3)), k + 3 * _N
    inertia, k = work[k:k + 9 * _N].reshape((_N, 3, 3)), k + 9 * _N
    M, k = work[k:k + _N * _N].reshape((_N, _N)), k + _N * _N
    tau_g, k = work[k:k + _N], k + _N
    p, k = work[k:k + 3], k + 3
    J_zeta, k = work[k:k + 3 * _N].reshape((3, _N)), k + 3 * _N
    Jdot_zeta_v, k = work[k:k + 3], k + 3
    Sdot_qdot, k = work[k:k + _N], k + _N
    J, k = work[k:k + 3 * _K].reshape((3, _K)), k + 3 * _K
    Jdot_qdot, k = work[k:k + 3], k + 3
    Sdot_w, k = work[k:k + _N], k + _N
    u, k = work[k:k + _N], k + _N
    v_plus, k = work[k:k + _N], k + _N
    v_minus, k = work[k:k + _N], k + _N
    b_plus, k = work[k:k + _N], k + _N
    b_minus, k = work[k:k + _N], k + _N
    V_bar_w = work[k:k + _K]
    return ((x, qdot, S_bar), (R, o, z, c, inertia),
            (M, tau_g, p, J_zeta, Jdot_zeta_v, Sdot_qdot, J, Jdot_qdot),
            (Sdot_w, u, v_plus, v_minus, b_plus, b_minus, V_bar_w))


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
def task_kinematics_into(J_zeta, Jdot_zeta_v, S_bar, phi, qdot, r, b, Sdot_qdot, J,
                         Jdot_qdot):
    """J = J_ζ S̄ (3, 5) and J̇ q̇ = J̇_ζ ζ̇ + J_ζ Ṡ̄ q̇ (3), in place, from J_ζ
    (3, 8) and the bias acceleration J̇_ζ ζ̇ (3); Ṡ̄ q̇ (8) is written too."""
    J[:, :] = np.dot(J_zeta, S_bar)
    reduced_velocity_matrix_rate_times(phi, qdot, qdot, r, b, Sdot_qdot)
    term = np.dot(J_zeta, Sdot_qdot)
    for a in range(3):
        Jdot_qdot[a] = Jdot_zeta_v[a] + term[a]


@njit(cache=True)
def set_model_state(state, links, constants, work):
    """Sets the state from the plant state [ζ; ζ̇] (16), q̇ = ζ̇[3:8], and
    computes its terms into work (`model_workspace`): x = [ζ; S̄ q̇], q̇, S̄;
    the tree's kinematics at ζ; M, τ_g; p_WE, J_ζ and J̇_ζ ζ̇ of the point E
    (`tree_point_kinematics`); J = J_ζ S̄ and J̇ q̇ = J̇_ζ ζ̇ + J_ζ Ṡ̄ q̇.
    links: the plant's `TreeModel` links; constants: r, b, E's link, p_LE, g, D."""
    ((x, qdot, S_bar), (R, o, z, c, inertia),
     (M, tau_g, p, J_zeta, Jdot_zeta_v, Sdot_qdot, J, Jdot_qdot), _) = model_workspace(work)
    r, b = constants[_R], constants[_B]
    load_plant_state(state, r, b, x, qdot, S_bar)
    v = x[NUM_POSITIONS:]
    tree_kinematics(x[:NUM_POSITIONS], links, R, o, z, c, inertia)
    tree_point_kinematics(links, R, o, z, v, int(constants[_LINK]),
                          constants[_P_LE:_P_LE + 3], p, J_zeta, Jdot_zeta_v)
    tree_mass_matrix(links, o, z, c, inertia, M)
    tree_gravity_forces(links, o, z, c, inertia, constants[_GRAVITY:_GRAVITY + 3], tau_g)
    task_kinematics_into(J_zeta, Jdot_zeta_v, S_bar, x[PHI], qdot, r, b, Sdot_qdot, J,
                         Jdot_qdot)


@njit(cache=True)
def polarisation_velocities(S_bar, w, v, u, v_plus, v_minus):
    """u = S̄ w, v ± u (8 each), in place: where the bias is evaluated for V̄ w."""
    u[:] = np.dot(S_bar, w)
    for i in range(v.shape[0]):
        v_plus[i] = v[i] + u[i]
        v_minus[i] = v[i] - u[i]


@njit(cache=True)
def model_reduced_velocity_product(w, links, constants, work):
    """V̄(ζ, q̇) w (5) at the state `set_model_state` set, into work's V̄ w:
    the tree's bias C(ζ, v ± u)(v ± u), u = S̄ w, then
    reduced_velocity_product_into with Ṡ̄(ζ, q̇) w."""
    ((x, qdot, S_bar), (R, o, z, c, inertia),
     (M, tau_g, p, J_zeta, Jdot_zeta_v, Sdot_qdot, J, Jdot_qdot),
     (Sdot_w, u, v_plus, v_minus, b_plus, b_minus, V_bar_w)) = model_workspace(work)
    polarisation_velocities(S_bar, w, x[NUM_POSITIONS:], u, v_plus, v_minus)
    tree_bias_term(links, o, z, c, inertia, v_plus, b_plus)
    tree_bias_term(links, o, z, c, inertia, v_minus, b_minus)
    reduced_velocity_matrix_rate_times(x[PHI], qdot, w, constants[_R], constants[_B], Sdot_w)
    reduced_velocity_product_into(M, S_bar, Sdot_w, b_plus, b_minus, constants[_DAMPING:], u,
                                  V_bar_w)


@njit(cache=True)
def model_reduced_dynamics(links, constants, work, M_bar, V_bar_qdot, G_bar):
    """(M̄ (5, 5), V̄ q̇ (5), Ḡ (5)) at the state `set_model_state` set, into the
    outputs: reduce_dynamics with the tree's bias C(ζ, ζ̇) ζ̇ (in work's bias
    at v + u, as scratch)."""
    ((x, qdot, S_bar), (R, o, z, c, inertia),
     (M, tau_g, p, J_zeta, Jdot_zeta_v, Sdot_qdot, J, Jdot_qdot),
     (Sdot_w, u, v_plus, v_minus, bias, b_minus, V_bar_w)) = model_workspace(work)
    v = x[NUM_POSITIONS:]
    tree_bias_term(links, o, z, c, inertia, v, bias)
    reduce_dynamics(M, bias, tau_g, constants[_DAMPING:], S_bar, Sdot_qdot, v, M_bar,
                    V_bar_qdot, G_bar)


class MobileManipulatorModel(PlatformQueries, ModelQueries):
    """The robot's plant, its compiled tree and a context of its own, evaluated
    at a state.

    Args:
        params: the robot's data (validated).
        plant: a finalized plant of the robot alone (default: a new one from
            params.urdf_path), of a tree systems.models.rigid_body_tree supports. Its
            context is private to this object.

    Two ways in:

    - `set_state(ζ, q̇)` or `set_plant_state([ζ; ζ̇])`, then the `calc_*`
      methods: all at that state. Setting the state is one compiled call that
      computes x, J, J̇ q̇, M, τ_g and S̄ from the tree (a control step's hot
      path: no plant call); `calc_reduced_velocity_product` is one more;
    - the methods that take ζ (and q̇): each sets the state, then evaluates.

    `context` is the plant's context at the state set last, ζ and ζ̇ = S̄ q̇:
    brought up to date when it is read after the state changed, so that only
    the methods that read the plant (the centre of mass) pay for it. Not
    thread-safe.

    Sizes, the interface the task-space controllers read (shared with
    systems.models.planar_arm_model.PlanarArmModel): num_positions nζ = 8,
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
        self._context = self.plant.CreateDefaultContext()
        self._context_stale = False
        self._P = self.plant.GetBodyByName(PLATFORM_BODY).body_frame()
        self._r = float(params.wheel_radius)
        self._b = float(params.half_track)
        tree = TreeModel(self.plant)
        link, p_LE = tree.point_in_link(self.plant.GetFrameByName(END_EFFECTOR_FRAME))
        self._links = tree.links
        self._constants = np.concatenate([[self._r, self._b, link], p_LE, tree.gravity,
                                          tree.damping])
        # The state last set and its terms (model_workspace's views).
        self._work = np.zeros(WORKSPACE_SIZE)
        ((self._x, self._qdot, self._S_bar), _,
         (self._M, self._tau_g, self._p, *_, self._J, self._Jdot_qdot),
         (*_, self._V_bar_w)) = model_workspace(self._work)
        self._state = np.zeros(2 * NUM_POSITIONS)  # set_state's [ζ; ·; q̇]
        self.set_state(np.zeros(NUM_POSITIONS))

    # -- state --------------------------------------------------------------------------

    def set_state(self, zeta, qdot=None):
        """Sets ζ (8) and ζ̇ = S̄(ζ) q̇ (q̇ (5) or 0): set_plant_state of a
        plant state with ζ̇[3:8] = q̇."""
        state = self._state
        state[:NUM_POSITIONS] = zeta
        state[2 * NUM_POSITIONS - NUM_REDUCED:] = 0.0 if qdot is None else qdot
        self.set_plant_state(state)

    def set_plant_state(self, state):
        """Sets ζ and ζ̇ = S̄(ζ) q̇ from the plant state [ζ; ζ̇] (16), q̇ = ζ̇[3:8]
        (the projection of ζ̇ on the reduced speeds), and computes the state's
        terms from the tree (`set_model_state`)."""
        set_model_state(state, self._links, self._constants, self._work)
        self._context_stale = True

    @property
    def context(self):
        """The plant's context (private) at the state set last."""
        if self._context_stale:
            self.plant.SetPositionsAndVelocities(self._context, self._x)
            self._context_stale = False
        return self._context

    # -- at the state set last (the model's buffers: read, do not keep) -----------------

    @property
    def S_bar(self):
        """S̄(ζ) (8×5)."""
        return self._S_bar

    def calc_end_effector_position(self):
        """x = p_WE (3), m."""
        return self._p

    def calc_reduced_jacobian(self):
        """J = J_ζ S̄ (3×5): ẋ = J q̇."""
        return self._J

    def calc_reduced_jacobian_bias(self):
        """J̇ q̇ (3), m/s²: ẍ = J q̈ + J̇ q̇, J̇ q̇ = J̇_ζ ζ̇ + J_ζ Ṡ̄ q̇."""
        return self._Jdot_qdot

    def calc_task_kinematics(self):
        """(x (3), J (3×5), J̇ q̇ (3)), from the tree when the state was set."""
        return self._p, self._J, self._Jdot_qdot

    def calc_mass_matrix(self):
        """M(ζ) (8×8), from the tree: read, do not modify."""
        return self._M

    def calc_gravity_generalized_forces(self):
        """τ_g(ζ) (8), N m, from the tree (Ḡ = −S̄ᵀ τ_g)."""
        return self._tau_g

    def calc_reduced_dynamics(self):
        """(M̄ (5×5), V̄ q̇ (5), Ḡ (5)), new arrays: M̄ q̈ + V̄ q̇ + Ḡ = τ (N m),
        from the tree (one compiled call)."""
        M_bar = np.empty((NUM_REDUCED, NUM_REDUCED))
        V_bar_qdot = np.empty(NUM_REDUCED)
        G_bar = np.empty(NUM_REDUCED)
        model_reduced_dynamics(self._links, self._constants, self._work, M_bar, V_bar_qdot,
                               G_bar)
        return M_bar, V_bar_qdot, G_bar

    def calc_reduced_velocity_product(self, w):
        """V̄(ζ, q̇) w (5), the Christoffel form by polarisation of the tree's
        bias at v ± S̄w (systems.models.nonholonomic_kinematics), one compiled call."""
        model_reduced_velocity_product(w, self._links, self._constants, self._work)
        return self._V_bar_w

    def calc_centre_of_mass_in_platform(self):
        """The whole robot's centre of mass p_PoCm in P (3), m, from the plant's context."""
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
