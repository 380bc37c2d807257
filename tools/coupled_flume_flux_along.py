"""Where a coupled flume's wave energy goes: the paddle's power against the mean energy flux through sections
along the SPH flume and the water-column a1 there (both from particle snapshots, as
tools/piston_near_field_budget.py computes them), over the run's last four whole periods.

The run is a validation case's SPH stage rerun with snapshots, e.g. for T = 4 s, `profile`:
  build/bin/sph run runs/validation/coupled_flume_T4_profile/near_field/scene.toml \
      --set output.snapshot_interval=0.2 --out runs/flux_T4_profile --threads 2
(about 8 min on 2 threads), then, from the repository root (the far field's a1 and flux from the case's
runs/validation/<case>/far_field/coupling.h5):
  .venv/bin/python tools/coupled_flume_flux_along.py 4 profile runs/flux_T4_profile
"""
from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from piston_near_field_budget import section_budget  # noqa: E402

from workflows.analysis import wavelength  # noqa: E402
from workflows.analysis.stream_function_rienecker_fenton1981 import RHO  # noqa: E402
from workflows.coupled import far_field_energy_flux, paddle_power, plan_coupled  # noqa: E402
from workflows.validation.coupled_flume import scene_for  # noqa: E402

SECTIONS = (0.0625, 0.125, 0.25, 0.375, 0.5, 0.75, 1.0)  # distance from the paddle face, wavelengths


def main(argv: list[str]) -> None:
    period, mode, run = float(argv[0]), argv[1], Path(argv[2])
    p = plan_coupled(scene_for(period, mode))
    coupling = Path(f"runs/validation/coupled_flume_T{period:g}_{mode}/far_field/coupling.h5")
    a1, target = far_field_energy_flux(p, coupling)
    power, window = paddle_power(p, run / "gauges.h5")
    length = float(wavelength(period, p.depth))
    last = (window[1] - 4.1 * period, window[1] - 0.1 * period)
    xs = [p.face_x + s * length for s in SECTIONS]
    column_a1, flux = section_budget(run, xs, last, period, p.depth, RHO * float(p.sph_scene["resolution"]["dp"]) ** 2, length)
    print(f"{run}: paddle power {power:.0f} W/m ({power / target:.3f} of the far field's flux {target:.0f} W/m); "
          f"t = {last[0]:.1f}-{last[1]:.1f} s")
    for s, a, f in zip(SECTIONS, column_a1, flux):
        print(f"  x = {s:.4f} L  column a1 {a:.3f} m ({a / a1:.3f} of the far field's at x_c)  flux {f:.0f} W/m "
              f"({f / power:.3f} of the paddle's power)")


if __name__ == "__main__":
    main(sys.argv[1:])
