"""`make bench-sph`: SPH throughput on the DualSPHysics 2D dam-break validation case with its standard
options (scenes/dam_break_dualsphysics.toml), at about 21,000 and 166,000 particles, 1 and 2 threads.
Measures and saves; never fails on timing."""
from __future__ import annotations

import json
import os
import platform
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from . import REPO_ROOT
from .sph_run import run_sph

SCENE = REPO_ROOT / "scenes" / "dam_break_dualsphysics.toml"
# (dp, simulated span): the spans the reference measurements used.
SIZES = ((0.01, 0.6), (0.0035, 0.015))
# DualSPHysics 5.4 CPU build on this kind of machine, same cases (issue 3): M particle-steps/s.
DUALSPHYSICS = {(0.01, 1): 0.68, (0.01, 2): 1.16, (0.0035, 1): 0.90, (0.0035, 2): 1.33}


def bench_sph(out_json: Path, quick: bool = False, threads: tuple[int, ...] = (1, 2)) -> dict:
    cases = []
    for dp, span in SIZES:
        span = span / 10 if quick else span
        for n in threads:
            run = run_sph(SCENE, REPO_ROOT / "runs" / "bench" / f"dp{dp:g}_t{n}",
                          [f"resolution.dp={dp}", f"time.end={span}"], threads=n, ranks=1)
            s = run.summary
            cases.append({"dp": dp, "particles": s["particles"], "threads": s["threads"], "steps": s["steps"],
                          "sim_span_s": s["sim_time_s"], "wall_time_s": s["time_loop_wall_s"],
                          "particle_steps_per_s": s["particle_steps_per_s"], "status": s["status"],
                          "dualsphysics_particle_steps_per_s": DUALSPHYSICS.get((dp, n), 0) * 1e6})
            print(f"dp = {dp} m: {s['particles']} particles, {n} thread(s): {s['steps']} steps in "
                  f"{s['time_loop_wall_s']:.1f} s -> {s['particle_steps_per_s'] / 1e6:.2f} M particle-steps/s")
    for dp, _ in SIZES:
        one = next((c for c in cases if c["dp"] == dp and c["threads"] == 1), None)
        two = next((c for c in cases if c["dp"] == dp and c["threads"] == 2), None)
        if one and two:
            two["speedup_vs_1_thread"] = two["particle_steps_per_s"] / one["particle_steps_per_s"]
    result = {"case": "DualSPHysics 2D dam break (1 m x 2 m column, 4 m tank)", "quick": quick,
              "physics": {"kernel": "wendland_c2", "h": "sqrt(2) dp", "integrator": "verlet (Euler every 40)",
                          "viscosity": "artificial, alpha = 0.01", "density_diffusion": "fourtakas2019, delta = 0.1",
                          "c0": "20 sqrt(g 2 m)", "cfl": 0.2, "boundaries": "dynamic, 2 layers", "output": "none"},
              "machine": {"cpus": os.cpu_count(), "processor": platform.processor() or platform.machine()},
              "cases": cases}
    out_json.parent.mkdir(parents=True, exist_ok=True)
    out_json.write_text(json.dumps(result, indent=1))
    fig, ax = plt.subplots(figsize=(6, 4))
    for n in threads:
        pts = [c for c in cases if c["threads"] == n]
        ax.plot([c["particles"] for c in pts], [c["particle_steps_per_s"] / 1e6 for c in pts], "o-", label=f"this solver, {n} thread(s)")
        ax.plot([c["particles"] for c in pts], [c["dualsphysics_particle_steps_per_s"] / 1e6 for c in pts], "s--",
                label=f"DualSPHysics 5.4 CPU, {n} thread(s)")
    ax.set(xscale="log", xlabel="particles", ylabel="M particle-steps / s", title="2D dam break throughput")
    ax.legend()
    fig.savefig(out_json.with_suffix(".png"), dpi=120, bbox_inches="tight")
    print(f"wrote {out_json}")
    return result
