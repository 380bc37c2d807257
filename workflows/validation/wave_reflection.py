"""Absorbing paddle facing a fully reflecting wall: how much of the wall's reflection the paddle sends back
(re-reflection), its drift, the mean water level, from a three-gauge separation late in the run.

With perfect absorption the incident wave stays the target wave; whatever the paddle re-reflects adds to
it, so the re-reflection coefficient is |A_I - A_target| / |A_R| at the wave frequency."""
from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import h5py
import numpy as np

from ..analysis import G, separate_mansard_funke, wavenumber


@dataclass(frozen=True)
class ReflectionCheck:
    re_reflection: float            # |A_I - A_target| / |A_R|
    wall_reflection: float          # Kr = H_R / H_I (the wall: ideally 1)
    incident_height: float
    paddle_mean_over_stroke: float  # mean paddle position over the window / stroke
    mean_level_change: float        # mean eta over the window minus the still level before the waves (m)
    particles_lost: int
    window: tuple[float, float]


def analyse(run_dir: Path, height: float, period: float, depth: float, stroke: float, gauges: list[str],
            paddle: str = "paddle", last_periods: int = 10) -> ReflectionCheck:
    summary = json.loads((run_dir / "summary.json").read_text())
    with h5py.File(run_dir / "gauges.h5", "r") as f:
        t = f[f"{gauges[0]}/t"][:]
        etas = [f[f"{g}/value"][:] for g in gauges]
        xs = [float(f[g].attrs["position"][0]) for g in gauges]
        paddle_x = f[f"{paddle}/value"][:]
    window = (t[-1] - last_periods * period - 1e-9, t[-1])
    sep = separate_mansard_funke(t, etas, xs, depth, period, window=window)
    # Target incident wave at x: (H/2) cos(wt - kx) (paddle phase 0), as the complex amplitude (H/2) e^{-ikx}.
    k = float(wavenumber(2 * np.pi / period, depth))
    a_target = 0.5 * height * np.exp(-1j * k * sep.x_ref)
    a_i, a_r = sep.incident_amplitude, sep.reflected_amplitude
    late = t >= window[0]
    # The still level before the first wave front reaches the nearest gauge.
    before = t < min(xs) / (np.sqrt(G * depth)) * 0.8
    level0 = float(np.mean([np.nanmean(e[before]) for e in etas])) if before.sum() > 3 else 0.0
    level = float(np.mean([np.nanmean(e[late]) for e in etas]))
    return ReflectionCheck(re_reflection=float(abs(a_i - a_target) / abs(a_r)), wall_reflection=float(sep.Kr),
                           incident_height=float(sep.H_incident),
                           paddle_mean_over_stroke=float(np.mean(paddle_x[late]) / stroke),
                           mean_level_change=level - level0, particles_lost=int(summary["particles_lost"]),
                           window=window)
