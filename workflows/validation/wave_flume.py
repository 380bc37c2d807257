"""Piston flume: the generated first-harmonic height along the flume against the target, its decay, and
the free second harmonic against the bound (Stokes) one, from elevation gauges at several x."""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import h5py
import numpy as np

from ..analysis import fit_harmonics, group_velocity, wavenumber


@dataclass(frozen=True)
class GaugeHeight:
    name: str
    x: float
    height: float           # first-harmonic height 2 a1 (m)
    first: complex          # first-harmonic complex amplitude a1 e^{-i theta1}
    second: complex         # second-harmonic complex amplitude a2 e^{-i theta2}
    window: tuple[float, float]


@dataclass(frozen=True)
class FlumeCheck:
    gauges: list[GaugeHeight]
    target_height: float
    decay_per_wavelength: float   # fitted exponential decay of H1 per wavelength (> 0: loss)
    loss_over_3L: float           # 1 - exp(-3 L alpha)
    free_to_bound: float          # |free| / |bound| second harmonic, least squares over the gauges
    wavelength: float

    def height_error_at(self, x: float) -> float:
        g = min(self.gauges, key=lambda g: abs(g.x - x))
        return g.height / self.target_height - 1


def bound_second_harmonic(height: float, k: float, depth: float) -> float:
    """Stokes second-order bound amplitude H^2 k/16 cosh kh (2 + cosh 2kh) / sinh^3 kh."""
    kh = k * depth
    return height**2 * k / 16 * np.cosh(kh) * (2 + np.cosh(2 * kh)) / np.sinh(kh) ** 3


def separate_second_harmonic(xs: np.ndarray, first: np.ndarray, second: np.ndarray,
                             k2: float) -> tuple[tuple[complex, complex], np.ndarray]:
    """Bound and free second harmonic from gauges at xs: A2(x) = B (A1(x)/|A1|_mean)^2 + F e^{-i k2 x}.
    The bound part is locked to the local first harmonic A1(x) (Stokes: proportional to its square, at twice
    its phase), so a first harmonic that decays or runs at a slightly different k along the flume is not
    read as a free wave, as a bound part of constant amplitude travelling with exactly 2k would be; the free
    part travels with k2 of the dispersion relation at 2 omega. Returns (B, F), the bound amplitude at the
    mean first-harmonic amplitude and the free one, and the fit's residual per gauge."""
    locked = (first / np.mean(np.abs(first))) ** 2
    basis = np.column_stack([locked, np.exp(-1j * k2 * xs)])
    (bound, free), *_ = np.linalg.lstsq(basis, second, rcond=None)
    return (complex(bound), complex(free)), second - basis @ np.array([bound, free])


def analyse(gauges_h5: Path, height: float, period: float, depth: float, ramp_periods: float = 2.0,
            settle_periods: float = 1.0, paddle_x: float = 0.0, skip_unsettled: bool = False) -> FlumeCheck:
    omega = 2 * np.pi / period
    k = float(wavenumber(omega, depth))
    L = 2 * np.pi / k
    cg = group_velocity(period, depth)
    out: list[GaugeHeight] = []
    with h5py.File(gauges_h5, "r") as f:
        for name, grp in f.items():
            if grp.attrs.get("kind") != "elevation":
                continue
            x = float(grp.attrs["position"][0])
            t, eta = grp["t"][:], grp["value"][:]
            # From the time the ramped wave front has passed the gauge and settled, to the end.
            t0 = (ramp_periods + settle_periods) * period + (x - paddle_x) / cg
            if t[-1] - t0 < 2 * period:
                if skip_unsettled:
                    continue
                raise ValueError(f"{gauges_h5}: gauge {name} at x = {x:g} m has under two settled periods "
                                 f"(settled from t = {t0:.1f} s, run ends at {t[-1]:.1f} s); run longer")
            ok = np.isfinite(eta)
            fit = fit_harmonics(t[ok], eta[ok], period, window=(t0, t[-1]))
            out.append(GaugeHeight(name=name, x=x, height=fit.height, first=complex(fit.complex_amplitudes[0]),
                                   second=complex(fit.complex_amplitudes[1]),
                                   window=fit.window))
    out.sort(key=lambda g: g.x)
    if len(out) < 2:
        raise ValueError(f"{gauges_h5}: fewer than two elevation gauges with settled waves")
    xs = np.array([g.x for g in out])
    hs = np.array([g.height for g in out])
    alpha = -np.polyfit(xs, np.log(hs), 1)[0]
    (bound, free), _ = separate_second_harmonic(xs, np.array([g.first for g in out]),
                                                 np.array([g.second for g in out]), float(wavenumber(2 * omega, depth)))
    return FlumeCheck(gauges=out, target_height=height, decay_per_wavelength=float(alpha * L),
                      loss_over_3L=float(1 - np.exp(-3 * L * alpha)),
                      free_to_bound=float(abs(free) / max(abs(bound), 1e-12)), wavelength=float(L))
