"""Steady periodic gravity waves of any height below breaking: the Fourier (stream-function) method of
Rienecker & Fenton (1981), J. Fluid Mech. 104, 119–137.

In the frame moving with the wave (speed c, crest at X = 0, Z up from the bed) the flow is steady with
stream function ψ(X, Z) = −Ū Z + Σ_{j=1..N} B_j sinh(jkZ)/cosh(jkh) cos(jkX). The N + 1 surface
elevations η_m at X_m = mπ/(kN), m = 0 … N (crest to trough), the B_j, k, Ū and the Bernoulli constant R
satisfy, at each η_m, the kinematic condition ψ = −Q and the dynamic one ½|u|² + gη = R, with the mean
depth h, the height H = η_0 − η_N, and c = ω/k. The current is fixed by zero mean mass transport in the
lab frame, Q = c·h: the closed SPH flume's and the absorbing far field's, where the wave's Stokes transport
comes back as a return flow.

What the toolkit takes from it is the wave's mean energy flux through a fixed section,
F = ⟨∫(p + ½ρ|u|² + ρg(z − h)) u dz⟩, against the linear flux ½ρg a₁²c_g of its first harmonic a₁: a
first-order paddle puts in the second, a steep wave with that a₁ carries the first.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .dispersion import G, group_velocity, wavenumber

RHO = 1000.0  # kg/m³, the SPH and RANS water


@dataclass(frozen=True)
class StreamFunctionWave:
    height: float            # crest to trough H (m)
    period: float            # T (s), in the lab frame
    depth: float             # mean depth h (m)
    k: float                 # wavenumber (rad/m)
    c: float                 # phase speed in the lab frame (m/s)
    mean_speed: float        # Ū: the fluid's depth-uniform speed in the wave's frame; c − Ū is the lab's Eulerian mean current
    bernoulli: float         # R (m²/s²)
    b: np.ndarray            # B_1 … B_N (m²/s)
    eta: np.ndarray          # η_m − h at X_m = mπ/(kN), m = 0 … N (m; crest first)

    @property
    def n(self) -> int:
        return len(self.b)

    def eta_cosine_coefficients(self) -> np.ndarray:
        """E_0 … E_N of η(X) − h = Σ E_j cos(jkX), by the trapezoidal cosine transform of the η_m."""
        n = self.n
        m = np.arange(n + 1)
        w = np.where((m == 0) | (m == n), 0.5, 1.0)
        e = np.array([2.0 / n * np.sum(w * self.eta * np.cos(j * m * np.pi / n)) for j in range(n + 1)])
        e[0] *= 0.5
        e[n] *= 0.5
        return e

    @property
    def first_harmonic_amplitude(self) -> float:
        """a₁ of η (m): what a harmonic fit of a gauge record reads."""
        return float(self.eta_cosine_coefficients()[1])

    def surface(self, x: np.ndarray) -> np.ndarray:
        """η(X) − h between the collocation points (m), from its cosine series."""
        e = self.eta_cosine_coefficients()
        return np.cos(np.outer(x, self.k * np.arange(len(e)))) @ e

    def velocity(self, x: np.ndarray, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(u, w) in the wave's frame at (X, Z), Z from the bed (m/s)."""
        _, u, w = _flow(self.k, self.mean_speed, self.b, self.depth, x, z)
        return u, w

    def energy_flux(self, phases: int = 256, points: int = 48) -> float:
        """Mean energy flux through a fixed section (W/m), per unit width: the phase average over one wavelength
        of ∫₀^η (p + ½ρ(u² + w²) + ρg(Z − h)) u dZ in the lab frame, the pressure from Bernoulli in the wave's."""
        x = np.arange(phases) * (2 * np.pi / self.k) / phases
        top = self.depth + self.surface(x)
        nodes, weights = np.polynomial.legendre.leggauss(points)
        flux = np.empty(phases)
        for i, (xi, zi_top) in enumerate(zip(x, top)):
            z = 0.5 * zi_top * (nodes + 1)
            u, w = self.velocity(np.full_like(z, xi), z)
            p = RHO * (self.bernoulli - G * z - 0.5 * (u * u + w * w))
            u_lab = u + self.c
            density = (p + 0.5 * RHO * (u_lab * u_lab + w * w) + RHO * G * (z - self.depth)) * u_lab
            flux[i] = 0.5 * zi_top * np.sum(weights * density)
        return float(np.mean(flux))

    def linear_flux_of_first_harmonic(self) -> float:
        """½ρg a₁² c_g (W/m), c_g of linear theory at this period and depth: what a first-order paddle puts in."""
        return 0.5 * RHO * G * self.first_harmonic_amplitude**2 * float(group_velocity(self.period, self.depth))

    def flux_ratio(self) -> float:
        """F / (½ρg a₁² c_g): 1 for a small wave, 1.137 at H = 2 m, T = 4 s, h = 10 m (ka = 0.25)."""
        return self.energy_flux() / self.linear_flux_of_first_harmonic()


def _sinh_ratio(jk: np.ndarray, z: np.ndarray, h: float) -> np.ndarray:
    """sinh(jkZ)/cosh(jkh) without overflow (jkh reaches 100 at N = 24 in deep water)."""
    return (np.exp(jk * (z - h)) - np.exp(-jk * (z + h))) / (1 + np.exp(-2 * jk * h))


def _cosh_ratio(jk: np.ndarray, z: np.ndarray, h: float) -> np.ndarray:
    return (np.exp(jk * (z - h)) + np.exp(-jk * (z + h))) / (1 + np.exp(-2 * jk * h))


def _flow(k: float, mean_speed: float, b: np.ndarray, depth: float, x: np.ndarray,
          z: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(ψ, u = ∂ψ/∂Z, w = −∂ψ/∂X) in the wave's frame at points (X, Z) of one shape, Z from the bed."""
    jk = k * np.arange(1, len(b) + 1).reshape((-1,) + (1,) * np.ndim(z))
    sh, ch = _sinh_ratio(jk, z, depth), _cosh_ratio(jk, z, depth)
    cos, sin = np.cos(jk * x), np.sin(jk * x)
    bj = b.reshape(jk.shape)
    psi = -mean_speed * z + (bj * sh * cos).sum(0)
    u = -mean_speed + (jk * bj * ch * cos).sum(0)
    w = (jk * bj * sh * sin).sum(0)
    return psi, u, w


def _residuals(v: np.ndarray, height: float, omega: float, depth: float, n: int) -> np.ndarray:
    k, mean_speed, bern = v[0], v[1], v[2]
    b, eta = v[3:3 + n], v[3 + n:]
    z = depth + eta
    psi, u, w = _flow(k, mean_speed, b, depth, np.arange(n + 1) * np.pi / (k * n), z)
    c = omega / k
    weights = np.where((np.arange(n + 1) == 0) | (np.arange(n + 1) == n), 0.5, 1.0)
    return np.concatenate([
        psi + c * depth,                      # ψ = −Q on the surface, Q = c h: no mean mass transport in the lab
        0.5 * (u * u + w * w) + G * z - bern,
        [np.sum(weights * eta) / n, eta[0] - eta[-1] - height],
    ])


def _linear_guess(height: float, omega: float, depth: float, n: int) -> np.ndarray:
    k = float(wavenumber(omega, depth))
    c, a = omega / k, 0.5 * height
    b = np.zeros(n)
    b[0] = a * c / np.tanh(k * depth)
    eta = a * np.cos(np.arange(n + 1) * np.pi / n)
    return np.concatenate([[k, c, 0.5 * c * c + G * depth], b, eta])


def _newton(v: np.ndarray, height: float, omega: float, depth: float, n: int) -> np.ndarray | None:
    """Newton's method with a central-difference Jacobian (2N + 4 unknowns: cheap), or None if it does not
    converge to a residual of 1e-10 of gh."""
    def f(x: np.ndarray) -> np.ndarray:  # a diverging iterate overflows exp: reported as no solution
        with np.errstate(over="ignore", invalid="ignore"):
            return _residuals(x, height, omega, depth, n)

    tol = 1e-10 * G * depth
    r = f(v)
    for _ in range(30):
        if not np.all(np.isfinite(r)):
            return None
        if np.max(np.abs(r)) < tol:
            return v
        jac = np.empty((len(v), len(v)))
        for i in range(len(v)):
            d = np.zeros(len(v))
            d[i] = 1e-7 * max(1.0, abs(v[i]))
            jac[:, i] = (f(v + d) - f(v - d)) / (2 * d[i])
        v = v - np.linalg.solve(jac, r)
        r = f(v)
    return None


def solve(height: float, period: float, depth: float, n: int = 20, steps: int = 4) -> StreamFunctionWave:
    """The wave of height H (m) and lab period T (s) in mean depth h (m), with N Fourier modes, reached in
    `steps` heights from the linear wave (each solution, extrapolated, starts the next). Raises ValueError for
    a wave at or beyond breaking, where the solution does not converge."""
    for name, value in (("height", height), ("period", period), ("depth", depth)):
        if not np.isfinite(value) or value <= 0:
            raise ValueError(f"stream function wave: {name} must be finite and > 0, got {value!r}")
    omega = 2 * np.pi / period
    v = _linear_guess(height / steps, omega, depth, n)
    previous = None
    for s in range(1, steps + 1):
        h_s = height * s / steps
        sol = _newton(v if previous is None else 2 * v - previous, h_s, omega, depth, n)
        if sol is None:
            raise ValueError(f"stream function wave: no solution at H = {h_s:g} m, T = {period:g} s, h = {depth:g} m "
                             f"(Newton's method did not converge): is the wave at or beyond breaking?")
        previous, v = v, sol
    k, mean_speed, bern = v[0], v[1], v[2]
    return StreamFunctionWave(height=height, period=period, depth=depth, k=float(k), c=float(omega / k),
                              mean_speed=float(mean_speed), bernoulli=float(bern), b=v[3:3 + n].copy(),
                              eta=v[3 + n:].copy())


def with_first_harmonic(amplitude: float, period: float, depth: float, n: int = 20) -> StreamFunctionWave:
    """The wave whose η has first harmonic a₁ = `amplitude` (m): what a gauge's harmonic fit reads of a measured
    wave, which fixes it where its height is not read directly. Secant iteration on H from H = 2a₁."""
    heights = [2 * amplitude, 2 * amplitude * 1.01]
    waves = [solve(h, period, depth, n) for h in heights]
    for _ in range(20):
        (h0, h1), (w0, w1) = heights, waves
        e0, e1 = w0.first_harmonic_amplitude - amplitude, w1.first_harmonic_amplitude - amplitude
        if abs(e1) <= 1e-9 * amplitude:
            return w1
        heights = [h1, h1 - e1 * (h1 - h0) / (e1 - e0)]
        waves = [w1, solve(heights[1], period, depth, n)]
    raise ValueError(f"stream function wave: no wave of first harmonic {amplitude:g} m at T = {period:g} s, "
                     f"h = {depth:g} m")
