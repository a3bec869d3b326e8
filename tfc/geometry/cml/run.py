"""The reader of CML ``run.dat`` (CML Air manual v8 §4.1, spec §6.6): by its ``*****Name*****``
section headers, into a :class:`RunDat` (SI; :mod:`tfc.geometry.cml`)."""
from __future__ import annotations

import logging
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ...errors import InputFileError
from ...units import to_si
from .common import (CML_SCHEMES, CML_SLIP_MODELS, _Section, _eof_line, _is_number, _read_lines, _section_key,
                     _split_sections, _to_float, slip_model_name)

log = logging.getLogger(__name__)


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


