"""The chamber's multi-block mesh: three columns in x and three rows in z, the front wall a hole.

Columns: the approach (inlet to the wall's seaward face), the wall's thickness, the chamber.
Rows: below the wall's lip, the wall's height, the air above the wall's top. Every block of a column
shares that column's x grading and every block of a row that row's z grading, so cells match across
all block interfaces. The block (wall column, wall row) is left out: its four faces are the
front-wall patch. Sections and axes are the far-field flume's (foam_cases.wave_flume.mesh).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from foam_cases.wave_flume.mesh import Axis, Section, graded_section

# cell-to-cell growth in the approach's transition from far-field cells to wall cells
TRANSITION_GROWTH = 1.1
HOLE = (1, 1)  # (column, row) of the front wall


@dataclass(frozen=True)
class ChamberMesh:
    columns: tuple[Axis, Axis, Axis]
    rows: tuple[Axis, Axis, Axis]
    thickness: float  # extent in y of the one-cell 2D mesh

    @property
    def x(self) -> Axis:
        return Axis(0.0, tuple(s for c in self.columns for s in c.sections))

    @property
    def z(self) -> Axis:
        return Axis(0.0, tuple(s for r in self.rows for s in r.sections))

    @property
    def cells(self) -> int:
        return self.x.cells * self.z.cells - self.columns[HOLE[0]].cells * self.rows[HOLE[1]].cells

    def blocks(self) -> list[tuple[int, int]]:
        return [(i, j) for j in range(3) for i in range(3) if (i, j) != HOLE]


def _approach(length: float, dx_far: float, dx_near: float) -> Axis:
    """Uniform far-field cells, then a geometric transition down to the wall's cells."""
    if dx_far <= dx_near * (1.0 + 1e-9):
        return Axis(0.0, (Section(length, max(1, round(length / dx_near))),))
    transition = (dx_far - dx_near) * TRANSITION_GROWTH / (TRANSITION_GROWTH - 1.0)
    n_uniform = max(1, int(np.floor(min(length - transition, 0.5 * length) / dx_far)))
    uniform = n_uniform * dx_far
    return Axis(0.0, (Section(uniform, n_uniform), graded_section(length - uniform, dx_far, dx_near)))


def _uniform(origin: float, length: float, size: float) -> Axis:
    return Axis(origin, (Section(length, max(1, round(length / size))),))


def chamber_mesh(*, depth: float, x_front_outer: float, wall_thickness: float, chamber_length: float,
                 z_lip: float, z_wall_top: float, air_above: float, dx_far: float, dx_near: float,
                 dz_band: float, band_below: float, band_above: float) -> ChamberMesh:
    """The mesh. Whole band cells below and above still water, so still water is a face (setFields exact)."""
    n_below, n_above = max(1, round(band_below / dz_band)), max(1, round(band_above / dz_band))
    band_bottom, band_top = depth - n_below * dz_band, depth + n_above * dz_band
    dz_air = 2.0 * dx_near  # above the band: only air, or the splash of a steep wave
    wall_row = (graded_section(band_bottom - z_lip, dx_near, dz_band),
                Section(band_top - band_bottom, n_below + n_above),
                graded_section(z_wall_top - band_top, dz_band, dz_air))
    # bed cells three times the lip's: the laminar bed boundary layer is not resolved anyway
    rows = (Axis(0.0, (graded_section(z_lip, 3.0 * dx_near, dx_near),)),
            Axis(z_lip, wall_row),
            _uniform(z_wall_top, air_above, dz_air))
    x_front_inner = x_front_outer + wall_thickness
    columns = (_approach(x_front_outer, dx_far, dx_near),
               _uniform(x_front_outer, wall_thickness, dx_near),
               _uniform(x_front_inner, chamber_length, dx_near))
    return ChamberMesh(columns=columns, rows=rows, thickness=dx_near)
