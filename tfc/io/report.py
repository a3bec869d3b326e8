"""A self-contained HTML report of a run record (``report.html``).

One file an engineer can mail or attach: the run's headline (the scalars of ``summary.json``),
its tables (the CSV files of up to :data:`MAX_TABLE_ROWS` rows; larger ones are fields and only named), every PNG figure embedded
as a base64 ``data:`` URI, the resolved settings (``config.toml``), the citations of the job and
of the models it used, and the manifest (versions, commit, stage times, files). No external
resource is referenced, so the page renders offline and keeps its figures when moved.
:meth:`tfc.io.records.RunRecord.finish` writes it for every run.
"""
from __future__ import annotations

import base64
import csv
import html
import json
import logging
from pathlib import Path
from typing import Any, Iterable, Mapping, Sequence

log = logging.getLogger(__name__)

MAX_TABLE_ROWS = 200
MAX_TABLE_BYTES = 2_000_000

_CSS = """
body{font-family:system-ui,-apple-system,"Segoe UI",Roboto,sans-serif;margin:2em auto;max-width:1200px;
color:#222;padding:0 1em}
h1{font-size:1.5em;margin-bottom:.2em}h2{font-size:1.2em;border-bottom:1px solid #ccc;margin-top:1.6em}
.status-ok{color:#1a7f37}.status-failed{color:#cf222e}
table{border-collapse:collapse;font-size:.85em;margin:.5em 0}td,th{border:1px solid #ddd;padding:2px 6px;
text-align:right}th{background:#f3f3f3;position:sticky;top:0}td.k,th.k{text-align:left}
.scroll{overflow-x:auto;max-height:32em;overflow-y:auto}
figure{margin:1em 0}figure img{max-width:100%;height:auto;border:1px solid #eee}
figcaption{font-size:.85em;color:#555}pre{background:#f7f7f7;padding:.6em;overflow-x:auto;font-size:.8em}
"""


def _fmt(v: Any) -> str:
    if v is None:
        return "—"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        return f"{v:.6g}"
    if isinstance(v, (list, tuple)):
        if len(v) > 12:
            return html.escape(", ".join(_fmt(x) for x in v[:12]) + f", … ({len(v)} values)")
        return html.escape(", ".join(_fmt(x) for x in v))
    return html.escape(str(v))


def _cell(text: str) -> str:
    """A CSV cell shown with 6 significant digits when it is a number."""
    try:
        f = float(text)
    except ValueError:
        return html.escape(text)
    if text.strip().lstrip("-").isdigit():
        return text
    return f"{f:.6g}"


def flatten_scalars(obj: Mapping[str, Any], prefix: str = "", skip: Iterable[str] = ("rows", "settings")
                    ) -> list[tuple[str, Any]]:
    """``(dotted key, value)`` of the scalars (and short scalar lists) of a summary, nested
    tables flattened one level deep; long tables (``rows``, ``settings``) are left to the other
    sections."""
    out: list[tuple[str, Any]] = []
    skip = set(skip)
    for k, v in obj.items():
        key = f"{prefix}{k}"
        if k in skip:
            continue
        if isinstance(v, Mapping):
            if not prefix:
                out += flatten_scalars(v, key + ".", skip=())
            continue
        if isinstance(v, (list, tuple)) and any(isinstance(x, (Mapping, list, tuple)) for x in v):
            continue
        out.append((key, v))
    return out


def _table_html(header: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    head = "".join(f"<th>{html.escape(h)}</th>" for h in header)
    body = "".join("<tr>" + "".join(f"<td>{_cell(c)}</td>" for c in r) + "</tr>" for r in rows)
    return f'<div class="scroll"><table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table></div>'


def _csv_section(path: Path) -> str:
    if path.stat().st_size > MAX_TABLE_BYTES:
        return f"<p>{html.escape(path.name)}: {path.stat().st_size / 1e6:.1f} MB, not shown (see the file).</p>"
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    if not rows:
        return ""
    header, data = rows[0], rows[1:]
    if len(data) > MAX_TABLE_ROWS:   # a field dump (one row per grid node), not a result table
        return (f"<p><b>{html.escape(path.name)}</b>: {len(data)} rows of "
                f"{html.escape(', '.join(header))} (a field; see the file).</p>")
    return (f"<details open><summary><b>{html.escape(path.name)}</b></summary>"
            f"{_table_html(header, data)}</details>")


def _figure(run: Path, rel: str) -> str:
    """One embedded figure, named by its path in the run record (``P_30mW/protrusion_abs_maps.png``)."""
    data = base64.b64encode((run / rel).read_bytes()).decode("ascii")
    name = html.escape(rel)
    return (f'<figure><img src="data:image/png;base64,{data}" alt="{name}" data-file="{name}">'
            f"<figcaption>{name}</figcaption></figure>")


#: config keys that name a registered model, and the registries (``module:NAME``) they name it in
MODEL_KEYS: dict[str, tuple[tuple[str, str], ...]] = {
    "model": (("heat model", "tfc.heat:HEAT_MODELS"), ("body model", "fem_models:BODY_MODELS")),
    "slip_model": (("slip model", "tfc.airbearing.flow_factors:SLIP_MODELS"),),
    "contact_model": (("contact model", "tfc.contact.asperity:CONTACT_MODELS"),),
    "asperity_model": (("contact model", "tfc.contact.asperity:CONTACT_MODELS"),),
    "adhesion_model": (("adhesion model", "tfc.adhesion:ADHESION_MODELS"),),
    "mean_free_path_law": (("mean-free-path law", "tfc.air:MFP_LAWS"),),
}


def citations_for(kind: str, config: Mapping[str, Any], job_citation: str | None = None) -> list[str]:
    """The citations of a run (``citations.txt``, the report): the job's own (``job_citation``, from
    the workflow registry: the caller passes it, so the run record knows no workflow) and every
    registered model its resolved settings name (heat, slip, contact, adhesion, mean-free-path law,
    body model; a list of models, as compare-heat-models gives, names each)."""
    from ..config.schema import resolve_ref

    out: list[str] = []
    if job_citation:
        out.append(f"{kind}: {job_citation}")
    seen: list[tuple[str, str]] = []

    def note(key: str, value: Any) -> None:
        for name in (value if isinstance(value, (list, tuple)) else [value]):
            if not isinstance(name, str):
                continue
            for label, ref in MODEL_KEYS[key]:
                reg = resolve_ref(ref)
                if name in reg and (label, name) not in seen:
                    seen.append((label, name))
                    c = reg.entry(name).citation
                    if c:
                        out.append(f"{label} {name}: {c}")

    def walk(node: Any) -> None:
        if isinstance(node, Mapping):
            for k, v in node.items():
                if k in MODEL_KEYS:
                    note(k, v)
                if k != "derived":
                    walk(v)
        elif isinstance(node, (list, tuple)):
            for v in node:
                walk(v)

    walk(config)
    out.append("spec §…: sections of the tfc physics specification (docs and docstrings cite the equations)")
    return out


def _headline_first(name: str) -> tuple[int, str]:
    """Order of tables and figures: the run's own (``touchdown.png``, ``comparison.csv``) before
    the per-point ones (``<point>_<what>.png``)."""
    return (Path(name).stem.count("_"), name)


def render_report(run_dir: str | Path, manifest: Mapping[str, Any], config: Mapping[str, Any] | None = None,
                  citations: Sequence[str] = (), job_citation: str | None = None) -> str:
    """The HTML text of a run's report (see module docstring); ``citations`` default to
    :func:`citations_for` of the config with the job's ``job_citation``."""
    run = Path(run_dir)
    files = [f for f in manifest.get("files", []) if (run / f).is_file()]
    kind = str(manifest.get("kind", "run"))
    status = str(manifest.get("status", ""))
    parts = [f"<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\">"
             f"<title>tfc {html.escape(kind)} — {html.escape(run.name)}</title><style>{_CSS}</style></head><body>",
             f"<h1>tfc {html.escape(kind)}</h1>",
             f"<p>Run <code>{html.escape(run.name)}</code> · status <b class=\"status-{html.escape(status)}\">"
             f"{html.escape(status)}</b> · started {html.escape(str(manifest.get('started_utc')))} · "
             f"tfc {html.escape(str(manifest.get('tfc_version')))} · commit "
             f"<code>{html.escape(str(manifest.get('git_commit')))}</code></p>"]
    if manifest.get("error"):
        parts.append(f"<pre>{html.escape(str(manifest['error']))}</pre>")
    summary_path = run / "summary.json"
    if summary_path.is_file():
        try:
            summary = json.loads(summary_path.read_text())
        except ValueError:
            summary = {}
        scalars = flatten_scalars(summary) if isinstance(summary, Mapping) else []
        if scalars:
            body = "".join(f'<tr><td class="k">{html.escape(k)}</td><td>{_fmt(v)}</td></tr>' for k, v in scalars)
            parts.append(f"<h2>Summary</h2><table><tbody>{body}</tbody></table>")
    tables = sorted((f for f in files if f.endswith(".csv")), key=_headline_first)
    if tables:
        parts.append("<h2>Tables</h2>" + "".join(_csv_section(run / f) for f in tables))
    figures = sorted((f for f in files if f.endswith(".png")), key=_headline_first)
    if figures:
        parts.append("<h2>Figures</h2>" + "".join(_figure(run, f) for f in figures))
    cfg = run / "config.toml"
    if cfg.is_file():
        parts.append(f"<h2>Settings</h2><pre>{html.escape(cfg.read_text())}</pre>")
    cites = list(citations) or (citations_for(kind, config, job_citation) if config is not None else [])
    if cites:
        parts.append("<h2>Citations</h2><ul>" + "".join(f"<li>{html.escape(c)}</li>" for c in cites) + "</ul>")
    parts.append(f"<h2>Manifest</h2><pre>{html.escape(json.dumps(manifest, indent=2, default=str))}</pre>")
    parts.append("</body></html>\n")
    return "".join(parts)
