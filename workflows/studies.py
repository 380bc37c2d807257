"""The paper's three studies (Didier et al. 2016) as sweeps of chamber cases, SPH against RANS:

- resonance: H = 2 m, T = 4, 5, ..., 12 s: K(T) and phi(T);
- resolution: T = 7 s, three or more SPH particle sizes and two RANS meshes: K, phi and wall time;
- rough: T = 9 s, H = 1 ... 6 m: K, front- and back-wall force peaks, snapshots of the breaking.

Each writes `results.json` ({"cases": [row, ...]}, a row per model and case, see owc_study.run_case) and a
report (HTML + Markdown, PNG plots, the settings) into its folder. Cases run on a local process pool
(`jobs` at a time); under `mpirun -np N python -m workflows sweep ...` the ranks share them (mpi4py);
`--slurm` writes a job-array script and its report job instead of running. Every finished case leaves its rows in
`cases/<case>/rows.json` at once, whichever way it ran, so a sweep that is interrupted (or an array task, or an
MPI rank) loses no finished case: the next sweep reads them back with results.json and runs only the rest (and
every stage is cached anyway).
"""
from __future__ import annotations

import json
import os
import traceback
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from foam_cases.owc_chamber import band_cell_height

from . import REPO_ROOT
from .analysis.owc_matched_eigenfunctions import linear_chamber_response
from .analysis.richardson import richardson
from .coupled import write_json
from .owc_study import ChamberSpec, run_case, spec_with
from .report import (plot_convergence, plot_cost_error, plot_force_peaks, plot_snapshot, plot_sweep, plot_timeseries,
                     write_report)

__all__ = ["STUDIES", "Study", "convergence", "run_study", "slurm_script", "sph_sizes", "standard_error", "study_cases"]

# Study resolution: H/dp = 10 for the SPH (as the paper's finest), 10 cells per H for the RANS.
FULL = ChamberSpec(dp=0.2, rans_cells_per_height=10.0, far_field_dp=0.1, analysis_periods=4.0)
# Quick: minutes per case on 2 cores; the physics is coarse (H/dp = 8 in the SPH, 5 cells per H).
QUICK = ChamberSpec(dp=0.25, rans_cells_per_height=5.0, far_field_dp=0.2, analysis_periods=3.0)


@dataclass(frozen=True)
class Study:
    name: str
    title: str
    cases: tuple[ChamberSpec, ...]
    models: tuple[tuple[str, ...], ...]   # per case: which models run (a resolution study varies them apart)


def study_cases(name: str, quick: bool) -> Study:
    base = QUICK if quick else FULL
    if name == "resonance":
        periods = (5.0, 7.0, 9.0) if quick else tuple(float(T) for T in range(4, 13))
        cases = tuple(spec_with(base, period=T) for T in periods)
        return Study(name, "Resonance: K(T) and phi(T), H = 2 m", cases, (("sph", "rans"),) * len(cases))
    if name == "resolution":
        sph = (0.33, 0.25) if quick else (0.33, 0.25, 0.2, 0.15, 0.125)
        rans = ((5.0, 0), (5.0, 1)) if quick else ((10.0, 0), (10.0, 1))
        cases = tuple(spec_with(base, dp=dp) for dp in sph) + tuple(
            spec_with(base, rans_cells_per_height=c, rans_mesh_level=lvl) for c, lvl in rans)
        models = (("sph",),) * len(sph) + (("rans",),) * len(rans)
        return Study(name, "Resolution: T = 7 s, H = 2 m", cases, models)
    if name == "rough":
        heights = (1.0, 4.0) if quick else (1.0, 2.0, 3.0, 4.0, 5.0, 6.0)
        cases = tuple(spec_with(base, period=9.0, height=H) for H in heights)
        return Study(name, "Rough seas: T = 9 s, H = 1 ... 6 m", cases, (("sph", "rans"),) * len(cases))
    raise ValueError(f"study {name!r} is not valid; valid: {', '.join(STUDIES)}")


STUDIES = ("resonance", "resolution", "rough")


def _case_dir(out: Path, spec: ChamberSpec) -> Path:
    return out / "cases" / f"H{spec.height:g}_T{spec.period:g}_dp{spec.dp:g}_c{spec.rans_cells_per_height:g}_l{spec.rans_mesh_level}"


ROWS_FILE = "rows.json"  # a finished case's rows, in its case folder


def _run_one(args: tuple[ChamberSpec, tuple[str, ...], Path, int | None, int]) -> list[dict[str, Any]]:
    spec, models, out, threads, rans_ranks = args
    case_dir = _case_dir(out, spec)
    try:
        rows = run_case(spec, case_dir, progress=False, threads=threads, models=models, rans_ranks=rans_ranks)
    except Exception as exc:  # a failed case is a row with its reason; the sweep carries on
        rows = [{"model": m, "T": spec.period, "H": spec.height, "dp": spec.dp, "status": f"failed: {exc}",
                 "traceback": traceback.format_exc(limit=3), "spec": asdict(spec), "run_dir": str(case_dir)}
                for m in models]
    case_dir.mkdir(parents=True, exist_ok=True)
    write_json(case_dir / ROWS_FILE, {"cases": rows})
    return rows


def _key(row: dict) -> str:
    return json.dumps([row["model"], row["spec"]], sort_keys=True)


def _finished_rows(out: Path) -> dict[str, dict]:
    """The rows a sweep already has: results.json's, then each case folder's (written as the case finished, so
    newer where both hold one)."""
    files = [out / "results.json", *sorted((out / "cases").glob(f"*/{ROWS_FILE}"))]
    return {_key(r): r for f in files if f.is_file() for r in json.loads(f.read_text())["cases"]}


def run_study(name: str, out: Path, quick: bool = False, jobs: int | None = None,
              threads: int | None = None, rans_ranks: int = 1) -> Path | None:
    """Run (or resume) a study into `out`; returns the report's HTML path (None on an MPI rank other than 0,
    which leaves results.json and the report to rank 0)."""
    study = study_cases(name, quick)
    out.mkdir(parents=True, exist_ok=True)
    results = out / "results.json"
    keys = [[_key({"model": m, "spec": asdict(spec)}) for m in models] for spec, models in zip(study.cases, study.models)]
    rows = {k: r for k, r in _finished_rows(out).items() if any(k in ks for ks in keys)}  # not an earlier definition's
    todo = [(spec, models, out, threads, rans_ranks) for spec, models, ks in zip(study.cases, study.models, keys)
            if not all(rows.get(k, {}).get("status") == "ok" for k in ks)]

    def keep(new: list[dict]) -> None:
        for r in new:
            rows[_key(r)] = r
        write_json(results, {"study": name, "quick": quick, "cases": list(rows.values())})

    comm = _mpi_world()
    if comm is not None and comm.Get_size() > 1:
        todo = comm.bcast(todo, root=0)  # one list for all: a rank that read the folders later would split another
        mine = [_run_one(a) for a in todo[comm.Get_rank()::comm.Get_size()]]
        gathered = comm.gather([r for rows_ in mine for r in rows_], root=0)
        if comm.Get_rank() != 0:
            return None
        for part in gathered:
            keep(part)
    else:
        workers = jobs or max(1, (os.cpu_count() or 1) // (threads or os.cpu_count() or 1))
        if workers == 1 or len(todo) <= 1:
            for a in todo:
                keep(_run_one(a))
        else:
            with ProcessPoolExecutor(workers) as pool:
                for done in as_completed([pool.submit(_run_one, a) for a in todo]):
                    keep(done.result())
    if not todo:
        keep([])  # results.json from the case folders alone (an array job's tasks, a sweep stopped before its end)
    return report(study, out, list(rows.values()))


def _linear_geometry(spec: ChamberSpec) -> dict[str, float]:
    g = spec.chamber()
    return {**g.linear_shape(), "inside_gauge": g.gauges["eta_in"] - g.x_front_inner,
            "outside_gauge": g.x_front_outer - g.gauges["eta_out"]}


def linear_reference(cases: tuple[ChamberSpec, ...]) -> list[dict[str, Any]]:
    """The linear, inviscid chamber at each case's period (its geometry and gauges): K, phi_deg,
    phi_out_in_deg (exactly 0 or 180 degrees in this lossless theory) and |eta_out| / incident amplitude."""
    out = []
    for spec in cases:
        r = linear_chamber_response(spec.period, **_linear_geometry(spec))
        out.append({"model": "linear", "T": spec.period, "K": r.K, "phi_deg": r.phi_deg, "phi_out_in_deg": r.phi_out_in_deg,
                    "eta_out_over_incident": r.eta_out_over_incident})
    return out


def _mpi_world():
    """MPI.COMM_WORLD when launched under mpirun with mpi4py available, else None."""
    if not any(k in os.environ for k in ("OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK")):
        return None
    from mpi4py import MPI
    return MPI.COMM_WORLD


def sph_sizes(study: Study) -> list[float]:
    """The particle sizes of the study's SPH cases, finest first."""
    return sorted({c.dp for c, m in zip(study.cases, study.models) if "sph" in m})


def convergence(rows: list[dict]) -> dict[str, dict[str, Any]]:
    """Per model, K against its resolution h, finest first (SPH: dp; RANS: the free-surface band's cell height):
    the relative change between the two finest, K_finest / K_second - 1 (as the acceptance reads it), the
    Richardson limit from the three finest (workflows/analysis/richardson.py), and each K's scatter over the
    window's periods as the standard error of their mean (None with fewer than two periods): the noise a change
    between resolutions is read against."""
    out: dict[str, dict[str, Any]] = {}
    for model, h_key in (("sph", "dp"), ("rans", "cell_size_m")):
        pts = sorted(((h, r["K"], standard_error(r.get("K_per_period")))
                      for r in rows if r["model"] == model and (h := _resolution(r, h_key))), key=lambda p: p[0])
        if pts:
            h, k, sem = (list(v) for v in zip(*pts))
            out[model] = {"h_key": h_key, "h": h, "K": k, "K_standard_error": sem,
                          "change_finest_two": k[0] / k[1] - 1 if len(k) > 1 else None,
                          "richardson": richardson(h, k)}
    return out


def standard_error(values: list[float] | None) -> float | None:
    """The standard error of the mean of a K's per-period values (None with fewer than two)."""
    v = np.asarray(values or [], dtype=float)
    return float(np.std(v, ddof=1) / np.sqrt(v.size)) if v.size > 1 else None


def _resolution(row: dict, h_key: str) -> float | None:
    """The row's resolution; a RANS row kept from before rows carried their cell size has it from its spec."""
    spec = row.get("spec") or {}
    if row.get(h_key) or h_key != "cell_size_m" or not spec:
        return row.get(h_key)
    return band_cell_height(spec["height"], spec["rans_cells_per_height"], spec["rans_mesh_level"])


def _convergence_line(model: str, c: dict[str, Any]) -> str:
    name = {"dp": "dp", "cell_size_m": "free-surface cell"}[c["h_key"]]
    line = (f"{model.upper()} {name} = {' / '.join(f'{h:.3g}' for h in c['h'])} m: K = "
            f"{' / '.join(f'{k:.3f}' for k in c['K'])}")
    if c["change_finest_two"] is not None:
        line += f"; the two finest differ by {100 * c['change_finest_two']:+.1f} %"
        sem = c["K_standard_error"][:2]
        if all(e is not None for e in sem):
            # the change's own standard error, the two K independent
            noise = float(np.hypot(sem[0] / c["K"][1], c["K"][0] * sem[1] / c["K"][1] ** 2))
            line += f" (± {100 * noise:.1f} % from the scatter of their periods' K)"
    ref = c["richardson"]
    line += (f"; Richardson's limit K(0) = {ref['value']:.3f} (order {ref['order']:.2f})" if ref["method"] == "richardson"
             else f"; no extrapolation ({ref['method']})" if len(c["h"]) >= 3 else "")
    return line + "."


def report(study: Study, out: Path, rows: list[dict]) -> Path:
    out.mkdir(parents=True, exist_ok=True)
    ok = [r for r in rows if r.get("status") == "ok"]
    plots: list[tuple[str, Path]] = []
    linear = linear_reference(study.cases) if study.name == "resonance" else None
    if study.name == "resonance" and ok:
        periods = np.linspace(min(c.period for c in study.cases), max(c.period for c in study.cases), 81)
        geometry = _linear_geometry(study.cases[0])  # one chamber at every period
        curve = [linear_chamber_response(T, **geometry) for T in periods]
        plots.append(("K and phi_deg against T, SPH and RANS; the line is linear, inviscid theory (no loss at the lip)",
                      plot_sweep(ok, "T", ["K", "phi_deg"], out / "sweep.png", "T (s)",
                                 ("linear theory", periods, {"K": [c.K for c in curve], "phi_deg": [c.phi_deg for c in curve]}))))
    if study.name == "rough" and ok:
        plots.append(("K, wall force peaks and the SPH's overtopping in the analysis window against H", plot_sweep(
            ok, "H", ["K", "force_front_max_N_per_m", "force_back_max_N_per_m", "overtopping_m3_per_m"], out / "sweep.png",
            "H (m)")))
    conv = convergence(ok) if study.name == "resolution" else {}
    if study.name == "resolution" and ok:
        plots.append(("K and phi against resolution", plot_convergence(ok, out / "convergence.png")))
        if len(conv) == 2:
            plots.append(("run time against |K - K_ref|, K_ref each model's Richardson limit where its three finest "
                          "converge monotonically, else its finest",
                          plot_cost_error(ok, out / "cost_error.png", {m: c["richardson"]["value"] for m, c in conv.items()})))
    if study.name == "rough" and ok:
        plots.append(("the distribution of the wall-force peaks: each wave's in the analysis window",
                      plot_force_peaks(ok, out / "force_peaks.png")))
    # Every case that ran both models: its time series; every SPH case: a snapshot at its front wall's largest
    # force in the window (the impact, in rough seas; snapshots are half a period apart).
    for sph in (r for r in ok if r["model"] == "sph"):
        tag = f"T{sph['T']:g}_H{sph['H']:g}_dp{sph['dp']:g}"
        rans = next((r for r in ok if r["model"] == "rans" and r["T"] == sph["T"] and r["H"] == sph["H"]), None)
        if rans:
            plots.append((f"time series at T = {sph['T']:g} s, H = {sph['H']:g} m, SPH dp = {sph['dp']:g} m, RANS "
                          f"{rans['cells']:,} cells (analysis window shaded)",
                          plot_timeseries(Path(sph["run_dir"]) / "gauges.h5", Path(rans["run_dir"]) / "series.h5",
                                          Path(sph["run_dir"]) / "coupling.h5", sph["window"],
                                          out / f"timeseries_{tag}.png")))
        snap = plot_snapshot(Path(sph["run_dir"]) / "particles", out / f"snapshot_{tag}.png",
                             at=sph.get("force_front_max_time_s"))
        if snap:
            plots.append((f"SPH particles coloured by pressure, T = {sph['T']:g} s, H = {sph['H']:g} m, "
                          f"dp = {sph['dp']:g} m, nearest the front wall's largest force", snap))
    failed = [r for r in rows if r.get("status") != "ok"]
    summary = [f"{len(ok)} model runs finished, {len(failed)} failed; results.json beside this page.",
               "K = H1(eta_in)/H1(incident at the front-wall face, incident-only far field); phi_deg: lag of eta_in "
               "behind that incident wave; phi_out_in_deg: lag of eta_in behind eta_out (ill-conditioned where "
               "|eta_out| < 0.2 of the incident amplitude)."]
    if conv:
        summary.append("K against resolution: " + " ".join(_convergence_line(m, c) for m, c in conv.items()))
        missing = [dp for dp in sph_sizes(study) if dp not in conv.get("sph", {}).get("h", [])]
        if missing:
            summary.append(f"Not measured (no finished row): SPH dp = {', '.join(f'{dp:g}' for dp in missing)} m; the "
                           "figures above are of the sizes that finished.")
    if linear:
        summary.append("Linear, inviscid theory (matched eigenfunctions, workflows/analysis/owc_matched_eigenfunctions.py; "
                       "it loses no energy, so the models' K sits below it by what they lose at the lip): "
                       + ", ".join(f"T = {r['T']:g} s: K {r['K']:.3f}, phi_deg {r['phi_deg']:.1f}" for r in linear) + ".")
    settings = {"study": study.name, "cases": [asdict(c) for c in study.cases],
                "command": f"python -m workflows sweep {study.name}", "repository": str(REPO_ROOT)}
    return write_report(out, study.title, summary, rows, settings, plots)


def slurm_script(name: str, out: Path, quick: bool, threads: int = 2, rans_ranks: int = 1) -> tuple[Path, Path]:
    """Two SLURM scripts: a job array with one task per case (each leaves its rows in its case folder; resubmit
    it to resume), and the report job that collects them into results.json and the report once the array is
    done. A task holds `rans_ranks` MPI slots for the RANS chamber (`interFoam -parallel`) and `threads`
    cores for each of them."""
    study = study_cases(name, quick)
    options = f"{name}{' --quick' if quick else ''} --out {out} --threads {threads} --rans-ranks {rans_ranks}"
    resources = f"#SBATCH --ntasks={rans_ranks}\n#SBATCH --cpus-per-task={threads}\n"
    array = f"""#!/bin/bash
#SBATCH --job-name=owc-{name}
#SBATCH --array=0-{len(study.cases) - 1}
#SBATCH --output={out}/slurm-%A_%a.log
{resources}# One chamber case per array task. Submit it with the report job after it:
#   jobid=$(sbatch --parsable {out}/{name}.sbatch) && sbatch --dependency=afterany:$jobid {out}/{name}_report.sbatch
cd {REPO_ROOT}
export OMP_NUM_THREADS={threads}
.venv/bin/python -m workflows sweep {options} --case $SLURM_ARRAY_TASK_ID
"""
    report_job = f"""#!/bin/bash
#SBATCH --job-name=owc-{name}-report
#SBATCH --output={out}/slurm-%j-report.log
{resources}# After the array: the finished cases' rows into results.json and the report. A case whose task did not
# finish (cut by --time) runs here, on the same resources, from its cached stages and checkpoint.
cd {REPO_ROOT}
export OMP_NUM_THREADS={threads}
.venv/bin/python -m workflows sweep {options} --jobs 1
"""
    out.mkdir(parents=True, exist_ok=True)
    paths = (out / f"{name}.sbatch", out / f"{name}_report.sbatch")
    for path, text in zip(paths, (array, report_job)):
        path.write_text(text)
    return paths


def run_single(name: str, out: Path, quick: bool, index: int, threads: int | None, rans_ranks: int = 1) -> list[dict]:
    """One case of a study (a SLURM array task): its rows in its case folder, its stages in the shared cache."""
    study = study_cases(name, quick)
    if not 0 <= index < len(study.cases):
        raise ValueError(f"--case {index}: the {name} study has cases 0 to {len(study.cases) - 1}")
    return _run_one((study.cases[index], study.models[index], out, threads, rans_ranks))
