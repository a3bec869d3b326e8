"""Benchmark of tfc's contact solvers and asperity tables against peers (prints JSON lines).

Cases (spec §4.7 (a): sphere R = 2 µm, interference 1 nm, Table 2.1 composite modulus):

1. Hertz sphere, non-periodic (zero-padded FFT), 256², 512², 1024²: tfc GPCG and active-set CG vs
   ContactMechanics (FreeFFTElasticHalfSpace + constrained_conjugate_gradients, Polonsky–Keer).
2. Hertz sphere, periodic, fixed load: tfc (Polonsky–Keer CG, load control) vs tamaas
   (PolonskyKeerRey) and ContactMechanics (PeriodicFFTElasticHalfSpace).
3. One rough periodic (self-affine, H = 0.8) surface at fixed mean pressure: tfc vs tamaas.
4. GW / KE asperity-table throughput (evaluations per second, spec §3.5 goal ≥ 1e7/s).

Peers are optional: a missing peer is reported as ``{"peer": ..., "available": false}`` and the
benchmark still runs. Usage::

    .venv/bin/python benchmarks/contact.py [--sizes 256 512 1024] [--quick]
"""
from __future__ import annotations

import argparse
import json
import math
import sys
import time

import numpy as np

from tfc.contact.elastic import elastic_contact
from tfc.contact.influence import FFTOperator

E_STAR = 1.0 / ((1 - 0.21 ** 2) / 450e9 + (1 - 0.20 ** 2) / 100e9)
R = 2.0e-6
DELTA = 1.0e-9


def emit(**kw):
    print(json.dumps(kw), flush=True)


def peer(name):
    try:
        if name == "tamaas":
            import tamaas  # noqa: F401
            tamaas.set_log_level(tamaas.LogLevel.warning)   # keep stdout to JSON lines
            return tamaas
        if name == "ContactMechanics":
            import ContactMechanics  # noqa: F401
            import SurfaceTopography  # noqa: F401
            return ContactMechanics
    except Exception as e:  # pragma: no cover - depends on the environment
        emit(peer=name, available=False, reason=f"{type(e).__name__}: {e}")
        return None
    return None


def hertz_grid(n, span=4.0):
    a = math.sqrt(R * DELTA)
    L = span * a
    dx = L / n
    x = (np.arange(n) + 0.5) * dx - L / 2
    X, Y = np.meshgrid(x, x, indexing="ij")
    return (X ** 2 + Y ** 2) / (2 * R), dx, L, a


def timed(fn, repeat=1):
    best, out = math.inf, None
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t)
    return best, out


def bench_nonperiodic(sizes, tol):
    F = 4 / 3 * E_STAR * math.sqrt(R) * DELTA ** 1.5
    cm = peer("ContactMechanics")
    for n in sizes:
        r2, dx, L, a = hertz_grid(n)
        h = r2 - DELTA
        res = {}
        for method in ("gpcg", "cg"):
            def run():
                op = FFTOperator(h.shape, dx, dx, E_STAR)
                return elastic_contact(h, dx, dx, E_STAR, method=method, tol=tol, operator=op)
            t, r = timed(run)
            res[method] = t
            emit(case="hertz-nonperiodic", n=n, code="tfc", method=method, wall_s=round(t, 4),
                 iterations=r.iterations, matvecs=r.matvecs, force_rel_err=(r.load - F) / F,
                 radius_rel_err=(r.contact_radius - a) / a)
        if cm is not None:
            from ContactMechanics import FreeFFTElasticHalfSpace
            from ContactMechanics.Optimization import constrained_conjugate_gradients
            from SurfaceTopography import Topography

            def run_cm():
                sub = FreeFFTElasticHalfSpace((n, n), E_STAR, (L, L))
                topo = Topography(-r2, (L, L))
                return constrained_conjugate_gradients(sub, topo, offset=DELTA, pentol=tol * DELTA,
                                                       maxiter=100000)
            t, r = timed(run_cm)
            force = float(np.sum(r.jac))
            area = float(np.count_nonzero(r.jac > 0)) * dx * dx
            emit(case="hertz-nonperiodic", n=n, code="ContactMechanics", wall_s=round(t, 4),
                 iterations=int(getattr(r, "nit", -1)), force_rel_err=(force - F) / F,
                 radius_rel_err=(math.sqrt(area / math.pi) - a) / a)
            emit(case="hertz-nonperiodic", n=n, ratio_tfc_gpcg_to_ContactMechanics=round(res["gpcg"] / t, 3),
                 ratio_tfc_cg_to_ContactMechanics=round(res["cg"] / t, 3))


def bench_periodic(sizes, tol):
    F = 4 / 3 * E_STAR * math.sqrt(R) * DELTA ** 1.5
    tm = peer("tamaas")
    cm = peer("ContactMechanics")
    for n in sizes:
        r2, dx, L, a = hertz_grid(n, span=8.0)
        times = {}

        def run():
            op = FFTOperator(r2.shape, dx, dx, E_STAR, periodic=True)
            return elastic_contact(r2, dx, dx, E_STAR, method="cg", periodic=True, load=F, tol=tol, operator=op)
        t, r = timed(run)
        times["tfc"] = t
        emit(case="hertz-periodic", n=n, code="tfc", method="cg-load", wall_s=round(t, 4),
             iterations=r.iterations, matvecs=r.matvecs, force_rel_err=(r.load - F) / F,
             radius_rel_err=(r.contact_radius - a) / a)
        if tm is not None:
            t, (force, area, it) = timed(lambda: _tamaas_solve(tm, -r2, L, n, F / (L * L), tol))
            times["tamaas"] = t
            emit(case="hertz-periodic", n=n, code="tamaas", wall_s=round(t, 4), iterations=it,
                 force_rel_err=(force - F) / F, radius_rel_err=(math.sqrt(area / math.pi) - a) / a)
        if cm is not None:
            from ContactMechanics import PeriodicFFTElasticHalfSpace
            from ContactMechanics.Optimization import constrained_conjugate_gradients
            from SurfaceTopography import Topography

            def run_cm():
                sub = PeriodicFFTElasticHalfSpace((n, n), E_STAR, (L, L))
                return constrained_conjugate_gradients(sub, Topography(-r2, (L, L)), external_force=F,
                                                       pentol=tol * DELTA, maxiter=100000)
            t, rc = timed(run_cm)
            times["ContactMechanics"] = t
            force = float(np.sum(rc.jac))
            area = float(np.count_nonzero(rc.jac > 0)) * dx * dx
            emit(case="hertz-periodic", n=n, code="ContactMechanics", wall_s=round(t, 4),
                 iterations=int(getattr(rc, "nit", -1)), force_rel_err=(force - F) / F,
                 radius_rel_err=(math.sqrt(area / math.pi) - a) / a)
        emit(case="hertz-periodic", n=n, **{f"ratio_tfc_to_{k}": round(times["tfc"] / v, 3)
                                             for k, v in times.items() if k != "tfc"})


def _tamaas_solve(tm, heights, L, n, pbar, tol):
    model = tm.ModelFactory.createModel(tm.model_type.basic_2d, [L, L], [n, n])
    model.E = E_STAR
    model.nu = 0.0
    solver = tm.PolonskyKeerRey(model, np.ascontiguousarray(heights), tol)
    solver.solve(pbar)
    p = np.array(model.traction)
    dx = L / n
    return float(p.sum()) * dx * dx, float(np.count_nonzero(p > 0)) * dx * dx, -1


def rough_surface(n, L, rms, hurst=0.8, seed=0):
    """Self-affine Gaussian surface by spectral filtering (isotropic PSD ∝ q^(-2-2H), cut at 2π/L·n/4)."""
    rng = np.random.default_rng(seed)
    qx = 2 * np.pi * np.fft.fftfreq(n, L / n)
    q = np.hypot(qx[:, None], qx[None, :])
    q0, q1 = 2 * np.pi / L, 2 * np.pi / L * n / 4
    amp = np.where((q >= q0) & (q <= q1), np.where(q > 0, q, 1.0) ** (-1 - hurst), 0.0)
    z = np.real(np.fft.ifft2(amp * np.exp(2j * np.pi * rng.random((n, n)))))
    return z * rms / z.std()


def bench_rough(n, tol):
    L = 10e-6
    z = rough_surface(n, L, 1.0e-9)
    dx = L / n
    gx, gy = np.gradient(z, dx)
    slope = float(np.sqrt(np.mean(gx ** 2 + gy ** 2)))
    pbar = 0.025 * E_STAR * slope     # A/A0 ≈ 2 p̄/(E* h'_rms) ≈ 5 % (Persson / Hyun–Robbins)
    load = pbar * L * L
    gap0 = z.max() - z
    t, r = timed(lambda: elastic_contact(gap0, dx, dx, E_STAR, method="cg", periodic=True, load=load, tol=tol))
    emit(case="rough-periodic", n=n, code="tfc", wall_s=round(t, 4), iterations=r.iterations,
         contact_fraction=r.area / (L * L), load_rel_err=(r.load - load) / load)
    tm = peer("tamaas")
    if tm is not None:
        t2, (force, area, _) = timed(lambda: _tamaas_solve(tm, z, L, n, pbar, tol))
        emit(case="rough-periodic", n=n, code="tamaas", wall_s=round(t2, 4), contact_fraction=area / (L * L),
             load_rel_err=(force - load) / load, ratio_tfc_to_tamaas=round(t / t2, 3),
             contact_fraction_rel_diff=(r.area - area) / area)


def bench_tables():
    from tfc.contact.asperity import make_model
    from tfc.contact.roughness import ContactMaterial, equivalent_surface_from_materials, moments_from_summary
    s = equivalent_surface_from_materials([moments_from_summary(0.643e-9, 7.147e-6, 8.849e12),
                                           moments_from_summary(1.066e-9, 8.431e-6, 5.683e12)],
                                          ContactMaterial(450e9, 0.21), ContactMaterial(100e9, 0.20, 2.5e9))
    fh = np.random.default_rng(0).uniform(0.0, 8e-9, (1000, 1000))
    for name in ("gw", "ke"):
        m = make_model(name)
        t0 = time.perf_counter()
        m.evaluate(s, fh[:2])
        build = time.perf_counter() - t0
        for deriv in (False, True):
            t, _ = timed(lambda: m.evaluate(s, s.separation(fh), derivative=deriv), repeat=5)
            emit(case="asperity-table", model=name, derivative=deriv, evaluations=fh.size,
                 evals_per_s=round(fh.size / t), build_s=round(build, 4), goal_met=fh.size / t >= 1e7)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[256, 512, 1024])
    ap.add_argument("--tol", type=float, default=1e-8)
    ap.add_argument("--quick", action="store_true", help="only 128² and 256²")
    args = ap.parse_args(argv)
    sizes = [128, 256] if args.quick else args.sizes
    bench_tables()
    bench_nonperiodic(sizes, args.tol)
    bench_periodic([s for s in sizes if s <= 512], args.tol)
    bench_rough(min(512, max(sizes)), args.tol)
    return 0


if __name__ == "__main__":
    sys.exit(main())
