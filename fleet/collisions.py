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

#: columns of a candidate row
CAND_TRIAL, CAND_A, CAND_B, CAND_TAU = range(4)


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
def broad_phase(pos0, pos1, depth0, depth1, radius, status, out):
    """Fill ``out`` (m, 4) with candidate pairs; return how many (capped at m).

    pos0/pos1 (n, v, 2), depth0/depth1 (n, v): positions at the step's start
    and end; radius (v,): bounding radii; status (n, v): PENDING (3) vehicles
    are on deck and skipped.
    """
    n, v = depth1.shape
    m = out.shape[0]
    count = 0
    for i in range(n):
        for a in range(v):
            if status[i, a] == 3:
                continue
            za0, za1 = -depth0[i, a], -depth1[i, a]
            for b in range(a + 1, v):
                if status[i, b] == 3:
                    continue
                reach = radius[a] + radius[b]
                zb0, zb1 = -depth0[i, b], -depth1[i, b]
                # quick reject: apart in depth over the whole step
                if min(za0, za1) - max(zb0, zb1) > reach or min(zb0, zb1) - max(za0, za1) > reach:
                    continue
                d, tau = closest_approach(
                    pos0[i, a, 0], pos0[i, a, 1], za0, pos1[i, a, 0], pos1[i, a, 1], za1,
                    pos0[i, b, 0], pos0[i, b, 1], zb0, pos1[i, b, 0], pos1[i, b, 1], zb1,
                )  # fmt: skip
                if d < reach:
                    if count < m:
                        out[count, CAND_TRIAL] = i
                        out[count, CAND_A] = a
                        out[count, CAND_B] = b
                        out[count, CAND_TAU] = tau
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

    def collide(self, a: int, b: int, pa: np.ndarray, pb: np.ndarray, mesh_a=None, mesh_b=None) -> bool:
        """Do bodies a and b touch with their origins at pa, pb ((3,) each)?"""
        fcl = self._fcl
        ma = self.models[self.mesh_index[a] if mesh_a is None else mesh_a]
        mb = self.models[self.mesh_index[b] if mesh_b is None else mesh_b]
        oa = fcl.CollisionObject(ma, fcl.Transform(np.asarray(pa, dtype=float)))
        ob = fcl.CollisionObject(mb, fcl.Transform(np.asarray(pb, dtype=float)))
        return fcl.collide(oa, ob, self._request, fcl.CollisionResult()) > 0

    def collide_swept(self, a, b, pa0, pa1, pb0, pb1, tau, mesh_a=None, mesh_b=None) -> bool:
        """Contact at the closest approach of the centres, or at either end of the step."""
        for t in (tau, 0.0, 1.0):
            if self.collide(a, b, pa0 + t * (pa1 - pa0), pb0 + t * (pb1 - pb0), mesh_a, mesh_b):
                return True
        return False
