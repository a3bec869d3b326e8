"""Step and frequency response of a linear response y(t) to a heater power change (issue 16).

* Settle times: the first time the step response reaches a fraction of its final change
  (linear interpolation between samples).
* Frequency response from a step: for a linear time-invariant system with the step response
  :math:`y(t)` to a power step :math:`\\Delta P` (from equilibrium), the transfer function is the
  Fourier transform of the impulse response :math:`\\dot y/\\Delta P`,

  .. math::

      G(j\\omega) = \\frac{1}{\\Delta P}\\int_0^\\infty \\dot y(t)\\,e^{-j\\omega t}\\,dt
      = \\frac{1}{\\Delta P}\\Big[\\sum_k m_k\\,\\frac{e^{-j\\omega t_k} - e^{-j\\omega t_{k+1}}}{j\\omega}
        + \\frac{(y_\\infty - y_N)\\,e^{-j\\omega t_N}}{1 + j\\omega\\tau_N}\\Big],

  exact for the piecewise-linear interpolant (slopes :math:`m_k`) of the samples, plus the tail
  after the last sample :math:`t_N` as one exponential approach to the final value
  :math:`y_\\infty` with :math:`\\tau_N = (y_\\infty - y_N)/\\dot y_N`.
* Sine fit: amplitude and phase of the periodic part over the last periods by linear least
  squares on :math:`\\{1, t, t^2, \\sin\\omega t, \\cos\\omega t\\}` (the polynomial absorbs the
  slow modes' decaying start-up transient, which is smooth over a few periods).
* −3 dB bandwidth: the lowest frequency where :math:`|G| = |G(0)|/\\sqrt2` (log interpolation).
"""
from __future__ import annotations

import numpy as np

__all__ = ["settle_times", "step_frequency_response", "fit_sine", "bandwidth_3db"]


def settle_times(t: np.ndarray, y: np.ndarray, y_final: float, fractions=(0.63, 0.9, 0.99),
                 y0: float | None = None) -> dict[float, float | None]:
    """First time at which ``y`` has covered each fraction of ``y_final − y0`` (None: not
    within the samples)."""
    t, y = np.asarray(t, float), np.asarray(y, float)
    y0 = float(y[0]) if y0 is None else float(y0)
    span = float(y_final) - y0
    out: dict[float, float | None] = {}
    if span == 0:
        return {f: 0.0 for f in fractions}
    s = (y - y0) / span
    for f in fractions:
        idx = np.flatnonzero(s >= f)
        if idx.size == 0:
            out[f] = None
            continue
        k = int(idx[0])
        if k == 0:
            out[f] = float(t[0])
            continue
        a, b = s[k - 1], s[k]
        out[f] = float(t[k - 1] + (f - a) / (b - a) * (t[k] - t[k - 1]))
    return out


def step_frequency_response(t: np.ndarray, y: np.ndarray, y_final: float, dP: float,
                            frequencies: np.ndarray) -> np.ndarray:
    """Complex G(j 2π f) per unit power from a step response (see module docstring).

    Parameters
    ----------
    t, y : ndarray
        Samples of the step response from t[0] = 0 (the step instant, y[0] the equilibrium).
    y_final : float
        Final (steady) value.
    dP : float
        Power step.
    frequencies : ndarray
        Hz (> 0).
    """
    t, y = np.asarray(t, float), np.asarray(y, float)
    w = 2 * np.pi * np.asarray(frequencies, float)[:, None]
    m = np.diff(y) / np.diff(t)
    e = np.exp(-1j * w * t[None, :])
    body = np.sum(m[None, :] * (e[:, :-1] - e[:, 1:]), axis=1) / (1j * w[:, 0])
    rest = float(y_final) - y[-1]
    slope = m[-1]
    tail = 0.0
    if rest != 0.0:
        tau = rest / slope if slope * rest > 0 else 0.0
        tail = rest * np.exp(-1j * w[:, 0] * t[-1]) / (1 + 1j * w[:, 0] * tau)
    return (body + tail) / float(dP)


def fit_sine(t: np.ndarray, y: np.ndarray, frequency: float) -> tuple[float, float, float]:
    """(amplitude, phase rad, rms residual) of y ≈ poly2(t) + A sin(ωt + φ)."""
    t, y = np.asarray(t, float), np.asarray(y, float)
    w = 2 * np.pi * frequency
    tc = (t - t.mean()) / max(np.ptp(t), 1e-300)
    X = np.column_stack([np.ones_like(t), tc, tc ** 2, np.sin(w * t), np.cos(w * t)])
    coef, *_ = np.linalg.lstsq(X, y, rcond=None)
    a, b = coef[3], coef[4]   # a sin + b cos = A sin(ωt + φ)
    res = y - X @ coef
    return float(np.hypot(a, b)), float(np.arctan2(b, a)), float(np.sqrt(np.mean(res ** 2)))


def bandwidth_3db(frequencies: np.ndarray, gain: np.ndarray, dc_gain: float) -> float | None:
    """Lowest frequency (Hz) at which ``|gain|`` falls to ``|dc_gain|/√2`` (None: not in range)."""
    f, g = np.asarray(frequencies, float), np.abs(np.asarray(gain))
    level = abs(dc_gain) / np.sqrt(2.0)
    below = np.flatnonzero(g <= level)
    if below.size == 0:
        return None
    k = int(below[0])
    if k == 0:
        return float(f[0])
    x0, x1 = np.log(f[k - 1]), np.log(f[k])
    y0, y1 = np.log(g[k - 1]), np.log(g[k])
    return float(np.exp(x0 + (np.log(level) - y0) / (y1 - y0) * (x1 - x0)))
