"""The Franka Panda on the reference platform (issue #30): the plant's
layout, the model against the plant, the wheel constraints and support
forces on its tree, and each method's shipped scenario over a short run."""

import dataclasses as dc
import re

import numpy as np
import pytest
from pydrake.common.yaml import yaml_load_typed
from pydrake.multibody.tree import BodyIndex
from pydrake.systems.framework import DiagramBuilder

from conftest import constant_actuation
from diagrams.builders.mobile import AddMobilePlant
from diagrams.configs.mobile import MobileRobotConfig
from diagrams.loading.scenario_io import ScenarioError, load_scenario, with_duration
from diagrams.running.run import SCHEMAS, run_scenario
from systems.models.mobile_arm_model import MobileArmModel
from systems.objectives.support_forces import QuasiStaticSupport, support_matrix
from systems.plants.mobile_arm import PANDA_MOUNT_XYZ, PANDA_READY, panda_on_platform

pytest.importorskip("cmeel")  # example-robot-data's runtime (the optional extra `robots`)

PARAMS = panda_on_platform()
ZETA0 = np.r_[np.zeros(5), PANDA_READY]
# Each shipped scenario and the largest |x − x_d| (m) of its first 0.3 s: the
# model-based methods track within millimetres; RANNC (no model) sags at first
# (9.4 cm at 0.3 s, then about 2 cm once its integral holds the arm).
SCENARIOS = {"mm_panda_egpm_fuzzy_nn": 0.12, "mm_panda_dls_gpm": 0.01,
             "mm_panda_multipriority_nonlinear": 0.01, "mm_panda_multipriority_adaptive": 0.02,
             "mm_panda_hqp": 0.01}


@pytest.fixture(scope="module")
def model():
    return MobileArmModel(PARAMS)


def panda_robot():
    return yaml_load_typed(schema=MobileRobotConfig, data="arm: {urdf: panda}")


def test_the_plant_has_the_platform_then_the_panda(model):
    plant = model.plant
    assert (plant.num_positions(), plant.num_velocities(), plant.num_actuators()) == (12, 12, 9)
    names = plant.GetPositionNames(add_model_instance_prefix=False)
    assert names[:5] == ["base_x", "base_y", "base_qz", "left_wheel_joint_q",
                         "right_wheel_joint_q"]
    assert names[5:] == [f"panda_joint{k}_q" for k in range(1, 8)]
    assert (model.num_reduced, list(model.reduced_speed_indices)) == (9, list(range(3, 12)))
    # The limits are the Panda URDF's (joint 4 is never straight: upper −0.0698).
    assert PARAMS.arm_upper_limits[3] == pytest.approx(-0.0698)
    assert PARAMS.effort_limits == (30.0, 30.0, 87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0)
    X = plant.GetFrameByName("panda_link0").CalcPoseInWorld(plant.CreateDefaultContext())
    np.testing.assert_allclose(X.translation(), PANDA_MOUNT_XYZ, atol=1e-12)


def test_jacobian_is_the_derivative_of_the_task_along_the_reduced_speeds(model):
    rng = np.random.default_rng(3)
    zeta = ZETA0 + np.r_[rng.normal(size=3), rng.normal(size=2), 0.3 * rng.normal(size=7)]
    x, J = model.kinematics(zeta)
    S = model.reduced_velocity_matrix(zeta)
    step = 1e-6
    for k in range(9):
        dx = (model.kinematics(zeta + step * S[:, k])[0]
              - model.kinematics(zeta - step * S[:, k])[0]) / (2 * step)
        np.testing.assert_allclose(J[:, k], dx, atol=1e-8)
    model.set_state(zeta, rng.normal(size=9))
    np.testing.assert_allclose(model.calc_reduced_jacobian(), J, atol=1e-12)
    dJ = model.jacobian_derivatives(zeta)
    assert dJ.shape == (9, 3, 9) and np.abs(dJ).max() > 0.1


def test_reduced_dynamics_are_the_constrained_plants(model):
    """M̄ = S̄ᵀ M S̄, and M̄ q̈ + V̄ q̇ + Ḡ = τ for the accelerations the plant
    has with the WheelConstraints' forces."""
    builder = DiagramBuilder()
    plant, wheels, _, _, _ = AddMobilePlant(builder, panda_robot(), 0.0, 0.0)
    source = constant_actuation(builder, plant, wheels)
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    rng = np.random.default_rng(7)
    zeta = ZETA0 + 0.3 * rng.normal(size=12)
    qdot = rng.normal(size=9)
    tau = rng.normal(scale=5.0, size=9)
    model.set_state(zeta, qdot)
    plant_context = plant.GetMyMutableContextFromRoot(context)
    plant.SetPositions(plant_context, zeta)
    plant.SetVelocities(plant_context, model.zeta_dot(zeta, qdot))
    source.get_mutable_source_value(source.GetMyMutableContextFromRoot(context)).set_value(tau)
    vdot = diagram.EvalTimeDerivatives(context).CopyToVector()[12:]
    M_bar, V_bar_qdot, G_bar = model.calc_reduced_dynamics()
    S = model.S_bar
    np.testing.assert_allclose(M_bar, S.T @ plant.CalcMassMatrix(plant_context) @ S, atol=1e-12)
    residual = wheels.GetOutputPort("constraint_residual").Eval(
        wheels.GetMyContextFromRoot(context))
    np.testing.assert_allclose(residual, 0.0, atol=1e-12)
    np.testing.assert_allclose(M_bar @ vdot[3:] + V_bar_qdot + G_bar, tau, atol=1e-9)
    # V̄ w at w = q̇ is V̄ q̇.
    np.testing.assert_allclose(model.calc_reduced_velocity_product(qdot), V_bar_qdot,
                               atol=1e-10)


def test_support_forces_at_rest_carry_the_weight_as_the_quasi_static_ones(model):
    """Held still at q0 by gravity compensation (τ = Ḡ), the ground carries
    m g, and the dynamic N equal the quasi-static N of the centre of mass."""
    builder = DiagramBuilder()
    plant, wheels, support, _, _ = AddMobilePlant(builder, panda_robot(), 50.0, 0.0)
    model.set_state(ZETA0)
    G_bar = model.calc_reduced_dynamics()[2]
    constant_actuation(builder, plant, wheels, G_bar)
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    plant.SetPositions(plant.GetMyMutableContextFromRoot(context), ZETA0)
    np.testing.assert_allclose(diagram.EvalTimeDerivatives(context).CopyToVector()[12:], 0.0,
                               atol=1e-9)
    N = support.GetOutputPort("support_forces").Eval(support.GetMyContextFromRoot(context))
    quasi_static = QuasiStaticSupport(model)
    weight = plant.CalcTotalMass(plant.GetMyContextFromRoot(context)) * 9.81
    assert N.sum() == pytest.approx(weight, rel=1e-12)
    assert weight == pytest.approx(quasi_static.weight)
    np.testing.assert_allclose(N, quasi_static(ZETA0)[0], atol=1e-8)
    assert N.min() > 100.0  # the mount holds the ready pose well inside the support triangle


@pytest.mark.parametrize("field, yaml, message", [
    ("robot.arm.joints[2]", "arm: {urdf: panda, joints: [panda_joint1, panda_joint2, nope]}",
     "'nope' is not a joint"),
    ("robot.arm.urdf", "arm: {urdf: no_such_robot}", "neither a .urdf file"),
    ("robot.arm_mount.xyz", "arm: {urdf: panda}\narm_mount: {xyz: [0, 0]}", "3 entries"),
    ("robot.q0", "arm: {urdf: panda}\nq0: [0, 0, 0]", "7 entries"),
])
def test_a_bad_arm_block_is_refused_naming_the_field(field, yaml, message):
    robot = yaml_load_typed(schema=MobileRobotConfig, data=yaml)
    with pytest.raises(ScenarioError, match="^" + re.escape(f"field '{field}'") + ".*"
                       + re.escape(message)):
        robot.parameters()
        robot.initial_positions()


def test_without_an_arm_block_the_robot_is_the_reference_robot():
    robot = MobileRobotConfig()
    assert not robot.has_arm and robot.num_reduced() == 5
    assert robot.initial_positions() == [0.0] * 8
    assert robot.parameters().arm is None


@pytest.mark.parametrize("name, error_bound", SCENARIOS.items())
def test_each_method_runs_on_the_panda(name, error_bound, tmp_path):
    _, scenario = load_scenario(name, SCHEMAS)
    assert scenario.robot.has_arm and scenario.duration >= 3.0
    result = run_scenario(name, out_dir=tmp_path, duration=0.3, plots=False, quiet=True)
    arrays, meta = result.arrays, result.meta
    assert meta["events"] == [] and meta["simulated_time"] == pytest.approx(0.3)
    n = scenario.robot.num_reduced()
    assert arrays["q"].shape[1] == n + 3 and arrays["tau"].shape[1] == n
    np.testing.assert_allclose(arrays["q"][0, 5:], scenario.robot.initial_positions()[5:])
    # The path starts at the end effector at q0.
    assert np.abs(arrays["task_error"][0]).max() < 1e-4
    assert np.abs(arrays["task_error"]).max() < error_bound
    assert np.abs(arrays["constraint_residual"]).max() < 1e-6
    assert arrays["support_forces"].min() > 0.0
    # The results' static support forces are those at ζ(0), the ready pose.
    assert arrays["static_support_forces"].sum() == pytest.approx(arrays["total_weight"][0])
    np.testing.assert_allclose(arrays["static_support_forces"],
                               QuasiStaticSupport(MobileArmModel(scenario.robot.parameters()))(
                                   np.asarray(scenario.robot.initial_positions()))[0], rtol=1e-9)
    lift = arrays["support_forces"][0].sum() / arrays["total_weight"][0]
    if name in ("mm_panda_dls_gpm", "mm_panda_multipriority_nonlinear", "mm_panda_hqp"):
        assert lift == pytest.approx(1.0, abs=0.05)  # the exact model holds the arm up
    else:  # â(0) = 0.5 a, or RANNC without a model: the arm starts to fall
        assert lift < 0.95
    metrics = meta["metrics"]
    assert metrics["control_steps"] == 301 and np.isfinite(metrics["rms_position_error"])


def test_the_scenarios_limit_lists_follow_the_arm():
    _, scenario = load_scenario("mm_panda_dls_gpm", SCHEMAS)
    bad = dc.replace(scenario, controller=dc.replace(scenario.controller, K_P=[1.0, 1.0]))
    with pytest.raises(ScenarioError, match="controller.K_P"):
        with_duration(bad, 1.0)


def newton_euler_support_forces(plant, context):
    """N from Σ over every body of m (a_Cm − g) and İω terms, moments about O_m
    in P, with the plant's accelerations (independent of the wrench pass)."""
    g = plant.gravity_field().gravity_vector()
    X_WP = plant.GetBodyByName("platform").body_frame().CalcPoseInWorld(context)
    force, moment = np.zeros(3), np.zeros(3)
    for i in range(1, plant.num_bodies()):
        body = plant.get_body(BodyIndex(i))
        M = body.default_spatial_inertia()
        X_WB = body.body_frame().CalcPoseInWorld(context)
        V = body.body_frame().CalcSpatialVelocityInWorld(context)
        A = plant.EvalBodySpatialAccelerationInWorld(context, body)
        R = X_WB.rotation().matrix()
        r = R @ M.get_com()
        w, alpha = V.rotational(), A.rotational()
        a_cm = A.translational() + np.cross(alpha, r) + np.cross(w, np.cross(w, r))
        I_cm = R @ M.Shift(M.get_com()).CalcRotationalInertia().CopyToFullMatrix3() @ R.T
        f = M.get_mass() * (a_cm - g)
        force += f
        moment += (np.cross(X_WB.translation() + r - X_WP.translation(), f) + I_cm @ alpha
                   + np.cross(w, I_cm @ w))
    R_PW = X_WP.rotation().matrix().T
    f_P, m_P = R_PW @ force, R_PW @ moment
    return np.linalg.solve(support_matrix(PARAMS.contact_points), [f_P[2], m_P[0], m_P[1]])


def test_in_motion_the_support_forces_balance_the_pandas_inertial_forces(model):
    builder = DiagramBuilder()
    plant, wheels, support, _, _ = AddMobilePlant(builder, panda_robot(), 50.0, 0.0)
    source = constant_actuation(builder, plant, wheels)
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    plant_context = plant.GetMyMutableContextFromRoot(context)
    rng = np.random.default_rng(11)
    spread = []
    for _ in range(4):
        zeta = ZETA0 + np.r_[rng.uniform(-2, 2, 5), rng.uniform(-0.8, 0.8, 7)]
        plant.SetPositions(plant_context, zeta)
        plant.SetVelocities(plant_context, model.zeta_dot(zeta, rng.normal(size=9)))
        source.get_mutable_source_value(source.GetMyMutableContextFromRoot(context)).set_value(
            rng.uniform(-1, 1, 9) * np.array(PARAMS.effort_limits))
        N = support.GetOutputPort("support_forces").Eval(support.GetMyContextFromRoot(context))
        np.testing.assert_allclose(N, newton_euler_support_forces(plant, plant_context),
                                   atol=1e-8 * 600.0)
        a_Cm = plant.CalcCenterOfMassTranslationalAccelerationInWorld(plant_context)
        mass = plant.CalcTotalMass(plant_context)
        assert N.sum() == pytest.approx(mass * (9.81 + a_Cm[2]), rel=1e-9)
        spread.append(abs(N - QuasiStaticSupport(model)(zeta)[0]).max())
    assert max(spread) > 20.0  # the dynamic load is far from the static one
