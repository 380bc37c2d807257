"""Configuration of the RANS chamber case: every number the builder writes into it.

Coordinates: x from the inlet (x = 0) towards the back wall, z up from the flat bed (still water at
z = depth). The front wall is the box [x_front_outer, x_front_inner] × [depth − draft, depth + wall_top].
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

from foam_cases.memory import mesh_memory_problem
from foam_cases.wave_flume import Numerics, wavelength
from foam_cases.wave_flume.theory import REGULAR_THEORIES, solve_stream_function

from .mesh import ChamberMesh, chamber_mesh

# Gauges the analysis relies on: the chamber centre, just outside the wall, the reflection array.
REQUIRED_GAUGES = ("eta_in", "eta_out", "eta_r1", "eta_r2", "eta_r3")
# Mesh refinement between levels: √2 per level, so level 2 halves every cell (a classic ratio-2 pair).
LEVEL_RATIO = math.sqrt(2.0)
DEFAULT_NUMERICS = Numerics(time_scheme="CrankNicolson", crank_nicolson_psi=0.9, max_co=0.3,
                            turbulence="laminar", ranks=1)


def band_cell_height(height: float, cells_per_height: float, mesh_level: int) -> float:
    """The cell height in the free-surface band: cells_per_height cells per wave height at level 0."""
    return height / cells_per_height / LEVEL_RATIO ** mesh_level


class ChamberCaseError(ValueError):
    """A chamber-case value is missing, of the wrong type or geometrically impossible."""


class ChamberShape:
    """The front wall's faces and heights from the chamber's dimensions, for every description of the chamber
    (the RANS case here, workflows.chamber.ChamberGeometry for both models): x_back, chamber_length,
    wall_thickness, depth, draft, wall_top."""
    x_back: float
    chamber_length: float
    wall_thickness: float
    depth: float
    draft: float
    wall_top: float

    @property
    def x_front_inner(self) -> float:
        return self.x_back - self.chamber_length

    @property
    def x_front_outer(self) -> float:
        return self.x_front_inner - self.wall_thickness

    @property
    def z_lip(self) -> float:
        return self.depth - self.draft

    @property
    def z_wall_top(self) -> float:
        return self.depth + self.wall_top

    def gauge_problem(self, gauges: dict[str, float]) -> str | None:
        """What is wrong with a gauge layout (a required gauge missing, one outside the water or inside the
        front wall), or None: the one check of every description of the chamber."""
        missing = [g for g in REQUIRED_GAUGES if g not in gauges]
        if missing:
            return f"gauges: missing {', '.join(missing)} (the analysis needs {', '.join(REQUIRED_GAUGES)})"
        for name, x in gauges.items():
            if not 0.0 < x < self.x_back:
                return f"gauges.{name} = {x} m is outside the water (0, {self.x_back:.3f}) m"
            if self.x_front_outer <= x <= self.x_front_inner:
                return (f"gauges.{name} = {x} m is inside the front wall "
                        f"[{self.x_front_outer:.3f}, {self.x_front_inner:.3f}] m")
        return None


@dataclass(frozen=True)
class ChamberCase(ChamberShape):
    """One RANS chamber run. `height` sizes the free-surface mesh even in free decay (no waves)."""
    # wave (ignored in free decay except for the mesh)
    height: float
    period: float
    # geometry
    depth: float
    chamber_length: float          # b: the front wall's inner face to the back wall
    wall_thickness: float
    draft: float                   # d: the front wall's lip below still water
    wall_top: float                # the front wall's top above still water
    x_back: float                  # back wall = flume end; the inlet is at x = 0
    gauges: dict[str, float]       # name -> x of each free-surface gauge column
    # mesh
    cells_per_height: float = 10.0
    cells_per_wavelength: float = 60.0
    dx_near: float | None = None   # cells at the wall, under it and in the chamber; default 1.25 H/cells_per_height
    mesh_level: int = 0            # each level divides every cell size by LEVEL_RATIO
    air_above: float = 2.0         # air above the front wall's top, up to the atmosphere patch
    # time
    end_periods: float = 10.0
    sample_interval: float | None = None   # default T/50
    ramp_periods: float = 2.0
    theory: str = "streamFunction"
    inlet_height: float | None = None      # the wave the inlet makes, where not `height` (which sizes the mesh)
    # free decay: no waves, the inlet only absorbs, the chamber level starts displaced by this (m)
    free_decay: float | None = None
    numerics: Numerics = field(default=DEFAULT_NUMERICS)

    @property
    def wavelength(self) -> float:
        return wavelength(self.period, self.depth)

    @property
    def end_time(self) -> float:
        # the probes land on multiples of the interval: the end time must be one of them
        return round(self.end_periods * self.period / self.interval) * self.interval

    @property
    def interval(self) -> float:
        return self.period / 50.0 if self.sample_interval is None else self.sample_interval

    @property
    def dz_band(self) -> float:
        return band_cell_height(self.height, self.cells_per_height, self.mesh_level)

    @property
    def dx_far(self) -> float:
        return self.wavelength / self.cells_per_wavelength / LEVEL_RATIO ** self.mesh_level

    @property
    def dx_wall(self) -> float:
        base = 1.25 * self.height / self.cells_per_height if self.dx_near is None else self.dx_near
        return min(base / LEVEL_RATIO ** self.mesh_level, self.dx_far)

    def mesh(self) -> ChamberMesh:
        # the band holds the wave and the chamber's amplified motion (K up to about 2) with margin
        swing = max(self.height, abs(self.free_decay or 0.0)) * 1.2
        return chamber_mesh(depth=self.depth, x_front_outer=self.x_front_outer, wall_thickness=self.wall_thickness,
                            chamber_length=self.chamber_length, z_lip=self.z_lip, z_wall_top=self.z_wall_top,
                            air_above=self.air_above, dx_far=self.dx_far, dx_near=self.dx_wall, dz_band=self.dz_band,
                            band_below=min(swing, 0.5 * self.draft), band_above=min(swing, 0.5 * self.wall_top))

    def initial_displacement(self) -> float:
        """The free decay's start as setFields makes it (0 with waves): whole cells of the free-surface band,
        the displacement to the nearest cell face, halves away from zero."""
        mesh = self.mesh()
        band = mesh.z.sizes()[mesh.z.cell_containing(self.depth)]
        d = self.free_decay or 0.0
        return math.copysign(math.floor(abs(d) / band + 0.5), d) * band


# Below these the interFoam wave decays or breaks up numerically (as in the far-field flume).
MIN_CELLS_PER_HEIGHT = 4.0
MIN_CELLS_PER_WAVELENGTH = 20.0
_SCHEMES = ("Euler", "CrankNicolson")
_TURBULENCE = ("laminar", "kOmegaSST", "kOmega")


def _fail(key: str, value: object, expected: str) -> None:
    raise ChamberCaseError(f"{key} = {value!r} is not valid: expected {expected}")


def _positive(cfg: ChamberCase, key: str) -> None:
    value = getattr(cfg, key)
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
        _fail(key, value, "a finite number > 0")


def check_case(cfg: ChamberCase) -> None:
    """Raise ChamberCaseError naming the first bad value: cheap, before anything is built or run."""
    for key in ("height", "period", "depth", "chamber_length", "wall_thickness", "draft", "wall_top", "x_back",
                "cells_per_height", "cells_per_wavelength", "air_above", "end_periods"):
        _positive(cfg, key)
    for key in ("dx_near", "sample_interval", "inlet_height"):
        if getattr(cfg, key) is not None:
            _positive(cfg, key)
    if isinstance(cfg.mesh_level, bool) or not isinstance(cfg.mesh_level, int) or cfg.mesh_level < 0:
        _fail("mesh_level", cfg.mesh_level, "an integer >= 0")
    if not isinstance(cfg.ramp_periods, (int, float)) or cfg.ramp_periods < 0:
        _fail("ramp_periods", cfg.ramp_periods, "a number of periods >= 0")
    if cfg.theory not in REGULAR_THEORIES:
        _fail("theory", cfg.theory, f"one of {', '.join(REGULAR_THEORIES)}")
    if cfg.draft >= cfg.depth:
        raise ChamberCaseError(f"draft = {cfg.draft} m reaches the bed (depth = {cfg.depth} m): "
                               "the gap under the front wall must stay open; need draft < depth")
    if cfg.x_front_outer <= 0:
        raise ChamberCaseError(f"x_back = {cfg.x_back} m leaves no flume in front of the chamber (front wall's "
                               f"seaward face at x = {cfg.x_front_outer:.3g} m): need x_back > chamber_length + wall_thickness")
    if cfg.cells_per_height < MIN_CELLS_PER_HEIGHT:
        _fail("cells_per_height", cfg.cells_per_height, f">= {MIN_CELLS_PER_HEIGHT:g} (the wave is not resolved below)")
    if cfg.cells_per_wavelength < MIN_CELLS_PER_WAVELENGTH:
        _fail("cells_per_wavelength", cfg.cells_per_wavelength, f">= {MIN_CELLS_PER_WAVELENGTH:g} (the wave decays below)")
    if cfg.dx_wall > cfg.wall_thickness:
        raise ChamberCaseError(f"dx_near = {cfg.dx_wall:.3g} m (the cells at the wall) is coarser than "
                               f"wall_thickness = {cfg.wall_thickness} m: set dx_near <= wall_thickness")
    if cfg.interval > cfg.period / 50.0 + 1e-12:
        _fail("sample_interval", cfg.sample_interval, f"<= T/50 = {cfg.period / 50:.4g} s")
    problem = cfg.gauge_problem(cfg.gauges)
    if problem:
        raise ChamberCaseError(problem)
    mesh = cfg.mesh()
    wall_row = mesh.rows[1]
    below_lip, band, above_band = wall_row.sections
    if below_lip.length <= 0 or above_band.length <= 0:
        lo = wall_row.origin + below_lip.length
        raise ChamberCaseError(f"draft = {cfg.draft} m, wall_top = {cfg.wall_top} m: the front wall (z = {cfg.z_lip:g} to "
                               f"{cfg.z_wall_top:g} m) must reach past the refined free-surface band (z = {lo:.3g} to "
                               f"{lo + band.length:.3g} m) at both ends; raise the one that does not, or refine cells_per_height")
    if cfg.free_decay is None:
        if cfg.height / cfg.depth > 0.78:
            raise ChamberCaseError(f"height = {cfg.height} m breaks in depth {cfg.depth} m (H/h > 0.78)")
        k = 2.0 * math.pi / cfg.wavelength
        if cfg.height / cfg.wavelength > 0.142 * math.tanh(k * cfg.depth):
            raise ChamberCaseError(f"height = {cfg.height} m is steeper than the breaking limit at T = {cfg.period} s")
        if cfg.theory == "streamFunction":  # the inlet's coefficients are the Fourier solution's: it must exist
            try:
                solve_stream_function(cfg.height if cfg.inlet_height is None else cfg.inlet_height, cfg.period, cfg.depth)
            except ValueError as exc:
                raise ChamberCaseError(f"theory = 'streamFunction': {exc}") from None
    elif not isinstance(cfg.free_decay, (int, float)) or abs(cfg.free_decay) >= 0.5 * min(cfg.draft, cfg.wall_top):
        _fail("free_decay", cfg.free_decay, f"a displacement in m with |value| < {0.5 * min(cfg.draft, cfg.wall_top):g} "
              "(half the draft or half the wall's top: the refined band holds it)")
    num = cfg.numerics
    if num.time_scheme not in _SCHEMES:
        _fail("numerics.time_scheme", num.time_scheme, " or ".join(_SCHEMES))
    if not 0 < num.max_co <= 1:
        _fail("numerics.max_co", num.max_co, "a Courant number in (0, 1]")
    if num.turbulence not in _TURBULENCE:
        _fail("numerics.turbulence", num.turbulence, f"one of {', '.join(_TURBULENCE)}")
    if not isinstance(num.ranks, int) or num.ranks < 1:
        _fail("numerics.ranks", num.ranks, "an integer >= 1")
    too_big = mesh_memory_problem(mesh.cells)
    if too_big:
        raise ChamberCaseError(f"cells_per_height = {cfg.cells_per_height:g}, mesh_level = {cfg.mesh_level} give "
                               f"{too_big}: lower cells_per_height, cells_per_wavelength or mesh_level")
