"""The !HierarchicalQp controller config (systems.controllers.hierarchical_qp),
for the planar arm (kind planar_task_space) and the mobile manipulator (kind
mobile_control)."""

import dataclasses as dc
import typing

from diagrams.loading.scenario_io import (ScenarioError, require_choice, require_length,
                                          require_nonnegative, require_positive)
from systems.controllers.hierarchical_qp import PRIORITIES


@dc.dataclass
class HierarchicalQp:
    """Task-space inverse dynamics as a hierarchy of QPs (end effector, then
    one level per objective, then damping) under torque, speed and position
    limits and, on the mobile robot, N_i ≥ min_support_force."""

    name: typing.ClassVar[str] = "hierarchical_qp"  # of the controller system and the diagram
    # "strict" (one level per task, each keeping the optima above) or
    # "weighted" (all tasks on one level with the weights below, as TSID).
    priorities: str = "strict"
    # End-effector gains: diagonals of K_P (1/s²) and K_D (1/s), one entry per row.
    K_P: list[float] = dc.field(default_factory=lambda: [25.0] * 3)
    K_D: list[float] = dc.field(default_factory=lambda: [10.0] * 3)
    # Diagonal of our integral gain K_I (1/s³) on ∫(x − x_d) dt, one entry per
    # row, with conditional integration (not while a torque is at its limit);
    # [] (the default): none.
    K_I: list[float] = dc.field(default_factory=list)
    # α_i ≥ 0 per objective: the objective row asks ĝ q̇ → α_i ‖∂w_i/∂q‖
    # (rad/s per unit of gradient; [] = all 0: the rows only damp q̇ along ĝ).
    objective_gains: list[float] = dc.field(default_factory=list)
    # K_s (1/s) of the objective rows ĝ q̈ = K_s (α ‖g‖ − ĝ q̇).
    objective_rate: float = 5.0
    # K_q (1/s) of the last level q̈ = −K_q q̇ (0: no damping level).
    damping_gain: float = 2.0
    # Task weights (used within a level: all of them with "weighted").
    end_effector_weight: float = 1.0
    objective_weights: list[float] = dc.field(default_factory=list)  # [] = 1 each
    damping_weight: float = 0.01
    # ε of ε‖q̈‖² on the first level (a tie-break; ≥ 0).
    regularization: float = 1.0e-8
    # ε of the levels below it (ours: damped least squares on the null-space
    # projected tasks; with ε = 1e-8 the planar arm's torques chatter at their
    # limits near the algorithmic singularities of the objective rows, 19 N m
    # RMS step-to-step against 0.03 with 0.1; docs/methods/hierarchical_qp.md).
    lower_regularization: float = 0.1
    # |τ_i| limits (N m, one per reduced speed). [] on the mobile robot: its
    # MobileManipulatorParameters.effort_limits; required on the planar arm.
    effort_limits: list[float] = dc.field(default_factory=list)
    # T (s) of the position bound q + T q̇ + ½ T² q̈ within the joint ranges.
    position_horizon: float = 0.1
    # N_min (N): every wheel's normal force is kept at or above it (mobile robot).
    min_support_force: float = 20.0
    # No effect (the QP has no random element): present so that a sweep that
    # varies controller.seed on every base (seed000_repeated_payload) can
    # include this controller; its runs at different seeds are identical.
    seed: int = 0

    def validate(self, field, num_objectives, num_reduced=5, task_dim=3, needs_effort=False):
        """ScenarioError naming `field`.<name> (task_dim end-effector rows,
        num_reduced speeds; needs_effort: effort_limits must be given)."""
        require_choice(f"{field}.priorities", self.priorities, PRIORITIES)
        for name in ("K_P", "K_D"):
            require_length(f"{field}.{name}", getattr(self, name), task_dim)
            require_positive(f"{field}.{name}", getattr(self, name))
        if self.K_I:
            require_length(f"{field}.K_I", self.K_I, task_dim)
            require_nonnegative(f"{field}.K_I", self.K_I)
        for name in ("objective_gains", "objective_weights"):
            if getattr(self, name):
                require_length(f"{field}.{name}", getattr(self, name), num_objectives)
                require_nonnegative(f"{field}.{name}", getattr(self, name))
        require_positive(f"{field}.objective_rate", self.objective_rate)
        require_nonnegative(f"{field}.damping_gain", self.damping_gain)
        require_positive(f"{field}.end_effector_weight", self.end_effector_weight)
        require_nonnegative(f"{field}.damping_weight", self.damping_weight)
        require_nonnegative(f"{field}.regularization", self.regularization)
        require_nonnegative(f"{field}.lower_regularization", self.lower_regularization)
        if self.effort_limits or needs_effort:
            if not self.effort_limits:
                raise ScenarioError(f"field '{field}.effort_limits' must list {num_reduced} "
                                    f"torque limits (N m) on this robot, got none")
            require_length(f"{field}.effort_limits", self.effort_limits, num_reduced)
            require_positive(f"{field}.effort_limits", self.effort_limits)
        require_positive(f"{field}.position_horizon", self.position_horizon)
        require_nonnegative(f"{field}.min_support_force", self.min_support_force)
        require_nonnegative(f"{field}.seed", self.seed)

    def gains_of(self, num_objectives):
        """(α (n_s), weights (w_ee, w_objectives (n_s), w_damping)) with the defaults filled."""
        alpha = list(self.objective_gains) or [0.0] * num_objectives
        w = list(self.objective_weights) or [1.0] * num_objectives
        return alpha, (self.end_effector_weight, w, self.damping_weight)
