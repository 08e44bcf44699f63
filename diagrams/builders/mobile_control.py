"""The mobile manipulator under task-space control (seed 000, Sec. IV), as a
Drake diagram: EGPM + fuzzy planner + RANNC, or the DLS-GPM baseline.

  EndEffectorTrajectory ─► EgpmResolver ◄─ FuzzySelfMotionPlanner ◄─ SecondaryObjectives ◄─ SupportForces
                               │ x_E … J_E                                  ▲ plant state        ▲ ground_wrench
                               ▼                                            │                    │
                       AdaptiveNeuralController ──► MultibodyPlant ◄── WheelConstraints ─────────┘
                       (or DlsGpmController, fed by EndEffectorTrajectory and SecondaryObjectives)

`controller: !Rannc {…}` or `controller: !DlsGpm {…}` swaps the controller
(and the EGPM/planner chain that only RANNC uses); `controller: !MultiPriority
{…}` puts seed 001's resolver and controllers in their place
(diagrams.builders.mobile_multipriority). The objectives are logged in all.
"""

import numpy as np
from pydrake.systems.framework import DiagramBuilder

from diagrams.builders.mobile import (MOBILE_STEP_SIGNALS, AddMobilePlant, ConnectActuation,
                                      mobile_info, mobile_logged_ports, mobile_step_ports)
from diagrams.builders.mobile_multipriority import (AddTaskReferences,
                                                    MakeMobileMultiPriorityController,
                                                    MakeMobileMultiPriorityResolver,
                                                    MakeMobileRegressor)
from diagrams.builders.mobile_robot import MobileRobot, initial_state, null_blocks
from diagrams.builders.roles import (DLS_GPM_ROLES, HIERARCHICAL_QP_ROLES,
                                     MOBILE_MULTIPRIORITY_ROLES, MOBILE_ROLES, present_outputs)
from diagrams.builders.task_space_wiring import (AddDlsGpmController, AddEgpmRanncChain,
                                                 AddGivenOrNamed, AddHierarchicalQpController,
                                                 AddObjectives, CheckGivenSystems,
                                                 adaptation_step_port)
from diagrams.builders.uncertainty import AppliedActuation, MeasuredState
from diagrams.builders.visualization import DESIRED_COLOR, PathTrail, draw_path
from diagrams.configs.hierarchical_qp import HierarchicalQp
from diagrams.configs.mobile_control import DlsGpm, MobileControlScenario, Rannc
from diagrams.configs.multipriority import TASK_DIM, MultiPriority
from diagrams.loading.scenario_edits import check_scenario
from diagrams.loading.scenario_io import ScenarioError
from diagrams.running.logs import LogPorts
from diagrams.running.metrics import StepLogs
from diagrams.running.monitors import (LoopMarginCheck, MakeLiftOffCheck, MakeSingularityCheck,
                                       MonitorStepPorts)
from diagrams.running.simulate import BuiltDiagram, ExportOutputs
from systems.models.closed_form_kinematics import ClosedFormCentreOfMass
from systems.objectives.closed_form_objectives import OBJECTIVE_KINDS, ClosedFormObjectives
from systems.objectives.objective_specs import (OBJECTIVE_SPECS, ObjectiveModel, build_objectives,
                                                check_objective_specs)
from systems.objectives.secondary_objectives import ObjectiveSet
from systems.objectives.support_force_map import SupportForceMap
from systems.objectives.support_forces import QuasiStaticSupport, tip_over_objective
from systems.plants.mobile_manipulator import PHI
from systems.primitives.task_space_error import TaskSpaceError
from systems.resolvers.multipriority_resolver import resolution_layout
from systems.trajectories.end_effector_trajectory import EndEffectorTrajectory, end_effector_path

def objective_model(model, kinematics, quasi_static=None):
    """The robot's callables for the secondary objectives: kinematics
    (closed form for the reference robot), S̄, the arm's joint limits, and the
    tip-over hook (w2 from the dynamic N, its gradient from the quasi-static
    centre-of-mass model quasi_static, by default
    systems.objectives.support_forces.QuasiStaticSupport with the closed-form
    centre of mass; any arm: the model's)."""
    if quasi_static is None:
        quasi_static = QuasiStaticSupport(model, ClosedFormCentreOfMass(model.params)
                                          if model.params.arm is None else None)
    params = model.params
    n = model.num_reduced
    return ObjectiveModel(
        num_reduced=n, kinematics=kinematics, tangent=model.reduced_velocity_matrix,
        jacobian_derivatives=kinematics.jacobian_derivatives,
        joint_position_indices=list(range(5, 3 + n)),
        joint_reduced_indices=list(range(2, n)),
        joint_lower=list(params.arm_lower_limits), joint_upper=list(params.arm_upper_limits),
        tip_over_value=tip_over_objective,
        tip_over_gradient=quasi_static.tip_over_gradient)


def role_sizes(scenario):
    """The symbols of diagrams.builders.roles.MOBILE_ROLES (DLS_GPM_ROLES,
    MOBILE_MULTIPRIORITY_ROLES) for this scenario: nx plant state entries, n
    reduced speeds, m end-effector rows, n_s secondary objectives, n_c
    support forces; with !MultiPriority, k = m + n_s task rows and p base
    parameters."""
    n = scenario.robot.num_reduced()
    sizes = {"nx": 2 * (n + 3), "n": n, "m": 3,
             "n_s": len(scenario.objectives), "n_c": 3}
    if isinstance(scenario.controller, MultiPriority):
        sizes["k"] = sizes["m"] + sizes["n_s"]
        sizes["p"] = MakeMobileRegressor(scenario.robot.parameters())[0].num_parameters
    return sizes


# The roles of each controller's diagram, by the controller's name.
CONTROLLER_ROLES = {Rannc.name: MOBILE_ROLES, DlsGpm.name: DLS_GPM_ROLES,
                    MultiPriority.name: MOBILE_MULTIPRIORITY_ROLES,
                    HierarchicalQp.name: HIERARCHICAL_QP_ROLES}


def MakeObjectiveSet(scenario, objectives=None):
    """The secondary objectives as an ObjectiveSet for SecondaryObjectives,
    in EGPM priority order (one null direction each).

    Args:
        scenario: a MobileControlScenario (its robot; its objectives by default).
        objectives: entries that are a name or an ObjectiveSpec (built for
            the scenario's robot) or an objective object (used as given:
            ``name``, ``needs_support_forces``, ``__call__(ζ, N) → (w,
            ∂w/∂q (n,))`` with the gradient over the reduced speeds q̇ and
            ``margin(ζ, w, N) → u ∈ [0, 1]``, 1 safe; see
            systems.objectives.secondary_objectives). Default: the scenario's list.
    Raises:
        ScenarioError naming the objectives field for a spec that cannot be built.

    When every entry is a spec of w1 or w2, the set evaluates them by one
    compiled call (systems.objectives.closed_form_objectives; the same results to the bit).
    """
    robot = MobileRobot(scenario.robot.parameters())
    model, kinematics = robot.model(), robot.kinematics
    centre_of_mass = robot.centre_of_mass
    quasi_static = QuasiStaticSupport(model, centre_of_mass)
    hooks = objective_model(model, kinematics, quasi_static)
    built, from_specs = [], True
    for entry in scenario.objectives if objectives is None else objectives:
        if isinstance(entry, (str, *OBJECTIVE_SPECS.values())):
            try:
                entry, = build_objectives([entry], hooks).objectives
            except ValueError as e:
                raise ScenarioError(f"field 'objectives': {e}") from None
        else:
            from_specs = False
        built.append(entry)
    names = [o.name for o in built]
    compiled = None  # (one w1_safe: at most one manipulability objective)
    if (robot.reference and from_specs and set(names) <= set(OBJECTIVE_KINDS)
            and len(set(names)) == len(names)):
        w1_safe = next((o.w1_safe for o in built if o.name == "manipulability"), 0.0)
        compiled = ClosedFormObjectives(names, w1_safe, kinematics, centre_of_mass, quasi_static)
    return ObjectiveSet(built, robot.num_reduced, compiled=compiled)


def _add_multipriority(builder, scenario, robot, measured, trajectory, resolver, controller):
    """The !MultiPriority chain: stacked references, resolver and controller
    (the given ones, or the scenario's); returns (controller, logged ports,
    info for the results)."""
    references = AddTaskReferences(builder, trajectory, [
        scenario.controller.objective_rows[spec.name].target
        for spec in check_objective_specs(scenario.objectives)])
    if resolver is None:
        resolver = builder.AddNamedSystem("multipriority_resolver",
                                          MakeMobileMultiPriorityResolver(
                                              scenario, MakeObjectiveSet(scenario)))
    else:
        resolver = builder.AddSystem(resolver)
    info = {}
    if controller is None:
        system, a_true, names = MakeMobileMultiPriorityController(
            scenario, len(check_objective_specs(scenario.objectives)))
        controller = builder.AddNamedSystem(f"{scenario.controller.mode}_controller", system)
        info = {"a_true": a_true, "parameter_names": names}
    else:
        controller = builder.AddSystem(controller)
    builder.Connect(measured, resolver.GetInputPort("plant_state"))
    builder.Connect(measured, controller.GetInputPort("plant_state"))
    builder.Connect(references, resolver.GetInputPort("references"))
    builder.Connect(resolver.GetOutputPort("resolution"), controller.GetInputPort("resolution"))
    roles = MOBILE_MULTIPRIORITY_ROLES
    resolution = resolver.GetOutputPort("resolution")
    layout = {name: (resolution, start, stop) for name, start, stop in resolution_layout(
        robot.num_reduced, [TASK_DIM] + [1] * len(scenario.objectives))}
    logs = {"qdot_r": layout["qdot_r"], "priority_task_error": layout["task_error"],
            **present_outputs(roles["controller"], controller)}
    if scenario.controller.mode != "adaptive":
        logs.pop("a_hat", None)  # Theorem 1: â is constant
    return controller, logs, info


def BuildMobileControlDiagram(scenario, meshcat=None, *, trajectory=None, resolver=None,
                              planner=None, controller=None, objectives=None, export=()):
    """Wires the scenario's controller to the plant, wheel constraints and
    support forces, with the objectives, errors and constraint residual logged.

    Args:
        scenario: a MobileControlScenario (checked here as a file is:
            ScenarioError).
        meshcat: a pydrake Meshcat to show the run in, or None.
        trajectory, resolver, planner, controller, objectives: systems used
            instead of the ones the scenario names, each with the ports of its
            role in diagrams.builders.roles.MOBILE_ROLES (controller: !Rannc),
            DLS_GPM_ROLES (controller: !DlsGpm, which has no planner or
            resolver) or MOBILE_MULTIPRIORITY_ROLES (controller:
            !MultiPriority, no planner), checked here (RoleError). A
            SecondaryObjectives over MakeObjectiveSet(scenario, [...]) puts
            objectives of one's own in.
        export: as BuildPlanarDiagram's.
    Returns:
        a diagrams.running.simulate.BuiltDiagram.
    """
    check_scenario(scenario, MobileControlScenario)
    roles = CONTROLLER_ROLES[scenario.controller.name]
    given = {"trajectory": trajectory, "resolver": resolver, "planner": planner,
             "controller": controller, "objectives": objectives}
    # (With !MultiPriority the sizes build the regressor: only when a system is given.)
    CheckGivenSystems(given, roles, lambda: role_sizes(scenario), scenario.controller.name)
    builder = DiagramBuilder()
    plant, wheels, support, params, visualizer = AddMobilePlant(
        builder, scenario.robot, scenario.drift_rate, scenario.lift_off_threshold, meshcat,
        scenario.model_error)
    state = plant.get_state_output_port()
    # What the controllers read (with sensor noise, if the scenario has it).
    measured = MeasuredState(builder, plant, scenario.model_error, scenario.control_period,
                             scenario.duration)
    robot = MobileRobot(params)
    kinematics = robot.kinematics
    h = scenario.control_period
    p = scenario.path
    trajectory = AddGivenOrNamed(builder, trajectory, "end_effector_trajectory",
                                 lambda: EndEffectorTrajectory(
                                     p0=tuple(p.start), speed=p.speed, amplitude_y=p.amplitude_y,
                                     rate_y=p.rate_y, amplitude_z=p.amplitude_z, rate_z=p.rate_z))
    if meshcat is not None:
        desired = [end_effector_path(t, tuple(p.start), p.speed, p.amplitude_y, p.rate_y,
                                     p.amplitude_z, p.rate_z)[0]
                   for t in np.arange(0.0, scenario.duration, scenario.log_period)]
        draw_path(meshcat, "desired", np.array(desired), DESIRED_COLOR)
        trail = builder.AddNamedSystem("end_effector_trail", PathTrail(
            meshcat, "actual", lambda x: kinematics(x[:plant.num_positions()])[0],
            plant.num_positions() + plant.num_velocities()))
        builder.Connect(state, trail.get_input_port())
    objectives, objective_names = AddObjectives(
        builder, objectives, lambda: MakeObjectiveSet(scenario), plant, measured,
        len(scenario.objectives), every_gradient=isinstance(scenario.controller,
                                                            (Rannc, HierarchicalQp)))
    builder.Connect(support.GetOutputPort("support_forces"),
                    objectives.GetInputPort("support_forces"))
    errors = builder.AddNamedSystem("task_space_error", TaskSpaceError(
        kinematics, plant.num_positions(), plant.num_velocities(), robot.reduced_speeds))
    builder.Connect(state, errors.GetInputPort("plant_state"))
    builder.Connect(trajectory.GetOutputPort("references"), errors.GetInputPort("references"))

    checks = [MakeLiftOffCheck(support, scenario.lift_off_check_period)]
    g = scenario.controller
    if isinstance(g, Rannc):
        chain = AddEgpmRanncChain(
            builder, g, plant, kinematics, measured, trajectory, objectives, robot.reduced_speeds,
            params.speed_limits, h, headings=[PHI], joints=robot.arm_positions,
            margin_model=robot.model(plant), rows=robot.task_rows(robot.num_reduced - 3),
            selector_name="reduced_speeds", roles=roles, resolver=resolver, planner=planner,
            controller=controller, block_sizes=null_blocks(robot.num_reduced - 3,
                                                           len(scenario.objectives)))
        controller, extra_logs = chain.controller, chain.logged
        checks += chain.checks
    elif isinstance(g, MultiPriority):
        controller, extra_logs, mp_info = _add_multipriority(
            builder, scenario, robot, measured, trajectory, resolver, controller)
        checks.append(LoopMarginCheck(
            robot.model(plant), None, plant, robot.reduced_speeds, robot.speed_names(), g.K, h,
            g.loop_margin_check_period))
    elif isinstance(g, HierarchicalQp):
        model = robot.model()  # the controller's: the nominal robot
        wheels_free = [np.inf, np.inf]  # the wheels' angles have no limits
        chain = AddHierarchicalQpController(
            builder, g, model, measured, trajectory, objectives, len(scenario.objectives), h,
            roles=roles, support_map=SupportForceMap(model.plant, params, scenario.drift_rate),
            limits=(list(params.effort_limits), list(params.speed_limits),
                    [-v for v in wheels_free] + list(params.arm_lower_limits),
                    wheels_free + list(params.arm_upper_limits)), controller=controller)
        controller, extra_logs = chain.controller, chain.logged
        checks += chain.checks
    else:
        chain = AddDlsGpmController(builder, g, robot.model(), measured,
                                    trajectory, objectives, objective_names, h, roles=roles,
                                    controller=controller, effort_limits=params.effort_limits)
        controller, extra_logs = chain.controller, chain.logged
    actuation = controller.GetOutputPort("actuation")
    ConnectActuation(builder, AppliedActuation(builder, actuation, scenario.model_error, h),
                     plant, wheels)

    logged = {
        **mobile_logged_ports(plant, wheels, support, actuation),
        "task_error": errors.GetOutputPort("position_error"),
        "task_velocity_error": errors.GetOutputPort("velocity_error"),
        "end_effector": errors.GetOutputPort("end_effector_position"),
        "x_d": trajectory.GetOutputPort("x_d"),
        "objectives": objectives.GetOutputPort("objectives"),
        "safety_margins": objectives.GetOutputPort("safety_margins"),
        **extra_logs,
    }
    if scenario.singularity_threshold > 0.0:
        checks.append(MakeSingularityCheck(plant, lambda zeta: kinematics(zeta)[1],
                                           scenario.singularity_threshold, "end-effector position",
                                           scenario.log_period))
    loggers = LogPorts(builder, logged, scenario.log_period, "log")
    # The position error comes from the logged state and x_d (the references
    # are evaluated at every step anyway), not from a Python callback a step.
    step_loggers = StepLogs(builder, {
        "state": state, "x_d": (trajectory.GetOutputPort("references"), 0, TASK_DIM),
        "objectives": objectives.GetOutputPort("objectives"),
        **mobile_step_ports(support, actuation), **MonitorStepPorts(plant, checks),
        **adaptation_step_port(controller)}, h)
    step_signals = {**MOBILE_STEP_SIGNALS,
                    "position_error": (errors.position_errors, ("state", "x_d"))}
    ExportOutputs(builder, {"plant_state": state, "actuation": actuation}, export)
    diagram = builder.Build()
    diagram.set_name(f"mobile_{scenario.controller.name}")
    info = mobile_info(plant, params, scenario.robot.initial_positions())
    info["objective_names"] = list(objective_names)
    info["task_error_meaning"] = "end-effector position error x - x_d (m)"
    info["lap_period"] = scenario.lap_period
    if isinstance(g, MultiPriority):
        info.update(mp_info)
    return BuiltDiagram(diagram, plant, loggers, initial_state(scenario), info,
                        checks, {"wheel_constraints": wheels, "support_forces": support,
                                 "controller": controller},
                        {"null_basis": (robot.num_reduced - 3, robot.num_reduced)}, visualizer,
                        step_loggers, step_signals, scenario=scenario)
