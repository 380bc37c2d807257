"""`make bench-mpi`: SPH throughput across MPI ranks on the 166,000-particle DualSPHysics 2D dam break
(scenes/dam_break_dualsphysics.toml at dp = 0.0035 m): 1 and 2 ranks of 1 thread, 1 rank of 2 threads,
and the plain (non-MPI) build on 1 thread for the cost of MPI on one rank; with the time each rank
spends in migration and halo exchange. Measures and saves; never fails on timing."""
from __future__ import annotations

import json
import os
import platform
import subprocess
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from . import REPO_ROOT
from .sph_run import run_sph

SCENE = REPO_ROOT / "scenes" / "dam_break_dualsphysics.toml"
DP, SPAN = 0.0035, 0.015  # the large case of `make bench-sph`, over its span
PLAIN_BIN = REPO_ROOT / "build-plain" / "bin" / "sph"  # `make bench-mpi` builds it with -DSPH_WITH_MPI=OFF


def _case(label: str, ranks: int, threads: int, span: float, binary: Path | None = None) -> dict:
    out = REPO_ROOT / "runs" / "bench_mpi" / label
    env_bin = os.environ.get("SPH_BIN")
    if binary is not None:
        os.environ["SPH_BIN"] = str(binary)
    try:
        run = run_sph(SCENE, out, [f"resolution.dp={DP}", f"time.end={span}", "output.snapshot_interval=0",
                                   "output.final_snapshot=false"], threads=threads, ranks=ranks)
    finally:
        if binary is not None:
            if env_bin is None:
                os.environ.pop("SPH_BIN", None)
            else:
                os.environ["SPH_BIN"] = env_bin
    s = run.summary
    mpi = s.get("mpi") or {}
    case = {"label": label, "ranks": s.get("ranks", 1), "threads": s["threads"], "mpi_build": binary is None,
            "particles": s["particles"], "steps": s["steps"], "sim_span_s": s["sim_time_s"],
            "wall_time_s": s["time_loop_wall_s"], "particle_steps_per_s": s["particle_steps_per_s"],
            "status": s["status"], "halo_exchange_s": mpi.get("halo_exchange_s_max", 0.0),
            "halo_fraction": mpi.get("halo_fraction", 0.0), "mean_ghosts_per_rank": mpi.get("mean_ghosts_per_rank", 0),
            "halo_local_work_s": mpi.get("halo_local_work_s_max", 0.0), "mpi_calls_s": mpi.get("mpi_calls_s_max", 0.0),
            "force_evaluations": s["force_evaluations"], "load_average_before": os.getloadavg()[0],
            "rebalances": mpi.get("rebalances", 0), "slab_cuts": mpi.get("slab_cuts")}
    print(f"{label}: {case['particles']} particles, {case['ranks']} rank(s) x {case['threads']} thread(s): "
          f"{case['steps']} steps in {case['wall_time_s']:.1f} s -> {case['particle_steps_per_s'] / 1e6:.2f} M "
          f"particle-steps/s; halo exchange {100 * case['halo_fraction']:.1f} % of the loop", flush=True)
    return case


def bench_mpi(out_json: Path, quick: bool = False) -> dict:
    span = SPAN / 10 if quick else SPAN
    plain = Path(os.environ.get("SPH_PLAIN_BIN", PLAIN_BIN))
    cases = []
    # The two single-rank runs back to back: their ratio is the cost of MPI on one rank.
    if plain.is_file():
        cases.append(_case("plain_1thread", 1, 1, span, binary=plain))
    else:
        print(f"no plain (non-MPI) build at {plain}: the 1-rank MPI overhead is not measured "
              "(`make bench-mpi` builds it; or set SPH_PLAIN_BIN)")
    cases.append(_case("mpi_1rank_1thread", 1, 1, span))
    cases.append(_case("mpi_2ranks_1thread", 2, 1, span))
    cases.append(_case("mpi_1rank_2threads", 1, 2, span))
    by = {c["label"]: c for c in cases}
    one = by["mpi_1rank_1thread"]["particle_steps_per_s"]
    for c in cases:
        c["speedup_vs_1rank_1thread"] = c["particle_steps_per_s"] / one if one else 0.0
    result = {"case": "DualSPHysics 2D dam break (1 m x 2 m column, 4 m tank), dp = 0.0035 m", "quick": quick,
              "note": "1 rank runs the MPI build without a decomposition (the sph binary under mpirun -np 1); "
                      "halo_fraction: share of the time loop one rank spends dropping old ghosts, migrating "
                      "particles, exchanging the halo (waits included) and reducing the time step",
              "target": "2 ranks >= 1.7 x 1 rank (1 thread each); 1 rank under MPI within 5 % of the plain build",
              "machine": {"cpus": os.cpu_count(), "processor": platform.processor() or platform.machine(),
                          "load_average_at_end": os.getloadavg()},
              "cases": cases}
    if "plain_1thread" in by:
        result["mpi_1rank_overhead_vs_plain"] = by["plain_1thread"]["particle_steps_per_s"] / one - 1 if one else 0.0
    result["speedup_2ranks_vs_1rank"] = by["mpi_2ranks_1thread"]["speedup_vs_1rank_1thread"]
    out_json.parent.mkdir(parents=True, exist_ok=True)
    out_json.write_text(json.dumps(result, indent=1))
    fig, ax = plt.subplots(figsize=(6.5, 4))
    labels = [c["label"].replace("_", "\n") for c in cases]
    bars = ax.bar(labels, [c["particle_steps_per_s"] / 1e6 for c in cases],
                  color=["0.6" if not c["mpi_build"] else "C0" if c["ranks"] > 1 else "C1" for c in cases])
    for b, c in zip(bars, cases):
        note = f"{c['speedup_vs_1rank_1thread']:.2f}x"
        if c["ranks"] > 1:
            note += f"\nhalo {100 * c['halo_fraction']:.0f} %"
        ax.annotate(note, (b.get_x() + b.get_width() / 2, b.get_height()), ha="center", va="bottom", fontsize=8)
    ax.set(ylabel="M particle-steps / s", title=f"2D dam break, {cases[-1]['particles']} particles, "
                                                  f"{os.cpu_count()} cores")
    ax.margins(y=0.2)
    fig.savefig(out_json.with_suffix(".png"), dpi=120, bbox_inches="tight")
    print(f"wrote {out_json}")
    return result
