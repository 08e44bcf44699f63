"""The wheel support forces as an affine map of the torques at a state, from
the same constrained dynamics the plant uses (systems.plants.wheel_constraints):

    N(τ) = C⁻¹ w(x, τ) = N0 + B_τ τ,   and with τ = M̄ q̈ + b:   N = (N0 + B_τ b) + B_τ M̄ q̈

w(x, τ) = [F_z, M_x, M_y] is WheelConstraints' ground wrench: the constrained
accelerations v̇ are affine in τ (λ and M⁻¹ τ_all are), and the Newton–Euler
pass that gives the wrench is affine in v̇, so w is affine in τ while no
torque is clamped (|τ_i| ≤ effort limit). N0 and B_τ come from n + 1
evaluations of `wheel_constraint_output` at τ = 0 and the unit torques
(the state's terms are computed once and reused by the others), in one compiled call.
"""

import numpy as np
from numba import njit

from systems.models.rigid_body_tree import TreeModel, joint_damping
from systems.objectives.support_forces import support_matrix
from systems.plants.mobile_manipulator import BASE_JOINT_NAME, REFERENCE_ROBOT
from systems.plants.wheel_constraints import (DEFAULT_DRIFT_RATE, GROUND_WRENCH,
                                              wheel_constraint_constants,
                                              wheel_constraint_output,
                                              wheel_constraint_workspace_size)


@njit(cache=True)
def support_force_map_into(x, links, B, constants, work, C_inv, u, wrench, N0, B_tau):
    """N0 (3) and B_τ (3, nu) at the plant state x (in place; u, wrench
    scratch of nu and 3 entries); False if the constrained mass matrix is singular."""
    nu = u.shape[0]
    u[:] = 0.0
    if not wheel_constraint_output(x, u, links, B, constants, work, GROUND_WRENCH, wrench):
        return False
    for i in range(3):
        N0[i] = C_inv[i, 0] * wrench[0] + C_inv[i, 1] * wrench[1] + C_inv[i, 2] * wrench[2]
    for j in range(nu):
        u[:] = 0.0
        u[j] = 1.0
        wheel_constraint_output(x, u, links, B, constants, work, GROUND_WRENCH, wrench)
        for i in range(3):
            B_tau[i, j] = (C_inv[i, 0] * wrench[0] + C_inv[i, 1] * wrench[1]
                           + C_inv[i, 2] * wrench[2]) - N0[i]
    return True


class SupportForceMap:
    """N = N0 + B_τ τ (N; τ in N m) of the mobile manipulator at a state.

    Args:
        plant: a finalized MultibodyPlant of the robot (the controller's
            model's, not necessarily the simulated one).
        params: its MobileManipulatorParameters (contacts, r, b).
        drift_rate: α (1/s) of the constraint drift correction, as the plant's
            WheelConstraints (it enters N through −α A ξ̇).
    """

    num_support = 3

    def __init__(self, plant, params=REFERENCE_ROBOT, drift_rate=DEFAULT_DRIFT_RATE):
        tree = TreeModel(plant)
        platform = plant.GetJointByName(BASE_JOINT_NAME).velocity_start() + 2
        # A unit torque must not be clamped: the effort limits here are those of
        # the map's evaluations only (the QP keeps |τ| within the real ones).
        nu = plant.num_actuators()
        self._links, self._B = tree.links, plant.MakeActuationMatrix()
        self._constants = wheel_constraint_constants(
            float(params.wheel_radius), float(params.half_track), float(drift_rate), platform,
            tree.gravity, joint_damping(plant), np.full(nu, np.inf))
        self._work = np.zeros(wheel_constraint_workspace_size(plant.num_velocities(), nu))
        self._C_inv = np.linalg.inv(support_matrix(params.contact_points))
        self._u, self._wrench = np.zeros(nu), np.zeros(3)
        self.N0, self.B_tau = np.zeros(3), np.zeros((3, nu))

    def calc(self, state):
        """(N0 (3), B_τ (3×nu)) at the plant state [ζ; ζ̇] (the map's buffers)."""
        if not support_force_map_into(np.ascontiguousarray(state, dtype=float), self._links,
                                      self._B, self._constants, self._work, self._C_inv,
                                      self._u, self._wrench, self.N0, self.B_tau):
            raise RuntimeError("SupportForceMap: the constrained mass matrix is singular")
        return self.N0, self.B_tau
