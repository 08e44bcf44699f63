"""UrdfArmPoseModel (position and orientation rows) on the Panda: the SO(3)
functions against Pinocchio's log3 and Jlog3 and against central
differences; x, J, J̇ q̇ and ∂J/∂q against central differences of the
kinematics and each other."""

import importlib.metadata

import numpy as np
import pytest
from pydrake.common.eigen_geometry import AngleAxis
from pydrake.math import RotationMatrix

from systems.models.urdf_arm_pose_model import (UrdfArmPoseModel, hat, left_jacobian_inverse,
                                                left_jacobian_inverse_rate, so3_log)
from systems.objectives.objective_specs import build_objectives
from systems.objectives.urdf_arm_objectives import arm_objective_model
from systems.plants.urdf_arm import ROBOT_PACKAGE, UrdfArmDescription, MakeUrdfArmPlant

rng = np.random.default_rng(30)


def rotation(phi):
    """exp(φ̂) by Drake (angle-axis)."""
    theta = np.linalg.norm(phi)
    if theta == 0.0:
        return np.eye(3)
    return RotationMatrix(AngleAxis(theta, phi / theta)).matrix()


PHIS = [v / np.linalg.norm(v) * theta for v, theta in
        zip(rng.normal(size=(8, 3)), (1e-7, 1e-5, 3e-4, 5e-3, 2e-2, 0.3, 1.0, 3.0))]


@pytest.mark.parametrize("phi", PHIS)
def test_log_and_left_jacobian_inverse(phi):
    np.testing.assert_allclose(so3_log(rotation(phi)), phi, rtol=1e-12, atol=1e-15)
    A = left_jacobian_inverse(phi)
    # ω = J_l φ̇: J_l = I + (1 − cos θ)/θ² φ̂ + (θ − sin θ)/θ³ φ̂² is A's inverse.
    theta, P = np.linalg.norm(phi), hat(phi)
    J_l = np.eye(3) + (1 - np.cos(theta)) / theta ** 2 * P + \
        (theta - np.sin(theta)) / theta ** 3 * P @ P
    if theta > 0.1:  # the closed form of J_l cancels at small θ
        np.testing.assert_allclose(A @ J_l, np.eye(3), rtol=0, atol=1e-14)
    pin = pytest.importorskip("pinocchio")
    np.testing.assert_allclose(so3_log(rotation(phi)), pin.log3(rotation(phi)), rtol=0,
                               atol=1e-14 * max(1.0, theta))
    # J_l⁻¹(φ) = J_r⁻¹(φ)ᵀ, Pinocchio's Jlog3 (which loses 1e-10 near θ = 3e-4, its
    # series' threshold: ours is exact there, against 40-digit arithmetic)
    np.testing.assert_allclose(A, pin.Jlog3(rotation(phi)).T, rtol=0, atol=2e-10)


@pytest.mark.parametrize("phi", PHIS)
def test_left_jacobian_inverse_rate(phi):
    phi_dot = rng.normal(size=3)
    step = 1e-5  # the central difference's error ~1e-10
    fd = (left_jacobian_inverse(phi + step * phi_dot)
          - left_jacobian_inverse(phi - step * phi_dot)) / (2 * step)
    np.testing.assert_allclose(left_jacobian_inverse_rate(phi, phi_dot), fd, rtol=0, atol=1e-9)


def test_log_refuses_a_half_turn():
    with pytest.raises(ValueError, match="π"):
        so3_log(np.diag([1.0, -1.0, -1.0]))


@pytest.fixture(scope="module")
def panda():
    try:
        importlib.metadata.distribution(ROBOT_PACKAGE)
    except importlib.metadata.PackageNotFoundError:
        pytest.skip(f"{ROBOT_PACKAGE} is not installed")
    plant, arm = MakeUrdfArmPlant(UrdfArmDescription("panda"))
    return UrdfArmPoseModel(plant, arm.end_effector)


NOMINAL = np.array([0.0, -0.5, 0.0, -2.0, 0.0, 1.6, 0.8])


def test_pose_kinematics(panda):
    """At q = 0 φ = 0; at nearby states J, J̇ q̇ and ∂J/∂q agree with central
    differences, J̇ q̇ = Σ_k ∂J/∂q_k q̇_k q̇, and the state calls with `kinematics`."""
    model, step = panda, 1e-6
    np.testing.assert_array_equal(model.kinematics(np.zeros(7))[0][3:], 0.0)
    for _ in range(3):
        q, qdot = NOMINAL + rng.uniform(-0.4, 0.4, 7), rng.normal(size=7)
        x, J = model.kinematics(q)
        assert x.shape == (6,) and J.shape == (6, 7) and np.linalg.norm(x[3:]) > 0.1
        fd = np.column_stack([(model.kinematics(q + step * e)[0]
                               - model.kinematics(q - step * e)[0]) / (2 * step)
                              for e in np.eye(7)])
        np.testing.assert_allclose(J, fd, rtol=0, atol=1e-8)
        dJ = model.jacobian_derivatives(q)
        fd = np.array([(model.kinematics(q + step * e)[1] - model.kinematics(q - step * e)[1])
                       / (2 * step) for e in np.eye(7)])
        np.testing.assert_allclose(dJ, fd, rtol=0, atol=1e-7)
        np.testing.assert_allclose(dJ, dJ.transpose(2, 1, 0), rtol=0, atol=1e-12)
        model.set_state(q, qdot)
        x_s, J_s, Jdot_qdot = model.calc_task_kinematics()
        np.testing.assert_allclose(x_s, x, rtol=0, atol=1e-15)
        np.testing.assert_allclose(J_s, J, rtol=0, atol=1e-15)
        np.testing.assert_allclose(Jdot_qdot, np.einsum("kij,k,j->i", dJ, qdot, qdot), rtol=0,
                                   atol=1e-12 * np.abs(Jdot_qdot).max())
        # J̇ q̇ = d/dt (J) q̇ along q(t) = q + t q̇
        fd = (model.kinematics(q + step * qdot)[1] - model.kinematics(q - step * qdot)[1]) \
            / (2 * step) @ qdot
        np.testing.assert_allclose(Jdot_qdot, fd, rtol=0, atol=1e-7)
        assert np.abs(Jdot_qdot[3:]).max() > 1e-2


def test_pose_manipulability_gradient(panda):
    """The manipulability of the 6-row J, its gradient from the closed-form
    ∂J/∂q against central differences of its value."""
    objective = build_objectives(["manipulability"], arm_objective_model(panda)).objectives[0]
    step = 1e-6
    for _ in range(3):
        q = NOMINAL + rng.uniform(-0.4, 0.4, 7)
        w, gradient = objective(q)
        assert w > 1e-3
        fd = np.array([(objective.value(q + step * e) - objective.value(q - step * e)) / (2 * step)
                       for e in np.eye(7)])
        np.testing.assert_allclose(gradient, fd, rtol=0, atol=1e-7)
        assert np.abs(gradient).max() > 1e-3
