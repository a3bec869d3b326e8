"""Static air-bearing solver: pressure for a given attitude and the flying attitude (spec §6.1–§6.6).

:class:`StaticAirBearing` caches everything that does not change between solves on one grid
(face geometry, surface-offset averages, disk velocities, sparsity pattern), so the TFC coupled
loop can call :meth:`~StaticAirBearing.solve_pressure` / :meth:`~StaticAirBearing.solve_attitude`
repeatedly with a new added-height (protrusion) field and the previous pressure as warm start.
"""
from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import ConvergenceError, CrashError
from ..geometry.grid import ABSGrid
from ..progress import VERBOSE, progress
from ..resources import map_large_arrays
from .conditions import Attitude, OperatingConditions, SuspensionLoad
from .flow_factors import FlowFactor, get_slip_model
from .reynolds import (AMG_MIN_UNKNOWNS, CrashWatch, FluxNetwork, NewtonInfo, check_spacing, face_fluxes, factorize,
                       newton_pressure, resolve_linear_solver, series_face_fluxes)
from .shear import ShearMoment
from ..threads import blas_limited

log = logging.getLogger(__name__)

#: face representations of the spacing: "average" (dual-cell mean) or "series" (sub-segments)
FACE_MODELS = ("average", "series")
BORDERED_SWITCH = 0.3  #: attitude residual below which solve_attitude switches to the bordered Newton
EDGE_TOL = 5e-10   #: sub-cell offset deviation from a plane (m) that marks a face as containing a step


def _sub_midpoints(a: np.ndarray, b: np.ndarray, n: int) -> np.ndarray:
    """Midpoints of n equal sub-intervals of each [a_k, b_k] → (len(a)·n,)."""
    t = (np.arange(n) + 0.5) / n
    return (a[:, None] + (b - a)[:, None] * t[None, :]).ravel()


def _offset_tensor(slider: Any, xs: np.ndarray, ys: np.ndarray) -> np.ndarray:
    """Surface offset on the tensor grid xs × ys (uses the geometry's tensor evaluator if any)."""
    fn = getattr(slider, "_surface_offset_tensor", None)
    if fn is not None:
        return np.asarray(fn(xs, ys), dtype=float)
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    return np.asarray(slider.surface_offset(X, Y), dtype=float)


@dataclass
class PressureSolution:
    """Pressure (Pa, nodes), spacing (m, nodes) and solver data of one Reynolds solve."""

    attitude: Attitude
    p: np.ndarray
    h: np.ndarray
    info: NewtonInfo
    P_int: np.ndarray = field(repr=False)
    lu: Any = field(repr=False, default=None)
    fluxes: Any = field(repr=False, default=None)
    h_faces: np.ndarray = field(repr=False, default=None)
    #: dP/dq (n interior, 3) of :meth:`StaticAirBearing.attitude_sensitivity`, kept for the shear stiffness
    dP_dq: np.ndarray | None = field(repr=False, default=None)


class StaticAirBearing:
    """Steady compressible generalized Reynolds solver on an :class:`ABSGrid` (spec §6.1, §6.5).

    Parameters
    ----------
    slider
        A ``SliderGeometry`` (or any object with ``length``, ``width``, ``surface_offset(x, y)``
        and ``points_of_interest``).
    grid : ABSGrid
        Node grid; P = p0 on its outline.
    conditions : OperatingConditions
        Disk speed, radius, skew and air properties.
    slip_model : str or FlowFactor
        A name from :data:`tfc.airbearing.SLIP_MODELS` (spec §6.2).
    n_sub : int
        Sub-samples per direction for the dual-cell averages of the surface offset (and the
        number of sub-segments of a series face).
    face_model : {"average", "series"}
        "average": one spacing per face, the dual-cell mean (arithmetic, area-weighted);
        "series": ``n_sub`` sub-segments along the flow direction, each with its cross-face mean
        spacing, combined exactly in series (:func:`~tfc.airbearing.reynolds.series_face_fluxes`),
        which resolves rail edges inside a cell to Δ/n_sub (spec §6.4).
    linear_solver : {"auto", "lu", "amg"}
        The Newton steps' linear solves: sparse LU, or BiCGStab preconditioned by a smoothed-aggregation
        multigrid cycle (:class:`~tfc.airbearing.reynolds.AMGKrylovSolve`, a fraction of the LU's
        memory on fine grids); "auto": the LU up to
        :data:`~tfc.airbearing.reynolds.AMG_MIN_UNKNOWNS` interior nodes, AMG above. Both converge
        to the same discrete solution (within the Newton tolerance).
    tol : float
        Pressure Newton tolerance: max |CV net flux| ≤ tol × the largest face flux.
    shear_moment : bool
        Include the moment of the ABS shear force about the pivot on the back face (lever: the
        slider's ``thickness``) in the attitude balance, :class:`~tfc.airbearing.shear.ShearMoment`
        (default, as CML Air); False gives spec §6.6's balance of pressure moments only.
    """

    def __init__(self, slider: Any, grid: ABSGrid, conditions: OperatingConditions,
                 slip_model: str | FlowFactor = "fk-wb2", *, n_sub: int = 4, tol: float = 1e-10,
                 max_newton: int = 80, face_model: str = "series", shear_moment: bool = True,
                 linear_solver: str = "auto"):
        self.slider, self.grid, self.cond = slider, grid, conditions
        self.model = get_slip_model(slip_model) if isinstance(slip_model, str) else slip_model
        self.slip_model_name = self.model.name
        self.tol, self.max_newton = float(tol), int(max_newton)
        #: keep the last attitude solve's LU as the preconditioner of the next one's Newton
        #: systems (:meth:`solve_attitude`; the coupled TFC loop turns it on: its successive
        #: solves differ by a small protrusion change). Off: every solve stands alone.
        self.carry_factorization = False
        self._carried = None
        if face_model not in FACE_MODELS:
            raise ValueError(f"face_model must be one of {FACE_MODELS}, got {face_model!r}")
        self.face_model = face_model
        self.L, self.W = float(slider.length), float(slider.width)
        if abs(grid.length - self.L) > 1e-9 * self.L or abs(grid.width - self.W) > 1e-9 * self.W:
            raise ValueError(f"grid {grid.length}x{grid.width} m does not match the slider {self.L}x{self.W} m")
        if (grid.nx - 2) * (grid.ny - 2) > AMG_MIN_UNKNOWNS:
            map_large_arrays()   # a large grid: its freed arrays go back to the system (issue 17 memory)
        self._build(int(n_sub))
        self.net.linear_solver = resolve_linear_solver(linear_solver, self.n)
        self.shear_moment = bool(shear_moment)
        self.pivot_height = float(getattr(slider, "thickness", 0.0) or 0.0) if self.shear_moment else 0.0
        Ux, Uy = conditions.velocity(self.X, self.Y, self.L, self.W)
        self.shear = ShearMoment(grid, Ux, Uy, lever=self.pivot_height, mu=conditions.viscosity, p0=conditions.p0,
                                 mean_free_path=conditions.mean_free_path,
                                 accommodation=getattr(conditions, "accommodation", 1.0))

    # ------------------------------------------------------------------------------------
    def _build(self, n_sub: int) -> None:
        g = self.grid
        nx, ny = g.nx, g.ny
        x, y, xf, yf = g.x, g.y, g.x_faces, g.y_faces
        X, Y = g.mesh()
        self.X, self.Y = X, Y
        self.offset = np.asarray(self.slider.surface_offset(X, Y), dtype=float)
        idx = -np.ones((nx, ny), dtype=np.int32)   # int32 node numbers: the face network's left/right (memory)
        ni, nj = nx - 2, ny - 2
        idx[1:-1, 1:-1] = np.arange(ni * nj).reshape(ni, nj)
        self.idx, self.n = idx, ni * nj
        # face dual-cell sub-cell offsets, mean spacing and rail-edge ("mixed") faces, evaluated
        # in blocks of nodes so no (m, m, n_faces) temporaries exist (spec §6.4)
        m = int(n_sub)
        self.n_sub = m
        t = (np.arange(m) + 0.5) / m
        self.seg_t = t
        ox, mix_x, so_x, sx_x, sy_x = self._face_subcells(x, yf, m, along="x")
        oy, mix_y, so_y, sx_y, sy_y = self._face_subcells(xf, y, m, along="y")
        xcx, ycx, xcy, ycy = self._face_centres()
        self._nfx = (nx - 1) * nj
        left = np.concatenate([idx[:-1, 1:-1].ravel(), idx[1:-1, :-1].ravel()])
        right = np.concatenate([idx[1:, 1:-1].ravel(), idx[1:-1, 1:].ravel()])
        length = np.concatenate([np.broadcast_to(g.cv_dy[1:-1][None, :], (nx - 1, nj)).ravel(),
                                 np.broadcast_to(g.cv_dx[1:-1][:, None], (ni, ny - 1)).ravel()])
        self.delta = np.concatenate([np.broadcast_to(np.diff(x)[:, None], (nx - 1, nj)).ravel(),
                                     np.broadcast_to(np.diff(y)[None, :], (ni, ny - 1)).ravel()])
        self.face_offset = np.concatenate([ox.ravel(), oy.ravel()])
        ux, _ = self.cond.velocity(xcx, ycx, self.L, self.W)
        _, uy = self.cond.velocity(xcy, ycy, self.L, self.W)
        self.Un = np.concatenate([np.broadcast_to(ux, xcx.shape).ravel(), np.broadcast_to(uy, xcy.shape).ravel()])
        self._face_basis = None   # built when asked (:attr:`face_basis`)
        self._kept_added: dict | None = None   # keep_spacing_parts: added-height parts of the last array
        # only faces whose dual cell contains a rail edge keep their sub-cells (m along the
        # flow, in series, × m across, in parallel); elsewhere the single-segment flux with the
        # mean spacing is second order already
        self.mixed = np.concatenate([mix_x, self._nfx + mix_y])
        self.seg_offset = np.concatenate([so_x, so_y], axis=2)           # (along, across, n_mixed)
        seg_x = np.concatenate([sx_x, sx_y], axis=2)
        seg_y = np.concatenate([sy_x, sy_y], axis=2)
        self.seg_basis = np.stack([np.ones_like(seg_x), self.L - seg_x, 0.5 * self.W - seg_y], axis=3)
        interior = (g.nx - 2, g.ny - 2)
        self.net = FluxNetwork(left, right, length, self.n, interior if self.n == interior[0] * interior[1] else None)
        self.cv_area = g.cv_area
        self.area_interior = g.cv_area[1:-1, 1:-1].ravel()
        self._x_int = X[1:-1, 1:-1].ravel()
        self._y_int = Y[1:-1, 1:-1].ravel()

    def _face_centres(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Centres (x, y) of the x-faces ((nx-1, ny-2) each) and of the y-faces ((nx-2, ny-1)), broadcast views."""
        g = self.grid
        x, y, xf, yf = g.x, g.y, g.x_faces, g.y_faces
        ni, nj = g.nx - 2, g.ny - 2
        xcx = np.broadcast_to((0.5 * (x[:-1] + x[1:]))[:, None], (g.nx - 1, nj))
        ycx = np.broadcast_to((0.5 * (yf[:-1] + yf[1:]))[1:-1][None, :], (g.nx - 1, nj))
        xcy = np.broadcast_to((0.5 * (xf[:-1] + xf[1:]))[1:-1][:, None], (ni, g.ny - 1))
        ycy = np.broadcast_to((0.5 * (y[:-1] + y[1:]))[None, :], (ni, g.ny - 1))
        return xcx, ycx, xcy, ycy

    @property
    def face_basis(self) -> np.ndarray:
        """:math:`\\partial h_f/\\partial(h_{TEC}, \\theta, \\varphi) = (1, L - x_f, W/2 - y_f)` at the
        face centres, (nf, 3). Built when asked, not kept (28 MB at 769², issue 17 memory): the
        same numbers every time; one assigned (a masked basis) is returned until replaced."""
        if self._face_basis is not None:
            return self._face_basis
        xcx, ycx, xcy, ycy = self._face_centres()
        nfx = self._nfx
        out = np.empty((nfx + xcy.size, 3))
        out[:, 0] = 1.0
        for part, xc, yc in ((slice(0, nfx), xcx, ycx), (slice(nfx, None), xcy, ycy)):   # x-, then y-faces
            out[part, 1] = (self.L - xc).ravel()
            out[part, 2] = (0.5 * self.W - yc).ravel()
        return out

    @face_basis.setter
    def face_basis(self, value: np.ndarray | None) -> None:
        self._face_basis = value

    @property
    def node_basis(self) -> np.ndarray:
        """:math:`\\partial h/\\partial(h_{TEC}, \\theta, \\varphi) = (1, L - x, W/2 - y)` at the nodes,
        (nx·ny, 3); built when asked, not kept (14 MB at 769²)."""
        out = np.empty((self.X.size, 3))
        out[:, 0] = 1.0
        out[:, 1] = (self.L - self.X).ravel()
        out[:, 2] = (0.5 * self.W - self.Y).ravel()
        return out

    #: sub-cell samples evaluated at once while building the face averages (bounds the memory)
    _BLOCK_SAMPLES = 1_000_000

    def _face_subcells(self, xa: np.ndarray, ya: np.ndarray, m: int, along: str):
        """Sub-cell offsets of the x-faces (``along="x"``: nodes ``xa = x``, dual edges ``ya = y_faces``)
        or the y-faces (``along="y"``: ``xa = x_faces``, ``ya = y``), evaluated in blocks of rows.

        Returns the face means (faces of that direction, in the solver's order), the indices of
        the mixed faces (their sub-cell offsets deviate from their least-squares plane by more
        than EDGE_TOL: rail steps; smooth crown/camber/ramps/taper are not), and for those the
        sub-cell offsets and sub-cell centres, each (m along, m across, n_mixed).
        """
        t = (np.arange(m) + 0.5) / m
        ta, tc = np.meshgrid(t, t, indexing="ij")
        A = np.stack([np.ones(m * m), ta.ravel(), tc.ravel()], axis=1)
        proj = np.eye(m * m) - A @ np.linalg.pinv(A)          # residual from the least-squares plane
        if along == "x":        # faces (i, j): i = 0..nx-2 along x, j = 1..ny-2
            n_rows, xs_all = xa.size - 1, _sub_midpoints(xa[:-1], xa[1:], m)
            ys = _sub_midpoints(ya[:-1], ya[1:], m)
            n_cols = ya.size - 3                               # interior j
            ycen = ys.reshape(-1, m)[1:-1]                     # (nj, m) across
        else:                   # faces (i, j): i = 1..nx-2, j = 0..ny-2 along y
            n_rows, xs_all = xa.size - 3, _sub_midpoints(xa[1:-2], xa[2:-1], m)
            ys = _sub_midpoints(ya[:-1], ya[1:], m)
            n_cols = ya.size - 1
            ycen = ys.reshape(-1, m)                            # (ny-1, m) along
        xcen = xs_all.reshape(-1, m)
        block = max(1, self._BLOCK_SAMPLES // (m * m * (n_cols + 2)))
        means, mixed, offs, segx, segy = [], [], [], [], []
        for r0 in range(0, n_rows, block):                      # blocks of rows, not grid cells
            r1 = min(n_rows, r0 + block)
            o = _offset_tensor(self.slider, xs_all[r0 * m:r1 * m], ys)
            if along == "x":    # (rows, m along, ny, m across) → interior j
                o = o.reshape(r1 - r0, m, -1, m)[:, :, 1:-1, :]
                so = np.transpose(o, (1, 3, 0, 2)).reshape(m, m, -1)
            else:               # (rows, m across, ny-1, m along)
                o = o.reshape(r1 - r0, m, -1, m)
                so = np.transpose(o, (3, 1, 0, 2)).reshape(m, m, -1)
            means.append(o.mean(axis=(1, 3)))
            if m > 1:
                dev = np.abs(proj @ so.reshape(m * m, -1)).max(axis=0)
                k = np.flatnonzero(dev > EDGE_TOL)
            else:
                k = np.zeros(0, dtype=np.int64)
            if k.size:
                rr, cc = np.divmod(k, n_cols)
                offs.append(so[:, :, k])
                if along == "x":
                    segx.append(np.broadcast_to(xcen[r0 + rr].T[:, None, :], (m, m, k.size)))
                    segy.append(np.broadcast_to(ycen[cc].T[None, :, :], (m, m, k.size)))
                else:
                    segx.append(np.broadcast_to(xcen[r0 + rr].T[None, :, :], (m, m, k.size)))
                    segy.append(np.broadcast_to(ycen[cc].T[:, None, :], (m, m, k.size)))
                mixed.append(r0 * n_cols + k)
        empty = np.zeros((m, m, 0))
        cat = lambda parts: np.concatenate(parts, axis=2) if parts else empty  # noqa: E731
        return (np.concatenate(means, axis=0), np.concatenate(mixed) if mixed else np.zeros(0, dtype=np.int64),
                cat(offs), cat(segx), cat(segy))

    # ------------------------------------------------------------------------------------
    def _grid_field(self, added: np.ndarray) -> np.ndarray:
        a = np.asarray(added, dtype=float)
        if a.shape != self.grid.shape:
            raise ValueError(f"added_height must have the grid shape {self.grid.shape}, got {a.shape}")
        return a

    def keep_spacing_parts(self) -> None:
        """Keep the face basis and the added height's face and sub-cell parts of the last added
        height passed, so that a further face/segment spacing of the same array costs only the
        attitude plane. For a caller that solves many films on one added height and never changes
        that array in place: the coupling iterations of a time step
        (:class:`~tfc.airbearing.transient.TransientAirBearing`, whose disk is sampled once per
        step). The parts are recognized by the array's identity; off by default (the basis is
        28 MB at 769², issue 17 memory)."""
        if self._face_basis is None:
            self._face_basis = self.face_basis
        if self._kept_added is None:
            self._kept_added = {}

    def _kept(self, what: str, added: np.ndarray, compute):
        """``compute(added)``, kept for the last array (by identity) under :meth:`keep_spacing_parts`."""
        kept = self._kept_added
        if kept is None:
            return compute(added)
        hit = kept.get(what)
        if hit is not None and hit[0] is added:
            return hit[1]
        out = compute(added)
        kept[what] = (added, out)
        return out

    def _added_faces(self, added: np.ndarray | None) -> np.ndarray | float:
        if added is None:
            return 0.0
        return self._kept("faces", added, self._face_means)

    def _face_means(self, added: np.ndarray) -> np.ndarray:
        a = self._grid_field(added)
        ax = 0.5 * (a[:-1, 1:-1] + a[1:, 1:-1])
        ay = 0.5 * (a[1:-1, :-1] + a[1:-1, 1:])
        return np.concatenate([ax.ravel(), ay.ravel()])

    def spacing(self, attitude: Attitude, added_height: np.ndarray | None = None) -> np.ndarray:
        """Node spacing :math:`h = h_{TEC} + \\theta(L-x) + \\varphi(W/2-y) + s - a` (m), (nx, ny)."""
        h = attitude.plane(self.X, self.Y, self.L, self.W) + self.offset
        if added_height is not None:
            h = h - np.asarray(added_height, dtype=float)
        return h

    def face_spacing(self, attitude: Attitude, added_height: np.ndarray | None = None) -> np.ndarray:
        """Face spacings (nf,): dual-cell means."""
        q = np.array(attitude.as_tuple())
        return self.face_basis @ q + self.face_offset - self._added_faces(added_height)

    def segment_spacing(self, attitude: Attitude, added_height: np.ndarray | None = None) -> np.ndarray:
        """Sub-cell spacings (m along, m across, n_mixed) of the faces that contain a rail edge."""
        q = np.array(attitude.as_tuple())
        added = 0.0 if added_height is None else self._kept("segments", added_height, self._mixed_segments)
        return self.seg_basis @ q + self.seg_offset - added

    def _mixed_segments(self, added: np.ndarray) -> np.ndarray | float:
        seg = self._added_segments(added)
        return seg if np.isscalar(seg) else seg[:, :, self.mixed]

    def _added_segments(self, added: np.ndarray | None) -> np.ndarray | float:
        if added is None:
            return 0.0
        a = self._grid_field(added)
        t = self.seg_t[:, None]
        ax = (a[:-1, 1:-1].ravel()[None, :] * (1 - t) + a[1:, 1:-1].ravel()[None, :] * t)
        ay = (a[1:-1, :-1].ravel()[None, :] * (1 - t) + a[1:-1, 1:].ravel()[None, :] * t)
        return np.concatenate([ax, ay], axis=1)[:, None, :]

    def film_faces(self, attitude: Attitude, added_height: np.ndarray | None = None,
                   p: np.ndarray | None = None):
        """The face network with its segment spacings (:class:`~tfc.airbearing.film_faces.FilmFaces`),
        for film quantities evaluated consistently with the Reynolds fluxes (viscous heating)."""
        from .film_faces import film_faces

        return film_faces(self, attitude, added_height, p)

    def flux_function(self, hf, want_dh: bool = False):
        """Face-flux closure for spacings ``hf`` (nf,) or (hf, h_seg) for series faces."""
        c = self.cond
        kw = dict(p0=c.p0, mu=c.viscosity, mean_free_path=c.mean_free_path, model=self.model)
        if self.face_model != "series" or isinstance(hf, np.ndarray):
            h = hf[0] if isinstance(hf, tuple) else hf
            return lambda PL, PR: face_fluxes(PL, PR, h, self.Un, self.delta, want_dh=want_dh, **kw)
        havg, hseg = hf
        mix = self.mixed
        Un_m, d_m = self.Un[mix], self.delta[mix]
        basis = self.seg_basis if want_dh else None

        def flux(PL, PR):
            ff = face_fluxes(PL, PR, havg, self.Un, self.delta, want_dh=want_dh, **kw)
            fm = series_face_fluxes(PL[mix], PR[mix], hseg, Un_m, d_m, basis_seg=basis, **kw)
            ff.F[mix], ff.dF_dPL[mix], ff.dF_dPR[mix] = fm.F, fm.dF_dPL, fm.dF_dPR
            if want_dh:
                dq = ff.dF_dh[:, None] * self.face_basis
                dq[mix] = fm.dF_dq
                ff.dF_dq = dq
            return ff
        return flux

    def solve_pressure(self, attitude: Attitude, added_height: np.ndarray | None = None,
                       p_init: np.ndarray | None = None, history: list | None = None,
                       tol: float | None = None, preconditioner=None) -> PressureSolution:
        """Steady pressure (Pa) for a given attitude; Newton from ``p_init`` (Pa, nodes) or ambient.

        ``tol`` overrides the solver's Newton tolerance (looser inside early attitude iterations);
        ``preconditioner``, the LU of a nearby Jacobian, solves the Newton systems by GMRES
        (:func:`~tfc.airbearing.reynolds.newton_pressure`).
        Raises CrashError if the spacing is ≤ 0 anywhere, ConvergenceError if Newton fails.
        """
        h = self.spacing(attitude, added_height)
        hf = self.face_spacing(attitude, added_height)
        check_spacing(h, history, f" at attitude h_tec={attitude.h_tec * 1e9:.4g} nm")
        check_spacing(hf, history, " (face average)")
        if self.face_model == "series":
            hs = self.segment_spacing(attitude, added_height)
            if hs.size:
                check_spacing(hs, history, " (face sub-cell)")
            hf = (hf, hs)
        if p_init is None:
            P0 = np.ones(self.n)
        else:
            P0 = np.maximum(np.asarray(p_init, float)[1:-1, 1:-1].ravel() / self.cond.p0, 1e-3)
        P, info, lu = newton_pressure(self.net, self.flux_function(hf), P0, tol=self.tol if tol is None else tol,
                                      max_iter=self.max_newton, what="Reynolds pressure solve",
                                      preconditioner=preconditioner)
        p = np.full(self.grid.shape, self.cond.p0)
        p[1:-1, 1:-1] = P.reshape(self.grid.nx - 2, self.grid.ny - 2) * self.cond.p0
        return PressureSolution(attitude, p, h, info, P, lu, None, hf)

    # ------------------------------------------------------------------------------------
    def load_point(self, susp: SuspensionLoad) -> tuple[float, float]:
        return 0.5 * self.L + susp.offset_x, 0.5 * self.W + susp.offset_y

    def forces(self, p: np.ndarray, xp: float, yp: float) -> np.ndarray:
        """Air force and moments about (xp, yp): :math:`F = \\int (p-p_0)\\,dA`,
        :math:`M_p = \\int (p-p_0)(x_p - x)\\,dA` (pitch-up), :math:`M_r = \\int (p-p_0)(y_p - y)\\,dA`
        (roll-up)."""
        dp = (p - self.cond.p0) * self.cv_area
        return np.array([dp.sum(), (dp * (xp - self.X)).sum(), (dp * (yp - self.Y)).sum()])

    def attitude_sensitivity(self, sol: PressureSolution, xp: float, yp: float,
                             added_height: np.ndarray | None = None) -> np.ndarray:
        """Stiffness :math:`\\partial(F, M_p, M_r)/\\partial(h_{TEC}, \\theta, \\varphi)` at a converged pressure.

        Direct sensitivity: :math:`dP/dq = -J^{-1}\\,\\partial R/\\partial q` with the factorized
        Reynolds Jacobian J and :math:`\\partial R/\\partial q = \\sum_f \\partial F_f/\\partial h_f\\,
        \\partial h_f/\\partial q` (exact derivative of the discrete equations).
        """
        sol.dP_dq = self.pressure_sensitivity(sol)
        return self.force_weights(xp, yp) @ sol.dP_dq

    def pressure_sensitivity(self, sol: PressureSolution) -> np.ndarray:
        """:math:`dP/dq = -J^{-1}\\,\\partial R/\\partial q` (n interior nodes, 3) at a converged pressure."""
        hf = sol.h_faces
        ff = self.flux_function(hf, want_dh=True)(*self.net.gather(sol.P_int))
        C = self.net.sensitivity(ff, self.face_basis)
        J = self.net.jacobian(ff) if sol.lu is None else None
        ff = None  # the face fluxes and their derivatives go before the factorization and solves (memory)
        if sol.lu is None:  # released to save memory (one LU alive at a time): factorize again
            sol.lu = factorize(J, "attitude sensitivity", order=self.net.order, solver=self.net.linear_solver)
        del J
        return -sol.lu.solve(C)

    def shear_torques(self, sol: PressureSolution) -> np.ndarray:
        """(T^s_p, T^s_r) (N m): the moment of the ABS shear about the pivot
        (:class:`~tfc.airbearing.shear.ShearMoment`; zeros when ``shear_moment`` is off)."""
        return self.shear.torques(sol.p, sol.h)

    def shear_stiffness(self, sol: PressureSolution) -> np.ndarray:
        """∂(0, T^s_p, T^s_r)/∂(h_TEC, θ, φ) (3×3) along the Reynolds solution:
        :math:`\\partial T^s/\\partial q|_P + \\partial T^s/\\partial P\\; dP/dq` (exact; dP/dq of the
        last :meth:`attitude_sensitivity` of ``sol``)."""
        K = np.zeros((3, 3))
        if self.pivot_height == 0.0:
            return K
        gP, gq = self._shear_gradients(sol.p, sol.h)
        V = sol.dP_dq if sol.dP_dq is not None else self.pressure_sensitivity(sol)
        K[1:] = gP @ V + gq
        return K

    def _shear_gradients(self, p: np.ndarray, h: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """∂T^s/∂P (2, n interior, scaled pressure P = p/p0) and ∂T^s/∂q at fixed P (2, 3)."""
        dTp, dTh = self.shear.derivatives(p, h)
        moving = self._spacing_moves(h)
        if moving is not None:
            dTh = dTh * moving
        return dTp[:, 1:-1, 1:-1].reshape(2, -1) * self.cond.p0, dTh.reshape(2, -1) @ self.node_basis

    def _spacing_moves(self, h: np.ndarray) -> np.ndarray | None:
        """Nodes whose spacing follows the attitude (None: all; a clamped spacing does not)."""
        return None

    def force_weights(self, xp: float, yp: float) -> np.ndarray:
        """:math:`\\partial(F, M_p, M_r)/\\partial P` (3, n interior nodes) for the scaled pressure
        P = p/p0, moments about (xp, yp) in the senses of :meth:`forces`."""
        w = self.area_interior * self.cond.p0
        return np.stack([w, w * (xp - self._x_int), w * (yp - self._y_int)])

    # ------------------------------------------------------------------------------------
    def _balance_setup(self, susp: SuspensionLoad, initial: Attitude | None):
        """Preload, load point, start attitude and residual scales of the balance (spec §6.6)."""
        F0 = float(susp.preload)
        if not F0 > 0:
            raise ValueError(f"preload must be > 0 N, got {F0}")
        xp, yp = self.load_point(susp)
        q = np.array((initial or Attitude(10e-9, 100e-6, 0.0)).as_tuple(), dtype=float)
        return F0, xp, yp, q, np.array([F0, F0 * self.L, F0 * self.W])

    @blas_limited
    def solve_attitude(self, suspension: Any, initial: Attitude | None = None,
                       added_height: np.ndarray | None = None, p_init: np.ndarray | None = None, *,
                       tol: float = 1e-5, max_iterations: int = 60, crash_patience: int = 8,
                       method: str = "bordered"):
        """Flying attitude balancing the suspension load (spec §6.6) → :class:`StaticResult`.

        ``method="bordered"`` (default): nested iterations (below) until the attitude residual is
        below ``BORDERED_SWITCH``, then full Newton on pressure and attitude together
        (:meth:`_bordered_newton`, one factorization per iteration); if that stalls the nested
        iteration resumes. ``method="nested"``:

        Newton on (h_TEC, θ, φ) with the exact attitude Jacobian from :meth:`attitude_sensitivity`
        (one factorization reused, three extra back-substitutions), each trial attitude's pressure
        warm-started from the last one. Residual (CML measure)
        :math:`(|F - F_0| + |M_p + T_p|/L + |M_r + T_r|/W)/F_0 <` ``tol``. Steps are limited so
        that the minimum spacing shrinks by at most 70 % per iteration; when the full Newton step
        would put the spacing ≤ 0 in ``crash_patience`` consecutive iterations while the minimum
        spacing fell tenfold, the slider is driven into the disk and CrashError is raised; no convergence in ``max_iterations`` raises ConvergenceError (with history).

        With :attr:`carry_factorization` (the coupled TFC loop), a warm-started solve (``p_init``
        given) solves its first pressure Newton and its bordered Newton systems by GMRES on the
        LU the previous solve ended with, and factorizes where that does not converge and once at
        the converged point (the stiffness, and the LU carried to the next solve): at 193² about
        one LU per solve instead of four, the same attitude to the Newton tolerances.
        """
        from .results import build_result

        t0 = time.perf_counter()
        if method not in ("bordered", "nested"):
            raise ValueError(f"method must be 'bordered' or 'nested', got {method!r}")
        susp = SuspensionLoad.from_obj(suspension)
        F0, xp, yp, q, scale = self._balance_setup(susp, initial)
        hist: list[dict] = []
        newton_total = 0

        # the last solve's LU preconditions this one's first pressure solve and bordered Newton when
        # this one is warm-started (from a nearby pressure; a cold start stands alone)
        carried = self._carried if p_init is not None else None
        self._carried = None

        def evaluate(qv, pinit, ptol=None, preconditioner=None):
            s = self.solve_pressure(Attitude(*qv), added_height, pinit, history=hist, tol=ptol,
                                    preconditioner=preconditioner)
            f = self.forces(s.p, xp, yp)
            tp, tr, _, _ = susp.torques(qv[1], qv[2])
            e = (f + np.array([-F0, tp, tr])) / scale
            if self.pivot_height:
                e[1:] += self.shear_torques(s) / scale[1:]
            return s, f, e

        ptol = min(self.tol, 1e-2 * tol)   # pressure accuracy well below the attitude tolerance
        sol, f, e = evaluate(q, p_init, ptol, carried)
        newton_total += sol.info.iterations
        tried = False
        crash = CrashWatch(crash_patience)
        hnode = self.spacing(Attitude(*q), added_height)
        with progress("static attitude", total=None, logger=log, level=VERBOSE) as prog:
            for it in range(max_iterations + 1):
                res = float(np.sum(np.abs(e)))
                hist.append({"iteration": it, "residual": res, "h_tec_nm": q[0] * 1e9,
                             "pitch_urad": q[1] * 1e6, "roll_urad": q[2] * 1e6,
                             "newton": sol.info.iterations})
                prog.step(f"it {it}: residual {res:.3e}, h_tec {q[0] * 1e9:.4f} nm")
                if method == "bordered" and not tried and tol <= res < BORDERED_SWITCH:
                    tried = True
                    try:
                        qb, solb, Kb, itb, nb = self._bordered_newton(
                            q, sol, susp, xp, yp, scale, added_height, tol, ptol, max_iterations - it, hist,
                            crash_patience, carried)
                        self._keep_factorization(solb)
                        wall = time.perf_counter() - t0
                        return build_result(self, solb, susp, Kb, hist, it + itb, newton_total + nb, wall,
                                            added_height)
                    except ConvergenceError as exc:
                        if not exc.what.endswith("(bordered)"):
                            raise
                        log.info("bordered Newton failed (%s); continuing with the nested iteration", exc.detail)
                if res < tol and sol.info.residual > ptol:
                    # converged on a loosely solved pressure: finish the pressure solve, re-check
                    sol, f, e = evaluate(q, sol.p, ptol)
                    newton_total += sol.info.iterations
                    res = float(np.sum(np.abs(e)))
                    hist[-1]["residual"] = res
                if not sol.info.lu_current and (res < tol or sol.lu is carried):
                    # after chord steps: the reported stiffness from a fresh Jacobian; the attitude
                    # steps from the carried LU's Jacobian neither
                    sol.lu = None
                K = self.attitude_sensitivity(sol, xp, yp, added_height)
                if res < tol:
                    break
                if it == max_iterations:
                    raise ConvergenceError("static attitude", hist,
                                           f"residual {res:.3e} > tolerance {tol:.1e}")
                sol.lu = None  # K is computed: the trial solves below need not share memory with it
                _, _, dtp, dtr = susp.torques(q[1], q[2])
                Jq = (K + self.shear_stiffness(sol) + np.diag([0.0, dtp, dtr])) / scale[:, None]
                try:
                    dq = np.linalg.solve(Jq, -e)
                except np.linalg.LinAlgError as exc:
                    raise ConvergenceError("static attitude", hist, "singular attitude Jacobian") from exc
                dh = (self.node_basis @ dq).reshape(self.grid.shape)
                neg = dh < 0
                alpha = 1.0
                if neg.any():
                    alpha = min(1.0, float(np.min(0.7 * hnode[neg] / -dh[neg])))
                    crash.observe(hnode, dh, hist)
                best = None
                for _ in range(6):
                    qn = q + alpha * dq
                    if best is not None:  # one LU alive at a time: K refactorizes if this trial stays best
                        best[2].lu = None
                    try:
                        # inexact inner solves while the attitude is far from equilibrium
                        sn, fn, en = evaluate(qn, sol.p, max(ptol, min(1e-4, 1e-4 * res)))
                    except ConvergenceError:
                        alpha *= 0.5
                        continue
                    newton_total += sn.info.iterations
                    rn = float(np.sum(np.abs(en)))
                    if best is None or rn < best[0]:
                        best = (rn, qn, sn, fn, en)
                    else:
                        sn.lu = None
                    if rn < res or rn < tol:
                        break
                    alpha *= 0.5
                if best is None:
                    raise ConvergenceError("static attitude", hist, "pressure solves failed along the step")
                _, q, sol, f, e = best
                hnode = self.spacing(Attitude(*q), added_height)
        self._keep_factorization(sol)
        wall = time.perf_counter() - t0
        return build_result(self, sol, susp, K, hist, it, newton_total, wall, added_height)

    def _keep_factorization(self, sol: PressureSolution) -> None:
        """Carry the converged solve's LU (that of its stiffness) to the next solve."""
        if self.carry_factorization and self.net.linear_solver == "lu":
            self._carried = sol.lu

    def _bordered_newton(self, q, sol, susp, xp, yp, scale, added_height, tol, ptol, max_iterations,
                         hist, crash_patience, carried=None):
        r"""Full Newton on (P, h_TEC, θ, φ) with the bordered Jacobian (spec §6.6).

        .. math::
            \begin{pmatrix} J & C \\ G & H \end{pmatrix}
            \begin{pmatrix} \delta P \\ \delta q \end{pmatrix} = -\begin{pmatrix} R \\ E \end{pmatrix},
            \quad (H - G J^{-1} C)\,\delta q = -E - G J^{-1}(-R),\quad
            \delta P = -J^{-1}(R + C\,\delta q)

        with C = ∂R/∂q (analytic face derivatives), G = ∂E/∂P (force/moment quadrature, plus the
        shear moment's ∂T^s/∂P), H = ∂E/∂q at fixed P (suspension stiffness, the shear moment's
        ∂T^s/∂q, :class:`~tfc.airbearing.shear.ShearMoment`); one LU of J and four back-substitutions per iteration.
        With ``carried``, the LU of a nearby Jacobian (the previous coupling iteration's), each
        Newton system is solved instead by GMRES preconditioned with the same block elimination
        on the carried LU (:func:`_bordered_step_gmres`), and J is factorized only where that does
        not converge (then for the remaining iterations) and once at the converged point, for
        the stiffness.
        Globalized by the positivity and spacing step limits and a backtracking line search on
        max|R|/s + Σ|E|. Returns (q, PressureSolution, K, iterations, factorizations).
        """
        F0 = scale[0]
        p0 = self.cond.p0
        w = self.area_interior * p0
        Gu = np.stack([w, w * (xp - self._x_int), w * (yp - self._y_int)])
        G = Gu / scale[:, None]
        P = sol.P_int.copy()
        q = np.array(q, dtype=float)

        def full(Pv):
            p = np.full(self.grid.shape, p0)
            p[1:-1, 1:-1] = Pv.reshape(self.grid.nx - 2, self.grid.ny - 2) * p0
            return p

        def state(Pv, qv, want_dh=True):
            att = Attitude(*qv)
            check_spacing(self.spacing(att, added_height), hist, " (bordered Newton)")
            hf = self.face_spacing(att, added_height)
            check_spacing(hf, hist, " (face average)")
            if self.face_model == "series":
                hs = self.segment_spacing(att, added_height)
                if hs.size:
                    check_spacing(hs, hist, " (face sub-cell)")
                hf = (hf, hs)
            ff = self.flux_function(hf, want_dh=want_dh)(*self.net.gather(Pv))
            R = self.net.residual(ff.F)
            tp, tr, _, _ = susp.torques(qv[1], qv[2])
            E = (Gu @ (Pv - 1.0) + np.array([-F0, tp, tr])) / scale
            if self.pivot_height:
                E[1:] += self.shear.torques(full(Pv), self.spacing(att, added_height)) / scale[1:]
            return hf, ff, R, E

        hf, ff, R, E = state(P, q)
        sR = max(float(np.max(np.abs(ff.F * self.net.length))), 1e-300)
        lu = sol.lu
        lu_exact = sol.info.lu_current   # the LU is of J at (or a tolerance from) an iterate
        if carried is not None and lu is not None:   # the pressure solve's LU is the newer one
            carried = lu
        nfac = 0
        block = None
        crash = CrashWatch(crash_patience)
        res0 = float(np.sum(np.abs(E)))
        for it in range(max_iterations + 1):
            res = float(np.sum(np.abs(E)))
            if it >= 8 and res > 0.5 * res0:
                raise ConvergenceError("static attitude (bordered)", hist, "stalled")
            rp = float(np.max(np.abs(R))) / sR
            hist.append({"iteration": it, "residual": res, "h_tec_nm": q[0] * 1e9, "pitch_urad": q[1] * 1e6,
                         "roll_urad": q[2] * 1e6, "newton": 1, "reynolds_residual": rp})
            log.debug("static attitude (bordered) it %d: residual %.3e, Reynolds %.2e, h_tec %.4f nm",
                     it, res, rp, q[0] * 1e9)
            if res < tol and rp <= ptol:
                p = full(P)
                att = Attitude(*q)
                sol = PressureSolution(att, p, self.spacing(att, added_height), NewtonInfo(it, rp, []), P,
                                       lu if lu_exact else None, None, hf)
                K = self.attitude_sensitivity(sol, xp, yp, added_height)
                return q, sol, K, it, nfac
            if it == max_iterations:
                raise ConvergenceError("static attitude", hist,
                                       f"residual {res:.3e} > tolerance {tol:.1e} (bordered Newton)")
            if ff.dF_dq is None and ff.dF_dh.size == 0:  # an accepted trial: its derivatives now (same values)
                ff = self.flux_function(hf, want_dh=True)(*self.net.gather(P))
            _, _, dtp, dtr = susp.torques(q[1], q[2])
            Gq, H = G, np.diag([0.0, dtp, dtr]) / scale
            if self.pivot_height:  # the shear moment's exact derivatives keep the Newton quadratic
                gP, gq = self._shear_gradients(full(P), self.spacing(Attitude(*q), added_height))
                Gq, H = G.copy(), H.copy()
                Gq[1:] += gP / scale[1:, None]
                H[1:] += gq / scale[1:, None]
            step = None
            if carried is not None:
                J = self.net.jacobian(ff)
                C = self.net.sensitivity(ff, self.face_basis)
                if block is None:   # the preconditioner's C and Schur complement, kept for the solve
                    block = _carried_block(carried, C, Gq, H)
                step = None if block is None else _bordered_step_gmres(J, C, Gq, H, R, E, sR, carried, block)
                del J
                if step is None:
                    log.debug("static attitude (bordered) it %d: GMRES on the carried LU did not converge; "
                              "factorizing", it)
                    carried = None
                else:
                    lu, lu_exact = carried, False
            if step is not None:
                dP, dq = step
                ff = None
            else:
                # the first iteration is at the pressure solve's converged P: its last factorization, at
                # an iterate O(tolerance) away, is the Jacobian there, to round-off
                reuse = it == 0 and lu is not None and lu_exact
                if not reuse:
                    lu = sol.lu = None  # one LU alive at a time (the caller refactorizes if it resumes)
                J = None if reuse else self.net.jacobian(ff)
                C = self.net.sensitivity(ff, self.face_basis)
                ff = None  # face fluxes and their attitude derivatives: no longer needed (memory)
                if not reuse:
                    lu = factorize(J, "bordered Newton", hist, self.net.order, solver=self.net.linear_solver)
                    lu_exact = True
                    nfac += 1
                del J
                u0 = lu.solve(-R)
                V = lu.solve(C)
                S = H - Gq @ V
                try:
                    dq = np.linalg.solve(S, -E - Gq @ u0)
                except np.linalg.LinAlgError as exc:
                    raise ConvergenceError("static attitude (bordered)", hist, "singular Schur complement") from exc
                dP = u0 - V @ dq
            alpha = 1.0
            neg = dP < 0
            if neg.any():
                alpha = min(alpha, float(np.min(0.5 * P[neg] / -dP[neg])))
            hnode = self.spacing(Attitude(*q), added_height)
            dh = (self.node_basis @ dq).reshape(self.grid.shape)
            negh = dh < 0
            if negh.any():
                alpha = min(alpha, float(np.min(0.7 * hnode[negh] / -dh[negh])))
                crash.observe(hnode, dh, hist)
            merit = rp + res
            best = None
            for _ in range(10):
                Pn, qn = P + alpha * dP, q + alpha * dq
                st = None
                try:  # the trials' merit needs no derivatives (memory: ~5 face arrays less per trial)
                    st = state(Pn, qn, want_dh=False)
                except CrashError:
                    alpha *= 0.5
                    continue
                mn = float(np.max(np.abs(st[2]))) / sR + float(np.sum(np.abs(st[3])))
                if np.isfinite(mn) and (best is None or mn < best[0]):
                    best = (mn, Pn, qn, st)
                if np.isfinite(mn) and mn <= (1.0 - 1e-4 * alpha) * merit:
                    break
                alpha *= 0.5
            if best is None or best[0] >= merit:
                raise ConvergenceError("static attitude (bordered)", hist, "no decrease along the Newton step")
            _, P, q, (hf, ff, R, E) = best
            best = st = None


def _carried_block(lu, C: np.ndarray, Gq: np.ndarray, H: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
    """:math:`(\\tilde V, \\tilde S) = (M^{-1}C, H - G M^{-1}C)` of :func:`_bordered_step_gmres`'s
    preconditioner (three back-substitutions; kept for the iterations of one attitude solve, where C
    changes little: it preconditions, the Krylov iteration uses the current C); None if singular."""
    Vt = lu.solve(C)
    S = H - Gq @ Vt
    if not np.all(np.isfinite(S)) or abs(np.linalg.det(S)) == 0.0:
        return None
    return Vt, S


def _bordered_step_gmres(J, C: np.ndarray, Gq: np.ndarray, H: np.ndarray, R: np.ndarray, E: np.ndarray,
                         sR: float, lu, block: tuple[np.ndarray, np.ndarray]
                         ) -> tuple[np.ndarray, np.ndarray] | None:
    r"""Newton step (δP, δq) of the bordered system by GMRES with a carried LU.

    The bordered system of :meth:`StaticAirBearing._bordered_newton`, solved by GMRES
    (:func:`~tfc.airbearing.krylov.stale_lu_gmres`) on its scaled form

    .. math::
        \begin{pmatrix} J/s_R & C/s_R \\ G & H \end{pmatrix}
        \begin{pmatrix} \delta P \\ \delta q \end{pmatrix} = -\begin{pmatrix} R/s_R \\ E \end{pmatrix}

    (both blocks of the residual dimensionless, as in the merit function), right-preconditioned
    by the block elimination with the carried LU M of a nearby Jacobian in the place of J:
    :math:`\tilde V = M^{-1}C`, :math:`\tilde S = H - G\tilde V`, and per application one
    back-substitution, :math:`y = M^{-1}(s_R r_P)`, :math:`z_q = \tilde S^{-1}(r_q - G y)`,
    :math:`z_P = y - \tilde V z_q` (``block`` = :math:`(\tilde V, \tilde S)`,
    :func:`_carried_block`). ``None`` when GMRES does not converge (the caller factorizes J)."""
    from .krylov import stale_lu_gmres
    from .reynolds import STALE_LU_RTOL

    n = J.shape[0]
    Vt, S = block

    class Bordered:
        def __matmul__(self, z):
            zP, zq = z[:n], z[n:]
            return np.concatenate([(J @ zP + C @ zq) / sR, Gq @ zP + H @ zq])

    def psolve(r):
        y = lu.solve(sR * r[:n])
        zq = np.linalg.solve(S, r[n:] - Gq @ y)
        return np.concatenate([y - Vt @ zq, zq])

    x = stale_lu_gmres(Bordered(), -np.concatenate([R / sR, E]), psolve, rtol=STALE_LU_RTOL)
    if x is None:
        return None
    return x[:n], x[n:]
