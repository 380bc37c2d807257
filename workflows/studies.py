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

A full study takes hours on a small machine (its T = 7 s SPH case alone took 1,262 s on 2 threads), and its
run folders may not outlive the machine. So its finished rows also go to a record kept in the
repository, validation/studies/<study>.json: a row found there (or in the sweep's folder) whose key (`row_key`:
its model, its spec, OpenFOAM's version and the code it ran with) is that of now is not run again, and the study
is assembled over as many sessions as it takes.
"""
from __future__ import annotations

import fcntl
import json
import os
import traceback
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from foam_cases.owc_chamber import band_cell_height

from . import REPO_ROOT
from .analysis import wrap_phase_deg
from .analysis.owc_matched_eigenfunctions import linear_chamber_response
from .analysis.richardson import richardson
from .coupled import write_json
from .owc_rans import OWCRansError
from .owc_study import ChamberSpec, run_case, spec_with
from .provenance import chamber_code_digests, git_commit, record_key
from .report import (plot_convergence, plot_cost_error, plot_force_peaks, plot_snapshot, plot_sweep, plot_timeseries,
                     write_report)
from .toolchain import find_openfoam

__all__ = ["RECORD", "STUDIES", "Study", "convergence", "difference_noise", "phase_standard_error", "row_key",
           "run_study", "slurm_script", "sph_sizes", "standard_error", "study_cases"]

# Study resolution: H/dp = 10 for the SPH (as the paper's finest), 10 cells per H for the RANS.
FULL = ChamberSpec(dp=0.2, rans_cells_per_height=10.0, far_field_dp=0.1, analysis_periods=4.0)
# Quick: minutes per case on 2 cores; the physics is coarse (H/dp = 8 in the SPH, 5 cells per H).
# The quick RANS keeps the SPH's 2 L flume: at 5 cells per H the wave grows from the inlet (T = 7 s, far field 5
# cells per H: incident 2.43 m at 7 L against the 2 m asked for), so a long flume would load the chamber with
# another wave.
QUICK = ChamberSpec(dp=0.25, rans_cells_per_height=5.0, far_field_dp=0.2, analysis_periods=3.0, rans_flume_wavelengths=2.0)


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
        # Below the base's 2 m the far field keeps its cells per H: the base's cell size gave the full study 5 per H
        # and 30 per L at H = 1 m, where the RANS's 9 L flume grew the wave from 1.0 to 1.385 m at the wall and its
        # calibrated inlet fell below 4 cells per height (the quick study's fell to 2.5 per H at the inlet itself).
        cases = tuple(spec_with(base, period=9.0, height=H, far_field_dp=base.far_field_dp * min(1.0, H / base.height))
                      for H in heights)
        return Study(name, "Rough seas: T = 9 s, H = 1 ... 6 m", cases, (("sph", "rans"),) * len(cases))
    raise ValueError(f"study {name!r} is not valid; valid: {', '.join(STUDIES)}")


STUDIES = ("resonance", "resolution", "rough")


def _case_dir(out: Path, spec: ChamberSpec) -> Path:
    return out / "cases" / f"H{spec.height:g}_T{spec.period:g}_dp{spec.dp:g}_c{spec.rans_cells_per_height:g}_l{spec.rans_mesh_level}"


ROWS_FILE = "rows.json"  # a finished case's rows, in its case folder
RECORD = REPO_ROOT / "validation" / "studies"  # the full studies' finished rows, <study>.json, kept in the repository


def row_key(model: str, spec: ChamberSpec, openfoam_version: str, code: tuple[str, str]) -> str:
    """What a study row depends on: its model and spec, OpenFOAM's version (both models take the incident wave
    from its far field) and the code that runs and analyses it (`chamber_code_digests`; the SPH solver's sources
    only for an SPH row). Not the thread count, which changes only the wall time."""
    return record_key({"model": model, "spec": asdict(spec), "openfoam": openfoam_version},
                      code if model == "sph" else code[:1])


@dataclass(frozen=True)
class _Task:
    spec: ChamberSpec
    models: tuple[str, ...]
    out: Path
    threads: int | None
    rans_ranks: int
    keys: dict[str, str]        # model -> row_key
    record: Path | None         # the study's record, where its finished rows go too
    commit: str                 # the checkout's, when the study started (as the keys' code digests)

    @property
    def case_dir(self) -> Path:
        return _case_dir(self.out, self.spec)

    def ids(self) -> dict[str, str]:
        """model -> the row's identity in a sweep (`_key`: its model and spec)."""
        return {m: _key({"model": m, "spec": asdict(self.spec)}) for m in self.models}


def _case_rows(task: _Task, models: tuple[str, ...]) -> list[dict[str, Any]]:
    """run_case's rows of `models`, or a failed row per model with its reason (the sweep carries on). A RANS
    chamber that fails does not take the SPH row with it: run_case runs the SPH first, so its stages are cached
    and give its row again."""
    try:
        return run_case(task.spec, task.case_dir, progress=False, threads=task.threads, models=models,
                        rans_ranks=task.rans_ranks)
    except OWCRansError as exc:
        if "rans" in models and len(models) > 1:
            return _case_rows(task, tuple(m for m in models if m != "rans")) + _failed_rows(task, ("rans",), exc)
        return _failed_rows(task, models, exc)
    except Exception as exc:
        return _failed_rows(task, models, exc)


def _failed_rows(task: _Task, models: tuple[str, ...], exc: Exception) -> list[dict[str, Any]]:
    trace = "".join(traceback.format_exception(exc, limit=3))
    return [{"model": m, "T": task.spec.period, "H": task.spec.height, "dp": task.spec.dp, "status": f"failed: {exc}",
             "traceback": trace, "spec": asdict(task.spec), "run_dir": str(task.case_dir)} for m in models]


def _run_one(task: _Task) -> list[dict[str, Any]]:
    rows = [{**r, "key": task.keys[r["model"]], "commit": task.commit} for r in _case_rows(task, task.models)]
    task.case_dir.mkdir(parents=True, exist_ok=True)
    write_json(task.case_dir / ROWS_FILE, {"cases": rows})
    if task.record is not None:
        _add_to_record(task.record, [r for r in rows if r.get("status") == "ok"])
    return rows


def _key(row: dict) -> str:
    """A row's model and spec, the spec as read now: a row from before a spec field was added is the same case
    as one with that field at its default, and is replaced by it."""
    return json.dumps([row["model"], asdict(spec_with(ChamberSpec(), **row["spec"]))], sort_keys=True)


def _finished_rows(out: Path) -> dict[str, dict]:
    """The rows a sweep already has: results.json's, then each case folder's (written as the case finished, so
    newer where both hold one)."""
    files = [out / "results.json", *sorted((out / "cases").glob(f"*/{ROWS_FILE}"))]
    return {_key(r): r for f in files if f.is_file() for r in json.loads(f.read_text())["cases"]}


def _recorded_rows(record: Path | None) -> dict[str, dict]:
    if record is None or not record.is_file():
        return {}
    try:
        return {_key(r): r for r in json.loads(record.read_text())["cases"]}
    except (json.JSONDecodeError, KeyError, TypeError) as exc:
        raise ValueError(f"{record}: not a study record ({exc}); move it away to start the study's record afresh") from None


def _add_to_record(record: Path, rows: list[dict]) -> None:
    """Rows into the record, each replacing the one of its model and spec. Under a lock: the workers of a pool,
    the ranks of an MPI sweep and the tasks of a SLURM array add to one file."""
    if not rows:
        return
    record.parent.mkdir(parents=True, exist_ok=True)
    with open(record.with_name(f".{record.name}.lock"), "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        kept = _recorded_rows(record)
        kept.update({_key(r): r for r in rows})
        ordered = sorted(kept.values(), key=lambda r: (r["T"], r["H"], r.get("dp") or 0.0, r["model"], _key(r)))
        write_json(record, {"study": record.stem, "note": "the full study's finished rows, kept in the repository; "
                            "workflows/studies.py reuses a row while its key (row_key) is that of the code of now",
                            "cases": ordered})


def _tasks(study: Study, out: Path, threads: int | None, rans_ranks: int, record: Path | None) -> list[_Task]:
    code, foam, commit = chamber_code_digests(), find_openfoam().version, git_commit()
    return [_Task(spec, models, out, threads, rans_ranks, {m: row_key(m, spec, foam, code) for m in models}, record,
                  commit) for spec, models in zip(study.cases, study.models)]


def _study_record(name: str, quick: bool) -> Path | None:
    return None if quick else RECORD / f"{name}.json"


def run_study(name: str, out: Path, quick: bool = False, jobs: int | None = None,
              threads: int | None = None, rans_ranks: int = 1, record_only: bool = False) -> Path | None:
    """Run (or resume) a study into `out`; returns the report's HTML path (None on an MPI rank other than 0,
    which leaves results.json and the report to rank 0). A row with the key of now (`row_key`) finished in `out`
    or (a full study) in its record RECORD/<name>.json is not run again: a case runs only the models it lacks
    such a row of. A full study adds each finished case's rows to the record. `record_only` runs no case:
    results.json and the report of the rows there are (the study as far as the sessions so far took it), a record's
    row of other code in place of a missing one of now, flagged `"stale": true`."""
    study = study_cases(name, quick)
    out.mkdir(parents=True, exist_ok=True)
    results = out / "results.json"
    tasks = _tasks(study, out, threads, rans_ranks, _study_record(name, quick))
    expected = {t.ids()[m]: k for t in tasks for m, k in t.keys.items()}
    rows: dict[str, dict] = {}
    # this sweep's own rows first (their run folders are here, for the report's plots); a finished row of the
    # record stands in for one that failed here
    for found in (_finished_rows(out), _recorded_rows(tasks[0].record)):
        for k, r in found.items():
            if k in expected and r.get("key") == expected[k] and rows.get(k, {}).get("status") != "ok":
                rows[k] = r
    # a case runs the models it lacks a finished row of (the SPH of a case whose RANS failed is not run again)
    todo = [replace(t, models=missing) for t in tasks
            if (missing := tuple(m for m, k in t.ids().items() if rows.get(k, {}).get("status") != "ok"))]
    if record_only:
        todo = []
        # A row the record holds from other code is reported, flagged stale with its commit, where no row of now is:
        # the record outlives the machine's run folders, so no session could re-key it, and a study run reruns it.
        for k, r in _recorded_rows(tasks[0].record).items():
            if k in expected and k not in rows and r.get("status") == "ok":
                rows[k] = {**r, "stale": True}

    def in_study_order() -> list[dict]:
        return [rows[k] for k in expected if k in rows] + [r for k, r in rows.items() if k not in expected]

    def keep(new: list[dict]) -> None:
        for r in new:
            rows[_key(r)] = r
        write_json(results, {"study": name, "quick": quick, "cases": in_study_order()})

    comm = _mpi_world()
    if comm is not None and comm.Get_size() > 1:
        todo = comm.bcast(todo, root=0)  # one list for all: a rank that read the folders later would split another
        mine = [_run_one(t) for t in todo[comm.Get_rank()::comm.Get_size()]]
        gathered = comm.gather([r for rows_ in mine for r in rows_], root=0)
        if comm.Get_rank() != 0:
            return None
        for part in gathered:
            keep(part)
    else:
        workers = jobs or max(1, (os.cpu_count() or 1) // (threads or os.cpu_count() or 1))
        if workers == 1 or len(todo) <= 1:
            for t in todo:
                keep(_run_one(t))
        else:
            with ProcessPoolExecutor(workers) as pool:
                for done in as_completed([pool.submit(_run_one, t) for t in todo]):
                    keep(done.result())
    if not todo:
        keep([])  # results.json from the case folders alone (an array job's tasks, a sweep stopped before its end)
    return report(study, out, in_study_order())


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
    """The standard error of the mean of per-period values (a K's; a phase's through `phase_standard_error`), None
    with fewer than two."""
    v = np.asarray(values or [], dtype=float)
    return float(np.std(v, ddof=1) / np.sqrt(v.size)) if v.size > 1 else None


def phase_standard_error(values: list[float] | None, centre: float) -> float | None:
    """The standard error (degrees) of a phase's per-period values, each taken the short way round from `centre`
    (the whole window's phase), so that periods either side of ±180° do not count as 360° apart."""
    if not values:
        return None
    return standard_error([float(wrap_phase_deg(v - centre)) for v in values])


def difference_noise(se_a: float | None, se_b: float | None) -> float | None:
    """Twice the combined standard error of a difference of two independent values with these standard errors
    (None where either has none): two values closer than this are the same as far as their windows can tell."""
    return None if se_a is None or se_b is None else 2.0 * float(np.hypot(se_a, se_b))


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
    # force in the window (the impact, in rough seas; snapshots are half a period apart). Rows taken from the
    # record may have run on another machine, their folders not here: they have no plots.
    here = [r for r in ok if Path(r["run_dir"]).is_dir()]
    for sph in (r for r in here if r["model"] == "sph"):
        tag = f"T{sph['T']:g}_H{sph['H']:g}_dp{sph['dp']:g}"
        rans = next((r for r in here if r["model"] == "rans" and r["T"] == sph["T"] and r["H"] == sph["H"]), None)
        if rans:
            # the RANS flume is longer, its window later: shifted by whole periods onto the SPH's
            shift = round((rans["window"][0] - sph["window"][0]) / sph["T"]) * sph["T"]
            plots.append((f"time series at T = {sph['T']:g} s, H = {sph['H']:g} m, SPH dp = {sph['dp']:g} m, RANS "
                          f"{rans['cells']:,} cells (the SPH's analysis window shaded)",
                          plot_timeseries(Path(sph["run_dir"]) / "gauges.h5", Path(rans["run_dir"]) / "series.h5",
                                          Path(sph["run_dir"]) / "coupling.h5", sph["window"],
                                          out / f"timeseries_{tag}.png", rans_shift=shift)))
        snap = plot_snapshot(Path(sph["run_dir"]) / "particles", out / f"snapshot_{tag}.png",
                             at=sph.get("force_front_max_time_s"))
        if snap:
            plots.append((f"SPH particles coloured by pressure, T = {sph['T']:g} s, H = {sph['H']:g} m, "
                          f"dp = {sph['dp']:g} m, nearest the front wall's largest force", snap))
    failed = [r for r in rows if r.get("status") != "ok"]
    stale = [r for r in ok if r.get("stale")]
    elsewhere = len(ok) - len(here)
    summary = [f"{len(ok)} model runs finished, {len(failed)} failed; results.json beside this page."
               + (f" {elsewhere} finished row(s) come from the study's record (validation/studies/, each with its "
                  "commit) and their run folders are not on this machine: no time series or snapshot for them."
                  if elsewhere else ""),
               *([f"{len(stale)} finished row(s) ran with code other than now's (\"stale\": true; commits "
                  f"{', '.join(sorted({str(r.get('commit')) for r in stale}))}): the record's, reported until a study "
                  f"run replaces them (python -m workflows sweep {study.name})."] if stale else []),
               "K = H1(eta_in)/H1(incident at the front-wall face, incident-only far field); phi_deg: lag of eta_in "
               "behind that incident wave; K_separated and phi_deg_separated: the same against the incident wave "
               "separated from the model's own three gauges (carried to the wall's face); phi_out_in_deg: lag of "
               "eta_in behind eta_out (ill-conditioned where |eta_out| < 0.2 of the incident amplitude).",
               "Inlet to the front wall: 2 wavelengths for the SPH near field and its far field; for the RANS "
               "chamber " + ", ".join(f"{c.rans_flume():g} L at T = {c.period:g} s"
                                      for c in {c.period: c for c in study.cases}.values())
               + " (by default the shortest whole number of wavelengths whose inlet the chamber's reflection reaches "
               "only after the run's end), with an incident-only far field of its own where that is longer."]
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


def run_single(name: str, out: Path, quick: bool, index: int, threads: int | None, rans_ranks: int = 1,
               models: tuple[str, ...] | None = None) -> list[dict]:
    """One case of a study (a SLURM array task), or `models` of it: its rows in its case folder (and, a full
    study's, in its record), its stages in the shared cache."""
    study = study_cases(name, quick)
    if not 0 <= index < len(study.cases):
        raise ValueError(f"--case {index}: the {name} study has cases 0 to {len(study.cases) - 1}")
    task = _tasks(study, out, threads, rans_ranks, _study_record(name, quick))[index]
    if models is not None:
        if not set(models) <= set(task.models):
            raise ValueError(f"--model {', '.join(models)}: case {index} of the {name} study runs "
                             f"{', '.join(task.models)}")
        task = replace(task, models=models)
    return _run_one(task)
