"""`make run`: the main job. Until the coupled chamber workflow exists it runs the most complete
pipeline available: the SPH dam break at its validation resolution (compared with the measurements)
and the incident-only interFoam far field that will drive the SPH near field (coupling.h5 with checks)."""
from __future__ import annotations

import json
import time
from pathlib import Path

from . import REPO_ROOT, scene_file
from .far_field import run_far_field
from .sph_run import run_sph
from .validation import dam_break

SCENES = REPO_ROOT / "scenes"


def main_job(out: Path, threads: int | None = None) -> int:
    out.mkdir(parents=True, exist_ok=True)
    report: dict = {"stages": []}
    print("main job: (1) SPH dam break, scenes/dam_break.toml, a/dp = 50, against Martin & Moyce / Koshizuka & Oka")
    t0 = time.perf_counter()
    sph = run_sph(SCENES / "dam_break.toml", out / "dam_break", threads=threads)
    cmp = dam_break.compare(out / "dam_break" / "gauges.h5", a=0.5)
    s = sph.summary
    print(f"  {s['status']}: {s['particles']} particles, {s['steps']} steps in {s['wall_time_s']:.1f} s "
          f"({s['particle_steps_per_s'] / 1e6:.2f} M particle-steps/s, {s['threads']} threads)")
    print(f"  surge front: mean relative error {100 * cmp.mean_relative_error:.1f} % over 0.5 <= T* <= 3 "
          f"({cmp.n_points} points; model leads by {100 * cmp.mean_signed_error:+.1f} % on average; "
          f"{'never ahead of' if cmp.ahead_of_ritter_by <= 0 else 'AHEAD of'} Ritter's front)")
    report["stages"].append({"stage": "sph dam_break", "summary": s, "surge_front": cmp.__dict__,
                             "wall_s": time.perf_counter() - t0})

    print("main job: (2) interFoam far field, scenes/far_field.toml (h = 10 m, H = 2 m, T = 7 s) -> coupling.h5")
    t0 = time.perf_counter()
    path = run_far_field(scene_file.load(SCENES / "far_field.toml"), out / "far_field", progress=True)
    ff = json.loads((out / "far_field" / "summary.json").read_text())
    for c in ff["checks"]:
        print(f"  check {c['name']}: {'ok' if c['ok'] else 'FAILED'} ({c['detail']})")
    print(f"  coupling file: {path}")
    report["stages"].append({"stage": "far_field", "summary": ff, "wall_s": time.perf_counter() - t0})
    (out / "main_job.json").write_text(json.dumps(report, indent=1, default=str))
    print(f"main job done: {out / 'main_job.json'}")
    return 0 if sph.ok else 3
