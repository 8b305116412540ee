r"""Closed-form solutions of the linear pieces of the closed loop.

In the coordinates u = x − x_d and s = u̇ + λu every semantics has u̇ = −λu + s.
While ṡ = c is constant (reaching, or outside a boundary layer)

.. math::

    u(\tau) = u_0 e^{-\lambda\tau} + s_0\,\varphi_1(\tau) + c\,\varphi_2(\tau),
    \qquad s(\tau) = s_0 + c\tau,

and inside a boundary layer (ṡ = −βs + δ, β = k/φ) the convolution
ψ(λ, β, τ) = ∫_0^τ e^{−λ(τ−σ)} e^{−βσ} dσ appears.
"""

from __future__ import annotations

from typing import Any

import numpy as np


def phi1(lam: np.ndarray, t: Any) -> np.ndarray:
    """φ1(t) = (1 − e^{−λt})/λ = ∫_0^t e^{−λσ} dσ."""
    return -np.expm1(-lam * t) / lam


def phi2(lam: np.ndarray, t: Any) -> np.ndarray:
    """φ2(t) = (t − φ1(t))/λ = ∫_0^t e^{−λ(t−σ)} σ dσ = (λt + expm1(−λt))/λ².

    The absolute rounding error is about ε t/λ, negligible next to the positions.
    """
    x = lam * t
    return (x + np.expm1(-x)) / (lam * lam)


def psi(lam: np.ndarray, beta: np.ndarray, t: Any) -> np.ndarray:
    """ψ(t) = ∫_0^t e^{−λ(t−σ)} e^{−βσ} dσ = e^{−λt} (e^{(λ−β)t} − 1)/(λ − β), stably.

    0 ≤ ψ(t) < 1/max(λ, β) for every t ≥ 0 (bound the integrand by either factor).
    """
    d = lam - beta
    dt = d * t
    small = np.abs(dt) < 1e-8
    ratio = np.where(small, t * (1.0 + 0.5 * dt),
                     np.expm1(np.where(small, 1.0, dt)) / np.where(small, 1.0, d))
    return np.exp(-lam * t) * ratio


def reach(lam: np.ndarray, u: np.ndarray, s: np.ndarray, c: np.ndarray,
          tau: Any) -> tuple[np.ndarray, np.ndarray]:
    """u and s at tau with ṡ = c constant and u̇ = −λu + s, from (u, s)."""
    return u * np.exp(-lam * tau) + s * phi1(lam, tau) + c * phi2(lam, tau), s + c * tau
