"""`make run`: the main job. The canonical chamber (DESIGN.md §6) at T = 7 s, H = 2 m, quick resolution:
the incident-only interFoam far field drives the coupled SPH near field, the full RANS chamber runs beside
it, both are analysed against the same incident wave, and a report is written. Every stage is cached, so
a second `make run` only reprints the figures."""
from __future__ import annotations

import time
from pathlib import Path

from .coupled import write_json
from .owc_study import run_case, spec_with
from .report import plot_snapshot, plot_timeseries, write_report
from .studies import QUICK

SPEC = spec_with(QUICK, period=7.0, height=2.0)


def main_job(out: Path, threads: int | None = None) -> int:
    t0 = time.perf_counter()
    print(f"main job: OWC chamber, H = {SPEC.height:g} m, T = {SPEC.period:g} s, h = 10 m; SPH dp = {SPEC.dp:g} m "
          f"(coupled, {SPEC.mode}), RANS {SPEC.rans_cells_per_height:g} cells per H, far field dp = {SPEC.far_field_dp:g} m")
    rows = run_case(SPEC, out / "case", progress=True, threads=threads)
    write_json(out / "results.json", {"study": "main", "cases": rows})
    sph, rans = rows
    report = out / "report"
    report.mkdir(parents=True, exist_ok=True)
    plots = [("time series (analysis window shaded)",
              plot_timeseries(Path(sph["run_dir"]) / "gauges.h5", Path(rans["run_dir"]) / "series.h5",
                              Path(sph["run_dir"]) / "coupling.h5", sph["window"], report / "timeseries.png"))]
    snap = plot_snapshot(Path(sph["run_dir"]) / "particles", report / "snapshot.png")
    if snap:
        plots.append(("SPH particles coloured by pressure (last snapshot)", snap))
    summary = [f"K (harmonic fit): SPH {sph['K']:.3f}, RANS {rans['K']:.3f}; phi_deg: SPH {sph['phi_deg']:.1f}, "
               f"RANS {rans['phi_deg']:.1f} (lag of eta_in behind the incident wave at the front-wall face).",
               "Quick resolution: a pipeline check, not the study's accuracy (see make study-resolution)."]
    page = write_report(report, "Main job: OWC chamber at T = 7 s, H = 2 m", summary, rows,
                        {"spec": SPEC.__dict__, "command": "make run"}, plots)
    for r in rows:
        cond = "" if r["phi_out_in_well_conditioned"] else " (ill-conditioned: eta_out near a node)"
        print(f"  {r['model'].upper():4s}: K = {r['K']:.3f} (zero-crossing {r['K_zero_crossing']:.3f}, own-gauge incident "
              f"{r['K_separated']:.3f}; spread over the window's periods {r['K_period_spread']:.2f}), "
              f"phi = {r['phi_deg']:.1f} deg, phi_out_in = {r['phi_out_in_deg']:.1f} deg{cond}, "
              f"reflection {r['reflection']:.2f}, wall time {r['wall_time_s']:.0f} s")
    print(f"main job done in {time.perf_counter() - t0:.0f} s: report {page}")
    return 0
