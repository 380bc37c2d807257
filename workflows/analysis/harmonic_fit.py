"""Least-squares harmonic fit at a known wave frequency.

Model, over a window of whole periods [t_s, t_e] with centre t_c = (t_s + t_e)/2:

    η(t) = mean + trend·(t − t_c) + Σ_{n=1..N} a_n·cos(n·ω·t − θ_n),   ω = 2π/T.

Phase convention: θ_n is referred to t = 0 of the signal's own clock (not to the window start),
so fits of different gauges of one run, or of windows that start at different times, compare
directly. θ grows with lag: a signal that reaches its crest Δt later has θ_1 larger by ω·Δt.
Phases are wrapped to (−π, π] (radians) or (−180°, 180°] (degrees).

Least squares needs no uniform sampling, so jittered or non-uniform sample times are fine; the
mean and linear trend absorb set-up and slow drift, and harmonics 2..N absorb the non-linear
wave shape, so a_1 is not biased by either.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ._checks import Window, median_step, positive, time_series, whole_periods


def wrap_phase_deg(phase_deg: ArrayLike) -> float | np.ndarray:
    """Phase wrapped to (−180°, 180°]."""
    wrapped = 180.0 - np.mod(180.0 - np.asarray(phase_deg, dtype=float), 360.0)
    return float(wrapped) if wrapped.ndim == 0 else wrapped


@dataclass(frozen=True)
class HarmonicFit:
    """Result of `fit_harmonics`; harmonic n is at index n − 1."""

    period: float
    mean: float  # level at the window centre
    trend: float  # slope, signal units per second
    amplitudes: np.ndarray  # a_n ≥ 0
    phases: np.ndarray  # θ_n in rad, (−π, π], referred to t = 0
    window: Window  # the whole-period window actually used (start kept, end trimmed)
    n_periods: int
    n_samples: int
    residual_rms: float  # what the model leaves: noise and higher harmonics

    @property
    def height(self) -> float:
        """First-harmonic wave height H = 2·a_1."""
        return 2.0 * float(self.amplitudes[0])

    @property
    def complex_amplitudes(self) -> np.ndarray:
        """A_n = a_n·e^{−iθ_n}, so harmonic n is Re[A_n·e^{inωt}]: the convention of the reflection methods."""
        return self.amplitudes * np.exp(-1j * self.phases)

    @property
    def phases_deg(self) -> np.ndarray:
        return np.asarray(wrap_phase_deg(np.degrees(self.phases)))

    def evaluate(self, t: ArrayLike) -> np.ndarray:
        """The fitted model at times t."""
        times = np.asarray(t, dtype=float)
        centre = 0.5 * (self.window[0] + self.window[1])
        cos_sin = np.column_stack([self.amplitudes * np.cos(self.phases), self.amplitudes * np.sin(self.phases)])
        coefficients = np.concatenate([[self.mean, self.trend], cos_sin.ravel()])
        return _design_matrix(times, self.period, len(self.amplitudes), centre) @ coefficients


def _design_matrix(t: np.ndarray, period: float, n_harmonics: int, centre: float) -> np.ndarray:
    """Columns 1, t − t_c, then cos(nωt), sin(nωt) for n = 1..N.

    a·cos(x − θ) = a·cosθ·cos x + a·sinθ·sin x keeps the problem linear in the coefficients.
    """
    angle = np.outer(t, 2.0 * np.pi / period * np.arange(1, n_harmonics + 1))
    harmonics = np.stack([np.cos(angle), np.sin(angle)], axis=-1).reshape(t.size, 2 * n_harmonics)
    return np.column_stack([np.ones_like(t), t - centre, harmonics])


def fit_harmonics(
    t: ArrayLike,
    eta: ArrayLike,
    period: float,
    window: Window | None = None,
    n_harmonics: int = 3,
) -> HarmonicFit:
    """Fit mean, linear trend and the first `n_harmonics` harmonics of 1/period to eta(t).

    The fit uses the samples in [start, start + n·period) where start is the window start (or
    the first sample) and n the largest whole number of periods that fits in the window and data.
    """
    period = positive(period, "period")
    if int(n_harmonics) != n_harmonics or n_harmonics < 1:
        raise ValueError(f"n_harmonics: must be an integer ≥ 1, got {n_harmonics!r}")
    n_harmonics = int(n_harmonics)
    times, (values,) = time_series(t, eta=eta)
    start, end, n_periods = whole_periods(times, period, window)
    inside = (times >= start) & (times < end)
    times, values = times[inside], values[inside]
    # Aliasing would fold harmonic N onto a lower one and make the fit meaningless.
    max_step = period / (2 * n_harmonics)
    if times.size < 2 or median_step(times) >= max_step:
        raise ValueError(
            f"t: sampling too coarse for {n_harmonics} harmonics of period {period:.6g} s; "
            f"need a sampling interval < {max_step:.4g} s inside the window"
        )
    centre = 0.5 * (start + end)
    matrix = _design_matrix(times, period, n_harmonics, centre)
    coefficients, _, rank, _ = np.linalg.lstsq(matrix, values, rcond=None)
    if rank < matrix.shape[1]:
        raise ValueError(
            f"t: the {times.size} samples in window [{start:.6g}, {end:.6g}] s do not determine "
            f"{matrix.shape[1]} coefficients; give more samples per period or fewer harmonics"
        )
    cos_part, sin_part = coefficients[2::2], coefficients[3::2]
    phases = np.arctan2(sin_part, cos_part)  # in [−π, π]; move −π to π to keep (−π, π]
    residual = values - matrix @ coefficients
    return HarmonicFit(
        period=period,
        mean=float(coefficients[0]),
        trend=float(coefficients[1]),
        amplitudes=np.hypot(cos_part, sin_part),
        phases=np.where(phases <= -np.pi, phases + 2.0 * np.pi, phases),
        window=(start, end),
        n_periods=n_periods,
        n_samples=int(times.size),
        residual_rms=float(np.sqrt(np.mean(residual**2))),
    )
