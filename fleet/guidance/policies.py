"""Controllers as policies: observations in, commanded lateral velocities out, for many vehicles at once.

A policy is made for one batch (``factory(spec, trials)``, a
:class:`~fleet.guidance.observation.PolicySpec`) and then called once per
step, ``act(obs) -> (trials, vehicles, 2)`` m/s east and north, ``obs`` the
``(trials, vehicles, D)`` array of :func:`fleet.guidance.observation.observe`
(the same fields, float32, that the multi-agent environment gives each
agent). It may keep state between calls (a filter); it is never shown the
truth. The same policy object drives:

- a scenario's group, as its ``control.law`` (``pursuit``, ``kalman``): the
  engine steps the block from Python and feeds the policy's commands in;
- ``fleet evaluate POLICY SCENARIO``;
- the environment (:func:`env_policy` wraps it for PettingZoo's dicts).

The built-in laws (docs/controllers.md):

``proportional_angle``
    the study's law, -K alpha zdot (Eq. 3.6), alpha the observation's held angle (the built-in law's).
``filtered``
    the same on the low-pass filtered angle (Eq. 3.14, ``filter_tau_s``).
``pursuit``
    the held fix, carried forward by the vehicle's own commands since its
    time of validity, steered to zero over the time to go.
``kalman``
    a Kalman filter per axis on (offset, current) from the time-stamped,
    delayed fixes, then the time-to-go law on the predicted landing offset.
"""

from __future__ import annotations

import importlib
import math
from collections.abc import Callable
from typing import NamedTuple, Protocol

import numpy as np

from fleet.engine.constants import THESIS_FILTER_TAU_S
from fleet.engine.jit import compiled
from fleet.engine.state import record_dtype
from fleet.guidance.control import Law, filter_coefficient, filter_tau, saturate, study_law
from fleet.guidance.observation import ALTITUDE as _ALT
from fleet.guidance.observation import ANGLE_EAST as _ANG_E
from fleet.guidance.observation import ANGLE_NORTH as _ANG_N
from fleet.guidance.observation import DEPTH as _DEPTH
from fleet.guidance.observation import DIVE_RATE as _DIVE
from fleet.guidance.observation import FIX_AGE as _AGE
from fleet.guidance.observation import FIXES as _FIXES
from fleet.guidance.observation import OBS_DIM, PolicySpec
from fleet.guidance.observation import SINCE_DROP as _SINCE


class Policy(Protocol):
    def act(self, obs: np.ndarray) -> np.ndarray: ...


PolicyFactory = Callable[[PolicySpec, int], Policy]


def _gain(spec: PolicySpec, name: str, default: float) -> np.ndarray:
    return np.array([getattr(c, name, default) for c in spec.controls], dtype=float)


def _checked(obs: np.ndarray, shape: tuple[int, int], name: str) -> np.ndarray:
    """Observations as float64 (trials, vehicles, D) for a batch of ``shape``; a one-line error otherwise."""
    obs = np.ascontiguousarray(obs, dtype=np.float64)
    if obs.ndim != 3 or obs.shape[:2] != shape or obs.shape[2] < OBS_DIM:
        raise ValueError(f"{name}: observations of shape {obs.shape}, made for ({shape[0]}, {shape[1]}, "
                         f">= {OBS_DIM})")  # fmt: skip
    if not np.isfinite(obs[..., :OBS_DIM]).all():
        raise ValueError(f"{name}: observations hold NaN or infinite values")
    return obs


#: The law constants :func:`fleet.guidance.control.study_law` reads, per vehicle (the kernel reads the same
#: fields from its VEHICLE_PARAMS records).
LAW_PARAMS = record_dtype(("law", "i8"), ("gain", "f8"), ("kf", "f8"), ("plan_dive_mps", "f8"))


class ProportionalAngle:
    """The study's law (Eq. 3.6): v = -K alpha zdot_plan on the observation's held angle (``angle_*_rad``).

    ``filter_tau_s`` > 0 low-pass filters the angle first (Eq. 3.14, ``filtered``).
    Gains default to each group's ``control`` in the scenario. The step is the
    kernel's own law (:func:`fleet.guidance.control.study_law`) in a loop over
    the vehicles, so with the scenario's gains it commands what the built-in
    law commands.
    """

    def __init__(self, spec: PolicySpec, trials: int, gain: float | None = None, filter_tau_s: float | None = None):
        v = spec.vehicles
        self.gain = np.full(v, gain, dtype=float) if gain is not None else _gain(spec, "gain", 1.0)
        tau = [float(filter_tau_s)] * v if filter_tau_s is not None else [filter_tau(c) for c in spec.controls]
        self.kf = np.array([filter_coefficient(t, spec.dt_s) for t in tau])
        self.ref = spec.plan_dive_mps
        self.vmax = spec.vmax_mps
        self.filtered = np.zeros((trials, v, 2))

    def act(self, obs: np.ndarray) -> np.ndarray:
        obs = _checked(obs, self.filtered.shape[:2], type(self).__name__.lower())
        out = np.empty(self.filtered.shape)
        lp = np.zeros(len(self.gain), LAW_PARAMS)
        lp["law"], lp["gain"], lp["kf"], lp["plan_dive_mps"] = int(Law.proportional_angle), self.gain, self.kf, self.ref
        _proportional_act(obs, self.filtered, lp, self.vmax, out)
        return out


@compiled(nogil=True)
def _proportional_act(obs, filtered, lp, vmax, out):
    """One step of :class:`ProportionalAngle`: the kernel's law on each vehicle's observation, saturated."""
    n, v = obs.shape[0], obs.shape[1]
    for i in range(n):
        for j in range(v):
            o = obs[i, j]
            if o[_SINCE] < 0.0:  # on deck
                filtered[i, j, 0] = filtered[i, j, 1] = out[i, j, 0] = out[i, j, 1] = 0.0
                continue
            cx, cy = study_law(lp[j], filtered[i, j], o[_ANG_E], o[_ANG_N])
            vx, vy, _ = saturate(cx, cy, vmax[j])
            out[i, j, 0] = vx
            out[i, j, 1] = vy


class Filtered(ProportionalAngle):
    """Eq. 3.14: the study's law on the low-pass filtered angle (the group's filter_tau_s, else the study's 26.6 s)."""

    def __init__(self, spec: PolicySpec, trials: int, gain: float | None = None, filter_tau_s: float | None = None):
        super().__init__(spec, trials, gain, filter_tau_s)
        if filter_tau_s is None:  # each group's own filter, or the study's where it sets none
            self.kf = np.array([filter_coefficient(c.filter_tau_s or THESIS_FILTER_TAU_S, spec.dt_s)
                                for c in spec.controls])  # fmt: skip


class Track(NamedTuple):
    """The time-to-go laws' record of what each vehicle flew (arrays over (trials, vehicles)): ``cmd``
    (n, v, 2) its last command (already saturated), ``moved`` (n, v, 2) its cumulative commanded
    displacement, ``ring`` (H, n, v, 2) that displacement at the last H calls (one per step), ``since`` (n, v)
    its time since the drop at the last call, ``fixes`` (n, v) its fix count then."""

    cmd: np.ndarray
    moved: np.ndarray
    ring: np.ndarray
    since: np.ndarray
    fixes: np.ndarray


class Tgo(NamedTuple):
    """The time-to-go law's constants: ``vmax`` (v,) the saturation, ``min_tgo`` (v,) the floor of the time to
    go, ``nominal`` (v,) the planned dive rate, ``dt`` the step, ``depth`` the nominal water depth."""

    vmax: np.ndarray
    min_tgo: np.ndarray
    nominal: np.ndarray
    dt: float
    depth: float


class _Tracker:
    """Shared state of the time-to-go laws: the clock, the last command, the commanded displacement.

    Each step is one compiled loop over the vehicles (:func:`_pursuit_act`,
    :func:`_kalman_act`) that accounts for the step just flown
    (:func:`_track`), carries a delayed fix forward by the displacement since
    its time of validity (:func:`_moved_since`) and divides by the time to go
    (:func:`_time_to_go`).
    """

    HISTORY_S = 300.0  # commanded displacement kept to carry a delayed fix forward (s)

    def __init__(self, spec: PolicySpec, trials: int, min_time_to_go_s: float | None = None):
        v = spec.vehicles
        self.spec = spec
        self.dt = spec.dt_s
        self.vmax = spec.vmax_mps
        self.depth = spec.depth_m
        floor = _gain(spec, "min_time_to_go_s", 0.0) if min_time_to_go_s is None else np.full(v, min_time_to_go_s)
        self.min_tgo = np.maximum(floor, spec.dt_s)
        self.cmd = np.zeros((trials, v, 2))  # the last command (already saturated: what the vehicle flew)
        self.fixes = np.zeros((trials, v))
        self.since = np.full((trials, v), -np.inf)  # time since drop at the last call
        # ring of the cumulative commanded displacement at the last HISTORY calls (one per step)
        self.moved = np.zeros((trials, v, 2))
        self.HISTORY = max(int(math.ceil(self.HISTORY_S / spec.dt_s)) + 1, 2)
        self.ring = np.zeros((self.HISTORY, trials, v, 2))
        self.calls = 0

    def _begin(self, obs: np.ndarray) -> tuple[np.ndarray, int]:
        """The observations, checked against the batch; the ring slot of this call (the call counted)."""
        obs = _checked(obs, self.cmd.shape[:2], type(self).__name__.lower())
        slot = self.calls % self.HISTORY
        self.calls += 1
        return obs, slot

    def _track(self) -> Track:
        return Track(self.cmd, self.moved, self.ring, self.since, self.fixes)

    def _tgo(self) -> Tgo:
        return Tgo(self.vmax, self.min_tgo, self.spec.plan_dive_mps, float(self.dt), float(self.depth))


class Pursuit(_Tracker):
    """Steer the estimated offset to zero over the estimated time to go: v = -x_hat / T_go.

    x_hat is the held fix carried forward by the vehicle's own commanded
    displacement since the fix's time of validity (lags beyond the kept
    history use its oldest entry); no filtering and no current estimate (a
    baseline: it chases each fix's noise).
    """

    def act(self, obs: np.ndarray) -> np.ndarray:
        obs, slot = self._begin(obs)
        out = np.empty(self.cmd.shape)
        _pursuit_act(obs, self._track(), slot, self.calls, self._tgo(), out)
        return out


@compiled
def _track(i, j, o, tr, slot):
    """Account for the step vehicle (i, j) just flew at its last command; return (its length h, a new fix)."""
    since = o[_SINCE]
    h = 0.0
    if since > 0.0:
        h = min(max(since - max(tr.since[i, j], 0.0), 0.0), since)
    tr.since[i, j] = since
    for a in range(2):
        tr.moved[i, j, a] += tr.cmd[i, j, a] * h
        tr.ring[slot, i, j, a] = tr.moved[i, j, a]
    new = o[_FIXES] > tr.fixes[i, j]
    tr.fixes[i, j] = o[_FIXES]
    return h, new


@compiled
def _moved_since(i, j, a, lag, tr, calls, dt):
    """Commanded displacement of vehicle (i, j) on axis a over the last ``lag`` seconds, up to this call.

    Calls come one step apart: the displacement at ``now - lag`` lies between
    the entries ``b`` and ``b - 1`` calls back, b = ceil(lag / dt); lags beyond
    the kept history are clamped to its oldest entry.
    """
    ring = tr.ring
    hist = ring.shape[0]
    steps = min(max(lag / dt, 0.0), min(calls, hist) - 1)
    back = int(math.ceil(steps - 1e-9))
    frac = back - steps  # of the step after the entry `back` calls back
    last = calls - 1
    older = ring[(last - back) % hist, i, j, a]
    newer = ring[(last - max(back - 1, 0)) % hist, i, j, a]
    return tr.moved[i, j, a] - (older + (newer - older) * frac)


@compiled
def _time_to_go(o, nominal, depth_m, min_tgo):
    """Estimated time to touchdown (s), at least the floor: the altimeter where it reads, else the nominal depth."""
    dive = o[_DIVE]
    zdot = max(dive, 0.05 * nominal) if dive > 0.0 else nominal
    alt = o[_ALT]
    remaining = alt if alt >= 0.0 else max(depth_m - o[_DEPTH], 0.0)
    return max(remaining / zdot, min_tgo)


@compiled
def _command(i, j, cx, cy, falling, vmax, tr, out):
    """The command flown (saturated at vmax; zero unless falling), kept for the next step and returned."""
    if not falling:
        cx, cy = 0.0, 0.0
    cx, cy, _ = saturate(cx, cy, vmax)
    tr.cmd[i, j, 0] = out[i, j, 0] = cx
    tr.cmd[i, j, 1] = out[i, j, 1] = cy


@compiled(nogil=True)
def _pursuit_act(obs, tr, slot, calls, tc, out):
    """One step of :class:`Pursuit` for every vehicle (in place)."""
    n, v = obs.shape[0], obs.shape[1]
    for i in range(n):
        for j in range(v):
            o = obs[i, j]
            _track(i, j, o, tr, slot)
            tgo = _time_to_go(o, tc.nominal[j], tc.depth, tc.min_tgo[j])
            cx, cy = 0.0, 0.0
            if o[_FIXES] > 0:
                cx = -(o[0] + _moved_since(i, j, 0, o[_AGE], tr, calls, tc.dt)) / tgo
                cy = -(o[1] + _moved_since(i, j, 1, o[_AGE], tr, calls, tc.dt)) / tgo
            _command(i, j, cx, cy, o[_SINCE] >= 0.0, tc.vmax[j], tr, out)


class KalmanFilter(NamedTuple):
    """The Kalman law's filter per (trial, vehicle, axis): estimates ``x`` (offset) and ``u`` (current) and
    their covariance ``pxx``, ``pxu``, ``puu`` (n, v, 2); fixes ``rejected`` by the gate and ``stale`` (older
    than the kept history) (n, v)."""

    x: np.ndarray
    u: np.ndarray
    pxx: np.ndarray
    pxu: np.ndarray
    puu: np.ndarray
    rejected: np.ndarray
    stale: np.ndarray


class KalmanModel(NamedTuple):
    """The Kalman law's process and measurement model: ``q_x`` (v,) white drift (m^2/s), ``tau_u`` (v,) the
    current's decorrelation time (s), ``walk2`` (v,) the current's random walk (m^2/s^3), ``ou2`` the OU
    current's variance, ``gate2`` (v,) the outlier gate squared, ``from_ship`` (v, 2) target minus the ship's
    planned position at the drop; the USBL's ``bearing`` sigma (rad), range sigma ``r0`` (m) and fraction
    ``rf``, and ``gps`` sigma (m)."""

    q_x: np.ndarray
    tau_u: np.ndarray
    walk2: np.ndarray
    ou2: float
    gate2: np.ndarray
    from_ship: np.ndarray
    bearing: float
    r0: float
    rf: float
    gps: float


class Kalman(_Tracker):
    """A Kalman filter per axis on the state (offset x, current u), then the time-to-go law.

    Process model over a step h, with the commanded velocity c: x' = x + (c + u) h + w,
    Var w = sigma_p^2 h (the scenario's white drift, current and sway);
    u' = a u + e, a = exp(-h / tau_u), Var e = sigma_u^2 (1 - a^2) + q h: the
    scenario's OU current as the vehicle meets it (tau_u from its correlation
    time and length at the dive rate), plus a random walk q =
    ``current_walk_mps_per_sqrt_s``^2 for what the scenario does not state
    (profiles, steady currents). The prior on u is N(0, sigma_u^2 +
    ``current_prior_sigma_mps``^2); on x, the release point's offset with
    ``initial_offset_sigma_m``.

    A fix of time of validity t_v, received at t, measures x(t_v) = x(t) - D -
    u (t - t_v), D the vehicle's own commanded displacement since t_v: the
    update uses H = [1, -(t - t_v)] (latency corrected; the process noise
    over the delay is neglected, seconds against the current's minutes). Its
    variance is the USBL model's at the fix's depth: the bearing noise
    through the geometry, sigma_alpha (d^2 + h^2) / d per axis, plus range
    noise, GPS and the slant range's fraction. Fixes whose squared normalised
    innovation, averaged over the two axes, exceeds ``outlier_gate_sigma``^2
    are rejected (outliers).

    Law: v = -x_hat / T - u_hat, which cancels the current and closes the
    offset over the time to go T (floored by ``min_time_to_go_s``, at least
    one step), saturated.
    """

    def __init__(self, spec: PolicySpec, trials: int, current_prior_sigma_mps: float | None = None,
                 current_walk_mps_per_sqrt_s: float | None = None, initial_offset_sigma_m: float | None = None,
                 outlier_gate_sigma: float | None = None, min_time_to_go_s: float | None = None):  # fmt: skip
        super().__init__(spec, trials, min_time_to_go_s)
        v = spec.vehicles

        def knob(value, name, default):
            return np.full(v, value, dtype=float) if value is not None else _gain(spec, name, default)

        prior_u = knob(current_prior_sigma_mps, "current_prior_sigma_mps", 0.1)
        self.walk2 = knob(current_walk_mps_per_sqrt_s, "current_walk_mps_per_sqrt_s", 0.0) ** 2
        sigma_x0 = knob(initial_offset_sigma_m, "initial_offset_sigma_m", 5.0)
        self.gate2 = knob(outlier_gate_sigma, "outlier_gate_sigma", 5.0) ** 2
        self.q_x = spec.process_sigma_m_per_sqrt_s**2
        self.ou2 = spec.current_sigma_mps**2
        # the OU field decorrelates in time (tau) and as the vehicle sinks through it (length / dive rate)
        if spec.current_sigma_mps > 0:
            self.tau_u = 1.0 / (1.0 / spec.current_tau_s + spec.plan_dive_mps / spec.current_length_m)
        else:
            self.tau_u = np.full(v, np.inf)
        shape = (trials, v, 2)
        self.x = np.broadcast_to(spec.release_m - spec.target_m, shape).copy()
        self.u = np.zeros(shape)
        self.pxx = np.broadcast_to((sigma_x0**2)[:, None], shape).copy()
        self.pxu = np.zeros(shape)
        self.puu = np.broadcast_to((self.ou2 + prior_u**2)[:, None], shape).copy()
        self.rejected = np.zeros((trials, v), dtype=np.int64)  # fixes failing the outlier gate
        self.stale = np.zeros((trials, v), dtype=np.int64)  # fixes older than the history (not used)

    def act(self, obs: np.ndarray) -> np.ndarray:
        obs, slot = self._begin(obs)
        out = np.empty(self.cmd.shape)
        s = self.spec
        kf = KalmanFilter(self.x, self.u, self.pxx, self.pxu, self.puu, self.rejected, self.stale)
        model = KalmanModel(self.q_x, self.tau_u, self.walk2, float(self.ou2), self.gate2, s.target_m - s.ship_at_drop_m,
                      float(s.bearing_sigma_rad), float(s.range_sigma_m), float(s.range_sigma_fraction),
                      float(s.gps_sigma_m))  # fmt: skip
        _kalman_act(obs, self._track(), kf, slot, self.calls, model, self._tgo(), out)
        return out


@compiled(nogil=True)
def _kalman_act(obs, tr, kf, slot, calls, model, tc, out):
    """One step of :class:`Kalman` for every vehicle (in place): account for the step, predict, update, command."""
    n, v = obs.shape[0], obs.shape[1]
    x, u, pxx, pxu, puu = kf.x, kf.u, kf.pxx, kf.pxu, kf.puu
    for i in range(n):
        for j in range(v):
            o = obs[i, j]
            h, new = _track(i, j, o, tr, slot)
            # predict: x' = x + (c + u) h, u' = a u; P = F P F' + Q with F = [[1, h], [0, a]]
            aa = math.exp(-h / model.tau_u[j])
            for a in range(2):
                x[i, j, a] += (tr.cmd[i, j, a] + u[i, j, a]) * h
                u[i, j, a] *= aa
                p_xx, p_xu, p_uu = pxx[i, j, a], pxu[i, j, a], puu[i, j, a]
                pxx[i, j, a] = p_xx + 2.0 * h * p_xu + h * h * p_uu + model.q_x[j] * h
                pxu[i, j, a] = aa * (p_xu + h * p_uu)
                puu[i, j, a] = aa * aa * p_uu + model.ou2 * (1.0 - aa * aa) + model.walk2[j] * h
            if new:
                _kalman_update(i, j, o, tr, kf, calls, model, tc.dt)
            # command: cancel the current, close the offset over the time to go
            tgo = _time_to_go(o, tc.nominal[j], tc.depth, tc.min_tgo[j])
            _command(i, j, -x[i, j, 0] / tgo - u[i, j, 0], -x[i, j, 1] / tgo - u[i, j, 1], o[_SINCE] >= 0.0,
                     tc.vmax[j], tr, out)  # fmt: skip


@compiled
def _kalman_update(i, j, o, tr, kf, calls, model, dt):
    """The delayed fix of vehicle (i, j): H = [1, -lag], latency carried by the vehicle's own displacement."""
    lag = o[_AGE]
    if lag > (tr.ring.shape[0] - 1) * dt:  # older than the kept displacement: cannot be carried forward
        kf.stale[i, j] += 1
        return
    d = max(o[_DEPTH] - o[_DIVE] * lag, 1.0)
    hx, hy = o[0] + model.from_ship[j, 0], o[1] + model.from_ship[j, 1]  # from the ship's planned position
    slant = math.sqrt(d * d + hx * hx + hy * hy)
    geom = (d, slant, lag)
    ix, sx, hpx0, hpu0 = _axis_innovation(i, j, 0, o[0], hx, geom, tr, kf, calls, (model, dt))
    iy, sy, hpx1, hpu1 = _axis_innovation(i, j, 1, o[1], hy, geom, tr, kf, calls, (model, dt))
    if ix * ix / sx + iy * iy / sy > 2.0 * model.gate2[j]:  # an outlier
        kf.rejected[i, j] += 1
        return
    _axis_update(i, j, 0, (ix, sx, hpx0, hpu0), kf)
    _axis_update(i, j, 1, (iy, sy, hpx1, hpu1), kf)


@compiled
def _axis_innovation(i, j, a, measured, ha, geom, tr, kf, calls, model_dt):
    """(innovation, its variance, (H P)_x, (H P)_u) of one axis: the USBL variance at the fix's depth.

    ``geom``: (depth at the fix, slant range from the ship, the fix's age); ``ha``: the offset on this axis
    from the ship's planned position; ``model_dt``: (the :class:`KalmanModel`, the step)."""
    model, dt = model_dt
    d, slant, lag = geom
    r = (model.bearing * (d * d + ha * ha) / d) ** 2 + ((model.r0 + model.rf * slant) * abs(ha) / slant) ** 2 \
        + model.gps * model.gps  # fmt: skip
    pred = kf.x[i, j, a] - _moved_since(i, j, a, lag, tr, calls, dt) - kf.u[i, j, a] * lag
    hp_x = kf.pxx[i, j, a] - lag * kf.pxu[i, j, a]
    hp_u = kf.pxu[i, j, a] - lag * kf.puu[i, j, a]
    return measured - pred, hp_x - lag * hp_u + r, hp_x, hp_u


@compiled
def _axis_update(i, j, a, innovation, kf):
    """The update of one axis from (innovation, its variance, (H P)_x, (H P)_u)."""
    innov, s, hp_x, hp_u = innovation
    kx, ku = hp_x / s, hp_u / s
    kf.x[i, j, a] += kx * innov
    kf.u[i, j, a] += ku * innov
    kf.pxx[i, j, a] -= kx * hp_x
    kf.pxu[i, j, a] -= kx * hp_u
    kf.puu[i, j, a] -= ku * hp_u


class Zero:
    """No steering (``none``)."""

    def __init__(self, spec: PolicySpec, trials: int):
        self.shape = (trials, spec.vehicles, 2)

    def act(self, obs: np.ndarray) -> np.ndarray:
        return np.zeros(self.shape)


#: The built-in policies by name (``fleet evaluate NAME``; a scenario law of the same name).
POLICIES: dict[str, PolicyFactory] = {
    "none": Zero,
    "proportional_angle": ProportionalAngle,
    "filtered": Filtered,
    "pursuit": Pursuit,
    "kalman": Kalman,
}


def resolve_policy(name: str) -> PolicyFactory:
    """A built-in name, or ``module:callable`` (a factory ``(spec, trials) -> policy`` with ``act``)."""
    if name in POLICIES:
        return POLICIES[name]
    if ":" not in name:
        known = ", ".join(sorted(POLICIES))
        raise ValueError(f"unknown policy {name!r}: use one of {known}, or module:callable")
    module, _, attr = name.partition(":")
    try:
        obj = importlib.import_module(module)
    except ImportError as exc:
        raise ValueError(f"policy {name!r}: cannot import module {module!r} ({exc})") from None
    for part in attr.split("."):
        if not hasattr(obj, part):
            raise ValueError(f"policy {name!r}: module {module!r} has no attribute {attr!r}")
        obj = getattr(obj, part)
    if not callable(obj):
        raise ValueError(f"policy {name!r} is not callable")
    return obj


def check_commands(cmd, shape: tuple[int, ...], who: str) -> np.ndarray:
    """A policy's output as a float array of ``shape``; a one-line error otherwise."""
    out = np.asarray(cmd, dtype=float)
    if out.shape != shape:
        raise ValueError(f"{who} returned commands of shape {out.shape}, expected {shape}")
    if not np.isfinite(out).all():
        raise ValueError(f"{who} returned NaN or infinite commands")
    return out


__all__ = ["POLICIES", "Filtered", "Kalman", "Policy", "PolicyFactory", "ProportionalAngle", "Pursuit", "Zero",
           "check_commands", "resolve_policy"]  # fmt: skip
