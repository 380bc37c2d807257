"""Shared parts of incident/reflected wave separation: whole-period band spectra and the result.

Complex amplitude convention (the same as harmonic_fit's): a component a·cos(ωt − θ) has the
complex amplitude A = a·e^{−iθ}, i.e. η = Re[A·e^{iωt}], with t = 0 of the gauges' clock.
Incident waves travel towards +x (towards the reflector) and reflected ones towards −x:

    η(x, t) = Re[(A_I·e^{−ik(x − x_ref)} + A_R·e^{+ik(x − x_ref)})·e^{iωt}].
"""
from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np
from scipy.fft import rfft
from scipy.interpolate import CubicSpline

from ._checks import Window, median_step, whole_periods
from .harmonic_fit import wrap_phase_deg

# Goda & Suzuki (1976) advise 0.05 ≤ Δx/L ≤ 0.45, i.e. k·Δx at least 0.1π from any n·π; the same
# margin bounds the noise amplification (condition number ≤ cot(0.05π) ≈ 6.3) for any gauge count.
SINGULAR_MARGIN_RAD = 0.1 * math.pi
MAX_CONDITION = 1.0 / math.tan(0.5 * SINGULAR_MARGIN_RAD)


@dataclass(frozen=True)
class BandSpectra:
    """Complex amplitudes of each gauge in the frequency bins of the band around 1/period."""

    frequencies: np.ndarray  # Hz
    coefficients: np.ndarray  # shape (gauges, bins), referred to t = 0
    wave_bin: int  # index of the bin at 1/period
    window: Window
    n_periods: int


def band_spectra(
    t: np.ndarray, signals: list[np.ndarray], period: float, window: Window | None, band_halfwidth: float
) -> BandSpectra:
    """FFT of each signal over the whole periods of window, kept in |f·T − 1| ≤ band_halfwidth."""
    if not 0.0 < band_halfwidth < 1.0:
        raise ValueError(
            f"band_halfwidth: must be in (0, 1) (a fraction of the wave frequency), got {band_halfwidth!r}"
        )
    start, end, n_periods = whole_periods(t, period, window)
    per_period = math.ceil(period / median_step(t) - 1e-9)
    if per_period < 4:
        raise ValueError(
            f"t: sampling interval {median_step(t):.4g} s too coarse; need ≤ {period / 4:.4g} s (4 per period)"
        )
    # A grid of exactly per_period samples in each period puts every harmonic of 1/period on a bin
    # (no leakage) and handles jittered sample times; cubic splines keep the interpolation error tiny.
    grid = start + np.arange(n_periods * per_period) * (period / per_period)
    samples = CubicSpline(t, np.vstack(signals), axis=1)(grid)
    # Drift: a line through the per-period means, which whole periods make blind to the waves
    # (a least-squares line over the samples would take part of the wave with it).
    means = samples.reshape(len(signals), n_periods, per_period).mean(axis=2)
    centres = start + (np.arange(n_periods) + 0.5) * period
    degree = 1 if n_periods > 1 else 0
    for row, row_means in zip(samples, means):
        row -= np.polyval(np.polyfit(centres, row_means, degree), grid)
    spectrum = 2.0 * rfft(samples, axis=1) / grid.size
    lowest = math.ceil(n_periods * (1.0 - band_halfwidth) - 1e-9)
    bins = np.arange(lowest, math.floor(n_periods * (1.0 + band_halfwidth) + 1e-9) + 1)
    frequencies = bins / (n_periods * period)
    # The FFT refers phases to the window start; refer them to t = 0 like the harmonic fit does.
    coefficients = spectrum[:, bins] * np.exp(-2j * np.pi * frequencies * start)
    return BandSpectra(frequencies, coefficients, int(np.flatnonzero(bins == n_periods)[0]), (start, end), n_periods)


def usable_bins(singular: np.ndarray, spectra: BandSpectra, argument: str, advice: str) -> np.ndarray:
    """Mask of the bins to keep; ValueError if the wave frequency itself is singular, a warning for others."""
    if singular[spectra.wave_bin]:
        frequency = spectra.frequencies[spectra.wave_bin]
        raise ValueError(f"{argument}: singular at the wave frequency {frequency:.6g} Hz; {advice}")
    if singular.any():
        warnings.warn(
            f"{argument}: singular at {np.round(spectra.frequencies[singular], 6).tolist()} Hz "
            f"(k·Δx ≈ n·π); those bins are left out of the band",
            RuntimeWarning,
            stacklevel=3,
        )
    return ~singular


@dataclass(frozen=True)
class ReflectionResult:
    """Incident and reflected waves in the band around 1/period; heights from band energy."""

    method: str
    period: float
    window: Window  # the whole-period window used
    n_periods: int
    x_ref: float  # position the complex amplitudes refer to
    wavenumber: float  # k at 1/period, rad/m
    frequencies: np.ndarray  # Hz, bins used
    incident: np.ndarray  # A_I per bin at x_ref
    reflected: np.ndarray  # A_R per bin at x_ref
    excluded_frequencies: np.ndarray  # Hz, band bins dropped as singular
    H_incident: float  # 2·sqrt(Σ|A_I|²): the height of a regular wave of the same energy
    H_reflected: float
    Kr: float  # H_reflected / H_incident

    def _at_wave_frequency(self, amplitudes: np.ndarray) -> complex:
        return complex(amplitudes[np.argmin(np.abs(self.frequencies * self.period - 1.0))])

    @property
    def incident_amplitude(self) -> complex:
        """Complex incident amplitude A_I at the wave frequency, at x_ref."""
        return self._at_wave_frequency(self.incident)

    @property
    def reflected_amplitude(self) -> complex:
        """Complex reflected amplitude A_R at the wave frequency, at x_ref."""
        return self._at_wave_frequency(self.reflected)

    @property
    def phase_incident_deg(self) -> float:
        """θ of the incident wave at x_ref, in the harmonic-fit convention (grows with lag)."""
        return float(wrap_phase_deg(-np.degrees(np.angle(self._at_wave_frequency(self.incident)))))

    @property
    def phase_reflected_deg(self) -> float:
        """θ of the reflected wave at x_ref, in the harmonic-fit convention."""
        return float(wrap_phase_deg(-np.degrees(np.angle(self._at_wave_frequency(self.reflected)))))

    def incident_phase_deg_at(self, x: float) -> float:
        """θ of the incident wave at position x (it lags by k·(x − x_ref) as it travels on)."""
        return float(wrap_phase_deg(self.phase_incident_deg + np.degrees(self.wavenumber * (x - self.x_ref))))


def reflection_result(
    method: str,
    spectra: BandSpectra,
    keep: np.ndarray,
    incident: np.ndarray,
    reflected: np.ndarray,
    period: float,
    wavenumber: float,
    x_ref: float,
) -> ReflectionResult:
    """Assemble the result from the per-bin amplitudes of the kept bins."""
    incident_energy, reflected_energy = np.sum(np.abs(incident) ** 2), np.sum(np.abs(reflected) ** 2)
    if incident_energy == 0.0:
        raise ValueError("eta: no incident wave energy in the band around 1/period; check period and the gauge signals")
    return ReflectionResult(
        method=method,
        period=period,
        window=spectra.window,
        n_periods=spectra.n_periods,
        x_ref=x_ref,
        wavenumber=wavenumber,
        frequencies=spectra.frequencies[keep],
        incident=incident,
        reflected=reflected,
        excluded_frequencies=spectra.frequencies[~keep],
        H_incident=float(2.0 * np.sqrt(incident_energy)),
        H_reflected=float(2.0 * np.sqrt(reflected_energy)),
        Kr=float(np.sqrt(reflected_energy / incident_energy)),
    )
