"""Planar 4-DOF arm under multi-priority control (seed 001), as a Drake diagram.

    TaskTrajectories ──► MultiPriorityResolver ──► MultiPriorityController ──► MultibodyPlant
                              ▲ plant state               ▲ plant state             │
                              └───────────────────────────┴─────────────────────────┘
"""

import dataclasses as dc
import math

import numpy as np
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph, MultibodyPlant
from pydrake.systems.analysis import SimulatorConfig
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput

from diagrams.metrics import StepLogs
from diagrams.roles import PLANAR_ROLES, check_role, present_outputs
from diagrams.scenario_io import (ScenarioError, require_choice, require_length,
                                  require_nonnegative, require_positive, require_run_fields)
from diagrams.monitors import MakeSingularityCheck
from diagrams.simulate import BuiltDiagram
from diagrams.uncertainty import AppliedActuation, MeasuredState, ModelErrorConfig
from diagrams.visualization import DESIRED_COLOR, PathTrail, add_meshcat, draw_path
from systems.multipriority_controller import CONTROLLER_MODES, MultiPriorityController
from systems.multipriority_resolver import (RESOLVER_METHODS, MultiPriorityResolver,
                                            task_singular_values)
from systems.planar_arm import (LINK_NAMES, PAPER_ARM, AddPlanarArm, PlanarRegressor, PlanarTaskKinematics,
                                end_effector_position, lumped_parameters, parameter_names)
from systems.task_trajectories import TaskReferences, TaskTrajectories

PAPER_GAMMA = [0.1, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.1, 0.2, 0.2, 0.1, 0.2, 0.2, 0.1, 30, 30, 20, 10]


@dc.dataclass
class PlanarTask:
    """One task of the priority list, with its desired motion."""

    # end_effector_position (2-D), link_angle (absolute angle of link `index`)
    # or joint_angle (angle of joint `index`); index is 1-based.
    kind: str = "end_effector_position"
    index: int = 0
    # Λ_i, diagonal of the task's feedback gain (1/s), one entry per task row.
    gain: list[float] = dc.field(default_factory=lambda: [5.0, 5.0])
    # λ_i of the damped pseudo-inverse J̃ᵀ(J̃J̃ᵀ + λ²I)⁻¹ (0: exact pseudo-inverse).
    damping: float = 0.0
    # Time from which λ_i applies (s).
    damping_start_time: float = 0.0
    # Desired motion: a circle c + ρ[sin ωt, cos ωt] for a position task, a ramp
    # c + ωt for an angle task. c (m or rad), one entry per task row:
    reference_offset: list[float] = dc.field(default_factory=lambda: [0.2, 0.15])
    # ρ (m), circles only; 0 holds the point c (with ω = 0).
    reference_radius: float = 0.0
    # ω (rad/s).
    reference_rate: float = 0.0

    @property
    def dim(self):
        return 2 if self.kind == "end_effector_position" else 1

    @property
    def label(self):
        """The task as written, e.g. "joint_angle 1"."""
        return self.kind if self.dim == 2 else f"{self.kind} {self.index}"

    def constant_row(self, n):
        """The constant Jacobian row of an angle task (n entries), None for a
        position task: two tasks with the same row are the same task."""
        if self.dim == 2:
            return None
        row = np.zeros(n)
        if self.kind == "link_angle":
            row[:self.index] = 1.0
        else:
            row[self.index - 1] = 1.0
        return tuple(row)


@dc.dataclass
class PlanarScenario:
    """A planar-arm run: the paper's Sec. V set-up, each field overridable."""

    # Scenario family; selects this schema.
    kind: str = "planar"
    # One line for the report.
    description: str = ""
    # Simulated time (s).
    duration: float = 8.0
    # Control period h (s): the resolver and controller are sampled at 1/h.
    control_period: float = 0.001
    # Period of the signal loggers (s).
    log_period: float = 0.01
    # Initial joint angles (rad) and speeds (rad/s).
    q0: list[float] = dc.field(default_factory=lambda: [0.8727, 1.7, -1.6, 0.85])
    v0: list[float] = dc.field(default_factory=lambda: [0.0, 0.0, 0.0, 0.0])
    # Tasks, highest priority first; the first is the main task x_1.
    tasks: list[PlanarTask] = dc.field(default_factory=list)
    # Resolver: "recursive" (Siciliano–Slotine, Eq. 10) or "chiaverini" (Eq. 14).
    resolver: str = "recursive"
    # Controller: "nonlinear" (Theorem 1, â fixed) or "adaptive" (Theorem 2).
    controller: str = "adaptive"
    # â(0) = initial_estimate_scale · a (1: exact model, paper's uncertain runs 0.5).
    initial_estimate_scale: float = 1.0
    # K, diagonal of the velocity gain (N m s).
    K: list[float] = dc.field(default_factory=lambda: [8.0, 8.0, 8.0, 8.0])
    # k1, main-task position gain (N/m); the paper prints none.
    k1: float = 1.0
    # Γ, diagonal of the adaptation gain (Eq. 37), paper parameter order.
    Gamma: list[float] = dc.field(default_factory=lambda: list(PAPER_GAMMA))
    # A run whose joint speed exceeds this (rad/s), or turns non-finite, is
    # stopped and reported as diverged.
    max_joint_speed: float = 50.0
    # A main task whose Jacobian's smallest singular value falls below this
    # (m/rad for a position task) is singular: refused at the start, a
    # `singularity` event during the run (checked every log_period; 0: no
    # check). At the start the lower tasks' Jacobians projected into the null
    # space of the tasks above them (the recursive resolver's J̃_i) must pass
    # it too, unless damped from t = 0.
    singularity_threshold: float = 0.01
    # Integrator and accuracy of the continuous plant.
    simulator_config: SimulatorConfig = dc.field(default_factory=SimulatorConfig)
    # The simulated plant's departure from the paper's arm, which the
    # controllers keep as their model (Theorem 1's "exact" a stays the paper's).
    model_error: ModelErrorConfig = dc.field(default_factory=ModelErrorConfig)

    def validate(self):
        n = PAPER_ARM.num_links
        require_run_fields(self)
        self.model_error.validate(len(LINK_NAMES))
        require_length("q0", self.q0, n)
        require_length("v0", self.v0, n)
        if not self.tasks:
            raise ScenarioError("field 'tasks' is empty")
        for i, task in enumerate(self.tasks):
            name = f"tasks[{i}]"
            require_choice(f"{name}.kind", task.kind, PlanarTaskKinematics.KINDS)
            if task.kind != "end_effector_position" and not 1 <= task.index <= n:
                raise ScenarioError(f"field '{name}.index' must be in 1..{n}, got {task.index}")
            require_length(f"{name}.gain", task.gain, task.dim)
            require_positive(f"{name}.gain", task.gain)
            require_nonnegative(f"{name}.damping", task.damping)
            require_nonnegative(f"{name}.damping_start_time", task.damping_start_time)
            require_length(f"{name}.reference_offset", task.reference_offset, task.dim)
            require_nonnegative(f"{name}.reference_radius", task.reference_radius)
            if task.dim == 1 and task.reference_radius != 0.0:
                raise ScenarioError(f"field '{name}.reference_radius' must be 0 for a {task.kind} "
                                    f"task (circles only), got {task.reference_radius:g}")
            if task.dim == 2 and task.reference_radius == 0.0 and task.reference_rate != 0.0:
                raise ScenarioError(f"field '{name}.reference_radius' must be positive for a "
                                    f"circle at reference_rate {task.reference_rate:g} (0 holds "
                                    f"the point reference_offset, with reference_rate 0)")
        keys = [task.constant_row(n) for task in self.tasks]
        for i, key in enumerate(keys):
            if key in keys[:i]:
                raise ScenarioError(f"field 'tasks[{i}]' ({self.tasks[i].label}) repeats "
                                    f"tasks[{keys.index(key)}]")
        rows = sum(task.dim for task in self.tasks)
        if rows > n:
            raise ScenarioError(f"field 'tasks' has {rows} task rows, more than the arm's "
                                f"{n} joints")
        if self.tasks[0].damping != 0.0:
            raise ScenarioError("field 'tasks[0].damping' must be 0: the main task is "
                                "executed exactly (J_1 q̇_r = ẋ_1c, Theorem 2)")
        require_choice("resolver", self.resolver, RESOLVER_METHODS)
        require_choice("controller", self.controller, CONTROLLER_MODES)
        require_positive("initial_estimate_scale", self.initial_estimate_scale)
        require_length("K", self.K, n)
        require_positive("K", self.K)
        require_positive("k1", self.k1)
        require_length("Gamma", self.Gamma, 5 * n - 2)
        require_positive("Gamma", self.Gamma)
        require_nonnegative("singularity_threshold", self.singularity_threshold)
        self._check_start()

    def _check_start(self):
        """Refuses a start the run cannot leave: a desired end-effector path
        outside the workspace, a singular main task at q0, or (recursive
        resolver) an undamped lower task in an algorithmic singularity at q0."""
        lengths = np.asarray(PAPER_ARM.lengths)
        reach, inner = lengths.sum(), max(0.0, 2 * lengths.max() - lengths.sum())
        for i, task in enumerate(self.tasks):
            if task.dim == 2:
                centre = math.hypot(*task.reference_offset)
                far, near = centre + task.reference_radius, abs(centre - task.reference_radius)
                if far >= reach or (inner > 0.0 and near <= inner):
                    raise ScenarioError(
                        f"field 'tasks[{i}]': the desired end-effector path spans "
                        f"{near:.3g}–{far:.3g} m from the base, outside the workspace "
                        f"({inner:.3g}–{reach:.3g} m; target out of reach)")
        if self.singularity_threshold == 0.0:
            return
        kinematics = PlanarTaskKinematics([(t.kind, t.index) for t in self.tasks], lengths)
        _, J = kinematics(np.array([self.q0], dtype=float))
        sigma = task_singular_values(J[0], [t.dim for t in self.tasks],
                                     projected=self.resolver == "recursive")
        for i, task in enumerate(self.tasks):
            damped_from_start = task.damping > 0.0 and task.damping_start_time == 0.0
            if sigma[i] < self.singularity_threshold and not damped_from_start:
                what = "its Jacobian"
                if i > 0 and self.resolver == "recursive":
                    what += (" projected into the null space of the tasks above "
                             "(an algorithmic singularity)")
                raise ScenarioError(
                    f"field 'q0': tasks[{i}] ({task.label}) is singular at the start: smallest "
                    f"singular value of {what} {sigma[i]:.3g} < singularity_threshold "
                    f"{self.singularity_threshold:g}")


def role_sizes(scenario):
    """The symbols of diagrams.roles.PLANAR_ROLES for this scenario: n joints,
    m main-task rows, k task rows in all, p model parameters."""
    n = PAPER_ARM.num_links
    dims = [t.dim for t in scenario.tasks]
    return {"n": n, "m": dims[0], "k": sum(dims), "p": 5 * n - 2}


def AddPlanarPlant(builder, scenario, with_scene_graph=False):
    """Adds the paper's 4-DOF arm (with the scenario's model_error) to
    `builder` as a finalized continuous MultibodyPlant named "planar_4dof":
    state [q (rad); q̇ (rad/s)], actuation the joint torques (N m).

    Returns (plant, scene_graph), scene_graph None unless with_scene_graph
    (a SceneGraph is then built too, for visualization)."""
    scene_graph = None
    if with_scene_graph:
        plant, scene_graph = AddMultibodyPlantSceneGraph(builder, time_step=0.0)
    else:
        plant = builder.AddSystem(MultibodyPlant(time_step=0.0))
    plant.set_name("planar_4dof")
    AddPlanarArm(plant, scenario.model_error.plant_error(len(LINK_NAMES)))
    plant.Finalize()
    return plant, scene_graph


def MakePlanarController(scenario):
    """The scenario's MultiPriorityController: Theorem 1 or 2 (scenario.controller)
    with its gains, sampled every control_period s; ports as
    diagrams.roles.PLANAR_ROLES["controller"]."""
    dims = [t.dim for t in scenario.tasks]
    a_true = lumped_parameters(PAPER_ARM)
    return MultiPriorityController(
        PlanarRegressor(PAPER_ARM.lengths), a_true, scenario.initial_estimate_scale * a_true,
        scenario.K, scenario.k1, scenario.Gamma, dims[0], scenario.control_period,
        mode=scenario.controller)


def BuildPlanarDiagram(scenario, meshcat=None, *, trajectory=None, resolver=None,
                       controller=None):
    """Wires trajectories, resolver, controller and the 4-DOF plant; with a
    Meshcat, also a SceneGraph and a recording MeshcatVisualizer, and the
    desired end-effector path drawn.

    Args:
        scenario: a validated PlanarScenario.
        meshcat: a pydrake Meshcat to show the run in, or None.
        trajectory, resolver, controller: systems used instead of the ones
            the scenario names, each with the ports of its role in
            diagrams.roles.PLANAR_ROLES (checked here: RoleError).
    Returns:
        a diagrams.simulate.BuiltDiagram.
    """
    given = {"trajectory": trajectory, "resolver": resolver, "controller": controller}
    sizes = role_sizes(scenario)
    for role, system in given.items():
        if system is not None:
            check_role(PLANAR_ROLES[role], system, sizes)
    builder = DiagramBuilder()
    plant, scene_graph = AddPlanarPlant(builder, scenario, with_scene_graph=meshcat is not None)
    n = plant.num_velocities()

    tasks = scenario.tasks
    dims = [t.dim for t in tasks]
    kinematics = PlanarTaskKinematics([(t.kind, t.index) for t in tasks], PAPER_ARM.lengths)
    references = TaskReferences(dims, [t.reference_offset for t in tasks],
                                [t.reference_radius for t in tasks],
                                [t.reference_rate for t in tasks])
    if trajectory is None:
        trajectory = builder.AddNamedSystem("task_trajectories", TaskTrajectories(references))
    else:
        trajectory = builder.AddSystem(trajectory)
    if resolver is None:
        resolver = builder.AddNamedSystem("multipriority_resolver", MultiPriorityResolver(
            kinematics, dims, [t.gain for t in tasks], n,
            damping=[t.damping for t in tasks],
            damping_start_times=[t.damping_start_time for t in tasks],
            method=scenario.resolver))
    else:
        resolver = builder.AddSystem(resolver)
    if controller is None:
        controller = builder.AddNamedSystem(f"{scenario.controller}_controller",
                                            MakePlanarController(scenario))
        logged_outputs = ["lyapunov"] + (["a_hat"] if scenario.controller == "adaptive" else [])
    else:
        controller = builder.AddSystem(controller)
        logged_outputs = list(present_outputs(PLANAR_ROLES["controller"], controller))
    a_true = lumped_parameters(PAPER_ARM)

    state = plant.get_state_output_port()
    for name in ("x_d", "xdot_d", "xddot_d"):
        builder.Connect(trajectory.GetOutputPort(name), resolver.GetInputPort(name))
    measured = MeasuredState(builder, plant, scenario.model_error, scenario.control_period,
                             scenario.duration)
    builder.Connect(measured, resolver.GetInputPort("plant_state"))
    builder.Connect(measured, controller.GetInputPort("plant_state"))
    for name in ("qdot_r", "qddot_r", "main_task_error", "main_task_jacobian"):
        builder.Connect(resolver.GetOutputPort(name), controller.GetInputPort(name))
    builder.Connect(AppliedActuation(builder, controller.GetOutputPort("actuation"),
                                     scenario.model_error, scenario.control_period),
                    plant.get_actuation_input_port())

    period = scenario.log_period
    loggers = {
        "state": LogVectorOutput(state, builder, period),
        "tau": LogVectorOutput(controller.GetOutputPort("actuation"), builder, period),
        "task_error": LogVectorOutput(resolver.GetOutputPort("task_error"), builder, period),
        "x_d": LogVectorOutput(trajectory.GetOutputPort("x_d"), builder, period),
        "qdot_r": LogVectorOutput(resolver.GetOutputPort("qdot_r"), builder, period),
        "qddot_r": LogVectorOutput(resolver.GetOutputPort("qddot_r"), builder, period),
    }
    for name in logged_outputs:
        loggers[name] = LogVectorOutput(controller.GetOutputPort(name), builder, period)
    for name, logger in loggers.items():
        logger.set_name(f"log_{name}")
    step_loggers = StepLogs(builder, {
        "position_error": resolver.GetOutputPort("main_task_error"),
        "tau": controller.GetOutputPort("actuation")}, scenario.control_period)
    visualizer = None
    if meshcat is not None:
        visualizer = add_meshcat(builder, scene_graph, meshcat)
        meshcat.SetCameraPose([0.45, -0.9, 3.0], [0.45, 0.4, 0.0])
        if tasks[0].kind == "end_effector_position":
            samples = np.arange(0.0, scenario.duration, scenario.log_period)
            path = np.array([references(t)[0][:2] for t in samples])
            draw_path(meshcat, "desired", np.column_stack([path, np.zeros(len(path))]),
                      DESIRED_COLOR)
        lengths = np.asarray(PAPER_ARM.lengths)
        trail = builder.AddNamedSystem("end_effector_trail", PathTrail(
            meshcat, "actual", lambda x: np.append(end_effector_position(x[:n], lengths), 0.0),
            2 * n))
        builder.Connect(state, trail.get_input_port())
    diagram = builder.Build()
    diagram.set_name("planar_multipriority")
    info = {
        "a_true": a_true,
        "parameter_names": parameter_names(n),
        "link_lengths": list(PAPER_ARM.lengths),
    }
    checks = []
    if tasks[0].dim == 2 and scenario.singularity_threshold > 0.0:  # angle tasks: constant J
        main = PlanarTaskKinematics([(tasks[0].kind, tasks[0].index)], PAPER_ARM.lengths)
        checks.append(MakeSingularityCheck(plant, lambda q: main(q[np.newaxis])[1][0],
                                           scenario.singularity_threshold,
                                           f"tasks[0], {tasks[0].label}", scenario.log_period))
    return BuiltDiagram(diagram, plant, loggers, np.concatenate([scenario.q0, scenario.v0]),
                        info, checks, {"trajectory": trajectory, "resolver": resolver,
                                       "controller": controller},
                        visualizer=visualizer, step_loggers=step_loggers)


def planar_path(arrays):
    """The end effector's path (T, 3) in the results, for drawing."""
    tip = end_effector_position(arrays["q"], arrays["link_lengths"])
    return np.hstack([tip, np.zeros((len(tip), 1))])

