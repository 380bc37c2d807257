"""Read the far-field flume's probe output (postProcessing/<probes>/<startTime>/<field>) into arrays."""
from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

_PROBE_HEADER = re.compile(r"^#\s+Probe\s+\d+\s+\(")


class FoamOutputError(ValueError):
    """The probe output is missing, truncated or does not match the sampling layout."""


def read_probe_file(path: Path) -> tuple[np.ndarray, np.ndarray]:
    """Times (n,) and values (n, probes) for a scalar field or (n, probes, 3) for a vector field."""
    probes = 0
    rows: list[list[float]] = []
    with open(path) as f:
        for line in f:
            if line.startswith("#"):
                probes += bool(_PROBE_HEADER.match(line))
                continue
            if line.strip():
                rows.append([float(v) for v in line.replace("(", " ").replace(")", " ").split()])
    if probes == 0 or not rows:
        raise FoamOutputError(f"{path}: no probe header or no samples")
    width = {len(r) for r in rows}
    if len(width) != 1:
        # a run killed while writing leaves a short last line; anything else is corruption
        if len(rows[-1]) != max(width) and len({len(r) for r in rows[:-1]}) == 1:
            rows = rows[:-1]
        else:
            raise FoamOutputError(f"{path}: rows of different lengths {sorted(width)}")
    data = np.asarray(rows)
    components = (data.shape[1] - 1) // probes
    if components * probes + 1 != data.shape[1] or components not in (1, 3):
        raise FoamOutputError(f"{path}: {data.shape[1] - 1} values per row do not fit {probes} probes")
    values = data[:, 1:]
    return data[:, 0], values if components == 1 else values.reshape(len(data), probes, 3)


def read_probes(case_dir: Path, name: str, field: str) -> tuple[np.ndarray, np.ndarray]:
    """One probes function object's field over all its start-time folders (a restart adds one)."""
    root = case_dir / "postProcessing" / name
    folders = sorted((p for p in root.glob("*") if (p / field).is_file()), key=lambda p: float(p.name))
    if not folders:
        raise FoamOutputError(f"no probe output {root}/<time>/{field}: did interFoam run with the sampling functions?")
    times, values = zip(*(read_probe_file(p / field) for p in folders))
    t, v = np.concatenate(times), np.concatenate(values)
    # a restarted segment repeats its first sample time: keep the later one
    keep = np.append(t[1:] > t[:-1] + 1e-9, True) if len(folders) > 1 else np.ones(len(t), bool)
    return t[keep], v[keep]


@dataclass(frozen=True)
class ColumnSamples:
    """The coupling column: time, cell-centre z and cell heights, U and alpha.water per cell."""
    t: np.ndarray        # (nt,)
    z: np.ndarray        # (nz,)
    dz: np.ndarray       # (nz,)
    u: np.ndarray        # (nt, nz)
    w: np.ndarray        # (nt, nz)
    alpha: np.ndarray    # (nt, nz)


def elevation(alpha: np.ndarray, dz: np.ndarray, depth: float) -> np.ndarray:
    """η = Σ α dz − h over a column of cells (exact for the cell values, no interface reconstruction)."""
    return alpha @ dz - depth


def read_column(case_dir: Path, z_faces: np.ndarray) -> ColumnSamples:
    t_u, U = read_probes(case_dir, "coupling", "U")
    t_a, alpha = read_probes(case_dir, "coupling", "alpha.water")
    n = min(len(t_u), len(t_a))
    if not np.allclose(t_u[:n], t_a[:n]):
        raise FoamOutputError(f"{case_dir}: U and alpha.water sampled at different times")
    nz = len(z_faces) - 1
    if U.shape[1] != nz or alpha.shape[1] != nz:
        raise FoamOutputError(f"{case_dir}: {U.shape[1]} probes in the coupling column, the mesh has {nz} cells")
    return ColumnSamples(t=t_u[:n], z=0.5 * (z_faces[1:] + z_faces[:-1]), dz=np.diff(z_faces),
                         u=U[:n, :, 0], w=U[:n, :, 2], alpha=alpha[:n])


def read_gauges(case_dir: Path, names: list[str], z_faces: np.ndarray, depth: float) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """Time and η for each gauge column, in the order the builder wrote them."""
    t, alpha = read_probes(case_dir, "gauges", "alpha.water")
    nz = len(z_faces) - 1
    if alpha.shape[1] != nz * len(names):
        raise FoamOutputError(f"{case_dir}: {alpha.shape[1]} gauge probes, expected {len(names)} columns of {nz}")
    dz = np.diff(z_faces)
    columns = alpha.reshape(len(t), len(names), nz)
    return t, {name: elevation(columns[:, i], dz, depth) for i, name in enumerate(names)}
