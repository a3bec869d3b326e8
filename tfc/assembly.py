"""Case → physics objects: the one place a validated case becomes the solvers' parameter objects.

The physics packages (:mod:`tfc.air`, :mod:`tfc.airbearing`, :mod:`tfc.heat`, :mod:`tfc.contact`,
:mod:`tfc.adhesion`, :mod:`tfc.coupling`, :mod:`tfc.dynamics`, :mod:`tfc.geometry`,
:mod:`fem_models`) take SI parameter objects and know nothing of case files, run records or
workflows (``tests/foundation/test_layering.py`` asserts it); the workflows, the benchmarks and
notebook users build those objects here:

* :func:`air_properties`, :func:`disk_temperature` (of :mod:`tfc.config.physics`, where the case's
  derived values are made): the case's air (spec §6.2, §7.7) and disk;
* :func:`operating_conditions`: disk motion and air of the static air bearing (spec §6.4);
* :func:`static_problem` (and :func:`cml_case`, :func:`cml_static_problem` for CML input files):
  the static air-bearing problem (geometry, conditions, suspension, grid, interface; spec §6.6),
  solved by :func:`tfc.airbearing.setup.solve_static`; :func:`air_bearing`: its solver on a grid;
* :func:`body_model`, :func:`fe_body`: the FE slider body (spec §7.9, §13);
* :func:`coupled_loop`: the coupled air-bearing ⇄ heat ⇄ FE loop (spec §8.1);
* :func:`dynamics_run`: the coupled slider dynamics of a ``dynamics`` workflow (spec §8.4);
  :func:`coupled_slider`: the coupled slider of a case on a solved static attitude (spec §9.1).
"""
from __future__ import annotations

import dataclasses
import logging
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from .config.physics import air_properties, disk_temperature
from .errors import ConfigError, InputFileError, Problem

log = logging.getLogger(__name__)

__all__ = ["air_properties", "disk_temperature", "operating_conditions", "static_problem", "air_bearing", "cml_case",
           "cml_static_problem", "body_model", "fe_body", "coupled_loop", "load_protrusion_npz", "dynamics_run",
           "coupled_slider"]


# --- static air bearing ------------------------------------------------------------------------
def operating_conditions(case: Any):
    """Disk motion and ambient air of a case (:class:`tfc.airbearing.OperatingConditions`):
    ``case.disk``, ``case.air`` through :func:`air_properties`, the accommodation of ``case.heat``."""
    from .airbearing.conditions import OperatingConditions

    d = case.disk
    air = air_properties(case)
    alpha = getattr(getattr(case, "heat", None), "momentum_accommodation", None)
    return OperatingConditions(omega=float(d.omega), radius=float(d.radius), skew=float(getattr(d, "skew", 0.0)),
                               p0=float(air.p0), mean_free_path=float(air.mean_free_path),
                               viscosity=float(air.viscosity), accommodation=1.0 if alpha is None else float(alpha))


def static_problem(case: Any):
    """The static air-bearing problem of a validated case (:class:`tfc.airbearing.setup.StaticProblem`:
    slider, conditions, suspension, grid, slip model, start attitude, tolerances and the interface
    whose contact and adhesion enter the balance, spec §6.6)."""
    from .airbearing.conditions import Attitude, SuspensionLoad
    from .airbearing.setup import GRID_KINDS, StaticProblem

    s = case.solver
    kind = s.grid
    return StaticProblem(
        slider=case.slider, conditions=operating_conditions(case),
        suspension=SuspensionLoad.from_obj(case.suspension), nx=int(s.grid_nx), ny=int(s.grid_ny),
        slip_model=str(s.slip_model), grid_kind=kind if kind in GRID_KINDS else "graded",
        initial=Attitude(float(s.initial_fh), float(s.initial_pitch), float(s.initial_roll)),
        tolerance=float(s.tolerance), max_iterations=int(s.max_iterations),
        interface=getattr(case, "interface", None))


def _problem(case_or_problem: Any):
    from .airbearing.setup import StaticProblem

    return case_or_problem if isinstance(case_or_problem, StaticProblem) else static_problem(case_or_problem)


def air_bearing(case_or_problem: Any, grid=None):
    """The static air-bearing solver of a case (or of its :func:`static_problem`) on ``grid`` (default:
    the problem's ``[solver]`` grid): contact-aware with the case's ``[interface]`` when it has contact
    or adhesion, else the plain air bearing (:func:`tfc.airbearing.setup.make_air_bearing`, spec §6.6);
    the problem's slip model, face model and shear moment."""
    from .airbearing.setup import make_air_bearing, make_grid

    pb = _problem(case_or_problem)
    return make_air_bearing(pb, grid if grid is not None else make_grid(pb.slider, pb.nx, pb.ny, pb.grid_kind))


def cml_case(rail: str | Path, run: str | Path, tfcrun: str | Path | None = None):
    """The validated case of CML files (:func:`tfc.geometry.cml.cml_to_case_dict`, then the schema)."""
    from .config.loader import validate_case
    from .geometry.cml import cml_to_case_dict

    return validate_case(cml_to_case_dict(rail, run, tfcrun), label=str(run), base_dir=Path(run).resolve().parent)


def cml_static_problem(rail: str | Path, run: str | Path, case: Any = None):
    """The static problem of CML files, honouring run.dat semantics (standard air, altitude, humidity,
    imodel, grid, load conventions, accommodation, use_imf) through the same case schema as a TOML
    case (``case``: the one :func:`cml_case` made of these files, if at hand)."""
    return static_problem(case if case is not None else cml_case(rail, run))


# --- FE body and the coupled loop --------------------------------------------------------------
def body_model(case: Any, overrides: Mapping[str, Any] | None = None):
    """The FE body model of a case (``[body] model``; ``auto``: the built-in slider's body model if
    there is one, else the parametric body on the slider outline) with ``[body] overrides`` and
    then ``overrides``; no mesh yet (spec §7.9, §13)."""
    from fem_models import get_body_model

    s = case.slider
    tr = s.transducer
    over = dict(case.body.overrides or {})
    over.update(overrides or {})
    return get_body_model(case.body.model, (tr.x, tr.y), over, outline=(s.length, s.width, s.thickness),
                          slider_name=s.name)


def fe_body(case: Any, constraint: str | None = None):
    """The FE body of a case as the coupled loop solves it: :func:`body_model`, the ambient
    temperature as the non-ABS sink, the stress-free reference temperature, the ``[coupling]``
    constraint and mapping window and the heater's electric stage (spec §7.9, §13)."""
    from fem_models import SliderBody
    from fem_models.heater import HeaterSpec

    c = case.coupling
    return SliderBody(body_model(case), ambient_temperature=case.air.temperature,
                      reference_temperature=case.body.reference_temperature,
                      constraint=constraint or c.constraint,
                      window=(c.window_x[0], c.window_x[1], c.window_y[0], c.window_y[1]),
                      heater=HeaterSpec.from_section(case.body))


def coupled_loop(case: Any, grid: tuple[int, int] | None = None, body=None):
    """The coupled TFC loop of a case (:class:`tfc.coupling.loop.CoupledTFC`, spec §8.1).

    Parameters
    ----------
    case : tfc.config.Case
    grid : (nx, ny), optional
        Air-bearing grid size (default: ``[solver] grid_nx/grid_ny``).
    body : fem_models.SliderBody, optional
        A prepared FE body (default: :func:`fe_body`).
    """
    from .coupling.loop import CoupledTFC

    pb = static_problem(case)
    if grid is not None:
        pb = dataclasses.replace(pb, nx=int(grid[0]), ny=int(grid[1]))
    return CoupledTFC(case, pb, air=air_properties(case), disk_temperature=disk_temperature(case),
                      body=body if body is not None else (lambda: fe_body(case)))


# --- dynamics ----------------------------------------------------------------------------------
def load_protrusion_npz(path: str | Path, grid) -> tuple[np.ndarray, dict]:
    """The ``tfc export-protrusion`` NPZ interpolated onto ``grid`` (m, toward the disk)."""
    path = Path(path)
    try:
        data = np.load(path)
    except (OSError, ValueError) as exc:
        raise InputFileError(str(path), None, f"cannot read the protrusion NPZ: {exc}") from None
    need = ("grid_x_m", "grid_y_m", "protrusion_m")
    missing = [k for k in need if k not in data.files]
    if missing:
        raise InputFileError(str(path), None, f"missing arrays {missing}; expected {list(need)} "
                                              f"(written by tfc export-protrusion)")
    gx, gy, prot = (np.asarray(data[k], float) for k in need)
    if prot.shape != (gx.size, gy.size) or not np.all(np.isfinite(prot)):
        raise InputFileError(str(path), None, f"protrusion_m must be finite with shape (len(grid_x_m), "
                                              f"len(grid_y_m)) = {(gx.size, gy.size)}, got {prot.shape}")
    from .geometry.grid import ABSGrid

    src = ABSGrid(gx, gy)
    X, Y = grid.mesh()
    inside = (X >= gx[0]) & (X <= gx[-1]) & (Y >= gy[0]) & (Y <= gy[-1])
    out = np.where(inside, src.interpolate(prot, X, Y), 0.0)
    if "slider_length_m" in data.files and abs(float(data["slider_length_m"]) - grid.length) > 1e-9:
        log.warning("protrusion NPZ slider length %.4g mm differs from the case's %.4g mm",
                    float(data["slider_length_m"]) * 1e3, grid.length * 1e3)
    info = {"npz_file": str(path), "peak_protrusion_nm": float(out.max()) * 1e9}
    if "power_W" in data.files:
        info["power_mW"] = float(data["power_W"]) * 1e3
    return out, info


def _protrusion_series(spec: Mapping[str, Any], grid, duration: float):
    """The ``[dynamics.protrusion] source = "series"`` input: the heater-response series on the
    dynamics grid, shifted by ``time_offset_us``, and its summary (the protrusion peak at the run's
    start and end)."""
    from .dynamics.protrusion_series import ProtrusionSeries

    series = ProtrusionSeries.from_npz(spec["npz_file"], grid, spec["time_offset"])
    info = {"npz_file": spec["npz_file"], "time_offset_us": spec["time_offset"] * 1e6,
            "series_times": int(series.time.size),
            "series_span_us": [float(series.time[0]) * 1e6, float(series.time[-1]) * 1e6],
            "peak_protrusion_start_nm": float(series.at(0.0).max()) * 1e9,
            "peak_protrusion_end_nm": float(series.at(duration).max()) * 1e9}
    if series.time[-1] > duration:
        log.warning("the run ends at %.4g us, before the protrusion series (to %.4g us of the run): the "
                    "protrusion peak reaches %.3g nm of the series' final %.3g nm", duration * 1e6,
                    series.time[-1] * 1e6, info["peak_protrusion_end_nm"], float(series.fields[-1].max()) * 1e9)
    return series, info


def _static_solver(pb, grid, slip):
    """Static solver of the reference attitude: contact-aware with the case's interface when it has
    contact or adhesion (the same one the coupled TFC loop uses), else the plain air bearing."""
    from .airbearing.setup import make_air_bearing

    # the problem's solver options (face model, sub-cells, shear moment, linear solver) as every
    # other static solve of the case; only the slip model may be the [dynamics] table's
    return make_air_bearing(dataclasses.replace(pb, slip_model=slip), grid)


def dynamics_run(doc: Mapping[str, Any], base_dir: str | Path = "."):
    """Case, set-up, coupled slider and reference static solution of a ``dynamics`` workflow document.

    The protrusion of ``[dynamics.protrusion]`` (none, an NPZ of ``tfc export-protrusion``, or a
    heater power through the coupled loop, :func:`coupled_loop`) is frozen on the ABS (spec §8.3);
    a ``series`` (the ``protrusion_series.npz`` of a heater-response run) varies in time
    (:class:`tfc.dynamics.protrusion_series.ProtrusionSeries`), its field at t = 0 that of the reference;
    the static flying attitude with it on a flat disk is the initial state of the coupled 3-DOF
    (or 6-DOF) slider :class:`tfc.dynamics.coupled.CoupledSlider` (spec §8.4).
    Returns ``(case, setup, slider, static_result, extras)``; used by the workflow and the benchmark.
    """
    from .airbearing.conditions import Attitude
    from .airbearing.setup import make_grid
    from .config import load_case
    from .config.dynamics import build_interface, parse_dynamics_table
    from .config.two_dof import build_track
    from .dynamics.coupled import CoupledSlider, dynamic_suspension
    from .dynamics.newmark import NewmarkParameters
    from .dynamics.slider_eom import RigidSlider

    base_dir = Path(base_dir)
    src = doc.get("case")
    if not isinstance(src, str) or not src:
        raise ConfigError([Problem("case", "a case (builtin:NAME or a path) is required", src)])
    if not src.startswith("builtin:") and not Path(src).is_absolute():
        src = str(base_dir / src)
    case = load_case(src, overrides=doc.get("overrides") or None)
    cond = operating_conditions(case)
    setup = parse_dynamics_table(doc.get("dynamics", {}), base_dir, disk_speed=cond.speed)
    pb = static_problem(case)
    slip = setup.slip_model or pb.slip_model
    extras: dict[str, Any] = {}
    # one grid per case (issue 17.4): the [dynamics] table sizes its own (fixed, graded or uniform)
    # grid, the transient Reynolds and contact grid; when it differs from the case's, say so and record both
    case_grid = {"grid": f"{pb.nx}x{pb.ny}", "grid_kind": pb.grid_kind}
    # with a heater power the coupled loop makes the grid (CoupledTFC: the case's kind at the dynamics size)
    dyn_grid = {"grid": f"{setup.grid_nx}x{setup.grid_ny}",
                "grid_kind": pb.grid_kind if setup.protrusion["source"] == "power" else setup.grid_kind}
    extras["grids"] = {"dynamics": dyn_grid, "case": case_grid}
    if dyn_grid != case_grid:
        log.warning("dynamics flies on a %s %s grid ([dynamics] grid_nx/grid_ny/grid_kind), not on the case's "
                    "%s %s grid ([solver]); the static reference below is solved on the dynamics grid",
                    dyn_grid["grid"], dyn_grid["grid_kind"], case_grid["grid"], case_grid["grid_kind"])
    prot = None
    if setup.protrusion["source"] == "power":
        tfc = coupled_loop(case, grid=(setup.grid_nx, setup.grid_ny))
        point = tfc.equilibrium(setup.protrusion["power"])
        ab, res, prot = tfc.airbearing, point.static, point.protrusion
        extras["thermal"] = point.summary()
        if ab.slip_model_name != slip:
            ab = _static_solver(pb, ab.grid, slip)
            res = ab.solve_attitude(pb.suspension, Attitude(res.fh, res.pitch, res.roll), prot, res.pressure,
                                    tol=pb.tolerance, max_iterations=pb.max_iterations)
    else:
        grid = make_grid(pb.slider, setup.grid_nx, setup.grid_ny, setup.grid_kind)
        ab = _static_solver(pb, grid, slip)
        if setup.protrusion["source"] == "npz":
            prot, extras["protrusion"] = load_protrusion_npz(setup.protrusion["npz_file"], grid)
        elif setup.protrusion["source"] == "series":
            series, extras["protrusion"] = _protrusion_series(setup.protrusion, grid, setup.duration)
            prot = series.at(0.0)   # the static reference flies on the series' field at t = 0
        res0 = ab.solve_attitude(pb.suspension, pb.initial, None, tol=pb.tolerance,
                                 max_iterations=pb.max_iterations)
        res = res0
        if prot is not None:
            res = ab.solve_attitude(pb.suspension, Attitude(res0.fh, res0.pitch, res0.roll), prot,
                                    res0.pressure, tol=pb.tolerance, max_iterations=pb.max_iterations)
    s = case.slider
    body = RigidSlider.from_box(s.length, s.width, s.thickness, setup.body.get("density"))
    over = {k: v for k, v in setup.body.items() if k != "density"}
    if over:
        from dataclasses import replace

        body = replace(body, **over)
    springs = dict(setup.springs)
    if setup.dof == 3:
        springs = {k: v for k, v in springs.items() if k in ("k_z", "c_z", "k_pitch", "c_pitch", "k_roll", "c_roll")}
    susp = dynamic_suspension(pb.suspension, **springs)
    track, raw = build_track(setup.disk) if setup.disk["kind"] != "flat" else (None, None)
    atol = [setup.tol_z, setup.tol_angle, setup.tol_angle, setup.tol_z, setup.tol_z, setup.tol_angle][: setup.dof]
    nm = NewmarkParameters(beta=setup.beta, gamma=setup.gamma, solver="quasi-newton", rtol=1e-12, atol=atol,
                           max_iter=setup.max_iterations, max_halvings=setup.max_halvings,
                           stop=setup.coupling_stop)
    model = build_interface(setup.interface, pb.interface)
    if setup.protrusion["source"] == "series":
        prot = series
    slider = CoupledSlider(ab, body, susp, pb.suspension, model, ndof=setup.dof, protrusion=prot, track=track,
                           track_mode=setup.disk.get("mode", "moving"), xi0=setup.disk.get("xi0", 0.0) or 0.0,
                           reynolds={"scheme": setup.reynolds_scheme, "tol": setup.reynolds_tol,
                                     "h_floor": setup.air_floor}, newmark=nm, tangent=setup.tangent)
    slider.reference_from_static(res)
    extras["track"], extras["track_raw"] = track, raw
    return case, setup, slider, res, extras


def coupled_slider(case_or_problem: Any, ab, static, interface=None, *, springs: Mapping[str, float] | None = None,
                   **options: Any):
    """The coupled 3-DOF slider (:class:`tfc.dynamics.coupled.CoupledSlider`, spec §9.1) of a case on
    the air bearing ``ab`` and its solved static attitude ``static`` (the reference state): the box
    body of the case's slider, the case's suspension load with the dynamic springs ``springs``
    (default: spec Table 5.1) and the per-cell ``interface`` model (an
    :class:`~tfc.dynamics.interface_forces.InterfaceModel`, or None). ``options`` go to
    ``CoupledSlider`` (``protrusion``, ``track``, ``reynolds``, ``newmark``, ...)."""
    from .dynamics.coupled import CoupledSlider, dynamic_suspension
    from .dynamics.slider_eom import RigidSlider, Suspension

    pb = _problem(case_or_problem)
    if springs is None:
        t = Suspension.table_5_1()
        springs = {"k_z": t.k_z, "c_z": t.c_z, "k_pitch": t.k_pitch, "c_pitch": t.c_pitch, "k_roll": t.k_roll,
                   "c_roll": t.c_roll}
    s = pb.slider
    slider = CoupledSlider(ab, RigidSlider.from_box(s.length, s.width, s.thickness),
                           dynamic_suspension(pb.suspension, **springs), pb.suspension, interface, **options)
    slider.reference_from_static(static)
    return slider
