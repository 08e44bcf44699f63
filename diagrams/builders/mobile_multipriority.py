"""Seed 001's multi-priority resolver and controllers on the mobile
manipulator (issue #15, item 2): `controller: !MultiPriority {…}` of a
mobile_control scenario (diagrams.builders.mobile_control wires the plant, the
objectives, the logs and the checks around what this module adds).

    EndEffectorTrajectory ─┐ x_d (3) ┌─ targets w_id (k)
                           ▼         ▼
                    Multiplexer (x_d, ẋ_d, ẍ_d of 3 + k rows)
                           │
                           ▼
     plant state ─► MultiPriorityResolver ──► MultiPriorityController ──► τ (5)
                    (ObjectiveTasks: x_E, w_i)   (ReducedRegressor Ȳ_b â)

Everything is in the reduced speeds q̇ = [φ̇_L, φ̇_R, q̇1, q̇2, q̇3] (ζ̇ = S̄(ζ) q̇):
the tasks' Jacobians are J = J_ζ S̄ (end effector) and ∂w_i/∂q (objectives),
s = q̇ − q̇_r, and the regressor is S̄ᵀ Y of the plant's tree in the base
parameters of the reduced dynamics (systems.models.reduced_regressor).

Choices (ours; issue #15 leaves them open):

- **Objective rows.** Each secondary objective w_i is one task row, below
  the end effector, in the scenario's `objectives` order (the shipped runs:
  tip-over w2, then manipulability w1), with ẇ_ic = Λ_i (w_id − w_i) and a
  constant target w_id (systems.resolvers.objective_tasks). The tip-over target is
  w2d = 0, the maximum (all three wheels equally loaded): w2 ≤ 0, so the row
  always commands raising w2. The manipulability target lies above what the
  arm reaches, so that row always raises w1 too.
- **Damped rows.** ∂w/∂q vanishes where w is stationary (both objectives
  are at ζ = 0, the start): an objective row is a task singularity there.
  Each objective row uses the damped pseudo-inverse J̃ᵀ(J̃J̃ᵀ + λ_i²)⁻¹
  (λ_i > 0 is required), which bounds its speed by Λ_i |w_id − w_i| / (2 λ_i),
  and (recursive resolver) the same damped inverse in its null-space
  projector, N_i = N_{i−1} − J̃_i^♯ J̃_i: a row that fades as its gradient
  vanishes then frees the rows below it continuously. With the paper's exact
  J̃_i^† J̃_i the projector jumps there (J̃/|J̃| is undefined at J̃ = 0): the
  first nonlinear run went unstable at t = 5.79 s, q̇_r growing ×2 a step,
  as the arm passed q_a ≈ 0 where ∂w2/∂q vanishes. (Chiaverini's form keeps
  its exact projector of the stacked higher rows.) The end-effector task
  stays exact (J_1 q̇_r = ẋ_1c, which Theorem 2 needs).
- **Gains** (the shipped runs). K_j = 20 s⁻¹ · M̄_jj(ζ = 0), rounded:
  [6.5, 6.5, 21.5, 21.5, 2] N m s, so that the s-loop (M̄ ṡ = −K s, modes
  10–127 s⁻¹ at ζ = 0) is at least twice as fast as the end-effector task
  (Λ_1 = 5 s⁻¹, the paper's). Held over h = 1 ms that loop is stable while
  2 / (h μ_max(K^½ M̄⁻¹ K^½)) > 1: 15.8 at ζ = 0, and 15.79 the lowest along
  the shipped runs (the LoopMarginCheck, meta.metrics.min_loop_margin). k1 = 1 N/m
  (seed 001's default; 20 changes the adaptive run's late error by 5 %).
- **Γ = γ I** over the base parameters (they mix kg, kg m and kg m², and
  several barely move the torque, so a per-column normalisation gives those
  huge gains): the adaptation's torque-space stiffness Ȳ Γ Ȳᵀ = γ Ȳ Ȳᵀ weighs
  each parameter by how much it moves the torque. γ = 1 is the largest of
  0.1, 0.3, 1, 3 with which the adaptive run stays on its wheels: with 3 the
  estimates' start transient (the robot at rest, the path already moving)
  lifts the castor at 0.085 s. The adaptation's slowest oscillation at γ = 1,
  sqrt(λ_max(M̄⁻¹ γ Ȳ Ȳᵀ)) ≈ 43 s⁻¹ along the run, is far inside the 1 kHz
  sampling (ω h ≈ 0.04).
- **Objective rows.** Λ_2 = 0.2 s⁻¹ and λ_2 = 300 N²/rad for w2 (|∂w2/∂q|
  projected into the end effector's null space is 100–400 N²/rad along the
  path; λ_2 = 2000 left w2 where it was, mean −4587 N² over 8–12 s against
  −2967 N²), Λ_3 = 1 s⁻¹, λ_3 = 0.05, target 0.2 for w1.
"""

import numpy as np
from pydrake.systems.primitives import ConstantVectorSource, Demultiplexer, Multiplexer

from diagrams.builders.mobile_robot import MobileRobot
from diagrams.configs.multipriority import TASK_DIM
from systems.controllers.multipriority_controller import MultiPriorityController
from systems.models.nonholonomic_kinematics import (fill_reduced_velocity_matrix,
                                                    reduced_velocity_matrix_rate_times)
from systems.models.reduced_regressor import ReducedRegressor
from systems.models.rigid_body_tree import TreeModel
from systems.models.tree_regressor import inertial_parameters
from systems.objectives.support_forces import quasi_static_support_forces, support_matrix
from systems.plants.mobile_manipulator import ARM, WHEELS
from systems.resolvers.multipriority_resolver import MultiPriorityResolver
from systems.resolvers.objective_tasks import ObjectiveTasks

# q̇ = [φ̇_L, φ̇_R, q̇1, q̇2, q̇3] are these entries of the reference robot's velocity
# vector ζ̇ (any arm: MobileRobot.reduced_speeds, 3 … nζ − 1).
REDUCED_SPEEDS = [WHEELS.start, WHEELS.start + 1, ARM.start, ARM.start + 1, ARM.start + 2]


def MakeMobileRegressor(params):
    """The ReducedRegressor of the robot's data (its nominal plant's tree,
    S̄ and Ṡ̄ of its wheels; any arm) and the base parameters a of that data."""
    robot = MobileRobot(params)
    model = robot.model()
    r, b = float(params.wheel_radius), float(params.half_track)
    tree = TreeModel(model.plant)
    regressor = ReducedRegressor(
        tree, lambda zeta, out: fill_reduced_velocity_matrix(zeta[2], r, b, out),
        lambda zeta, qdot, w, out: reduced_velocity_matrix_rate_times(zeta[2], qdot, w, r, b,
                                                                       out),
        robot.num_reduced)
    names = regressor.name_parameters(model.plant.GetVelocityNames(
        add_model_instance_prefix=False))
    return regressor, regressor.parameters(inertial_parameters(tree)), names


def MakeMobileMultiPriorityResolver(scenario, objective_set):
    """The MultiPriorityResolver of the scenario: the end effector (closed
    form), then the objectives of objective_set (an ObjectiveSet, priority
    order) with the quasi-static support forces; ports as
    diagrams.builders.roles.MOBILE_MULTIPRIORITY_ROLES["resolver"]."""
    params = scenario.robot.parameters()
    robot = MobileRobot(params)
    g = scenario.controller
    centre_of_mass = robot.centre_of_mass
    C_inv = np.linalg.inv(support_matrix(params.contact_points))

    def support_forces(zeta):  # N_qs(ζ)
        return quasi_static_support_forces(centre_of_mass(zeta)[0], centre_of_mass.mass,
                                           params.gravity, C_inv)

    tasks = ObjectiveTasks(robot.kinematics, TASK_DIM, objective_set.objectives,
                           robot.num_reduced, support_forces)
    rows = [g.objective_rows[name] for name in objective_set.names]
    return MultiPriorityResolver(
        tasks, tasks.dims, [g.Lambda] + [row.gain for row in rows], robot.num_reduced,
        damping=[0.0] + [row.damping for row in rows], method=g.resolver,
        projector_damping=[0.0] + [row.damping for row in rows] if g.resolver == "recursive"
        else None, num_positions=robot.num_positions)


def MakeMobileMultiPriorityController(scenario, num_objectives):
    """The MultiPriorityController of the scenario (Theorem 1 or 2), for a
    resolver of the end effector and `num_objectives` objective rows, and
    (a, parameter names); ports as
    diagrams.builders.roles.MOBILE_MULTIPRIORITY_ROLES["controller"]."""
    g = scenario.controller
    params = scenario.robot.parameters()
    robot = MobileRobot(params)
    regressor, a_true, names = MakeMobileRegressor(params)
    Gamma = np.full(regressor.num_parameters, g.gamma)
    controller = MultiPriorityController(
        regressor, a_true, g.initial_estimate_scale * a_true, g.K, g.k1, Gamma, TASK_DIM,
        scenario.control_period, mode=g.mode, num_positions=robot.num_positions,
        reduced_speeds=robot.reduced_speeds, num_task_rows=TASK_DIM + num_objectives)
    return controller, a_true, names


def AddTaskReferences(builder, trajectory, targets):
    """The resolver's references [x_d; w_d; ẋ_d; 0; ẍ_d; 0] (3 (3 + k)): the
    end-effector path of `trajectory` (its `references` [x_d; ẋ_d; ẍ_d], split
    by a Demultiplexer) stacked by a Multiplexer with the constant objective
    targets w_d (ẇ_d = ẅ_d = 0); returns the multiplexer's output port."""
    k = len(targets)
    path = builder.AddNamedSystem("path_references", Demultiplexer([TASK_DIM] * 3))
    builder.Connect(trajectory.GetOutputPort("references"), path.get_input_port())
    mux = builder.AddNamedSystem("stacked_references", Multiplexer([TASK_DIM, k] * 3))
    for i, (name, value) in enumerate((("x_d", targets), ("xdot_d", np.zeros(k)),
                                       ("xddot_d", np.zeros(k)))):
        source = builder.AddNamedSystem(f"objective_{name}",
                                        ConstantVectorSource(np.asarray(value, dtype=float)))
        builder.Connect(path.get_output_port(i), mux.get_input_port(2 * i))
        builder.Connect(source.get_output_port(), mux.get_input_port(2 * i + 1))
    return mux.get_output_port()
