"""`python -m workflows <command>`: the entry point the Makefile targets call."""
from __future__ import annotations

import argparse
import json
import shutil
import sys
from pathlib import Path

from . import REPO_ROOT, scene_file
from .far_field import FarFieldError, SceneError
from .sph_run import SphRunError
from .toolchain import ToolchainError

RUNS = REPO_ROOT / "runs"


def cmd_run(args: argparse.Namespace) -> int:
    scene = scene_file.load(args.scene, args.set)
    kind = scene_file.scene_type(scene)
    if kind == "far_field":
        from .far_field import run_far_field
        path = run_far_field(scene, args.out, progress=True)
        print(f"far field: {path}")
        return 0
    if kind == "sph":
        from .sph_run import run_sph
        result = run_sph(args.scene, args.out, args.set, threads=args.threads)
        s = result.summary
        print(f"sph: {s['status']}: {s['particles']} particles, {s['steps']} steps, {s['sim_time_s']:.4g} s simulated "
              f"in {s['wall_time_s']:.1f} s ({s['particle_steps_per_s'] / 1e6:.2f} M particle-steps/s, "
              f"{s['threads']} threads x {s.get('ranks', 1)} ranks); {args.out}/summary.json")
        return 0 if result.ok else 3
    if kind == "coupled":
        from .coupled import run_coupled
        path = run_coupled(scene, args.out, progress=True, threads=args.threads, source=str(args.scene))
        r = json.loads(path.read_text())
        for g in r["gauges"]:
            print(f"  {g['name']} ({g['x_sph']:.1f} m from the section): SPH/RANS amplitude {g['amplitude_ratio']:.3f}, "
                  f"phase {g['phase_diff_deg']:+.1f} deg")
        print(f"  paddle mean {100 * r['paddle_mean_over_stroke']:+.1f} % of the stroke, mean level change "
              f"{100 * r['mean_level_change_over_depth']:.2f} % of the depth")
        print(f"coupled: {path}")
        return 0
    raise scene_file.SceneFileError(f"{args.scene}: scene.type = {kind!r} is not valid; valid: sph, far_field, coupled")


def cmd_main(args: argparse.Namespace) -> int:
    from .main_job import main_job
    return main_job(RUNS / "main", threads=args.threads)


def cmd_bench(args: argparse.Namespace) -> int:
    if args.what == "mpi":
        from .bench_mpi import bench_mpi
        bench_mpi(REPO_ROOT / "bench" / "mpi_throughput.json", quick=args.quick)
        return 0
    from .bench_sph import bench_sph
    bench_sph(REPO_ROOT / "bench" / "sph_throughput.json", quick=args.quick)
    return 0


def cmd_validate(args: argparse.Namespace) -> int:
    from .validate import validate
    return validate(REPO_ROOT / "validation", which=args.which)


def cmd_sweep(args: argparse.Namespace) -> int:
    from . import studies
    out = args.out or RUNS / "studies" / (args.study + ("_quick" if args.quick else ""))
    if args.slurm:
        print(f"wrote {studies.slurm_script(args.study, out, args.quick, threads=args.threads or 2)}")
        return 0
    if args.case is not None:
        rows = studies.run_single(args.study, out, args.quick, args.case, args.threads)
        return 0 if all(r.get("status") == "ok" for r in rows) else 3
    page = studies.run_study(args.study, out, quick=args.quick, jobs=args.jobs, threads=args.threads)
    results = json.loads((out / "results.json").read_text())["cases"]
    for r in sorted(results, key=lambda r: (r["T"], r["H"], r["model"])):
        if r.get("status") == "ok":
            print(f"  {r['model']:4s} T = {r['T']:g} s, H = {r['H']:g} m: K = {r['K']:.3f}, phi = {r['phi_deg']:.1f} deg")
        else:
            print(f"  {r['model']:4s} T = {r['T']:g} s, H = {r['H']:g} m: {r['status']}")
    print(f"{args.study}: {out / 'results.json'}; report {page}")
    return 0 if all(r.get("status") == "ok" for r in results) else 3


def cmd_clean(args: argparse.Namespace) -> int:
    shutil.rmtree(RUNS, ignore_errors=True)
    print(f"removed {RUNS}")
    return 0


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m workflows", description="OWC hybrid SPH–OpenFOAM workflows")
    sub = p.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run", help="run one scene (SPH, far field or coupled)")
    r.add_argument("scene", type=Path)
    r.add_argument("--out", type=Path, required=True)
    r.add_argument("--set", action="append", default=[], metavar="SECTION.KEY=VALUE")
    r.add_argument("--threads", type=int, default=None)
    r.set_defaults(func=cmd_run)
    m = sub.add_parser("main", help="the main job (make run)")
    m.add_argument("--threads", type=int, default=None)
    m.set_defaults(func=cmd_main)
    b = sub.add_parser("bench", help="benchmarks (make bench)")
    b.add_argument("what", choices=["sph", "mpi"])
    b.add_argument("--quick", action="store_true", help="short spans, for a smoke test")
    b.set_defaults(func=cmd_bench)
    v = sub.add_parser("validate", help="full-resolution validation cases (make validate)")
    v.add_argument("which", nargs="*", default=[], help="cases to run (default: all)")
    v.set_defaults(func=cmd_validate)
    s = sub.add_parser("sweep", help="a chamber study: SPH against RANS over cases (make study-*)")
    s.add_argument("study", choices=["resonance", "resolution", "rough"])
    s.add_argument("--quick", action="store_true", help="the minutes-per-case variant")
    s.add_argument("--out", type=Path, default=None)
    s.add_argument("--jobs", type=int, default=None, help="cases at a time on the local pool")
    s.add_argument("--threads", type=int, default=None, help="OpenMP threads per SPH run")
    s.add_argument("--slurm", action="store_true", help="write a SLURM job-array script instead of running")
    s.add_argument("--case", type=int, default=None, help="run only this case (a job-array task)")
    s.set_defaults(func=cmd_sweep)
    c = sub.add_parser("clean", help="remove run folders and caches")
    c.set_defaults(func=cmd_clean)
    return p


def main(argv: list[str] | None = None) -> int:
    args = parser().parse_args(argv)
    try:
        return args.func(args)
    except (scene_file.SceneFileError, SceneError, ToolchainError, FarFieldError, SphRunError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
