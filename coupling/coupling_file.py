"""Write and read coupling.h5, the far field's hand-over to the SPH near field (schema: SCHEMA.md)."""
from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import h5py
import numpy as np

SCHEMA = "owc-coupling/1"
UNITS = {"t": "s", "z": "m", "dz": "m", "u": "m/s", "w": "m/s", "alpha": "1", "eta": "m", "Q": "m^2/s",
         "x": "m", "depth": "m", "wave_height": "m", "wave_period": "s", "x_c": "m"}


@dataclass
class CouplingData:
    t: np.ndarray
    z: np.ndarray
    dz: np.ndarray
    u: np.ndarray
    w: np.ndarray
    alpha: np.ndarray
    eta: np.ndarray
    Q: np.ndarray
    gauges: dict[str, tuple[float, np.ndarray]]   # name -> (x, eta(t))
    metadata: dict = field(default_factory=dict)
    checks: list[dict] = field(default_factory=list)
    numbers: dict[str, float] = field(default_factory=dict)


def volume_flux(u: np.ndarray, alpha: np.ndarray, dz: np.ndarray) -> np.ndarray:
    """Q(t) = ∫ α u dz over the column: α weights the cut cell at the surface and removes the air."""
    return (alpha * u) @ dz


def write_coupling(path: Path, data: CouplingData) -> None:
    """Write to `path` (the caller renames it into place once complete)."""
    with h5py.File(path, "w") as f:
        f.attrs["schema"] = SCHEMA
        for key, value in data.metadata.items():
            f.attrs[key] = value
        f.attrs["units"] = json.dumps(UNITS)
        for name in ("t", "z", "dz", "u", "w", "alpha", "eta", "Q"):
            ds = f.create_dataset(name, data=getattr(data, name), compression="gzip" if name in ("u", "w", "alpha") else None)
            ds.attrs["units"] = UNITS[name]
        g = f.create_group("gauges")
        for name, (x, eta) in data.gauges.items():
            gg = g.create_group(name)
            gg.attrs["x"] = x
            gg.create_dataset("eta", data=eta).attrs["units"] = "m"
        c = f.create_group("checks")
        c.attrs["all_ok"] = all(chk["ok"] for chk in data.checks)
        for key, value in data.numbers.items():
            c.attrs[key] = value
        for chk in data.checks:
            cg = c.create_group(chk["name"])
            for key, value in chk.items():
                if key != "name":
                    cg.attrs[key] = value


def read_coupling(path: Path) -> CouplingData:
    with h5py.File(path, "r") as f:
        if f.attrs.get("schema") != SCHEMA:
            raise ValueError(f"{path}: schema {f.attrs.get('schema')!r}, expected {SCHEMA!r}")
        arrays = {name: f[name][()] for name in ("t", "z", "dz", "u", "w", "alpha", "eta", "Q")}
        gauges = {name: (float(g.attrs["x"]), g["eta"][()]) for name, g in f["gauges"].items()}
        meta = {k: (v.item() if isinstance(v, np.generic) else v) for k, v in f.attrs.items()}
        checks = [{"name": name, **{k: (v.item() if isinstance(v, np.generic) else v) for k, v in g.attrs.items()}}
                  for name, g in f["checks"].items()]
        numbers = {k: float(v) for k, v in f["checks"].attrs.items() if k != "all_ok"}
    return CouplingData(gauges=gauges, metadata=meta, checks=checks, numbers=numbers, **arrays)
