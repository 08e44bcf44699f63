"""Secondary objectives: every gradient against a central finite difference of
its objective (holonomic and nonholonomic), values against independent
formulas, the registry and the system."""

import dataclasses as dc
import inspect

import numpy as np
import pytest
from pydrake.common.yaml import yaml_load_typed

from systems.plants.planar_arm import PlanarTaskKinematics
from systems.objectives.objective_functions import (JointLimits, Manipulability, Objective,
                                                    ObstacleDistance, joint_limit_objective,
                                                    manipulability, manipulability_gradient,
                                                    singularity_margin, tip_over_margin)
from systems.objectives.objective_specs import (OBJECTIVES, OBJECTIVE_SPECS, ManipulabilitySpec,
                                                ObjectiveModel, ObjectiveSpec, ObstacleDistanceSpec,
                                                build_objectives)
from systems.objectives.secondary_objectives import ObjectiveSet, SecondaryObjectives

rng = np.random.default_rng(5)
LENGTHS = np.array([0.5, 0.4, 0.35, 0.3, 0.2])
_arm = PlanarTaskKinematics([("end_effector_position", 0), ("link_angle", 5)], LENGTHS)


def arm(q):
    x, J = _arm(np.asarray(q, dtype=float)[None])
    return x[0], J[0]


def arm_jacobian_derivatives(q):
    """∂J/∂q_i of the planar chain's (x, y, θ) Jacobian, written out:
    ∂J_xj/∂q_i = −Σ_{k ≥ max(i,j)} l_k cos θ_k, ∂J_yj/∂q_i = −Σ_{k ≥ max(i,j)} l_k sin θ_k."""
    theta = np.cumsum(q)
    c, s = LENGTHS * np.cos(theta), LENGTHS * np.sin(theta)
    n = len(q)
    dJ = np.zeros((n, 3, n))
    for i in range(n):
        for j in range(n):
            start = max(i, j)
            dJ[i, 0, j] = -c[start:].sum()
            dJ[i, 1, j] = -s[start:].sum()
    return dJ


def central_difference(f, zeta, direction, h=1e-6):
    return (f(zeta + h * direction) - f(zeta - h * direction)) / (2 * h)


# A nonholonomic example: a unicycle base ζ = [x, y, φ, q1, q2] carrying a planar
# 2-link arm at 0.3 m ahead of its centre; reduced speeds q̇ = [v, ω, q̇1, q̇2].
BASE_OFFSET, L1, L2 = 0.3, 0.5, 0.4


def unicycle_tangent(zeta):
    S = np.zeros((5, 4))
    S[0, 0], S[1, 0] = np.cos(zeta[2]), np.sin(zeta[2])
    S[2, 1] = S[3, 2] = S[4, 3] = 1.0
    return S


def mobile_points(zeta):
    """Arm base, elbow and tip (3, 2), and their Jacobians ∂ẋ/∂q̇ (3, 2, 4)."""
    x, y, phi, q1, q2 = zeta
    heading = np.array([np.cos(phi), np.sin(phi)])
    base = np.array([x, y]) + BASE_OFFSET * heading
    elbow = base + L1 * np.array([np.cos(phi + q1), np.sin(phi + q1)])
    tip = elbow + L2 * np.array([np.cos(phi + q1 + q2), np.sin(phi + q1 + q2)])

    def perp(v):
        return np.array([-v[1], v[0]])
    points = np.array([base, elbow, tip])
    J_zeta = np.zeros((3, 2, 5))
    for k, p in enumerate(points):
        J_zeta[k, :, 0], J_zeta[k, :, 1] = [1, 0], [0, 1]
        J_zeta[k, :, 2] = perp(p - [x, y])
        if k >= 1:
            J_zeta[k, :, 3] = perp(p - base)
        if k == 2:
            J_zeta[k, :, 4] = perp(p - elbow)
    return points, J_zeta @ unicycle_tangent(zeta)


def mobile_kinematics(zeta):
    points, J = mobile_points(zeta)
    return points[2], J[2]


def test_safety_margins():
    assert singularity_margin(0.02, 0.05) == pytest.approx(0.4)
    assert singularity_margin(0.2, 0.05) == 1.0
    assert singularity_margin(0.0, 0.05) == 0.0
    assert tip_over_margin([100.0, 100.0, 100.0]) == 1.0
    assert tip_over_margin([150.0, 120.0, 30.0]) == pytest.approx(30.0 / 100.0)
    assert tip_over_margin([160.0, 150.0, -10.0]) == 0.0  # a wheel lifts off
    assert tip_over_margin([0.0, 0.0, 0.0]) == 0.0


def test_manipulability_is_product_of_singular_values():
    for _ in range(10):
        J = rng.normal(size=(3, 5))
        assert manipulability(J) == pytest.approx(np.prod(np.linalg.svd(J)[1]), rel=1e-12)
    assert manipulability(np.array([[1.0, 2.0], [2.0, 4.0]])) == 0.0
    assert not np.any(manipulability_gradient(np.zeros((2, 3)), np.ones((3, 2, 3))))


@pytest.mark.parametrize("analytic", [True, False])
def test_manipulability_gradient_matches_finite_difference(analytic):
    objective = Manipulability(arm, w1_safe=0.1,
                               jacobian_derivatives=arm_jacobian_derivatives if analytic else None)
    worst = 0.0
    for _ in range(20):
        q = rng.uniform(-2.5, 2.5, 5)
        w, g = objective(q)
        assert w == pytest.approx(manipulability(arm(q)[1]))
        fd = np.array([central_difference(lambda z: manipulability(arm(z)[1]), q, e)
                       for e in np.eye(5)])
        worst = max(worst, np.abs(g - fd).max() / np.abs(fd).max())
    assert worst < 1e-7  # measured 5e-9 (limited by the test's own difference)


def test_gradients_along_nonholonomic_directions():
    """ẇ = g q̇ with ζ̇ = S̄(ζ) q̇: each g_j against a central difference of w along S̄ e_j."""
    model = ObjectiveModel(num_reduced=4, kinematics=mobile_kinematics, tangent=unicycle_tangent,
                           joint_position_indices=[3, 4], joint_reduced_indices=[2, 3],
                           joint_lower=[-2.0, -2.5], joint_upper=[2.0, 1.5],
                           critical_points=mobile_points,
                           obstacles=[[1.0, 0.5], [0.2, -0.9], [-0.6, 0.4]])
    objectives = build_objectives([ManipulabilitySpec(w1_safe=0.1), "joint_limits",
                                   ObstacleDistanceSpec(d_safe=0.3)], model)
    for _ in range(20):
        zeta = np.concatenate([rng.uniform(-0.5, 0.5, 2), rng.uniform(-np.pi, np.pi, 1),
                               rng.uniform(-1.8, 1.4, 2)])
        w, G, _ = objectives.evaluate(zeta)
        S = unicycle_tangent(zeta)
        for i in range(len(objectives)):
            value = lambda z: objectives.evaluate(z)[0][i]  # noqa: E731
            fd = np.array([central_difference(value, zeta, S[:, j]) for j in range(4)])
            np.testing.assert_allclose(G[i], fd, rtol=1e-6, atol=1e-8)
        # The base moves neither manipulability nor joint limits.
        np.testing.assert_allclose(G[0, :2], 0.0, atol=1e-8)
        np.testing.assert_array_equal(G[1, :2], 0.0)


def test_joint_limit_objective_values():
    lower, upper = np.array([-np.pi, -np.pi / 2, -2.6]), np.array([np.pi, np.pi / 2, 2.6])
    w, g = joint_limit_objective(0.5 * (lower + upper), lower, upper)
    assert w == 0.0 and not np.any(g)
    w, _ = joint_limit_objective(upper, lower, upper)
    assert w == pytest.approx(-1 / 8)  # −(1/2k) Σ (1/2)²
    q = rng.uniform(lower, upper)
    w, g = joint_limit_objective(q, lower, upper)
    assert w == pytest.approx(-np.mean(((q - (lower + upper) / 2) / (upper - lower)) ** 2) / 2)
    fd = [central_difference(lambda z: joint_limit_objective(z, lower, upper)[0], q, e)
          for e in np.eye(3)]
    np.testing.assert_allclose(g, fd, rtol=1e-8)
    limits = JointLimits([0, 1, 2], [2, 3, 4], lower, upper, 5)
    assert limits.margin(0.5 * (lower + upper), 0.0) == 1.0
    assert limits.margin(np.array([0.0, np.pi / 2, 0.0]), 0.0) == 0.0
    assert limits.margin(np.array([0.0, np.pi / 4, 0.0]), 0.0) == pytest.approx(0.5)


def test_obstacle_distance_is_brute_force_minimum():
    obstacles = rng.normal(size=(4, 2))
    objective = ObstacleDistance(mobile_points, obstacles, d_safe=0.5)
    zeta = np.array([0.1, -0.2, 0.4, 0.7, -0.5])
    points, _ = mobile_points(zeta)
    brute = min(np.hypot(*(p - o)) for p in points for o in obstacles)
    w, _ = objective(zeta)
    assert w == pytest.approx(brute, rel=1e-14)
    assert objective.margin(zeta, 0.2) == pytest.approx(0.4)
    assert objective.margin(zeta, 0.9) == 1.0


def test_registry_builds_in_scenario_order():
    model = ObjectiveModel(num_reduced=5, kinematics=arm, joint_position_indices=[0, 1],
                           joint_reduced_indices=[0, 1], joint_lower=[-1, -1],
                           joint_upper=[1, 1],
                           tip_over_value=lambda N: -np.var(N),
                           tip_over_gradient=lambda zeta: np.arange(5.0))
    names = ["joint_limits", "tip_over", ManipulabilitySpec(w1_safe=0.2)]
    objectives = build_objectives(names, model)
    assert objectives.names == ["joint_limits", "tip_over", "manipulability"]
    assert objectives.needs_support_forces
    q = rng.uniform(-1, 1, 5)
    N = np.array([120.0, 90.0, 40.0])
    w, G, u = objectives.evaluate(q, N)
    assert w[1] == pytest.approx(-np.var(N))
    np.testing.assert_array_equal(G[1], np.arange(5.0))
    assert u[1] == tip_over_margin(N)
    assert u[2] == singularity_margin(w[2], 0.2)
    assert set(OBJECTIVES) == {"manipulability", "tip_over", "joint_limits", "obstacle_distance",
                               "joint_angle"}


def test_each_spec_has_its_factorys_parameters():
    """A spec's fields are the keyword parameters of its factory (YAML checks
    the fields, the factory takes them)."""
    assert set(OBJECTIVE_SPECS) == set(OBJECTIVES)
    for name, spec in OBJECTIVE_SPECS.items():
        parameters = [p for p in inspect.signature(OBJECTIVES[name]).parameters if p != "model"]
        assert [f.name for f in dc.fields(spec)] == parameters, name


@pytest.mark.parametrize("spec, message", [
    ("tipover", r"secondary objective 1: unknown name 'tipover'"),
    # (A parameter a spec does not have is refused by the YAML check:
    # tests/test_bad_input.py.)
    ("tip_over", r"objective 'tip_over' needs the plant's ObjectiveModel.tip_over_value"),
    (ManipulabilitySpec(w1_safe=-1.0), "w1_safe = -1.0 is not positive"),
    ({"name": "manipulability"}, r"secondary objective 1: \{'name': 'manipulability'\} is "
                                 r"neither a name nor an ObjectiveSpec"),
])
def test_bad_objective_list_refused(spec, message):
    model = ObjectiveModel(num_reduced=5, kinematics=arm, joint_position_indices=[0],
                           joint_reduced_indices=[0], joint_lower=[-1], joint_upper=[1])
    with pytest.raises(ValueError, match=message) as error:
        build_objectives([spec], model)
    assert "\n" not in str(error.value)


def test_every_spec_builds_with_its_defaults():
    model = ObjectiveModel(num_reduced=5, kinematics=arm, joint_position_indices=[0],
                           joint_reduced_indices=[0], joint_lower=[-1], joint_upper=[1],
                           critical_points=lambda zeta: (np.zeros((1, 3)), np.zeros((1, 3, 5))),
                           obstacles=[[1.0, 0.0, 0.0]], tip_over_value=lambda N: 0.0,
                           tip_over_gradient=lambda zeta: np.zeros(5))
    objectives = build_objectives(list(OBJECTIVE_SPECS), model)  # by name: the defaults
    assert objectives.names == list(OBJECTIVE_SPECS)


@dc.dataclass
class _Scenario:
    secondary_objectives: list[ObjectiveSpec] = dc.field(default_factory=list)


def test_objective_list_loads_from_yaml():
    text = """
secondary_objectives:
  - !ManipulabilitySpec {w1_safe: 0.05}
  - !TipOverSpec {}
"""
    scenario = yaml_load_typed(schema=_Scenario, data=text)
    assert [s.name for s in scenario.secondary_objectives] == ["manipulability", "tip_over"]
    assert scenario.secondary_objectives[0] == ManipulabilitySpec(w1_safe=0.05)


def test_system_outputs():
    model = ObjectiveModel(num_reduced=5, kinematics=arm,
                           tip_over_value=lambda N: -float(np.var(N)),
                           tip_over_gradient=lambda zeta: -np.ones(5))
    objectives = build_objectives([ManipulabilitySpec(w1_safe=0.2),
                                   "tip_over"], model)
    system = SecondaryObjectives(objectives, num_positions=5)
    context = system.CreateDefaultContext()
    q = rng.uniform(-2, 2, 5)
    N = np.array([100.0, 80.0, 20.0])
    system.GetInputPort("plant_state").FixValue(context, np.concatenate([q, np.zeros(5)]))
    system.GetInputPort("support_forces").FixValue(context, N)
    w, G, u = objectives.evaluate(q, N)
    np.testing.assert_allclose(system.GetOutputPort("objectives").Eval(context), w)
    np.testing.assert_allclose(system.GetOutputPort("objective_gradients").Eval(context),
                               G.ravel())
    np.testing.assert_allclose(system.GetOutputPort("safety_margins").Eval(context), u)
    # One objective's gradient alone, as it computes it (no round-off zeroing).
    np.testing.assert_array_equal(system.GetOutputPort("tip_over_gradient").Eval(context),
                                  -np.ones(5))
    gradient = system.GetOutputPort("manipulability_gradient").Eval(context)
    np.testing.assert_array_equal(gradient, objectives.objectives[0](q)[1])
    np.testing.assert_allclose(gradient, G[0], rtol=1e-12, atol=1e-9)
    with pytest.raises(ValueError, match=r"^SecondaryObjectives: the objectives' names must be "
                                         r"distinct, got \['tip_over', 'tip_over'\]$"):
        SecondaryObjectives(build_objectives(["tip_over", "tip_over"], model), num_positions=5)
    # The values from the gradients' evaluation: the same numbers, to the bit.
    one_pass = SecondaryObjectives(objectives, num_positions=5, values_from_evaluation=True)
    one_context = one_pass.CreateDefaultContext()
    for port in ("plant_state", "support_forces"):
        one_pass.GetInputPort(port).FixValue(one_context, system.GetInputPort(port).Eval(context))
    for port in ("objectives", "objective_gradients", "safety_margins", "tip_over_gradient",
                 "manipulability_gradient"):
        np.testing.assert_array_equal(one_pass.GetOutputPort(port).Eval(one_context),
                                      system.GetOutputPort(port).Eval(context), err_msg=port)


def test_the_protocol_derives_the_pair_or_the_parts():
    """An objective writes value and gradient, or __call__; the other comes
    from the base class; one that writes neither is refused."""
    class Parts(Objective):
        name = "parts"

        def value(self, zeta, support_forces=None):
            return float(zeta @ zeta)

        def gradient(self, zeta, support_forces=None):
            return 2.0 * zeta

    class Pair(Objective):
        name = "pair"

        def __call__(self, zeta, support_forces=None):
            return float(zeta @ zeta), 2.0 * zeta

    q = rng.uniform(-1, 1, 5)
    for objective in (Parts(), Pair()):
        w, g = objective(q)
        assert w == objective.value(q) == pytest.approx(np.sum(q ** 2))
        np.testing.assert_array_equal(g, objective.gradient(q))
        np.testing.assert_array_equal(g, 2.0 * q)
    with pytest.raises(NotImplementedError, match="objective 'none' writes neither"):
        type("Nothing", (Objective,), {"name": "none"})()(q)


def test_round_off_gradients_are_zeroed():
    # At a symmetric configuration the true gradient is zero; round-off of 1e-18
    # must not reach the planner, which uses only the gradient's signs.
    class Noisy:
        name, needs_support_forces = "noisy", False

        def __call__(self, zeta, support_forces=None):
            return 5.0e3, np.array([3e-18, -1e-14, 2.0, 0.0, -7.0])

        def margin(self, zeta, w, support_forces=None):
            return 1.0
    _, G, _ = ObjectiveSet([Noisy()], 5).evaluate(np.zeros(5))
    np.testing.assert_array_equal(G[0], [0.0, 0.0, 2.0, 0.0, -7.0])


def test_values_alone_are_the_full_evaluations_values_to_the_bit():
    model = ObjectiveModel(num_reduced=5, kinematics=arm, joint_position_indices=[0, 1],
                           joint_reduced_indices=[0, 1], joint_lower=[-1, -1],
                           joint_upper=[1, 1],
                           tip_over_value=lambda N: -float(np.var(N)),
                           tip_over_gradient=lambda zeta: np.arange(5.0))

    class NoValueMethod:  # a user objective with only __call__ and margin
        name, needs_support_forces = "custom", False

        def __call__(self, zeta, support_forces=None):
            return float(np.sum(zeta)), np.ones(5)

        def margin(self, zeta, w, support_forces=None):
            return 1.0

    objectives = build_objectives([ManipulabilitySpec(w1_safe=0.2),
                                   "tip_over", "joint_limits"], model)
    objectives.objectives.append(NoValueMethod())
    for _ in range(20):
        q, N = rng.uniform(-2, 2, 5), rng.uniform(0, 300, 3)
        np.testing.assert_array_equal(objectives.values(q, N), objectives.evaluate(q, N)[0])
