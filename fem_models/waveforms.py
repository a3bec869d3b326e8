"""Heater power waveforms P(t) for the transient body (:mod:`fem_models.transient`).

A waveform is P(t) in W together with what the time stepper must respect: its *breakpoints*
(times where P jumps: the stepper lands on them and restarts its multistep history, since the
solution's time derivative jumps there) and its largest step (a smooth waveform is resolved by
``steps_per_period`` steps per period).
"""
from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np

from tfc.errors import ConfigError, Problem

__all__ = ["Waveform", "PowerStep", "PulseTrain", "Sinusoid"]


class Waveform(ABC):
    """Base class: ``power(t)`` (W, vectorized), ``breakpoints`` (s), ``max_step`` (s)."""

    #: Times (s) where P jumps.
    breakpoints: tuple[float, ...] = ()
    #: Largest step that resolves the waveform (inf: none).
    max_step: float = float("inf")

    @abstractmethod
    def power(self, t):
        """P(t), W, at the times ``t`` (scalar or array)."""

    def initial_power(self) -> float:
        """P(0⁻): the power of the state before the run (a step at t = 0 starts from ``before``)."""
        return float(self.power(np.nextafter(0.0, -1.0)))

    def right_power(self, t: float) -> float:
        """P(t⁺): the power just after ``t`` (the value that holds on the step that starts at t)."""
        return float(self.power(np.nextafter(float(t), np.inf)))

    def energy(self, t0: float, t1: float, n: int = 20001) -> float:
        """∫ P dt over [t0, t1], J (piecewise exact between breakpoints by Simpson's rule)."""
        cuts = [t0] + [b for b in self.breakpoints if t0 < b < t1] + [t1]
        out = 0.0
        for a, b in zip(cuts[:-1], cuts[1:]):
            t = np.linspace(a, b, n)
            p = self.power(0.5 * (t[1:] + t[:-1]))  # midpoints: never on a jump
            out += float(np.sum(p * np.diff(t)))
        return out


def _check(name: str, value: float, allowed: str, ok: bool, problems: list[Problem]) -> None:
    if not ok:
        problems.append(Problem(name, allowed, value))


@dataclass(frozen=True)
class PowerStep(Waveform):
    """P = ``before`` for t < ``at``, ``after`` from then on (W, s)."""

    before: float
    after: float
    at: float = 0.0

    def __post_init__(self) -> None:
        p: list[Problem] = []
        for n in ("before", "after"):
            v = getattr(self, n)
            _check(f"power.{n}", v, "must be a finite power >= 0 W", np.isfinite(v) and v >= 0, p)
        _check("power.at", self.at, "must be a finite time >= 0 s", np.isfinite(self.at) and self.at >= 0, p)
        if p:
            raise ConfigError(p)

    @property
    def breakpoints(self) -> tuple[float, ...]:  # type: ignore[override]
        return (float(self.at),)

    def power(self, t):
        return np.where(np.asarray(t, float) < self.at, self.before, self.after)


@dataclass(frozen=True)
class PulseTrain(Waveform):
    """``count`` pulses of ``high`` W (else ``low``), each ``width`` s long, one every ``period`` s,
    the first starting at ``start``."""

    low: float
    high: float
    period: float
    width: float
    count: int
    start: float = 0.0

    def __post_init__(self) -> None:
        p: list[Problem] = []
        for n in ("low", "high"):
            v = getattr(self, n)
            _check(f"pulse.{n}", v, "must be a finite power >= 0 W", np.isfinite(v) and v >= 0, p)
        _check("pulse.period", self.period, "must be a finite time > 0 s",
               np.isfinite(self.period) and self.period > 0, p)
        _check("pulse.width", self.width, "must lie in (0, period)",
               np.isfinite(self.width) and 0 < self.width < self.period, p)
        _check("pulse.count", self.count, "must be an integer >= 1", int(self.count) == self.count and self.count >= 1, p)
        if p:
            raise ConfigError(p)

    @property
    def breakpoints(self) -> tuple[float, ...]:  # type: ignore[override]
        on = self.start + self.period * np.arange(int(self.count))
        return tuple(float(v) for v in np.sort(np.concatenate([on, on + self.width])))

    def power(self, t):
        t = np.asarray(t, float)
        k = np.floor((t - self.start) / self.period)
        phase = t - self.start - k * self.period
        on = (k >= 0) & (k < self.count) & (phase < self.width)
        return np.where(on, self.high, self.low)


@dataclass(frozen=True)
class Sinusoid(Waveform):
    """P = ``mean`` + ``amplitude`` sin(2π f t) (W), resolved by ``steps_per_period`` steps."""

    mean: float
    amplitude: float
    frequency: float
    steps_per_period: int = 48

    def __post_init__(self) -> None:
        p: list[Problem] = []
        _check("sine.frequency", self.frequency, "must be a finite frequency > 0 Hz",
               np.isfinite(self.frequency) and self.frequency > 0, p)
        _check("sine.amplitude", self.amplitude, "must satisfy 0 <= amplitude <= mean (power >= 0)",
               np.isfinite(self.amplitude) and 0 <= self.amplitude <= self.mean, p)
        _check("sine.steps_per_period", self.steps_per_period, "must be an integer >= 8",
               int(self.steps_per_period) == self.steps_per_period and self.steps_per_period >= 8, p)
        if p:
            raise ConfigError(p)

    @property
    def max_step(self) -> float:  # type: ignore[override]
        return 1.0 / (self.frequency * self.steps_per_period)

    def power(self, t):
        return self.mean + self.amplitude * np.sin(2 * np.pi * self.frequency * np.asarray(t, float))
