"""Linear, inviscid response of the onshore chamber by matched eigenfunction expansions.

The chamber of DESIGN.md §6 in two dimensions: open sea x < −w over a flat bed of depth h, a front wall
−w < x < 0 from its lip at z = −d up through the free surface, the chamber 0 < x < b open to the air, the
back wall at x = b. Potential flow, small amplitude, time factor e^{−iωt}, η = (iω/g) φ(x, 0). In each
region φ is a sum of its vertical eigenfunctions (the propagating and evanescent modes of depth h in the sea
and in the chamber, cos(mπ(z + h)/(h − d)) in the gap under the wall); potential and normal velocity are
matched at the wall's two faces by Galerkin projection (the classical method of matched eigenfunction
expansions, e.g. Evans & Porter 1995, Applied Ocean Research 17, for a thin-walled chamber).

What it gives is the inviscid reference the two numerical models should sit under: no energy is lost
(the chamber reflects everything, |R| = 1, a check of the solution), so the water column is damped only by
the wave it radiates; the SPH and RANS chambers lose energy at the lip besides, and their K falls below this
one by what they lose. Conventions as in owc_metrics: η = a·cos(ωt − θ), φ_deg = θ_inside − θ_incident with
the incident wave taken at the wall's seaward face, positive when the chamber lags.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .dispersion import G, evanescent_wavenumbers, wavenumber
from .harmonic_fit import wrap_phase_deg

__all__ = ["LinearChamber", "linear_chamber_response"]

_QUADRATURE_POINTS = 400  # Gauss-Legendre over the gap for the mode overlaps (smooth integrands)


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
    rows = [np.cosh(kr * s) / math.sqrt(0.5 * depth * (1 + math.sinh(2 * kr * depth) / (2 * kr * depth)))]
    norms = np.sqrt(0.5 * depth * (1 + np.sin(2 * ki * depth) / (2 * ki * depth)))
    rows += list(np.cos(np.outer(ki, s)) / norms[:, None])
    return np.array(rows)


def linear_chamber_response(period: float, depth: float = 10.0, draft: float = 5.0, wall_thickness: float = 1.0,
                            chamber_length: float = 10.0, inside_gauge: float | None = None,
                            outside_gauge: float = 1.0, modes: int = 60, g: float = G) -> LinearChamber:
    """K and the phase lags of the linear, inviscid chamber at `period` (s). `inside_gauge`: distance of
    eta_in from the front wall's inner face (default the chamber's centre); `outside_gauge`: distance of
    eta_out seaward of the wall's seaward face. `modes` terms in each expansion (the lip's corners slow the convergence to about 1/modes: at T = 7 s
    K is 1.8702 with 60, 1.8696 with 120)."""
    h, d, w, b = depth, draft, wall_thickness, chamber_length
    for name, v in (("period", period), ("depth", h), ("wall_thickness", w), ("chamber_length", b)):
        if not (math.isfinite(v) and v > 0):
            raise ValueError(f"{name} = {v!r} is not valid: a finite length or time > 0")
    if not 0 < d < h:
        raise ValueError(f"draft = {d!r} is not valid: the lip must be under water and above the bed, 0 < draft < {h}")
    x_in = 0.5 * b if inside_gauge is None else inside_gauge
    if not 0 <= x_in <= b:
        raise ValueError(f"inside_gauge = {x_in!r} is not valid: 0 ... chamber_length = {b}")
    omega = 2 * math.pi / period
    n = modes
    k = np.concatenate([[wavenumber(omega, h, g)], 1j * evanescent_wavenumbers(omega, h, n - 1, g)]).astype(complex)
    gap = h - d
    lam = np.arange(n) * math.pi / gap
    # overlaps M[n, m] = ∫ Z_n Y_m over the gap −h < z < −d
    xg, wg = np.polynomial.legendre.leggauss(_QUADRATURE_POINTS)
    z = -h + 0.5 * gap * (xg + 1)
    Z = _depth_modes(k, h, z)
    Y = np.cos(np.outer(lam, z + h)) * np.where(np.arange(n) == 0, math.sqrt(1 / gap), math.sqrt(2 / gap))[:, None]
    M = (Z * (0.5 * gap * wg)) @ Y.T
    # gap modes: A_m e^{λ x} + B_m e^{−λ (x + w)} (each 1 at its own face); m = 0: A_0 + B_0 x
    e = np.exp(-lam * w)
    pot_0 = np.column_stack([np.diag(np.ones(n)), np.diag(np.where(lam > 0, e, 0.0))])          # φ_m(0)
    pot_w = np.column_stack([np.diag(np.where(lam > 0, e, 1.0)), np.diag(np.where(lam > 0, 1.0, -w))])  # φ_m(−w)
    vel_0 = np.column_stack([np.diag(lam), np.diag(np.where(lam > 0, -lam * e, 1.0))])          # ∂φ_m/∂x(0)
    vel_w = np.column_stack([np.diag(lam * e), np.diag(np.where(lam > 0, -lam, 1.0))])          # ∂φ_m/∂x(−w)
    # chamber modes C_n cos(k_n (x − b)) / cos(k_n b): ∂/∂x at x = 0 is k_n tan(k_n b)
    chamber_slope = np.concatenate([[k[0].real * math.tan(k[0].real * b)], -k.imag[1:] * np.tanh(k.imag[1:] * b)])
    zero = np.zeros((n, n))
    # unknowns [R (n), C (n), A (n), B (n)]
    rows = [np.hstack([M.T, zero, -pot_w]),                         # potential at x = −w, onto Y_m
            np.hstack([np.diag(-1j * k), zero, -M @ vel_w]),       # velocity at x = −w, onto Z_n
            np.hstack([zero, M.T, -pot_0]),                        # potential at x = 0
            np.hstack([zero, np.diag(chamber_slope), -M @ vel_0])]  # velocity at x = 0
    rhs = np.concatenate([-M[0], -1j * k[0] * (np.arange(n) == 0), np.zeros(n), np.zeros(n)])
    sol = np.linalg.solve(np.vstack(rows).astype(complex), rhs.astype(complex))
    R, C = sol[:n], sol[n:2 * n]
    surface = _depth_modes(k, h, np.array([0.0]))[:, 0]

    def chamber_eta(x: float) -> complex:
        # cos(k(x − b))/cos(kb); for the evanescent modes cosh(κ(x − b))/cosh(κb), written so as not to overflow
        kappa = k.imag[1:]
        ratio = np.concatenate([[np.cos(k[0].real * (x - b)) / np.cos(k[0].real * b)],
                                (np.exp(-kappa * x) + np.exp(kappa * (x - 2 * b))) / (1 + np.exp(-2 * kappa * b))])
        return complex(1j * omega / g * np.sum(C * ratio * surface))

    def sea_eta(x: float) -> complex:  # x < −w
        incident = np.exp(1j * k[0] * (x + w))
        return complex(1j * omega / g * (surface[0] * incident + np.sum(R * np.exp(-1j * k * (x + w)) * surface)))

    a_inc = 1j * omega / g * surface[0]  # the incident wave's complex amplitude at the seaward face
    inside, outside = chamber_eta(x_in), sea_eta(-w - outside_gauge)
    return LinearChamber(period=period, K=abs(inside / a_inc),
                         phi_deg=float(wrap_phase_deg(math.degrees(np.angle(inside / a_inc)))),
                         phi_out_in_deg=float(wrap_phase_deg(math.degrees(np.angle(inside / outside)))),
                         eta_out_over_incident=abs(outside / a_inc), reflection=float(abs(R[0])))
