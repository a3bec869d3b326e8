"""Spacings of a coupled equilibrium on the continuous slider surface (spec §8.1, §8.2).

The air bearing flies on the FE protrusion sampled at its grid nodes, so the minimum over those
nodes misses the top of a dome narrower than a few cells: on the quick start (193², a 3 µm
read-gap ridge on the transducer) the node minimum is 0.075 nm above the true one, and it jumps
up and down from grid to grid as the nodes fall on or beside the ridge — that sampling, not the
Reynolds solution, made the air-bearing part of the grid-error estimate (docs/tfc_loop.md,
"What the minimum-spacing estimate measures"). The spacing itself is known everywhere: the
attitude plane plus the exact recess of the rail geometry minus the FE body's Q1 protrusion,

.. math::

    h(x, y) = h_{TEC} + \\theta\\,(L - x) + \\varphi\\,(W/2 - y) + r(x, y) - \\delta_{FE}(x, y),

with :math:`\\delta_{FE}` the protrusion the coupled loop flies on (raw, or relative to its
window minimum). :func:`surface_spacings` evaluates it at the points where its minimum can lie
— the FE ABS nodes (δ is bilinear on each FE ABS cell and the plane is linear, so on a flat pad
the minimum of h is at an FE node), the air-bearing nodes (rail corners and edges the FE node
planes do not follow) and the points of interest — and reports the minimum over all of them and
the spacing at each point of interest from the Q1 field itself.
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np
from scipy.interpolate import RegularGridInterpolator

from tfc.airbearing.conditions import Attitude


def surface_spacings(static, slider, body_solution, protrusion, relative: bool):
    """The static result with its spacings taken on the continuous surface (module docstring).

    Parameters
    ----------
    static : tfc.airbearing.results.StaticResult
        The converged air bearing of the coupled point (its attitude, and its grid spacing with
        the protrusion it flew on, ``static.added_height``).
    slider : tfc.geometry.Slider
        The slider (recess :meth:`~tfc.geometry.Slider.surface_offset`, points of interest).
    body_solution : fem_models.BodySolution
        The FE solution of the point (``abs_protrusion`` on the ABS node planes ``body_mesh.x × y``).
    protrusion : fem_models.solver.ProtrusionField
        That solution on the air-bearing grid (``raw``, ``relative``, ``window_min``).
    relative : bool
        Whether the loop flies on the protrusion relative to its window minimum (``[coupling]
        protrusion = "relative"``) or on the raw one.

    Returns
    -------
    StaticResult
        A copy with ``min_spacing``, ``min_spacing_x``, ``min_spacing_y`` and ``poi_fh`` of the
        continuous surface; every field on the grid (``spacing``, pressure, ...) is unchanged.
    """
    s = static
    L, W = slider.length, slider.width
    bm = body_solution.body_mesh
    shift = protrusion.window_min if relative else 0.0
    delta_fe = np.asarray(body_solution.abs_protrusion, float) - shift

    def plane(x, y):
        return Attitude(s.fh, s.pitch, s.roll).plane(x, y, L, W)

    # FE ABS nodes on the slider's outline (the body may be a little larger than the rail outline)
    xs = bm.x[(bm.x >= 0.0) & (bm.x <= L)]
    ys = bm.y[(bm.y >= 0.0) & (bm.y <= W)]
    ix, iy = np.searchsorted(bm.x, xs), np.searchsorted(bm.y, ys)
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    h_fe = plane(X, Y) + slider.surface_offset_tensor(xs, ys) - delta_fe[np.ix_(ix, iy)]
    # air-bearing nodes, with the same (final) field as the FE nodes
    field = protrusion.relative if relative else protrusion.raw
    flown = s.added_height if s.added_height is not None else 0.0
    h_ab = s.spacing + flown - field
    # points of interest: the Q1 field at the point itself
    q1 = RegularGridInterpolator((bm.x, bm.y), delta_fe, method="linear", bounds_error=False, fill_value=None)
    pois = list(getattr(slider, "points_of_interest", []) or [])
    poi_fh = [float(plane(p.x, p.y) + float(np.ravel(slider.surface_offset(np.array([p.x]), np.array([p.y])))[0])
                    - float(q1([(p.x, p.y)])[0])) for p in pois]
    candidates = [(float(h_fe.min()), *_at(X, Y, h_fe)), (float(h_ab.min()), *_at(*s.grid.mesh(), h_ab))]
    candidates += [(h, p.x, p.y) for h, p in zip(poi_fh, pois)]
    h_min, x_min, y_min = min(candidates, key=lambda c: c[0])
    return replace(s, poi_fh=poi_fh, min_spacing=float(h_min), min_spacing_x=float(x_min),
                   min_spacing_y=float(y_min))


def _at(X: np.ndarray, Y: np.ndarray, h: np.ndarray) -> tuple[float, float]:
    k = np.unravel_index(int(np.argmin(h)), h.shape)
    return float(X[k]), float(Y[k])
