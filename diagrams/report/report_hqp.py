"""The report's tipping section: the same tipping path under the paper's
methods and under the hierarchical QP with N_i ≥ N_min as a hard
constraint, each sentence computed from the runs' metrics and events."""

import math

# Method → scenario on the tipping path (diagrams/scenarios/*_tipping.yaml).
TIPPING = {"hierarchical QP (N_i ≥ N_min hard)": "mm_hqp_tipping",
           "EGPM + fuzzy planner + RANNC": "mm_egpm_fuzzy_nn_tipping",
           "DLS-GPM (K_I at RANNC's bandwidth)": "mm_dls_gpm_tipping"}


def _mm(value):
    return "—" if value is None or not math.isfinite(value) else f"{1e3 * value:.3g} mm"


def _lift_off(meta):
    """(time, message) of the run's lift-off event, or None."""
    for event in meta.get("events", []):
        if event.get("type") == "lift_off":
            return event.get("time", math.nan), event["message"]
    return None


def tipping_lines(metas):
    """The tipping section's markdown lines (metas: scenario id → meta; the
    methods absent are left out; nothing when the QP run is absent)."""
    qp = metas.get(TIPPING["hierarchical QP (N_i ≥ N_min hard)"])
    if qp is None:
        return []
    lines = ["## A path that tips the platform", "",
             "The same path (a 1 s lap, A_y 0.3 m and A_z 0.1 m at 2π rad/s, no payload) under "
             "each method; per-step metrics. The QP's constraint is on its model, which is "
             "exact here (as DLS-GPM's).", ""]
    lifted = []
    for method, name in TIPPING.items():
        meta = metas.get(name)
        if meta is None or name == TIPPING["hierarchical QP (N_i ≥ N_min hard)"]:
            continue
        event = _lift_off(meta)
        if event is not None:
            lifted.append(method)
            lines.append(f"- **{method}** (`{name}`): a wheel lifts off at t = {event[0]:.3f} s "
                         f"({event[1]}); the run stops there.")
        else:
            s = meta["metrics"]
            lines.append(f"- **{method}** (`{name}`): no lift-off; least support force "
                         f"{s.get('min_support_force', math.nan):.1f} N, tracking RMS "
                         f"{_mm(s.get('rms_position_error'))}.")
    s = qp["metrics"]
    held = qp["completed"] and _lift_off(qp) is None
    lines.append(
        f"- **hierarchical QP** (`{TIPPING['hierarchical QP (N_i ≥ N_min hard)']}`): "
        + (f"completes without lift-off; least support force at the control steps "
           f"{s.get('min_support_force', math.nan):.1f} N (the plant's, with the torque held "
           f"from the step before) and {s.get('min_predicted_support_force', math.nan):.2f} N "
           f"(the model's, with the step's own torque, which the constraint bounds), "
           if held else "does **not** hold the wheels down: "
           f"{(_lift_off(qp) or (math.nan, 'stopped'))[1]}; ")
        + f"tracking RMS {_mm(s.get('rms_position_error'))} over the run, "
        f"{_mm(s.get('rms_position_error_late'))} over its last half; peak torque "
        f"{s.get('peak_torque', math.nan):.1f} N m; QP relaxed at "
        f"{s.get('qp_relaxed_steps', 0)} control steps.")
    if held and lifted:
        lines.append(f"- So on this path the hard constraint keeps the wheels down where "
                     f"{' and '.join(lifted)} lift one; its tracking error is what the "
                     f"constraint and the effort limits allow (the others' runs stop at "
                     f"lift-off, so their tracking is not comparable over the run).")
    return lines + [""]
