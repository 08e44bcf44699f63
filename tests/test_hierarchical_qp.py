"""The hierarchical QP controller (systems.controllers.hierarchical_qp and its
LeafSystem): the support-force map against the plant's wheel constraints,
strict priorities by their property, the constraints at sampled states, the
relaxation rule, TSID as an independent solution of the weighted level, and
short closed-loop runs on both robots."""

import json
import os
import re
import subprocess
import sys

import numpy as np
import pytest

from diagrams.configs.hierarchical_qp import HierarchicalQp as HierarchicalQpConfig
from diagrams.loading.scenario_io import ScenarioError
from systems.controllers.hierarchical_qp import INF, HierarchicalQp, end_effector_task
from systems.controllers.hierarchical_qp_controller import HierarchicalQpController
from systems.models.mobile_manipulator_model import MobileManipulatorModel
from systems.models.planar_arm_model import PlanarArmModel
from systems.objectives.support_force_map import SupportForceMap
from systems.objectives.support_forces import SupportForces
from systems.plants.mobile_manipulator import REFERENCE_ROBOT
from systems.plants.planar_arm import PAPER_ARM, planar_arm_urdf
from systems.plants.wheel_constraints import WheelConstraints

RNG_SEED = 31


def mobile_state(rng, model):
    """A plant state [ζ; S̄(ζ) q̇] with the arm inside its limits."""
    zeta = np.concatenate([rng.uniform(-1, 1, 5), rng.uniform(-1.2, 1.2, 3)])
    qdot = rng.uniform(-0.8, 0.8, 5)
    model.set_state(zeta, qdot)
    return np.concatenate([zeta, model.S_bar @ qdot])


def mobile_controller(model, **changes):
    params = REFERENCE_ROBOT
    options = dict(K_P=25.0, K_D=10.0, objective_gains=[0.1, 1e-4], objective_rate=5.0,
                   damping_gain=2.0, effort_limits=list(params.effort_limits),
                   speed_limits=list(params.speed_limits),
                   q_lower=[-INF, -INF, *params.arm_lower_limits],
                   q_upper=[INF, INF, *params.arm_upper_limits], position_horizon=0.1,
                   support_map=SupportForceMap(model.plant, params), N_min=20.0)
    options.update(changes)
    return HierarchicalQpController(model, 2, **options)


def planar_controller(model, **changes):
    options = dict(K_P=25.0, K_D=10.0, objective_gains=[0.1, 0.1], objective_rate=5.0,
                   damping_gain=2.0, effort_limits=50.0, speed_limits=2.0, q_lower=-2.5,
                   q_upper=2.5, position_horizon=0.1)
    options.update(changes)
    return HierarchicalQpController(model, 2, **options)


def test_support_force_map_is_the_plants_constrained_dynamics():
    """N0 + B_τ τ equals WheelConstraints' ground wrench through SupportForces
    at random states and torques within the limits (the map is exact)."""
    rng = np.random.default_rng(RNG_SEED)
    model = MobileManipulatorModel()
    plant = model.plant
    wheels, support = WheelConstraints(plant, REFERENCE_ROBOT), SupportForces(REFERENCE_ROBOT)
    wc, sc = wheels.CreateDefaultContext(), support.CreateDefaultContext()
    the_map = SupportForceMap(plant, REFERENCE_ROBOT)
    limits = np.asarray(REFERENCE_ROBOT.effort_limits)
    for _ in range(5):
        x = mobile_state(rng, model)
        N0, B = (a.copy() for a in the_map.calc(x))
        for _ in range(3):
            tau = rng.uniform(-0.9, 0.9, 5) * limits
            wheels.get_input_port(0).FixValue(wc, x)
            wheels.get_input_port(1).FixValue(wc, tau)
            support.get_input_port(0).FixValue(sc, wheels.GetOutputPort("ground_wrench").Eval(wc))
            N = support.GetOutputPort("support_forces").Eval(sc)
            np.testing.assert_allclose(N0 + B @ tau, N, rtol=1e-10, atol=1e-8)


def test_strict_priorities_lower_references_never_move_a_higher_task():
    """Perturbing the objective rows' references (their gains and gradients)
    and the damping level never changes J q̈ (the end effector's
    acceleration), on both robots, at sampled states where nothing is relaxed."""
    rng = np.random.default_rng(RNG_SEED + 1)
    checked = 0
    for make, model in ((planar_controller, PlanarArmModel()),
                        (mobile_controller, MobileManipulatorModel())):
        n, m = model.num_reduced, model.task_dim
        for _ in range(8):
            if isinstance(model, PlanarArmModel):
                state = np.concatenate([rng.uniform(-1.5, 1.5, n), rng.uniform(-0.5, 0.5, n)])
            else:
                state = mobile_state(rng, model)
            model.set_plant_state(state)
            x = model.calc_task_kinematics()[0].copy()
            references = np.concatenate([x + rng.normal(0, 0.02, m), rng.normal(0, 0.05, 2 * m)])
            gradients = rng.normal(size=2 * n)
            base = make(model)
            base.calc_step(state, references, gradients)
            if np.any(base.qp.relaxation):
                continue
            J = model.calc_task_kinematics()[1].copy()
            top = J @ base.qp.qddot
            other = make(model, objective_gains=[3.0, 0.5], damping_gain=7.0)
            other.calc_step(state, references, gradients + rng.normal(size=2 * n))
            assert not np.any(other.qp.relaxation)
            np.testing.assert_allclose(J @ other.qp.qddot, top, atol=1e-6 * (1 + abs(top).max()))
            # ... while the lower levels did change what they control.
            assert np.abs(other.qp.qddot - base.qp.qddot).max() > 1e-6
            checked += 1
    assert checked >= 10


def test_constraints_hold_at_sampled_states():
    """τ within the effort limits, the next speed within its limits and every
    predicted N_i ≥ N_min, which the map applied to τ confirms."""
    rng = np.random.default_rng(RNG_SEED + 2)
    model = MobileManipulatorModel()
    controller = mobile_controller(model, K_P=400.0, K_D=40.0)  # ask for a lot
    the_map = SupportForceMap(MobileManipulatorModel().plant, REFERENCE_ROBOT)
    limits = np.asarray(REFERENCE_ROBOT.effort_limits)
    speeds = np.asarray(REFERENCE_ROBOT.speed_limits)
    active = 0
    for _ in range(20):
        state = mobile_state(rng, model)
        model.set_plant_state(state)
        x = model.calc_task_kinematics()[0].copy()
        references = np.concatenate([x + rng.normal(0, 0.3, 3), rng.normal(0, 0.5, 6)])
        tau = controller.calc_step(state, references, rng.normal(size=10)).copy()
        qp = controller.qp
        assert np.all(np.isfinite(tau))
        if qp.relaxation[0] == 0:
            assert np.all(np.abs(tau) <= limits + 1e-5)  # DAQP primal tolerance 1e-6
            N0, B = the_map.calc(state)
            assert np.all(N0 + B @ tau >= 20.0 - 1e-5)
            assert np.all(np.abs(model.qdot + 0.001 * qp.qddot) <= speeds + 1e-5)
            active += bool(np.any(np.abs(tau) > limits - 1e-6) or np.any(N0 + B @ tau < 20.1))
    assert active >= 3  # the constraints were binding, not idle


def test_infeasible_constraints_relax_lowest_group_first_and_never_nan():
    """A joint beyond its position limit, moving outwards at its speed
    limit, under small torque limits: speed and position bounds cannot both
    hold; the position group (lowest) is relaxed first, τ stays finite and
    within the torque limits (never relaxed)."""
    model = PlanarArmModel()
    controller = planar_controller(model, effort_limits=1.0, position_horizon=0.01)
    state = np.array([2.6, 0.3, -0.2, 0.1, 2.0, 0.0, 0.0, 0.0])
    model.set_plant_state(state)
    x = model.calc_task_kinematics()[0].copy()
    tau = controller.calc_step(state, np.concatenate([x, np.zeros(4)]), np.zeros(8))
    relaxed, skipped = controller.qp.relaxation
    assert relaxed >= 1 and np.all(np.isfinite(tau)) and np.all(np.abs(tau) <= 1.0 + 1e-6)
    feasible = planar_controller(model)
    feasible.calc_step(np.array([0.8, 1.7, -1.6, 0.85, 0.1, 0, 0, 0]),
                       np.concatenate([x, np.zeros(4)]), np.zeros(8))
    assert feasible.qp.relaxation[0] == 0


# The TSID side of the comparison, run in a subprocess (TSID and Drake in one
# process, or a TSID built against another Pinocchio, can crash it). Reads
# JSON {urdf, tip_length, Kp, Kd, Kq, w_ee, w_q, effort, samples: [[q, v, x_d,
# xdot_d, xddot_d], ...]}, writes the torques (without joint friction) as JSON.
TSID_SCRIPT = r"""
import json, os, sys, tempfile
import numpy as np
import pinocchio as pin, tsid
d = json.load(sys.stdin)
folder = tempfile.mkdtemp()
path = os.path.join(folder, "arm.urdf")
open(path, "w").write(d["urdf"])
robot = tsid.RobotWrapper(path, [folder], False)
n = robot.nv
out = []
for q, v, xd, xdd, xddd in d["samples"]:
    form = tsid.InverseDynamicsFormulationAccForce("tsid", robot, False)
    qpin = np.concatenate([[np.cos(a), np.sin(a)] for a in q])
    form.computeProblemData(0.0, qpin, np.array(v))
    ee = tsid.TaskSE3Equality("ee", robot, "tip")
    ee.setKp(d["Kp"] * np.ones(6)); ee.setKd(d["Kd"] * np.ones(6))
    ee.setMask(np.array([1.0, 1, 0, 0, 0, 0])); ee.useLocalFrame(False)
    form.addMotionTask(ee, d["w_ee"], 1, 0.0)
    post = tsid.TaskJointPosture("damping", robot)
    post.setKp(np.zeros(n)); post.setKd(d["Kq"] * np.ones(n))
    form.addMotionTask(post, d["w_q"], 1, 0.0)
    if d["effort"] > 0:
        bounds = tsid.TaskActuationBounds("effort", robot)
        bounds.setBounds(-d["effort"] * np.ones(n), d["effort"] * np.ones(n))
        form.addActuationTask(bounds, 1.0, 0, 0.0)
    s = tsid.TrajectorySample(12, 6)
    s.value(np.concatenate([[xd[0], xd[1], 0.0], np.eye(3).flatten("F")]))
    s.derivative(np.array([xdd[0], xdd[1], 0, 0, 0, 0]))
    s.second_derivative(np.array([xddd[0], xddd[1], 0, 0, 0, 0]))
    ee.setReference(s)
    p = tsid.TrajectorySample(n)
    p.value(np.array(q)); p.derivative(np.zeros(n)); p.second_derivative(np.zeros(n))
    post.setReference(p)
    solver = tsid.SolverHQuadProgFast("qp")
    data = form.computeProblemData(0.0, qpin, np.array(v))
    solver.resize(form.nVar, form.nEq, form.nIn)
    sol = solver.solve(data)
    out.append(form.getActuatorForces(sol).tolist())
print(json.dumps(out))
"""


def _tsid_torques(payload):
    """TSID's torques for the payload, or pytest.skip when TSID cannot run here."""
    pytest.importorskip("tsid")
    env = dict(os.environ)
    if os.environ.get("TSID_PYTHONPATH"):  # a Pinocchio/TSID pair that work together
        env["PYTHONPATH"] = os.environ["TSID_PYTHONPATH"]
    result = subprocess.run([sys.executable, "-c", TSID_SCRIPT], input=json.dumps(payload),
                            capture_output=True, text=True, env=env, timeout=120)
    if result.returncode != 0:
        last = (result.stderr.strip().splitlines() or ["(no message)"])[-1]
        pytest.skip(f"TSID cannot solve here (exit {result.returncode}: {last}); a TSID built "
                    f"against the installed Pinocchio is needed (TSID_PYTHONPATH)")
    return np.array(json.loads(result.stdout.strip().splitlines()[-1]))


@pytest.mark.parametrize("effort", [0.0, 8.0])
def test_weighted_level_agrees_with_tsid(effort):
    """The same tasks, weights and gains as ONE weighted level (tip position
    with K_P, K_D; joint damping −K_q q̇) with, in the second case, TSID's
    actuation bounds as torque limits: the torques agree to solver tolerance
    at sampled states (TSID's have no joint friction: D q̇ is added)."""
    arm, n = PAPER_ARM, PAPER_ARM.num_links
    urdf = re.sub(r"(<robot [^>]*>)", r'\1<link name="world"/>', planar_arm_urdf(arm), count=1)
    urdf = urdf.replace("</robot>", f'<link name="tip"/><joint name="tip_joint" type="fixed">'
                        f'<parent link="link{n}"/><child link="tip"/><origin xyz="'
                        f'{arm.lengths[-1]} 0 0"/></joint></robot>')
    Kp, Kd, Kq, w_ee, w_q = 25.0, 10.0, 2.0, 1.0, 0.01
    rng = np.random.default_rng(RNG_SEED + 3)
    samples = [[rng.uniform(-2, 2, n), rng.uniform(-1, 1, n), rng.uniform(-0.5, 1.0, 2),
                rng.normal(0, 0.2, 2), rng.normal(0, 0.5, 2)] for _ in range(6)]
    tsid_tau = _tsid_torques({"urdf": urdf, "Kp": Kp, "Kd": Kd, "Kq": Kq, "w_ee": w_ee,
                              "w_q": w_q, "effort": effort,
                              "samples": [[a.tolist() for a in s] for s in samples]})
    model = PlanarArmModel(arm)
    D = np.asarray(arm.friction)
    bound = effort if effort > 0 else 1e6
    saturated = 0
    for (q, v, xd, xdd, xddd), expected in zip(samples, tsid_tau):
        model.set_plant_state(np.concatenate([q, v]))
        x, J, Jdot_qdot = model.calc_task_kinematics()
        M_bar, V_bar_qdot, G_bar = model.calc_reduced_dynamics()
        qp = HierarchicalQp(n, 2, 0, 0, "weighted", (w_ee, [], w_q), 0.0, True)
        end_effector_task(x, J, Jdot_qdot, v, np.concatenate([xd, xdd, xddd]),
                          np.full(2, Kp), np.full(2, Kd), qp.r_tasks[:2])
        qp.A_tasks[:2] = J
        qp.r_tasks[2:] = -Kq * v
        qp.speed[0], qp.speed[1] = -INF, INF
        qp.position[0], qp.position[1] = -INF, INF
        qp.set_constraints(M_bar, V_bar_qdot + G_bar, np.full(n, bound))
        tau = qp.solve()
        np.testing.assert_allclose(tau, expected + D * v, atol=1e-5 * (1 + abs(expected).max()))
        saturated += bool(np.any(np.abs(tau) > bound - 1e-6))
    if effort > 0:
        assert saturated >= 1  # the bounds were active somewhere


def test_config_refuses_bad_fields_in_one_line():
    for changes, field in (({"K_P": [25.0, 25.0]}, "controller.K_P"),
                           ({"K_D": [10.0, -1.0, 10.0]}, "controller.K_D"),
                           ({"objective_gains": [0.1]}, "controller.objective_gains"),
                           ({"priorities": "lexical"}, "controller.priorities"),
                           ({"K_I": [1.0, 1.0]}, "controller.K_I"),
                           ({"position_horizon": 0.0}, "controller.position_horizon")):
        with pytest.raises(ScenarioError) as info:
            HierarchicalQpConfig(**changes).validate("controller", 2)
        assert field in str(info.value) and "\n" not in str(info.value)
    with pytest.raises(ScenarioError, match="controller.effort_limits"):
        HierarchicalQpConfig(K_P=[1.0, 1.0], K_D=[1.0, 1.0]).validate(
            "controller", 2, 4, task_dim=2, needs_effort=True)


def test_planar_hqp_tracks_the_circle_within_its_torque_limits(tmp_path):
    """The tip error falls below 1 mm within 1.5 s with the torques within
    the 50 N m limit and smooth (the lower levels' damping: without it they
    chatter at the limits, tens of N m from step to step)."""
    from diagrams.running.run import run_scenario
    result = run_scenario("planar_hqp", out_dir=tmp_path, duration=1.5, plots=False, quiet=True)
    s = result.meta["metrics"]
    assert result.meta["completed"] and s["qp_relaxed_steps"] == 0
    assert s["peak_torque"] <= 50.0 + 1e-5 and s["torque_chatter"] < 0.2
    e = np.linalg.norm(result.arrays["task_error"], axis=1)
    assert e[-1] < 1e-3 < e[0]


def test_mm_hqp_keeps_the_wheels_down_where_dls_gpm_lifts_one(tmp_path):
    """The tipping path: DLS-GPM lifts the castor within 0.3 s; the QP keeps
    every predicted N_i ≥ N_min at every control step and every logged
    support force above 19 N (the logged N uses the previous step's
    torque), with no relaxation."""
    from diagrams.running.run import run_scenario
    dls = run_scenario("mm_dls_gpm_tipping", out_dir=tmp_path, duration=0.3, plots=False,
                       quiet=True)
    assert not dls.meta["completed"] and dls.meta["events"][0]["type"] == "lift_off"
    hqp = run_scenario("mm_hqp_tipping", out_dir=tmp_path, duration=0.6, plots=False,
                       quiet=True)
    assert hqp.meta["completed"], hqp.meta["events"]
    s = hqp.meta["metrics"]
    assert s["min_support_force"] > 19.0 and s["qp_relaxed_steps"] == 0
    assert s["min_predicted_support_force"] >= 20.0 - 1e-5  # every control step
    assert np.all(hqp.arrays["predicted_support_forces"] >= 20.0 - 1e-5)


@pytest.mark.parametrize("effort", [0.0, 8.0])
def test_weighted_level_agrees_with_pinocchio_and_clarabel(effort):
    """The weighted level of test_weighted_level_agrees_with_tsid solved by an
    independent chain where TSID cannot run: Pinocchio's kinematics and
    dynamics (J, classical J̇q̇ at the tip, M, the bias) of the same URDF and
    Clarabel through Drake's MathematicalProgram: the same torques."""
    pin = pytest.importorskip("pinocchio")
    from pydrake.solvers import ClarabelSolver, MathematicalProgram
    arm, n = PAPER_ARM, PAPER_ARM.num_links
    urdf = re.sub(r"(<robot [^>]*>)", r'\1<link name="world"/>', planar_arm_urdf(arm), count=1)
    pm = pin.buildModelFromXML(urdf)
    tip = pm.addFrame(pin.Frame("tip", n, pm.getFrameId(f"link{n}"),
                                pin.SE3(np.eye(3), np.array([arm.lengths[-1], 0.0, 0.0])),
                                pin.FrameType.OP_FRAME))
    data = pm.createData()
    Kp, Kd, Kq, w_ee, w_q = 25.0, 10.0, 2.0, 1.0, 0.01
    D = np.asarray(arm.friction)
    bound = effort if effort > 0 else 1e6
    rng = np.random.default_rng(RNG_SEED + 3)
    model = PlanarArmModel(arm)
    world = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    saturated = 0
    for _ in range(6):
        q, v = rng.uniform(-2, 2, n), rng.uniform(-1, 1, n)
        xd, xdd, xddd = rng.uniform(-0.5, 1.0, 2), rng.normal(0, 0.2, 2), rng.normal(0, 0.5, 2)
        qpin = np.concatenate([[np.cos(a), np.sin(a)] for a in q])
        pin.forwardKinematics(pm, data, qpin, v, np.zeros(n))
        pin.updateFramePlacements(pm, data)
        x = data.oMf[tip].translation[:2]
        J = pin.computeFrameJacobian(pm, data, qpin, tip, world)[:2]
        drift = pin.getFrameClassicalAcceleration(pm, data, tip, world).linear[:2]
        M = pin.crba(pm, data, qpin)
        M = np.triu(M) + np.triu(M, 1).T
        bias = pin.rnea(pm, data, qpin, v, np.zeros(n)) + D * v
        target = xddd - drift - Kd * (J @ v - xdd) - Kp * (x - xd)
        prog = MathematicalProgram()
        a = prog.NewContinuousVariables(n, "a")
        prog.AddQuadraticCost(2 * (w_ee * J.T @ J + w_q * np.eye(n)),
                              -2 * (w_ee * J.T @ target + w_q * (-Kq * v)), a)
        prog.AddLinearConstraint(M, -bound - bias, bound - bias, a)
        result = ClarabelSolver().Solve(prog)
        assert result.is_success()
        expected = M @ result.GetSolution(a) + bias
        # The project's side.
        model.set_plant_state(np.concatenate([q, v]))
        xm, Jm, Jdot_qdot = model.calc_task_kinematics()
        M_bar, V_bar_qdot, G_bar = model.calc_reduced_dynamics()
        qp = HierarchicalQp(n, 2, 0, 0, "weighted", (w_ee, [], w_q), 0.0, True)
        end_effector_task(xm, Jm, Jdot_qdot, v, np.concatenate([xd, xdd, xddd]),
                          np.full(2, Kp), np.full(2, Kd), qp.r_tasks[:2])
        qp.A_tasks[:2] = Jm
        qp.r_tasks[2:] = -Kq * v
        qp.speed[0], qp.speed[1] = -INF, INF
        qp.position[0], qp.position[1] = -INF, INF
        qp.set_constraints(M_bar, V_bar_qdot + G_bar, np.full(n, bound))
        tau = qp.solve()
        np.testing.assert_allclose(tau, expected, atol=1e-5 * (1 + abs(expected).max()))
        saturated += bool(np.any(np.abs(tau) > bound - 1e-6))
    if effort > 0:
        assert saturated >= 1


def test_the_tipping_section_says_who_lifts_a_wheel_from_the_numbers():
    from diagrams.report.report_hqp import tipping_lines
    lifted = {"completed": False, "metrics": {}, "events": [
        {"type": "lift_off", "time": 0.197, "message": "castor wheel lifts off"}]}
    held = {"completed": True, "events": [], "metrics": {
        "min_support_force": 19.8, "min_predicted_support_force": 20.0,
        "rms_position_error": 0.0487, "rms_position_error_late": 0.0269, "peak_torque": 30.0,
        "qp_relaxed_steps": 0}}
    lines = tipping_lines({"mm_hqp_tipping": held, "mm_dls_gpm_tipping": lifted})
    text = "\n".join(lines)
    assert "lifts off at t = 0.197 s" in text and "48.7 mm over the run" in text
    assert "keeps the wheels down where DLS-GPM" in text
    held_not = dict(held, completed=False, events=[
        {"type": "lift_off", "time": 1.0, "message": "castor wheel lifts off"}])
    text = "\n".join(tipping_lines({"mm_hqp_tipping": held_not, "mm_dls_gpm_tipping": lifted}))
    assert "does **not** hold the wheels down" in text and "keeps the wheels down" not in text
    assert tipping_lines({"mm_dls_gpm_tipping": lifted}) == []


def test_the_sweep_says_where_the_qp_keeps_the_wheels_and_its_tracking_cost():
    from types import SimpleNamespace
    from diagrams.sweeps.sweep_report import wheel_sentences
    runs, rows = [], []
    for mass in (0.0, 1.0):
        for base, ok, late in (("mm_egpm_fuzzy_nn_repeated", mass == 0.0, 0.001),
                               ("mm_hqp_repeated", True, 0.004)):
            runs.append(SimpleNamespace(values={"base": base, "mass": mass}))
            rows.append({"completed": ok, "event": "" if ok else "lift_off",
                         "rms_position_error_late": late,
                         "min_support_force": 30.0 if ok else -1.0})
    lines = wheel_sentences(runs, rows, "base", ["mass"])
    assert ("Where another method lifts a wheel or stops (1 settings), **mm_hqp_repeated** "
            "keeps the wheels on the ground in 1.") in lines
    assert any("median ratio of rms_position_error_late 4 " in line for line in lines)


def test_planar_hqp_runs_on_a_three_link_arm(tmp_path):
    """The same config on an arm of another length (3 links, one objective):
    the controller reads only the model's sizes."""
    from diagrams.loading.scenario_io import scenario_path
    from diagrams.running.run import run_scenario
    text = scenario_path("planar_hqp").read_text()
    for old, new in (
            ("q0: [0.8727, 1.7, -1.6, 0.85]",
             "q0: [0.8727, 1.7, -1.6]\nv0: [0.0, 0.0, 0.0]\narm: {num_links: 3, lengths: "
             "[0.6, 0.5, 0.45], masses: [1.4, 1.3, 1.2], inertias: [0.5, 0.45, 0.4], "
             "friction: [1.7, 1.6, 1.5]}"),
            ("joint_lower: [-2.5, -2.5, -2.5, -2.5]", "joint_lower: [-2.5, -2.5, -2.5]"),
            ("joint_upper: [2.5, 2.5, 2.5, 2.5]", "joint_upper: [2.5, 2.5, 2.5]"),
            ("speed_limits: [2.0, 2.0, 2.0, 2.0]", "speed_limits: [2.0, 2.0, 2.0]"),
            ("  - !JointLimitsSpec {}\n", ""),
            ("objective_gains: [0.1, 0.1]", "objective_gains: [0.1]"),
            ("effort_limits: [50.0, 50.0, 50.0, 50.0]", "effort_limits: [50.0, 50.0, 50.0]")):
        assert old in text
        text = text.replace(old, new)
    path = tmp_path / "planar_hqp_3.yaml"
    path.write_text(text)
    result = run_scenario(str(path), out_dir=tmp_path, duration=1.0, plots=False, quiet=True)
    assert result.meta["completed"], result.meta["events"]
    e = np.linalg.norm(result.arrays["task_error"], axis=1)
    assert e[-1] < 0.1 * e[0] and result.arrays["tau"].shape[1] == 3
