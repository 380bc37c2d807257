"""Geometry of the 2D flume mesh: graded sections as blockMesh builds them, and their cell centres.

The flume is one hex block whose x and z directions are split into sections (blockMesh multi-grading).
x: a uniform working section, then a beach of geometrically coarsening cells that dissipates the wave
before it meets the absorbing outlet. z: cells growing from the free-surface band towards the bed,
a uniform free-surface band, cells growing from the band towards the top of the air layer.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Section:
    """`cells` cells over `length`, last cell `ratio` times the first (blockMesh's expansion ratio)."""
    length: float
    cells: int
    ratio: float = 1.0

    def sizes(self) -> np.ndarray:
        if self.cells == 1 or self.ratio == 1.0:
            return np.full(self.cells, self.length / self.cells)
        q = self.ratio ** (1.0 / (self.cells - 1))
        raw = q ** np.arange(self.cells)
        return raw * (self.length / raw.sum())


def graded_section(length: float, first: float, last: float) -> Section:
    """A geometric section from a cell of size `first` to one of size `last`, cell count fitted to `length`.

    blockMesh rescales the progression to the exact length, so the end sizes are met to within
    the rounding of the cell count.
    """
    ratio = last / first
    best: tuple[float, int] | None = None
    for n in range(1, 10_000):
        trial = Section(1.0, n, ratio).sizes()
        # sizes() normalises to unit length; the first cell of the progression scaled to `length`
        misfit = abs(trial[0] * length - first) / first
        if best is None or misfit < best[0]:
            best = (misfit, n)
        if trial[0] * length < first:  # cells now smaller than asked: further n only gets worse
            break
    assert best is not None
    return Section(length=length, cells=best[1], ratio=ratio if best[1] > 1 else 1.0)


@dataclass(frozen=True)
class Axis:
    origin: float
    sections: tuple[Section, ...]

    def sizes(self) -> np.ndarray:
        return np.concatenate([s.sizes() for s in self.sections])

    def faces(self) -> np.ndarray:
        return self.origin + np.concatenate([[0.0], np.cumsum(self.sizes())])

    def centres(self) -> np.ndarray:
        f = self.faces()
        return 0.5 * (f[:-1] + f[1:])

    @property
    def cells(self) -> int:
        return sum(s.cells for s in self.sections)

    @property
    def length(self) -> float:
        return sum(s.length for s in self.sections)

    def grading(self) -> list:
        """blockMesh's multi-grading entry: ((length fraction, cell fraction, expansion) ...)."""
        return [[s.length / self.length, s.cells / self.cells, s.ratio] for s in self.sections]

    def cell_containing(self, x: float) -> int:
        return int(np.clip(np.searchsorted(self.faces(), x, side="right") - 1, 0, self.cells - 1))


@dataclass(frozen=True)
class FlumeMesh:
    x: Axis
    z: Axis
    thickness: float  # extent in y of the single-cell 2D mesh

    @property
    def cells(self) -> int:
        return self.x.cells * self.z.cells


def flume_mesh(*, uniform_length: float, dx: float, centre_at: float, beach_length: float, beach_ratio: float,
               depth: float, band_below: float, band_above: float, air_above: float,
               dz: float, bed_ratio: float, top_ratio: float) -> FlumeMesh:
    """The flume's mesh. `dx` is adjusted so that `centre_at` (the coupling section) is a cell centre,
    and the uniform section is lengthened to a whole number of those cells."""
    dx = centre_at / (max(0, round(centre_at / dx - 0.5)) + 0.5)
    nx = max(1, int(np.ceil(uniform_length / dx - 1e-9)))
    uniform_length = nx * dx
    x_sections = [Section(uniform_length, nx)]
    if beach_length > 0.0:
        x_sections.append(graded_section(beach_length, dx, beach_ratio * dx))
    # whole cells below and above still water, so the still-water level is a face and setFields exact
    n_below, n_above = max(1, round(band_below / dz)), max(1, round(band_above / dz))
    band_below, band = n_below * dz, (n_below + n_above) * dz
    nz_band = n_below + n_above
    z_sections = (
        graded_section(depth - band_below, bed_ratio * dz, dz),
        Section(band, nz_band),
        graded_section(air_above, dz, top_ratio * dz),
    )
    return FlumeMesh(x=Axis(0.0, tuple(x_sections)), z=Axis(0.0, z_sections), thickness=dx)
