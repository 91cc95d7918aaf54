"""Vehicle bodies as trimesh meshes built from parameters (z up, origin at the centre of mass).

* ``glider``: the study's prototype (MODELS.md 3.3): a 0.7772 m body of
  0.127 m diameter with four NACA-0020 fins, swept 23 degrees, reaching a
  0.2985 m span at the tips, at the tail (the top in descent: the nose points down).
* ``lander_legs``: a frame (a squat cylinder) with three legs, folded against
  the frame in descent and deployed outwards on landing.
* ``lander``: the frame alone.

The meshes are watertight (each part is a closed solid), so python-fcl can use
them as BVH models; their bounding radius feeds the broad phase.
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

GLIDER_LENGTH_M = 0.7772
GLIDER_DIAMETER_M = 0.127
GLIDER_SPAN_M = 0.2985
FIN_SWEEP_DEG = 23.0
FIN_THICKNESS_RATIO = 0.20  # NACA-0020: thickness 20 % of chord
FIN_CHORD_M = 0.12  # not given in the study; chosen to fit the drawings' proportions

LANDER_DIAMETER_M = 1.0
LANDER_HEIGHT_M = 0.6
LEG_LENGTH_M = 0.8
LEG_DIAMETER_M = 0.05


def naca00_section(thickness: float, n: int = 12) -> np.ndarray:
    """(2n, 2) closed outline of a symmetric NACA 4-digit section of unit chord."""
    x = 0.5 * (1 - np.cos(np.linspace(0, np.pi, n)))
    yt = 5 * thickness * (0.2969 * np.sqrt(x) - 0.1260 * x - 0.3516 * x**2 + 0.2843 * x**3 - 0.1036 * x**4)
    upper = np.column_stack([x, yt])
    lower = np.column_stack([x[::-1], -yt[::-1]])[1:-1]
    return np.vstack([upper, lower])


def _fin(root_radius: float, tip_radius: float, chord: float, sweep_deg: float):
    """One fin: a NACA-0020 section extruded radially from the body to the tip, swept."""
    import trimesh

    outline = naca00_section(FIN_THICKNESS_RATIO) * chord  # (m, 2): x along the chord, y across
    span = tip_radius - root_radius
    sweep = span * math.tan(math.radians(sweep_deg))
    m = len(outline)
    root = np.column_stack([np.full(m, root_radius), outline[:, 1], outline[:, 0]])
    tip = np.column_stack([np.full(m, tip_radius), outline[:, 1], outline[:, 0] + sweep])
    verts = np.vstack([root, tip])
    faces = []
    for a in range(m):
        b = (a + 1) % m
        faces += [[a, b, m + b], [a, m + b, m + a]]
    for a in range(1, m - 1):  # caps
        faces += [[0, a + 1, a], [m, m + a, m + a + 1]]
    mesh = trimesh.Trimesh(verts, np.array(faces), process=True)
    mesh.fix_normals()
    return mesh


def glider_mesh(length_m: float = GLIDER_LENGTH_M, diameter_m: float = GLIDER_DIAMETER_M,
                span_m: float = GLIDER_SPAN_M):  # fmt: skip
    """The vertical glider: body along z (nose down), four fins at the top (tail)."""
    import trimesh

    body = trimesh.creation.cylinder(radius=diameter_m / 2, height=length_m, sections=24)
    parts = [body]
    chord = min(FIN_CHORD_M, 0.4 * length_m)
    for k in range(4):
        fin = _fin(0.0, span_m / 2, chord, FIN_SWEEP_DEG)
        fin.apply_translation([0, 0, length_m / 2 - chord - span_m / 2 * math.tan(math.radians(FIN_SWEEP_DEG))])
        fin.apply_transform(trimesh.transformations.rotation_matrix(k * math.pi / 2, [0, 0, 1]))
        parts.append(fin)
    return trimesh.util.concatenate(parts)


def lander_mesh(legs: bool, deployed: bool = False, diameter_m: float = LANDER_DIAMETER_M,
                height_m: float = LANDER_HEIGHT_M, leg_length_m: float = LEG_LENGTH_M):  # fmt: skip
    """A lander frame, with three legs folded against it or deployed at 45 degrees."""
    import trimesh

    parts = [trimesh.creation.cylinder(radius=diameter_m / 2, height=height_m, sections=24)]
    if legs:
        for k in range(3):
            leg = trimesh.creation.cylinder(radius=LEG_DIAMETER_M / 2, height=leg_length_m, sections=8)
            tilt = math.radians(45.0 if deployed else 0.0)
            leg.apply_transform(trimesh.transformations.rotation_matrix(tilt, [0, 1, 0]))
            r = diameter_m / 2 + LEG_DIAMETER_M + (leg_length_m / 2) * math.sin(tilt)
            z = -height_m / 2 - (leg_length_m / 2) * math.cos(tilt) + (leg_length_m / 2 if not deployed else 0.0)
            leg.apply_translation([r, 0, z])
            leg.apply_transform(trimesh.transformations.rotation_matrix(k * 2 * math.pi / 3, [0, 0, 1]))
            parts.append(leg)
    return trimesh.util.concatenate(parts)


@lru_cache(maxsize=64)
def body_mesh(body, deployed: bool = False):
    """The mesh of a scenario body (``fleet.<group>.body``); cached, so do not modify it."""
    if body.kind == "glider":
        return glider_mesh(body.length_m or GLIDER_LENGTH_M, body.diameter_m or GLIDER_DIAMETER_M, body.span_m)
    return lander_mesh(body.kind == "lander_legs", deployed, body.diameter_m or LANDER_DIAMETER_M,
                       body.length_m or LANDER_HEIGHT_M, body.leg_length_m)  # fmt: skip


def obstacle_mesh_of(obstacle):
    """The mesh of a seafloor obstacle (z up, origin at the centre of its base)."""
    import trimesh

    if obstacle.kind == "box":
        sx, sy, sz = obstacle.size_m
        box = trimesh.creation.box(extents=[sx, sy, sz])
        box.apply_translation([0.0, 0.0, sz / 2])
        return box
    from fleet.ocean.seafloor import load_mesh

    return load_mesh(obstacle.file, watertight=True)


def bounding_radius(mesh, about=(0.0, 0.0, 0.0)) -> float:
    """Radius of the sphere about a point (default the origin) that holds the mesh (m)."""
    return float(np.max(np.linalg.norm(mesh.vertices - np.asarray(about), axis=1)))
