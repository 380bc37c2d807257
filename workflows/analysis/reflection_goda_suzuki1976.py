"""Two-gauge incident/reflected separation of Goda & Suzuki (1976), in the frequency domain.

Gauge 1 at x_1, gauge 2 at x_1 + Δx further along the incident direction (towards the reflector).
Per frequency bin, with the complex amplitudes B_1, B_2 of the gauges (convention in _reflection):

    B_1 = A_I + A_R,   B_2 = A_I·e^{−ikΔx} + A_R·e^{ikΔx}
    A_I = (B_1·e^{ikΔx} − B_2) / (2i·sin kΔx),   A_R = (B_2 − B_1·e^{−ikΔx}) / (2i·sin kΔx).

The division by sin kΔx is singular at kΔx = nπ (Δx a multiple of L/2). Following Goda & Suzuki's
0.05 ≤ Δx/L ≤ 0.45, bins with kΔx closer than 0.1π to n·π are left out (with a warning), and a
spacing that is singular at the wave frequency itself is an error.
"""
from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from ._checks import Window, positive, time_series
from ._reflection import SINGULAR_MARGIN_RAD, ReflectionResult, band_spectra, reflection_result, usable_bins
from .dispersion import G, wavelength, wavenumber


def separate_goda_suzuki(
    t: ArrayLike,
    eta1: ArrayLike,
    eta2: ArrayLike,
    dx: float,
    depth: float,
    period: float,
    window: Window | None = None,
    band_halfwidth: float = 0.1,
    x1: float = 0.0,
    g: float = G,
) -> ReflectionResult:
    """Incident and reflected waves from two gauges dx apart (eta2 nearer the reflector).

    The FFT spans the whole periods of window; the band keeps bins with |f·T − 1| ≤ band_halfwidth.
    Complex amplitudes refer to gauge 1 at x1.
    """
    dx, depth, period = positive(dx, "dx"), positive(depth, "depth"), positive(period, "period")
    times, signals = time_series(t, eta1=eta1, eta2=eta2)
    spectra = band_spectra(times, signals, period, window, band_halfwidth)
    k = np.asarray(wavenumber(2.0 * np.pi * spectra.frequencies, depth, g))
    k_dx = k * dx
    distance_to_singular = np.abs(k_dx - math.pi * np.round(k_dx / math.pi))
    length = float(wavelength(period, depth, g))
    keep = usable_bins(
        distance_to_singular < SINGULAR_MARGIN_RAD,
        spectra,
        "dx",
        f"Δx = {dx:.6g} m is {dx / length:.4g} wavelengths (L = {length:.6g} m); keep Δx/L at least 0.05 "
        f"from a multiple of 0.5, e.g. between {0.05 * length:.4g} and {0.45 * length:.4g} m",
    )
    b1, b2 = spectra.coefficients[:, keep]
    phase = np.exp(1j * k_dx[keep])
    denominator = 2j * np.sin(k_dx[keep])
    incident = (b1 * phase - b2) / denominator
    reflected = (b2 - b1 / phase) / denominator
    return reflection_result(
        "Goda & Suzuki (1976)", spectra, keep, incident, reflected, period, float(k[spectra.wave_bin]), float(x1)
    )
