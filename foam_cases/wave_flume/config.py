"""Configuration of one incident-only wave flume: every number the builder writes into the case."""
from __future__ import annotations

from dataclasses import dataclass, field

from .mesh import FlumeMesh, flume_mesh


@dataclass(frozen=True)
class Spectrum:
    """Irregular sea as a sum of linear components (irregularMultiDirectional, one direction)."""
    periods: tuple[float, ...]
    heights: tuple[float, ...]
    phases: tuple[float, ...]  # rad


@dataclass(frozen=True)
class Wave:
    depth: float
    height: float      # target height H (regular) or the significant height used for the mesh (irregular)
    period: float      # T (regular) or the peak period used for the mesh (irregular)
    theory: str        # a waveModels name, already resolved from `auto`
    ramp_time: float
    spectrum: Spectrum | None = None


@dataclass(frozen=True)
class MeshSpec:
    dx: float                 # working-section cell length
    dz: float                 # free-surface band cell height
    band_below: float         # band extends this far below still water ...
    band_above: float         # ... and this far above it
    air_above: float          # air layer above the band
    bed_ratio: float          # bed cell height / band cell height
    top_ratio: float          # top cell height / band cell height
    uniform_length: float     # working section, from the inlet
    beach_length: float       # coarsening beach after the working section
    beach_ratio: float        # last beach cell length / dx


@dataclass(frozen=True)
class Numerics:
    time_scheme: str          # "Euler" or "CrankNicolson"
    crank_nicolson_psi: float
    max_co: float
    turbulence: str           # "laminar" or a RAS model name
    ranks: int


@dataclass(frozen=True)
class FlumeConfig:
    wave: Wave
    mesh_spec: MeshSpec
    numerics: Numerics
    x_c: float
    gauges: dict[str, float] = field(default_factory=dict)  # name -> x of each free-surface gauge column
    end_time: float = 0.0
    sample_interval: float = 0.0

    def mesh(self) -> FlumeMesh:
        m = self.mesh_spec
        return flume_mesh(uniform_length=m.uniform_length, dx=m.dx, centre_at=self.x_c,
                          beach_length=m.beach_length, beach_ratio=m.beach_ratio, depth=self.wave.depth,
                          band_below=m.band_below, band_above=m.band_above, air_above=m.air_above,
                          dz=m.dz, bed_ratio=m.bed_ratio, top_ratio=m.top_ratio)
