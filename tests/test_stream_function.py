"""The stream-function wave (Rienecker & Fenton 1981) against what is known independently of it: linear theory
for a small wave, Stokes' third-order amplitude dispersion, the conservation laws of a steady wave, convergence
in the number of modes, and a clear refusal beyond breaking."""
from __future__ import annotations

import numpy as np
import pytest

from workflows.analysis import G, group_velocity, wavenumber
from workflows.analysis.stream_function_rienecker_fenton1981 import RHO, solve

DEPTH = 10.0


def test_a_small_wave_is_the_linear_wave():
    w = solve(0.01, 4.0, DEPTH, n=16)
    assert w.k == pytest.approx(wavenumber(2 * np.pi / 4.0, DEPTH), rel=1e-6)
    assert w.first_harmonic_amplitude == pytest.approx(0.005, rel=1e-4)
    linear = 0.5 * RHO * G * 0.005**2 * group_velocity(4.0, DEPTH)
    assert w.energy_flux() == pytest.approx(linear, rel=1e-4)


@pytest.mark.parametrize("period", [4.0, 7.0, 10.0])  # kh = 2.55, 1.05, 0.68
def test_amplitude_dispersion_is_stokes_third_order(period):
    """omega^2 = g k tanh(kh) (1 + (k a1)^2 (9 - 10 s^2 + 9 s^4)/(8 s^4)), s = tanh kh, omega in the frame of zero
    Eulerian mean current (the wave's speed over it is the solution's mean_speed): the coefficient within 0.1 %."""
    w = solve(0.1, period, DEPTH, n=16)
    kh, s = w.k * DEPTH, np.tanh(w.k * DEPTH)
    measured = ((w.mean_speed * w.k) ** 2 / (G * w.k * s) - 1) / (w.k * w.first_harmonic_amplitude) ** 2
    assert measured == pytest.approx((9 - 10 * s**2 + 9 * s**4) / (8 * s**4), rel=1e-3)


def test_no_mean_mass_transport_and_flux_follows_the_surface():
    """In the lab frame the volume flux through a section is c eta(t) at every phase (the wave is steady in its own
    frame) and its mean is zero: the closed flume's return flow; checked by integrating the velocity field."""
    w = solve(2.0, 4.0, DEPTH)
    x = np.linspace(0, 2 * np.pi / w.k, 64, endpoint=False)
    top = DEPTH + w.surface(x)
    nodes, weights = np.polynomial.legendre.leggauss(40)
    q = []
    for xi, ti in zip(x, top):
        z = 0.5 * ti * (nodes + 1)
        u, _ = w.velocity(np.full_like(z, xi), z)
        q.append(0.5 * ti * np.sum(weights * (u + w.c)))
    assert np.max(np.abs(np.array(q) - w.c * (top - DEPTH))) < 1e-9
    assert abs(np.mean(q)) < 1e-9
    assert w.c - w.mean_speed < 0  # the Eulerian mean current is the return flow


def test_the_steep_wave_of_the_coupled_flume_is_converged_in_the_modes():
    """H = 2 m, T = 4 s, h = 10 m (ka = 0.25): its energy flux is 1.137 times the linear flux of its first
    harmonic, and a1 = 0.970 of H/2; N = 16 and 24 agree to 1e-6."""
    coarse, fine = solve(2.0, 4.0, DEPTH, n=16), solve(2.0, 4.0, DEPTH, n=24)
    assert fine.flux_ratio() == pytest.approx(coarse.flux_ratio(), rel=1e-6)
    assert fine.flux_ratio() == pytest.approx(1.1375, abs=5e-4)
    assert fine.first_harmonic_amplitude == pytest.approx(0.970, abs=1e-3)
    assert fine.eta[0] - fine.eta[-1] == pytest.approx(2.0, rel=1e-12)


def test_beyond_breaking_is_refused_with_the_wave_named():
    with pytest.raises(ValueError, match=r"H = .* T = 4 s, h = 10 m.*breaking"):
        solve(4.0, 4.0, DEPTH)  # H/L = 0.16, above Miche's 0.14 tanh(kh)
    with pytest.raises(ValueError, match="height must be finite and > 0"):
        solve(-1.0, 4.0, DEPTH)
