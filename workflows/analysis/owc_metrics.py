"""Amplification factor K and phase lag φ of an oscillating water column, from harmonic fits.

K = H_inside / H_incident, with H = 2·a_1 the first-harmonic height of each signal's harmonic fit.
Against an incident height from reflection separation instead, use
`fit.height / reflection.H_incident`.

Sign convention for φ: with η = Σ a_n·cos(nωt − θ_n) (see harmonic_fit), the lag of b behind a is
φ = θ_1(b) − θ_1(a), wrapped to (−180°, 180°]; φ > 0 when b reaches its crest after a
(b lags), φ < 0 when b leads. The chamber's lag behind the incident wave is therefore
`phase_lag_deg(incident, inside, ...)`.
"""
from __future__ import annotations

import math

from numpy.typing import ArrayLike

from ._checks import Window, time_series
from .harmonic_fit import HarmonicFit, fit_harmonics, wrap_phase_deg


def _same_period(a: HarmonicFit, b: HarmonicFit, name_a: str, name_b: str) -> None:
    # Phases of fits at different frequencies do not compare; neither do their harmonics.
    if not math.isclose(a.period, b.period, rel_tol=1e-9):
        raise ValueError(
            f"{name_b}: fitted at period {b.period:.6g} s, {name_a} at {a.period:.6g} s; fit both at one period"
        )


def amplification_from_fits(inside: HarmonicFit, incident: HarmonicFit) -> float:
    """K = H_inside / H_incident from two harmonic fits at the same period."""
    _same_period(incident, inside, "incident", "inside")
    if incident.amplitudes[0] <= 0.0:
        raise ValueError("incident: first-harmonic amplitude is zero; K needs an incident wave")
    return inside.height / incident.height


def phase_lag_from_fits(a: HarmonicFit, b: HarmonicFit) -> float:
    """Lag (degrees, (−180, 180]) of b's first harmonic behind a's; positive when b lags.

    The fits may come from different windows as long as their times share one clock.
    """
    _same_period(a, b, "a", "b")
    return float(wrap_phase_deg(math.degrees(b.phases[0] - a.phases[0])))


def amplification_factor(
    inside: ArrayLike, incident: ArrayLike, t: ArrayLike, period: float, window: Window | None = None
) -> float:
    """K = H_inside / H_incident of two signals sampled at times t, over whole periods of window."""
    times, (inside_a, incident_a) = time_series(t, inside=inside, incident=incident)  # names the bad one
    return amplification_from_fits(
        fit_harmonics(times, inside_a, period, window), fit_harmonics(times, incident_a, period, window)
    )


def phase_lag_deg(a: ArrayLike, b: ArrayLike, t: ArrayLike, period: float, window: Window | None = None) -> float:
    """Lag (degrees, (−180, 180]) of signal b behind signal a, both sampled at t; positive when b lags."""
    times, (a_a, b_a) = time_series(t, a=a, b=b)  # names the bad one
    return phase_lag_from_fits(fit_harmonics(times, a_a, period, window), fit_harmonics(times, b_a, period, window))
