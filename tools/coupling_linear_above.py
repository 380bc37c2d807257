"""A diagnostic copy of a coupling file: its water cells above z_ref take u(z_ref, t) cosh(k z) / cosh(k z_ref)
(the linear wavenumber of the file's period), which fills interFoam's velocity hole under the trough with the
linear shape; everything else is unchanged. Drive a `profile` run with it through
`--set wall[1].motion.coupling_file=OUT` to see what that hole costs (README, coupled flume).

Run from the repository root: .venv/bin/python tools/coupling_linear_above.py IN.h5 OUT.h5 Z_REF
"""
from __future__ import annotations

import shutil
import sys
from pathlib import Path

import h5py
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from coupling_kinematics import WATER  # noqa: E402

from workflows.analysis import wavenumber  # noqa: E402


def main(argv: list[str]) -> None:
    src, dst, z_ref = argv[0], argv[1], float(argv[2])
    shutil.copy(src, dst)
    with h5py.File(dst, "r+") as f:
        z, u, alpha = f["z"][()], f["u"][()], f["alpha"][()]
        k = float(wavenumber(2 * np.pi / float(f.attrs["wave_period"]), float(f.attrs["depth"])))
        ref = int(np.argmin(np.abs(z - z_ref)))
        cells = (z > z[ref])[None, :] & (alpha >= WATER)
        shape = np.cosh(k * z) / np.cosh(k * z[ref])
        f["u"][...] = np.where(cells, u[:, ref:ref + 1] * shape[None, :], u)
    print(f"{dst}: above the cell at z = {z[ref]:.3f} m, {cells.sum(axis=1).mean():.1f} water cells per sample "
          f"take its u times cosh(k z) / cosh(k z_ref), k = {k:.4f} 1/m")


if __name__ == "__main__":
    main(sys.argv[1:])
