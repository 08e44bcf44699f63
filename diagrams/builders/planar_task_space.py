"""Seed 000's task-space methods on seed 001's planar arm, as a Drake diagram:
EGPM + fuzzy planner + RANNC, or the DLS-GPM baseline, on the paper's circle.

    TaskTrajectories ─► EgpmResolver ◄─ FuzzySelfMotionPlanner ◄─ SecondaryObjectives
                            │ x_E … J_E                                  ▲ plant state
                            ▼                                            │
                    AdaptiveNeuralController ──────────────► MultibodyPlant (planar arm)
                    (or DlsGpmController, fed by TaskTrajectories and SecondaryObjectives)

The same systems as diagrams.builders.mobile_control, wired by the same functions
(diagrams.builders.task_space_wiring), given the arm through
systems.models.planar_arm_model.PlanarArmModel (x = tip position, 2 rows; q̇ = v,
S̄ = I) and the port sizes n (joints) and m = 2. With n joints EGPM has n − 2
null directions, one per secondary objective: on the paper's 4 links,
manipulability and joint limits. The arm has no wheels and no support
forces: the tip-over objective, the support-force system and the lift-off
check are not built (tip_over is refused at load, in one line); the
objectives' support_forces input is left unconnected (no objective reads it).
"""

import numpy as np
from pydrake.systems.framework import DiagramBuilder

from diagrams.builders.planar import AddPlanarPlant
from diagrams.builders.roles import (PLANAR_DLS_GPM_ROLES, PLANAR_HIERARCHICAL_QP_ROLES,
                                     PLANAR_TASK_SPACE_ROLES)
from diagrams.builders.task_space_wiring import (AddDlsGpmController, AddEgpmRanncChain,
                                                 AddFixedArmLogs, AddGivenOrNamed,
                                                 AddHierarchicalQpController, AddObjectives,
                                                 CheckGivenSystems)
from diagrams.builders.uncertainty import AppliedActuation, MeasuredState
from diagrams.configs.hierarchical_qp import HierarchicalQp
from diagrams.configs.mobile_control import DlsGpm, Rannc
from diagrams.configs.planar_task_space import PlanarTaskSpaceScenario
from diagrams.loading.scenario_edits import check_scenario
from diagrams.loading.scenario_io import ScenarioError
from diagrams.running.simulate import BuiltDiagram, ExportOutputs
from systems.models.planar_arm_model import TASK_DIM, PlanarArmModel
from systems.objectives.objective_specs import ObjectiveModel, build_objectives
from systems.primitives.task_space_error import TaskSpaceError
from systems.trajectories.task_trajectories import TaskReferences, TaskTrajectories


def objective_model(scenario, model):
    """The arm's callables for the secondary objectives (no tip-over hook:
    building tip_over fails in one line)."""
    n = model.num_reduced
    return ObjectiveModel(
        num_reduced=n, kinematics=model.kinematics,
        jacobian_derivatives=model.jacobian_derivatives,
        joint_position_indices=list(range(n)), joint_reduced_indices=list(range(n)),
        joint_lower=list(scenario.joint_lower), joint_upper=list(scenario.joint_upper))


def role_sizes(scenario):
    """The symbols of diagrams.builders.roles.PLANAR_TASK_SPACE_ROLES (and
    PLANAR_DLS_GPM_ROLES) for this scenario: nx = 2 n plant state entries, n
    joints, m = 2 tip rows, n_s = n − 2 secondary objectives, n_c = 3 entries
    of the objectives' support_forces input (left unconnected on the arm)."""
    n = scenario.arm.num_links
    return {"nx": 2 * n, "n": n, "m": TASK_DIM, "n_s": len(scenario.objectives), "n_c": 3}


# The roles of each controller's diagram, by the controller's name.
CONTROLLER_ROLES = {Rannc.name: PLANAR_TASK_SPACE_ROLES, DlsGpm.name: PLANAR_DLS_GPM_ROLES,
                    HierarchicalQp.name: PLANAR_HIERARCHICAL_QP_ROLES}


def BuildPlanarTaskSpaceDiagram(scenario, meshcat=None, *, trajectory=None, resolver=None,
                                planner=None, controller=None, objectives=None, export=()):
    """Wires the scenario's controller (module doc) to the planar arm, with
    the task error, objectives and controller outputs logged.

    Args:
        scenario: a PlanarTaskSpaceScenario (checked here as a file is:
            ScenarioError).
        meshcat: not supported here (None).
        trajectory, resolver, planner, controller, objectives: systems used
            instead of the ones the scenario names, each with the ports of its
            role in diagrams.builders.roles.PLANAR_TASK_SPACE_ROLES (controller:
            !Rannc) or PLANAR_DLS_GPM_ROLES (controller: !DlsGpm, which has no
            planner or resolver), sizes by role_sizes, checked here (RoleError).
        export: as BuildPlanarDiagram's.
    Returns:
        a diagrams.running.simulate.BuiltDiagram.
    """
    if meshcat is not None:
        raise ScenarioError("kind 'planar_task_space': --meshcat is not supported yet")
    check_scenario(scenario, PlanarTaskSpaceScenario)
    roles = CONTROLLER_ROLES[scenario.controller.name]
    CheckGivenSystems({"trajectory": trajectory, "resolver": resolver, "planner": planner,
                       "controller": controller, "objectives": objectives}, roles,
                      lambda: role_sizes(scenario), scenario.controller.name)
    builder = DiagramBuilder()
    plant, _ = AddPlanarPlant(builder, scenario)
    n = plant.num_velocities()
    speeds = list(range(n))
    arm = scenario.arm.parameters()
    model = PlanarArmModel(arm)  # the controllers' model: the nominal arm
    h = scenario.control_period
    measured = MeasuredState(builder, plant, scenario.model_error, h, scenario.duration)
    c = scenario.path
    trajectory = AddGivenOrNamed(builder, trajectory, "task_trajectories",
                                 lambda: TaskTrajectories(TaskReferences(
                                     [TASK_DIM], [c.offset], [c.radius], [c.rate])))

    def objective_set():
        try:
            return build_objectives(scenario.objectives, objective_model(scenario, model))
        except ValueError as e:
            raise ScenarioError(f"field 'objectives': {e}") from None

    objectives, objective_names = AddObjectives(builder, objectives, objective_set, plant,
                                                measured, len(scenario.objectives),
                                                every_gradient=isinstance(scenario.controller,
                                                                          (Rannc, HierarchicalQp)))
    errors = builder.AddNamedSystem("task_space_error", TaskSpaceError(
        model.kinematics, n, n, speeds, task_dim=TASK_DIM))
    builder.Connect(plant.get_state_output_port(), errors.GetInputPort("plant_state"))
    builder.Connect(trajectory.GetOutputPort("references"), errors.GetInputPort("references"))

    g = scenario.controller
    if isinstance(g, Rannc):
        chain = AddEgpmRanncChain(
            builder, g, plant, model.kinematics, measured, trajectory, objectives, speeds,
            scenario.speed_limits, h, headings=[], joints=speeds,
            margin_model=PlanarArmModel(arm, plant),
            rows=["x", "y"] + [f"s{i + 1}" for i in range(n - TASK_DIM)],
            selector_name="joint_speeds", roles=roles, resolver=resolver, planner=planner,
            controller=controller)
    elif isinstance(g, HierarchicalQp):
        chain = AddHierarchicalQpController(
            builder, g, model, measured, trajectory, objectives, len(scenario.objectives), h,
            roles=roles, limits=(None, list(scenario.speed_limits), list(scenario.joint_lower),
                                 list(scenario.joint_upper)), controller=controller)
    else:
        chain = AddDlsGpmController(builder, g, model, measured, trajectory, objectives,
                                    objective_names, h, roles=roles, controller=controller)
    controller, logged, checks = chain.controller, chain.logged, chain.checks
    actuation = controller.GetOutputPort("actuation")
    builder.Connect(AppliedActuation(builder, actuation, scenario.model_error, h),
                    plant.get_actuation_input_port())

    loggers, step_loggers = AddFixedArmLogs(builder, scenario, plant, model, errors, trajectory,
                                            objectives, controller, logged, checks, TASK_DIM)
    ExportOutputs(builder, {"plant_state": plant.get_state_output_port(),
                            "actuation": actuation}, export)
    diagram = builder.Build()
    diagram.set_name(f"planar_{g.name}")
    info = {"link_lengths": list(scenario.arm.lengths),
            "objective_names": list(objective_names),
            "task_error_meaning": "end-effector position error x - x_d (m)"}
    return BuiltDiagram(diagram, plant, loggers, np.concatenate([scenario.q0, scenario.v0]),
                        info, checks, {"controller": controller, "objectives": objectives,
                                       **({"resolver": chain.resolver} if isinstance(g, Rannc)
                                          else {})},
                        step_loggers=step_loggers, scenario=scenario,
                        step_signals={"position_error": (errors.position_errors, ("state", "x_d"))})
