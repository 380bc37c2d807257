"""Where the SPH piston flume loses wave height at T = 4 s (issue 6's T = 4 s deficit): the SPH part of the
coupled flume of `make validate CASES=coupled_flume` at period T (`scene_for(T)`), its paddle an absorbing
Biesel piston of the far field's wave, with elevation gauges every L/16 from the paddle to 1.25 L (the paddle's
log has the force on it), and particle snapshots every T/20. Prints, along the flume, the first harmonic (and
the second's share) read by the elevation gauge and by the water volume of a 1 m column of particles (an
independent gauge: no kernel, no threshold), and the mean energy flux through the section computed from the
particles, sum V (p + rho |u|^2 / 2 + rho g (z - h)) u over the column, against the linear flux
1/2 rho g a1^2 c_g of the first harmonic read there; then the paddle's amplitude against Biesel's and the
mean power it puts in.

Run from the repository root: .venv/bin/python tools/piston_near_field_budget.py [T [H [THEORY]]] [KEY=VALUE ...]
(defaults 4, the scene's H, biesel; 4 minutes on 2 threads at T = 4 s; H = 0.5 m is the near-linear reference;
KEY=VALUE as `sph run --set`, e.g. physics.gradient_correction=bonet_lok1999 wall[1].motion.absorption=linear).
The run is cached under runs/cache/ by its scene and the solver binary (a rerun does no work); its folder is
printed first.
"""
from __future__ import annotations

import sys
from pathlib import Path

import h5py
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from workflows.analysis import G, fit_harmonics, group_velocity, piston_m1, wavelength  # noqa: E402
from workflows.analysis.stream_function_rienecker_fenton1981 import RHO  # noqa: E402
from workflows.coupled import paddle_log, plan_coupled, power_into_water, standalone_sph_scene  # noqa: E402
from workflows.scene_file import apply_overrides  # noqa: E402
from workflows.sph_run import run_sph_cached  # noqa: E402
from workflows.validation.coupled_flume import scene_for  # noqa: E402

STEPS_PER_L = 16
GAUGES = range(1, int(1.25 * STEPS_PER_L) + 1)  # g01 ... g20: every L/16 to 1.25 L
SNAPSHOTS_PER_PERIOD = 20
COLUMN_WIDTH = 1.0  # m: five particles at dp = 0.2 m; its average of a cos(kx) is sinc(k w / 2), corrected below


def budget_scene(period: float, height: float | None, theory: str) -> tuple[dict, float, float, float]:
    """The SPH part of scene_for(period) with a standalone piston; also its depth, wave height and L."""
    p = plan_coupled(scene_for(period))
    depth, height = p.depth, p.height if height is None else height
    scene = standalone_sph_scene(p, theory, height)
    length = float(wavelength(period, depth))
    scene["gauge"] = [{"name": f"g{n:02d}", "kind": "elevation", "x": p.face_x + n * length / STEPS_PER_L,
                       "still_water_level": depth} for n in GAUGES]
    scene["output"]["snapshot_interval"] = period / SNAPSHOTS_PER_PERIOD
    scene["scene"].update(name=f"piston_budget_T{period:g}_H{height:g}_{theory}",
                          description=f"SPH-only piston flume of the coupled flume's geometry, T = {period:g} s, H = {height:g} m")
    return scene, depth, height, length


def section_budget(run_dir: Path, xs: list[float], window: tuple[float, float], period: float, depth: float,
                   particle_mass: float, length: float) -> tuple[np.ndarray, np.ndarray]:
    """At each x, from the snapshots in the window: the first-harmonic amplitude of the water-column gauge
    (particle volume in a column of COLUMN_WIDTH over the width, less the depth) and the mean energy flux."""
    times, eta, flux = [], [], []
    for snap in sorted((run_dir / "particles").glob("snap_*.h5")):
        with h5py.File(snap, "r") as f:
            t = float(f.attrs["time"])
            if not window[0] <= t < window[1]:
                continue
            fluid = f["kind"][()] == 0
            x, z, u, w, p, rho = (f[k][()][fluid].astype(float) for k in ("x", "z", "vx", "vz", "pressure", "rho"))
        volume = particle_mass / rho
        e_row, f_row = [], []
        for xg in xs:
            c = np.abs(x - xg) < COLUMN_WIDTH / 2
            e_row.append(volume[c].sum() / COLUMN_WIDTH - depth)
            work = p[c] + 0.5 * rho[c] * (u[c] ** 2 + w[c] ** 2) + RHO * G * (z[c] - depth)
            f_row.append(np.sum(volume[c] * work * u[c]) / COLUMN_WIDTH)
        times.append(t)
        eta.append(e_row)
        flux.append(f_row)
    times, eta, flux = np.array(times), np.array(eta), np.array(flux)
    smoothing = np.sinc(COLUMN_WIDTH / length)  # np.sinc(y) = sin(pi y) / (pi y), here y = k w / (2 pi)
    column_a1 = np.array([fit_harmonics(times, eta[:, i], period).amplitudes[0] / smoothing for i in range(len(xs))])
    return column_a1, flux.mean(axis=0)


def main(argv: list[str]) -> None:
    overrides = [a for a in argv if "=" in a]
    argv = [a for a in argv if "=" not in a]
    period = float(argv[0]) if argv else 4.0
    height = float(argv[1]) if len(argv) > 1 else None
    theory = argv[2] if len(argv) > 2 else "biesel"
    scene, depth, height, length = budget_scene(period, height, theory)
    apply_overrides(scene, overrides, "piston_near_field_budget")
    run_dir, _ = run_sph_cached(scene, threads=None)
    end = float(scene["time"]["end"])
    window = (end - 4 * period - 0.1 * period, end - 0.1 * period)  # the last four whole periods
    cg = float(group_velocity(period, depth))
    flux = lambda a: 0.5 * RHO * G * a * a * cg  # noqa: E731
    print(f"{run_dir}\nT = {period:g} s, H = {height:g} m, h = {depth:g} m, L = {length:.2f} m, {theory}; "
          f"window t = {window[0]:.1f}-{window[1]:.1f} s")
    column_a1, section_flux = section_budget(
        run_dir, [g["x"] for g in scene["gauge"] if g["kind"] == "elevation"], window, period, depth,
        RHO * float(scene["resolution"]["dp"]) ** 2, length)
    print("  x/L     gauge a1/(H/2)  a2/a1  column a1/(H/2)  flux (kW/m)  flux / linear flux of the gauge's a1")
    with h5py.File(run_dir / "gauges.h5", "r") as f:
        a1 = {}
        for i, n in enumerate(GAUGES):
            g = f[f"g{n:02d}"]
            t, v = g["t"][:], g["value"][:]
            ok = np.isfinite(v)
            fit = fit_harmonics(t[ok], v[ok], period, window=window)
            a1[n] = fit.amplitudes[0]
            print(f"  {n / STEPS_PER_L:.4f}  {a1[n] / (height / 2):14.3f}  {fit.amplitudes[1] / a1[n]:5.3f}  "
                  f"{column_a1[i] / (height / 2):15.3f}  {section_flux[i] / 1e3:11.2f}  {section_flux[i] / flux(a1[n]):8.3f}")
        paddle = paddle_log(f)
        x = fit_harmonics(paddle["t"][:], paddle["value"][:], period, window=window)
        power = power_into_water(paddle["t"][:], paddle["layer_force"][:], paddle["layer_velocity"][:], window)
    biesel = height / piston_m1(period, depth) / 2
    print(f"paddle amplitude {x.amplitudes[0]:.4f} m = {x.amplitudes[0] / biesel:.3f} of Biesel's S/2 = {biesel:.4f} m")
    half, one = a1[STEPS_PER_L // 2], a1[STEPS_PER_L]
    print(f"power in {power:.0f} W/m; linear flux of the target wave {flux(height / 2):.0f} W/m, of the wave at "
          f"0.5 L {flux(half):.0f} W/m, at 1 L {flux(one):.0f} W/m")


if __name__ == "__main__":
    main(sys.argv[1:])
