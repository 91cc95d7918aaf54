"""What a run will take before it starts: memory, time (compiling included), and bodies released on one another.

:func:`estimate` counts, from the scenario alone (no kernel runs), what grows
with it, per trial, and prices it with this module's constants:

* the vehicle-steps of the compiled loop: falling vehicles (each model, the
  channel, terrain, the shared current and the broad phase adding to the
  cost), vehicles resting on the bottom until the last of their trial lands,
  and each trial's step;
* steps taken from Python (a policy law, camera laws, the ship's tracking or
  adaptive releases, logged trials), each a return to the interpreter;
* contacts: pairs of bodies aimed at one target touch a few times, pairs
  released together within reach of one another touch throughout the fall
  (:func:`crowding`); each contact is a narrow-phase decision and a record;
* the states kept until the end (every trial's vehicle, channel, ship and
  water records), the results' frames, the candidate buffers, the contacts
  and the logged trials' recordings;
* compiling: none when the scenario's kernel is in the cache
  (:func:`kernel_cached` asks numba's cache index for the very signature the
  run will call), else a time that grows with the features compiled in.

The constants are measured on the project's 2-core machine
(``python benchmarks/estimates.py`` compares the estimates with measured
runs of every shipped scenario, sweep and trade); the time is scaled by the
cores the run gets, from the load average. An estimate, within a factor of 2
where the benchmark says so, not a promise: progress lines correct it with
the measured rate as the run goes (:class:`fleet.io.terminal.Remaining`).

Where the code is: compiling's price and the cache lookups (:func:`compile_seconds`,
:func:`to_compile`, :func:`kernel_cached`, :func:`helpers_compiled`) in
``fleet.engine.budget_compile``; the estimate of a study's cells (:func:`estimate_cells`) in
``fleet.engine.budget_cells``. Both are re-exported here; this module keeps the time and memory
model of one run (:func:`work`, :func:`run_seconds`, :func:`memory_bytes`, :func:`estimate`).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field

import numpy as np

from fleet.engine import constants as C
from fleet.engine.budget_cells import (  # noqa: F401
    CELL_FIXED_S,
    PROCESS_START_S,
    CellsEstimate,
    _placeholder,
    estimate_cells,
    kind_of,
    replace_budget,
)
from fleet.engine.budget_compile import (  # noqa: F401
    COMPILE_OWN_FEATURE_S,
    COMPILE_OWN_S,
    HELPER_FILES,
    HELPERS_S,
    PYTHON_SIDE,
    _small,
    compile_seconds,
    helpers_compiled,
    kernel_cached,
    to_compile,
)
from fleet.scenario.schema import Scenario

# ---------------------------------------------------------------- constants, measured (benchmarks/estimates.py)
# Times are seconds of one core of the project's 2-core machine: process time (not wall time: the wall time
# divides them by the share of the cores the run gets beside the others' load, cores()), of warm runs in one
# thread (fleet.simulate(..., workers=1) timed with time.process_time, the kernel loaded first). Measured
# 2026-12 (issue 27): the default scenario 1.34e-4 s per trial of 4,000 steps (2,000 against 200 trials),
# thesis/extended_kinematic 1.51e-4 (1,000 trials) (re-measured after decision 0007, 2,000 against 200
# trials, best of three: 6.6e-5 and 9.7e-5), fleet/row_of_8_staggered 1.87e-3 per trial of 8 gliders
# (200 trials), concepts/00_reference_lander 6.94e-3 per trial of 8 landers on the study's sea (10 against 200
# trials: 0.19 s besides, its terrain), 7.9e-8 more per resting vehicle-step (drops 600 s apart against 60);
# the trade's 01_tracking cells 5.0 s of 50 trials.
#: per falling vehicle-step of the compiled loop, by vehicle model (the study's thesis_hold fixes included).
#: The passive lander's and the terrain's share are the reference lander's 1.41e-7 split evenly (not measured
#: apart: every shipped lander is on terrain)
FALL_S = {"basic": 4.5e-9, "extended": 1.2e-8, "passive": 7.0e-8, "dynamic": 0.0}
#: per sub-step of the dynamic model (its RK4 step, fins and inner loop; dt / substep_s of them per step)
SUBSTEP_S = 5.7e-7
#: added per falling vehicle-step by each feature in use
#: two-way or one-way fixes over the shared channel (with the held offset's two arc tangents a step, which
#: the basic model's figure held before decision 0007: 2.0e-8 + 1.0e-8)
CHANNEL_S = 3.0e-8
TERRAIN_S = 7.0e-8  # a seafloor that is not flat
#: per mode of the shared (OU) current, and a depth profile of the current: the trade's deep_ocean and
#: strong_current seas (both, 16 modes) against its study sea (neither): 0.9 s more process time for each
#: cell of 50 trials of 8 vehicles (the cells of trade/table_2_1, time.process_time), 5.6e-7 per falling
#: vehicle-step, put in the modes but for the profile's first figure (the two not measured apart)
OU_MODE_S = 3.5e-8
PROFILE_S = 5.0e-9
BODIES_S = 1.0e-8  # collision checks (the broad phase's share per vehicle)
#: per resting (landed) vehicle-step, and per trial-step (the ship, the water, the channel's clock)
REST_S = 8.0e-8
TRIAL_STEP_S = 1.2e-8
#: a run's terrain (the seafloor's grid built from its spectrum, before the first block)
TERRAIN_RUN_S = 0.19
#: steps taken from Python: per step of a block with a body in the water (the call into the kernel and the
#: ship's tracker; a retry's wait is one call, fleet.engine.loop), and per vehicle-step for the ship's tracking
#: or adaptive release (numpy on every vehicle of the block). Process time of concepts/01_tracking (three
#: attempts, 3 x 8,201 steps) at 10 and 100 trials, less concepts/05_glider's at the same trials (its kernel and
#: results): 1.21 and 1.96 s, so 4.6e-5 s per step
PY_STEP_S = 4.6e-5
TRACKING_S = 2.3e-7
#: and per such step for a driver's policy (its observation and act): concepts/08_glider_kalman_legs the same
#: way, 1.82 and 2.84 s, 6.9e-5 s per step, less the above
POLICY_STEP_S = 2.3e-5
#: a policy law (kalman, pursuit: numpy in Python) and a camera law (a frame rendered and read) per vehicle-step
POLICY_S = 3.0e-7
CAMERA_S = 3.9e-4
#: a contact decided by the narrow phase (python-fcl on the bodies' meshes, with its candidates): 6.2e-4 s,
#: fleet/row_drop_5s's 3.4 s of process time (benchmarks/estimates.py) less its start, loading, blocks and
#: results (1.8 s), over its 200 trials' 2,560 contacts (12.8 per trial)
CONTACT_S = 6.2e-4
#: results: per (trial, vehicle) row of the landings and the summary, and per trial when several vehicles make
#: an array (spacing, operations)
RESULT_S = 1.5e-5
RESULT_TRIAL_S = 5.0e-4
#: a run's own start before its first block (the scenario's records, the streams) and its end (the files), and
#: loading a cached kernel: together 0.45-0.56 s of the default run's and fleet/row_of_8_staggered's process
#: time (2.96 s and 2.05 s, `/usr/bin/time`) beside their blocks, results and start
RUN_FIXED_S = 0.25
LOAD_S = 0.25
#: a new process's start: Python, fleet and its libraries imported (what a dry run's estimate adds; 0.9-1.1 s of
#: process time, `fleet run --dry-run`)
STARTUP_S = 1.0
#: contacts per trial of two bodies released together within reach of one another (they touch all the way
#: down: 54,722 contacts per trial among 100 gliders released at one point, 4,950 pairs); of two bodies aimed
#: at one target that meet in the water (fleet/row_drop_5s: 12.8 per trial), and on landing (row_drop_120s:
#: 0.8 per trial among 28 pairs)
CONTACTS_PER_CROWDED_PAIR = 12.0
CONTACTS_PER_MEETING = 1.0
LANDING_CONTACTS_PER_PAIR = 0.03
#: bytes: per (trial, vehicle) kept to the end with the results' frames (pandas' copies included)
VEHICLE_B = 1200
#: per contact (its record, the candidates' rows and the narrow phase's copies)
CONTACT_B = 600
#: per candidate row (fleet.physics.contact.Candidates), per block in flight
CANDIDATE_B = 140
#: per logged (vehicle, step): the recording and its frames
LOG_B = 400
#: the process at its peak with a small run: the interpreter, numpy, numba, pandas, the compiled kernels loaded
#: (`/usr/bin/time -v fleet run NAME -n 2`, maximum resident size with the kernels cached, 339-394 MiB over the
#: default scenario, fleet/row_of_8_staggered, fleet/row_drop_5s, landing/fractal_obstacles,
#: thesis/dynamic_glider, concepts/07_combination and pool/prototype_camera: 394 MiB and a tenth)
PROCESS_B = 440 * 2**20
#: compiling a kernel that is not cached (LLVM's modules): the same runs from empty caches peaked 59-86 MiB higher
#: (368-478 MiB); half as much again
COMPILE_B = 128 * 2**20
#: a compile helper process beside a first run (fleet.engine.precompile), which the memory guard counts with
#: the run: 254 MiB at most (`/usr/bin/time` of the helper on concepts/03_simultaneous's step from an empty cache,
#: its imports, the channel's and the broad phase's compile and the eigenray solver's), and a tenth
HELPER_B = 280 * 2**20
#: drawing the plots (matplotlib and its figures; measured about 200 MiB more) and writing an MCAP log (80 MiB)
PLOTS_B = 320 * 2**20
MCAP_B = 160 * 2**20
#: an estimate is refused beyond this share of the memory the machine has available
MEMORY_SHARE = 0.8
#: a run estimated longer than this asks for --yes
LONG_S = 600.0


@dataclass(frozen=True)
class Crowd:
    """Bodies released within reach of one another at the same time, with collisions on."""

    bodies: int  # the most bodies in one such place
    pairs: int  # pairs of bodies so released, over every place
    group: str  # the group of the largest crowd
    where_m: tuple[float, float]  # its release point
    radius_m: float  # the bodies' bounding radius


@dataclass(frozen=True)
class Work:
    """What one trial of a scenario asks of the engine (counts per trial)."""

    steps: float  # steps until the last vehicle is down (or the time limit)
    falling: float  # vehicle-steps in the water
    resting: float  # vehicle-steps on the bottom before the trial ends
    fall_s: float  # seconds per falling vehicle-step (every feature's share), one core
    python_steps: bool  # steps taken from Python
    python_s: float  # seconds per falling vehicle-step spent in Python (policies, cameras)
    contacts: float  # expected contacts
    crowd: Crowd | None
    features: tuple[str, ...] = ()


@dataclass(frozen=True)
class Budget:
    """A run's estimate: peak memory (bytes) and wall time (s), with their parts."""

    bytes: int
    seconds: float
    compile_s: float  # of which compiling (0 when the kernel is cached)
    cached: bool | None  # whether the kernel is in the cache (None: could not tell)
    work: Work
    trials: int
    vehicles: int  # per trial
    workers: float  # the cores the estimate assumed
    parts_s: dict = field(default_factory=dict)
    parts_b: dict = field(default_factory=dict)

    @property
    def run_s(self) -> float:
        """The running part: the wall time without compiling and the process's start."""
        return self.seconds - self.compile_s - self.parts_s.get("startup", 0.0)

    @property
    def blocks_s(self) -> float:
        """The blocks of trials' part of the running time (the progress bar's units)."""
        return self.parts_s["setup"] + self.parts_s["kernel"] + self.parts_s["python"] + self.parts_s["contacts"]

    @property
    def tail_s(self) -> float:
        """What follows the last block: the results and their files."""
        return self.parts_s["results"]


def _radius_m(scenario: Scenario) -> dict[str, float]:
    """Each group's bounding radius (m), of the body's folded and deployed meshes."""
    from fleet.physics.vehicles.bodies import body_mesh, bounding_radius

    out = {}
    for name, g in scenario.fleet.items():
        out[name] = max(bounding_radius(body_mesh(g.body, deployed=d)) for d in (False, True))
    return out


def crowding(scenario: Scenario) -> Crowd | None:
    """The bodies released within reach of one another at the same time, when collisions are checked; else None.

    Two bodies are together when their release points are closer than twice
    the larger bounding radius and their drops closer in time than that
    distance at the slower dive rate: they start touching, and stay within
    reach all the way down. Counted on a grid of that size (a crowd split by
    a cell's edge counts as two).
    """
    if not scenario.collisions.enabled or scenario.vehicles_per_trial < 2:
        return None
    from fleet.physics.ship import build_plan

    plan = build_plan(scenario)
    radius = _radius_m(scenario)
    names = np.repeat(list(scenario.fleet), [g.count for g in scenario.fleet.values()])
    reach = 2.0 * max(radius.values())
    slow = min(g.dive_rate_mps for g in scenario.fleet.values())
    cells = np.column_stack([np.floor(plan.release_m / reach), np.floor(plan.drop_s * slow / reach)]).astype(np.int64)
    _, inverse, counts = np.unique(cells, axis=0, return_inverse=True, return_counts=True)
    if counts.max() < 2:
        return None
    k = int(np.argmax(counts))
    first = int(np.flatnonzero(inverse.ravel() == k)[0])
    pairs = int(np.sum(counts * (counts - 1) // 2))
    return Crowd(int(counts[k]), pairs, str(names[first]), tuple(float(x) for x in plan.release_m[first]),
                 float(max(radius.values())))  # fmt: skip


def _near_contacts(scenario: Scenario) -> float:
    """Contacts per trial expected between bodies aimed at one target point (within the scoring tolerance)
    but not released together within reach (those are a :func:`crowding`).

    Two such bodies start a distance apart: their release points' distance and their drop times apart at
    the dive rate, vertically. They meet in the water when their relative motion over the descent closes
    it: the difference of their dive rates (one sigma of it over the descent, vertically) and of their own
    sway and white current (a diffusion over the descent, across); the chance is that of a normal of that
    sigma exceeding the distance, and a meeting is about one contact. On landing they touch now and then.
    """
    if not scenario.collisions.enabled or scenario.vehicles_per_trial < 2:
        return 0.0
    from scipy.special import erfc

    from fleet.physics.ship import build_plan

    plan = build_plan(scenario)
    reach = 2.0 * max(_radius_m(scenario).values())
    counts = [g.count for g in scenario.fleet.values()]
    dive = np.repeat([g.dive_rate_mps for g in scenario.fleet.values()], counts)
    sigma = np.repeat([g.dive_rate_sigma_mps for g in scenario.fleet.values()], counts)
    white = scenario.ocean.current.sigma_m_per_sqrt_s if "white" in scenario.ocean.current.kinds else 0.0
    sway = np.repeat([math.hypot(g.sway_sigma_m_per_sqrt_s, white) for g in scenario.fleet.values()], counts)
    fall_s = scenario.ocean.depth_m / float(np.min(dive))
    cell = max(scenario.scoring.tolerance_m, 1.0)
    keys = np.floor(plan.target_m / cell).astype(np.int64)
    _, group = np.unique(keys, axis=0, return_inverse=True)
    group = group.ravel()
    order = np.lexsort((plan.drop_s, group))  # by target, then by drop time
    bounds = np.flatnonzero(np.diff(group[order])) + 1
    total = 0.0
    for idx in np.split(order, bounds):
        k = idx.size
        if k < 2:
            continue
        t, z, xy = plan.drop_s[idx], dive[idx], plan.release_m[idx]
        if (t[-1] - t[0]) * float(np.max(z)) < reach and float(np.max(np.ptp(xy, axis=0))) < reach:
            continue  # all released together within reach: a crowd, counted there
        vertical = math.sqrt(2.0) * float(np.max(sigma[idx])) * fall_s + 1e-9
        across = math.sqrt(2.0) * float(np.max(sway[idx])) * math.sqrt(fall_s) + 1e-9
        for lag in range(1, k):
            dz = (t[lag:] - t[:-lag]) * np.minimum(z[lag:], z[:-lag])
            if float(dz.min()) > 6.0 * vertical:  # none meets at this lag or beyond: landing contacts only
                total += LANDING_CONTACTS_PER_PAIR * (k - lag) * (k - lag + 1) / 2.0
                break
            dh = np.hypot(*(xy[lag:] - xy[:-lag]).T)
            far = (dz >= reach) | (dh >= reach)  # the others are a crowd, counted there
            p_v = np.where(dz < reach, 1.0, erfc(dz / (math.sqrt(2.0) * vertical)))
            p_h = np.where(dh < reach, 1.0, erfc(dh / (math.sqrt(2.0) * across)))
            total += float(np.sum((CONTACTS_PER_MEETING * p_v * p_h + LANDING_CONTACTS_PER_PAIR)[far]))
    return total


def features(scenario: Scenario) -> tuple[str, ...]:
    """The features the scenario's kernel is compiled with (the names of :data:`COMPILE_FEATURE_S`)."""
    out = []
    if scenario.navigation.timing != "thesis_hold":
        out.append("channel")
    if scenario.ocean.seafloor.kind != "flat":
        out.append("terrain")
    kinds = scenario.ocean.current.kinds
    if "ou" in kinds:
        out.append("ou")
    if "profile" in kinds:
        out.append("profile")
    if scenario.collisions.enabled and (scenario.vehicles_per_trial > 1 or scenario.ocean.seafloor.obstacles):
        out.append("bodies")
    if any(g.model == "dynamic" for g in scenario.fleet.values()):
        out.append("dynamic")
    laws = {g.control.law for g in scenario.fleet.values()}
    if laws & {"pursuit", "kalman", "external", "camera_pursuit", "camera_offset"}:
        out.append("commands")
    if laws & {"camera_pursuit", "camera_offset"}:
        out.append("camera")
    if scenario.faults.active:
        out.append("faults")
    if scenario.deployment.tracking or scenario.deployment.release == "adaptive":
        out.append("tracking")
    return tuple(out)


def work(scenario: Scenario) -> Work:
    """:class:`Work` of one trial (see the module docstring)."""
    from fleet.physics.ship import build_plan

    plan = build_plan(scenario)
    dt = scenario.time.dt_s
    limit = scenario.max_duration_s
    dive = np.repeat([g.dive_rate_mps for g in scenario.fleet.values()], [g.count for g in scenario.fleet.values()])
    descent = np.minimum(scenario.ocean.depth_m / dive, np.maximum(limit - plan.drop_s, 0.0))
    down = plan.drop_s + descent
    steps = min(float(np.max(down)) / dt + 1.0, float(scenario.max_steps))
    falling = float(np.sum(descent)) / dt
    resting = float(np.sum(np.maximum(steps - down / dt, 0.0)))
    feats = features(scenario)
    fall = 0.0
    for g in scenario.fleet.values():
        cost = FALL_S.get(g.model, FALL_S["basic"])
        if g.model == "dynamic":
            cost += SUBSTEP_S * max(math.ceil(dt / g.dynamic.substep_s - 1e-9), 1)
        fall += g.count * cost
    fall /= scenario.vehicles_per_trial
    fall += CHANNEL_S * ("channel" in feats) + TERRAIN_S * ("terrain" in feats) + PROFILE_S * ("profile" in feats)
    fall += OU_MODE_S * scenario.ocean.current.ou.modes * ("ou" in feats) + BODIES_S * ("bodies" in feats)
    d = scenario.deployment
    tracked = d.tracking or d.release == "adaptive"
    python_s = sum(g.count * (POLICY_S * (g.control.law in ("pursuit", "kalman"))
                              + CAMERA_S * (g.control.law in ("camera_pursuit", "camera_offset")))
                   for g in scenario.fleet.values()) / scenario.vehicles_per_trial  # fmt: skip
    python_s += TRACKING_S * tracked
    stepped = bool(python_s) or tracked
    crowd = crowding(scenario)
    crowded = crowd.pairs if crowd is not None else 0
    contacts = CONTACTS_PER_CROWDED_PAIR * crowded + _near_contacts(scenario)
    return Work(steps, falling, resting, fall, stepped, python_s, contacts, crowd, feats)


_OTHERS: list[float] = []  # (time, value) of the last look at the load
#: looks at the threads runnable now (/proc/loadavg) and the seconds between them
LOAD_SAMPLES = 11
LOAD_SAMPLE_S = 0.01


def others_running() -> float:
    """How many threads of other processes want a core now: mostly the median of the threads runnable over a
    tenth of a second (``/proc/loadavg``, :data:`LOAD_SAMPLES` looks, this one left out: the median, not the
    mean, so that a burst of short threads at one look does not count as load for the whole run), a fifth the
    1-minute load average (which lags behind what just ended); looked at once a second at most."""
    import time

    now = time.monotonic()
    if _OTHERS and now - _OTHERS[0] < 1.0:
        return _OTHERS[1]
    try:
        load = max(os.getloadavg()[0] - 0.2, 0.0)  # this process is starting: hardly in the average yet
    except (OSError, AttributeError):
        load = 0.0
    from fleet.engine.precompile import live

    helpers = live()  # this process's compile helper is not another's load: it stops when the run starts
    seen = []
    for _ in range(LOAD_SAMPLES):
        n = _runnable()
        if n is None:
            break
        seen.append(n - 1 - helpers)
        time.sleep(LOAD_SAMPLE_S)
    value = 0.2 * load + 0.8 * max(float(np.median(seen)), 0.0) if seen else load
    _OTHERS[:] = [now, value]
    return value


def _runnable() -> int | None:
    """The threads runnable on the machine now (this one's included), or None if it cannot tell."""
    try:
        with open("/proc/loadavg") as f:
            return int(f.read().split()[3].split("/")[0])
    except (OSError, ValueError, IndexError):
        return None


def cores(workers: int | None, units: int) -> float:
    """The cores a run of ``units`` parallel pieces on ``workers`` gets beside the others running
    (:func:`others_running`): a fair share of the machine's."""
    have = os.cpu_count() or 1
    w = max(1, min(int(workers or have), units, have))
    return w * min(1.0, have / (others_running() + w))


def run_seconds(scenario: Scenario, trials: int, w: Work, parallel: float, logged: int = 0) -> dict[str, float]:
    """The running time's parts (wall s) for ``trials`` on ``parallel`` cores' worth of threads (blocks of
    C.BLOCK_TRIALS trials spread over them; ``parallel`` already scaled by the load, :func:`cores`)."""
    v = scenario.vehicles_per_trial
    blocks = max(1, math.ceil(trials / C.BLOCK_TRIALS))
    kernel = trials * (w.falling * w.fall_s + w.resting * REST_S + w.steps * TRIAL_STEP_S)
    # every retry flown (an upper bound: a block flies an attempt only when one of its targets still misses)
    attempts = scenario.deployment.retry.max_attempts
    python = trials * w.falling * w.python_s * attempts
    stepped = blocks if w.python_steps else min(blocks, 1 if logged else 0)  # a logged block is stepped too
    policy = "commands" in w.features
    python += stepped * w.steps * attempts * (PY_STEP_S + POLICY_STEP_S * policy) + logged * v * w.steps * 2.0e-7
    contacts = trials * w.contacts * CONTACT_S
    results = trials * v * RESULT_S + (trials * RESULT_TRIAL_S if v > 1 else 0.0)
    share = max(min(parallel, blocks), 1e-3) if blocks > 1 else min(parallel, 1.0)
    one = min(parallel, 1.0)
    return {"setup": TERRAIN_RUN_S * ("terrain" in w.features) / one, "kernel": kernel / share,
            "python": python / share, "contacts": contacts / share, "results": (results + RUN_FIXED_S) / one}  # fmt: skip


def memory_bytes(scenario: Scenario, trials: int, w: Work, parallel: float, logged: int = 0, plots: bool = False,
                 mcap: bool = False) -> dict[str, int]:  # fmt: skip
    """The peak memory's parts (bytes)."""
    from fleet.engine.state import SHIP, VEHICLE
    from fleet.physics.acoustics.channel import CH_VEHICLE, REPLY

    v = scenario.vehicles_per_trial
    per_vehicle = VEHICLE.itemsize + VEHICLE_B
    if scenario.navigation.timing != "thesis_hold":
        per_vehicle += CH_VEHICLE.itemsize + 8 * REPLY.itemsize
    per_trial = SHIP.itemsize + 16 * 8 * scenario.ocean.current.ou.modes * ("ou" in w.features)
    if "bodies" in w.features:
        per_trial += 8 * (v + 1)  # the broad phase's order
    in_flight = max(1, min(int(math.ceil(parallel)), math.ceil(trials / C.BLOCK_TRIALS)))
    candidates = in_flight * max(8192, 64 * v) * CANDIDATE_B if "bodies" in w.features else 0
    return {"process": PROCESS_B, "states": int(trials * (v * per_vehicle + per_trial)), "candidates": candidates,
            "contacts": int(trials * w.contacts * CONTACT_B), "logs": int(logged * v * w.steps * LOG_B),
            "outputs": PLOTS_B * plots + MCAP_B * mcap}  # fmt: skip


def estimate(scenario: Scenario, trials: int | None = None, workers: int | None = None, logged: int = 0,
             cached: bool | None = None, check_cache: bool = True, plots: bool = False,
             mcap: bool = False) -> Budget:  # fmt: skip
    """The :class:`Budget` of running ``scenario`` for ``trials`` on ``workers`` threads, ``logged`` trials
    recorded step by step (``plots``, ``mcap``: and drawn, or written as a log). ``cached``: whether its
    kernel is compiled already (default: ask the cache, :func:`kernel_cached`, unless ``check_cache`` is
    False)."""
    trials = int(scenario.trials if trials is None else trials)
    w = work(scenario)
    parallel = cores(workers, max(1, math.ceil(trials / C.BLOCK_TRIALS)))
    one = min(parallel, 1.0)  # compiling and loading run on one core
    from fleet.engine.precompile import will_help

    helped = will_help(scenario)  # a compile helper takes its share on another core
    if cached is None and check_cache:
        compile_cpu, cached = to_compile(scenario, w.features, helpers_compiled(), helped)
    else:
        compile_cpu = 0.0 if cached else compile_seconds(w.features, helped=helped)
    compile_s = compile_cpu / one
    parts_s = run_seconds(scenario, trials, w, parallel, logged)
    parts_s["compile"] = compile_s if not cached else LOAD_S / one
    parts_s["startup"] = STARTUP_S / one
    parts_b = memory_bytes(scenario, trials, w, parallel, logged, plots, mcap)
    parts_b["compile"] = 0 if cached else COMPILE_B + (HELPER_B if helped else 0)
    return Budget(sum(parts_b.values()), sum(parts_s.values()), compile_s, cached, w, trials,
                  scenario.vehicles_per_trial, parallel, parts_s, parts_b)  # fmt: skip


def available_bytes() -> int | None:
    """Memory the machine can give (MemAvailable; else the physical memory), or None if unknown."""
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    try:
        return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError, AttributeError):
        return None
