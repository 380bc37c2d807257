"""Linear, inviscid response of the onshore chamber by matched eigenfunction expansions.

The chamber of DESIGN.md §6 in two dimensions: open sea x < −w over a flat bed of depth h, a front wall
−w < x < 0 from its lip at z = −d up through the free surface, the chamber 0 < x < b open to the air, the
back wall at x = b. Potential flow, small amplitude, time factor e^{−iωt}, η = (iω/g) φ(x, 0). In each
region φ is a sum of its vertical eigenfunctions (the propagating and evanescent modes of depth h in the sea
and in the chamber, cos(mπ(z + h)/(h − d)) in the gap under the wall); potential and normal velocity are
matched at the wall's two faces by Galerkin projection (the classical method of matched eigenfunction
expansions, e.g. Evans & Porter 1995, Applied Ocean Research 17, for a thin-walled chamber).

Two problems share the matching: diffraction (an incident wave, the chamber open to the air) gives K and the
phase lags; radiation (a uniform pressure on the chamber's surface, the sea at rest) gives the column's
response to pressure, whose step response is the free decay of a released column.

What it gives is the inviscid reference the two numerical models should sit under: no energy is lost
(the chamber reflects everything, |R| = 1; under a pressure it radiates what the pressure puts in: checks
of the solution), so the water column is damped only by the wave it radiates; the SPH and RANS chambers
lose energy at the lip besides, and their K falls below this one by what they lose. Conventions as in
owc_metrics: η = a·cos(ωt − θ), φ_deg = θ_inside − θ_incident with the incident wave taken at the wall's
seaward face, positive when the chamber lags.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cache

import numpy as np

from .dispersion import G, evanescent_wavenumbers, wavenumber
from .harmonic_fit import wrap_phase_deg

__all__ = ["LinearChamber", "chamber_pressure_response", "linear_chamber_response", "linear_free_decay"]

_QUADRATURE_POINTS = 400  # Gauss-Legendre over the gap for the mode overlaps (smooth integrands)


@cache
def _gauss_legendre() -> tuple[np.ndarray, np.ndarray]:
    # the same nodes for every solve: computing them is two thirds of a solve's time
    return np.polynomial.legendre.leggauss(_QUADRATURE_POINTS)


@dataclass(frozen=True)
class LinearChamber:
    period: float
    K: float                      # |η at the chamber gauge| / incident amplitude
    phi_deg: float                # the chamber gauge's lag behind the incident wave at the seaward face
    phi_out_in_deg: float         # its lag behind the outside gauge
    eta_out_over_incident: float  # |η at the outside gauge| / incident amplitude
    reflection: float             # |R| of the propagating mode: 1 for this lossless chamber (a check)


def _depth_modes(k: np.ndarray, depth: float, z: np.ndarray) -> np.ndarray:
    """Orthonormal vertical modes over −h < z < 0 (rows: modes, columns: z). k[0] real (propagating),
    k[1:] = i·κ_n (evanescent: cos(κ(z + h)))."""
    s = z + depth
    kr, ki = k[0].real, k.imag[1:]
    kh = kr * depth
    # cosh(k s)/cosh(kh) and the norm scaled alike, so that short waves (large kh) do not overflow
    shape = (np.exp(kr * (s - depth)) + np.exp(-kr * (s + depth))) / (1 + math.exp(-2 * kh))
    sech2 = 4 * math.exp(-2 * kh) / (1 + math.exp(-2 * kh)) ** 2
    rows = [shape / math.sqrt(0.5 * depth * (sech2 + math.tanh(kh) / kh))]
    norms = np.sqrt(0.5 * depth * (1 + np.sin(2 * ki * depth) / (2 * ki * depth)))
    rows += list(np.cos(np.outer(ki, s)) / norms[:, None])
    return np.array(rows)


@dataclass(frozen=True)
class _Geometry:
    depth: float
    draft: float
    wall_thickness: float
    chamber_length: float

    def __post_init__(self) -> None:
        for name in ("depth", "wall_thickness", "chamber_length"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"{name} = {v!r} is not valid: a finite length > 0")
        if not 0 < self.draft < self.depth:
            raise ValueError(f"draft = {self.draft!r} is not valid: the lip must be under water and above the bed, "
                             f"0 < draft < {self.depth}")


@dataclass(frozen=True)
class _Solution:
    omega: float
    k: np.ndarray          # k_0, then i·κ_n
    surface: np.ndarray    # Z_n(0)
    R: np.ndarray          # sea: R_n e^{−i k_n (x + w)}
    C: np.ndarray          # chamber: C_0 cos(k_0 (x − b)), C_n cosh(κ_n (x − b)) / cosh(κ_n b)
    geometry: _Geometry

    def chamber_eta(self, x: float) -> complex:
        """η at x from the wall's inner face (the homogeneous part: a uniform chamber pressure adds none)."""
        k, b = self.k, self.geometry.chamber_length
        kappa = k.imag[1:]
        ratio = np.concatenate([[np.cos(k[0].real * (x - b))],  # the evanescent ones written so as not to overflow
                                (np.exp(-kappa * x) + np.exp(kappa * (x - 2 * b))) / (1 + np.exp(-2 * kappa * b))])
        return complex(1j * self.omega / G * np.sum(self.C * ratio * self.surface))

    def chamber_volume(self) -> complex:
        """∫ η dx over the chamber (m² per unit width, complex amplitude)."""
        k, b = self.k, self.geometry.chamber_length
        kappa = k.imag[1:]
        integral = np.concatenate([[math.sin(k[0].real * b) / k[0].real], np.tanh(kappa * b) / kappa])
        return complex(1j * self.omega / G * np.sum(self.C * integral * self.surface))

    def sea_eta(self, x: float, incident: bool) -> complex:
        """η at x seaward of the wall's seaward face (x < −w)."""
        k, w = self.k, self.geometry.wall_thickness
        scattered = np.sum(self.R * np.exp(-1j * k * (x + w)) * self.surface)
        return complex(1j * self.omega / G * (scattered + (self.surface[0] * np.exp(1j * k[0] * (x + w)) if incident else 0)))


def _solve(omega: float, geo: _Geometry, modes: int, incident: bool, pressure_head: float = 0.0) -> _Solution:
    """The potential for an incident wave of unit potential amplitude (`incident`) and/or a uniform pressure
    p0 = ρ·pressure_head on the chamber's free surface, both at frequency ω."""
    h, d, w, b, n = geo.depth, geo.draft, geo.wall_thickness, geo.chamber_length, modes
    k = np.concatenate([[wavenumber(omega, h, G)], 1j * evanescent_wavenumbers(omega, h, n - 1, G)]).astype(complex)
    gap = h - d
    lam = np.arange(n) * math.pi / gap
    # overlaps M[n, m] = ∫ Z_n Y_m over the gap −h < z < −d
    xg, wg = _gauss_legendre()
    z = -h + 0.5 * gap * (xg + 1)
    Z = _depth_modes(k, h, z)
    y_norm = np.where(np.arange(n) == 0, math.sqrt(1 / gap), math.sqrt(2 / gap))
    Y = np.cos(np.outer(lam, z + h)) * y_norm[:, None]
    M = (Z * (0.5 * gap * wg)) @ Y.T
    # gap modes: A_m e^{λ x} + B_m e^{−λ (x + w)} (each 1 at its own face); m = 0: A_0 + B_0 x
    e = np.exp(-lam * w)
    pot_0 = np.column_stack([np.diag(np.ones(n)), np.diag(np.where(lam > 0, e, 0.0))])          # φ_m(0)
    pot_w = np.column_stack([np.diag(np.where(lam > 0, e, 1.0)), np.diag(np.where(lam > 0, 1.0, -w))])  # φ_m(−w)
    vel_0 = np.column_stack([np.diag(lam), np.diag(np.where(lam > 0, -lam * e, 1.0))])          # ∂φ_m/∂x(0)
    vel_w = np.column_stack([np.diag(lam * e), np.diag(np.where(lam > 0, -lam, 1.0))])          # ∂φ_m/∂x(−w)
    # chamber modes at x = 0: value cos(k_0 b) and slope k_0 sin(k_0 b) (no division by cos(k_0 b), which
    # vanishes at the closed chamber's sloshing frequencies); the evanescent ones 1 and −κ tanh(κb)
    kb = k[0].real * b
    chamber_value = np.concatenate([[math.cos(kb)], np.ones(n - 1)])
    chamber_slope = np.concatenate([[k[0].real * math.sin(kb)], -k.imag[1:] * np.tanh(k.imag[1:] * b)])
    zero = np.zeros((n, n))
    # unknowns [R (n), C (n), A (n), B (n)]
    rows = [np.hstack([M.T, zero, -pot_w]),                         # potential at x = −w, onto Y_m
            np.hstack([np.diag(-1j * k), zero, -M @ vel_w]),       # velocity at x = −w, onto Z_n
            np.hstack([zero, M.T * chamber_value, -pot_0]),        # potential at x = 0
            np.hstack([zero, np.diag(chamber_slope), -M @ vel_0])]  # velocity at x = 0
    first = (np.arange(n) == 0).astype(float)
    # A uniform pressure on the chamber's surface: the constant φ_p = −i p0/(ρω) takes the free-surface
    # condition's inhomogeneous part (it lifts no surface); it enters only the potential match at x = 0.
    phi_p = -1j * pressure_head / omega
    rhs = np.concatenate([-M[0] if incident else np.zeros(n), -1j * k[0] * first if incident else np.zeros(n),
                          -phi_p * math.sqrt(gap) * first, np.zeros(n)])
    sol = np.linalg.solve(np.vstack(rows).astype(complex), rhs.astype(complex))
    return _Solution(omega=omega, k=k, surface=_depth_modes(k, h, np.array([0.0]))[:, 0], R=sol[:n],
                     C=sol[n:2 * n], geometry=geo)


def linear_chamber_response(period: float, depth: float = 10.0, draft: float = 5.0, wall_thickness: float = 1.0,
                            chamber_length: float = 10.0, inside_gauge: float | None = None,
                            outside_gauge: float = 1.0, modes: int = 60) -> LinearChamber:
    """K and the phase lags of the linear, inviscid chamber at `period` (s). `inside_gauge`: distance of
    eta_in from the front wall's inner face (default the chamber's centre); `outside_gauge`: distance of
    eta_out seaward of the wall's seaward face. `modes` terms in each expansion (the lip's corners slow the
    convergence to about 1/modes: at T = 7 s K is 1.8702 with 60, 1.8696 with 120)."""
    if not (math.isfinite(period) and period > 0):
        raise ValueError(f"period = {period!r} is not valid: a finite time > 0")
    geo = _Geometry(depth, draft, wall_thickness, chamber_length)
    x_in = _inside(geo, inside_gauge)
    sol = _solve(2 * math.pi / period, geo, modes, incident=True)
    a_inc = 1j * sol.omega / G * sol.surface[0]  # the incident wave's complex amplitude at the seaward face
    inside, outside = sol.chamber_eta(x_in), sol.sea_eta(-wall_thickness - outside_gauge, incident=True)
    return LinearChamber(period=period, K=abs(inside / a_inc),
                         phi_deg=float(wrap_phase_deg(math.degrees(np.angle(inside / a_inc)))),
                         phi_out_in_deg=float(wrap_phase_deg(math.degrees(np.angle(inside / outside)))),
                         eta_out_over_incident=abs(outside / a_inc), reflection=float(abs(sol.R[0])))


def _inside(geo: _Geometry, inside_gauge: float | None) -> float:
    x_in = 0.5 * geo.chamber_length if inside_gauge is None else inside_gauge
    if not 0 <= x_in <= geo.chamber_length:
        raise ValueError(f"inside_gauge = {x_in!r} is not valid: 0 ... chamber_length = {geo.chamber_length}")
    return x_in


def chamber_pressure_response(omega: float, depth: float = 10.0, draft: float = 5.0, wall_thickness: float = 1.0,
                              chamber_length: float = 10.0, modes: int = 60) -> complex:
    """G(ω) = η̄ / (−p0/(ρg)): the chamber's mean level under a uniform pressure p0 e^{−iωt} on its surface, in
    units of the static head it would push the column down by (G → 1 as ω → 0). The mean, not a gauge: the
    closed chamber's sloshing modes (k b = nπ), which the gap barely lets radiate, have none of it."""
    geo = _Geometry(depth, draft, wall_thickness, chamber_length)
    sol = _solve(omega, geo, modes, incident=False, pressure_head=1.0)
    return -G * sol.chamber_volume() / chamber_length


def linear_free_decay(t: np.ndarray, omega_max: float = 12.0, samples: int = 2400, **geometry: float) -> np.ndarray:
    """The chamber's mean level η̄(t) / η0 after its column, held η0 above still water (by a suction ρgη0 on
    its surface), is released at t = 0 with the sea at rest: 1 − s(t), s the step response of G,
    s(t) = (2/π) ∫ Re G(ω) sin(ωt)/ω dω over 0 < ω < omega_max (G is causal; beyond omega_max the
    column no longer follows the pressure). Linear and inviscid: the column loses only what it radiates."""
    t = np.asarray(t, dtype=float)
    # ω on a grid fine near the column's resonance (ω ≈ 0.8 rad/s for the canonical chamber) and sparse above
    u = np.linspace(0.0, 1.0, samples + 1)[1:]
    omega = omega_max * u**2
    re_g = np.array([chamber_pressure_response(om, **geometry).real for om in omega])
    integrand = re_g[:, None] * np.sin(np.outer(omega, t)) / omega[:, None]
    # the integrand tends to t as ω → 0: the first panel from ω = 0 by the trapezoid with that limit
    step = np.trapezoid(integrand, omega, axis=0) + 0.5 * omega[0] * (integrand[0] + t)
    return 1.0 - 2.0 / math.pi * step
