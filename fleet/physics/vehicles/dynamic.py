"""The dynamic model (docs/models/dynamic.md): the vertical glider, or a lander, as a rigid body in water.

The study states it in the plane (Eq. 3.17-3.20); here it is in three
dimensions. State per vehicle (``fleet.engine.state.VEHICLE``): the velocity of the
centre of mass over the ground ``body_vel_mps`` (3: east, north, down), the
unit vector of the body's axis toward the nose ``body_axis`` (3), the angular
velocity ``body_rate_rps`` (3, kept perpendicular to the axis: an
axisymmetric body with cruciform fins and no roll, so the fins' planes are the
vertical planes through the axis that hold east and north), the two fin
pairs' deflections ``fin_rad`` (2) and the inner loop's integral ``fin_int``
(2). The kernel's reference point (``pos_m``, ``depth_m``) is the nose, the
body's lowest point; the centre of mass is ``nose_m`` behind it along the axis.

Forces, all from the velocity relative to the water (the resolved current:
the shared field and the profile; the white-noise part stays a displacement,
as in the kinematic models):

* weight at the centre of mass and buoyancy rho V g at the centre of
  buoyancy, ``cb_m`` above it along the axis (the righting moment
  rho V g R1 sin(tilt));
* added mass along and across the axis (the panel method on the body's mesh, or the scenario's
  coefficients of Lamb's spheroid: ``fleet.physics.vehicles.bodies``) and added inertia about a transverse axis
  (``fleet.physics.vehicles.hydrostatics``), in Kirchhoff's form: the body and the
  water it carries, P = m11 v_a e + m22 v_n, change by the external forces,
  and the fluid's moment on the body is P x v (the Munk moment,
  (m22 - m11) v_a (v_n x e));
* the hull's axial drag 1/2 rho A_o C_D |v_a| v_a, its potential lift
  (slender-body theory's normal force 1/2 rho A_o C_Na |v_a| v_n, C_Na = 2,
  at the centre of mass: the potential moment is the Munk moment's) and its
  viscous crossflow force 1/2 rho A_p C_dc |v_n| v_n (Allen & Perkins 1951)
  at the side projection's centroid;
* each fin pair's lift and drag from NACA-0020 data (``fleet.physics.vehicles.foils``)
  at the tail, ``fin_arm_m`` behind the centre of mass, from the flow it
  meets there (the body's velocity plus its rotation), each pair's deflection
  driven by a servo: a first-order lag toward the saturated command, limited
  in rate. A positive deflection of the east pair turns the nose east.

Integration: classical Runge-Kutta of order 4 on (position, velocity, axis,
rate) in ``substeps`` equal sub-steps of the engine step; the servo's lag is
exact over each sub-step (an exponential, then the rate limit) and the fins
act at the sub-step's mean deflection. The axis is renormalised and the rate
made perpendicular to it after every sub-step.

Guidance (the inner loop, :func:`inner_loop`): a built-in law or a caller
commands a lateral velocity through the water (vx, vy), as for the kinematic
models. How a body answers a fin depends on it: the study's prototype is
held so stiffly upright by its righting moment that the fin's own side force
moves it, the nose turning slightly the other way (a positive deflection
moves it west). So the inner loop is built on the body's measured answer:
G, its steady lateral velocity per radian of fin (:func:`trim`, at
construction), and sets delta = (vc + kp (vc - v) + integral) / G - kd
(tilt rate) at every sub-step. Without the inner loop (``inner_loop``
False) the commands are the two pairs' deflections themselves (rad; the
camera laws, or an environment's agent).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from fleet.engine.jit import compiled
from fleet.engine.state import record_dtype
from fleet.physics.landing import turn_offset
from fleet.physics.vehicles.foils import fin_coefficients

#: The fin's (cl, cd) tabulated over 0-180 degrees of incidence at this many equal steps (0.25 degrees; its
#: curve, fleet.physics.vehicles.foils.fin_coefficients, is piecewise smooth on 1-degree nodes, and the table is read
#: without a search: docs/models/dynamic.md gives the largest difference)
FIN_TABLE_N = 721
_FIN_STEP = math.pi / (FIN_TABLE_N - 1)


#: Most points of a body's convex hull the record keeps (its vertices relative to the reference point, in
#: the mesh's frame, z up): the study's glider has 112, a lander frame 48, one with legs 57.
HULL_N = 128


#: Per-vehicle constants of the dynamic model, a structured array (v,) (SI units; built by
#: :func:`dynamic_record`): net_weight_n (m - rho V) g and buoyancy_n rho V g; rho; m_axial_kg,
#: m_lateral_kg the mass with the water carried along and across the axis; inertia_kg_m2 with the water's;
#: cb_m (R1), fin_arm_m (R2), nose_m (centre of mass to nose); the hull's area_frontal_m2, cd_axial,
#: cn_alpha, area_side_m2, cd_cross and side_at_m (its side centroid ahead of the centre of mass); the fins'
#: fin_area_m2 (a pair), fin_aspect, fin_sweep_rad and their table fin_cl, fin_cd; the servo's tau, rate and
#: limit; the inner loop's ref_dive_mps, max_tilt_rad, ff (G, the body's steady lateral velocity per rad of
#: fin), kp, kd_s, int_tau_s and inner_max_rad (the useful deflection); substep_s; inner_loop (commands are
#: lateral velocities), steer (the fins may move), dynamic (the vehicle is of this model); hull_m (HULL_N, 3)
#: and hull_n: the body's convex hull points relative to its reference point (how far a turned body reaches
#: below it, :func:`reach_below`).
DYNAMIC_PARAMS = record_dtype(
    ("net_weight_n", "f8"), ("buoyancy_n", "f8"), ("rho", "f8"),
    ("m_axial_kg", "f8"), ("m_lateral_kg", "f8"), ("inertia_kg_m2", "f8"),
    ("cb_m", "f8"), ("fin_arm_m", "f8"), ("nose_m", "f8"),
    ("area_frontal_m2", "f8"), ("cd_axial", "f8"), ("cn_alpha", "f8"), ("area_side_m2", "f8"), ("cd_cross", "f8"), ("side_at_m", "f8"),
    ("fin_area_m2", "f8"), ("fin_aspect", "f8"), ("fin_sweep_rad", "f8"),
    ("servo_tau_s", "f8"), ("servo_rate_rps", "f8"), ("servo_max_rad", "f8"),
    ("ref_dive_mps", "f8"), ("max_tilt_rad", "f8"), ("ff", "f8"), ("kp", "f8"), ("kd_s", "f8"), ("int_tau_s", "f8"),
    ("inner_max_rad", "f8"), ("substep_s", "f8"), ("inner_loop", "?"), ("steer", "?"), ("dynamic", "?"),
    ("fin_cl", "f8", (FIN_TABLE_N,)), ("fin_cd", "f8", (FIN_TABLE_N,)),
    ("hull_m", "f8", (HULL_N, 3)), ("hull_n", "i8"),
)  # fmt: skip


@compiled(inline=True)
def lateral_axes(ex, ey, ez):
    """The fin planes' lateral unit vectors b1 (toward east) and b2 = e x b1 (toward north) for axis e."""
    d = ex  # east . e
    b1x, b1y, b1z = 1.0 - d * ex, -d * ey, -d * ez
    nb = math.sqrt(b1x * b1x + b1y * b1y + b1z * b1z)
    b1x, b1y, b1z = b1x / nb, b1y / nb, b1z / nb
    return b1x, b1y, b1z, ey * b1z - ez * b1y, ez * b1x - ex * b1z, ex * b1y - ey * b1x


@compiled(inline=True)
def fin_lookup(dp, alpha):
    """The fin's (cl, cd) at incidence alpha (rad, any value) from its table (cl odd, cd even in alpha)."""
    if alpha > math.pi or alpha <= -math.pi:
        alpha = (alpha + math.pi) % (2.0 * math.pi) - math.pi
    sign = 1.0
    if alpha < 0.0:
        sign = -1.0
        alpha = -alpha
    x = alpha / _FIN_STEP
    i = int(x)
    if i >= FIN_TABLE_N - 1:
        i = FIN_TABLE_N - 2
    t = x - i
    cl = dp.fin_cl[i] + t * (dp.fin_cl[i + 1] - dp.fin_cl[i])
    cd = dp.fin_cd[i] + t * (dp.fin_cd[i + 1] - dp.fin_cd[i])
    return sign * cl, cd


def fin_table(aspect: float, sweep_rad: float) -> tuple[np.ndarray, np.ndarray]:
    """(cl, cd) of the fin at the FIN_TABLE_N incidences 0 ... pi."""
    cl, cd = np.empty(FIN_TABLE_N), np.empty(FIN_TABLE_N)
    for k in range(FIN_TABLE_N):
        cl[k], cd[k] = fin_coefficients(k * _FIN_STEP, aspect, sweep_rad)
    return cl, cd


class Body(NamedTuple):
    """The dynamic state the RK4 integrates: the centre of mass's velocity (ux, uy, uz, m/s, over the ground,
    z down), the axis toward the nose (ex, ey, ez, a unit vector) and the angular velocity (wx, wy, wz, rad/s)."""

    ux: float
    uy: float
    uz: float
    ex: float
    ey: float
    ez: float
    wx: float
    wy: float
    wz: float


class Rates(NamedTuple):
    """Time derivatives of a :class:`Body`: velocity (vx, vy, vz: the position's), acceleration (ax, ay, az),
    the axis's rate (dex, dey, dez) and the angular acceleration (alx, aly, alz)."""

    vx: float
    vy: float
    vz: float
    ax: float
    ay: float
    az: float
    dex: float
    dey: float
    dez: float
    alx: float
    aly: float
    alz: float


@compiled(inline=True)
def stepped(b, k, h):
    """The body b moved along the rates k for h s (an RK4 stage)."""
    return Body(b.ux + h * k.ax, b.uy + h * k.ay, b.uz + h * k.az, b.ex + h * k.dex, b.ey + h * k.dey, b.ez + h * k.dez,
                b.wx + h * k.alx, b.wy + h * k.aly, b.wz + h * k.alz)  # fmt: skip


@compiled
def _fin_pair(dp, q2, flow, delta, b, e):
    """Force (3) of one fin pair meeting the local flow (``flow``: its axial and lateral parts along the
    pair's lateral unit vector ``b`` (3), the axis ``e`` (3)) at deflection delta."""
    a, s = flow
    bx, by, bz = b
    ex, ey, ez = e
    v2 = a * a + s * s
    if v2 <= 0.0:
        return 0.0, 0.0, 0.0
    vm = math.sqrt(v2)
    beta = math.atan2(s, a)
    cl, cd = fin_lookup(dp, beta + delta)
    qs = q2 * v2 * dp.fin_area_m2
    cb, sb = a / vm, s / vm
    # lift along the normal to the flow (-sin b e + cos b b), drag along the flow (cos b e + sin b b), opposed
    fe = -qs * (-cl * sb + cd * cb)
    fb = -qs * (cl * cb + cd * sb)
    return fe * ex + fb * bx, fe * ey + fb * by, fe * ez + fb * bz


@compiled
def derivatives(dp, cu, cv, d1, d2, body):
    """The :class:`Rates` of ``body`` (a :class:`Body`) in the water moving at (cu, cv), fins at (d1, d2) rad."""
    ux, uy, uz, ex, ey, ez, wx, wy, wz = body
    rho = dp.rho
    q2 = 0.5 * rho
    # velocity relative to the water and its axial and normal parts
    rx, ry, rz = ux - cu, uy - cv, uz
    va = rx * ex + ry * ey + rz * ez
    nx, ny, nz = rx - va * ex, ry - va * ey, rz - va * ez
    # external forces (z down): net weight; hull axial drag
    fx, fy, fz = 0.0, 0.0, dp.net_weight_n
    fa = -q2 * dp.area_frontal_m2 * dp.cd_axial * abs(va) * va
    fx += fa * ex
    fy += fa * ey
    fz += fa * ez
    # the hull's potential lift, slender-body theory's C_N = C_Na sin(a) cos(a) on the base area, at the centre
    # of mass (the potential moment is the Munk moment below)
    fl = -q2 * dp.area_frontal_m2 * dp.cn_alpha * abs(va)
    fx += fl * nx
    fy += fl * ny
    fz += fl * nz
    # moments about the centre of mass: buoyancy at cb_m behind it (toward the tail): (-R1 e) x (-B z)
    k = dp.cb_m * dp.buoyancy_n
    mx, my, mz = k * ey, -k * ex, 0.0
    # hull crossflow at its side centroid (side_at_m ahead of the centre of mass), with the rotation's share
    xs = dp.side_at_m
    px = nx + (wy * ez - wz * ey) * xs
    py = ny + (wz * ex - wx * ez) * xs
    pz = nz + (wx * ey - wy * ex) * xs
    pa = px * ex + py * ey + pz * ez
    px, py, pz = px - pa * ex, py - pa * ey, pz - pa * ez
    pm = math.sqrt(px * px + py * py + pz * pz)
    c = -q2 * dp.area_side_m2 * dp.cd_cross * pm
    cx, cy, cz = c * px, c * py, c * pz
    fx += cx
    fy += cy
    fz += cz
    mx += xs * (ey * cz - ez * cy)
    my += xs * (ez * cx - ex * cz)
    mz += xs * (ex * cy - ey * cx)
    # fins at the tail: the flow there is the body's plus its rotation's, (w x (-R2 e))
    if dp.fin_area_m2 > 0.0:
        r2 = dp.fin_arm_m
        tx = rx - (wy * ez - wz * ey) * r2
        ty = ry - (wz * ex - wx * ez) * r2
        tz = rz - (wx * ey - wy * ex) * r2
        a = tx * ex + ty * ey + tz * ez
        b1x, b1y, b1z, b2x, b2y, b2z = lateral_axes(ex, ey, ez)
        e = (ex, ey, ez)
        gx, gy, gz = _fin_pair(dp, q2, (a, tx * b1x + ty * b1y + tz * b1z), d1, (b1x, b1y, b1z), e)
        hx, hy, hz = _fin_pair(dp, q2, (a, tx * b2x + ty * b2y + tz * b2z), d2, (b2x, b2y, b2z), e)
        gx += hx
        gy += hy
        gz += hz
        fx += gx
        fy += gy
        fz += gz
        mx -= r2 * (ey * gz - ez * gy)
        my -= r2 * (ez * gx - ex * gz)
        mz -= r2 * (ex * gy - ey * gx)
    # the fluid's moment P x v (the Munk moment): (m22 - m11) v_a (v_n x e)
    dm = dp.m_lateral_kg - dp.m_axial_kg
    mx += dm * va * (ny * ez - nz * ey)
    my += dm * va * (nz * ex - nx * ez)
    mz += dm * va * (nx * ey - ny * ex)
    # axis rate e' = w x e
    dex = wy * ez - wz * ey
    dey = wz * ex - wx * ez
    dez = wx * ey - wy * ex
    # d/dt (M v) = F with M = m_a e e' + m_l (1 - e e'): M v' = F - (m_a - m_l) (e' v_a + e (e'.v))
    edv = dex * rx + dey * ry + dez * rz
    gx = fx + dm * (dex * va + ex * edv)
    gy = fy + dm * (dey * va + ey * edv)
    gz = fz + dm * (dez * va + ez * edv)
    ga = gx * ex + gy * ey + gz * ez
    inv_l = 1.0 / dp.m_lateral_kg
    sa = ga / dp.m_axial_kg - ga * inv_l
    ax, ay, az = gx * inv_l + sa * ex, gy * inv_l + sa * ey, gz * inv_l + sa * ez
    # angular: no roll, the moment's part across the axis
    ma = mx * ex + my * ey + mz * ez
    inv_i = 1.0 / dp.inertia_kg_m2
    return Rates(ux, uy, uz, ax, ay, az, dex, dey, dez,
                 (mx - ma * ex) * inv_i, (my - ma * ey) * inv_i, (mz - ma * ez) * inv_i)  # fmt: skip




@compiled(inline=True)
def servo(dp, delta, command, h, decay, mean):
    """(deflection after h s, mean deflection over them): a first-order lag toward the saturated command
    (``decay`` = exp(-h / tau) and ``mean`` = (tau / h)(1 - decay), both 0 without a lag: the lag's exact
    end and mean), no faster than the servo's rate (then a ramp, whose mean is its midpoint)."""
    lim = dp.servo_max_rad
    target = min(max(command, -lim), lim)
    new = target + (delta - target) * decay
    reach = dp.servo_rate_rps * h
    if new > delta + reach or new < delta - reach:
        new = min(max(new, delta - reach), delta + reach)
        return new, 0.5 * (delta + new)
    return new, target + (delta - target) * mean


@compiled(inline=True)
def inner_loop(dp, vc, v, rate, integ, h):
    """One pair's commanded deflection (rad) and its integral after h s: the inner loop on one axis.

    ``vc`` the commanded lateral velocity through the water, ``v`` the
    body's, ``rate`` the rate of the axis's component on this axis (its
    tilt rate), ``integ`` the integral of the velocity error over int_tau_s
    (m/s), bounded at max_tilt_rad times the dive rate. The
    deflection is the trim that gives vc in steady descent (vc / G, G the
    body's steady lateral velocity per radian of fin, :func:`trim_gain`),
    plus proportional and integral action on the velocity error in the same
    units, minus damping of the tilt rate.
    """
    err = vc - v
    if dp.int_tau_s > 0.0:
        integ += err * h / dp.int_tau_s
        lim = dp.max_tilt_rad * dp.ref_dive_mps  # the integral may hold at most the largest lateral speed
        integ = min(max(integ, -lim), lim)
    lim = dp.inner_max_rad
    return min(max((vc + dp.kp * err + integ) / dp.ff - dp.kd_s * rate, -lim), lim), integ


@compiled
def integrate(dp, r, cu, cv, c1, c2, inner, span, substeps):
    """Advance vehicle record r's body by ``span`` s in ``substeps`` RK4 sub-steps.

    (c1, c2): with ``inner``, the commanded lateral velocity through the
    water (east, north; the inner loop turns it into deflections at every
    sub-step); without, the two pairs' commanded deflections (rad).

    Returns the nose's displacement (east, north, down) over the span. The
    record's body fields are updated; its position fields are not (the
    kernel moves the reference point, with the step's noise).
    """
    h = span / substeps
    nose = dp.nose_m
    ux, uy, uz = r.body_vel_mps[0], r.body_vel_mps[1], r.body_vel_mps[2]
    ex, ey, ez = r.body_axis[0], r.body_axis[1], r.body_axis[2]
    wx, wy, wz = r.body_rate_rps[0], r.body_rate_rps[1], r.body_rate_rps[2]
    d1, d2 = r.fin_rad[0], r.fin_rad[1]
    i1, i2 = r.fin_int[0], r.fin_int[1]
    e0x, e0y, e0z = ex, ey, ez
    px = py = pz = 0.0  # the centre of mass's displacement
    decay = mean = 0.0
    if dp.servo_tau_s > 0.0:
        decay = math.exp(-h / dp.servo_tau_s)
        mean = dp.servo_tau_s / h * (1.0 - decay)
    for _ in range(substeps):
        if inner:  # e' = w x e: the tilt components' rates
            f1, i1 = inner_loop(dp, c1, ux - cu, wy * ez - wz * ey, i1, h)
            f2, i2 = inner_loop(dp, c2, uy - cv, wz * ex - wx * ez, i2, h)
        else:
            f1, f2 = c1, c2
        d1, m1 = servo(dp, d1, f1, h, decay, mean)
        d2, m2 = servo(dp, d2, f2, h, decay, mean)
        b = Body(ux, uy, uz, ex, ey, ez, wx, wy, wz)
        k1 = derivatives(dp, cu, cv, m1, m2, b)
        hh = 0.5 * h
        k2 = derivatives(dp, cu, cv, m1, m2, stepped(b, k1, hh))
        k3 = derivatives(dp, cu, cv, m1, m2, stepped(b, k2, hh))
        k4 = derivatives(dp, cu, cv, m1, m2, stepped(b, k3, h))
        s6 = h / 6.0
        px += s6 * (k1.vx + 2.0 * k2.vx + 2.0 * k3.vx + k4.vx)
        py += s6 * (k1.vy + 2.0 * k2.vy + 2.0 * k3.vy + k4.vy)
        pz += s6 * (k1.vz + 2.0 * k2.vz + 2.0 * k3.vz + k4.vz)
        ux += s6 * (k1.ax + 2.0 * k2.ax + 2.0 * k3.ax + k4.ax)
        uy += s6 * (k1.ay + 2.0 * k2.ay + 2.0 * k3.ay + k4.ay)
        uz += s6 * (k1.az + 2.0 * k2.az + 2.0 * k3.az + k4.az)
        ex += s6 * (k1.dex + 2.0 * k2.dex + 2.0 * k3.dex + k4.dex)
        ey += s6 * (k1.dey + 2.0 * k2.dey + 2.0 * k3.dey + k4.dey)
        ez += s6 * (k1.dez + 2.0 * k2.dez + 2.0 * k3.dez + k4.dez)
        wx += s6 * (k1.alx + 2.0 * k2.alx + 2.0 * k3.alx + k4.alx)
        wy += s6 * (k1.aly + 2.0 * k2.aly + 2.0 * k3.aly + k4.aly)
        wz += s6 * (k1.alz + 2.0 * k2.alz + 2.0 * k3.alz + k4.alz)
        ne = math.sqrt(ex * ex + ey * ey + ez * ez)
        ex, ey, ez = ex / ne, ey / ne, ez / ne
        wa = wx * ex + wy * ey + wz * ez
        wx, wy, wz = wx - wa * ex, wy - wa * ey, wz - wa * ez
    r.body_vel_mps[0], r.body_vel_mps[1], r.body_vel_mps[2] = ux, uy, uz
    r.body_axis[0], r.body_axis[1], r.body_axis[2] = ex, ey, ez
    r.body_rate_rps[0], r.body_rate_rps[1], r.body_rate_rps[2] = wx, wy, wz
    r.fin_rad[0], r.fin_rad[1] = d1, d2
    r.fin_int[0], r.fin_int[1] = i1, i2
    return px + nose * (ex - e0x), py + nose * (ey - e0y), pz + nose * (ez - e0z)


@compiled(inline=True)
def reach_below(dp, turn):
    """How far the body's lowest point lies below its reference point (m, >= 0) with the body turned by
    ``turn`` (fleet.physics.landing.Turn): the deepest of its convex hull's points."""
    drop = 0.0
    for q in range(dp.hull_n):
        _, _, z = turn_offset(turn, dp.hull_m[q, 0], dp.hull_m[q, 1], dp.hull_m[q, 2])
        drop = max(drop, -z)
    return drop


@compiled(inline=True)
def substeps_of(dp, span):
    """Sub-steps for a span of s (at least one, none longer than ``substep_s``)."""
    return max(1, int(math.ceil(span / dp.substep_s - 1e-9)))


class Saved(NamedTuple):
    """The body fields a step may need to restore (a touchdown inside the step is re-integrated to it)."""

    body: Body
    d1: float
    d2: float
    i1: float
    i2: float


@compiled(inline=True)
def save_body(r):
    """Vehicle record r's :class:`Saved` body fields."""
    return Saved(Body(r.body_vel_mps[0], r.body_vel_mps[1], r.body_vel_mps[2], r.body_axis[0], r.body_axis[1],
                      r.body_axis[2], r.body_rate_rps[0], r.body_rate_rps[1], r.body_rate_rps[2]),
                 r.fin_rad[0], r.fin_rad[1], r.fin_int[0], r.fin_int[1])  # fmt: skip


@compiled(inline=True)
def restore_body(r, saved):
    """Put :func:`save_body`'s fields back into vehicle record r."""
    b = saved.body
    r.body_vel_mps[0], r.body_vel_mps[1], r.body_vel_mps[2] = b.ux, b.uy, b.uz
    r.body_axis[0], r.body_axis[1], r.body_axis[2] = b.ex, b.ey, b.ez
    r.body_rate_rps[0], r.body_rate_rps[1], r.body_rate_rps[2] = b.wx, b.wy, b.wz
    r.fin_rad[0], r.fin_rad[1] = saved.d1, saved.d2
    r.fin_int[0], r.fin_int[1] = saved.i1, saved.i2
