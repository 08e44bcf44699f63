"""The mobile manipulator's robot and the fields every mobile scenario has, and the
open-loop scenario (kind `mobile_open_loop`, seed 000; diagrams.builders.mobile
builds it)."""

import dataclasses as dc
from pathlib import Path

from pydrake.multibody.plant import MultibodyPlant

from diagrams.configs.base import Scenario
from diagrams.configs.urdf_arm import UrdfArmConfig
from diagrams.loading.scenario_io import (ScenarioError, require_length, require_nonnegative,
                                          require_positive)
from systems.controllers.joint_space_controller import DriveAndSwing
from systems.plants.mobile_manipulator import (ARM_LINK_NAMES, REFERENCE_ROBOT, URDF_PATH,
                                               AddMobileManipulator, RobotDataError)
from systems.plants.mobile_arm import PANDA_MOUNT_XYZ, mobile_arm_parameters
from systems.plants.wheel_constraints import DEFAULT_DRIFT_RATE


# Bounds of an arm's mount in P (m, rad) and of its locked joints (rad or m).
MAX_MOUNT_DISTANCE = 2.0
MAX_MOUNT_ANGLE = 10.0


@dc.dataclass
class ArmMount:
    """Where an arm's root link sits on the platform: X_PB in the platform frame P."""

    # Position (m) in P; the default is the top face (z = 0.35 m) above the
    # support triangle (systems.plants.mobile_arm.PANDA_MOUNT_XYZ).
    xyz: list[float] = dc.field(default_factory=lambda: list(PANDA_MOUNT_XYZ))
    # Roll, pitch, yaw (rad) in P.
    rpy: list[float] = dc.field(default_factory=lambda: [0.0, 0.0, 0.0])


@dc.dataclass
class MobileArmConfig(UrdfArmConfig):
    """The arm on the platform: an arm from a URDF (diagrams.configs.urdf_arm
    .UrdfArmConfig's fields), or, with urdf "" (the default), the reference
    robot's own 3-DOF arm."""

    # A robot of example-robot-data by name (panda, ur3, ur5, ur10), a path to a
    # .urdf file, or "" for the reference robot's arm.
    urdf: str = ""


@dc.dataclass
class MobileRobotConfig:
    """Which robot: its URDF and the data the URDF does not carry; with an
    `arm` block, the platform of that URDF carrying an arm from a URDF in
    place of its 3-DOF arm (systems.plants.mobile_arm):

        robot:
          arm: {urdf: panda}                      # diagrams.configs.urdf_arm.UrdfArmConfig
          arm_mount: {xyz: [-0.10, 0, 0.35], rpy: [0, 0, 0]}
          q0: [0, -0.785, 0, -2.356, 0, 1.571, 0.785]
    """

    # URDF of the robot; "" is the reference robot, systems/plants/urdf/mobile_manipulator.urdf.
    urdf: str = ""
    # Driving-wheel radius r (m); must match the URDF's wheel joints (0, ±b, r).
    wheel_radius: float = REFERENCE_ROBOT.wheel_radius
    # Half track b (m); must match the URDF.
    half_track: float = REFERENCE_ROBOT.half_track
    # Castor contact (x, y) in the platform frame P (m); not in the URDF.
    castor_position: list[float] = dc.field(
        default_factory=lambda: list(REFERENCE_ROBOT.castor_position))
    # An arm from a URDF on the platform (urdf "", the default: the reference robot's arm).
    arm: MobileArmConfig = dc.field(default_factory=MobileArmConfig)
    # The arm's pose on the platform (read only with `arm`).
    arm_mount: ArmMount = dc.field(default_factory=ArmMount)
    # The arm's initial joint positions (rad; [] = all 0): ζ(0) = [0, 0, 0, 0, 0, q0].
    q0: list[float] = dc.field(default_factory=list)

    @property
    def has_arm(self):
        """True with an arm from a URDF (robot.arm.urdf given)."""
        return bool(self.arm.urdf)

    def num_reduced(self):
        """n, the reduced speeds q̇ = [φ̇_L, φ̇_R, q̇_arm]: 5, or 2 + the arm's joints."""
        if not self.has_arm:
            return len(REFERENCE_ROBOT.arm_lower_limits) + 2
        return len(self.parameters().arm_lower_limits) + 2

    def initial_positions(self):
        """ζ(0) = [0, 0, 0, 0, 0, q0] (nζ); ScenarioError naming robot.q0."""
        n_arm = self.num_reduced() - 2
        q0 = list(self.q0) or [0.0] * n_arm
        require_length("robot.q0", q0, n_arm)
        params = self.parameters()
        for k, (v, low, high) in enumerate(zip(q0, params.arm_lower_limits,
                                               params.arm_upper_limits)):
            if not low <= v <= high:
                raise ScenarioError(f"field 'robot.q0[{k}]' = {v} is outside the joint's "
                                    f"limits [{low:g}, {high:g}]")
        return [0.0] * 5 + [float(v) for v in q0]

    def parameters(self):
        """The validated MobileManipulatorParameters; ScenarioError naming the field."""
        if len(self.castor_position) != 2:
            raise ScenarioError(f"field 'robot.castor_position' must have 2 entries, "
                                f"got {len(self.castor_position)}")
        params = dc.replace(REFERENCE_ROBOT, wheel_radius=self.wheel_radius,
                            half_track=self.half_track,
                            castor_position=tuple(self.castor_position),
                            urdf_path=self.urdf or str(URDF_PATH))
        try:
            params.validate()
        except RobotDataError as e:
            raise ScenarioError(f"field 'robot.{e.field}' {e.detail}") from None
        if self.urdf and not Path(self.urdf).is_file():
            raise ScenarioError(f"field 'robot.urdf': file {self.urdf} does not exist")
        if self.has_arm:
            return self._arm_parameters(params)
        return params

    def _arm_parameters(self, params):
        """params with the arm block's arm, mount and limits; ScenarioError
        naming robot.arm.<field> or robot.arm_mount.<field>."""
        for name, bound in (("xyz", MAX_MOUNT_DISTANCE), ("rpy", MAX_MOUNT_ANGLE)):
            value = getattr(self.arm_mount, name)
            require_length(f"robot.arm_mount.{name}", value, 3)
            if not all(abs(v) <= bound for v in value):
                raise ScenarioError(f"field 'robot.arm_mount.{name}' must lie within ±{bound:g}, "
                                    f"got {list(value)}")
        for name, position in self.arm.locked.items():
            if not abs(position) <= MAX_MOUNT_ANGLE:
                raise ScenarioError(f"field 'robot.arm.locked.{name}' must lie within "
                                    f"±{MAX_MOUNT_ANGLE:g}, got {position}")
        params = dc.replace(params, arm=self.arm.description(),
                            arm_mount_xyz=tuple(float(v) for v in self.arm_mount.xyz),
                            arm_mount_rpy=tuple(float(v) for v in self.arm_mount.rpy))
        try:
            return mobile_arm_parameters(params)
        except RobotDataError as e:
            field = e.field if e.field.startswith(("robot.arm", "robot.q0")) \
                else "robot.arm" + e.field.removeprefix("robot")
            raise ScenarioError(f"field '{field}' {e.detail}") from None

    def check_plant(self, model_error=None):
        """Parses the URDF (with a systems.plants.model_error.ModelError, as the
        build does) into a plant and checks the data against it; ScenarioError
        naming the field (a file that is not the robot's URDF, or lacks the
        links the model error scales: 'robot.urdf')."""
        params = self.parameters()
        plant = MultibodyPlant(time_step=0.0)
        try:
            AddMobileManipulator(plant, params, model_error)
            plant.Finalize()
            params.check_against_plant(plant)
        except RobotDataError as e:
            field = e.field if e.field.startswith("robot.") else f"robot.{e.field}"
            raise ScenarioError(f"field '{field}' {e.detail}") from None
        except Exception as e:  # Drake's parser, or a model without the robot's joints
            text = str(e).strip()
            detail = text.splitlines()[0].removeprefix("error: ") if text else type(e).__name__
            raise ScenarioError(f"field 'robot.urdf': {params.urdf_path} is not a URDF of "
                                f"this robot: {detail}") from None


@dc.dataclass
class MobileRun(Scenario):
    """The fields every mobile-manipulator scenario has (and those of
    diagrams.configs.base.Scenario)."""

    # The robot.
    robot: MobileRobotConfig = dc.field(default_factory=MobileRobotConfig)
    # α, the wheel constraints' drift-correction rate (1/s): A ξ̇ decays as e^(−α t).
    drift_rate: float = DEFAULT_DRIFT_RATE
    # A normal force below this (N) is a lift-off; the run stops there.
    lift_off_threshold: float = 0.0
    # How often the lift-off check evaluates the support forces (s of
    # simulated time); 0 checks after every integration step.
    lift_off_check_period: float = 0.0

    def validate_run(self, num_links=len(ARM_LINK_NAMES)):
        """Checks the common fields; ScenarioError naming the field."""
        super().validate_run(num_links)
        self.robot.check_plant(self.model_error.plant_error(num_links))
        require_nonnegative("drift_rate", self.drift_rate)
        require_nonnegative("lift_off_check_period", self.lift_off_check_period)
        self.robot.initial_positions()


@dc.dataclass
class MobileOpenLoopScenario(MobileRun):
    """An open-loop run of the mobile manipulator, each field overridable."""

    kind: str = "mobile_open_loop"
    # Drive window, platform speed and yaw rate, arm swing (see DriveAndSwing).
    profile: DriveAndSwing = dc.field(default_factory=DriveAndSwing)
    # K_w, wheel-speed gain (N m s/rad).
    wheel_gain: float = 20.0
    # Arm PD gains, diagonals of K_P (N m/rad) and K_D (N m s/rad).
    arm_kp: list[float] = dc.field(default_factory=lambda: [300.0, 400.0, 200.0])
    arm_kd: list[float] = dc.field(default_factory=lambda: [30.0, 40.0, 20.0])

    def validate(self):
        self.validate_run()
        if self.robot.has_arm:
            raise ScenarioError("field 'robot.arm': the open-loop profile drives the reference "
                                "robot's 3-DOF arm only (use kind mobile_control)")
        if self.robot.q0:
            raise ScenarioError("field 'robot.q0': the open-loop run starts at ζ = 0 "
                                "(its controller holds q_a = 0)")
        p = self.profile
        require_nonnegative("profile.start_time", p.start_time)
        require_positive("profile.ramp_time", p.ramp_time)
        require_positive("profile.stop_ramp_time", p.stop_ramp_time)
        if not p.stop_time >= p.start_time + p.ramp_time:
            raise ScenarioError(f"field 'profile.stop_time' must be ≥ start_time + ramp_time "
                                f"= {p.start_time + p.ramp_time:g}, got {p.stop_time}")
        require_length("profile.arm_amplitude", p.arm_amplitude, 3)
        require_nonnegative("profile.arm_frequency", p.arm_frequency)
        require_nonnegative("wheel_gain", self.wheel_gain)
        require_length("arm_kp", self.arm_kp, 3)
        require_positive("arm_kp", self.arm_kp)
        require_length("arm_kd", self.arm_kd, 3)
        require_nonnegative("arm_kd", self.arm_kd)
