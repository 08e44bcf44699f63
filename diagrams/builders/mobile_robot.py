"""What the mobile builders (diagrams.builders.mobile_control,
mobile_multipriority) read of the robot, sized by the robot instead of the
reference robot's module constants: the reference robot (its compiled model,
closed-form kinematics and centre of mass, the compiled objectives) or the
platform carrying an arm from a URDF (systems.plants.mobile_arm: MobileArmModel
from Drake calls for all three).

    robot = MobileRobot(scenario.robot.parameters())
    robot.model(plant)        # the controllers' model (MobileManipulatorModel's interface)
    robot.kinematics(ζ)       # (x (3), J (3×n)), with .jacobian_derivatives(ζ)
    robot.centre_of_mass(ζ)   # (p_PoCm (3), ∂p_PoCm/∂q (3×n)), with .mass
"""

import numpy as np

from systems.models.closed_form_kinematics import ClosedFormCentreOfMass, ClosedFormKinematics
from systems.models.mobile_arm_model import MobileArmModel, ModelCentreOfMass
from systems.models.mobile_manipulator_model import MobileManipulatorModel
from systems.plants.mobile_manipulator import NUM_POSITIONS


class MobileRobot:
    """The robot of `params` (MobileManipulatorParameters, with or without an
    `arm`) for the builders.

    Attributes:
        params: the MobileManipulatorParameters.
        num_positions: nζ.
        num_reduced: n = nζ − 3.
        arm_positions: the arm's indices in ζ, 5…nζ−1.
        reduced_speeds: q̇'s indices in ζ̇, 3…nζ−1.
        reference: True for the reference robot (the closed forms).
    """

    def __init__(self, params):
        self.params = params
        self.reference = params.arm is None
        self.num_positions = (NUM_POSITIONS if self.reference
                              else 5 + len(params.arm_lower_limits))
        self.num_reduced = self.num_positions - 3
        self.arm_positions = list(range(5, self.num_positions))
        self.reduced_speeds = list(range(3, self.num_positions))
        self._kinematics = None
        self._centre_of_mass = None

    def model(self, plant=None):
        """A new model of the robot (own contexts) on `plant` (default: its own plant)."""
        if self.reference:
            return MobileManipulatorModel(self.params, plant)
        return MobileArmModel(self.params, plant)

    @property
    def kinematics(self):
        """ζ → (x, J) of the end effector, with jacobian_derivatives (one per robot)."""
        if self._kinematics is None:
            self._kinematics = (ClosedFormKinematics(self.params) if self.reference
                                else MobileArmModel(self.params))
        return self._kinematics

    @property
    def centre_of_mass(self):
        """ζ → (p_PoCm, ∂p_PoCm/∂q), with mass (kg) (one per robot)."""
        if self._centre_of_mass is None:
            self._centre_of_mass = (ClosedFormCentreOfMass(self.params) if self.reference
                                    else ModelCentreOfMass(self.params))
        return self._centre_of_mass

    def speed_names(self):
        """Names of q̇'s entries, for messages: q̇_L, q̇_R, q̇_1 …"""
        return ["q̇_L", "q̇_R"] + [f"q̇_{k + 1}" for k in range(self.num_reduced - 2)]

    def task_rows(self, num_null):
        """Names of x_E's rows: x, y, z, then s1 … s_num_null."""
        return ("x", "y", "z") + tuple(f"s{k + 1}" for k in range(num_null))


def null_blocks(num_null, num_objectives):
    """m_si, the null directions of each objective in EGPM (Σ = num_null):
    as even as possible, the earlier objectives (higher priority) taking one
    more (ours; the reference robot: one each)."""
    base, extra = divmod(int(num_null), int(num_objectives))
    return [base + (1 if k < extra else 0) for k in range(num_objectives)]


def initial_state(scenario):
    """The plant state at t = 0: ζ(0) = robot.initial_positions(), ζ̇ = 0."""
    zeta = scenario.robot.initial_positions()
    return np.concatenate([zeta, np.zeros(len(zeta))])
