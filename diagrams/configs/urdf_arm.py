"""The `robot` block of a scenario on an arm from a URDF (kind `arm_task_space`;
the arm on the platform in `mobile_control`): which file, which joints, which frame.

    robot:
      urdf: panda                # a robot of example-robot-data, or a path to a .urdf
      end_effector: panda_hand_tcp
      joints: []                 # [] = every movable joint but the known robot's locked ones
      locked: {panda_finger_joint1: 0.0, panda_finger_joint2: 0.0}
"""

import dataclasses as dc

from diagrams.loading.scenario_io import ScenarioError
from systems.plants.mobile_manipulator import RobotDataError
from systems.plants.urdf_arm import MakeUrdfArmPlant, UrdfArmDescription


@dc.dataclass
class UrdfArmConfig:
    """An arm from a URDF (systems.plants.urdf_arm)."""

    # A robot of example-robot-data by name (panda, ur3, ur5, ur10; the optional
    # extra `robots`), or a path to a .urdf file.
    urdf: str = "panda"
    # The end-effector frame: a link or <frame> of the file ("" = the named
    # robot's default: panda_hand_tcp, tool0).
    end_effector: str = ""
    # The controlled joints ([] = every movable joint but the named robot's
    # locked ones, e.g. the Panda's fingers).
    joints: list[str] = dc.field(default_factory=list)
    # The other movable joints' positions (rad or m; default 0): welded there.
    locked: dict[str, float] = dc.field(default_factory=dict)

    def description(self):
        """The systems.plants.urdf_arm.UrdfArmDescription of this block."""
        return UrdfArmDescription(self.urdf, self.end_effector, tuple(self.joints),
                                  dict(self.locked))

    def make_plant(self, field="robot"):
        """(plant, UrdfArm) of the arm alone on a fixed base; ScenarioError
        naming `field`.<name> for a description that cannot be built."""
        try:
            return MakeUrdfArmPlant(self.description())
        except RobotDataError as e:
            raise ScenarioError(f"field '{field}{e.field.removeprefix('robot')}' "
                                f"{e.detail}") from None
