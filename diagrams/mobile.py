"""The mobile manipulator (seed 000) as a Drake diagram: the open-loop run.

    MobileJointSpaceController ──► MultibodyPlant (base + wheels + 3-DOF arm)
          ▲ plant state   │ actuation   ▲ applied generalized force Āᵀλ   │ plant state
          │               ▼             │                                 │
          └────────────── WheelConstraints ◄──────────────────────────────┘
                                │ ground_wrench
                                ▼
                          SupportForces

The robot starts at rest in static equilibrium (wheels unpowered, arm held by
gravity compensation at q_a = 0), then drives a curve while the arm swings,
and stops. A wheel lift-off stops the run and is recorded as an event.
"""

import dataclasses as dc
import math
from pathlib import Path

import numpy as np
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph, MultibodyPlant
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput

from diagrams.metrics import StepLogs
from diagrams.monitors import MakeLiftOffCheck
from diagrams.scenario_base import Scenario
from diagrams.scenario_io import (ScenarioError, require_length, require_nonnegative,
                                  require_positive)
from diagrams.uncertainty import AppliedActuation, MeasuredState
from diagrams.visualization import add_meshcat
from systems.joint_space_controller import DriveAndSwing, MobileJointSpaceController
from systems.mobile_manipulator import (ARM_LINK_NAMES, REFERENCE_ROBOT, URDF_PATH, WHEEL_NAMES,
                                        AddMobileManipulator, RobotDataError)
from systems.support_forces import (SupportForces, quasi_static_support_forces,
                                    support_matrix)
from systems.wheel_constraints import DEFAULT_DRIFT_RATE, WheelConstraints


@dc.dataclass
class MobileRobotConfig:
    """Which robot: its URDF and the data the URDF does not carry."""

    # URDF of the robot; "" is the reference robot, urdf/mobile_manipulator.urdf.
    urdf: str = ""
    # Driving-wheel radius r (m); must match the URDF's wheel joints (0, ±b, r).
    wheel_radius: float = REFERENCE_ROBOT.wheel_radius
    # Half track b (m); must match the URDF.
    half_track: float = REFERENCE_ROBOT.half_track
    # Castor contact (x, y) in the platform frame P (m); not in the URDF.
    castor_position: list[float] = dc.field(
        default_factory=lambda: list(REFERENCE_ROBOT.castor_position))

    def parameters(self):
        """The validated MobileManipulatorParameters; ScenarioError naming the field."""
        if len(self.castor_position) != 2:
            raise ScenarioError(f"field 'robot.castor_position' must have 2 entries, "
                                f"got {len(self.castor_position)}")
        params = dc.replace(REFERENCE_ROBOT, wheel_radius=self.wheel_radius,
                            half_track=self.half_track,
                            castor_position=tuple(self.castor_position),
                            urdf_path=self.urdf or str(URDF_PATH))
        try:
            params.validate()
        except RobotDataError as e:
            raise ScenarioError(f"field 'robot.{e.field}' {e.detail}") from None
        if self.urdf and not Path(self.urdf).is_file():
            raise ScenarioError(f"field 'robot.urdf': file {self.urdf} does not exist")
        return params

    def check_plant(self):
        """Parses the URDF into a plant and checks the data against it;
        ScenarioError naming the field (a file that is not the robot's URDF:
        'robot.urdf')."""
        params = self.parameters()
        plant = MultibodyPlant(time_step=0.0)
        try:
            AddMobileManipulator(plant, params)
            plant.Finalize()
            params.check_against_plant(plant)
        except RobotDataError as e:
            raise ScenarioError(f"field 'robot.{e.field}' {e.detail}") from None
        except Exception as e:  # Drake's parser, or a model without the robot's joints
            text = str(e).strip()
            detail = text.splitlines()[0].removeprefix("error: ") if text else type(e).__name__
            raise ScenarioError(f"field 'robot.urdf': {params.urdf_path} is not a URDF of "
                                f"this robot: {detail}") from None


@dc.dataclass
class MobileRun(Scenario):
    """The fields every mobile-manipulator scenario has (and those of
    diagrams.scenario_base.Scenario)."""

    # The robot.
    robot: MobileRobotConfig = dc.field(default_factory=MobileRobotConfig)
    # α, the wheel constraints' drift-correction rate (1/s): A ξ̇ decays as e^(−α t).
    drift_rate: float = DEFAULT_DRIFT_RATE
    # A normal force below this (N) is a lift-off; the run stops there.
    lift_off_threshold: float = 0.0
    # How often the lift-off check evaluates the support forces (s of
    # simulated time); 0 checks after every integration step.
    lift_off_check_period: float = 0.0

    def validate_run(self, num_links=len(ARM_LINK_NAMES)):
        """Checks the common fields; ScenarioError naming the field."""
        super().validate_run(num_links)
        self.robot.check_plant()
        require_nonnegative("drift_rate", self.drift_rate)
        require_nonnegative("lift_off_check_period", self.lift_off_check_period)


@dc.dataclass
class MobileOpenLoopScenario(MobileRun):
    """An open-loop run of the mobile manipulator, each field overridable."""

    kind: str = "mobile_open_loop"
    # Drive window, platform speed and yaw rate, arm swing (see DriveAndSwing).
    profile: DriveAndSwing = dc.field(default_factory=DriveAndSwing)
    # K_w, wheel-speed gain (N m s/rad).
    wheel_gain: float = 20.0
    # Arm PD gains, diagonals of K_P (N m/rad) and K_D (N m s/rad).
    arm_kp: list[float] = dc.field(default_factory=lambda: [300.0, 400.0, 200.0])
    arm_kd: list[float] = dc.field(default_factory=lambda: [30.0, 40.0, 20.0])

    def validate(self):
        self.validate_run()
        p = self.profile
        require_nonnegative("profile.start_time", p.start_time)
        require_positive("profile.ramp_time", p.ramp_time)
        require_positive("profile.stop_ramp_time", p.stop_ramp_time)
        if not p.stop_time >= p.start_time + p.ramp_time:
            raise ScenarioError(f"field 'profile.stop_time' must be ≥ start_time + ramp_time "
                                f"= {p.start_time + p.ramp_time:g}, got {p.stop_time}")
        require_length("profile.arm_amplitude", p.arm_amplitude, 3)
        require_nonnegative("profile.arm_frequency", p.arm_frequency)
        require_nonnegative("wheel_gain", self.wheel_gain)
        require_length("arm_kp", self.arm_kp, 3)
        require_positive("arm_kp", self.arm_kp)
        require_length("arm_kd", self.arm_kd, 3)
        require_nonnegative("arm_kd", self.arm_kd)


@dc.dataclass
class MobileDiagram:
    """The built diagram and the handles a run needs."""

    diagram: object
    plant: object
    loggers: dict  # results key → VectorLogSink
    initial_state: np.ndarray
    info: dict  # data for the results file (robot data, static support forces)
    checks: list  # root context → None or an event dict (lift-off)
    systems: dict  # name → leaf system (wheel_constraints, support_forces, controller)
    log_shapes: dict = dc.field(default_factory=dict)  # results key → per-sample shape
    visualizer: object = None  # MeshcatVisualizer, when built with a Meshcat
    step_loggers: dict = dc.field(default_factory=dict)  # diagrams.metrics signals, every step


def mobile_path(arrays):
    """What to draw in Meshcat (T, 3): the end effector's path in task-space
    runs, the platform's otherwise."""
    if "end_effector" in arrays:
        return arrays["end_effector"]
    return np.column_stack([arrays["q"][:, :2], np.zeros(len(arrays["q"]))])


def AddMobilePlant(builder, robot, drift_rate, lift_off_threshold, meshcat=None,
                   model_error=None):
    """The robot's MultibodyPlant with its WheelConstraints and SupportForces,
    wired to each other; with a Meshcat, also a SceneGraph and a recording
    MeshcatVisualizer. The caller connects the actuation (`ConnectActuation`).
    `model_error` (a ModelErrorConfig) changes this plant only.

    Returns (plant, wheel_constraints, support_forces, robot parameters,
    visualizer or None).
    """
    params = robot.parameters()
    if meshcat is None:
        plant = builder.AddSystem(MultibodyPlant(time_step=0.0))
    else:
        plant, scene_graph = AddMultibodyPlantSceneGraph(builder, time_step=0.0)
    plant.set_name("mobile_manipulator")
    AddMobileManipulator(plant, params, None if model_error is None
                         else model_error.plant_error(len(ARM_LINK_NAMES)))
    plant.Finalize()
    try:
        params.check_against_plant(plant)
    except RobotDataError as e:
        raise ScenarioError(f"field 'robot.{e.field}' {e.detail}") from None
    wheels = builder.AddNamedSystem("wheel_constraints",
                                    WheelConstraints(plant, params, drift_rate))
    support = builder.AddNamedSystem("support_forces",
                                     SupportForces(params, lift_off_threshold))
    state = plant.get_state_output_port()
    builder.Connect(state, wheels.GetInputPort("plant_state"))
    builder.Connect(wheels.GetOutputPort("constraint_force"),
                    plant.get_applied_generalized_force_input_port())
    builder.Connect(wheels.GetOutputPort("ground_wrench"), support.GetInputPort("ground_wrench"))
    visualizer = None
    if meshcat is not None:
        visualizer = add_meshcat(builder, scene_graph, meshcat)
        meshcat.SetCameraPose([-1.0, -1.8, 1.4], [0.3, 0.0, 0.4])
    return plant, wheels, support, params, visualizer


def ConnectActuation(builder, actuation, plant, wheels):
    """The controller's actuation to the plant and to the wheel constraints."""
    builder.Connect(actuation, plant.get_actuation_input_port())
    builder.Connect(actuation, wheels.GetInputPort("actuation"))


def mobile_loggers(builder, plant, wheels, support, actuation, period):
    """Loggers of the signals every mobile run records (results keys)."""
    return {
        "state": LogVectorOutput(plant.get_state_output_port(), builder, period),
        "tau": LogVectorOutput(actuation, builder, period),
        "support_forces": LogVectorOutput(support.GetOutputPort("support_forces"), builder, period),
        "tip_over_objective": LogVectorOutput(support.GetOutputPort("tip_over_objective"),
                                              builder, period),
        "constraint_residual": LogVectorOutput(wheels.GetOutputPort("constraint_residual"),
                                               builder, period),
        "multipliers": LogVectorOutput(wheels.GetOutputPort("multipliers"), builder, period),
    }


def mobile_step_ports(support, actuation):
    """The per-control-step signals every mobile run's metrics read
    (diagrams.metrics): actuation, support forces and w2."""
    return {"tau": actuation, "support_forces": support.GetOutputPort("support_forces"),
            "tip_over_objective": support.GetOutputPort("tip_over_objective")}


def mobile_info(plant, params):
    """Robot data for the results file, at rest at ζ = 0: contact points,
    static support forces, weight, footprint, names."""
    context = plant.CreateDefaultContext()
    plant.SetPositionsAndVelocities(context, np.zeros(plant.num_positions() + plant.num_velocities()))
    mass = plant.CalcTotalMass(context)
    com_W = plant.CalcCenterOfMassPositionInWorld(context)  # P = W at the initial pose
    C_inv = np.linalg.inv(support_matrix(params.contact_points))
    return {
        "contact_points": params.contact_points,
        "static_support_forces": quasi_static_support_forces(com_W, mass, params.gravity, C_inv),
        "total_weight": np.array([mass * params.gravity]),
        "platform_footprint": _footprint(params),
        "wheel_radius": np.array([params.wheel_radius]),
        "half_track": np.array([params.half_track]),
        "wheel_names": list(WHEEL_NAMES),
        "position_names": plant.GetPositionNames(add_model_instance_prefix=False),
    }


def BuildMobileOpenLoopDiagram(scenario, meshcat=None):
    """Wires the plant, wheel constraints, support forces and the joint-space
    controller (and, with a Meshcat, the visualizer)."""
    builder = DiagramBuilder()
    plant, wheels, support, params, visualizer = AddMobilePlant(
        builder, scenario.robot, scenario.drift_rate, scenario.lift_off_threshold, meshcat,
        scenario.model_error)
    controller = builder.AddNamedSystem("joint_space_controller", MobileJointSpaceController(
        plant, scenario.profile, scenario.wheel_gain, scenario.arm_kp, scenario.arm_kd,
        scenario.control_period, params))
    actuation = controller.GetOutputPort("actuation")
    builder.Connect(MeasuredState(builder, plant, scenario.model_error, scenario.control_period,
                                  scenario.duration), controller.GetInputPort("plant_state"))
    ConnectActuation(builder, AppliedActuation(builder, actuation, scenario.model_error,
                                               scenario.control_period), plant, wheels)

    period = scenario.log_period
    loggers = mobile_loggers(builder, plant, wheels, support, actuation, period)
    loggers["task_error"] = LogVectorOutput(controller.GetOutputPort("arm_joint_error"),
                                            builder, period)
    for name, logger in loggers.items():
        logger.set_name(f"log_{name}")
    step_loggers = StepLogs(builder, {
        "position_error": controller.GetOutputPort("arm_joint_error"),
        **mobile_step_ports(support, actuation)}, scenario.control_period)
    diagram = builder.Build()
    diagram.set_name("mobile_open_loop")
    info = mobile_info(plant, params)
    info["task_error_meaning"] = "arm joint error q_a - q_d (rad)"
    initial_state = np.zeros(plant.num_positions() + plant.num_velocities())
    return MobileDiagram(diagram, plant, loggers, initial_state, info,
                         [MakeLiftOffCheck(support, scenario.lift_off_check_period)],
                         {"wheel_constraints": wheels, "support_forces": support,
                          "controller": controller}, visualizer=visualizer,
                         step_loggers=step_loggers)


def _footprint(params):
    """Corners (4, 2) of the platform box's outline in P (m)."""
    cx, cy = params.platform_com[0], params.platform_com[1]
    hx, hy = 0.5 * params.platform_size[0], 0.5 * params.platform_size[1]
    return np.array([[cx + hx, cy + hy], [cx - hx, cy + hy], [cx - hx, cy - hy],
                     [cx + hx, cy - hy]])


# --- Figures (from the results arrays alone) ----------------------------------------

def plot_mobile_open_loop(arrays, meta, out_dir, stem):
    """Platform path seen from above, support forces, constraint residual and
    torques of one mobile run; returns the figure paths."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    t, q = arrays["t"], arrays["q"]
    events = meta.get("events", [])
    paths = []

    def save(fig, name):
        fig.tight_layout()
        path = out_dir / f"{stem}_{name}.png"
        fig.savefig(path, dpi=110)
        plt.close(fig)
        paths.append(path)

    def mark(ax):
        for event in events:
            ax.axvline(event["time"], color="r", ls=":", lw=1)
            ax.annotate(event.get("wheel", event["type"]), (event["time"], 0.95),
                        xycoords=("data", "axes fraction"), color="r", fontsize=8)

    # Path from above, with the footprint and the support triangle at a few instants.
    fig, ax = plt.subplots(figsize=(6, 5))
    ax.plot(q[:, 0], q[:, 1], color="C0", lw=1.5, label="$O_m$ path")
    footprint = arrays.get("platform_footprint")
    contacts = arrays.get("contact_points")
    # Snapshots evenly spaced along the path (a robot at rest is drawn once).
    arc = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(q[:, :2], axis=0).T))])
    snapshots = np.unique(np.searchsorted(arc, np.linspace(0.0, arc[-1], 7)).clip(0, len(t) - 1))
    for k in snapshots:
        c, s = math.cos(q[k, 2]), math.sin(q[k, 2])
        R = np.array([[c, -s], [s, c]])
        if footprint is not None:
            corners = footprint @ R.T + q[k, :2]
            ax.fill(corners[:, 0], corners[:, 1], color="0.6", alpha=0.25, lw=0.8, ec="0.3")
        if contacts is not None:
            tri = contacts @ R.T + q[k, :2]
            ax.plot(*np.vstack([tri, tri[:1]]).T, color="C1", lw=0.8)
            ax.plot(tri[:2, 0], tri[:2, 1], "ks", ms=3)
            ax.plot(tri[2, 0], tri[2, 1], "o", color="C1", ms=3)
        ax.annotate(f"{t[k]:.1f} s", q[k, :2], fontsize=7, xytext=(3, 3), textcoords="offset points")
    for event in events:
        k = min(np.searchsorted(t, event["time"]), len(t) - 1)
        ax.plot(q[k, 0], q[k, 1], "rx", ms=8, label=f"{event['type']} ({event.get('wheel', '')})")
    ax.set(xlabel="x (m)", ylabel="y (m)", title=f"{stem}: platform path (from above)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.legend(fontsize=8), ax.grid(alpha=0.3)
    save(fig, "platform_path")

    # Support forces.
    fig, ax = plt.subplots(figsize=(6.5, 3.4))
    N = arrays["support_forces"]
    static = arrays.get("static_support_forces")
    labels = ["$N_L$", "$N_R$", "$N_C$"]
    for i in range(3):
        ax.plot(t, N[:, i], color=f"C{i}", label=labels[i])
        if static is not None:
            ax.axhline(static[i], color=f"C{i}", ls="--", lw=0.7)
    ax.axhline(0.0, color="k", lw=0.6)
    ax.set(xlabel="t (s)", ylabel="normal force (N)",
           title=f"{stem}: support forces (dashed: static split)")
    ax.legend(ncol=3, fontsize=8), ax.grid(alpha=0.3)
    mark(ax)
    save(fig, "support_forces")

    # Constraint residual.
    fig, ax = plt.subplots(figsize=(6.5, 3.4))
    res = np.abs(arrays["constraint_residual"])
    for i, name in enumerate(["lateral", "left rolling", "right rolling"]):
        ax.semilogy(t, np.maximum(res[:, i], 1e-18), lw=0.9, label=name)
    ax.axhline(1e-6, color="k", ls="--", lw=0.7, label="1e-6 m/s")
    ax.set(xlabel="t (s)", ylabel="$|A(\\xi)\\dot\\xi|$ (m/s)", title=f"{stem}: constraint residual")
    ax.legend(fontsize=8, ncol=2), ax.grid(alpha=0.3, which="both")
    save(fig, "constraint_residual")

    # Torques.
    fig, ax = plt.subplots(figsize=(6.5, 3.4))
    for j, name in enumerate(["$\\tau_L$", "$\\tau_R$", "$\\tau_1$", "$\\tau_2$", "$\\tau_3$"]):
        ax.plot(t, arrays["tau"][:, j], lw=0.9, label=name)
    ax.set(xlabel="t (s)", ylabel="torque (N m)", title=f"{stem}: actuation")
    ax.legend(ncol=5, fontsize=8), ax.grid(alpha=0.3)
    mark(ax)
    save(fig, "torques")
    return paths
