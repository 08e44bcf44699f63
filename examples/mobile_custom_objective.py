"""Adds a secondary objective of one's own to the mobile manipulator's EGPM
stack and shows it being kept: the distance of the platform's castor to a wall beside it.

EGPM gives each objective one null direction and the robot has two
(n − m = 5 − 3), so the wall takes tip-over's place: the stack is
manipulability (the scenario's) + wall distance (ours). The fuzzy planner
reads every objective's safety margin u ∈ [0, 1] and gradient ∂w/∂q over the
five reduced speeds q̇ = [φ̇_L, φ̇_R, q̇1, q̇2, q̇3]. The run with the
scenario's own stack is drawn beside it: how far the self-motion moves the
platform away from the wall.

    python3 examples/mobile_custom_objective.py [--duration 8] [--out out/examples]
"""

import argparse
import os
from pathlib import Path

import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from diagrams.mobile_control import BuildMobileControlDiagram, MakeObjectiveSet  # noqa: E402
from diagrams.run import SCHEMAS  # noqa: E402
from diagrams.scenario_io import load_scenario, with_duration  # noqa: E402
from diagrams.simulate import simulate  # noqa: E402
from systems.mobile_manipulator import NUM_POSITIONS  # noqa: E402
from systems.mobile_manipulator_model import MobileManipulatorModel  # noqa: E402
from systems.secondary_objectives import SecondaryObjectives  # noqa: E402

WALL_Y = 1.2  # the wall is the plane y = WALL_Y (m); the platform starts at y = 0
D_SAFE = 0.6  # margin u = 1 (safe) from this distance (m) on
THRESHOLD = 0.3  # the distance (m) the example promises to keep


class WallDistance:
    """w = y_wall − y_C (m): the distance from the castor, a = castor_ahead m
    ahead of the wheel axle, to the wall y = y_wall (the robot on the y < y_wall
    side).

    ζ = [x_P, y_P, φ, φ_L, φ_R, q1, q2, q3], y_C = y_P + a sin φ and ζ̇ = S̄(ζ) q̇,
    so the gradient over the reduced speeds is ∂w/∂ζ S̄ with
    ∂w/∂ζ = [0, −1, −a cos φ, 0, …] (m/rad). (The axle's own y has no
    first-order gradient at φ = 0: the wheels cannot push it sideways.)
    """

    name = "wall_distance"
    needs_support_forces = False

    def __init__(self, reduced_velocity_matrix, castor_ahead, wall_y, d_safe):
        self.S_bar = reduced_velocity_matrix  # ζ → S̄ (8, 5)
        self.ahead, self.wall_y, self.d_safe = castor_ahead, wall_y, d_safe

    def __call__(self, zeta, support_forces=None):
        phi = zeta[2]
        dw_dzeta = np.zeros(len(zeta))
        dw_dzeta[1], dw_dzeta[2] = -1.0, -self.ahead * np.cos(phi)
        w = self.wall_y - zeta[1] - self.ahead * np.sin(phi)
        return w, dw_dzeta @ self.S_bar(zeta)

    def margin(self, zeta, w, support_forces=None):
        return float(np.clip(w / self.d_safe, 0.0, 1.0))


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--duration", type=float,
                        default=float(os.environ.get("EXAMPLES_DURATION", 8.0)),
                        help="simulated time (s); default $EXAMPLES_DURATION or 8")
    parser.add_argument("--out", type=Path, default=Path("out/examples"))
    args = parser.parse_args(argv)

    scenario_id, scenario = load_scenario("mm_egpm_fuzzy_nn_learning", SCHEMAS)
    scenario = with_duration(scenario, args.duration)
    params = scenario.robot.parameters()
    castor_ahead = params.contact_points[2, 0]  # (m), in the platform frame
    wall = WallDistance(MobileManipulatorModel(params).reduced_velocity_matrix, castor_ahead,
                        WALL_Y, D_SAFE)
    # The scenario's first objective (manipulability, built for this robot), then ours.
    objective_set = MakeObjectiveSet(scenario, [scenario.objectives[0], wall])
    built = BuildMobileControlDiagram(
        scenario, objectives=SecondaryObjectives(objective_set, NUM_POSITIONS))
    arrays, meta = simulate(built, scenario, scenario_id, quiet=True)
    # The same run with the scenario's stack (manipulability + tip-over), for comparison.
    plain = simulate(BuildMobileControlDiagram(scenario), scenario, scenario_id, quiet=True)[0]

    t, names = arrays["t"], meta["info"]["objective_names"]
    distance = arrays["objectives"][:, names.index("wall_distance")]
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(6.5, 5), sharex=True)
    top.plot(t, distance, label="with the wall objective")
    plain_distance = [wall(zeta)[0] for zeta in plain["q"]]
    top.plot(plain["t"], plain_distance, "--", label="manipulability + tip-over")
    top.axhline(THRESHOLD, color="k", ls=":", lw=0.8, label="threshold")
    top.set(ylabel="wall distance (m)", title=f"{scenario_id}: platform to the wall")
    bottom.plot(t, np.linalg.norm(arrays["task_error"], axis=1), label="with the wall objective")
    bottom.set(xlabel="t (s)", ylabel="|end-effector error| (m)")
    for ax in (top, bottom):
        ax.legend(), ax.grid(alpha=0.3)
    args.out.mkdir(parents=True, exist_ok=True)
    figure = args.out / "mobile_custom_objective.png"
    fig.savefig(figure, dpi=120)
    print(f"wall distance: min {distance.min():.3f} m (threshold {THRESHOLD} m), "
          f"{'kept' if distance.min() > THRESHOLD else 'NOT kept'}; with the scenario's "
          f"stack {min(plain_distance):.3f} m; {figure}")
    return arrays, meta, plain


if __name__ == "__main__":
    main()
