"""The reader of CML ``TFCrun.dat`` (CML TFC code manual, spec §7.9): named sections of
label/value lines, into a :class:`TFCRunDat` (SI; :mod:`tfc.geometry.cml`)."""
from __future__ import annotations

import logging
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ...errors import InputFileError
from ...units import to_si
from .common import _Rec, _clean_label, _is_number, _read_lines, _records, _to_float

log = logging.getLogger(__name__)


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


