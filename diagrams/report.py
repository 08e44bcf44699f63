"""`python -m diagrams reproduce`: every paper scenario, one markdown report.

Each paper gets a metrics table and, per paper figure, a sentence saying what
the paper shows and what this project measured, computed from the results.
"""

import os
from pathlib import Path

import numpy as np

from diagrams.run import run_scenario, summary_lines
from diagrams.scenario_io import scenario_ids

PLANAR_PAPER = ("Adaptive multi-priority control of a redundant 4-DOF planar arm "
                "(seed 001, Sadeghian & Keshmiri)")
PLANAR_SCENARIOS = ["planar_nonlinear", "planar_nonlinear_uncertain", "planar_adaptive",
                    "planar_adaptive_damped"]


def _planar_metrics(arrays, meta):
    t, e = arrays["t"], np.abs(arrays["task_error"])
    V = arrays["lyapunov"][:, 0]
    base = t <= 8.0 + 1e-9
    late = t > 8.0
    return {
        "completed": meta["completed"],
        "rtf": meta["real_time_factor"],
        "e0": e[0],
        "e8": e[base][-1],
        "e_end": e[-1],
        "main_peak_late": e[late, :2].max() if late.any() else float("nan"),
        "V_rise": max(float(np.diff(V[base]).max()), 0.0) / V[0],
        "q3_min_late": np.abs(arrays["q"][late, 2]).min() if late.any() else float("nan"),
        "tau_peak": np.abs(arrays["tau"]).max(),
        "estimate_error": (np.abs(arrays["a_hat"][-1] / arrays["a_true"] - 1.0)
                           if "a_hat" in arrays else None),
    }


def _fmt(values):
    return " / ".join(f"{v:.1e}" for v in values)


def _planar_section(results, undamped):
    m = {name: _planar_metrics(*results[name]) for name in results}
    lines = [f"## {PLANAR_PAPER}", "",
             "| scenario | completed | real-time factor | task errors at 0 s (e1x / e1y / e2 / e3) "
             "| at 8 s | at end | max rise of V (÷ V0), 0–8 s | peak torque (N m) |",
             "|---|---|---|---|---|---|---|---|"]
    for name, k in m.items():
        lines.append(f"| {name} | {'yes' if k['completed'] else 'no'} | {k['rtf']:.1f} | "
                     f"{_fmt(k['e0'])} | {_fmt(k['e8'])} | {_fmt(k['e_end'])} | "
                     f"{k['V_rise']:.1e} | {k['tau_peak']:.1f} |")
    lines.append("")
    n, u, a, d = (m.get(s) for s in PLANAR_SCENARIOS)
    claims = []
    if n:
        claims.append(
            f"**Fig. 2** (`planar_nonlinear`): the paper shows all three tasks converging under "
            f"the nonlinear controller with exact parameters. Here the largest task error falls "
            f"from {n['e0'].max():.2e} to {n['e8'].max():.2e} in 8 s, and V never rises by more "
            f"than {n['V_rise']:.0e} of V(0).")
    if u and n:
        claims.append(
            f"**Fig. 3** (`planar_nonlinear_uncertain`): with a fixed estimate 0.5 a the paper "
            f"calls the controller \"somehow robust\". Here the main-task error at 8 s is "
            f"{u['e8'][:2].max():.2e} m against {n['e8'][:2].max():.2e} m with exact "
            f"parameters.")
    if a:
        claims.append(
            f"**Figs. 4, 5** (`planar_adaptive`): the paper shows converging errors and the "
            f"estimates. Here the largest error at 8 s is {a['e8'].max():.2e}, V rises by at "
            f"most {a['V_rise']:.0e} of V(0). The estimates start at 0.5 a; at the end their "
            f"relative errors |â/a − 1| have median {np.median(a['estimate_error']):.2f} and "
            f"maximum {a['estimate_error'].max():.2f}: they need not converge (m1 r1² and I1, and "
            f"each m_i r_i² and I_i, are only identifiable as sums, and one circle is not "
            f"persistently exciting).")
    if d:
        held = "held" if d["main_peak_late"] < 0.01 else "not held"
        claims.append(
            f"**Figs. 6, 7** (`planar_adaptive_damped`): with λ = 0.1 on task 3 from 8 s the "
            f"paper sacrifices the lowest task and keeps the higher ones through the algorithmic "
            f"singularity. Here |q3| comes down to {d['q3_min_late']:.1e} rad, the main task is "
            f"{held} (peak error after 8 s {d['main_peak_late']:.2e} m), and the third task's "
            f"error grows to {d['e_end'][3]:.2f} rad at 11 s.")
    if undamped:
        arrays, meta = undamped
        stop = "; ".join(e["message"] for e in meta["events"]) or "no event"
        claims.append(
            f"Without damping (`planar_adaptive` continued to 11 s) the run stops: {stop}; "
            f"|q3| was {np.abs(arrays['q'][-1, 2]):.1e} rad at the last sample.")
    lines += [f"- {c}" for c in claims] + [""]
    return lines


MOBILE_PAPER = ("Multiple secondary tasks on a nonholonomic mobile manipulator "
                "(seed 000, Liu & Li)")
MOBILE_SCENARIOS = ["mm_open_loop", "mm_egpm_fuzzy_nn", "mm_dls_gpm", "mm_egpm_fuzzy_nn_tuned",
                    "mm_dls_gpm_tuned"]
# Tracking statistics skip the initial transient (the path starts moving at t = 0
# while the robot is at rest).
TRANSIENT = 2.0


def _mobile_metrics(arrays, meta):
    t = arrays["t"]
    steady = t >= min(TRANSIENT, t[-1])
    e = np.linalg.norm(arrays["task_error"], axis=1) if "end_effector" in arrays else None
    return {
        "completed": meta["completed"], "t_end": meta["simulated_time"],
        "events": "; ".join(ev["message"] for ev in meta["events"]) or "none",
        "rtf": meta["real_time_factor"],
        "rms": float(np.sqrt(np.mean(e[steady] ** 2))) if e is not None else None,
        "peak": float(e[steady].max()) if e is not None else None,
        "w1_min": float(arrays["objectives"][:, 0].min()) if "objectives" in arrays else None,
        "w2_min": float(arrays["tip_over_objective"].min()),
        "w2_window": float(arrays["tip_over_objective"][(t >= 8.0) & (t <= 12.0)].min())
        if np.any((t >= 8.0) & (t <= 12.0)) else float("nan"),
        "N_min": float(arrays["support_forces"].min()),
        "tau_peak": float(np.abs(arrays["tau"]).max()),
        "residual": float(np.abs(arrays["constraint_residual"]).max()),
    }


def _num(value, fmt):
    return "—" if value is None else format(value, fmt)


def _mobile_section(results):
    m = {name: _mobile_metrics(*results[name]) for name in results}
    lines = [f"## {MOBILE_PAPER}", "",
             f"Tracking statistics from t = {TRANSIENT:g} s (or the last sample) to the end "
             "of the run.", "",
             "| scenario | completed | simulated (s) | RMS / peak position error (m) | min w1 "
             "| min w2 (N²) | min support force (N) | peak torque (N m) | max \|A ξ̇\| (m/s) "
             "| real-time factor | events |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for name, k in m.items():
        lines.append(
            f"| {name} | {'yes' if k['completed'] else 'no'} | {k['t_end']:.2f} | "
            f"{_num(k['rms'], '.3g')} / {_num(k['peak'], '.3g')} | {_num(k['w1_min'], '.4f')} | "
            f"{k['w2_min']:.0f} | {k['N_min']:.1f} | {k['tau_peak']:.1f} | "
            f"{k['residual']:.1e} | {k['rtf']:.1f} | {k['events']} |")
    lines.append("")
    claims = []
    o = m.get("mm_open_loop")
    if o:
        claims.append(
            f"**Plant** (`mm_open_loop`, not a paper figure): the wheel constraints hold to "
            f"{o['residual']:.1e} m/s and the lowest support force is {o['N_min']:.1f} N.")
    labels = {"mm_egpm_fuzzy_nn": "EGPM + fuzzy planner + RANNC, paper gains",
              "mm_dls_gpm": "DLS-GPM baseline, paper gains",
              "mm_egpm_fuzzy_nn_tuned": "EGPM + fuzzy planner + RANNC, tuned (ours)",
              "mm_dls_gpm_tuned": "DLS-GPM baseline with our null-space term, tuned (ours)"}
    for key, label in labels.items():
        k = m.get(key)
        if k is None:
            continue
        if k["completed"]:
            claims.append(f"**Fig. 4** (`{key}`, {label}): the 20 s run tracks with RMS "
                          f"error {k['rms']:.3g} m (peak {k['peak']:.3g} m; the paper's figure "
                          f"stays within about ±0.3 m after the first seconds); lowest support "
                          f"force {k['N_min']:.1f} N, lowest w2 in 8–12 s {k['w2_window']:.0f} N².")
        else:
            claims.append(f"**Fig. 4** (`{key}`, {label}) does not complete: the run stops "
                          f"at {k['t_end']:.2f} s ({k['events']}).")
    r, d = m.get("mm_egpm_fuzzy_nn_tuned"), m.get("mm_dls_gpm_tuned")
    if r and d and r["completed"] and d["completed"]:
        better = "EGPM + RANNC" if r["rms"] < d["rms"] else "the DLS baseline"
        safer = "the DLS baseline" if d["w2_window"] > r["w2_window"] else "EGPM + RANNC"
        claims.append(f"**Figs. 4, 5** (tuned runs): the paper finds that the proposed scheme "
                      f"tracks better overall and that the baseline does better on tip-over "
                      f"between 8 and 12 s. Here {better} tracks better (RMS {r['rms']:.3g} m "
                      f"for RANNC against {d['rms']:.3g} m for DLS), and {safer} has the larger "
                      f"(safer) w2 in 8–12 s ({r['w2_window']:.0f} against "
                      f"{d['w2_window']:.0f} N²).")
    lines += [f"- {c}" for c in claims] + [""]
    return lines


def reproduce(out_dir="out", plots=True):
    """Runs every paper scenario, writes results, figures and out/report.md."""
    out_dir = Path(out_dir)
    # Warm-up: load the compiled kernels so that real-time factors are steady-state.
    for name in [PLANAR_SCENARIOS[0]] + [n for n in ("mm_open_loop", "mm_egpm_fuzzy_nn_tuned",
                                                     "mm_dls_gpm_tuned") if n in scenario_ids()]:
        run_scenario(name, out_dir / "warm_up", duration=0.01, plots=False, quiet=True)
    results, figures, summaries = {}, {}, []
    for name in PLANAR_SCENARIOS:
        scenario_id, arrays, meta, _, paths = run_scenario(name, out_dir, plots=plots)
        results[scenario_id] = (arrays, meta)
        figures[scenario_id] = paths
        summary = summary_lines(scenario_id, arrays, meta)
        summaries += summary
        print(summary[0])
    # The paper's motivation for damping: the same run continued without it.
    _, arrays, meta, _, _ = run_scenario("planar_adaptive", out_dir / "planar_adaptive_to_11s",
                                         duration=11.0, plots=False)
    undamped = (arrays, meta)
    summaries += ["(planar_adaptive continued to 11 s without damping)"]
    summaries += summary_lines("planar_adaptive", arrays, meta)
    lines = ["# Reproduction report", "",
             "Generated by `python -m diagrams reproduce`; every number below is measured "
             "from the results files next to this report.", ""]
    lines += _planar_section(results, undamped)
    mobile = {}
    for name in (n for n in MOBILE_SCENARIOS if n in scenario_ids()):
        scenario_id, arrays, meta, _, paths = run_scenario(name, out_dir, plots=plots)
        mobile[scenario_id] = (arrays, meta)
        figures[scenario_id] = paths
        summary = summary_lines(scenario_id, arrays, meta)
        summaries += summary
        print(summary[0])
    if mobile:
        lines += _mobile_section(mobile)
    for name, paths in figures.items():
        if paths:
            lines += [f"### {name}", ""]
            lines += [f"![{p.stem}]({os.path.relpath(p, out_dir)})" for p in paths] + [""]
    lines += ["## Run summaries", "", "```", *summaries, "```", ""]
    report = out_dir / "report.md"
    report.write_text("\n".join(lines))
    return report
