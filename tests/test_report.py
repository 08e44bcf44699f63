"""The report's verdict sentences, tables and planar readings are generated
from the metrics and arrays they quote; objectives are read by name."""

import numpy as np
import pytest

from diagrams.running.metrics import control_step_metrics
from diagrams.report.plots import objective_column
from diagrams.report.report import (_mobile_row, _mobile_section, _planar_metrics,
                                    comparison_sentences)
from diagrams.report.report_learning import learning_verdict, repeated_path_section


def run(completed, rms, late, w2, N, t_end=20.0, events=(), settled=None):
    settled = late if settled is None else settled
    return {"completed": completed, "simulated_time": t_end, "events": list(events),
            "metrics": {"rms_position_error": rms, "rms_position_error_late": late,
                        "rms_position_error_settled": settled,
                        "peak_position_error_settled": 3 * settled,
                        "mean_w2_8_12": w2, "min_support_force": N}}


def test_the_claims_follow_the_numbers_both_ways():
    rannc = run(True, 0.002, 0.001, -5000.0, 40.0, settled=0.0007)
    dls = run(True, 0.004, 1e-5, -4000.0, 60.0, settled=0.0009)
    track, tip, spread, fairness = comparison_sentences(rannc, dls, "exact model")
    assert track.startswith("With exact model, RANNC tracks better over the whole run")
    assert "RANNC once settled (from 2 s: 0.0007 against 0.0009 m" in track
    assert "and DLS over the last half" in track
    assert tip.startswith("With exact model, DLS keeps the platform more evenly loaded")
    assert "neither sentence is a verdict" in spread
    assert "as the paper says" not in " ".join([track, tip, spread])
    assert "not fair to RANNC" in fairness
    track, tip, _ = comparison_sentences(dls, rannc, "model error")  # roles swapped
    assert "DLS tracks better over the whole run" in track
    assert "RANNC keeps the platform more evenly loaded" in tip


def test_a_run_that_stops_is_said_to_stop_with_its_event():
    stopped = run(False, 0.44, 0.5, float("nan"), -0.05, t_end=1.697,
                  events=[{"message": "at t = 1.6970 s: castor wheel lifts off"}])
    (line,) = comparison_sentences(run(True, 0.003, 6e-4, -9000.0, 9.0), stopped, "model error")
    assert "RANNC completes the 20 s run" in line and "DLS stops at 1.70 s" in line
    assert "castor wheel lifts off" in line


def test_a_run_stopped_before_its_first_step_still_gets_a_sentence():
    at_start = {"completed": False, "simulated_time": 0.0, "metrics": {"control_steps": 0},
                "events": [{"message": "at t = 0.0000 s: castor wheel lifts off"}]}
    (line,) = comparison_sentences(run(True, 0.003, 6e-4, -9000.0, 9.0), at_start, "model error")
    assert "DLS stops at 0.00 s" in line and "RMS error nan m" in line


# --- Tables and sentences from the metrics, objectives in a non-default order ----------

H = 1e-3  # s, the control period


def mobile_meta(steps, names, rtf=2.0):
    """A completed 20 s run's meta, its metrics from the control-step arrays."""
    t = np.arange(0.0, 20.0 + H / 2, H)
    return {"completed": True, "simulated_time": 20.0, "events": [], "warnings": [],
            "real_time_factor": rtf, "metrics": control_step_metrics(t, steps(t), names)}


def steps_of(error_scale, castor_low):
    """Step arrays with w1 (manipulability) in column 1, after tip-over: its
    minimum 0.09 at t = 3 s; w2 = −(t − 10)²; the castor lowest at t = 5 s."""
    def steps(t):
        w2 = -(t - 10.0) ** 2
        return {"position_error": np.column_stack([error_scale * np.exp(-t), 0 * t, 0 * t]),
                "tau": np.column_stack([np.sin(t)] * 5),
                "support_forces": np.column_stack(
                    [300 + 0 * t, 300 + 0 * t, castor_low + 10.0 * (t - 5.0) ** 2]),
                "tip_over_objective": w2[:, None],
                "objectives": np.column_stack([w2, 0.09 + 0.01 * (t - 3.0) ** 2])}
    return steps


def test_mobile_report_reads_each_objective_by_name():
    names = ("tip_over", "manipulability")
    rannc = mobile_meta(steps_of(0.01, 50.0), names)
    dls = mobile_meta(steps_of(0.02, 80.0), names)
    m = rannc["metrics"]
    assert m["min_w1"] == pytest.approx(0.09, abs=1e-9) and m["min_w1_time"] == pytest.approx(3.0)
    assert m["min_w2"] == pytest.approx(-100.0) and m["min_support_force_wheel"] == 2
    row = _mobile_row("mm_egpm_fuzzy_nn_learning", rannc)
    cells = [c.strip() for c in row.strip("|").split("|")]
    assert cells[:3] == ["mm_egpm_fuzzy_nn_learning", "yes", "20.00"]
    rms, settled, late, peak, settled_peak = cells[3].split(" / ")
    assert settled == f"{m['rms_position_error_settled']:.3g}" and \
        settled_peak == f"{m['peak_position_error_settled']:.3g}"
    assert cells[4] == "50.0 (castor, 5.000 s)"
    assert cells[5] == "-100" and cells[6] == f"{-4.0 / 3.0:.0f}"  # min w2, mean over 8–12 s
    assert cells[-1] == "none" and cells[-2] == "2.0"
    lines = _mobile_section({"mm_egpm_fuzzy_nn_learning": ({}, rannc),
                             "mm_dls_gpm_tuned": ({}, dls)})
    text = "\n".join(lines)
    assert f"RMS error {m['rms_position_error']:.3g} m for RANNC" in text
    assert "With exact model, RANNC tracks better over the whole run" in text
    assert "as the paper says" not in text  # one seed: no verdict
    assert "lowest support force 50.0 against 80.0 N" in text


def test_objectives_figure_takes_w1_by_name():
    t = np.linspace(0.0, 1.0, 5)
    arrays = {"objectives": np.column_stack([-t, 1.0 + t])}
    meta = {"info": {"objective_names": ["tip_over", "manipulability"]}}
    np.testing.assert_array_equal(objective_column(arrays, meta, "manipulability"), 1.0 + t)
    np.testing.assert_array_equal(objective_column(arrays, meta, "tip_over"), -t)
    assert objective_column(arrays, meta, "joint_limits") is None


def test_planar_metrics_against_a_hand_computation():
    t = np.round(np.arange(0.0, 11.0 + 1e-9, 0.01), 10)
    e = np.column_stack([0.1 * np.exp(-t), -0.2 * np.exp(-t), 0.3 * np.exp(-2 * t),
                         0.4 * np.exp(-t / 2)])
    V = np.exp(-t) + 0.01 * (t > 2.0)  # one rise of 0.01 at 2 s
    q = np.zeros((len(t), 4))
    q[:, 2] = 1.0 - 0.05 * t  # |q3| after 8 s smallest at the end, 0.45
    a_true = np.arange(1.0, 19.0)
    arrays = {"t": t, "task_error": e, "lyapunov": V[:, None], "q": q,
              "a_hat": np.tile(0.5 * a_true, (len(t), 1)), "a_true": a_true}
    k = _planar_metrics(arrays, {"completed": True, "real_time_factor": 3.0})
    k8 = int(np.flatnonzero(t == 8.0)[0])
    np.testing.assert_array_equal(k["e8"], np.abs(e[k8]))
    np.testing.assert_array_equal(k["e_end"], np.abs(e[-1]))
    assert k["V_rise"] == pytest.approx((V[201] - V[200]) / V[0])
    assert k["main_peak_late"] == pytest.approx(np.abs(e[k8 + 1:, :2]).max())
    assert k["q3_min_late"] == pytest.approx(0.45)
    np.testing.assert_allclose(k["estimate_error"], 0.5)


def test_the_swap_matrix_shows_each_cells_metrics_and_says_where_a_run_stopped():
    from diagrams.report.report import SWAP_MATRIX, swap_matrix_lines
    done = {"completed": True, "events": [],
            "metrics": {"rms_position_error_late": 1.26e-4, "peak_torque": 21.94,
                        "torque_chatter": 0.024, "min_support_force": 72.1}}
    stopped = {"completed": False, "events": [{"message": "at t = 1.7 s: castor lifts off"}],
               "metrics": {"rms_position_error_late": 0.5, "peak_torque": 80.0,
                           "torque_chatter": 3.0}}
    mobile, mobile_dls = SWAP_MATRIX[0][1][1], SWAP_MATRIX[3][1][1]
    lines = swap_matrix_lines({mobile: done, mobile_dls: stopped})
    rows = [line for line in lines if line.startswith("| ") and not line.startswith("| method")]
    assert len(rows) == len(SWAP_MATRIX)
    cells = rows[0].split(" | ")
    assert cells[1] == "—"  # the planar cell was not run
    assert f"`{mobile}`" in cells[2] and "RMS late 1.3e-04 m" in cells[2]
    assert "peak τ 21.9 N m" in cells[2] and "min N 72.1 N" in cells[2]
    assert "**stopped**: at t = 1.7 s: castor lifts off" in rows[3]


# --- The repeated-path learning section (diagrams.report.report_learning) ----------------------

def repeated_meta(settled, completed=True, gain=(3000.0, 2950.0), K_I=(10.0, 10.0)):
    events = [] if completed else [{"type": "lift_off", "time": 4.7, "message": "lifts off"}]
    return {"completed": completed, "events": events,
            "scenario": f"controller: !Rannc\n  K_I: {list(K_I)}\n",
            "metrics": {"rms_position_error_settled": settled,
                        "peak_position_error_settled": 4 * settled,
                        "rms_position_error_laps": [3 * settled, settled],
                        "rms_position_error_last_lap": settled, "min_support_force": 40.0,
                        "mean_w2": -900.0, "torque_chatter": 0.05,
                        "mean_adaptation_gain": list(gain)}}


@pytest.mark.parametrize("pid, frozen, matters", [(0.010, 0.030, True), (0.0035, 0.030, False),
                                                   (0.010, 0.0035, False)])
def test_the_networks_matter_only_when_learning_halves_both_ablations(pid, frozen, matters):
    metas = {"learning": repeated_meta(0.002), "matched_pid": repeated_meta(pid, K_I=(3010, 2960)),
             "frozen": repeated_meta(frozen)}
    text = " ".join(learning_verdict(metas))
    assert ("The networks matter here" in text) == matters
    assert ("do not earn a claim" in text) == (not matters)
    assert "integral gain of 2950–3000" in text and "K_I = 3010, 2960" in text
    assert f"(ratio {0.002 / pid:.2f})" in text


def test_a_stopped_ablation_is_named_with_its_event():
    metas = {"learning": repeated_meta(0.002), "matched_pid": repeated_meta(0.02, completed=False),
             "frozen": repeated_meta(0.03)}
    text = " ".join(learning_verdict(metas))
    assert "does not complete the run (lift_off at 4.70 s); learning does." in text
    assert "(ratio" not in text.split("learning does.")[0].rsplit("Settled", 1)[-1]
    assert "The networks matter here" in text  # 0.002 / 0.03 ≤ 0.5, and the PID failed
    metas["learning"] = repeated_meta(0.002, completed=False)
    assert "no claim for it" in " ".join(learning_verdict(metas))
    lines = repeated_path_section(metas)
    assert any("| lift_off at 4.70 s |" in line for line in lines)


def test_the_w2_windows_are_counted_where_dls_is_higher():
    rannc, dls = run(True, 0.002, 0.001, -5000.0, 40.0), run(True, 0.004, 1e-5, -4000.0, 60.0)
    rannc["metrics"]["mean_w2_windows"] = [-100.0, -200.0, -300.0]
    dls["metrics"]["mean_w2_windows"] = [-50.0, -250.0, -100.0]
    lines = comparison_sentences(rannc, dls, "model error")
    assert "Over the 3 windows of 2 s, DLS has the higher mean w2 in 2 (RANNC -100, -200, " \
           "-300 N²; DLS -50, -250, -100 N²)." in lines
