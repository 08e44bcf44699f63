"""Figures drawn from a results file alone (no re-simulation): every
scenario family's (diagrams.running.run.KINDS), each saved as `<stem>_<name>.png`."""

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.ticker import FuncFormatter, LogLocator  # noqa: E402

PLANAR_ERROR_LABELS = ["$e_{1x}$ (m)", "$e_{1y}$ (m)", "$e_2$ (rad)", "$e_3$ (rad)"]

# What each figure shows, by the part of its file name after the scenario id.
FIGURE_CONTENTS = {
    "main_task_error": "Main-task error: the end effector's position error components (m) "
                       "against time",
    "subtask_errors": "Sub-task errors: the lower-priority joint-angle tasks' errors (rad) "
                      "against time",
    "torques": "Commanded torques (N m) against time (the plant clamps them to the effort "
               "limits, where it has any)",
    "lyapunov": "The Lyapunov function V of the closed loop against time (log scale where it "
                "spans a decade or more)",
    "estimates": "Parameter estimates â_j against time, each in its SI unit (dashed: the "
                 "true value a_j)",
    "arm": "The arm drawn at evenly spaced times, with the desired (dashed) and actual "
           "end-effector paths in the plane (m)",
    "platform_path": "The platform's path seen from above (m), with its footprint and "
                     "support triangle at a few instants",
    "support_forces": "Wheel support forces N_L, N_R, N_C (N) against time; a wheel lifts off "
                      "at zero",
    "constraint_residual": "Residual |A(ξ)ξ̇| (m/s) of the three wheel constraints against "
                           "time (log scale)",
    "locus": "The end effector's desired (dashed) and actual locus in space (m)",
    "position_error": "End-effector position error x − x_d (m) against time",
    "velocity_error": "End-effector velocity error ẋ − ẋ_d (m/s) against time",
    "objectives": "The secondary objectives against time (on the mobile manipulator: "
                  "manipulability w1, and tip-over w2 (N²) with the support forces (N))",
    "objective_rows": "The multi-priority resolver's objective rows: each w_i − w_id against "
                      "time",
    "path": "The end effector's desired (dashed) and actual path in the world's y–z plane (m)",
}
# Units of the secondary objectives on the plots ("-": dimensionless).
OBJECTIVE_UNITS = {"manipulability": "m$^3$", "tip_over": "N$^2$", "joint_limits": "-",
                   "obstacle_distance": "m", "joint_angle": "rad"}
SADEGHIAN, LIU = "Sadeghian & Keshmiri", "Liu & Li (IROS 2006)"
_PROPOSED = {"locus": "Fig. 4(a)", "position_error": "Fig. 4(c)",
             "velocity_error": "Fig. 4(e)", "objectives": "Fig. 5(a), (c)",
             "torques": "Fig. 5(e)"}
_BASELINE = {"locus": "Fig. 4(b)", "position_error": "Fig. 4(d)",
             "velocity_error": "Fig. 4(f)", "objectives": "Fig. 5(b), (d)",
             "torques": "Fig. 5(f)"}
# The papers' figure (and panel) each scenario's figure corresponds to.
PAPER_FIGURES = {
    "planar_nonlinear": {"arm": "Fig. 1", "main_task_error": "Fig. 2",
                         "subtask_errors": "Fig. 2"},
    "planar_nonlinear_uncertain": {"main_task_error": "Fig. 3", "subtask_errors": "Fig. 3"},
    "planar_adaptive": {"main_task_error": "Fig. 4", "subtask_errors": "Fig. 4",
                        "estimates": "Fig. 5"},
    "planar_adaptive_damped": {"main_task_error": "Fig. 6", "subtask_errors": "Fig. 6",
                               "estimates": "Fig. 7"},
    "mm_egpm_fuzzy_nn": _PROPOSED, "mm_egpm_fuzzy_nn_learning": _PROPOSED,
    "mm_dls_gpm": _BASELINE, "mm_dls_gpm_tuned": _BASELINE,
}


def figure_caption(scenario_id, path):
    """The report's caption of one of a scenario's figures (its file path):
    what it shows and the paper figure it corresponds to. KeyError for a
    figure FIGURE_CONTENTS does not know."""
    part = Path(path).stem.removeprefix(f"{scenario_id}_")
    what = FIGURE_CONTENTS[part]
    figure = PAPER_FIGURES.get(scenario_id, {}).get(part)
    if figure is None:
        return f"{what}. Not a figure of the papers."
    paper = SADEGHIAN if scenario_id.startswith("planar") else LIU
    return f"{what}. Corresponds to {paper}, {figure}."


def save_figure(fig, path):
    """Saves and closes a figure; returns its path."""
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def mark_events(ax, meta, labels=False):
    """Dotted red lines at the run's events (divergence, lift-off), with
    labels each named by its wheel or type."""
    for event in meta.get("events", []):
        ax.axvline(event["time"], color="r", ls=":", lw=1)
        if labels:
            ax.annotate(event.get("wheel", event["type"]), (event["time"], 0.95),
                        xycoords=("data", "axes fraction"), color="r", fontsize=8)


def objective_column(arrays, meta, name):
    """The logged secondary objective `name` (T,), found by its name in
    `meta["info"]["objective_names"]` (the column order is the scenario's);
    None when the run has no such objective."""
    names = meta["info"]["objective_names"]
    return arrays["objectives"][:, names.index(name)] if name in names else None


def plot_planar(arrays, meta, out_dir, stem):
    """The figures of seed 001 for one planar run; returns their paths.

    Main-task error components, sub-task errors, joint torques, the Lyapunov
    function, (adaptive runs) the estimates â against the true values, and the
    arm drawn in the plane with the desired and actual end-effector paths.
    """
    t, e = arrays["t"], arrays["task_error"]
    paths = []

    fig, ax = plt.subplots(figsize=(6, 3.2))
    ax.plot(t, e[:, 0], label=PLANAR_ERROR_LABELS[0])
    ax.plot(t, e[:, 1], label=PLANAR_ERROR_LABELS[1])
    ax.set(xlabel="t (s)", ylabel="main-task error (m)", title=f"{stem}: main task")
    ax.legend(), ax.grid(alpha=0.3)
    mark_events(ax, meta)
    paths.append(save_figure(fig, out_dir / f"{stem}_main_task_error.png"))

    fig, ax = plt.subplots(figsize=(6, 3.2))
    for i in range(2, e.shape[1]):
        ax.plot(t, e[:, i], label=PLANAR_ERROR_LABELS[i] if i < 4 else f"$e_{i}$")
    ax.set(xlabel="t (s)", ylabel="sub-task error (rad)", title=f"{stem}: sub-tasks")
    ax.legend(), ax.grid(alpha=0.3)
    mark_events(ax, meta)
    paths.append(save_figure(fig, out_dir / f"{stem}_subtask_errors.png"))

    paths.append(_plot_joint_torques(arrays, out_dir, stem))

    paths += plot_multipriority_monitors(arrays, meta, out_dir, stem)
    paths.append(_plot_planar_arm(arrays, out_dir, stem))
    return paths


def _plot_joint_torques(arrays, out_dir, stem):
    """τ_j (N m) of an arm against t; the figure's path."""
    fig, ax = plt.subplots(figsize=(6, 3.2))
    for j in range(arrays["tau"].shape[1]):
        ax.plot(arrays["t"], arrays["tau"][:, j], label=f"$\\tau_{j + 1}$")
    ax.set(xlabel="t (s)", ylabel="torque (N m)", title=f"{stem}: joint torques")
    ax.legend(ncol=4), ax.grid(alpha=0.3)
    return save_figure(fig, Path(out_dir) / f"{stem}_torques.png")


def plot_multipriority_monitors(arrays, meta, out_dir, stem, columns=6):
    """Seed 001's monitors, where the run logged them: the Lyapunov function
    V and (adaptive runs) the estimates â against the true values, `columns`
    to a row; returns the figure paths."""
    out_dir = Path(out_dir)
    t, paths = arrays["t"], []
    if "lyapunov" in arrays:  # a controller given from a script may have no V
        fig, ax = plt.subplots(figsize=(6, 3.2))
        V = np.maximum(arrays["lyapunov"][:, 0], 1e-300)
        decades = np.log10(V.max() / V.min())
        scale = "linear" if decades < 1 else "log"  # within a decade a log axis says little
        ax.plot(t, V)
        ax.set(xlabel="t (s)", ylabel="V (J)", yscale=scale,
               title=f"{stem}: Lyapunov function" + (" (log scale)" if scale == "log" else ""))
        if scale == "log" and decades < 3:  # few decades: label 1, 2 and 5 of each
            ax.yaxis.set_major_locator(LogLocator(subs=(1.0, 2.0, 5.0)))
            ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
        ax.grid(alpha=0.3, which="both")
        mark_events(ax, meta)
        paths.append(save_figure(fig, out_dir / f"{stem}_lyapunov.png"))

    if "a_hat" in arrays and "a_true" in arrays:  # (a script's controller may give no a)
        a_hat, a_true = arrays["a_hat"], arrays["a_true"]
        names = meta["info"]["parameter_names"]
        rows = math.ceil(a_hat.shape[1] / columns)
        fig, axes = plt.subplots(rows, columns, figsize=(2.2 * columns, 1.9 * rows + 0.8),
                                 sharex=True, squeeze=False)
        for j, ax in enumerate(axes.flat):
            if j >= a_hat.shape[1]:
                ax.set_axis_off()
                continue
            ax.plot(t, a_hat[:, j])
            ax.axhline(a_true[j], color="k", ls="--", lw=0.8)
            low, high = min(a_hat[:, j].min(), a_true[j]), max(a_hat[:, j].max(), a_true[j])
            pad = 0.08 * (high - low) or 0.05 * max(abs(high), 1e-12)
            ax.set_ylim(low - pad, high + pad)  # the true value in view
            ax.set_title(names[j], fontsize=7)
            ax.tick_params(labelsize=6)
        fig.suptitle(f"{stem}: parameter estimates (dashed: true value)")
        fig.supxlabel("t (s)")
        fig.supylabel("estimate (SI unit of each parameter)")
        paths.append(save_figure(fig, out_dir / f"{stem}_estimates.png"))
    return paths


def _plot_planar_arm(arrays, out_dir, stem, snapshots=9):
    """The arm at evenly spaced times, with desired and actual tip paths (Fig. 1)."""
    q, lengths = arrays["q"], arrays["link_lengths"]
    theta = np.cumsum(q, axis=1)
    joints = np.zeros((len(q), len(lengths) + 1, 2))
    joints[:, 1:, 0] = np.cumsum(lengths * np.cos(theta), axis=1)
    joints[:, 1:, 1] = np.cumsum(lengths * np.sin(theta), axis=1)
    fig, ax = plt.subplots(figsize=(5.5, 5.5))
    for k in np.linspace(0, len(q) - 1, snapshots).astype(int):
        ax.plot(joints[k, :, 0], joints[k, :, 1], "o-", color="0.6", lw=1.5, ms=3)
    ax.plot(arrays["x_d"][:, 0], arrays["x_d"][:, 1], "k--", lw=1, label="desired")
    ax.plot(joints[:, -1, 0], joints[:, -1, 1], "C3", lw=1.2, label="actual")
    ax.set(xlabel="x (m)", ylabel="y (m)", aspect="equal", title=f"{stem}: arm motion")
    ax.legend(), ax.grid(alpha=0.3)
    return save_figure(fig, out_dir / f"{stem}_arm.png")


def plot_mobile_open_loop(arrays, meta, out_dir, stem):
    """Platform path seen from above, support forces, constraint residual and
    torques of one mobile run; returns the figure paths."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    t, q = arrays["t"], arrays["q"]
    events = meta.get("events", [])
    paths = []

    # Path from above, with the footprint and the support triangle at a few instants.
    fig, ax = plt.subplots(figsize=(6, 5))
    ax.plot(q[:, 0], q[:, 1], color="C0", lw=1.5, label="$O_m$ path")
    footprint = arrays.get("platform_footprint")
    contacts = arrays.get("contact_points")
    # Snapshots evenly spaced along the path (a robot at rest is drawn once).
    arc = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(q[:, :2], axis=0).T))])
    snapshots = np.unique(np.searchsorted(arc, np.linspace(0.0, arc[-1], 7)).clip(0, len(t) - 1))
    for k in snapshots:
        c, s = math.cos(q[k, 2]), math.sin(q[k, 2])
        R = np.array([[c, -s], [s, c]])
        if footprint is not None:
            corners = footprint @ R.T + q[k, :2]
            ax.fill(corners[:, 0], corners[:, 1], color="0.6", alpha=0.25, lw=0.8, ec="0.3")
        if contacts is not None:
            tri = contacts @ R.T + q[k, :2]
            ax.plot(*np.vstack([tri, tri[:1]]).T, color="C1", lw=0.8)
            ax.plot(tri[:2, 0], tri[:2, 1], "ks", ms=3)
            ax.plot(tri[2, 0], tri[2, 1], "o", color="C1", ms=3)
        ax.annotate(f"{t[k]:.1f} s", q[k, :2], fontsize=7, xytext=(3, 3),
                    textcoords="offset points")
    for event in events:
        k = min(np.searchsorted(t, event["time"]), len(t) - 1)
        ax.plot(q[k, 0], q[k, 1], "rx", ms=8, label=f"{event['type']} ({event.get('wheel', '')})")
    ax.set(xlabel="x (m)", ylabel="y (m)", title=f"{stem}: platform path (from above)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.legend(fontsize=8), ax.grid(alpha=0.3)
    paths.append(save_figure(fig, out_dir / f"{stem}_platform_path.png"))

    # Support forces.
    fig, ax = plt.subplots(figsize=(6.5, 3.4))
    N = arrays["support_forces"]
    static = arrays.get("static_support_forces")
    labels = ["$N_L$", "$N_R$", "$N_C$"]
    for i in range(3):
        ax.plot(t, N[:, i], color=f"C{i}", label=labels[i])
        if static is not None:
            ax.axhline(static[i], color=f"C{i}", ls="--", lw=0.7)
    ax.axhline(0.0, color="k", lw=0.6)
    ax.set(xlabel="t (s)", ylabel="normal force (N)",
           title=f"{stem}: support forces (dashed: static split)")
    ax.legend(ncol=3, fontsize=8), ax.grid(alpha=0.3)
    mark_events(ax, meta, labels=True)
    paths.append(save_figure(fig, out_dir / f"{stem}_support_forces.png"))

    # Constraint residual.
    fig, ax = plt.subplots(figsize=(6.5, 3.4))
    res = np.abs(arrays["constraint_residual"])
    for i, name in enumerate(["lateral", "left rolling", "right rolling"]):
        ax.semilogy(t, np.maximum(res[:, i], 1e-18), lw=0.9, label=name)
    ax.axhline(1e-6, color="k", ls="--", lw=0.7, label="1e-6 m/s")
    ax.set(xlabel="t (s)", ylabel="$|A(\\xi)\\dot\\xi|$ (m/s)",
           title=f"{stem}: constraint residual")
    ax.legend(fontsize=8, ncol=2), ax.grid(alpha=0.3, which="both")
    paths.append(save_figure(fig, out_dir / f"{stem}_constraint_residual.png"))

    # Torques.
    fig, ax = plt.subplots(figsize=(6.5, 3.4))
    for j, name in enumerate(["$\\tau_L$", "$\\tau_R$", "$\\tau_1$", "$\\tau_2$", "$\\tau_3$"]):
        ax.plot(t, arrays["tau"][:, j], lw=0.9, label=name)
    ax.set(xlabel="t (s)", ylabel="torque (N m)", title=f"{stem}: actuation")
    ax.legend(ncol=5, fontsize=8), ax.grid(alpha=0.3)
    mark_events(ax, meta, labels=True)
    paths.append(save_figure(fig, out_dir / f"{stem}_torques.png"))
    return paths


def plot_mobile_control(arrays, meta, out_dir, stem):
    """The paper's figures (seed 000, Figs. 4, 5): 3-D locus, position and
    velocity errors, w1, w2 with the support forces; and plot_mobile_open_loop's
    (torques, platform path, support forces, constraint residual)."""
    paths = plot_mobile_open_loop(arrays, meta, out_dir, stem)
    out_dir = Path(out_dir)
    t = arrays["t"]

    fig = plt.figure(figsize=(6, 5))
    ax = fig.add_subplot(projection="3d")
    ax.plot(*arrays["x_d"].T, "k--", lw=1, label="desired")
    ax.plot(*arrays["end_effector"].T, "C3", lw=1.2, label="actual")
    ax.set(xlabel="x (m)", ylabel="y (m)", zlabel="z (m)", title=f"{stem}: end-effector locus")
    ax.legend()
    paths.append(save_figure(fig, out_dir / f"{stem}_locus.png"))

    for key, unit, name in (("task_error", "m", "position_error"),
                            ("task_velocity_error", "m/s", "velocity_error")):
        fig, ax = plt.subplots(figsize=(6.5, 3.2))
        for i, axis in enumerate("xyz"):
            ax.plot(t, arrays[key][:, i], label=f"{axis}")
        ax.set(xlabel="t (s)", ylabel=f"{name.replace('_', ' ')} ({unit})",
               title=f"{stem}: {name.replace('_', ' ')}")
        ax.legend(ncol=3), ax.grid(alpha=0.3)
        mark_events(ax, meta)
        paths.append(save_figure(fig, out_dir / f"{stem}_{name}.png"))

    fig, axes = plt.subplots(2, 1, figsize=(6.5, 5.5), sharex=True)
    w1 = objective_column(arrays, meta, "manipulability")
    if w1 is not None:
        axes[0].plot(t, w1, "C0")
    axes[0].set(ylabel="$w_1$ (m$^3$)", title=f"{stem}: manipulability and tip-over")
    axes[0].grid(alpha=0.3)
    w2 = arrays["tip_over_objective"][:, 0]
    axes[1].plot(t, w2, "C1", label="$w_2$")
    axes[1].set(xlabel="t (s)", ylabel="$w_2$ (N$^2$)")
    axes[1].legend(fontsize=8, loc="lower left")
    twin = axes[1].twinx()
    for i, label in enumerate(["$N_L$", "$N_R$", "$N_C$"]):
        twin.plot(t, arrays["support_forces"][:, i], color=f"C{i + 2}", lw=0.8, label=label)
    twin.set_ylabel("support force (N)")
    twin.legend(fontsize=8, ncol=3, loc="lower right")
    axes[1].grid(alpha=0.3)
    for ax in axes:
        mark_events(ax, meta)
    paths.append(save_figure(fig, out_dir / f"{stem}_objectives.png"))

    if "priority_task_error" in arrays:  # controller: !MultiPriority
        paths += _plot_objective_rows(arrays, meta, out_dir, stem)
    paths += plot_multipriority_monitors(arrays, meta, out_dir, stem, columns=8)
    return paths


def _plot_objective_rows(arrays, meta, out_dir, stem):
    """The multi-priority resolver's objective rows: each w_i − w_id (the
    task error below the end effector's three rows), with the row's name."""
    t, e = arrays["t"], arrays["priority_task_error"][:, 3:]
    names = meta["info"].get("objective_names", [f"w{i + 1}" for i in range(e.shape[1])])
    fig, axes = plt.subplots(e.shape[1], 1, figsize=(6.5, 2.2 * e.shape[1] + 0.6), sharex=True,
                             squeeze=False)
    for i, ax in enumerate(axes[:, 0]):
        ax.plot(t, e[:, i], f"C{i}")
        ax.set(ylabel=f"{names[i]}: $w - w_d$ ({OBJECTIVE_UNITS.get(names[i], '-')})")
        ax.grid(alpha=0.3)
        mark_events(ax, meta)
    axes[0, 0].set_title(f"{stem}: objective rows (priority {2}–{e.shape[1] + 1})")
    axes[-1, 0].set_xlabel("t (s)")
    return [save_figure(fig, Path(out_dir) / f"{stem}_objective_rows.png")]


def _plot_task_space_run(arrays, meta, out_dir, stem, components, ylabel, units):
    """The task-space runs' first figures (paths): the main task's error
    components (e.g. "xyz", labelled ylabel), the joint torques and
    the secondary objectives (units by name)."""
    t, paths = arrays["t"], []
    fig, ax = plt.subplots(figsize=(6, 3.2))
    for i, axis in enumerate(components):
        ax.plot(t, arrays["task_error"][:, i], label=f"$e_{axis}$")
    ax.set(xlabel="t (s)", ylabel=ylabel, title=f"{stem}: main task")
    ax.legend(), ax.grid(alpha=0.3)
    mark_events(ax, meta)
    paths.append(save_figure(fig, out_dir / f"{stem}_main_task_error.png"))

    paths.append(_plot_joint_torques(arrays, out_dir, stem))

    names = meta["info"]["objective_names"]
    fig, axes = plt.subplots(len(names), 1, figsize=(6.5, 2.4 * len(names)), sharex=True,
                             squeeze=False)
    for ax, name in zip(axes[:, 0], names):
        ax.plot(t, objective_column(arrays, meta, name))
        ax.set(ylabel=f"{name.replace('_', ' ')} ({units.get(name, '-')})")
        ax.grid(alpha=0.3)
        mark_events(ax, meta)
    axes[-1, 0].set(xlabel="t (s)")
    axes[0, 0].set(title=f"{stem}: secondary objectives")
    paths.append(save_figure(fig, out_dir / f"{stem}_objectives.png"))
    return paths


def plot_planar_task_space(arrays, meta, out_dir, stem):
    """Seed 000's methods on the planar arm: tip-position error, joint
    torques, the secondary objectives and the arm with its tip paths."""
    out_dir = Path(out_dir)
    units = {**OBJECTIVE_UNITS, "manipulability": "m$^2$"}  # J is 2 × n on the plane
    paths = _plot_task_space_run(arrays, meta, out_dir, stem, "xy", "tip-position error (m)",
                                 units)
    return paths + [_plot_planar_arm(arrays, out_dir, stem)]


def plot_arm_task_space(arrays, meta, out_dir, stem):
    """A URDF arm's task-space run: end-effector error (x, y, z), joint
    torques, the secondary objectives and the path in the world's y–z plane."""
    out_dir = Path(out_dir)
    paths = _plot_task_space_run(arrays, meta, out_dir, stem, "xyz", "end-effector error (m)",
                                 OBJECTIVE_UNITS)
    fig, ax = plt.subplots(figsize=(4.5, 4.5))
    ax.plot(arrays["x_d"][:, 1], arrays["x_d"][:, 2], "k--", lw=1, label="desired")
    ax.plot(arrays["end_effector"][:, 1], arrays["end_effector"][:, 2], "C3", lw=1.2,
            label="actual")
    ax.set(xlabel="y (m)", ylabel="z (m)", title=f"{stem}: end effector", aspect="equal")
    ax.legend(), ax.grid(alpha=0.3)
    paths.append(save_figure(fig, out_dir / f"{stem}_path.png"))
    return paths
