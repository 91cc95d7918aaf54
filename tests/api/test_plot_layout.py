"""The plots read at a glance (issue 27 item 7): legends outside every data area, every marker (a landing, a
touchdown) inside its panel, tick labels that do not overlap, text inside the figure, and a colour per vehicle.

Each figure is drawn with the Agg backend and its artists' window extents compared, on short runs of shipped
scenarios of each kind: a row of eight vehicles, one vehicle on rough ground beside obstacles, a fleet of more
vehicles than a legend holds.
"""

from __future__ import annotations

import itertools

import numpy as np
import pandas as pd
import pytest

import fleet
from fleet.io import plots
from tests.conftest import SCENARIOS

#: (name, scenario, overrides, trials, logged trials): short and shallow, each of a kind the plots lay out apart
CASES = {
    "row_of_8": ("fleet/row_of_8_staggered", {"ocean.depth_m": 300.0}, 4, [0, 1, 2]),
    "rough_obstacles": (
        "landing/fractal_obstacles",
        {"ocean.depth_m": 80.0, "ocean.seafloor.extent_m": 150.0},
        6,
        [0, 1, 2],
    ),  # fmt: skip
    "fleet_of_24": ("concepts/03_simultaneous", {"ocean.depth_m": 300.0}, 2, [0, 1]),
}


@pytest.fixture(scope="module", params=sorted(CASES))
def case(request):
    path, overrides, trials, logged = CASES[request.param]
    sc = fleet.load_scenario(SCENARIOS / f"{path}.yaml", overrides=overrides)
    res = fleet.simulate(sc, trials=trials, seed=5, log_trials=logged)
    return sc, res, plots.Seabed.from_scenario(sc)


def _overlap(a, b) -> float:
    """The area (pixels^2) two window extents share."""
    w = min(a.x1, b.x1) - max(a.x0, b.x0)
    h = min(a.y1, b.y1) - max(a.y0, b.y0)
    return max(w, 0.0) * max(h, 0.0)


def layout_defects(fig) -> list[str]:
    """What keeps ``fig`` from reading at a glance, one line per defect (empty: none)."""
    fig.canvas.draw()
    r = fig.canvas.get_renderer()
    found = []
    frame = fig.bbox
    legends = list(fig.legends) + [
        ax.get_legend() for ax in fig.axes if ax.get_legend() is not None
    ]
    for leg in legends:
        box = leg.get_window_extent(r)
        for ax in fig.axes:
            if _overlap(box, ax.get_window_extent(r)) > 1.0:
                found.append(
                    f"legend {[t.get_text() for t in leg.get_texts()][:2]} over panel {ax.get_title()!r}"
                )
    for ax in fig.axes:
        box = ax.get_window_extent(r)
        for coll in ax.collections:  # every scatter's markers drawn whole inside the panel
            offsets = np.asarray(coll.get_offsets(), dtype=float)
            if not hasattr(coll, "get_sizes") or not len(offsets) or not len(coll.get_sizes()):
                continue
            px = coll.get_offset_transform().transform(offsets)
            radius = 0.5 * np.sqrt(np.max(coll.get_sizes())) * fig.dpi / 72.0
            out = ((px[:, 0] - radius < box.x0 - 0.5) | (px[:, 0] + radius > box.x1 + 0.5)
                   | (px[:, 1] - radius < box.y0 - 0.5) | (px[:, 1] + radius > box.y1 + 0.5))  # fmt: skip
            if out.any():
                found.append(f"{int(out.sum())} markers cut by the frame of {ax.get_title()!r}")
        for line in ax.get_lines():  # marker-only lines (the touchdowns): inside too
            if line.get_linestyle() in ("None", "") and len(line.get_xydata()):
                px = ax.transData.transform(line.get_xydata())
                if not ((px[:, 0] >= box.x0 - 0.5) & (px[:, 0] <= box.x1 + 0.5)
                        & (px[:, 1] >= box.y0 - 0.5) & (px[:, 1] <= box.y1 + 0.5)).all():  # fmt: skip
                    found.append(f"a marker outside the frame of {ax.get_title()!r}")
        for name, axis, view in (("x", ax.xaxis, ax.get_xlim()), ("y", ax.yaxis, ax.get_ylim())):
            lo, hi = min(view), max(view)
            labels = [t.label1 for t in axis.get_major_ticks()
                      if t.label1.get_visible() and t.label1.get_text() and lo <= t.get_loc() <= hi]  # fmt: skip
            boxes = [t.get_window_extent(r) for t in labels]
            for (a, ta), (b, tb) in itertools.combinations(zip(boxes, labels, strict=True), 2):
                if _overlap(a, b) > 1.0:
                    found.append(f"{name} tick labels {ta.get_text()!r} and {tb.get_text()!r} overlap in "
                                 f"{ax.get_title()!r}")  # fmt: skip
    from matplotlib.text import Text

    ticks = {
        id(t.label1) for ax in fig.axes for a in (ax.xaxis, ax.yaxis) for t in a.get_major_ticks()
    }
    ticks |= {
        id(t.label2) for ax in fig.axes for a in (ax.xaxis, ax.yaxis) for t in a.get_major_ticks()
    }
    for text in fig.findobj(Text):  # titles, axis labels, legends (the ticks in view: checked above)
        if id(text) in ticks or not text.get_visible() or not text.get_text().strip():
            continue
        box = text.get_window_extent(r)
        if (
            box.x0 < frame.x0 - 1
            or box.x1 > frame.x1 + 1
            or box.y0 < frame.y0 - 1
            or box.y1 > frame.y1 + 1
        ):
            found.append(
                f"text {text.get_text()[:40]!r} cut by the figure's edge ({box} in {frame})"
            )
    return sorted(set(found))


def _close(fig):
    plots._plt().close(fig)


def test_landings_read_at_a_glance(case):
    sc, res, seabed = case
    fig = plots.landing_figure(res.landings, sc.scoring.tolerance_m, sc.name, seabed)
    try:
        assert layout_defects(fig) == []
        # a colour per vehicle, the same for a vehicle in every trial, in both panels
        landed = res.landings[res.landings["landed"]]
        vehicles = landed["vehicle"].to_numpy()
        panels = [
            ax
            for ax in fig.axes
            if any(len(c.get_offsets()) == len(landed) for c in ax.collections)
        ]
        assert len(panels) == 2
        for ax in panels:
            (coll,) = [c for c in ax.collections if len(c.get_offsets()) == len(landed)]
            face = coll.get_facecolors()
            face = np.broadcast_to(face, (len(landed), 4)) if len(face) == 1 else face
            by_vehicle = {
                v: {tuple(np.round(f, 6)) for f in face[vehicles == v]} for v in np.unique(vehicles)
            }
            assert all(len(c) == 1 for c in by_vehicle.values())
            n = len({next(iter(c)) for c in by_vehicle.values()})
            assert n == len(by_vehicle), f"{len(by_vehicle)} vehicles in {n} colours"
    finally:
        _close(fig)


def test_trajectories_read_at_a_glance(case):
    sc, res, seabed = case
    fig = plots.trajectories_figure(res.log_trajectories, sc.name, seabed)
    try:
        assert layout_defects(fig) == []
    finally:
        _close(fig)


def test_histogram_reads_at_a_glance(case):
    _, res, _ = case
    fig = plots.histogram_figure(res.landings)
    try:
        assert layout_defects(fig) == []
        for ax in fig.axes:  # counts: whole numbers on the count axis
            ticks = [t for t in ax.get_yticks() if ax.get_ylim()[0] <= t <= ax.get_ylim()[1]]
            assert np.allclose(ticks, np.round(ticks)), ticks
    finally:
        _close(fig)


def test_channel_timeline_reads_at_a_glance(case):
    _, res, _ = case
    if not len(res.log_events):
        pytest.skip("no events logged")
    fig = plots.channel_figure(res.log_events)
    try:
        assert layout_defects(fig) == []
    finally:
        _close(fig)


@pytest.mark.parametrize("one_way, span_s", [(False, 2.0), (True, 1.0)])
def test_the_channel_timeline_draws_each_fix_as_its_timing_uses_the_channel(one_way, span_s):
    """A fix from 1,500 m at 1,500 m/s ended a 2 s round trip (two-way) or a 1 s transmission (one-way)."""
    events = pd.DataFrame({"trial": [0, 0], "vehicle": [0, 0], "time_s": [10.0, 400.0], "kind": ["fix", "landing"],
                           "slant_range_m": [1500.0, np.nan]})  # fmt: skip
    fig = plots.channel_figure(events, one_way=one_way)
    try:
        bars = [c for c in fig.axes[0].collections if len(c.get_paths()) and c.get_label() != "landing"]
        x = bars[0].get_paths()[0].vertices[:, 0]
        assert np.isclose(x.min(), 10.0 - span_s) and np.isclose(x.max(), 10.0)
    finally:
        _close(fig)


@pytest.mark.parametrize("spread_m", [30.0, 2e-4])
def test_histogram_ticks_stay_apart_for_a_steady_offset(spread_m):
    """A large mean with a tiny spread (relative ticks) and a large spread alike: no two tick labels touch."""
    rng = np.random.default_rng(1)
    e = 4123.456 + spread_m * rng.standard_normal(200)
    fig = plots.histogram_figure(pd.DataFrame({"landed": True, "error_x_m": e, "error_y_m": -e}))
    try:
        assert layout_defects(fig) == []
    finally:
        _close(fig)


@pytest.mark.parametrize("n", [1, 8, 10, 11, 20, 21, 32, 64])
def test_vehicle_colours_are_distinct(n):
    colours = plots.vehicle_colours(plots._plt(), range(n))
    assert len({tuple(np.round(c, 6)) for c in colours.values()}) == n


def test_layout_check_finds_a_legend_over_the_data():
    """The check itself can fail: a legend in a panel's corner, a landing on the frame, overlapping labels."""
    plt = plots._plt()
    fig, ax = plt.subplots(figsize=(3, 3))
    ax.scatter([0.0, 1.0], [0.0, 1.0], label="landings")
    ax.set_xlim(0.0, 1.0)
    ax.legend(loc="upper right")
    ax.set_xticks([0.0, 0.01], labels=["1000.0", "1000.1"])
    try:
        found = layout_defects(fig)
    finally:
        _close(fig)
    assert any("legend" in f for f in found) and any("markers cut" in f for f in found)
    assert any("tick labels" in f for f in found)
