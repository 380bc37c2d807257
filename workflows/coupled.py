"""Coupled scene: incident-only far field -> coupling.h5 -> SPH near field -> SPH against RANS at the same x.

A coupled scene (`[scene] type = "coupled"`) is an SPH scene whose paddle has `theory = "coupled"`, plus a
`[far_field]` table holding a far-field scene (the tables of scenes/far_field.toml). The workflow fills
in what joins them: the far field runs to the scene's `time.end` with a mesh from its `resolution.dp`
(unless `[far_field]` sets its own), samples every SPH elevation gauge at the same distance from the
coupling section under the gauge's own name, and the paddle gets the coupling file and section.

Each stage is cached by its inputs: the far field by `far_field.case_hash`, the SPH run by the hash of
its resolved scene, the coupling data it reads and the solver binary. A second run of the same scene
does no work; changing an SPH-only value reruns only the SPH stage.

`motion.energy_calibration = true` (either mode, a regular far field) makes the SPH stage a short series of runs
that sets the paddle's `signal_gain` so that the power the paddle puts into the water matches the far field's
energy flux through the coupling section: that of the stream-function wave (Rienecker & Fenton 1981) with
the far field's first harmonic at x_c. The first-order transfer kh/m1 matches the linear kinematics; a steep
wave carries more flux than the linear flux of its first harmonic (1.137 times at H = 2 m, T = 4 s, h = 10 m).
"""
from __future__ import annotations

import copy
import hashlib
import json
import os
import shutil
import subprocess
from dataclasses import dataclass
from pathlib import Path

import h5py
import numpy as np
import tomli_w

from .analysis import fit_harmonics, group_velocity, phase_lag_from_fits, piston_m1, wavenumber, wrap_phase_deg
from .analysis.stream_function_rienecker_fenton1981 import with_first_harmonic
from .far_field import run_far_field
from .far_field_scene import FarFieldPlan, SceneError, plan
from .sph_run import SphResult, SphRunError, run_sph_cached
from .toolchain import find_sph

__all__ = ["CoupledPlan", "CoupledStages", "GaugeComparison", "compare", "far_field_energy_flux", "paddle_log",
           "paddle_power", "plan_coupled", "power_into_water", "run_coupled", "run_stages"]


@dataclass(frozen=True)
class CoupledPlan:
    name: str
    far_field_scene: dict       # a complete far-field scene (gauges added)
    sph_scene: dict             # the SPH scene, without the coupling file (filled in once it exists)
    paddle: int                 # index of the coupled [[wall]]
    face_x: float               # x of the paddle face at rest (SPH frame): the coupling section
    x_c: float                  # coupling section in the far-field frame (requested)
    gauges: dict[str, float]    # SPH elevation gauges: name -> x in the SPH frame
    depth: float
    height: float
    period: float
    ramp_time: float            # the far field's generation ramp (s)
    mode: str
    energy_calibration: bool    # set the paddle's signal_gain from its power against the far field's flux


def _coupled_wall(scene: dict, source: str) -> int:
    walls = scene.get("wall", [])
    idx = [i for i, w in enumerate(walls) if w.get("motion", {}).get("theory") == "coupled"]
    if len(idx) != 1:
        raise SceneError(f"{source}: a coupled scene needs exactly one [[wall]] with motion.theory = \"coupled\" "
                         f"(the paddle the far field drives); found {len(idx)}")
    return idx[0]


def _far_field_plan(ff: dict, source: str) -> FarFieldPlan:
    try:
        return plan(ff)
    except SceneError as exc:  # its keys are the far_field tables' own: say where they are
        raise SceneError(f"{source}: in the [far_field] tables: {exc}") from None


def plan_coupled(scene: dict, source: str = "scene") -> CoupledPlan:
    """Split a coupled scene into its far-field and SPH parts; raise SceneError naming the first bad key."""
    scene = copy.deepcopy(scene)
    ff = scene.pop("far_field", None)
    if not isinstance(ff, dict):
        raise SceneError(f"{source}: a coupled scene needs a [far_field] table (the tables of scenes/far_field.toml)")
    scene.get("scene", {}).pop("type", None)
    paddle = _coupled_wall(scene, source)
    motion = scene["wall"][paddle]["motion"]
    for key in ("coupling_file", "coupling_x", "signal_gain"):
        if key in motion:
            raise SceneError(f"{source}: wall[{paddle}].motion.{key} is set by the coupled workflow; remove it")
    calibrate = motion.pop("energy_calibration", False)
    if not isinstance(calibrate, bool):
        raise SceneError(f"{source}: wall[{paddle}].motion.energy_calibration = {calibrate!r}: expected true or false")
    if calibrate and ff.get("wave", {}).get("theory") == "irregular":
        raise SceneError(f"{source}: wall[{paddle}].motion.energy_calibration needs a regular far-field wave; "
                         f"far_field.wave.theory is \"irregular\"")
    ff = copy.deepcopy(ff)
    ff.setdefault("scene", {}).update(type="far_field", name=f"{scene.get('scene', {}).get('name', 'coupled')}_far_field")
    wave = ff.get("wave", {})
    if motion.get("depth") != wave.get("depth"):
        raise SceneError(f"{source}: wall[{paddle}].motion.depth = {motion.get('depth')} differs from "
                         f"far_field.wave.depth = {wave.get('depth')}: the two models share the still-water depth")
    try:
        end = float(scene["time"]["end"])
        dp = float(scene["resolution"]["dp"])
    except (KeyError, TypeError, ValueError):
        raise SceneError(f"{source}: time.end and resolution.dp are required numbers") from None
    # The far field runs two samples (T/25) past the SPH end, so that coupling.h5 covers it (a period that is
    # not a number is left for the far field's reader to name).
    period = wave.get("period")
    ff.setdefault("time", {})["end"] = end + (period / 25 if isinstance(period, (int, float)) else 0.0)
    ff.setdefault("resolution", {}).setdefault("dp", dp)
    first = _far_field_plan(ff, source)  # resolves x_c ("auto" is one wavelength) and checks the far-field tables
    x_c = first.flume.x_c
    face_x = float(scene["wall"][paddle].get("max", [0.0])[0])
    gauges = {str(g["name"]): float(g["x"]) for g in scene.get("gauge", []) if g.get("kind") == "elevation"}
    flume = ff.setdefault("flume", {})
    extra = dict(flume.get("gauges", {}))
    for name, x in gauges.items():
        if name in extra:
            raise SceneError(f"{source}: far_field.flume.gauges.{name} clashes with the SPH gauge of that name, "
                             f"which the workflow samples in the far field itself")
        extra[name] = x_c + (x - face_x)
    flume.update(x_c=x_c, gauges=extra)
    p = _far_field_plan(ff, source)
    return CoupledPlan(name=str(scene.get("scene", {}).get("name", "coupled")), far_field_scene=ff, sph_scene=scene,
                       paddle=paddle, face_x=face_x, x_c=x_c, gauges=gauges, depth=p.flume.wave.depth,
                       height=p.flume.wave.height, period=p.flume.wave.period, ramp_time=p.flume.wave.ramp_time,
                       mode=str(motion.get("coupling_mode", "flux_piston")), energy_calibration=calibrate)


def standalone_sph_scene(p: CoupledPlan, theory: str = "biesel", height: float | None = None) -> dict:
    """A copy of the SPH part with the coupled paddle as a piston of its own (`theory`) making the far
    field's wave (or one of `height`), its other motion keys (absorption, drift) kept."""
    scene = copy.deepcopy(p.sph_scene)
    motion = scene["wall"][p.paddle]["motion"]
    for key in ("coupling_mode", "transfer_correction", "signal_gain", "profile_linear_band"):
        motion.pop(key, None)
    motion.update(theory=theory, height=p.height if height is None else height, period=p.period)
    return scene


def _check_sph_scene(p: CoupledPlan, work: Path) -> None:
    """`sph check` on the SPH part with the paddle as a Biesel piston of the same wave: every SPH error
    is reported before the far field runs (the coupled keys are checked once the file exists)."""
    scene = standalone_sph_scene(p)
    work.mkdir(parents=True, exist_ok=True)
    path = work / "sph_check.toml"
    path.write_text(tomli_w.dumps(scene))
    proc = subprocess.run([str(find_sph()), "check", str(path)], capture_output=True, text=True)
    path.unlink()
    if proc.returncode != 0:
        raise SceneError(proc.stderr.strip().replace(str(path), "scene (SPH part)"))


def _coupling_digest(path: Path) -> str:
    """Hash of what the SPH stage reads from coupling.h5 (its arrays and metadata, not HDF5 byte layout)."""
    h = hashlib.sha256()
    with h5py.File(path, "r") as f:
        for name in ("t", "z", "u", "alpha", "eta", "Q"):
            h.update(np.ascontiguousarray(f[name][()]).tobytes())
        for key in ("depth", "x_c", "x_c_requested", "wave_height", "wave_period", "wavelength",
                    "sample_interval", "cells_per_wavelength"):
            h.update(f"{key}={f.attrs[key]!r}".encode())
    return h.hexdigest()


def _sph_stage(p: CoupledPlan, coupling: Path, threads: int | None,
               gain: float = 1.0) -> tuple[Path, SphResult | None]:
    """The SPH run folder (cached): scene.toml and coupling.h5 beside the solver's outputs."""
    scene = copy.deepcopy(p.sph_scene)
    scene["wall"][p.paddle]["motion"].update(coupling_file="coupling.h5", coupling_x=p.x_c)
    if gain != 1.0:
        scene["wall"][p.paddle]["motion"]["signal_gain"] = gain
    return run_sph_cached(scene, {"coupling.h5": (coupling, _coupling_digest(coupling))}, threads=threads)


CALIBRATION_TOLERANCE = 0.02  # |paddle power / far-field flux - 1| accepted: about the run-to-run noise of the power
CALIBRATION_RUNS = 4          # at most; the last run is the stage's result either way


def far_field_energy_flux(p: CoupledPlan, coupling: Path) -> tuple[float, float]:
    """(a1, F): the far field's first harmonic at x_c (m, over its checks' window) and the mean energy flux (W/m)
    of the stream-function wave with that a1 at the far field's period and depth."""
    with h5py.File(coupling, "r") as f:
        if "eta_x_c_first_harmonic_height" not in f["checks"].attrs or not p.period > 0:
            raise SceneError(f"energy_calibration: {coupling} has no first harmonic at x_c; the calibration needs a "
                             f"regular far-field wave")
        a1 = 0.5 * float(f["checks"].attrs["eta_x_c_first_harmonic_height"])
    return a1, with_first_harmonic(a1, p.period, p.depth).energy_flux()


def paddle_log(f: h5py.File) -> h5py.Group:
    """The paddle's log in an open gauges.h5 (the solver writes one per wave-maker; a coupled scene has one)."""
    return next(g for g in f.values() if g.attrs.get("kind") == "paddle")


def paddle_power(p: CoupledPlan, gauges_h5: Path) -> tuple[float, tuple[float, float]]:
    """Mean power the paddle puts into the water (W/m, `power_into_water`) over the whole periods from when the
    far field's wave has settled at x_c to the run's end."""
    with h5py.File(gauges_h5, "r") as f:
        paddle = paddle_log(f)
        t, force, velocity = paddle["t"][()], paddle["layer_force"][()], paddle["layer_velocity"][()]
    t0, t1 = _settled_from(p, p.x_c), t[-1]
    periods = int((t1 - t0) // p.period)
    if periods < 2:
        raise SceneError(f"energy_calibration: under two settled periods at the paddle between t = {t0:.1f} s and the "
                         f"end {t1:.1f} s; raise time.end")
    window = (t1 - periods * p.period, t1)
    return power_into_water(t, force, velocity, window), window


def power_into_water(t: np.ndarray, layer_force: np.ndarray, layer_velocity: np.ndarray,
                     window: tuple[float, float]) -> float:
    """-sum_b <F_b' u_b'> over the window (W/m): for each body of the paddle (a column of the paddle log's
    layer_force and layer_velocity: one, or a layered paddle's rows) the fluid's force on it and its velocity,
    each less its mean there, so that a slow drift of the paddle against the hydrostatic thrust does not bias it."""
    sel = (t >= window[0]) & (t <= window[1])
    f, u = layer_force[sel], layer_velocity[sel]
    return -float(np.sum(np.mean((f - f.mean(axis=0)) * (u - u.mean(axis=0)), axis=0)))


def _calibrated_sph_stage(p: CoupledPlan, coupling: Path, threads: int | None) -> tuple[Path, SphResult | None, dict]:
    """SPH runs at signal gains g_0 = 1, g_1 = g_0 F/P_0, then secant steps in log P against log g, until the
    paddle's power P is within CALIBRATION_TOLERANCE of the far field's flux F; each run is cached. The power grows
    about linearly with the gain, not as its square (the absorber, whose target is unchanged, takes back part of the
    added stroke): exponents 0.90 to 1.03 were measured at T = 4 and 7 s in both modes (0.56 at T = 7 s with a
    3-column layered paddle that let fluid through)."""
    a1, target = far_field_energy_flux(p, coupling)
    gains: list[float] = []
    powers: list[float] = []
    gain = 1.0
    for _ in range(CALIBRATION_RUNS):
        sph_dir, result = _sph_stage(p, coupling, threads, gain)
        if json.loads((sph_dir / "summary.json").read_text()).get("status") != "ok":
            break
        power, window = paddle_power(p, sph_dir / "gauges.h5")
        gains.append(gain)
        powers.append(power)
        if abs(power / target - 1) <= CALIBRATION_TOLERANCE or power <= 0:
            break
        exponent = 1.0
        if len(gains) > 1 and gains[-1] != gains[-2] and powers[-2] > 0:
            exponent = float(np.clip(np.log(powers[-1] / powers[-2]) / np.log(gains[-1] / gains[-2]), 0.5, 4.0))
        gain = float(np.clip(gain * (target / power) ** (1 / exponent), 0.5, 2.0))
    calibration = {"far_field_a1_x_c_m": a1, "target_flux_W_per_m": target, "gains": gains, "powers_W_per_m": powers,
                   "signal_gain": gains[-1] if gains else gain,
                   "power_over_target": powers[-1] / target if powers else None,
                   "converged": bool(powers) and abs(powers[-1] / target - 1) <= CALIBRATION_TOLERANCE,
                   "window": list(window) if powers else None}
    return sph_dir, result, calibration


@dataclass(frozen=True)
class GaugeComparison:
    name: str
    x_sph: float               # from the coupling section (SPH frame, relative to the paddle face)
    x_far_field: float         # where the far field sampled it: the cell centre nearest x_c + x_sph
    amplitude_sph: float       # first-harmonic amplitude a1 (m)
    amplitude_rans: float
    amplitude_ratio: float     # SPH / RANS
    phase_diff_deg: float      # SPH lag behind RANS at the same x, wrapped to (-180, 180]
    mean_sph: float            # mean level over the window (m, relative to still water)
    window: tuple[float, float]


def _settled_from(p: CoupledPlan, x_ff: float) -> float:
    """When the far field's ramped wave has passed x (from its inlet) and one more period."""
    return p.ramp_time + x_ff / group_velocity(p.period, p.depth) + p.period


def compare(p: CoupledPlan, coupling: Path, gauges_h5: Path) -> dict:
    """SPH against the far field at every SPH elevation gauge, the paddle's drift and the SPH mean level."""
    rows: list[GaugeComparison] = []
    k = float(wavenumber(2 * np.pi / p.period, p.depth))
    with h5py.File(coupling, "r") as fc, h5py.File(gauges_h5, "r") as fs:
        t_ff = fc["t"][()]
        x_c = float(fc.attrs["x_c"])  # the sampled section (a cell centre): where the SPH paddle face is
        for name, x in sorted(p.gauges.items(), key=lambda kv: kv[1]):
            g_ff = fc["gauges"][name]
            x_ff = float(g_ff.attrs["x"])
            t_s, eta_s = fs[name]["t"][()], fs[name]["value"][()]
            t0, t1 = _settled_from(p, x_ff), min(t_s[-1], t_ff[-1])
            if t1 - t0 < 2 * p.period:
                raise SceneError(f"gauge {name}: under two settled periods between t = {t0:.1f} s and the end "
                                 f"{t1:.1f} s; raise time.end")
            ok = np.isfinite(eta_s)
            fs_fit = fit_harmonics(t_s[ok], eta_s[ok], p.period, window=(t0, t1))
            ff_fit = fit_harmonics(t_ff, g_ff["eta"][()], p.period, window=fs_fit.window)
            # The far-field gauge is the nearest cell centre: its phase is carried over the remaining
            # distance to the SPH gauge's x with the linear wavenumber (at most half a cell).
            shift = np.degrees(k * (x_c + (x - p.face_x) - x_ff))
            rows.append(GaugeComparison(
                name=name, x_sph=x - p.face_x, x_far_field=x_ff, amplitude_sph=float(fs_fit.amplitudes[0]),
                amplitude_rans=float(ff_fit.amplitudes[0]),
                amplitude_ratio=float(fs_fit.amplitudes[0] / ff_fit.amplitudes[0]),
                phase_diff_deg=float(wrap_phase_deg(phase_lag_from_fits(ff_fit, fs_fit) - shift)),
                mean_sph=float(fs_fit.mean), window=fs_fit.window))
        paddle = paddle_log(fs)
        t_p, x_p = paddle["t"][()], paddle["value"][()]
        lo, hi = rows[0].window[0], rows[-1].window[1]
        sel = (t_p >= lo) & (t_p <= hi)
        stroke = p.height / piston_m1(p.period, p.depth)
        paddle_mean = float(np.mean(x_p[sel]))
    return {"x_c": x_c, "gauges": [r.__dict__ for r in rows], "paddle_mean_m": paddle_mean, "stroke_m": float(stroke),
            "paddle_mean_over_stroke": paddle_mean / float(stroke),
            "mean_level_change_over_depth": max(abs(r.mean_sph) for r in rows) / p.depth}


def _link(link: Path, target: Path) -> None:
    if link.is_symlink() or link.is_file():
        link.unlink()
    elif link.is_dir():
        shutil.rmtree(link)
    link.symlink_to(target, target_is_directory=True)


@dataclass(frozen=True)
class CoupledStages:
    plan: CoupledPlan
    far_field_dir: Path
    coupling: Path
    sph_dir: Path
    sph_summary: dict
    sph_cached: bool
    calibration: dict | None  # energy_calibration's gains and powers (None: not asked for)


def run_far_field_stage(scene: dict, out_dir: Path, progress: bool, source: str = "scene") -> tuple[CoupledPlan, Path]:
    """The far-field stage alone (from its cache when unchanged) into out_dir/far_field; returns the plan and
    its coupling.h5. The SPH scene is checked first, so that a bad scene fails before the far field runs."""
    p = plan_coupled(scene, source)
    out_dir.mkdir(parents=True, exist_ok=True)
    _check_sph_scene(p, out_dir)
    ff_dir = out_dir / "far_field"
    run_far_field(p.far_field_scene, ff_dir, progress=progress)
    return p, ff_dir / "coupling.h5"


def run_stages(scene: dict, out_dir: Path, progress: bool, threads: int | None = None,
               source: str = "scene") -> CoupledStages:
    """Far field, then the SPH near field, each from its cache when its inputs are unchanged; the stage
    folders are out_dir/far_field and out_dir/near_field (a link into the cache)."""
    p, coupling = run_far_field_stage(scene, out_dir, progress, source)
    ff_dir = coupling.parent
    calibration = None
    if p.energy_calibration:
        sph_dir, result, calibration = _calibrated_sph_stage(p, coupling, threads)
    else:
        sph_dir, result = _sph_stage(p, coupling, threads)
    _link(out_dir / "near_field", sph_dir)
    summary = json.loads((sph_dir / "summary.json").read_text())
    if summary.get("status") != "ok":
        raise SphRunError(f"SPH near field stopped: {summary.get('status')} (run folder {sph_dir})")
    return CoupledStages(plan=p, far_field_dir=ff_dir, coupling=coupling, sph_dir=sph_dir, sph_summary=summary,
                         sph_cached=result is None, calibration=calibration)


def write_json(path: Path, data: dict) -> Path:
    """Written under a temporary name and renamed, so a reader never sees half a file."""
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    tmp.write_text(json.dumps(data, indent=1, default=str))
    tmp.rename(path)
    return path


def run_coupled(scene: dict, out_dir: Path, progress: bool, threads: int | None = None,
                source: str = "scene") -> Path:
    """A coupled flume: the stages, then SPH against the far field at its gauges; returns results.json."""
    st = run_stages(scene, out_dir, progress, threads, source)
    p, summary = st.plan, st.sph_summary
    results = {"scene": p.name, "mode": p.mode, "wave": {"H": p.height, "T": p.period, "depth": p.depth},
               "far_field": str(st.far_field_dir), "near_field": str(st.sph_dir),
               "sph_cached": st.sph_cached, "energy_calibration": st.calibration,
               "sph_summary": {k: summary.get(k) for k in ("status", "particles", "steps", "sim_time_s",
                                                           "wall_time_s", "particle_steps_per_s", "threads")},
               **compare(p, st.coupling, st.sph_dir / "gauges.h5")}
    return write_json(out_dir / "results.json", results)
