"""The CML Air Bearing Design Program input files: rail.dat, run.dat, TFCrun.dat → a tfc case.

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
expected field. The readers are :mod:`tfc.geometry.cml.rail`, :mod:`tfc.geometry.cml.run` and
:mod:`tfc.geometry.cml.tfcrun` (what they share: :mod:`tfc.geometry.cml.common`); this module
(the package) turns what they read into the native case dict and re-exports them.
"""
from __future__ import annotations

import logging
from pathlib import Path
from typing import Any

from ...errors import InputFileError
from ...units import from_si
from .common import CML_SLIP_MODELS, TFC_SLIP_MODELS, slip_model_name
from .rail import read_rail_dat
from .run import RunDat, read_run_dat
from .tfcrun import TFCRunDat, read_tfcrun_dat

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
