"""The report's verdict sentences are generated from the metrics they quote."""

from diagrams.report import comparison_sentences


def run(completed, rms, late, w2, N, t_end=20.0, events=()):
    return {"completed": completed, "simulated_time": t_end, "events": list(events),
            "metrics": {"rms_position_error": rms, "rms_position_error_late": late,
                        "mean_w2_8_12": w2, "min_support_force": N}}


def test_the_claims_follow_the_numbers_both_ways():
    rannc, dls = run(True, 0.002, 0.001, -5000.0, 40.0), run(True, 0.004, 1e-5, -4000.0, 60.0)
    track, tip, fairness = comparison_sentences(rannc, dls, "exact model")
    assert track.startswith("With exact model, RANNC tracks better over the whole run (as the "
                            "paper says)") and "over the last half DLS is better" in track
    assert tip.startswith("With exact model, DLS keeps the platform more evenly loaded") and \
        "(as the paper says)" in tip
    assert "not fair to RANNC" in fairness
    track, tip = comparison_sentences(dls, rannc, "model error")  # roles swapped
    assert "DLS tracks better over the whole run (against the paper's reading)" in track
    assert "RANNC keeps the platform more evenly loaded" in tip and "against" in tip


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
