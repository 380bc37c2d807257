"""What a `profile` paddle is handed: the far field's velocity at the coupling section, cell by cell, against
linear theory, and the volume flux of the profile the paddle follows against the far field's Q.

For each cell of coupling.h5's column below the trough: the first harmonic of u over the window, over linear
theory's a1 w cosh(k z) / sinh(k h) with the file's own a1 (the first harmonic of eta) and the linear k. Then
the profile as the solver builds it with `profile_linear_band = 0` (water cells, alpha >= 0.9; above the top one its velocity), integrated
from the bed to h + eta, against the far field's Q (alpha-weighted, the water's volume flux): first harmonic
and mean.

Run from the repository root: .venv/bin/python tools/coupling_kinematics.py COUPLING_H5 [T0 T1]
(the window defaults to the file's last three periods).
"""
from __future__ import annotations

import sys
from pathlib import Path

import h5py
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from workflows.analysis import fit_harmonics, wavenumber  # noqa: E402

WATER = 0.9  # the solver's threshold for a water cell (coupling_inflow.cpp)


def profile_flux(z: np.ndarray, dz: np.ndarray, u: np.ndarray, alpha: np.ndarray, eta: np.ndarray,
                 depth: float) -> np.ndarray:
    """Volume flux (m^2/s) of the water-cell profile, the top water cell's u above it, from the bed to h + eta."""
    lo, hi = z - dz / 2, z + dz / 2
    q = np.empty(len(eta))
    for i in range(len(eta)):
        wet = np.nonzero(alpha[i] >= WATER)[0]
        top = wet.max() if wet.size else 0
        profile = u[i, np.minimum(np.arange(len(z)), top)]
        q[i] = np.sum(profile * np.clip(np.minimum(hi, depth + eta[i]) - lo, 0.0, None))
    return q


def main(argv: list[str]) -> None:
    with h5py.File(argv[0], "r") as f:
        t, z, dz, u, alpha = (f[k][()] for k in ("t", "z", "dz", "u", "alpha"))
        eta, q = f["eta"][()], f["Q"][()]
        depth, period = float(f.attrs["depth"]), float(f.attrs["wave_period"])
    window = (float(argv[1]), float(argv[2])) if len(argv) > 2 else (t[-1] - 3 * period, t[-1])
    omega = 2 * np.pi / period
    k = float(wavenumber(omega, depth))
    a1 = fit_harmonics(t, eta, period, window=window).amplitudes[0]
    print(f"{argv[0]}: T = {period:g} s, h = {depth:g} m, a1 = {a1:.3f} m at x_c, window t = {window[0]:.1f}-{window[1]:.1f} s")
    print("   z (m)  dz (m)  u1 / linear")
    for i in np.nonzero(z < depth - a1)[0]:
        linear = a1 * omega * np.cosh(k * z[i]) / np.sinh(k * depth)
        print(f"  {z[i]:6.3f}  {dz[i]:6.3f}  {fit_harmonics(t, u[:, i], period, window=window).amplitudes[0] / linear:11.3f}")
    far, paddle = (fit_harmonics(t, v, period, window=window) for v in (q, profile_flux(z, dz, u, alpha, eta, depth)))
    print(f"volume flux, first harmonic: profile {paddle.amplitudes[0]:.3f} m^2/s, far field Q {far.amplitudes[0]:.3f} m^2/s "
          f"({paddle.amplitudes[0] / far.amplitudes[0]:.3f}); mean {paddle.mean:+.3f} and {far.mean:+.3f} m^2/s")


if __name__ == "__main__":
    main(sys.argv[1:])
