"""`controller: !MultiPriority` of a mobile_control scenario: seed 001's resolver and
controllers on the mobile manipulator (the choices behind the defaults:
diagrams.builders.mobile_multipriority)."""

import dataclasses as dc
import typing

from diagrams.loading.scenario_io import (ScenarioError, require_choice, require_length,
                                          require_positive)
from systems.controllers.multipriority_controller import CONTROLLER_MODES
from systems.plants.mobile_manipulator import NUM_REDUCED
from systems.resolvers.multipriority_resolver import RESOLVER_METHODS

TASK_DIM = 3  # the end-effector position


@dc.dataclass
class ObjectiveRow:
    """One secondary objective as a task row: ẇ_c = Λ (w_d − w), resolved
    with the damped pseudo-inverse (module doc)."""

    # Λ (1/s).
    gain: float = 1.0
    # w_d, in the objective's units (w2: N², w1: m³/rad-ish, joint limits: 1).
    target: float = 0.0
    # λ > 0, in the units of ∂w/∂q.
    damping: float = 1.0


def _default_rows():
    # Ours (module doc): the shipped runs' rows; joint_limits (target 0, the
    # middle of the range) for scenarios that list it.
    return {"tip_over": ObjectiveRow(gain=0.2, target=0.0, damping=300.0),
            "manipulability": ObjectiveRow(gain=1.0, target=0.2, damping=0.05),
            "joint_limits": ObjectiveRow(gain=1.0, target=0.0, damping=0.05)}


@dc.dataclass
class MultiPriority:
    """Seed 001's multi-priority resolver (Eqs. 9–16) and controller,
    Theorem 1 (mode nonlinear) or 2 (adaptive), in the reduced speeds:
    tasks the end-effector position, then the scenario's objectives, one row
    each, in their order (diagrams.builders.mobile_multipriority)."""

    name: typing.ClassVar[str] = "multipriority"  # of the diagram
    # "nonlinear" (Theorem 1, â fixed) or "adaptive" (Theorem 2, â̇ = −Γ Ȳᵀ s).
    mode: str = "adaptive"
    # "recursive" (Siciliano–Slotine, Eq. 10) or "chiaverini" (Eq. 14).
    resolver: str = "recursive"
    # â (Theorem 1) or â(0) (Theorem 2) = initial_estimate_scale · a, a the
    # base parameters of the robot's data (1: exact model).
    initial_estimate_scale: float = 1.0
    # K, diagonal of the velocity gain over q̇ (N m s).
    K: list[float] = dc.field(default_factory=lambda: [6.5, 6.5, 21.5, 21.5, 2.0])
    # k1, end-effector position gain (N/m).
    k1: float = 1.0
    # Λ_1, diagonal of the end-effector task gain (1/s).
    Lambda: list[float] = dc.field(default_factory=lambda: [5.0, 5.0, 5.0])
    # γ of Γ = γ I (module doc), adaptive mode.
    gamma: float = 1.0
    # Each objective's row, by the objective's name (those not in the
    # scenario's `objectives` are unused).
    objective_rows: dict[str, ObjectiveRow] = dc.field(default_factory=_default_rows)
    # How often the discrete-loop margin of M̄ ṡ = −K s held over h is
    # evaluated along the run (s; also at t = 0). Below 1 is a warning in meta.
    loop_margin_check_period: float = 0.01

    def validate(self, field, num_objectives, num_reduced=NUM_REDUCED):
        """ScenarioError naming `field`.<name> (the objectives' rows:
        `check_rows`)."""
        require_choice(f"{field}.mode", self.mode, CONTROLLER_MODES)
        require_choice(f"{field}.resolver", self.resolver, RESOLVER_METHODS)
        require_positive(f"{field}.initial_estimate_scale", self.initial_estimate_scale)
        require_length(f"{field}.K", self.K, num_reduced)
        require_positive(f"{field}.K", self.K)
        require_positive(f"{field}.k1", self.k1)
        require_length(f"{field}.Lambda", self.Lambda, TASK_DIM)
        require_positive(f"{field}.Lambda", self.Lambda)
        require_positive(f"{field}.gamma", self.gamma)
        require_positive(f"{field}.loop_margin_check_period", self.loop_margin_check_period)

    def check_rows(self, field, objective_names):
        """ScenarioError naming `field`.objective_rows unless each of the
        scenario's objectives (by name) has a row with positive gain and damping."""
        for name in objective_names:
            if name not in self.objective_rows:
                raise ScenarioError(f"field '{field}.objective_rows' has no row for the "
                                    f"objective {name!r} (rows: "
                                    f"{', '.join(self.objective_rows) or 'none'})")
            row = self.objective_rows[name]
            require_positive(f"{field}.objective_rows.{name}.gain", row.gain)
            # An objective's gradient vanishes where it is stationary: damped rows only.
            require_positive(f"{field}.objective_rows.{name}.damping", row.damping)
