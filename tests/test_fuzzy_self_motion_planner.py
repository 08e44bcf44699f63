"""Fuzzy self-motion planner: the rule base against a plain evaluation, the
closed form it reduces to, the speed-headroom shares, margins and bad input."""

import numpy as np
import pytest

from systems.fuzzy_self_motion_planner import (FuzzySelfMotionPlanner, plan_self_motion,
                                               rule_activations, singularity_margin,
                                               tip_over_margin)

rng = np.random.default_rng(3)
N_JOINTS = 5
LOWER = np.array([-10.0, -10.0, -2.0, -2.0, -2.0])  # the reference robot's speed limits
UPPER = -LOWER


def membership(name, u):
    """The five input sets written out piecewise (shoulders at the ends)."""
    if name == "ZE":
        return 1.0 if u <= 0.0 else max(0.0, 1.0 - 4.0 * u)
    if name == "NS":
        return 1.0 if u >= 1.0 else max(0.0, 4.0 * u - 3.0)
    centre = {"VS": 0.25, "QS": 0.5, "SM": 0.75}[name]
    if centre - 0.25 < u <= centre:
        return 4.0 * (u - centre + 0.25)
    if centre < u < centre + 0.25:
        return 4.0 * (centre + 0.25 - u)
    return 0.0


def reference_plan(u, G, qdot, lower, upper, weights):
    """Eqs. 18–20 evaluated one task and one joint at a time, as printed."""
    rules = [("ZE", "VB"), ("VS", "BG"), ("QS", "ME"), ("SM", "SM"), ("NS", "ZE")]
    centroid = {"ZE": 0.0, "SM": 0.25, "ME": 0.5, "BG": 0.75, "VB": 1.0}
    n_s, n = G.shape
    k = np.zeros((n_s, n))
    mu = np.zeros((n_s, 5))
    for i in range(n_s):
        share = weights[i] / sum(weights)
        for l, (antecedent, _) in enumerate(rules):
            mu[i, l] = membership(antecedent, u[i])  # product inference, one antecedent
        for j in range(n):
            g = G[i, j]
            if g > 0:
                k_max = share * (upper[j] - qdot[j]) / abs(g)
            elif g < 0:
                k_max = share * (qdot[j] - lower[j]) / abs(g)
            else:
                k_max = 0.0
            num = sum(mu[i, l] * centroid[c] * k_max for l, (_, c) in enumerate(rules))
            k[i, j] = num / mu[i].sum()
    return k, k * G, mu


def random_inputs(n_s):
    u = rng.uniform(0.0, 1.0, n_s)
    G = rng.normal(size=(n_s, N_JOINTS)) * rng.choice([1e-3, 1.0, 30.0], size=(n_s, N_JOINTS))
    G[rng.uniform(size=G.shape) < 0.15] = 0.0
    qdot = rng.uniform(LOWER, UPPER)
    weights = rng.uniform(0.1, 1.0, n_s)
    return u, G, qdot, weights


@pytest.mark.parametrize("n_s", [1, 2, 4])
def test_matches_plain_evaluation_of_rule_base(n_s):
    for _ in range(50):
        u, G, qdot, weights = random_inputs(n_s)
        u[0] = rng.choice([0.0, 0.25, 0.5, 0.75, 1.0, u[0]])  # set centres too
        k, qdot_s, mu = plan_self_motion(u, G, qdot, LOWER, UPPER, weights)
        k_ref, qdot_s_ref, mu_ref = reference_plan(u, G, qdot, LOWER, UPPER, weights)
        np.testing.assert_allclose(mu, mu_ref, atol=1e-14)
        np.testing.assert_allclose(k, k_ref, rtol=1e-12, atol=1e-14)
        np.testing.assert_allclose(qdot_s, qdot_s_ref, rtol=1e-12, atol=1e-14)


def test_rule_base_is_linear_interpolation():
    # Triangles that sum to one and consequents linear in the centres: k = (1 − u) k_M.
    u = np.linspace(-0.2, 1.2, 57)
    G = np.ones((len(u), N_JOINTS))
    k, _, mu = plan_self_motion(u, G, np.zeros(N_JOINTS), LOWER, UPPER, np.ones(len(u)))
    np.testing.assert_allclose(mu.sum(axis=1), 1.0, atol=1e-15)
    k_max = UPPER / len(u)
    np.testing.assert_allclose(k, (1 - np.clip(u, 0, 1))[:, None] * k_max, rtol=1e-13)


def test_rule_activations_name_the_fired_rule():
    mu = rule_activations(np.array([0.0, 0.25, 0.5, 0.75, 1.0, -3.0, 7.0, 0.6]))
    np.testing.assert_array_equal(mu[:5], np.eye(5))
    np.testing.assert_array_equal(mu[5], [1, 0, 0, 0, 0])  # shoulder ZE
    np.testing.assert_array_equal(mu[6], [0, 0, 0, 0, 1])  # shoulder NS
    np.testing.assert_allclose(mu[7], [0, 0, 0.6, 0.4, 0], atol=1e-15)


def test_self_motion_within_each_tasks_share_of_headroom():
    worst = 0.0
    for _ in range(300):
        n_s = rng.integers(1, 5)
        u, G, qdot, weights = random_inputs(n_s)
        u[rng.uniform(size=n_s) < 0.3] = 0.0  # most dangerous: the whole share
        qdot = np.where(rng.uniform(size=N_JOINTS) < 0.2, UPPER * rng.uniform(1, 1.5), qdot)
        k, qdot_s, _ = plan_self_motion(u, G, qdot, LOWER, UPPER, weights)
        share = (weights / weights.sum())[:, None]
        headroom = np.where(G > 0, np.maximum(UPPER - qdot, 0), np.maximum(qdot - LOWER, 0))
        headroom = np.where(G == 0, 0.0, headroom)
        assert np.all(k >= 0)
        assert np.all(np.abs(qdot_s) <= share * headroom * (1 + 1e-15))
        assert np.all(qdot_s * G >= 0)  # along the gradient: every objective improves
        np.testing.assert_allclose(qdot_s, k * G, rtol=1e-12, atol=1e-300)
        # All tasks together never push a joint past its speed limit.
        total = qdot + qdot_s.sum(axis=0)
        inside = (qdot >= LOWER) & (qdot <= UPPER)
        assert np.all(total[inside] <= UPPER[inside] + 1e-12)
        assert np.all(total[inside] >= LOWER[inside] - 1e-12)
        mask = share * headroom > 0
        if mask.any():
            worst = max(worst, np.max(np.abs(qdot_s[mask]) / (share * headroom)[mask]))
    assert worst == pytest.approx(1.0)  # the bound is reached at u = 0


def test_joint_beyond_limit_gets_no_self_motion_in_that_direction():
    G = np.ones((1, N_JOINTS))
    qdot = UPPER + 0.5
    k, qdot_s, _ = plan_self_motion(np.zeros(1), G, qdot, LOWER, UPPER, np.ones(1))
    np.testing.assert_array_equal(k, 0.0)
    _, qdot_s, _ = plan_self_motion(np.zeros(1), -G, qdot, LOWER, UPPER, np.ones(1))
    assert np.all(qdot_s < 0)


def test_safety_margins():
    assert singularity_margin(0.02, 0.05) == pytest.approx(0.4)
    assert singularity_margin(0.2, 0.05) == 1.0
    assert singularity_margin(0.0, 0.05) == 0.0
    assert tip_over_margin([100.0, 100.0, 100.0]) == 1.0
    assert tip_over_margin([150.0, 120.0, 30.0]) == pytest.approx(30.0 / 100.0)
    assert tip_over_margin([160.0, 150.0, -10.0]) == 0.0  # a wheel lifts off
    assert tip_over_margin([0.0, 0.0, 0.0]) == 0.0


def test_system_ports_and_outputs():
    weights = [0.5, 0.5]
    planner = FuzzySelfMotionPlanner(weights, LOWER, UPPER)
    assert [planner.get_input_port(i).get_name() for i in range(3)] == [
        "safety_margins", "objective_gradients", "joint_speeds"]
    names = [planner.get_output_port(i).get_name() for i in range(3)]
    assert names == ["self_motion_gains", "self_motion_velocities", "rule_activations"]
    context = planner.CreateDefaultContext()
    u, G, qdot, _ = random_inputs(2)
    planner.GetInputPort("safety_margins").FixValue(context, u)
    planner.GetInputPort("objective_gradients").FixValue(context, G.ravel())
    planner.GetInputPort("joint_speeds").FixValue(context, qdot)
    k, qdot_s, mu = reference_plan(u, G, qdot, LOWER, UPPER, weights)
    np.testing.assert_allclose(planner.GetOutputPort("self_motion_gains").Eval(context),
                               k.ravel(), rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(planner.GetOutputPort("self_motion_velocities").Eval(context),
                               qdot_s.ravel(), rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(planner.GetOutputPort("rule_activations").Eval(context),
                               mu.ravel(), atol=1e-14)


@pytest.mark.parametrize("weights, lower, upper, message", [
    ([0.5, 0.0], LOWER, UPPER, "weight a_s2 = 0.0 is not positive"),
    ([0.5, -1.0], LOWER, UPPER, "weight a_s2 = -1.0 is not positive"),
    ([], LOWER, UPPER, "weights must be a non-empty list"),
    ([1.0], LOWER, UPPER[:4], r"qdot_min \(5\) and qdot_max \(4\)"),
    ([1.0], [0.0, 1.0], [1.0, 1.0], r"joint 2 speed limits \[1.0, 1.0\] need qdot_min < qdot_max"),
])
def test_bad_input_refused(weights, lower, upper, message):
    with pytest.raises(ValueError, match=message) as error:
        FuzzySelfMotionPlanner(weights, lower, upper)
    assert "\n" not in str(error.value)
