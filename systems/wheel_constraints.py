"""Rolling without slip for the mobile manipulator, as constraint forces fed
to the plant (Drake's MultibodyPlant has no nonholonomic constraint).

With τ_all everything else that acts on the plant,

    τ_all = B sat(u) + τ_g(ζ) − C(ζ, ζ̇) ζ̇ − D ζ̇

(actuation through the plant's actuation matrix, clamped to the actuators'
effort limits as a continuous plant does; gravity; bias; joint damping; M, C ζ̇
and τ_g from the plant's tree in compiled code, `systems.rigid_body_tree`), the
constrained motion is

    M v̇ = τ_all + Āᵀ λ,    Ā v̇ + Ȧ v = −α Ā v,    Ā = [A(ξ) 0₃ₓ₃] (3×8),

so that λ = (Ā M⁻¹ Āᵀ)⁻¹ (−α Ā v − Ȧ v − Ā M⁻¹ τ_all). The generalized force
Āᵀ λ goes to the plant's applied-generalized-force input. λ = [λ_lat, λ_L,
λ_R] (N): the ground's lateral force on the axle (along P's y) and the
traction forces at the left and right contacts (along P's x); each is power
conjugate to the corresponding row of A ξ̇ (m/s), so the constraint forces do
no work when A ξ̇ = 0.

Drift correction: the residual obeys d/dt (A ξ̇) = −α A ξ̇, so any violation
left by the integrator decays at the rate α (1/s). The constraints are
non-holonomic (not integrable), so there is no position-level drift to
correct; the pose follows from the wheel rates through ξ̇ = S q̇.
"""

import numpy as np
from numba import njit
from pydrake.systems.framework import LeafSystem

from systems.cached_outputs import DeclareCachedOutputs
from systems.mobile_manipulator import (BASE_JOINT_NAME, NUM_POSITIONS, PHI, PLATFORM_BODY,
                                        REFERENCE_ROBOT)
from systems.nonholonomic_kinematics import constraint_bias, fill_constraint_matrix
from systems.rigid_body_tree import (TreeModel, joint_damping, link_wrench, tree_kinematics,
                                     tree_mass_matrix, tree_rnea)
from systems.small_linalg import cholesky_solve

# Default drift-correction rate α (1/s): fast against the motion (≲ 10 rad/s),
# slow against the steps of the 1 kHz control loop (α h = 0.05 ≪ 1 for h = 1 ms).
DEFAULT_DRIFT_RATE = 50.0


@njit(cache=True)
def wheel_constraint_step(x, u, links, gravity, platform, B, damping, effort_limit,
                          wheel_radius, half_track, drift_rate, force, lam, residual, wrench):
    """Constraint force Āᵀλ, multipliers λ, residual A ξ̇ and the ground's
    out-of-plane wrench at one state.

    Args:
        x: plant state [ζ; ζ̇] (16).
        u: actuation (nu); clamped to ±effort_limit like the plant does.
        links, gravity: the plant's `rigid_body_tree.TreeModel` (links, gravity);
            platform: the index of the platform's link (the base joint's last).
        B: the actuation matrix (8, nu); damping: the joint damping diagonal D
            (8); effort_limit: (nu).
        wheel_radius r, half_track b (m); drift_rate α (1/s).
        force (8), lam (3), residual (3), wrench (3): outputs; wrench is
            [F_z, M_x, M_y] of the base joint's reaction at O_m in P, from a
            Newton–Euler pass with the constrained accelerations v̇.
    Returns:
        False when M or Ā M⁻¹ Āᵀ is not numerically positive definite (the
        outputs are then zero), else True.
    """
    n = x.shape[0] // 2
    nu = u.shape[0]
    R, inertia = np.empty((n, 3, 3)), np.empty((n, 3, 3))
    o, z, cm = np.empty((n, 3)), np.empty((n, 3)), np.empty((n, 3))
    link_force, link_moment = np.empty((n, 3)), np.empty((n, 3))
    M, h = np.empty((n, n)), np.empty(n)  # M(ζ), h = C ζ̇ − τ_g
    tree_kinematics(x[:n], links, R, o, z, cm, inertia)
    tree_rnea(links, o, z, cm, inertia, x[n:], np.zeros(n), -gravity, h, link_force,
              link_moment)
    tree_mass_matrix(links, o, z, cm, inertia, M)
    phi = x[PHI]
    v = x[n:]
    A = np.zeros((3, n))  # Ā
    fill_constraint_matrix(phi, wheel_radius, half_track, A)
    rhs = np.empty((n, 4))  # [Āᵀ, τ_all]
    for i in range(n):  # τ_all = B sat(u) + τ_g − C v − D v
        t = -h[i] - damping[i] * v[i]
        for j in range(nu):
            uj = min(max(u[j], -effort_limit[j]), effort_limit[j])
            t += B[i, j] * uj
        rhs[i, 3] = t
        for k in range(3):
            rhs[i, k] = A[k, i]
    X = np.empty((n, 4))
    ok = cholesky_solve(M, rhs, X)  # X = M⁻¹ [Āᵀ, τ_all]
    G = np.empty((3, 3))  # Ā M⁻¹ Āᵀ
    rhs_lam = np.empty((3, 1))  # −α Ā v − Ȧ v − Ā M⁻¹ τ_all, then λ
    constraint_bias(phi, v, residual)  # Ȧ v, for now
    for k in range(3):
        s = 0.0
        for i in range(5):
            s += A[k, i] * v[i]
        ak = 0.0
        for i in range(n):
            ak += A[k, i] * X[i, 3]
        rhs_lam[k, 0] = -drift_rate * s - residual[k] - ak
        residual[k] = s
        for c in range(3):
            g = 0.0
            for i in range(n):
                g += A[k, i] * X[i, c]
            G[k, c] = g
    if ok:
        ok = cholesky_solve(G, rhs_lam, rhs_lam)  # in place: reads row i before writing it
    if not ok:
        force[:] = 0.0
        lam[:] = 0.0
        wrench[:] = 0.0
        return False
    for k in range(3):
        lam[k] = rhs_lam[k, 0]
    vdot = np.empty(n)
    for i in range(n):
        force[i] = A[0, i] * lam[0] + A[1, i] * lam[1] + A[2, i] * lam[2]
        vdot[i] = X[i, 3] + X[i, 0] * lam[0] + X[i, 1] * lam[1] + X[i, 2] * lam[2]
    tree_rnea(links, o, z, cm, inertia, v, vdot, -gravity, np.empty(n), link_force, link_moment)
    w6 = np.empty(6)
    link_wrench(R, link_force, link_moment, platform, w6)
    wrench[0], wrench[1], wrench[2] = w6[2], w6[3], w6[4]
    return True


class WheelConstraints(LeafSystem):
    """Lateral no-slip and rolling constraints of the two driving wheels.

    Args:
        plant: the finalized continuous MultibodyPlant of the robot (the one
            being simulated; its tree, actuation matrix, damping and effort
            limits are read once).
        params: robot data (wheel_radius r, half_track b), see
            systems.mobile_manipulator.MobileManipulatorParameters.
        drift_rate: α (1/s), the rate at which a residual A ξ̇ decays.

    .. pydrake_system::

        name: WheelConstraints
        input_ports:
        - plant_state
        - actuation
        output_ports:
        - constraint_force
        - multipliers
        - constraint_residual
        - ground_wrench

    ``plant_state`` is [ζ; ζ̇] (16); ``actuation`` τ = [τ_L, τ_R, τ_1, τ_2, τ_3]
    (N m), the plant's actuation input. ``constraint_force`` is Āᵀλ (8, N or
    N m, for the plant's applied-generalized-force input), ``multipliers`` λ =
    [λ_lat, λ_L, λ_R] (N), ``constraint_residual`` A(ξ) ξ̇ (3, m/s),
    ``ground_wrench`` [F_z, M_x, M_y] (N, N m): the out-of-plane part of the
    planar base joint's reaction wrench on the robot at O_m, in P, with the
    constrained accelerations (what the ground contacts carry; the input of
    `systems.support_forces.SupportForces`; it equals the plant's reaction
    force at the base joint, see the tests).

    All outputs come from one cache entry that depends on the inputs;
    constraint_force is evaluated at every derivative evaluation.
    """

    def __init__(self, plant, params=REFERENCE_ROBOT, drift_rate=DEFAULT_DRIFT_RATE):
        super().__init__()
        params.validate()
        if not (np.isfinite(drift_rate) and drift_rate >= 0):
            raise ValueError(f"drift_rate must be non-negative, got {drift_rate}")
        n = plant.num_velocities()
        if n != NUM_POSITIONS or plant.num_positions() != NUM_POSITIONS:
            raise ValueError(f"the plant must have ζ ∈ R^{NUM_POSITIONS}, got "
                             f"{plant.num_positions()} positions")
        nu = plant.num_actuators()
        self._tree = TreeModel(plant)
        base = plant.GetJointByName(BASE_JOINT_NAME)
        if base.type_name() != "planar" or base.child_body().name() != PLATFORM_BODY:
            raise ValueError(f"joint {BASE_JOINT_NAME!r} must be planar and carry body "
                             f"{PLATFORM_BODY!r}")
        self._platform = base.velocity_start() + 2  # the revolute link of the planar joint
        self._B = plant.MakeActuationMatrix()
        self._damping = joint_damping(plant)
        self._effort_limit = np.array([plant.get_joint_actuator(i).effort_limit()
                                       for i in plant.GetJointActuatorIndices()])
        self._r, self._b = float(params.wheel_radius), float(params.half_track)
        self.drift_rate = float(drift_rate)

        self._state_port = self.DeclareVectorInputPort("plant_state", 2 * n)
        self._actuation_port = self.DeclareVectorInputPort("actuation", nu)
        outputs = (("constraint_force", n), ("multipliers", 3), ("constraint_residual", 3),
                   ("ground_wrench", 3))
        DeclareCachedOutputs(self, "constraint_values", self._calc_values,
                             {self.all_input_ports_ticket()},
                             [(name, size, name) for name, size in outputs],
                             model_value={name: np.zeros(size) for name, size in outputs})

    def _calc_values(self, context, abstract_value):
        x = self._state_port.Eval(context)
        u = self._actuation_port.Eval(context)
        values = abstract_value.get_mutable_value()
        ok = wheel_constraint_step(x, u, self._tree.links, self._tree.gravity, self._platform,
                                   self._B, self._damping, self._effort_limit, self._r, self._b,
                                   self.drift_rate, values["constraint_force"],
                                   values["multipliers"], values["constraint_residual"],
                                   values["ground_wrench"])
        if not ok:
            raise RuntimeError(f"WheelConstraints: the constrained mass matrix is singular at "
                               f"t = {context.get_time():.4f} s, state {x.tolist()}")
