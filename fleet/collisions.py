"""Collision checks: a compiled broad phase on swept bounding spheres, python-fcl narrow phase.

Broad phase (:func:`broad_phase`, compiled, called inside the engine's step):
for each trial and pair of vehicles in the water or on the bottom, the
relative motion over the step is linear, so the closest approach of the two
centres over the step is found exactly; a pair whose closest approach is
under the sum of the bounding radii is a candidate, with the time fraction of
closest approach. Motion within the step is therefore swept: bodies that pass
through each other between steps are still caught.

Narrow phase (:class:`NarrowPhase`): python-fcl decides each candidate with the
bodies' BVH meshes placed at the time of closest approach (and the step's
two ends). The kinematic models carry no attitude: bodies stay upright.

Positions are 3-D in the local frame with z up (z = -depth).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

#: columns of a candidate row: trial, pair, time fraction of closest approach, the step,
#: both bodies' positions (x, y, z) at the step's start and end, whether each was landed
(CAND_TRIAL, CAND_A, CAND_B, CAND_TAU, CAND_STEP, CAND_A0, CAND_A1, CAND_B0, CAND_B1,
 CAND_LANDED_A, CAND_LANDED_B) = (0, 1, 2, 3, 4, 5, 8, 11, 14, 17, 18)  # fmt: skip
N_CAND = 19


@njit(cache=True)
def closest_approach(ax0, ay0, az0, ax1, ay1, az1, bx0, by0, bz0, bx1, by1, bz1):
    """(distance, tau) of the closest approach of two points moving linearly over tau in [0, 1]."""
    rx, ry, rz = bx0 - ax0, by0 - ay0, bz0 - az0
    vx = (bx1 - bx0) - (ax1 - ax0)
    vy = (by1 - by0) - (ay1 - ay0)
    vz = (bz1 - bz0) - (az1 - az0)
    vv = vx * vx + vy * vy + vz * vz
    tau = 0.0
    if vv > 0.0:
        tau = min(1.0, max(0.0, -(rx * vx + ry * vy + rz * vz) / vv))
    dx, dy, dz = rx + tau * vx, ry + tau * vy, rz + tau * vz
    return math.sqrt(dx * dx + dy * dy + dz * dz), tau


@njit(cache=True)
def broad_phase(pos0, pos1, depth0, depth1, radius, status, landing_time, t, k, order, out, start):
    """Append this step's candidate pairs to ``out`` (m, N_CAND) from row ``start``.

    Returns the new row count (rows past m are counted, not stored). Each row
    keeps the poses the narrow phase needs, so candidates of many steps can be
    decided at once (``k`` is the step's number).

    pos0/pos1 (n, v, 2), depth0/depth1 (n, v): positions at the step's start
    and end; radius (v,): bounding radii; status (n, v): PENDING (3) vehicles
    are on deck and skipped, as are pairs that were both on the bottom before
    time t (checked when the later one landed). ``order`` (n, v) keeps each
    trial's vehicles sorted by depth (insertion sort: they move little per
    step), so only neighbours in depth are compared (sweep and prune).
    """
    n, v = depth1.shape
    m = out.shape[0]
    count = start
    reach_max = 2.0 * np.max(radius)
    for i in range(n):
        o = order[i]
        for q in range(1, v):  # insertion sort by depth at the step's end
            key = o[q]
            r = q - 1
            while r >= 0 and depth1[i, o[r]] > depth1[i, key]:
                o[r + 1] = o[r]
                r -= 1
            o[r + 1] = key
        for qa in range(v):
            a = o[qa]
            if status[i, a] == 3:
                continue
            za0, za1 = -depth0[i, a], -depth1[i, a]
            move_a = abs(depth1[i, a] - depth0[i, a])
            for qb in range(qa + 1, v):
                b = o[qb]
                gap = depth1[i, b] - depth1[i, a]
                if gap > reach_max + move_a + abs(depth1[i, b] - depth0[i, b]) + 2.0:
                    break  # sorted: every later one is deeper still
                if status[i, b] == 3:
                    continue
                if status[i, a] == 1 and status[i, b] == 1 and landing_time[i, a] < t and landing_time[i, b] < t:
                    continue
                reach = radius[a] + radius[b]
                zb0, zb1 = -depth0[i, b], -depth1[i, b]
                if min(za0, za1) - max(zb0, zb1) > reach or min(zb0, zb1) - max(za0, za1) > reach:
                    continue
                d, tau = closest_approach(
                    pos0[i, a, 0], pos0[i, a, 1], za0, pos1[i, a, 0], pos1[i, a, 1], za1,
                    pos0[i, b, 0], pos0[i, b, 1], zb0, pos1[i, b, 0], pos1[i, b, 1], zb1,
                )  # fmt: skip
                if d < reach:
                    lo, hi = (a, b) if a < b else (b, a)
                    if count < m:
                        row = out[count]
                        row[CAND_TRIAL] = i
                        row[CAND_A] = lo
                        row[CAND_B] = hi
                        row[CAND_TAU] = tau
                        row[CAND_STEP] = k
                        for col, j in ((CAND_A0, lo), (CAND_B0, hi)):
                            row[col] = pos0[i, j, 0]
                            row[col + 1] = pos0[i, j, 1]
                            row[col + 2] = -depth0[i, j]
                            row[col + 3] = pos1[i, j, 0]
                            row[col + 4] = pos1[i, j, 1]
                            row[col + 5] = -depth1[i, j]
                        row[CAND_LANDED_A] = 1.0 if status[i, lo] == 1 else 0.0
                        row[CAND_LANDED_B] = 1.0 if status[i, hi] == 1 else 0.0
                    count += 1
    return count


@njit(cache=True)
def obstacle_phase(pos0, pos1, depth0, depth1, radius, status, obstacles, k, out, start):
    """Append vehicle-obstacle candidates (swept sphere against a fixed sphere) from row ``start``.

    obstacles (o, 7): bounding-sphere centre x, y, z (z up), its radius, and the
    mesh's origin x, y, z. A candidate's ``b`` is -1 - (obstacle index).
    Returns the new row count.
    """
    n, v = depth1.shape
    m = out.shape[0]
    count = start
    for i in range(n):
        for a in range(v):
            if status[i, a] == 3 or (status[i, a] == 1 and depth0[i, a] == depth1[i, a]):
                continue  # on deck, or resting on the bottom since an earlier step
            za0, za1 = -depth0[i, a], -depth1[i, a]
            for o in range(obstacles.shape[0]):
                ox, oy, oz, ro = obstacles[o, 0], obstacles[o, 1], obstacles[o, 2], obstacles[o, 3]
                reach = radius[a] + ro
                if min(za0, za1) - oz > reach or oz - max(za0, za1) > reach:
                    continue
                d, tau = closest_approach(pos0[i, a, 0], pos0[i, a, 1], za0, pos1[i, a, 0], pos1[i, a, 1], za1,
                                          ox, oy, oz, ox, oy, oz)  # fmt: skip
                if d < reach:
                    if count < m:
                        row = out[count]
                        row[CAND_TRIAL] = i
                        row[CAND_A] = a
                        row[CAND_B] = -1 - o
                        row[CAND_TAU] = tau
                        row[CAND_STEP] = k
                        row[CAND_A0], row[CAND_A0 + 1], row[CAND_A0 + 2] = pos0[i, a, 0], pos0[i, a, 1], za0
                        row[CAND_A1], row[CAND_A1 + 1], row[CAND_A1 + 2] = pos1[i, a, 0], pos1[i, a, 1], za1
                        for col in (CAND_B0, CAND_B1):
                            row[col], row[col + 1], row[col + 2] = obstacles[o, 4], obstacles[o, 5], obstacles[o, 6]
                        row[CAND_LANDED_A] = 1.0 if status[i, a] == 1 else 0.0
                        row[CAND_LANDED_B] = 0.0
                    count += 1
    return count


class NarrowPhase:
    """Exact contact between body meshes with python-fcl (one BVH per distinct mesh)."""

    def __init__(self, meshes: list, mesh_index: np.ndarray):
        import fcl

        self._fcl = fcl
        self.models = []
        for mesh in meshes:
            model = fcl.BVHModel()
            model.beginModel(len(mesh.vertices), len(mesh.faces))
            model.addSubModel(np.asarray(mesh.vertices, dtype=float), np.asarray(mesh.faces, dtype=np.int32))
            model.endModel()
            self.models.append(model)
        self.mesh_index = np.asarray(mesh_index)
        self._request = fcl.CollisionRequest()
        self.rxy = np.array([np.max(np.hypot(m.vertices[:, 0], m.vertices[:, 1])) for m in meshes])
        self.zmin = np.array([m.vertices[:, 2].min() for m in meshes])
        self.zmax = np.array([m.vertices[:, 2].max() for m in meshes])

    def collide(self, a: int, b: int, pa: np.ndarray, pb: np.ndarray, mesh_a=None, mesh_b=None) -> bool:
        """Do bodies a and b touch with their origins at pa, pb ((3,) each)?"""
        fcl = self._fcl
        ma = self.models[self.mesh_index[a] if mesh_a is None else mesh_a]
        mb = self.models[self.mesh_index[b] if mesh_b is None else mesh_b]
        oa = fcl.CollisionObject(ma, fcl.Transform(np.asarray(pa, dtype=float)))
        ob = fcl.CollisionObject(mb, fcl.Transform(np.asarray(pb, dtype=float)))
        return fcl.collide(oa, ob, self._request, fcl.CollisionResult()) > 0

    def cylinder_prefilter(self, cand: np.ndarray, mesh_a: np.ndarray, mesh_b: np.ndarray) -> np.ndarray:
        """Rows whose upright bounding cylinders overlap at a sampled time (a superset of contacts).

        The bodies stay upright, so each mesh sits inside a vertical cylinder
        (radius, z range); rows whose cylinders are apart at all three sample
        times cannot touch there and are not sent to fcl.
        """
        ok = np.zeros(len(cand), dtype=bool)
        tau = cand[:, CAND_TAU]
        for t in (tau, 0.0, 1.0):
            pa = cand[:, CAND_A0:CAND_A0 + 3] + np.asarray(t)[..., None] * (cand[:, CAND_A1:CAND_A1 + 3] - cand[:, CAND_A0:CAND_A0 + 3])
            pb = cand[:, CAND_B0:CAND_B0 + 3] + np.asarray(t)[..., None] * (cand[:, CAND_B1:CAND_B1 + 3] - cand[:, CAND_B0:CAND_B0 + 3])
            horizontal = np.hypot(pa[:, 0] - pb[:, 0], pa[:, 1] - pb[:, 1]) <= self.rxy[mesh_a] + self.rxy[mesh_b]
            vertical = (pa[:, 2] + self.zmin[mesh_a] <= pb[:, 2] + self.zmax[mesh_b]) & (
                pb[:, 2] + self.zmin[mesh_b] <= pa[:, 2] + self.zmax[mesh_a])
            ok |= horizontal & vertical
        return ok

    def collide_swept(self, a, b, pa0, pa1, pb0, pb1, tau, mesh_a=None, mesh_b=None) -> bool:
        """Contact at the closest approach of the centres, or at either end of the step."""
        for t in (tau, 0.0, 1.0):
            if self.collide(a, b, pa0 + t * (pa1 - pa0), pb0 + t * (pb1 - pb0), mesh_a, mesh_b):
                return True
        return False
