"""Compiled face-flux kernels (tfc.airbearing.kernels) against the NumPy reference (spec §6.2, §6.4, §6.5).

Both paths evaluate the same formulas in the same order, so they agree to round-off: each face's
flux and derivatives within 1e-13 of that face's own scale (|∂F/∂P_L|·P_L + |∂F/∂P_R|·P_R for F,
|∂F/∂P_L| + |∂F/∂P_R| for the pressure derivatives, the reference's |∂F/∂h| · |∂h/∂q| summed over
the sub-segments for the attitude derivatives), and a static solve gives the same attitude.
"""
from __future__ import annotations

import numpy as np
import pytest

from tfc.airbearing import Attitude, OperatingConditions, StaticAirBearing
from tfc.airbearing import kernels
from tfc.airbearing.flow_factors import SLIP_MODELS, FlowFactor, get_slip_model
from tfc.airbearing.gridgen import graded_grid
from tfc.airbearing.reynolds import face_fluxes, series_face_fluxes
from tfc.errors import ConfigError

needs_numba = pytest.mark.skipif(not kernels.numba_available(), reason="numba (extra 'fast') not installed")
MODELS = ("continuum", "first-order", "second-order", "wb1", "wb2", "mitsuya", "fk", "fk-wb2")
KW = dict(p0=101325.0, mu=1.8e-5, mean_free_path=65e-9)
TOL = 1e-13


def _both(monkeypatch, fn):
    out = {}
    for backend in ("numpy", "numba"):
        monkeypatch.setenv(kernels.KERNELS_ENV, backend)
        out[backend] = fn()
    return out["numpy"], out["numba"]


def _close(ref, new, scale, what):
    err = np.abs(new - ref) / np.where(scale > 0, scale, 1.0)
    assert np.all(np.isfinite(new)) and err.max() <= TOL, (what, float(err.max()))


def _random_faces(rng, nf):
    """Faces over every branch: D below, inside and above the FK table, spacings through the
    fk-wb2 blending band (0.25–0.35 nm), |z| below 1e-3 (central), around 1 and ≫ 1 (upwind)."""
    PL, PR = 0.05 + 4 * rng.random(nf), 0.05 + 4 * rng.random(nf)
    h = 10 ** rng.uniform(np.log10(0.2e-9), np.log10(5e-6), nf)
    h[: nf // 8] = 0.2e-9 + 0.2e-9 * rng.random(nf // 8)
    Un = 30 * rng.standard_normal(nf) * 10 ** rng.uniform(-8, 0, nf)
    delta = 10 ** rng.uniform(-7, -4.5, nf)
    return PL, PR, h, Un, delta


def test_kernel_choice_follows_the_environment(monkeypatch):
    monkeypatch.setenv(kernels.KERNELS_ENV, "numpy")
    assert kernels.kernel_backend() == "numpy"
    monkeypatch.setenv(kernels.KERNELS_ENV, "auto")
    assert kernels.kernel_backend() == ("numba" if kernels.numba_available() else "numpy")
    monkeypatch.setenv(kernels.KERNELS_ENV, "fortran")
    with pytest.raises(ConfigError, match="TFC_KERNELS"):
        kernels.kernel_backend()


def test_numba_asked_for_but_missing_falls_back_with_a_warning(monkeypatch, caplog):
    monkeypatch.setattr(kernels, "_NUMBA", False)
    monkeypatch.setattr(kernels, "_WARNED", False)
    monkeypatch.setenv(kernels.KERNELS_ENV, "numba")
    with caplog.at_level("WARNING", logger="tfc.airbearing.kernels"):
        assert kernels.kernel_backend() == "numpy"
    assert "TFC_KERNELS=numba" in caplog.text
    x = np.ones(3)
    ff = face_fluxes(x, x, 1e-8 * x, x, 1e-6 * x, model=get_slip_model("fk"), **KW)   # the NumPy path
    assert np.all(np.isfinite(ff.F))


def test_a_model_without_closed_form_takes_the_numpy_path(monkeypatch):
    """A user's slip model (no ``family``) is evaluated by its own function on either setting."""
    monkeypatch.setenv(kernels.KERNELS_ENV, "numba")
    base = get_slip_model("wb2")
    custom = FlowFactor("mine", base.fn)
    assert kernels.plain_face_fluxes(1.0, 1.0, 1e-8, 1.0, 1e-6, model=custom, want_dh=False, **KW) is None
    assert all(SLIP_MODELS.get(name, "m").family for name in MODELS)


@needs_numba
@pytest.mark.parametrize("model", MODELS)
def test_plain_faces_match_the_reference(monkeypatch, model):
    PL, PR, h, Un, d = _random_faces(np.random.default_rng(7), 4000)
    kw = dict(KW, model=get_slip_model(model), want_dh=True)
    ref, new = _both(monkeypatch, lambda: face_fluxes(PL, PR, h, Un, d, **kw))
    sp = np.abs(ref.dF_dPL) + np.abs(ref.dF_dPR)
    _close(ref.F, new.F, np.abs(ref.dF_dPL) * PL + np.abs(ref.dF_dPR) * PR, "F")
    _close(ref.dF_dPL, new.dF_dPL, sp, "dF_dPL")
    _close(ref.dF_dPR, new.dF_dPR, sp, "dF_dPR")
    _close(ref.dF_dh, new.dF_dh, np.abs(ref.dF_dh) + sp * (PL + PR) / h, "dF_dh")


@needs_numba
@pytest.mark.parametrize("model", ["wb2", "fk", "fk-wb2"])
@pytest.mark.parametrize("across", [0, 3])
def test_series_faces_match_the_reference(monkeypatch, model, across):
    """Rail-edge faces: chains of 4 sub-segments (one channel, or 3 parallel channels)."""
    rng = np.random.default_rng(11)
    nf, m = 1500, 4
    PL, PR, h, Un, d = _random_faces(rng, nf)
    shape = (m, across, nf) if across else (m, nf)
    # a rail edge inside each chain: a recess 5–200× deeper than the pad on one side
    hs = np.broadcast_to(h, shape) * np.where(rng.random(shape) < 0.5, 1.0, rng.uniform(5, 200, shape))
    basis = np.stack([np.ones(shape), rng.uniform(-1e-4, 1e-4, shape), rng.uniform(-1e-4, 1e-4, shape)], -1)
    kw = dict(KW, model=get_slip_model(model))
    for b in (None, basis):
        ref, new = _both(monkeypatch, lambda: series_face_fluxes(PL, PR, hs, Un, d, basis_seg=b, **kw))
        sp = np.abs(ref.dF_dPL) + np.abs(ref.dF_dPR)
        _close(ref.F, new.F, np.abs(ref.dF_dPL) * PL + np.abs(ref.dF_dPR) * PR, "F")
        _close(ref.dF_dPL, new.dF_dPL, sp, "dF_dPL")
        _close(ref.dF_dPR, new.dF_dPR, sp, "dF_dPR")
        if b is None:
            assert new.dF_dq is None
            continue
        # the derivative by each sub-segment's spacing is bounded by the face's pressure derivatives
        # over the spacing: the per-face scale of ∂F/∂q
        hmin = hs.reshape(m, -1, nf).min(axis=(0, 1))
        scale = np.abs(ref.dF_dq) + (sp * (PL + PR) / hmin)[:, None] * np.abs(basis).reshape(m, -1, nf, 3).max(axis=(0, 1))
        _close(ref.dF_dq, new.dF_dq, scale, "dF_dq")


@needs_numba
@pytest.mark.parametrize("model", ["fk", "fk-wb2"])
def test_real_faces_residual_jacobian_and_static_solve(monkeypatch, two_rail_slider, model):
    """The faces of a slider (rail edges resolved by series faces): residual, Jacobian and
    attitude derivatives of both paths, and the Jacobian against central differences on the
    compiled path."""
    cond = OperatingConditions(omega=1000.0, radius=0.02, skew=0.1)
    ab = StaticAirBearing(two_rail_slider, graded_grid(two_rail_slider, 33, 29), cond, model)
    att = Attitude(12e-9, 110e-6, 4e-6)
    hf = (ab.face_spacing(att), ab.segment_spacing(att))
    assert ab.mixed.size > 50
    P = 1.0 + 1.5 * np.random.default_rng(2).random(ab.n)
    PL, PR = ab.net.gather(P)
    ref, new = _both(monkeypatch, lambda: ab.flux_function(hf, want_dh=True)(PL, PR))
    sp = np.abs(ref.dF_dPL) + np.abs(ref.dF_dPR)
    _close(ref.F, new.F, np.abs(ref.dF_dPL) * PL + np.abs(ref.dF_dPR) * PR, "F")
    _close(ref.dF_dPL, new.dF_dPL, sp, "dF_dPL")
    _close(ref.dF_dPR, new.dF_dPR, sp, "dF_dPR")
    hmin = np.minimum(hf[0], np.full(hf[0].shape, np.inf))
    hmin[ab.mixed] = np.minimum(hmin[ab.mixed], hf[1].min(axis=(0, 1)))
    _close(ref.dF_dq, new.dF_dq, np.abs(ref.dF_dq) + (sp * (PL + PR) / hmin)[:, None] * np.abs(ab.face_basis).max(), "dF_dq")
    Rr, Rn = ab.net.residual(ref.F), ab.net.residual(new.F)
    assert np.abs(Rn - Rr).max() <= 1e-13 * np.abs(ref.F * ab.net.length).max()
    Jr, Jn = ab.net.jacobian(ref), ab.net.jacobian(new)
    assert abs(Jn - Jr).max() <= 1e-13 * abs(Jr).max()
    # the compiled path's Jacobian is the derivative of its residual
    flux = ab.flux_function(hf)
    v = np.random.default_rng(4).standard_normal(ab.n)
    eps = 1e-6
    fd = (ab.net.residual(flux(*ab.net.gather(P + eps * v)).F) - ab.net.residual(flux(*ab.net.gather(P - eps * v)).F)) / (2 * eps)
    np.testing.assert_allclose(Jn @ v, fd, rtol=1e-6, atol=1e-7 * np.abs(fd).max())


@needs_numba
def test_static_flying_attitude_is_the_same_on_both_paths(monkeypatch):
    """The built-in femto slider's static attitude (graded 33², FK–WB2, rail edges in series) on
    both paths: the same Newton iterations, the same attitude to round-off."""
    from tfc.airbearing.setup import make_grid
    from tfc.assembly import static_problem
    from tfc.config import load_case

    pb = static_problem(load_case("builtin:femto-mtp"))
    ab = StaticAirBearing(pb.slider, make_grid(pb.slider, 33, 33, "graded"), pb.conditions, pb.slip_model,
                          face_model=pb.face_model, n_sub=pb.n_sub)
    ref, new = _both(monkeypatch, lambda: ab.solve_attitude(pb.suspension, pb.initial))
    assert new.iterations == ref.iterations
    assert abs(new.fh - ref.fh) < 1e-19 and abs(new.poi_fh[0] - ref.poi_fh[0]) < 1e-19   # 1e-10 nm
    assert abs(new.pitch - ref.pitch) < 1e-15 and abs(new.roll - ref.roll) < 1e-15


@needs_numba
def test_contact_aware_clamp_is_the_same_on_both_paths(monkeypatch):
    """Below the air-bearing spacing floor (interface spacing < 0) the clamped spacings enter the
    compiled fluxes as they enter the reference's: the same balance."""
    import dataclasses
    import math

    from tfc.airbearing.contact_static import ContactAwareAirBearing
    from tfc.airbearing.setup import make_grid
    from tfc.assembly import static_problem
    from tfc.config import load_case

    case = load_case("builtin:femto-tfc", {"interface.contact_model": "ke", "interface.adhesion_model": "ke-idmt"})
    pb = static_problem(case)
    cond = dataclasses.replace(pb.conditions, omega=2000.0 * math.pi / 30.0)
    ab = ContactAwareAirBearing(pb.slider, make_grid(pb.slider, 25, 25, "graded"), cond, pb.slip_model,
                                interface=case.interface, face_model=pb.face_model, n_sub=pb.n_sub, tol=1e-13)
    att = Attitude(-0.5e-9, 40e-6, 1.5e-6)
    assert ab.interface_spacing(att).min() < 0
    ref, new = _both(monkeypatch, lambda: ab.balance(att, pb.suspension))
    assert np.abs(new["sol"].p - ref["sol"].p).max() <= 1e-12 * ref["sol"].p.max()
    np.testing.assert_allclose(new["residual"], ref["residual"], rtol=1e-10, atol=1e-12 * np.abs(ref["residual"]).max())


@needs_numba
def test_network_sums_are_the_same_numbers(monkeypatch, two_rail_slider):
    """Residual, Jacobian values and attitude sensitivity of the face network (the control-volume
    sums) by the compiled kernels: the NumPy bincounts bit for bit (the same additions in the same
    order), Dirichlet faces included."""
    cond = OperatingConditions(omega=1000.0, radius=0.02, skew=0.1)
    ab = StaticAirBearing(two_rail_slider, graded_grid(two_rail_slider, 21, 19), cond, "fk")
    att = Attitude(12e-9, 110e-6, 4e-6)
    hf = (ab.face_spacing(att), ab.segment_spacing(att))
    P = 1.0 + 1.5 * np.random.default_rng(5).random(ab.n)
    monkeypatch.setenv(kernels.KERNELS_ENV, "numpy")
    ff = ab.flux_function(hf, want_dh=True)(*ab.net.gather(P))
    assert np.any(ab.net.left < 0) and np.any(ab.net.right < 0)
    ref = _both(monkeypatch, lambda: (ab.net.residual(ff.F), ab.net.jacobian(ff), ab.net.sensitivity(ff)))
    (Rr, Jr, Cr), (Rn, Jn, Cn) = ref
    assert np.array_equal(Rn, Rr) and np.array_equal(Cn, Cr)
    assert np.array_equal(Jn.indptr, Jr.indptr) and np.array_equal(Jn.indices, Jr.indices)
    assert np.array_equal(Jn.data, Jr.data)
