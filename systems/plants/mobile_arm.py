"""The reference robot's platform carrying an arm from a URDF (issue #30):
the platform and wheels of systems/plants/urdf/mobile_manipulator.urdf
without its 3-DOF arm, and an arm of systems.plants.urdf_arm (the Franka Panda
by default) welded to the platform frame P at the mount pose X_PB.

    params = mobile_arm_parameters(dc.replace(REFERENCE_ROBOT, arm=UrdfArmDescription("panda"),
                                              arm_mount_xyz=PANDA_MOUNT_XYZ))
    plant = MakeMobileManipulatorPlant(params)       # ζ ∈ R^(5 + n_a)

Coordinates (as the reference robot's, systems.plants.mobile_manipulator):
ζ = [x_m, y_m, φ_m, φ_L, φ_R, q_1 … q_na] (the plant's positions: Drake orders
the planar joint, the wheels, then the arm's joints, checked by
`check_layout`), q̇ = [φ̇_L, φ̇_R, q̇_1 … q̇_na], τ = [τ_L, τ_R, τ_1 … τ_na].
The Panda: n_a = 7, ζ ∈ R¹², q̇ ∈ R⁹.

Choices (ours):
- the arm's limits (position, speed, effort) are its URDF's; the wheels keep
  the reference robot's (10 rad/s, 30 N m);
- the default mount (PANDA_MOUNT_XYZ) puts the Panda's base on the platform's
  top face (z = 0.35 m) at x = −0.10 m, above the support triangle (contacts at
  x = 0, 0 and −0.45 m), so that the robot's centre of mass at the ready pose
  lies well inside it (tests: the static support forces are all positive);
- as for the reference arm, a continuous plant does not enforce position
  limits: they are removed from the plant's joints and kept in the parameters.
"""

import dataclasses as dc
import math
import xml.etree.ElementTree as ET

import numpy as np
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant

from systems.plants.mobile_manipulator import (ARM_JOINT_NAMES, ARM_LINK_NAMES, BASE_JOINT_NAME,
                                               END_EFFECTOR_FRAME, PLATFORM_BODY,
                                               WHEEL_JOINT_NAMES, RobotDataError)
from systems.plants.urdf_arm import KNOWN_ROBOTS, AddUrdfArm, UrdfArmDescription

# The Panda's base on the platform's top face, above the support triangle (m, in P).
PANDA_MOUNT_XYZ = (-0.10, 0.0, 0.35)
# A standard ready pose of the Panda (rad): elbow up, hand down.
PANDA_READY = (0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785)
NUM_PLATFORM = 5  # x_m, y_m, φ_m, φ_L, φ_R


def platform_urdf(urdf_path):
    """The text of the reference robot's URDF without its arm (links
    ARM_LINK_NAMES, joints ARM_JOINT_NAMES, their transmissions and the
    end-effector frame)."""
    root = ET.parse(urdf_path).getroot()
    for tag, names in (("link", ARM_LINK_NAMES), ("joint", ARM_JOINT_NAMES),
                       ("frame", (END_EFFECTOR_FRAME,))):
        for element in root.findall(tag):
            if element.get("name") in names:
                root.remove(element)
    for transmission in root.findall("transmission"):
        joint = transmission.find("joint")
        if joint is not None and joint.get("name") in ARM_JOINT_NAMES:
            root.remove(transmission)
    return ET.tostring(root, encoding="unicode")


def mount_pose(params):
    """X_PB, the arm's root link in P (RigidTransform) from arm_mount_xyz, arm_mount_rpy."""
    return RigidTransform(RollPitchYaw(list(params.arm_mount_rpy)), list(params.arm_mount_xyz))


def end_effector_name(description):
    """The end-effector frame of an UrdfArmDescription (its own or the known robot's)."""
    if description.end_effector:
        return description.end_effector
    return KNOWN_ROBOTS[description.urdf].end_effector if description.urdf in KNOWN_ROBOTS else ""


def check_mount(params):
    """RobotDataError naming robot.arm_mount.xyz / .rpy unless each is 3 finite numbers."""
    for name in ("xyz", "rpy"):
        value = getattr(params, f"arm_mount_{name}")
        if len(value) != 3 or not all(isinstance(v, (int, float)) and math.isfinite(v)
                                      for v in value):
            raise RobotDataError(f"robot.arm_mount.{name}", f"must be 3 finite numbers, got "
                                 f"{list(value)}")


def AddMobileArm(plant, params):
    """Parses the platform (`platform_urdf`) and params.arm welded to P at
    `mount_pose` into `plant` (before Finalize); returns the arm's
    systems.plants.urdf_arm.UrdfArm. A continuous plant's arm joints lose
    their position limits (module doc)."""
    check_mount(params)
    Parser(plant).AddModelsFromString(platform_urdf(params.urdf_path), "urdf")
    arm = AddUrdfArm(plant, params.arm, plant.GetBodyByName(PLATFORM_BODY).body_frame(),
                     mount_pose(params))
    if plant.time_step() == 0.0:
        for name in arm.joints:
            joint = plant.GetJointByName(name, arm.instance)
            joint.set_position_limits([-np.inf], [np.inf])
    return arm


def check_layout(plant, arm_joints):
    """RobotDataError naming robot.arm unless the plant's positions and
    velocities are ζ's layout (module doc): the planar base, the two wheels,
    then the arm's joints in their order."""
    expected = [BASE_JOINT_NAME, *WHEEL_JOINT_NAMES, *arm_joints]
    starts = [3 + k for k in range(len(expected) - 1)]
    for name, start in zip(expected[1:], starts):
        joint = plant.GetJointByName(name)
        if joint.position_start() != start or joint.velocity_start() != start:
            raise RobotDataError("robot.arm", f"joint {name!r} is at position "
                                 f"{joint.position_start()} of the plant, expected {start}")
    if plant.GetJointByName(BASE_JOINT_NAME).position_start() != 0:
        raise RobotDataError("robot.arm", "the planar base joint must come first")


@dc.dataclass(frozen=True)
class ArmData:
    """What the arm's URDF gives the parameters: joint names, the plant's
    position limits (rad), speed limits (rad/s) and effort limits (N m)."""

    joints: tuple
    lower: tuple
    upper: tuple
    speed: tuple
    effort: tuple


_ARM_DATA = {}


def arm_data(params):
    """ArmData of params.arm on the platform (parsed once per description and mount)."""
    key = repr((params.arm, params.urdf_path, params.arm_mount_xyz, params.arm_mount_rpy))
    if key not in _ARM_DATA:
        plant = MultibodyPlant(time_step=1e-3)  # discrete: the position limits stay
        arm = AddMobileArm(plant, params)
        plant.Finalize()
        check_layout(plant, arm.joints)
        joints = [plant.GetJointByName(name, arm.instance) for name in arm.joints]
        _ARM_DATA[key] = ArmData(
            arm.joints, tuple(float(j.position_lower_limits()[0]) for j in joints),
            tuple(float(j.position_upper_limits()[0]) for j in joints),
            tuple(float(j.velocity_upper_limits()[0]) for j in joints), arm.effort_limits)
    return _ARM_DATA[key]


def mobile_arm_parameters(params):
    """params (a MobileManipulatorParameters with an `arm`) with the limits
    of the wheels (params' first two entries) and of the arm (its URDF's):
    arm_lower_limits, arm_upper_limits, speed_limits, effort_limits."""
    data = arm_data(params)
    speed = tuple(params.speed_limits[:2]) + tuple(v if math.isfinite(v) and v > 0 else 2.0
                                                    for v in data.speed)
    return dc.replace(params, arm_lower_limits=data.lower, arm_upper_limits=data.upper,
                      speed_limits=speed, effort_limits=tuple(params.effort_limits[:2])
                      + tuple(data.effort))


def panda_on_platform(mount_xyz=PANDA_MOUNT_XYZ, mount_rpy=(0.0, 0.0, 0.0)):
    """The MobileManipulatorParameters of the Panda on the reference platform."""
    from systems.plants.mobile_manipulator import REFERENCE_ROBOT
    return mobile_arm_parameters(dc.replace(REFERENCE_ROBOT, arm=UrdfArmDescription("panda"),
                                            arm_mount_xyz=tuple(mount_xyz),
                                            arm_mount_rpy=tuple(mount_rpy)))
