"""Seed 000's task-space chains, wired into a DiagramBuilder for any robot
with a model (the mobile manipulator, diagrams.builders.mobile_control; the planar
arm, diagrams.builders.planar_task_space):

  EGPM + fuzzy planner + RANNC   trajectory ─► EgpmResolver ◄─ FuzzySelfMotionPlanner ◄─ objectives
                                                   │ extended_task (x_E … J_E)
                                                   ▼
                                          AdaptiveNeuralController ─► actuation
  DLS-GPM                        trajectory, ∂w/∂q ─► DlsGpmController ─► actuation

The builders keep what is the robot's: the plant (wheel constraints and
support forces), the trajectory, the objectives, the loggers and the info.
Each system of a chain is the caller's when given (checked beforehand by
CheckGivenSystems against the roles of diagrams.builders.roles), else the config's.
"""

import typing

import numpy as np
from pydrake.systems.primitives import MatrixGain

from diagrams.running.logs import LogPorts
from diagrams.running.metrics import StepLogs
from diagrams.running.monitors import (LoopMarginCheck, MakeSingularityCheck,
                                       MonitorStepPorts)
from diagrams.builders.roles import RoleError, check_role, present_outputs
from diagrams.loading.scenario_io import ScenarioError
from systems.controllers.adaptive_neural_controller import AdaptiveNeuralController, effective_gains
from systems.controllers.neural_networks import NetworkInputs
from systems.controllers.dls_gpm_controller import DlsGpmController
from systems.resolvers.egpm_resolver import EgpmResolver
from systems.planners.fuzzy_self_motion_planner import FuzzySelfMotionPlanner
from systems.objectives.secondary_objectives import SecondaryObjectives


class TaskSpaceChain(typing.NamedTuple):
    """What AddEgpmRanncChain and AddDlsGpmController added."""

    controller: object  # its "actuation" output is the torques τ (N m)
    logged: dict  # {results key: output port}
    checks: list  # run checks (diagrams.running.monitors)
    resolver: object = None
    planner: object = None


def CheckGivenSystems(given, roles, sizes, controller_name):
    """Raises RoleError (one line) for a given system (role → system or None)
    whose role the controller's diagram lacks or whose ports do not fit
    `roles` (diagrams.builders.roles) for `sizes`, a callable returning the role
    symbols (called only when a system is given)."""
    given = {role: system for role, system in given.items() if system is not None}
    if not given:
        return
    sizes = sizes()
    for role, system in given.items():
        if role not in roles:
            raise RoleError(f"{role}: controller {controller_name!r} has no {role} "
                            f"role (roles: {', '.join(roles)})")
        check_role(roles[role], system, sizes)


def AddGivenOrNamed(builder, system, name, make):
    """`system` added to builder if given, else make() added as `name`."""
    if system is not None:
        return builder.AddSystem(system)
    return builder.AddNamedSystem(name, make())


def AddObjectives(builder, objectives, make_set, plant, measured, num_objectives,
                  every_gradient=False):
    """The given objectives system, or a SecondaryObjectives over make_set()
    (an ObjectiveSet) added as "secondary_objectives", its plant_state input
    connected to `measured`; returns (system, names of its n_s objectives:
    the given system's objective_names, else objective_1 …). every_gradient:
    the diagram reads all gradients every step (the EGPM chain), so the
    values come from the same evaluation."""
    if objectives is None:
        objective_set = make_set()
        objectives = builder.AddNamedSystem("secondary_objectives", SecondaryObjectives(
            objective_set, plant.num_positions(), plant.num_velocities(),
            values_from_evaluation=every_gradient))
        names = objective_set.names
    else:
        names = getattr(objectives, "objective_names",
                        [f"objective_{i + 1}" for i in range(num_objectives)])
        objectives = builder.AddSystem(objectives)
    builder.Connect(measured, objectives.GetInputPort("plant_state"))
    return objectives, names


def AddEgpmRanncChain(builder, config, plant, kinematics, measured, trajectory, objectives,
                      speeds, speed_limits, h, *, headings, joints, margin_model, rows,
                      selector_name, roles, resolver=None, planner=None, controller=None,
                      block_sizes=None):
    """Adds the EGPM resolver, fuzzy planner and RANNC (Rannc `config`'s, or
    the given ones), a selector of the reduced speeds q̇, their connections
    and the discrete-loop margin check.

    Args:
        plant: the MultibodyPlant (nq positions, nv velocities).
        kinematics: ζ (nq,) → (x (m,), J (m×n)), the main task in m, rad.
        measured: the plant state output the controllers read (nq + nv).
        trajectory: a system with the output references = [x_d; ẋ_d; ẍ_d]
            (3 m: m, m/s, m/s²).
        objectives: a system with outputs safety_margins (n_s), objective_gradients (n_s·n).
        speeds: indices of q̇'s n entries among the plant velocities.
        speed_limits: q̇_max (n, rad/s or m/s); the planner shares out
            config.self_motion_speed_scale of them.
        h: control period (s).
        headings, joints: position indices the "normalised" network inputs
            take as (cos, sin) and as they are.
        margin_model: the robot's model on `plant`, for LoopMarginCheck.
        rows: names of the n rows of x_E.
        selector_name: name of the q̇ selector (a MatrixGain).
        roles: the diagram's roles (diagrams.builders.roles); their optional outputs
            the systems have are logged.
        block_sizes: the null directions m_si of each objective (Σ = n − m;
            default: one each).
    Returns:
        a TaskSpaceChain (logged: each role's optional outputs, x_E, x_Ed, q̇_s).
    """
    g = config
    nq, nv = plant.num_positions(), plant.num_velocities()
    n = len(speeds)
    num_objectives = objectives.GetOutputPort("objective_gradients").size() // n
    selection = np.zeros((n, nq + nv))
    selection[np.arange(n), nq + np.asarray(speeds)] = 1.0
    select = builder.AddNamedSystem(selector_name, MatrixGain(selection))
    builder.Connect(measured, select.get_input_port())
    limits = g.self_motion_speed_scale * np.asarray(speed_limits, float)
    planner = AddGivenOrNamed(builder, planner, "fuzzy_self_motion_planner",
                              lambda: FuzzySelfMotionPlanner(g.planner_weights, -limits, limits,
                                                             distribution=g.planner_distribution))
    for name in ("safety_margins", "objective_gradients"):
        builder.Connect(objectives.GetOutputPort(name), planner.GetInputPort(name))
    builder.Connect(select.get_output_port(), planner.GetInputPort("joint_speeds"))
    resolver = AddGivenOrNamed(builder, resolver, "egpm_resolver", lambda: EgpmResolver(
        kinematics, block_sizes or [1] * num_objectives, nq, nv, speeds, h,
        g.null_space_continuity,
        xddot_sd_filter_time_constant=g.xddot_sd_filter_time_constant))
    builder.Connect(measured, resolver.GetInputPort("plant_state"))
    builder.Connect(trajectory.GetOutputPort("references"), resolver.GetInputPort("references"))
    builder.Connect(planner.GetOutputPort("self_motion_velocities"),
                    resolver.GetInputPort("self_motion_velocities"))
    builder.Connect(objectives.GetOutputPort("objective_gradients"),
                    resolver.GetInputPort("objective_gradients"))
    inputs = None if g.inputs == "paper" else NetworkInputs.normalised(
        nq, speeds, headings, joints, speed_limits, g.velocity_scale, g.acceleration_scale)
    controller = AddGivenOrNamed(builder, controller, "rannc", lambda: AdaptiveNeuralController(
        nq, speeds, g.num_hidden, g.Lambda, g.K_P, g.K_I, g.K, g.gamma, g.weight_scale, g.seed,
        h, boundary_layer=g.boundary_layer, adapt=g.adapt, inputs=inputs, sigma=g.sigma,
        adaptation=g.adaptation))
    builder.Connect(measured, controller.GetInputPort("plant_state"))
    builder.Connect(resolver.GetOutputPort("extended_task"),
                    controller.GetInputPort("extended_task"))
    check = LoopMarginCheck(margin_model, resolver, plant, speeds, rows,
                            effective_gains(g.K_P, g.K, g.boundary_layer), h,
                            g.loop_margin_check_period)
    logged = {
        **present_outputs(roles["resolver"], resolver),
        "x_E": resolver.GetOutputPort("x_E"),
        "x_Ed": resolver.GetOutputPort("x_Ed"),
        "self_motion_velocities": planner.GetOutputPort("self_motion_velocities"),
        **present_outputs(roles["planner"], planner),
        **present_outputs(roles["controller"], controller),
    }
    return TaskSpaceChain(controller, logged, [check], resolver, planner)


def adaptation_step_port(controller):
    """{"adaptation_gain": port} for a controller that has RANNC's output of
    that name (logged every control step for the metrics), else {}."""
    if controller.HasOutputPort("adaptation_gain"):
        return {"adaptation_gain": controller.GetOutputPort("adaptation_gain")}
    return {}


def AddDlsGpmController(builder, config, model, measured, trajectory, objectives,
                        objective_names, h, *, roles, controller=None, effort_limits=None):
    """Adds the DLS-GPM controller (DlsGpm `config`'s on `model`, or the
    given one) and connects it: plant state, the trajectory's references
    [x_d; ẋ_d; ẍ_d] (m, m/s, m/s²) and the gradient ∂w/∂q (n) of the objective config.objective.

    Args:
        objective_names: the names of the objectives' rows (the gradient's
            output is "<name>_gradient").
        h: control period (s).
        roles: the diagram's roles; the controller's optional outputs it has are logged.
        effort_limits: the plant's |τ| bounds (n, N m) for the integral's
            anti-windup, or None (no limits).
    Raises:
        ScenarioError naming controller.objective if it is not an objective,
        RoleError if the objectives lack its gradient output.
    """
    d = config
    controller = AddGivenOrNamed(builder, controller, "dls_gpm", lambda: DlsGpmController(
        model, alpha=d.alpha, K_D=d.K_D, K_P=d.K_P, delta=d.delta, lambda_max=d.lambda_max,
        K_N=d.K_N, control_period=h, K_I=d.K_I or 0.0, effort_limits=effort_limits))
    if d.objective not in objective_names:
        raise ScenarioError(f"field 'controller.objective': {d.objective!r} is not one of the "
                            f"objectives ({', '.join(objective_names)})")
    gradient = f"{d.objective}_gradient"
    if not objectives.HasOutputPort(gradient):
        raise RoleError(f"objectives: no output port {gradient!r} (controller.objective is "
                        f"{d.objective!r})")
    builder.Connect(objectives.GetOutputPort(gradient),
                    controller.GetInputPort("objective_gradient"))
    builder.Connect(measured, controller.GetInputPort("plant_state"))
    builder.Connect(trajectory.GetOutputPort("references"), controller.GetInputPort("references"))
    return TaskSpaceChain(controller, present_outputs(roles["controller"], controller), [])


def AddHierarchicalQpController(builder, config, model, measured, trajectory, objectives,
                                num_objectives, h, *, roles, limits, support_map=None,
                                controller=None):
    """Adds the hierarchical QP controller (HierarchicalQp `config`'s on
    `model`, or the given one) and connects it: plant state, the
    trajectory's references [x_d; ẋ_d; ẍ_d] and the objectives' gradients
    (n_s·n); with a RelaxationCheck (diagrams.running.monitors) on its
    qp_relaxation output.

    Args:
        num_objectives: n_s, the objectives' rows.
        h: control period (s).
        roles: the diagram's roles; the controller's optional outputs it has are logged.
        limits: (effort (n, N m), speed (n), position lower (n), upper (n)),
            the robot's, used where the config gives none (INF: none).
        support_map: the affine support-force map (systems.objectives.support_force_map)
            on a robot with wheels, else None.
    """
    from diagrams.running.monitors import RelaxationCheck
    from systems.controllers.hierarchical_qp_controller import HierarchicalQpController
    g = config
    effort, speed, lower, upper = limits
    alpha, weights = g.gains_of(num_objectives)
    controller = AddGivenOrNamed(builder, controller, "hierarchical_qp", lambda: (
        HierarchicalQpController(
            model, num_objectives, K_P=g.K_P, K_D=g.K_D, objective_gains=alpha,
            objective_rate=g.objective_rate, damping_gain=g.damping_gain,
            effort_limits=list(g.effort_limits) or effort, speed_limits=speed, q_lower=lower,
            q_upper=upper, position_horizon=g.position_horizon, support_map=support_map,
            N_min=g.min_support_force, priorities=g.priorities, weights=weights,
            regularization=g.regularization, control_period=h,
            lower_regularization=g.lower_regularization, K_I=list(g.K_I) or 0.0)))
    builder.Connect(measured, controller.GetInputPort("plant_state"))
    builder.Connect(trajectory.GetOutputPort("references"), controller.GetInputPort("references"))
    builder.Connect(objectives.GetOutputPort("objective_gradients"),
                    controller.GetInputPort("objective_gradients"))
    checks = []
    if controller.HasOutputPort("qp_relaxation"):
        checks.append(RelaxationCheck(controller.GetOutputPort("qp_relaxation"), (
            controller.GetOutputPort("predicted_support_forces")
            if controller.HasOutputPort("predicted_support_forces") else None)))
    return TaskSpaceChain(controller, present_outputs(roles["controller"], controller), checks)


def AddFixedArmLogs(builder, scenario, plant, model, errors, trajectory, objectives,
                    controller, logged, checks, task_dim):
    """The loggers of a fixed-base arm's task-space diagram (the planar arm,
    a URDF arm): the state, τ, the task errors, x_d, the objectives and
    `logged` (the chain's ports) every log period; the state, x_d, τ, the
    objectives, the checks' signals and RANNC's adaptation gain every control
    step (the position error comes from the state and x_d). With the
    scenario's singularity_threshold > 0 a singularity check of the main task
    is appended to `checks` first. Returns (loggers, step_loggers)."""
    state, actuation = plant.get_state_output_port(), controller.GetOutputPort("actuation")
    logged = {"state": state, "tau": actuation,
              "task_error": errors.GetOutputPort("position_error"),
              "task_velocity_error": errors.GetOutputPort("velocity_error"),
              "end_effector": errors.GetOutputPort("end_effector_position"),
              "x_d": trajectory.GetOutputPort("x_d"),
              "objectives": objectives.GetOutputPort("objectives"),
              "safety_margins": objectives.GetOutputPort("safety_margins"), **logged}
    if scenario.singularity_threshold > 0.0:
        checks.append(MakeSingularityCheck(plant, lambda q: model.kinematics(q)[1],
                                           scenario.singularity_threshold,
                                           "end-effector position", scenario.log_period))
    loggers = LogPorts(builder, logged, scenario.log_period, "log")
    step_loggers = StepLogs(builder, {
        "state": state, "x_d": (trajectory.GetOutputPort("references"), 0, task_dim),
        "tau": actuation, "objectives": objectives.GetOutputPort("objectives"),
        **MonitorStepPorts(plant, checks), **adaptation_step_port(controller)},
        scenario.control_period)
    return loggers, step_loggers
