"""Checks of a far-field record at the coupling section, and the two small analyses they need.

`harmonic_fit_least_squares` and `reflection_mansard_funke1980` are local to the coupling package
(workflows/analysis/ will hold the project-wide versions).
"""
from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np


@dataclass(frozen=True)
class HarmonicFit:
    mean: float
    trend: float                 # per second
    amplitudes: np.ndarray       # complex B_n, n = 1..N, with y_n(t) = Re(B_n exp(-i n ω t))


def harmonic_fit_least_squares(t: np.ndarray, y: np.ndarray, omega: float, harmonics: int = 3) -> HarmonicFit:
    """Least-squares fit of mean + linear trend + `harmonics` harmonics of ω (known frequency)."""
    tc = t - t.mean()  # centred time keeps the trend column independent of the mean
    cols = [np.ones_like(t), tc]
    for n in range(1, harmonics + 1):
        cols += [np.cos(n * omega * t), np.sin(n * omega * t)]
    coef, *_ = np.linalg.lstsq(np.column_stack(cols), y, rcond=None)
    amps = coef[2::2] + 1j * coef[3::2]
    return HarmonicFit(mean=float(coef[0]), trend=float(coef[1]), amplitudes=amps)


@dataclass(frozen=True)
class Separation:
    incident: complex    # at x = 0, convention Re(A exp(i(kx - ωt)))
    reflected: complex   # at x = 0, convention Re(A exp(i(-kx - ωt)))
    condition: float     # condition number of the gauge matrix (large: gauges near a singular spacing)

    @property
    def reflection(self) -> float:
        return abs(self.reflected) / abs(self.incident)


def reflection_mansard_funke1980(x: np.ndarray, amplitudes: np.ndarray, k: float) -> Separation:
    """Incident and reflected complex amplitudes from gauges at `x` (Mansard & Funke 1980 least squares).

    With two gauges the least-squares solution is the exact one of Goda & Suzuki (1976).
    """
    m = np.column_stack([np.exp(1j * k * x), np.exp(-1j * k * x)])
    (a_i, a_r), *_ = np.linalg.lstsq(m, amplitudes, rcond=None)
    return Separation(incident=complex(a_i), reflected=complex(a_r), condition=float(np.linalg.cond(m)))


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


def _in(t: np.ndarray, w: Window) -> np.ndarray:
    return (t >= w.start - 1e-9) & (t <= w.end + 1e-9)


def incident_height_harmonics(sep: list[Separation], k: float, x: float) -> float:
    """Crest-to-trough height at x of the incident wave rebuilt from its separated harmonics.

    Harmonic n of a steady wave train travels with the fundamental (bound, wavenumber n k).
    """
    theta = np.linspace(0.0, 2.0 * np.pi, 721)
    eta = sum(np.real(s.incident * np.exp(1j * (n + 1) * (k * x - theta))) for n, s in enumerate(sep))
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
    sel = _in(t, window)
    omega = 2.0 * np.pi / period
    fits = {name: harmonic_fit_least_squares(t[sel], e[sel], omega) for name, e in eta.items()}
    names = list(reflection_gauges)
    xs = np.array([x[n] for n in names])
    seps = [reflection_mansard_funke1980(xs, np.array([fits[n].amplitudes[h] for n in names]), (h + 1) * k)
            for h in range(3)]
    first = seps[0]
    h1 = 2.0 * abs(first.incident)
    h_rebuilt = incident_height_harmonics(seps, k, x["x_c"])
    # StokesI/II: the first harmonic's height is H exactly; higher-order theories put part of H into
    # harmonics, so their incident wave is compared crest to trough.
    first_harmonic_target = theory in ("StokesI", "StokesII")
    measured = h1 if first_harmonic_target else h_rebuilt
    measure = "first-harmonic" if first_harmonic_target else "crest-to-trough (harmonics 1-3)"
    err = measured / height - 1.0
    checks.append(_check("incident_height", err, limits.height_tolerance, abs(err) <= limits.height_tolerance,
                         limits, f"{measure} incident height at x_c {measured:.4f} m against target "
                                 f"{height:.4f} m ({100 * err:+.2f} %, tolerance ±{100 * limits.height_tolerance:.1f} %)"))
    checks.append(_check("reflection", first.reflection, limits.reflection_max,
                         first.reflection <= limits.reflection_max, limits,
                         f"reflection coefficient at x_c {first.reflection:.4f} (limit {limits.reflection_max}) "
                         f"from gauges {', '.join(names)} (condition number {first.condition:.1f})"))
    fq = harmonic_fit_least_squares(t[sel], q[sel], omega, harmonics=1)
    q_mean, q_amp = float(q[sel].mean()), float(abs(fq.amplitudes[0]))
    ratio = abs(q_mean) / q_amp if q_amp > 0 else np.inf
    checks.append(_check("mean_flux", ratio, limits.flux_tolerance, ratio <= limits.flux_tolerance, limits,
                         f"mean flux over {window.periods} periods {q_mean:.4f} m²/s against first-harmonic "
                         f"amplitude {q_amp:.4f} m²/s (ratio {ratio:.4f}, limit {limits.flux_tolerance})"))
    numbers.update({"incident_height_first_harmonic": h1, "incident_height_crest_to_trough": h_rebuilt,
                    "incident_height_error": err, "reflection": first.reflection,
                    "reflection_condition": first.condition, "mean_flux": q_mean, "flux_amplitude": q_amp,
                    "eta_x_c_first_harmonic_height": 2.0 * abs(fits["x_c"].amplitudes[0]),
                    "eta_x_c_mean": fits["x_c"].mean})
    return checks, numbers


def check_records(checks: list[Check]) -> list[dict]:
    return [asdict(c) | {"ok": c.ok} for c in checks]
