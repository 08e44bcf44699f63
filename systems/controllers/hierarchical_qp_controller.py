"""The hierarchical QP controller as a discrete LeafSystem: at each control
step it sets its model's state, builds the levels and constraints of
systems.controllers.hierarchical_qp and holds the torques τ = M̄ q̈* + V̄ q̇ + Ḡ.

It reads only the model interface (MODEL_INTERFACE: a PlanarArmModel, a
MobileManipulatorModel or any model with those methods) and, on a robot
with support forces, an affine map `support_map.calc(state) → (N0 (n_c),
B_τ (n_c × n))`, N = N0 + B_τ τ (systems.objectives.support_force_map).
The reduced coordinates q whose limits are bounded are the plant positions
at the model's reduced_speed_indices (the joints whose speeds are q̇).
"""

import numpy as np
from pydrake.systems.framework import LeafSystem

from systems.controllers.hierarchical_qp import (INF, HierarchicalQp, acceleration_bounds,
                                                 end_effector_task, objective_task)
from systems.primitives.cached_outputs import DeclareVectorOutputParts

MODEL_INTERFACE = ("set_plant_state", "calc_task_kinematics", "calc_reduced_dynamics", "qdot",
                   "S_bar", "num_positions", "num_velocities", "num_reduced", "task_dim",
                   "reduced_speed_indices")


def _vector(name, value, size):
    v = np.asarray(value, dtype=float)
    v = np.full(size, float(v)) if v.ndim == 0 else v
    if v.shape != (size,) or np.any(np.isnan(v)):
        raise ValueError(f"HierarchicalQpController: argument '{name}' must be a scalar or "
                         f"{size} numbers, got {np.shape(value)}")
    return v


class HierarchicalQpController(LeafSystem):
    """Task-space inverse dynamics as a hierarchy of QPs (module doc and
    systems.controllers.hierarchical_qp).

    Args:
        model: the robot's model (MODEL_INTERFACE; the controller sets its state).
        num_objectives: n_s, objective levels (rows of objective_gradients).
        K_P, K_D: end-effector gains (1/s², 1/s), scalar or m entries, > 0.
        K_I: integral gain (1/s³, ours; 0: none) on ∫(x − x_d) dt, which advances
            only at steps with no torque at its limit and nothing relaxed.
        objective_gains: α_i (per objective, ≥ 0), the ascent speed per unit gradient.
        objective_rate: K_s (1/s) of the objective rows.
        damping_gain: K_q (1/s) of the damping level (0: no damping level).
        effort_limits: τ_max (n, N m; INF: none).
        speed_limits: v_max (n, rad/s or m/s); q_lower, q_upper (n; ±INF: none).
        position_horizon: T (s) of the position bound.
        support_map: None, or the affine support-force map; N_min (N) its bound.
        priorities, weights, regularization, lower_regularization: HierarchicalQp's.
        control_period: h (s).

    .. pydrake_system::

        name: HierarchicalQpController
        input_ports:
        - plant_state
        - references
        - objective_gradients
        output_ports:
        - actuation
        - step_values
        - qddot
        - qp_relaxation
        - task_error
        - predicted_support_forces
        - task_error_integral

    ``plant_state`` [q; v] (nx); ``references`` [x_d; ẋ_d; ẍ_d] (3m);
    ``objective_gradients`` ∂w_i/∂q stacked (n_s·n). ``actuation`` τ (n, N m);
    ``step_values`` the parts below stacked: ``qddot`` q̈* (n);
    ``qp_relaxation`` [constraint groups relaxed, first level skipped] (2);
    ``task_error`` x − x_d (m); ``predicted_support_forces`` N0 + B_N q̈* (n_c, N;
    only with a support map); ``task_error_integral`` ∫(x − x_d) dt (m, m s).
    """

    def __init__(self, model, num_objectives, *, K_P, K_D, objective_gains, objective_rate,
                 damping_gain, effort_limits, speed_limits, q_lower, q_upper,
                 position_horizon, support_map=None, N_min=0.0, priorities="strict",
                 weights=None, regularization=1e-8, control_period=0.001,
                 lower_regularization=None, K_I=0.0):
        super().__init__()
        missing = [name for name in MODEL_INTERFACE if not hasattr(model, name)]
        if missing:
            raise ValueError(f"HierarchicalQpController: argument 'model' "
                             f"({type(model).__name__}) has no {', '.join(missing)}")
        m, n, n_s = int(model.task_dim), int(model.num_reduced), int(num_objectives)
        self._model, self._m, self._n, self._n_s = model, m, n, n_s
        self._K_P, self._K_D = _vector("K_P", K_P, m), _vector("K_D", K_D, m)
        self._K_I = _vector("K_I", K_I, m)
        self._integrates = bool(np.any(self._K_I > 0.0))
        self._alpha = _vector("objective_gains", objective_gains, n_s)
        self._K_s, self._K_q = float(objective_rate), float(damping_gain)
        self._tau_max = _vector("effort_limits", effort_limits, n)
        self._v_max = _vector("speed_limits", speed_limits, n)
        self._q_lower = _vector("q_lower", q_lower, n)
        self._q_upper = _vector("q_upper", q_upper, n)
        self._horizon, self._h = float(position_horizon), float(control_period)
        self._map, self._N_min = support_map, float(N_min)
        nc = 0 if support_map is None else int(support_map.num_support)
        self._nc = nc
        self._qp = HierarchicalQp(n, m, n_s, nc, priorities, weights, regularization,
                                  damping=self._K_q > 0.0,
                                  lower_regularization=lower_regularization)
        self._positions = np.asarray(model.reduced_speed_indices, dtype=int)
        self._num_positions = int(model.num_positions)
        nx = self._num_positions + int(model.num_velocities)
        self._state_port = self.DeclareVectorInputPort("plant_state", nx)
        self._references_port = self.DeclareVectorInputPort("references", 3 * m)
        self._gradients_port = self.DeclareVectorInputPort("objective_gradients", n_s * n)
        self._tau = self.DeclareDiscreteState(n)
        self.DeclareStateOutputPort("actuation", self._tau)
        self._values = self.DeclareDiscreteState(n + 2 + m + nc)
        values = self.DeclareStateOutputPort("step_values", self._values)
        parts = [("qddot", 0, n), ("qp_relaxation", n, n + 2), ("task_error", n + 2, n + 2 + m)]
        if nc:
            parts.append(("predicted_support_forces", n + 2 + m, n + 2 + m + nc))
        DeclareVectorOutputParts(self, values, parts)
        self._integral = self.DeclareDiscreteState(m)
        self.DeclareStateOutputPort("task_error_integral", self._integral)
        self._N0, self._B_N = np.zeros(nc), np.zeros((nc, n))
        self.DeclareInitializationDiscreteUpdateEvent(self._initialize)
        self.DeclarePeriodicDiscreteUpdateEvent(self._h, 0.0, self._update)

    @property
    def qp(self):
        """The HierarchicalQp (its buffers hold the last step's problem)."""
        return self._qp

    def _initialize(self, context, discrete_state):
        self._step(context, discrete_state)  # the outputs at t = 0; ∫e stays 0

    def _update(self, context, discrete_state):
        self._step(context, discrete_state)
        if self._integrates:  # conditional integration: not while a torque is at its limit
            tau = discrete_state.get_value(self._tau)
            if np.all(np.abs(tau) < self._tau_max - 1e-6) and not np.any(self._qp.relaxation):
                discrete_state.get_mutable_value(self._integral)[:] += self._h * self._error

    def _step(self, context, discrete_state):
        state = self._state_port.Eval(context)
        tau = self.calc_step(state, self._references_port.Eval(context),
                             self._gradients_port.Eval(context),
                             context.get_discrete_state(self._integral).get_value())
        discrete_state.get_mutable_value(self._tau)[:] = tau
        values = discrete_state.get_mutable_value(self._values)
        n, m, qp = self._n, self._m, self._qp
        values[:n] = qp.qddot
        values[n:n + 2] = qp.relaxation
        values[n + 2:n + 2 + m] = self._error
        if self._nc:
            values[n + 2 + m:] = self._N0 + self._B_N @ qp.qddot

    def calc_step(self, state, references, gradients, integral=None):
        """τ (n, the QP's buffer) at a plant state, references, gradients and
        ∫(x − x_d) dt (m; None: 0)."""
        model, qp, n, m = self._model, self._qp, self._n, self._m
        model.set_plant_state(state)
        x, J, Jdot_qdot = model.calc_task_kinematics()
        M_bar, V_bar_qdot, G_bar = model.calc_reduced_dynamics()
        qdot = model.qdot
        b = V_bar_qdot + G_bar
        self._error = x - references[:m]
        end_effector_task(x, J, Jdot_qdot, qdot, references, self._K_P, self._K_D,
                          qp.r_tasks[:m])
        if integral is not None and self._integrates:
            qp.r_tasks[:m] -= self._K_I * integral
        qp.A_tasks[:m] = J
        for i in range(self._n_s):
            qp.r_tasks[m + i], qp.active[1 + i] = objective_task(
                gradients[i * n:(i + 1) * n], qdot, self._alpha[i], self._K_s,
                qp.A_tasks[m + i])
        if self._K_q > 0.0:
            np.multiply(-self._K_q, qdot, out=qp.r_tasks[m + self._n_s:])
        q = state[:self._num_positions][self._positions]
        acceleration_bounds(q, qdot, self._q_lower, self._q_upper, self._v_max, self._h,
                            self._horizon, qp.speed, qp.position)
        if self._nc:
            N0_tau, B_tau = self._map.calc(state)
            np.matmul(B_tau, M_bar, out=self._B_N)
            np.matmul(B_tau, b, out=self._N0)
            self._N0 += N0_tau
            qp.set_constraints(M_bar, b, self._tau_max, self._N0, self._B_N, self._N_min)
        else:
            qp.set_constraints(M_bar, b, self._tau_max)
        return qp.solve()


__all__ = ["HierarchicalQpController", "MODEL_INTERFACE", "INF"]
