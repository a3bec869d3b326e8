"""Sweep files: reading, validation and expansion into cases.

A sweep file is TOML (reference: ``docs/sweeps.md``)::

    name = "rpm-and-heat"                 # optional
    base = "touchdown.toml"               # a workflow TOML, relative to this file ...
    # [base]                              # ... or an inline workflow table
    # workflow = "touchdown"
    # case = "builtin:pico"

    [sweep]
    imports = ["mypkg.workflows", "plugins/wf.py"]   # optional, imported in every worker

    [[sweep.axes]]                        # one product dimension per axis
    field = "case.disk.rpm"
    values = [5400, 7200, 10000]

    [[sweep.zip]]                         # fields that vary together: one product dimension
    axes = [{ field = "case.heat.model", values = ["a", "b"] },
            { field = "touchdown.powers_mW", values = [[0, 10], [0, 20]] }]

The cases are the cartesian product of the dimensions (the ``[[sweep.axes]]`` in file order,
then the ``[[sweep.zip]]`` groups in file order; the last dimension varies fastest). Each case
is the base workflow document with the case's values applied by
:func:`tfc.workflows.base.apply_overrides`.
"""
from __future__ import annotations

import copy
import itertools
import json
import logging
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

from ..config.loader import check_given
from ..config.schema import ON_FAILURE, Field as _F, Section as _Section
from ..toml_io import read_toml
from ..errors import ConfigError, Problem
from ..io.inputs import content_hash
from ..registry import did_you_mean
from ..workflows.base import apply_overrides, check_workflow_doc, load_workflow
from ..workflows.plugins import import_plugins, load_builtin_workflows, resolve_import

log = logging.getLogger(__name__)

#: the tables of a sweep file, declared once (docs/configuration.md; this module checks them)
SWEEP_FILE = _Section("sweep file", "A sweep file (`tfc sweep FILE`, docs/sweeps.md): a base workflow and the "
                      "fields it varies; `tfc check FILE` dry-validates every case.", (
    _F("name", "str", None, "Name of the sweep (default: the file name).", nullable=True),
    _F("description", "str", None, "Free text.", nullable=True),
    _F("base", "any", None, "The workflow: a workflow TOML (relative to the sweep file) or an "
       "inline workflow table.", nullable=True),
    _F("sweep", "table", None, "`[sweep]`.", nullable=True),
))
SWEEP_TABLE = _Section("sweep", "The swept dimensions and the sweep's settings.", (
    _F("axes", "tables", None, "`[[sweep.axes]]`: one product dimension each.", nullable=True),
    _F("zip", "tables", None, "`[[sweep.zip]]`: axes of equal length stepped together.", nullable=True),
    _F("imports", "any", None, "Module names or `.py` files (relative to the sweep file) registering extra "
       "workflows, imported in the sweep process and every worker.", nullable=True),
    _F("cache", "str", None, "Case cache directory (default `<out>/sweep-cache`; `--cache DIR` overrides).",
       nullable=True),
    _F("plots", "any", True, "Which headline results get a comparison plot: true (every numeric one, at most "
       "24), false, or a list of names."),
    _F("name", "str", None, "Name of the sweep.", nullable=True),
    _F("description", "str", None, "Free text.", nullable=True),
    _F("on_failure", "choice", "record", "What a failed case does: `record` marks it in the table (status, "
       "error) and the sweep goes on (the summary states how many failed), `error` stops the sweep at the "
       "first failed case with its error, after writing the table of the cases that finished.",
       choices=ON_FAILURE.choices),
))
SWEEP_AXIS = _Section("sweep.axes", "One swept field.", (
    _F("field", "str", None, "Dotted path as `apply_overrides` takes it: `case.<section>.<key>` (a case field "
       "through the workflow's [overrides]) or `<kind>.<key>` (a protocol field)."),
    _F("values", "any", None, "A non-empty list of values (any TOML values).", nullable=True),
    _F("linspace", "floats", None, "[start, stop, n] instead of values.", nullable=True),
    _F("label", "str", None, "Column name in the sweep table (default: the field).", nullable=True),
))
SWEEP_ZIP = _Section("sweep.zip", "Fields that vary together (one product dimension).", (
    _F("axes", "tables", None, "Axis tables of equal length."),
    _F("label", "str", None, "Name of the group (default: the labels joined with \"+\").", nullable=True),
))
SWEEP_SECTIONS = (SWEEP_FILE, SWEEP_TABLE, SWEEP_AXIS, SWEEP_ZIP)
TOP_KEYS = tuple(SWEEP_FILE.keys())
SWEEP_KEYS = tuple(SWEEP_TABLE.keys())
AXIS_KEYS = tuple(SWEEP_AXIS.keys())
ZIP_KEYS = tuple(SWEEP_ZIP.keys())
#: Top-level workflow-document keys an axis may never change.
FROZEN_FIELDS = ("workflow",)


@dataclass(frozen=True)
class Axis:
    """One swept field: its dotted path (as accepted by ``apply_overrides``) and its values."""

    field: str
    values: tuple
    label: str

    def __len__(self) -> int:
        return len(self.values)


@dataclass(frozen=True)
class Dimension:
    """One factor of the cartesian product: a single axis or a zipped group of equal length."""

    axes: tuple[Axis, ...]
    label: str

    def __len__(self) -> int:
        return len(self.axes[0])


@dataclass
class SweepPoint:
    """One point of a sweep: its id, index per dimension, the overrides and the resolved document."""

    case_id: str
    index: tuple[int, ...]
    values: dict[str, Any]          # field -> value
    doc: dict[str, Any]             # the full workflow document after overrides
    config_hash: str


@dataclass
class SweepSpec:
    """A validated sweep: the base workflow, the product dimensions and the plugin imports."""

    name: str
    description: str
    base: dict[str, Any]
    base_dir: Path
    base_source: str
    dimensions: list[Dimension]
    imports: list[str] = field(default_factory=list)
    cache: Path | None = None
    plots: bool | list[str] = True
    source: str | None = None
    on_failure: str = "record"

    @property
    def axes(self) -> list[Axis]:
        """All axes in dimension order (zipped axes side by side)."""
        return [a for d in self.dimensions for a in d.axes]

    @property
    def n_cases(self) -> int:
        return math.prod(len(d) for d in self.dimensions) if self.dimensions else 1

    def resolved(self) -> dict[str, Any]:
        """The sweep as a plain dict (the sweep run record's configuration)."""
        return {
            "name": self.name,
            "description": self.description,
            "base_source": self.base_source,
            "base": copy.deepcopy(self.base),
            "sweep": {
                "imports": list(self.imports),
                "on_failure": self.on_failure,
                "dimensions": [
                    {"label": d.label,
                     "axes": [{"field": a.field, "label": a.label, "values": list(a.values)}
                              for a in d.axes]}
                    for d in self.dimensions],
            },
        }

    def hash(self) -> str:
        """Hash of the sweep and of the content of every file it references."""
        return content_hash(self.resolved(), self.base_dir)[0]

    def cases(self) -> list[SweepPoint]:
        """Expand the product into cases (last dimension fastest), ids ``c0000``, ``c0001``, ..."""
        ranges = [range(len(d)) for d in self.dimensions]
        width = max(4, len(str(self.n_cases - 1)))
        out: list[SweepPoint] = []
        for n, index in enumerate(itertools.product(*ranges)):
            values: dict[str, Any] = {}
            for d, i in zip(self.dimensions, index):
                for a in d.axes:
                    values[a.field] = copy.deepcopy(a.values[i])
            doc = apply_overrides(self.base, values)
            # the content of referenced files (case TOML, rail.dat, ...) is part of the key, so an
            # edited input is recomputed instead of served from the cache
            out.append(SweepPoint(f"c{n:0{width}d}", tuple(index), values, doc, content_hash(doc, self.base_dir)[0]))
        return out


# ---- loading ----------------------------------------------------------------------------------

def load_sweep(source: str | Path | Mapping[str, Any], base_dir: str | Path | None = None,
               ) -> SweepSpec:
    """Read and validate a sweep file (or an already parsed document).

    Parameters
    ----------
    source
        Path of a sweep TOML, or its parsed document as a mapping.
    base_dir
        Directory that relative paths in a mapping ``source`` are resolved against (default:
        the current directory). For a file, its own directory is used.

    Returns
    -------
    SweepSpec
        The validated sweep; every problem found is reported together in one
        :class:`~tfc.errors.ConfigError` whose paths name the offending field
        (``sweep.axes[1].values``, ``base.workflow``, ...).
    """
    if isinstance(source, Mapping):
        doc = copy.deepcopy(dict(source))
        sdir = Path(base_dir).resolve() if base_dir is not None else Path.cwd()
        src = None
    else:
        path = Path(source)
        doc = read_toml(path)
        sdir = path.resolve().parent
        src = str(path)
    return _parse(doc, sdir, src)


def _parse(doc: dict[str, Any], sdir: Path, src: str | None) -> SweepSpec:
    problems: list[Problem] = []

    def bad(path: str, msg: str, value: Any = None) -> None:
        problems.append(Problem(path, msg, value))

    for key in doc:
        if key == "workflow":
            bad(key, "this is a workflow document, not a sweep file: a sweep names its workflow "
                     "with base = \"workflow.toml\" (or an inline [base] table) and adds "
                     "[[sweep.axes]]", doc[key])
        elif key not in TOP_KEYS:
            bad(key, f"unknown top-level key {key!r}{did_you_mean(key, TOP_KEYS)}; "
                     f"allowed: {', '.join(TOP_KEYS)}", key)
    sweep = doc.get("sweep", {})
    if not isinstance(sweep, dict):
        bad("sweep", f"must be a table, got {type(sweep).__name__}", sweep)
        sweep = {}
    for key in sweep:
        if key not in SWEEP_KEYS:
            bad(f"sweep.{key}", f"unknown key {key!r}{did_you_mean(key, SWEEP_KEYS)}; "
                                f"allowed: {', '.join(SWEEP_KEYS)}", key)

    # the built-in workflows and plugin modules first: they register the base workflow's kind
    load_builtin_workflows()
    imports: list[str] = []
    raw_imports = sweep.get("imports", [])
    if not isinstance(raw_imports, list):
        bad("sweep.imports", "must be a list of module names or .py file paths", raw_imports)
        raw_imports = []
    for i, item in enumerate(raw_imports):
        p = f"sweep.imports[{i}]"
        if not isinstance(item, str) or not item.strip():
            bad(p, "must be a module name (mypkg.mod) or a .py file path", item)
            continue
        spec = resolve_import(item, sdir)
        try:
            import_plugins([spec])
        except FileNotFoundError:
            bad(p, f"no such file {spec!r}", item)
            continue
        except Exception as exc:  # any import failure is a configuration problem here
            bad(p, f"cannot import {item!r}: {type(exc).__name__}: {exc}", item)
            continue
        imports.append(spec)

    base, base_dir, base_source = _parse_base(doc.get("base"), sdir, bad)

    dims: list[Dimension] = []
    raw_axes = sweep.get("axes", [])
    if not isinstance(raw_axes, list):
        bad("sweep.axes", "must be an array of tables ([[sweep.axes]] with field and values)",
            raw_axes)
        raw_axes = []
    for i, ax in enumerate(raw_axes):
        a = _parse_axis(ax, f"sweep.axes[{i}]", bad)
        if a is not None:
            dims.append(Dimension((a,), a.label))
    raw_zip = sweep.get("zip", [])
    if not isinstance(raw_zip, list):
        bad("sweep.zip", "must be an array of tables ([[sweep.zip]] with axes = [...])", raw_zip)
        raw_zip = []
    for i, grp in enumerate(raw_zip):
        gp = f"sweep.zip[{i}]"
        if not isinstance(grp, dict):
            bad(gp, "must be a table with axes = [{field = ..., values = [...]}, ...]", grp)
            continue
        for key in grp:
            if key not in ZIP_KEYS:
                bad(f"{gp}.{key}", f"unknown key {key!r}{did_you_mean(key, ZIP_KEYS)}; "
                                   f"allowed: {', '.join(ZIP_KEYS)}", key)
        members = grp.get("axes")
        if not isinstance(members, list) or not members:
            bad(f"{gp}.axes", "missing or empty; give a list of {field = ..., values = [...]}",
                members)
            continue
        axes = [_parse_axis(m, f"{gp}.axes[{j}]", bad) for j, m in enumerate(members)]
        if any(a is None for a in axes):
            continue
        lengths = [len(a) for a in axes]
        if len(set(lengths)) > 1:
            bad(f"{gp}.axes", "zipped axes need equal numbers of values, got "
                              + ", ".join(f"{a.field}: {len(a)}" for a in axes), lengths)
            continue
        label = grp.get("label", "+".join(a.label for a in axes))
        if not isinstance(label, str):
            bad(f"{gp}.label", "must be a string", label)
            continue
        dims.append(Dimension(tuple(axes), label))
    if not raw_axes and not raw_zip:
        bad("sweep.axes", "the sweep has no axes: add [[sweep.axes]] (field, values) or "
                          "[[sweep.zip]] groups")

    # fields: unique, allowed roots, and applicable to the base document
    seen: dict[str, str] = {}
    labels: dict[str, str] = {}
    for where, ax in _raw_axis_entries(raw_axes, raw_zip):
        fld, label = ax.get("field"), ax.get("label", ax.get("field"))
        if isinstance(fld, str):
            if fld in seen:
                bad(f"{where}.field", f"field {fld!r} is swept twice (also at {seen[fld]})", fld)
            seen.setdefault(fld, where)
        if isinstance(label, str):
            if label in labels and labels[label] != fld:
                bad(f"{where}.label", f"column label {label!r} is already used by "
                                      f"{labels[label]!r}", label)
            labels.setdefault(label, fld)
    if base is not None:
        kind = base.get("workflow")
        roots = {"case", "overrides", "description", "name"}
        if isinstance(kind, str):
            roots |= {kind, kind.replace("-", "_")}
        good: list[Axis] = []          # axes whose field root is fine: checked further
        for a in (a for d in dims for a in d.axes):
            root = a.field.split(".")[0]
            where = _axis_path(raw_axes, raw_zip, a.field)
            if root in FROZEN_FIELDS:
                bad(where, f"{a.field!r} cannot be swept (one sweep runs one workflow kind)",
                    a.field)
            elif root not in roots:
                bad(where, f"unknown field root {root!r} in {a.field!r}"
                           f"{did_you_mean(root, sorted(roots))}; allowed roots: "
                           f"{', '.join(sorted(roots))}", a.field)
            elif root in ("case", "overrides") and "." not in a.field:
                bad(where, f"{a.field!r} names no case field; use e.g. 'case.disk.rpm'", a.field)
            else:
                good.append(a)
        for a in good:
            try:
                check_workflow_doc(apply_overrides(base, {a.field: a.values[0]}))
            except ConfigError as exc:
                where = _axis_path(raw_axes, raw_zip, a.field)
                for p in exc.problems:
                    bad(where, f"{a.field!r}: {p}", a.field)
        _preflight_case_fields(base, [a for a in good if a.field.split(".")[0]
                                      in ("case", "overrides")], raw_axes, raw_zip, bad)
        _preflight_protocol_fields(base, base_dir, [a for a in good if a.field.split(".")[0]
                                                    not in ("case", "overrides")], raw_axes, raw_zip, bad)

    cache = sweep.get("cache")
    cache_path: Path | None = None
    if cache is not None:
        if not isinstance(cache, str) or not cache:
            bad("sweep.cache", "must be a directory path (relative to the sweep file)", cache)
        else:
            cache_path = (sdir / cache).resolve()
    check_given(SWEEP_TABLE, {k: sweep[k] for k in ("on_failure",) if k in sweep}, problems, "sweep")
    plots = sweep.get("plots", True)
    if not (isinstance(plots, bool) or (isinstance(plots, list)
                                         and all(isinstance(p, str) for p in plots))):
        bad("sweep.plots", "must be true, false or a list of headline column names", plots)
    name = doc.get("name", sweep.get("name", Path(src).stem if src else "sweep"))
    descr = doc.get("description", sweep.get("description", ""))
    for key, val in (("name", name), ("description", descr)):
        if not isinstance(val, str):
            bad(key, "must be a string", val)
    if problems:
        raise ConfigError(problems, src)
    assert base is not None and base_dir is not None
    return SweepSpec(name=name, description=descr, base=base, base_dir=base_dir,
                     base_source=base_source, dimensions=dims, imports=imports, cache=cache_path,
                     plots=plots, source=src, on_failure=sweep.get("on_failure", "record"))


def _parse_base(raw: Any, sdir: Path, bad) -> tuple[dict | None, Path | None, str]:
    if raw is None:
        bad("base", "missing: give a workflow TOML path (base = \"touchdown.toml\") or an "
                    "inline [base] workflow table")
        return None, None, ""
    if isinstance(raw, str):
        path = (sdir / raw).resolve()
        if not path.is_file():
            bad("base", f"no such workflow file {raw!r} (looked for {path})", raw)
            return None, None, raw
        try:
            doc, bdir = load_workflow(path)
        except ConfigError as exc:
            for p in exc.problems:
                bad(f"base({raw}).{p.path}", p.message, p.value)
            return None, None, raw
        return _absolute_case(doc, bdir), bdir, str(path)
    if isinstance(raw, dict):
        try:
            check_workflow_doc(raw)
        except ConfigError as exc:
            for p in exc.problems:
                bad(f"base.{p.path}", p.message, p.value)
            return None, None, "inline"
        return _absolute_case(copy.deepcopy(raw), sdir), sdir, "inline"
    bad("base", f"must be a file path or a table, got {type(raw).__name__}", raw)
    return None, None, ""


def _absolute_case(doc: dict[str, Any], base_dir: Path) -> dict[str, Any]:
    """Make a relative ``case = "file.toml"`` absolute, so the document (and its hash) is
    self-contained: two sweeps pointing at different files never share a cache entry."""
    case = doc.get("case")
    if isinstance(case, str) and not case.startswith("builtin:"):
        doc["case"] = str((base_dir / case).resolve())
    return doc


def _parse_axis(raw: Any, path: str, bad) -> Axis | None:
    if not isinstance(raw, dict):
        bad(path, "must be a table with field = \"dotted.path\" and values = [...]", raw)
        return None
    ok = True
    for key in raw:
        if key not in AXIS_KEYS:
            bad(f"{path}.{key}", f"unknown key {key!r}{did_you_mean(key, AXIS_KEYS)}; "
                                 f"allowed: {', '.join(AXIS_KEYS)}", key)
            ok = False
    fld = raw.get("field")
    if not isinstance(fld, str) or not fld or any(not part for part in fld.split(".")):
        bad(f"{path}.field", "missing or not a dotted field path such as 'case.disk.rpm'", fld)
        ok = False
    values: list | None = None
    if "values" in raw and "linspace" in raw:
        bad(path, "give either values or linspace, not both")
        ok = False
    elif "values" in raw:
        values = raw["values"]
        if not isinstance(values, list) or not values:
            bad(f"{path}.values", "must be a non-empty list", values)
            ok = False
    elif "linspace" in raw:
        ls = raw["linspace"]
        if (not isinstance(ls, list) or len(ls) != 3
                or not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in ls)
                or not isinstance(ls[2], int) or ls[2] < 1):
            bad(f"{path}.linspace", "must be [start, stop, n] with an integer n >= 1", ls)
            ok = False
        else:
            a, b, n = float(ls[0]), float(ls[1]), int(ls[2])
            values = [a] if n == 1 else [a + (b - a) * k / (n - 1) for k in range(n)]
    else:
        bad(f"{path}.values", "missing: give values = [...] (or linspace = [start, stop, n])")
        ok = False
    label = raw.get("label", fld)
    if not isinstance(label, str) or not label:
        bad(f"{path}.label", "must be a non-empty string (the table column name)", label)
        ok = False
    if not ok:
        return None
    return Axis(fld, tuple(values), label)


def _raw_axis_entries(raw_axes: list, raw_zip: list) -> list[tuple[str, dict]]:
    out = [(f"sweep.axes[{i}]", ax) for i, ax in enumerate(raw_axes) if isinstance(ax, dict)]
    for i, grp in enumerate(raw_zip):
        members = grp.get("axes", []) if isinstance(grp, dict) else []
        for j, ax in enumerate(members if isinstance(members, list) else []):
            if isinstance(ax, dict):
                out.append((f"sweep.zip[{i}].axes[{j}]", ax))
    return out


def _axis_path(raw_axes: list, raw_zip: list, fld: str) -> str:
    for i, ax in enumerate(raw_axes):
        if isinstance(ax, dict) and ax.get("field") == fld:
            return f"sweep.axes[{i}].field"
    for i, grp in enumerate(raw_zip):
        for j, ax in enumerate(grp.get("axes", []) if isinstance(grp, dict) else []):
            if isinstance(ax, dict) and ax.get("field") == fld:
                return f"sweep.zip[{i}].axes[{j}].field"
    return fld


def _preflight_case_fields(base: dict, case_axes: list[Axis], raw_axes: list, raw_zip: list,
                           bad) -> None:
    """Check each swept case field value once with ``tfc.config.load_case``, when available.

    A typo such as ``case.disk.rpmm`` is then reported before any case runs, instead of as
    one failed case per row. Combinations of values are checked when the cases run.
    """
    source = base.get("case")
    if not case_axes or source is None:
        return
    try:
        from ..config import load_case
    except ImportError:
        log.debug("tfc.config.load_case not available: case fields are checked when cases run")
        return
    common = dict(base.get("overrides") or {})
    try:
        load_case(source, overrides=common)
    except ConfigError as exc:
        for p in exc.problems:
            bad(f"base.case: {p.path}", p.message, p.value)
        return
    except Exception as exc:  # not a configuration problem: let the cases run and report it
        log.warning("could not pre-check the case fields (%s: %s); they are checked when the "
                    "cases run", type(exc).__name__, exc)
        return
    for a in case_axes:
        key = a.field.split(".", 1)[1]
        where = _axis_path(raw_axes, raw_zip, a.field).rsplit(".", 1)[0]
        for k, v in enumerate(a.values):
            try:
                load_case(source, overrides={**common, key: v})
            except ConfigError as exc:
                for p in exc.problems:
                    bad(f"{where}.values[{k}]", f"{a.field} = {v!r}: {p}", v)
                break  # one bad value per axis is enough to show the problem
            except Exception as exc:  # noqa: BLE001 - reported when the case runs
                log.warning("pre-check of %s = %r: %s: %s", a.field, v, type(exc).__name__, exc)
                break


def _preflight_protocol_fields(base: dict, base_dir: Path | None, axes: list[Axis], raw_axes: list,
                               raw_zip: list, bad) -> None:
    """Check the base protocol table and every swept protocol value (``touchdown.powers_mW``...)
    with the workflow's own validator, so a key typo or an out-of-range value is reported before
    any case runs (:func:`tfc.workflows.validate.validate_protocol`)."""
    from ..workflows.validate import validate_protocol

    try:
        validate_protocol(base, base_dir or Path.cwd())
    except ConfigError as exc:
        for p in exc.problems:
            bad(f"base.{p.path}", p.message, p.value)
        return
    except Exception as exc:  # noqa: BLE001 - a plugin workflow's own failure: reported when it runs
        log.warning("could not pre-check the protocol (%s: %s)", type(exc).__name__, exc)
        return
    for a in axes:
        where = _axis_path(raw_axes, raw_zip, a.field).rsplit(".", 1)[0]
        for k, v in enumerate(a.values):
            try:
                validate_protocol(apply_overrides(base, {a.field: v}), base_dir or Path.cwd())
            except ConfigError as exc:
                for p in exc.problems:
                    bad(f"{where}.values[{k}]" if p.path.split("[")[0] == a.field else where,
                        f"{a.field} = {v!r}: {p}", v)
                break  # one bad value per axis is enough to show the problem
            except Exception as exc:  # noqa: BLE001
                log.warning("pre-check of %s = %r: %s: %s", a.field, v, type(exc).__name__, exc)
                break


def value_text(v: Any) -> Any:
    """An axis value as a table cell: scalars as they are, lists/tables as compact JSON."""
    if v is None or isinstance(v, (bool, int, float, str)):
        return v
    return json.dumps(v, sort_keys=True, separators=(",", ":"), default=str)


__all__ = ["Axis", "Dimension", "SweepPoint", "SweepSpec", "load_sweep", "value_text"]
