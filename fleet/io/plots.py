"""PNG plots of a run directory (``fleet plot DIR``, ``fleet run --plots``).

Reads ``landings.parquet`` and, where the run logged trials,
``log_trajectories.parquet`` and ``log_events.parquet``; writes PNG files to
``DIR/plots/``:

* ``trajectories.png``: horizontal offset against depth, one line per vehicle;
* ``landings.png``: landing points against the targets, with tolerance circles;
* ``error_histogram.png``: landing error per axis with the fitted normal;
* ``channel_timeline.png``: who used the acoustic channel when (fixes; lost
  replies marked once the shared channel records them).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

MAX_TRAJECTORY_TRIALS = 5


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot_run(run_dir: str | Path, tolerance_m: float | None = None) -> list[Path]:
    """Write every plot the run directory has data for; return their paths."""
    import json

    import pandas as pd

    run_dir = Path(run_dir)
    landings_path = run_dir / "landings.parquet"
    if not landings_path.exists():
        raise FileNotFoundError(f"{landings_path}: not a run directory (no landings.parquet)")
    out = run_dir / "plots"
    out.mkdir(exist_ok=True)
    name = ""
    if (run_dir / "summary.json").exists():
        summary = json.loads((run_dir / "summary.json").read_text())
        name = summary.get("scenario") or ""
        if tolerance_m is None:
            tolerance_m = summary.get("tolerance_m")
    landings = pd.read_parquet(landings_path)
    written = [
        landing_scatter(landings, tolerance_m or 5.0, out / "landings.png", name),
        error_histogram(landings, out / "error_histogram.png", name),
    ]
    traj_path = run_dir / "log_trajectories.parquet"
    if traj_path.exists():
        written.append(trajectories_plot(pd.read_parquet(traj_path), out / "trajectories.png", name))
    ev_path = run_dir / "log_events.parquet"
    if ev_path.exists():
        written.append(channel_timeline(pd.read_parquet(ev_path), out / "channel_timeline.png", name=name))
    return written


def _titled(text: str, name: str) -> str:
    """A figure title that names the scenario."""
    return f"{name}: {text}" if name else text


def trajectories_plot(traj, path: Path, name: str = "") -> Path:
    """Offset against depth: the vehicles of a trial in distinct colours, the trials in distinct line styles."""
    plt = _plt()
    trials = sorted(traj["trial"].unique())[:MAX_TRAJECTORY_TRIALS]
    fig, axes = plt.subplots(1, 2, figsize=(10, 6), sharey=True, constrained_layout=True)
    cmap = plt.get_cmap("tab10" if traj["vehicle"].nunique() <= 10 else "turbo")
    vehicles = sorted(traj["vehicle"].unique())
    colour = {v: cmap(k % 10 if len(vehicles) <= 10 else k / max(1, len(vehicles) - 1)) for k, v in enumerate(vehicles)}
    styles = ("-", "--", ":", "-.", (0, (5, 1)))
    for ti, trial in enumerate(trials):
        sub = traj[traj["trial"] == trial]
        for v, g in sub.groupby("vehicle"):
            label = (f"vehicle {v}" if ti == 0 else None) if len(vehicles) <= 10 else None
            for k, (ax, col) in enumerate(zip(axes, ("offset_x_m", "offset_y_m"), strict=True)):
                ax.plot(g[col], g["depth_m"], color=colour[v], ls=styles[ti % len(styles)], lw=0.8, alpha=0.8,
                        label=label if k == 0 else None)  # fmt: skip
    if len(trials) > 1:
        for ti, trial in enumerate(trials):
            axes[1].plot([], [], color="0.3", ls=styles[ti % len(styles)], label=f"trial {trial}")
    for ax, axis in zip(axes, ("east (x)", "north (y)"), strict=True):
        ax.set_xlabel(f"offset from target, {axis} (m)")
        ax.axvline(0.0, color="k", lw=0.5)
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("depth (m)")
    axes[0].invert_yaxis()
    axes[0].legend(fontsize=8)
    if len(trials) > 1:
        axes[1].legend(fontsize=8)
    fig.suptitle(_titled("trajectories, horizontal offset against depth (colour: vehicle; line style: trial)", name))
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def landing_scatter(landings, tolerance_m: float, path: Path, name: str = "") -> Path:
    """Left: landings against the targets (the array); right: every landing's error from its own target, where
    the tolerance circle is drawn to scale whatever the array's extent."""
    plt = _plt()
    fig, (ax, rel) = plt.subplots(1, 2, figsize=(13, 6.5), constrained_layout=True)
    landed = landings[landings["landed"]]
    ax.scatter(landed["x_m"], landed["y_m"], s=4, alpha=0.4, label=f"landings ({len(landed)})")
    targets = landings[["target_x_m", "target_y_m"]].drop_duplicates().to_numpy()
    ax.scatter(targets[:, 0], targets[:, 1], marker="+", s=120, color="k", label="targets")
    th = np.linspace(0, 2 * math.pi, 200)
    for i, (tx, ty) in enumerate(targets):
        ax.plot(tx + tolerance_m * np.cos(th), ty + tolerance_m * np.sin(th), "g-", lw=1,
                label=f"tolerance {tolerance_m:g} m" if i == 0 else None)  # fmt: skip
    if len(targets) > 1:
        d = np.hypot(*(targets[:, None, :] - targets[None, :, :]).transpose(2, 0, 1))
        spacing = np.min(d[d > 0])
        ax.set_title(f"Landing points against targets (target spacing {spacing:g} m)")
    else:
        ax.set_title("Landing points against the target")
    ax.set_title(_titled(ax.get_title(), name))
    inside = float((landed["error_m"] <= tolerance_m).mean()) if len(landed) else float("nan")
    ax.set_xlabel("east, x (m)")
    ax.set_ylabel("north, y (m)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right", fontsize=8)
    rel.scatter(landed["error_x_m"], landed["error_y_m"], s=4, alpha=0.4, color="tab:blue")
    rel.plot(tolerance_m * np.cos(th), tolerance_m * np.sin(th), "g-", lw=1.5, label=f"tolerance {tolerance_m:g} m")
    rel.scatter([0.0], [0.0], marker="+", s=120, color="k", label="target")
    reach = max(1.2 * tolerance_m, float(np.nanquantile(landed["error_m"], 0.99)) if len(landed) else 0.0)
    rel.set_xlim(-reach, reach)
    rel.set_ylim(-reach, reach)
    rel.set_aspect("equal")
    rel.set_xlabel("landing error east, from the vehicle's own target (m)")
    rel.set_ylabel("landing error north (m)")
    rel.set_title(f"Error from each vehicle's own target: {inside:.1%} within {tolerance_m:g} m")
    rel.grid(alpha=0.3)
    rel.legend(loc="lower right", fontsize=8)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def error_histogram(landings, path: Path, name: str = "") -> Path:
    plt = _plt()
    landed = landings[landings["landed"]]
    fig, axes = plt.subplots(1, 2, figsize=(10, 4), constrained_layout=True)
    for ax, col, axis in zip(axes, ("error_x_m", "error_y_m"), ("east (x)", "north (y)"), strict=True):
        e = landed[col].to_numpy()
        mu, sd = float(np.mean(e)), float(np.std(e, ddof=1))
        ax.hist(e, bins=60, density=True, alpha=0.6, label=f"{len(e)} landings")
        x = np.linspace(e.min(), e.max(), 300)
        ax.plot(x, np.exp(-0.5 * ((x - mu) / sd) ** 2) / (sd * math.sqrt(2 * math.pi)), "r-",
                label=f"normal fit: mean {mu:.2f} m, sigma {sd:.2f} m")  # fmt: skip
        ax.set_xlabel(f"landing error, {axis} (m)")
        ax.set_ylabel("probability density (1/m)")
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
    fig.suptitle(_titled("landing error per axis", name))
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def channel_timeline(events, path: Path, sound_speed_mps: float = 1500.0, zoom_s: float = 60.0,
                     name: str = "") -> Path:  # fmt: skip
    """Channel use per vehicle: each fix drawn as the round trip that ended in it.

    Top: the whole descent; bottom: the ``zoom_s`` seconds before the first
    landing (when the most vehicles share the channel), where single pings can
    be told apart. Lost or garbled replies are marked.
    """
    plt = _plt()
    trial = sorted(events["trial"].unique())[0]
    ev = events[events["trial"] == trial]
    vehicles = sorted(ev["vehicle"].unique())
    end = float(ev["time_s"].max())
    landings = ev.loc[ev["kind"] == "landing", "time_s"]
    zoom_end = float(landings.min()) if len(landings) else end
    fig, axes = plt.subplots(2, 1, figsize=(10, 2.5 + 0.5 * len(vehicles)), constrained_layout=True)
    styles = {"lost": ("x", "tab:red", "reply lost"), "garbled": ("x", "tab:purple", "replies garbled"),
              "landing": ("v", "k", "landing")}  # fmt: skip
    fixes = ev[ev["kind"] == "fix"]
    for ax, (lo, hi) in zip(axes, ((0.0, end), (max(0.0, zoom_end - zoom_s), zoom_end)), strict=True):
        for v in vehicles:
            f = fixes[(fixes["vehicle"] == v) & (fixes["time_s"] >= lo) & (fixes["time_s"] <= hi)]
            trip = 2.0 * f["slant_range_m"].to_numpy() / sound_speed_mps
            ax.broken_barh(list(zip(f["time_s"] - trip, trip, strict=True)), (v - 0.3, 0.6),
                           color="tab:blue", alpha=0.6, label="round trip ending in a fix" if v == vehicles[0] else None)  # fmt: skip
        for kind, (marker, color, label) in styles.items():
            sub = ev[(ev["kind"] == kind) & (ev["time_s"] >= lo) & (ev["time_s"] <= hi)]
            if len(sub):
                ax.scatter(sub["time_s"], sub["vehicle"], marker=marker, color=color, s=40, label=label, zorder=3)
        ax.set_xlim(lo, hi + 0.01 * (hi - lo))
        ax.set_yticks(vehicles)
        ax.set_ylabel("vehicle")
        ax.grid(alpha=0.3, axis="x")
    axes[0].set_title(_titled(f"acoustic channel, trial {trial}: who used it when (whole descent)", name))
    axes[1].set_title(f"the {zoom_s:g} s before the first landing")
    axes[1].set_xlabel("time since first drop (s)")
    axes[1].legend(fontsize=8, loc="upper left", ncol=4)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
