"""Still water in a tank: probe pressure against hydrostatic rho0 g (eta - z) from the measured free
surface, and the spurious speed left after many sound-crossing times."""
from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import h5py
import numpy as np

from ..analysis import G


@dataclass(frozen=True)
class StillTankCheck:
    pressure_error: float      # mean over the last `tail` of the run of p/p_hydrostatic - 1
    final_max_speed: float     # largest fluid speed at the end (m/s)
    speed_limit: float         # 1 % of sqrt(g depth)
    mass_error: float
    sound_crossings: float


def check(run_dir: Path, depth: float, probe: str = "p_quarter", surface: str = "eta_centre",
          rho0: float = 1000.0, tail: float = 0.1) -> StillTankCheck:
    summary = json.loads((run_dir / "summary.json").read_text())
    with h5py.File(run_dir / "gauges.h5", "r") as f:
        t = f[f"{probe}/t"][:]
        p = f[f"{probe}/value"][:]
        z_probe = float(f[probe].attrs["position"][1])
        eta = f[f"{surface}/value"][:]
    last = t >= t[-1] * (1 - tail)
    p_hydro = rho0 * G * (eta[last] - z_probe)
    return StillTankCheck(pressure_error=float(np.mean(p[last]) / np.mean(p_hydro) - 1),
                          final_max_speed=float(summary["final_max_speed"]),
                          speed_limit=0.01 * np.sqrt(G * depth), mass_error=float(summary["mass_error"]),
                          sound_crossings=float(summary["sim_time_s"] * summary["c0"] / depth))
