"""Landing contact: where a body comes to rest on the terrain, and how it tilts.

A landed vehicle touches down with its reference point (its body's lowest
point) on the heightfield. Its body then rests where its mesh first touches
the terrain: lowered vertically, every vertex v (offset (xv, yv, zv) above the
reference) stays above the surface, so the reference rests at
z = max over v of (z_terrain(x + xv, y + yv) - zv), touching at that vertex
(z up). On flat ground that is the seafloor itself; on a slope a wide frame
rests on its up-slope edge, above the ground under its centre
(``altitude_at_landing_m``).

Tilt comes from the contacts: a plane is fitted to the terrain under the
body's footprint (the vertices within ``FOOTPRINT_M`` of its lowest point:
the three leg tips when the legs are out, the rim of a plain frame, the nose
of a glider). Deployed legs level the frame on slopes up to their rating; a
body without them lies on the fitted plane.
"""

from __future__ import annotations

import numpy as np

from fleet.ocean.seafloor import Heightfield

#: Vertices this close to the lowest point make the footprint (m).
FOOTPRINT_M = 0.05


def footprint(mesh) -> np.ndarray:
    """(k, 2) horizontal offsets of the footprint vertices from the lowest point's axis."""
    v = np.asarray(mesh.vertices)
    low = v[:, 2] <= v[:, 2].min() + FOOTPRINT_M
    return v[low, :2]


def rest(floor: Heightfield, mesh, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Rest depth of the reference point and the footprint slope (degrees), for points (x, y)."""
    v = np.asarray(mesh.vertices)
    rel = v - np.array([0.0, 0.0, v[:, 2].min()])  # offsets above the reference point
    zt = -floor.depth_at(x[:, None] + rel[None, :, 0], y[:, None] + rel[None, :, 1])  # (n, vertices)
    z_ref = np.max(zt - rel[None, :, 2], axis=1)
    foot = footprint(mesh)
    if len(foot) >= 3 and np.linalg.matrix_rank(np.column_stack([foot, np.ones(len(foot))])) == 3:
        zf = -floor.depth_at(x[:, None] + foot[None, :, 0], y[:, None] + foot[None, :, 1])  # (n, k)
        design = np.column_stack([foot, np.ones(len(foot))])
        coef = np.linalg.pinv(design) @ zf.T  # (3, n): dz/dx, dz/dy, offset
        slope = np.degrees(np.arctan(np.hypot(coef[0], coef[1])))
    else:  # a point footprint (a glider's nose): the surface's own slope
        slope = floor.slope_deg_at(x, y)
    return -z_ref, slope
