"""The at-a-state queries shared by the robot models of the task-space
controllers (systems.models.mobile_manipulator_model.MobileManipulatorModel,
systems.models.planar_arm_model.PlanarArmModel): set the state, then evaluate.

A model provides plant, context (its own), set_state(ζ, q̇=None), which
sets the state and the reduced speeds _qdot (and clears the cached mass
matrix _M, for a model that uses this mixin's calc_mass_matrix), and the
calc_* methods at the state set (which may return its scratch buffers); the
queries at a given state here return arrays that stay valid after the next
call. `set_plant_state` and `calc_task_kinematics`
here are the plain compositions a model may replace by faster ones giving
the same numbers.
"""

import numpy as np

from systems.models.nonholonomic_kinematics import reduce_dynamics, reduced_velocity_product_into


class ModelQueries:
    """Mixin: the robot evaluated at a given ζ (positions) and q̇ (reduced speeds)."""

    def set_plant_state(self, state):
        """Sets the state from the plant state [ζ; ζ̇] (nq + nv): ζ and
        q̇ = ζ̇[reduced_speed_indices]."""
        nq = self.num_positions
        self.set_state(state[:nq], state[nq + self.reduced_speed_indices])

    @property
    def qdot(self):
        """q̇ (n) at the state set (the model's buffer: read, do not keep)."""
        return self._qdot

    def calc_task_kinematics(self):
        """(x, J, J̇ q̇) at the state set (the calc_* methods' values)."""
        return (self.calc_end_effector_position(), self.calc_reduced_jacobian(),
                self.calc_reduced_jacobian_bias())

    def calc_mass_matrix(self):
        """M(ζ) (nq×nq) of the plant at the state set, computed once per
        state (set_state clears it): read, do not modify."""
        if self._M is None:
            self._M = self.plant.CalcMassMatrix(self.context)
        return self._M

    def calc_gravity_generalized_forces(self):
        """τ_g(ζ) (nq) of the plant at the state set (N m; Ḡ = −S̄ᵀ τ_g)."""
        return self.plant.CalcGravityGeneralizedForces(self.context)

    def end_effector_position(self, zeta):
        """x (m, task_dim entries), a new array."""
        self.set_state(zeta)
        return self.calc_end_effector_position().copy()

    def reduced_jacobian(self, zeta):
        """J = J_ζ S̄ (task_dim × n), ẋ = J q̇, a new array."""
        self.set_state(zeta)
        return self.calc_reduced_jacobian().copy()

    def reduced_jacobian_bias(self, zeta, qdot):
        """J̇ q̇ (task_dim), m/s²."""
        self.set_state(zeta, qdot)
        return self.calc_reduced_jacobian_bias().copy()

    def reduced_dynamics(self, zeta, qdot):
        """(M̄ (n×n), V̄ q̇ (n), Ḡ (n)) at ζ and q̇: M̄ q̈ + V̄ q̇ + Ḡ = τ (N m)."""
        self.set_state(zeta, qdot)
        return self.calc_reduced_dynamics()

    def reduced_velocity_product(self, zeta, qdot, w):
        """V̄(ζ, q̇) w (n), a new array."""
        self.set_state(zeta, qdot)
        return self.calc_reduced_velocity_product(np.asarray(w, dtype=float)).copy()


class FixedBaseDynamics:
    """Mixin: the state and the reduced dynamics of a fixed-base arm (q̇ = v,
    S̄ = I) from its plant: a model with plant, context, num_positions,
    num_reduced, _q, _qdot, _damping (D, the joint friction diagonal), _S_bar
    (I), _zero (Ṡ̄ q̇ = 0) and _V_bar_w (n) buffers, calc_mass_matrix, and
    _forget_task(), which drops the task kinematics it keeps for the state."""

    def set_state(self, q, qdot=None):
        """Sets q (n) and q̇ (n, or 0) in the private context."""
        self._q[:] = q
        self._qdot[:] = 0.0 if qdot is None else qdot
        self.plant.SetPositions(self.context, self._q)
        self.plant.SetVelocities(self.context, self._qdot)
        self._forget_task()
        self._M = None

    def set_plant_state(self, state):
        """Sets q and q̇ from the plant state [q; q̇] (2n), with one plant call."""
        n = self.num_positions
        self._q[:] = state[:n]
        self._qdot[:] = state[n:]
        self.plant.SetPositionsAndVelocities(self.context, state)
        self._forget_task()
        self._M = None

    def calc_reduced_dynamics(self):
        """(M̄ = M, V̄ q̇ = C q̇ + D q̇, Ḡ = −τ_g): M̄ q̈ + V̄ q̇ + Ḡ = τ."""
        n = self.num_reduced
        M_bar, V_bar_qdot, G_bar = np.empty((n, n)), np.empty(n), np.empty(n)
        reduce_dynamics(self.calc_mass_matrix(), self.plant.CalcBiasTerm(self.context),
                        self.calc_gravity_generalized_forces(), self._damping, self._S_bar,
                        self._zero, self._qdot, M_bar, V_bar_qdot, G_bar)
        return M_bar, V_bar_qdot, G_bar

    def calc_reduced_velocity_product(self, w):
        """V̄(q, q̇) w (n; the model's buffer), the Christoffel C(q, q̇) w + D w by
        polarisation of the plant's bias at q̇ ± w (systems.models.nonholonomic_kinematics)."""
        plant, ctx = self.plant, self.context
        M = self.calc_mass_matrix()
        plant.SetVelocities(ctx, self._qdot + w)
        b_plus = plant.CalcBiasTerm(ctx)
        plant.SetVelocities(ctx, self._qdot - w)
        b_minus = plant.CalcBiasTerm(ctx)
        plant.SetVelocities(ctx, self._qdot)
        reduced_velocity_product_into(M, self._S_bar, self._zero, b_plus, b_minus,
                                      self._damping, np.asarray(w, dtype=float), self._V_bar_w)
        return self._V_bar_w

    def reduced_velocity_matrix(self, q):
        """S̄ = I (n×n), a new array."""
        return np.eye(self.num_reduced)


class PlatformQueries:
    """Mixin: the centre-of-mass queries of a robot on the platform at a
    given ζ, from a model's set_state(ζ) and its calc_centre_of_mass_* at
    the state set (MobileManipulatorModel, MobileArmModel)."""

    def centre_of_mass_in_platform(self, zeta):
        """The whole robot's centre of mass p_PoCm in P (3), m."""
        self.set_state(zeta)
        return self.calc_centre_of_mass_in_platform()

    def centre_of_mass_jacobian_in_platform(self, zeta):
        """∂p_PoCm/∂q (3×n), expressed in P."""
        self.set_state(zeta)
        return self.calc_centre_of_mass_jacobian_in_platform()

    def centre_of_mass_and_jacobian_in_platform(self, zeta):
        """(p_PoCm (3), ∂p_PoCm/∂q (3×n)) with one setting of the state."""
        self.set_state(zeta)
        return (self.calc_centre_of_mass_in_platform(),
                self.calc_centre_of_mass_jacobian_in_platform())
