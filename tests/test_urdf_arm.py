"""systems.plants.urdf_arm: arms from small URDFs written here (and the
robots of example-robot-data), and every bad description refused with a
one-line RobotDataError naming its field."""

import importlib.metadata
import math

import numpy as np
import pytest
from pydrake.geometry import Role
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
from pydrake.systems.framework import DiagramBuilder

import systems.plants.urdf_arm as urdf_arm
from systems.plants.mobile_manipulator import RobotDataError
from systems.plants.urdf_arm import UrdfArmDescription, MakeUrdfArmPlant, arm_urdf

INERTIAL = ('<inertial><mass value="{m}"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" '
            'ixz="0" iyz="0"/></inertial>')


def link(name, mass=1.0, inertial=True, extra=""):
    return f'<link name="{name}">{INERTIAL.format(m=mass) if inertial else ""}{extra}</link>'


def joint(name, parent, child, kind="revolute", axis="0 0 1", origin="0 0 0.5", effort="10"):
    return (f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
            f'<origin xyz="{origin}"/><axis xyz="{axis}"/>'
            f'<limit lower="-1.5" upper="2" effort="{effort}" velocity="3"/></joint>')


def write(tmp_path, *elements, name="arm"):
    path = tmp_path / f"{name}.urdf"
    path.write_text(f'<?xml version="1.0"?><robot name="{name}">{"".join(elements)}</robot>')
    return str(path)


def two_link(tmp_path, **changes):
    """base —j1→ l1 —j2→ l2, a <frame> tip on l2, unless changed."""
    parts = {"base": link("base"), "l1": link("l1"), "l2": link("l2"),
             "j1": joint("j1", "base", "l1"), "j2": joint("j2", "l1", "l2"),
             "tip": '<frame name="tip" link="l2" xyz="0 0 0.3"/>'}
    parts.update(changes)
    return write(tmp_path, *parts.values())


def refused(description, field):
    """The one-line RobotDataError of description; its message names field."""
    with pytest.raises(RobotDataError) as error:
        MakeUrdfArmPlant(description)
    message = str(error.value)
    assert "\n" not in message
    assert f"'{field}'" in message, message
    return message


def test_a_urdf_by_path_loads(tmp_path):
    """Two revolute joints, the <frame> as end effector, the file's limits."""
    plant, arm = MakeUrdfArmPlant(UrdfArmDescription(two_link(tmp_path), "tip"))
    assert plant.num_positions() == plant.num_velocities() == 2
    assert arm.joints == ("j1", "j2") and arm.effort_limits == (10.0, 10.0)
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, [0.0, 0.0])
    p = plant.GetFrameByName("tip").CalcPoseInWorld(context).translation()
    np.testing.assert_allclose(p, [0.0, 0.0, 1.3], atol=1e-15)


def test_locked_joint_is_welded_at_its_position(tmp_path):
    """j2 about x locked at π/2: the tip (0.3 up along l2's z) points along −y."""
    path = two_link(tmp_path, j2=joint("j2", "l1", "l2", axis="1 0 0"))
    plant, arm = MakeUrdfArmPlant(UrdfArmDescription(path, "tip", joints=("j1",),
                                                     locked={"j2": math.pi / 2}))
    assert arm.joints == ("j1",) and plant.num_positions() == 1
    context = plant.CreateDefaultContext()
    p = plant.GetFrameByName("tip").CalcPoseInWorld(context).translation()
    np.testing.assert_allclose(p, [0.0, -0.3, 1.0], atol=1e-15)


def test_relative_mesh_paths_are_made_absolute(tmp_path):
    visual = '<visual><geometry><mesh filename="meshes/l1.obj"/></geometry></visual>'
    path = two_link(tmp_path, l1=link("l1", extra=visual))
    text = arm_urdf(UrdfArmDescription(path, "tip"))[0]
    assert f'filename="{(tmp_path.resolve() / "meshes/l1.obj").as_uri()}"' in text


OBJ = "v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nv 0 0 0.1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n"
PACKAGE_XML = ('<?xml version="1.0"?><package format="2"><name>{}</name><version>0.0.0</version>'
               '<description>d</description><maintainer email="m@example.com">m</maintainer>'
               '<license>BSD</license></package>')


def test_meshes_by_package_and_relative_path_load(tmp_path):
    """A URDF in a ROS package (package.xml two folders up) whose visuals name
    their mesh by package:// and by a path relative to the file: both load."""
    (tmp_path / "meshes").mkdir()
    (tmp_path / "meshes/box.obj").write_text(OBJ)
    (tmp_path / "package.xml").write_text(PACKAGE_XML.format("my_arm"))
    (tmp_path / "urdf").mkdir()
    visuals = "".join(f'<visual><geometry><mesh filename="{name}"/></geometry></visual>'
                      for name in ("package://my_arm/meshes/box.obj", "../meshes/box.obj"))
    path = two_link(tmp_path / "urdf", l1=link("l1", extra=visuals))
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, 0.0)
    urdf_arm.AddUrdfArm(plant, UrdfArmDescription(path, "tip"))
    plant.Finalize()
    assert scene_graph.model_inspector().NumGeometriesWithRole(Role.kIllustration) == 2


def test_weld_to_world_in_the_file_is_kept(tmp_path):
    """A fixed joint from `world` in the file places the root (once: not welded twice)."""
    weld = ('<link name="world"/><joint name="w" type="fixed"><parent link="world"/>'
            '<child link="base"/><origin xyz="1 2 3"/></joint>')
    plant, _ = MakeUrdfArmPlant(UrdfArmDescription(two_link(tmp_path, world=weld), "tip"))
    context = plant.CreateDefaultContext()
    p = plant.GetFrameByName("tip").CalcPoseInWorld(context).translation()
    np.testing.assert_allclose(p, [1.0, 2.0, 4.3], atol=1e-15)


def test_unknown_end_effector(tmp_path):
    message = refused(UrdfArmDescription(two_link(tmp_path), "hand"), "robot.end_effector")
    assert "'hand'" in message


def test_unknown_joint(tmp_path):
    message = refused(UrdfArmDescription(two_link(tmp_path), "tip", joints=("j1", "j7")),
                      "robot.joints[1]")
    assert "'j7'" in message


def test_locked_joint_that_is_also_controlled(tmp_path):
    refused(UrdfArmDescription(two_link(tmp_path), "tip", joints=("j1", "j2"),
                               locked={"j2": 0.1}), "robot.locked")


def test_floating_joint(tmp_path):
    path = two_link(tmp_path, world='<link name="world"/>',
                    float='<joint name="free" type="floating"><parent link="world"/>'
                          '<child link="base"/></joint>')
    message = refused(UrdfArmDescription(path, "tip"), "robot.urdf")
    assert "'free'" in message and "floating" in message


def test_root_attached_to_world_twice(tmp_path):
    weld = '<joint name="{}" type="fixed"><parent link="world"/><child link="{}"/></joint>'
    path = write(tmp_path, '<link name="world"/>', link("base"), link("l1"),
                 weld.format("w1", "base"), weld.format("w2", "l1"))
    message = refused(UrdfArmDescription(path, "l1"), "robot.urdf")
    assert "w1, w2" in message


def test_link_without_inertia_moved_by_a_controlled_joint(tmp_path):
    path = two_link(tmp_path, l2=link("l2", inertial=False))
    message = refused(UrdfArmDescription(path, "tip"), "robot.urdf")
    assert "'l2'" in message and "'j2'" in message and "inertia" in message


def test_negative_mass(tmp_path):
    """Drake would replace it with a warning; the loader refuses it."""
    message = refused(UrdfArmDescription(two_link(tmp_path, l1=link("l1", mass=-1.0)), "tip"),
                      "robot.urdf")
    assert "'l1'" in message and "mass" in message


def test_bad_xml(tmp_path):
    path = tmp_path / "broken.urdf"
    path.write_text('<robot name="r"><link name="a"></robot>')
    assert "XML" in refused(UrdfArmDescription(str(path), "a"), "robot.urdf")


def test_not_a_urdf(tmp_path):
    path = tmp_path / "sdf.urdf"
    path.write_text('<sdf version="1.7"><model name="m"/></sdf>')
    assert "<sdf>" in refused(UrdfArmDescription(str(path), "m"), "robot.urdf")


def test_missing_file(tmp_path):
    refused(UrdfArmDescription(str(tmp_path / "none.urdf"), "a"), "robot.urdf")


@pytest.mark.parametrize("change, words", [
    ({"j2": joint("j2", "l1", "nowhere")}, "nowhere"),  # a child link that does not exist
    ({"j2": joint("j2", "l1", "l2", axis="0 0 0")}, "axis is zero"),
    ({"j2": joint("j2", "l1", "l2", origin="a b c")}, "xyz"),
    ({"j2": joint("j2", "l1", "base")}, "j2"),  # a loop
])
def test_xml_that_drake_refuses(tmp_path, change, words):
    message = refused(UrdfArmDescription(two_link(tmp_path, **change), "l1"), "robot.urdf")
    assert words in message and "<literal-string>" not in message


@pytest.mark.parametrize("change, words", [
    ({"j2": joint("j2", "l1", "l2", axis="0 0 0")}, "zero axis"),
    ({"j2": joint("j2", "l1", "l2", origin="a b")}, "'a b'"),
])
def test_bad_locked_joint(tmp_path, change, words):
    """Errors in a joint the loader welds itself (Drake never sees its axis)."""
    assert words in refused(UrdfArmDescription(two_link(tmp_path, **change), "l1",
                                               joints=("j1",)), "robot.urdf")


def test_bad_effort_limit(tmp_path):
    path = two_link(tmp_path, j2=joint("j2", "l1", "l2", effort="lots"))
    assert "'lots'" in refused(UrdfArmDescription(path, "tip"), "robot.urdf")


def test_two_root_links(tmp_path):
    path = two_link(tmp_path, extra=link("loose"))
    assert "2 root links" in refused(UrdfArmDescription(path, "tip"), "robot.urdf")


def test_robot_package_not_installed(monkeypatch):
    def missing(name):
        raise importlib.metadata.PackageNotFoundError(name)

    monkeypatch.setattr(urdf_arm.importlib.metadata, "distribution", missing)
    message = refused(UrdfArmDescription("panda"), "robot.urdf")
    assert urdf_arm.ROBOT_PACKAGE in message and "pip install" in message


def test_known_robots_load():
    try:
        importlib.metadata.distribution(urdf_arm.ROBOT_PACKAGE)
    except importlib.metadata.PackageNotFoundError:
        pytest.skip(f"{urdf_arm.ROBOT_PACKAGE} is not installed")
    for name, n in (("panda", 7), ("ur5", 6)):
        plant, arm = MakeUrdfArmPlant(UrdfArmDescription(name))
        assert plant.num_positions() == n == len(arm.joints) == plant.num_actuators()
