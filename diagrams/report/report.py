"""`python -m diagrams reproduce`: every paper scenario, one markdown report.

Each paper gets a metrics table and, per paper figure, a sentence saying what
the paper shows and what this project measured, computed from the results.
"""

import math
import os
from pathlib import Path

import numpy as np

from diagrams.loading.scenario_io import load_scenario, scenario_ids
from diagrams.report.plots import figure_caption
from systems.plants.urdf_arm import (INSTALL_HINT, KNOWN_ROBOTS, ROBOT_PACKAGE,
                                     robot_package_installed)
from diagrams.report.report_hqp import TIPPING, tipping_lines
from diagrams.report.report_learning import REPEATED, repeated_path_section
from diagrams.running.batch import ScenarioJob, run_scenarios
from diagrams.running.metrics import SETTLE_TIME, W2_WINDOW
from diagrams.running.run import summary_lines

PLANAR_PAPER = ("Adaptive multi-priority control of a redundant 4-DOF planar arm "
                "(Sadeghian & Keshmiri)")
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
        "estimate_error": (np.abs(arrays["a_hat"][-1] / arrays["a_true"] - 1.0)
                           if "a_hat" in arrays else None),
    }


def _fmt(values):
    return " / ".join(f"{v:.1e}" for v in values)


def _num(value, fmt):
    return "—" if value is None or value != value else format(value, fmt)


def _planar_section(results, undamped):
    m = {name: _planar_metrics(*results[name]) for name in results}
    lines = [f"## {PLANAR_PAPER}", "",
             "| scenario | completed | real-time factor | task errors at 0 s (e1x / e1y / e2 / e3) "
             "| at 8 s | at end | max rise of V (÷ V0), 0–8 s | RMS main-task error, last half "
             "(m) | peak torque (N m) | torque chatter (N m) |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for name, k in m.items():
        s = results[name][1]["metrics"]  # every control step
        lines.append(f"| {name} | {'yes' if k['completed'] else 'no'} | {k['rtf']:.1f} | "
                     f"{_fmt(k['e0'])} | {_fmt(k['e8'])} | {_fmt(k['e_end'])} | "
                     f"{k['V_rise']:.1e} | {_num(s.get('rms_position_error_late'), '.2e')} | "
                     f"{_num(s.get('peak_torque'), '.1f')} | "
                     f"{_num(s.get('torque_chatter'), '.3g')} |")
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
                "(Liu & Li, IROS 2006)")
MOBILE_SCENARIOS = ["mm_open_loop", "mm_egpm_fuzzy_nn", "mm_dls_gpm", "mm_egpm_fuzzy_nn_learning",
                    "mm_egpm_fuzzy_nn_frozen", "mm_egpm_fuzzy_nn_learning_no_tip_over",
                    "mm_dls_gpm_tuned", "mm_egpm_fuzzy_nn_model_error", "mm_dls_gpm_model_error"]
MOBILE_LABELS = {
    "mm_egpm_fuzzy_nn": "EGPM + fuzzy planner + RANNC, the paper's law and gains",
    "mm_dls_gpm": "DLS-GPM baseline, the paper's law and gains",
    "mm_egpm_fuzzy_nn_learning": "EGPM + fuzzy planner + RANNC, well posed (ours)",
    "mm_egpm_fuzzy_nn_frozen": "as `mm_egpm_fuzzy_nn_learning`, networks frozen (ablation)",
    "mm_egpm_fuzzy_nn_learning_no_tip_over": "as `mm_egpm_fuzzy_nn_learning`, joint limits "
                                             "instead of the tip-over objective",
    "mm_dls_gpm_tuned": "DLS-GPM baseline with our null-space term, exact model",
    "mm_egpm_fuzzy_nn_model_error": "as `mm_egpm_fuzzy_nn_learning`, plant with model error",
    "mm_dls_gpm_model_error": "as `mm_dls_gpm_tuned`, plant with model error (nominal model)",
}
# The paper's comparison, (RANNC, DLS) pairs, and what the DLS controller knows.
COMPARISONS = [("mm_egpm_fuzzy_nn_learning", "mm_dls_gpm_tuned", "exact model"),
               ("mm_egpm_fuzzy_nn_model_error", "mm_dls_gpm_model_error", "model error")]
WHEELS = ("left", "right", "castor")


def _mobile_row(name, meta):
    k = meta["metrics"]
    events = "; ".join(ev["message"] for ev in meta["events"]) or "none"
    wheel = WHEELS[k["min_support_force_wheel"]] if "min_support_force_wheel" in k else ""
    return (f"| {name} | {'yes' if meta['completed'] else 'no'} | {meta['simulated_time']:.2f} | "
            f"{_num(k.get('rms_position_error'), '.3g')} / "
            f"{_num(k.get('rms_position_error_settled'), '.3g')} / "
            f"{_num(k.get('rms_position_error_late'), '.3g')} / "
            f"{_num(k.get('peak_position_error'), '.3g')} / "
            f"{_num(k.get('peak_position_error_settled'), '.3g')} | "
            f"{_num(k.get('min_support_force'), '.1f')} ({wheel}, "
            f"{_num(k.get('min_support_force_time'), '.3f')} s) | "
            f"{_num(k.get('min_w2'), '.0f')} | {_num(k.get('mean_w2_8_12'), '.0f')} | "
            f"{_num(k.get('peak_torque'), '.1f')} | {_num(k.get('torque_chatter'), '.3g')} | "
            f"{_num(k.get('support_force_chatter'), '.3g')} | "
            f"{_num(k.get('min_loop_margin'), '.2f')} | {meta['real_time_factor']:.1f} | "
            f"{events} |")


def comparison_sentences(rannc, dls, condition):
    """The paper's two claims checked on one (RANNC, DLS) pair of metrics:
    tracking over the run and its last half, and w2 over 8–12 s."""
    r, d = rannc["metrics"], dls["metrics"]
    if not (rannc["completed"] and dls["completed"]):
        lines = []
        for name, m in (("RANNC", rannc), ("DLS", dls)):
            k = m["metrics"]
            if m["completed"]:
                lines.append(f"{name} completes the 20 s run (RMS error "
                             f"{k['rms_position_error']:.3g} m, {k['rms_position_error_late']:.3g} m "
                             f"over the last half; lowest support force "
                             f"{k['min_support_force']:.1f} N)")
            else:
                lines.append(f"{name} stops at {m['simulated_time']:.2f} s "
                             f"({'; '.join(e['message'] for e in m['events'])}; RMS error "
                             f"{k.get('rms_position_error', math.nan):.3g} m until then)")
        return [f"With {condition}: " + "; ".join(lines) + "."]
    def better(key):
        return "RANNC" if r[key] < d[key] else "DLS"
    tip = "DLS" if d["mean_w2_8_12"] > r["mean_w2_8_12"] else "RANNC"
    lines = [
        f"With {condition}, {better('rms_position_error')} tracks better over the whole run "
        f"(RMS error {r['rms_position_error']:.3g} m for RANNC against "
        f"{d['rms_position_error']:.3g} m for DLS), {better('rms_position_error_settled')} once "
        f"settled (from {SETTLE_TIME:g} s: {r['rms_position_error_settled']:.3g} against "
        f"{d['rms_position_error_settled']:.3g} m, peak {r['peak_position_error_settled']:.3g} "
        f"against {d['peak_position_error_settled']:.3g} m) and "
        f"{better('rms_position_error_late')} over the last half "
        f"({r['rms_position_error_late']:.3g} against {d['rms_position_error_late']:.3g} m).",
        f"With {condition}, {tip} keeps the platform more evenly loaded between 8 and 12 s "
        f"(the paper says DLS): mean w2 {r['mean_w2_8_12']:.0f} N² for RANNC against "
        f"{d['mean_w2_8_12']:.0f} N² for DLS; lowest support force {r['min_support_force']:.1f} "
        f"against {d['min_support_force']:.1f} N.",
        "One seed and one gain set each: the spread over seeds and gain variants is not "
        "measured here, so neither sentence is a verdict for or against the paper.",
    ]
    windows = list(zip(r.get("mean_w2_windows", []), d.get("mean_w2_windows", [])))
    if windows:
        lines.insert(2, f"Over the {len(windows)} windows of {W2_WINDOW:g} s, DLS has the higher "
                        f"mean w2 in {sum(b > a for a, b in windows)} (RANNC "
                        + ", ".join(f"{a:.0f}" for a, _ in windows) + " N²; DLS "
                        + ", ".join(f"{b:.0f}" for _, b in windows) + " N²).")
    if condition == "exact model":
        lines.append("This comparison is not fair to RANNC: the DLS controller computes its "
                     "torque from the plant's own model (computed torque with perfect knowledge), "
                     "while RANNC knows no model (its networks start untrained); the paper does not say "
                     "what its baseline knew.")
    return lines


def _mobile_section(results):
    lines = [f"## {MOBILE_PAPER}", "",
             "Every number below comes from every control step (1 kHz), not from the 10 ms "
             "samples of the figures: `meta.metrics` of each results file. Position errors are "
             "|x − x_d| of the end effector from the plant (the open-loop run: arm joint "
             "error, rad); last half: t ≥ t_end / 2; chatter: RMS over steps of the change "
             "|τ_k − τ_{k−1}| (N m) or |N_k − N_{k−1}| (N); loop margin: below 1 the "
             "discrete RANNC loop is unstable in some direction of x_E (meta.warnings names "
             "the rows).", "",
             "| scenario | completed | simulated (s) | position error (m): RMS / settled RMS "
             "(from 2 s) / RMS last half / peak / settled peak | min support force (N) | min w2 (N²) | mean w2 8–12 s (N²) "
             "| peak torque (N m) | torque chatter (N m) | support-force chatter (N) "
             "| min loop margin | real-time factor | events |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for name, (_, meta) in results.items():
        lines.append(_mobile_row(name, meta))
    lines.append("")
    claims = []
    o = results.get("mm_open_loop")
    if o:
        arrays, meta = o
        claims.append(
            f"**Plant** (`mm_open_loop`, not a paper figure): the wheel constraints hold to "
            f"{np.abs(arrays['constraint_residual']).max():.1e} m/s and the lowest support force "
            f"at any control step is {meta['metrics']['min_support_force']:.1f} N.")
    for key, label in MOBILE_LABELS.items():
        if key not in results:
            continue
        meta = results[key][1]
        k = meta["metrics"]
        if meta["completed"]:
            claims.append(
                f"**Fig. 4** (`{key}`, {label}): the 20 s run tracks with RMS error "
                f"{k['rms_position_error']:.3g} m ({k['rms_position_error_late']:.3g} m over the "
                f"last half, peak {k['peak_position_error']:.3g} m at "
                f"{k['peak_position_error_time']:.2f} s); lowest support force "
                f"{k['min_support_force']:.1f} N, torque chatter {k['torque_chatter']:.3g} N m.")
        else:
            events = "; ".join(e["message"] for e in meta["events"])
            claims.append(f"**Fig. 4** (`{key}`, {label}) does not complete: the run stops "
                          f"at {meta['simulated_time']:.2f} s ({events}).")
        for w in meta.get("warnings", []):
            claims.append(f"`{key}` warning: {w['message']}.")
    verdict = []
    learning, frozen = results.get("mm_egpm_fuzzy_nn_learning"), results.get(
        "mm_egpm_fuzzy_nn_frozen")
    if learning and frozen and learning[1]["completed"] and frozen[1]["completed"]:
        a, b = learning[1]["metrics"], frozen[1]["metrics"]
        change = a["rms_position_error_late"] / b["rms_position_error_late"] - 1.0
        verdict.append(
            f"What the networks add: with adaptation the last-half RMS error is "
            f"{a['rms_position_error_late']:.3g} m, with the networks frozen "
            f"{b['rms_position_error_late']:.3g} m (learning changes it by {100 * change:+.1f} %): "
            + ("the tracking comes from the robust PID terms, not from the networks."
               if abs(change) < 0.2 else "the networks carry a real part of the tracking."))
    with_w2, without = (results.get(n) for n in ("mm_egpm_fuzzy_nn_learning",
                                                  "mm_egpm_fuzzy_nn_learning_no_tip_over"))
    if with_w2 and without and with_w2[1]["completed"] and without[1]["completed"]:
        a, b = with_w2[1]["metrics"], without[1]["metrics"]
        verdict.append(
            f"What the tip-over objective buys (`mm_egpm_fuzzy_nn_learning` against the same "
            f"with joint limits in its place): lowest support force {a['min_support_force']:.1f} "
            f"against {b['min_support_force']:.1f} N, mean w2 {a['mean_w2']:.0f} against "
            f"{b['mean_w2']:.0f} N² over the run.")
    for rannc, dls, condition in COMPARISONS:
        if rannc in results and dls in results:
            verdict += comparison_sentences(dict(results[rannc][1], scenario_id=rannc),
                                            dict(results[dls][1], scenario_id=dls), condition)
    lines += [f"- {c}" for c in claims] + [""]
    if verdict:
        lines += ["### The paper's two claims, from the numbers", "",
                  "The paper finds that the proposed scheme tracks better overall and that the "
                  "baseline does better on tip-over between 8 and 12 s (it spends both redundant "
                  "directions on it).", ""]
        lines += [f"- {c}" for c in verdict] + [""]
    return lines


# The swap matrix: each method (resolver + controller) on each robot, by scenario id.
ROBOTS = ("planar 4-DOF arm", "mobile manipulator", "Franka Panda (URDF)", "UR5 (URDF)",
          "Panda on the platform (URDF)")
SWAP_MATRIX = (
    ("multi-priority resolver + Theorem 1 (nonlinear, exact model)",
     ("planar_nonlinear", "mm_multipriority_nonlinear", "panda_multipriority_nonlinear",
      "ur5_multipriority_nonlinear", "mm_panda_multipriority_nonlinear")),
    ("multi-priority resolver + Theorem 2 (adaptive)",
     ("planar_adaptive", "mm_multipriority_adaptive", "panda_multipriority_adaptive",
      "ur5_multipriority_adaptive", "mm_panda_multipriority_adaptive")),
    ("EGPM + fuzzy planner + RANNC", ("planar_egpm_fuzzy_nn", "mm_egpm_fuzzy_nn_learning",
                                      "panda_egpm_fuzzy_nn", "ur5_egpm_fuzzy_nn",
                                      "mm_panda_egpm_fuzzy_nn")),
    ("DLS-GPM baseline (exact model; on the mobile robot with our K_N and α)",
     ("planar_dls_gpm", "mm_dls_gpm_tuned", "panda_dls_gpm", "ur5_dls_gpm",
      "mm_panda_dls_gpm")),
    ("hierarchical QP (DAQP; exact model; on the mobile robot N_i ≥ 20 N hard)",
     ("planar_hqp", "mm_hqp", "panda_hqp", "ur5_hqp", "mm_panda_hqp")),
)


def matrix_scenarios():
    """The matrix's scenario ids that are shipped, in table order."""
    shipped = set(scenario_ids())
    return [name for _, cells in SWAP_MATRIX for name in cells if name in shipped]


def _matrix_cell(name, meta):
    if meta is None:
        return "—"
    s = meta["metrics"]
    parts = [f"`{name}`", f"RMS late {_num(s.get('rms_position_error_late'), '.1e')} m",
             f"peak τ {_num(s.get('peak_torque'), '.1f')} N m",
             f"chatter {_num(s.get('torque_chatter'), '.2g')} N m"]
    if "min_support_force" in s:
        parts.append(f"min N {_num(s.get('min_support_force'), '.1f')} N")
    if meta.get("wall_time") and s.get("control_steps"):
        parts.append(f"{1e6 * meta['wall_time'] / s['control_steps']:.0f} µs/step (whole run)")
    if not meta["completed"]:
        event = meta["events"][0]["message"] if meta["events"] else "stopped"
        parts.append(f"**stopped**: {event}")
    return "<br>".join(parts)


def swap_matrix_lines(metas):
    """The markdown table of SWAP_MATRIX: one row per method, one column per
    robot; each cell the scenario id and its per-step metrics (tracking RMS
    over the last half of the run, peak torque, torque chatter, and on the
    mobile robot the least support force), or — when the scenario is absent.

    Args:
        metas: scenario id → the run's meta.
    """
    lines = ["## Every method on every robot", "",
             "Per-step metrics (every control step) of each method on each robot; "
             "RMS late: position error over the last half of the run; µs/step: the whole "
             "simulation's wall time per control step. The DLS-GPM baseline, Theorem 1 "
             "and the hierarchical QP use the exact model: a comparison of tracking with "
             "them is not fair to the adaptive methods.", "",
             "| method | " + " | ".join(ROBOTS) + " |", "|---|" + "---|" * len(ROBOTS)]
    for method, cells in SWAP_MATRIX:
        lines.append(f"| {method} | " + " | ".join(
            _matrix_cell(name, metas.get(name)) for name in cells) + " |")
    return lines + [""]


def figure_lines(figures, out_dir):
    """The report's figures (scenario id → paths), numbered, each with its
    caption (diagrams.plots.figure_caption) below it."""
    lines = ["## Figures", ""]
    number = 0
    for name, paths in figures.items():
        if paths:
            lines += [f"### {name}", ""]
        for path in paths:
            number += 1
            lines += [f"![{path.stem}]({os.path.relpath(path, out_dir)})", "",
                      f"*Figure {number}. {figure_caption(name, path)}*", ""]
    return lines


def needs_robot_package(name):
    """True for a shipped scenario whose robot is a named robot of example-robot-data."""
    from diagrams.running.run import SCHEMAS
    _, scenario = load_scenario(name, SCHEMAS)
    robot = getattr(scenario, "robot", None)
    arm = getattr(robot, "arm", robot)
    return getattr(arm, "urdf", "") in KNOWN_ROBOTS


def reproduce(out_dir="out", plots=True, workers=None):
    """Runs every paper scenario, writes results, figures and out/report.md;
    on a LocalCluster of `workers` processes if given (diagrams.running.batch)."""
    out_dir = Path(out_dir)
    mobile_names = [n for n in MOBILE_SCENARIOS if n in scenario_ids()]
    repeated_names = list(REPEATED.values())
    matrix_names = [n for n in matrix_scenarios() + [
        n for n in TIPPING.values() if n in scenario_ids()]
                    if n not in PLANAR_SCENARIOS + mobile_names + repeated_names]
    not_run = []
    if not robot_package_installed():
        not_run = [n for n in matrix_names if needs_robot_package(n)]
        matrix_names = [n for n in matrix_names if n not in not_run]
        print(f"not run: {', '.join(not_run)} ({ROBOT_PACKAGE} is not installed: "
              f"{INSTALL_HINT})")
    # Warm-up: load the compiled kernels so that real-time factors are steady-state.
    warm_up = [ScenarioJob(name, out_dir / "warm_up", 0.01, plots=False)
               for name in [PLANAR_SCENARIOS[0]] + [
                   n for n in ("mm_open_loop", "mm_egpm_fuzzy_nn_learning", "mm_dls_gpm_tuned")
                   if n in scenario_ids()]]
    jobs = [ScenarioJob(name, out_dir, plots=plots) for name in PLANAR_SCENARIOS]
    # The paper's motivation for damping: the same run continued without it.
    jobs.append(ScenarioJob("planar_adaptive", out_dir / "planar_adaptive_to_11s", 11.0,
                            plots=False))
    jobs += [ScenarioJob(name, out_dir, plots=plots)
             for name in mobile_names + repeated_names + matrix_names]
    runs = run_scenarios(jobs, workers, warm_up)
    n, m, r = len(PLANAR_SCENARIOS), len(mobile_names), len(repeated_names)
    planar, run = runs[:n], runs[n]
    mobile_runs = runs[n + 1:n + 1 + m]
    repeated_runs, matrix_runs = runs[n + 1 + m:n + 1 + m + r], runs[n + 1 + m + r:]
    results, figures, summaries = {}, {}, []
    for each in planar:
        results[each.scenario_id] = (each.arrays, each.meta)
        figures[each.scenario_id] = each.figures
        summaries += _summary(each)
    undamped = (run.arrays, run.meta)
    summaries += ["(planar_adaptive continued to 11 s without damping)"]
    summaries += summary_lines(run)
    lines = ["# Reproduction report", "",
             "Generated by `python -m diagrams reproduce`; every number below is measured "
             "from the results files next to this report.", ""]
    lines += _planar_section(results, undamped)
    mobile, repeated = {}, {}
    for each in mobile_runs:
        mobile[each.scenario_id] = (each.arrays, each.meta)
        figures[each.scenario_id] = each.figures
        summaries += _summary(each)
    roles = {name: role for role, name in REPEATED.items()}
    for each in repeated_runs:
        repeated[roles[each.scenario_id]] = each.meta
        figures[each.scenario_id] = each.figures
        summaries += _summary(each)
    if mobile:
        lines += _mobile_section(mobile)
    lines += repeated_path_section(repeated)
    metas = {name: meta for name, (_, meta) in {**results, **mobile}.items()}
    metas.update({REPEATED[role]: meta for role, meta in repeated.items()})
    for each in matrix_runs:
        metas[each.scenario_id] = each.meta
        figures[each.scenario_id] = each.figures
        summaries += _summary(each)
    lines += swap_matrix_lines(metas)
    if not_run:
        lines += [f"Not run (— in the table): {', '.join(f'`{n}`' for n in not_run)}, whose "
                  f"robots come from {ROBOT_PACKAGE}, which is not installed "
                  f"(`{INSTALL_HINT}`).", ""]
    lines += tipping_lines(metas)
    lines += figure_lines(figures, out_dir)
    lines += ["## Run summaries", "", "```", *summaries, "```", ""]
    report = out_dir / "report.md"
    report.write_text("\n".join(lines))
    return report


def _summary(run):
    """A run's summary lines, the first printed."""
    summary = summary_lines(run)
    print(summary[0])
    return summary
