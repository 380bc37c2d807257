"""One description of the OWC chamber from which both models are built, so they cannot disagree.

`ChamberGeometry` holds the walls and the gauges in one coordinate frame (x along the flume towards
the back wall, z up from the flat bed, still water at z = depth). From it:
- `foam_case_config(geometry, height, period, **options)` gives the RANS case (foam_cases.owc_chamber);
- `sph_walls_and_gauges(geometry, dp)` gives the SPH [[wall]] and [[gauge]] tables of the same chamber;
- `standalone_scene(geometry, height, period, dp)` gives a complete SPH scene with a piston in front;
- `free_decay_scene(geometry, displacement, period, dp)` the same chamber released from a raised level, no waves.

`python -m workflows.chamber` regenerates scenes/owc_standalone.toml (the canonical chamber, §6 of DESIGN.md).
"""
from __future__ import annotations

import argparse
import math
import sys
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

import tomli_w

from foam_cases.owc_chamber import ChamberCase, ChamberCaseError, ChamberShape
from foam_cases.wave_flume import choose_theory, wavelength

from . import REPO_ROOT
from .analysis import G
from .far_field_scene import GENERATION_REGION

STANDALONE_SCENE = REPO_ROOT / "scenes" / "owc_standalone.toml"
# Reflection array (Mansard & Funke 1980: x12 ≈ L/10, L/6 < x13 < L/3) ending half a wavelength in
# front of the wall's seaward face: the wall's evanescent modes decay like exp(−πx/h), negligible there.
REFLECTION_OFFSETS = (0.0, 0.1, 0.25)   # wavelengths after eta_r1
REFLECTION_CLEARANCE = 0.5              # wavelengths from eta_r3 to the front wall's seaward face
OUTSIDE_GAUGE_DISTANCE = 1.0            # m seaward of the front wall (DESIGN.md §6)
# The SPH physics of the wave scenes (scenes/wave_flume.toml and the README's piston-flume paragraph): Wendland C2
# at h = 1.7 dp with Antuono's delta-SPH keeps the mean level and the wave height, where the quadratic kernel at
# h = 1.3 dp without density diffusion gained energy and raised the level. The walls take their pressure from the
# fluid (adami2012), as the coupled flume's do: it cannot drift under long waves as the dynamic boundary's density
# did (README, coupled flume at T = 12 s), and each particle of the two-sided front wall acts on both sides with
# that side's pressure, so that three particles across it (dp = 0.33 m) hold the water out. K at the study
# resolution (T = 7 s) is 1.320 with it, 1.341 with dbc, against the RANS's 0.977 (README, chamber).
H_FACTOR = 1.7
SPH_PHYSICS = {"kernel": "wendland_c2", "viscosity": "laminar_sps", "density_diffusion": "antuono2010", "delta": 0.1,
               "c0_coef": 10, "boundary": "adami2012"}
# SPH: fluid lattice points are dropped within 0.75 dp of a wall particle, so the fluid can come within 0.25 dp of
# a wall's face, and the fluid on the two sides of a wall n particles thick as close as (n + 0.5) dp: below the
# kernel's reach 2h they would interact through it. n = 3 keeps them 3.5 dp apart at h = 1.7 dp (2h = 3.4 dp).
MIN_WALL_PARTICLES = math.ceil(2 * H_FACTOR - 0.5)
MIN_SPH_WAVELENGTHS = 1.0               # piston at least one wavelength in front of the front wall


class GeometryError(ValueError):
    """A chamber geometry that cannot be built (the message names the field)."""


@dataclass(frozen=True)
class ChamberGeometry(ChamberShape):
    x_back: float                     # x of the back wall's face (the end of the water)
    gauges: dict[str, float]          # free-surface gauge name -> x
    depth: float = 10.0               # still-water depth h over the flat bed
    chamber_length: float = 10.0      # b: front wall's inner face to the back wall
    wall_thickness: float = 1.0
    draft: float = 5.0                # d: the front wall's lip below still water
    wall_top: float = 6.0             # the front wall's top above still water

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name != "gauges" and (isinstance(value, bool) or not isinstance(value, (int, float))
                                       or not math.isfinite(value) or value <= 0):
                raise GeometryError(f"{f.name} = {value!r} is not valid: expected a length in m > 0")
        if self.draft >= self.depth:
            raise GeometryError(f"draft = {self.draft} m reaches the bed (depth = {self.depth} m): the gap under "
                                "the front wall must stay open; need draft < depth")
        if self.x_front_outer <= 0:
            raise GeometryError(f"x_back = {self.x_back} m leaves no water in front of the chamber: need x_back > "
                                f"chamber_length + wall_thickness = {self.chamber_length + self.wall_thickness} m")
        problem = self.gauge_problem(self.gauges)
        if problem:
            raise GeometryError(problem)
        if not self.x_front_inner < self.gauges["eta_in"]:
            raise GeometryError(f"gauges.eta_in = {self.gauges['eta_in']} m is not inside the chamber")
        for name in ("eta_out", "eta_r1", "eta_r2", "eta_r3"):
            if self.gauges[name] >= self.x_front_outer:
                raise GeometryError(f"gauges.{name} = {self.gauges[name]} m is not seaward of the front wall "
                                    f"(x < {self.x_front_outer:.3f} m)")

    def linear_shape(self) -> dict[str, float]:
        """The dimensions analysis.owc_matched_eigenfunctions takes, as its keyword arguments."""
        return {"depth": self.depth, "draft": self.draft, "wall_thickness": self.wall_thickness,
                "chamber_length": self.chamber_length}

    def front_wall_box(self) -> tuple[tuple[float, float], tuple[float, float]]:
        """(x, z) of the front wall's lower-seaward and upper-chamber corners: the one shape both models use."""
        return (self.x_front_outer, self.z_lip), (self.x_front_inner, self.z_wall_top)


def chamber_geometry(period: float, *, depth: float = 10.0, chamber_length: float = 10.0, wall_thickness: float = 1.0,
                     draft: float = 5.0, wall_top: float = 6.0, flume_wavelengths: float = 1.5,
                     extra_gauges: dict[str, float] | None = None) -> ChamberGeometry:
    """The chamber `flume_wavelengths` incident wavelengths (at `period`) from x = 0 to the wall's seaward
    face, with the standard gauges: eta_in at the chamber centre, eta_out 1 m seaward of the wall, and
    eta_r1..r3 (spacings L/10, L/4) ending L/2 in front of it."""
    L = wavelength(period, depth)
    needed = GENERATION_REGION + REFLECTION_OFFSETS[-1] + REFLECTION_CLEARANCE
    if flume_wavelengths < needed:
        raise GeometryError(f"flume_wavelengths = {flume_wavelengths} is too short: the reflection gauges need "
                            f">= {needed:g} wavelengths (clear of the inlet's generation region and of the wall)")
    x_outer = flume_wavelengths * L
    x_back = x_outer + wall_thickness + chamber_length
    r1 = x_outer - (REFLECTION_CLEARANCE + REFLECTION_OFFSETS[-1]) * L
    gauges = {"eta_in": x_back - 0.5 * chamber_length, "eta_out": x_outer - OUTSIDE_GAUGE_DISTANCE,
              **{f"eta_r{i + 1}": r1 + off * L for i, off in enumerate(REFLECTION_OFFSETS)}}
    clash = set(extra_gauges or {}) & set(gauges)
    if clash:
        raise GeometryError(f"extra_gauges uses reserved names {sorted(clash)}: choose other names")
    return ChamberGeometry(x_back=x_back, gauges={**gauges, **(extra_gauges or {})}, depth=depth,
                           chamber_length=chamber_length, wall_thickness=wall_thickness, draft=draft, wall_top=wall_top)


def room_above_wall(geometry: ChamberGeometry, height: float) -> float:
    """How far both models reach above the front wall's top (SPH domain, RANS air up to its atmosphere patch):
    2 m, or to h + 3H for what an impact throws up (at H = 6 m, T = 9 s, SPH dp = 0.33 m, jets reached 12.8 m
    above still water; with 2 m above the wall, 298 particles, 32 m^3/m, left the SPH domain and none was
    counted over the front wall)."""
    return max(2.0, geometry.depth + 3.0 * height - geometry.z_wall_top)


def foam_case_config(geometry: ChamberGeometry, height: float, period: float, **options: Any) -> ChamberCase:
    """The RANS case of `geometry` for a regular wave (H, T); `options` are ChamberCase's mesh, time,
    numerics and free-decay fields. theory = "auto" (the default) picks as the far field does."""
    known = {f.name for f in fields(ChamberCase)} - {f.name for f in fields(ChamberGeometry)} - {"height", "period"}
    unknown = sorted(set(options) - known)
    if unknown:
        raise ChamberCaseError(f"unknown option {unknown[0]}; valid: {', '.join(sorted(known))}")
    theory = options.pop("theory", "auto")
    if theory == "auto":
        theory = choose_theory(height, period, geometry.depth).theory
    options.setdefault("air_above", room_above_wall(geometry, height))
    return ChamberCase(height=height, period=period, depth=geometry.depth, chamber_length=geometry.chamber_length,
                       wall_thickness=geometry.wall_thickness, draft=geometry.draft, wall_top=geometry.wall_top,
                       x_back=geometry.x_back, gauges=dict(geometry.gauges), theory=theory, **options)


def _box_wall(name: str, lo: tuple[float, float], hi: tuple[float, float], layers: int) -> dict:
    return {"name": name, "shape": "box", "min": [lo[0], lo[1]], "max": [hi[0], hi[1]], "layers": layers}


def sph_walls_and_gauges(geometry: ChamberGeometry, dp: float, layers: int = 3) -> dict[str, list[dict]]:
    """The chamber's SPH tables, to extend a scene's "wall" and "gauge" arrays with.

    front_wall: a box of particles filling the wall (its faces are the box's faces, as in the RANS mesh).
    back_wall: a box `layers` particles thick behind x_back, from the bed to the front wall's top; a
    scene's tank must end at or behind its back (standalone_scene ends it there).
    """
    if geometry.wall_thickness < MIN_WALL_PARTICLES * dp:
        raise GeometryError(f"resolution.dp = {dp} m: the front wall ({geometry.wall_thickness} m thick) needs at least "
                            f"{MIN_WALL_PARTICLES} particles across (dp <= {geometry.wall_thickness / MIN_WALL_PARTICLES:.3g} m)")
    lo, hi = geometry.front_wall_box()
    # water on both sides of the front wall: each half of it acts only on its own side's water
    walls = [{**_box_wall("front_wall", lo, hi, layers), "two_sided": True},
             _box_wall("back_wall", (geometry.x_back, 0.0), (geometry.x_back + layers * dp, geometry.z_wall_top), layers)]
    gauges: list[dict] = [{"name": name, "kind": "elevation", "x": x, "still_water_level": geometry.depth}
                          for name, x in geometry.gauges.items()]
    gauges += [{"name": f"force_{w}", "kind": "force", "wall": w} for w in ("front_wall", "back_wall")]
    # the water that crosses the front wall's top into the chamber, from t = 0 (m^3 per m of width)
    gauges.append({"name": "overtopping_front_wall", "kind": "overtopping", "wall": "front_wall"})
    return {"wall": walls, "gauge": gauges}


def merge_scene(scene: dict, parts: dict[str, list[dict]]) -> dict:
    """`scene` with the arrays of `parts` appended; a wall or gauge name used twice is an error."""
    merged = {k: (list(v) if isinstance(v, list) else v) for k, v in scene.items()}
    for key, tables in parts.items():
        merged.setdefault(key, [])
        names = {t["name"] for t in merged[key]}
        for t in tables:
            if t["name"] in names:
                raise GeometryError(f"[[{key}]] name {t['name']!r} is already in the scene")
            names.add(t["name"])
            merged[key].append(t)
    return merged


def standalone_scene(geometry: ChamberGeometry, height: float, period: float, dp: float = 0.2,
                     sph_wavelengths: float = MIN_SPH_WAVELENGTHS, end_periods: float = 10.0, layers: int = 3) -> dict:
    """A complete SPH scene of the chamber: an absorbing piston (Madsen second order) `sph_wavelengths`
    incident wavelengths in front of the front wall, the flume's tank ending behind the back wall."""
    if sph_wavelengths < MIN_SPH_WAVELENGTHS:
        raise GeometryError(f"sph_wavelengths = {sph_wavelengths}: the piston must be at least "
                            f"{MIN_SPH_WAVELENGTHS:g} wavelength in front of the front wall")
    L = wavelength(period, geometry.depth)
    x_piston = geometry.x_front_outer - sph_wavelengths * L
    # The piston makes H/2 cos(wt + phase - k (x - x_piston)); the far field (OpenFOAM's regular wave models,
    # default wavePhase 3 pi/2) H/2 cos(wt - kx + pi/2) from its inlet at x = 0: the same wave at every x.
    phase = (math.pi / 2 - 2 * math.pi / L * x_piston) % (2 * math.pi)
    behind = [n for n, x in geometry.gauges.items() if x <= x_piston]
    if behind:
        raise GeometryError(f"gauges {', '.join(behind)} lie behind the piston (x <= {x_piston:.2f} m): "
                            "raise sph_wavelengths or move them towards the wall")
    h, top, x_end = geometry.depth, geometry.z_wall_top, geometry.x_back + layers * dp
    lo, hi = geometry.front_wall_box()
    scene = {
        "scene": {"name": "owc_standalone",
                  "description": f"OWC chamber, h = {h:g} m, b = {geometry.chamber_length:g} m, d = {geometry.draft:g} m, "
                                 f"H = {height:g} m, T = {period:g} s, piston {sph_wavelengths:g} L in front"},
        # room behind the piston for its stroke, as in scenes/wave_flume.toml, and above the wall as the RANS has
        "domain": {"min": [x_piston - 6.0, -2.0], "max": [x_end + 1.0, top + room_above_wall(geometry, height)]},
        "resolution": {"dp": dp, "h_factor": H_FACTOR},
        "physics": {**SPH_PHYSICS, "reference_depth": h},
        "time": {"end": end_periods * period, "integrator": "verlet", "cfl": 0.2},
        "output": {"gauge_interval": period / 100.0, "checkpoint_wall_interval": 600},
        # the water in front of, under and behind the front wall: one outline, no overlapping lattices; its
        # hydrostatic start from the still-water surface (under the wall a column's own top is the lip)
        "fluid": [{"shape": "polygon", "surface": h,
                   "polygon": [[x_piston, 0.0], [geometry.x_back, 0.0], [geometry.x_back, h],
                               [hi[0], h], [hi[0], lo[1]], [lo[0], lo[1]], [lo[0], h], [x_piston, h]]}],
        "wall": [{"name": "flume", "shape": "tank", "min": [x_piston - 5.0, 0.0], "max": [x_end, top], "layers": layers},
                 {"name": "paddle", "shape": "box", "min": [x_piston - 1.0, 0.0], "max": [x_piston, top], "layers": layers,
                  "motion": {"type": "piston", "theory": "madsen", "height": height, "period": period, "depth": h,
                             "phase": round(phase, 12), "ramp_periods": 2, "absorption": "long_wave", "drift_fraction": 0.05,
                             # in front of a reflecting chamber a set-up builds at the gauge: pull back fast
                             "drift_periods": 1}}],
    }
    return merge_scene(scene, sph_walls_and_gauges(geometry, dp, layers))


def free_decay_scene(geometry: ChamberGeometry, displacement: float, period: float, dp: float = 0.2,
                     end_time: float = 20.0, layers: int = 3) -> dict:
    """The standalone chamber with no wave: the chamber's water starts `displacement` above still water
    (rounded to whole particles; negative lowers it) and the piston at x = 0 only absorbs (height 0), as
    the RANS free decay's inlet does. `period` sets the absorber's filter time scale."""
    L = wavelength(period, geometry.depth)
    scene = standalone_scene(geometry, height=0.0, period=period, dp=dp, sph_wavelengths=geometry.x_front_outer / L,
                             layers=layers)
    h, n = geometry.depth, round(displacement / dp)
    if n == 0 or abs(n * dp) >= 0.5 * min(geometry.draft, geometry.wall_top):
        raise GeometryError(f"displacement = {displacement} m is not valid at dp = {dp} m: need at least one particle "
                            f"and |displacement| < {0.5 * min(geometry.draft, geometry.wall_top):g} m")
    level = h + n * dp
    lo, hi = geometry.front_wall_box()
    x_piston = scene["fluid"][0]["polygon"][0][0]
    scene["scene"].update(name="owc_free_decay", description=f"OWC chamber free decay from {n * dp:+.3g} m, "
                                                             f"h = {h:g} m, absorbing piston at x = {x_piston:g} m")
    scene["time"]["end"] = end_time
    # the column falls |displacement| at most (the solver's default bound is a fall over the whole fluid height)
    scene["physics"]["expected_speed"] = round(math.sqrt(2 * G * abs(n * dp)), 3)
    paddle = next(w for w in scene["wall"] if w["name"] == "paddle")
    paddle["motion"].update(theory="biesel", height=0.0, ramp_periods=0)
    # the sea and the gap under the front wall at still-water level; the chamber's water, from the bed, at the
    # displaced level. The two lattices meet below the lip on the sea's lattice line nearest the wall's inner
    # face, so that the particles across the seam are dp apart as everywhere else.
    seam = x_piston + round((hi[0] - x_piston) / dp) * dp
    scene["fluid"] = [
        {"shape": "polygon", "surface": h,
         "polygon": [[x_piston, 0.0], [seam, 0.0], [seam, lo[1]], [lo[0], lo[1]], [lo[0], h], [x_piston, h]]},
        {"shape": "box", "min": [seam, 0.0], "max": [geometry.x_back, level], "surface": level}]
    return scene


def write_standalone_scene(path: Path = STANDALONE_SCENE, height: float = 2.0, period: float = 7.0,
                           dp: float = 0.2) -> Path:
    """scenes/owc_standalone.toml: the canonical chamber (§6) at the geometry the RANS reference uses."""
    geometry = chamber_geometry(period)
    header = (f"# Generated by workflows.chamber.write_standalone_scene(height={height:g}, period={period:g}, dp={dp:g});\n"
              "# regenerate with `python -m workflows.chamber` rather than editing by hand. Coordinates are the RANS\n"
              "# chamber case's (x from its inlet, z up from the bed, still water at z = depth), so gauges and walls\n"
              "# sit at the same x in both models.\n")
    path.write_text(header + tomli_w.dumps(standalone_scene(geometry, height, period, dp)))
    return path


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m workflows.chamber", description="write the standalone SPH chamber scene")
    parser.add_argument("--out", type=Path, default=STANDALONE_SCENE)
    parser.add_argument("--height", type=float, default=2.0)
    parser.add_argument("--period", type=float, default=7.0)
    parser.add_argument("--dp", type=float, default=0.2)
    args = parser.parse_args(argv)
    print(f"wrote {write_standalone_scene(args.out, args.height, args.period, args.dp)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
