"""Parametric slider body and the built-in body models (spec §7.8, §13, Appendix B item 9).

Coordinates (docs/dev/contracts.md, spec §6.4): origin at the inner leading corner of the ABS,
``x`` along the length (leading → trailing edge), ``y`` along the width (inner → outer). The body
occupies ``0 ≤ z ≤ thickness`` with the **ABS at z = 0** and the back face (suspension side) at
``z = thickness``; the disk lies at ``z < 0``. The protrusion is therefore ``−u_z`` on the ABS
(positive toward the disk).

A body is a stack of axis-aligned boxes (regions). Later regions override earlier ones where they
overlap; the first region must be the full body. The standard layout (spec §13):

* ``substrate``  AlTiC, ``0 ≤ x ≤ L − t_oc`` (the full body, overridden by what follows);
* ``overcoat``   sputtered alumina, ``L − t_oc ≤ x ≤ L``, full width and thickness;
* ``writer``     effective reader/writer/shield block at the transducer, touching the ABS;
* ``heater``     thin-film heater a few µm behind the ABS, either ``heater_gap`` ahead of the writer
  block's leading face (the generic default) or, with ``heater_x_offset``, centred that far from the
  transducer along x — inside the transducer stack, where the built-in bodies put it so that the
  protrusion dome peaks at the transducer (docs/fem.md, "Built-in bodies").

With ``metal_structures`` (every built-in effective body and ``femto-cml``) the block carries
its metal: a NiFe ``shield`` and a NiFe ``pole`` either side of a ``pole_gap`` centred on the
transducer and a Cu ``coil`` layer behind the block — the thermal pole-tip protrusion under an
ambient change (:func:`_metal_structures`).

The detailed variant (``detailed=True``) replaces the effective block by the metal structures of
a perpendicular head: NiFe shields, return pole and main pole, a Cu coil in photoresist
insulation, with the read gap and the reader–writer separation left as alumina.
"""
from __future__ import annotations

import hashlib
import json
import math
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Callable, Mapping

import numpy as np

from tfc.errors import ConfigError, Problem
from tfc.registry import Registry
from tfc.units import split_key, to_si

from .materials import MATERIALS, Material, with_overrides

__all__ = ["Box", "MeshControls", "BodyModel", "BODY_MODELS", "body_for_slider", "PARAMETERS",
           "get_body_model"]

BODY_MODELS = Registry("body model")


@dataclass(frozen=True)
class Box:
    """Axis-aligned box region ``lo ≤ (x, y, z) ≤ hi`` (m) made of ``material``.

    ``size`` is the target element edge (m) inside the box (``None``: no local refinement),
    either one value or one per axis (``None`` entries: no refinement along that axis).
    """

    name: str
    material: str
    lo: tuple[float, float, float]
    hi: tuple[float, float, float]
    size: float | tuple[float | None, float | None, float | None] | None = None

    def axis_size(self, axis: int) -> float | None:
        if self.size is None or isinstance(self.size, (int, float)):
            return self.size
        return self.size[axis]

    @property
    def volume(self) -> float:
        return float(np.prod(np.subtract(self.hi, self.lo)))


@dataclass(frozen=True)
class MeshControls:
    """Graded tensor-mesh controls (m). All sizes are divided by ``resolution``.

    The target element size along each axis is
    :math:`h(s) = \\min\\big(h_{max},\\ \\min_k [h_k + g\\,d_k(s)]\\big)/r`, with :math:`d_k` the
    distance to refinement zone *k*, :math:`g` the grading slope and :math:`r` the resolution.
    """

    h_max: float
    grading: float = 0.35
    h_abs: float = 1.0e-6         # element height (z) at the ABS
    h_trailing: float = 2.0e-6    # element length (x) at the trailing edge
    resolution: float = 1.0
    max_aspect: float = 1000.0
    #: per-axis grading slopes (x, y, z); ``None``: ``grading`` (docs/fem.md, "Dome convergence":
    #: the dome's error is set by the growth of the cells along x, leading of the transducer)
    grading_xyz: tuple[float | None, float | None, float | None] = (None, None, None)

    def scaled(self, resolution: float) -> "MeshControls":
        return replace(self, resolution=float(resolution))

    def axis_grading(self, axis: int) -> float:
        """Grading slope along ``axis`` (0, 1, 2 = x, y, z)."""
        g = self.grading_xyz[axis]
        return self.grading if g is None else float(g)


@dataclass(frozen=True)
class BodyModel:
    """A slider body ready to mesh (SI units).

    Attributes
    ----------
    name : str
    length, width, thickness : float
        Body outline, m.
    regions : tuple of Box
        First: full body; later ones override earlier ones.
    heater : str
        Name of the region that carries the heater power.
    transducer : (float, float)
        Transducer (read/write) position on the ABS, m.
    materials : dict
        Name → :class:`~fem_models.materials.Material`.
    h_back, h_sides : float
        Convection coefficients of the back face and of the four side faces to ambient, W/(m² K)
        (spec §7.9 sample inputs 100/100).
    mesh : MeshControls
    parameters : dict
        The display-unit parameters the model was built from (for records).
    """

    name: str
    length: float
    width: float
    thickness: float
    regions: tuple[Box, ...]
    heater: str
    transducer: tuple[float, float]
    materials: Mapping[str, Material]
    h_back: float = 100.0
    h_sides: float = 100.0
    mesh: MeshControls = field(default_factory=lambda: MeshControls(h_max=40e-6))
    parameters: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        self.validate()

    # ------------------------------------------------------------------
    def validate(self) -> None:
        """Raise :class:`ConfigError` listing every problem."""
        p: list[Problem] = []
        for a in ("length", "width", "thickness"):
            v = getattr(self, a)
            if not (math.isfinite(v) and v > 0):
                p.append(Problem(f"body.{a}", "must be positive", v))
        if p:
            raise ConfigError(p)
        ext = np.array([self.length, self.width, self.thickness])
        names = [r.name for r in self.regions]
        if len(set(names)) != len(names):
            p.append(Problem("body.regions", "region names must be unique", names))
        if not self.regions or not (np.allclose(self.regions[0].lo, 0) and np.allclose(self.regions[0].hi, ext)):
            p.append(Problem("body.regions[0]", "the first region must be the full body box", names[:1]))
        tol = 1e-12
        for r in self.regions:
            lo, hi = np.asarray(r.lo, float), np.asarray(r.hi, float)
            if np.any(hi <= lo) or np.any(lo < -tol) or np.any(hi > ext + tol):
                p.append(Problem(f"body.regions.{r.name}", "box must be non-empty and inside the body "
                                 f"[0,{self.length:g}]x[0,{self.width:g}]x[0,{self.thickness:g}] m",
                                 (tuple(lo), tuple(hi))))
            if r.material not in self.materials:
                p.append(Problem(f"body.regions.{r.name}.material", "unknown material; known: "
                                 + ", ".join(self.materials), r.material))
        if self.heater not in names:
            p.append(Problem("body.heater", "must name a region", self.heater))
        for a in ("h_back", "h_sides"):
            v = getattr(self, a)
            if not (math.isfinite(v) and v >= 0):
                p.append(Problem(f"body.{a}", "convection coefficient must be finite and >= 0", v))
        m = self.mesh
        if not (m.h_max > 0 and m.grading > 0 and m.h_abs > 0 and m.h_trailing > 0 and m.resolution > 0):
            p.append(Problem("body.mesh", "mesh sizes, grading and resolution must be positive", m))
        for a, v in zip("xyz", m.grading_xyz):
            if v is not None and not (math.isfinite(v) and v > 0):
                p.append(Problem(f"body.overrides.mesh_grading_{a}", "grading slope must be positive", v))
        if p:
            raise ConfigError(p)

    def region(self, name: str) -> Box:
        for r in self.regions:
            if r.name == name:
                return r
        raise KeyError(name)

    @property
    def heater_box(self) -> Box:
        return self.region(self.heater)

    def key(self) -> str:
        """Hash of everything that defines the mesh (geometry + mesh controls)."""
        d = {"L": self.length, "W": self.width, "T": self.thickness,
             "regions": [(r.name, r.material, list(r.lo), list(r.hi), r.size) for r in self.regions],
             "mesh": {k: v for k, v in self.mesh.__dict__.items()   # keys of meshes without
                      if k != "grading_xyz" or any(g is not None for g in v)}}  # per-axis grading kept
        return hashlib.sha256(json.dumps(d, sort_keys=True, default=float).encode()).hexdigest()[:16]

    def with_resolution(self, resolution: float) -> "BodyModel":
        return replace(self, mesh=self.mesh.scaled(resolution))

    def describe(self) -> dict:
        """Display-unit description (for records and docs)."""
        return {
            "name": self.name,
            "length_mm": self.length * 1e3, "width_mm": self.width * 1e3,
            "thickness_mm": self.thickness * 1e3,
            "transducer_x_mm": self.transducer[0] * 1e3, "transducer_y_mm": self.transducer[1] * 1e3,
            "h_back_W_m2K": self.h_back, "h_sides_W_m2K": self.h_sides,
            "regions": [{"name": r.name, "material": r.material,
                         "lo_um": [v * 1e6 for v in r.lo], "hi_um": [v * 1e6 for v in r.hi]}
                        for r in self.regions],
            "materials": {k: {"conductivity_W_mK": m.conductivity,
                              "youngs_modulus_GPa": m.youngs_modulus / 1e9,
                              "poisson_ratio": m.poisson_ratio, "expansion_per_K": m.expansion,
                              "source": m.source}
                          for k, m in self.materials.items()
                          if k in {r.material for r in self.regions}},
            "mesh_resolution": self.mesh.resolution,
            "parameters": dict(self.parameters),
        }


# ----------------------------------------------------------------------------------------
# Parametric body
# ----------------------------------------------------------------------------------------

#: Parameters of :func:`body_for_slider`: name -> (display unit, default, description).
#: A default of ``None`` is derived from the outline (see the function).
PARAMETERS: dict[str, tuple[str | None, Any, str]] = {
    "overcoat_thickness": ("um", 35.0, "alumina overcoat thickness along x at the trailing edge"),
    "writer_length": ("um", 8.0, "effective reader/writer/shield block: extent along x"),
    "writer_width": ("um", 40.0, "effective block: extent along y"),
    "writer_height": ("um", 20.0, "effective block: extent along z from the ABS"),
    "trailing_margin": ("um", 1.0, "minimum alumina between the writer block and the trailing edge"),
    "heater_thickness": ("um", 0.1, "heater film thickness (x)"),
    "heater_width": ("um", 22.0, "heater extent along y"),
    "heater_height": ("um", 4.5, "heater extent along z"),
    "heater_recess": ("um", 3.0, "distance from the ABS to the heater's ABS-side edge"),
    "heater_gap": ("um", 3.0, "alumina gap (x) between heater and the writer block's leading face"),
    "heater_x_offset": ("um", None, "heater centre x minus the transducer x (default: on the leading "
                        "side of the writer block, heater_gap away); the heater overrides the block "
                        "where they overlap"),
    "heater_y": ("mm", None, "heater centre y (default: transducer y)"),
    "h_back": ("W_m2K", 100.0, "back-face convection coefficient to ambient (spec §7.9)"),
    "h_sides": ("W_m2K", 100.0, "side-face convection coefficient to ambient (spec §7.9)"),
    "mesh_h_max": ("um", None, "largest element edge (default: thickness/6)"),
    "mesh_grading": (None, 0.35, "element-size growth per unit distance from refinement zones"),
    "mesh_grading_x": (None, None, "grading along x (default: mesh_grading)"),
    "mesh_grading_y": (None, None, "grading along y (default: mesh_grading)"),
    "mesh_grading_z": (None, None, "grading along z (default: mesh_grading)"),
    "mesh_h_abs": ("um", 1.0, "element height (z) at the ABS"),
    "mesh_h_heater": ("um", 2.0, "element size in y/z inside the heater"),
    "mesh_h_writer": ("um", 4.0, "element size inside the writer block"),
    "mesh_h_overcoat": ("um", 8.0, "element length (x) inside the overcoat"),
    "mesh_resolution": (None, 1.0, "global refinement factor (sizes divided by it)"),
    "mesh_max_aspect": (None, 1000.0, "element aspect-ratio limit (error beyond)"),
    "detailed": (None, False, "detailed transducer (shields, pole, coil, insulation) instead of the effective block"),
    "metal_structures": (None, False, "explicit metal structures in the effective block: a NiFe reader shield on "
                         "the leading and a NiFe write/return pole on the trailing side of the transducer, a Cu "
                         "coil behind the block between them"),
    "shield_thickness": ("um", 1.5, "NiFe reader shield along x (metal_structures)"),
    "pole_thickness": ("um", 1.5, "NiFe write/return pole along x (metal_structures)"),
    "pole_gap": ("um", 3.0, "reader-writer gap between shield and pole along x, centred on the transducer "
                 "(metal_structures)"),
    "coil_height": ("um", 3.0, "Cu coil extent along z behind the block, over the gap and the block width "
                    "(metal_structures)"),
    "materials": (None, None, "per-material property overrides, e.g. {alumina_film = {conductivity_W_mK = 1.5}}"),
    "region_materials": (None, None, "region -> material name overrides, e.g. {writer = 'nife'}"),
}


def _parse_overrides(overrides: Mapping[str, Any]) -> tuple[dict[str, Any], list[Problem]]:
    """Unit-suffixed display keys (``heater_recess_um``) or bare SI names → SI values."""
    out: dict[str, Any] = {}
    problems: list[Problem] = []
    for key, val in overrides.items():
        path = f"body.overrides.{key}"
        if key in PARAMETERS:  # bare name: SI value (or a unitless parameter / table)
            out[key] = val
            continue
        base, unit = split_key(key)
        if base in PARAMETERS and unit is not None and PARAMETERS[base][0] is not None:
            try:
                out[base] = float(to_si(float(val), unit))
            except (KeyError, ValueError, TypeError):
                problems.append(Problem(path, f"bad value {val!r}: expected a number in {unit!r}", val))
            continue
        from tfc.registry import did_you_mean
        allowed = [k if u is None else f"{k}_{u}" for k, (u, _, _) in PARAMETERS.items()]
        problems.append(Problem(path, "unknown body parameter" + did_you_mean(key, allowed)
                                + "; allowed: " + ", ".join(allowed), val))
    return out, problems


def body_for_slider(length: float, width: float, thickness: float,
                    transducer_xy: tuple[float, float] | None = None, *, name: str = "parametric",
                    **overrides: Any) -> BodyModel:
    """Build the standard TFC body for a slider outline (spec §13).

    Parameters
    ----------
    length, width, thickness : float
        Slider outline, m.
    transducer_xy : (float, float) or None
        Transducer position on the ABS, m (default: 10 µm from the trailing edge, width centre).
        The writer block is centred on it along x and y, shifted (not resized) so that it lies in
        the overcoat with ``trailing_margin`` of alumina at the trailing edge.
    name : str
        Model name for records.
    **overrides
        Any key of :data:`PARAMETERS`, either with its display-unit suffix
        (``heater_recess_um=2.5``, ``h_back_W_m2K=2000``) or bare in SI
        (``heater_recess=2.5e-6``), plus ``materials`` / ``region_materials`` tables and
        ``detailed``.

    Returns
    -------
    BodyModel

    Raises
    ------
    ConfigError
        Unknown parameters, non-positive sizes, or a layout that does not fit (every problem).
    """
    o, problems = _parse_overrides(overrides)
    L, W, T = float(length), float(width), float(thickness)
    for k, v in (("length", L), ("width", W), ("thickness", T)):
        if not (math.isfinite(v) and v > 0):
            problems.append(Problem(f"slider.{k}", "must be positive", v))
    if problems:
        raise ConfigError(problems)

    def g(key: str) -> Any:
        if key in o:
            return o[key]
        unit, default, _ = PARAMETERS[key]
        return to_si(default, unit) if (unit is not None and default is not None) else default

    if transducer_xy is None:
        transducer_xy = (L - 10e-6, 0.5 * W)
    xt, yt = float(transducer_xy[0]), float(transducer_xy[1])
    t_oc = g("overcoat_thickness")
    wl, ww, wh = g("writer_length"), g("writer_width"), g("writer_height")
    margin = g("trailing_margin")
    ht, hw, hh = g("heater_thickness"), g("heater_width"), g("heater_height")
    hrec, hgap = g("heater_recess"), g("heater_gap")
    hy = g("heater_y") if g("heater_y") is not None else yt
    numeric = {"overcoat_thickness": t_oc, "writer_length": wl, "writer_width": ww,
               "writer_height": wh, "heater_thickness": ht, "heater_width": hw,
               "heater_height": hh}
    for k, v in numeric.items():
        if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
            problems.append(Problem(f"body.overrides.{k}", "must be positive", v))
    for k, v in (("heater_recess", hrec), ("heater_gap", hgap), ("trailing_margin", margin)):
        if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
            problems.append(Problem(f"body.overrides.{k}", "must be >= 0", v))
    if not (0 <= xt <= L and 0 <= yt <= W):
        problems.append(Problem("slider.transducer", "transducer must lie on the ABS", (xt, yt)))
    if problems:
        raise ConfigError(problems)
    if t_oc >= L:
        problems.append(Problem("body.overrides.overcoat_thickness", "must be smaller than the length", t_oc))

    x_sub = L - t_oc
    # writer block along x: centred on the transducer, shifted into the overcoat
    xw1 = min(xt + 0.5 * wl, L - margin)
    xw0 = xw1 - wl
    hoff = g("heater_x_offset")
    if hoff is None:
        xh1 = xw0 - hgap
        xh0 = xh1 - ht
    else:  # heater film centred at the transducer + offset (it overrides what it overlaps)
        xh0 = xt + float(hoff) - 0.5 * ht
        xh1 = xh0 + ht
    if xh1 > L - margin:
        problems.append(Problem("body.overrides.heater_x_offset", "the heater leaves the overcoat at the "
                                f"trailing edge (heater trailing face at x = {xh1 * 1e6:.2f} µm, "
                                f"allowed up to L - trailing_margin = {(L - margin) * 1e6:.2f} µm)",
                                hoff))
    if xh0 <= x_sub:
        problems.append(Problem("body.overrides", "heater and writer block do not fit in the overcoat "
                                f"(heater leading face at x = {xh0 * 1e6:.2f} µm, overcoat starts at "
                                f"{x_sub * 1e6:.2f} µm); increase overcoat_thickness_um or move the "
                                "transducer", (xh0, x_sub)))
    yw0, yw1 = yt - 0.5 * ww, yt + 0.5 * ww
    yh0, yh1 = hy - 0.5 * hw, hy + 0.5 * hw
    if yw0 < 0 or yw1 > W:
        problems.append(Problem("body.overrides.writer_width", "writer block leaves the body in y", (yw0, yw1)))
    if yh0 < 0 or yh1 > W:
        problems.append(Problem("body.overrides.heater_width", "heater leaves the body in y", (yh0, yh1)))
    if wh >= T or hrec + hh >= T:
        problems.append(Problem("body.overrides", "writer/heater taller than the body", (wh, hrec + hh)))
    metal = bool(g("metal_structures")) and not bool(g("detailed"))
    if metal:
        ts, tp, gap, ch = g("shield_thickness"), g("pole_thickness"), g("pole_gap"), g("coil_height")
        for k, v in (("shield_thickness", ts), ("pole_thickness", tp), ("pole_gap", gap), ("coil_height", ch)):
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                problems.append(Problem(f"body.overrides.{k}", "must be positive", v))
        # shield and pole sit symmetrically about the transducer, inside the block
        xs0, xp1 = xt - 0.5 * gap - ts, xt + 0.5 * gap + tp
        if not problems and (xs0 < xw0 - 1e-12 or xp1 > xw1 + 1e-12):
            problems.append(Problem("body.overrides.shield_thickness", "shield, gap and pole "
                                    f"({xs0 * 1e6:.2f}–{xp1 * 1e6:.2f} µm) must lie inside the writer block "
                                    f"({xw0 * 1e6:.2f}–{xw1 * 1e6:.2f} µm): reduce shield_thickness_um, "
                                    "pole_gap_um or pole_thickness_um, or lengthen the block", ts))
        if not problems and wh + ch >= T:
            problems.append(Problem("body.overrides.coil_height", "the coil behind the writer block leaves "
                                    "the body", wh + ch))
    if problems:
        raise ConfigError(problems)

    mat_lib = with_overrides(MATERIALS, o.get("materials"))
    h_heat, h_wr, h_oc = g("mesh_h_heater"), g("mesh_h_writer"), g("mesh_h_overcoat")
    regions: list[Box] = [
        Box("substrate", "altic", (0.0, 0.0, 0.0), (L, W, T)),
        Box("overcoat", "alumina_film", (x_sub, 0.0, 0.0), (L, W, T), size=(h_oc, None, None)),
    ]
    if bool(g("detailed")):
        regions += _detailed_transducer(xw0, xw1, yw0, yw1, wh, h_wr)
    else:
        regions.append(Box("writer", "rw_effective", (xw0, yw0, 0.0), (xw1, yw1, wh), size=h_wr))
        if metal:
            regions += _metal_structures(xs0, xp1, yw0, yw1, wh, ts, tp, ch, h_wr)
    regions.append(Box("heater", "heater", (xh0, yh0, hrec), (xh1, yh1, hrec + hh), size=h_heat))
    rm = o.get("region_materials") or {}
    if rm:
        names = {r.name for r in regions}
        bad = [Problem(f"body.overrides.region_materials.{k}", "unknown region; known: " + ", ".join(names), k)
               for k in rm if k not in names]
        if bad:
            raise ConfigError(bad)
        regions = [replace(r, material=rm.get(r.name, r.material)) for r in regions]

    h_max = g("mesh_h_max") if g("mesh_h_max") is not None else T / 6.0
    axes = []
    for a in "xyz":   # per-axis grading (None: mesh_grading)
        v = g(f"mesh_grading_{a}")
        try:
            axes.append(None if v is None else float(v))
        except (TypeError, ValueError):
            raise ConfigError([Problem(f"body.overrides.mesh_grading_{a}", "must be a number (grading slope)",
                                       v)]) from None
    mesh = MeshControls(h_max=h_max, grading=float(g("mesh_grading")), h_abs=g("mesh_h_abs"), grading_xyz=tuple(axes),
                        h_trailing=min(2e-6, h_wr),
                        resolution=float(g("mesh_resolution")), max_aspect=float(g("mesh_max_aspect")))
    params = {"length_mm": L * 1e3, "width_mm": W * 1e3, "thickness_mm": T * 1e3,
              "transducer_x_mm": xt * 1e3, "transducer_y_mm": yt * 1e3}
    params.update({k: v for k, v in overrides.items()})
    return BodyModel(name=name, length=L, width=W, thickness=T, regions=tuple(regions),
                     heater="heater", transducer=(xt, yt), materials=mat_lib,
                     h_back=float(g("h_back")), h_sides=float(g("h_sides")), mesh=mesh,
                     parameters=params)


def _metal_structures(x0: float, x1: float, y0: float, y1: float, height: float, shield: float,
                      pole: float, coil: float, size: float) -> list[Box]:
    """The metal structures of the effective bodies (``metal_structures = true``, docs/fem.md).

    Along x from ``x0`` to ``x1`` (leading → trailing, centred on the transducer, inside the
    writer block ``[y0, y1] × [0, height]``): a NiFe ``shield`` (the reader's shields, ``shield``
    thick), the reader–writer gap, which keeps the block's effective properties (reader, gap
    layers, insulation, the heater), and a NiFe ``pole`` (write pole with its return pole /
    trailing shield, ``pole`` thick), both from the ABS to the block height and over its width.
    Behind the block (``height ≤ z ≤ height + coil``), over the gap and the block width, the Cu
    ``coil`` layer. These carry the thermal pole-tip protrusion: NiFe's 12e-6/K and Cu's 17e-6/K
    against 6.5e-6/K for the alumina film. Thicknesses are a RECON from published
    perpendicular-head cross sections (shields and poles 1–2 µm, coil turns a few µm; spec
    Appendix B item 9); materials and sizes are overrides.
    """
    xs, xp = x0 + shield, x1 - pole
    return [
        Box("shield", "nife", (x0, y0, 0.0), (xs, y1, height), size=size),
        Box("pole", "nife", (xp, y0, 0.0), (x1, y1, height), size=size),
        Box("coil", "copper", (xs, y0, height), (xp, y1, height + coil)),
    ]


def _detailed_transducer(x0: float, x1: float, y0: float, y1: float, height: float,
                         size: float) -> list[Box]:
    """Detailed transducer inside the writer-block envelope (layout along x, leading → trailing).

    A perpendicular head in fractions of the envelope length: bottom shield S1 (NiFe) 20 %, read
    gap (alumina, holds the reader; where ``femto-tfc-detailed`` puts the heater film) 5 %, top
    shield S2 (NiFe) 20 %, reader–writer separation (alumina) 10 % around the envelope centre,
    return pole (NiFe) 15 %, coil layer 20 %
    (photoresist insulation from 20 % of the height, holding a Cu coil in its ABS-remote part)
    and main pole 10 % (NiFe, half the envelope width). Every layer except the insulation and
    coil reaches from the ABS up to the envelope height. Proportions follow published
    perpendicular-head cross sections (shields and poles 1–2 µm, coil layer a few µm; RECON,
    spec Appendix B item 9); every region's material is configurable through
    ``region_materials``.
    """
    dx = x1 - x0
    cuts = x0 + dx * np.cumsum([0.0, 0.20, 0.05, 0.20, 0.10, 0.15, 0.20, 0.10])
    ym = 0.5 * (y0 + y1)
    cw = 0.35 * (y1 - y0)
    c0, c1 = cuts[5], cuts[6]
    return [
        Box("shield1", "nife", (cuts[0], y0, 0.0), (cuts[1], y1, height), size=size),
        Box("shield2", "nife", (cuts[2], y0, 0.0), (cuts[3], y1, height), size=size),
        Box("return_pole", "nife", (cuts[4], y0, 0.0), (cuts[5], y1, height), size=size),
        Box("insulation", "photoresist", (c0, y0, 0.2 * height), (c1, y1, height), size=size),
        Box("coil", "copper", (c0 + 0.15 * (c1 - c0), ym - cw, 0.4 * height),
            (c1 - 0.15 * (c1 - c0), ym + cw, 0.9 * height), size=size),
        Box("pole", "nife", (cuts[6], ym - 0.25 * (y1 - y0), 0.0), (cuts[7], ym + 0.25 * (y1 - y0), height),
            size=size),
    ]


# ----------------------------------------------------------------------------------------
# Built-in models
# ----------------------------------------------------------------------------------------

_BUILTIN_DEFAULTS: dict[str, dict[str, Any]] = {}


def _builtin(name: str, L: float, W: float, T: float, defaults: Mapping[str, Any]) -> Callable[..., BodyModel]:
    _BUILTIN_DEFAULTS[name] = dict(defaults)

    def make(transducer_xy: tuple[float, float] | None = None, **overrides: Any) -> BodyModel:
        merged = dict(defaults)
        merged.update(overrides)
        return body_for_slider(L, W, T, transducer_xy, name=name, **merged)
    make.__name__ = name.replace("-", "_")
    make.__doc__ = (f"Built-in body '{name}': {L * 1e3:g} x {W * 1e3:g} x {T * 1e3:g} mm, "
                    f"defaults {dict(defaults)}; keyword overrides as in :func:`body_for_slider`.")
    return make


#: Transducer-stack layout shared by the re-laid built-in bodies (docs/fem.md, "Built-in bodies"):
#: a 6 µm long effective reader/writer/shield stack centred on the transducer and the heater film
#: inside it, at the transducer, 6 µm behind the ABS, so that the protrusion dome peaks at the
#: transducer; the stack carries its metal structures for the thermal pole-tip protrusion (NiFe
#: shield and pole, 1.5 µm each, either side of a 3 µm gap at the transducer: the 6 µm stack's
#: faces; a 3 µm Cu coil layer behind it); the film stack is the same technology on femto and
#: pico sliders. Heater rise (issue #12 item 5): an 18 µm alumina film, so that the stack (30 µm
#: tall) sits on the AlTiC (at the transducer 15 µm from the trailing edge), and a 33 × 10 µm
#: heater (the calibrated femto-cml's fitted 33.3 × 10.5 µm, whose fitted 26 µm film and 36 µm
#: block also put its block on the AlTiC): the heater's heat reaches the substrate through the
#: metal stack, not across 17 µm of alumina (k 1.8 against 50 W/(m K)). The heater's face
#: hardly matters (22 × 4.5 → 38 × 14 µm: 1.95 → 1.78 K/mW at 20 mW); the path to the
#: substrate does (1.95 → 0.81 K/mW), into the CML ANSYS models' 0.5–1 K/mW (docs/fem.md,
#: "Published ranges").
_ON_DOME = {"writer_length_um": 6.0, "heater_x_offset_um": 0.0, "heater_recess_um": 6.0,
            "metal_structures": True, "overcoat_thickness_um": 18.0, "writer_height_um": 30.0,
            "heater_width_um": 33.0, "heater_height_um": 10.0}

#: femto-tfc, femto-mtp, pico-tfc: the transducer (the reader) between its NiFe shield and the
#: NiFe pole across a 0.1 µm read gap (the heater film's thickness), not in the middle of a 3 µm
#: gap: the metal's pole-tip protrusion then peaks at the transducer, where the 3 µm gap left it
#: in a valley between two NiFe ridges and put the closest point at 193² on the trailing ridge,
#: 2.8 µm behind it, 0.40 nm below it; now 0.06 nm (docs/fem.md, "Metal structures"). On the
#: continuous surface (``coupling.spacing_on = "surface"``) the 3 µm gap left pico-tfc and
#: femto-mtp 0.51–0.85 nm above the ridge (49²/65²).
_READ_GAP = {"pole_gap_um": 0.1}

BODY_MODELS.add("femto-tfc", _builtin("femto-tfc", 0.85e-3, 0.70e-3, 0.23e-3, dict(_ON_DOME, **_READ_GAP)),
                summary="femto slider 0.85x0.70x0.23 mm, AlTiC + 18 µm alumina film, 30 µm tall 6 µm effective "
                        "reader/writer block with a NiFe shield and pole either side of a 0.1 µm read gap "
                        "at the transducer, 0.1x33x10 µm heater in the gap, 6 µm behind the ABS (dome "
                        "on the transducer); the stack stands on the AlTiC",
                citation="spec §13 (CML TFC workflow materials and heater sample); docs/fem.md")
BODY_MODELS.add("pico-tfc", _builtin("pico-tfc", 1.25e-3, 1.00e-3, 0.30e-3,
                                     {**_ON_DOME, **_READ_GAP, "writer_width_um": 60.0, "heater_width_um": 30.0,
                                      "heater_height_um": 8.0}),
                summary="pico slider 1.25x1.00x0.30 mm (INSIC-type): femto transducer stack (0.1 µm read "
                        "gap), wider block, 0.1x30x8 µm heater (the larger body's cooler heater: 30x8 keeps it in the "
                        "sourced range)",
                citation="spec §12.7, §13; docs/fem.md")
#: femto-mtp: the femto stack with a 1.0 µm NiFe pole (the calibrated femto-cml's) and a 24 × 12 µm
#: heater. With femto-tfc's 1.5 µm pole and a 16 × 14 µm heater the trailing edge of the pole,
#: 1.55 µm behind the transducer, was the closest point of the continuous surface near touch-down
#: (transducer − minimum 0.42 nm at 140 mW on 33², 0.34 nm on 49²; ≤ 0.3 required, issue #12 item
#: 5) and the heater ran 0.99 K/mW at 20 mW, the edge of the sourced 0.5–1.0: the thinner pole puts
#: its ridge's edge 1.05 µm behind the transducer (less pitch, less NiFe), the wider, lower heater
#: (its top 18 µm from the ABS, not 20) peaks the dome nearer the ABS and runs cooler — 0.21 /
#: 0.15 nm, 0.87 K/mW at 20 mW (docs/fem.md, "Built-in bodies").
_MTP = {"pole_thickness_um": 1.0, "heater_width_um": 24.0, "heater_height_um": 12.0}
BODY_MODELS.add("femto-mtp", _builtin("femto-mtp", 0.85e-3, 0.70e-3, 0.23e-3, {**_ON_DOME, **_READ_GAP, **_MTP}),
                summary="femto slider for micro-trailing-pad designs: the femto stack (0.1 µm read gap) with a "
                        "1.0 µm NiFe pole and a narrower 0.1x24x12 µm heater for the 100 µm pad",
                citation="spec §13, §12.8 (RECON parameter set); docs/fem.md")
#: femto-tfc-detailed: femto-tfc's cure for the heater rise (issue #12 item 5) on the detailed stack —
#: a 20 µm film, so that the 10 µm stack centred 15 µm from the trailing edge stands on the AlTiC
#: (its bottom shield S1 on the substrate), and the heater in the read gap between the NiFe shields
#: (its centre 0.225 of the stack length from the leading face: 2.75 µm ahead of the transducer),
#: so that its heat reaches the AlTiC through 0.2 µm of alumina and the shield. Against the return
#: pole in the reader-writer separation (the 1 µm alumina separation, the read gap and, in a 25 µm
#: film, 5 µm more alumina between it and the AlTiC) it ran 1.77 / 1.52 K/mW at 20 / 60 mW; now
#: 0.91 / 0.87 K/mW (docs/fem.md, "Published ranges").
_DETAILED_READ_GAP_X_UM = -5.0 + 0.225 * 10.0
BODY_MODELS.add("femto-tfc-detailed", _builtin("femto-tfc-detailed", 0.85e-3, 0.70e-3, 0.23e-3,
                                               {"detailed": True, "overcoat_thickness_um": 20.0,
                                                "writer_length_um": 10.0, "writer_width_um": 60.0,
                                                "writer_height_um": 30.0, "heater_width_um": 40.0,
                                                "heater_height_um": 10.0, "heater_recess_um": 6.0,
                                                "heater_x_offset_um": _DETAILED_READ_GAP_X_UM}),
                summary="femto slider with the metal structures of a perpendicular head (NiFe shields, "
                        "return and main pole, Cu coil in photoresist) in a 10x60x30 µm stack on the "
                        "AlTiC (20 µm film), a 0.1x40x10 µm heater in the read gap between the shields "
                        "6 µm behind the ABS",
                citation="spec §13 literature values; fem_models.materials; docs/fem.md")


#: Calibrated body data (issue 12): ``tfc/builtin/bodies/<name>.toml`` with ``[body] defaults``
#: (body overrides) and the ``[fit]`` record that produced them (benchmarks/fit_body.py).
CALIBRATED_BODIES_DIR = Path(__file__).resolve().parents[1] / "tfc" / "builtin" / "bodies"


def calibrated_body_data(name: str) -> dict[str, Any]:
    """The committed calibration file of a calibrated body preset (``[body]`` and ``[fit]``)."""
    from tfc.toml_io import read_toml

    return read_toml(CALIBRATED_BODIES_DIR / f"{name}.toml")


def _calibrated(name: str, L: float, W: float, T: float) -> Callable[..., BodyModel]:
    """A preset whose defaults are the fitted overrides of its calibration file (read lazily)."""
    def make(transducer_xy: tuple[float, float] | None = None, **overrides: Any) -> BodyModel:
        defaults = dict(calibrated_body_data(name)["body"]["defaults"])
        _BUILTIN_DEFAULTS[name] = defaults  # for get_body_model's rebuild on another outline
        merged = {**defaults, **overrides}
        return body_for_slider(L, W, T, transducer_xy, name=name, **merged)
    make.__name__ = name.replace("-", "_")
    make.__doc__ = (f"Calibrated body '{name}' on {L * 1e3:g} x {W * 1e3:g} x {T * 1e3:g} mm, defaults from "
                    f"tfc/builtin/bodies/{name}.toml; keyword overrides as in :func:`body_for_slider`.")
    return make


BODY_MODELS.add("femto-cml", _calibrated("femto-cml", 0.8435e-3, 0.70e-3, 0.23e-3),
                summary="CML flying-td femto slider (0.8435x0.70x0.23 mm): AlTiC, alumina overcoat, "
                        "effective writer block (NiFe shield and pole, Cu coil) and heater fitted to the "
                        "public ANSYS protrusion at 70 mW (tfc/builtin/bodies/femto-cml.toml); the body of "
                        "CML-imported cases",
                citation="issue 12 calibration (benchmarks/fit_body.py), spec §13 materials")


def get_body_model(name: str, transducer_xy: tuple[float, float] | None = None,
                   overrides: Mapping[str, Any] | None = None, *,
                   outline: tuple[float, float, float] | None = None,
                   slider_name: str | None = None) -> BodyModel:
    """Look up a built-in model (or ``"parametric"``/``"auto"`` with an ``outline``) and build it.

    Parameters
    ----------
    name : str
        A name in :data:`BODY_MODELS`, ``"parametric"`` (the standard body on ``outline``) or
        ``"auto"`` (the body model named like the built-in slider ``slider_name`` if there is
        one, else ``"parametric"``).
    transducer_xy : (x, y) in m, optional
    overrides : mapping, optional
    outline : (length, width, thickness) in m
        Required for ``"parametric"``; for a built-in name an outline different from the built-in
        one rebuilds the parametric body on that outline with the model's defaults.
    """
    overrides = dict(overrides or {})
    if name == "auto":
        name = slider_name if (slider_name and slider_name in BODY_MODELS) else "parametric"
    if name == "parametric":
        if outline is None:
            raise ConfigError([Problem("body.model", "'parametric' needs the slider outline", name)])
        return body_for_slider(*outline, transducer_xy, **overrides)
    make = BODY_MODELS.get(name, "body.model")
    body = make(transducer_xy, **overrides)
    if outline is not None and not np.allclose(outline, (body.length, body.width, body.thickness), rtol=1e-9):
        base = dict(_BUILTIN_DEFAULTS.get(name, {}))
        base.update(overrides)
        body = body_for_slider(*outline, transducer_xy, name=f"{name}@outline", **base)
    return body
