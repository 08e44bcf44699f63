"""Rolling without slip for the mobile manipulator, as constraint forces fed
to the plant (Drake's MultibodyPlant has no nonholonomic constraint).

With τ_all everything else that acts on the plant,

    τ_all = B sat(u) + τ_g(ζ) − C(ζ, ζ̇) ζ̇ − D ζ̇

(actuation through the plant's actuation matrix, clamped to the actuators'
effort limits as a continuous plant does; gravity; bias; joint damping; M, C ζ̇
and τ_g from the plant's tree in compiled code, `systems.models.rigid_body_tree`), the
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

import math

import numpy as np
from numba import njit
from pydrake.systems.framework import LeafSystem

from systems.plants.mobile_manipulator import (BASE_JOINT_NAME, NUM_POSITIONS, PHI, PLATFORM_BODY,
                                               REFERENCE_ROBOT)
from systems.models.nonholonomic_kinematics import constraint_bias, fill_constraint_matrix
from systems.models.rigid_body_tree import (TreeModel, joint_damping, link_wrench, tree_kinematics,
                                            tree_mass_matrix, tree_rnea)
from systems.primitives.small_linalg import cholesky_factor_into, cholesky_substitute_into

# Default drift-correction rate α (1/s): fast against the motion (≲ 10 rad/s),
# slow against the steps of the 1 kHz control loop (α h = 0.05 ≪ 1 for h = 1 ms).
DEFAULT_DRIFT_RATE = 50.0

# The outputs of `wheel_constraint_output`, by its `part` argument.
CONSTRAINT_FORCE, MULTIPLIERS, CONSTRAINT_RESIDUAL, GROUND_WRENCH = 0, 1, 2, 3
# Entries of the `constants` vector before the damping and effort limits.
_R, _B, _ALPHA, _PLATFORM, _NEG_GRAVITY, _NUM_SCALARS = 0, 1, 2, 3, 4, 7
# Flags at the start of the workspace: the key's x part valid, its u part
# valid, the wrench of that (x, u) computed, M and Ā M⁻¹ Āᵀ positive definite.
_X_VALID, _U_VALID, _WRENCH_VALID, _X_OK, _NUM_FLAGS = 0, 1, 2, 3, 4


def wheel_constraint_constants(r, b, drift_rate, platform, gravity, damping, effort_limit):
    """The `constants` vector of `wheel_constraint_output`: [r, b, α, platform
    link index, −g (3), D (n), effort limits (nu)]."""
    return np.concatenate([[r, b, drift_rate, platform], -np.asarray(gravity, dtype=float),
                           damping, effort_limit]).astype(float)


def wheel_constraint_workspace_size(n, nu):
    """Entries of the workspace of `wheel_constraint_output` for n velocities and nu actuators."""
    return _NUM_FLAGS + nu + 46 * n + n * n + 36


@njit(cache=True, inline="always")
def _workspace_views(work, n, nu):
    """The named parts of the workspace (views), then the end of the last."""
    k = _NUM_FLAGS
    key_x, k = work[k:k + 2 * n], k + 2 * n
    key_u, k = work[k:k + nu], k + nu
    R, k = work[k:k + 9 * n].reshape((n, 3, 3)), k + 9 * n
    inertia, k = work[k:k + 9 * n].reshape((n, 3, 3)), k + 9 * n
    o, k = work[k:k + 3 * n].reshape((n, 3)), k + 3 * n
    z, k = work[k:k + 3 * n].reshape((n, 3)), k + 3 * n
    cm, k = work[k:k + 3 * n].reshape((n, 3)), k + 3 * n
    link_force, k = work[k:k + 3 * n].reshape((n, 3)), k + 3 * n
    link_moment, k = work[k:k + 3 * n].reshape((n, 3)), k + 3 * n
    X, k = work[k:k + 4 * n].reshape((n, 4)), k + 4 * n  # M⁻¹ [Āᵀ, τ_all]
    h, k = work[k:k + n], k + n  # C ζ̇ − τ_g
    tau, k = work[k:k + n], k + n  # the wrench pass's τ (not read)
    L, k = work[k:k + n * n].reshape((n, n)), k + n * n  # Cholesky factor of M
    A, k = work[k:k + 3 * n].reshape((3, n)), k + 3 * n  # Ā
    LG, k = work[k:k + 9].reshape((3, 3)), k + 9  # Cholesky factor of Ā M⁻¹ Āᵀ
    G, k = work[k:k + 9].reshape((3, 3)), k + 9  # Ā M⁻¹ Āᵀ
    bias, k = work[k:k + 3], k + 3  # −α Ā v − Ȧ v
    residual, k = work[k:k + 3], k + 3  # Ā v
    lam, k = work[k:k + 3].reshape((3, 1)), k + 3
    force, k = work[k:k + n], k + n
    vdot, k = work[k:k + n], k + n
    wrench, k = work[k:k + 3], k + 3
    w6, k = work[k:k + 6], k + 6
    return (key_x, key_u, R, inertia, o, z, cm, link_force, link_moment, X, h, tau, L, A, LG,
            G, bias, residual, lam, force, vdot, wrench, w6, k)


@njit(cache=True, inline="always")
def _same(a, key):
    """a equals key bit for bit (a NaN never does; 0.0 and −0.0 differ)."""
    for i in range(a.shape[0]):
        if a[i] != key[i] or math.copysign(1.0, a[i]) != math.copysign(1.0, key[i]):
            return False
    return True


@njit(cache=True)
def wheel_constraint_output(x, u, links, B, constants, work, part, out):
    """One output of the wheel constraints at (x, u) into out: Āᵀλ (8),
    λ (3), the residual A ξ̇ (3) or the ground's out-of-plane wrench (3),
    for part = CONSTRAINT_FORCE, MULTIPLIERS, CONSTRAINT_RESIDUAL or
    GROUND_WRENCH (module doc).

    Args:
        x: plant state [ζ; ζ̇] (16).
        u: actuation (nu); clamped to ±effort_limit like the plant does.
        links: the plant's `rigid_body_tree.TreeModel` links.
        B: the actuation matrix (8, nu).
        constants: `wheel_constraint_constants` (r, b (m), α (1/s), the
            platform's link (the base joint's last), −g, the joint damping
            diagonal D, the effort limits).
        work: the caller's `wheel_constraint_workspace_size` scratch, zeroed
            once. It keeps the last (x, u) and what was computed from it: the
            terms of x alone (kinematics, M and its factor, C ζ̇ − τ_g, Ā,
            Ā M⁻¹ Āᵀ) are reused while x is the same, those of u (λ, Āᵀλ) while
            (x, u) is, and the wrench's Newton–Euler pass with the constrained
            accelerations v̇ runs only for GROUND_WRENCH; every value is the
            one a fresh evaluation computes.
    Returns:
        False when M or Ā M⁻¹ Āᵀ is not numerically positive definite (out
        is then zero), else True.
    """
    n = x.shape[0] // 2
    nu = u.shape[0]
    (key_x, key_u, R, inertia, o, z, cm, link_force, link_moment, X, h, tau, L, A, LG, G, bias,
     residual, lam, force, vdot, wrench, w6, _) = _workspace_views(work, n, nu)
    neg_gravity = constants[_NEG_GRAVITY:_NEG_GRAVITY + 3]
    damping = constants[_NUM_SCALARS:_NUM_SCALARS + n]
    v = x[n:]
    if work[_X_VALID] == 0.0 or not _same(x, key_x):
        work[_X_VALID] = work[_U_VALID] = work[_WRENCH_VALID] = 0.0
        key_x[:] = x
        tree_kinematics(x[:n], links, R, o, z, cm, inertia)
        vdot[:] = 0.0
        tree_rnea(links, o, z, cm, inertia, v, vdot, neg_gravity, h, link_force, link_moment)
        M = np.empty((n, n))
        tree_mass_matrix(links, o, z, cm, inertia, M)
        phi = x[PHI]
        A[:, :] = 0.0
        fill_constraint_matrix(phi, constants[_R], constants[_B], A)
        ok = cholesky_factor_into(M, L)
        if ok:
            cholesky_substitute_into(L, A.T, X[:, 0:3])  # M⁻¹ Āᵀ
            constraint_bias(phi, v, residual)  # Ȧ v, for now
            for k in range(3):
                s = 0.0
                for i in range(5):
                    s += A[k, i] * v[i]
                bias[k] = -constants[_ALPHA] * s - residual[k]
                residual[k] = s
                for c in range(3):
                    g = 0.0
                    for i in range(n):
                        g += A[k, i] * X[i, c]
                    G[k, c] = g
            ok = cholesky_factor_into(G, LG)
        work[_X_OK] = 1.0 if ok else 0.0
        work[_X_VALID] = 1.0
    if work[_X_OK] == 0.0:
        out[:] = 0.0
        return False
    if part == CONSTRAINT_RESIDUAL:
        out[:] = residual
        return True
    if work[_U_VALID] == 0.0 or not _same(u, key_u):
        work[_U_VALID] = work[_WRENCH_VALID] = 0.0
        key_u[:] = u
        effort_limit = constants[_NUM_SCALARS + n:_NUM_SCALARS + n + nu]
        for i in range(n):  # τ_all = B sat(u) + τ_g − C v − D v
            t = -h[i] - damping[i] * v[i]
            for j in range(nu):
                uj = min(max(u[j], -effort_limit[j]), effort_limit[j])
                t += B[i, j] * uj
            X[i, 3] = t
        cholesky_substitute_into(L, X[:, 3:4], X[:, 3:4])  # M⁻¹ τ_all, in place
        for k in range(3):  # −α Ā v − Ȧ v − Ā M⁻¹ τ_all
            ak = 0.0
            for i in range(n):
                ak += A[k, i] * X[i, 3]
            lam[k, 0] = bias[k] - ak
        cholesky_substitute_into(LG, lam, lam)  # λ, in place
        for i in range(n):
            force[i] = A[0, i] * lam[0, 0] + A[1, i] * lam[1, 0] + A[2, i] * lam[2, 0]
            vdot[i] = X[i, 3] + X[i, 0] * lam[0, 0] + X[i, 1] * lam[1, 0] + \
                X[i, 2] * lam[2, 0]
        work[_U_VALID] = 1.0
    if part == CONSTRAINT_FORCE:
        out[:] = force
    elif part == MULTIPLIERS:
        out[:] = lam[:, 0]
    else:
        if work[_WRENCH_VALID] == 0.0:
            tree_rnea(links, o, z, cm, inertia, v, vdot, neg_gravity, tau, link_force,
                      link_moment)
            link_wrench(R, link_force, link_moment, int(constants[_PLATFORM]), w6)
            wrench[0], wrench[1], wrench[2] = w6[2], w6[3], w6[4]
            work[_WRENCH_VALID] = 1.0
        out[:] = wrench
    return True


class WheelConstraints(LeafSystem):
    """Lateral no-slip and rolling constraints of the two driving wheels.

    Args:
        plant: the finalized continuous MultibodyPlant of the robot (the one
            being simulated; its tree, actuation matrix, damping and effort
            limits are read once).
        params: robot data (wheel_radius r, half_track b), see
            systems.plants.mobile_manipulator.MobileManipulatorParameters.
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

    Sizes are the plant's: n = nζ = nv, the planar base and the two wheels
    first (the reference robot: 8; the Panda on the platform, systems.plants
    .mobile_arm: 12). ``plant_state`` is [ζ; ζ̇] (16); ``actuation`` τ = [τ_L, τ_R, τ_1, τ_2, τ_3]
    (N m), the plant's actuation input. ``constraint_force`` is Āᵀλ (8, N or
    N m, for the plant's applied-generalized-force input), ``multipliers`` λ =
    [λ_lat, λ_L, λ_R] (N), ``constraint_residual`` A(ξ) ξ̇ (3, m/s),
    ``ground_wrench`` [F_z, M_x, M_y] (N, N m): the out-of-plane part of the
    planar base joint's reaction wrench on the robot at O_m, in P, with the
    constrained accelerations (what the ground contacts carry; the input of
    `systems.objectives.support_forces.SupportForces`; it equals the plant's reaction
    force at the base joint, see the tests).

    Each output is computed in place by `wheel_constraint_output`, which
    shares the work between outputs and evaluations at the same state
    (constraint_force is evaluated at every derivative evaluation, and at the
    start of a step at the state whose support forces were just computed with
    the previous step's actuation).
    """

    def __init__(self, plant, params=REFERENCE_ROBOT, drift_rate=DEFAULT_DRIFT_RATE):
        super().__init__()
        params.validate()
        if not (np.isfinite(drift_rate) and drift_rate >= 0):
            raise ValueError(f"drift_rate must be non-negative, got {drift_rate}")
        n = plant.num_velocities()
        if n != plant.num_positions() or n < NUM_POSITIONS - 3:
            raise ValueError(f"the plant must have ζ = ζ̇'s layout, the base and wheels first "
                             f"(≥ {NUM_POSITIONS - 3} entries), got "
                             f"{plant.num_positions()} positions and {n} velocities")
        nu = plant.num_actuators()
        tree = TreeModel(plant)
        base = plant.GetJointByName(BASE_JOINT_NAME)
        if base.type_name() != "planar" or base.child_body().name() != PLATFORM_BODY:
            raise ValueError(f"joint {BASE_JOINT_NAME!r} must be planar and carry body "
                             f"{PLATFORM_BODY!r}")
        platform = base.velocity_start() + 2  # the revolute link of the planar joint
        effort_limit = np.array([plant.get_joint_actuator(i).effort_limit()
                                 for i in plant.GetJointActuatorIndices()])
        self._drift_rate = float(drift_rate)
        self._links = tree.links
        self._B = plant.MakeActuationMatrix()
        self._constants = wheel_constraint_constants(
            float(params.wheel_radius), float(params.half_track), self._drift_rate, platform,
            tree.gravity, joint_damping(plant), effort_limit)
        self._work = np.zeros(wheel_constraint_workspace_size(n, nu))

        self._state_port = self.DeclareVectorInputPort("plant_state", 2 * n)
        self._actuation_port = self.DeclareVectorInputPort("actuation", nu)
        for name, size, part in (("constraint_force", n, CONSTRAINT_FORCE),
                                 ("multipliers", 3, MULTIPLIERS),
                                 ("constraint_residual", 3, CONSTRAINT_RESIDUAL),
                                 ("ground_wrench", 3, GROUND_WRENCH)):
            self.DeclareVectorOutputPort(name, size, self._output(part),
                                         {self.all_input_ports_ticket()})

    @property
    def drift_rate(self):
        """α (1/s)."""
        return self._drift_rate

    def _output(self, part):
        state_port, actuation_port = self._state_port, self._actuation_port
        links, B, constants, work = self._links, self._B, self._constants, self._work

        def calc(context, output):
            x = state_port.Eval(context)
            if not wheel_constraint_output(x, actuation_port.Eval(context), links, B,
                                           constants, work, part, output.get_mutable_value()):
                raise RuntimeError(f"WheelConstraints: the constrained mass matrix is singular "
                                   f"at t = {context.get_time():.4f} s, state {x.tolist()}")
        return calc
