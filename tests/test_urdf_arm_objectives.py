"""The 3-D objectives of a URDF arm (systems.objectives.urdf_arm_objectives)
on the Panda: its limits are the URDF's (and Pinocchio's), the critical
points are Pinocchio's joint origins with finite-difference Jacobians, and
the gradients of manipulability, joint limits and obstacle distance agree
with central differences of their values (on the Panda and the UR5)."""

import importlib.metadata
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from systems.models.urdf_arm_model import UrdfArmModel, arm_limits
from systems.objectives.objective_specs import build_objectives
from systems.objectives.urdf_arm_objectives import arm_objective_model
from systems.plants.urdf_arm import (ROBOT_PACKAGE, UrdfArmDescription, MakeUrdfArmPlant, arm_urdf,
                                     resolve_urdf)

try:
    importlib.metadata.distribution(ROBOT_PACKAGE)
except importlib.metadata.PackageNotFoundError:
    pytest.skip(f"{ROBOT_PACKAGE} is not installed", allow_module_level=True)

PANDA = UrdfArmDescription("panda")


@pytest.fixture(scope="module")
def panda():
    plant, arm = MakeUrdfArmPlant(PANDA)
    return plant, arm, UrdfArmModel(plant, arm.end_effector)


def urdf_limits(joints):
    """(lower, upper, velocity, effort) of the joints, read from the file itself."""
    root = ET.parse(resolve_urdf(PANDA.urdf)[0]).getroot()
    limit = {j.get("name"): j.find("limit") for j in root.findall("joint")}
    return np.array([[float(limit[name].get(key)) for name in joints]
                     for key in ("lower", "upper", "velocity", "effort")])


def test_limits_are_the_urdfs(panda):
    plant, arm, _ = panda
    limits = arm_limits(plant)
    lower, upper, velocity, effort = urdf_limits(arm.joints)
    np.testing.assert_array_equal(limits.lower, lower)
    np.testing.assert_array_equal(limits.upper, upper)
    np.testing.assert_array_equal(limits.velocity, velocity)
    np.testing.assert_array_equal(limits.effort, effort)
    k = arm.joints.index("panda_joint4")
    assert (limits.lower[k], limits.upper[k], limits.velocity[k], limits.effort[k]) == \
        (-3.0718, -0.0698, 2.175, 87.0)
    assert limits.effort[-1] == 12.0 and limits.velocity[-1] == 2.61


def test_limits_are_pinocchios(panda):
    pin = pytest.importorskip("pinocchio")
    plant, _, _ = panda
    P = pin.buildModelFromXML(arm_urdf(PANDA)[0])
    limits = arm_limits(plant)
    np.testing.assert_array_equal(limits.lower, P.lowerPositionLimit)
    np.testing.assert_array_equal(limits.upper, P.upperPositionLimit)
    np.testing.assert_array_equal(limits.velocity, P.velocityLimit)
    np.testing.assert_array_equal(limits.effort, P.effortLimit)


def random_q(plant, count, seed):
    rng = np.random.default_rng(seed)
    limits = arm_limits(plant)
    return [rng.uniform(limits.lower, limits.upper) for _ in range(count)]


def test_critical_points(panda):
    """k = 8 points: the 7 joints' child-link origins (Pinocchio's joint
    placements oMi) and the end effector; Jacobians by central differences."""
    plant, arm, model = panda
    pin = pytest.importorskip("pinocchio")
    P = pin.buildModelFromXML(arm_urdf(PANDA)[0])
    data = P.createData()
    step = 1e-6
    for q in random_q(plant, 3, seed=1):
        points, jacobians = model.critical_points(q)
        assert points.shape == (8, 3) and jacobians.shape == (8, 3, 7)
        pin.forwardKinematics(P, data, q)
        np.testing.assert_allclose(points[:7], [data.oMi[j].translation for j in range(1, 8)],
                                   rtol=0, atol=1e-14)
        np.testing.assert_allclose(points[7], model.kinematics(q)[0], rtol=0, atol=0)
        np.testing.assert_allclose(jacobians[7], model.kinematics(q)[1], rtol=0, atol=0)
        fd = np.stack([(model.critical_points(q + step * e)[0]
                        - model.critical_points(q - step * e)[0]) / (2 * step)
                       for e in np.eye(7)], axis=-1)
        np.testing.assert_allclose(jacobians, fd, rtol=0, atol=1e-9)
        # Link 1 turns about the base's z: its origin does not move with any joint.
        assert np.abs(jacobians[0]).max() == 0.0 and np.abs(jacobians[7]).max() > 0.1


@pytest.fixture(scope="module")
def ur5():
    plant, arm = MakeUrdfArmPlant(UrdfArmDescription("ur5"))
    return plant, arm, UrdfArmModel(plant, arm.end_effector)


@pytest.mark.parametrize("robot", ["panda", "ur5"])
@pytest.mark.parametrize("name", ["manipulability", "joint_limits", "obstacle_distance"])
def test_gradients_against_central_differences(request, robot, name):
    plant, _, model = request.getfixturevalue(robot)
    n = plant.num_velocities()
    obstacles = [[0.6, 0.4, 0.2], [-0.5, -0.5, 0.6]]
    objective = build_objectives([name], arm_objective_model(model, obstacles)).objectives[0]
    step, moving = 1e-6, []
    for q in random_q(plant, 4, seed=2):
        w, gradient = objective(q)
        fd = np.array([(objective(q + step * e)[0] - objective(q - step * e)[0]) / (2 * step)
                       for e in np.eye(n)])
        np.testing.assert_allclose(gradient, fd, rtol=0, atol=1e-7 * max(1.0, abs(w)))
        # (the obstacle's nearest point may be link 1's origin, which no joint moves)
        moving.append(np.abs(gradient).max() > 1e-3)
        if name == "manipulability":
            _, J = model.kinematics(q)
            assert w == pytest.approx(np.sqrt(np.linalg.det(J @ J.T)), rel=1e-12)
    assert sum(moving) >= (2 if name == "obstacle_distance" else 4)
