"""The mobile manipulator under task-space control (kind `mobile_control`, seed 000):
the !Rannc and !DlsGpm controller configs, the scenario and its checks
(diagrams.builders.mobile_control builds it)."""

import dataclasses as dc
import typing

import numpy as np

from diagrams.configs.hierarchical_qp import HierarchicalQp
from diagrams.configs.mobile import MobileRun
from diagrams.configs.multipriority import MultiPriority
from diagrams.loading.scenario_io import (ScenarioError, require_at_most, require_choice,
                                          require_length, require_nonnegative, require_positive)
from systems.controllers.adaptive_neural_controller import ADAPTATION_LAWS
from systems.controllers.dls_gpm_controller import (PAPER_ALPHA, PAPER_DELTA, PAPER_K_D, PAPER_K_P,
                                                    PAPER_LAMBDA_MAX)
from systems.models.closed_form_kinematics import ClosedFormKinematics
from systems.models.mobile_arm_model import MobileArmModel
from systems.objectives.objective_specs import (OBJECTIVE_SPECS, ManipulabilitySpec, ObjectiveSpec,
                                                TipOverSpec, check_objective_specs)
from systems.planners.fuzzy_self_motion_planner import DISTRIBUTIONS
from systems.plants.mobile_manipulator import NUM_POSITIONS, NUM_REDUCED
from systems.primitives.small_linalg import smallest_singular_value
from systems.resolvers.egpm import NULL_SPACE_CONTINUITY
from systems.trajectories.end_effector_trajectory import EndEffectorPath

NETWORK_INPUTS = ("paper", "normalised")
# The objectives diagrams.builders.mobile_control.objective_model gives the
# reference robot what they need for
# (obstacle_distance needs critical points and obstacles, which it has not).
ROBOT_OBJECTIVES = ("manipulability", "tip_over", "joint_limits")
# N_h above this is refused (ours: 10 000 hidden units are 1.5 million weights).
MAX_HIDDEN = 10_000


@dc.dataclass
class Rannc:
    """EGPM + fuzzy self-motion planner + the robust adaptive neural-network
    controller (paper Sec. IV), with the paper's gains."""

    name: typing.ClassVar[str] = "rannc"  # of the controller system and the diagram
    # N_h, hidden units of each of the five networks.
    num_hidden: int = 200
    # Diagonals of Λ (1/s), K_P, K_I, K (robust sign term), five entries each.
    Lambda: list[float] = dc.field(default_factory=lambda: [2.0] * 5)
    K_P: list[float] = dc.field(default_factory=lambda: [25.0] * 5)
    K_I: list[float] = dc.field(default_factory=lambda: [10.0] * 5)
    K: list[float] = dc.field(default_factory=lambda: [10.0] * 5)
    # Γ of Eq. 28, every weight and threshold.
    gamma: float = 0.01
    # Eq. 28's step: "gradient" (as printed, θ̇ = −Γ r_k ∂ĥ_k/∂θ) or
    # "normalised" (ours: divided by 1 + ‖∂ĥ_k/∂θ‖², so the integral gain the
    # adaptation adds stays below Γ whatever the inputs).
    adaptation: str = "gradient"
    # σ of a σ-modification −Γσ(θ − θ_0) towards the initial weights (ours;
    # 0: none, as printed).
    sigma: float = 0.0
    # Initial weights uniform in ±weight_scale, from this seed (ours: the paper
    # says "small, random").
    weight_scale: float = 0.05
    seed: int = 0
    # φ of a boundary layer replacing sgn(r) by a saturation (0: sgn, as printed).
    boundary_layer: float = 0.0
    # False freezes the weights (Eq. 28 off).
    adapt: bool = True
    # The networks' inputs: "paper" (x_in = [ζ, q̇, x_Ed, ẋ_Ed, ẍ_Ed], raw) or
    # "normalised" (ours: heading as cos/sin, platform position, wheel angles
    # and x_Ed left out, q̇ over the speed limits, ẋ_Ed and ẍ_Ed over the
    # scales below; systems.controllers.neural_networks.NetworkInputs).
    inputs: str = "paper"
    # Scales of ẋ_Ed (m/s or rad/s) and ẍ_Ed (m/s² or rad/s²) in "normalised".
    velocity_scale: float = 1.0
    acceleration_scale: float = 1.0
    # EGPM null-space blocks: "procrustes" (continuous, ours) or "raw_svd" (paper).
    null_space_continuity: str = "procrustes"
    # a_si, the fuzzy planner's task weights (paper: 0.5, 0.5).
    planner_weights: list[float] = dc.field(default_factory=lambda: [0.5, 0.5])
    # The planner distributes this fraction of the robot's joint-speed limits
    # (1: the limits themselves, as in the paper; ours to lower).
    self_motion_speed_scale: float = 1.0
    # Eq. 18: "as_printed" (k_sij the joint's share of the headroom, times
    # ∂w_i/∂q_j, no division), "per_joint" (ours: k_sij divided by
    # |∂w_i/∂q_j|, so the self-motion is sgn(∂w/∂q) times a share of the
    # headroom) or "gradient" (ours: one gain per task, q̇_si = k_si ∂w_i/∂qᵀ
    # keeps the gradient's direction; systems.planners.fuzzy_self_motion_planner).
    planner_distribution: str = "per_joint"
    # T_f (s) of a first-order filter on ẍ_sd, the backward difference of ẋ_sd
    # (0: the raw difference at the control rate, as printed).
    xddot_sd_filter_time_constant: float = 0.0
    # How often the discrete-loop margin of RANNC is evaluated along the run
    # (s; it is also evaluated at t = 0). A margin below 1 is a warning in meta.
    loop_margin_check_period: float = 0.01

    def validate(self, field, num_objectives, num_reduced=NUM_REDUCED):
        """ScenarioError naming `field`.<name>, with num_objectives secondary
        objectives and num_reduced rows of x_E (the robot's reduced speeds)."""
        require_positive(f"{field}.num_hidden", self.num_hidden)
        require_at_most(f"{field}.num_hidden", self.num_hidden, MAX_HIDDEN)
        require_nonnegative(f"{field}.seed", self.seed)
        for name in ("Lambda", "K_P", "K_I", "K"):
            require_length(f"{field}.{name}", getattr(self, name), num_reduced)
            require_positive(f"{field}.{name}", getattr(self, name))
        require_positive(f"{field}.gamma", self.gamma)
        require_choice(f"{field}.adaptation", self.adaptation, ADAPTATION_LAWS)
        require_nonnegative(f"{field}.sigma", self.sigma)
        require_positive(f"{field}.weight_scale", self.weight_scale)
        require_nonnegative(f"{field}.boundary_layer", self.boundary_layer)
        require_choice(f"{field}.inputs", self.inputs, NETWORK_INPUTS)
        require_positive(f"{field}.velocity_scale", self.velocity_scale)
        require_positive(f"{field}.acceleration_scale", self.acceleration_scale)
        require_choice(f"{field}.null_space_continuity", self.null_space_continuity,
                       NULL_SPACE_CONTINUITY)
        require_length(f"{field}.planner_weights", self.planner_weights, num_objectives)
        require_positive(f"{field}.planner_weights", self.planner_weights)
        require_positive(f"{field}.self_motion_speed_scale", self.self_motion_speed_scale)
        require_choice(f"{field}.planner_distribution", self.planner_distribution,
                       DISTRIBUTIONS)
        require_nonnegative(f"{field}.xddot_sd_filter_time_constant",
                            self.xddot_sd_filter_time_constant)
        require_positive(f"{field}.loop_margin_check_period", self.loop_margin_check_period)


@dc.dataclass
class DlsGpm:
    """The DLS model-based controller with classic GPM (Eqs. 32, 33), with the
    paper's gains (systems.controllers.dls_gpm_controller)."""

    name: typing.ClassVar[str] = "dls_gpm"  # of the controller system and the diagram
    # α, gradient-projection gain on ∂w2/∂q.
    alpha: float = PAPER_ALPHA
    # Diagonals of K_D (1/s) and K_P (1/s²).
    K_D: list[float] = dc.field(default_factory=lambda: [PAPER_K_D] * 3)
    K_P: list[float] = dc.field(default_factory=lambda: [PAPER_K_P] * 3)
    # δ, σ_min threshold of the damping, and λ_max.
    delta: float = PAPER_DELTA
    lambda_max: float = PAPER_LAMBDA_MAX
    # K_N of our null-space velocity term (I − J^#J) K_N (q̇_dls − q̇); 0: the
    # printed law.
    K_N: float = 0.0
    # Diagonal of our integral gain K_I (1/s³) on the task error, one entry per
    # end-effector row, with conditional integration as anti-windup
    # (systems.controllers.dls_gpm_controller); [] (the default): none, the printed law.
    K_I: list[float] = dc.field(default_factory=list)
    # The secondary objective whose gradient the GPM climbs, one of the
    # scenario's `objectives` (the paper's: tip_over, w2).
    objective: str = "tip_over"

    def validate(self, field, num_objectives, num_reduced=NUM_REDUCED, task_dim=3):
        """ScenarioError naming `field`.<name>, for task_dim end-effector rows."""
        require_nonnegative(f"{field}.alpha", self.alpha)
        for name in ("K_D", "K_P"):
            require_length(f"{field}.{name}", getattr(self, name), task_dim)
            require_positive(f"{field}.{name}", getattr(self, name))
        require_positive(f"{field}.delta", self.delta)
        require_nonnegative(f"{field}.lambda_max", self.lambda_max)
        require_nonnegative(f"{field}.K_N", self.K_N)
        if self.K_I:
            require_length(f"{field}.K_I", self.K_I, task_dim)
            require_nonnegative(f"{field}.K_I", self.K_I)


@dc.dataclass
class MobileControlScenario(MobileRun):
    """A task-space run of the mobile manipulator, each field overridable
    (the common fields are MobileRun's)."""

    kind: str = "mobile_control"
    duration: float = 20.0
    # Desired end-effector path.
    path: EndEffectorPath = dc.field(default_factory=EndEffectorPath)
    # The controller, its gains (and chain): !Rannc (EGPM + fuzzy planner +
    # RANNC), !DlsGpm (the baseline), !MultiPriority (seed 001's resolver and
    # Theorem 1 or 2) or !HierarchicalQp (the QP peer).
    controller: typing.Union[Rannc, DlsGpm, MultiPriority, HierarchicalQp] = dc.field(
        default_factory=Rannc)
    # Secondary objectives, in order (EGPM gives each one null direction;
    # MultiPriority one task row each, in this priority order):
    # specs of systems.objectives.objective_specs.ObjectiveSpec, with their parameters.
    objectives: list[ObjectiveSpec] = dc.field(default_factory=lambda: [
        ManipulabilitySpec(w1_safe=0.1), TipOverSpec()])
    # An end-effector Jacobian J (3×5) whose smallest singular value falls below
    # this is singular: refused at the start, a `singularity` event during the
    # run (checked every log_period; 0: no check).
    singularity_threshold: float = 0.01
    # The period (s) of a repeated path (speed 0, ω_y T and ω_z T multiples of
    # 2π): the metrics then give the RMS error of each lap. 0: not repeated.
    lap_period: float = 0.0

    def validate(self):
        self.validate_run()
        require_length("path.start", self.path.start, 3)
        check_lap_period(self.lap_period, self.path)
        n = self.robot.num_reduced()
        if not self.robot.has_arm:
            specs = check_scenario_objectives(self.objectives, n - 3, "null direction",
                                              ROBOT_OBJECTIVES, "this robot")
            self.controller.validate("controller", len(self.objectives))
        else:  # n − 3 null directions shared among 1 … n − 3 objectives
            if not 1 <= len(self.objectives) <= n - 3:
                raise ScenarioError(f"field 'objectives' must list 1 to {n - 3} objectives "
                                    f"(the arm's null directions), got {len(self.objectives)}")
            specs = check_scenario_objectives(self.objectives, len(self.objectives),
                                              "entry", ROBOT_OBJECTIVES, "this robot")
            self.controller.validate("controller", len(self.objectives), num_reduced=n)
        check_controller_objective(self.controller, specs)
        if isinstance(self.controller, MultiPriority):
            self.controller.check_rows("controller", [spec.name for spec in specs])
        require_nonnegative("singularity_threshold", self.singularity_threshold)
        check_start(self)


def check_scenario_objectives(objectives, count, per, available, robot):
    """The scenario's objectives as ObjectiveSpecs; ScenarioError naming the
    objectives field unless they are `count` (one per `per`, e.g. "null
    direction") valid specs of distinct names, each in `available` (on
    `robot`, e.g. "this robot") with positive parameters."""
    if len(objectives) != count:
        raise ScenarioError(f"field 'objectives' must list {count} objectives (one per {per}), "
                            f"got {len(objectives)}")
    try:
        specs = check_objective_specs(objectives)
    except ValueError as e:
        raise ScenarioError(f"field 'objectives': {e}") from None
    for k, spec in enumerate(specs):
        if spec.name not in available:
            raise ScenarioError(f"field 'objectives[{k}]': !{type(spec).__name__} is not "
                                f"available on {robot} (one of " + ", ".join(
                                    f"!{OBJECTIVE_SPECS[name].__name__}"
                                    for name in available) + ")")
        for parameter in dc.fields(spec):
            require_positive(f"objectives[{k}].{parameter.name}", getattr(spec, parameter.name))
        first = [s.name for s in specs].index(spec.name)
        if first < k:
            raise ScenarioError(f"field 'objectives[{k}]' repeats objectives[{first}] "
                                f"({spec.name}); the objectives' names must be distinct")
    return specs


def check_lap_period(lap_period, path):
    """ScenarioError naming lap_period unless it is 0 or a period of `path`."""
    require_nonnegative("lap_period", lap_period)
    if lap_period == 0.0:
        return
    turns = [rate * lap_period / (2.0 * np.pi) for rate in (path.rate_y, path.rate_z)]
    if path.speed != 0.0 or any(abs(k - round(k)) > 1e-9 for k in turns):
        raise ScenarioError(f"field 'lap_period': the path does not repeat every "
                            f"{lap_period:g} s (it needs path.speed 0 and ω_y T, ω_z T "
                            f"multiples of 2π; got speed {path.speed:g}, ω_y T/2π "
                            f"{turns[0]:.6g}, ω_z T/2π {turns[1]:.6g})")


def check_controller_objective(controller, specs):
    """A !DlsGpm controller's objective is one of the scenario's objectives."""
    names = [spec.name for spec in specs]
    if isinstance(controller, DlsGpm) and controller.objective not in names:
        raise ScenarioError(f"field 'controller.objective': {controller.objective!r} is not "
                            f"one of the objectives ({', '.join(names)})")


def check_start(scenario):
    """Refuses a start the run cannot leave: a desired path whose height over
    a full swing leaves the arm's vertical reach (the reference arm), or a
    singular end-effector Jacobian at the initial configuration ζ(0)."""
    params = scenario.robot.parameters()
    if params.arm is not None:
        return _check_arm_start(scenario, params)
    p = scenario.path
    shoulder = params.arm_base[2] + params.link_lengths[0]
    reach = params.link_lengths[1] + params.link_lengths[2]
    low, high = p.start[2] - abs(p.amplitude_z), p.start[2] + abs(p.amplitude_z)
    if not (shoulder - reach < low and high < shoulder + reach):
        raise ScenarioError(f"field 'path': the desired end-effector height spans "
                            f"{low:.3g}–{high:.3g} m, outside the arm's vertical reach "
                            f"({shoulder - reach:.3g}–{shoulder + reach:.3g} m; target out "
                            f"of reach)")
    _, J = ClosedFormKinematics(params)(np.zeros(NUM_POSITIONS))
    sigma = smallest_singular_value(J)
    if sigma < scenario.singularity_threshold:
        raise ScenarioError(f"field 'robot': the main task (end-effector position) is singular "
                            f"at the start: smallest singular value of its Jacobian "
                            f"{sigma:.3g} < singularity_threshold "
                            f"{scenario.singularity_threshold:g}")


def _check_arm_start(scenario, params):
    """check_start for an arm from a URDF: J at ζ(0) = [0, robot.q0] not singular."""
    _, J = MobileArmModel(params).kinematics(np.asarray(scenario.robot.initial_positions()))
    sigma = smallest_singular_value(J)
    if sigma < scenario.singularity_threshold:
        raise ScenarioError(f"field 'robot.q0': the main task (end-effector position) is "
                            f"singular at the start: smallest singular value of its Jacobian "
                            f"{sigma:.3g} < singularity_threshold "
                            f"{scenario.singularity_threshold:g}")
