"""Control laws: ``Law``, where each law runs, and the one compiled implementation of the study's law.

Every law has one implementation. The study's proportional law (Eq. 3.6,
filtered: Eq. 3.14) is :func:`study_law`: the compiled kernel calls it for a
vehicle whose group's ``control.law`` is ``proportional_angle``, ``filtered`` or
``none``, and the policies ``proportional_angle`` and ``filtered``
(``fleet.guidance.policies``) call the same function on the observation, so a
policy and the built-in law give the same commands (tested to 1e-9 m). The
angle it acts on is the vehicle's ``held_rad``, set by :func:`hold_angle`
(the held fix's offset seen at a depth, :func:`held_angle`) and shown in the
observation: under ``thesis_hold`` once per fix at the fix's depth and then
held, as the study holds its measurement between fixes (MODELS 3.1, docs/models.md);
under the channel timings after every step at the vehicle's depth, since the
vehicle knows its depth and holds the ship's offset, not an angle
(docs/decisions/0007).

Each member of ``Law`` says where its commands come from (``Law.source``):
``kernel`` (the compiled :func:`command`), ``caller`` (``engine.step``'s
commands), ``policy`` (a policy stepped from Python) or ``camera`` (the camera
laws, which set fin deflections). A new law must name its source; a
``kernel`` law needs a branch in :func:`command` (a test checks every one
steers).
"""

from __future__ import annotations

import math

from fleet.engine.constants import THESIS_FILTER_TAU_S
from fleet.engine.jit import compiled
from fleet.engine.modes import ModeEnum
from fleet.physics.acoustics.usbl import true_angle

#: Where a law's commands come from (``Law.source``).
SOURCES = ("kernel", "caller", "policy", "camera")


class Law(ModeEnum):
    """Control laws; each member is ``name = code, description, source`` (:data:`SOURCES`)."""

    def __new__(cls, value: int, doc: str, source: str):
        if source not in SOURCES:
            raise ValueError(f"law {value}: source {source!r} is not one of {SOURCES}")
        obj = int.__new__(cls, value)
        obj._value_ = value
        obj.doc = doc
        obj.source = source
        return obj

    none = 0, "no steering (tracking only)", "kernel"
    proportional_angle = (
        1,
        "lateral velocity = -K * alpha * the planned dive rate, alpha the held fix's angle from above the "
        "target: under thesis_hold measured at the fix and held, as the study holds it; under the channel "
        "timings seen at the vehicle's depth (Eq. 3.6; the study's K alpha zdot_ref)",
        "kernel",
    )
    filtered = (
        2,
        "proportional_angle on the low-pass filtered angle (Eq. 3.14): filter_tau_s, or the study's 26.6 s "
        "when it is 0",
        "kernel",
    )
    external = (
        3,
        "the caller's commands (fleet.engine.step(..., commands=...) or the multi-agent environment) set "
        "the commanded lateral velocity each step, saturated by max_lateral_speed_mps",
        "caller",
    )
    pursuit = (
        4,
        "the held fix carried forward by the vehicle's own commands, steered to zero over the time to go "
        "(a policy stepped from Python, fleet.guidance.policies; docs/controllers.md)",
        "policy",
    )
    kalman = (
        5,
        "a Kalman filter on (offset, current) per axis from the delayed, time-stamped fixes, then the "
        "time-to-go law (a policy stepped from Python, fleet.guidance.policies; docs/controllers.md)",
        "policy",
    )
    camera_pursuit = (
        6,
        "dynamic glider: fin deflection = sign(G) K zeta, zeta the angle between the body's axis and a target "
        "seen by its nose camera, G the body's lateral answer to a fin (the sign that steers toward the "
        "target; the pool prototype's law, section 4.6; fleet.guidance.camera_law)",
        "camera",
    )
    camera_offset = (
        7,
        "dynamic glider: the camera's angle plus the body's tilt give the offset from the target at the "
        "altitude; the fins lean the body to close it over offset_time_s, then hold it vertical (section 4.6.1)",
        "camera",
    )

    @classmethod
    def of_source(cls, *sources: str) -> tuple[str, ...]:
        """Names of the laws whose commands come from these sources."""
        return tuple(m.name for m in cls if m.source in sources)

    @classmethod
    def commanded(cls) -> tuple[int, ...]:
        """Codes of the laws whose commands come into the step (the caller's, a policy's, a camera law's)."""
        return tuple(int(m) for m in cls if m.source != "kernel")

    @classmethod
    def cameras(cls) -> tuple[str, ...]:
        """The laws that steer a dynamic glider's fins from its camera (stepped from Python)."""
        return cls.of_source("camera")

    @classmethod
    def policies(cls) -> tuple[str, ...]:
        """The laws run as policies stepped from Python (fleet.guidance.policies.POLICIES)."""
        return cls.of_source("policy")


@compiled
def low_pass(filtered: float, measured: float, kf: float) -> float:
    """First-order filter, Eq. 3.14: (1 - Kf) a_f + Kf a_m (Kf = 1: no filter)."""
    return (1.0 - kf) * filtered + kf * measured


def filter_coefficient(tau_s: float, dt_s: float) -> float:
    """Kf = dt / (tau + dt); 1 when tau = 0 (filter off)."""
    return dt_s / (tau_s + dt_s)


def filter_tau(control) -> float:
    """The low-pass time constant a group's law uses (s): its filter_tau_s, or the study's for ``filtered``."""
    if control.law == Law.filtered.name and control.filter_tau_s == 0.0:
        return THESIS_FILTER_TAU_S
    return control.filter_tau_s


@compiled
def command(law: int, gain: float, angle_rad: float, ref_speed_mps: float) -> float:
    """Commanded lateral velocity on one axis from a kernel law (m/s).

    proportional_angle and filtered: -K * alpha * zdot_ref (Eq. 3.6); none: 0.
    """
    if law == Law.proportional_angle or law == Law.filtered:
        return -gain * angle_rad * ref_speed_mps
    return 0.0


@compiled(inline=True)
def held_angle(off_x: float, off_y: float, fixes: int, depth_m: float) -> tuple[float, float]:
    """The angles (x, y, rad) of the held fix's offset (m, from the vehicle's target) seen at depth ``depth_m``.

    The one held estimate of every law and fix timing: zero before the first fix.
    """
    if fixes > 0:
        return true_angle(off_x, depth_m), true_angle(off_y, depth_m)
    return 0.0, 0.0


@compiled(inline=True)
def hold_angle(r, depth_m):
    """Vehicle record r's ``held_rad``: its held fix, a channel's offset (``fix_base_m``), seen at ``depth_m``."""
    ax, ay = held_angle(r.fix_base_m[0], r.fix_base_m[1], r.fixes, depth_m)
    r.held_rad[0] = ax
    r.held_rad[1] = ay


@compiled(inline=True)
def study_law(lp, filt, ax, ay):
    """(vx, vy) m/s before saturation: the study's law on the held angle, low-pass filtered (Eq. 3.6, 3.14).

    ``lp``: a record with the law's ``law`` code, ``gain`` (1/rad), ``kf`` (the
    filter's coefficient) and ``plan_dive_mps`` (the planned dive rate: the
    study's zdot_ref); ``filt`` (2,): the filtered angles, updated in place;
    (``ax``, ``ay``): the held angle (rad, the vehicle's ``held_rad``: :func:`hold_angle`).
    """
    fx = low_pass(filt[0], ax, lp.kf)
    fy = low_pass(filt[1], ay, lp.kf)
    filt[0] = fx
    filt[1] = fy
    ref = lp.plan_dive_mps
    return command(lp.law, lp.gain, fx, ref), command(lp.law, lp.gain, fy, ref)


@compiled
def saturate(vx: float, vy: float, vmax: float) -> tuple[float, float, float]:
    """Limit the horizontal speed's magnitude to ``vmax``; return (vx, vy, speed^2).

    The square root is taken only when the speed saturates (hot path).
    """
    speed2 = vx * vx + vy * vy
    if speed2 > vmax * vmax:
        s = vmax / math.sqrt(speed2)
        return vx * s, vy * s, vmax * vmax
    return vx, vy, speed2
