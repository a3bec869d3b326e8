"""The ``[dynamics]`` workflow table (display units) → SI settings of a coupled run (spec §8.4, §9, §12.4).

Keys (every one carries its unit; defaults in brackets)::

    [dynamics]
    grid_nx, grid_ny            [65, 65]   air-bearing / contact grid (graded, like the static solver)
    grid_kind                   ["graded"] | "uniform"
    dof                         [3] | 6
    duration_us                 [100.0]    run length (the spec's 1 ms: duration_us = 1000)
    step_ns                     [100.0]    Newmark / Reynolds step (spec §9.1: at most 1000 ns)
    output_every                [1]        record every n-th step
    stats_start_us              [duration/4] statistics/spectra window start
    spectrum_nperseg            [0]        Welch segment (0 = automatic)
    slip_model                  [the case's solver.slip_model]
    reynolds_scheme             ["bdf2"] | "bdf1"
    reynolds_tolerance          [1e-9]
    air_floor_nm                [0.1]      air spacing floor in contact
    tangent                     ["film"] | "static"
    newmark_beta, newmark_gamma [0.25, 0.5]
    max_iterations              [12]       coupling iterations per step before subdivision
    max_halvings                [6]
    tolerance_nm, tolerance_urad [1e-5, 1e-5]   per-step correction tolerance (z; angles)
    coupling_stop               ["correction"] | "contraction"   when a step's coupling iteration ends
    initial_dz_nm, initial_dpitch_urad, initial_droll_urad [0, 0, 0]  offset from the static attitude
    initial_vz_mm_s             [0]

    [dynamics.suspension]       k_z_N_m, c_z_Ns_m, k_pitch_Nm_rad, c_pitch_Nms_rad, k_roll_Nm_rad,
                                c_roll_Nms_rad, k_x_N_m, c_x_Ns_m, k_y_N_m, c_y_Ns_m, k_yaw_Nm_rad,
                                c_yaw_Nms_rad   [Table 5.1, spec §12.5]
    [dynamics.body]             density_kg_m3 [4240, AlTiC], mass_mg, I_pitch_kg_m2, I_roll_kg_m2,
                                I_yaw_kg_m2 (overrides of the box values)
    [dynamics.interface]        source ["case"]: the case's [interface] (the same interface acts on the
                                static reference and in the dynamics), any [interface] key given here
                                overriding it for the dynamics | "table": this table alone, with the
                                case's key names (contact_model ["gw"], adhesion_model ["intermolecular"]
                                | "none", surface_energy_J_m2 [0.008], contact_distance_nm [0.4],
                                friction_coefficient [0.3], hardness_GPa [2.5], slider_E_GPa [450],
                                slider_poisson [0.21], disk_E_GPa [100], disk_poisson [0.20]) and
                                slider_roughness [[0.643, 7.147, 8.849]], disk_roughness
                                [[0.123, 14.204, 18.163]] as [sigma_nm, R_um, eta_per_um2] (Table 2.1:
                                slider, disk 3); both: enabled [true], elastic [true], air_shear [true]
    [dynamics.protrusion]       source ["none"] | "npz" | "power" | "series"; npz_file; power_mW;
                                time_offset_us [0] (series: the run time of the series' t = 0)
    [dynamics.disk]             as [two_dof.disk] (docs/dynamics.md §4.6); speed_m_s defaults to
                                the case's disk speed at the slider centre; track_mode adds "flat".

Every key is declared once (:data:`DYNAMICS`, :data:`SUSPENSION`, :data:`BODY`, :data:`DYNAMICS_INTERFACE`,
:data:`PROTRUSION`; docs/configuration.md is generated from them) and checked by the case loader's
rules (unknown keys with did-you-mean, types, bounds, choices); the old interface key names
(``E_slider_GPa``, ``nu_slider``, ``dgamma_J_m2``, ``eps_nm``, ``asperity_model``, ...) are answered
with their new names. All problems are collected into one :class:`ConfigError`.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Mapping, Optional

from .loader import check_given, validate_given, validate_table
from .schema import INTERFACE, Field as F, Section
from ..errors import ConfigError, Problem
from ..dynamics.slider_eom import ALTIC_DENSITY

_PER_STEP = "per-step coupling correction tolerance"

DYNAMICS = Section("dynamics", "Coupled partial-contact slider dynamics (`workflow = \"dynamics\"`; spec §8.4, §9, "
                   "§12.4; docs/dynamics_coupled.md). Sub-tables: `[dynamics.suspension]`, `[dynamics.body]`, "
                   "`[dynamics.interface]`, `[dynamics.protrusion]`, `[dynamics.disk]`.", (
    F("grid_nx", "int", 65, "Air-bearing / contact grid nodes along the length (graded like the static solver).",
      min=9, max=1025),
    F("grid_ny", "int", 65, "... along the width.", min=9, max=1025),
    F("grid_kind", "choice", "graded", "Grid type.", choices=("graded", "uniform")),
    F("dof", "int", 3, "Degrees of freedom: 3 (z, pitch, roll) or 6 (x, y, yaw too).", min=3, max=6),
    F("duration_us", "float", 100.0, "Run length (the spec's 1 ms: 1000).", min=0.0, min_exclusive=True),
    F("step_ns", "float", 100.0, "Newmark / Reynolds time step; divides duration_us (spec §9.1: at most 1000 ns).",
      min=0.0, min_exclusive=True, max=1000.0),
    F("output_every", "int", 1, "Record every n-th step.", min=1),
    F("stats_start_us", "float", None, "Start of the statistics and spectra window (default: duration_us / 4); "
      "< duration_us.", min=0.0, nullable=True),
    F("spectrum_nperseg", "int", 0, "Welch segment length (0: automatic).", min=0),
    F("slip_model", "choice", None, "Rarefaction model (default: the case's solver.slip_model).",
      choices="tfc.airbearing.flow_factors:SLIP_MODELS", nullable=True),
    F("reynolds_scheme", "choice", "bdf2", "Time discretization of the transient Reynolds equation.",
      choices=("bdf2", "bdf1")),
    F("reynolds_tolerance", "float", 1e-9, "Newton tolerance of the transient Reynolds solve.", min=0.0,
      min_exclusive=True, si_name="reynolds_tol"),
    F("air_floor_nm", "float", 0.1, "Air spacing floor in contact.", min=0.0, min_exclusive=True),
    F("tangent", "choice", "film", "Tangent of the coupling iteration: the film stiffness or the static one.",
      choices=("film", "static")),
    F("newmark_beta", "float", 0.25, "Newmark β.", si_name="beta"),
    F("newmark_gamma", "float", 0.5, "Newmark γ.", si_name="gamma"),
    F("max_iterations", "int", 12, "Coupling iterations per step before the step is halved.", min=1),
    F("max_halvings", "int", 6, "Step halvings before the run stops with the history.", min=0),
    F("tolerance_nm", "float", 1e-5, f"{_PER_STEP} of z.", min=0.0, min_exclusive=True, si_name="tol_z"),
    F("tolerance_urad", "float", 1e-5, f"{_PER_STEP} of the angles.", min=0.0, min_exclusive=True,
      si_name="tol_angle"),
    F("coupling_stop", "choice", "correction",
      "When a step's coupling iteration ends: its last correction within the tolerance, or the error that "
      "correction leaves, estimated from the observed contraction (one coupling iteration less in about "
      "half the steps in partial contact; tfc.dynamics.newmark).", choices=("correction", "contraction")),
    F("initial_dz_nm", "float", 0.0, "Initial offset from the static attitude: z.", si_name="dz"),
    F("initial_dpitch_urad", "float", 0.0, "... pitch.", si_name="dpitch"),
    F("initial_droll_urad", "float", 0.0, "... roll.", si_name="droll"),
    F("initial_vz_mm_s", "float", 0.0, "Initial vertical velocity.", si_name="vz"),
    F("suspension", "table", None, "`[dynamics.suspension]`.", nullable=True),
    F("body", "table", None, "`[dynamics.body]`.", nullable=True),
    F("interface", "table", None, "`[dynamics.interface]`.", nullable=True),
    F("protrusion", "table", None, "`[dynamics.protrusion]`.", nullable=True),
    F("disk", "table", None, "`[dynamics.disk]`.", nullable=True),
))

_T51 = "default: spec §12.5 Table 5.1"
SUSPENSION = Section("dynamics.suspension", f"Suspension springs and dampers of the dynamics ({_T51}).", tuple(
    F(key, "float", None, f"{what} ({_T51}).", min=0.0, nullable=True) for key, what in (
        ("k_z_N_m", "Vertical stiffness"), ("c_z_Ns_m", "Vertical damping"),
        ("k_pitch_Nm_rad", "Pitch stiffness"), ("c_pitch_Nms_rad", "Pitch damping"),
        ("k_roll_Nm_rad", "Roll stiffness"), ("c_roll_Nms_rad", "Roll damping"),
        ("k_x_N_m", "x stiffness (6 DOF)"), ("c_x_Ns_m", "x damping"), ("k_y_N_m", "y stiffness"),
        ("c_y_Ns_m", "y damping"), ("k_yaw_Nm_rad", "Yaw stiffness"), ("c_yaw_Nms_rad", "Yaw damping"))))

BODY = Section("dynamics.body", "Rigid-body mass and inertias (default: the slider box of AlTiC).", (
    F("density_kg_m3", "float", ALTIC_DENSITY, "Density of the box.", min=0.0, min_exclusive=True),
    F("mass_mg", "float", None, "Mass instead of the box's.", min=0.0, min_exclusive=True, nullable=True),
    F("I_pitch_kg_m2", "float", None, "Pitch inertia instead of the box's.", min=0.0, min_exclusive=True,
      nullable=True),
    F("I_roll_kg_m2", "float", None, "Roll inertia instead of the box's.", min=0.0, min_exclusive=True,
      nullable=True),
    F("I_yaw_kg_m2", "float", None, "Yaw inertia instead of the box's.", min=0.0, min_exclusive=True,
      nullable=True),
))

#: [dynamics.interface] keys of its own table (``source = "table"``): the case's [interface] keys
#: (their bounds and docs) with the dynamic runs' defaults (spec §12.1, §12.4), plus two roughness triplets
_TABLE_DEFAULTS = {"contact_model": "gw", "adhesion_model": "intermolecular", "surface_energy_J_m2": 0.008,
                   "contact_distance_nm": 0.4, "friction_coefficient": 0.3, "hardness_GPa": 2.5,
                   "slider_E_GPa": 450.0, "slider_poisson": 0.21, "disk_E_GPa": 100.0, "disk_poisson": 0.20}
SLIDER_ROUGHNESS = [0.643, 7.147, 8.849]   # spec §12.1 Table 2.1: slider
DISK_ROUGHNESS = [0.123, 14.204, 18.163]   # ... disk 3
#: the keys the dynamics interface table had before it took the case's [interface] names
RENAMED = {"E_slider_GPa": "slider_E_GPa", "nu_slider": "slider_poisson", "E_disk_GPa": "disk_E_GPa",
           "nu_disk": "disk_poisson", "dgamma_J_m2": "surface_energy_J_m2", "eps_nm": "contact_distance_nm",
           "asperity_model": "contact_model"}
_SWITCHES = (
    F("source", "choice", "case", "`case`: the case's `[interface]` (the same interface acts on the static "
      "reference and in the dynamics), any of its keys given here overriding it; `table`: this table alone "
      "(defaults: Table 2.1 slider on disk 3, GW + flat intermolecular adhesion, spec §12.4).",
      choices=("case", "table")),
    F("enabled", "bool", True, "Contact and adhesion forces on (false: air bearing only)."),
    F("elastic", "bool", True, "Influence-coefficient elastic contact where the gap <= 0 (spec §4)."),
    F("air_shear", "bool", True, "Air shear on the slider."),
)
DYNAMICS_INTERFACE = Section("dynamics.interface", "Slider–disk interface of the dynamics. With `source = "
                             "\"case\"` (default) the keys of the case's [interface] override it for the "
                             "dynamics; with `source = \"table\"` the keys below (the same names) define it.", (
    *_SWITCHES,
    *(replace(INTERFACE.field(k), default=d, nullable=False) for k, d in _TABLE_DEFAULTS.items()
      if k != "adhesion_model"),
    F("adhesion_model", "choice", "intermolecular", "The dynamic runs use the flat intermolecular law (spec §5.3) "
      "or none.", choices=("intermolecular", "none")),
    F("slider_roughness", "floats", SLIDER_ROUGHNESS, "table only: slider roughness [sigma_nm, R_um, "
      "eta_per_um2] (Table 2.1 slider).", min=0.0, min_exclusive=True),
    F("disk_roughness", "floats", DISK_ROUGHNESS, "table only: disk roughness [sigma_nm, R_um, eta_per_um2] "
      "(Table 2.1 disk 3).", min=0.0, min_exclusive=True),
))
#: the keys ``source = "case"`` takes: the switches and the case's [interface] keys
CASE_OVERRIDES = Section("dynamics.interface", "", (*_SWITCHES, *INTERFACE.fields))

PROTRUSION = Section("dynamics.protrusion", "Thermal protrusion the slider flies with in the dynamics.", (
    F("source", "choice", "none", "`none`, `npz`: a protrusion NPZ (tfc export-protrusion), `power`: the coupled "
      "TFC loop at power_mW, `series`: a protrusion time series (the `protrusion_series.npz` of tfc "
      "heater-response), interpolated in time: a heater step while flying.",
      choices=("none", "npz", "power", "series")),
    F("npz_file", "str", None, "npz and series only: the NPZ, relative to the workflow file.", nullable=True),
    F("power_mW", "float", None, "power only: heater power.", min=0.0, nullable=True),
    F("time_offset_us", "float", 0.0, "series only: the dynamics time of the series' t = 0 (the heater power "
      "change of a heater-response run); its first field holds before, its last after its span. The series "
      "must overlap the run [0, duration_us].", si_name="time_offset"),
))

TRACK_MODES = ("moving", "frozen", "flat")


@dataclass
class DynamicsSetup:
    """Validated ``[dynamics]`` settings, SI (see the module docstring)."""

    grid_nx: int
    grid_ny: int
    grid_kind: str
    dof: int
    duration: float
    step: float
    output_every: int
    stats_start: float
    spectrum_nperseg: int
    slip_model: Optional[str]
    reynolds_scheme: str
    reynolds_tol: float
    air_floor: float
    tangent: str
    beta: float
    gamma: float
    max_iterations: int
    max_halvings: int
    tol_z: float
    tol_angle: float
    perturbation: tuple
    vz: float
    springs: dict
    body: dict
    interface: Optional[dict]
    protrusion: dict
    disk: dict
    resolved: dict = field(default_factory=dict)
    coupling_stop: str = "correction"


def parse_dynamics_table(table: Mapping[str, Any], base_dir: str | Path = ".", *,
                         disk_speed: float = 10.0) -> DynamicsSetup:
    """Validate the ``[dynamics]`` table (:data:`DYNAMICS` and its sub-tables) and convert it to SI.

    The declarations check keys, types, bounds and choices; this function adds the rules between
    keys (3 or 6 DOF, whole steps, the statistics window inside the run).
    """
    problems: list[Problem] = []
    if not isinstance(table, Mapping):
        raise ConfigError([Problem("dynamics", "must be a table", table)])
    res, v = validate_table(DYNAMICS, table, problems)
    if v.dof is not None and v.dof not in (3, 6):
        problems.append(Problem("dynamics.dof", "must be 3 or 6", v.dof))
    dur, step = v.duration, v.step
    if dur and step:
        n = dur / step
        if abs(n - round(n)) > 1e-6 * n:
            problems.append(Problem("dynamics.step_ns", f"must divide duration_us ({dur * 1e6:g} us) into "
                                    f"whole steps", table.get("step_ns")))
    st = res["stats_start_us"]
    if st is None and dur:
        st = res["stats_start_us"] = dur * 0.25e6
    stats_start = (st or 0.0) * 1e-6
    if dur and not (0 <= stats_start < dur):
        problems.append(Problem("dynamics.stats_start_us", "must be in [0, duration_us)", st))
    springs, sres = _parse_suspension(table.get("suspension", {}), problems)
    body, bres = _parse_body(table.get("body", {}), problems)
    iface, ires = _parse_interface(table.get("interface", {}), problems)
    prot, pres = _parse_protrusion(table.get("protrusion", {}), Path(base_dir), dur, problems)
    disk, dres = _parse_disk(table.get("disk", {}), Path(base_dir), disk_speed, problems)
    if problems:
        raise ConfigError(problems)
    res.update({"suspension": sres, "body": bres, "interface": ires, "protrusion": pres, "disk": dres})
    return DynamicsSetup(v.grid_nx, v.grid_ny, v.grid_kind, v.dof, dur, step, v.output_every, stats_start,
                         v.spectrum_nperseg, v.slip_model, v.reynolds_scheme, v.reynolds_tol, v.air_floor,
                         v.tangent, v.beta, v.gamma, v.max_iterations, v.max_halvings, v.tol_z, v.tol_angle,
                         (v.dz, v.dpitch, v.droll), v.vz, springs, body, iface, prot, disk, res,
                         coupling_stop=v.coupling_stop)


def _parse_suspension(t: Any, problems: list[Problem]) -> tuple[dict, dict]:
    from ..dynamics.slider_eom import Suspension

    base = Suspension.table_5_1()
    names = [f.name for f in SUSPENSION.fields]
    out = {a: getattr(base, a) for a in names}
    _, given = validate_given(SUSPENSION, t, problems)
    out.update(given)
    return out, {f.key: out[f.name] for f in SUSPENSION.fields}


def _parse_body(t: Any, problems: list[Problem]) -> tuple[dict, dict]:
    disp, given = validate_given(BODY, t, problems)
    return {"density": ALTIC_DENSITY, **given}, {"density_kg_m3": ALTIC_DENSITY, **disp}


def _parse_interface(t: Any, problems: list[Problem]) -> tuple[Optional[dict], dict]:
    if not isinstance(t, Mapping):
        problems.append(Problem("dynamics.interface", "must be a table", t))
        return None, {}
    source = t.get("source", "case")
    sec = CASE_OVERRIDES if source == "case" else DYNAMICS_INTERFACE
    n0 = len(problems)
    check_given(sec, t, problems, renamed=RENAMED)
    if source == "case":   # the case's [interface] (built with the case), these keys override it
        switches = {f.key: t.get(f.key, f.default) for f in _SWITCHES}
        overrides = {k: x for k, x in t.items() if k not in switches}
        out = {**switches, "overrides": overrides}
        return (out if out["enabled"] and len(problems) == n0 else None), dict(t, **switches)
    res, v = validate_table(DYNAMICS_INTERFACE, t if len(problems) == n0 else {}, problems)
    out: dict[str, Any] = {"source": "table", "enabled": v.enabled, "elastic": v.elastic, "air_shear": v.air_shear,
                           "dgamma": v.surface_energy, "eps": v.contact_distance, "mu_f": v.friction_coefficient,
                           "hardness": v.hardness, "E_slider": v.slider_E, "nu_slider": v.slider_poisson,
                           "E_disk": v.disk_E, "nu_disk": v.disk_poisson, "asperity_model": v.contact_model,
                           "adhesion_model": v.adhesion_model}
    rough = []
    for key in ("slider_roughness", "disk_roughness"):
        r = res[key]
        if not (isinstance(r, list) and len(r) == 3):
            problems.append(Problem(f"dynamics.interface.{key}", "must be [sigma_nm, R_um, eta_per_um2], all > 0", r))
            rough.append(None)
        else:
            rough.append((float(r[0]) * 1e-9, float(r[1]) * 1e-6, float(r[2]) * 1e12))
    out["surfaces"] = tuple(rough)
    return (out if out["enabled"] else None), res


def build_interface(spec: Optional[dict], case_interface: Any = None):
    """The :class:`~tfc.dynamics.interface_forces.InterfaceModel` of a parsed interface table (or None).

    ``source = "case"``: built from ``case_interface`` (an
    :class:`~tfc.contact.interface_parameters.InterfaceParameters`, the case's ``[interface]``), with the keys
    the table gives overriding the case's (:func:`interface_with_overrides`): its equivalent surface,
    composite modulus, hardness, contact model, flat intermolecular law and friction.
    """
    if spec is None:
        return None
    if spec.get("source") == "case":
        return _interface_from_case(spec, case_interface)
    from ..adhesion.intermolecular import IntermolecularAdhesion
    from ..adhesion.net import NoAdhesion
    from ..contact.roughness import equivalent_surface, hertz_modulus, moments_from_summary
    from ..dynamics.interface_forces import InterfaceModel

    E = hertz_modulus(spec["E_slider"], spec["nu_slider"], spec["E_disk"], spec["nu_disk"])
    surface = None
    if spec["asperity_model"] != "none":
        mom = [moments_from_summary(*s, path="dynamics.interface") for s in spec["surfaces"]]
        softer_nu = spec["nu_disk"] if spec["E_disk"] <= spec["E_slider"] else spec["nu_slider"]
        surface = equivalent_surface(mom, E, spec["hardness"], softer_nu, path="dynamics.interface")
    adh = (IntermolecularAdhesion(dgamma=spec["dgamma"], eps=spec["eps"], path="dynamics.interface")
           if spec["adhesion_model"] == "intermolecular" and spec["dgamma"] > 0 else NoAdhesion())
    return InterfaceModel(E_star=E, hardness=spec["hardness"], surface=surface,
                          asperity_model=spec["asperity_model"], adhesion=adh, mu_f=spec["mu_f"],
                          elastic=spec["elastic"], air_shear=spec["air_shear"])


def _interface_from_case(spec: dict, ip: Any):
    from ..dynamics.interface_forces import InterfaceModel

    if ip is None:
        raise ConfigError([Problem("dynamics.interface.source", "'case' needs a case with an [interface] "
                                   "table", "case")])
    if spec.get("overrides"):
        ip = interface_with_overrides(ip, spec["overrides"])
    problems = []
    if ip.adhesion_model not in ("none", "intermolecular"):
        problems.append(Problem("interface.adhesion_model", "the dynamic runs use the flat intermolecular "
                                "model (spec §5.3) or none; with dynamics.interface.source = 'case' choose "
                                "one of those for the case", ip.adhesion_model))
    if problems:
        raise ConfigError(problems)
    s = ip.surface
    adh = ip.make_adhesion() if ip.adhesion_model == "intermolecular" else None
    from ..adhesion.net import NoAdhesion
    return InterfaceModel(E_star=s.E, hardness=s.H, surface=s if ip.contact_model != "none" else None,
                          asperity_model=ip.contact_model, adhesion=adh if adh is not None else NoAdhesion(),
                          mu_f=ip.friction_coefficient, elastic=spec["elastic"], air_shear=spec["air_shear"],
                          asperity_cutoff=ip.asperity_cutoff)


#: groups of [interface] keys that replace one another (InterfaceParameters.from_dict): an override
#: naming one key of a group drops the case's values of the group's other keys
_REPLACING = ({"surfaces", "sigma_nm", "asperity_radius_um", "asperity_density_per_um2"},
              {"E_GPa", "poisson", "slider_E_GPa", "slider_poisson", "disk_E_GPa", "disk_poisson"})
#: two of the three adhesion constants define the law (spec §5.2): an override of one keeps the
#: case's others in this order of preference
_ADHESION = ("contact_distance_nm", "surface_energy_J_m2", "hamaker_J")


def interface_with_overrides(ip: Any, overrides: Mapping[str, Any]):
    """The case's interface (:class:`~tfc.contact.interface_parameters.InterfaceParameters`) with the keys of
    ``[dynamics.interface]`` (the case's [interface] names) overriding its resolved table."""
    from ..contact.interface_parameters import InterfaceParameters

    base = dict(ip.display)
    for group in _REPLACING:
        if group & set(overrides):
            for k in group - set(overrides):
                base.pop(k, None)
    given = [k for k in _ADHESION if overrides.get(k) is not None]
    if given:
        keep = [k for k in _ADHESION if k not in given and base.get(k) is not None][:max(0, 2 - len(given))]
        for k in _ADHESION:
            if k not in given and k not in keep:
                base.pop(k, None)
    return InterfaceParameters.from_dict({**base, **overrides}, path="dynamics.interface")


def _parse_protrusion(t: Any, base_dir: Path, duration: Optional[float],
                      problems: list[Problem]) -> tuple[dict, dict]:
    n0 = len(problems)
    res, v = validate_table(PROTRUSION, t, problems)
    if len(problems) > n0:
        return {"source": "none"}, res
    out: dict[str, Any] = {"source": v.source}
    res = {"source": v.source}
    if v.source in ("npz", "series"):
        f = v.npz_file
        what = ("a protrusion NPZ (tfc export-protrusion)" if v.source == "npz" else
                "a protrusion time series NPZ (protrusion_series.npz of tfc heater-response)")
        if not f:
            problems.append(Problem("dynamics.protrusion.npz_file", f"{what} is required for source = "
                                    f"'{v.source}'", f))
        else:
            p = Path(f)
            out["npz_file"] = str(p if p.is_absolute() else base_dir / p)
            res["npz_file"] = f
            if v.source == "series":
                out["time_offset"] = v.time_offset
                res["time_offset_us"] = v.time_offset * 1e6
                _check_series(out["npz_file"], f, v.time_offset, duration, problems)
    elif v.source == "power":
        if v.power is None:
            problems.append(Problem("dynamics.protrusion.power_mW", "is required for source = 'power'"))
        out["power"] = (res.setdefault("power_mW", t.get("power_mW")) or 0.0) * 1e-3
    if v.source != "series" and t.get("time_offset_us") is not None:
        problems.append(Problem("dynamics.protrusion.time_offset_us", "applies to source = 'series' only",
                                t.get("time_offset_us")))
    return out, res


def _check_series(path: str, given: str, offset: float, duration: Optional[float],
                  problems: list[Problem]) -> None:
    """The series file reads as one and its span (shifted by the offset) overlaps the run."""
    from ..dynamics.protrusion_series import ProtrusionSeries
    from ..errors import InputFileError

    if not Path(path).is_file():
        problems.append(Problem("dynamics.protrusion.npz_file", f"no such file ({path})", given))
        return
    try:
        s = ProtrusionSeries.from_npz(path, time_offset=offset)
    except InputFileError as exc:
        problems.append(Problem("dynamics.protrusion.npz_file", str(exc), given))
        return
    if not duration:
        return
    t0, t1 = float(s.time[0]), float(s.time[-1])
    if t1 <= 0.0 or t0 >= duration:
        problems.append(Problem("dynamics.protrusion.time_offset_us", f"the series spans {t0 * 1e6:g} to "
                                f"{t1 * 1e6:g} us of the run with this offset, outside the run [0, "
                                f"{duration * 1e6:g}] us: the protrusion would not change (use source = "
                                f"'npz' for a fixed one)", offset * 1e6))


def _parse_disk(t: Any, base_dir: Path, disk_speed: float, problems: list[Problem]) -> tuple[dict, dict]:
    """The [two_dof.disk] grammar (tfc.config.two_dof) under ``dynamics.disk``, plus track_mode 'flat'."""
    from .two_dof import _parse_disk as parse_two_dof_disk

    if not isinstance(t, Mapping):
        problems.append(Problem("dynamics.disk", "must be a table", t))
        return {"kind": "flat"}, {"kind": "flat"}
    d = dict(t)
    d.setdefault("speed_m_s", float(disk_speed))
    flat_mode = d.get("track_mode") == "flat"
    if flat_mode:
        d["track_mode"] = "moving"
    sub: list[Problem] = []
    out, res = parse_two_dof_disk(d, base_dir, sub)
    for p in sub:
        problems.append(replace(p, path=p.path.replace("two_dof.disk", "dynamics.disk", 1),
                                message=p.message.replace("two_dof.disk", "dynamics.disk")))
    if flat_mode:
        out["mode"] = res["track_mode"] = "flat"
    if out.get("kind") == "waviness":
        problems.append(Problem("dynamics.disk.kind", "waviness is not supported by the coupled run; use a "
                                "synthetic or measured track", "waviness"))
    return out, res
