"""The reader of CML ``rail.dat`` (CML Air manual v8 §4.1, spec §6.4): line by line in the order of
the format, into a :class:`~tfc.geometry.slider.SliderGeometry` (SI; :mod:`tfc.geometry.cml`)."""
from __future__ import annotations

import logging
from pathlib import Path

import numpy as np

from ..slider import PointOfInterest, Rail, SliderGeometry, WallProfile
from .common import _Lines, _as_int, _eof_line, _is_number, _read_lines, _to_float

log = logging.getLogger(__name__)


# =============================================================================================
# rail.dat
# =============================================================================================
def read_rail_dat(path: str | Path, name: str | None = None) -> SliderGeometry:
    """Read a CML ``rail.dat`` into a :class:`~tfc.geometry.slider.SliderGeometry` (SI).

    Layout (CML Air manual v8 §4.1): two header lines; ``L W thickness`` (m);
    ``n_rails n_walls``; for each rail ``n_points style`` (1 = step, 0 = ramp), ``n_points``
    lines ``x y wall-index`` (m), then one recess (step) or three (ramp, at the first three
    points) (m); if ``n_walls > 0`` the wall point counts, then per wall a distance line and a
    recess line (m); ``taper-length taper-angle base-recess`` (m, rad, m); ``crown camber
    twist`` (m); the x list and the y list of the points of interest (m). Later rails override
    earlier ones (spec §6.4). The point at a ``wall-index`` k ≥ 1 starts an edge carrying wall
    profile k.

    Parameters
    ----------
    path : str or Path
        The file.
    name : str, optional
        Slider name; default: the name of the folder holding the file.

    Raises
    ------
    InputFileError
        Malformed file: truncated, a non-number where a number belongs, a wrong point count,
        mismatched point-of-interest lists; the message names the line and the field.
    ConfigError
        A well-formed file whose geometry is invalid (e.g. a rail far outside the outline).
    """
    path = Path(path)
    r = _Lines(path, _read_lines(path))
    if len(r.lines) < 3:
        raise r.error(_eof_line(r.lines), "unexpected end of file: expected two header lines, then "
                      "the slider length, width and thickness (m)")
    r.i = 2  # two header lines
    ln, (length, width, thickness) = r.numbers("the slider length, width and thickness (m)", 3,
                                               "xl yl zl")
    ln, (nr, nw) = r.numbers("the number of rails and the number of wall profiles", 2, "numRails numWalls")
    n_rails = _as_int(r, ln, nr, "the number of rails")
    n_walls = _as_int(r, ln, nw, "the number of wall profiles")
    if n_rails < 0 or n_walls < 0:
        raise r.error(ln, f"the numbers of rails and wall profiles must be >= 0, got {n_rails}, {n_walls}")
    rails: list[Rail] = []
    for k in range(n_rails):
        what = f"rail {k + 1}: the point count and style (1 = step, 0 = ramp)"
        ln, (npt, sty) = r.numbers(what, 2, "npoints istep")
        n_pts = _as_int(r, ln, npt, f"rail {k + 1} point count")
        style = _as_int(r, ln, sty, f"rail {k + 1} style")
        if n_pts < 3:
            raise r.error(ln, f"rail {k + 1}: a rail needs at least 3 points, got point count {n_pts}")
        if style not in (0, 1):
            raise r.error(ln, f"rail {k + 1}: style must be 1 (step) or 0 (ramp), got {style}")
        count_line = ln
        pts = np.empty((n_pts, 2))
        walls = np.zeros(n_pts, dtype=int)
        for j in range(n_pts):
            what = f"rail {k + 1} point {j + 1} of {n_pts} ('x y wall-index')"
            pl, toks = r.next_nonblank(what)
            if len(toks) != 3:
                hint = (f"; the point count {n_pts} on line {count_line} may be wrong" if len(toks) in (1, 2)
                        else "")
                raise r.error(pl, f"expected {what}, 3 numbers, got {len(toks)} value"
                              f"{'s' if len(toks) != 1 else ''}{hint}")
            for t in toks:
                if not _is_number(t):
                    raise r.error(pl, f"expected a number in {what}, got {t!r}")
            x, y, w = (_to_float(t) for t in toks)
            pts[j] = x, y
            walls[j] = _as_int(r, pl, w, f"the wall index of rail {k + 1} point {j + 1}")
        if style == 1:
            rl, toks = r.next_nonblank(f"rail {k + 1}: its step recess (m)")
            if len(toks) == 3 and all(_is_number(t) for t in toks):
                raise r.error(rl, f"expected rail {k + 1}'s step recess (1 number), got 3 values: the "
                              f"point count {n_pts} on line {count_line} may be too small")
            if len(toks) != 1 or not _is_number(toks[0]):
                raise r.error(rl, f"expected rail {k + 1}'s step recess (1 number, m), got {' '.join(toks)!r}")
            rails.append(Rail(f"rail {k + 1}", pts, recess=_to_float(toks[0]), walls=walls))
        else:
            rl, vals = r.numbers(f"rail {k + 1}: its three ramp recesses (m)", 3, "hramp(1..3)")
            rails.append(Rail(f"rail {k + 1}", pts, ramp_recess=tuple(vals), walls=walls))  # type: ignore[arg-type]
    profiles: list[WallProfile] = []
    if n_walls > 0:
        ln, counts = r.numbers(f"the point counts of the {n_walls} wall profiles", n_walls, wrap=True)
        counts_i = [_as_int(r, ln, c, "a wall-profile point count") for c in counts]
        for k, c in enumerate(counts_i):
            if c < 1:
                raise r.error(ln, f"wall profile {k + 1}: point count must be >= 1, got {c}")
        for k, c in enumerate(counts_i):
            _, d = r.numbers(f"wall profile {k + 1}: its {c} distances (m)", c, wrap=True)
            _, h = r.numbers(f"wall profile {k + 1}: its {c} recesses (m)", c, wrap=True)
            profiles.append(WallProfile(np.asarray(d), np.asarray(h), f"wall {k + 1}"))
    ln, (xt, ta, base) = r.numbers("the taper length (m), taper angle (rad) and base recess (m)", 3,
                                   "xt ht rebase")
    ln, (crown, camber, twist) = r.numbers("the crown, camber and twist (m)", 3, "crown camber twist")
    pois: list[PointOfInterest] = []
    rest = [(i + 1, line.split()) for i, line in enumerate(r.lines[r.i:], start=r.i) if line.split()]
    if rest:
        if len(rest) < 2:
            raise r.error(rest[0][0] + 1, "unexpected end of file: expected the y coordinates of the "
                          "points of interest after their x coordinates")
        (lx, tx), (ly, ty) = rest[0], rest[1]
        for lno, toks in ((lx, tx), (ly, ty)):
            for t in toks:
                if not _is_number(t):
                    raise r.error(lno, f"expected a number (point-of-interest coordinate, m), got {t!r}")
        if len(tx) != len(ty):
            raise r.error(ly, f"the points of interest have {len(tx)} x values (line {lx}) but {len(ty)} "
                          "y values")
        for k, (a, b) in enumerate(zip(tx, ty)):
            pois.append(PointOfInterest("transducer" if k == 0 else f"poi {k + 1}", _to_float(a), _to_float(b)))
        if len(rest) > 2:
            log.warning("%s: ignoring %d extra line(s) after the points of interest (from line %d)",
                        path, len(rest) - 2, rest[2][0])
    geom = SliderGeometry(length=length, width=width, thickness=thickness, rails=rails,
                          base_recess=base, taper_length=xt, taper_angle=ta, crown=crown,
                          camber=camber, twist=twist, points_of_interest=pois,
                          wall_profiles=profiles,
                          name=name if name is not None else (path.resolve().parent.name or path.stem))
    # CML resets wall indices beyond the number of profiles to "no wall" (checkRail)
    for rail in geom.rails:
        bad = rail.walls > len(profiles)  # type: ignore[operator]
        if bad.any():
            log.warning("%s: %s references wall profile(s) %s that do not exist; treated as no wall "
                        "(as CML does)", path, rail.name, sorted(set(rail.walls[bad].tolist())))  # type: ignore[index]
            rail.walls[bad] = 0  # type: ignore[index]
    geom.validate(path="slider")
    log.info("read %s: %s", path, geom.describe())
    return geom


