"""Kind arm_task_space: every method on the Panda and the UR5 from their URDFs
(example-robot-data), short runs; the robot block's bad input in one line."""

import dataclasses as dc

import numpy as np
import pytest

pytest.importorskip("pydrake")
from diagrams.configs.arm_task_space import ArmTaskSpaceScenario  # noqa: E402
from diagrams.loading.scenario_io import ScenarioError, load_scenario, with_duration  # noqa: E402
from diagrams.running.run import SCHEMAS, build  # noqa: E402
from diagrams.running.simulate import simulate  # noqa: E402
from systems.plants.urdf_arm import robot_package_root  # noqa: E402
from systems.plants.mobile_manipulator import RobotDataError  # noqa: E402

try:
    robot_package_root()
except RobotDataError:
    pytest.skip("example-robot-data is not installed", allow_module_level=True)

METHODS = ("egpm_fuzzy_nn", "dls_gpm", "multipriority_nonlinear", "multipriority_adaptive", "hqp")


def run(name, duration, **fields):
    _, scenario = load_scenario(name, SCHEMAS)
    scenario = dc.replace(with_duration(scenario, duration), **fields)
    return simulate(build(scenario), name, quiet=True)


@pytest.mark.parametrize("robot", ["panda", "ur5"])
@pytest.mark.parametrize("method", METHODS)
def test_every_method_runs_on_the_urdf_arms_with_per_step_metrics(robot, method):
    arrays, meta = run(f"{robot}_{method}", 0.3)
    assert meta["completed"] and not meta["events"]
    metrics = meta["metrics"]
    # Per-step metrics: one sample per control step.
    assert metrics["control_steps"] == pytest.approx(0.3 / 1e-3, abs=1)
    # The run starts on the path (x(q0) = p_d(0)) and stays within a few cm of it.
    assert metrics["peak_position_error"] < 0.03
    effort = np.asarray(arrays["effort_limits"])
    assert len(effort) == {"panda": 7, "ur5": 6}[robot]
    assert np.all(effort > 0)


def test_the_exact_model_baseline_converges_on_the_panda():
    """DLS-GPM with the nominal URDF is computed torque: the error decays (its
    PD poles), a property that fails if the model's J̇q̇ or dynamics are wrong."""
    arrays, _ = run("panda_dls_gpm", 2.0)
    e = np.linalg.norm(arrays["task_error"], axis=1)
    t = arrays["t"]
    assert e[t >= 1.5].max() < 0.05 * e.max()


def test_the_ready_pose_and_the_urdf_limits_are_the_scenarios():
    _, scenario = load_scenario("panda_egpm_fuzzy_nn", SCHEMAS)
    q0 = scenario.initial_positions()
    np.testing.assert_allclose(q0, [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])
    plant, arm = scenario.arm()
    assert plant.GetPositionLowerLimits()[3] == pytest.approx(-3.0718)
    assert arm.effort_limits[0] == 87.0


@pytest.mark.parametrize("fields, named", [
    ({"q0": [0.0] * 6}, "q0"),
    ({"q0": [0.0, -0.785, 0.0, 0.5, 0.0, 1.571, 0.785]}, "q0[3]"),  # above the URDF's range
    ({"null_directions": [3, 2]}, "null_directions"),
    ({"null_directions": [4]}, "null_directions"),
])
def test_bad_arm_fields_are_named(fields, named):
    _, scenario = load_scenario("panda_egpm_fuzzy_nn", SCHEMAS)
    with pytest.raises(ScenarioError) as info:
        dc.replace(scenario, **fields).validate()
    message = str(info.value)
    assert f"'{named}'" in message and "\n" not in message


@pytest.mark.parametrize("robot, named", [
    ({"urdf": "tiago_xyz"}, "robot.urdf"),
    ({"urdf": "panda", "end_effector": "no_such_frame"}, "robot.end_effector"),
    ({"urdf": "panda", "joints": ["panda_joint1", "nope"]}, "robot.joints[1]"),
    ({"urdf": "panda", "joints": ["panda_joint1", "panda_joint2"]}, "robot.joints"),
])
def test_bad_robot_blocks_are_named_before_anything_is_built(robot, named):
    from diagrams.configs.urdf_arm import UrdfArmConfig
    with pytest.raises(ScenarioError) as info:
        ArmTaskSpaceScenario(robot=UrdfArmConfig(**robot)).validate()
    message = str(info.value)
    assert f"'{named}" in message and "\n" not in message


def test_a_path_speed_on_a_fixed_base_is_refused():
    _, scenario = load_scenario("ur5_dls_gpm", SCHEMAS)
    with pytest.raises(ScenarioError, match="'path.speed'"):
        dc.replace(scenario, path=dc.replace(scenario.path, speed=0.1)).validate()


def test_the_urdfs_visual_meshes_load_for_meshcat():
    """With a SceneGraph (what --meshcat builds), every Panda link with a <visual>
    mesh in the file has its mesh as an illustration geometry."""
    from pydrake.geometry import Mesh, Role
    from pydrake.systems.framework import DiagramBuilder

    from diagrams.builders.arm_task_space import AddArmPlant
    _, scenario = load_scenario("panda_dls_gpm", SCHEMAS)
    plant, scene_graph = AddArmPlant(DiagramBuilder(), scenario, with_scene_graph=True)
    inspector = scene_graph.model_inspector()
    meshes = {}
    for geometry in inspector.GetAllGeometryIds(Role.kIllustration):
        shape = inspector.GetShape(geometry)
        if isinstance(shape, Mesh):
            body = plant.GetBodyFromFrameId(inspector.GetFrameId(geometry))
            meshes[body.name()] = shape.extension()
    assert {f"panda_link{i}" for i in range(8)} <= set(meshes)
    assert set(meshes.values()) == {".dae"}


def test_the_obstacle_distance_objective_pushes_the_arm_away():
    """DLS-GPM with our null-space term on the UR5, an obstacle 0.15 m beside
    the forearm's origin, which the path brings nearer: climbing the
    obstacle-distance gradient (α = 5) ends farther from it than α = 0."""
    from systems.models.urdf_arm_model import UrdfArmModel
    from systems.objectives.objective_specs import ObstacleDistanceSpec
    _, scenario = load_scenario("ur5_dls_gpm", SCHEMAS)
    plant, arm = scenario.arm()
    points, _ = UrdfArmModel(plant, arm.end_effector).critical_points(
        scenario.initial_positions())
    obstacle = (points[3] + [0.0, 0.15, 0.0]).tolist()
    final = {}
    for alpha in (0.0, 5.0):
        variant = dc.replace(with_duration(scenario, 1.0), obstacles=[obstacle],
                             objectives=[ObstacleDistanceSpec(d_safe=0.3)],
                             controller=dc.replace(scenario.controller, K_N=10.0,
                                                   objective="obstacle_distance", alpha=alpha))
        arrays, meta = simulate(build(variant), "ur5_obstacle", quiet=True)
        assert meta["completed"]
        final[alpha] = arrays["objectives"][-1, 0]
    assert final[5.0] > final[0.0] + 0.005  # measured: 0.052 against 0.041 m


def test_the_obstacle_objective_needs_obstacles():
    from systems.objectives.objective_specs import ObstacleDistanceSpec
    _, scenario = load_scenario("ur5_dls_gpm", SCHEMAS)
    with pytest.raises(ScenarioError, match="'obstacles'"):
        dc.replace(scenario, objectives=[ObstacleDistanceSpec()],
                   controller=dc.replace(scenario.controller,
                                         objective="obstacle_distance")).validate()


def test_a_joint_angle_task_below_the_end_effector_reaches_its_target():
    """panda_multipriority_joint_angle: the elbow row ẇ = Λ (w_d − w) takes q4
    from −2.356 towards −1.9 rad (first order, Λ = 1 1/s, damped) while the
    end effector, the higher task, keeps tracking."""
    arrays, meta = run("panda_multipriority_joint_angle", 2.0)
    assert meta["completed"]
    q4 = arrays["q"][:, 3]
    assert abs(q4[-1] + 1.9) < 0.25 * abs(q4[0] + 1.9)
    assert np.linalg.norm(arrays["task_error"][-1]) < 1e-3


def test_a_joint_angle_task_needs_the_multipriority_rows():
    from systems.objectives.objective_specs import JointAngleSpec
    _, scenario = load_scenario("panda_dls_gpm", SCHEMAS)
    with pytest.raises(ScenarioError, match=r"'objectives\[1\]': !JointAngleSpec"):
        dc.replace(scenario, objectives=[scenario.objectives[0], JointAngleSpec(joint=4)],
                   controller=dc.replace(scenario.controller,
                                         objective="manipulability")).validate()
