"""Readers for the CML Air Bearing Design Program input files: rail.dat, run.dat, TFCrun.dat.

Formats and semantics follow the CML Air manual (v8, §4.1), the CML TFC code manual and the
notes in ``shared/reference/README.md`` (spec §6.4, §6.6, §7.9). All values are converted to SI
once, here; the raw CML values are kept where their unit differs (``f0_kg``, ``skews_deg``,
``xfs_uNm``, ...).

* ``rail.dat`` has no section headers: it is read line by line in the order of the format
  (dimensions; rail and wall counts; per rail its point count and style, the points
  ``x y wall-index`` and the recess; wall-profile point counts and values; taper and base
  recess; crown, camber, twist; the points of interest).
* ``run.dat`` is read by its ``*****Name*****`` section headers; within a section, label lines
  and value lines alternate, and values are taken by position (as CML does), with the number of
  labels deciding optional trailing values. Unknown sections (e.g. ``SBL_params`` of the
  flying-td code) are read and reported with a warning.
* ``TFCrun.dat`` has named sections (the line before a ``*****`` line) with label/value lines.

Files are read as bytes and decoded as Latin-1 (the label ``xfs(µNm)`` has a micro sign), and
every malformed input raises :class:`~tfc.errors.InputFileError` naming the line and the
expected field.
"""
from __future__ import annotations

import logging
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputFileError
from ..units import from_si, to_si
from .slider import PointOfInterest, Rail, SliderGeometry, WallProfile

log = logging.getLogger(__name__)

__all__ = [
    "read_rail_dat",
    "read_run_dat",
    "read_tfcrun_dat",
    "RunDat",
    "TFCRunDat",
    "cml_to_case_dict",
    "cml_tfc_settings",
    "cml_air_table",
    "cml_interface_table",
    "cml_unused_settings",
    "TFC_MODEL_TYPES",
    "CML_SLIP_MODELS",
    "TFC_SLIP_MODELS",
    "slip_model_name",
]

#: run.dat ``imodel`` → tfc slip-model name (tfc.airbearing.SLIP_MODELS): 0 continuum,
#: 1 first-order slip, 2 second-order slip, 3 Fukui–Kaneko from tables, 4 Fukui–Kaneko exact.
CML_SLIP_MODELS: dict[int, str] = {0: "continuum", 1: "first-order", 2: "second-order", 3: "fk", 4: "fk"}
#: The slip-model names of tfc's registry (spec §6.2) that a case may name.
TFC_SLIP_MODELS: tuple[str, ...] = ("continuum", "first-order", "second-order", "fk", "wb1", "wb2", "fk-wb2")
#: run.dat ``ischeme`` → discretization scheme of the CML solver.
CML_SCHEMES: dict[int, str] = {0: "upwind", 1: "hybrid", 2: "power-law", 3: "central"}


def slip_model_name(imodel: int) -> str:
    """The tfc slip-model name for a CML ``imodel`` (0..4); ``ValueError`` for other values."""
    try:
        return CML_SLIP_MODELS[int(imodel)]
    except KeyError:
        raise ValueError(f"unknown CML slip model index imodel={imodel} (allowed 0..4)") from None


# =============================================================================================
# low-level line reading
# =============================================================================================
_NUM_RE = re.compile(r"^[+-]?(\d+\.?\d*|\.\d+)([eEdD][+-]?\d+)?$")


def _read_lines(path: str | Path) -> list[str]:
    p = Path(path)
    try:
        data = p.read_bytes()
    except OSError as exc:
        raise InputFileError(str(p), None, f"cannot read the file: {exc.strerror or exc}") from None
    return data.decode("latin-1").replace("\r\n", "\n").replace("\r", "\n").split("\n")


def _eof_line(lines: list[str]) -> int:
    """Line number just past the last line of the file."""
    n = len(lines) - (1 if lines and lines[-1] == "" else 0)
    return n + 1


def _is_number(tok: str) -> bool:
    return bool(_NUM_RE.match(tok))


def _to_float(tok: str) -> float:
    return float(tok.replace("d", "e").replace("D", "E"))


class _Lines:
    """Sequential reader over numbered lines, with errors that name the line and the field."""

    def __init__(self, path: str | Path, lines: list[str]):
        self.path = str(path)
        self.lines = lines
        self.i = 0  # index of the next line (0-based); line number = i + 1

    def error(self, line: int | None, message: str) -> InputFileError:
        return InputFileError(self.path, line, message)

    def next_nonblank(self, what: str) -> tuple[int, list[str]]:
        while self.i < len(self.lines):
            toks = self.lines[self.i].split()
            self.i += 1
            if toks:
                return self.i, toks
        raise self.error(_eof_line(self.lines), f"unexpected end of file: expected {what}")

    def numbers(self, what: str, n: int, names: str = "", wrap: bool = False) -> tuple[int, list[float]]:
        """Read ``n`` numbers from the next non-blank line (continuing on following lines when
        ``wrap``); extra tokens on the line are an error unless ``wrap``."""
        line, toks = self.next_nonblank(what)
        vals: list[float] = []
        first = line
        while True:
            for t in toks:
                if len(vals) >= n:
                    break
                if not _is_number(t):
                    raise self.error(line, f"expected a number for {what}"
                                     f"{f' ({names})' if names else ''}, got {t!r}")
                vals.append(_to_float(t))
            if len(vals) >= n or not wrap:
                break
            line, toks = self.next_nonblank(what)
        if len(vals) < n:
            raise self.error(line, f"expected {n} numbers for {what}{f' ({names})' if names else ''}, "
                             f"got {len(vals)}")
        return first, vals


def _as_int(r: _Lines, line: int, v: float, what: str) -> int:
    if not float(v).is_integer():
        raise r.error(line, f"expected an integer for {what}, got {v:g}")
    return int(v)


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


# =============================================================================================
# run.dat
# =============================================================================================
@dataclass
class RunDat:
    """Contents of a CML ``run.dat`` (SI unless the name says otherwise).

    Attributes are grouped by the file's sections; ``raw_sections`` keeps every section's
    labelled values as read, and ``extra_sections`` the sections this reader does not know.
    """

    path: str = ""
    version: str = ""
    # --- Solution Control
    istiff: int = 0           #: compute the air-bearing stiffness (1)
    isolv: int = 1            #: 0 fixed attitude, 1 fly-height solution, 2 geometry only
    ioldg: int = 0            #: reuse the old grid (1)
    iadpt: int = 0            #: adaptive grid (1; 2 = a new grid for each run)
    isave: int = 0            #: save results (1)
    # --- Initial Attitude
    hm: float = 10e-9         #: initial spacing at the trailing-edge centre (m)
    pitch: float = 0.0        #: initial pitch (rad)
    roll: float = 0.0         #: initial roll (rad)
    # --- Runs
    irad: int = 1             #: number of radial positions
    irpm: int = 1             #: number of speeds
    ialt: int = 0             #: number of altitudes
    sort: int = 0             #: radii sort flag
    radii: np.ndarray = field(default_factory=lambda: np.zeros(0))      #: radial positions (m)
    skews_deg: np.ndarray = field(default_factory=lambda: np.zeros(0))  #: skew angles (deg), raw
    skews: np.ndarray = field(default_factory=lambda: np.zeros(0))      #: skew angles (rad)
    rpms: np.ndarray = field(default_factory=lambda: np.zeros(0))       #: disk speeds (rpm)
    altitudes: np.ndarray = field(default_factory=lambda: np.zeros(0))  #: altitudes (m)
    # --- Air Parameters
    p0: float = 101325.0      #: ambient pressure (Pa)
    mean_free_path: float = 63.5e-9  #: mean free path at p0 (m), CML "al"
    viscosity: float = 1.806e-5      #: air viscosity (Pa s), CML "vis"
    # --- Load Parameters
    f0_kg: float = 0.0        #: preload in kilogram-force, raw
    preload: float = 0.0      #: preload (N)
    xf0: float = 0.0          #: load-point offset from the slider centre, +x to the trailing edge (m)
    yf0: float = 0.0          #: load-point offset from the slider centre, +y to the outer edge (m)
    psa: float = 0.0          #: pitch static attitude (rad)
    rsa: float = 0.0          #: roll static attitude (rad)
    use_stiffness: bool = False  #: usestiff: torques from (psa − pitch)·skp, (rsa − roll)·skr
    xfs_uNm: float = 0.0      #: static pitch torque (µN m), raw
    yfs_uNm: float = 0.0      #: static roll torque (µN m), raw
    pitch_torque: float = 0.0  #: static pitch torque (N m)
    roll_torque: float = 0.0   #: static roll torque (N m)
    emax: float = 1e-3        #: attitude convergence tolerance of the CML solver
    pitch_stiffness: float = 0.0  #: suspension pitch stiffness skp (N m/rad)
    roll_stiffness: float = 0.0   #: suspension roll stiffness skr (N m/rad)
    # --- Grid Control
    nx: int = 0               #: grid nodes along x, as in the file
    ny: int = 0               #: grid nodes along y, as in the file
    nsx: int = 1              #: grid sections along x
    nsy: int = 1              #: grid sections along y
    isymm: int = 0            #: symmetric grid flag
    xnt: np.ndarray = field(default_factory=lambda: np.zeros(0))  #: section end coordinates, x (m)
    nxt: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))  #: section end node numbers, x
    dxr: np.ndarray = field(default_factory=lambda: np.ones(1))   #: section expansion ratios, x
    ynt: np.ndarray = field(default_factory=lambda: np.zeros(0))  #: section end coordinates, y (m)
    nyt: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))  #: section end node numbers, y
    dyr: np.ndarray = field(default_factory=lambda: np.ones(1))   #: section expansion ratios, y
    # --- Adaptive Grid
    adaptive: dict = field(default_factory=dict)  #: difmax_x, decay_x, ipmax_x, iadaptmode_x, difmax_y, ...
    # --- Mesh Refinement in X / Y Direction: (lower, upper, amount) rows, lower/upper in m
    x_refinement: list = field(default_factory=list)
    y_refinement: list = field(default_factory=list)
    # --- Reynolds Equation
    ischeme: int = 2          #: 0 upwind, 1 hybrid, 2 power law, 3 central
    imodel: int = 3           #: slip model 0..4 (see CML_SLIP_MODELS)
    akmax: float = 1e-7       #: Reynolds residual tolerance
    beta: float = 6.0         #: slip coefficient beta (first/second-order models)
    gamma: float = 6.0        #: slip coefficient gamma (second-order model)
    accommodation: float = 1.0  #: momentum accommodation coefficient (affects shear only)
    mgnest: int = 4           #: multigrid levels
    # --- Partial Contact, Sensitivities: label → value, as in the file (SI)
    partial_contact: dict = field(default_factory=dict)
    sensitivities: dict = field(default_factory=dict)
    # --- Additional Parameters
    output_shear: int = 0
    use_imf: int = 0          #: intermolecular force on (1)
    use_standard_air: bool = True  #: replace p0/al/vis by standard air at `temperature` (default 1)
    do_humidity: int = 0
    temperature_C: float = 25.0  #: ambient temperature (°C), raw
    temperature: float = 298.15  #: ambient temperature (K)
    humidity: float = 50.0    #: relative humidity (%)
    additional: dict = field(default_factory=dict)  #: every Additional Parameters label → value
    # --- everything else
    comments: str = ""
    extra_sections: dict = field(default_factory=dict)  #: unknown section name → {label: value}
    raw_sections: dict = field(default_factory=dict)    #: section name → {label: value}

    @property
    def slip_model(self) -> str:
        """The tfc slip-model name of ``imodel`` (CML_SLIP_MODELS)."""
        return slip_model_name(self.imodel)

    @property
    def scheme(self) -> str:
        return CML_SCHEMES.get(self.ischeme, f"ischeme {self.ischeme}")

    @property
    def nx_multigrid(self) -> int:
        """Grid size the CML solver actually uses along x (rounded to 16k+1, at least 33)."""
        return _multigrid_size(self.nx)

    @property
    def ny_multigrid(self) -> int:
        return _multigrid_size(self.ny)


def _multigrid_size(n: int) -> int:
    return max(((int(n) + 7) // 16) * 16 + 1, 33)


@dataclass
class _Rec:
    labels: list[str]
    values: list[str]
    label_line: int
    value_line: int


_HEADER_RE = re.compile(r"^\s*\*{3,}\s*([^*]*?)\s*\*{3,}\s*$")


def _section_key(name: str) -> str:
    key = re.sub(r"[^a-z0-9]+", "", name.lower())
    return key.replace("intial", "initial")


def _clean_label(tok: str) -> str:
    return re.sub(r"\(.*$", "", tok).strip().lower()


def _split_sections(lines: list[str]) -> list[tuple[str, int, list[tuple[int, str]]]]:
    """The sections of a CML file: ``[(section name, header line number, [(line number, text), ...]), ...]``."""
    out: list[tuple[str, int, list[tuple[int, str]]]] = []
    for i, text in enumerate(lines):
        m = _HEADER_RE.match(text)
        if m and m.group(1):
            out.append((m.group(1), i + 1, []))
        elif out:
            out[-1][2].append((i + 1, text))
    return out


def _records(path: str, name: str, body: list[tuple[int, str]], strict: bool = True) -> list[_Rec]:
    """Alternating label and value lines; a blank line after a label is an empty value list.

    With ``strict=False`` lines that do not fit the pattern are skipped instead of raising.
    """
    recs: list[_Rec] = []
    k = 0
    while k < len(body):
        ln, text = body[k]
        toks = text.split()
        if not toks:
            k += 1
            continue
        if not strict and (_is_number(toks[0]) or k + 1 >= len(body)
                           or (body[k + 1][1].split() and not _is_number(body[k + 1][1].split()[0]))):
            k += 1
            continue
        if _is_number(toks[0]):
            raise InputFileError(path, ln, f"section '{name}': expected a label line, got values {text.strip()!r}")
        if k + 1 >= len(body):
            # a label at the end of a section: no values (an error only where values are needed)
            recs.append(_Rec(toks, [], ln, ln + 1))
            break
        vln, vtext = body[k + 1]
        vt = vtext.split()
        if vt and not _is_number(vt[0]):
            raise InputFileError(path, vln, f"section '{name}': expected numbers for "
                                 f"{' '.join(toks)!r}, got {vtext.strip()!r}")
        recs.append(_Rec(toks, vt, ln, vln))
        k += 2
    return recs


class _Section:
    """Positional access to a run.dat section's records, with precise errors."""

    def __init__(self, path: str, name: str, header_line: int, body: list[tuple[int, str]]):
        self.path, self.name, self.header_line, self.body = path, name, header_line, body
        self._recs: list[_Rec] | None = None

    @property
    def recs(self) -> list[_Rec]:
        if self._recs is None:
            self._recs = _records(self.path, self.name, self.body)
        return self._recs

    def _end_line(self) -> int:
        return self.body[-1][0] + 1 if self.body else self.header_line + 1

    def rec(self, idx: int, what: str) -> _Rec:
        if idx >= len(self.recs):
            raise InputFileError(self.path, self._end_line(),
                                 f"section '{self.name}': missing {what} (label line and value line)")
        return self.recs[idx]

    def values(self, idx: int, what: str, n_min: int, n_max: int | None = None) -> list[float]:
        """Numbers of record ``idx``: at least ``n_min``; as many as the labels, up to ``n_max``."""
        r = self.rec(idx, what)
        n_want = max(n_min, min(len(r.labels), n_max if n_max is not None else len(r.labels)))
        labels = " ".join(r.labels[:n_want])
        if len(r.values) < n_want:
            got = len(r.values)
            raise InputFileError(self.path, r.value_line,
                                 f"section '{self.name}': expected {n_want} numbers for {what} ({labels}), "
                                 f"got {got}")
        out = []
        for t in r.values[:n_want]:
            if not _is_number(t):
                raise InputFileError(self.path, r.value_line,
                                     f"section '{self.name}': expected a number for {what} ({labels}), got {t!r}")
            out.append(_to_float(t))
        return out

    def list_values(self, idx: int, what: str, n: int) -> list[float]:
        """Exactly ``n`` numbers (a list whose length another field gives)."""
        r = self.rec(idx, what)
        if len(r.values) < n:
            raise InputFileError(self.path, r.value_line,
                                 f"section '{self.name}': expected {n} numbers for {what}, got {len(r.values)}")
        for t in r.values[:n]:
            if not _is_number(t):
                raise InputFileError(self.path, r.value_line,
                                     f"section '{self.name}': expected a number for {what}, got {t!r}")
        return [_to_float(t) for t in r.values[:n]]

    def as_dict(self) -> dict[str, float]:
        """Every label → numeric value pair of the section (lenient: odd lines are skipped)."""
        d: dict[str, float] = {}
        for r in _records(self.path, self.name, self.body, strict=False):
            for lab, val in zip(r.labels, r.values):
                if _is_number(val):
                    d[_clean_label(lab)] = _to_float(val)
        return d

    def int_(self, v: float, idx: int, what: str) -> int:
        if not float(v).is_integer():
            raise InputFileError(self.path, self.rec(idx, what).value_line,
                                 f"section '{self.name}': expected an integer for {what}, got {v:g}")
        return int(v)


_KNOWN_SECTIONS = {
    "solutioncontrol": "Solution Control", "initialattitude": "Initial Attitude", "runs": "Runs",
    "airparameters": "Air Parameters", "loadparameters": "Load Parameters", "gridcontrol": "Grid Control",
    "adaptivegrid": "Adaptive Grid", "meshrefinementinxdirection": "Mesh Refinement in X Direction",
    "meshrefinementinydirection": "Mesh Refinement in Y Direction", "reynoldsequation": "Reynolds Equation",
    "partialcontact": "Partial Contact", "sensitivities": "Sensitivities",
    "additionalparameters": "Additional Parameters", "comments": "Comments",
}
_REQUIRED_SECTIONS = ("solutioncontrol", "initialattitude", "runs", "airparameters", "loadparameters",
                      "gridcontrol", "reynoldsequation")


def read_run_dat(path: str | Path) -> RunDat:
    """Read a CML ``run.dat`` into a :class:`RunDat` (SI), by its section headers.

    Semantics (CML Air manual v8 §4.1; shared/reference/README.md): ``f0`` is kilogram-force
    (→ N with g = 9.80665 m/s², tfc.units "kg"); ``xfs``/``yfs`` are µN m; skews are degrees;
    ``use_standard_air`` is 1 when absent; ``imodel`` 0..4 maps to :data:`CML_SLIP_MODELS`.
    Unknown sections (e.g. ``SBL_params``) are read into ``extra_sections`` and reported with
    a logging warning.

    Raises
    ------
    InputFileError
        Missing sections, missing or non-numeric values, with the line number and the field.
    """
    path = Path(path)
    spath = str(path)
    lines = _read_lines(path)
    run = RunDat(path=spath, version=lines[0].strip() if lines else "")
    secs: dict[str, _Section] = {}
    for name, hl, body in _split_sections(lines):
        key = _section_key(name)
        if key in secs:
            raise InputFileError(spath, hl, f"section '{name}' appears twice (first on line {secs[key].header_line})")
        secs[key] = _Section(spath, name, hl, body)
    last = _eof_line(lines)
    for key in _REQUIRED_SECTIONS:
        if key not in secs:
            raise InputFileError(spath, last, f"missing section '{_KNOWN_SECTIONS[key]}' "
                                 f"(a line like '*****{_KNOWN_SECTIONS[key]}*****'); the file may be truncated")

    # Solution Control
    s = secs["solutioncontrol"]
    v = s.values(0, "the solution control flags", 5, 5)
    run.istiff, run.isolv, run.ioldg, run.iadpt, run.isave = (s.int_(x, 0, "a solution flag") for x in v)
    # Initial Attitude
    s = secs["initialattitude"]
    run.hm, run.pitch, run.roll = s.values(0, "the initial attitude", 3, 3)
    # Runs
    s = secs["runs"]
    v = s.values(0, "the numbers of radii, rpms and altitudes", 3, 4)
    run.irad, run.irpm, run.ialt = (s.int_(x, 0, "a run count") for x in v[:3])
    run.sort = s.int_(v[3], 0, "the sort flag") if len(v) > 3 else 0
    if run.irad < 1 or run.irpm < 1 or run.ialt < 0:
        raise InputFileError(spath, s.rec(0, "").value_line,
                             f"section 'Runs': need irad >= 1, irpm >= 1, ialt >= 0, got {run.irad}, {run.irpm}, {run.ialt}")
    run.radii = np.asarray(s.list_values(1, "the radii (m)", run.irad))
    run.skews_deg = np.asarray(s.list_values(2, "the skews (deg)", run.irad))
    run.skews = np.asarray(to_si(run.skews_deg, "deg"))
    run.rpms = np.asarray(s.list_values(3, "the RPMs", run.irpm))
    run.altitudes = (np.asarray(s.list_values(4, "the altitudes (m)", run.ialt)) if run.ialt > 0
                     else np.zeros(0))
    # Air Parameters
    s = secs["airparameters"]
    run.p0, run.mean_free_path, run.viscosity = s.values(0, "the air parameters", 3, 3)
    # Load Parameters
    s = secs["loadparameters"]
    v = s.values(0, "the load parameters", 3, 6)
    run.f0_kg, run.xf0, run.yf0 = v[:3]
    if len(v) >= 6:
        run.psa, run.rsa = v[3], v[4]
        run.use_stiffness = bool(s.int_(v[5], 0, "usestiff"))
    w = s.values(1, "the static torques and tolerance", 3, 5)
    run.xfs_uNm, run.yfs_uNm, run.emax = w[:3]
    if len(w) >= 5:
        run.pitch_stiffness, run.roll_stiffness = w[3], w[4]
    run.preload = float(to_si(run.f0_kg, "kg"))
    run.pitch_torque = float(to_si(run.xfs_uNm, "uNm"))
    run.roll_torque = float(to_si(run.yfs_uNm, "uNm"))
    # Grid Control
    s = secs["gridcontrol"]
    g = s.values(0, "the grid size", 2, 2)
    run.nx, run.ny = (s.int_(x, 0, "the grid size") for x in g)
    g = s.values(1, "the grid sections", 2, 3)
    run.nsx, run.nsy = (s.int_(x, 1, "a grid section count") for x in g[:2])
    run.isymm = s.int_(g[2], 1, "isymm") if len(g) > 2 else 0
    if run.nx < 3 or run.ny < 3 or run.nsx < 1 or run.nsy < 1:
        raise InputFileError(spath, s.rec(0, "").value_line,
                             f"section 'Grid Control': need nx, ny >= 3 and nsx, nsy >= 1, got "
                             f"{run.nx}, {run.ny}, {run.nsx}, {run.nsy}")
    run.xnt = np.asarray(s.list_values(2, "the x section ends xnt (m)", run.nsx - 1))
    run.nxt = np.asarray([s.int_(x, 3, "nxt") for x in s.list_values(3, "the x section node numbers nxt", run.nsx - 1)], dtype=int)
    run.dxr = np.asarray(s.list_values(4, "the x expansion ratios dxr", run.nsx))
    run.ynt = np.asarray(s.list_values(5, "the y section ends ynt (m)", run.nsy - 1))
    run.nyt = np.asarray([s.int_(x, 6, "nyt") for x in s.list_values(6, "the y section node numbers nyt", run.nsy - 1)], dtype=int)
    run.dyr = np.asarray(s.list_values(7, "the y expansion ratios dyr", run.nsy))
    # Adaptive Grid
    if "adaptivegrid" in secs:
        s = secs["adaptivegrid"]
        ax = s.values(0, "the x adaptive-grid parameters", 3, 4)
        ay = s.values(1, "the y adaptive-grid parameters", 3, 3)
        names_x = ("difmax_x", "decay_x", "ipmax_x", "iadaptmode_x")
        names_y = ("difmax_y", "decay_y", "ipmax_y")
        run.adaptive = {**dict(zip(names_x, ax)), **dict(zip(names_y, ay))}
    # Mesh refinement
    for key, attr in (("meshrefinementinxdirection", "x_refinement"), ("meshrefinementinydirection", "y_refinement")):
        if key in secs:
            setattr(run, attr, _refinement(secs[key]))
    # Reynolds Equation
    s = secs["reynoldsequation"]
    v = s.values(0, "the Reynolds-equation parameters", 5, 7)
    run.ischeme = s.int_(v[0], 0, "ischeme")
    run.imodel = s.int_(v[1], 0, "imodel")
    run.akmax, run.beta, run.gamma = v[2], v[3], v[4]
    if len(v) > 5:
        run.accommodation = v[5]
    if len(v) > 6:
        run.mgnest = s.int_(v[6], 0, "mgnest")
    if run.imodel not in CML_SLIP_MODELS:
        raise InputFileError(spath, s.rec(0, "").value_line,
                             f"section 'Reynolds Equation': imodel must be 0..4 "
                             f"(continuum, 1st order, 2nd order, FK tables, FK exact), got {run.imodel}")
    # Partial Contact, Sensitivities
    if "partialcontact" in secs:
        run.partial_contact = secs["partialcontact"].as_dict()
    if "sensitivities" in secs:
        run.sensitivities = secs["sensitivities"].as_dict()
    # Additional Parameters (all optional; use_standard_air defaults to 1)
    if "additionalparameters" in secs:
        add = secs["additionalparameters"].as_dict()
        run.additional = add
        run.output_shear = int(add.get("output_shear", 0))
        run.use_imf = int(add.get("use_imf", 0))
        run.use_standard_air = bool(add.get("use_standard_air", 1))
        run.do_humidity = int(add.get("do_humidity", 0))
        run.temperature_C = float(add.get("temperature", 25.0))
        run.humidity = float(add.get("humidity", 50.0))
    run.temperature = float(to_si(run.temperature_C, "C"))
    if "comments" in secs:
        run.comments = "\n".join(t for _, t in secs["comments"].body).strip()
    run.raw_sections = {sec.name: sec.as_dict() for k, sec in secs.items() if k != "comments"}
    for key, sec in secs.items():
        if key not in _KNOWN_SECTIONS:
            run.extra_sections[sec.name] = sec.as_dict()
            log.warning("%s, line %d: section '%s' is not part of the stock CML run.dat format; read %s "
                        "but not used", spath, sec.header_line, sec.name,
                        ", ".join(f"{k}={v:g}" for k, v in run.extra_sections[sec.name].items()) or "nothing")
    if run.irad > 1 or run.irpm > 1 or run.ialt > 1:
        log.info("%s: %d radii, %d rpms, %d altitudes", spath, run.irad, run.irpm, run.ialt)
    return run


def _refinement(s: _Section) -> list[tuple[float, float, float]]:
    """numRegions, then 'Lower Upper Amount', then that many rows."""
    body = [(ln, t) for ln, t in s.body if t.split()]
    if len(body) < 2:
        raise InputFileError(s.path, s._end_line(), f"section '{s.name}': expected the number of regions "
                             "and the 'Lower Upper Amount' label")
    ln, t = body[1] if not _is_number(body[0][1].split()[0]) else body[0]
    toks = t.split()
    if not _is_number(toks[0]) or not float(_to_float(toks[0])).is_integer():
        raise InputFileError(s.path, ln, f"section '{s.name}': expected the number of regions (an integer), got {t.strip()!r}")
    n = int(_to_float(toks[0]))
    idx = [i for i, (l2, _) in enumerate(body) if l2 == ln][0]
    rows = body[idx + 2:]  # skip the 'Lower Upper Amount' label
    if len(rows) < n:
        raise InputFileError(s.path, s._end_line(), f"section '{s.name}': expected {n} region rows "
                             f"'lower upper amount', got {len(rows)}")
    out = []
    for l3, t3 in rows[:n]:
        tt = t3.split()
        if len(tt) < 3 or not all(_is_number(x) for x in tt[:3]):
            raise InputFileError(s.path, l3, f"section '{s.name}': expected 'lower upper amount' (3 numbers), got {t3.strip()!r}")
        out.append(tuple(_to_float(x) for x in tt[:3]))
    return out  # type: ignore[return-value]


# =============================================================================================
# TFCrun.dat
# =============================================================================================
@dataclass
class TFCRunDat:
    """Contents of a CML ``TFCrun.dat`` (TFC add-on; spec §7.9), SI unless the name says so."""

    path: str = ""
    db_file: str = ""                 #: name of the FE model database (the ANSYS model)
    model_type: int = 0               #: thermal model type, raw
    ansys_unit: int = 0               #: unit system flag of the FE model, raw
    ansys_orient: int = 0             #: orientation flag of the FE model, raw
    pad1: int = 0                     #: FE component numbers of the ABS pads, raw
    pad2: int = 0
    reference_temperature_C: float = 25.0  #: stress-free reference temperature (°C)
    reference_temperature: float = 298.15  #: the same (K)
    power_mW: float = 0.0             #: heater power (mW), raw
    power: float = 0.0                #: heater power (W)
    heater_resistance: float = 0.0    #: heater resistance (ohm)
    map_xmin: float = 0.75            #: mapping window, fractions of the slider length
    map_xmax: float = 1.0
    map_ymin: float = 0.33            #: mapping window, fractions of the slider width
    map_ymax: float = 0.67
    map_nx: int = 201                 #: mapping grid points
    map_ny: int = 201
    back_fixed: bool = True           #: back face held in the height direction ("back fixed")
    pressure_load: int = 0            #: apply the air-bearing pressure to the FE body (1)
    back_htc: float = 100.0           #: back-face convection coefficient (W/(m² K))
    side_htc: float = 100.0           #: side-face convection coefficient (W/(m² K))
    convergence_criterion: int = 1    #: criterion flag, raw
    convergence_limit_nm: float = 0.01  #: change of the nominal flying height for convergence (nm)
    convergence_limit: float = 1e-11  #: the same (m)
    max_iterations: int = 10          #: iteration cap of the coupled loop
    air_conductivity: float = 0.0261  #: k_air (W/(m K)), used when run.dat use_standard_air = 0
    gamma: float = 1.4                #: ratio of specific heats
    prandtl: float = 0.707            #: Prandtl number
    thermal_accommodation: float = 0.9  #: sigma_T
    raw_sections: dict = field(default_factory=dict)  #: section → {label: value or text}


def _tfc_sections(path: str, lines: list[str]) -> dict[str, tuple[str, int, list[tuple[int, str]]]]:
    star = re.compile(r"^\s*\*{5,}\s*$")
    out: dict[str, tuple[str, int, list[tuple[int, str]]]] = {}
    current: str | None = None
    name_line = -1
    i = 0
    while i < len(lines):
        text = lines[i]
        if star.match(text):
            # header = the nearest non-blank line above
            j = i - 1
            while j >= 0 and not lines[j].strip():
                j -= 1
            if j < 0:
                raise InputFileError(path, i + 1, "a '*****' line without a section name above it")
            if current is not None and out[current][2] and out[current][2][-1][0] == j + 1:
                out[current][2].pop()
            name = lines[j].strip()
            current = re.sub(r"[^a-z0-9]+", "", name.lower())
            name_line = j + 1
            out[current] = (name, name_line, [])
        elif current is not None and text.strip():
            out[current][2].append((i + 1, text))
        i += 1
    return out


def read_tfcrun_dat(path: str | Path) -> TFCRunDat:
    """Read a CML ``TFCrun.dat`` (spec §7.9; shared/reference/README.md) into a :class:`TFCRunDat`.

    Sections: ``db file name``, ``thermal model``, ``ansys model``, ``heater`` (power mW,
    resistance ohm), ``mapping`` (window fractions xmin xmax / ymin ymax, grid nx ny),
    ``constraints`` (backfixed), ``loads`` (pres), ``cooling`` (back, side W/(m² K)),
    ``convergence`` (criterion, limit nm; maximum iterations), ``air parameters`` (k, gamma,
    Pr, sigma_T).
    """
    path = Path(path)
    spath = str(path)
    lines = _read_lines(path)
    secs = _tfc_sections(spath, lines)
    t = TFCRunDat(path=spath)
    required = ("heater", "mapping", "constraints", "cooling", "convergence", "airparameters")
    for key in required:
        if key not in secs:
            raise InputFileError(spath, len(lines), f"missing section {key!r} (a name line followed by a "
                                 "'*****' line); the file may be truncated")

    def recs(key: str) -> list[_Rec]:
        name, _, body = secs[key]
        return _records(spath, name, body)

    def nums(key: str, idx: int, what: str, n: int) -> list[float]:
        name, hl, body = secs[key]
        rr = recs(key)
        if idx >= len(rr):
            end = body[-1][0] + 1 if body else hl + 2
            raise InputFileError(spath, end, f"section '{name}': missing {what}")
        r = rr[idx]
        if len(r.values) < n:
            raise InputFileError(spath, r.value_line, f"section '{name}': expected {n} numbers for {what} "
                                 f"({' '.join(r.labels)}), got {len(r.values)}")
        for tok in r.values[:n]:
            if not _is_number(tok):
                raise InputFileError(spath, r.value_line, f"section '{name}': expected a number for {what}, got {tok!r}")
        return [_to_float(tok) for tok in r.values[:n]]

    def integer(v: float, key: str, idx: int, what: str) -> int:
        if not float(v).is_integer():
            raise InputFileError(spath, recs(key)[idx].value_line, f"expected an integer for {what}, got {v:g}")
        return int(v)

    if "dbfilename" in secs:
        body = secs["dbfilename"][2]
        t.db_file = body[0][1].strip() if body else ""
    if "thermalmodel" in secs:
        t.model_type = integer(nums("thermalmodel", 0, "the model type", 1)[0], "thermalmodel", 0, "ModelType")
    if "ansysmodel" in secs:
        u, o = nums("ansysmodel", 0, "the unit and orientation flags", 2)
        t.ansys_unit, t.ansys_orient = int(u), int(o)
        p1, p2 = nums("ansysmodel", 1, "the pad numbers", 2)
        t.pad1, t.pad2 = int(p1), int(p2)
        t.reference_temperature_C = nums("ansysmodel", 2, "the reference temperature (C)", 1)[0]
    t.reference_temperature = float(to_si(t.reference_temperature_C, "C"))
    t.power_mW, t.heater_resistance = nums("heater", 0, "the heater power (mW) and resistance (ohm)", 2)
    t.power = float(to_si(t.power_mW, "mW"))
    t.map_xmin, t.map_xmax = nums("mapping", 0, "the mapping window in x (fractions of L)", 2)
    t.map_ymin, t.map_ymax = nums("mapping", 1, "the mapping window in y (fractions of W)", 2)
    mx, my = nums("mapping", 2, "the mapping grid size", 2)
    t.map_nx, t.map_ny = integer(mx, "mapping", 2, "nx"), integer(my, "mapping", 2, "ny")
    t.back_fixed = bool(integer(nums("constraints", 0, "the back-fixed flag", 1)[0], "constraints", 0, "backfixed"))
    if "loads" in secs:
        t.pressure_load = integer(nums("loads", 0, "the pressure-load flag", 1)[0], "loads", 0, "pres")
    t.back_htc, t.side_htc = nums("cooling", 0, "the back and side convection coefficients (W/(m^2 K))", 2)
    c, lim = nums("convergence", 0, "the convergence criterion and limit (nm)", 2)
    t.convergence_criterion = integer(c, "convergence", 0, "criterion")
    t.convergence_limit_nm = lim
    t.convergence_limit = float(to_si(lim, "nm"))
    t.max_iterations = integer(nums("convergence", 1, "the maximum number of iterations", 1)[0],
                               "convergence", 1, "the maximum number of iterations")
    t.air_conductivity, t.gamma, t.prandtl, t.thermal_accommodation = nums(
        "airparameters", 0, "the air parameters (k, gamma, Pr, sigma_T)", 4)
    for key, (name, _, body) in secs.items():
        if key == "dbfilename":
            t.raw_sections[name] = {"file": t.db_file}
            continue
        d: dict[str, Any] = {}
        for r in _records(spath, name, body):
            for lab, val in zip(r.labels, r.values):
                d[_clean_label(lab)] = _to_float(val) if _is_number(val) else val
        t.raw_sections[name] = d
    problems = []
    if not (0.0 <= t.map_xmin < t.map_xmax <= 1.0):
        problems.append(f"mapping window x {t.map_xmin}..{t.map_xmax} must satisfy 0 <= xmin < xmax <= 1")
    if not (0.0 <= t.map_ymin < t.map_ymax <= 1.0):
        problems.append(f"mapping window y {t.map_ymin}..{t.map_ymax} must satisfy 0 <= ymin < ymax <= 1")
    if problems:
        raise InputFileError(spath, secs["mapping"][1], "; ".join(problems))
    return t


# =============================================================================================
# CML files → native case dict
# =============================================================================================
def _r(v: float) -> float:
    return float(f"{float(v):.12g}")


def cml_tfc_settings(t: TFCRunDat) -> dict:
    """The TFCrun.dat settings as a flat table in display units (the ``[tfc]`` table).

    Keys: ``power_mW``, ``heater_resistance_ohm``, ``mapping_x_min``/``x_max``/``y_min``/``y_max``
    (fractions of L, W), ``mapping_nx``/``ny``, ``back_fixed``, ``back_htc_W_m2K``,
    ``side_htc_W_m2K``, ``convergence_nm``, ``max_iterations``, ``reference_temperature_C``,
    ``conductivity_W_mK``, ``gamma``, ``prandtl``, ``thermal_accommodation``.
    """
    return {
        "power_mW": _r(t.power_mW),
        "heater_resistance_ohm": _r(t.heater_resistance),
        "mapping_x_min": _r(t.map_xmin),
        "mapping_x_max": _r(t.map_xmax),
        "mapping_y_min": _r(t.map_ymin),
        "mapping_y_max": _r(t.map_ymax),
        "mapping_nx": int(t.map_nx),
        "mapping_ny": int(t.map_ny),
        "back_fixed": bool(t.back_fixed),
        "back_htc_W_m2K": _r(t.back_htc),
        "side_htc_W_m2K": _r(t.side_htc),
        "convergence_nm": _r(t.convergence_limit_nm),
        "max_iterations": int(t.max_iterations),
        "reference_temperature_C": _r(t.reference_temperature_C),
        "conductivity_W_mK": _r(t.air_conductivity),
        "gamma": _r(t.gamma),
        "prandtl": _r(t.prandtl),
        "thermal_accommodation": _r(t.thermal_accommodation),
    }


#: TFCrun.dat ``ModelType`` → mean-free-path law of the ABS heat transfer (spec §7.9: variant 1, the
#: constant law λ = λ0 p0/p; variant 2, the boundary-scattering correction of Chen, Liu & Bogy 2009)
TFC_MODEL_TYPES: dict[int, str] = {1: "constant", 2: "boundary-scattering"}


def cml_air_table(run: RunDat) -> dict[str, Any]:
    """The ``[air]`` table of a run.dat (display units), honouring its semantics.

    * ``use_standard_air = 1``: standard air at ``temperature`` (the file's p0, al, vis unused);
      ``altitude_m`` from the first altitude (p0 of the ISA atmosphere there); ``humidity_percent``
      from ``humidity`` when ``do_humidity = 1`` (else dry air, as CML).
    * ``use_standard_air = 0``: custom air, the file's mean free path ``al`` given at its ``p0``
      (``mean_free_path_pressure_Pa``), so an altitude scales it to the ISA pressure (λ ∝ 1/p);
      its viscosity ``vis``. Humidity is not applied to custom air (a warning says so).
    """
    alt = float(run.altitudes[0]) if run.ialt > 0 and run.altitudes.size else 0.0
    air: dict[str, Any] = {"properties": "standard" if run.use_standard_air else "custom",
                           "temperature_C": _r(run.temperature_C)}
    if alt != 0.0:
        air["altitude_m"] = _r(alt)
    if run.use_standard_air:
        if run.do_humidity:
            air["humidity_percent"] = _r(run.humidity)
        return air
    if alt == 0.0:
        air["p0_Pa"] = _r(run.p0)
    air.update({"mean_free_path_nm": _r(from_si(run.mean_free_path, "nm")),
                "mean_free_path_pressure_Pa": _r(run.p0), "viscosity_Pa_s": _r(run.viscosity)})
    return air


def cml_interface_table(run: RunDat) -> dict[str, Any] | None:
    r"""The ``[interface]`` table of a run.dat with ``use_imf = 1``, else None.

    CML's intermolecular force is the Wu–Bogy flat-surface stress (spec §5.2 eq. 4, the
    "original" form at the local spacing h): :math:`p = A/(6\pi h^3) - B/(45\pi h^9)` with the
    Partial Contact section's ``ConstantA`` (A, J) and ``ConstantB`` (B, J m⁶), i.e. the contact
    distance :math:`\varepsilon = (2B/15A)^{1/6}` (spec §5.2 eq. 5); no asperity contact.
    """
    if not run.use_imf:
        return None
    pc = run.partial_contact
    A, B = pc.get("constanta"), pc.get("constantb")
    if A is None or B is None or not (A > 0 and B > 0):
        raise InputFileError(run.path, None, "use_imf = 1 needs positive ConstantA (Hamaker constant, J) and "
                             f"ConstantB (J m^6) in the Partial Contact section, got {A!r} and {B!r}")
    eps = (2.0 * B / (15.0 * A)) ** (1.0 / 6.0)
    return {"adhesion_model": "intermolecular", "hamaker_J": _r(A), "contact_distance_nm": _r(eps * 1e9),
            "adhesion_form": "original", "contact_model": "none"}


def cml_unused_settings(run: RunDat, tfcrun: "TFCRunDat | None" = None) -> list[str]:
    """Every run.dat / TFCrun.dat setting whose value tfc does not use, as ``"file: label = value (why)"``.

    Settings tfc honours (attitude, runs, air, load, grid size and adaptivity, slip model,
    accommodation, use_imf with ConstantA/B, standard air, temperature, humidity, altitude, the
    TFCrun.dat window, mapping grid, constraint, cooling, convergence, air values and ModelType)
    are not listed; nor are settings at the value that matches what tfc does.
    """
    out: list[str] = []
    rn = Path(run.path).name or "run.dat"

    def add(label: str, value: Any, why: str) -> None:
        out.append(f"{rn}: {label} = {value} ({why})")

    if run.isolv != 1:
        add("isolv", run.isolv, "tfc solves the flying attitude (isolv = 1); fixed-attitude and geometry-only runs are not imported")
    if run.ioldg:
        add("ioldg", run.ioldg, "tfc builds its own grid")
    if run.irad > 1:
        add("radii/skews", f"{run.irad} values", "the case uses the first; give the others as a sweep")
    if run.irpm > 1:
        add("RPMs", f"{run.irpm} values", "the case uses the first; give the others as a sweep")
    if run.ialt > 1:
        add("altitudes", f"{run.ialt} values", "the case uses the first; give the others as a sweep")
    add("ischeme", f"{run.ischeme} ({run.scheme})", "tfc's finite-volume scheme has no such switch")
    add("akmax, mgnest", f"{run.akmax:g}, {run.mgnest}", "tfc's Reynolds solver has its own tolerance and no multigrid")
    add("emax", f"{run.emax:g}", "tfc's attitude tolerance is [solver] tolerance")
    if run.imodel in (1, 2) and (run.beta != 6.0 or (run.imodel == 2 and run.gamma != 6.0)):
        add("beta, gamma", f"{run.beta:g}, {run.gamma:g}", "tfc's slip models use 6 and 6")
    if run.nsx > 1 or run.nsy > 1 or run.isymm:
        add("grid sections nsx, nsy, isymm", f"{run.nsx}, {run.nsy}, {run.isymm}", "tfc grades its own grid")
    if run.iadpt and run.adaptive:
        add("adaptive-grid parameters", ", ".join(f"{k}={v:g}" for k, v in run.adaptive.items()),
            "tfc adapts its grid by its own pressure-gradient rule")
    for axis, rows in (("x", run.x_refinement), ("y", run.y_refinement)):
        if rows:
            add(f"mesh refinement in {axis}", rows, "tfc grades its grid toward rail edges and the trailing edge")
    pc = dict(run.partial_contact)
    icmodel = int(pc.pop("icmodel", 0))
    for key in ("constanta", "constantb"):  # used with use_imf = 1 (cml_interface_table)
        pc.pop(key, None)
    if icmodel:
        add("icmodel", icmodel, "asperity contact is set in [interface] (contact_model, roughness); not imported")
    if pc and icmodel:
        add("partial-contact parameters", ", ".join(f"{k}={v:g}" for k, v in pc.items()), "not imported")
    sens = {k: v for k, v in run.sensitivities.items() if v and k != "iwscale"}
    if sens:
        add("sensitivities", ", ".join(f"{k}={v:g}" for k, v in sens.items()), "tfc reports the attitude stiffness, not these increments")
    if run.output_shear:
        add("output_shear", run.output_shear, "tfc always writes the shear")
    if not run.use_standard_air and run.do_humidity:
        add("do_humidity", run.do_humidity, "humidity applies to standard air only; custom air is taken as given")
    # sections outside the stock format (e.g. SBL_params) are named by read_run_dat's own warning
    if tfcrun is not None:
        tn = Path(tfcrun.path).name or "TFCrun.dat"

        def addt(label: str, value: Any, why: str) -> None:
            out.append(f"{tn}: {label} = {value} ({why})")

        if tfcrun.db_file:
            addt("db file", tfcrun.db_file, "tfc uses its own FE body ([body] model)")
        addt("ansys unit, orient, pad1, pad2", f"{tfcrun.ansys_unit}, {tfcrun.ansys_orient}, {tfcrun.pad1}, {tfcrun.pad2}",
             "ANSYS-model settings")
        if tfcrun.model_type not in TFC_MODEL_TYPES:
            addt("ModelType", tfcrun.model_type, f"known: {TFC_MODEL_TYPES}; the heat model's own mean-free-path law is used")
        if tfcrun.pressure_load:
            addt("pres", tfcrun.pressure_load, "the air-bearing pressure is not applied to the FE body")
        if run.use_standard_air:
            addt("Kair, gamma, Pr", f"{tfcrun.air_conductivity:g}, {tfcrun.gamma:g}, {tfcrun.prandtl:g}",
                 "use_standard_air = 1: standard-air values are used, as CML does")
    return out


#: Body model of CML-imported cases: the slider body calibrated against the ANSYS protrusion
#: of the CML flying-td workflow (fem_models.body, tfc/builtin/bodies/femto-cml.toml).
CML_BODY_MODEL = "femto-cml"


def cml_to_case_dict(rail_path: str | Path, run_path: str | Path,
                     tfcrun_path: str | Path | None = None, name: str | None = None,
                     tfc_table: bool = False) -> dict:
    """A case dict in the native TOML form (docs/dev/case_format.md) from CML input files.

    The slider geometry is inline (native form), so the case is self-contained. The sections
    follow the case schema (tfc.config.schema):

    * ``[suspension]`` from the Load Parameters (preload_gf, offsets, torques, static attitudes,
      stiffnesses in µN m/rad, use_stiffness);
    * ``[disk]`` from the first run (rpm, radius, skew; further runs are logged);
    * ``[air]``: ``properties = "standard"`` and ``temperature_C`` when run.dat uses standard
      air, else ``"custom"`` with p0, mean free path, viscosity (and, from TFCrun.dat, k, γ, Pr);
    * ``[solver]``: the grid CML uses (16k+1), the slip model of ``imodel``, the initial attitude,
      ``grid = "adaptive"`` when run.dat adapts the grid;
    * with ``tfcrun_path``: ``[coupling]`` (window, mapping grid, back-fixed or free,
      convergence and iteration cap), ``[body]`` (reference temperature, heater resistance;
      back/side convection as ``overrides``), ``[heat]`` (thermal and momentum accommodation);
    * ``[body] model`` = :data:`CML_BODY_MODEL` (the calibrated CML slider body) in every case.

    The heater power has no place in a case (powers belong to workflows); with
    ``tfc_table=True`` all TFCrun.dat settings are also returned as a ``[tfc]`` table
    (:func:`cml_tfc_settings`), which ``tfc.config.load_case`` does not accept.
    """
    rail_path, run_path = Path(rail_path), Path(run_path)
    geom = read_rail_dat(rail_path)
    run = read_run_dat(run_path)
    case_name = name or geom.name
    geom.name = case_name
    sources = [rail_path.name, run_path.name] + ([Path(tfcrun_path).name] if tfcrun_path else [])
    case: dict[str, Any] = {
        "case": {"name": case_name,
                 "description": f"imported from CML files {', '.join(sources)}"},
        "slider": geom.to_dict(),
        "suspension": {
            "preload_gf": _r(from_si(run.preload, "gf")),
            "offset_x_mm": _r(from_si(run.xf0, "mm")),
            "offset_y_mm": _r(from_si(run.yf0, "mm")),
            "pitch_torque_uNm": _r(run.xfs_uNm),
            "roll_torque_uNm": _r(run.yfs_uNm),
            "pitch_static_urad": _r(from_si(run.psa, "urad")),
            "roll_static_urad": _r(from_si(run.rsa, "urad")),
            "pitch_stiffness_uNm_rad": _r(from_si(run.pitch_stiffness, "uNm_rad")),
            "roll_stiffness_uNm_rad": _r(from_si(run.roll_stiffness, "uNm_rad")),
            "use_stiffness": bool(run.use_stiffness),
        },
        "disk": {
            "rpm": _r(run.rpms[0]),
            "radius_mm": _r(from_si(run.radii[0], "mm")),
            "skew_deg": _r(run.skews_deg[0]),
        },
        "solver": {
            "grid_nx": run.nx_multigrid,
            "grid_ny": run.ny_multigrid,
            "grid": "adaptive" if run.iadpt else "graded",
            "slip_model": run.slip_model,
            "initial_fh_nm": _r(from_si(run.hm, "nm")),
            "initial_pitch_urad": _r(from_si(run.pitch, "urad")),
            "initial_roll_urad": _r(from_si(run.roll, "urad")),
        },
    }
    air = cml_air_table(run)
    case["air"] = air
    interface = cml_interface_table(run)
    if interface is not None:
        case["interface"] = interface
    # the momentum accommodation enters the shear (tfc.assembly.operating_conditions)
    case["heat"] = {"momentum_accommodation": _r(min(run.accommodation, 1.0))}
    # the body calibrated on the public CML/ANSYS result (issue 12, docs/fem.md Calibration)
    case["body"] = {"model": CML_BODY_MODEL}
    t = None
    if tfcrun_path is not None:
        t = read_tfcrun_dat(tfcrun_path)
        if not run.use_standard_air:
            air.update({"conductivity_W_mK": _r(t.air_conductivity), "gamma": _r(t.gamma),
                        "prandtl": _r(t.prandtl)})
        # the CML TFC workflow's ABS boundary has no viscous heating (spec §7.9)
        case["heat"] = {"thermal_accommodation": _r(t.thermal_accommodation),
                        "momentum_accommodation": _r(min(run.accommodation, 1.0)),
                        "viscous_heating": False}
        if t.model_type in TFC_MODEL_TYPES:
            case["heat"]["mean_free_path_law"] = TFC_MODEL_TYPES[t.model_type]
        case["body"] = {"model": CML_BODY_MODEL, "reference_temperature_C": _r(t.reference_temperature_C),
                        "overrides": {"h_back_W_m2K": _r(t.back_htc), "h_sides_W_m2K": _r(t.side_htc)}}
        if t.heater_resistance > 0:  # res(ohms): the electric stage's resistance (fem_models.heater)
            case["body"]["heater_resistance_ohm"] = _r(t.heater_resistance)
        case["coupling"] = {
            "fh_tolerance_nm": _r(t.convergence_limit_nm),
            "max_iterations": int(t.max_iterations),
            "constraint": "back-fixed" if t.back_fixed else "free",
            "protrusion": "window-minimum",
            "window_x": [_r(t.map_xmin), _r(t.map_xmax)],
            "window_y": [_r(t.map_ymin), _r(t.map_ymax)],
            "mapping_nx": int(t.map_nx),
            "mapping_ny": int(t.map_ny),
        }
        if tfc_table:
            case["tfc"] = cml_tfc_settings(t)
    unused = cml_unused_settings(run, t)
    if unused:
        log.warning("settings of the CML files that tfc does not use (%d):\n  %s", len(unused), "\n  ".join(unused))
    return case
