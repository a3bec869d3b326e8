"""Air-bearing-surface (ABS) geometry of a slider: rails, recesses, taper, crown/camber/twist.

The ABS is described the CML way (spec §6.4, CML Air manual v8 §4.1): a rectangular outline
``0 ≤ x ≤ L``, ``0 ≤ y ≤ W`` (origin at the inner leading corner, x from the leading to the
trailing edge, y from the inner to the outer edge) and a list of **rails**, polygons that are
either a *step* (one recess value) or a *ramp* (a plane through the first three polygon points).
Outside all rails the **base recess** applies; later rails override earlier ones where they
overlap. Optional: a leading-edge **taper** (length and angle), **wall profiles** that soften the
edges of step rails, and the **crown**, **camber** and **twist** shape functions.

Everything here is SI (m, rad). The central quantity is the *surface offset*
:meth:`SliderGeometry.surface_offset`: how far the ABS surface is recessed away from the disk
relative to the reference plane through the unrecessed ABS, so that the local spacing is::

    h(x, y) = attitude plane(x, y) + surface_offset(x, y) - protrusion(x, y)

(spec §6.1, §6.6). Rail edges cross grid cells; :meth:`SliderGeometry.surface_offset_cv` and the
face averages :meth:`SliderGeometry.surface_offset_xfaces` / ``_yfaces`` give area (line)
averages over control volumes (faces) so that results converge with the grid instead of jumping
as edges move between cells (spec §6.4, last item).

The ``[slider]`` table of a case (native form, built-ins, CML rail files) and the checks of a
geometry are read and made in :mod:`tfc.geometry.slider_config`.
"""
from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import ConfigError, Problem
from ..units import from_si

log = logging.getLogger(__name__)

#: Rails and points of interest may stick out of the outline by this fraction of max(L, W)
#: (CML files often do by a micrometre or so; only the part inside the outline matters).
OUTLINE_TOLERANCE = 0.01

#: Target number of sample points evaluated at once by the control-volume averages.
_CHUNK_SAMPLES = 2_000_000

__all__ = [
    "Rail",
    "PointOfInterest",
    "WallProfile",
    "SliderGeometry",
    "OUTLINE_TOLERANCE",
]


# =============================================================================================
# Building blocks
# =============================================================================================
@dataclass
class WallProfile:
    """A CML wall profile: recess as a function of the distance from a rail edge.

    A wall profile softens the edge of a *step* rail whose recess is below the base recess
    (CML Air manual v8 §4.1, "wall profiles"). Along each polygon edge that references the
    profile, a point at distance ``d`` outside the rail (measured perpendicular to the edge;
    around convex corners between two walled edges, from the corner) gets the recess
    ``interp(d, distances, recesses)`` for ``distances[0] ≤ d ≤ distances[-1]``, but the wall
    never deepens the surface there: the result is ``min(current recess, wall recess)``. Where a
    profile starts at a negative distance (inside the rail), the wall value replaces the rail
    recess.

    Parameters
    ----------
    distances : ndarray, shape (n,)
        Distances from the rail edge (m), strictly increasing, positive outward.
    recesses : ndarray, shape (n,)
        Absolute recess at those distances (m), e.g. from the rail recess to the base recess.
    name : str
        Label, for messages.
    """

    distances: np.ndarray
    recesses: np.ndarray
    name: str = ""

    def __post_init__(self) -> None:
        self.distances = np.asarray(self.distances, dtype=float).reshape(-1)
        self.recesses = np.asarray(self.recesses, dtype=float).reshape(-1)

    def __call__(self, d: np.ndarray) -> np.ndarray:
        """Recess (m) at distances ``d`` (m), linearly interpolated (clamped at the ends)."""
        return np.interp(d, self.distances, self.recesses)

    @property
    def extent(self) -> float:
        """Largest |distance| reached by the profile (m)."""
        return float(np.max(np.abs(self.distances))) if self.distances.size else 0.0


@dataclass
class PointOfInterest:
    """A named point on the ABS where the flying height is reported (spec §6.4), SI (m)."""

    name: str
    x: float
    y: float


@dataclass
class Rail:
    """One rail: a polygon with a step recess or a ramp plane (spec §6.4).

    Parameters
    ----------
    name : str
        Label.
    points : ndarray, shape (n, 2)
        Polygon vertices (x, y) in m, origin at the inner leading corner; closed implicitly
        (the last vertex connects to the first); either orientation.
    recess : float or None
        Step recess (m), the depth below the reference plane. Exactly one of ``recess`` and
        ``ramp_recess`` is set.
    ramp_recess : tuple of 3 floats or None
        Recesses (m) at the first three vertices; the rail surface is the plane through them.
    walls : ndarray of int, shape (n,), or None
        Wall-profile index of each edge (edge ``i`` runs from vertex ``i`` to vertex ``i+1``):
        ``0`` means no wall, ``k ≥ 1`` means ``SliderGeometry.wall_profiles[k-1]`` (the CML
        numbering). Only step rails whose recess is below the base recess get walls (as in CML).
    """

    name: str
    points: np.ndarray
    recess: float | None = None
    ramp_recess: tuple[float, float, float] | None = None
    walls: np.ndarray | None = None

    def __post_init__(self) -> None:
        pts = np.asarray(self.points, dtype=float)
        if pts.ndim == 1 and pts.size == 0:
            pts = pts.reshape(0, 2)
        self.points = pts
        if self.recess is not None:
            self.recess = float(self.recess)
        if self.ramp_recess is not None:
            self.ramp_recess = tuple(float(v) for v in self.ramp_recess)  # type: ignore[assignment]
        if self.walls is not None:
            self.walls = np.asarray(self.walls, dtype=int).reshape(-1)

    # ---- derived ------------------------------------------------------------------------
    @property
    def is_ramp(self) -> bool:
        return self.ramp_recess is not None

    @property
    def bbox(self) -> tuple[float, float, float, float]:
        """(xmin, xmax, ymin, ymax) of the polygon (m)."""
        p = self.points
        return float(p[:, 0].min()), float(p[:, 0].max()), float(p[:, 1].min()), float(p[:, 1].max())

    @property
    def signed_area(self) -> float:
        """Shoelace area (m²): positive for counter-clockwise vertices in the (x, y) plane."""
        x, y = self.points[:, 0], self.points[:, 1]
        return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))

    def ramp_plane(self) -> tuple[float, float, float]:
        """Coefficients (a, b, c) of the ramp plane ``recess = a x + b y + c``.

        The plane passes through the first three vertices with the three ramp recesses
        (CML convention). Raises ``ValueError`` if those vertices are collinear.
        """
        if self.ramp_recess is None:
            raise ValueError(f"rail {self.name!r} is a step rail, not a ramp")
        A = np.column_stack([self.points[:3], np.ones(3)])
        if abs(np.linalg.det(A)) <= 1e-12 * max(np.abs(A[:, :2]).max(), 1e-300) ** 2:
            raise ValueError(f"rail {self.name!r}: the first three points are collinear, "
                             "so they do not define a ramp plane")
        a, b, c = np.linalg.solve(A, np.asarray(self.ramp_recess, dtype=float))
        return float(a), float(b), float(c)

    def recess_at(self, x: np.ndarray, y: np.ndarray) -> np.ndarray | float:
        """Rail recess (m) at (x, y), ignoring whether the point lies on the rail."""
        if self.ramp_recess is None:
            return float(self.recess)  # type: ignore[arg-type]
        a, b, c = self.ramp_plane()
        return a * x + b * y + c

    def contains(self, x, y, tol: float = 0.0) -> np.ndarray:
        """Point-in-polygon test (even-odd rule), vectorized; points within ``tol`` of an edge
        count as inside (as CML's boundary test does)."""
        x, y = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
        return _inside_points(self.points, x.ravel(), y.ravel(), tol).reshape(x.shape)


# =============================================================================================
# Vectorized point-in-polygon kernels
# =============================================================================================
def _edges(poly: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    xa, ya = poly[:, 0], poly[:, 1]
    return xa, ya, np.roll(xa, -1), np.roll(ya, -1)


def _inside_points(poly: np.ndarray, px: np.ndarray, py: np.ndarray, tol: float) -> np.ndarray:
    """Even-odd crossing test for scattered points (1-D arrays); loops over polygon edges only.

    A point is inside when a ray toward +x crosses the outline an odd number of times; an edge
    counts when one end is at or below the ray and the other above it (half-open rule, so
    vertices are not counted twice). With ``tol > 0`` points within ``tol`` of an edge are
    inside too.
    """
    inside = np.zeros(px.shape, dtype=bool)
    if px.size == 0:
        return inside
    for xa, ya, xb, yb in zip(*_edges(poly)):
        cond = (ya <= py) != (yb <= py)
        if not cond.any():
            continue
        dy = yb - ya
        xc = xa + (py - ya) * ((xb - xa) / dy if dy != 0.0 else 0.0)
        inside ^= cond & (px < xc)
    if tol > 0.0:
        for xa, ya, xb, yb in zip(*_edges(poly)):
            inside |= _segment_distance(px, py, xa, ya, xb, yb) <= tol
    return inside


def _inside_tensor(poly: np.ndarray, xs: np.ndarray, ys: np.ndarray) -> np.ndarray:
    """Even-odd test on the tensor grid ``xs (m,) × ys (n,)`` (both increasing) → (m, n) bool.

    Scanline form of :func:`_inside_points` (same crossing rule, same crossing abscissae), so the
    two agree point by point away from the outline: for every row y the crossings are located
    among ``xs`` by binary search and counted with a cumulative sum. Cost O(m n + n E log m).
    """
    m, n = xs.size, ys.size
    if m == 0 or n == 0:
        return np.zeros((m, n), dtype=bool)
    xa, ya, xb, yb = _edges(poly)
    Y = ys[:, None]
    cond = (ya[None, :] <= Y) != (yb[None, :] <= Y)
    jj, ee = np.nonzero(cond)
    if jj.size == 0:
        return np.zeros((m, n), dtype=bool)
    dy = yb[ee] - ya[ee]  # never zero where cond holds
    xc = xa[ee] + (ys[jj] - ya[ee]) * ((xb[ee] - xa[ee]) / dy)
    idx = np.searchsorted(xs, xc, side="left")  # xs[i] < xc  ⇔  i < idx
    counts = np.bincount(idx * n + jj, minlength=(m + 1) * n).reshape(m + 1, n)
    right_of = counts.sum(axis=0)[None, :] - np.cumsum(counts, axis=0)[:m]
    return (right_of & 1).astype(bool)


def _segment_distance(px, py, xa, ya, xb, yb) -> np.ndarray:
    dx, dy = xb - xa, yb - ya
    ll = dx * dx + dy * dy
    if ll == 0.0:
        return np.hypot(px - xa, py - ya)
    t = np.clip(((px - xa) * dx + (py - ya) * dy) / ll, 0.0, 1.0)
    return np.hypot(px - (xa + t * dx), py - (ya + t * dy))


# ---- sample sets: scattered points or a tensor block, with the same interface ----------------
class _PointSet:
    """Scattered 1-D sample arrays; regions are index arrays."""

    def __init__(self, x: np.ndarray, y: np.ndarray, tol: float):
        self.x, self.y, self.tol = x, y, tol
        self.shape = x.shape

    def region(self, x0, x1, y0, y1):
        idx = np.flatnonzero((self.x >= x0) & (self.x <= x1) & (self.y >= y0) & (self.y <= y1))
        if idx.size == 0:
            return None
        return idx, self.x[idx], self.y[idx]

    def inside(self, poly, key, xr, yr) -> np.ndarray:
        return _inside_points(poly, xr, yr, self.tol)


class _TensorSet:
    """Samples on a tensor grid ``xs × ys`` (both increasing); regions are slice pairs."""

    def __init__(self, xs: np.ndarray, ys: np.ndarray):
        self.xs, self.ys = xs, ys
        self.x, self.y = xs[:, None], ys[None, :]
        self.shape = (xs.size, ys.size)

    def region(self, x0, x1, y0, y1):
        i0 = np.searchsorted(self.xs, x0, side="left")
        i1 = np.searchsorted(self.xs, x1, side="right")
        j0 = np.searchsorted(self.ys, y0, side="left")
        j1 = np.searchsorted(self.ys, y1, side="right")
        if i1 <= i0 or j1 <= j0:
            return None
        key = (slice(int(i0), int(i1)), slice(int(j0), int(j1)))
        return key, self.xs[key[0]][:, None], self.ys[key[1]][None, :]

    def inside(self, poly, key, xr, yr) -> np.ndarray:
        return _inside_tensor(poly, xr[:, 0], yr[0, :])


# =============================================================================================
# The slider
# =============================================================================================
@dataclass
class SliderGeometry:
    """ABS geometry of a slider, all SI (spec §6.4; CML rail.dat semantics).

    Parameters
    ----------
    length, width, thickness : float
        Slider dimensions L, W and thickness (m).
    rails : list of Rail
        Rails in order; later rails override earlier ones where they overlap.
    base_recess : float
        Recess (m) outside all rails (CML default 3 µm).
    taper_length : float
        Leading-edge taper length (m); 0 for none.
    taper_angle : float
        Taper angle (rad); the taper recess is ``taper_angle · (taper_length − x)`` for
        ``x < taper_length`` (small-angle form, as CML), and the surface is the deeper of the
        taper and the rail/base recess there.
    crown, camber, twist : float
        Heights (m) of the shape functions above the ABS plane (spec §6.4):
        ``4C(x/L − (x/L)²)``, ``4A(y/W − (y/W)²)``, ``4T(x/L − ½)(y/W − ½)``; a positive crown
        brings the middle of the slider closer to the disk (it reduces the surface offset).
    points_of_interest : list of PointOfInterest
        Named points where the flying height is reported; the first is the transducer.
    wall_profiles : list of WallProfile
        Wall profiles referenced (1-based) by ``Rail.walls``.
    name : str
        Label.
    """

    length: float
    width: float
    thickness: float
    rails: list[Rail] = field(default_factory=list)
    base_recess: float = 3e-6
    taper_length: float = 0.0
    taper_angle: float = 0.0
    crown: float = 0.0
    camber: float = 0.0
    twist: float = 0.0
    points_of_interest: list[PointOfInterest] = field(default_factory=list)
    wall_profiles: list[WallProfile] = field(default_factory=list)
    name: str = "slider"

    # ------------------------------------------------------------------------------------
    # point evaluation
    # ------------------------------------------------------------------------------------
    @property
    def _edge_tol(self) -> float:
        return 1e-9 * max(self.length, self.width)

    def surface_offset(self, x, y) -> np.ndarray:
        """Recess of the ABS away from the disk (m) at points (x, y) (m), spec §6.4.

        ``x`` and ``y`` are any broadcastable arrays; the result has their broadcast shape.
        Includes the base recess, rails (points on a rail outline count as on the rail, later
        rails override earlier ones), step and ramp recesses, wall profiles, the leading-edge
        taper, and minus the crown, camber and twist heights.
        """
        xb, yb = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
        pts = _PointSet(xb.ravel(), yb.ravel(), self._edge_tol)
        return self._evaluate(pts).reshape(xb.shape)

    def surface_offset_tensor(self, xs, ys) -> np.ndarray:
        """:meth:`surface_offset` on the tensor grid ``xs (m,) × ys (n,)`` → (m, n), fast.

        ``xs`` and ``ys`` must be non-decreasing. Uses a scanline point-in-polygon test, so
        the cost is O(m n) per rail instead of O(m n × vertices). Away from rail outlines it
        equals ``surface_offset(*np.meshgrid(xs, ys, indexing="ij"))``; points exactly on an
        outline follow the half-open crossing rule instead of counting as on the rail.
        """
        xs = np.asarray(xs, dtype=float).reshape(-1)
        ys = np.asarray(ys, dtype=float).reshape(-1)
        if np.any(np.diff(xs) < 0) or np.any(np.diff(ys) < 0):
            raise ValueError("surface_offset_tensor needs non-decreasing xs and ys")
        return self._evaluate(_TensorSet(xs, ys))

    # kept for callers written against the first version of this API
    _surface_offset_tensor = surface_offset_tensor

    def _evaluate(self, s) -> np.ndarray:
        out = np.full(s.shape, float(self.base_recess))
        # rails: later rails override earlier ones
        for rail in self.rails:
            if rail.points.shape[0] < 3:
                continue
            x0, x1, y0, y1 = rail.bbox
            t = self._edge_tol
            reg = s.region(x0 - t, x1 + t, y0 - t, y1 + t)
            if reg is None:
                continue
            key, xr, yr = reg
            ins = s.inside(rail.points, key, xr, yr)
            if not ins.any():
                continue
            val = np.broadcast_to(rail.recess_at(xr, yr), ins.shape)
            block = out[key]
            block[ins] = val[ins]
            out[key] = block
        self._apply_walls(s, out)
        # leading-edge taper (CML: recess = max(taper, recess) for x < taper length)
        if self.taper_length > 0.0 and self.taper_angle != 0.0:
            taper = self.taper_angle * (self.taper_length - s.x)
            out = np.where(s.x < self.taper_length, np.maximum(out, taper), out)
        # crown, camber, twist: heights toward the disk (spec §6.4)
        if self.crown or self.camber or self.twist:
            xi = s.x / self.length
            eta = s.y / self.width
            out = out - (4.0 * self.crown * (xi - xi * xi)
                         + 4.0 * self.camber * (eta - eta * eta)
                         + 4.0 * self.twist * (xi - 0.5) * (eta - 0.5))
        return np.asarray(out, dtype=float)

    def _apply_walls(self, s, out: np.ndarray) -> None:
        """Apply wall profiles to ``out`` in place (see :class:`WallProfile`)."""
        if not self.wall_profiles:
            return
        nprof = len(self.wall_profiles)
        for rail in self.rails:
            if rail.walls is None or rail.is_ramp or rail.points.shape[0] < 3:
                continue
            if not (rail.recess is not None and rail.recess < self.base_recess):
                continue
            walls = rail.walls
            if not np.any((walls > 0) & (walls <= nprof)):
                continue
            p = rail.points
            n = p.shape[0]
            orient = 1.0 if rail.signed_area >= 0.0 else -1.0
            a_all = p
            b_all = np.roll(p, -1, axis=0)
            d_all = b_all - a_all
            # convex vertex i (between edge i-1 and edge i): turn has the polygon's orientation
            d_prev = np.roll(d_all, 1, axis=0)
            turn = d_prev[:, 0] * d_all[:, 1] - d_prev[:, 1] * d_all[:, 0]
            convex = orient * turn > 0.0
            walled = (walls > 0) & (walls <= nprof)
            for i in range(n):
                if not walled[i]:
                    continue
                prof = self.wall_profiles[walls[i] - 1]
                if prof.distances.size < 2:
                    continue
                ax, ay = a_all[i]
                bx, by = b_all[i]
                dx, dy = d_all[i]
                ll = math.hypot(dx, dy)
                if ll == 0.0:
                    continue
                ext = prof.extent
                reg = s.region(min(ax, bx) - ext, max(ax, bx) + ext, min(ay, by) - ext, max(ay, by) + ext)
                if reg is None:
                    continue
                key, xr, yr = reg
                # outward unit normal: right of the edge for counter-clockwise polygons
                nx, ny = orient * dy / ll, -orient * dx / ll
                rx, ry = xr - ax, yr - ay
                t = (rx * dx + ry * dy) / (ll * ll)
                e = rx * nx + ry * ny
                dist = np.where((t >= 0.0) & (t <= 1.0), e, np.nan)
                # the two ends: vertex a (t < 0, neighbour edge i-1), vertex b (t > 1, edge i+1)
                for vert, beyond, nb in ((i, t < 0.0, (i - 1) % n), ((i + 1) % n, t > 1.0, (i + 1) % n)):
                    if not convex[vert]:
                        continue  # concave corner: the perpendicular strip is the wall
                    vx, vy = p[vert]
                    # convex corner: round the wall around the vertex (CML "corner region")
                    dist = np.where(beyond & (e > 0.0), np.hypot(xr - vx, yr - vy), dist)
                    if not walled[nb]:
                        # an unwalled neighbour bounds the wall by its own line (CML wallio quad)
                        ndx, ndy = d_all[nb]
                        nl = math.hypot(ndx, ndy)
                        if nl > 0.0:
                            e_nb = ((xr - vx) * ndy - (yr - vy) * ndx) * orient / nl
                            dist = np.where(e_nb > 0.0, np.nan, dist)
                dist = np.broadcast_to(dist, np.broadcast_shapes(np.shape(xr), np.shape(yr)))
                w0, w1 = prof.distances[0], prof.distances[-1]
                valid = np.isfinite(dist) & (dist >= w0) & (dist <= w1)
                if not valid.any():
                    continue
                val = prof(np.where(valid, dist, w0))
                block = out[key]
                outer = valid & (dist > 1e-12 * self.length)
                inner = valid & ~outer
                block = np.where(outer, np.minimum(block, val), block)
                block = np.where(inner, val, block)
                out[key] = block

    # ------------------------------------------------------------------------------------
    # control-volume and face averages
    # ------------------------------------------------------------------------------------
    def surface_offset_cv(self, grid, n_sub: int = 8) -> np.ndarray:
        """Area average of :meth:`surface_offset` over each node's control volume, (nx, ny).

        Midpoint rule on ``n_sub × n_sub`` sub-cells of each control volume
        (``grid.x_faces``/``grid.y_faces``): exact for rails whose edges lie on control-volume
        faces, first-order accurate in the sub-cell size for edges that cross cells (spec §6.4,
        consistent treatment of rail edges). Evaluated on tensor blocks in chunks, so a 385×385
        grid with ``n_sub = 8`` needs well under 100 MB.
        """
        n_sub = _check_nsub(n_sub)
        xs = _sub_midpoints(grid.x_faces, n_sub)
        ys = _sub_midpoints(grid.y_faces, n_sub)
        nx, ny = grid.nx, grid.ny
        out = np.empty((nx, ny))
        rows = max(1, _CHUNK_SAMPLES // (ys.size * n_sub))
        for i0 in range(0, nx, rows):
            i1 = min(nx, i0 + rows)
            vals = self.surface_offset_tensor(xs[i0 * n_sub:i1 * n_sub], ys)
            out[i0:i1] = vals.reshape(i1 - i0, n_sub, ny, n_sub).mean(axis=(1, 3))
        return out

    def surface_offset_xfaces(self, grid, n_sub: int = 8) -> np.ndarray:
        """Average of :meth:`surface_offset` along the faces between nodes i and i+1, (nx-1, ny).

        Face ``[i, j]`` lies at ``x = grid.x_faces[i+1]`` and spans ``grid.y_faces[j]`` to
        ``grid.y_faces[j+1]``; midpoint rule with ``n_sub`` sub-segments.
        """
        n_sub = _check_nsub(n_sub)
        xs = np.asarray(grid.x_faces[1:-1], dtype=float)
        ys = _sub_midpoints(grid.y_faces, n_sub)
        vals = self._chunked_tensor(xs, ys, 1)
        return vals.reshape(xs.size, grid.ny, n_sub).mean(axis=2)

    def surface_offset_yfaces(self, grid, n_sub: int = 8) -> np.ndarray:
        """Average of :meth:`surface_offset` along the faces between nodes j and j+1, (nx, ny-1).

        Face ``[i, j]`` lies at ``y = grid.y_faces[j+1]`` and spans ``grid.x_faces[i]`` to
        ``grid.x_faces[i+1]``; midpoint rule with ``n_sub`` sub-segments.
        """
        n_sub = _check_nsub(n_sub)
        xs = _sub_midpoints(grid.x_faces, n_sub)
        ys = np.asarray(grid.y_faces[1:-1], dtype=float)
        vals = self._chunked_tensor(xs, ys, n_sub)
        return vals.reshape(grid.nx, n_sub, ys.size).mean(axis=1)

    def _chunked_tensor(self, xs: np.ndarray, ys: np.ndarray, block: int) -> np.ndarray:
        out = np.empty((xs.size, ys.size))
        rows = max(block, (_CHUNK_SAMPLES // max(ys.size, 1)) // block * block)
        for i0 in range(0, xs.size, rows):
            i1 = min(xs.size, i0 + rows)
            out[i0:i1] = self.surface_offset_tensor(xs[i0:i1], ys)
        return out

    # ------------------------------------------------------------------------------------
    # helpers for grids and reporting
    # ------------------------------------------------------------------------------------
    def rail_edges_x(self) -> np.ndarray:
        """Sorted unique x (m) of all rail vertices inside [0, L] (for grading the grid)."""
        return self._vertex_coords(0, self.length)

    def rail_edges_y(self) -> np.ndarray:
        """Sorted unique y (m) of all rail vertices inside [0, W]."""
        return self._vertex_coords(1, self.width)

    def _vertex_coords(self, axis: int, extent: float) -> np.ndarray:
        if not self.rails:
            return np.zeros(0)
        v = np.concatenate([r.points[:, axis] for r in self.rails if r.points.size])
        v = np.clip(v, 0.0, extent)
        return np.unique(v)

    @property
    def transducer(self) -> PointOfInterest:
        """The first point of interest, or the trailing-edge centre (L, W/2) if there is none."""
        if self.points_of_interest:
            return self.points_of_interest[0]
        return PointOfInterest("trailing-edge centre", self.length, 0.5 * self.width)

    @property
    def trailing_edge_centre(self) -> tuple[float, float]:
        """(L, W/2), where the nominal flying height is reported (spec §6.4)."""
        return self.length, 0.5 * self.width

    def describe(self) -> str:
        return (f"{self.name}: {self.length * 1e3:.4g} x {self.width * 1e3:.4g} x "
                f"{self.thickness * 1e3:.4g} mm, {len(self.rails)} rails, "
                f"base recess {self.base_recess * 1e6:.4g} um")

    # ------------------------------------------------------------------------------------
    # validation
    # ------------------------------------------------------------------------------------
    def problems(self, path: str = "slider") -> list[Problem]:
        """Every problem of this geometry (empty when valid); paths use the TOML display keys."""
        from .slider_config import geometry_problems

        return geometry_problems(self, path)

    def validate(self, path: str = "slider") -> "SliderGeometry":
        """Raise :class:`~tfc.errors.ConfigError` listing all problems; return ``self`` if valid.

        Checks: finite values, positive dimensions, taper within the slider, non-negative base
        recess, rails with ≥ 3 points, a positive area, one recess kind, a well-defined ramp
        plane, walls referencing existing profiles, rails and points of interest inside the
        outline (within ``OUTLINE_TOLERANCE · max(L, W)``), and well-formed wall profiles.
        """
        probs = self.problems(path)
        if probs:
            raise ConfigError(probs)
        return self

    # ------------------------------------------------------------------------------------
    # native TOML form (docs/dev/case_format.md)
    # ------------------------------------------------------------------------------------
    @classmethod
    def from_dict(cls, d: dict, path: str = "slider", base_dir: str | Path | None = None) -> "SliderGeometry":
        """Build a slider from the ``[slider]`` table of a case (display units).

        Three forms (docs/dev/case_format.md): ``builtin`` (+ ``params``), ``rail_file`` (a CML
        rail.dat, relative to ``base_dir``), or the native geometry (``length_mm``, ...,
        ``[[slider.rails]]``, ``[[slider.points_of_interest]]``, ``[[slider.wall_profiles]]``).
        Every problem is collected into one :class:`~tfc.errors.ConfigError` with field paths
        such as ``slider.rails[2].points_mm[3]`` (0-based indices) and "did you mean"
        suggestions for unknown keys.
        """
        if not isinstance(d, dict):
            raise ConfigError([Problem(path, f"expected a table, got {type(d).__name__}", d)])
        from .slider_config import from_reference, parse_native

        if "builtin" in d or "rail_file" in d:
            return from_reference(d, path, base_dir)
        geom, probs = parse_native(d, path)
        if probs:
            raise ConfigError(probs)
        assert geom is not None
        return geom

    def to_dict(self) -> dict:
        """The native ``[slider]`` table (display units); inverse of :meth:`from_dict`."""
        d: dict[str, Any] = {
            "name": self.name,
            "length_mm": _disp(self.length, "mm"),
            "width_mm": _disp(self.width, "mm"),
            "thickness_mm": _disp(self.thickness, "mm"),
            "base_recess_um": _disp(self.base_recess, "um"),
            "taper_length_um": _disp(self.taper_length, "um"),
            "taper_angle_mrad": _disp(self.taper_angle, "mrad"),
            "crown_nm": _disp(self.crown, "nm"),
            "camber_nm": _disp(self.camber, "nm"),
            "twist_nm": _disp(self.twist, "nm"),
        }
        rails = []
        for r in self.rails:
            rd: dict[str, Any] = {"name": r.name,
                                  "points_mm": [[_disp(px, "mm"), _disp(py, "mm")] for px, py in r.points]}
            if r.ramp_recess is not None:
                rd["ramp_recess_um"] = [_disp(v, "um") for v in r.ramp_recess]
            else:
                rd["recess_um"] = _disp(r.recess, "um")
            if r.walls is not None and np.any(r.walls != 0):
                rd["walls"] = [int(w) for w in r.walls]
            rails.append(rd)
        d["rails"] = rails
        d["points_of_interest"] = [{"name": p.name, "x_mm": _disp(p.x, "mm"), "y_mm": _disp(p.y, "mm")}
                                   for p in self.points_of_interest]
        if self.wall_profiles:
            d["wall_profiles"] = [{"name": w.name,
                                   "distance_um": [_disp(v, "um") for v in w.distances],
                                   "recess_um": [_disp(v, "um") for v in w.recesses]}
                                  for w in self.wall_profiles]
        return d


# =============================================================================================
# helpers
# =============================================================================================
def _check_nsub(n_sub: int) -> int:
    n = int(n_sub)
    if n < 1 or n != n_sub:
        raise ValueError(f"n_sub must be a positive integer, got {n_sub!r}")
    return n


def _sub_midpoints(faces: np.ndarray, n_sub: int) -> np.ndarray:
    """Midpoints of ``n_sub`` equal sub-intervals of every interval of ``faces``, increasing."""
    f = np.asarray(faces, dtype=float)
    frac = (np.arange(n_sub) + 0.5) / n_sub
    return (f[:-1, None] + np.diff(f)[:, None] * frac[None, :]).ravel()


def _disp(value: float | None, unit: str) -> float:
    v = float(from_si(float(value), unit)) if value is not None else 0.0
    # strip binary noise from the unit conversion (keeps TOML readable, round-trips to 1e-15)
    return float(f"{v:.15g}")
