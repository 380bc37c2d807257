"""Three-gauge incident/reflected separation of Mansard & Funke (1980), least squares per frequency.

Gauge p at x_p measures, per frequency bin (complex amplitude convention in _reflection),

    B_p = A_I·e^{−ik(x_p − x_1)} + A_R·e^{+ik(x_p − x_1)} + ε_p,

and A_I, A_R minimise Σ_p |ε_p|². With three gauges the system is over-determined, so noise and
non-linear residue in one gauge are averaged out rather than amplified; it becomes singular only
when every spacing is near a multiple of L/2. Bins whose matrix has a condition number above
cot(0.05π) ≈ 6.3 (the two-gauge equivalent of Goda & Suzuki's 0.05 ≤ Δx/L ≤ 0.45) are left out
with a warning, and a layout singular at the wave frequency itself is an error. Mansard & Funke
recommend x_12 ≈ L/10 and L/6 < x_13 < L/3 with x_13 ≠ L/5, 3L/10.
"""
from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike

from ._checks import Window, positive, time_series
from ._reflection import MAX_CONDITION, ReflectionResult, band_spectra, reflection_result, usable_bins
from .dispersion import G, wavelength, wavenumber


def position_matrices(k: ArrayLike, offsets: ArrayLike) -> np.ndarray:
    """Shape (bins, gauges, 2): the incident and reflected columns of each bin's system.

    k holds one wavenumber per bin, offsets the gauge positions relative to the reference gauge.
    """
    kx = np.outer(k, offsets)
    return np.stack([np.exp(-1j * kx), np.exp(1j * kx)], axis=-1)


def least_squares_amplitudes(matrices: np.ndarray, coefficients: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(A_I, A_R) per bin minimising Σ_p |ε_p|², from `position_matrices` and the gauges' (gauges, bins) amplitudes.

    Public so that amplitudes from elsewhere (e.g. bound harmonics of a harmonic fit, wavenumber n·k)
    are separated by the same least squares as the spectral bins here.
    """
    # The pseudo-inverse gives every bin's least-squares solution in one product: A = pinv(M)·B.
    amplitudes = np.einsum("bjp,pb->bj", np.linalg.pinv(matrices), coefficients)
    return amplitudes[:, 0], amplitudes[:, 1]


def separate_mansard_funke(
    t: ArrayLike,
    etas: Sequence[ArrayLike],
    positions: Sequence[float],
    depth: float,
    period: float,
    window: Window | None = None,
    band_halfwidth: float = 0.1,
    g: float = G,
) -> ReflectionResult:
    """Incident and reflected waves from three (or more) gauges at positions (m, +x towards the reflector).

    The FFT spans the whole periods of window; the band keeps bins with |f·T − 1| ≤ band_halfwidth.
    Complex amplitudes refer to the first gauge's position.
    """
    depth, period = positive(depth, "depth"), positive(period, "period")
    x = np.asarray(positions, dtype=float)
    if x.ndim != 1 or x.size < 3 or not np.all(np.isfinite(x)):
        raise ValueError(f"positions: need 3 or more finite gauge positions, got {positions!r}")
    if len(etas) != x.size:
        raise ValueError(f"etas: {len(etas)} signals for {x.size} positions; give one signal per position")
    times, signals = time_series(t, **{f"etas[{i}]": eta for i, eta in enumerate(etas)})
    spectra = band_spectra(times, signals, period, window, band_halfwidth)
    k = np.asarray(wavenumber(2.0 * np.pi * spectra.frequencies, depth, g))
    matrices = position_matrices(k, x - x[0])
    length = float(wavelength(period, depth, g))
    keep = usable_bins(
        np.linalg.cond(matrices) > MAX_CONDITION,
        spectra,
        "positions",
        f"spacings {np.round((x[1:] - x[0]) / length, 4).tolist()} wavelengths (L = {length:.6g} m) are all "
        f"near multiples of 0.5; use e.g. x_12 ≈ {0.1 * length:.4g} m and x_13 ≈ {0.25 * length:.4g} m",
    )
    incident, reflected = least_squares_amplitudes(matrices[keep], spectra.coefficients[:, keep])
    return reflection_result(
        "Mansard & Funke (1980)",
        spectra,
        keep,
        incident,
        reflected,
        period,
        float(k[spectra.wave_bin]),
        float(x[0]),
    )
