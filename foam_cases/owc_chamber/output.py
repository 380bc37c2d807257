"""Read the chamber case's function-object output: `forces` (postProcessing/<name>/<time>/force.dat) and
`surfaceFieldValue` (postProcessing/<name>/<time>/surfaceFieldValue.dat)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from coupling.foam_output import FoamOutputError


def _read_rows(path: Path, columns: int, what: str) -> np.ndarray:
    """The first `columns` numbers of each data row (vector brackets dropped), as (n, columns)."""
    rows = []
    with open(path) as f:
        for line in f:
            if line.startswith("#"):
                continue
            values = line.replace("(", " ").replace(")", " ").split()
            if len(values) >= columns:  # a run killed while writing leaves a short last line
                rows.append([float(v) for v in values[:columns]])
    if not rows:
        raise FoamOutputError(f"{path}: no {what} samples")
    return np.asarray(rows)


def read_force_file(path: Path) -> tuple[np.ndarray, np.ndarray]:
    """Times (n,) and total force (n, 3) in N: the first vector after the time on each row."""
    data = _read_rows(path, 4, "force")
    return data[:, 0], data[:, 1:4]


def read_value_file(path: Path) -> tuple[np.ndarray, np.ndarray]:
    """Times (n,) and the one value after the time on each row of a surfaceFieldValue file."""
    data = _read_rows(path, 2, "surfaceFieldValue")
    return data[:, 0], data[:, 1]


def _concatenated(case_dir: Path, name: str, file_names: tuple[str, ...], read, what: str):
    """A function object's output over its start-time folders (a restart adds one, repeating a time)."""
    root = case_dir / "postProcessing" / name
    files = sorted((f for p in root.glob("*") for f in (p / n for n in file_names) if f.is_file()),
                   key=lambda f: float(f.parent.name))
    if not files:
        raise FoamOutputError(f"no {what} output {root}/<time>/{file_names[0]}: did interFoam run with the {name} function?")
    times, values = zip(*(read(f) for f in files))
    t, v = np.concatenate(times), np.concatenate(values)
    keep = np.append(t[1:] > t[:-1] + 1e-9, True)  # keep the later of a repeated time
    return t[keep], v[keep]


def read_forces(case_dir: Path, name: str) -> tuple[np.ndarray, np.ndarray]:
    """One forces function object's total force (n, 3), N."""
    return _concatenated(case_dir, name, ("force.dat", "forces.dat"), read_force_file, "force")


def read_surface_value(case_dir: Path, name: str) -> tuple[np.ndarray, np.ndarray]:
    """One surfaceFieldValue function object's value (of its one field and operation)."""
    return _concatenated(case_dir, name, ("surfaceFieldValue.dat",), read_value_file, "surfaceFieldValue")
