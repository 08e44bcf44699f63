"""The task-space methods on a fixed-base arm from a URDF (kind
`arm_task_space`): EGPM + fuzzy planner + RANNC, DLS-GPM, seed 001's
multi-priority resolver and Theorem 1 or 2, or the hierarchical QP, on the Panda, a UR5 or one's own
arm, with the same systems and wiring as the planar arm
(diagrams.builders.planar_task_space) and the mobile manipulator.

    EndEffectorTrajectory ─► EgpmResolver ◄─ FuzzySelfMotionPlanner ◄─ SecondaryObjectives
                                 ▼                                          ▲ plant state
                         AdaptiveNeuralController ──────────► MultibodyPlant (the URDF's arm)
                  (or DlsGpmController; or MultiPriorityResolver ► MultiPriorityController)

The controllers' model is systems.models.urdf_arm_model.UrdfArmModel of the
nominal arm (x = p_WE, 3 rows; q̇ = v), the plant the same URDF with the
scenario's model_error. The objectives read the URDF's joint ranges; the
planner shares out the URDF's speed limits; DLS-GPM's anti-windup and the
torque peaks are against the URDF's effort limits.
"""

import numpy as np
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph, MultibodyPlant
from pydrake.systems.framework import DiagramBuilder

from diagrams.builders.mobile_multipriority import AddTaskReferences
from diagrams.builders.roles import (MOBILE_MULTIPRIORITY_ROLES, PLANAR_DLS_GPM_ROLES,
                                     PLANAR_HIERARCHICAL_QP_ROLES, PLANAR_TASK_SPACE_ROLES,
                                     present_outputs)
from diagrams.builders.task_space_wiring import (AddDlsGpmController, AddEgpmRanncChain,
                                                 AddFixedArmLogs, AddGivenOrNamed,
                                                 AddHierarchicalQpController, AddObjectives,
                                                 CheckGivenSystems)
from diagrams.builders.uncertainty import AppliedActuation, MeasuredState
from diagrams.builders.visualization import DESIRED_COLOR, PathTrail, add_meshcat, draw_path
from diagrams.configs.arm_task_space import ArmTaskSpaceScenario
from diagrams.configs.hierarchical_qp import HierarchicalQp
from diagrams.configs.mobile_control import DlsGpm, Rannc
from diagrams.configs.multipriority import MultiPriority
from diagrams.loading.scenario_edits import check_scenario
from diagrams.loading.scenario_io import ScenarioError
from diagrams.running.monitors import LoopMarginCheck
from diagrams.running.simulate import BuiltDiagram, ExportOutputs
from systems.controllers.multipriority_controller import MultiPriorityController
from systems.models.base_parameter_regressor import MakeArmRegressor
from systems.models.urdf_arm_model import TASK_DIM, UrdfArmModel
from systems.objectives.objective_specs import build_objectives
from systems.objectives.urdf_arm_objectives import arm_objective_model
from systems.plants.mobile_manipulator import RobotDataError
from systems.plants.urdf_arm import AddUrdfArm
from systems.primitives.task_space_error import TaskSpaceError
from systems.resolvers.multipriority_resolver import MultiPriorityResolver, resolution_layout
from systems.resolvers.objective_tasks import ObjectiveTasks
from systems.trajectories.end_effector_trajectory import EndEffectorTrajectory, end_effector_path

CONTROLLER_ROLES = {Rannc.name: PLANAR_TASK_SPACE_ROLES, DlsGpm.name: PLANAR_DLS_GPM_ROLES,
                    MultiPriority.name: MOBILE_MULTIPRIORITY_ROLES,
                    HierarchicalQp.name: PLANAR_HIERARCHICAL_QP_ROLES}


def role_sizes(scenario):
    """The role symbols for this scenario (as planar_task_space's; k and p
    with !MultiPriority)."""
    n = scenario.arm()[0].num_positions()
    sizes = {"nx": 2 * n, "n": n, "m": TASK_DIM, "n_s": len(scenario.objectives), "n_c": 3}
    if isinstance(scenario.controller, MultiPriority):
        sizes["k"] = TASK_DIM + len(scenario.objectives)
        sizes["p"] = MakeArmRegressor(scenario.arm()[0])[0].num_parameters
    return sizes


def AddArmPlant(builder, scenario, with_scene_graph=False):
    """The scenario's arm (its model_error applied) as a finalized continuous
    MultibodyPlant named after the robot; (plant, scene_graph or None)."""
    scene_graph = None
    if with_scene_graph:
        plant, scene_graph = AddMultibodyPlantSceneGraph(builder, time_step=0.0)
    else:
        plant = builder.AddSystem(MultibodyPlant(time_step=0.0))
    try:
        # The model error's scale factors: one per controlled joint's child link.
        AddUrdfArm(plant, scenario.robot.description(), model_error=scenario.model_error
                   .plant_error(scenario.arm()[0].num_positions()))
    except RobotDataError as e:
        raise ScenarioError(f"field '{e.field}' {e.detail}") from None
    plant.set_name(f"{scenario.robot.urdf.rsplit('/', 1)[-1].removesuffix('.urdf')}_arm")
    plant.Finalize()
    return plant, scene_graph


def _add_multipriority(builder, scenario, model, objective_set, measured, trajectory):
    """Seed 001's resolver (the end effector, then one damped row per
    objective) and Theorem 1 or 2 with the arm's tree regressor in base
    parameters; returns (controller, logged ports, info for the results)."""
    g, n, h = scenario.controller, model.num_reduced, scenario.control_period
    rows = [g.objective_rows[name] for name in objective_set.names]
    references = AddTaskReferences(builder, trajectory, [row.target for row in rows])
    tasks = ObjectiveTasks(model.kinematics, TASK_DIM, objective_set.objectives, n, None)
    damping = [0.0] + [row.damping for row in rows]
    resolver = builder.AddNamedSystem("multipriority_resolver", MultiPriorityResolver(
        tasks, tasks.dims, [g.Lambda] + [row.gain for row in rows], n, damping=damping,
        method=g.resolver, projector_damping=damping if g.resolver == "recursive" else None,
        num_positions=n))
    regressor, a_true, names = MakeArmRegressor(model.plant)
    controller = builder.AddNamedSystem(f"{g.mode}_controller", MultiPriorityController(
        regressor, a_true, g.initial_estimate_scale * a_true, g.K, g.k1,
        np.full(regressor.num_parameters, g.gamma), TASK_DIM, h, mode=g.mode,
        num_positions=n, reduced_speeds=list(range(n)), num_task_rows=sum(tasks.dims)))
    builder.Connect(measured, resolver.GetInputPort("plant_state"))
    builder.Connect(measured, controller.GetInputPort("plant_state"))
    builder.Connect(references, resolver.GetInputPort("references"))
    builder.Connect(resolver.GetOutputPort("resolution"), controller.GetInputPort("resolution"))
    resolution = resolver.GetOutputPort("resolution")
    layout = {name: (resolution, start, stop)
              for name, start, stop in resolution_layout(n, tasks.dims)}
    logs = {"qdot_r": layout["qdot_r"], "priority_task_error": layout["task_error"],
            **present_outputs(MOBILE_MULTIPRIORITY_ROLES["controller"], controller)}
    if g.mode != "adaptive":
        logs.pop("a_hat", None)
    return controller, logs, {"a_true": a_true, "parameter_names": names}


def BuildArmTaskSpaceDiagram(scenario, meshcat=None, *, trajectory=None, resolver=None,
                             planner=None, controller=None, objectives=None, export=()):
    """Wires the scenario's controller (module doc) to the arm, with the task
    error, objectives and controller outputs logged.

    Args:
        scenario: an ArmTaskSpaceScenario (checked here as a file is: ScenarioError).
        meshcat: a pydrake Meshcat to show the run in (the URDF's meshes), or None.
        trajectory, resolver, planner, controller, objectives: systems used
            instead of the scenario's (!Rannc, !DlsGpm, !HierarchicalQp; with
            !MultiPriority, the objectives and trajectory only), with the ports
            of their roles in diagrams.builders.roles (CONTROLLER_ROLES), sizes
            by role_sizes.
        export: as BuildPlanarDiagram's.
    Returns:
        a diagrams.running.simulate.BuiltDiagram.
    """
    check_scenario(scenario, ArmTaskSpaceScenario)
    g = scenario.controller
    roles = CONTROLLER_ROLES[g.name]
    if isinstance(g, MultiPriority) and (resolver or planner or controller):
        raise ScenarioError("kind 'arm_task_space': a resolver or controller of one's own is "
                            "not supported with controller !MultiPriority yet")
    CheckGivenSystems({"trajectory": trajectory, "resolver": resolver, "planner": planner,
                       "controller": controller, "objectives": objectives}, roles,
                      lambda: role_sizes(scenario), g.name)
    builder = DiagramBuilder()
    plant, scene_graph = AddArmPlant(builder, scenario, with_scene_graph=meshcat is not None)
    n, h = plant.num_velocities(), scenario.control_period
    speeds = list(range(n))
    nominal, arm = scenario.arm()
    model = UrdfArmModel(nominal, arm.end_effector)  # the controllers' model: the nominal arm
    measured = MeasuredState(builder, plant, scenario.model_error, h, scenario.duration)
    p, start = scenario.path, scenario.path_start()
    trajectory = AddGivenOrNamed(builder, trajectory, "end_effector_trajectory",
                                 lambda: EndEffectorTrajectory(
                                     p0=tuple(start), speed=0.0, amplitude_y=p.amplitude_y,
                                     rate_y=p.rate_y, amplitude_z=p.amplitude_z, rate_z=p.rate_z))

    def objective_set():
        try:
            return build_objectives(scenario.objectives,
                                    arm_objective_model(model, scenario.obstacles))
        except ValueError as e:
            raise ScenarioError(f"field 'objectives': {e}") from None

    objectives, objective_names = AddObjectives(builder, objectives, objective_set, plant,
                                                measured, len(scenario.objectives),
                                                every_gradient=isinstance(
                                                    g, (Rannc, HierarchicalQp)))
    errors = builder.AddNamedSystem("task_space_error", TaskSpaceError(
        model.kinematics, n, n, speeds, task_dim=TASK_DIM))
    builder.Connect(plant.get_state_output_port(), errors.GetInputPort("plant_state"))
    builder.Connect(trajectory.GetOutputPort("references"), errors.GetInputPort("references"))

    effort = plant.GetEffortUpperLimits()
    info = {}
    if isinstance(g, Rannc):
        chain = AddEgpmRanncChain(
            builder, g, plant, model.kinematics, measured, trajectory, objectives, speeds,
            plant.GetVelocityUpperLimits(), h, headings=[], joints=speeds,
            margin_model=UrdfArmModel(plant, arm.end_effector),
            rows=["x", "y", "z"] + [f"s{i + 1}" for i in range(n - TASK_DIM)],
            selector_name="joint_speeds", roles=roles, resolver=resolver, planner=planner,
            controller=controller, block_sizes=scenario.null_blocks())
        controller, logged, checks = chain.controller, chain.logged, chain.checks
    elif isinstance(g, MultiPriority):
        controller, logged, info = _add_multipriority(builder, scenario, model, objective_set(),
                                                      measured, trajectory)
        checks = [LoopMarginCheck(UrdfArmModel(plant, arm.end_effector), None, plant, speeds,
                                  [f"q̇_{i + 1}" for i in speeds], g.K, h,
                                  g.loop_margin_check_period)]
    elif isinstance(g, HierarchicalQp):
        chain = AddHierarchicalQpController(
            builder, g, model, measured, trajectory, objectives, len(scenario.objectives), h,
            roles=roles, limits=(effort.tolist(), plant.GetVelocityUpperLimits().tolist(),
                                 plant.GetPositionLowerLimits().tolist(),
                                 plant.GetPositionUpperLimits().tolist()),
            controller=controller)
        controller, logged, checks = chain.controller, chain.logged, chain.checks
    else:
        chain = AddDlsGpmController(builder, g, model, measured, trajectory, objectives,
                                    objective_names, h, roles=roles, controller=controller,
                                    effort_limits=effort)
        controller, logged, checks = chain.controller, chain.logged, chain.checks
    actuation = controller.GetOutputPort("actuation")
    builder.Connect(AppliedActuation(builder, actuation, scenario.model_error, h),
                    plant.get_actuation_input_port())

    loggers, step_loggers = AddFixedArmLogs(builder, scenario, plant, model, errors, trajectory,
                                            objectives, controller, logged, checks, TASK_DIM)
    visualizer = None
    if meshcat is not None:
        visualizer = add_meshcat(builder, scene_graph, meshcat)
        meshcat.SetCameraPose(start + [1.2, -1.2, 0.5], start - [0.0, 0.0, 0.3])
        desired = [end_effector_path(t, tuple(start), 0.0, p.amplitude_y, p.rate_y,
                                     p.amplitude_z, p.rate_z)[0]
                   for t in np.arange(0.0, scenario.duration, scenario.log_period)]
        draw_path(meshcat, "desired", np.array(desired), DESIRED_COLOR)
        trail = builder.AddNamedSystem("end_effector_trail", PathTrail(
            meshcat, "actual", lambda x: model.kinematics(x[:n])[0], 2 * n))
        builder.Connect(plant.get_state_output_port(), trail.get_input_port())
    ExportOutputs(builder, {"plant_state": plant.get_state_output_port(),
                            "actuation": actuation}, export)
    diagram = builder.Build()
    diagram.set_name(f"arm_{g.name}")
    info.update({"robot": scenario.robot.urdf, "joint_names": list(arm.joints),
                 "effort_limits": effort.tolist(),
                 "objective_names": list(objective_names),
                 "task_error_meaning": "end-effector position error x - x_d (m)"})
    x0 = np.concatenate([scenario.initial_positions(), scenario.initial_speeds()])
    return BuiltDiagram(diagram, plant, loggers, x0, info, checks,
                        {"controller": controller, "objectives": objectives,
                         **({"resolver": chain.resolver} if isinstance(g, Rannc) else {})},
                        visualizer=visualizer, step_loggers=step_loggers, scenario=scenario,
                        step_signals={"position_error": (errors.position_errors, ("state", "x_d"))})


def arm_path(arrays):
    """The end effector's path (T, 3) in the results, for drawing."""
    return np.asarray(arrays["end_effector"])
