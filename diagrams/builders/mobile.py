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

import numpy as np
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph, MultibodyPlant
from pydrake.systems.framework import DiagramBuilder

from diagrams.builders.uncertainty import AppliedActuation, MeasuredState
from diagrams.builders.visualization import add_meshcat
from diagrams.configs.mobile import MobileOpenLoopScenario
from diagrams.loading.scenario_edits import check_scenario
from diagrams.loading.scenario_io import ScenarioError
from diagrams.running.logs import LogPorts
from diagrams.running.metrics import StepLogs
from diagrams.running.monitors import MakeLiftOffCheck, MonitorStepPorts
from diagrams.running.simulate import BuiltDiagram, ExportOutputs
from systems.controllers.joint_space_controller import MobileJointSpaceController
from systems.objectives.support_forces import (SupportForces, quasi_static_support_forces,
                                               support_matrix, tip_over_objectives)
from systems.plants.mobile_manipulator import (ARM_LINK_NAMES, WHEEL_NAMES, AddMobileManipulator,
                                               RobotDataError)
from systems.plants.wheel_constraints import WheelConstraints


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


def mobile_logged_ports(plant, wheels, support, actuation):
    """The signals every mobile run records at the log period (results key →
    output port, for diagrams.running.logs.LogPorts)."""
    return {
        "state": plant.get_state_output_port(),
        "tau": actuation,
        "support_forces": support.GetOutputPort("support_forces"),
        "tip_over_objective": support.GetOutputPort("tip_over_objective"),
        "constraint_residual": wheels.GetOutputPort("constraint_residual"),
        "multipliers": wheels.GetOutputPort("multipliers"),
    }


def mobile_step_ports(support, actuation):
    """The per-control-step signals every mobile run logs for its metrics
    (diagrams.running.metrics): actuation and support forces (w2 comes from these,
    MOBILE_STEP_SIGNALS)."""
    return {"tau": actuation, "support_forces": support.GetOutputPort("support_forces")}


def _tip_over_objectives(N):
    w2 = np.empty((len(N), 1))
    tip_over_objectives(np.ascontiguousarray(N, dtype=float), w2)
    return w2


# The per-control-step signals of every mobile run computed from logged ones
# (diagrams.running.simulate.BuiltDiagram.step_signals): SupportForces' w2 of the logged
# N, to the bit what its port gives (one Python callback a step fewer).
MOBILE_STEP_SIGNALS = {"tip_over_objective": (_tip_over_objectives, ("support_forces",))}


def mobile_info(plant, params, initial_positions=None):
    """Robot data for the results file, at rest at ζ(0) (default ζ = 0; the
    platform at the origin): contact points, static support forces, weight,
    footprint, names."""
    context = plant.CreateDefaultContext()
    plant.SetPositionsAndVelocities(context, np.zeros(plant.num_positions() + plant.num_velocities()))
    if initial_positions is not None:
        plant.SetPositions(context, np.asarray(initial_positions, dtype=float))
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


def BuildMobileOpenLoopDiagram(scenario, meshcat=None, *, export=()):
    """Wires the plant, wheel constraints, support forces and the joint-space
    controller (and, with a Meshcat, the visualizer), after checking the
    scenario as a file is (ScenarioError); `export` as BuildPlanarDiagram's."""
    check_scenario(scenario, MobileOpenLoopScenario)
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

    loggers = LogPorts(builder, {**mobile_logged_ports(plant, wheels, support, actuation),
                                 "task_error": controller.GetOutputPort("arm_joint_error")},
                       scenario.log_period, "log")
    checks = [MakeLiftOffCheck(support, scenario.lift_off_check_period)]
    step_loggers = StepLogs(builder, {
        "position_error": controller.GetOutputPort("arm_joint_error"),
        **mobile_step_ports(support, actuation), **MonitorStepPorts(plant, checks)},
        scenario.control_period)
    ExportOutputs(builder, {"plant_state": plant.get_state_output_port(),
                            "actuation": actuation}, export)
    diagram = builder.Build()
    diagram.set_name("mobile_open_loop")
    info = mobile_info(plant, params)
    info["task_error_meaning"] = "arm joint error q_a - q_d (rad)"
    initial_state = np.zeros(plant.num_positions() + plant.num_velocities())
    return BuiltDiagram(diagram, plant, loggers, initial_state, info, checks,
                        {"wheel_constraints": wheels, "support_forces": support,
                         "controller": controller}, visualizer=visualizer,
                        step_loggers=step_loggers, step_signals=MOBILE_STEP_SIGNALS,
                        scenario=scenario)


def _footprint(params):
    """Corners (4, 2) of the platform box's outline in P (m)."""
    cx, cy = params.platform_com[0], params.platform_com[1]
    hx, hy = 0.5 * params.platform_size[0], 0.5 * params.platform_size[1]
    return np.array([[cx + hx, cy + hy], [cx - hx, cy + hy], [cx - hx, cy - hy],
                     [cx + hx, cy - hy]])
