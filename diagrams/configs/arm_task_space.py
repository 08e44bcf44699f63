"""Seed 000's and seed 001's task-space methods on a fixed-base arm from a URDF
(kind `arm_task_space`): the robot, the path and the scenario
(diagrams.builders.arm_task_space builds it).

The main task is the end effector's position (3 rows); the joint ranges,
speed limits and effort limits are the URDF's. The path is EndEffectorPath
with no forward speed, a Lissajous figure in the world's y–z plane about
`path.start` (default: the end effector at q0).
"""

import dataclasses as dc
import functools
import math
import typing

import numpy as np

from diagrams.configs.base import Scenario
from diagrams.configs.hierarchical_qp import HierarchicalQp
from diagrams.configs.mobile_control import (DlsGpm, Rannc, check_controller_objective,
                                             check_scenario_objectives)
from diagrams.configs.multipriority import MultiPriority
from diagrams.configs.urdf_arm import UrdfArmConfig
from diagrams.loading.scenario_io import ScenarioError, require_length, require_nonnegative
from systems.models.urdf_arm_model import TASK_DIM, UrdfArmModel
from systems.objectives.objective_specs import JointLimitsSpec, ManipulabilitySpec, ObjectiveSpec
from systems.plants.urdf_arm import KNOWN_ROBOTS
from systems.primitives.small_linalg import smallest_singular_value
from systems.trajectories.end_effector_trajectory import EndEffectorPath

# The objectives a fixed arm provides (no support forces: no tip_over).
ARM_OBJECTIVES = ("manipulability", "joint_limits", "obstacle_distance", "joint_angle")


def _arm_path():
    return EndEffectorPath(start=[], speed=0.0, amplitude_y=0.15, rate_y=math.pi / 2,
                           amplitude_z=0.10, rate_z=math.pi)


@dc.dataclass
class ArmTaskSpaceScenario(Scenario):
    """A task-space run of a URDF arm, each field overridable (the common
    fields are diagrams.configs.base.Scenario's)."""

    kind: str = "arm_task_space"
    duration: float = 8.0
    # The arm: a URDF by path or a robot of example-robot-data by name.
    robot: UrdfArmConfig = dc.field(default_factory=UrdfArmConfig)
    # Initial joint positions (rad or m) and speeds; [] = the named robot's
    # ready pose (systems.plants.urdf_arm.KNOWN_ROBOTS) and rest.
    q0: list[float] = dc.field(default_factory=list)
    v0: list[float] = dc.field(default_factory=list)
    # p_d(t) = start + [0, A_y sin ω_y t, A_z sin ω_z t] (start [] = x(q0)).
    path: EndEffectorPath = dc.field(default_factory=_arm_path)
    # !Rannc, !DlsGpm, !MultiPriority or !HierarchicalQp (its limits the
    # URDF's where it gives none).
    controller: typing.Union[Rannc, DlsGpm, MultiPriority, HierarchicalQp] = dc.field(
        default_factory=lambda: Rannc(Lambda=[2.0] * 7, K_P=[25.0] * 7, K_I=[10.0] * 7,
                                      K=[10.0] * 7))
    # Secondary objectives in priority order (ARM_OBJECTIVES).
    objectives: list[ObjectiveSpec] = dc.field(default_factory=lambda: [
        ManipulabilitySpec(w1_safe=0.05), JointLimitsSpec()])
    # Point obstacles (x, y, z in the world, m) of the obstacle-distance objective,
    # from the critical points (the controlled joints' child-link origins and E).
    obstacles: list[list[float]] = dc.field(default_factory=list)
    # EGPM's null directions per objective (one entry per objective, summing
    # to n − 3; [] = one each).
    null_directions: list[int] = dc.field(default_factory=list)
    # σ_min of J (3×n) below which the main task is singular (0: no check).
    singularity_threshold: float = 0.01

    def arm(self):
        """(plant, UrdfArm) of the robot block (built once per scenario object)."""
        return _arm_of(self.robot.urdf, self.robot.end_effector, tuple(self.robot.joints),
                       tuple(sorted(self.robot.locked.items())))

    def initial_positions(self):
        """q0 (n), the ready pose if the field is empty."""
        if self.q0:
            return np.asarray(self.q0, dtype=float)
        known = KNOWN_ROBOTS.get(self.robot.urdf)
        n = self.arm()[0].num_positions()
        if known is not None and not self.robot.joints and len(known.ready) == n:
            return np.asarray(known.ready, dtype=float)
        return np.zeros(n)

    def initial_speeds(self):
        return np.asarray(self.v0, float) if self.v0 else np.zeros(len(self.initial_positions()))

    def path_start(self):
        """p_0 (3): path.start, or the end effector at q0."""
        if self.path.start:
            return np.asarray(self.path.start, dtype=float)
        plant, arm = self.arm()
        return UrdfArmModel(plant, arm.end_effector).kinematics(self.initial_positions())[0]

    def null_blocks(self):
        """m_si of each objective (sizes of EGPM's null blocks)."""
        return list(self.null_directions) or [1] * len(self.objectives)

    def validate(self):
        plant, arm = self.arm()
        n = plant.num_positions()
        self.validate_run(n)
        if n <= TASK_DIM:
            raise ScenarioError(f"field 'robot.joints': {n} controlled joints leave no "
                                f"redundancy for a {TASK_DIM}-row position task")
        if self.q0:
            require_length("q0", self.q0, n)
        if self.v0:
            require_length("v0", self.v0, n)
        q0 = self.initial_positions()
        low, high = plant.GetPositionLowerLimits(), plant.GetPositionUpperLimits()
        for k, name in enumerate(arm.joints):
            if not low[k] <= q0[k] <= high[k]:
                raise ScenarioError(f"field 'q0[{k}]': {q0[k]:g} is outside {name}'s range "
                                    f"[{low[k]:g}, {high[k]:g}] (the URDF's limits)")
        if self.path.start:
            require_length("path.start", self.path.start, 3)
        if self.path.speed != 0.0:
            raise ScenarioError(f"field 'path.speed' must be 0 on a fixed base, got "
                                f"{self.path.speed:g}")
        blocks = self.null_blocks()
        if self.null_directions:
            require_length("null_directions", self.null_directions, len(self.objectives))
            if min(blocks) < 1 or sum(blocks) != n - TASK_DIM:
                raise ScenarioError(f"field 'null_directions' must be positive and sum to "
                                    f"n − 3 = {n - TASK_DIM}, got {self.null_directions}")
        count = len(self.objectives) if isinstance(
            self.controller, (DlsGpm, MultiPriority, HierarchicalQp)) or self.null_directions \
            else n - TASK_DIM
        specs = check_scenario_objectives(self.objectives, count,
                                          "null direction (or set null_directions)",
                                          ARM_OBJECTIVES, f"a fixed arm ({self.robot.urdf})")
        self._check_urdf_limits(plant, arm, specs)
        for k, point in enumerate(self.obstacles):
            require_length(f"obstacles[{k}]", point, 3)
        if any(spec.name == "obstacle_distance" for spec in specs) and not self.obstacles:
            raise ScenarioError("field 'obstacles' must list at least one point (x, y, z) for "
                                "!ObstacleDistanceSpec")
        g = self.controller
        for k, spec in enumerate(specs):
            if spec.name == "joint_angle" and not isinstance(g, MultiPriority):
                raise ScenarioError(f"field 'objectives[{k}]': !JointAngleSpec is a task with a "
                                    f"target, a row of !MultiPriority only (the other "
                                    f"controllers raise their objectives)")
            if spec.name == "joint_angle" and spec.joint > n:
                raise ScenarioError(f"field 'objectives[{k}].joint' must be one of the {n} "
                                    f"controlled joints (1..{n}), got {spec.joint}")
        if isinstance(g, MultiPriority):
            g.validate("controller", len(specs), num_reduced=n)
            g.check_rows("controller", [spec.name for spec in specs])
        elif isinstance(g, (DlsGpm, HierarchicalQp)):
            g.validate("controller", len(specs), n, task_dim=TASK_DIM)
        else:
            g.validate("controller", len(specs), n)
        check_controller_objective(g, specs)
        require_nonnegative("singularity_threshold", self.singularity_threshold)
        _, J = UrdfArmModel(plant, arm.end_effector).kinematics(q0)
        sigma = smallest_singular_value(J)
        if sigma < self.singularity_threshold:
            raise ScenarioError(f"field 'q0': the main task (end-effector position) is "
                                f"singular at the start: smallest singular value {sigma:.3g} "
                                f"< singularity_threshold {self.singularity_threshold:g}")


    def _check_urdf_limits(self, plant, arm, specs):
        """The limits the methods read from the URDF are there: joint ranges
        for the joint-limit objective, speed limits for the fuzzy planner."""
        ranges = np.isfinite(plant.GetPositionLowerLimits()) & np.isfinite(
            plant.GetPositionUpperLimits())
        for k, spec in enumerate(specs):
            if spec.name == "joint_limits" and not ranges.all():
                joint = arm.joints[int(np.flatnonzero(~ranges)[0])]
                raise ScenarioError(f"field 'objectives[{k}]': !JointLimitsSpec needs every "
                                    f"controlled joint's range, and {joint!r} has none in "
                                    f"the URDF (<limit lower upper>)")
        speeds = np.isfinite(plant.GetVelocityUpperLimits())
        if isinstance(self.controller, Rannc) and not speeds.all():
            joint = arm.joints[int(np.flatnonzero(~speeds)[0])]
            raise ScenarioError(f"field 'robot.urdf': the fuzzy planner (!Rannc) shares out the "
                                f"joints' speed limits, and {joint!r} has none in the URDF "
                                f"(<limit velocity>)")


@functools.lru_cache(maxsize=16)
def _arm_of(urdf, end_effector, joints, locked):
    """(plant, UrdfArm) of a robot block's values, built once: the URDF is
    parsed once per robot for the checks and the controllers' model."""
    return UrdfArmConfig(urdf, end_effector, list(joints), dict(locked)).make_plant()
