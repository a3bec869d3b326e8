"""The flat Python API: load a case, run any job, get a result with arrays, a summary and a plot.

::

    import tfc
    r = tfc.touchdown("builtin:femto-tfc", powers_mW=[0, 20, 40, 60])
    print(r.summary()["touchdown_power_mW"])
    r.arrays["fh_transducer_nm"]          # one value per power (numpy array)
    r.plot()                              # a matplotlib Figure

Every job function builds a workflow document (``workflow = KIND``, the case, ``[overrides]`` and
the ``[KIND]`` table from the keyword arguments, in the keys' display units) and hands it to
:func:`tfc.workflows.base.run_workflow`: the same validation, run record and numbers as
``tfc KIND`` on the command line. ``case`` is ``"builtin:NAME"``, a case file path, a case table
(dict) or a :class:`~tfc.config.loader.Case` from :func:`load_case`; ``overrides`` maps dotted
case fields to values (``{"solver.grid_nx": 65}``); ``out`` is the folder the run record goes in
(default ``results/``).

The dynamics job is :func:`tfc.api.dynamics` (``tfc.dynamics`` is the dynamics package).
"""
from __future__ import annotations

import csv
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from .config.loader import Case, load_case

__all__ = ["Result", "load_case", "run_workflow", "touchdown", "compare_heat_models", "export_protrusion",
           "ambient_sweep", "static", "thermal", "contact_curves", "dynamics", "two_dof", "fit_body",
           "heater_response", "dynamic_touchdown"]

#: the table a job's :attr:`Result.arrays` reads (CSV columns or NPZ arrays of the run record)
MAIN_TABLE = {
    "touchdown": "touchdown.csv", "compare-heat-models": "comparison.csv", "export-protrusion": "summary.csv",
    "ambient-sweep": "ambient_sweep.csv", "static": "fields.npz", "thermal": "protrusion.npz",
    "contact-curves": "contact_curves.csv", "two-dof": "history.csv", "dynamics": "history.csv",
    "fit-body": "fit_history.csv", "heater-response": "history.csv", "dynamic-touchdown": "observables.csv",
}
#: what :meth:`Result.plot` draws: (x column, y columns, column that splits the curves)
PLOTS: dict[str, tuple[str, tuple[str, ...], str | None]] = {
    "touchdown": ("power_mW", ("fh_transducer_nm", "min_spacing_nm"), None),
    "export-protrusion": ("power_mW", ("fh_transducer_nm", "min_spacing_nm"), None),
    "compare-heat-models": ("power_mW", ("fh_transducer_nm",), "model"),
    "ambient-sweep": ("ambient_C", ("fh_transducer_nm",), "power_mW"),
}


@dataclass
class Result:
    """The outcome of one job: its run record and headline results (display units).

    ``arrays`` holds the columns of the job's main table (``touchdown.csv``, ...) or the arrays of
    its field file (``fields.npz``) as numpy arrays; :meth:`summary` the headline scalars;
    :meth:`plot` a figure of the main curve.
    """

    kind: str
    run_dir: Path
    headline: dict[str, Any] = field(default_factory=dict)

    def summary(self) -> dict[str, Any]:
        """The headline results without the per-row tables and settings (``run_dir`` first)."""
        return {"run_dir": str(self.run_dir),
                **{k: v for k, v in self.headline.items() if k not in ("rows", "settings")}}

    @property
    def arrays(self) -> dict[str, np.ndarray]:
        """Columns (or fields) of the main table of the run record, by name."""
        name = MAIN_TABLE.get(self.kind)
        path = self.run_dir / name if name else None
        if path is None or not path.is_file():
            return {}
        if path.suffix == ".npz":
            with np.load(path) as z:
                return {k: z[k] for k in z.files}
        return read_columns(path)

    def plot(self, ax: Any = None) -> Any:
        """A matplotlib figure of the job's main curve (or of its first field map); returns the Figure."""
        from matplotlib.figure import Figure

        if ax is None:
            fig = Figure(figsize=(7.0, 4.5))
            ax = fig.add_subplot(1, 1, 1)
        else:
            fig = ax.figure
        data = self.arrays
        x, ys, split = PLOTS.get(self.kind, (None, (), None))
        maps = [k for k, v in data.items() if getattr(v, "ndim", 0) == 2]
        if x is None and maps:   # a field on the ABS grid (x_m, y_m)
            f = data[maps[0]]
            gx, gy = data.get("x_m"), data.get("y_m")
            if gx is not None and gy is not None and f.shape == (gx.size, gy.size):
                im = ax.pcolormesh(gx * 1e3, gy * 1e3, f.T, shading="auto")
                ax.set_xlabel("x (mm, toward the trailing edge)")
                ax.set_ylabel("y (mm)")
                ax.set_aspect("equal")
            else:
                im = ax.imshow(f.T, origin="lower", aspect="auto")
            fig.colorbar(im, ax=ax, label=maps[0])
            ax.set_title(f"{self.kind}: {maps[0]}")
            return fig
        numeric = [k for k, v in data.items() if v.dtype.kind == "f"]
        if x is None:
            if not numeric:
                raise ValueError(f"{self.kind}: no numeric table in {self.run_dir} to plot")
            x, ys = numeric[0], tuple(numeric[1:4])
        groups = [None] if split is None or split not in data else list(dict.fromkeys(data[split]))
        for g in groups:
            sel = slice(None) if g is None else data[split] == g
            for y in ys:
                if y in data:
                    label = y if g is None else f"{g}: {y}"
                    ax.plot(data[x][sel], data[y][sel], "o-", label=label)
        ax.set_xlabel(x)
        ax.legend()
        ax.grid(alpha=0.3)
        ax.set_title(str(self.run_dir.name))
        return fig

    def __repr__(self) -> str:
        head = ", ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}"
                         for k, v in list(self.summary().items())[1:8] if isinstance(v, (int, float, str)))
        return f"Result({self.kind}: {head})"


def read_columns(path: str | Path) -> dict[str, np.ndarray]:
    """A CSV table of a run record as ``{column: array}``: numbers as floats (an empty cell is NaN),
    any other column as strings."""
    with open(path, newline="", encoding="utf-8") as fh:
        reader = csv.reader(fh)
        header = next(reader)
        rows = list(reader)
    out: dict[str, np.ndarray] = {}
    for i, name in enumerate(header):
        cells = [r[i] if i < len(r) else "" for r in rows]
        try:
            out[name] = np.array([float(c) if c != "" else np.nan for c in cells])
        except ValueError:
            out[name] = np.array(cells, dtype=object)
    return out


def run_workflow(workflow: str | Path | Mapping[str, Any], *, overrides: Mapping[str, Any] | None = None,
                 out: str | Path | None = None) -> Result:
    """Run a workflow file (path) or document (dict); ``overrides`` are dotted fields as ``--set``
    takes them (``{"touchdown.powers_mW": [0, 20], "case.solver.grid_nx": 65}``)."""
    from .workflows.base import apply_overrides, load_workflow, run_workflow as run

    if isinstance(workflow, Mapping):
        doc, base_dir = dict(workflow), Path.cwd()
    else:
        doc, base_dir = load_workflow(workflow)
    if overrides:
        doc = apply_overrides(doc, overrides)
    r = run(doc, base_dir=base_dir, out_root=out)
    return Result(str(doc["workflow"]), Path(r.run_dir), dict(r.headline))


def _job(kind: str, case: Any, overrides: Mapping[str, Any] | None, out: str | Path | None,
         settings: Mapping[str, Any]) -> Result:
    """Run job ``kind`` on ``case`` with the ``[kind]`` table ``settings`` (None values left out)."""
    doc: dict[str, Any] = {"workflow": kind}
    base_dir = Path.cwd()
    if isinstance(case, Case):
        base_dir = case.base_dir
        if case.source.startswith("builtin:") or Path(case.source).is_file():   # its source and overrides
            doc["case"] = case.source if case.source.startswith("builtin:") else str(Path(case.source).resolve())
            overrides = {**{k: _dotted(case.display, k) for k in case.overridden}, **(overrides or {})}
        else:   # built from a dict: its resolved configuration
            doc["case"] = {k: v for k, v in case.resolved().items() if k != "derived"}
    elif isinstance(case, (str, Path)):
        doc["case"] = str(case)
    elif isinstance(case, Mapping):
        doc["case"] = dict(case)
    elif case is not None:
        from .errors import ConfigError, Problem

        raise ConfigError([Problem("case", "give 'builtin:NAME', a case file path, a case table (dict) or a "
                                           f"Case from tfc.load_case; got {type(case).__name__}", case)])
    if overrides:
        doc["overrides"] = dict(overrides)
    table = {k: (list(v) if isinstance(v, (tuple, np.ndarray)) else v) for k, v in settings.items() if v is not None}
    if table:
        doc[kind.replace("-", "_")] = table
    from .workflows.base import run_workflow as run

    r = run(doc, base_dir=base_dir, out_root=out)
    return Result(kind, Path(r.run_dir), dict(r.headline))


def _dotted(table: Mapping[str, Any], dotted: str) -> Any:
    node: Any = table
    for part in dotted.split("."):
        node = node[part]
    return node


def touchdown(case: Any = "builtin:femto-tfc", *, powers_mW: Sequence[float] | None = None,
              overrides: Mapping[str, Any] | None = None, out: str | Path | None = None,
              **settings: Any) -> Result:
    """Touch-down power curve (``[touchdown]``: powers_mW, search, criterion, threshold_nm,
    tolerance_mW, max_power_mW, on_failure, ...; docs/configuration.md)."""
    return _job("touchdown", case, overrides, out, {"powers_mW": powers_mW, **settings})


def compare_heat_models(case: Any = "builtin:femto-tfc", *, models: Sequence[Any] | None = None,
                        powers_mW: Sequence[float] | None = None, overrides: Mapping[str, Any] | None = None,
                        out: str | Path | None = None, **settings: Any) -> Result:
    """Heat-transfer models × powers × ambient temperatures on the coupled loop (``[compare_heat_models]``)."""
    return _job("compare-heat-models", case, overrides, out, {"models": models, "powers_mW": powers_mW, **settings})


def export_protrusion(case: Any = "builtin:femto-tfc", *, powers_mW: Sequence[float] | None = None,
                      overrides: Mapping[str, Any] | None = None, out: str | Path | None = None,
                      **settings: Any) -> Result:
    """Converged protrusion profiles at the given powers (``[export_protrusion]``)."""
    return _job("export-protrusion", case, overrides, out, {"powers_mW": powers_mW, **settings})


def ambient_sweep(case: Any = "builtin:femto-tfc", *, overrides: Mapping[str, Any] | None = None,
                  out: str | Path | None = None, **settings: Any) -> Result:
    """Transducer FH and protrusion against the drive's ambient temperature (``[ambient_sweep]``)."""
    return _job("ambient-sweep", case, overrides, out, settings)


def static(case: Any = "builtin:femto-tfc", *, overrides: Mapping[str, Any] | None = None,
           out: str | Path | None = None) -> Result:
    """Static flying attitude; ``arrays`` are the fields of ``fields.npz`` (SI)."""
    return _job("static", case, overrides, out, {})


def thermal(case: Any = "builtin:femto-tfc", *, power_mW: float | None = None,
            overrides: Mapping[str, Any] | None = None, out: str | Path | None = None,
            **settings: Any) -> Result:
    """FE body temperature and thermal protrusion at a heater power (``[thermal]``)."""
    return _job("thermal", case, overrides, out, {"power_mW": power_mW, **settings})


def contact_curves(case: Any = "builtin:femto-tfc", *, overrides: Mapping[str, Any] | None = None,
                   out: str | Path | None = None, **settings: Any) -> Result:
    """Asperity contact, adhesion and net-adhesion curves of the case's interface (``[contact_curves]``)."""
    return _job("contact-curves", case, overrides, out, settings)


def dynamics(case: Any = "builtin:femto-tfc", *, overrides: Mapping[str, Any] | None = None,
             out: str | Path | None = None, **settings: Any) -> Result:
    """Partial-contact slider dynamics (``[dynamics]``: duration_us, step_ns, interface, disk, ...)."""
    return _job("dynamics", case, overrides, out, settings)


def two_dof(*, out: str | Path | None = None, **settings: Any) -> Result:
    """The Ono–Yamane 2-DOF contact-slider model (``[two_dof]``; no case)."""
    return _job("two-dof", None, None, out, settings)


def fit_body(case: Any = "builtin:femto-tfc", *, overrides: Mapping[str, Any] | None = None,
             out: str | Path | None = None, **settings: Any) -> Result:
    """Fit body parameters to a target protrusion map (``[fit_body]``)."""
    return _job("fit-body", case, overrides, out, settings)


def heater_response(case: Any = "builtin:femto-tfc", *, overrides: Mapping[str, Any] | None = None,
                    out: str | Path | None = None, **settings: Any) -> Result:
    """Heater transient: temperature, protrusion and FH vs time (``[heater_response]``: mode, power_mW, ...)."""
    return _job("heater-response", case, overrides, out, settings)


def dynamic_touchdown(case: Any = "builtin:femto-tfc", *, powers_mW: Sequence[float] | None = None,
                      overrides: Mapping[str, Any] | None = None, out: str | Path | None = None,
                      **settings: Any) -> Result:
    """Partial-contact dynamics over heater powers: dynamic vs static touch-down (``[dynamic_touchdown]``)."""
    return _job("dynamic-touchdown", case, overrides, out, {"powers_mW": powers_mW, **settings})
