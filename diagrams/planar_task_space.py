"""Seed 000's task-space methods on seed 001's planar arm, as a Drake diagram:
EGPM + fuzzy planner + RANNC, or the DLS-GPM baseline, on the paper's circle.

    TaskTrajectories ─► EgpmResolver ◄─ FuzzySelfMotionPlanner ◄─ SecondaryObjectives
                            │ x_E … J_E                                  ▲ plant state
                            ▼                                            │
                    AdaptiveNeuralController ──────────────► MultibodyPlant (planar arm)
                    (or DlsGpmController, fed by TaskTrajectories and SecondaryObjectives)

The same systems as diagrams.mobile_control, given the arm through
systems.planar_arm_model.PlanarArmModel (x = tip position, 2 rows; q̇ = v,
S̄ = I) and the port sizes n (joints) and m = 2. With n joints EGPM has n − 2
null directions, one per secondary objective: on the paper's 4 links,
manipulability and joint limits. The arm has no wheels and no support
forces: the tip-over objective, the support-force system and the lift-off
check are not built (tip_over is refused at load, in one line); the
objectives' support_forces input is left unconnected (no objective reads it).
"""

import dataclasses as dc
import math
import typing

import numpy as np
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput, MatrixGain

from diagrams.metrics import StepLogs
from diagrams.mobile_control import DlsGpm, Rannc
from diagrams.monitors import LoopMarginCheck, MakeSingularityCheck
from diagrams.planar import PlanarArmConfig, AddPlanarPlant
from diagrams.scenario_base import Scenario
from diagrams.scenario_io import (ScenarioError, require_length, require_nonnegative,
                                  require_positive)
from diagrams.simulate import BuiltDiagram
from diagrams.uncertainty import AppliedActuation, MeasuredState
from systems.adaptive_neural_controller import (AdaptiveNeuralController, NetworkInputs,
                                                effective_gains)
from systems.dls_gpm_controller import DlsGpmController
from systems.egpm_resolver import EgpmResolver
from systems.fuzzy_self_motion_planner import FuzzySelfMotionPlanner
from systems.planar_arm_model import TASK_DIM, PlanarArmModel
from systems.secondary_objectives import (OBJECTIVE_SPECS, JointLimitsSpec, ManipulabilitySpec,
                                          ObjectiveModel, ObjectiveSpec, SecondaryObjectives,
                                          build_objectives, check_objective_specs)
from systems.small_linalg import smallest_singular_value
from systems.task_space_error import TaskSpaceError
from systems.task_trajectories import TaskReferences, TaskTrajectories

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
    overridable (the common fields are diagrams.scenario_base.Scenario's)."""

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
    # !Rannc (EGPM + fuzzy planner + RANNC) or !DlsGpm; gain lists have n
    # entries (Rannc: one per row of x_E = [x, y, s1, …]) or 2 (DlsGpm K_D, K_P).
    controller: typing.Union[Rannc, DlsGpm] = dc.field(default_factory=lambda: Rannc(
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
        if len(self.objectives) != n - TASK_DIM:
            raise ScenarioError(f"field 'objectives' must list {n - TASK_DIM} objectives (one "
                                f"per null direction of {n} joints), got {len(self.objectives)}")
        try:
            specs = check_objective_specs(self.objectives)
        except ValueError as e:
            raise ScenarioError(f"field 'objectives': {e}") from None
        for k, spec in enumerate(specs):
            if spec.name not in ARM_OBJECTIVES:
                raise ScenarioError(
                    f"field 'objectives[{k}]': !{type(spec).__name__} is not available on the "
                    f"planar arm (one of " + ", ".join(
                        f"!{OBJECTIVE_SPECS[name].__name__}" for name in ARM_OBJECTIVES) + ")")
            for parameter in dc.fields(spec):
                require_positive(f"objectives[{k}].{parameter.name}",
                                 getattr(spec, parameter.name))
        if len({spec.name for spec in specs}) != len(specs):
            raise ScenarioError("field 'objectives' names an objective twice")
        dls = isinstance(self.controller, DlsGpm)
        self.controller.validate("controller", len(specs), n, **({"task_dim": TASK_DIM}
                                                                   if dls else {}))
        if dls and self.controller.objective not in [spec.name for spec in specs]:
            raise ScenarioError(f"field 'controller.objective': {self.controller.objective!r} "
                                f"is not one of the objectives")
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


def objective_model(scenario, model):
    """The arm's callables for the secondary objectives (no tip-over hook:
    building tip_over fails in one line)."""
    n = model.num_reduced
    return ObjectiveModel(
        num_reduced=n, kinematics=model.kinematics,
        jacobian_derivatives=model.jacobian_derivatives,
        joint_position_indices=list(range(n)), joint_reduced_indices=list(range(n)),
        joint_lower=list(scenario.joint_lower), joint_upper=list(scenario.joint_upper))


def BuildPlanarTaskSpaceDiagram(scenario, meshcat=None):
    """Wires the scenario's controller (module doc) to the planar arm, with
    the task error, objectives and controller outputs logged.

    Args:
        scenario: a validated PlanarTaskSpaceScenario.
        meshcat: not supported here (None).
    Returns:
        a diagrams.simulate.BuiltDiagram.
    """
    if meshcat is not None:
        raise ScenarioError("kind 'planar_task_space': --meshcat is not supported yet")
    builder = DiagramBuilder()
    plant, _ = AddPlanarPlant(builder, scenario)
    n = plant.num_velocities()
    speeds = list(range(n))
    arm = scenario.arm.parameters()
    model = PlanarArmModel(arm)  # the controllers' model: the nominal arm
    h = scenario.control_period
    measured = MeasuredState(builder, plant, scenario.model_error, h, scenario.duration)
    c = scenario.path
    trajectory = builder.AddNamedSystem("task_trajectories", TaskTrajectories(
        TaskReferences([TASK_DIM], [c.offset], [c.radius], [c.rate])))
    try:
        objective_set = build_objectives(scenario.objectives, objective_model(scenario, model))
    except ValueError as e:
        raise ScenarioError(f"field 'objectives': {e}") from None
    objectives = builder.AddNamedSystem("secondary_objectives",
                                        SecondaryObjectives(objective_set, n, n))
    builder.Connect(measured, objectives.GetInputPort("plant_state"))
    errors = builder.AddNamedSystem("task_space_error", TaskSpaceError(
        model.kinematics, n, n, speeds, task_dim=TASK_DIM))
    builder.Connect(plant.get_state_output_port(), errors.GetInputPort("plant_state"))
    for name in ("x_d", "xdot_d"):
        builder.Connect(trajectory.GetOutputPort(name), errors.GetInputPort(name))

    g = scenario.controller
    checks = []
    if isinstance(g, Rannc):
        select = builder.AddNamedSystem("joint_speeds", MatrixGain(
            np.hstack([np.zeros((n, n)), np.eye(n)])))
        builder.Connect(measured, select.get_input_port())
        limits = g.self_motion_speed_scale * np.asarray(scenario.speed_limits, float)
        planner = builder.AddNamedSystem("fuzzy_self_motion_planner", FuzzySelfMotionPlanner(
            g.planner_weights, -limits, limits, distribution=g.planner_distribution))
        for name in ("safety_margins", "objective_gradients"):
            builder.Connect(objectives.GetOutputPort(name), planner.GetInputPort(name))
        builder.Connect(select.get_output_port(), planner.GetInputPort("joint_speeds"))
        resolver = builder.AddNamedSystem("egpm_resolver", EgpmResolver(
            model.kinematics, [1] * len(objective_set), n, n, speeds, h,
            g.null_space_continuity, xddot_sd_filter_time_constant=g.xddot_sd_filter_time_constant))
        builder.Connect(measured, resolver.GetInputPort("plant_state"))
        for name in ("x_d", "xdot_d", "xddot_d"):
            builder.Connect(trajectory.GetOutputPort(name), resolver.GetInputPort(name))
        builder.Connect(planner.GetOutputPort("self_motion_velocities"),
                        resolver.GetInputPort("self_motion_velocities"))
        builder.Connect(objectives.GetOutputPort("objective_gradients"),
                        resolver.GetInputPort("objective_gradients"))
        # Normalised: the joint angles as they are, q̇ over the speed limits.
        inputs = None if g.inputs == "paper" else NetworkInputs.normalised(
            n, speeds, [], speeds, scenario.speed_limits, g.velocity_scale, g.acceleration_scale)
        controller = builder.AddNamedSystem("rannc", AdaptiveNeuralController(
            n, speeds, g.num_hidden, g.Lambda, g.K_P, g.K_I, g.K, g.gamma, g.weight_scale,
            g.seed, h, boundary_layer=g.boundary_layer, adapt=g.adapt, inputs=inputs))
        builder.Connect(measured, controller.GetInputPort("plant_state"))
        for name in ("x_E", "xdot_E", "x_Ed", "xdot_Ed", "xddot_Ed", "J_E"):
            builder.Connect(resolver.GetOutputPort(name), controller.GetInputPort(name))
        rows = ["x", "y"] + [f"s{i + 1}" for i in range(n - TASK_DIM)]
        checks.append(LoopMarginCheck(
            PlanarArmModel(arm, plant), resolver, plant, speeds, rows,
            effective_gains(g.K_P, g.K, g.boundary_layer), h, g.loop_margin_check_period))
        logged = {"x_E": resolver.GetOutputPort("x_E"), "x_Ed": resolver.GetOutputPort("x_Ed"),
                  "self_motion_velocities": planner.GetOutputPort("self_motion_velocities"),
                  "network_output": controller.GetOutputPort("network_output"),
                  "filtered_error": controller.GetOutputPort("filtered_error")}
    else:
        controller = builder.AddNamedSystem("dls_gpm", DlsGpmController(
            model, alpha=g.alpha, K_D=g.K_D, K_P=g.K_P, delta=g.delta,
            lambda_max=g.lambda_max, K_N=g.K_N, control_period=h))
        builder.Connect(objectives.GetOutputPort(f"{g.objective}_gradient"),
                        controller.GetInputPort("objective_gradient"))
        builder.Connect(measured, controller.GetInputPort("plant_state"))
        for name in ("x_d", "xdot_d", "xddot_d"):
            builder.Connect(trajectory.GetOutputPort(name), controller.GetInputPort(name))
        logged = {name: controller.GetOutputPort(name) for name in (
            "qdot_dls", "damping_factor", "sigma_min", "null_space_velocity_error")}
    actuation = controller.GetOutputPort("actuation")
    builder.Connect(AppliedActuation(builder, actuation, scenario.model_error, h),
                    plant.get_actuation_input_port())

    logged = {"state": plant.get_state_output_port(), "tau": actuation,
              "task_error": errors.GetOutputPort("position_error"),
              "task_velocity_error": errors.GetOutputPort("velocity_error"),
              "end_effector": errors.GetOutputPort("end_effector_position"),
              "x_d": trajectory.GetOutputPort("x_d"),
              "objectives": objectives.GetOutputPort("objectives"),
              "safety_margins": objectives.GetOutputPort("safety_margins"), **logged}
    loggers = {}
    for name, port in logged.items():
        loggers[name] = LogVectorOutput(port, builder, scenario.log_period)
        loggers[name].set_name(f"log_{name}")
    step_loggers = StepLogs(builder, {
        "position_error": errors.GetOutputPort("position_error"), "tau": actuation,
        "objectives": objectives.GetOutputPort("objectives")}, h)
    diagram = builder.Build()
    diagram.set_name(f"planar_{g.name}")
    if scenario.singularity_threshold > 0.0:
        checks.append(MakeSingularityCheck(plant, lambda q: model.kinematics(q)[1],
                                           scenario.singularity_threshold,
                                           "end-effector position", scenario.log_period))
    info = {"link_lengths": list(scenario.arm.lengths),
            "objective_names": list(objective_set.names),
            "task_error_meaning": "end-effector position error x - x_d (m)"}
    return BuiltDiagram(diagram, plant, loggers, np.concatenate([scenario.q0, scenario.v0]),
                        info, checks, {"controller": controller, "objectives": objectives,
                                       **({"resolver": resolver} if isinstance(g, Rannc)
                                          else {})},
                        step_loggers=step_loggers)
