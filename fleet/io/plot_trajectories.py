"""The trajectories plot (``trajectories.png``): horizontal offset against depth, one line per vehicle,
and, with a rough floor or obstacles, a second row zoomed on the last metres above the seafloor.

Moved here from ``fleet.io.plots``, which re-exports the public names.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from fleet.io.plot_base import (
    GROUND,
    LANDED_WITHIN_M,
    MAX_FILLED_FLOORS,
    MAX_LEGEND_VEHICLES,
    MAX_TRAJECTORY_TRIALS,
    SAND,
    Seabed,
    _plt,
    _save,
    _titled,
    figure_legend,
    suptitle,
    vehicle_colourbar,
    vehicle_colours,
)


def trajectories_plot(traj, path: Path, name: str = "", seabed: Seabed | None = None) -> Path:
    """Write :func:`trajectories_figure` to ``path``."""
    return _save(trajectories_figure(traj, name, seabed), path)


def trajectories_figure(traj, name: str = "", seabed: Seabed | None = None):
    """Offset against depth, in colours that tell the vehicles apart.

    One vehicle per trial: the east and north panels hold every logged trial
    (up to :data:`MAX_TRAJECTORY_TRIALS`), a colour per trial. Several: a
    column of panels per trial (east above north), a colour per vehicle, the
    same in every column. With ``seabed`` the seafloor is drawn; when it is
    rough or has obstacles, more panels zoom on the last metres above it (a
    side view, the axis perpendicular to the panel projected away): under each
    landing the floor in the vertical plane through the touchdown point, and
    each obstacle's vertical extent beside the target nearest to it.
    """
    plt = _plt()
    trials = sorted(traj["trial"].unique())[:MAX_TRAJECTORY_TRIALS]
    shown = traj[traj["trial"].isin(trials)]
    ends = shown.groupby(["trial", "vehicle"], sort=True).tail(1)  # the touchdown (or the last snapshot)
    near = _near_floor(shown, ends, seabed) if seabed is not None else None
    vehicles = sorted(shown["vehicle"].unique())
    single = len(vehicles) == 1
    if single:  # one column pair (east, north); colour: trial
        colour = vehicle_colours(plt, trials)
        key, legend = "trial", (lambda k: f"trial {k}")
        fig, grid = plt.subplots(2 if near else 1, 2, figsize=(10, 9.5 if near else 6), sharex="col", sharey="row",
                                 constrained_layout=True, squeeze=False,
                                 height_ratios=(2.0, 1.0) if near else None)  # fmt: skip
        columns = [(trials, grid[0], grid[1] if near else None)]
        main = list(grid[0])
    else:  # a column per trial, east above north; colour: vehicle
        colour = vehicle_colours(plt, vehicles)
        key, legend = "vehicle", (lambda k: f"vehicle {k}")
        rows = 4 if near else 2
        fig, grid = plt.subplots(rows, len(trials), figsize=(max(7.0, 1.2 + 2.7 * len(trials)), 7.0 + 4.6 * bool(near)),
                                 squeeze=False, constrained_layout=True,
                                 height_ratios=(2.0, 2.0, 1.0, 1.0) if near else None)  # fmt: skip
        # east panels share x, north panels too; the descent's share depth, the zoom's too
        for r in range(rows):
            for j in range(len(trials)):
                ax = grid[r, j]
                if (r, j) != (r % 2, 0):
                    ax.sharex(grid[r % 2, 0])
                if (r, j) != (r // 2 * 2, 0):
                    ax.sharey(grid[r // 2 * 2, 0])
        columns = [([t], grid[:2, j], grid[2:, j] if near else None) for j, t in enumerate(trials)]
        main = list(grid[:2].ravel())
        for j, t in enumerate(trials):
            grid[0, j].set_title(f"trial {t}", fontsize=10)
    for col_trials, axes, _ in columns:
        sub = shown[shown["trial"].isin(col_trials)]
        for k, g in sub.groupby(key):
            for ax, col in zip(axes, ("offset_x_m", "offset_y_m"), strict=True):
                for _, line in g.groupby("trial" if key == "vehicle" else "vehicle"):
                    ax.plot(line[col], line["depth_m"], color=colour[k], lw=0.9, alpha=0.85)
    for ax in (*main, *[a for _, _, z in columns if z is not None for a in z]):
        ax.axvline(0.0, color="k", lw=0.5)
        ax.grid(alpha=0.3)
    for _, axes, zoom in columns:
        for ax, axis in zip(zoom if zoom is not None else axes, ("east", "north"), strict=True):
            ax.set_xlabel(f"offset {axis} of the target (m)", fontsize=9)
        if not single:
            axes[0].set_xlabel("offset east of the target (m)", fontsize=9)
    if seabed is not None:
        _floor_band(main, shown, ends, seabed, near)
    for ax in main[:1] if single else [grid[0, 0], grid[1, 0]]:
        ax.set_ylabel("depth (m)")
    main[0].invert_yaxis()
    if near is not None:
        for j, (col_trials, _, zoom) in enumerate(columns):
            mask = ends["trial"].isin(col_trials).to_numpy()
            part = replace(near, floors=[f for f, m in zip(near.floors, mask, strict=True) if m])
            _draw_near_floor(zoom, ends[mask], lambda e: colour[e[key]], part, titled=j == 0)
    many = len(colour) > MAX_LEGEND_VEHICLES
    entries = (
        {} if many else {legend(k): plt.Line2D([], [], color=c, lw=1.5) for k, c in colour.items()}
    )
    for ax in (*main, *[a for _, _, z in columns if z is not None for a in z]):  # the ground's entries, once
        for h, lab in zip(*ax.get_legend_handles_labels(), strict=True):
            entries.setdefault(lab, h)
    if entries:
        figure_legend(fig, list(entries.values()), list(entries), ncol=6)
    if many:  # the colour bar tells the vehicles (or trials) apart where a legend would be too long
        vehicle_colourbar(fig, grid, colour, key)
    what = "colour: trial" if single else ("colour: vehicle" if not many else
                                           f"colour: vehicle 0 to {vehicles[-1]}, blue to red")  # fmt: skip
    suptitle(fig, _titled(f"trajectories, horizontal offset against depth ({what})", name))
    return fig


@dataclass
class _Near:
    """The zoom on the seafloor of :func:`trajectories_figure`: its depth window and what it draws."""

    top_m: float
    bottom_m: float
    half_width_m: tuple[float, float]  # of the floor drawn under each landing, per panel (x, y)
    floors: list[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]]  # per end: (s_x, depth_x, s_y, depth_y)
    #: per obstacle: (x range or None, y range or None: its offsets from the nearest target where in view, top,
    #: base, the floor under it as a floor under a landing)
    boxes: list[tuple[tuple[float, float] | None, tuple[float, float] | None, float, float, tuple]]


def _near_floor(shown, ends, seabed: Seabed) -> _Near | None:
    """What the zoom on the seafloor shows, or None when there is nothing to zoom on (a flat, empty floor)."""
    span = max(float(np.ptp(shown[c])) if len(shown) else 0.0 for c in ("offset_x_m", "offset_y_m"))
    # the floor under each landing: wide enough to show its slope, narrow enough that a few do not overlap
    half = (max(2.0, min(0.05 * span, 0.6 * span / max(len(ends), 1))),) * 2
    lo = [
        float(shown[c].min()) - h for c, h in zip(("offset_x_m", "offset_y_m"), half, strict=True)
    ]
    hi = [
        float(shown[c].max()) + h for c, h in zip(("offset_x_m", "offset_y_m"), half, strict=True)
    ]
    target = np.column_stack([ends["x_m"] - ends["offset_x_m"], ends["y_m"] - ends["offset_y_m"]])
    floors = []
    for x, y, ox, oy, d in ends[["x_m", "y_m", "offset_x_m", "offset_y_m", "depth_m"]].to_numpy():
        if d < float(seabed.depth_at(x, y)) - LANDED_WITHIN_M:  # still in the water at the end (not landed)
            floors.append(None)
            continue
        sx = np.linspace(ox - half[0], ox + half[0], 41)
        sy = np.linspace(oy - half[1], oy + half[1], 41)
        floors.append((sx, seabed.depth_at(x - ox + sx, y), sy, seabed.depth_at(x, y - oy + sy)))
    boxes = []
    for ob in seabed.obstacles:
        if not len(target):
            break
        tx, ty = target[np.argmin(np.hypot(*(target - ob.centre_m).T))]
        xr = (float(ob.footprint_m[:, 0].min() - tx), float(ob.footprint_m[:, 0].max() - tx))
        yr = (float(ob.footprint_m[:, 1].min() - ty), float(ob.footprint_m[:, 1].max() - ty))
        cx, cy = ob.centre_m
        sx = np.linspace(xr[0] - 0.5 * half[0], xr[1] + 0.5 * half[0], 41)
        sy = np.linspace(yr[0] - 0.5 * half[1], yr[1] + 0.5 * half[1], 41)
        under = (sx, seabed.depth_at(tx + sx, cy), sy, seabed.depth_at(cx, ty + sy))
        xr = xr if xr[1] >= lo[0] and xr[0] <= hi[0] else None
        yr = yr if yr[1] >= lo[1] and yr[0] <= hi[1] else None
        if xr is not None or yr is not None:
            boxes.append((xr, yr, ob.top_depth_m, ob.base_depth_m, under))
    on_floor = [f for f in floors if f is not None]
    if seabed.flat and not boxes or not on_floor:
        return None
    depths = np.concatenate([np.concatenate([f[1], f[3]]) for f in on_floor]
                            + [ends["depth_m"].to_numpy()[[f is not None for f in floors]]]
                            + [np.asarray([b[2] for b in boxes] + [b[3] for b in boxes])])  # fmt: skip
    top, bottom = float(depths.min()), float(depths.max())
    pad = max(0.15 * (bottom - top), 1.0)
    return _Near(top - pad, bottom + pad, half, floors, boxes)


def _floor_band(axes, shown, ends, seabed: Seabed, near: _Near | None) -> None:
    """The full descent's panels: the ground below the shallowest seafloor the landings met."""
    on_floor = [f for f in near.floors if f is not None] if near is not None else []
    if on_floor:
        shallow = min(float(min(f[1].min(), f[3].min())) for f in on_floor)
        deep = max(float(max(f[1].max(), f[3].max())) for f in on_floor)
    else:
        shallow = deep = seabed.depth_m
    bottom = max(deep, float(shown["depth_m"].max())) + 0.03 * max(
        float(np.ptp(shown["depth_m"])), 1.0
    )
    if seabed.flat:
        text = f"seafloor, flat at {seabed.depth_m:g} m"
    elif on_floor:
        text = f"seafloor: {shallow:.0f} to {deep:.0f} m under the landings"
    else:
        text = f"seafloor, about {seabed.depth_m:g} m (no landing shown)"
    for k, ax in enumerate(axes):
        ax.axhspan(shallow, bottom, color=SAND, zorder=0, label=text if k == 0 else None)
        ax.axhline(shallow, color=GROUND, lw=1.0, zorder=0.5)
    axes[0].set_ylim(min(0.0, float(shown["depth_m"].min())), bottom)  # inverted by the caller


def _draw_near_floor(row, ends, colour, near: _Near, titled: bool = True) -> None:
    """The zoom's panels: the floor under each landing, the touchdowns, the obstacles' vertical extent."""
    from matplotlib.patches import Rectangle

    for k, ax in enumerate(row):
        first = True
        for f, (_, e) in zip(near.floors, ends.iterrows(), strict=True):
            if f is None:
                continue
            s, d = f[2 * k], f[2 * k + 1]
            if len(near.floors) <= MAX_FILLED_FLOORS:
                ax.fill_between(s, d, near.bottom_m, color=SAND, lw=0, zorder=0)
            ax.plot(s, d, color=GROUND, lw=1.5, zorder=1,
                    label=f"seafloor under each landing (\u00b1{near.half_width_m[k]:.0f} m)" if first and k == 0 else
                    None)  # fmt: skip
            first = False
            ax.plot(
                e["offset_x_m" if k == 0 else "offset_y_m"],
                e["depth_m"],
                "o",
                ms=3,
                color=colour(e),
                zorder=3,
            )
        labelled = False
        for xr, yr, top, base, under in near.boxes:
            r = xr if k == 0 else yr
            if r is None:
                continue
            ax.fill_between(
                under[2 * k], under[2 * k + 1], near.bottom_m, color=SAND, lw=0, zorder=0
            )
            ax.plot(under[2 * k], under[2 * k + 1], color=GROUND, lw=1.5, zorder=1)
            ax.add_patch(Rectangle((r[0], top), r[1] - r[0], base - top, facecolor="0.55", edgecolor="k", hatch="//",
                                   lw=1.0, zorder=2, label=None if labelled else
                                   "obstacles (offset from the nearest target)"))  # fmt: skip
            labelled = True
        if titled:
            # short lines: a narrow panel's title stays inside the figure
            ax.set_title("near the seafloor, from the " + ("south:\nthe floor east-west" if k == 0 else
                         "east:\nthe floor north-south") + " through\neach landing", fontsize=8)  # fmt: skip
    row[0].set_ylim(near.bottom_m, near.top_m)
    row[0].set_ylabel("depth (m)")
