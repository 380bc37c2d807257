"""The chamber study: the coupled SPH near field and the full RANS chamber of one geometry, analysed the
same way against the incident wave of the incident-only far field.

One case (H, T, SPH dp, RANS mesh) runs cached stages: the far field (which drives the SPH paddle and samples
the incident wave at every chamber gauge and at the front wall's seaward face), the SPH near field (coupled,
from one wavelength in front of the front wall), and the RANS chamber (inlet to back wall). Both models'
chambers come from `workflows.chamber.chamber_geometry` with the same dimensions, x from the inlet. The SPH
frame puts the front wall 2 wavelengths from the inlet; the RANS chamber's flume is longer, so that the
chamber's reflection does not reach its inlet before the run ends, and it is measured against an
incident-only far field of that length, sampled at its own front wall.

Metrics per model (DESIGN.md §5): K = H1(eta_in) / H1(incident at the front-wall face) from harmonic fits
and, as a second figure, from zero-crossing heights; `phi_deg`, the lag of eta_in behind that incident
wave; `phi_out_in_deg`, the lag of eta_in behind eta_out, flagged ill-conditioned where |eta_out| < 0.2
of the incident amplitude (a node of the partial standing wave in front of the chamber); the incident
height and reflection coefficient separated from the model's own three reflection gauges (a check:
OPENFOAM_NOTES.md explains why it can differ in the RANS chamber run); wall force peaks (low-passed at
4/T, and raw).
"""
from __future__ import annotations

import copy
import math
import time
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

import h5py
import numpy as np

from foam_cases.owc_chamber import DEFAULT_NUMERICS, ChamberCase
from foam_cases.wave_flume.theory import first_harmonic_height

from .analysis import (HarmonicFit, fit_harmonics, group_velocity, lowpass_zero_phase, phase_lag_from_fits,
                       separate_mansard_funke, wavelength, wrap_phase_deg, zero_crossing_heights)
from .chamber import ChamberGeometry, chamber_geometry, foam_case_config, standalone_scene
from .coupled import run_far_field, run_far_field_stage, run_stages
from .far_field_scene import plan as far_field_plan
from .owc_rans import run_owc_rans

__all__ = ["ChamberSpec", "ModelSeries", "chamber_metrics", "coupled_chamber_scene", "period_fits", "rans_case",
           "rans_far_field_folder", "rans_far_field_scene", "run_case"]

ILL_CONDITIONED = 0.2   # |eta_out| / incident amplitude below which phi_out_in is not reported as valid
FLUME_WAVELENGTHS = 2.0  # inlet to the front wall: the coupling section sits 1 L from the inlet
RAMP_PERIODS = 2.0       # the incident wave's ramp at the inlet
SETTLE_PERIODS = 3.0     # after the incident wave reaches the wall, before the analysis window
# The chamber's reflection is back at the RANS inlet about a period before 2x/cg: at T = 4 s, 2 L, alpha.water
# exceeded 1 in the inlet's cells from t = 34.5 s, and 2x/cg plus the ramp is 38.8 s.
REFLECTION_LEAD_PERIODS = 1.0


@dataclass(frozen=True)
class ChamberSpec:
    """One case of the study; every chamber dimension is a geometry parameter (DESIGN.md §6)."""
    height: float = 2.0
    period: float = 7.0
    dp: float = 0.2                     # SPH particle size (m)
    rans_cells_per_height: float = 10.0
    rans_mesh_level: int = 0
    rans_time_scheme: str = "CrankNicolson"  # or "Euler"
    analysis_periods: float = 4.0
    mode: str = "flux_piston"           # SPH coupling mode
    far_field_dp: float = 0.1           # the far field's mesh rule (10 cells per H)
    # inlet to the RANS front wall (wavelengths); None: the shortest whose inlet the chamber's reflection misses
    rans_flume_wavelengths: float | None = None
    # in a RANS flume longer than the SPH's: the inlet's height set so that the incident wave at the wall is H
    rans_calibrate_inlet: bool = True
    geometry: dict[str, float] = field(default_factory=dict)  # chamber_geometry keywords

    def chamber(self) -> ChamberGeometry:
        """The SPH near field's and its far field's frame: the front wall FLUME_WAVELENGTHS from the inlet."""
        return chamber_geometry(self.period, flume_wavelengths=FLUME_WAVELENGTHS, **self.geometry)

    def rans_chamber(self) -> ChamberGeometry:
        """The RANS chamber's flume (`rans_flume`). The SPH needs no long flume: its paddle absorbs."""
        return chamber_geometry(self.period, flume_wavelengths=self.rans_flume(), **self.geometry)

    def rans_flume(self) -> float:
        """Inlet to the RANS front wall in wavelengths: `rans_flume_wavelengths`, or by default the shortest
        whole number, at least FLUME_WAVELENGTHS, whose inlet the chamber's reflection reaches only after the
        run's end. In a shorter flume what the inlet sends back reaches the chamber inside the window (T = 7 s,
        2 L: eta_in's height 1.57-2.42 m from period to period, 2.25-2.38 m at 7.5 L) or the run diverges at the
        inlet (T = 4 s, 2 L, t = 36.5 s)."""
        if self.rans_flume_wavelengths is not None:
            return float(self.rans_flume_wavelengths)
        depth = self.chamber().depth
        cg = float(group_velocity(self.period, depth))
        # back at the inlet at 2x/cg less the lead; the run ends at x/cg + (ramp + settle + window) T + 0.5 s
        needed = cg * ((RAMP_PERIODS + SETTLE_PERIODS + self.analysis_periods + REFLECTION_LEAD_PERIODS)
                       * self.period + 0.5)
        return float(max(FLUME_WAVELENGTHS, math.ceil(needed / float(wavelength(self.period, depth)))))

    def window(self, geometry: ChamberGeometry | None = None) -> tuple[float, float]:
        """From the time the ramped incident wave has reached the front wall and the chamber settled; of the
        SPH frame's chamber unless `geometry` (the RANS chamber's) is given."""
        g = geometry or self.chamber()
        t0 = (RAMP_PERIODS + SETTLE_PERIODS) * self.period + g.x_front_outer / group_velocity(self.period, g.depth)
        return t0, t0 + self.analysis_periods * self.period

    def rans_window(self) -> tuple[float, float]:
        return self.window(self.rans_chamber())

    @property
    def end_time(self) -> float:
        return round(self.window()[1] + 0.5, 2)

    @property
    def rans_end_time(self) -> float:
        return round(self.rans_window()[1] + 0.5, 2)


def coupled_chamber_scene(spec: ChamberSpec) -> dict:
    """The coupled scene: the standalone SPH chamber with its paddle driven by the far field at the paddle's
    x, and the far-field tables (incident-only flume, sampling the front wall's seaward face too)."""
    g = spec.chamber()
    scene = standalone_scene(g, spec.height, spec.period, dp=spec.dp)
    scene["scene"].update(type="coupled", name=f"owc_coupled_H{spec.height:g}_T{spec.period:g}_dp{spec.dp:g}")
    scene["time"]["end"] = spec.end_time
    scene["output"]["snapshot_interval"] = spec.period / 2  # for the report's particle plots
    paddle = next(w for w in scene["wall"] if w["name"] == "paddle")
    paddle["motion"] = {"type": "piston", "theory": "coupled", "coupling_mode": spec.mode, "depth": g.depth,
                        "absorption": "long_wave", "drift_fraction": 0.05, "drift_periods": 1}
    if spec.mode == "profile":
        del paddle["layers"]  # the solver's default for a layered paddle: thicker than the kernel's reach
    scene["far_field"] = {
        "wave": {"depth": g.depth, "height": spec.height, "period": spec.period, "theory": "auto", "ramp_periods": RAMP_PERIODS},
        "flume": {"x_c": paddle["max"][0], "gauges": {"incident_front": g.x_front_outer}},
        "resolution": {"dp": spec.far_field_dp},
        "numerics": {"time_scheme": "CrankNicolson"},
        # the study reports the far field's incident height at the wall in every row (H_incident_far_field)
        # and K is measured against it: a far-field check outside its tolerance is reported, not fatal
        "checks": {"min_periods": 1, "accept": ["incident_height", "reflection", "mean_flux"]},
    }
    return scene


@dataclass(frozen=True)
class ModelSeries:
    """A model's chamber series on its own sample times (forces horizontal, N/m)."""
    t: np.ndarray
    eta_in: np.ndarray
    eta_out: np.ndarray
    eta_reflection: list[np.ndarray]
    x_reflection: list[float]
    force_front: np.ndarray
    force_back: np.ndarray
    overtopping: np.ndarray | None = None  # volume over the front wall's top since t = 0 (m^3/m); None: no gauge


def _sph_series(gauges_h5: Path, g: ChamberGeometry) -> ModelSeries:
    with h5py.File(gauges_h5, "r") as f:
        def series(name: str) -> np.ndarray:
            return f[name]["value"][()]
        return ModelSeries(t=f["eta_in"]["t"][()], eta_in=series("eta_in"), eta_out=series("eta_out"),
                           eta_reflection=[series(f"eta_r{i}") for i in (1, 2, 3)],
                           x_reflection=[g.gauges[f"eta_r{i}"] for i in (1, 2, 3)],
                           force_front=series("force_front_wall"), force_back=series("force_back_wall"),
                           overtopping=series("overtopping_front_wall") if "overtopping_front_wall" in f else None)


def _finite(t: np.ndarray, eta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    ok = np.isfinite(eta)
    return t[ok], eta[ok]


def period_fits(t: np.ndarray, eta: np.ndarray, period: float, start: float, n: int) -> list[HarmonicFit]:
    """Harmonic fits of each of n whole periods from `start` (non-finite samples dropped)."""
    t, eta = _finite(t, eta)
    starts = [start + i * period for i in range(n)]
    return [fit_harmonics(t, eta, period, window=(t0, t0 + period)) for t0 in starts]


def _per_period(s: ModelSeries, incident_t: np.ndarray, incident_eta: np.ndarray, period: float,
                window: tuple[float, float]) -> tuple[list[float], list[float]]:
    """K and phi_deg from the first-harmonic fits of each whole period of the (already whole-period) analysis
    window: the scatter a model's K and phase have over its own window, which a difference between models is read
    against."""
    n = int(round((window[1] - window[0]) / period))
    pairs = list(zip(period_fits(s.t, s.eta_in, period, window[0], n),
                     period_fits(incident_t, incident_eta, period, window[0], n)))
    return ([inside.height / inc.height for inside, inc in pairs],
            [phase_lag_from_fits(inc, inside) for inside, inc in pairs])


def chamber_metrics(s: ModelSeries, incident_t: np.ndarray, incident_eta: np.ndarray, period: float,
                    geometry: ChamberGeometry, window: tuple[float, float]) -> dict[str, Any]:
    depth = geometry.depth
    inc = fit_harmonics(incident_t, incident_eta, period, window=window)
    inside = fit_harmonics(*_finite(s.t, s.eta_in), period, window=inc.window)
    out = fit_harmonics(*_finite(s.t, s.eta_out), period, window=inc.window)
    zc_in = zero_crossing_heights(*_finite(s.t, s.eta_in), period, window=inc.window)
    zc_inc = zero_crossing_heights(incident_t, incident_eta, period, window=inc.window)
    sep = separate_mansard_funke(s.t, [np.nan_to_num(e) for e in s.eta_reflection], s.x_reflection, depth,
                                 period, window=inc.window)
    a_inc = float(inc.amplitudes[0])
    K = inside.height / inc.height
    k_periods, phi_periods = _per_period(s, incident_t, incident_eta, period, inc.window)
    # Wall-force peaks of the signal low-passed at 4/T (zero phase): the SPH wall force carries the weakly
    # compressible model's acoustic noise, several times the wave load; raw peaks are kept beside them.
    peaks: dict[str, Any] = {}
    timed: dict[str, float] = {}
    for name, f in (("force_front", s.force_front), ("force_back", s.force_back)):
        tf, ff = _finite(s.t, f)
        tu, lp = lowpass_zero_phase(tf, ff, 4.0 / period)
        sel, sel_u = (tf >= inc.window[0]) & (tf <= inc.window[1]), (tu >= inc.window[0]) & (tu <= inc.window[1])
        peaks.update({f"{name}_max": float(lp[sel_u].max()), f"{name}_min": float(lp[sel_u].min()),
                      f"{name}_raw_max": float(ff[sel].max()), f"{name}_raw_min": float(ff[sel].min())})
        # their distribution: the low-passed peak of each whole period of the (whole-period) window, one per
        # wave of a regular sea; the periods share their edges and the last one ends on the window's end
        n = int(round((inc.window[1] - inc.window[0]) / period))
        which = np.minimum(((tu[sel_u] - inc.window[0]) // period).astype(int), n - 1)
        peaks[f"{name}_per_wave_max"] = [float(lp[sel_u][which == i].max()) for i in range(n) if np.any(which == i)]
        timed[f"{name}_max_time_s"] = float(tu[sel_u][np.argmax(lp[sel_u])])
    overtopping: dict[str, float] = {}
    if s.overtopping is not None:  # the volume gone over the front wall in the window, its mean rate, the run's total
        over = np.interp(inc.window, s.t, s.overtopping)
        overtopping = {"overtopping_m3_per_m": float(over[1] - over[0]),
                       "overtopping_q_m2_per_s": float((over[1] - over[0]) / (inc.window[1] - inc.window[0])),
                       "overtopping_total_m3_per_m": float(s.overtopping[-1])}
    return {
        "K": K,
        "K_zero_crossing": zc_in.H_mean / zc_inc.H_mean,
        # is the window steady? K of each whole period in it (phi_deg too, below), their spread relative to K
        "K_per_period": k_periods,
        "K_period_spread": (max(k_periods) - min(k_periods)) / K,
        "phi_deg": phase_lag_from_fits(inc, inside),
        "phi_deg_per_period": phi_periods,
        "phi_out_in_deg": phase_lag_from_fits(out, inside),
        "phi_out_in_well_conditioned": bool(out.amplitudes[0] >= ILL_CONDITIONED * a_inc),
        "eta_out_over_incident": float(out.amplitudes[0] / a_inc),
        "H_incident_far_field": inc.height,
        "H_incident_separated": sep.H_incident,
        "K_separated": inside.height / sep.H_incident,
        # the lag behind the separated incident wave, carried (linear k, as separated) to the wall's face; over
        # the long RANS flume it parts from the far field's (T = 5 s: their incident phases at the wall 41.0
        # degrees apart at 7 L, 13.5 in the SPH's 2 L; tools/chamber_k_diagnostics.py phase-reference 5)
        "phi_deg_separated": float(wrap_phase_deg(np.degrees(inside.phases[0])
                                                  - sep.incident_phase_deg_at(geometry.x_front_outer))),
        "reflection": sep.Kr,
        "mean_eta_in": float(inside.mean),
        "window": list(inc.window),
        **{f"{k}_N_per_m": v for k, v in peaks.items()},
        **timed,
        **overtopping,
    }


def _incident(coupling: Path) -> tuple[np.ndarray, np.ndarray]:
    with h5py.File(coupling, "r") as f:
        return f["t"][()], f["gauges"]["incident_front"]["eta"][()]


def rans_case(spec: ChamberSpec, ranks: int = 1, inlet_height: float | None = None) -> ChamberCase:
    """The RANS chamber of `spec`: its long flume (`ChamberSpec.rans_chamber`), run to the end of its own window,
    with its incident-only far field's cells per wavelength where those are more than the chamber's own 60: the
    far field's rule for a steep wave to keep its height over the flume (122 / 82 / 62 per L at T = 4 / 5 / 6 s;
    at T = 5 s the RANS K went from 0.379 at 60 per L to 0.402). An `inlet_height` (`_rans_incident`) changes only
    the wave the inlet makes: the mesh and the wave theory stay those of H."""
    cells_per_wavelength = max(ChamberCase.cells_per_wavelength,
                               far_field_plan(rans_far_field_scene(spec)).cells_per_wavelength)
    return foam_case_config(spec.rans_chamber(), spec.height, spec.period, cells_per_height=spec.rans_cells_per_height,
                            cells_per_wavelength=cells_per_wavelength, mesh_level=spec.rans_mesh_level,
                            inlet_height=None if inlet_height == spec.height else inlet_height,
                            end_periods=spec.rans_end_time / spec.period, ramp_periods=RAMP_PERIODS,
                            numerics=replace(DEFAULT_NUMERICS, time_scheme=spec.rans_time_scheme, ranks=ranks))


def rans_far_field_scene(spec: ChamberSpec, inlet_height: float | None = None) -> dict:
    """The incident-only far field of the RANS chamber: the SPH's far field (the same wave, mesh rule and checks)
    with the RANS chamber's cells per H, sampled at the long flume's front-wall face and run to the RANS chamber's
    end. With an `inlet_height` other than H its inlet makes that wave with the cell sizes and the wave theory of H
    (the far field's refined band, sized by its wave height, follows the lower height)."""
    ff = copy.deepcopy(coupled_chamber_scene(spec)["far_field"])
    ff["scene"] = {"type": "far_field", "name": f"owc_rans_incident_H{spec.height:g}_T{spec.period:g}"}
    ff["flume"]["gauges"] = {"incident_front": spec.rans_chamber().x_front_outer}
    ff["time"] = {"end": spec.rans_end_time}
    # The chamber's flume on the same cells: above H = 2 m the SPH far field's (0.2 m) are finer than the chamber's.
    ff["mesh"] = {"cells_per_height": spec.rans_cells_per_height}
    if inlet_height is not None and inlet_height != spec.height:
        nominal = far_field_plan(ff)
        ff["scene"]["name"] += f"_inlet{inlet_height:.4g}"
        ff["wave"].update(height=inlet_height, theory=nominal.flume.wave.theory)
        ff["mesh"] = {"cells_per_height": nominal.cells_per_height * inlet_height / spec.height,
                      "cells_per_wavelength": nominal.cells_per_wavelength}
    return ff


def rans_far_field_folder(spec: ChamberSpec, out_dir: Path, inlet_height: float) -> Path:
    """The folder in a case's out_dir of the RANS chamber's own incident-only far field, at H or at its
    calibrated inlet height (`_rans_incident`)."""
    return out_dir / ("rans_far_field" if inlet_height == spec.height else "rans_far_field_inlet")


def _rans_incident(spec: ChamberSpec, out_dir: Path, progress: bool) -> tuple[Path, float]:
    """The coupling.h5 of the RANS chamber's incident-only far field, and the height its inlet makes. Where the
    RANS flume is the SPH's frame (same wall, same end) both are the SPH's. In a longer flume interFoam's wave
    grows on the way (T = 4 / 5 / 7 s, 6 / 7 / 8 L: 2.240 / 2.264 / 2.167 m at the wall for 2 m), so with
    `rans_calibrate_inlet` the inlet's height is scaled once by the first harmonic of the wave of H over the one
    the far field had at the wall in the RANS window, and the far field is run again at it (StokesII, whose first
    harmonic is H: at T = 5 / 7 s inlet 1.767 / 1.846 m gave 2.071 / 2.058 m at the wall, against the SPH's 2.049 /
    2.021 m). The stream-function wave's first harmonic is short of H (1.940 m for 2 m at T = 9 s, 4.143 m for
    5 m): scaled by H itself the 5 m wave's inlet was 5.727 m, for a first harmonic of 5 m at the wall."""
    if spec.rans_flume() == FLUME_WAVELENGTHS:
        return run_far_field_stage(coupled_chamber_scene(spec), out_dir / "coupled", progress)[1], spec.height
    nominal = run_far_field(rans_far_field_scene(spec), rans_far_field_folder(spec, out_dir, spec.height), progress)
    if not spec.rans_calibrate_inlet:
        return nominal, spec.height
    at_wall = fit_harmonics(*_incident(nominal), spec.period, window=spec.rans_window()).height
    theory = far_field_plan(rans_far_field_scene(spec)).flume.wave.theory
    inlet = spec.height * first_harmonic_height(theory, spec.height, spec.period, spec.chamber().depth) / at_wall
    return run_far_field(rans_far_field_scene(spec, inlet), rans_far_field_folder(spec, out_dir, inlet), progress), inlet


def run_case(spec: ChamberSpec, out_dir: Path, progress: bool = True, threads: int | None = None,
             models: tuple[str, ...] = ("sph", "rans"), rans_ranks: int = 1) -> list[dict[str, Any]]:
    """Run one case (each stage from its cache when unchanged); one results row per model. Each model is measured
    against the incident-only far field at its own front wall: the SPH's drives its paddle too, the RANS chamber's
    flume is longer. The RANS chamber runs on `rans_ranks` MPI ranks (decomposePar, `interFoam -parallel`): a run
    option, not part of the spec, though its cache entry is its own (the decomposed solve differs at round-off)."""
    rows: list[dict[str, Any]] = []
    base = {"T": spec.period, "H": spec.height}
    t0 = time.perf_counter()
    if "sph" in models:
        g = spec.chamber()
        stages = run_stages(coupled_chamber_scene(spec), out_dir / "coupled", progress, threads)
        t_inc, eta_inc = _incident(stages.coupling)
        s = _sph_series(stages.sph_dir / "gauges.h5", g)
        rows.append({"model": "sph", **base, "dp": spec.dp, "mode": spec.mode, "status": "ok",
                     "particles": stages.sph_summary["particles"], "wall_time_s": stages.sph_summary["wall_time_s"],
                     "run_dir": str(stages.sph_dir),
                     **chamber_metrics(s, t_inc, eta_inc, spec.period, g, spec.window())})
    if "rans" in models:
        g = spec.rans_chamber()
        incident, inlet_height = _rans_incident(spec, out_dir, progress)
        t_inc, eta_inc = _incident(incident)
        case = rans_case(spec, rans_ranks, inlet_height)
        r = run_owc_rans(case, progress=progress)
        s = ModelSeries(t=r.t, eta_in=r.eta_in, eta_out=r.eta_out, eta_reflection=list(r.eta_reflection),
                        x_reflection=list(r.x_reflection), force_front=r.force_front, force_back=r.force_back,
                        overtopping=r.overtopping)
        rows.append({"model": "rans", **base, "cells": r.cells, "cell_size_m": case.dz_band, "ranks": rans_ranks,
                     "mesh_level": spec.rans_mesh_level,
                     "time_scheme": spec.rans_time_scheme,
                     "cells_per_height": spec.rans_cells_per_height, "flume_wavelengths": spec.rans_flume(),
                     "inlet_height": inlet_height,
                     "status": "ok", "wall_time_s": r.wall_time_s,
                     "run_dir": str(r.run_dir), **chamber_metrics(s, t_inc, eta_inc, spec.period, g, spec.rans_window())})
    for row in rows:
        row["spec"] = asdict(spec)
        row["case_wall_s"] = time.perf_counter() - t0
    return rows


def spec_with(spec: ChamberSpec, **changes: Any) -> ChamberSpec:
    return ChamberSpec(**{**asdict(spec), **copy.deepcopy(changes)})
