"""Seafloor providers behind one interface: a regular heightfield for the engine.

Every kind becomes a :class:`Heightfield`: seafloor depth (m, positive down)
on a regular grid in the local frame (x east, y north), queried by bilinear
interpolation, vectorised here and compiled in the engine. The same grid
turns into a triangle mesh (trimesh) for display and exact contact.

Kinds (``ocean.seafloor.kind``):

* ``flat``: the nominal depth everywhere (no grid; exact);
* ``plane``: a slope of ``slope_deg`` descending towards ``azimuth_deg``
  (degrees from north), through the nominal depth at the origin;
* ``fractal``: a seeded Gaussian random field of RMS height ``rms_height_m``
  and Gaussian correlation length ``correlation_length_m`` (spectral synthesis);
* ``grid``: heights above the nominal depth from a ``.npy`` or ``.csv`` file,
  rows along y, columns along x, ``spacing_m`` apart, element [0, 0] at ``origin_m``;
* ``mesh``: a surface trimesh can read (STL, PLY, OBJ, GLB; z up, metres,
  z = 0 at the sea surface), sampled onto a grid by linear interpolation on
  its own triangles seen from above;
* ``netcdf``: a CF-convention NetCDF grid in geographic or projected
  coordinates, read over the deployment's window and regridded onto the
  heightfield (:mod:`fleet.physics.ocean.bathymetry`; needs the scenario's site).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import NamedTuple

import numpy as np

from fleet.engine.jit import compiled, optional
from fleet.engine.modes import ModeEnum


class SeafloorKind(ModeEnum):
    flat = 0, "the nominal depth everywhere"
    plane = 1, "a slope of slope_deg descending towards azimuth_deg"
    fractal = 2, "a seeded Gaussian random field (rms_height_m, correlation_length_m)"
    grid = 3, "heights above the nominal depth from a .npy or .csv file"
    mesh = 4, "a surface mesh file (STL, PLY, OBJ, GLB; z up, metres, z = 0 at the sea surface)"
    netcdf = 5, ("a NetCDF bathymetry grid (GEBCO, a multibeam survey; CF conventions), geographic or projected, "
                 "read over the deployment's window and regridded at resolution_m (needs a site)")


class Floor(NamedTuple):
    """The heightfield the kernel queries: ``depth_m[iy, ix]`` at (x0 + ix dx, y0 + iy dx)."""

    depth_m: np.ndarray
    x0: float
    y0: float
    dx: float


@dataclass(frozen=True)
class Heightfield:
    """Seafloor depth on a grid: ``depth_m[iy, ix]`` at (x0 + ix dx, y0 + iy dx)."""

    x0: float
    y0: float
    dx: float
    depth_m: np.ndarray  # (ny, nx) float

    def depth_at(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Bilinear depth at points (clamped to the grid's edge)."""
        return _bilinear(self.depth_m, self.x0, self.y0, self.dx, np.asarray(x), np.asarray(y))

    def slope_deg_at(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Slope of the surface (degrees) from central differences at the points."""
        x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
        h = 0.5 * self.dx
        gx = (self.depth_at(x + h, y) - self.depth_at(x - h, y)) / (2 * h)
        gy = (self.depth_at(x, y + h) - self.depth_at(x, y - h)) / (2 * h)
        return np.degrees(np.arctan(np.hypot(gx, gy)))

    def record(self) -> Floor:
        """The compiled kernel's view of this heightfield."""
        return Floor(np.ascontiguousarray(self.depth_m, dtype=np.float64), float(self.x0), float(self.y0),
                     float(self.dx))  # fmt: skip

    def max_gradient(self) -> float:
        """An upper bound of the surface's gradient (dimensionless: metres per metre)."""
        gx = np.abs(np.diff(self.depth_m, axis=1)).max(initial=0.0) / self.dx
        gy = np.abs(np.diff(self.depth_m, axis=0)).max(initial=0.0) / self.dx
        return float(math.hypot(gx, gy))

    def to_mesh(self, max_cells: int = 128):
        """A trimesh.Trimesh of the surface (z up, z = -depth), decimated to max_cells per side."""
        import trimesh

        ny, nx = self.depth_m.shape
        iy = np.unique(np.linspace(0, ny - 1, min(ny, max_cells + 1)).round().astype(int))
        ix = np.unique(np.linspace(0, nx - 1, min(nx, max_cells + 1)).round().astype(int))
        d = self.depth_m[np.ix_(iy, ix)]  # keeps the edges: the mesh spans the whole grid
        ys = self.y0 + self.dx * iy
        xs = self.x0 + self.dx * ix
        gx, gy = np.meshgrid(xs, ys)
        verts = np.column_stack([gx.ravel(), gy.ravel(), -d.ravel()])
        r, c = d.shape
        idx = np.arange(r * c).reshape(r, c)
        a, b, cc, dd = idx[:-1, :-1], idx[:-1, 1:], idx[1:, 1:], idx[1:, :-1]
        faces = np.concatenate([np.stack([a, b, cc], -1).reshape(-1, 3), np.stack([a, cc, dd], -1).reshape(-1, 3)])
        return trimesh.Trimesh(verts, faces, process=False)


@compiled
def floor_depth(floor, x, y):
    """Compiled bilinear seafloor depth at one point of a :class:`Floor` (clamped to the grid's edge)."""
    grid = floor.depth_m
    ny, nx = grid.shape
    fx = min(max((x - floor.x0) / floor.dx, 0.0), nx - 1.000001)
    fy = min(max((y - floor.y0) / floor.dx, 0.0), ny - 1.000001)
    ix = int(fx)
    iy = int(fy)
    tx = fx - ix
    ty = fy - iy
    return ((1 - ty) * ((1 - tx) * grid[iy, ix] + tx * grid[iy, ix + 1])
            + ty * ((1 - tx) * grid[iy + 1, ix] + tx * grid[iy + 1, ix + 1]))  # fmt: skip


def _no_floor(floor, offset):
    return floor


@optional(_no_floor)
def site_floor(floor, offset):
    """The seafloor under a trial's row: ``floor`` read at a point plus ``offset`` (m, the trial's
    ``row_offset_m``: deployment.targets.origin_spread_m), so the row sits elsewhere on the site; None stays None."""
    return Floor(floor.depth_m, floor.x0 - offset[0], floor.y0 - offset[1], floor.dx)


def _bilinear(grid, x0, y0, dx, x, y):
    ny, nx = grid.shape
    fx = np.clip((x - x0) / dx, 0.0, nx - 1.000001)
    fy = np.clip((y - y0) / dx, 0.0, ny - 1.000001)
    ix, iy = np.floor(fx).astype(int), np.floor(fy).astype(int)
    tx, ty = fx - ix, fy - iy
    return ((1 - ty) * ((1 - tx) * grid[iy, ix] + tx * grid[iy, ix + 1])
            + ty * ((1 - tx) * grid[iy + 1, ix] + tx * grid[iy + 1, ix + 1]))  # fmt: skip


def _grid_axes(extent_m: float, resolution_m: float) -> tuple[np.ndarray, float]:
    n = int(math.ceil(2 * extent_m / resolution_m)) + 1
    return -extent_m + resolution_m * np.arange(n), resolution_m


def build_heightfield(floor, depth_m: float, site=None) -> Heightfield | None:
    """The heightfield of ``ocean.seafloor`` (None for a flat floor); ``site``: the scenario's (netcdf grids)."""
    if floor.kind == SeafloorKind.flat.name:
        return None
    if floor.kind == SeafloorKind.netcdf.name:
        from fleet.physics.ocean.bathymetry import netcdf_heightfield
        from fleet.physics.ocean.geo import frame_of

        if site is None or floor.window_m is None:
            raise ValueError("a netcdf seafloor needs the scenario's site and window (a validated scenario's)")
        return netcdf_heightfield(floor.file, floor.variable, floor.positive, floor.crs, frame_of(site),
                                  floor.window_m, floor.resolution_m)  # fmt: skip
    if floor.kind in (SeafloorKind.grid.name, SeafloorKind.mesh.name):
        return _from_file(floor.kind, str(floor.file), float(floor.spacing_m), tuple(floor.origin_m),
                          float(depth_m), Path(floor.file).stat().st_mtime_ns)  # fmt: skip
    axis, dx = _grid_axes(floor.extent_m, floor.resolution_m)
    gx, gy = np.meshgrid(axis, axis)
    if floor.kind == SeafloorKind.plane.name:
        az = math.radians(floor.azimuth_deg)
        along = gx * math.sin(az) + gy * math.cos(az)  # distance towards the azimuth
        depth = depth_m + math.tan(math.radians(floor.slope_deg)) * along
    else:  # fractal: Gaussian random field by spectral synthesis, Gaussian covariance
        rng = np.random.default_rng(np.random.SeedSequence(floor.seed))
        n = axis.size
        k = 2 * np.pi * np.fft.fftfreq(n, d=dx)
        kx, ky = np.meshgrid(k, k)
        spectrum = np.exp(-0.25 * (kx**2 + ky**2) * floor.correlation_length_m**2)
        field = np.fft.ifft2(np.fft.fft2(rng.standard_normal((n, n))) * np.sqrt(spectrum)).real
        field *= floor.rms_height_m / max(float(np.std(field)), 1e-12)
        depth = depth_m - field
    return Heightfield(float(axis[0]), float(axis[0]), dx, np.ascontiguousarray(depth))


@lru_cache(maxsize=8)
def _from_file(kind, path, spacing, origin, depth_m, _mtime) -> Heightfield:
    if kind == SeafloorKind.grid.name:
        heights = load_grid(path)
        return Heightfield(origin[0], origin[1], spacing, np.ascontiguousarray(depth_m - heights))
    mesh = load_mesh(path)
    lo, hi = mesh.bounds[0], mesh.bounds[1]
    xs = np.arange(lo[0], hi[0] + 1e-9, spacing)
    ys = np.arange(lo[1], hi[1] + 1e-9, spacing)
    gx, gy = np.meshgrid(xs, ys)
    # linear interpolation on the mesh's own triangles, seen from above
    from matplotlib.tri import LinearTriInterpolator, Triangulation

    v = mesh.vertices
    try:
        interp = LinearTriInterpolator(Triangulation(v[:, 0], v[:, 1], mesh.faces), v[:, 2])
    except (ValueError, RuntimeError) as exc:
        raise ValueError(f"mesh {Path(path).name} is not a surface seen from above: {exc}") from None
    z = np.ma.filled(interp(gx, gy), np.nan).ravel()
    if np.isnan(z).all():
        raise ValueError(f"mesh {Path(path).name} covers no point of its own grid")
    if np.isnan(z).any():  # outside the mesh: the nearest covered height
        from scipy.spatial import cKDTree

        pts = np.column_stack([gx.ravel(), gy.ravel()])
        good = ~np.isnan(z)
        z[~good] = z[good][cKDTree(pts[good]).query(pts[~good])[1]]
    return Heightfield(float(xs[0]), float(ys[0]), spacing, np.ascontiguousarray(-z.reshape(gx.shape)))


def load_grid(path: str) -> np.ndarray:
    """Heights (m, positive up) from .npy or .csv; raises ValueError with the reason."""
    p = Path(path)
    try:
        arr = np.load(p) if p.suffix == ".npy" else np.loadtxt(p, delimiter=",", ndmin=2)
    except Exception as exc:  # numpy raises several types for a bad file
        raise ValueError(f"cannot read height grid {p.name}: {exc}") from None
    arr = np.asarray(arr, dtype=float)
    if arr.ndim != 2 or min(arr.shape) < 2:
        raise ValueError(f"height grid {p.name} must be a 2-D array of at least 2 x 2, got shape {arr.shape}")
    if not np.isfinite(arr).all():
        raise ValueError(f"height grid {p.name} holds NaN or infinite values")
    return arr


def load_mesh(path: str, watertight: bool = False):
    """A trimesh.Trimesh from a file; raises ValueError with the reason."""
    import trimesh

    try:
        mesh = trimesh.load(path, force="mesh")
    except Exception as exc:  # trimesh raises many types for unreadable files
        raise ValueError(f"cannot read mesh {Path(path).name}: {exc}") from None
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
        raise ValueError(f"mesh {Path(path).name} holds no triangles")
    if watertight and not mesh.is_watertight:
        raise ValueError(f"mesh {Path(path).name} is not watertight")
    return mesh
