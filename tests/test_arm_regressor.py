"""MakeArmRegressor on the Panda and the UR5 of example-robot-data: the
tree regressor in base parameters reproduces Drake's inverse dynamics and,
independently, Pinocchio's (built from the same URDF text), with q̇_r ≠ q̇
(the Christoffel C by polarisation of Pinocchio's RNEA)."""

import importlib.metadata

import numpy as np
import pytest
from pydrake.multibody.tree import MultibodyForces

from systems.models.base_parameter_regressor import MakeArmRegressor
from systems.models.rigid_body_tree import TreeModel, tree_kinematics, tree_point_kinematics
from systems.models.tree_regressor import inertial_parameters, tree_regressor
from systems.models.urdf_arm_model import UrdfArmModel
from systems.plants.urdf_arm import (KNOWN_ROBOTS, ROBOT_PACKAGE, UrdfArmDescription,
                                     MakeUrdfArmPlant, arm_urdf)

try:
    importlib.metadata.distribution(ROBOT_PACKAGE)
except importlib.metadata.PackageNotFoundError:
    pytest.skip(f"{ROBOT_PACKAGE} is not installed", allow_module_level=True)

# robot → (number of base parameters, joints): 43 inertial combinations + 7 frictions,
# 36 + 6 (measured: the rank of Y stacked at random states).
EXPECTED = {"panda": (50, 7), "ur5": (42, 6)}
RELATIVE = 1e-10


@pytest.fixture(scope="module", params=sorted(EXPECTED))
def arm(request):
    plant, arm = MakeUrdfArmPlant(UrdfArmDescription(request.param))
    return request.param, plant, MakeArmRegressor(plant)


def states(n, count, seed):
    rng = np.random.default_rng(seed)
    for _ in range(count):
        yield rng.uniform(-np.pi, np.pi, n), *rng.normal(size=(3, n)) * 2.0


def close(actual, expected):
    np.testing.assert_allclose(actual, expected, rtol=0,
                               atol=RELATIVE * max(1.0, np.abs(expected).max()))


def test_tree_model_is_the_plant(arm):
    """TreeModel's M and h = C q̇ − τ_g are the plant's (the Panda's joint
    frames have arbitrary rpy origins, welds lumped: the hand, the fingers),
    and so are the end effector's p, J and J̇ q̇ by `tree_point_kinematics`."""
    name, plant, _ = arm
    tree = TreeModel(plant)
    model = UrdfArmModel(plant, KNOWN_ROBOTS[name].end_effector)
    link, p_L = tree.point_in_link(model.end_effector)
    n = plant.num_velocities()
    context = plant.CreateDefaultContext()
    for q, v, _, _ in states(n, 3, seed=5):
        plant.SetPositions(context, q)
        plant.SetVelocities(context, v)
        M, h = tree(q, v)
        close(M, plant.CalcMassMatrix(context))
        close(h, plant.CalcBiasTerm(context) - plant.CalcGravityGeneralizedForces(context))
        R, o, z = np.empty((n, 3, 3)), np.empty((n, 3)), np.empty((n, 3))
        tree_kinematics(q, tree.links, R, o, z, np.empty((n, 3)), np.empty((n, 3, 3)))
        p, J, Jdot_v = np.empty(3), np.empty((3, n)), np.empty(3)
        tree_point_kinematics(tree.links, R, o, z, v, link, p_L, p, J, Jdot_v)
        model.set_state(q, v)
        for ours, drakes in zip((p, J, Jdot_v), model.calc_task_kinematics()):
            close(ours, drakes)


def test_sizes_and_names(arm):
    name, plant, (regressor, a, names) = arm
    r, n = EXPECTED[name]
    assert plant.num_velocities() == n
    assert regressor.num_parameters == len(a) == len(names) == r
    assert names[-n:] == [f"c{j + 1}" for j in range(n)]  # the joint frictions
    assert len(set(names)) == r
    Y = np.vstack([regressor(*x) for x in states(n, 20, seed=6)])
    assert Y.shape == (20 * n, r) and np.linalg.matrix_rank(Y) == r


def test_regressor_is_drakes_inverse_dynamics(arm):
    """Y_b(q, q̇, q̇, q̈) a = M q̈ + C q̇ + D q̇ − τ_g (CalcInverseDynamics with
    gravity and joint damping), and Y_b a = Y θ of the full tree regressor."""
    _, plant, (regressor, a, _) = arm
    context = plant.CreateDefaultContext()
    tree = TreeModel(plant)
    theta = inertial_parameters(tree)
    for q, v, _, qdd in states(plant.num_velocities(), 5, seed=7):
        plant.SetPositions(context, q)
        plant.SetVelocities(context, v)
        forces = MultibodyForces(plant)
        plant.CalcForceElementsContribution(context, forces)
        tau = plant.CalcInverseDynamics(context, qdd, forces)
        close(regressor(q, v, v, qdd) @ a, tau)
        close(regressor(q, v, v, qdd) @ a, tree_regressor(tree, q, v, v, qdd) @ theta)
        M = plant.CalcMassMatrix(context)
        close(regressor.mass_times(q, qdd, regressor.mass_matrix_metric(a)), M @ qdd)


def test_regressor_is_pinocchios_inverse_dynamics(arm):
    """Y_b(q, q̇, q̇_r, q̈_r) a = M q̈_r + C(q, q̇) q̇_r + D q̇_r + g, from
    Pinocchio: M by crba, g by computeGeneralizedGravity, C(q, q̇) q̇_r =
    ¼ (rnea(q, q̇ + q̇_r, 0) − rnea(q, q̇ − q̇_r, 0)) (Christoffel)."""
    pin = pytest.importorskip("pinocchio")
    name, plant, (regressor, a, _) = arm
    P = pin.buildModelFromXML(arm_urdf(UrdfArmDescription(name))[0])
    data = P.createData()
    n = P.nv
    zero = np.zeros(n)
    for q, v, v_r, a_r in states(n, 5, seed=8):
        M = pin.crba(P, data, q)
        M = np.triu(M) + np.triu(M, 1).T
        g = pin.computeGeneralizedGravity(P, data, q).copy()
        C_v_r = 0.25 * (pin.rnea(P, data, q, v + v_r, zero) - pin.rnea(P, data, q, v - v_r, zero))
        expected = M @ a_r + C_v_r + P.damping * v_r + g
        close(regressor(q, v, v_r, a_r) @ a, expected)
        assert np.abs(C_v_r).max() > 1e-2
