"""Checks of a far-field record at the coupling section.

The harmonic fit and the Mansard & Funke (1980) separation are those of workflows/analysis/; this
module adds only what the checks need on top: the analysis window and the bound-harmonic separation.
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict, dataclass

import numpy as np

from workflows.analysis import HarmonicFit, fit_harmonics
from workflows.analysis.reflection_mansard_funke1980 import least_squares_amplitudes, position_matrices

HARMONICS = 3
# Probe times are written as decimal text, so a sample meant to lie on a window edge may sit a
# rounding error outside it.
TIME_TOLERANCE = 1e-9


@dataclass(frozen=True)
class Separation:
    """Incident and reflected complex amplitudes of harmonics 1..N at the first gauge.

    Convention of workflows.analysis: harmonic n is Re[A_n·e^{inωt}], the incident wave travels to +x.
    """
    incident: np.ndarray
    reflected: np.ndarray
    condition: float     # of the first harmonic's gauge matrix (large: gauges near a singular spacing)

    @property
    def reflection(self) -> float:
        return float(abs(self.reflected[0]) / abs(self.incident[0]))


def separate_bound_harmonics(fits: Sequence[HarmonicFit], offsets: np.ndarray, k: float) -> Separation:
    """Mansard & Funke least squares for each fitted harmonic of gauges at `offsets` from the first.

    Harmonic n of a steady wave train travels with the fundamental (bound, wavenumber n·k), which is
    why this separates harmonic fits and not spectral bins with free-wave wavenumbers.
    """
    n = np.arange(1, len(fits[0].amplitudes) + 1)
    matrices = position_matrices(n * k, offsets)
    coefficients = np.array([fit.complex_amplitudes for fit in fits])  # (gauges, harmonics)
    incident, reflected = least_squares_amplitudes(matrices, coefficients)
    return Separation(incident=incident, reflected=reflected, condition=float(np.linalg.cond(matrices[0])))


@dataclass(frozen=True)
class Check:
    name: str
    value: float
    limit: float
    passed: bool
    accepted: bool        # the scene accepts a failure of this check
    detail: str

    @property
    def ok(self) -> bool:
        return self.passed or self.accepted


@dataclass(frozen=True)
class CheckLimits:
    height_tolerance: float       # relative
    reflection_max: float
    flux_tolerance: float         # |mean Q| / first-harmonic amplitude of Q
    min_periods: int
    accept: tuple[str, ...] = ()


@dataclass(frozen=True)
class Window:
    start: float
    end: float
    periods: int


def analysis_window(t: np.ndarray, period: float, settled_after: float) -> Window:
    """The last whole periods of the record that start after `settled_after`."""
    n = int(np.floor((t[-1] - max(settled_after, t[0])) / period + 1e-9))
    return Window(start=float(t[-1] - n * period), end=float(t[-1]), periods=max(n, 0))


def fit_window(t: np.ndarray, y: np.ndarray, period: float, window: Window, harmonics: int = HARMONICS) -> HarmonicFit:
    """Harmonic fit over the whole periods of `window` (samples in [start, end), so no phase counts twice)."""
    return fit_harmonics(t, y, period, window=(window.start - TIME_TOLERANCE, window.end), n_harmonics=harmonics)


def incident_height(sep: Separation, k: float, offset: float) -> float:
    """Crest-to-trough height, `offset` beyond the first gauge, of the incident wave rebuilt from its harmonics."""
    phase = np.linspace(0.0, 2.0 * np.pi, 721)  # ωt over one period
    n = np.arange(1, len(sep.incident) + 1)
    eta = np.real(np.exp(1j * np.outer(phase - k * offset, n)) @ sep.incident)
    return float(eta.max() - eta.min())


def _check(name: str, value: float, limit: float, passed: bool, limits: CheckLimits, detail: str) -> Check:
    return Check(name=name, value=float(value), limit=float(limit), passed=bool(passed),
                 accepted=name in limits.accept, detail=detail)


def run_checks(*, t: np.ndarray, eta: dict[str, np.ndarray], x: dict[str, float], q: np.ndarray,
               height: float, period: float, k: float, theory: str, sample_interval: float,
               end_time: float, settled_after: float, limits: CheckLimits,
               reflection_gauges: tuple[str, ...]) -> tuple[list[Check], dict[str, float]]:
    """All checks of the issue, and the numbers behind them. `eta` includes the coupling section "x_c"."""
    checks: list[Check] = []
    dt = np.diff(t)
    spread = float(np.abs(dt - sample_interval).max()) if len(dt) else np.inf
    checks.append(_check("sampling_interval", sample_interval, period / 50.0,
                         sample_interval <= period / 50.0 + 1e-12 and spread < 1e-6, limits,
                         f"interval {sample_interval:.6g} s (limit T/50 = {period / 50:.6g} s), "
                         f"largest deviation of a step {spread:.2e} s"))
    window = analysis_window(t, period, settled_after)
    covered = t[0] <= sample_interval + 1e-9 and t[-1] >= end_time - 0.5 * sample_interval
    checks.append(_check("time_coverage", window.periods, limits.min_periods,
                         covered and window.periods >= limits.min_periods, limits,
                         f"samples {t[0]:.4g}…{t[-1]:.4g} s for a run to {end_time:.4g} s; "
                         f"{window.periods} whole periods after the wave settled at {settled_after:.4g} s "
                         f"(need {limits.min_periods})"))
    numbers: dict[str, float] = {"window_start": window.start, "window_end": window.end,
                                 "window_periods": window.periods}
    if window.periods < 1 or not reflection_gauges:  # an irregular sea has no single harmonic to fit
        return checks, numbers
    names = list(reflection_gauges)
    fits = {name: fit_window(t, eta[name], period, window) for name in {*names, "x_c"}}
    offsets = np.array([x[n] - x[names[0]] for n in names])
    sep = separate_bound_harmonics([fits[n] for n in names], offsets, k)
    h1 = 2.0 * abs(sep.incident[0])
    h_rebuilt = incident_height(sep, k, x["x_c"] - x[names[0]])
    # StokesI/II: the first harmonic's height is H exactly; higher-order theories put part of H into
    # harmonics, so their incident wave is compared crest to trough.
    first_harmonic_target = theory in ("StokesI", "StokesII")
    measured = h1 if first_harmonic_target else h_rebuilt
    measure = "first-harmonic" if first_harmonic_target else "crest-to-trough (harmonics 1-3)"
    err = measured / height - 1.0
    checks.append(_check("incident_height", err, limits.height_tolerance, abs(err) <= limits.height_tolerance,
                         limits, f"{measure} incident height at x_c {measured:.4f} m against target "
                                 f"{height:.4f} m ({100 * err:+.2f} %, tolerance ±{100 * limits.height_tolerance:.1f} %)"))
    checks.append(_check("reflection", sep.reflection, limits.reflection_max,
                         sep.reflection <= limits.reflection_max, limits,
                         f"reflection coefficient at x_c {sep.reflection:.4f} (limit {limits.reflection_max}) "
                         f"from gauges {', '.join(names)} (condition number {sep.condition:.1f})"))
    fq = fit_window(t, q, period, window, harmonics=1)
    q_mean = float(q[(t >= fq.window[0]) & (t < fq.window[1])].mean())  # the fit's samples
    q_amp = float(fq.amplitudes[0])
    ratio = abs(q_mean) / q_amp if q_amp > 0 else np.inf
    checks.append(_check("mean_flux", ratio, limits.flux_tolerance, ratio <= limits.flux_tolerance, limits,
                         f"mean flux over {window.periods} periods {q_mean:.4f} m²/s against first-harmonic "
                         f"amplitude {q_amp:.4f} m²/s (ratio {ratio:.4f}, limit {limits.flux_tolerance})"))
    numbers.update({"incident_height_first_harmonic": h1, "incident_height_crest_to_trough": h_rebuilt,
                    "incident_height_error": err, "reflection": sep.reflection,
                    "reflection_condition": sep.condition, "mean_flux": q_mean, "flux_amplitude": q_amp,
                    "eta_x_c_first_harmonic_height": fits["x_c"].height,
                    "eta_x_c_mean": fits["x_c"].mean})
    return checks, numbers


def check_records(checks: list[Check]) -> list[dict]:
    return [asdict(c) | {"ok": c.ok} for c in checks]
