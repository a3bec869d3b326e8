"""The ``[slider]`` table of a case → :class:`~tfc.geometry.slider.SliderGeometry`, and the checks of a geometry.

Three forms (docs/dev/case_format.md): ``builtin`` (+ ``params``), ``rail_file`` (a CML rail.dat)
or the native geometry (``length_mm``, ..., ``[[slider.rails]]``, ``[[slider.points_of_interest]]``,
``[[slider.wall_profiles]]``), display units; every problem is collected with its field path
(``slider.rails[2].points_mm[3]``) and "did you mean" suggestions for unknown keys.
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Iterable, Sequence

import numpy as np

from ..errors import ConfigError, Problem
from ..registry import did_you_mean
from ..units import from_si, to_si
from .slider import (OUTLINE_TOLERANCE, PointOfInterest, Rail, SliderGeometry, WallProfile)

__all__ = ["geometry_problems", "parse_native", "from_reference", "slider_from_config"]


def _fmt_mm(x: float, y: float) -> str:
    return f"({x * 1e3:.6g}, {y * 1e3:.6g}) mm"


def geometry_problems(g: SliderGeometry, path: str, check_outline: bool = True,
                       skip: Iterable[str] = ()) -> list[Problem]:
    skip = tuple(skip)
    probs: list[Problem] = []

    def add(p: str, msg: str, value: Any = None) -> None:
        if not any(p == s or p.startswith(s + ".") or p.startswith(s + "[") for s in skip):
            probs.append(Problem(p, msg, value))

    for attr, key, unit in (("length", "length_mm", "mm"), ("width", "width_mm", "mm"),
                            ("thickness", "thickness_mm", "mm")):
        v = getattr(g, attr)
        if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
            add(f"{path}.{key}", f"must be a positive finite length, got {_show(v, unit)}", _disp_or(v, unit))
            if attr != "thickness":
                check_outline = False
    for attr, key, unit, nonneg in (("base_recess", "base_recess_um", "um", True),
                                    ("taper_length", "taper_length_um", "um", True),
                                    ("taper_angle", "taper_angle_mrad", "mrad", True),
                                    ("crown", "crown_nm", "nm", False),
                                    ("camber", "camber_nm", "nm", False),
                                    ("twist", "twist_nm", "nm", False)):
        v = getattr(g, attr)
        if not (isinstance(v, (int, float)) and math.isfinite(v)):
            add(f"{path}.{key}", f"must be a finite number, got {v!r}", v)
        elif nonneg and v < 0:
            add(f"{path}.{key}", f"must be >= 0, got {_show(v, unit)}", from_si(v, unit))
    if check_outline and math.isfinite(g.taper_length) and g.taper_length > g.length:
        add(f"{path}.taper_length_um", f"taper length {_show(g.taper_length, 'um')} exceeds the slider "
            f"length {_show(g.length, 'um')}", from_si(g.taper_length, "um"))

    L, W = g.length, g.width
    tol = OUTLINE_TOLERANCE * max(L, W) if check_outline else 0.0
    nprof = len(g.wall_profiles)
    for k, r in enumerate(g.rails):
        rp = f"{path}.rails[{k}]"
        pts = np.asarray(r.points, dtype=float)
        if pts.ndim != 2 or pts.shape[1] != 2:
            add(f"{rp}.points_mm", f"must be a list of [x, y] pairs, got an array of shape {pts.shape}")
            continue
        if pts.shape[0] < 3:
            add(f"{rp}.points_mm", f"a rail polygon needs at least 3 points, got {pts.shape[0]}",
                pts.shape[0])
        finite = np.all(np.isfinite(pts), axis=1)
        for i in np.flatnonzero(~finite):
            add(f"{rp}.points_mm[{i}]", f"coordinates must be finite, got {pts[i].tolist()}")
        if check_outline:
            out = finite & ((pts[:, 0] < -tol) | (pts[:, 0] > L + tol)
                            | (pts[:, 1] < -tol) | (pts[:, 1] > W + tol))
            for i in np.flatnonzero(out):
                add(f"{rp}.points_mm[{i}]", f"point {_fmt_mm(*pts[i])} lies outside the slider outline "
                    f"0 <= x <= {L * 1e3:.6g} mm, 0 <= y <= {W * 1e3:.6g} mm", (pts[i] * 1e3).tolist())
        if pts.shape[0] >= 3 and finite.all() and abs(r.signed_area) <= 1e-12 * max(L * W, 1e-30):
            add(f"{rp}.points_mm", "the polygon has zero area (collinear or repeated points)")
        if (r.recess is None) == (r.ramp_recess is None):
            add(rp, "give exactly one of recess_um (step rail) or ramp_recess_um (ramp rail)")
        elif r.recess is not None:
            if not math.isfinite(r.recess):
                add(f"{rp}.recess_um", f"must be finite, got {r.recess!r}", r.recess)
        else:
            rr = list(r.ramp_recess)  # type: ignore[arg-type]
            if len(rr) != 3 or not all(math.isfinite(v) for v in rr):
                add(f"{rp}.ramp_recess_um", f"needs three finite recess values, got {rr}", rr)
            elif pts.shape[0] >= 3 and finite[:3].all():
                try:
                    r.ramp_plane()
                except ValueError:
                    add(f"{rp}.ramp_recess_um", "the first three points of a ramp rail are collinear, "
                        "so they do not define the ramp plane")
        if r.walls is not None:
            w = np.asarray(r.walls)
            if w.shape != (pts.shape[0],):
                add(f"{rp}.walls", f"needs one wall index per point ({pts.shape[0]}), got {w.size}",
                    w.tolist())
            else:
                bad = np.flatnonzero((w < 0) | (w > nprof))
                for i in bad:
                    add(f"{rp}.walls[{i}]", f"wall index {int(w[i])} does not exist: use 0 (none) or "
                        f"1..{nprof} (slider.wall_profiles)", int(w[i]))
    for k, p in enumerate(g.points_of_interest):
        pp = f"{path}.points_of_interest[{k}]"
        if not (math.isfinite(p.x) and math.isfinite(p.y)):
            add(pp, f"coordinates must be finite, got ({p.x!r}, {p.y!r})")
        elif check_outline and (p.x < -tol or p.x > L + tol or p.y < -tol or p.y > W + tol):
            add(pp, f"point {p.name!r} at {_fmt_mm(p.x, p.y)} lies outside the slider outline "
                f"0 <= x <= {L * 1e3:.6g} mm, 0 <= y <= {W * 1e3:.6g} mm", [p.x * 1e3, p.y * 1e3])
    for k, wp in enumerate(g.wall_profiles):
        wpp = f"{path}.wall_profiles[{k}]"
        if wp.distances.shape != wp.recesses.shape:
            add(wpp, f"distance_um and recess_um need the same number of values, got "
                f"{wp.distances.size} and {wp.recesses.size}")
            continue
        if wp.distances.size < 2:
            add(f"{wpp}.distance_um", f"a wall profile needs at least 2 points, got {wp.distances.size}")
            continue
        if not (np.all(np.isfinite(wp.distances)) and np.all(np.isfinite(wp.recesses))):
            add(wpp, "values must be finite")
        elif not np.all(np.diff(wp.distances) > 0):
            add(f"{wpp}.distance_um", "distances must be strictly increasing",
                from_si(wp.distances, "um").tolist())
    return probs


def _disp_or(v: Any, unit: str) -> Any:
    try:
        return float(from_si(float(v), unit))
    except (TypeError, ValueError):
        return v


def _show(v: Any, unit: str) -> str:
    try:
        return f"{from_si(float(v), unit):.6g} {unit}"
    except (TypeError, ValueError):
        return repr(v)


# ---- parsing the native table ----------------------------------------------------------------
_TOP_KEYS = ("name", "length_mm", "width_mm", "thickness_mm", "base_recess_um", "taper_length_um",
             "taper_angle_mrad", "crown_nm", "camber_nm", "twist_nm", "rails", "points_of_interest",
             "wall_profiles")
_REFERENCE_KEYS = ("builtin", "params", "rail_file")
_RAIL_KEYS = ("name", "points_mm", "recess_um", "ramp_recess_um", "walls")
_POI_KEYS = ("name", "x_mm", "y_mm")
_WALL_KEYS = ("name", "distance_um", "recess_um")
_DEFAULTS = {"base_recess_um": 3.0, "taper_length_um": 0.0, "taper_angle_mrad": 0.0,
             "crown_nm": 0.0, "camber_nm": 0.0, "twist_nm": 0.0}


def _is_num(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _unknown_keys(d: dict, allowed: Sequence[str], path: str, probs: list[Problem]) -> None:
    for k in d:
        if k not in allowed:
            probs.append(Problem(f"{path}.{k}", f"unknown key {k!r}{did_you_mean(k, allowed)}; "
                                 f"allowed: {', '.join(allowed)}", d[k]))


def _num(d: dict, key: str, path: str, probs: list[Problem], unit: str, default: float | None = None):
    if key not in d:
        if default is None:
            probs.append(Problem(f"{path}.{key}", "missing required value"))
            return None
        return to_si(float(default), unit)
    v = d[key]
    if not _is_num(v) or not math.isfinite(float(v)):
        probs.append(Problem(f"{path}.{key}", f"expected a finite number ({unit}), got {v!r}", v))
        return None
    return to_si(float(v), unit)


def _num_list(v: Any, p: str, probs: list[Problem], unit: str, n: int | None = None) -> list[float] | None:
    if not isinstance(v, (list, tuple)):
        probs.append(Problem(p, f"expected a list of numbers ({unit}), got {v!r}", v))
        return None
    if n is not None and len(v) != n:
        probs.append(Problem(p, f"expected {n} numbers ({unit}), got {len(v)}", v))
        return None
    ok = True
    for i, e in enumerate(v):
        if not _is_num(e) or not math.isfinite(float(e)):
            probs.append(Problem(f"{p}[{i}]", f"expected a finite number ({unit}), got {e!r}", e))
            ok = False
    return [to_si(float(e), unit) for e in v] if ok else None


def _table_list(d: dict, key: str, path: str, probs: list[Problem]) -> list:
    v = d.get(key, [])
    if not isinstance(v, list) or not all(isinstance(e, dict) for e in v):
        probs.append(Problem(f"{path}.{key}", f"expected an array of tables ([[{path}.{key}]]), got {v!r}", v))
        return []
    return v


def parse_native(d: dict, path: str) -> tuple[SliderGeometry | None, list[Problem]]:
    probs: list[Problem] = []
    _unknown_keys(d, _TOP_KEYS + _REFERENCE_KEYS, path, probs)
    failed: list[str] = []

    def top(key: str, unit: str, required: bool) -> float:
        n0 = len(probs)
        v = _num(d, key, path, probs, unit, None if required else _DEFAULTS[key])
        if len(probs) > n0:
            failed.append(f"{path}.{key}")
            return float("nan")
        return float(v)

    length = top("length_mm", "mm", True)
    width = top("width_mm", "mm", True)
    thickness = top("thickness_mm", "mm", True)
    vals = {k: top(k, k.rsplit("_", 1)[1], False) for k in _DEFAULTS}
    name = d.get("name", "slider")
    if not isinstance(name, str):
        probs.append(Problem(f"{path}.name", f"expected a string, got {name!r}", name))
        name = "slider"

    rails: list[Rail] = []
    for k, rd in enumerate(_table_list(d, "rails", path, probs)):
        rp = f"{path}.rails[{k}]"
        _unknown_keys(rd, _RAIL_KEYS, rp, probs)
        rname = rd.get("name", f"rail {k + 1}")
        if not isinstance(rname, str):
            probs.append(Problem(f"{rp}.name", f"expected a string, got {rname!r}", rname))
            rname = f"rail {k + 1}"
        n0 = len(probs)
        pts_raw = rd.get("points_mm")
        pts: list[list[float]] = []
        if pts_raw is None:
            probs.append(Problem(f"{rp}.points_mm", "missing required value (a list of [x, y] pairs in mm)"))
        elif not isinstance(pts_raw, list):
            probs.append(Problem(f"{rp}.points_mm", f"expected a list of [x, y] pairs (mm), got {pts_raw!r}",
                                 pts_raw))
        else:
            for i, pt in enumerate(pts_raw):
                if (not isinstance(pt, (list, tuple)) or len(pt) != 2
                        or not all(_is_num(c) and math.isfinite(float(c)) for c in pt)):
                    probs.append(Problem(f"{rp}.points_mm[{i}]", f"expected a pair [x, y] of finite numbers "
                                         f"(mm), got {pt!r}", pt))
                else:
                    pts.append([to_si(float(pt[0]), "mm"), to_si(float(pt[1]), "mm")])
        recess = ramp = None
        if "recess_um" in rd and "ramp_recess_um" in rd:
            probs.append(Problem(rp, "give exactly one of recess_um (step rail) or ramp_recess_um "
                                 "(ramp rail), not both"))
        elif "recess_um" in rd:
            recess = _num(rd, "recess_um", rp, probs, "um")
        elif "ramp_recess_um" in rd:
            rl = _num_list(rd["ramp_recess_um"], f"{rp}.ramp_recess_um", probs, "um", 3)
            ramp = tuple(rl) if rl is not None else None
        else:
            probs.append(Problem(rp, "missing recess: give recess_um (step rail) or ramp_recess_um = "
                                 "[r1, r2, r3] (ramp rail through the first three points)"))
        walls = None
        if "walls" in rd:
            wr = rd["walls"]
            if not isinstance(wr, list) or not all(isinstance(w, int) and not isinstance(w, bool) for w in wr):
                probs.append(Problem(f"{rp}.walls", f"expected a list of integer wall indices, got {wr!r}", wr))
            else:
                walls = np.asarray(wr, dtype=int)
        if len(probs) > n0:
            failed.append(rp)
            continue
        rails.append(Rail(rname, np.asarray(pts, dtype=float).reshape(-1, 2), recess, ramp, walls))
    # indices of rails in `rails` must match the input order for validation paths
    rail_index = [k for k in range(len(_table_list(d, "rails", path, []))) if f"{path}.rails[{k}]" not in failed]

    pois: list[PointOfInterest] = []
    poi_index: list[int] = []
    for k, pd in enumerate(_table_list(d, "points_of_interest", path, probs)):
        pp = f"{path}.points_of_interest[{k}]"
        _unknown_keys(pd, _POI_KEYS, pp, probs)
        n0 = len(probs)
        pname = pd.get("name", f"point {k + 1}")
        if not isinstance(pname, str):
            probs.append(Problem(f"{pp}.name", f"expected a string, got {pname!r}", pname))
        x = _num(pd, "x_mm", pp, probs, "mm")
        y = _num(pd, "y_mm", pp, probs, "mm")
        if len(probs) == n0:
            pois.append(PointOfInterest(pname, float(x), float(y)))
            poi_index.append(k)

    walls_list: list[WallProfile] = []
    wall_ok = True
    for k, wd in enumerate(_table_list(d, "wall_profiles", path, probs)):
        wp = f"{path}.wall_profiles[{k}]"
        _unknown_keys(wd, _WALL_KEYS, wp, probs)
        n0 = len(probs)
        dist = _num_list(wd.get("distance_um"), f"{wp}.distance_um", probs, "um")
        rec = _num_list(wd.get("recess_um"), f"{wp}.recess_um", probs, "um")
        if len(probs) > n0:
            wall_ok = False
            failed.append(wp)
            walls_list.append(WallProfile(np.zeros(2), np.zeros(2), str(wd.get("name", ""))))
            continue
        walls_list.append(WallProfile(np.asarray(dist), np.asarray(rec), str(wd.get("name", f"wall {k + 1}"))))

    geom = SliderGeometry(length=length, width=width, thickness=thickness, rails=rails,
                          base_recess=vals["base_recess_um"], taper_length=vals["taper_length_um"],
                          taper_angle=vals["taper_angle_mrad"], crown=vals["crown_nm"],
                          camber=vals["camber_nm"], twist=vals["twist_nm"], points_of_interest=pois,
                          wall_profiles=walls_list, name=name)
    # geometry checks on what parsed; rename list positions back to the input indices
    outline_ok = not any(f in failed for f in (f"{path}.length_mm", f"{path}.width_mm"))
    gprobs = geometry_problems(geom, path, check_outline=outline_ok,
                                skip=[f for f in failed if ".rails[" not in f and ".points_of_interest[" not in f])
    for gp in gprobs:
        gp.path = _remap_index(gp.path, f"{path}.rails[", rail_index)
        gp.path = _remap_index(gp.path, f"{path}.points_of_interest[", poi_index)
        if not wall_ok and ".walls[" in gp.path:
            continue
        probs.append(gp)
    return (geom if not probs else None), probs


def _remap_index(p: str, prefix: str, index: list[int]) -> str:
    if not p.startswith(prefix):
        return p
    rest = p[len(prefix):]
    num, _, tail = rest.partition("]")
    try:
        return f"{prefix}{index[int(num)]}]{tail}"
    except (ValueError, IndexError):
        return p


def from_reference(d: dict, path: str, base_dir: str | Path | None) -> SliderGeometry:
    probs: list[Problem] = []
    native = [k for k in d if k not in _REFERENCE_KEYS]
    if "builtin" in d and "rail_file" in d:
        probs.append(Problem(path, "give exactly one of builtin, rail_file or the native geometry"))
    for k in native:
        if k in _TOP_KEYS:
            probs.append(Problem(f"{path}.{k}", f"{k!r} cannot be combined with "
                                 f"{'builtin' if 'builtin' in d else 'rail_file'}; give exactly one of "
                                 "builtin, rail_file or the native geometry", d[k]))
        else:
            probs.append(Problem(f"{path}.{k}", f"unknown key {k!r}"
                                 f"{did_you_mean(k, _TOP_KEYS + _REFERENCE_KEYS)}", d[k]))
    if "rail_file" in d:
        if "params" in d:
            probs.append(Problem(f"{path}.params", "params apply only to builtin sliders", d["params"]))
        rf = d["rail_file"]
        if not isinstance(rf, str):
            probs.append(Problem(f"{path}.rail_file", f"expected a file path, got {rf!r}", rf))
        if probs:
            raise ConfigError(probs)
        p = Path(rf)
        if not p.is_absolute() and base_dir is not None:
            p = Path(base_dir) / p
        if not p.is_file():
            raise ConfigError([Problem(f"{path}.rail_file", f"file not found: {p}", rf)])
        from .cml import read_rail_dat

        return read_rail_dat(p)
    name = d["builtin"]
    params = d.get("params", {})
    if not isinstance(params, dict):
        probs.append(Problem(f"{path}.params", f"expected a table of parameters, got {params!r}", params))
    if probs:
        raise ConfigError(probs)
    from .builtin_sliders import builtin_slider

    return builtin_slider(name, params, path=path)


def slider_from_config(value: Any, path: str = "slider", base_dir: str | Path | None = None) -> SliderGeometry:
    """A slider from a case's ``slider`` value: ``"builtin:NAME"``, a table, or a SliderGeometry.

    A plain string that is not ``builtin:NAME`` is taken as a CML rail.dat path (relative to
    ``base_dir``).
    """
    if isinstance(value, SliderGeometry):
        return value
    if isinstance(value, str):
        if value.startswith("builtin:"):
            return SliderGeometry.from_dict({"builtin": value[len("builtin:"):]}, path, base_dir)
        return SliderGeometry.from_dict({"rail_file": value}, path, base_dir)
    return SliderGeometry.from_dict(value, path, base_dir)
