"""The chamber's free decay in both models: the water column released from a raised level, no waves, the sea
in front absorbing what the column radiates. A damped linear oscillator fitted to eta_in (workflows.owc_rans.
fit_free_decay) gives the column's natural period and damping ratio; the acceptance (issue 7) asks the two
models' natural periods to agree within 3 %.

Both models span the same flume: the RANS from its absorbing inlet at x = 0, the SPH from an absorbing-only
piston (height 0) at the same x, so the wave the column radiates comes back to the chamber, if at all, after
the same time 2 x_front / sqrt(g h) in both; the fit stops there.
"""
from __future__ import annotations

import json
import math
import time
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

import h5py
import numpy as np

from foam_cases.owc_chamber.config import DEFAULT_NUMERICS

from .analysis import G
from .analysis.owc_matched_eigenfunctions import linear_free_decay
from .chamber import ChamberGeometry, chamber_geometry, foam_case_config, free_decay_scene
from .coupled import write_json
from .owc_rans import FreeDecayFit, fit_free_decay, run_owc_rans
from .sph_run import SphRunError, run_sph_cached

__all__ = ["FreeDecaySpec", "NATURAL_PERIOD_TOLERANCE", "compare_models", "run_free_decay"]

NATURAL_PERIOD_TOLERANCE = 0.03   # |T_n,SPH / T_n,RANS - 1| (issue 7)


@dataclass(frozen=True)
class FreeDecaySpec:
    displacement: float = 1.0           # the chamber level's start above still water (m; whole RANS cells of it)
    dp: float = 0.2                     # SPH particle size (m)
    rans_cells_per_height: float = 10.0  # of `height`, which sizes the RANS free-surface band (no wave is made)
    rans_mesh_level: int = 0
    rans_time_scheme: str = "CrankNicolson"
    period: float = 7.0                 # sizes the flume (flume_wavelengths L of it) and the paddle's filters
    height: float = 2.0
    flume_wavelengths: float = 1.5      # inlet (RANS) or paddle (SPH) to the front wall's seaward face
    geometry: dict[str, float] = field(default_factory=dict)  # chamber_geometry keywords

    def chamber(self) -> ChamberGeometry:
        return chamber_geometry(self.period, flume_wavelengths=self.flume_wavelengths, **self.geometry)

    def fit_until(self) -> float:
        """When the radiated long wave could be back from x = 0 (the inlet, the paddle)."""
        g = self.chamber()
        return 2.0 * g.x_front_outer / math.sqrt(G * g.depth)

    @property
    def end_time(self) -> float:
        return round(self.fit_until() + 1.0, 2)


def _fit_row(t: np.ndarray, eta: np.ndarray, spec: FreeDecaySpec) -> dict[str, Any]:
    ok = np.isfinite(eta)
    fit: FreeDecayFit = fit_free_decay(t[ok], eta[ok], until=spec.fit_until(), period_guess=spec.period)
    return {"natural_period_s": fit.natural_period, "damping_ratio": fit.damping_ratio,
            "damped_period_s": fit.damped_period, "fit_amplitude_m": fit.amplitude,
            "fit_residual_rms_m": fit.residual_rms, "fit_window": list(fit.window),
            "initial_displacement_m": float(eta[ok][0])}


def run_free_decay(spec: FreeDecaySpec, threads: int | None = None, progress: bool = True,
                   models: tuple[str, ...] = ("sph", "rans")) -> list[dict[str, Any]]:
    """One results row per model (each run from its cache when unchanged), with the fitted natural period
    and damping ratio, and the series (t, eta_in) the fit used, under "series"."""
    g = spec.chamber()
    case = foam_case_config(g, spec.height, spec.period, free_decay=spec.displacement,
                            cells_per_height=spec.rans_cells_per_height, mesh_level=spec.rans_mesh_level,
                            end_periods=spec.end_time / spec.period,
                            numerics=replace(DEFAULT_NUMERICS, time_scheme=spec.rans_time_scheme))
    # both from one start: the RANS fills whole cells, the SPH whole particles of that
    start = case.initial_displacement()
    rows: list[dict[str, Any]] = []
    if "sph" in models:
        scene = free_decay_scene(g, start, spec.period, dp=spec.dp, end_time=spec.end_time)
        run_dir, _ = run_sph_cached(scene, threads=threads)
        summary = json.loads((run_dir / "summary.json").read_text())
        if summary["status"] != "ok":
            raise SphRunError(f"the SPH free decay stopped: {summary['status']} (run folder {run_dir})")
        with h5py.File(run_dir / "gauges.h5", "r") as f:
            t, eta = f["eta_in"]["t"][()], f["eta_in"]["value"][()]
        rows.append({"model": "sph", "dp": spec.dp, "particles": summary["particles"], "status": summary["status"],
                     "wall_time_s": summary["wall_time_s"], "run_dir": str(run_dir), **_fit_row(t, eta, spec),
                     "series": {"t": t, "eta_in": eta}})
    if "rans" in models:
        r = run_owc_rans(case, progress=progress)
        rows.append({"model": "rans", "cells": r.cells, "cells_per_height": spec.rans_cells_per_height,
                     "mesh_level": spec.rans_mesh_level, "time_scheme": spec.rans_time_scheme, "status": "ok",
                     "wall_time_s": r.wall_time_s, "run_dir": str(r.run_dir), **_fit_row(r.t, r.eta_in, spec),
                     "series": {"t": r.t, "eta_in": r.eta_in}})
    for row in rows:
        row["spec"] = asdict(spec)
    return rows


def linear_reference(spec: FreeDecaySpec) -> dict[str, Any]:
    """The same release in linear, inviscid theory (the chamber's mean level; analysis.owc_matched_eigenfunctions),
    fitted as the models are, over the same window: the column damped only by the wave it radiates. With
    ω up to 6 rad/s in 600 steps its natural period is within 0.03 % of 12 rad/s in 2,400 (canonical chamber)."""
    t = np.arange(0.0, spec.fit_until() + 0.05, 0.05)
    eta = linear_free_decay(t, omega_max=6.0, samples=600, **spec.chamber().linear_shape())
    fit = fit_free_decay(t, eta, until=spec.fit_until(), period_guess=spec.period)
    return {"model": "linear", "natural_period_s": fit.natural_period, "damping_ratio": fit.damping_ratio,
            "damped_period_s": fit.damped_period, "series": {"t": t, "eta_over_eta0": eta}}


def compare_models(rows: list[dict[str, Any]]) -> dict[str, Any]:
    """SPH against RANS: the natural-period ratio and whether it meets NATURAL_PERIOD_TOLERANCE."""
    by = {r["model"]: r for r in rows}
    ratio = by["sph"]["natural_period_s"] / by["rans"]["natural_period_s"]
    return {"natural_period_ratio": ratio, "damping_ratio_sph": by["sph"]["damping_ratio"],
            "damping_ratio_rans": by["rans"]["damping_ratio"], "tolerance": NATURAL_PERIOD_TOLERANCE,
            "passed": bool(abs(ratio - 1.0) <= NATURAL_PERIOD_TOLERANCE)}


def plot_free_decay(rows: list[dict[str, Any]], spec: FreeDecaySpec, path: Path,
                    linear: dict[str, Any] | None = None) -> Path:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(8, 3.5))
    for r in rows:
        s = r["series"]
        ax.plot(s["t"], s["eta_in"], label=f"{r['model'].upper()} (from {r['initial_displacement_m']:+.2f} m): T_n = "
                                           f"{r['natural_period_s']:.2f} s, zeta = {r['damping_ratio']:.2f}")
    if linear and rows:
        ax.plot(linear["series"]["t"], rows[0]["initial_displacement_m"] * linear["series"]["eta_over_eta0"], "k--", lw=0.8,
                label=f"linear, inviscid (chamber mean): T_n = {linear['natural_period_s']:.2f} s, "
                      f"zeta = {linear['damping_ratio']:.2f}")
    ax.axvline(spec.fit_until(), color="grey", ls=":", label="fit ends (radiated wave back)")
    ax.set(xlabel="t (s)", ylabel="eta_in (m)", title="Free decay of the chamber's water column")
    ax.legend(fontsize=8)
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)
    return path


QUICK = FreeDecaySpec(dp=0.25, rans_cells_per_height=5.0)
FULL = FreeDecaySpec()


def run_and_report(out: Path, quick: bool, threads: int | None = None) -> dict[str, Any]:
    """`make study-free-decay`: both models, out/results.json and out/free_decay.png."""
    spec = QUICK if quick else FULL
    t0 = time.perf_counter()
    rows = run_free_decay(spec, threads=threads)
    linear = linear_reference(spec)
    out.mkdir(parents=True, exist_ok=True)
    plot_free_decay(rows, spec, out / "free_decay.png", linear)
    comparison = compare_models(rows)
    for r in rows:  # for context, not a criterion
        comparison[f"natural_period_{r['model']}_over_linear"] = r["natural_period_s"] / linear["natural_period_s"]
    result = {"study": "free_decay", "quick": quick, "fit_until_s": spec.fit_until(), "comparison": comparison,
              "linear_inviscid": {k: v for k, v in linear.items() if k != "series"}, "wall_time_s": time.perf_counter() - t0,
              "cases": [{k: v for k, v in r.items() if k != "series"} for r in rows]}
    write_json(out / "results.json", result)
    return result
