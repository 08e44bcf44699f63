"""Figures drawn from a results file alone (no re-simulation)."""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

PLANAR_ERROR_LABELS = ["$e_{1x}$ (m)", "$e_{1y}$ (m)", "$e_2$ (rad)", "$e_3$ (rad)"]


def save_figure(fig, path):
    """Saves and closes a figure; returns its path."""
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def mark_events(ax, meta):
    """Dotted red lines at the run's events (divergence, lift-off)."""
    for event in meta.get("events", []):
        ax.axvline(event["time"], color="r", ls=":", lw=1)


def plot_planar(arrays, meta, out_dir, stem):
    """The figures of seed 001 for one planar run; returns their paths.

    Main-task error components, sub-task errors, joint torques, the Lyapunov
    function, (adaptive runs) the 18 estimates against the true values, and the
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

    fig, ax = plt.subplots(figsize=(6, 3.2))
    for j in range(arrays["tau"].shape[1]):
        ax.plot(t, arrays["tau"][:, j], label=f"$\\tau_{j + 1}$")
    ax.set(xlabel="t (s)", ylabel="torque (N m)", title=f"{stem}: joint torques")
    ax.legend(ncol=4), ax.grid(alpha=0.3)
    paths.append(save_figure(fig, out_dir / f"{stem}_torques.png"))

    if "lyapunov" in arrays:  # a controller given from a script may have no V
        fig, ax = plt.subplots(figsize=(6, 3.2))
        ax.semilogy(t, np.maximum(arrays["lyapunov"][:, 0], 1e-300))
        ax.set(xlabel="t (s)", ylabel="V", title=f"{stem}: Lyapunov function")
        ax.grid(alpha=0.3, which="both")
        paths.append(save_figure(fig, out_dir / f"{stem}_lyapunov.png"))

    if "a_hat" in arrays:
        a_hat, a_true = arrays["a_hat"], arrays["a_true"]
        names = meta["info"]["parameter_names"]
        fig, axes = plt.subplots(3, 6, figsize=(13, 6), sharex=True)
        for j, ax in enumerate(axes.flat):
            ax.plot(t, a_hat[:, j])
            ax.axhline(a_true[j], color="k", ls="--", lw=0.8)
            ax.set_title(names[j], fontsize=9)
            ax.tick_params(labelsize=7)
        fig.suptitle(f"{stem}: parameter estimates (dashed: true value)")
        paths.append(save_figure(fig, out_dir / f"{stem}_estimates.png"))

    paths.append(_plot_planar_arm(arrays, out_dir, stem))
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
