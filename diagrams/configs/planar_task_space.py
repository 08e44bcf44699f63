"""Seed 000's task-space methods on the planar arm (kind `planar_task_space`): the
circle and the scenario (diagrams.builders.planar_task_space builds it)."""

import dataclasses as dc
import math
import typing

import numpy as np

from diagrams.configs.base import Scenario
from diagrams.configs.hierarchical_qp import HierarchicalQp
from diagrams.configs.mobile_control import (DlsGpm, Rannc, check_controller_objective,
                                             check_scenario_objectives)
from diagrams.configs.planar import PlanarArmConfig
from diagrams.loading.scenario_io import (ScenarioError, require_length, require_nonnegative,
                                          require_positive)
from systems.models.planar_arm_model import TASK_DIM, PlanarArmModel
from systems.objectives.objective_specs import JointLimitsSpec, ManipulabilitySpec, ObjectiveSpec
from systems.primitives.small_linalg import smallest_singular_value

# The objectives the fixed planar arm provides (no support forces: no tip_over;
# no critical points or obstacles: no obstacle_distance).
ARM_OBJECTIVES = ("manipulability", "joint_limits")


@dc.dataclass
class PlanarCircle:
    """The end effector's desired path x_d(t) = c + ρ [sin ωt, cos ωt]: the
    paper's circle (seed 001, Sec. V) by default."""

    # c (m), ρ (m), ω (rad/s).
    offset: list[float] = dc.field(default_factory=lambda: [0.2, 0.15])
    radius: float = 1.0
    rate: float = 0.25


def _four(value):
    return lambda: [value] * 4


@dc.dataclass
class PlanarTaskSpaceScenario(Scenario):
    """A task-space run of the planar arm with seed 000's methods, each field
    overridable (the common fields are diagrams.configs.base.Scenario's)."""

    kind: str = "planar_task_space"
    duration: float = 8.0
    # The arm's links (n sets the length of q0, v0, the limits and the gains).
    arm: PlanarArmConfig = dc.field(default_factory=PlanarArmConfig)
    # Initial joint angles (rad) and speeds (rad/s): seed 001's.
    q0: list[float] = dc.field(default_factory=lambda: [0.8727, 1.7, -1.6, 0.85])
    v0: list[float] = dc.field(default_factory=_four(0.0))
    path: PlanarCircle = dc.field(default_factory=PlanarCircle)
    # Joint ranges of the joint-limit objective (rad; ours, the arm has none).
    joint_lower: list[float] = dc.field(default_factory=_four(-2.5))
    joint_upper: list[float] = dc.field(default_factory=_four(2.5))
    # Joint-speed limits the fuzzy planner shares out (rad/s; ours).
    speed_limits: list[float] = dc.field(default_factory=_four(2.0))
    # !Rannc (EGPM + fuzzy planner + RANNC), !DlsGpm or !HierarchicalQp; gain
    # lists have n entries (Rannc: one per row of x_E = [x, y, s1, …]) or 2
    # (DlsGpm, HierarchicalQp K_D, K_P). HierarchicalQp also bounds the joints
    # to joint_lower..joint_upper and speed_limits.
    controller: typing.Union[Rannc, DlsGpm, HierarchicalQp] = dc.field(default_factory=lambda: Rannc(
        Lambda=[2.0] * 4, K_P=[25.0] * 4, K_I=[10.0] * 4, K=[10.0] * 4))
    # Secondary objectives, n − 2 of them, in EGPM priority order (ARM_OBJECTIVES).
    objectives: list[ObjectiveSpec] = dc.field(default_factory=lambda: [
        ManipulabilitySpec(w1_safe=0.2), JointLimitsSpec()])
    # σ_min of J (2×n) below which the main task is singular (m/rad; 0: no check).
    singularity_threshold: float = 0.01

    def validate(self):
        self.arm.validate()
        n = self.arm.num_links
        self.validate_run(n)
        for name in ("q0", "v0", "joint_lower", "joint_upper", "speed_limits"):
            require_length(name, getattr(self, name), n)
        require_positive("speed_limits", self.speed_limits)
        for k, (low, high) in enumerate(zip(self.joint_lower, self.joint_upper)):
            if not low < high:
                raise ScenarioError(f"field 'joint_upper[{k}]' must exceed joint_lower[{k}] = "
                                    f"{low:g}, got {high:g}")
        require_length("path.offset", self.path.offset, 2)
        require_positive("path.radius", self.path.radius)
        specs = check_scenario_objectives(self.objectives, n - TASK_DIM,
                                          f"null direction of {n} joints", ARM_OBJECTIVES,
                                          "the planar arm")
        extra = {}
        if isinstance(self.controller, DlsGpm):
            extra = {"task_dim": TASK_DIM}
        elif isinstance(self.controller, HierarchicalQp):
            extra = {"task_dim": TASK_DIM, "needs_effort": True}
        self.controller.validate("controller", len(specs), n, **extra)
        check_controller_objective(self.controller, specs)
        require_nonnegative("singularity_threshold", self.singularity_threshold)
        self._check_start()

    def _check_start(self):
        """Refuses a circle outside the arm's reach and a singular J at q0."""
        lengths = np.asarray(self.arm.lengths, dtype=float)
        reach = lengths.sum()
        far = math.hypot(*self.path.offset) + self.path.radius
        if far >= reach:
            raise ScenarioError(f"field 'path': the circle reaches {far:.3g} m from the base, "
                                f"beyond the arm's reach {reach:.3g} m (target out of reach)")
        _, J = PlanarArmModel(self.arm.parameters()).kinematics(np.asarray(self.q0, float))
        sigma = smallest_singular_value(J)
        if sigma < self.singularity_threshold:
            raise ScenarioError(f"field 'q0': the main task (tip position) is singular at the "
                                f"start: smallest singular value {sigma:.3g} < "
                                f"singularity_threshold {self.singularity_threshold:g}")
