"""The landing plots: ``landings.png`` (landing points against the targets, tolerance circles, the
seafloor's depth contours and the obstacles' footprints) and ``error_histogram.png`` (landing
error per axis with the fitted normal).

Moved here from ``fleet.io.plots``, which re-exports the public names.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from fleet.io.plot_base import (
    FLOOR_CMAP,
    GROUND,
    MAX_LABELLED_CONTOURS,
    MAX_LEGEND_VEHICLES,
    Seabed,
    _plt,
    _save,
    _titled,
    figure_legend,
    suptitle,
    vehicle_colourbar,
    vehicle_colours,
)


def landing_scatter(
    landings, tolerance_m: float, path: Path, name: str = "", seabed: Seabed | None = None
) -> Path:
    """Write :func:`landing_figure` to ``path``."""
    return _save(landing_figure(landings, tolerance_m, name, seabed), path)


def landing_figure(landings, tolerance_m: float, name: str = "", seabed: Seabed | None = None):
    """Left: landings against the targets (the array), over the seafloor's depth contours and the obstacles'
    footprints when ``seabed`` is given; right: every landing's error from its own target, where the tolerance
    circle is drawn to scale whatever the array's extent."""
    from matplotlib.ticker import MaxNLocator

    plt = _plt()
    landed = landings[landings["landed"]]
    targets = landings[["target_x_m", "target_y_m"]].drop_duplicates().to_numpy()
    lo, hi = _plan_view(landed, targets, tolerance_m)
    # panel sizes (inches) that fit the plan view's aspect: a row of targets gets a wide, low panel
    aspect = float((hi - lo)[1] / (hi - lo)[0])
    plan_w = min(9.0, 5.2 / aspect) if aspect < 1 else max(3.5, 5.2 / aspect)
    plan_h = min(7.0, plan_w * aspect)
    side = min(5.2, max(3.6, plan_h))
    fig, (ax, rel) = plt.subplots(1, 2, figsize=(plan_w + side + 3.2, max(plan_h, side) + 2.1),
                                  width_ratios=(plan_w + 1.2, side + 0.4), layout="constrained")  # fmt: skip
    fig.get_layout_engine().set(h_pad=0.1)  # room between the figure's title and the panels'
    suptitle(fig, _titled("where the vehicles landed", name))
    if seabed is not None:
        _floor_contours(fig, ax, seabed, lo, hi)
        _obstacle_footprints(ax, seabed, lo, hi)
    ax.scatter(
        targets[:, 0],
        targets[:, 1],
        marker="+",
        s=120,
        color="k",
        lw=1.0,
        zorder=3,
        label="targets",
    )
    trials = landings["trial"].nunique() if "trial" in landings else 1
    vehicles = sorted(landings["vehicle"].unique()) if "vehicle" in landings else []
    colour = vehicle_colours(plt, vehicles) if len(vehicles) > 1 else {}
    many = len(colour) > MAX_LEGEND_VEHICLES
    # a colour per vehicle (the same in both panels), every trial's landings pooled
    point = np.array([colour[v] for v in landed["vehicle"]]) if colour else "tab:blue"
    pooled = f"landings ({len(landed)}, {trials} trials pooled)"  # the legend's title when colours are vehicles
    ax.scatter(
        landed["x_m"],
        landed["y_m"],
        s=9,
        alpha=0.75,
        c=point,
        zorder=5,
        label=None if colour else pooled,
    )
    if colour and not many:
        for v, c in colour.items():
            ax.scatter([], [], s=12, color=c, label=f"vehicle {v}")
    th = np.linspace(0, 2 * math.pi, 200)
    for i, (tx, ty) in enumerate(targets):
        ax.plot(tx + tolerance_m * np.cos(th), ty + tolerance_m * np.sin(th), "g-", lw=1, zorder=4,
                label=f"tolerance {tolerance_m:g} m" if i == 0 else None)  # fmt: skip
    if len(targets) > 1:
        d = np.hypot(*(targets[:, None, :] - targets[None, :, :]).transpose(2, 0, 1))
        spacing = np.min(d[d > 0])
        ax.set_title(f"Landing points against targets (target spacing {spacing:g} m)")
    else:
        ax.set_title("Landing points against the target")
    inside = float((landed["error_m"] <= tolerance_m).mean()) if len(landed) else float("nan")
    ax.set_xlabel("east, x (m)")
    ax.set_ylabel("north, y (m)")
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_aspect("equal", adjustable="box")
    ax.grid(alpha=0.3)
    if seabed is not None and seabed.frame is not None:
        from fleet.io.gis import geographic_axes

        # two-line labels (metres over degrees): as many as the panel's height holds apart, about 0.45 in each
        ax.yaxis.set_major_locator(
            MaxNLocator(nbins=max(2, int(plan_h / 0.45)), steps=[1, 2, 2.5, 5, 10])
        )
        geographic_axes(ax, seabed.frame)
    handles, labels = ax.get_legend_handles_labels()
    order = sorted(range(len(labels)), key=lambda i: labels[i].startswith(("obstacles", "vehicle ")))  # those last
    # below the panels, outside every data area (it also names the right panel's circle and cross)
    figure_legend(fig, [handles[i] for i in order], [labels[i] for i in order], ncol=len(labels),
                  title=pooled if colour else None, title_fontsize=8)  # fmt: skip
    rel.plot(tolerance_m * np.cos(th), tolerance_m * np.sin(th), "g-", lw=1.5)
    rel.scatter([0.0], [0.0], marker="+", s=120, color="k", lw=1.0, zorder=3)
    rel.scatter(landed["error_x_m"], landed["error_y_m"], s=8, alpha=0.6, c=point, zorder=5)
    # every landing inside the frame, the farthest included
    far = (
        float(np.nanmax(np.abs(landed[["error_x_m", "error_y_m"]].to_numpy())))
        if len(landed)
        else 0.0
    )
    reach = max(1.2 * tolerance_m, 1.08 * far)
    rel.set_xlim(-reach, reach)
    rel.set_ylim(-reach, reach)
    rel.set_aspect("equal")
    for axis in (rel.xaxis, rel.yaxis):  # few round ticks: the labels of a narrow square panel do not overlap
        axis.set_major_locator(MaxNLocator(nbins=5, steps=[1, 2, 5, 10]))
    rel.set_xlabel("landing error east, from the vehicle's own target (m)")
    rel.set_ylabel("landing error north (m)")
    rel.set_title(f"Error from each vehicle's own target:\n{inside:.1%} within {tolerance_m:g} m")
    rel.grid(alpha=0.3)
    if many:
        vehicle_colourbar(fig, rel, colour)
    return fig


def _plan_view(landed, targets, tolerance_m: float) -> tuple[np.ndarray, np.ndarray]:
    """The plan view's extent: the landings and the tolerance circles, with a margin (room for the legend)."""
    pts = [targets - tolerance_m, targets + tolerance_m]
    if len(landed):
        pts.append(landed[["x_m", "y_m"]].to_numpy(dtype=float))
    pts = np.concatenate(pts)
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    pad = 0.06 * max(float(np.max(hi - lo)), 1.0)
    return lo - pad, hi + pad


def _floor_contours(fig, ax, seabed: Seabed, lo, hi, cells: int = 240):
    """Depth contours of the seafloor over the view (filled, with lines; labelled in metres when they are few,
    the colour bar always); None on a floor flat in the view."""
    from matplotlib.ticker import MaxNLocator

    if seabed.flat:
        return None
    step = float(np.max(hi - lo)) / cells
    gx, gy = np.meshgrid(np.arange(lo[0], hi[0] + step, step), np.arange(lo[1], hi[1] + step, step))
    depth = seabed.depth_at(gx, gy)
    if float(np.ptp(depth)) < 0.01:
        return None
    levels = MaxNLocator(nbins=10, steps=[1, 2, 2.5, 5, 10]).tick_values(
        float(depth.min()), float(depth.max())
    )
    filled = ax.contourf(gx, gy, depth, levels=levels, cmap=FLOOR_CMAP, alpha=0.6, zorder=0)
    lines = ax.contour(
        gx, gy, depth, levels=levels, colors=GROUND, linewidths=0.5, alpha=0.7, zorder=1
    )
    pieces = sum(int(np.sum(p.codes == 1)) if p.codes is not None else 1 for p in lines.get_paths())
    if pieces <= MAX_LABELLED_CONTOURS:
        ax.clabel(lines, fmt=lambda v: f"{v:g} m", fontsize=7, inline=True)
    # beside the axes as drawn (their box follows the equal aspect), so the bar is as tall as the map
    bar = fig.colorbar(filled, cax=ax.inset_axes((1.02, 0.0, 0.025, 1.0)))
    bar.set_label("seafloor depth (m)")
    bar.ax.invert_yaxis()  # deeper further down
    return filled


def _obstacle_footprints(ax, seabed: Seabed, lo, hi) -> list:
    """The obstacles' footprints in the view (outlines, with a marker where an outline is too small to see)."""
    from matplotlib.patches import Polygon

    size = float(np.max(hi - lo))
    drawn = []
    for ob in seabed.obstacles:
        f = ob.footprint_m
        if (f.max(axis=0) < lo).any() or (f.min(axis=0) > hi).any():
            continue
        first = not drawn
        label = f"obstacles ({len(seabed.obstacles)}): footprint" if first else None
        drawn.append(ax.add_patch(Polygon(f, closed=True, facecolor="0.35", edgecolor="k", lw=1.2, alpha=0.9,
                                          zorder=2, label=label)))  # fmt: skip
        if float(np.max(np.ptp(f, axis=0))) < 0.01 * size:
            c = ob.centre_m
            ax.plot(c[0], c[1], "s", ms=8, mfc="none", mec="k", mew=1.2, zorder=2)
    if drawn and len(drawn) < len(seabed.obstacles):
        drawn[0].set_label(
            f"obstacles ({len(drawn)} of {len(seabed.obstacles)} in view): footprint"
        )
    return drawn


#: below this ratio of the errors' range to their mean, the histogram shows them relative to the mean
RELATIVE_BELOW = 0.01
#: (unit, metres per unit): the histogram's unit, the largest whose range is at least 1 of it
UNITS = (("m", 1.0), ("cm", 1e-2), ("mm", 1e-3), ("um", 1e-6), ("nm", 1e-9))


def _unit(size_m: float) -> tuple[str, float]:
    for unit, scale in UNITS:
        if size_m >= scale:
            return unit, scale
    return UNITS[-1]


def error_histogram(landings, path: Path, name: str = "") -> Path:
    """Write :func:`histogram_figure` to ``path``."""
    return _save(histogram_figure(landings, name), path)


def histogram_figure(landings, name: str = ""):
    """Landing error per axis: counts per bin with the fitted normal (its mean and sigma in the legend).

    The ticks stay readable whatever the scale: in the unit that fits the
    errors' range (m, cm, mm, ...), and, when the range is tiny beside the
    mean (a steady offset with next to no scatter), relative to the mean,
    which the axis label states; errors that are all equal are one bar,
    labelled so.
    """
    from matplotlib.ticker import MaxNLocator

    plt = _plt()
    landed = landings[landings["landed"]]
    fig, axes = plt.subplots(1, 2, figsize=(10, 4), constrained_layout=True)
    for ax, col, axis in zip(
        axes, ("error_x_m", "error_y_m"), ("east (x)", "north (y)"), strict=True
    ):
        e = landed[col].to_numpy(dtype=float)
        ax.grid(alpha=0.3)
        if not len(e):
            ax.text(0.5, 0.5, "no landing", ha="center", va="center", transform=ax.transAxes)
            continue
        mu = float(np.mean(e))
        sd = float(np.std(e, ddof=1)) if len(e) > 1 else 0.0
        span = float(np.ptp(e))
        relative = span < RELATIVE_BELOW * abs(mu)
        # all equal: the unit of their value (metres when it is 0)
        unit, scale = _unit(max(span, sd)) if span > 0 else (_unit(abs(mu)) if mu else UNITS[0])
        shift = mu if relative else 0.0
        x = (e - shift) / scale
        label = f"landing error, {axis}" + (
            f", minus its mean {mu:.6g} m ({unit})" if relative else f" ({unit})"
        )
        if span == 0.0:
            ax.bar(
                [x[0]], [len(e)], width=1.0, alpha=0.6, label=f"all {len(e)} landings at {mu:.6g} m"
            )
            ax.set_xlim(x[0] - 2.0, x[0] + 2.0)
        else:
            counts, edges, _ = ax.hist(
                x, bins=min(60, max(10, len(e) // 20)), alpha=0.6, label=f"{len(e)} landings"
            )
            width = float(edges[1] - edges[0])
            if sd > 0:
                grid = np.linspace(x.min(), x.max(), 300)
                m, s = (mu - shift) / scale, sd / scale
                expected = (
                    len(e)
                    * width
                    * np.exp(-0.5 * ((grid - m) / s) ** 2)
                    / (s * math.sqrt(2 * math.pi))
                )
                ax.plot(
                    grid, expected, "r-", label=f"normal fit: mean {mu:.3g} m, sigma {sd:.3g} m"
                )
        ax.xaxis.set_major_locator(MaxNLocator(nbins=6))
        ax.ticklabel_format(axis="x", useOffset=False, style="plain")
        ax.set_xlabel(label)
        ax.set_ylabel("landings per bin")
        ax.yaxis.set_major_locator(MaxNLocator(integer=True))  # counts: whole numbers
        ax.legend(fontsize=8, loc="lower center", bbox_to_anchor=(0.5, 1.0), frameon=False)  # above the bars
    suptitle(fig, _titled("landing error per axis", name))
    return fig
