"""Linear dispersion relation for surface gravity waves, ω² = g·k·tanh(k·h).

The wavenumber is found by Newton iteration on x·tanh(x) = ω²h/g (x = kh), started from the
explicit approximation of Guo (2002), which is within 0.75 % for all kh, so a few steps reach
machine precision from shallow (kh → 0) to deep (kh → ∞) water.
"""
from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

G = 9.81  # m/s², the value the SPH and RANS models use

_MAX_NEWTON_STEPS = 8
_RELATIVE_TOLERANCE = 1e-13


def _positive_finite(value: ArrayLike, name: str) -> np.ndarray:
    array = np.asarray(value, dtype=float)
    if not np.all(np.isfinite(array)) or np.any(array <= 0.0):
        raise ValueError(f"{name}: must be finite and > 0, got {value!r}")
    return array


def wavenumber(omega: ArrayLike, depth: ArrayLike, g: float = G) -> float | np.ndarray:
    """Wavenumber k (rad/m) of a linear wave of angular frequency ω (rad/s) in depth h (m).

    Accepts scalars or broadcastable arrays; returns a float for scalar input.
    """
    omega_a = _positive_finite(omega, "omega")
    depth_a = _positive_finite(depth, "depth")
    g_a = _positive_finite(g, "g")
    y = omega_a**2 * depth_a / g_a
    # Guo (2002): kh ≈ y·(1 − exp(−y^{5/4}))^{−2/5}; expm1 keeps it exact for tiny y.
    x = y / (-np.expm1(-(y**1.25))) ** 0.4
    for _ in range(_MAX_NEWTON_STEPS):
        tanh_x = np.tanh(x)
        step = (x * tanh_x - y) / (tanh_x + x * (1.0 - tanh_x**2))
        x = x - step
        if np.all(np.abs(step) <= _RELATIVE_TOLERANCE * x):
            break
    k = x / depth_a
    return float(k) if k.ndim == 0 else k


def wavelength(period: ArrayLike, depth: ArrayLike, g: float = G) -> float | np.ndarray:
    """Wavelength L = 2π/k (m) of a linear wave of period T (s) in depth h (m)."""
    period_a = _positive_finite(period, "period")
    return 2.0 * np.pi / wavenumber(2.0 * np.pi / period_a, depth, g)


def piston_m1(period: ArrayLike, depth: ArrayLike, g: float = G) -> float | np.ndarray:
    """Biesel (1951) piston transfer function m1 = H/S = 2(cosh 2kh − 1)/(sinh 2kh + 2kh) of a linear wave of
    period T (s) in depth h (m): the stroke S of a piston making height H."""
    omega = 2.0 * np.pi / _positive_finite(period, "period")
    kh = wavenumber(omega, depth, g) * np.asarray(depth, dtype=float)
    m1 = 2.0 * (np.cosh(2.0 * kh) - 1.0) / (np.sinh(2.0 * kh) + 2.0 * kh)
    return float(m1) if np.ndim(m1) == 0 else m1


def group_velocity(period: ArrayLike, depth: ArrayLike, g: float = G) -> float | np.ndarray:
    """Group velocity c_g = c/2 (1 + 2kh/sinh 2kh) (m/s) of a linear wave of period T (s) in depth h (m)."""
    omega = 2.0 * np.pi / _positive_finite(period, "period")
    k = wavenumber(omega, depth, g)
    kh = k * np.asarray(depth, dtype=float)
    with np.errstate(over="ignore"):  # deep water: sinh(2kh) overflows to inf and the term is 0, as it should be
        cg = 0.5 * omega / k * (1.0 + 2.0 * kh / np.sinh(2.0 * kh))
    return float(cg) if np.ndim(cg) == 0 else cg


def evanescent_wavenumbers(omega: float, depth: float, count: int, g: float = G) -> np.ndarray:
    """The first `count` evanescent roots κ_n (rad/m, increasing) of ω² = −g·κ·tan(κ·h): the modes
    cos(κ_n(z + h))·e^{−κ_n|x|} of linear waves in depth h, one in each ((n − ½)π/h, nπ/h)."""
    omega = float(_positive_finite(omega, "omega"))
    depth = float(_positive_finite(depth, "depth"))
    if count < 0:
        raise ValueError(f"count: must be >= 0, got {count!r}")
    y = omega**2 * depth / g
    n_pi = np.pi * np.arange(1, count + 1)
    # κh = nπ − δ with tan δ = y/(nπ − δ): the map δ -> arctan(y/(nπ − δ)) contracts by at most 1/π, from any
    # δ in (0, π/2), and stays accurate where the root crowds nπ (long waves, high n)
    delta = np.full(count, 0.25 * np.pi)
    for _ in range(60):
        new = np.arctan(y / (n_pi - delta))
        converged = np.all(np.abs(new - delta) <= 1e-15 * n_pi)
        delta = new
        if converged:
            break
    return (n_pi - delta) / depth
