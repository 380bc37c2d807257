"""Absorbing paddle facing a fully reflecting wall: how much of the wall's reflection the paddle sends back
(re-reflection), its drift, the mean water level, from a three-gauge separation late in the run.

With perfect absorption the incident wave late in the run is the wave the paddle made before the wall's
reflection came back; whatever the paddle re-reflects adds to it, so the re-reflection coefficient is
|A_I(late) - A_I(early)| / |A_R(late)| at the wave frequency, both separations from the same gauges. The
early window runs from the end of the ramp at the farthest gauge to the return of the reflected front there
(both at the group velocity), in whole periods. Against the target wave instead, |A_I - A_target| / |A_R|
also counts what the SPH wave lost or drifted in phase on its way to the gauges (at dp = 0.5 m the early
wave is 2 % low and 4 degrees late at 30 m: 0.05 of the wave), which is not the paddle's reflection."""
from __future__ import annotations

import json
import tomllib
from dataclasses import dataclass
from pathlib import Path

import h5py
import numpy as np

from ..analysis import G, group_velocity, separate_mansard_funke, wavenumber


@dataclass(frozen=True)
class ReflectionCheck:
    re_reflection: float            # |A_I(late) - A_I(early)| / |A_R(late)|
    re_reflection_vs_target: float  # |A_I(late) - A_target| / |A_R(late)|: with the generation's own error
    wall_reflection: float          # Kr = H_R / H_I (the wall: ideally 1)
    incident_height: float
    paddle_mean_over_stroke: float  # mean paddle position over the window / stroke
    mean_level_change: float        # mean_level_at_gauges less the waves' own set-up there (m)
    mean_level_at_gauges: float     # mean eta over the window minus the still level before the waves (m)
    standing_wave_setup: float      # the second-order mean level of the two waves, at the gauges (m)
    particles_lost: int
    window: tuple[float, float]
    early_window: tuple[float, float]


def reflector_x(scene: Path) -> float:
    """The reflecting wall of the scene: the far end (max x) of its first wall, the tank."""
    with scene.open("rb") as f:
        return float(tomllib.load(f)["wall"][0]["max"][0])


def early_window(period: float, depth: float, ramp_periods: float, gauge_xs: list[float],
                 reflector_x: float) -> tuple[float, float]:
    """Whole periods after the ramp has reached the farthest gauge and before the wall's reflection has."""
    cg = float(group_velocity(period, depth))
    start = ramp_periods * period + max(gauge_xs) / cg
    end = (2 * reflector_x - max(gauge_xs)) / cg
    n = int((end - start) // period)
    if n < 1:
        raise ValueError(f"reflector_x = {reflector_x} m: the wall's reflection reaches the gauges {end - start:.1f} s "
                         f"after the ramp, less than one period ({period} s); move the wall or the gauges")
    return start, start + n * period


def standing_wave_setup(incident: complex, reflected: complex, k: float, depth: float, dx: np.ndarray) -> float:
    """Mean over gauges at dx from the separation's reference of the second-order mean level that two opposed
    waves of complex amplitudes `incident` and `reflected` (there) make: k coth(2kh) Re[A_I(x) conj A_R(x)]
    from the mean of Bernoulli's condition at the surface, (k A^2/4) coth(2kh) cos 2kx in a standing wave of
    antinode amplitude A (0.11 m for the wall's 4 m standing wave at T = 7 s, h = 10 m). Its average over the
    flume is zero: it moves water along the flume, not into it, so it is no change of the water level."""
    a_i, a_r = incident * np.exp(-1j * k * dx), reflected * np.exp(1j * k * dx)
    return float(np.mean(k / np.tanh(2 * k * depth) * np.real(a_i * np.conj(a_r))))


def analyse(run_dir: Path, height: float, period: float, depth: float, stroke: float, gauges: list[str],
            reflector_x: float, ramp_periods: float = 2, paddle: str = "paddle", last_periods: int = 10) -> ReflectionCheck:
    summary = json.loads((run_dir / "summary.json").read_text())
    with h5py.File(run_dir / "gauges.h5", "r") as f:
        t = f[f"{gauges[0]}/t"][:]
        etas = [f[f"{g}/value"][:] for g in gauges]
        xs = [float(f[g].attrs["position"][0]) for g in gauges]
        paddle_x = f[f"{paddle}/value"][:]
    window = (t[-1] - last_periods * period - 1e-9, t[-1])
    sep = separate_mansard_funke(t, etas, xs, depth, period, window=window)
    early = early_window(period, depth, ramp_periods, xs, reflector_x)
    made = separate_mansard_funke(t, etas, xs, depth, period, window=early).incident_amplitude
    # Target incident wave at x: (H/2) cos(wt - kx) (paddle phase 0), as the complex amplitude (H/2) e^{-ikx}.
    k = float(wavenumber(2 * np.pi / period, depth))
    a_target = 0.5 * height * np.exp(-1j * k * sep.x_ref)
    a_i, a_r = sep.incident_amplitude, sep.reflected_amplitude
    late = t >= window[0]
    # The still level before the first wave front reaches the nearest gauge.
    before = t < min(xs) / (np.sqrt(G * depth)) * 0.8
    level0 = float(np.mean([np.nanmean(e[before]) for e in etas])) if before.sum() > 3 else 0.0
    level = float(np.mean([np.nanmean(e[late]) for e in etas]))
    setup = standing_wave_setup(a_i, a_r, k, depth, np.asarray(xs) - sep.x_ref)
    return ReflectionCheck(re_reflection=float(abs(a_i - made) / abs(a_r)),
                           re_reflection_vs_target=float(abs(a_i - a_target) / abs(a_r)), wall_reflection=float(sep.Kr),
                           incident_height=float(sep.H_incident),
                           paddle_mean_over_stroke=float(np.mean(paddle_x[late]) / stroke),
                           mean_level_change=level - level0 - setup, mean_level_at_gauges=level - level0,
                           standing_wave_setup=setup, particles_lost=int(summary["particles_lost"]),
                           window=window, early_window=early)


def plot(run_dir: Path, check: ReflectionCheck, stroke: float, period: float, path: Path,
         gauge: str = "eta_a", paddle: str = "paddle") -> None:
    """One gauge's elevation and the paddle's position (with its mean over two periods, against the ±5 % of
    the stroke allowed) over the run, the analysis window shaded."""
    import matplotlib.pyplot as plt
    with h5py.File(run_dir / "gauges.h5", "r") as f:
        t, eta = f[f"{gauge}/t"][:], f[f"{gauge}/value"][:]
        tp, xp = f[f"{paddle}/t"][:], f[f"{paddle}/value"][:]
    n = max(1, int(round(2 * period / (tp[1] - tp[0]))))
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(7, 5), sharex=True)
    top.plot(t, eta, lw=0.6, label=f"{gauge} (SPH)")
    top.set(ylabel="elevation (m)")
    bottom.plot(tp, 100 * xp / stroke, lw=0.6, label="paddle position")
    bottom.plot(tp[n - 1:], 100 * np.convolve(xp, np.ones(n) / n, "valid") / stroke, label="its mean over two periods")
    bottom.axhspan(-5, 5, color="0.9", label="±5 % of the stroke")
    bottom.set(xlabel="t (s)", ylabel="% of the stroke")
    for ax in (top, bottom):
        ax.axvspan(*check.window, color="C2", alpha=0.15, label="analysis window")
        ax.legend(fontsize=7, loc="upper left")
    fig.savefig(path, dpi=120, bbox_inches="tight")
    plt.close(fig)
