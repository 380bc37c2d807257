"""Far-field scene: the keys a `type = "far_field"` scene may hold, their checks, and the flume they describe."""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable

from foam_cases.wave_flume import (FlumeConfig, MeshSpec, Numerics, Spectrum, Wave, choose_theory,
                                   group_velocity, stokes_wavenumber, wavelength, wavenumber)
from foam_cases.wave_flume.theory import IRREGULAR_THEORY, REGULAR_THEORIES
from foam_cases.memory import mesh_memory_problem
from .analysis.stream_function_rienecker_fenton1981 import solve as solve_stream_function
from coupling.checks import CheckLimits

CHECK_NAMES = ("sampling_interval", "time_coverage", "incident_height", "reflection", "mean_flux")
# Below these the interFoam wave decays or breaks up numerically: the mesh does not resolve the wave.
MIN_CELLS_PER_HEIGHT = 4.0
MIN_CELLS_PER_WAVELENGTH = 20.0
# At dp the far field uses H/(2 dp) cells per wave height in the free-surface band and six times as
# many per wavelength (dp = H/20 gives the 10 per H and 60 per L measured to hold the wave).
DP_TO_DZ = 2.0
CELLS_PER_WAVELENGTH_PER_HEIGHT = 6.0
# ... up to this steepness. A steeper wave needs more cells per wavelength at the same cells per H.
# Measured at H/L = 0.081 (h = 10 m, H = 2 m, T = 4 s; 10 per H, CrankNicolson 0.9, maxCo 0.3, ~390
# steps per T; first-harmonic height averaged over gauges at 0.5-0.7 L / 0.9-1.1 L / 1.5-1.9 L):
#    60 per L: 1.986 / 1.950 / 1.891 m (the inlet generates ~4 % too little, then ~4 % loss per L)
#    90 per L: 2.071 / 2.015 / 1.959 m
#   120 per L: 2.064 / 2.023 / 1.989 m (converged to 0.4 % at x_c = 1 L against 90 per L)
# At H/L = 0.033 (T = 7 s) and 0.018 (T = 12 s) 60 per L hold the height at x_c within 1 %. So `auto`
# raises the cells per wavelength in proportion to H/L above this steepness (T = 4 s: 122 per L),
# leaving milder waves' meshes and costs as they were.
STEEPNESS_REFERENCE = 0.04
GENERATION_REGION = 0.5     # wavelengths next to the inlet where the imposed profile adjusts
REFLECTION_GAUGES = (0.0, 0.1, 0.25)  # wavelengths after x_c (Mansard & Funke: x12 = L/10, L/6 < x13 < L/3)


class SceneError(ValueError):
    """A far-field scene value is missing, of the wrong type or outside what is valid."""


def _number(v: Any) -> bool:
    """A finite number: TOML's inf and nan are numbers that no flume has."""
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _positive(v: Any) -> bool:
    return _number(v) and v > 0


def _auto_or_positive(v: Any) -> bool:
    return v == "auto" or _positive(v)


def _fraction(v: Any) -> bool:
    return _number(v) and 0 < v < 1


@dataclass(frozen=True)
class Key:
    default: Any
    valid: Callable[[Any], bool]
    expected: str


_REQUIRED = object()
SCHEMA: dict[str, dict[str, Key]] = {
    "scene": {"type": Key(_REQUIRED, lambda v: v == "far_field", '"far_field"'),
              "name": Key("far_field", lambda v: isinstance(v, str) and v != "", "a non-empty string"),
              "description": Key("", lambda v: isinstance(v, str), "a string")},
    "wave": {"depth": Key(_REQUIRED, _positive, "a depth in m > 0"),
             "height": Key(_REQUIRED, _positive, "a wave height in m > 0"),
             "period": Key(_REQUIRED, _positive, "a wave period in s > 0"),
             "theory": Key("auto", lambda v: v in ("auto", *REGULAR_THEORIES, "irregular"),
                           f'one of "auto", {", ".join(map(repr, REGULAR_THEORIES))}, "irregular"'),
             "ramp_periods": Key(2.0, lambda v: _number(v) and v >= 0, "a number of periods >= 0"),
             "spectrum": Key(None, lambda v: isinstance(v, dict), "a table with periods, heights, phases")},
    "flume": {"x_c": Key("auto", _auto_or_positive, '"auto" (one wavelength) or a distance from the inlet in m > 0'),
              "working_length": Key("auto", _auto_or_positive, '"auto" or a length in m > 0'),
              "beach_wavelengths": Key(2.0, lambda v: _number(v) and v >= 0, "a length in wavelengths >= 0"),
              "beach_end_cells_per_wavelength": Key(4.0, _positive, "a number > 0"),
              "gauges": Key({}, lambda v: isinstance(v, dict) and all(_positive(x) for x in v.values()),
                            "a table of gauge name = distance from the inlet in m > 0")},
    "resolution": {"dp": Key(_REQUIRED, _positive, "a particle size in m > 0")},
    "mesh": {"cells_per_wavelength": Key("auto", _auto_or_positive, '"auto" (from resolution.dp and H/L) or a number > 0'),
             "cells_per_height": Key("auto", _auto_or_positive, '"auto" (from resolution.dp) or a number > 0'),
             "vertical_grading": Key(4.0, lambda v: _number(v) and v >= 1, "bed cell / band cell height >= 1")},
    "numerics": {"time_scheme": Key("CrankNicolson", lambda v: v in ("CrankNicolson", "Euler"), '"CrankNicolson" or "Euler"'),
                 "crank_nicolson_psi": Key(0.9, lambda v: _number(v) and 0 <= v <= 1, "a number in [0, 1]"),
                 "max_co": Key(0.3, lambda v: _number(v) and 0 < v <= 1, "a Courant number in (0, 1]"),
                 "turbulence": Key("laminar", lambda v: v in ("laminar", "kOmegaSST", "kOmega"),
                                   '"laminar", "kOmegaSST" or "kOmega"'),
                 "ranks": Key(1, lambda v: isinstance(v, int) and not isinstance(v, bool) and v >= 1, "an integer >= 1")},
    "time": {"end": Key(_REQUIRED, _positive, "an end time in s > 0"),
             "sample_interval": Key("auto", _auto_or_positive, '"auto" (T/50) or an interval in s > 0')},
    "checks": {"height_tolerance": Key(0.03, _fraction, "a relative tolerance in (0, 1)"),
               "reflection_max": Key(0.05, _fraction, "a coefficient in (0, 1)"),
               "flux_tolerance": Key(0.1, _positive, "a ratio > 0"),
               "min_periods": Key(3, lambda v: isinstance(v, int) and v >= 1, "an integer >= 1"),
               "accept": Key([], lambda v: isinstance(v, list) and all(c in CHECK_NAMES for c in v),
                             f"a list of check names from {list(CHECK_NAMES)}")},
}


def resolved(scene: dict) -> dict[str, dict[str, Any]]:
    """The scene with every key present: unknown keys and bad values raise SceneError."""
    for section, values in scene.items():
        if section not in SCHEMA:
            raise SceneError(f"unknown section [{section}] in a far_field scene; valid: {', '.join(SCHEMA)}")
        if not isinstance(values, dict):
            raise SceneError(f"[{section}] must be a table of keys")
        for key in values:
            if key not in SCHEMA[section]:
                raise SceneError(f"unknown key {section}.{key}; valid keys in [{section}]: {', '.join(SCHEMA[section])}")
    out: dict[str, dict[str, Any]] = {}
    for section, keys in SCHEMA.items():
        given = scene.get(section, {})
        out[section] = {}
        for key, spec in keys.items():
            if key not in given:
                if spec.default is _REQUIRED:
                    raise SceneError(f"missing {section}.{key}: expected {spec.expected}")
                out[section][key] = spec.default
                continue
            value = given[key]
            if not spec.valid(value):
                raise SceneError(f"{section}.{key} = {value!r} is not valid: expected {spec.expected}")
            out[section][key] = float(value) if isinstance(spec.default, float) else value
    return out


def _spectrum(s: dict[str, dict[str, Any]]) -> Spectrum | None:
    if s["wave"]["theory"] != "irregular":
        if s["wave"]["spectrum"] is not None:
            raise SceneError('wave.spectrum is given but wave.theory is not "irregular": set wave.theory = "irregular" or remove it')
        return None
    spec = s["wave"]["spectrum"]
    if spec is None:
        raise SceneError('wave.theory = "irregular" needs wave.spectrum = {periods = [...], heights = [...], phases = [...]}')
    lists = {}
    for key in ("periods", "heights", "phases"):
        v = spec.get(key)
        if not isinstance(v, list) or not v or not all(_number(x) for x in v):
            raise SceneError(f"wave.spectrum.{key} must be a non-empty list of numbers")
        lists[key] = tuple(float(x) for x in v)
    if len({len(v) for v in lists.values()}) != 1:
        raise SceneError("wave.spectrum.periods, heights and phases must have the same length")
    if any(p <= 0 for p in lists["periods"]) or any(h <= 0 for h in lists["heights"]):
        raise SceneError("wave.spectrum.periods and heights must be > 0")
    return Spectrum(**lists)


@dataclass(frozen=True)
class FarFieldPlan:
    """Everything the run needs: the flume, the checks, and the derived numbers recorded with it."""
    flume: FlumeConfig
    limits: CheckLimits
    wavelength: float
    wavenumber: float             # linear dispersion (the mesh, the gauge layout, the group velocity)
    wave_wavenumber: float        # the wave's own, with Stokes amplitude dispersion: the separation uses it
    group_velocity: float
    theory_reason: str
    ursell: float
    steepness: float
    cells_per_height: float
    cells_per_wavelength: float
    reflection_gauges: tuple[str, ...]
    settled_after: float
    name: str


def plan(scene: dict) -> FarFieldPlan:
    """Validate a far-field scene and derive its flume; raises SceneError naming the key at fault."""
    s = resolved(scene)
    w, fl, m, num, tm = s["wave"], s["flume"], s["mesh"], s["numerics"], s["time"]
    depth, height, period = float(w["depth"]), float(w["height"]), float(w["period"])
    spectrum = _spectrum(s)
    if height / depth > 0.78:
        raise SceneError(f"wave.height = {height} m breaks in depth {depth} m (H/h > 0.78): lower wave.height")
    L, k, cg = wavelength(period, depth), wavenumber(period, depth), group_velocity(period, depth)
    if height / L > 0.142 * math.tanh(k * depth):
        raise SceneError(f"wave.height = {height} m is steeper than the breaking limit at wave.period = {period} s "
                         f"(H/L = {height / L:.3f} > 0.142 tanh(kh) = {0.142 * math.tanh(k * depth):.3f}): lower "
                         f"wave.height or raise wave.period")
    choice = choose_theory(height, period, depth)
    if spectrum is not None:
        theory, reason = IRREGULAR_THEORY, "scene sets an irregular spectrum"
    elif w["theory"] == "auto":
        theory, reason = choice.theory, f"auto: {choice.reason}"
    else:
        theory, reason = w["theory"], "set by the scene"
    dp = float(s["resolution"]["dp"])
    cph = height / (DP_TO_DZ * dp) if m["cells_per_height"] == "auto" else float(m["cells_per_height"])
    if m["cells_per_wavelength"] == "auto":
        cpl = CELLS_PER_WAVELENGTH_PER_HEIGHT * cph * max(1.0, (height / L) / STEEPNESS_REFERENCE)
    else:
        cpl = float(m["cells_per_wavelength"])
    origin = "from resolution.dp" if m["cells_per_height"] == "auto" else "set by the scene"
    if cph < MIN_CELLS_PER_HEIGHT:
        raise SceneError(f"mesh.cells_per_height = {cph:.2f} ({origin}) does not resolve the wave: need >= "
                         f"{MIN_CELLS_PER_HEIGHT:g} cells per H = {height} m (resolution.dp <= {height / (DP_TO_DZ * MIN_CELLS_PER_HEIGHT):.3g} m)")
    if cpl < MIN_CELLS_PER_WAVELENGTH:
        raise SceneError(f"mesh.cells_per_wavelength = {cpl:.2f} does not resolve the wave: need >= "
                         f"{MIN_CELLS_PER_WAVELENGTH:g} cells per L = {L:.2f} m")
    x_c = L if fl["x_c"] == "auto" else float(fl["x_c"])
    if x_c < GENERATION_REGION * L:
        raise SceneError(f"flume.x_c = {x_c:.2f} m is inside the generation region (the first {GENERATION_REGION} "
                         f"wavelength = {GENERATION_REGION * L:.2f} m from the inlet): set flume.x_c >= {GENERATION_REGION * L:.2f}")
    refl = {"x_c": x_c, "refl_1": x_c + REFLECTION_GAUGES[1] * L, "refl_2": x_c + REFLECTION_GAUGES[2] * L}
    extra = {str(n): float(x) for n, x in fl["gauges"].items()}
    clash = set(extra) & set(refl)
    if clash:
        raise SceneError(f"flume.gauges uses reserved names {sorted(clash)}: choose other names")
    farthest = max([*refl.values(), *extra.values()])
    working = farthest + 0.75 * L if fl["working_length"] == "auto" else float(fl["working_length"])
    if refl["refl_2"] > working:
        raise SceneError(f"flume.x_c = {x_c:.2f} m is inside the absorption region: its reflection gauges reach "
                         f"{refl['refl_2']:.2f} m but the beach starts at flume.working_length = {working:.2f} m; "
                         f"set flume.working_length >= {refl['refl_2'] + 0.5 * L:.2f} m or move x_c upstream")
    for name, x in extra.items():
        if x > working:
            raise SceneError(f"flume.gauges.{name} = {x} m lies in the absorbing beach (from {working:.2f} m): "
                             f"move it upstream or lengthen flume.working_length")
    sample = period / 50.0 if tm["sample_interval"] == "auto" else float(tm["sample_interval"])
    if sample > period / 50.0 + 1e-12:
        raise SceneError(f"time.sample_interval = {sample} s is coarser than T/50 = {period / 50:.4g} s")
    end = float(tm["end"])
    # the probes land on multiples of the interval: the end time must be one of them
    end = round(end / sample) * sample
    dz = height / cph
    flume = FlumeConfig(
        wave=Wave(depth=depth, height=height, period=period, theory=theory,
                  ramp_time=float(w["ramp_periods"]) * period, spectrum=spectrum),
        mesh_spec=MeshSpec(dx=L / cpl, dz=dz, band_below=0.6 * height, band_above=0.8 * height,
                           air_above=0.7 * height, bed_ratio=float(m["vertical_grading"]), top_ratio=2.0,
                           uniform_length=working, beach_length=float(fl["beach_wavelengths"]) * L,
                           beach_ratio=max(1.0, cpl / float(fl["beach_end_cells_per_wavelength"]))),
        numerics=Numerics(time_scheme=num["time_scheme"], crank_nicolson_psi=float(num["crank_nicolson_psi"]),
                          max_co=float(num["max_co"]), turbulence=num["turbulence"], ranks=num["ranks"]),
        x_c=x_c, gauges={**refl, **extra}, end_time=end, sample_interval=sample)
    too_big = mesh_memory_problem(flume.mesh().cells)
    if too_big:
        key = "resolution.dp" if m["cells_per_height"] == "auto" else "mesh.cells_per_height"
        raise SceneError(f"{key} = {dp if key == 'resolution.dp' else cph:g} gives {too_big}: raise resolution.dp "
                         f"(or lower mesh.cells_per_height / cells_per_wavelength), or shorten the flume")
    ch = s["checks"]
    limits = CheckLimits(height_tolerance=float(ch["height_tolerance"]), reflection_max=float(ch["reflection_max"]),
                         flux_tolerance=float(ch["flux_tolerance"]), min_periods=int(ch["min_periods"]),
                         accept=tuple(ch["accept"]))
    # Stokes waves are separated with their nonlinear wavenumber: with the linear one the three gauges
    # (0.25 L) read the 4 % longer T = 4 s wave as 2.7 % reflection and its height 0.8 % low. Cnoidal
    # waves are outside the Stokes expansion and keep the linear k; irregular seas are not separated.
    if theory == "streamFunction":  # its own k: the Fourier solution's dispersion, without a mean flux as Stokes's
        try:
            k_wave = solve_stream_function(height, period, depth).k
        except ValueError as exc:
            raise SceneError(f'wave.theory = "streamFunction": {exc}: lower wave.height') from None
    else:
        k_wave = stokes_wavenumber(height, period, depth) if theory in ("StokesI", "StokesII", "StokesV") else k
    return FarFieldPlan(flume=flume, limits=limits, wavelength=L, wavenumber=k, wave_wavenumber=k_wave, group_velocity=cg,
                        theory_reason=reason, ursell=choice.ursell, steepness=choice.steepness,
                        cells_per_height=cph, cells_per_wavelength=cpl, reflection_gauges=tuple(refl),
                        settled_after=flume.wave.ramp_time + farthest / cg + 2.0 * period, name=s["scene"]["name"])
