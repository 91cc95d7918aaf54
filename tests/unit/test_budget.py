"""The estimates before a run (fleet.engine.budget): what they count, and what they refuse or warn about."""

from __future__ import annotations

import math

import pytest

import fleet
from fleet.engine import budget
from tests.conftest import SCENARIOS

BASIC = SCENARIOS / "thesis" / "basic_kinematic.yaml"


@pytest.fixture(autouse=True)
def calm(monkeypatch):
    """No other load on the machine: the estimates' share of the cores does not move between two calls."""
    monkeypatch.setattr(budget, "others_running", lambda: 0.0)


def _load(path, **over):
    return fleet.load_scenario(path, overrides=over or None)


def test_bodies_released_at_one_point_together_are_a_crowd_and_apart_are_not():
    crowd = budget.crowding(_load(BASIC, **{"fleet.glider.count": 100}))
    assert crowd is not None and crowd.bodies == 100 and crowd.pairs == 4950 and crowd.group == "glider"
    assert budget.crowding(_load(BASIC, **{"fleet.glider.count": 100, "collisions.enabled": False})) is None
    assert budget.crowding(_load(BASIC, **{"fleet.glider.count": 100, "deployment.drop_interval_s": 60})) is None
    assert budget.crowding(_load(BASIC, **{"fleet.glider.count": 100, "deployment.targets.layout": "line"})) is None
    assert budget.crowding(_load(SCENARIOS / "concepts" / "03_simultaneous.yaml")) is None  # 3 m apart on deck


def test_contacts_are_expected_where_bodies_meet_and_not_elsewhere():
    """row_drop_5s (12.8 contacts per trial measured) against row_drop_120s (0.8): the estimate orders them and
    is within a factor of 2 of each; a row of targets 100 m apart expects none."""
    five = budget.work(_load(SCENARIOS / "fleet" / "row_drop_5s.yaml")).contacts
    slow = budget.work(_load(SCENARIOS / "fleet" / "row_drop_120s.yaml")).contacts
    assert 12.8 / 2 <= five <= 12.8 * 2 and 0.8 / 2 <= slow <= 0.8 * 2
    assert budget.work(_load(SCENARIOS / "fleet" / "row_of_8_staggered.yaml")).contacts == 0.0
    assert budget.work(_load(BASIC, **{"fleet.glider.count": 100})).contacts == 100 * 99 / 2 * 12.0


def test_work_counts_the_vehicle_steps_of_the_drop_plan():
    w = budget.work(_load(SCENARIOS / "fleet" / "row_of_8_staggered.yaml"))
    assert w.falling == pytest.approx(8 * 4000.0)  # 4000 m at 1 m/s, dt 1 s
    assert w.steps == pytest.approx(7 * 60 + 4000 + 1)  # the last drop at 420 s lands at 4420 s
    assert w.resting == pytest.approx(sum(4421 - (60 * k + 4000) for k in range(8)))
    assert "channel" in w.features and "bodies" in w.features


def test_the_estimate_grows_with_what_grows_and_counts_compiling_only_when_asked():
    sc = _load(BASIC)
    small = budget.estimate(sc, 1000, workers=1, cached=True)
    big = budget.estimate(sc, 100_000, workers=1, cached=True)
    assert big.bytes > 50 * (small.bytes - small.parts_b["process"])
    assert big.parts_s["kernel"] == pytest.approx(100 * small.parts_s["kernel"], rel=1e-9)
    cold = budget.estimate(sc, 1000, workers=1, cached=False, check_cache=False)
    assert cold.compile_s > 0 and small.compile_s == 0 and cold.seconds > small.seconds
    assert cold.seconds - cold.compile_s == pytest.approx(small.seconds - small.parts_s["compile"], rel=1e-9)
    assert budget.compile_seconds(("channel", "bodies")) > budget.compile_seconds(("bodies",))
    assert budget.compile_seconds(("bodies",), {"base", "bodies"}) < budget.compile_seconds(("bodies",))


def test_kernel_cached_knows_the_kernel_this_process_compiled():
    sc = _load(BASIC, **{"ocean.depth_m": 150.0})
    fleet.simulate(sc, trials=2, seed=1)
    assert budget.kernel_cached(sc) is True


def test_an_estimate_of_many_cells_adds_their_work_and_each_kind_once():
    base = _load(BASIC)
    cells = [base.model_copy(update={"trials": 100}) for _ in range(10)]
    one = budget.estimate_cells(cells[:1], workers=1)
    ten = budget.estimate_cells(cells, workers=1)
    assert ten.kinds == one.kinds == 1 and len(ten.cell_s) == 10
    assert ten.cells_total_s - one.cells_total_s == pytest.approx(9 * one.cell_s[0], rel=1e-6)
    assert ten.seconds - one.seconds == pytest.approx(9 * one.cell_s[0], rel=1e-6)
    assert math.isclose(sum(ten.cell_s), 10 * one.cell_s[0], rel_tol=1e-9)


def test_the_load_is_the_median_of_its_looks_so_a_burst_at_one_look_is_not_load(monkeypatch):
    monkeypatch.undo()  # the real others_running, with its inputs replaced
    looks = iter([3, 3, 40, 3, 41, 3, 3, 3, 42, 3, 3])  # this process and two others; bursts at three looks
    monkeypatch.setattr(budget, "_runnable", lambda: next(looks))
    monkeypatch.setattr(budget.os, "getloadavg", lambda: (2.2, 0.0, 0.0))
    monkeypatch.setattr(budget, "LOAD_SAMPLE_S", 0.0)
    budget._OTHERS.clear()
    try:
        assert budget.others_running() == pytest.approx(0.8 * 2 + 0.2 * 2.0)
    finally:
        budget._OTHERS.clear()


def test_a_study_prices_what_follows_its_cells_on_the_share_of_a_core_the_load_leaves(monkeypatch):
    """A trade's table, report and figures (post_s, one core's seconds) are in the estimate and are the
    progress lines' tail, divided by the share of a core the others leave (2 cores, 2 others: two thirds)."""
    cells = [_load(BASIC).model_copy(update={"trials": 100}) for _ in range(4)]
    calm = budget.estimate_cells(cells, workers=2, post_s=6.0)
    bare = budget.estimate_cells(cells, workers=2)
    assert calm.tail_s == pytest.approx(6.0) and calm.seconds - bare.seconds == pytest.approx(6.0, rel=1e-9)
    monkeypatch.setattr(budget, "others_running", lambda: 2.0)
    monkeypatch.setattr(budget.os, "cpu_count", lambda: 2)
    busy = budget.estimate_cells(cells, workers=2, post_s=6.0)
    assert busy.tail_s == pytest.approx(6.0 * 3 / 2)
    assert busy.cells_total_s == pytest.approx(calm.cells_total_s * 2, rel=1e-9)  # 2 workers on 1 core's share


def test_progress_left_is_the_measured_rate_from_the_first_unit_on_whatever_the_estimate():
    """On a synthetic clock, 2 workers, 10 equal units of 4 s each started in pairs, an estimate 10 times too
    high and an overhead (the workers' start) estimated 3 s too long: the first wave's units blend the
    measured rate in, for half at most; past the first wave it is the rate since the first unit alone, which
    neither the estimate's error nor the overhead's reaches."""
    from fleet.io.terminal import Remaining

    left = Remaining(estimate_s=400.0, workers=2, overhead_s=5.0, tail_s=1.5)
    t0 = left.began
    assert left(0, 10, now=t0) == pytest.approx(401.5)  # nothing done: the estimate and the tail
    # the workers really took 2 s to start: units 1-2 done at 6 s, 3-4 at 10 s, ... 9-10 at 22 s
    # its twin as far: 2 of 10 seen in 6 - 5 = 1 s of running, the overhead over-counted: taken as 3 s at most
    first = left(1, 10, now=t0 + 6.0)
    assert first == pytest.approx(0.25 * (3.0 * 8 / 2 + 1.5) + 0.75 * (400.0 - 1.0 + 1.5))  # half the first wave
    assert left(2, 10, now=t0 + 6.0) == pytest.approx(0.5 * (3.0 * 8 / 2 + 1.5) + 0.5 * 400.5)  # the wave done
    for done, t in ((3, 10.0), (5, 14.0), (7, 18.0)):  # the others in flight half-way: 0.5 unit more seen
        seen, seen1 = (done + 0.5) / 10, 0.2
        assert left(done, 10, now=t0 + t) == pytest.approx((t - 6.0) * (1 - seen) / (seen - seen1) + 1.5)
    # 7 done at 18 s, one more half-way: 7.5 seen, true left 4 s (22 - 18) and the tail
    assert left(7, 10, now=t0 + 18.0) == pytest.approx(12.0 * 2.5 / 5.5 + 1.5)
    assert 0.5 * (4.0 + 1.5) <= left(7, 10, now=t0 + 18.0) <= 2.0 * (4.0 + 1.5)
    assert left(10, 10, now=t0 + 22.0) == 1.5  # all done: what follows (the report, the figures)


def test_progress_left_is_exact_for_equal_units_on_one_worker_whatever_the_overhead_estimate():
    from fleet.io.terminal import Remaining

    left = Remaining(estimate_s=1.0, workers=1, overhead_s=30.0, tail_s=2.0)  # both far off
    t0 = left.began
    left(1, 20, now=t0 + 7.0)  # the workers' start took 4 s, then a unit each 3 s
    for done in range(2, 20):
        assert left(done, 20, now=t0 + 4.0 + 3.0 * done) == pytest.approx(3.0 * (20 - done) + 2.0)


def test_an_overhead_estimated_longer_than_it_was_does_not_make_the_first_wave_say_nothing_is_left():
    """A study's workers compile: the estimate put it at 180 s, it took 20; at the first cells done (30 s in)
    the running time after the estimated overhead is nothing, and the time left would be the tail alone: the
    overhead is taken as half the time to then at most."""
    from fleet.io.terminal import Remaining

    left = Remaining(estimate_s=100.0, workers=2, overhead_s=180.0, tail_s=6.0)
    t0 = left.began
    seen = 0.2  # 1 of 10 done, its twin as far
    measured = 15.0 * (1 - seen) / seen + 6.0
    prior = 100.0 - 0.0 + 6.0  # none of the estimate's running time spent, as the overhead's estimate has it
    assert left(1, 10, now=t0 + 30.0) == pytest.approx(0.25 * measured + 0.75 * prior)
    assert left(2, 10, now=t0 + 30.0) == pytest.approx(0.5 * measured + 0.5 * prior)  # the wave done


def test_progress_weighs_the_cells_that_finished_not_the_first_in_the_list():
    """A study's cells cost unequally and finish out of order (a long cell early in the list after the short
    ones behind it, a chunk's cells at once): the share done is the cost of the keys reported, each once. On a
    synthetic clock, 2 workers: a (30 s) and b (10 s) start together, c (10 s) follows b, d (10 s) follows c."""
    from fleet.io.terminal import Remaining

    # the measured rate, not the pool's schedule (fleet.io.terminal.Chunks, tested below)
    left = Remaining(estimate_s=None, workers=2, costs={"a": 30.0, "b": 10.0, "c": 10.0, "d": 10.0},
                     schedule=False)  # fmt: skip
    t0 = left.began
    left(1, 4, now=t0 + 10.0, keys=("b",))
    assert left.share(1, 4) == pytest.approx(10 / 60)  # by count in the list's order: a's 30 of 60
    left(2, 4, now=t0 + 20.0, keys=("c",))
    left(2, 4, now=t0 + 21.0, keys=("c",))  # reported again: counted once
    assert left.share(2, 4) == pytest.approx(20 / 60)
    # past the first wave (2 units): the rate since the first report, b's 10 s of work in each 10 s, the
    # other in flight half-way through an average unit (10 s of 60 more seen): 40 s of work seen by 30 s
    rest = left(3, 4, now=t0 + 30.0, keys=("a",))
    assert left.share(3, 4) == pytest.approx(50 / 60)
    seen, seen1 = 50 / 60 + 0.5 * (50 / 60) / 3, 2 * (10 / 60)
    assert rest == pytest.approx(20.0 * (1 - seen) / (seen - seen1))
    assert left(4, 4, now=t0 + 30.0, keys=("d",)) == 0.0


def test_a_study_pools_time_left_is_its_schedule_exact_for_costs_in_proportion():
    """A first-in first-out pool of 2 workers taking cells one at a time, each running 1.5 s per second of
    its estimate, the workers' start taking 1 s: past the first wave the time left is the schedule of what
    runs (started at the report that freed its worker) and what is queued, exactly the time the pool still
    takes, whatever order the cells finish in; the rate is measured on cells whose start is known."""
    from fleet.io.terminal import Remaining

    costs = {"c0": 4.0, "c1": 4.0, "c2": 2.0, "c3": 2.0, "c4": 8.0, "c5": 2.0}
    left = Remaining(estimate_s=50.0, workers=2, costs=costs, tail_s=1.0)
    t0 = left.began
    # c0, c1 run 1-7 s; c2, c3 7-10 s; c4 10-22 s; c5 10-13 s
    reports = [("c0", 7.0), ("c1", 7.0), ("c2", 10.0), ("c3", 10.0), ("c5", 13.0), ("c4", 22.0)]
    for done, (key, t) in enumerate(reports, start=1):
        rest = left(done, 6, now=t0 + t, keys=(key,))
        if done > 2:  # past the first wave: the pool's own schedule, to the second
            assert rest == pytest.approx(22.0 - t + 1.0), (key, rest)
    # chunks of 2, the last one short: the first wave's two (c0-c1, c2-c3) both reported at 13 s; c4-c5 (10 s
    # of estimate) then runs 13-28 s, c6 (2 s) 13-16 s; at c6's report its 3 s for 2 give the rate, and c4-c5,
    # started at the first report, has 12 s to go
    pairs = Remaining(estimate_s=50.0, workers=2, costs={**costs, "c6": 2.0}, chunk=2, tail_s=1.0)
    t0 = pairs.began
    pairs(2, 7, now=t0 + 13.0, keys=("c0", "c1"))
    pairs(4, 7, now=t0 + 13.0, keys=("c2", "c3"))
    assert pairs(5, 7, now=t0 + 16.0, keys=("c6",)) == pytest.approx(12.0 + 1.0)
    # a report that is not one chunk (another pool's cut), or of one that cannot have started yet: the rate
    other = Remaining(estimate_s=50.0, workers=2, costs=costs, tail_s=1.0)
    other(2, 6, now=other.began + 7.0, keys=("c0", "c1"))
    assert not other.pool.valid
    early = Remaining(estimate_s=50.0, workers=2, costs=costs, tail_s=1.0)
    early(1, 6, now=early.began + 7.0, keys=("c4",))  # the fifth chunk done before any other: not this order
    assert not early.pool.valid
