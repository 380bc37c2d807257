"""Read the chamber case's `forces` function-object output (postProcessing/<name>/<time>/force.dat)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from coupling.foam_output import FoamOutputError


def read_force_file(path: Path) -> tuple[np.ndarray, np.ndarray]:
    """Times (n,) and total force (n, 3) in N: the first vector after the time on each row."""
    rows = []
    with open(path) as f:
        for line in f:
            if line.startswith("#") or not line.strip():
                continue
            values = line.replace("(", " ").replace(")", " ").split()
            if len(values) >= 4:  # a run killed while writing leaves a short last line
                rows.append([float(v) for v in values[:4]])
    if not rows:
        raise FoamOutputError(f"{path}: no force samples")
    data = np.asarray(rows)
    return data[:, 0], data[:, 1:4]


def read_forces(case_dir: Path, name: str) -> tuple[np.ndarray, np.ndarray]:
    """One forces function object's total force over its start-time folders (a restart adds one)."""
    root = case_dir / "postProcessing" / name
    files = sorted((f for p in root.glob("*") for f in (p / "force.dat", p / "forces.dat") if f.is_file()),
                   key=lambda f: float(f.parent.name))
    if not files:
        raise FoamOutputError(f"no force output {root}/<time>/force.dat: did interFoam run with the forces functions?")
    times, forces = zip(*(read_force_file(f) for f in files))
    t, force = np.concatenate(times), np.concatenate(forces)
    keep = np.append(t[1:] > t[:-1] + 1e-9, True)  # a restarted segment repeats a time: keep the later one
    return t[keep], force[keep]
