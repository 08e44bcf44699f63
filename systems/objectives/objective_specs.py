"""A scenario lists its objectives as data: a list of specs, one small
dataclass per objective whose fields are its parameters (`ObjectiveSpec`,
tagged in YAML: ``- !ManipulabilitySpec {w1_safe: 0.1}``), or of names,
built in that order by `build_objectives` from an `ObjectiveModel` that holds
the robot's callables (see `OBJECTIVES`).

The tip-over hook: w2's value comes from the dynamic support forces N and its
gradient from a quasi-static centre-of-mass model of the robot. Both belong to
the plant (support forces module) and are not written here: pass them as
``ObjectiveModel.tip_over_value(N) -> w2`` and
``ObjectiveModel.tip_over_gradient(ζ) -> (n,)``; building "tip_over" without
them fails with a message saying so.
"""

import dataclasses as dc
import typing
from typing import Callable, ClassVar, Optional

from systems.objectives.objective_functions import (JointAngle, JointLimits, Manipulability,
                                                    ObstacleDistance, TipOver)
from systems.objectives.secondary_objectives import ObjectiveSet


# --------------------------------------------------------------------------------------
# Registry

@dc.dataclass
class ManipulabilitySpec:
    """The manipulability objective w1 (Manipulability) in a scenario."""

    name: ClassVar[str] = "manipulability"  # its key in OBJECTIVES
    # w1_safe > 0, where u1 = min(w1 / w1_safe, 1) reaches 1 (ours; robot-specific:
    # the reference robot has w1 = 0.059 at ζ = 0, its scenarios give 0.1).
    w1_safe: float = 0.1


@dc.dataclass
class TipOverSpec:
    """The tip-over objective w2 (TipOver, the plant's hook) in a scenario."""

    name: ClassVar[str] = "tip_over"


@dc.dataclass
class JointLimitsSpec:
    """The joint-limit objective over the robot's joints (JointLimits) in a scenario."""

    name: ClassVar[str] = "joint_limits"


@dc.dataclass
class ObstacleDistanceSpec:
    """The obstacle-distance objective (ObstacleDistance) in a scenario."""

    name: ClassVar[str] = "obstacle_distance"
    # d_safe > 0 (m), where u = min(d / d_safe, 1) reaches 1 (ours).
    d_safe: float = 0.1


@dc.dataclass
class JointAngleSpec:
    """A joint-angle task w = q_joint (JointAngle) in a scenario: a row of the
    multi-priority resolver, towards its objective_rows target (rad)."""

    name: ClassVar[str] = "joint_angle"
    # The joint, 1-based among the robot's joints of the joint-limit objective
    # (on a URDF arm: the controlled joints, in the plant's order).
    joint: int = 1


# One entry of a scenario's list of secondary objectives: a spec, whose fields
# are the keyword parameters of its factory OBJECTIVES[spec.name].
ObjectiveSpec = typing.Union[ManipulabilitySpec, TipOverSpec, JointLimitsSpec,
                             ObstacleDistanceSpec, JointAngleSpec]
# name → spec class.
OBJECTIVE_SPECS = {spec.name: spec for spec in typing.get_args(ObjectiveSpec)}


@dc.dataclass
class ObjectiveModel:
    """What the robot provides to build the objectives (unused fields may stay None)."""

    # n, the number of reduced speeds.
    num_reduced: int
    # ζ → (x (m,), J (m, n)), the main task and its reduced Jacobian.
    kinematics: Optional[Callable] = None
    # ζ → S̄ (nζ, n) with ζ̇ = S̄ q̇ (None: the identity, nζ = n).
    tangent: Optional[Callable] = None
    # ζ → ∂J/∂q (n, m, n), exact, if the robot has it (else central differences).
    jacobian_derivatives: Optional[Callable] = None
    # Joints of the joint-limit objective: indices in ζ, in q̇, and their limits.
    joint_position_indices: list = dc.field(default_factory=list)
    joint_reduced_indices: list = dc.field(default_factory=list)
    joint_lower: list = dc.field(default_factory=list)
    joint_upper: list = dc.field(default_factory=list)
    # ζ → (points (k, d), Jacobians (k, d, n)) of the critical points.
    critical_points: Optional[Callable] = None
    # Point obstacles (o, d).
    obstacles: list = dc.field(default_factory=list)
    # The tip-over hook (plant side): N → w2 and ζ → ∂w2/∂q (n,).
    tip_over_value: Optional[Callable] = None
    tip_over_gradient: Optional[Callable] = None


def _make_manipulability(model, w1_safe):
    if model.kinematics is None:
        raise ValueError("objective 'manipulability' needs ObjectiveModel.kinematics")
    return Manipulability(model.kinematics, w1_safe, model.tangent, model.jacobian_derivatives)


def _make_tip_over(model):
    if model.tip_over_value is None or model.tip_over_gradient is None:
        raise ValueError("objective 'tip_over' needs the plant's ObjectiveModel.tip_over_value "
                         "(N → w2) and tip_over_gradient (quasi-static, ζ → ∂w2/∂q); "
                         "they are not provided")
    return TipOver(model.tip_over_value, model.tip_over_gradient)


def _make_joint_limits(model):
    return JointLimits(model.joint_position_indices, model.joint_reduced_indices,
                       model.joint_lower, model.joint_upper, model.num_reduced)


def _make_obstacle_distance(model, d_safe):
    if model.critical_points is None:
        raise ValueError("objective 'obstacle_distance' needs ObjectiveModel.critical_points")
    return ObstacleDistance(model.critical_points, model.obstacles, d_safe)


def _make_joint_angle(model, joint):
    k = len(model.joint_position_indices)
    if not 1 <= joint <= k:
        raise ValueError(f"objective 'joint_angle': joint {joint} is not one of the robot's "
                         f"joints 1..{k}")
    return JointAngle(model.joint_position_indices[joint - 1],
                      model.joint_reduced_indices[joint - 1], model.num_reduced)


# name → factory(model, **parameters), the parameters the fields of OBJECTIVE_SPECS[name].
OBJECTIVES = {
    "manipulability": _make_manipulability,
    "tip_over": _make_tip_over,
    "joint_limits": _make_joint_limits,
    "obstacle_distance": _make_obstacle_distance,
    "joint_angle": _make_joint_angle,
}


def check_objective_specs(specs):
    """The specs (names or ObjectiveSpec) as ObjectiveSpecs, a name as its
    spec with the default parameters; ValueError naming the first that is
    neither (no model needed: a scenario checks this before building)."""
    checked = []
    for k, spec in enumerate(specs):
        if isinstance(spec, str):
            if spec not in OBJECTIVE_SPECS:
                raise ValueError(f"secondary objective {k + 1}: unknown name {spec!r}; "
                                 f"expected one of {sorted(OBJECTIVE_SPECS)}")
            spec = OBJECTIVE_SPECS[spec]()
        elif not isinstance(spec, tuple(OBJECTIVE_SPECS.values())):
            raise ValueError(f"secondary objective {k + 1}: {spec!r} is neither a name nor "
                             f"an ObjectiveSpec")
        checked.append(spec)
    return checked


def build_objectives(specs, model):
    """The objectives listed in specs (names or ObjectiveSpec), in that order."""
    objectives = [OBJECTIVES[spec.name](model, **dc.asdict(spec))
                  for spec in check_objective_specs(specs)]
    return ObjectiveSet(objectives, model.num_reduced)
