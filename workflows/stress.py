"""`make stress`: the SPH stability suite. Every case is a scene under scenes/stress/ (with overrides); each
run reports whether it completed, the worst density deviation, the largest speed, the mass error, the
particles lost and where, the energy change where it is defined (closed, unforced scenes), the time-step
range and the wall time, from the run's summary.json and diagnostics.h5. A case expected to be stable that
is not is a failure of the suite (exit code 3); exploratory cases (a CFL above the documented limit) only
report. Results go to stress/results.json and stress/index.html with plots of the tracked quantities (the
quick variants' to stress/quick/).

stress/results.json is also the full suite's record, kept in the repository: a case whose row there has the same
key (scene file, overrides, the solver's sources) and reached its end, stable or not, is not run again, and the
file is rewritten as each case finishes. So the suite (hours on a small machine) can be spread over sessions and
machines, and a stopped suite keeps what it finished.

`python -m workflows.stress` regenerates the generated scene (the chamber at T = 9 s) from workflows.chamber.
"""
from __future__ import annotations

import argparse
import hashlib
import html
import json
import math
import os
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import h5py
import matplotlib.pyplot as plt
import numpy as np
import tomli_w

from . import REPO_ROOT, scene_file
from .analysis.dispersion import wavelength, wavenumber
from .chamber import chamber_geometry, standalone_scene
from .coupled import write_json
from .provenance import SPH_SOURCES, code_digest, git_commit
from .sph_run import SphRunError, resume_run, run_inputs, run_sph

__all__ = ["StressCase", "case_key", "stress_cases", "run_case", "run_stress", "write_chamber_scene"]

SCENES = REPO_ROOT / "scenes" / "stress"
OUT = REPO_ROOT / "stress"
QUICK_OUT = OUT / "quick"  # beside the full suite's record, never over it
CHAMBER_SCENE = SCENES / "chamber_rough_T9.toml"
ROUGH_PERIOD = 9.0
FLUME_DEPTH, FLUME_PERIOD = 10.0, 7.0
CFL_SWEEP = (0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.8, 1.0)
# Largest CFL the suite expects to be stable (above it the cases are exploratory: they report, never fail).
CFL_STABLE_LIMIT = 0.4
CFL_ENERGY_TOLERANCE = 0.02  # of the initial potential energy: dissipation consistent with the smallest CFL
C0_SWEEP = (10, 20, 40)
STEEPNESS_MARGIN = 0.99  # of Miche's limit: the steepest regular wave the wave-maker accepts


@dataclass(frozen=True)
class Limits:
    """What 'stable' means beyond completing: each None is not checked."""
    max_particles_lost: int | None = 0
    max_energy_gain: float | None = None        # energy change / initial potential energy (closed scenes)
    max_final_kinetic: float | None = None      # final kinetic energy / initial potential energy (water at rest)


@dataclass(frozen=True)
class StressCase:
    name: str
    group: str                                  # cases of one group share a plot
    scene: str                                  # file under scenes/stress/
    overrides: tuple[str, ...] = ()
    quick: tuple[str, ...] = ()                 # further overrides of the quick variant
    expect_stable: bool = True
    energy_defined: bool = False                # closed and unforced: energy can only be dissipated
    limits: Limits = field(default_factory=Limits)
    note: str = ""


def _paddle_index(scene: str) -> int:
    walls = scene_file.load(SCENES / scene).get("wall", [])
    return next(i for i, w in enumerate(walls) if w.get("motion", {}).get("type") == "piston")


def steepest_height(period: float = FLUME_PERIOD, depth: float = FLUME_DEPTH) -> float:
    """STEEPNESS_MARGIN of the Miche (1944) limit H = 0.142 tanh(kh) L, the solver's refusal threshold."""
    L = float(wavelength(period, depth))
    k = float(wavenumber(2 * math.pi / period, depth))
    return STEEPNESS_MARGIN * 0.142 * math.tanh(k * depth) * L


def stress_cases() -> list[StressCase]:
    """The suite. Full variants follow issue 9 (the chamber for 100 periods, still water for 1,000 s); the
    quick variants (`quick` overrides) run in seconds to a minute each and are what `make test` samples."""
    closed = Limits(max_particles_lost=0, max_energy_gain=0.01)
    at_rest = Limits(max_particles_lost=0, max_energy_gain=0.001, max_final_kinetic=1e-4)
    cases: list[StressCase] = []
    pw = _paddle_index(CHAMBER_SCENE.name)
    for H in (1, 2, 3, 4, 5, 6):
        cases.append(StressCase(
            f"chamber_H{H}", "chamber T = 9 s", CHAMBER_SCENE.name, (f"wall[{pw}].motion.height={H}",),
            # quick: the coarsest dp that keeps three particles across the 1 m front wall (workflows.chamber)
            quick=("resolution.dp=0.33", f"time.end={3 * ROUGH_PERIOD}"),
            # water thrown over the walls or above the domain top leaves the domain: counted, not a failure
            limits=Limits(max_particles_lost=None),
            note="breaking, impact on the front wall and overtopping into the chamber at the larger heights"))
    # Quick: 60 s, past the start's settling (Wendland C2, h = 1.7 dp: kinetic energy 1.2e-4 of the potential
    # energy at 20 s, 1.9e-6 at 60 s).
    cases.append(StressCase("still_water", "still water", "still_water.toml", (), quick=("time.end=60",),
                            energy_defined=True, limits=at_rest, note="1,000 s at rest, the wave scenes' physics"))
    cases.append(StressCase("still_water_adami2012", "still water", "still_water.toml", ("physics.boundary=adami2012",),
                            quick=("time.end=60",), energy_defined=True, limits=at_rest,
                            note="the walls' pressure from the fluid's (Adami et al. 2012), as the coupled flume's"))
    cases.append(StressCase("still_water_jitter", "still water", "still_water.toml", ("fluid[0].jitter=0.1",),
                            quick=("time.end=20",), energy_defined=True,
                            limits=Limits(max_particles_lost=0, max_energy_gain=0.001, max_final_kinetic=1e-3),
                            note="initial positions jittered by 10 % of dp: the disorder must settle"))
    cases.append(StressCase("dam_break_wall", "dam break", "dam_break_wall.toml", (),
                            quick=("resolution.dp=0.025", "time.end=1.2"), energy_defined=True, limits=closed,
                            note="the surge hits the far wall, runs up, overturns and falls back"))
    fp = _paddle_index("flume.toml")
    cases.append(StressCase(
        "steep_flume", "flume", "flume.toml", (f"wall[{fp}].motion.height={steepest_height():.4f}",),
        quick=("resolution.dp=0.5", f"time.end={2 * FLUME_PERIOD}"), limits=Limits(max_particles_lost=None),
        note=f"H = {STEEPNESS_MARGIN:g} of Miche's breaking limit at T = {FLUME_PERIOD:g} s, h = {FLUME_DEPTH:g} m "
             "(the wave-maker refuses steeper): it breaks near the paddle"))
    for c in C0_SWEEP:
        cases.append(StressCase(f"c0_{c}", "sound speed", "flume.toml", (f"physics.c0_coef={c}", f"time.end={5 * FLUME_PERIOD}"),
                                quick=("resolution.dp=0.5", f"time.end={0.5 * FLUME_PERIOD}"),
                                note=f"c0 = {c} sqrt(g h), H = 2 m"))
    for cfl in CFL_SWEEP:
        cases.append(StressCase(f"cfl_{cfl:g}", "CFL", "dam_break_wall.toml", (f"time.cfl={cfl}",),
                                quick=("resolution.dp=0.025", "time.end=1.2"),
                                expect_stable=cfl <= CFL_STABLE_LIMIT, energy_defined=True,
                                limits=closed,
                                note="symplectic, the dam break against the wall"))
    return cases


def _lost_where(lost: list[dict]) -> dict | None:
    if not lost:
        return None
    x = [p["x"] for p in lost]
    z = [p["z"] for p in lost]
    return {"listed": len(lost), "x_range_m": [min(x), max(x)], "z_range_m": [min(z), max(z)]}


def _verdict(case: StressCase, row: dict) -> list[str]:
    """Why a case expected to be stable is not (empty: it is)."""
    why = []
    if row["status"] != "ok":
        why.append(row["status"])
        return why
    lim = case.limits
    if lim.max_particles_lost is not None and row["particles_lost"] > lim.max_particles_lost:
        why.append(f"{row['particles_lost']} particles lost (allowed {lim.max_particles_lost})")
    if case.energy_defined and lim.max_energy_gain is not None and row["energy_change"] > lim.max_energy_gain:
        why.append(f"energy gained: {row['energy_change']:+.3g} of the initial potential energy (allowed {lim.max_energy_gain:g})")
    if lim.max_final_kinetic is not None and row["final_kinetic_fraction"] > lim.max_final_kinetic:
        why.append(f"final kinetic energy {row['final_kinetic_fraction']:.3g} of the initial potential energy "
                   f"(allowed {lim.max_final_kinetic:g}): the water does not stay at rest")
    return why


def _overrides(case: StressCase, quick: bool) -> list[str]:
    return list(case.overrides) + (list(case.quick) if quick else [])


def case_key(case: StressCase, quick: bool, sources: str) -> str:
    """What a case's row depends on: its scene file, the overrides it runs with and `sources`, the digest of the
    solver's sources (not the thread count, which changes only its wall time)."""
    h = hashlib.sha256((SCENES / case.scene).read_bytes())
    h.update(json.dumps(_overrides(case, quick)).encode())
    h.update(sources.encode())
    return h.hexdigest()[:20]


def run_case(case: StressCase, out_root: Path, quick: bool, threads: int | None = 1,
             timeout_s: float | None = None) -> dict[str, Any]:
    """Run one case into out_root/<name>; a rejected scene or an unstable run is a row, never an exception.
    A folder that holds the finished run of the same scene, overrides and solver is reused; one whose run was
    cut short (killed, stopped by --max-steps or by `timeout_s` seconds of wall time) continues from its last
    checkpoint, so that an interrupted suite resumes. A case stopped by the timeout is a failure (a run that
    crawls, as one whose time step collapses slowly, never ends by itself); each run of the suite gives it
    `timeout_s` more."""
    out = out_root / case.name
    overrides = _overrides(case, quick)
    row: dict[str, Any] = {"name": case.name, "group": case.group, "scene": f"scenes/stress/{case.scene}",
                           "overrides": overrides, "expect_stable": case.expect_stable, "note": case.note,
                           "run_dir": str(out)}
    t0 = time.perf_counter()
    try:
        res, restart = resume_run(out, run_inputs(SCENES / case.scene, overrides))
        row["reused"] = res is not None
        row["restarted"] = restart
        if res is None:
            res = run_sph(SCENES / case.scene, out, overrides, threads=threads, ranks=1,
                          extra_args=["--restart"] if restart else [], timeout_s=timeout_s)
    except SphRunError as exc:
        row.update(status=f"rejected: {exc}", completed=False, wall_time_s=time.perf_counter() - t0)
        row["failures"] = [row["status"]] if case.expect_stable else []
        row["verdict"] = "FAIL" if case.expect_stable else "explored"
        return row
    s = res.summary
    energy = s.get("energy") or {}
    pot0 = energy.get("initial_potential_J_per_m") or 0.0
    row.update(
        status=s["status"], completed=s["status"] == "ok", sim_time_s=s["sim_time_s"], steps=s["steps"],
        particles=s["particles"], threads=s["threads"], dp=s["dp"], c0=s["c0"], cfl=s["cfl"],
        worst_density_deviation=s["max_density_deviation"], max_speed=s["max_speed"],
        final_max_speed=s["final_max_speed"], mass_error=s["mass_error"], particles_lost=s["particles_lost"],
        lost_where=_lost_where(s.get("lost", [])), dt_min=s["dt_min"], dt_max=s["dt_max"],
        wall_time_s=s["wall_time_s"], warnings=s.get("warnings", []),
        energy_change=energy.get("change_fraction") if case.energy_defined else None,
        final_kinetic_fraction=(energy.get("final_kinetic_J_per_m", 0.0) / pot0) if pot0 > 0 else None,
        overtopping_m3_per_m=_overtopped(res.out_dir))
    if res.timed_out:
        row.update(status=f"timed out: the wall-clock limit of {timeout_s:g} s per case stopped it at t = "
                          f"{s['sim_time_s']:.4g} s; it continues from its checkpoint on the next run of the suite",
                   completed=False, timed_out=True)
    return _judged(case, row)


def _judged(case: StressCase, row: dict[str, Any]) -> dict[str, Any]:
    """The row's verdict under the case's expectation and limits of now."""
    timed_out = bool(row.get("timed_out"))
    failures = _verdict(case, row)
    row["failures"] = failures if case.expect_stable else []
    row["verdict"] = ("pass" if not failures else "FAIL") if case.expect_stable else (
        "explored: timed out" if timed_out else "explored: stable" if not failures else "explored: unstable")
    row["stable"] = None if timed_out else not failures  # undecided: it has not reached its end
    return row


def _reached_its_end(row: dict[str, Any]) -> bool:
    """Finished or gone unstable: a measurement. Not a rejected scene (cheap to redo), nor a run cut short."""
    status = str(row.get("status", ""))
    return status == "ok" or status.startswith("unstable")


def _from_record(case: StressCase, row: dict[str, Any]) -> dict[str, Any]:
    row = {**row, "group": case.group, "expect_stable": case.expect_stable, "note": case.note, "from_record": True,
           "reused": False, "restarted": False}
    return _judged(case, row)


def _overtopped(run_dir: Path) -> float | None:
    """The water the scene's overtopping gauges counted over their walls in the whole run, summed (None: no such gauge)."""
    path = Path(run_dir) / "gauges.h5"
    if not path.is_file():
        return None
    with h5py.File(path, "r") as f:
        ends = [float(g["value"][-1]) for g in f.values() if g.attrs.get("kind") == "overtopping" and len(g["value"])]
    return sum(ends) if ends else None


def _series(run_dir: Path) -> dict[str, np.ndarray] | None:
    path = Path(run_dir) / "diagnostics.h5"
    if not path.is_file():
        return None
    with h5py.File(path, "r") as f:
        d = {k: f[k][()] for k in f}
    pot0 = d["potential_energy"][0]
    total = d["kinetic_energy"] + d["potential_energy"] + d["elastic_energy"]
    d["energy_change"] = (total - total[0]) / pot0 if pot0 > 0 else np.zeros_like(total)
    return d


def plot_group(rows: list[dict], path: Path) -> Path:
    """The tracked quantities over time for the cases of one group."""
    fig, axes = plt.subplots(2, 2, figsize=(10, 6), sharex=True)
    panels = (("max_density_deviation", "max |ρ/ρ0 − 1|", True), ("max_speed", "largest speed (m/s)", True),
              ("energy_change", "energy change / E_pot(0)", False), ("dt", "time step (s)", True))
    for r in rows:
        d = _series(Path(r["run_dir"]))
        if d is None:
            continue
        for ax, (key, label, log) in zip(axes.flat, panels):
            y = d[key]
            if log:
                y = np.where(y > 0, y, np.nan)
            ax.plot(d["t"], y, lw=1, label=r["name"])
            ax.set_ylabel(label)
            if log:
                ax.set_yscale("log")
    for ax in axes[1]:
        ax.set_xlabel("t (s)")
    axes[0, 0].legend(fontsize=7, ncol=2)
    fig.suptitle(rows[0]["group"])
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


COLUMNS = ("name", "verdict", "completed", "worst_density_deviation", "max_speed", "mass_error", "particles_lost",
           "energy_change", "overtopping_m3_per_m", "dt_min", "dt_max", "particles", "steps", "wall_time_s", "status")


def _fmt(v: Any) -> str:
    if v is None:
        return "–"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        return f"{v:.3g}"
    return str(v)


def write_page(out: Path, rows: list[dict], quick: bool, cfl: dict[str, Any] | None = None) -> Path:
    """out/index.html: a row per case, the failures spelt out, a plot per group."""
    groups: dict[str, list[dict]] = {}
    for r in rows:
        groups.setdefault(r["group"], []).append(r)
    plots = []
    for i, (g, rs) in enumerate(groups.items()):
        if any(_series(Path(r["run_dir"])) is not None for r in rs):
            plots.append((g, plot_group(rs, out / f"group_{i}.png")))
    failed = [r for r in rows if r["verdict"] == "FAIL"]
    h = ["<!doctype html><html><head><meta charset='utf-8'><title>SPH stress suite</title>",
         "<style>body{font-family:sans-serif;max-width:80em;margin:auto}table{border-collapse:collapse}"
         "td,th{border:1px solid #aaa;padding:2px 5px;font-size:90%}td.FAIL{background:#f6c6c6}"
         "td.pass{background:#cdeccd}img{max-width:100%}</style></head><body>",
         f"<h1>SPH stress suite{' (quick variants)' if quick else ''}</h1>",
         f"<p>{len(rows)} cases, {sum(r['verdict'] == 'pass' for r in rows)} expected-stable passed, "
         f"{len(failed)} failed, {sum(r['verdict'].startswith('explored') for r in rows)} exploratory. "
         "Energy change: (E(t) − E(0)) / E_pot(0), E = kinetic + potential + elastic, defined for closed, unforced "
         "scenes; E_pot(0) is measured above the lowest fluid particle.</p>"]
    recorded = [r for r in rows if r.get("from_record")]
    if recorded:
        h.append(f"<p>{len(recorded)} of the rows come from the record (an earlier run of the same scene, overrides "
                 f"and solver sources, at commit {html.escape(', '.join(sorted({str(r.get('commit')) for r in recorded})))}); "
                 "their quantities are plotted where their run folders are on this machine.</p>")
    if cfl:
        h.append(f"<p>CFL sweep (dam break against the wall): every CFL up to {cfl['largest_completed']:g} completes; the "
                 f"energy dissipated stays within {cfl['energy_tolerance']:g} of E_pot(0) of the CFL "
                 f"{cfl['reference_cfl']:g} run up to CFL {cfl['largest_consistent']:g}.</p>")
    h.append("<table><tr>")
    h += [f"<th>{c}</th>" for c in COLUMNS] + ["<th>note</th></tr>"]
    for r in rows:
        cells = [(f"<td class='{r['verdict']}'>" if c == "verdict" else "<td>") + html.escape(_fmt(r.get(c))) + "</td>"
                 for c in COLUMNS]
        h.append("<tr>" + "".join(cells) + f"<td>{html.escape(r['note'])}</td></tr>")
    h.append("</table>")
    if failed:
        h.append("<h2>Failures</h2><ul>")
        h += [f"<li><b>{html.escape(r['name'])}</b>: {html.escape('; '.join(r['failures']))}</li>" for r in failed]
        h.append("</ul>")
    h.append("<h2>Tracked quantities</h2>")
    h += [f"<figure><img src='{p.name}'><figcaption>{html.escape(g)}</figcaption></figure>" for g, p in plots]
    h.append("<h2>Rerun</h2><table>")
    h += [f"<tr><td>{html.escape(r['name'])}</td><td><code>build/bin/sph run {html.escape(r['scene'])} --out DIR "
          + " ".join(f"--set {html.escape(o)}" for o in r["overrides"]) + "</code></td></tr>" for r in rows]
    h.append("</table></body></html>")
    page = out / "index.html"
    tmp = out / ".index.html.tmp"
    tmp.write_text("\n".join(h))
    tmp.rename(page)
    return page


def cfl_findings(rows: list[dict]) -> dict[str, Any] | None:
    """Completing is not enough at a large CFL: the dam break's energy change (what it dissipates) must stay
    within CFL_ENERGY_TOLERANCE of the smallest CFL's. Returns the largest CFL up to which every run completes
    and the largest that also stays consistent, or None without a completed CFL run. (Past the stable limit a
    run is chaotic: whether it completes can turn on rounding.)"""
    runs = sorted((r["cfl"], r) for r in rows if r["group"] == "CFL")
    sweep = []
    for cfl, r in runs:
        if not r.get("completed"):
            break
        sweep.append((cfl, r))
    if not sweep:
        return None
    ref = sweep[0][1]["energy_change"]
    for cfl, r in sweep:
        r["energy_change_vs_smallest_cfl"] = r["energy_change"] - ref
    consistent = [cfl for cfl, r in sweep if abs(r["energy_change_vs_smallest_cfl"]) <= CFL_ENERGY_TOLERANCE]
    return {"reference_cfl": sweep[0][0], "largest_completed": sweep[-1][0],
            "largest_consistent": max(consistent), "energy_tolerance": CFL_ENERGY_TOLERANCE}


def run_stress(out: Path | None = None, quick: bool = False, only: list[str] | None = None, jobs: int | None = None,
               threads: int = 1, runs: Path | None = None, cases: list[StressCase] | None = None,
               case_timeout_s: float | None = None) -> tuple[list[dict], Path]:
    """Run the suite (or the named cases; or `cases` instead of the suite's), each into runs/<name> (default
    runs/stress[_quick]/ for the suite's own folders, else out/runs), each stopped after `case_timeout_s`
    seconds of wall time in this run (default: no limit), and write out/results.json and out/index.html (out:
    stress/, or stress/quick/ for the quick variants). A case whose row in out/results.json has its key
    (`case_key`) and reached its end is taken from there and not run; the file keeps those rows of the cases
    not asked for, and is rewritten as each case finishes. Returns the rows of the cases asked for."""
    if case_timeout_s is not None and not (math.isfinite(case_timeout_s) and case_timeout_s > 0):
        raise ValueError(f"case timeout {case_timeout_s!r} s is not valid; valid: a number of seconds > 0")
    suite = stress_cases() if cases is None else cases
    chosen = suite
    if only:
        names = {c.name for c in suite}
        unknown = [n for n in only if n not in names]
        if unknown:
            raise ValueError(f"stress case(s) {', '.join(unknown)} not valid; valid: {', '.join(sorted(names))}")
        chosen = [c for c in suite if c.name in only]
    if out is None:
        out = QUICK_OUT if quick else OUT
    out.mkdir(parents=True, exist_ok=True)
    if runs is None:
        runs = REPO_ROOT / "runs" / ("stress_quick" if quick else "stress") if out in (OUT, QUICK_OUT) else out / "runs"
    sources, commit = code_digest(SPH_SOURCES), git_commit()
    keys = {c.name: case_key(c, quick, sources) for c in suite}
    record = _record(out / "results.json", quick)
    kept = {c.name: _from_record(c, record[c.name]) for c in suite
            if c.name in record and record[c.name].get("key") == keys[c.name] and _reached_its_end(record[c.name])}
    done: dict[str, dict] = {}
    lock = threading.Lock()

    def every() -> list[dict]:  # in the suite's order: this run's rows, else the record's
        return [done.get(c.name) or kept[c.name] for c in suite if c.name in done or c.name in kept]

    def one(case: StressCase) -> dict:
        if case.name in kept:
            row = kept[case.name]
        else:
            row = {**run_case(case, runs, quick, threads, case_timeout_s), "key": keys[case.name], "commit": commit}
        with lock:
            done[case.name] = row
            _write_results(out, suite, every(), quick, threads, case_timeout_s)
        return row

    workers = jobs or max(1, (os.cpu_count() or 1) // threads)
    with ThreadPoolExecutor(workers) as pool:  # each case is its own solver process
        rows = list(pool.map(one, chosen))
    final = every()
    cfl = _write_results(out, suite, final, quick, threads, case_timeout_s)
    return rows, write_page(out, final, quick, cfl)


def _record(path: Path, quick: bool) -> dict[str, dict]:
    """The rows of an earlier results.json of the same variant (quick or full), by case name."""
    if not path.is_file():
        return {}
    try:
        data = json.loads(path.read_text())
    except json.JSONDecodeError as exc:
        raise ValueError(f"{path}: not valid JSON ({exc}); move it away to start the suite afresh") from None
    if data.get("quick") != quick:
        return {}
    return {r["name"]: r for r in data.get("cases", []) if "name" in r}


def _write_results(out: Path, suite: list[StressCase], rows: list[dict], quick: bool, threads: int,
                   case_timeout_s: float | None) -> dict[str, Any] | None:
    cfl = cfl_findings(rows)
    names = {r["name"] for r in rows}
    write_json(out / "results.json", {"quick": quick, "threads_per_case": threads, "case_timeout_s": case_timeout_s,
                                      "cfl": cfl, "cases": rows,
                                      "limits": {c.name: asdict(c.limits) for c in suite if c.name in names}})
    return cfl


def write_chamber_scene(path: Path = CHAMBER_SCENE, height: float = 6.0, period: float = ROUGH_PERIOD,
                        dp: float = 0.25, periods: float = 100.0) -> Path:
    """scenes/stress/chamber_rough_T9.toml: the standalone chamber of workflows.chamber for `periods` periods."""
    scene = standalone_scene(chamber_geometry(period), height, period, dp, end_periods=periods)
    scene["scene"]["name"] = "stress_chamber_T9"
    # long runs: checkpoint by wall clock (default), gauges at T/50 to keep the file small over 100 periods
    scene["output"]["gauge_interval"] = period / 50
    header = (f"# Generated by workflows.stress.write_chamber_scene(height={height:g}, period={period:g}, dp={dp:g}, "
              f"periods={periods:g});\n# regenerate with `python -m workflows.stress` rather than editing by hand. "
              "The stress suite sets the wave height\n# per case (wall[paddle].motion.height).\n")
    path.write_text(header + tomli_w.dumps(scene))
    return path


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m workflows.stress", description="regenerate the generated stress scene")
    p.parse_args(argv)
    print(f"wrote {write_chamber_scene()}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
