"""Dam-break surge front against Martin & Moyce (1952) and Koshizuka & Oka (1996), and Ritter's
inviscid dry-bed solution x_front = a + 2 sqrt(g H) t (H = 2a), which no viscous front may lead."""
from __future__ import annotations

import csv
from dataclasses import dataclass
from pathlib import Path

import h5py
import numpy as np

from .. import REPO_ROOT
from ..analysis import G

REFERENCE = REPO_ROOT / "scenes" / "reference" / "dam_break_surge_front.csv"


@dataclass(frozen=True)
class SurgeFrontComparison:
    mean_relative_error: float          # pooled over every reference point with t0 <= T* <= t1
    mean_signed_error: float            # > 0: the model leads the measurements
    per_dataset: dict[str, float]
    n_points: int
    ahead_of_ritter_by: float           # largest (Z*_model - Z*_Ritter); <= 0 when never ahead
    window: tuple[float, float]


def read_reference(path: Path = REFERENCE) -> dict[str, np.ndarray]:
    rows: dict[str, list[tuple[float, float]]] = {}
    with open(path) as f:
        for row in csv.DictReader(line for line in f if not line.startswith("#")):
            rows.setdefault(row["dataset"], []).append((float(row["t_star"]), float(row["z_star"])))
    return {k: np.array(v) for k, v in rows.items()}


def compare(gauges_h5: Path, a: float, window: tuple[float, float] = (0.5, 3.0),
            reference: dict[str, np.ndarray] | None = None) -> SurgeFrontComparison:
    with h5py.File(gauges_h5, "r") as f:
        t = f["surge_front/t"][:]
        x = f["surge_front/value"][:]
    t_star = t * np.sqrt(2 * G / a)
    z_star = x / a
    if t_star[-1] < window[1]:
        raise ValueError(f"{gauges_h5}: the run ends at T* = {t_star[-1]:.2f}, before the window end T* = {window[1]}")
    reference = reference or read_reference()
    errors, signed, per = [], [], {}
    for name, pts in reference.items():
        m = (pts[:, 0] >= window[0]) & (pts[:, 0] <= window[1])
        if not m.any():
            continue
        model = np.interp(pts[m, 0], t_star, z_star)
        rel = (model - pts[m, 1]) / pts[m, 1]
        per[name] = float(np.mean(np.abs(rel)))
        errors += list(np.abs(rel))
        signed += list(rel)
    ritter = 1 + 2 * t_star  # (a + 2 sqrt(2 g a) t)/a in T* = t sqrt(2g/a)
    return SurgeFrontComparison(mean_relative_error=float(np.mean(errors)), mean_signed_error=float(np.mean(signed)),
                                per_dataset=per, n_points=len(errors),
                                ahead_of_ritter_by=float(np.max(z_star - ritter)), window=window)
