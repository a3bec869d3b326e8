"""Load, validate and resolve a case: TOML / ``builtin:NAME`` / dict → :class:`Case` (SI).

Validation collects *every* problem (unknown keys and choices with "did you mean", wrong types,
out-of-range and non-physical values, inconsistent geometry) into one
:class:`tfc.errors.ConfigError`; each problem names the dotted field path, the value and what
is allowed.
"""
from __future__ import annotations

import copy
import math
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any, Mapping

from ..errors import ConfigError, Problem, TfcError
from ..registry import did_you_mean
from ..units import to_si, si_unit
from .schema import REQUIRED, SECTION_BY_NAME, SECTIONS, Field, Section, resolve_ref
from ..toml_io import read_toml

BUILTIN_PREFIX = "builtin:"
#: output-only table of a resolved configuration (values derived from the inputs; ignored on input)
DERIVED = "derived"


class SectionValues:
    """SI values of one section as attributes (``case.disk.radius`` in m)."""

    def __init__(self, name: str, values: Mapping[str, Any]):
        object.__setattr__(self, "_name", name)
        object.__setattr__(self, "_values", dict(values))

    def __getattr__(self, item: str) -> Any:
        try:
            return self._values[item]
        except KeyError:
            raise AttributeError(f"section [{self._name}] has no field {item!r}"
                                 f"{did_you_mean(item, self._values)}") from None

    def __setattr__(self, key, value):
        raise AttributeError("case sections are read-only")

    def as_dict(self) -> dict[str, Any]:
        return dict(self._values)

    def __repr__(self) -> str:
        return f"SectionValues({self._name}: {self._values})"


@dataclass
class Case:
    """A validated case with SI values per section, plus its resolved display-unit form."""

    name: str
    source: str
    base_dir: Path
    slider: Any
    sections: dict[str, SectionValues]
    display: dict[str, Any] = field(repr=False)
    #: dotted keys set by ``--set`` overrides (the origin shown for a value)
    overridden: frozenset = frozenset()
    #: dotted keys the input gives (the rest are defaults)
    given: frozenset = frozenset()
    #: values derived from the inputs that the solvers use (``derived.air``: tfc.config.physics.air_summary)
    derived: dict[str, Any] = field(default_factory=dict, repr=False)

    def __getattr__(self, item: str) -> SectionValues:
        sections = self.__dict__.get("sections", {})
        if item in sections:
            return sections[item]
        raise AttributeError(f"Case has no attribute {item!r}")

    def resolved(self) -> dict[str, Any]:
        """The fully resolved configuration in display units (defaults filled, slider explicit).

        Its ``derived`` table holds the values the solvers compute from the inputs (the air: λ, μ,
        p0, k, γ, Pr, R_g, ρ, ... with the origin of each); it is output only (ignored on input,
        where it is recomputed) and does not enter the config hash.
        """
        out = copy.deepcopy(self.display)
        if self.derived:
            out[DERIVED] = copy.deepcopy(self.derived)
        return out

    def hash(self) -> str:
        from ..jsonable import config_hash

        return config_hash(self.display)

    def si_table(self) -> list[tuple[str, Any, str]]:
        """(dotted SI name, SI value, SI unit) rows for every scalar field, for ``tfc check``."""
        rows = []
        for sec in SECTIONS:
            if sec.name in ("slider",) or sec.builder or sec.name not in self.sections:
                continue
            vals = self.sections[sec.name].as_dict()
            for f in sec.fields:
                if f.kind in ("table", "tables"):
                    continue
                unit = si_unit(f.unit) if f.unit else ""
                rows.append((f"{sec.name}.{f.name}", vals.get(f.name), unit))
        return rows


# ---------------------------------------------------------------------------------------
def builtin_case_names() -> list[str]:
    root = resources.files("tfc.builtin") / "cases"
    return sorted(p.name[:-5] for p in root.iterdir() if p.name.endswith(".toml"))


def builtin_case_path(name: str) -> Path:
    names = builtin_case_names()
    if name not in names:
        raise ConfigError([Problem("case", f"unknown built-in case {name!r}{did_you_mean(name, names)}; "
                                           f"allowed: {', '.join(names)}", name)])
    return Path(str(resources.files("tfc.builtin") / "cases" / f"{name}.toml"))


def read_case_source(source: str | Path | Mapping[str, Any]) -> tuple[dict[str, Any], str, Path]:
    """Raw case dict, a label for messages, and the directory relative paths resolve against."""
    if isinstance(source, Mapping):
        return copy.deepcopy(dict(source)), "<dict>", Path.cwd()
    s = str(source)
    if s.startswith(BUILTIN_PREFIX):
        path = builtin_case_path(s[len(BUILTIN_PREFIX):])
        return read_toml(path), s, path.parent
    path = Path(s)
    return read_toml(path), str(path), path.resolve().parent


def set_dotted(doc: dict, dotted: str, value: Any) -> None:
    parts = dotted.split(".")
    node = doc
    for p in parts[:-1]:
        nxt = node.get(p)
        if nxt is None or isinstance(nxt, str) and p == "slider":
            nxt = {} if nxt is None else {"builtin": nxt[len(BUILTIN_PREFIX):]}
            node[p] = nxt
        if not isinstance(nxt, dict):
            raise ConfigError([Problem(dotted, f"cannot set a field below {p!r}, which is not a table", value)])
        node = nxt
    node[parts[-1]] = value


def load_case(source: str | Path | Mapping[str, Any], overrides: Mapping[str, Any] | None = None,
              base_dir: str | Path | None = None) -> Case:
    """Load and validate a case from a TOML path, ``builtin:NAME`` or a dict.

    ``overrides`` maps dotted field paths (``"disk.rpm"``) to display-unit values applied before
    validation. Raises :class:`ConfigError` listing every problem found.
    """
    raw, label, root = read_case_source(source)
    if base_dir is not None:
        root = Path(base_dir)
    for dotted, value in (overrides or {}).items():
        set_dotted(raw, dotted, value)
    return validate_case(raw, label, root, overridden=frozenset(overrides or {}))


def validate_case(raw: Mapping[str, Any], label: str = "<dict>", base_dir: Path | None = None,
                  overridden: frozenset = frozenset()) -> Case:
    base_dir = Path(base_dir or Path.cwd())
    problems: list[Problem] = []
    display: dict[str, Any] = {}
    si: dict[str, SectionValues] = {}
    for key in raw:
        if key not in SECTION_BY_NAME and key != DERIVED:
            problems.append(Problem(key, f"unknown section{did_you_mean(key, SECTION_BY_NAME)}; allowed: "
                                         f"{', '.join(SECTION_BY_NAME)}", key))
    for sec in SECTIONS:
        if sec.name == "slider":
            continue
        value = raw.get(sec.name, {})
        if not isinstance(value, Mapping):
            problems.append(Problem(sec.name, f"must be a table, got {_show(value)}", value))
            value = {}
        if sec.builder:
            disp, obj = _build_section(sec, value, problems)
            display[sec.name], si[sec.name] = disp, obj
            continue
        disp, vals = _validate_section(sec, value, problems)
        display[sec.name], si[sec.name] = disp, SectionValues(sec.name, vals)
    _cross_checks(display, problems)
    slider = None
    if "slider" not in raw:
        problems.append(Problem("slider", "missing; give `slider = \"builtin:NAME\"`, a [slider] table with "
                                          "builtin, rail_file, or the native geometry"))
    else:
        slider, slider_display = _load_slider(raw["slider"], base_dir, problems)
        if slider_display is not None:
            display["slider"] = slider_display
    if slider is not None:
        _slider_checks(slider, display, problems)
    if problems:
        raise ConfigError(problems, label)
    display = {k: display[k] for k in [s.name for s in SECTIONS] if k in display}
    name = display["case"]["name"] or getattr(slider, "name", "") or Path(label).stem
    given = frozenset(f"{sec}.{key}" for sec, table in raw.items() if isinstance(table, Mapping) for key in table)
    case = Case(name=name, source=label, base_dir=base_dir, slider=slider, sections=si, display=display,
                overridden=frozenset(overridden), given=given)
    from .physics import air_summary

    try:
        case.derived = {"air": air_summary(case)}
    except ConfigError as exc:  # e.g. a humidity whose vapour pressure exceeds p0
        raise ConfigError(exc.problems, label) from None
    return case


# ---------------------------------------------------------------------------------------
def _build_section(sec: Section, value: Mapping[str, Any], problems: list[Problem]):
    """A section whose options class owns the model-dependent defaults and the rules between keys.

    The keys given are first checked against the declared fields (unknown keys, types, bounds:
    the same checks and messages as every other table); the builder then reports only what the
    declarations cannot say (a problem at a path already reported is not repeated).
    """
    n0 = len(problems)
    check_given(sec, value, problems, sec.name)
    seen = {p.path for p in problems[n0:]}
    try:
        options = resolve_ref(sec.builder)(dict(value), path=sec.name)
    except ConfigError as exc:
        problems.extend(p for p in exc.problems if p.path not in seen)
        return dict(value), None
    if len(problems) > n0:
        return dict(value), None
    resolved = options.resolved() if hasattr(options, "resolved") else dict(options.display)
    return resolved, options


def validate_table(sec: Section, value: Mapping[str, Any], problems: list[Problem] | None = None,
                   path: str | None = None) -> tuple[dict[str, Any], SectionValues]:
    """Validate one table against a :class:`Section` (workflow protocol tables, ``[dynamics]``,
    ``[two_dof]`` and their sub-tables): unknown keys with did-you-mean, types, bounds, choices.

    Returns ``(display values with defaults, SI values)``. Without ``problems`` it raises
    :class:`ConfigError`; with a list, it appends to it (a builder collecting every problem of a
    document) and returns what it could validate. ``path`` names the table in messages
    (default ``sec.name``; ``dynamics.interface`` for a sub-table).
    """
    own = problems is None
    problems = [] if own else problems
    path = path or sec.name
    if not isinstance(value, Mapping):
        problems.append(Problem(path, f"must be a table, got {_show(value)}", value))
        value = {}
    disp, vals = _validate_section(sec, value, problems, path)
    _protocol_cross_checks(sec, disp, problems)
    if own and problems:
        raise ConfigError(problems)
    return disp, SectionValues(path, vals)


def check_given(sec: Section, value: Mapping[str, Any], problems: list[Problem], path: str | None = None,
                renamed: Mapping[str, str] | None = None) -> None:
    """Check only the keys a table gives against the declared fields (no defaults, nothing
    required): unknown keys (``renamed`` maps an old name to its new one), types, bounds, choices."""
    path = path or sec.name
    known = sec.keys()
    for key, v in value.items():
        if key in known:
            _check_value(sec.field(key), v, f"{path}.{key}", problems)
        else:
            problems.append(_unknown_key(key, known, path, v, renamed))


def _protocol_cross_checks(sec: Section, d: Mapping[str, Any], problems: list[Problem]) -> None:
    """Rules between the keys of a workflow protocol table (checked before any set-up)."""
    powers, top = d.get("powers_mW"), d.get("max_power_mW")
    bad = {p.path for p in problems}
    if isinstance(powers, list) and isinstance(top, (int, float)) and f"{sec.name}.powers_mW" not in bad \
            and f"{sec.name}.max_power_mW" not in bad:
        above = [P for P in powers if P > top]
        if above:
            problems.append(Problem(f"{sec.name}.powers_mW", f"{above[0]:g} mW is above max_power_mW = {top:g} mW; "
                                    f"allowed: powers <= max_power_mW (raise max_power_mW or drop the power)",
                                    above[0]))


def validate_given(sec: Section, value: Any, problems: list[Problem], path: str | None = None,
                   renamed: Mapping[str, str] | None = None) -> tuple[dict[str, Any], dict[str, Any]]:
    """(display values, SI values by attribute name) of the keys a table gives, checked against
    :class:`Section` ``sec`` (problems appended); the keys it leaves out keep the model's own
    defaults (e.g. Table 6.2 values in SI, which a display-unit default would round)."""
    path = path or sec.name
    if not isinstance(value, Mapping):
        problems.append(Problem(path, f"must be a table, got {_show(value)}", value))
        return {}, {}
    sub: list[Problem] = []
    check_given(sec, value, sub, path, renamed)
    problems.extend(sub)
    bad = {p.path for p in sub}
    ok = {k: v for k, v in value.items() if k in sec.keys() and f"{path}.{k}" not in bad}
    disp, vals = _validate_section(Section(sec.name, "", tuple(sec.field(k) for k in ok)), ok, [], path)
    return disp, vals


def _unknown_key(key: str, known: list[str], path: str, value: Any,
                 renamed: Mapping[str, str] | None = None) -> Problem:
    if renamed and key in renamed:
        return Problem(f"{path}.{key}", f"unknown key (did you mean '{renamed[key]}'? the key was renamed to the "
                                        f"case's [interface] name); allowed: {', '.join(known)}", value)
    return Problem(f"{path}.{key}", f"unknown key{did_you_mean(key, known)}; allowed: {', '.join(known)}", value)


def _validate_section(sec: Section, value: Mapping[str, Any], problems: list[Problem], where: str | None = None):
    disp: dict[str, Any] = {}
    vals: dict[str, Any] = {}
    known = sec.keys()
    where = where or sec.name
    for key in value:
        if key not in known:
            problems.append(_unknown_key(key, known, where, value[key]))
    for f in sec.fields:
        path = f"{where}.{f.key}"
        if f.key in value:
            v, ok = _check_value(f, value[f.key], path, problems)
        elif f.default is REQUIRED:
            problems.append(Problem(path, f"is required ({_describe(f)})"))
            v, ok = None, False
        else:
            v, ok = copy.deepcopy(f.default), True
        disp[f.key] = v
        if not ok or v is None or isinstance(v, str) and f.kind == "float":   # (a word a float key takes)
            vals[f.name] = None if not ok or v is None else v
        elif f.kind in ("float", "floats") and f.unit:
            vals[f.name] = to_si(float(v), f.unit) if f.kind == "float" else [to_si(float(x), f.unit) for x in v]
        else:
            vals[f.name] = v
    return disp, vals


def _check_value(f: Field, v: Any, path: str, problems: list[Problem]) -> tuple[Any, bool]:
    def bad(msg: str) -> tuple[Any, bool]:
        problems.append(Problem(path, msg, v))
        return v, False

    if v is None and f.nullable:
        return None, True
    if f.kind == "float":
        if isinstance(v, str) and f.choices and v in f.choice_names():
            return v, True
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            words = f" or one of {', '.join(repr(c) for c in f.choice_names())}" if f.choices else ""
            return bad(f"expected a number{_unit_text(f)}{words}, got {_show(v)}")
        v = float(v)
        if not math.isfinite(v):
            return bad(f"must be finite, got {v}")
        return (v, True) if _in_bounds(f, v, path, problems) else (v, False)
    if f.kind == "int":
        if isinstance(v, bool) or not isinstance(v, int):
            return bad(f"expected an integer, got {_show(v)}")
        return (v, True) if _in_bounds(f, v, path, problems) else (v, False)
    if f.kind == "bool":
        if not isinstance(v, bool):
            return bad(f"expected true or false, got {_show(v)}")
        return v, True
    if f.kind == "str":
        if not isinstance(v, str):
            return bad(f"expected a string, got {_show(v)}")
        return v, True
    if f.kind == "choice":
        names = f.choice_names()
        if not isinstance(v, str) or v not in names:
            return bad(f"unknown value {v!r}{did_you_mean(v, names)}; allowed: {', '.join(names)}")
        return v, True
    if f.kind == "floats":
        if not isinstance(v, list) or not all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in v):
            return bad(f"expected a list of numbers{_unit_text(f)}, got {_show(v)}")
        if not v:
            return bad(f"is empty; give at least one value{_unit_text(f)}"
                       + (f" ({f.bounds_text()})" if f.bounds_text() else ""))
        bad_items = [i for i, x in enumerate(v) if not math.isfinite(float(x))]
        if bad_items:
            return bad(f"must be finite numbers, got {v[bad_items[0]]} at index {bad_items[0]}")
        ok = all([_in_bounds(f, float(x), f"{path}[{i}]", problems) for i, x in enumerate(v)])
        return [float(x) for x in v], ok
    if f.kind == "table":
        if not isinstance(v, Mapping):
            return bad(f"expected a table, got {_show(v)}")
        return dict(v), True
    if f.kind == "any":   # checked by its own reader (sweep files)
        return v, True
    if f.kind == "tables":
        if not isinstance(v, list) or not all(isinstance(x, Mapping) for x in v):
            return bad(f"expected a list of tables, got {_show(v)}")
        return [dict(x) for x in v], True
    raise TypeError(f"schema kind {f.kind!r}")  # programming error in the schema


def _in_bounds(f: Field, v: float, path: str, problems: list[Problem]) -> bool:
    lo_bad = f.min is not None and (v <= f.min if f.min_exclusive else v < f.min)
    hi_bad = f.max is not None and (v >= f.max if f.max_exclusive else v > f.max)
    if lo_bad or hi_bad:
        problems.append(Problem(path, f"{v:g}{_unit_text(f, ' ')} is out of range; allowed: {f.bounds_text()}", v))
        return False
    return True


def _cross_checks(d: dict[str, Any], problems: list[Problem]) -> None:
    from .physics import CUSTOM_AIR_KEYS

    air = d.get("air", {})
    kind = air.get("properties")
    if kind in ("standard", "table-7.3"):
        bad = {p.path for p in problems}
        for key in CUSTOM_AIR_KEYS:
            if air.get(key) is not None and f"air.{key}" not in bad:
                problems.append(Problem(f"air.{key}", f"is used only with properties = \"custom\"; {kind} air "
                                        "computes it from temperature_C, p0 and humidity_percent (tfc check shows "
                                        "the value); remove the key or set air.properties = \"custom\"", air[key]))
    elif kind == "custom" and isinstance(air.get("humidity_percent"), (int, float)) and air["humidity_percent"] > 0:
        problems.append(Problem("air.humidity_percent", "applies to standard and table-7.3 air; custom air takes "
                                "its mean free path and viscosity as given (set humidity_percent = 0)",
                                air["humidity_percent"]))
    if air.get("p0_Pa") is not None and isinstance(air.get("altitude_m"), (int, float)) and air["altitude_m"] != 0:
        problems.append(Problem("air.p0_Pa", f"give either p0_Pa or altitude_m (= {air['altitude_m']:g} m, which "
                                "sets p0 from the ISA atmosphere), not both", air["p0_Pa"]))
    if air.get("properties") == "table-7.3" and isinstance(air.get("temperature_C"), (int, float)) \
            and not 0.0 <= air["temperature_C"] <= 75.0:
        problems.append(Problem("air.temperature_C", f"{air['temperature_C']:g} C is outside spec Table 7.3; "
                                "allowed with properties = \"table-7.3\": 0 to 75 C", air["temperature_C"]))
    susp = d.get("suspension", {})
    if susp.get("use_stiffness") is True and not (susp.get("pitch_stiffness_uNm_rad") or susp.get("roll_stiffness_uNm_rad")):
        problems.append(Problem("suspension.use_stiffness", "is true but pitch_stiffness_uNm_rad and "
                                "roll_stiffness_uNm_rad are both 0; give the suspension stiffness", True))


    coupling = d.get("coupling", {})
    for key in ("window_x", "window_y"):
        w = coupling.get(key)
        if isinstance(w, list) and (len(w) != 2 or not w[0] < w[1]):
            problems.append(Problem(f"coupling.{key}", f"must be [from, to] with from < to, got {w}", w))


def _slider_checks(slider: Any, d: dict[str, Any], problems: list[Problem]) -> None:
    """Checks that need both the slider and other sections (load point inside the outline)."""
    susp = d.get("suspension", {})
    L, W = slider.length, slider.width
    for key, half, what in (("offset_x_mm", L / 2, "half the slider length"), ("offset_y_mm", W / 2, "half the slider width")):
        v = susp.get(key)
        if isinstance(v, (int, float)) and abs(v) * 1e-3 >= half:
            problems.append(Problem(f"suspension.{key}", f"{v:g} mm puts the load point outside the slider; "
                                    f"allowed: |{key}| < {half * 1e3:g} mm ({what})", v))


def _load_slider(value: Any, base_dir: Path, problems: list[Problem]):
    """Build the slider geometry; returns (SliderGeometry | None, resolved display dict | None)."""
    from ..geometry import builtin_sliders, cml
    from ..geometry.slider import SliderGeometry

    n0 = len(problems)
    if isinstance(value, str):
        if not value.startswith(BUILTIN_PREFIX):
            problems.append(Problem("slider", f"a string must be 'builtin:NAME', got {value!r}; use "
                                              f"[slider] rail_file = ... for a CML rail.dat", value))
            return None, None
        value = {"builtin": value[len(BUILTIN_PREFIX):]}
    if not isinstance(value, Mapping):
        problems.append(Problem("slider", f"must be 'builtin:NAME' or a table, got {_show(value)}", value))
        return None, None
    modes = [k for k in ("builtin", "rail_file") if k in value]
    native = [k for k in value if k not in ("builtin", "params", "rail_file")]
    if len(modes) + bool(native) != 1:
        what = modes + (["native geometry keys (" + ", ".join(native[:3]) + ")"] if native else [])
        problems.append(Problem("slider", "give exactly one of builtin, rail_file or the native geometry; got "
                                          + (" and ".join(what) if what else "none of them")))
        return None, None
    if "params" in value and "builtin" not in value:
        problems.append(Problem("slider.params", "only applies with slider.builtin", value["params"]))
    try:
        if "builtin" in value:
            params = value.get("params") or {}
            if not isinstance(params, Mapping):
                problems.append(Problem("slider.params", f"expected a table, got {_show(params)}", params))
                return None, None
            slider = builtin_sliders.builtin_slider(value["builtin"], dict(params))
        elif "rail_file" in value:
            path = Path(value["rail_file"])
            slider = cml.read_rail_dat(path if path.is_absolute() else base_dir / path)
        else:
            slider = SliderGeometry.from_dict(dict(value), path="slider")
    except ConfigError as exc:
        problems.extend(exc.problems)
        return None, None
    except TfcError as exc:  # an unreadable rail.dat
        problems.append(Problem("slider.rail_file", str(exc), value.get("rail_file")))
        return None, None
    if len(problems) > n0:
        return None, None
    return slider, slider.to_dict()


def _describe(f: Field) -> str:
    if f.kind == "choice":
        return "one of " + ", ".join(f.choice_names())
    text = {"float": "a number", "int": "an integer", "bool": "true/false", "str": "a string",
            "floats": "a list of numbers", "table": "a table", "tables": "a list of tables",
            "any": "a value"}[f.kind]
    b = f.bounds_text()
    return text + _unit_text(f) + (f", {b}" if b else "")


def _unit_text(f: Field, sep: str = " in ") -> str:
    return f"{sep}{f.unit}" if f.unit else ""


def _show(v: Any) -> str:
    return f"{v!r} ({type(v).__name__})"
