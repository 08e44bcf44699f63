"""The mobile manipulator of seed 000 (Liu and Li, IROS 2006): the robot's
data and its plant.

The paper gives no numbers; the reference robot is ours (spec
mobile_manipulator.md, "Reference robot") and lives here and in
systems/plants/urdf/mobile_manipulator.urdf, nowhere else. Coordinates (paper Eqs. 14–17):

    ξ = [x_m, y_m, φ_m, φ_L, φ_R],  q_a = [q1, q2, q3],  ζ = [ξ, q_a] ∈ R⁸
    (the MultibodyPlant's positions, in this order; its velocities are ζ̇),
    q̇ = [φ̇_L, φ̇_R, q̇1, q̇2, q̇3] ∈ R⁵ (independent speeds),  ζ̇ = S̄(ζ) q̇.

The end-effector task is its position x = p_WE (3), with J = ∂ẋ/∂q̇ (3×5).

Where the rest lives:
- systems.models.nonholonomic_kinematics: the wheel constraints A(ξ) ξ̇ = 0, S̄(ζ),
  Ṡ̄, and the reduction of the dynamics to q̇ (M̄, V̄, Ḡ);
- systems.models.closed_form_kinematics: x, J and the centre of mass in closed form
  (the controllers' hot paths);
- systems.models.mobile_manipulator_model: `MobileManipulatorModel`, the plant with
  its own context, which evaluates x, J, J̇q̇, M, τ_g, M̄, V̄q̇, Ḡ and V̄w at a state.
"""

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from pydrake.multibody.plant import MultibodyPlant

from systems.plants.model_error import AddModelsWithError

URDF_PATH = Path(__file__).resolve().parent / "urdf" / "mobile_manipulator.urdf"

# Layout of ζ (positions) and of the plant's velocities ζ̇.
NUM_POSITIONS = 8
NUM_REDUCED = 5  # q̇ = [φ̇_L, φ̇_R, q̇1, q̇2, q̇3]
BASE = slice(0, 3)  # x_m, y_m, φ_m
PHI = 2  # φ_m
WHEELS = slice(3, 5)  # φ_L, φ_R
ARM = slice(5, 8)  # q1, q2, q3
XI = slice(0, 5)  # ξ

WHEEL_NAMES = ("left", "right", "castor")
ARM_JOINT_NAMES = ("arm_joint1", "arm_joint2", "arm_joint3")
# The arm's links (column, upper arm, forearm): the scaled links of a ModelError.
ARM_LINK_NAMES = ("link1", "link2", "link3")
WHEEL_JOINT_NAMES = ("left_wheel_joint", "right_wheel_joint")
BASE_JOINT_NAME = "base"
END_EFFECTOR_FRAME = "end_effector"
PLATFORM_BODY = "platform"

# A castor closer than this to the line through the two wheel contacts makes
# the support triangle degenerate (m): the three normal forces are then not
# determined by the three equations of the out-of-plane wrench.
MIN_SUPPORT_HEIGHT = 1e-3


class RobotDataError(ValueError):
    """Robot data that cannot describe a robot; one line naming the field.

    Attributes: field (the field's name) and detail (the rest of the line).
    """

    def __init__(self, field_name, detail):
        super().__init__(f"field '{field_name}' {detail}")
        self.field = field_name
        self.detail = detail


@dataclass(frozen=True)
class MobileManipulatorParameters:
    """The robot's data, SI units, frame P as in the module docstring.

    The fields the constraint and support-force math use are wheel_radius,
    half_track, castor_position and gravity; the rest documents the reference
    robot (the URDF carries it to the plant, a test checks they agree) and the
    limits used by planners and saturation (a continuous plant enforces the
    effort limits only).
    """

    # Driving-wheel radius r (m).
    wheel_radius: float = 0.10
    # Half track b (m): wheel centres at (0, ±b, r) in P, left at +y.
    half_track: float = 0.25
    # Castor contact (x, y) in P (m): a massless frictionless point support.
    castor_position: tuple = (-0.45, 0.0)
    # g (m/s²), world z up; must be the plant's gravity.
    gravity: float = 9.81
    # Platform: mass (kg), centre of mass in P (m), box size (m).
    platform_mass: float = 40.0
    platform_com: tuple = (-0.15, 0.0, 0.25)
    platform_size: tuple = (0.70, 0.50, 0.20)
    # Each driving wheel: mass (kg) and width (m) of a solid disc.
    wheel_mass: float = 1.0
    wheel_width: float = 0.04
    # Arm joint 1 (yaw, about z) in P (m).
    arm_base: tuple = (0.10, 0.0, 0.35)
    # Column (along z), upper arm and forearm (along x at q = 0): length (m), mass (kg).
    link_lengths: tuple = (0.25, 0.45, 0.40)
    link_masses: tuple = (4.0, 3.0, 2.0)
    # Column radius (m), solid cylinder; the upper arm and forearm are slender rods.
    column_radius: float = 0.05
    # Arm joint limits q_im, q_iM (rad).
    arm_lower_limits: tuple = (-math.pi, -math.pi / 2, -2.6)
    arm_upper_limits: tuple = (math.pi, math.pi / 2, 2.6)
    # Speed limits |q̇_j| for q̇ = [φ̇_L, φ̇_R, q̇1, q̇2, q̇3] (rad/s).
    speed_limits: tuple = (10.0, 10.0, 2.0, 2.0, 2.0)
    # Effort limits |τ_j| for τ = [τ_L, τ_R, τ_1, τ_2, τ_3] (N m).
    effort_limits: tuple = (30.0, 30.0, 80.0, 60.0, 30.0)
    # The URDF that describes this robot to the plant.
    urdf_path: str = field(default=str(URDF_PATH))
    # An arm from a URDF (systems.plants.urdf_arm.UrdfArmDescription) in place of
    # the 3-DOF arm, welded to the platform at arm_mount_xyz (m) and
    # arm_mount_rpy (rad) in P (systems.plants.mobile_arm); None: the reference arm.
    # With an arm, the limits above are the wheels' then the arm's (its URDF's).
    arm: object = None
    arm_mount_xyz: tuple = (0.0, 0.0, 0.0)
    arm_mount_rpy: tuple = (0.0, 0.0, 0.0)

    def validate(self):
        """Raises RobotDataError (one line naming the field) for data that
        cannot describe the robot; returns self."""
        for name in ("wheel_radius", "half_track", "gravity"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise RobotDataError(name, f"must be positive, got {value}")
        c = self.castor_position
        if len(c) != 2 or not all(isinstance(v, (int, float)) and math.isfinite(v) for v in c):
            raise RobotDataError("castor_position", f"must be 2 finite numbers (x, y) in P, got {c}")
        height = support_triangle_height(self.contact_points)
        if height < MIN_SUPPORT_HEIGHT:
            raise RobotDataError(
                "castor_position", f"{tuple(c)} makes a degenerate support polygon: it is "
                f"{height:.2g} m from the wheel axle (collinear contacts; need ≥ {MIN_SUPPORT_HEIGHT:g} m)")
        return self

    @property
    def contact_points(self):
        """Ground contacts [left, right, castor] as (x, y) in P (3, 2), m."""
        b = self.half_track
        return np.array([[0.0, b], [0.0, -b], [float(self.castor_position[0]),
                                                float(self.castor_position[1])]])

    @property
    def total_mass(self):
        return self.platform_mass + 2 * self.wheel_mass + sum(self.link_masses)

    def check_against_plant(self, plant):
        """Raises RobotDataError if the plant's wheel joints are not at
        (0, ±b, r) in P or its gravity is not −g ẑ."""
        r, b = self.wheel_radius, self.half_track
        for name, sign in zip(WHEEL_JOINT_NAMES, (1.0, -1.0)):
            p = plant.GetJointByName(name).frame_on_parent().GetFixedPoseInBodyFrame().translation()
            if not np.allclose(p, [0.0, sign * b, r], atol=1e-9):
                field_name = "wheel_radius" if abs(p[2] - r) > 1e-9 else "half_track"
                raise RobotDataError(
                    field_name, f"disagrees with the URDF: {name} is at {np.round(p, 6).tolist()} "
                    f"in P, expected [0, {sign * b:g}, {r:g}]")
        g = plant.gravity_field().gravity_vector()
        if not np.allclose(g, [0.0, 0.0, -self.gravity], atol=1e-12):
            raise RobotDataError("gravity", f"= {self.gravity} disagrees with the plant's {g.tolist()}")


REFERENCE_ROBOT = MobileManipulatorParameters()


def support_triangle_height(contacts):
    """Distance (m) from the third contact to the line through the first two
    (twice the triangle's area over its base); 0 for collinear contacts."""
    p0, p1, p2 = np.asarray(contacts, dtype=float)
    base = p1 - p0
    length = math.hypot(base[0], base[1])
    if length == 0.0:
        return 0.0
    d = p2 - p0
    return abs(base[0] * d[1] - base[1] * d[0]) / length


def AddMobileManipulator(plant, params=REFERENCE_ROBOT, model_error=None):
    """Parses the robot's URDF into `plant` (before Finalize) and returns its
    model instance.

    model_error: an optional systems.plants.model_error.ModelError for this plant
    only (scale factors for ARM_LINK_NAMES, the payload at the end effector);
    None parses the URDF as it is.

    A continuous plant cannot enforce joint position limits (Drake warns
    at Finalize); for such a plant the arm's position limits are removed
    from the joints. They stay in the URDF and in `params` for the planners.
    """
    params.validate()
    if params.arm is not None:
        from systems.plants.mobile_arm import AddMobileArm  # (it imports this module)
        if model_error is not None and not model_error.validate(len(ARM_LINK_NAMES)).is_nominal:
            raise RobotDataError("robot.arm", "cannot be combined with a model_error (the "
                                 "model error scales the reference arm's links)")
        return AddMobileArm(plant, params).instance
    (instance,) = AddModelsWithError(plant, params.urdf_path, ARM_LINK_NAMES, END_EFFECTOR_FRAME,
                                     model_error)
    if plant.time_step() == 0.0:
        for name in ARM_JOINT_NAMES:
            plant.GetJointByName(name, instance).set_position_limits([-np.inf], [np.inf])
    return instance


def MakeMobileManipulatorPlant(params=REFERENCE_ROBOT, model_error=None):
    """A finalized continuous-time MultibodyPlant of the robot alone (for
    systems and functions that keep their own plant and context), with an
    optional ModelError (`AddMobileManipulator`)."""
    plant = MultibodyPlant(time_step=0.0)
    AddMobileManipulator(plant, params, model_error)
    plant.Finalize()
    params.check_against_plant(plant)
    return plant
