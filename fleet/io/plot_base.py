"""What the run directory's plots share: matplotlib (headless), the colours and limits, the seafloor and
obstacles to draw (:class:`Seabed`, :func:`load_seabed`), titles and saving.

Moved here from ``fleet.io.plots``, which re-exports the public names.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from fleet.physics.ocean.seafloor import Heightfield
    from fleet.scenario import Scenario

MAX_TRAJECTORY_TRIALS = 5
#: the copy of the scenario that ran a run directory may hold (the first found is used)
SCENARIO_FILES = ("scenario.json", "scenario.yaml")
SAND = "#e9d8a6"  # the ground in the side views
GROUND = "#7f5a24"  # the seafloor's profile
FLOOR_CMAP = "YlOrBr"  # seafloor depth in the plan view: deeper, darker
#: label the plan view's contour lines when they make at most this many separate lines (else the colour bar does)
MAX_LABELLED_CONTOURS = 40
#: a trajectory that ends this close above the seafloor under it (or below) ended on it (m)
LANDED_WITHIN_M = 5.0
#: the zoom on the seafloor fills the ground under each landing when it shows at most this many (else lines only)
MAX_FILLED_FLOORS = 12
#: a legend entry per vehicle up to this many vehicles; more get a colour bar of the vehicle's number
MAX_LEGEND_VEHICLES = 20


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def vehicle_colours(plt, keys) -> dict:
    """One colour per key, no two alike: tab10 up to 10, tab20 up to 20, else spread over turbo (blue to red,
    read with :func:`vehicle_colourbar`)."""
    keys = list(keys)
    if len(keys) <= 10:
        cmap = plt.get_cmap("tab10")
        return {k: cmap(i) for i, k in enumerate(keys)}
    if len(keys) <= MAX_LEGEND_VEHICLES:
        cmap = plt.get_cmap("tab20")
        return {k: cmap(i) for i, k in enumerate(keys)}
    cmap = plt.get_cmap("turbo")
    return {k: cmap(i / max(1, len(keys) - 1)) for i, k in enumerate(keys)}


def vehicle_colourbar(fig, axes, colours: dict, what: str = "vehicle"):
    """A colour bar of :func:`vehicle_colours` beside ``axes`` (a band per key, ticked with the keys' numbers):
    the legend of more vehicles than a legend holds."""
    import matplotlib as mpl

    keys = list(colours)
    cmap = mpl.colors.ListedColormap([colours[k] for k in keys])
    norm = mpl.colors.BoundaryNorm(np.arange(len(keys) + 1) - 0.5, len(keys))
    bar = fig.colorbar(mpl.cm.ScalarMappable(norm=norm, cmap=cmap), ax=axes, location="right", shrink=0.8,
                       aspect=40, pad=0.01)  # fmt: skip
    step = max(1, int(np.ceil(len(keys) / 16)))
    bar.set_ticks(
        np.arange(0, len(keys), step), labels=[str(keys[i]) for i in range(0, len(keys), step)]
    )
    bar.set_label(what)
    return bar


def figure_legend(fig, handles, labels, ncol: int, **kw):
    """A legend below the figure's panels (outside every data area), in at most ``ncol`` columns: fewer when
    that many would be wider than the figure (and cut off at its edges)."""
    kw = {"loc": "outside lower center", "fontsize": 8, "frameon": False} | kw
    ncol = max(1, min(ncol, len(labels)))
    renderer = fig.canvas.get_renderer()
    while True:
        legend = fig.legend(handles, labels, ncol=ncol, **kw)
        if ncol == 1 or legend.get_window_extent(renderer).width <= 0.98 * fig.bbox.width:
            return legend
        legend.remove()
        ncol -= 1


@dataclass(frozen=True)
class Obstacle:
    """An obstacle as it stands in the run: its footprint seen from above and its vertical extent."""

    footprint_m: np.ndarray  # (k, 2) convex hull of the mesh's vertices in x, y (local frame), anticlockwise
    base_depth_m: float  # depth of the mesh's lowest point
    top_depth_m: float  # depth of its highest point

    @property
    def centre_m(self) -> np.ndarray:
        return self.footprint_m.mean(axis=0)


@dataclass(frozen=True)
class Seabed:
    """The seafloor and obstacles of a scenario, as the engine builds them."""

    depth_m: float  # nominal water depth (the flat floor's)
    floor: Heightfield | None  # None: flat at depth_m
    obstacles: tuple[Obstacle, ...] = ()
    frame: object = None  # the site's LocalFrame (fleet/physics/ocean/geo.py): the plan view's latitudes, longitudes

    @classmethod
    def from_scenario(cls, scenario: Scenario) -> Seabed:
        """The same heightfield :func:`fleet.engine.params.build_params` gives the kernel, and the obstacles where
        :func:`fleet.engine.params.build_meshes` stands them (on the floor below their position)."""
        from scipy.spatial import ConvexHull

        from fleet.engine.params import build_meshes
        from fleet.physics.ocean.seafloor import build_heightfield

        floor = build_heightfield(scenario.ocean.seafloor, scenario.ocean.depth_m, scenario.site)
        obstacles = []
        if scenario.ocean.seafloor.obstacles:
            m = build_meshes(scenario, floor)
            for k, row in zip(m.obstacle, m.obstacles, strict=True):
                v = np.asarray(m.meshes[k].vertices, dtype=float) + row[4:7]  # the mesh where it stands, z up
                xy = v[:, :2]
                hull = xy[ConvexHull(xy).vertices]
                obstacles.append(Obstacle(hull, float(-v[:, 2].min()), float(-v[:, 2].max())))
        from fleet.physics.ocean.geo import frame_of

        return cls(float(scenario.ocean.depth_m), floor, tuple(obstacles), frame_of(scenario.site))

    @property
    def flat(self) -> bool:
        return self.floor is None

    def depth_at(self, x, y) -> np.ndarray:
        """Seafloor depth at points (m, positive down), as the kernel interpolates it."""
        x, y = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
        return np.full(x.shape, self.depth_m) if self.floor is None else self.floor.depth_at(x, y)


def run_scenario(run_dir: str | Path, scenario: Scenario | str | Path | None = None) -> Scenario | None:
    """The scenario of a run: ``scenario`` (the Scenario, or its file), else the copy the run directory holds
    (:data:`SCENARIO_FILES`); None when there is neither, or (with a warning) when the copy cannot be read."""
    from fleet.scenario import InputError, Scenario, load_scenario

    if scenario is None:
        found = [Path(run_dir) / n for n in SCENARIO_FILES if (Path(run_dir) / n).is_file()]
        if not found:
            return None
        try:
            return load_scenario(found[0])
        except (InputError, ValueError, OSError) as err:
            warnings.warn(f"{found[0]}: {err}; plotted without the seafloor", stacklevel=2)
            return None
    return scenario if isinstance(scenario, Scenario) else load_scenario(scenario)


def load_seabed(
    run_dir: str | Path, scenario: Scenario | str | Path | None = None
) -> Seabed | None:
    """The seabed of a run's scenario (:func:`run_scenario`); None without one."""
    scenario = run_scenario(run_dir, scenario)
    return None if scenario is None else Seabed.from_scenario(scenario)


#: each plot and the file of the run directory it is drawn from


def _titled(text: str, name: str) -> str:
    """A figure title that names the scenario."""
    return f"{name}: {text}" if name else text


def suptitle(fig, text: str, **kw):
    """The figure's title, wrapped onto more lines where one would be wider than the figure."""
    import textwrap

    renderer = fig.canvas.get_renderer()
    title = fig.suptitle(text, **kw)
    width = len(text)
    while title.get_window_extent(renderer).width > 0.98 * fig.bbox.width and width > 20:
        width = int(width * 0.85)
        title.set_text(textwrap.fill(text, width))
    return title


def save_figures(plt, figures, out: Path, prefix: str, key: str) -> dict[str, Path]:
    """Write each (name, figure or None) as ``out/<prefix><name>.png``; returns {``key`` + name: path}."""
    paths = {}
    for name, fig in figures:
        if fig is None:
            continue
        path = out / f"{prefix}{name}.png"
        fig.savefig(path, dpi=100)
        plt.close(fig)
        paths[f"{key}{name}"] = path
    return paths


def _save(fig, path: Path) -> Path:
    fig.savefig(path, dpi=110)
    _plt().close(fig)
    return path
