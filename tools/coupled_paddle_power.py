"""Where the coupled flume's T = 4 s deficit (issue 6) is made: the validation's coupled case at T = 4 s
(`scene_for(4, MODE, dp=DP)`, H = 2 m, h = 10 m) with elevation gauges at 0.1 ... 1 L from the coupling section,
each compared with the far field at the same x. Prints the first harmonic of both models along the flume, the
power the paddle puts into the water (`power_into_water`: its log's force and velocity per body, less their
means, over the 0.5 L and 1 L gauges' windows) and the linear energy flux 1/2 rho g a1^2 c_g of each gauge's a1.
As the validation's cases, both modes are energy-calibrated (a few SPH runs; the README's figures of this tool
before that were the first, uncalibrated one).

Run from the repository root: .venv/bin/python tools/coupled_paddle_power.py [MODE [DP]] (defaults flux_piston,
0.2; about 6 minutes per SPH run on 2 threads at dp = 0.2 m, 13 minutes at 0.15 m, plus the far field's 3 minutes).
Output in runs/exp/coupled_paddle_power/T4_MODE[_dpDP]/ (results.json; the stages are cached by their inputs).
"""
import json
import sys
from pathlib import Path

import h5py
import numpy as np

from workflows.analysis import G, fit_harmonics, group_velocity, wavelength
from workflows.analysis.stream_function_rienecker_fenton1981 import RHO
from workflows.coupled import paddle_log, power_into_water, run_coupled
from workflows.validation.coupled_flume import scene_for

mode = sys.argv[1] if len(sys.argv) > 1 else "flux_piston"
dp = float(sys.argv[2]) if len(sys.argv) > 2 else 0.2
T, depth = 4.0, 10.0
s = scene_for(T, mode, dp=dp)
L = wavelength(T, depth)
s["gauge"] = [{"name": f"eta_{f:g}L", "kind": "elevation", "x": f * L, "still_water_level": 10.0}
              for f in (0.1, 0.25, 0.5, 0.75, 1.0)]
s["scene"]["name"] += "_power"
out = Path(f"runs/exp/coupled_paddle_power/T4_{mode}" + ("" if dp == 0.2 else f"_dp{dp:g}"))
r = json.loads(run_coupled(s, out, progress=False, threads=2).read_text())
cg = group_velocity(T, depth)
print(f"L = {L:.2f} m, cg = {cg:.3f} m/s, SPH wall {r['sph_summary']['wall_time_s']:.0f} s")
for x in r["gauges"]:
    print(f"{x['name']:>9}: x {x['x_sph']:6.2f}  SPH a1 {x['amplitude_sph']:.4f}  RANS a1 {x['amplitude_rans']:.4f}"
          f"  ratio {x['amplitude_ratio']:.3f}  dphi {x['phase_diff_deg']:+.1f}  window {x['window']}")
with h5py.File(Path(r["near_field"]) / "gauges.h5") as f:
    pad = paddle_log(f)
    tp, force, velocity = pad["t"][()], pad["layer_force"][()], pad["layer_velocity"][()]
fx = force.sum(axis=1)
for name in ("eta_0.5L", "eta_1L"):
    w = next(x for x in r["gauges"] if x["name"] == name)["window"]
    P = power_into_water(tp, force, velocity, tuple(w))
    fit = fit_harmonics(tp, fx - np.mean(fx), T, window=tuple(w))
    print(f"window of {name} {w}: power into the water {P / 1e3:+.2f} kW/m; force F1 {fit.amplitudes[0] / 1e3:.1f} kN/m")
for x in r["gauges"]:
    for who in ("sph", "rans"):
        a = x[f"amplitude_{who}"]
        print(f"{x['name']:>9} {who}: linear flux of a1 {0.5 * RHO * G * a * a * cg / 1e3:.2f} kW/m")
