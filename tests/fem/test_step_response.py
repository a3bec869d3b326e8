"""Settle times, frequency response from a step, sine fits and the −3 dB bandwidth
(fem_models.step_response), on a first-order system and on the FE body transient."""
import numpy as np
import pytest

from fem_models import AbsLoad
from fem_models.step_response import bandwidth_3db, fit_sine, settle_times, step_frequency_response
from fem_models.transient import BodyTransient, StepControl
from fem_models.waveforms import PowerStep, Sinusoid

from test_transient import ALPHA, K_W, slab_body


def test_first_order_system():
    """y = K ΔP (1 − e^{−t/τ}): times τ ln(1/(1−f)), G = K/(1 + jωτ), bandwidth 1/(2πτ)."""
    tau, gain, dP = 1e-3, 2.0, 3.0
    t = np.concatenate([[0.0], np.geomspace(1e-9, 20 * tau, 4000)])
    y = gain * dP * (1 - np.exp(-t / tau))
    st = settle_times(t, y, gain * dP)
    for f in (0.63, 0.9, 0.99):
        assert st[f] == pytest.approx(-tau * np.log(1 - f), rel=1e-5)
    freqs = np.geomspace(1.0, 1e4, 41)   # ω τ up to 63; the samples resolve these periods
    G = step_frequency_response(t, y, gain * dP, dP, freqs)
    exact = gain / (1 + 2j * np.pi * freqs * tau)
    assert np.max(np.abs(G - exact) / np.abs(exact)) < 2e-3
    assert bandwidth_3db(freqs, G, gain) == pytest.approx(1 / (2 * np.pi * tau), rel=2e-3)
    # the sine fit recovers amplitude and phase over a drifting baseline
    tt = np.linspace(0, 3e-3, 301)
    amp, ph, rms = fit_sine(tt, 1.0 + 50 * tt + 0.3 * np.sin(2 * np.pi * 1e3 * tt - 0.4), 1e3)
    assert amp == pytest.approx(0.3, rel=1e-9) and ph == pytest.approx(-0.4, abs=1e-9) and rms < 1e-9
    assert settle_times(t, y, 10 * gain * dP)[0.99] is None


def test_sine_response_matches_the_step_transfer_function():
    """The FE body's protrusion per mW from sine runs equals the step's transfer function within 2 %."""
    Lz = 60e-6
    body = slab_body(Lz, hz=6e-6)
    tr = BodyTransient(body, AbsLoad(htc=2 * K_W / Lz))
    x, y = body.body.transducer
    g, p0 = tr.protrusion_probe(x, y)
    tau = Lz ** 2 / ALPHA
    P1, amp = 2e-3, 0.5e-3
    step = tr.run(PowerStep(P1 - amp, P1), StepControl(t_end=30 * tau, dt_initial=1e-6 * tau, tolerance=1e-6),
                  "bdf2", probes={"p": g})
    y_fin = float(tr.steady(P1) @ g)
    for f in (0.2 / tau, 1.0 / tau, 5.0 / tau):
        G = step_frequency_response(step.time, step.probes["p"], y_fin, amp, [f])[0]
        n = 8
        run = tr.run(Sinusoid(P1, amp, f, steps_per_period=64), StepControl(t_end=n / f, dt_initial=1 / (64 * f)),
                     "bdf2", theta0=tr.steady(P1), probes={"p": g})
        keep = run.time >= (n - 3) / f
        a, ph, _ = fit_sine(run.time[keep], run.probes["p"][keep], f)
        assert a / amp == pytest.approx(abs(G), rel=0.02), f
        assert ph == pytest.approx(np.angle(G), abs=np.radians(2.0)), f
