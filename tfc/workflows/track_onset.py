"""Static contact-onset references of the dynamic touch-down, with the dynamics' own interface law
(docs/dynamic_touchdown.md §4.1; spec §3, §4, §8.2, §9.5–§9.6).

The static contact-onset criterion of ``tfc touchdown`` applies the static solver's contact law to a
*flat* disk. The dynamic runs fly over a moving rough track with the dynamics' interface law
(:class:`tfc.dynamics.interface_forces.InterfaceSolver`: elastic contact at FH ≤ 0, asperity
contact in 0 < FH < h_glide). Two static references of the *same* interface are computed on the
coupled equilibria, each the power at which its contact force reaches the onset threshold
:math:`F_{on} = f_c F_0` (``contact_fraction`` × preload):

* **flat**: :math:`F_{flat}(P) = F_c[FH_P]`, the dynamics' law on the equilibrium spacing
  :math:`FH_P(x, y)` of the flat disk;
* **track** (a slider that does not follow the track): the time mean over the statistics window
  :math:`[t_s, t_s + T]` of the dynamics' law on the equilibrium spacing lowered by the moving track,

  .. math:: F_{track}(P) = \\frac{1}{N}\\sum_{k=1}^{N} F_c\\big[FH_P(x, y) - z_d(x, y, t_k)\\big],

  :math:`z_d` the disk height the dynamic run sees (:func:`tfc.dynamics.tracks.track_height_on_grid`,
  same track, speed, skew, ξ0), :math:`t_k` uniform over the window.

Because the contact law is convex in the spacing (asperity contact grows exponentially as FH
falls), a fluctuating gap has a larger mean contact force than its mean (Jensen's inequality):
:math:`F_{track} \\ge F_{flat}` for a zero-mean track segment, so :math:`P_{track} \\le P_{flat}`.
A flying slider follows the track's long wavelengths (less fluctuation than the rigid slider), but
its lightly damped air-bearing modes are driven by the track and, once it touches, by the contact
(more fluctuation). Expected, and measured on the built-in femto case (docs/dynamic_touchdown.md
§8): :math:`P_{dyn} \\le P_{flat}` (equal on a smooth disk) and :math:`P_{dyn} \\approx P_{track}`
at short windows, below it where contact-excited bouncing builds up — the dynamic touch-down over
a rough moving track is *not* later than the static onset of the same law.
"""
from __future__ import annotations

import logging
from dataclasses import dataclass, field
from typing import Any, Callable, Mapping

import numpy as np

log = logging.getLogger(__name__)

#: most time samples of the statistics window in the track reference (uniform; the dynamic run's
#: statistics use one sample per step, which the reference matches up to this cap on its cost)
MAX_WINDOW_SAMPLES = 400


@dataclass
class OnsetReference:
    """Contact force of the dynamics' interface law on a static spacing field, flat or under the track.

    Attributes
    ----------
    solver : InterfaceSolver
        The dynamics' interface law on the coupled loop's grid.
    heights : callable ``t -> (nx, ny) ndarray`` or None
        Disk height :math:`z_d(x, y, t)` the dynamic runs see (m); None: no track.
    times : ndarray
        Sample times :math:`t_k` of the statistics window (s).
    """

    solver: Any
    heights: Callable[[float], np.ndarray] | None = None
    times: np.ndarray = field(default_factory=lambda: np.zeros(0))

    @property
    def samples(self) -> int | None:
        """Number of window samples of the track mean (None without a track)."""
        return None if self.heights is None else int(self.times.size)

    def flat_force(self, spacing: np.ndarray) -> float:
        """Contact force (elastic + asperity, N) on the flat disk: :math:`F_c[FH]`."""
        return float(self.solver.evaluate(np.asarray(spacing, float)).contact_force)

    def track_force(self, spacing: np.ndarray) -> float | None:
        """Time-mean contact force (N) of a rigid slider at ``spacing`` over the moving track
        (module doc); None without a track. One (nx, ny) height field at a time: no (N, nx, ny)
        array is held."""
        if self.heights is None:
            return None
        fh = np.asarray(spacing, float)
        return float(np.mean([self.solver.evaluate(fh - self.heights(t)).contact_force for t in self.times]))


def window_times(settle: float, duration: float, step: float) -> np.ndarray:
    """Uniform sample times of the statistics window ``[settle, duration]`` (s): one per dynamics
    step, at most :data:`MAX_WINDOW_SAMPLES`."""
    n = int(min(MAX_WINDOW_SAMPLES, max(2, round((duration - settle) / step) + 1)))
    return np.linspace(settle, duration, n)


def onset_reference(setup: Any, case: Any, model: Any) -> OnsetReference:
    """The :class:`OnsetReference` of a parsed dynamics ``setup`` (the workflow's
    ``[dynamic_touchdown.dynamics]``) on the coupled loop ``model``'s grid: the interface law
    (:func:`tfc.config.dynamics.build_interface`) and the track (:func:`tfc.config.two_dof.build_track`)
    of the dynamic runs, moved as they move it (:func:`tfc.dynamics.tracks.track_height_on_grid`)."""
    from ..assembly import static_problem
    from ..config.dynamics import build_interface
    from ..config.two_dof import build_track
    from ..dynamics.interface_forces import InterfaceSolver
    from ..dynamics.tracks import track_height_on_grid

    law = build_interface(setup.interface, static_problem(case).interface)
    ab = model.airbearing
    solver = InterfaceSolver(law, model.grid, ab.cond)
    disk = setup.disk
    mode = disk.get("mode", "moving")
    if disk["kind"] not in ("synthetic", "track") or mode == "flat":
        return OnsetReference(solver)
    track, _ = build_track(disk)
    x, y, xi0 = model.grid.x, model.grid.y, disk.get("xi0", 0.0) or 0.0

    def heights(t: float) -> np.ndarray:
        return track_height_on_grid(track, x, y, t, ab.cond.speed, ab.cond.skew, mode, xi0)

    return OnsetReference(solver, heights, window_times(setup.stats_start, setup.duration, setup.step))


def onset_power(path: Any, force: Callable[[Any], float], threshold: float, *, tol: float,
                max_power: float, what: str, search: bool = True) -> dict[str, Any]:
    """The power (W) at which ``force(point)`` of the coupled equilibria on ``path`` (a
    :class:`~tfc.coupling.continuation.PowerPath`) reaches ``threshold`` (N): the bisection/secant
    search of the static touch-down (:func:`tfc.coupling.touchdown.find_touchdown`) on
    :math:`F_{on} - F(P)`, from the path's converged points (``search = False``: no new solve, the
    crossing interpolated between the converged points that bracket it). Returns ``{"power_mW"`` (linear
    interpolation inside the final bracket), ``"bracket_mW"``, ``"termination"}``; ``power_mW =
    None`` when no crossing is found below ``max_power`` (the reason in ``termination``)."""
    from ..coupling.continuation import PathValues
    from ..coupling.touchdown import find_touchdown
    from ..errors import ConvergenceError
    from .touchdown import first_upper_guess

    cache: dict[float, float] = {}

    def measure(pt) -> float:
        # PathValues re-reads every point at each look-up: evaluate each equilibrium once
        P = float(pt.power)
        if P not in cache:
            cache[P] = threshold - force(pt)
        return cache[P]

    known = PathValues(path, measure)
    vals = dict(known.items())
    above = [P for P, v in vals.items() if v is not None and v > 0.0]
    lo = max(above) if above else 0.0
    past = [P for P, v in vals.items() if P > lo and (v is None or v <= 0.0)]
    hi = min(past) if past else first_upper_guess(known, lo, 0.0, max_power)
    out: dict[str, Any] = {"power_mW": None, "bracket_mW": None, "termination": None}
    if not search:
        if not past or vals[hi] is None or not above:
            out["termination"] = "no crossing among the sweep powers"
            return out
        f0, f1 = vals[lo], vals[hi]
        out.update(power_mW=(lo + (hi - lo) * f0 / (f0 - f1)) * 1e3, bracket_mW=[lo * 1e3, hi * 1e3],
                   termination="sweep")
        return out
    try:
        res = find_touchdown(lambda P: measure(path.solve(P)), lo, hi, threshold=0.0, tol=tol,
                             max_power=max_power, logger=log, known=known, what=what)
    except ConvergenceError as exc:
        out["termination"] = str(exc).splitlines()[0]
        log.warning("%s: no onset found (%s)", what, out["termination"])
        return out
    out.update(power_mW=res.estimate * 1e3, bracket_mW=[res.bracket[0] * 1e3, res.bracket[1] * 1e3],
               termination=res.termination)
    return out


def bounds_relation(dynamic_mW: float | None, track_mW: float | None, flat_mW: float | None,
                    tol_mW: float = 0.0) -> dict[str, Any]:
    """Where the dynamic touch-down lies against the two static references: ``"below_flat_onset"``
    (:math:`P_{dyn} \\le P_{flat}`: the fluctuating gap touches no later than the flat-disk statics)
    and ``"above_track_onset"`` (:math:`P_{dyn} \\ge P_{track}`: no earlier than a rigid slider over
    the track; false where the slider's own vibration amplifies the gap fluctuation), each within
    ``tol_mW`` (the power resolution: the references' search tolerance); None where a power is
    missing."""
    def le(a, b):
        return None if a is None or b is None else bool(a <= b + tol_mW)

    return {"above_track_onset": le(track_mW, dynamic_mW), "below_flat_onset": le(dynamic_mW, flat_mW),
            "tolerance_mW": tol_mW}


def reference_rows(points: Mapping[float, Any], ref: OnsetReference) -> dict[float, dict[str, float]]:
    """Per equilibrium: the dynamics' law contact force on the flat disk and under the track (mN)."""
    out = {}
    for P, pt in points.items():
        sp = pt.static.spacing
        tr = ref.track_force(sp)
        out[P] = {"static_flat_contact_force_mN": ref.flat_force(sp) * 1e3,
                  "static_track_contact_force_mN": None if tr is None else tr * 1e3}
    return out
