"""Input checks and window handling shared by the analysis methods.

Every check raises ValueError naming the argument and what would be valid, so a bad gauge file
or window stops the analysis with a message a user can act on.
"""
from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

Window = tuple[float, float]


def positive(value: float, name: str) -> float:
    """`value` as a float, checked finite and > 0."""
    number = float(value)
    if not math.isfinite(number) or number <= 0.0:
        raise ValueError(f"{name}: must be a finite number > 0, got {value!r}")
    return number


def time_series(t: ArrayLike, **signals: ArrayLike) -> tuple[np.ndarray, list[np.ndarray]]:
    """Sample times and the signals sampled at them, checked 1-D, finite and of equal length.

    The times must increase strictly; they need not be uniform.
    """
    times = np.asarray(t, dtype=float)
    if times.ndim != 1 or times.size < 2:
        raise ValueError(f"t: must be a 1-D array of at least 2 sample times, got shape {times.shape}")
    if not np.all(np.isfinite(times)):
        raise ValueError(f"t: contains {np.count_nonzero(~np.isfinite(times))} non-finite values")
    if np.any(np.diff(times) <= 0.0):
        raise ValueError("t: sample times must increase strictly")
    values = []
    for name, signal in signals.items():
        array = np.asarray(signal, dtype=float)
        if array.shape != times.shape:
            raise ValueError(f"{name}: has shape {array.shape}, must match t with shape {times.shape}")
        if not np.all(np.isfinite(array)):
            raise ValueError(f"{name}: contains {np.count_nonzero(~np.isfinite(array))} non-finite values")
        values.append(array)
    return times, values


def whole_periods(t: np.ndarray, period: float, window: Window | None) -> tuple[float, float, int]:
    """(start, end, n): the longest run of whole periods that starts at the window start.

    The requested window is clipped to the data; its start is kept (the caller chooses it after
    the ramp) and its end is trimmed down to start + n·period.
    """
    if window is None:
        t0, t1 = float(t[0]), float(t[-1])
    else:
        t0, t1 = (float(w) for w in window)
        if not (math.isfinite(t0) and math.isfinite(t1) and t0 < t1):
            raise ValueError(f"window: must be (t0, t1) with finite t0 < t1, got {window!r}")
    start, stop = max(t0, float(t[0])), min(t1, float(t[-1]))
    # The small tolerance keeps a window of exactly n periods from losing its last one to rounding.
    n = math.floor((stop - start) / period + 1e-9)
    if n < 1:
        raise ValueError(
            f"window: {window!r} covers {max(stop - start, 0.0):.4g} s of the data "
            f"[{t[0]:.6g}, {t[-1]:.6g}] s, less than one period ({period:.6g} s); "
            f"give a window at least one period long inside the data"
        )
    return start, start + n * period, n


def median_step(t: np.ndarray) -> float:
    """The typical sampling interval, robust to a few jittered or missing samples."""
    return float(np.median(np.diff(t)))
