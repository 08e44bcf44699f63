"""UrdfArmModel on the Panda and the UR5 of example-robot-data against
Pinocchio, built from the same URDF text (the locked joints welded):
M, C q̇, g, the end effector's J and J̇ q̇ at random states, and ∂J/∂q
against finite differences and J̇ q̇."""

import importlib.metadata

import numpy as np
import pytest

from systems.models.urdf_arm_model import UrdfArmModel
from systems.plants.urdf_arm import ROBOT_PACKAGE, UrdfArmDescription, MakeUrdfArmPlant, arm_urdf

pin = pytest.importorskip("pinocchio")
try:
    importlib.metadata.distribution(ROBOT_PACKAGE)
except importlib.metadata.PackageNotFoundError:
    pytest.skip(f"{ROBOT_PACKAGE} is not installed", allow_module_level=True)

ROBOTS = ["panda", "ur5"]
RELATIVE = 1e-9  # round-off: two O(n) recursions in double precision agree to ~1e-15


class Arm:
    """The arm's plant and model, and the Pinocchio model of the same text."""

    def __init__(self, name):
        description = UrdfArmDescription(name)
        self.plant, self.arm = MakeUrdfArmPlant(description)
        self.model = UrdfArmModel(self.plant, self.arm.end_effector)
        self.pin = pin.buildModelFromXML(arm_urdf(description)[0])
        self.data = self.pin.createData()
        self.frame = self.pin.getFrameId(self.arm.end_effector)
        self.n = self.plant.num_velocities()


@pytest.fixture(scope="module", params=ROBOTS)
def arm(request):
    return Arm(request.param)


def states(n, count, seed):
    rng = np.random.default_rng(seed)
    for _ in range(count):
        yield rng.uniform(-np.pi, np.pi, n), rng.normal(size=n) * 2.0


def close(actual, expected):
    np.testing.assert_allclose(actual, expected, rtol=0,
                               atol=RELATIVE * max(1.0, np.abs(expected).max()))


def test_joint_order_and_data_are_pinocchios(arm):
    """Pinocchio's joints (after the universe) are the plant's controlled joints,
    in the plant's velocity order, with the same damping, and both have gravity
    9.81 m/s² down; the end effector is a body frame of Pinocchio's."""
    names = list(arm.arm.joints)
    starts = [arm.plant.GetJointByName(j, arm.arm.instance).velocity_start() for j in names]
    assert starts == list(range(arm.n))
    assert list(arm.pin.names)[1:] == names
    assert arm.pin.nq == arm.pin.nv == arm.n == len(names)
    assert list(arm.pin.idx_vs)[1:] == starts
    np.testing.assert_array_equal(arm.pin.damping, arm.model._damping)
    np.testing.assert_array_equal(arm.pin.gravity.linear,
                                  arm.plant.gravity_field().gravity_vector())
    assert arm.pin.frames[arm.frame].name == arm.arm.end_effector
    assert arm.pin.frames[arm.frame].type == pin.FrameType.BODY


def test_dynamics_are_pinocchios(arm):
    """M̄ = crba, V̄ q̇ = rnea(q, q̇, 0) − g + D q̇, Ḡ = g, and V̄ w (the
    Christoffel C(q, q̇) w + D w) = ¼ (rnea(q̇ + w) − rnea(q̇ − w)) + D w."""
    model, P, data = arm.model, arm.pin, arm.data
    w_rng = np.random.default_rng(3)
    for q, qdot in states(arm.n, 5, seed=1):
        M_bar, V_bar_qdot, G_bar = model.reduced_dynamics(q, qdot)
        M = pin.crba(P, data, q)
        M = np.triu(M) + np.triu(M, 1).T
        g = pin.computeGeneralizedGravity(P, data, q).copy()
        bias = pin.rnea(P, data, q, qdot, np.zeros(arm.n)) - g
        close(M_bar, M)
        close(G_bar, g)
        close(V_bar_qdot, bias + P.damping * qdot)
        assert np.abs(bias).max() > 1e-2
        w = w_rng.normal(size=arm.n)
        zero = np.zeros(arm.n)
        christoffel = 0.25 * (pin.rnea(P, data, q, qdot + w, zero) - pin.rnea(P, data, q, qdot - w,
                                                                              zero))
        close(model.reduced_velocity_product(q, qdot, w), christoffel + P.damping * w)


def test_end_effector_kinematics_are_pinocchios(arm):
    """x = p_WE, J (translational, world-aligned) and J̇ q̇ (the classical
    acceleration at q̈ = 0), by the state calls and by `kinematics`."""
    model, P, data = arm.model, arm.pin, arm.data
    for q, qdot in states(arm.n, 5, seed=2):
        pin.forwardKinematics(P, data, q, qdot, np.zeros(arm.n))
        pin.updateFramePlacements(P, data)
        x = data.oMf[arm.frame].translation.copy()
        J = pin.computeFrameJacobian(P, data, q, arm.frame, pin.LOCAL_WORLD_ALIGNED)[:3]
        Jdot_qdot = pin.getFrameClassicalAcceleration(P, data, arm.frame,
                                                      pin.LOCAL_WORLD_ALIGNED).linear
        model.set_state(q, qdot)
        x_m, J_m, bias_m = model.calc_task_kinematics()
        close(x_m, x)
        close(J_m, J)
        close(bias_m, Jdot_qdot)
        x_q, J_q = model.kinematics(q)
        close(x_q, x)
        close(J_q, J)
        assert np.abs(Jdot_qdot).max() > 1e-2


def test_jacobian_derivatives(arm):
    """∂J/∂q against central differences of `kinematics` (step 1e-6: error
    ~1e-11), and Σ_k ∂J/∂q_k q̇_k q̇ = J̇ q̇ to round-off."""
    model, step = arm.model, 1e-6
    for q, qdot in states(arm.n, 3, seed=4):
        dJ = model.jacobian_derivatives(q)
        assert dJ.shape == (arm.n, 3, arm.n)
        fd = np.array([(model.kinematics(q + step * e)[1] - model.kinematics(q - step * e)[1])
                       / (2 * step) for e in np.eye(arm.n)])
        np.testing.assert_allclose(dJ, fd, rtol=0, atol=1e-8)
        model.set_state(q, qdot)
        close(np.einsum("kij,k,j->i", dJ, qdot, qdot), model.calc_reduced_jacobian_bias())
        # Column j of ∂J/∂q_k is ∂²x/∂q_j∂q_k: symmetric in (j, k).
        np.testing.assert_allclose(dJ, dJ.transpose(2, 1, 0), rtol=0, atol=1e-12)
