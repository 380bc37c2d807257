"""Zero down-crossing wave heights after a zero-phase low-pass filter.

The record is resampled to uniform steps (cubic spline, so jittered gauge times are fine),
low-passed with a Butterworth filter run forwards and backwards (scipy.signal.sosfiltfilt: zero
phase, no shift of crests, doubled order), cut to the analysis window and measured about the
window's least-squares line, so set-up and slow drift do not move the crossings. A wave runs from
one down-crossing (η goes from > 0 to ≤ 0) to the next; its height is crest minus trough between
them. The cut-off is a multiple of the wave frequency (default 4 harmonics): it keeps the
non-linear wave shape and removes the noise that would add spurious crossings.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike
from scipy.interpolate import CubicSpline
from scipy.signal import butter, sosfiltfilt

from ._checks import Window, median_step, positive, time_series


@dataclass(frozen=True)
class ZeroCrossingResult:
    """Waves between successive zero down-crossings inside the window."""

    heights: np.ndarray  # H of each wave, m
    periods: np.ndarray  # zero down-crossing period of each wave, s
    crossing_times: np.ndarray  # the down-crossings, one more than waves
    H_mean: float
    H_significant: float  # H_1/3: mean of the highest third of the waves
    H_max: float
    T_mean: float
    cutoff_hz: float
    window: Window


def lowpass_zero_phase(
    t: ArrayLike, eta: ArrayLike, cutoff_hz: float, order: int = 4
) -> tuple[np.ndarray, np.ndarray]:
    """(uniform times, filtered signal): zero-phase Butterworth low-pass of a (possibly jittered) record."""
    if int(order) != order or order < 1:
        raise ValueError(f"order: must be an integer ≥ 1 (Butterworth order per pass), got {order!r}")
    times, (values,) = time_series(t, eta=eta)
    step = median_step(times)
    nyquist = 0.5 / step
    if not 0.0 < cutoff_hz < nyquist:
        raise ValueError(f"cutoff_hz: must be in (0, {nyquist:.6g}) Hz (the Nyquist frequency of t), got {cutoff_hz!r}")
    uniform = times[0] + np.arange(int(np.floor((times[-1] - times[0]) / step + 1e-9)) + 1) * step
    sos = butter(int(order), cutoff_hz, btype="low", fs=1.0 / step, output="sos")
    return uniform, sosfiltfilt(sos, CubicSpline(times, values)(uniform))


def zero_crossing_heights(
    t: ArrayLike,
    eta: ArrayLike,
    period: float,
    window: Window | None = None,
    cutoff_harmonics: float = 4.0,
    order: int = 4,
) -> ZeroCrossingResult:
    """Zero down-crossing heights of eta in window, low-passed at cutoff_harmonics / period.

    The filter runs over the whole record, so its start-up transient stays outside the window.
    """
    period = positive(period, "period")
    cutoff_harmonics = positive(cutoff_harmonics, "cutoff_harmonics")
    times, (values,) = time_series(t, eta=eta)
    step = median_step(times)
    cutoff_hz = cutoff_harmonics / period
    if cutoff_hz >= 0.5 / step:
        raise ValueError(
            f"cutoff_harmonics: {cutoff_harmonics:.4g} harmonics of 1/{period:.6g} s is above the Nyquist "
            f"frequency {0.5 / step:.6g} Hz of t; use fewer than {0.5 * period / step:.4g}"
        )
    uniform, filtered = lowpass_zero_phase(times, values, cutoff_hz, order)
    t0, t1 = (uniform[0], uniform[-1]) if window is None else (float(window[0]), float(window[1]))
    inside = (uniform >= t0) & (uniform <= t1)
    uniform, filtered = uniform[inside], filtered[inside]
    if uniform.size < 3:
        raise ValueError(
            f"window: {window!r} holds fewer than 3 samples of the data [{times[0]:.6g}, {times[-1]:.6g}] s"
        )
    level = filtered - np.polyval(np.polyfit(uniform, filtered, 1), uniform)
    down = np.flatnonzero((level[:-1] > 0.0) & (level[1:] <= 0.0))
    if down.size < 2:
        raise ValueError(
            f"window: {window!r} holds {down.size} zero down-crossing(s); need at least 2 (one whole wave), "
            f"e.g. a window of 2 periods ({2 * period:.6g} s) or more"
        )
    # Linear interpolation between the samples that bracket each crossing.
    crossings = uniform[down] + level[down] * (uniform[down + 1] - uniform[down]) / (level[down] - level[down + 1])
    heights = np.array([np.ptp(level[i + 1 : j + 1]) for i, j in zip(down[:-1], down[1:])])
    highest_third = np.sort(heights)[::-1][: max(1, heights.size // 3)]
    periods = np.diff(crossings)
    return ZeroCrossingResult(
        heights=heights,
        periods=periods,
        crossing_times=crossings,
        H_mean=float(heights.mean()),
        H_significant=float(highest_third.mean()),
        H_max=float(heights.max()),
        T_mean=float(periods.mean()),
        cutoff_hz=cutoff_hz,
        window=(float(uniform[0]), float(uniform[-1])),
    )
