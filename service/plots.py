"""Trajectory plots for people: q, qd, tau against their limits over time."""

from __future__ import annotations

from pathlib import Path


def plot_trajectory(response: dict, limits: dict, out: Path) -> Path:
    """Write a PNG of a SUCCESS response's trajectory; `limits` holds (dof,) lists
    `lower`, `upper`, `velocity`, `effort` and `joint_names`."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    traj = response["trajectory"]
    t = np.asarray(traj["t"])
    rows = [("q", "position [rad]", limits["lower"], limits["upper"]),
            ("qd", "velocity [rad/s]", [-v for v in limits["velocity"]], limits["velocity"]),
            ("tau", "torque [N m]", [-e for e in limits["effort"]], limits["effort"])]
    fig, axes = plt.subplots(len(rows), 1, figsize=(10, 9), sharex=True)
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for ax, (key, label, lo, hi) in zip(axes, rows):
        values = np.asarray(traj[key])
        for j in range(values.shape[1]):
            c = colors[j % len(colors)]
            ax.plot(t, values[:, j], color=c, label=limits["joint_names"][j])
            ax.axhline(lo[j], color=c, linestyle=":", linewidth=0.8)
            ax.axhline(hi[j], color=c, linestyle=":", linewidth=0.8)
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
    axes[0].legend(loc="upper right", fontsize="small", ncol=4)
    axes[0].set_title(f"{response.get('id') or 'trajectory'}: dotted lines are the limits")
    axes[-1].set_xlabel("time [s]")
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=100)
    plt.close(fig)
    return out
