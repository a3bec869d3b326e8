"""A small deterministic workflow for the sweep tests and benchmark: ``test-wedge``.

The incompressible plane-wedge (inclined slider) bearing: film ``h(x) = h_o (1 + K (1 - x/L))``
with ``K = h_i/h_o - 1``, one surface moving at ``U``. Infinitely wide, the Reynolds equation
``d/dx(h^3 dp/dx) = 6 mu U dh/dx`` with ``p(0) = p(L) = 0`` has the closed form

    p(h) = 6 mu U L / (K h_o) * (1/h - h*/(2 h^2) - 1/h_i + h*/(2 h_i^2)),  h* = 2 h_i h_o/(h_i + h_o)
    W'   = 6 mu U L^2 / (h_o^2 K^2) * (ln(1 + K) - 2K/(2 + K))      (load per unit width)

(Hamrock, Fundamentals of Fluid Film Lubrication, ch. 8). With ``nx, ny > 0`` the finite-width
bearing is also solved by finite volumes on an ``nx x ny`` grid (a sparse direct solve), which
gives the benchmark real numeric work per case.

Import this module (by name or by file path, e.g. ``[sweep] imports = [".../_wf.py"]``) in
every process that runs cases; it registers the workflow only once per process.

Crash simulation for the resume tests: the environment variable ``TFC_TEST_WEDGE_CRASH`` set
to ``"exit@H"`` makes the case with ``h_out_nm == H`` call ``os._exit(3)``; ``"interrupt@H"``
raises ``KeyboardInterrupt`` in it; ``"sigint-parent@H"`` (process pool only) sends SIGINT
to the sweep process, as Ctrl-C would. It is not part of the configuration (the case hash).
"""
from __future__ import annotations

import math
import os
import signal
import time
from pathlib import Path
from typing import Any

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from tfc.io.records import RunRecord
from tfc.workflows.base import WORKFLOWS, WorkflowResult

DEFAULTS = {"mu_Pa_s": 1.8e-5, "speed_m_s": 10.0, "length_mm": 1.0, "width_mm": 0.7,
            "h_in_nm": 60.0, "h_out_nm": 20.0, "nx": 0, "ny": 0, "fail": False}


def wedge_closed_form(mu: float, U: float, L: float, h_i: float, h_o: float) -> dict[str, float]:
    """Load per unit width (N/m), peak pressure (Pa) and its position (m) of the wide wedge."""
    K = h_i / h_o - 1.0
    w = 6 * mu * U * L ** 2 / (h_o ** 2 * K ** 2) * (math.log1p(K) - 2 * K / (2 + K))
    hs = 2 * h_i * h_o / (h_i + h_o)
    c = 6 * mu * U * L / (K * h_o)
    pmax = c * (1 / hs - hs / (2 * hs ** 2) - 1 / h_i + hs / (2 * h_i ** 2))
    x_pmax = L * (1 - (hs / h_o - 1) / K)
    return {"load_per_width": w, "p_max": pmax, "x_pmax": x_pmax}


def wedge_fv(mu: float, U: float, L: float, W: float, h_i: float, h_o: float, nx: int,
             ny: int) -> tuple[float, float]:
    """Finite-volume solution of the finite-width wedge; returns (load N, peak pressure Pa)."""
    x = np.linspace(0.0, L, nx)
    y = np.linspace(0.0, W, ny)
    dx, dy = x[1] - x[0], y[1] - y[0]
    K = h_i / h_o - 1.0
    h = lambda xx: h_o * (1 + K * (1 - xx / L))  # noqa: E731
    # interior unknowns (nx-2) x (ny-2); faces carry h^3 at the face position
    mx, my = nx - 2, ny - 2
    xi = x[1:-1]
    he3, hw3 = h(xi + dx / 2) ** 3, h(xi - dx / 2) ** 3
    hc3 = h(xi) ** 3
    idx = np.arange(mx * my).reshape(mx, my)
    ce = np.broadcast_to((he3 / dx ** 2)[:, None], (mx, my))   # east-face coefficients
    cw = np.broadcast_to((hw3 / dx ** 2)[:, None], (mx, my))   # west-face coefficients
    cy = np.broadcast_to((hc3 / dy ** 2)[:, None], (mx, my))   # north/south faces
    diag = -(ce + cw + 2 * cy)
    rows = [idx[:-1, :].ravel(), idx[1:, :].ravel(), idx[:, :-1].ravel(), idx[:, 1:].ravel()]
    cols = [idx[1:, :].ravel(), idx[:-1, :].ravel(), idx[:, 1:].ravel(), idx[:, :-1].ravel()]
    vals = [ce[:-1, :].ravel(), cw[1:, :].ravel(), cy[:, :-1].ravel(), cy[:, 1:].ravel()]
    rows.append(idx.ravel())
    cols.append(idx.ravel())
    vals.append(diag.ravel())
    A = sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                      shape=(mx * my, mx * my))
    dhdx = -K * h_o / L
    b = np.full(mx * my, 6 * mu * U * dhdx)
    p_int = spla.spsolve(A.tocsc(), b).reshape(mx, my)
    p = np.zeros((nx, ny))
    p[1:-1, 1:-1] = p_int
    trapezoid = getattr(np, "trapezoid", None) or np.trapz  # numpy < 2 has only trapz
    load = trapezoid(trapezoid(p, y, axis=1), x)
    return float(load), float(p.max())


def run_test_wedge(doc: dict[str, Any], *, base_dir: Path, out_root=None) -> WorkflowResult:
    """The ``test-wedge`` workflow runner (writes its own run record)."""
    par = {**DEFAULTS, **doc.get("test_wedge", {})}
    if par.get("params_file"):  # an input file (its content is part of the case's cache key)
        from tfc.toml_io import read_toml

        pf = Path(par.pop("params_file"))
        par.update(read_toml(pf if pf.is_absolute() else Path(base_dir) / pf))
    ov = doc.get("overrides", {}) or {}
    if "disk.rpm" in ov:  # a case field: surface speed at a radius
        par["speed_m_s"] = float(ov["disk.rpm"]) * 2 * math.pi / 60 * float(
            ov.get("disk.radius_mm", 20.0)) * 1e-3
    crash = os.environ.get("TFC_TEST_WEDGE_CRASH", "")
    with RunRecord.create("test-wedge", config={**doc, "resolved": par}, out_root=out_root) as rec:
        if crash:
            what, _, at = crash.partition("@")
            if float(at) == float(par["h_out_nm"]):
                if what == "exit":
                    os._exit(3)
                if what == "interrupt":
                    raise KeyboardInterrupt
                if what == "sigint-parent":  # Ctrl-C reaching the sweep process of a pool
                    os.kill(os.getppid(), signal.SIGINT)
                    time.sleep(30)  # the sweep process stops this worker meanwhile
        if par["fail"]:
            raise ValueError(f"test_wedge.fail is set (h_out_nm={par['h_out_nm']})")
        mu, U = float(par["mu_Pa_s"]), float(par["speed_m_s"])
        L, W = par["length_mm"] * 1e-3, par["width_mm"] * 1e-3
        h_i, h_o = par["h_in_nm"] * 1e-9, par["h_out_nm"] * 1e-9
        with rec.stage("closed-form"):
            cf = wedge_closed_form(mu, U, L, h_i, h_o)
        headline: dict[str, Any] = {
            "load_N": cf["load_per_width"] * W,
            "load_gf": cf["load_per_width"] * W / 9.80665e-3,
            "pressure": {"max_kPa": cf["p_max"] / 1e3, "x_max_mm": cf["x_pmax"] * 1e3},
            "h_nm": [par["h_in_nm"], par["h_out_nm"]],
        }
        if par["nx"] and par["ny"]:
            with rec.stage("fv-solve"):
                load, pmax = wedge_fv(mu, U, L, W, h_i, h_o, int(par["nx"]), int(par["ny"]))
            headline["fv_load_N"] = load
            headline["side_leakage_ratio"] = load / headline["load_N"]
        rec.write_json("summary.json", headline)
    return WorkflowResult(rec.path, headline)


if "test-wedge" not in WORKFLOWS:
    WORKFLOWS.add("test-wedge", run_test_wedge,
                  summary="plane-wedge slider bearing (closed form + optional FV solve); tests")


def run_test_env(doc: dict[str, Any], *, base_dir: Path, out_root=None) -> WorkflowResult:
    """``test-env``: reports the worker's thread settings (checks the engines' environment)."""
    with RunRecord.create("test-env", config=doc, out_root=out_root) as rec:
        env = {k: os.environ.get(k, "") for k in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS",
                                                   "MKL_NUM_THREADS")}
        headline = {"pid": os.getpid(), **env, "tag": doc.get("test_env", {}).get("tag", 0)}
    return WorkflowResult(rec.path, headline)


if "test-env" not in WORKFLOWS:
    WORKFLOWS.add("test-env", run_test_env, summary="reports worker thread settings; tests")
