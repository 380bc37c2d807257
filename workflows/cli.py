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
    raise scene_file.SceneFileError(f"{args.scene}: scene.type = {kind!r} is not valid; valid: sph, far_field")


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


def cmd_clean(args: argparse.Namespace) -> int:
    shutil.rmtree(RUNS, ignore_errors=True)
    print(f"removed {RUNS}")
    return 0


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m workflows", description="OWC hybrid SPH–OpenFOAM workflows")
    sub = p.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run", help="run one scene (SPH or far field)")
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
    c = sub.add_parser("clean", help="remove run folders and caches")
    c.set_defaults(func=cmd_clean)
    return p


def main(argv: list[str] | None = None) -> int:
    args = parser().parse_args(argv)
    try:
        return args.func(args)
    except (scene_file.SceneFileError, SceneError, ToolchainError, FarFieldError, SphRunError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
