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
    if args.what == "accuracy":
        from .bench_accuracy import GROUPS, run_bench_accuracy
        only = () if args.assemble else args.only.split(",") if args.only else GROUPS
        print(f"wrote {run_bench_accuracy(REPO_ROOT / 'bench', quick=args.quick, threads=args.threads, only=only)}")
        return 0
    if args.what == "mpi":
        from .bench_mpi import bench_mpi
        bench_mpi(REPO_ROOT / "bench" / "mpi_throughput.json", quick=args.quick)
        return 0
    from .bench_sph import bench_sph
    bench_sph(REPO_ROOT / "bench" / "sph_throughput.json", quick=args.quick)
    return 0


def cmd_validate(args: argparse.Namespace) -> int:
    from .validate import validate
    return validate(REPO_ROOT / "validation", which=args.which, from_record=args.from_record)


def cmd_sweep(args: argparse.Namespace) -> int:
    from . import studies
    out = args.out or RUNS / "studies" / (args.study + ("_quick" if args.quick else ""))
    if args.rans_ranks < 1:
        print(f"sweep --rans-ranks {args.rans_ranks}: not valid; valid: an integer >= 1", file=sys.stderr)
        return 2
    if args.slurm:
        array, report_job = studies.slurm_script(args.study, out, args.quick, threads=args.threads or 2,
                                                 rans_ranks=args.rans_ranks)
        print(f"wrote {array} and {report_job}; submit both, the report after the array:\n"
              f"  jobid=$(sbatch --parsable {array}) && sbatch --dependency=afterany:$jobid {report_job}")
        return 0
    if args.model is not None and args.case is None:
        print(f"sweep --model {args.model}: needs --case N (one case's model)", file=sys.stderr)
        return 2
    if args.case is not None:
        try:
            rows = studies.run_single(args.study, out, args.quick, args.case, args.threads, args.rans_ranks,
                                      models=None if args.model is None else (args.model,))
        except ValueError as exc:
            print(f"sweep: {exc}", file=sys.stderr)
            return 2
        return 0 if all(r.get("status") == "ok" for r in rows) else 3
    page = studies.run_study(args.study, out, quick=args.quick, jobs=args.jobs, threads=args.threads,
                             rans_ranks=args.rans_ranks, record_only=args.record_only)
    if page is None:  # an MPI rank other than 0: rank 0 reports
        return 0
    results = json.loads((out / "results.json").read_text())["cases"]
    for r in sorted(results, key=lambda r: (r["T"], r["H"], r["model"])):
        if r.get("status") == "ok":
            print(f"  {r['model']:4s} T = {r['T']:g} s, H = {r['H']:g} m: K = {r['K']:.3f}, phi = {r['phi_deg']:.1f} deg")
        else:
            print(f"  {r['model']:4s} T = {r['T']:g} s, H = {r['H']:g} m: {r['status']}")
    print(f"{args.study}: {out / 'results.json'}; report {page}")
    return 0 if all(r.get("status") == "ok" for r in results) else 3


def cmd_free_decay(args: argparse.Namespace) -> int:
    from .free_decay import run_and_report
    out = args.out or RUNS / "studies" / ("free_decay" + ("_quick" if args.quick else ""))
    result = run_and_report(out, quick=args.quick, threads=args.threads)
    for r in result["cases"]:
        print(f"  {r['model']:4s}: natural period {r['natural_period_s']:.3f} s, damping ratio {r['damping_ratio']:.3f} "
              f"(from {r['initial_displacement_m']:+.2f} m, fit to {result['fit_until_s']:.1f} s), wall time {r['wall_time_s']:.0f} s")
    c = result["comparison"]
    print(f"free decay: SPH / RANS natural period {c['natural_period_ratio']:.4f} (tolerance {100 * c['tolerance']:g} %: "
          f"{'met' if c['passed'] else 'NOT met'}); {out / 'results.json'}")
    return 0


def cmd_stress(args: argparse.Namespace) -> int:
    from .stress import run_stress
    rows, page = run_stress(args.out, quick=args.quick, only=args.case, jobs=args.jobs, threads=args.threads,
                            case_timeout_s=args.case_timeout)
    for r in rows:
        extra = "; ".join(r.get("failures") or []) or (r["status"] if not r.get("completed") else "")
        extra += (f" (from the record, commit {r.get('commit')})" if r.get("from_record") else " (finished run reused)"
                  if r.get("reused") else " (continued from its checkpoint)" if r.get("restarted") else "")
        print(f"  {r['verdict']:20s} {r['name']:20s} {_fmt_stress(r)} {extra}")
    failed = [r["name"] for r in rows if r["verdict"] == "FAIL"]
    print(f"stress: {len(rows)} cases, {len(failed)} expected-stable failed{': ' + ', '.join(failed) if failed else ''}; "
          f"{page}")
    return 3 if failed else 0


def _fmt_stress(r: dict) -> str:
    if not r.get("completed"):
        return ""
    return (f"max|drho| {r['worst_density_deviation']:.3g}, vmax {r['max_speed']:.3g} m/s, lost {r['particles_lost']}, "
            f"{r['wall_time_s']:.0f} s")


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
    b.add_argument("what", choices=["sph", "mpi", "accuracy"])
    b.add_argument("--quick", action="store_true", help="short spans / coarse resolutions")
    b.add_argument("--threads", type=int, default=None, help="OpenMP threads per SPH run (accuracy)")
    b.add_argument("--only", default=None, metavar="GROUP[,GROUP]",
                   help="accuracy: run only these stage groups (coupled, full_domain, rans); the others' rows come "
                        "from bench/accuracy.json where their inputs are unchanged")
    b.add_argument("--assemble", action="store_true",
                   help="accuracy: run no stage; rewrite bench/accuracy.json and its report from the rows it has")
    b.set_defaults(func=cmd_bench)
    v = sub.add_parser("validate", help="full-resolution validation cases (make validate)")
    v.add_argument("which", nargs="*", default=[], help="cases to run (default: all)")
    v.add_argument("--from-record", action="store_true",
                   help="owc only: assess the studies' recorded rows (validation/studies/), run no case")
    v.set_defaults(func=cmd_validate)
    s = sub.add_parser("sweep", help="a chamber study: SPH against RANS over cases (make study-*)")
    s.add_argument("study", choices=["resonance", "resolution", "rough"])
    s.add_argument("--quick", action="store_true", help="the minutes-per-case variant")
    s.add_argument("--out", type=Path, default=None)
    s.add_argument("--jobs", type=int, default=None, help="cases at a time on the local pool")
    s.add_argument("--threads", type=int, default=None, help="OpenMP threads per SPH run")
    s.add_argument("--slurm", action="store_true", help="write a SLURM job-array script and its report job instead of running")
    s.add_argument("--case", type=int, default=None, help="run only this case (a job-array task)")
    s.add_argument("--model", choices=["sph", "rans"], default=None, help="with --case: run only this model of it")
    s.add_argument("--record-only", action="store_true",
                   help="run no case: results.json and the report from the rows this folder and the record have")
    s.add_argument("--rans-ranks", type=int, default=1,
                   help="MPI ranks for each RANS chamber run (decomposePar, interFoam -parallel)")
    s.set_defaults(func=cmd_sweep)
    fd = sub.add_parser("free-decay", help="the chamber's free decay, SPH against RANS (make study-free-decay)")
    fd.add_argument("--quick", action="store_true", help="the coarse variant (minutes)")
    fd.add_argument("--out", type=Path, default=None)
    fd.add_argument("--threads", type=int, default=None, help="OpenMP threads for the SPH run")
    fd.set_defaults(func=cmd_free_decay)
    st = sub.add_parser("stress", help="the SPH stability suite (make stress); an interrupted suite resumes")
    st.add_argument("--quick", action="store_true", help="the quick variants (seconds to a minute each)")
    st.add_argument("--case", action="append", default=None, metavar="NAME", help="run only this case (repeatable)")
    st.add_argument("--out", type=Path, default=None, help="default: stress/ (stress/quick/ with --quick)")
    st.add_argument("--jobs", type=int, default=None, help="cases at a time (default: cores / threads)")
    st.add_argument("--threads", type=int, default=1, help="OpenMP threads per case")
    st.add_argument("--case-timeout", type=float, default=None, metavar="SECONDS",
                    help="stop a case after this much wall time: a failure, continued from its checkpoint next time")
    st.set_defaults(func=cmd_stress)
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
