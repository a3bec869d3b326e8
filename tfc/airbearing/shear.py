"""Air shear on the ABS (spec §6.3).

Sign convention (fixed here and tested): the shear stress is the force per area that the air
exerts **on the slider**, positive along +x / +y. With the disk moving in +x, the Couette drag
on the slider points in +x; the Poiseuille part points down the pressure gradient:

.. math::
    \\tau_x = \\frac{\\mu U_x}{h + 2a\\lambda} - \\frac{h}{2}\\frac{\\partial p}{\\partial x}, \\qquad
    \\tau_y = \\frac{\\mu U_y}{h + 2a\\lambda} - \\frac{h}{2}\\frac{\\partial p}{\\partial y},

with the local mean free path :math:`\\lambda = \\lambda_0 p_0/p` and the slip coefficient
:math:`a = (2-\\alpha)/\\alpha` for momentum accommodation α (first-order slip form; spec §6.3's
printed minus sign on the Couette term refers to the opposite orientation).
"""
from __future__ import annotations

import numpy as np


def shear_stress(grid, p: np.ndarray, h: np.ndarray, Ux: np.ndarray, Uy: np.ndarray, *, mu: float,
                 p0: float, mean_free_path: float, accommodation: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """Shear stress on the slider (Pa) at the nodes, (τ_x, τ_y), each (nx, ny)."""
    a = (2.0 - accommodation) / accommodation
    lam = mean_free_path * p0 / p
    hh = np.maximum(h, 1e-15)
    dpdx = np.gradient(p, grid.x, axis=0)
    dpdy = np.gradient(p, grid.y, axis=1)
    couette = mu / (hh + 2.0 * a * lam)
    return couette * Ux - 0.5 * hh * dpdx, couette * Uy - 0.5 * hh * dpdy


def shear_forces(grid, tau_x: np.ndarray, tau_y: np.ndarray) -> tuple[float, float]:
    """Total shear force on the slider (N), by control-volume quadrature."""
    return grid.integrate(tau_x), grid.integrate(tau_y)


def gradient_matrix(x: np.ndarray):
    """Sparse matrix D of :func:`numpy.gradient` on the nodes ``x`` (second order inside, first
    order at the ends): ``D @ f == np.gradient(f, x)``, so its transpose gives exact adjoints."""
    import scipy.sparse as sp

    x = np.asarray(x, dtype=float)
    n = x.size
    d = np.diff(x)
    hs, hd = d[:-1], d[1:]
    rows = [0, 0, n - 1, n - 1]
    cols = [0, 1, n - 2, n - 1]
    vals = [-1.0 / d[0], 1.0 / d[0], -1.0 / d[-1], 1.0 / d[-1]]
    i = np.arange(1, n - 1)
    rows = np.concatenate([rows, i, i, i])
    cols = np.concatenate([cols, i - 1, i, i + 1])
    vals = np.concatenate([vals, -hd / (hs * (hs + hd)), (hd - hs) / (hs * hd), hs / (hd * (hs + hd))])
    return sp.csr_matrix((vals, (rows, cols)), shape=(n, n))


class ShearMoment:
    r"""Moment of the ABS shear force about the pivot, and its exact derivatives (spec §6.3, §6.6).

    The suspension's dimple (the pivot, the load point) presses on the slider's back face, a
    height :math:`z_l` (the slider thickness) above the ABS, and the flexure holds the slider
    in plane there. The air's shear force :math:`(F_{sx}, F_{sy}) = \iint(\tau_x, \tau_y)\,dA`
    acts in the ABS plane, so about the pivot it adds the pitch-up and roll-up torques

    .. math:: T^s_p = -z_l F_{sx}, \qquad T^s_r = -z_l F_{sy}

    (a drag toward the trailing edge pitches the leading edge down) to the balance
    :math:`M_p + T_p + T^s_p = 0`, :math:`M_r + T_r + T^s_r = 0`. Spec §6.3: the shear "enters the
    pitch/roll balance through its moment arm"; §6.6 takes the moments about the load point, which
    sits on the upper surface (§9.2), so the arm is the mass-centre height plus the height of G below
    the upper surface, the slider thickness. CML Air's balance has the same term (lever: the
    slider thickness). The dynamics carries it as the shear traction at the ABS plus the pivot's
    in-plane reaction (:func:`tfc.dynamics.slider_eom.pivot_reaction`).
    τ is :func:`shear_stress` (so the torque is that of the reported shear force) and the
    quadrature the control-volume one of :func:`shear_forces`.

    ``torques(p, h)`` → :math:`(T^s_p, T^s_r)` (N m); ``derivatives(p, h)`` → (∂T/∂p at the
    nodes, (2, nx, ny), N m/Pa; ∂T/∂h at the nodes, (2, nx, ny), N m/m), exact for the
    discrete τ (the pressure gradient through the transpose of :func:`gradient_matrix`).
    """

    def __init__(self, grid, Ux: np.ndarray, Uy: np.ndarray, *, lever: float, mu: float, p0: float,
                 mean_free_path: float, accommodation: float = 1.0):
        self.grid, self.lever = grid, float(lever)
        self.Ux, self.Uy = np.asarray(Ux, float), np.asarray(Uy, float)
        self.mu, self.p0, self.lam0 = float(mu), float(p0), float(mean_free_path)
        self.accommodation = float(accommodation)
        self.slip = 2.0 * (2.0 - accommodation) / accommodation * self.lam0 * self.p0   # 2aλ0p0 (Pa m)
        self.Dx, self.Dy = gradient_matrix(grid.x), gradient_matrix(grid.y)

    def stresses(self, p: np.ndarray, h: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(τ_x, τ_y) on the slider at the nodes (Pa), :func:`shear_stress`."""
        return shear_stress(self.grid, p, h, self.Ux, self.Uy, mu=self.mu, p0=self.p0,
                            mean_free_path=self.lam0, accommodation=self.accommodation)

    def forces(self, p: np.ndarray, h: np.ndarray) -> tuple[float, float]:
        return shear_forces(self.grid, *self.stresses(p, h))

    def torques(self, p: np.ndarray, h: np.ndarray) -> np.ndarray:
        if self.lever == 0.0:
            return np.zeros(2)
        return -self.lever * np.array(self.forces(p, h))

    def derivatives(self, p: np.ndarray, h: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        A = self.grid.cv_area
        hh = np.maximum(h, 1e-15)
        den = hh + self.slip / p
        c_p = A * self.mu * self.slip / (p * den) ** 2          # ∂(μ/(h + 2aλ0p0/p))/∂p · A
        c_h = -A * self.mu / den ** 2
        Ah = A * hh
        dT_dp = np.stack([c_p * self.Ux - 0.5 * (self.Dx.T @ Ah),
                          c_p * self.Uy - 0.5 * (Ah @ self.Dy)])
        gx, gy = self.Dx @ p, p @ self.Dy.T
        on = (h > 1e-15).astype(float)
        dT_dh = np.stack([(c_h * self.Ux - 0.5 * A * gx) * on, (c_h * self.Uy - 0.5 * A * gy) * on])
        return -self.lever * dT_dp, -self.lever * dT_dh
