"""PNG plots of a run directory (``fleet plot DIR``, ``fleet run --plots``).

Reads ``landings.parquet`` and, where the run logged trials,
``log_trajectories.parquet`` and ``log_events.parquet``; writes PNG files to
``DIR/plots/``:

* ``trajectories.png``: horizontal offset against depth, one line per vehicle;
  with a rough floor or obstacles, a second row zooms on the last metres
  above the seafloor: the ground under each landing and the obstacles' heights;
* ``landings.png``: landing points against the targets, with tolerance circles,
  over the seafloor's depth contours and the obstacles' footprints;
* ``error_histogram.png``: landing error per axis with the fitted normal;
* ``channel_timeline.png``: who used the acoustic channel when (fixes; lost
  replies marked once the shared channel records them).

The seafloor and the obstacles come from the scenario that ran (``scenario=``,
or a copy saved in the run directory as one of :data:`SCENARIO_FILES`),
rebuilt with the engine's own constructions (:func:`fleet.physics.ocean.seafloor.build_heightfield`,
:func:`fleet.engine.params.build_meshes`), so the drawn floor is the simulated one.
Without the scenario the plots show no seafloor.

Where the code is: what the plots share (matplotlib, colours, :class:`Seabed`,
:func:`load_seabed`) in ``fleet.io.plot_base``; the trajectories plot in
``fleet.io.plot_trajectories``; the landing scatter and the error histogram in
``fleet.io.plot_landings``. This module keeps :func:`plot_run`,
:func:`plots_available` and the channel timeline, and re-exports the rest.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from fleet.io.plot_base import (  # noqa: F401
    FLOOR_CMAP,
    GROUND,
    LANDED_WITHIN_M,
    MAX_FILLED_FLOORS,
    MAX_LABELLED_CONTOURS,
    MAX_TRAJECTORY_TRIALS,
    SAND,
    SCENARIO_FILES,
    Obstacle,
    Seabed,
    _plt,
    _save,
    _titled,
    figure_legend,
    load_seabed,
    run_scenario,
    suptitle,
    vehicle_colourbar,
    vehicle_colours,
)
from fleet.io.plot_landings import (  # noqa: F401
    RELATIVE_BELOW,
    UNITS,
    error_histogram,
    histogram_figure,
    landing_figure,
    landing_scatter,
)
from fleet.io.plot_trajectories import trajectories_figure, trajectories_plot  # noqa: F401

if TYPE_CHECKING:
    from fleet.scenario import Scenario

PLOT_SOURCES = {
    "landings.png": "landings.parquet",
    "error_histogram.png": "landings.parquet",
    "trajectories.png": "log_trajectories.parquet",
    "channel_timeline.png": "log_events.parquet",
}


def plots_available(run_dir: str | Path) -> list[tuple[str, bool, str]]:
    """(plot, whether the run directory has its data, why not) for each plot :func:`plot_run` can draw.

    FileNotFoundError when the directory is not a run's (no ``landings.parquet``).
    """
    run_dir = Path(run_dir)
    if not (run_dir / "landings.parquet").exists():
        raise FileNotFoundError(
            f"{run_dir / 'landings.parquet'}: not a run directory (no landings.parquet)"
        )
    out = []
    for name, source in PLOT_SOURCES.items():
        ok = (run_dir / source).exists()
        why = "" if ok else (f"the run kept no step-by-step log ({source}): rerun it with --plots, or "
                             "--log-trials 0,1,2")  # fmt: skip
        out.append((name, ok, why))
    return out


def plot_run(run_dir: str | Path, tolerance_m: float | None = None,
             scenario: Scenario | str | Path | None = None) -> list[Path]:  # fmt: skip
    """Write every plot the run directory has data for; return their paths.

    ``scenario``: the scenario that ran (or its file), for the seafloor and
    obstacles; default: the copy in the run directory, if any (:func:`load_seabed`).
    """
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
    ran = run_scenario(run_dir, scenario)
    seabed = None if ran is None else Seabed.from_scenario(ran)
    one_way = ran is not None and ran.navigation.timing == "one_way"
    landings = pd.read_parquet(landings_path)
    written = [
        landing_scatter(landings, tolerance_m or 5.0, out / "landings.png", name, seabed),
        error_histogram(landings, out / "error_histogram.png", name),
    ]
    traj_path = run_dir / "log_trajectories.parquet"
    if traj_path.exists():
        written.append(
            trajectories_plot(pd.read_parquet(traj_path), out / "trajectories.png", name, seabed)
        )
    ev_path = run_dir / "log_events.parquet"
    if ev_path.exists():
        written.append(
            channel_timeline(pd.read_parquet(ev_path), out / "channel_timeline.png", name=name, one_way=one_way)
        )
    return written


def channel_timeline(events, path: Path, sound_speed_mps: float = 1500.0, zoom_s: float = 60.0,
                     name: str = "", one_way: bool = False) -> Path:  # fmt: skip
    """Write :func:`channel_figure` to ``path``."""
    fig = channel_figure(events, sound_speed_mps, zoom_s, name, one_way)
    fig.savefig(path, dpi=110)
    _plt().close(fig)
    return path


def channel_figure(events, sound_speed_mps: float = 1500.0, zoom_s: float = 60.0, name: str = "",
                   one_way: bool = False):  # fmt: skip
    """Channel use per vehicle: each fix drawn as the round trip that ended in it (two-way timing), or with
    ``one_way`` as the vehicle's one-way transmission that ended in it (its slot: one-way travel time).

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
    windows = [(0.0, end)]
    if end > 3.0 * zoom_s:  # the zoom shows what the whole descent's panel cannot
        windows.append((zoom_end - zoom_s, zoom_end))
    fig, axes = plt.subplots(len(windows), 1, figsize=(10, 1.6 + (0.25 + 0.35 * len(vehicles)) * len(windows)),
                             constrained_layout=True, squeeze=False)  # fmt: skip
    axes = axes[:, 0]
    styles = {"lost": ("x", "tab:red", "reply lost"), "garbled": ("x", "tab:purple", "replies garbled"),
              "landing": ("v", "k", "landing")}  # fmt: skip
    fixes = ev[ev["kind"] == "fix"]
    legs, what = (1.0, "one-way transmission ending in a fix") if one_way else (2.0, "round trip ending in a fix")
    for ax, (lo, hi) in zip(axes, windows, strict=True):
        for v in vehicles:
            f = fixes[(fixes["vehicle"] == v) & (fixes["time_s"] >= lo) & (fixes["time_s"] <= hi)]
            trip = legs * f["slant_range_m"].to_numpy() / sound_speed_mps
            ax.broken_barh(list(zip(f["time_s"] - trip, trip, strict=True)), (v - 0.3, 0.6),
                           color="tab:blue", alpha=0.6, label=what if v == vehicles[0] else None)  # fmt: skip
        for kind, (marker, color, label) in styles.items():
            sub = ev[(ev["kind"] == kind) & (ev["time_s"] >= lo) & (ev["time_s"] <= hi)]
            if len(sub):
                ax.scatter(
                    sub["time_s"],
                    sub["vehicle"],
                    marker=marker,
                    color=color,
                    s=40,
                    label=label,
                    zorder=3,
                )
        ax.set_xlim(lo - 0.01 * (hi - lo), hi + 0.03 * (hi - lo))  # a landing's marker at the end drawn whole
        ax.set_yticks(vehicles)
        ax.set_ylabel("vehicle")
        ax.grid(alpha=0.3, axis="x")
    suptitle(fig, _titled(f"acoustic channel, trial {trial}: who used it when", name))
    axes[0].set_title("the whole descent", fontsize=9)
    if len(axes) > 1:
        axes[1].set_title(f"the {zoom_s:g} s before the first landing", fontsize=9)
    axes[-1].set_xlabel("time since first drop (s)")
    handles, labels = [], []
    for ax in axes:  # one legend, below the panels: it covers no vehicle's row nor the title
        for h, lab in zip(*ax.get_legend_handles_labels(), strict=True):
            if lab not in labels:
                handles.append(h)
                labels.append(lab)
    figure_legend(fig, handles, labels, ncol=4)
    return fig
