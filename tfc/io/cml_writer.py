"""Writers for the CML Air Bearing Design Program inputs: ``rail.dat`` and ``run.dat``.

The inverse of :mod:`tfc.geometry.cml`: any tfc slider (built-ins included) and the operating
point of a static problem are written in the stock CML formats (CML Air manual v8 §4.1;
``shared/reference/README.md``), so a tfc design can be flown in CML Air. The CML solver reads
both files *by position*, line by line, so the layout is exactly the stock one: every label
line is present, one value line follows each label line, and the sections come in the stock
order.

What a CML file cannot say, and how it is written (each case is reported in the returned notes
and logged as a warning):

* **Points of interest**: CML reads at least four; fewer are padded by repeating the last one
  (their names go into the second header line, which CML skips).
* **Slip models** without a documented CML ``imodel`` (0 continuum, 1 first order, 2 second
  order, 3 Fukui–Kaneko from tables, 4 Fukui–Kaneko exact): ``fk-wb2`` is written as 3 (it *is*
  FK wherever the clearance exceeds 0.35 nm); ``wb1``, ``wb2`` and ``mitsuya`` are written as 3
  with a warning that CML will solve FK instead.
* **Grid kind**: CML has a uniform base grid, adapted to the pressure when ``iadpt = 1``; tfc's
  ``graded`` and ``adaptive`` grids are written as ``iadpt = 1``, ``uniform`` as 0. CML rounds
  the grid to 16k+1 nodes; other sizes are written as given and noted.
* **Air**: ``properties = "standard"`` is written as ``use_standard_air = 1`` at the case's
  temperature (CML then computes the same standard air, README), any other air as
  ``use_standard_air = 0`` with the p0, mean free path and viscosity the solver uses.
* **Contact/adhesion** of an active ``[interface]`` are not exported (``icmod = 0``,
  ``use_imf = 0``).

Numbers are written with 17 significant digits (``%.16E``), so a file read back by
:func:`tfc.geometry.cml.read_rail_dat` / ``read_run_dat`` reproduces the values bit for bit.
"""
from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable

import numpy as np

from .atomic import atomic_write
from ..units import from_si
from ..geometry.slider import SliderGeometry

log = logging.getLogger(__name__)

__all__ = ["CML_IMODEL", "CMLExport", "rail_dat_text", "run_dat_text", "export_cml", "cml_imodel"]

#: tfc slip model → CML ``imodel`` (the inverse of ``tfc.geometry.cml.CML_SLIP_MODELS``, with
#: FK written as CML's default, the tabulated FK of the exact Fukui–Kaneko flow rate).
CML_IMODEL: dict[str, int] = {"continuum": 0, "first-order": 1, "second-order": 2, "fk": 3, "fk-wb2": 3}

#: CML reads at least this many points of interest (rail.dat's last two lines)
CML_MIN_POIS = 4


@dataclass
class CMLExport:
    """What :func:`export_cml` wrote: the two files and the notes on what CML cannot express."""

    rail_dat: Path
    run_dat: Path
    notes: list[str] = field(default_factory=list)

    def as_dict(self) -> dict[str, Any]:
        return {"rail_dat": str(self.rail_dat), "run_dat": str(self.run_dat), "notes": list(self.notes)}


def _e(v: float) -> str:
    """A float as CML's Fortran list-directed read takes it, exactly (17 significant digits)."""
    v = float(v)
    if not math.isfinite(v):
        raise ValueError(f"cannot write the non-finite value {v!r} to a CML file")
    return f"{v:.16E}"


def _row(values: Iterable[Any]) -> str:
    return "  ".join(str(v) if isinstance(v, (int, np.integer)) and not isinstance(v, bool) else _e(v)
                     for v in values)


def cml_imodel(slip_model: str, notes: list[str] | None = None) -> int:
    """CML ``imodel`` for a tfc slip model (see the module doc); appends a note when inexact."""
    name = str(slip_model)
    if name in CML_IMODEL:
        if name == "fk-wb2" and notes is not None:
            notes.append("slip model fk-wb2 written as CML imodel 3 (Fukui-Kaneko): the two are the same "
                         "wherever the clearance exceeds 0.35 nm")
        return CML_IMODEL[name]
    if notes is not None:
        notes.append(f"slip model {name!r} has no CML imodel; written as 3 (Fukui-Kaneko), so CML will not "
                     f"solve the same rarefaction model")
    return 3


# =============================================================================================
# rail.dat
# =============================================================================================
def rail_dat_text(geom: SliderGeometry, notes: list[str] | None = None) -> str:
    """The ``rail.dat`` of a slider (CML Air manual v8 §4.1), as text.

    Layout, as :func:`tfc.geometry.cml.read_rail_dat` reads it: two header lines; ``L W
    thickness``; ``n_rails n_walls``; per rail ``n_points style`` (1 step, 0 ramp), the points
    ``x y wall-index`` and the recess (one value, or three for a ramp); the wall-profile point
    counts, then per profile its distances and recesses; ``taper-length taper-angle
    base-recess``; ``crown camber twist``; the x and the y list of the points of interest
    (at least :data:`CML_MIN_POIS`, padded by repeating the last).
    """
    notes = notes if notes is not None else []
    pois = list(geom.points_of_interest)
    names = [p.name for p in pois]
    if not pois:
        from ..geometry.slider import PointOfInterest

        pois = [PointOfInterest("trailing-edge centre", geom.length, 0.5 * geom.width)]
        notes.append("the slider has no points of interest; the trailing-edge centre is written as one")
    if len(pois) < CML_MIN_POIS:
        notes.append(f"{len(pois)} point(s) of interest padded to {CML_MIN_POIS} (CML reads at least "
                     f"{CML_MIN_POIS}) by repeating the last, {pois[-1].name!r}")
        pois = pois + [pois[-1]] * (CML_MIN_POIS - len(pois))
    lines = ["CML Version 7.0  RAIL.DAT  4.26",
             f"tfc slider {geom.name}; points of interest: {', '.join(names) or 'none'}",
             _row((geom.length, geom.width, geom.thickness)),
             _row((len(geom.rails), len(geom.wall_profiles)))]
    for rail in geom.rails:
        pts = np.asarray(rail.points, dtype=float)
        walls = (np.zeros(len(pts), dtype=int) if rail.walls is None else np.asarray(rail.walls, dtype=int))
        lines.append(_row((len(pts), 0 if rail.is_ramp else 1)))
        lines.extend(_row((x, y, int(w))) for (x, y), w in zip(pts, walls))
        lines.append(_row(rail.ramp_recess) if rail.is_ramp else _row((rail.recess,)))
    if geom.wall_profiles:
        lines.append(_row(len(w.distances) for w in geom.wall_profiles))
        for w in geom.wall_profiles:
            lines.append(_row(w.distances))
            lines.append(_row(w.recesses))
    lines.append(_row((geom.taper_length, geom.taper_angle, geom.base_recess)))
    lines.append(_row((geom.crown, geom.camber, geom.twist)))
    lines.append(_row(p.x for p in pois))
    lines.append(_row(p.y for p in pois))
    return "\n".join(lines) + "\n"


# =============================================================================================
# run.dat
# =============================================================================================
def run_dat_text(problem: Any, standard_air_temperature: float | None = None,
                 notes: list[str] | None = None) -> str:
    """The ``run.dat`` of a static problem (:class:`tfc.airbearing.setup.StaticProblem`), as text.

    Parameters
    ----------
    problem : StaticProblem
        Operating point (disk, air), suspension load, grid, slip model and initial attitude.
    standard_air_temperature : float, optional
        Ambient temperature (K) when the air is standard air: written as ``use_standard_air = 1``
        so CML computes its own standard air at that temperature. ``None``: ``use_standard_air
        = 0`` with the problem's p0, mean free path and viscosity.
    notes : list of str, optional
        Receives a line for each setting CML cannot express exactly.

    The sections and label lines are the stock ones, in the stock order (CML reads by
    position). Units as CML expects them: preload in kilogram-force, skews in degrees, torques
    in µN m, stiffness in N m/rad, temperature in °C.
    """
    notes = notes if notes is not None else []
    c, s = problem.conditions, problem.suspension
    imodel = cml_imodel(problem.slip_model, notes)
    kind = str(problem.grid_kind)
    iadpt = 0 if kind == "uniform" else 1
    if kind == "graded":
        notes.append("tfc's graded grid has no CML counterpart; written as CML's adaptive grid (iadpt = 1)")
    for axis, n in (("x", problem.nx), ("y", problem.ny)):
        if (n - 1) % 16 or n < 33:
            m = max(((int(n) + 7) // 16) * 16 + 1, 33)
            notes.append(f"CML rounds the {axis} grid to 16k+1 nodes: {n} becomes {m}")
    if getattr(problem, "interface", None) is not None and (
            getattr(problem.interface, "contact_model", "none") != "none"
            or getattr(problem.interface, "adhesion_model", "none") != "none"):
        notes.append("the case's contact/adhesion ([interface]) is not exported: run.dat has icmod = 0, use_imf = 0")
    if c.accommodation < 0.99:
        notes.append(f"CML resets an accommodation coefficient below 0.99 to 1 (case: {c.accommodation:g})")
    std = standard_air_temperature is not None
    temperature_C = from_si(standard_air_temperature, "C") if std else 25.0
    rpm = c.omega * 30.0 / math.pi
    init = problem.initial
    L = [
        "CML Version 6.056  RUN.DAT  4.24",
        "written by tfc (export-cml)",
        "***************Solution Control***************",
        "istiff isolv   ioldg   iadpt   isave",
        _row((0, 1, 0, iadpt, 1)),
        "***************Intial Attitude***************",
        "hm(m)          pitch(rad)     roll(rad)",
        _row((init.h_tec, init.pitch, init.roll)),
        "***************Runs***************",
        "irad           irpm           ialt         sort",
        _row((1, 1, 1, 0)),
        "radii(m)",
        _row((c.radius,)),
        "skews(deg)",
        _row((math.degrees(c.skew),)),
        "RPMs",
        _row((rpm,)),
        "altitudes(m)",
        _row((0.0,)),
        "***************Air Parameters***************",
        "p0(pa)         al(m)          vis(nsm^-2)",
        _row((c.p0, c.mean_free_path, c.viscosity)),
        "***************Load Parameters***************",
        "f0(kg)         xf0(m)         yf0(m)         psa            rsa            usestiff",
        _row((from_si(s.preload, "kg"), s.offset_x, s.offset_y, s.pitch_static, s.roll_static,
              int(bool(s.use_stiffness)))),
        "xfs(uNM)       yfs(uNM)       emax           skp            skr",
        _row((from_si(s.pitch_torque, "uNm"), from_si(s.roll_torque, "uNm"), 1.0e-4,
              s.pitch_stiffness, s.roll_stiffness)),
        "***************Grid Control***************",
        "nx      ny",
        _row((int(problem.nx), int(problem.ny))),
        "nsx      nsy     isymm",
        _row((1, 1, 0)),
        "xnt(i), i = 2, nsx",
        "",
        "nxt(i), i = 2, nsx",
        "",
        "dxr(i), i = 1, nsx",
        _row((1,)),
        "ynt(i), i = 2, nsy",
        "",
        "nyt(i), i = 2, nsy",
        "",
        "dyr(i), i = 1, nsy",
        _row((1,)),
        "**************Adaptive Grid****************",
        "difmax_x        decay_x        ipmax_x      iadaptmode_x",
        _row((100, 50, 0, 1)),
        "difmax_y        decay_y        ipmax_y",
        _row((40, 50, 0)),
        "********Mesh Refinement in X Direction*******",
        "numXRegions",
        _row((0,)),
        "Lower         Upper          Amount",
        "*******Mesh Refinement in Y Direction********",
        "numYRegions",
        _row((0,)),
        "Lower         Upper          Amount",
        "***************Reynolds Equation***************",
        "ischeme        imdoel         akmax         beta           gamma         accommodation   mgnest",
        _row((2, imodel, 1.0e-7, 6.0, 6.0, c.accommodation, 4)),
        "***************Partial Contact***************",
        "icmodel        stdasp(m)      dnsasp(m^-2)   ConstantA      ConstantB",
        _row((0, 3.0e-10, 1.0e12, 1.0e-19, 1.0e-76)),
        "rdsasp(m)      eyoung(pa)     yldstr(pa)     elecpot(v)",
        _row((1.0e-8, 1.0e10, 1.0e12, 0.0)),
        "frcoe          pratio",
        _row((0.3, 0.3)),
        "***************Sensitivities***************",
        "crowninc(m)    camberinc(m)   twistinc(m)",
        _row((0.0, 0.0, 0.0)),
        "tlnginc(m)     tanginc(rad)   loadinc(kg)",
        _row((0.0, 0.0, 0.0)),
        "ptrqinc(uNM)   rtrquinc(uNM)  recessinc(m)",
        _row((0.0, 0.0, 0.0)),
        "iwscale",
        _row((1,)),
        "***********************Additional Parameters*******************",
        "  output_shear   use_imf        use_standard_air",
        "  " + _row((0, 0, int(std))),
        "  do_humidity    temperature    humidity",
        f"  0              {float(temperature_C)!r}           50.0",  # plain decimals: read as text by CML
        "***************Comments***************",
        f"\"written by tfc export-cml; slip model {problem.slip_model}, grid {problem.nx}x{problem.ny} "
        f"{kind}\"",
    ]
    return "\n".join(L) + "\n"


# =============================================================================================
# case → folder
# =============================================================================================
def export_cml(case: Any, directory: str | Path, *, force: bool = False) -> CMLExport:
    """Write ``rail.dat`` and ``run.dat`` of a case into ``directory`` (created if needed).

    Parameters
    ----------
    case : tfc.config.Case or StaticProblem
        A validated case (``tfc.config.load_case``, built-ins included) or a static problem.
    directory : str or Path
        Output folder; existing ``rail.dat``/``run.dat`` there are kept unless ``force``.

    Returns
    -------
    CMLExport
        The two paths and the notes on settings CML cannot express exactly (also logged).
    """
    from ..airbearing.setup import StaticProblem

    if isinstance(case, StaticProblem):
        problem, std_T = case, None
    else:
        from ..assembly import static_problem

        problem = static_problem(case)
        std_T = float(case.air.temperature) if case.air.properties == "standard" else None
    out = Path(directory)
    paths = (out / "rail.dat", out / "run.dat")
    if not force:
        existing = [str(p) for p in paths if p.exists()]
        if existing:
            raise FileExistsError(f"{', '.join(existing)} exist(s); use force=True (--force) to overwrite")
    notes: list[str] = []
    rail = rail_dat_text(problem.slider, notes)
    run = run_dat_text(problem, std_T, notes)
    out.mkdir(parents=True, exist_ok=True)
    for path, text in zip(paths, (rail, run)):
        with atomic_write(path, overwrite=force, encoding="latin-1") as fh:
            fh.write(text)
    for n in notes:
        log.warning("export to CML: %s", n)
    log.info("wrote %s and %s", *paths)
    return CMLExport(paths[0], paths[1], notes)
