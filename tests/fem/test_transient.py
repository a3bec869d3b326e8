"""Transient conduction of the FE body (fem_models.transient) against analytic transients.

Small tensor bodies (a few hundred nodes): a 1-D slab with a Robin face (series solution), a
semi-infinite body under a surface-flux step (erfc solution), the lumped-capacity limit, the
observed order in time of each scheme against the exact solution of the semi-discrete system
(modal), the long-time limit against the steady solver, and the energy audit at every step.
"""
import numpy as np
import pytest
from scipy.linalg import eigh
from scipy.optimize import brentq
from scipy.special import erfc

from fem_models import AbsLoad, SliderBody
from fem_models.body import BodyModel, Box, MeshControls
from fem_models.materials import MATERIALS, Material
from fem_models.transient import SCHEMES, BodyTransient, StepControl, integrate
from fem_models.waveforms import PowerStep, PulseTrain, Sinusoid
from tfc.errors import ConfigError

K_W, RHO, CP = 20.0, 4000.0, 700.0
ALPHA = K_W / (RHO * CP)
K_LUMPED = 1e4


def slab_body(Lz=100e-6, lat=5e-6, hz=2.5e-6, h_abs=None, k=K_W, h_back=0.0, h_sides=0.0, grading=0.35,
              rho=RHO, cp=CP):
    """A column 0 <= z <= Lz (ABS at z = 0) of one material, lat × lat wide (2 elements), with
    a heater slab at mid-depth of the same material."""
    m = Material("m", k, 100e9, 0.3, 5e-6, "test material", rho, cp)
    regions = (Box("slab", "m", (0, 0, 0), (lat, lat, Lz)),
               Box("heater", "m", (0, 0, 0.5 * Lz), (lat, lat, 0.5 * Lz + hz)))
    mesh = MeshControls(h_max=hz, h_abs=h_abs or hz, h_trailing=hz, grading=grading)
    model = BodyModel("slab", lat, lat, Lz, regions, "heater", (lat / 2, lat / 2), {"m": m}, h_back, h_sides, mesh)
    return SliderBody(model, cache=False)


def column(body, theta):
    return theta[body.bm.node_id[1, 1, :]]


def energy_ok(res, tol=1e-6):
    e = res.energy
    assert np.max(e["balance_error"]) < tol and np.max(e["cumulative_error"]) < tol, res.summary()


def test_capacity_library_has_sources():
    for name in ("altic", "alumina_film", "heater", "rw_effective", "nife", "copper", "photoresist"):
        m = MATERIALS[name]
        assert m.density > 0 and m.specific_heat > 0 and m.capacity_source, name
    assert 1e6 < MATERIALS["photoresist"].heat_capacity < MATERIALS["nife"].heat_capacity < 5e6


@pytest.mark.parametrize("capacity, tol", [("consistent", 3e-4), ("lumped", 2e-3)])
def test_slab_robin_face_vs_series(capacity, tol):
    """θ/θ0 = Σ Cn exp(−ζn² Fo) cos(ζn x*), ζ tan ζ = Bi, x* from the insulated face."""
    Lz, Bi = 100e-6, 1.0
    body = slab_body(Lz)
    tr = BodyTransient(body, AbsLoad(htc=Bi * K_W / Lz), capacity=capacity)
    zeta = np.array([brentq(lambda z: z * np.tan(z) - Bi, n * np.pi + 1e-9, n * np.pi + np.pi / 2 - 1e-9)
                     for n in range(80)])
    cn = 4 * np.sin(zeta) / (2 * zeta + np.sin(2 * zeta))
    tau = Lz ** 2 / ALPHA
    times = tuple(tau * np.array([0.02, 0.1, 0.3, 1.0]))
    res = tr.run(PowerStep(0.0, 0.0), StepControl(t_end=tau, dt_initial=1e-4 * tau, tolerance=1e-5,
                                                  store_times=times), "bdf2", theta0=np.ones(body.cond.n))
    z = body.bm.z
    for t in times:
        exact = np.sum(cn[:, None] * np.exp(-zeta[:, None] ** 2 * ALPHA * t / Lz ** 2)
                       * np.cos(zeta[:, None] * (Lz - z[None]) / Lz), axis=0)
        assert np.abs(column(body, res.stored[t]) - exact).max() < tol, t
    energy_ok(res)
    if capacity == "lumped":   # monotone: the rise stays within its initial and sink values
        assert all(th.min() >= -1e-12 and th.max() <= 1 + 1e-12 for th in res.stored.values())


def test_surface_flux_step_vs_erfc():
    """Semi-infinite body, flux q0 into the surface: θ = (2 q0/k) √(αt) ierfc(z / 2√(αt))."""
    q0 = 1e7
    body = slab_body(100e-6, hz=2.5e-6, h_abs=0.25e-6)
    tr = BodyTransient(body, AbsLoad(htc=0.0, heat_flux=q0))
    times = (1e-5, 5e-5)   # penetration 4√(αt) <= 38 µm, well inside the 100 µm body
    res = tr.run(PowerStep(0.0, 0.0), StepControl(t_end=5e-5, dt_initial=1e-9, tolerance=1e-5, store_times=times),
                 "bdf2", theta0=np.zeros(body.cond.n))
    z = body.bm.z
    for t in times:
        d = 2 * np.sqrt(ALPHA * t)
        ierfc = np.exp(-(z / d) ** 2) / np.sqrt(np.pi) - (z / d) * erfc(z / d)
        exact = 2 * q0 / K_W * np.sqrt(ALPHA * t) * ierfc
        err = np.abs(column(body, res.stored[t]) - exact).max() / exact[0]
        assert err < 2e-3, (t, err)
    energy_ok(res)
    # no losses: the stored heat is the heat put in, q0 A t
    assert res.energy["stored_J"][-1] == pytest.approx(q0 * 25e-12 * 5e-5, rel=1e-9)


def test_lumped_capacity_limit():
    """Bi << 1: θ = P/(hA) (1 − exp(−t/τ)), τ = ρ c V/(h A)."""
    L, h, P = 50e-6, 1e4, 1e-3
    m = Material("m", K_LUMPED, 100e9, 0.3, 5e-6, "high conductivity", RHO, CP)
    regions = (Box("cube", "m", (0, 0, 0), (L, L, L)), Box("heater", "m", (0.4 * L, 0.4 * L, 0.4 * L), (0.6 * L,) * 3))
    body = SliderBody(BodyModel("cube", L, L, L, regions, "heater", (L / 2, L / 2), {"m": m}, h, h,
                                MeshControls(h_max=L / 4, h_abs=L / 4, h_trailing=L / 4)), cache=False)
    tr = BodyTransient(body, AbsLoad(htc=h))
    A, V = 6 * L * L, L ** 3
    tau = RHO * CP * V / (h * A)
    w_mean = np.asarray(tr.C.sum(axis=0)).ravel() / (RHO * CP * V)   # volume mean
    res = tr.run(PowerStep(0.0, P), StepControl(t_end=3 * tau, dt_initial=1e-6 * tau, tolerance=1e-6,
                                                store_times=(tau,)), "bdf2", probes={"mean": w_mean})
    for t in (tau, 3 * tau):
        th = res.stored[t]
        exact = P / (h * A) * (1 - np.exp(-t / tau))
        # mean vs lumped: the surface runs cooler than the mean by O(P/(kL)), relative O(Bi) = 5e-5
        assert w_mean @ th == pytest.approx(exact, rel=2e-4), t
        assert np.ptp(th) < P / (K_LUMPED * L)   # the conduction spread around the heater, P/(kL)
    assert np.allclose(res.probes["mean"], P / (h * A) * (1 - np.exp(-res.time / tau)), rtol=1e-3, atol=1e-4)
    energy_ok(res)


@pytest.mark.parametrize("scheme", list(SCHEMES))
def test_observed_order_in_time(scheme):
    """Fixed steps against the exact solution of the semi-discrete system C θ' + K θ = P(t) s
    (generalized eigenmodes; heater sinusoid from the steady state at P(0))."""
    Lz = 60e-6
    body = slab_body(Lz, hz=6e-6)
    tr = BodyTransient(body, AbsLoad(htc=K_W / Lz))
    sysm = tr.system
    lam, V = eigh(sysm.K.toarray(), sysm.C.toarray())
    f = ALPHA / Lz ** 2
    mean = amp = 1e-3
    wave = Sinusoid(mean, amp, f, steps_per_period=8)
    T = 1.0 / f
    a, b, w = V.T @ (mean * sysm.s), V.T @ (amp * sysm.s), 2 * np.pi * f
    y = a / lam + b * (lam * np.sin(w * T) - w * np.cos(w * T)) / (lam ** 2 + w ** 2) \
        + b * w / (lam ** 2 + w ** 2) * np.exp(-lam * T)
    exact = V @ y
    theta0 = V @ (a / lam)
    errs = []
    for n in (16, 32, 64):
        res = tr.run(wave, StepControl(t_end=T, dt_initial=T / n, adaptive=False), scheme, theta0=theta0)
        assert res.steps == n
        energy_ok(res)
        errs.append(np.abs(res.final - exact).max())
    order = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    p = SCHEMES[scheme]
    assert np.all(order > p - 0.15) and np.all(order < p + 0.3), (scheme, errs, order)


def test_long_time_limit_is_the_steady_solution():
    body = slab_body(100e-6, h_back=500.0, h_sides=500.0)
    load = AbsLoad(htc=2e5, sink_temperature=310.0)
    tr = BodyTransient(body, load)
    P = 2e-3
    x, y = body.body.transducer
    g, p_ref = tr.protrusion_probe(x, y)
    for scheme in SCHEMES:
        res = tr.run(PowerStep(0.5e-3, P), StepControl(t_end=1.0, dt_initial=1e-8, tolerance=1e-5), scheme,
                     probes={"protrusion": g})
        steady = body.solve(P, load)
        th = steady.temperature - body.ambient_temperature
        assert np.abs(res.final - th).max() < 1e-6 * np.abs(th).max(), scheme
        energy_ok(res)
        # the adjoint protrusion probe is the steady elastic solution's −u_z at that node
        i, j = np.argmin(np.abs(body.bm.x - x)), np.argmin(np.abs(body.bm.y - y))
        assert res.probes["protrusion"][-1] + p_ref == pytest.approx(steady.abs_protrusion[i, j], rel=1e-6)
    # the quasi-static field at a stored time is the steady elastic solve on that temperature
    sol = tr.solution(res.final, P)
    assert np.allclose(sol.abs_protrusion, steady.abs_protrusion, rtol=1e-6, atol=1e-6 * np.abs(steady.abs_protrusion).max())


def test_pulse_train_lands_on_every_edge_and_conserves_energy():
    body = slab_body(60e-6, hz=6e-6)
    tr = BodyTransient(body, AbsLoad(htc=1e5))
    wave = PulseTrain(0.0, 2e-3, period=2e-4, width=5e-5, count=3)
    res = tr.run(wave, StepControl(t_end=7e-4, dt_initial=1e-8, tolerance=1e-4), "bdf2")
    for b in wave.breakpoints:
        assert np.min(np.abs(res.time - b)) < 1e-15
    energy_ok(res)
    assert res.energy["heater_J"][-1] == pytest.approx(3 * 2e-3 * 5e-5, rel=1e-12)


def test_bad_inputs_name_the_field():
    body = slab_body(60e-6, hz=6e-6)
    tr = BodyTransient(body, AbsLoad(htc=1e5))
    with pytest.raises(ConfigError, match="transient.scheme"):
        tr.run(PowerStep(0, 1e-3), StepControl(t_end=1e-3), "rk4")
    with pytest.raises(ConfigError, match="transient.t_end"):
        StepControl(t_end=float("nan"))
    with pytest.raises(ConfigError, match="sine.amplitude"):
        Sinusoid(1e-3, 2e-3, 1e3)
    m = Material("m", 20.0, 100e9, 0.3, 5e-6, "no capacity")
    model = BodyModel("x", 5e-6, 5e-6, 20e-6, (Box("a", "m", (0, 0, 0), (5e-6, 5e-6, 20e-6)),
                                               Box("heater", "m", (0, 0, 5e-6), (5e-6, 5e-6, 10e-6))),
                      "heater", (2.5e-6, 2.5e-6), {"m": m}, 100.0, 100.0, MeshControls(h_max=5e-6))
    with pytest.raises(ConfigError, match="density_kg_m3"):
        BodyTransient(SliderBody(model, cache=False))
    with pytest.raises(ConfigError, match="no heat path"):
        BodyTransient(slab_body(60e-6, hz=6e-6)).steady(1e-3)
    with pytest.raises(ConfigError, match="density"):
        from fem_models.materials import with_overrides
        with_overrides(MATERIALS, {"altic": {"density_kg_m3": -1.0}})


def test_generic_integrator_scalar_ode():
    """The integrator on a 1×1 system c θ' + k θ = P: θ = P/k (1 − e^{−kt/c})."""
    import scipy.sparse as sp

    from fem_models.transient import HeatSystem

    c, k, P = 2.0, 3.0, 1.5
    C, K = sp.csr_matrix([[c]]), sp.csr_matrix([[k]])
    sysm = HeatSystem(C, K, np.zeros(1), np.ones(1), np.array([c]), K, {"out": (np.array([k]), 0.0)})
    res = integrate(sysm, PowerStep(0.0, P), np.zeros(1), StepControl(t_end=5.0, dt_initial=1e-6, tolerance=1e-7))
    assert res.final[0] == pytest.approx(P / k * (1 - np.exp(-k * 5.0 / c)), rel=1e-5)
    energy_ok(res)


@pytest.mark.parametrize("scheme", list(SCHEMES))
def test_quasi_static_load_update_keeps_the_balance(scheme):
    """An ABS load replaced at a store time (quasi-static coupling): the energy audit holds across
    the operator change and the run ends on the steady state of the new load."""
    body = slab_body(60e-6, hz=6e-6)
    tr = BodyTransient(body, AbsLoad(htc=1e5))
    calls = []

    def update(t, theta):
        calls.append(t)
        return AbsLoad(htc=3e5, sink_temperature=305.0) if len(calls) == 1 else None

    res = tr.run(PowerStep(0.0, 2e-3), StepControl(t_end=1.0, dt_initial=1e-8, tolerance=1e-5,
                                                   store_times=(1e-4, 1e-3)), scheme, update=update)
    assert calls == [1e-4, 1e-3] and len(res.updates) == 1
    energy_ok(res)
    th = tr.steady(2e-3)   # tr.system is now the updated load's
    assert np.abs(res.final - th).max() < 1e-6 * np.abs(th).max()


@pytest.mark.parametrize("scheme", ["bdf2", "crank-nicolson"])
def test_amg_preconditioned_path_matches_the_direct_one(scheme, monkeypatch):
    """Large bodies are preconditioned by the surrogate's AMG hierarchy under a fine-level
    smoother with the operator itself (fem_models.transient._SurrogateVCycle): forced here on a
    small body with the consistent capacity, it gives the LU path's history (same steps), the
    energy audit at every step and the steady limit, at a few CG iterations per step
    (BDF2 starts with backward Euler; Crank–Nicolson checks the γ = 1/2 scaling)."""
    import scipy.sparse as sp

    from fem_models import transient

    body = slab_body(60e-6, lat=15e-6, hz=3e-6, h_back=500.0, h_sides=500.0)
    assert body.cond.n > 600   # a two-level hierarchy at least (coarsest <= 400 nodes), not just an LU
    tr = BodyTransient(body, AbsLoad(htc=2e5))
    control = StepControl(t_end=0.1, dt_initial=1e-8, tolerance=1e-3, solver_tol=1e-10)
    direct = tr.run(PowerStep(0.0, 2e-3), control, scheme)
    monkeypatch.setattr(transient._Solvers, "DIRECT_MAX", 0)
    amg = tr.run(PowerStep(0.0, 2e-3), control, scheme)
    energy_ok(amg)
    assert amg.steps == direct.steps and np.allclose(amg.time, direct.time, rtol=1e-6, atol=0)
    th = tr.steady(2e-3)
    assert np.abs(amg.final - th).max() < 1e-6 * np.abs(th).max()
    assert np.abs(amg.final - direct.final).max() < 1e-9 * np.abs(th).max()
    assert amg.cg_iterations < 10 * (amg.steps + amg.rejected), amg.summary()
    # the cycle on γ(K + rC) is γ⁻¹ times the cycle on K + rC (the coarse levels are scaled)
    s, r = tr.system, 1e6
    cycle = transient._SurrogateVCycle((s.K_surrogate + r * sp.diags(s.C_diag)).tocsr())
    A = (s.K + r * s.C).tocsr()
    b = np.random.default_rng(0).standard_normal(A.shape[0])
    assert len(cycle.levels) >= 1   # a coarse correction
    assert np.allclose(cycle.apply((0.5 * A).tocsr(), 0.5, b), 2.0 * cycle.apply(A, 1.0, b), rtol=1e-12, atol=0)
