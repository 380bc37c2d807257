"""Far-field stage: an incident-only interFoam flume run from a scene, served from a cache, and coupling.h5.

`run_far_field(scene, out_dir, progress)` is what `python -m workflows run` calls for a
`type = "far_field"` scene; `python -m workflows.far_field validate` runs the validation set.
"""
from __future__ import annotations

import argparse
import hashlib
import json
import os
import shutil
import subprocess
import sys
import time
import tomllib
from dataclasses import asdict
from pathlib import Path

import numpy as np
from tqdm import tqdm

from coupling.checks import check_records, run_checks
from coupling.coupling_file import CouplingData, volume_flux, write_coupling
from coupling.foam_output import elevation, read_column, read_gauges
from foam_cases.wave_flume import SamplingLayout, build_case, template_files
from foam_cases.wave_flume.case import TEMPLATE

from . import REPO_ROOT
from .far_field_scene import FarFieldPlan, SceneError, plan
from .toolchain import OpenFOAM, find_mpi, find_openfoam

__all__ = ["FarFieldError", "SceneError", "run_far_field", "validate", "validate_scene"]

DEFAULT_SCENE = REPO_ROOT / "scenes" / "far_field.toml"
RUN_FORMAT = 1  # bump when the run folder's layout changes, so old cache entries are not reused


class FarFieldError(RuntimeError):
    """The far-field run failed, or its output failed a check the scene does not accept."""


def validate_scene(scene: dict) -> None:
    """Raise SceneError naming the first bad key, before any expensive work."""
    plan(scene)


def cache_root() -> Path:
    return Path(os.environ.get("OWC_CACHE_DIR", REPO_ROOT / "runs" / "cache"))


def case_hash(p: FarFieldPlan, foam: OpenFOAM) -> str:
    """Hash of what decides the simulation: the flume, the template files, OpenFOAM's version."""
    h = hashlib.sha256()
    h.update(json.dumps({"format": RUN_FORMAT, "flume": asdict(p.flume), "openfoam": foam.version},
                        sort_keys=True, default=str).encode())
    for path in template_files():
        h.update(str(path.relative_to(TEMPLATE)).encode())
        h.update(path.read_bytes())
    return h.hexdigest()[:16]


def _show_progress(progress: bool) -> bool:
    return progress and sys.stderr.isatty() and os.environ.get("CI", "").lower() != "true"


def _last_time(log: Path, offset: int) -> tuple[float | None, float | None, int]:
    """The last `Time = ` and `deltaT = ` written to `log` since byte `offset`, and the new offset."""
    with open(log, "rb") as f:
        f.seek(offset)
        chunk = f.read()
    end = chunk.rfind(b"\n") + 1  # only whole lines
    last = dt = None
    for line in chunk[:end].splitlines():
        if line.startswith(b"Time = "):
            last = float(line[7:])
        elif line.startswith(b"deltaT = "):
            dt = float(line[9:])
    return last, dt, offset + end


# interFoam adapts deltaT to the Courant number; a step this many times below the end time means the
# solution is diverging (velocities blowing up) and the run would never finish.
COLLAPSED_STEP = 1e-9


def _run_solver(args: list[str], case: Path, env: dict[str, str], end_time: float, progress: bool) -> float:
    """Run the solver with its log in the case, a progress bar on simulated time; returns wall seconds."""
    log = case / "log.interFoam"
    start = time.monotonic()
    with open(log, "wb") as out, tqdm(total=round(end_time, 6), unit="s", desc="interFoam",
                                      disable=not _show_progress(progress), leave=False) as bar:
        proc = subprocess.Popen(args, cwd=case, env=env, stdout=out, stderr=subprocess.STDOUT)
        offset, t_now = 0, 0.0
        while proc.poll() is None:
            time.sleep(0.5)
            t, dt, offset = _last_time(log, offset)
            if t is not None:
                t_now = t
                bar.update(round(t, 6) - bar.n)
            if dt is not None and dt < COLLAPSED_STEP * end_time:
                proc.kill()
                proc.wait()
                tail = log.read_text(errors="replace").splitlines()[-15:]
                raise FarFieldError(f"{args[0]} diverged: its time step collapsed to {dt:.3g} s at t = {t_now:g} s "
                                    f"(of {end_time:g} s); log {log}:\n" + "\n".join(tail))
    if proc.returncode != 0:
        tail = log.read_text(errors="replace").splitlines()[-15:]
        raise FarFieldError(f"{' '.join(args)} failed (exit {proc.returncode}); log {log}:\n" + "\n".join(tail))
    return time.monotonic() - start


def _utility(foam: OpenFOAM, env: dict[str, str], args: list[str], case: Path) -> None:
    log = case / f"log.{args[0]}"
    with open(log, "w") as out:
        result = subprocess.run(args, cwd=case, env=env, stdout=out, stderr=subprocess.STDOUT)
    if result.returncode != 0:
        tail = log.read_text(errors="replace").splitlines()[-15:]
        raise FarFieldError(f"{args[0]} failed (exit {result.returncode}) in {case}; log {log}:\n" + "\n".join(tail))


def run_interfoam(foam: OpenFOAM, case: Path, end_time: float, ranks: int, progress: bool) -> float:
    """blockMesh, setFields, decomposePar when ranks > 1, then interFoam to end_time, in a built case;
    returns the solver's wall seconds. A failing utility or a diverging solver raises FarFieldError."""
    env = dict(foam.env, PWD=str(case))  # OpenFOAM warns on every message when PWD is not the case
    _utility(foam, env, ["blockMesh"], case)
    _utility(foam, env, ["setFields"], case)
    if ranks > 1:
        _utility(foam, env, ["decomposePar", "-force"], case)
        solver = find_mpi().command(ranks, ["interFoam", "-parallel"])
    else:
        solver = ["interFoam"]
    return _run_solver(solver, case, env, end_time, progress)


def simulate(p: FarFieldPlan, foam: OpenFOAM, progress: bool) -> Path:
    """The run folder for `p`: from the cache, or built and run into a temporary name then renamed."""
    run_dir = cache_root() / f"far_field-{case_hash(p, foam)}"
    if (run_dir / "run.json").is_file():
        return run_dir
    run_dir.parent.mkdir(parents=True, exist_ok=True)
    tmp = run_dir.with_name(f"{run_dir.name}.tmp-{os.getpid()}")
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir()
    case = tmp / "case"
    build_case(p.flume, case)
    ranks = p.flume.numerics.ranks
    wall = run_interfoam(foam, case, p.flume.end_time, ranks, progress)
    cells = p.flume.mesh().cells
    (tmp / "run.json").write_text(json.dumps({
        "wall_time_s": wall, "cells": cells, "ranks": ranks, "openfoam_version": foam.version,
        "end_time": p.flume.end_time, "flume": asdict(p.flume)}, indent=1, default=str))
    if ranks > 1:
        for proc_dir in case.glob("processor*"):
            shutil.rmtree(proc_dir)  # the probes were written by the master; the fields are not needed
    try:
        tmp.rename(run_dir)
    except OSError:  # another process completed the same run first: use theirs
        shutil.rmtree(tmp)
    return run_dir


def coupling_data(p: FarFieldPlan, run_dir: Path) -> CouplingData:
    """Read the sampled output of a finished run, compute η, Q and the checks."""
    case = run_dir / "case"
    layout = SamplingLayout.load(case)
    z_faces = np.asarray(layout.z_faces)
    col = read_column(case, z_faces)
    t_g, etas = read_gauges(case, list(layout.gauges), z_faces, layout.depth)
    n = min(len(col.t), len(t_g))
    t = col.t[:n]
    eta_c = elevation(col.alpha[:n], col.dz, layout.depth)
    q = volume_flux(col.u[:n], col.alpha[:n], col.dz)
    etas = {name: e[:n] for name, e in etas.items()}
    wave = p.flume.wave
    regular = wave.spectrum is None
    checks, numbers = run_checks(
        t=t, eta={**etas, "x_c": eta_c}, x=layout.gauges, q=q, height=wave.height, period=wave.period,
        k=p.wave_wavenumber, theory=wave.theory, sample_interval=layout.sample_interval,
        end_time=p.flume.end_time, settled_after=p.settled_after, limits=p.limits,
        reflection_gauges=p.reflection_gauges if regular else ())
    run = json.loads((run_dir / "run.json").read_text())
    meta = {"depth": wave.depth, "wave_height": wave.height, "wave_period": wave.period, "theory": wave.theory,
            "theory_reason": p.theory_reason, "ursell": p.ursell, "steepness": p.steepness,
            "wavelength": p.wavelength, "wavenumber_linear": p.wavenumber,
            "wavenumber_separation": p.wave_wavenumber, "x_c": layout.x_c, "x_c_requested": p.flume.x_c,
            "openfoam_version": run["openfoam_version"], "source_case_hash": run_dir.name.removeprefix("far_field-"),
            "source_case": str(run_dir), "sample_interval": layout.sample_interval, "end_time": p.flume.end_time,
            "ramp_time": wave.ramp_time, "cells": run["cells"], "cells_per_height": p.cells_per_height,
            "cells_per_wavelength": p.cells_per_wavelength, "wall_time_s": run["wall_time_s"],
            "z_reference": "bed (still water at z = depth)", "scene_name": p.name}
    gauges = {name: (layout.gauges[name], e) for name, e in etas.items() if name != "x_c"}
    return CouplingData(t=t, z=col.z, dz=col.dz, u=col.u[:n], w=col.w[:n], alpha=col.alpha[:n], eta=eta_c, Q=q,
                        gauges=gauges, metadata=meta, checks=check_records(checks), numbers=numbers)


def run_far_field(scene: dict, out_dir: Path, progress: bool) -> Path:
    """Run (or fetch from the cache) the far field of `scene`; leaves out_dir/coupling.h5 and summary.json.

    A failed check that the scene does not accept raises FarFieldError with the numbers; the rejected
    file is left as coupling.rejected.h5 and a previous coupling.h5 is kept.
    """
    p = plan(scene)
    foam = find_openfoam()
    run_dir = simulate(p, foam, progress)
    data = coupling_data(p, run_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    tmp = out_dir / f".coupling.h5.tmp-{os.getpid()}"
    write_coupling(tmp, data)
    failed = [c for c in data.checks if not c["ok"]]
    summary = {"status": "ok" if not failed else "failed checks: " + ", ".join(c["name"] for c in failed),
               "coupling_file": str(out_dir / "coupling.h5"), "run_folder": str(run_dir),
               "metadata": data.metadata, "checks": data.checks, "numbers": data.numbers}
    if failed:
        tmp.rename(out_dir / "coupling.rejected.h5")
        (out_dir / "summary.rejected.json").write_text(json.dumps(summary, indent=1, default=str))
        raise FarFieldError("far-field checks failed (accept them with checks.accept = [...] in the scene):\n"
                            + "\n".join(f"  {c['name']}: {c['detail']}" for c in failed))
    tmp.rename(out_dir / "coupling.h5")
    (out_dir / "summary.json").write_text(json.dumps(summary, indent=1, default=str))
    return out_dir / "coupling.h5"


def load_scene(path: Path) -> dict:
    with open(path, "rb") as f:
        return tomllib.load(f)


VALIDATION_PERIODS = (4.0, 7.0, 12.0)
# validation reports every number but judges only height and reflection (the criteria)
CHECKS_REPORTED_NOT_ENFORCED = ("mean_flux",)


def validation_scene(period: float) -> dict:
    """The default scene at period T, run long enough that the wave reflected by the far end has
    returned to x_c before an analysis window of eight periods."""
    scene = load_scene(DEFAULT_SCENE)
    scene["wave"]["period"] = period
    scene["time"]["end"] = 1.0  # placeholder to derive the flume, replaced below
    p = plan(scene)
    outlet = p.flume.mesh().x.length
    returned = (2.0 * outlet - p.flume.x_c) / p.group_velocity
    scene["time"]["end"] = float(np.ceil(max(returned, p.settled_after) / period + 8.0) * period)
    scene.setdefault("checks", {})["accept"] = list(CHECKS_REPORTED_NOT_ENFORCED)
    return scene


def validate(out_json: Path, progress: bool = True) -> dict:
    """Run T = 4, 7, 12 s at the default mesh; write height error, reflection and wall times to `out_json`."""
    cases = []
    for period in VALIDATION_PERIODS:
        scene = validation_scene(period)
        out = REPO_ROOT / "runs" / "validation" / f"far_field_T{period:g}"
        status, error = "ok", ""
        try:
            path = run_far_field(scene, out, progress)
            summary = json.loads((out / "summary.json").read_text())
        except FarFieldError as exc:
            status, error = "failed", str(exc)
            summary = json.loads((out / "summary.rejected.json").read_text())
        meta, num = summary["metadata"], summary["numbers"]
        cases.append({"period_s": period, "status": status, "error": error, "theory": meta["theory"],
                      "incident_height_m": num.get("incident_height_first_harmonic") if meta["theory"] in ("StokesI", "StokesII")
                      else num.get("incident_height_crest_to_trough"),
                      "incident_height_error": num.get("incident_height_error"), "reflection": num.get("reflection"),
                      "mean_flux_ratio": next(c["value"] for c in summary["checks"] if c["name"] == "mean_flux"),
                      "window_periods": num.get("window_periods"), "cells": meta["cells"],
                      "simulated_s": meta["end_time"], "wall_time_s": meta["wall_time_s"],
                      "wall_time_per_period_s": meta["wall_time_s"] / (meta["end_time"] / period),
                      "checks": summary["checks"], "run_folder": summary["run_folder"]})
    result = {"wave_height_m": 2.0, "depth_m": 10.0, "criteria": {"incident_height": "within ±3 %", "reflection": "<= 0.05"},
              "passed": all(c["status"] == "ok" for c in cases), "cases": cases}
    out_json.parent.mkdir(parents=True, exist_ok=True)
    out_json.write_text(json.dumps(result, indent=1))
    return result


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m workflows.far_field")
    sub = parser.add_subparsers(dest="command", required=True)
    v = sub.add_parser("validate", help="T = 4, 7, 12 s at H = 2 m, h = 10 m; writes validation/far_field.json")
    v.add_argument("--out", type=Path, default=REPO_ROOT / "validation" / "far_field.json")
    args = parser.parse_args(argv)
    result = validate(args.out)
    for c in result["cases"]:
        print(f"T = {c['period_s']:g} s ({c['theory']}): incident height error {100 * c['incident_height_error']:+.2f} %, "
              f"reflection {c['reflection']:.4f}, {c['wall_time_per_period_s']:.1f} s wall per period — {c['status']}")
    print(f"wrote {args.out}")
    return 0 if result["passed"] else 1


if __name__ == "__main__":
    sys.exit(main())
