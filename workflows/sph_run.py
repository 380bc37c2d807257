"""The SPH stage: run the `sph` executable on a scene and read its summary."""
from __future__ import annotations

import hashlib
import json
import os
import shutil
import subprocess
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import tomli_w

from .run_lock import RUN_LOCK, hold_run_lock, new_run_folder
from .toolchain import ToolchainError, find_mpi, find_sph


class SphRunError(RuntimeError):
    """The solver rejected the scene or stopped without a summary."""


@dataclass(frozen=True)
class SphResult:
    out_dir: Path
    summary: dict
    returncode: int
    timed_out: bool = False     # stopped by run_sph's timeout_s (then its status reads "interrupted: SIGTERM ...")

    @property
    def ok(self) -> bool:
        return self.summary.get("status") == "ok"


def progress_wanted() -> bool:
    return sys.stderr.isatty() and os.environ.get("CI", "").lower() not in ("1", "true", "yes")


def ranks_wanted(ranks: int | None = None) -> int:
    """MPI ranks for an SPH run: the argument, else $SPH_RANKS, else 1 (no mpirun)."""
    if ranks is None:
        text = os.environ.get("SPH_RANKS", "").strip() or "1"
        try:
            ranks = int(text)
        except ValueError:
            raise ToolchainError(f"SPH_RANKS = {text!r} is not valid: a whole number of MPI ranks >= 1") from None
    if ranks < 1:
        raise ToolchainError(f"SPH ranks = {ranks} is not valid: a whole number of MPI ranks >= 1")
    return ranks


def sph_command(program: list[str], ranks: int, threads: int | None) -> list[str]:
    """`program` as is on one rank, else under mpirun (unbound when a rank runs several threads)."""
    if ranks == 1:
        return program
    # Oversubscription allowed: a workstation run of more ranks than free cores is slow, not wrong.
    return find_mpi().command(ranks, program, oversubscribe=True, bind_to_none=threads != 1)


def run_sph(scene: Path, out_dir: Path, overrides: list[str] = (), threads: int | None = None,
            extra_args: list[str] = (), ranks: int | None = None, hold_fds: tuple[int, ...] = (),
            timeout_s: float | None = None) -> SphResult:
    """Run one SPH scene, on `ranks` MPI ranks (default: $SPH_RANKS, else 1) of `threads` threads each;
    scene errors raise SphRunError with the solver's message, an unstable run returns its summary
    (status names the cause) so the caller decides. The solver inherits `hold_fds` (a run folder's lock).
    After `timeout_s` seconds of wall time the solver is stopped as by a Ctrl-C: on one rank it ends its step
    with a checkpoint (the run can continue with --restart) and the result has timed_out set; stopped before
    its time loop began, or killed (as mpirun may kill its ranks after forwarding the signal), it wrote no
    summary of this run, which is a SphRunError like any solver killed by a signal."""
    cmd = [str(find_sph()), "run", str(scene), "--out", str(out_dir)]
    for o in overrides:
        cmd += ["--set", o]
    if threads:
        cmd += ["--threads", str(threads)]
    if not progress_wanted():
        cmd.append("--no-progress")
    cmd += list(extra_args)
    cmd = sph_command(cmd, ranks_wanted(ranks), threads)
    summary_path = out_dir / "summary.json"
    started_ns = time.time_ns()
    with subprocess.Popen(cmd, stderr=None if progress_wanted() else subprocess.PIPE, text=True,
                          pass_fds=hold_fds) as proc:
        timed_out = False
        try:
            _, stderr = proc.communicate(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            timed_out = True
            stderr = stop_gracefully(proc, grace_s=0.0)
        except KeyboardInterrupt:
            stop_gracefully(proc)
            raise
    stopped = f" (stopped by the wall-clock limit of {timeout_s:g} s)" if timed_out else ""
    if proc.returncode < 0:  # killed: a summary.json there is an earlier run's (a restarted case keeps it)
        raise SphRunError(f"sph was killed by signal {-proc.returncode}{stopped} and wrote no summary of this run; "
                          f"its last checkpoint in {out_dir} (if any) is kept. {(stderr or '').strip()}".strip())
    # written by this run (file times are coarse: 50 ms of slack, far less than a solver's start-up)
    fresh = summary_path.is_file() and summary_path.stat().st_mtime_ns >= started_ns - 50_000_000
    if proc.returncode in (1, 2, 5, 6) or not fresh:
        raise SphRunError((stderr or "").strip() or f"sph exited with {proc.returncode} and wrote no summary{stopped}")
    summary = json.loads(summary_path.read_text())
    # a run that finished, or went unstable, as the limit came is what it is
    return SphResult(out_dir=out_dir, summary=summary, returncode=proc.returncode,
                     timed_out=timed_out and proc.returncode == 4 and interrupted(summary))


def stop_gracefully(proc: subprocess.Popen, grace_s: float = 10.0) -> str | None:
    """After a Ctrl-C or a timeout: the solver ends its step and writes a checkpoint on its first SIGINT or
    SIGTERM (a second one kills it). A terminal's Ctrl-C reached it with us; a SIGINT sent to this process alone
    did not, so it gets one SIGTERM if it is still running after `grace_s`, and a kill if it has not stopped a
    minute later. Returns the rest of its stderr when that was piped."""
    try:
        return proc.communicate(timeout=grace_s)[1]
    except subprocess.TimeoutExpired:
        proc.terminate()
    try:
        return proc.communicate(timeout=60)[1]
    except subprocess.TimeoutExpired:
        proc.kill()
        return proc.communicate()[1]


RUN_INPUTS = "run_inputs.json"  # in a resumable run's folder: the inputs it was run from (see resume_run)


def run_inputs(scene: Path, overrides: Sequence[str] = ()) -> dict[str, Any]:
    """What a run folder is made from: the scene file, the overrides and the solver binary."""
    return {"scene": scene.name, "scene_sha256": hashlib.sha256(scene.read_bytes()).hexdigest(),
            "overrides": list(overrides), "solver_sha256": hashlib.sha256(find_sph().read_bytes()).hexdigest()}


def resume_run(out: Path, inputs: dict[str, Any]) -> tuple[SphResult | None, bool]:
    """A finished run of the same inputs in `out` (reused as it is), else whether the run there can continue
    from its checkpoint (same inputs, stopped before its end: killed, or cut by --max-steps). A folder made
    from other inputs (a changed scene, a rebuilt solver) is kept beside it as `<out>.previous`, replacing an
    older one there (a full validation case is hours of work), and `out` starts empty, stamped with these."""
    stamp = out / RUN_INPUTS
    if stamp.is_file() and json.loads(stamp.read_text()) == inputs:
        summary = out / "summary.json"
        if summary.is_file():
            s = json.loads(summary.read_text())
            if not interrupted(s):
                return SphResult(out_dir=out, summary=s, returncode=0), False
        return None, (out / "checkpoint.h5").is_file()
    if out.is_dir() and any(out.iterdir()):
        previous = out.with_name(out.name + ".previous")
        shutil.rmtree(previous, ignore_errors=True)
        out.rename(previous)
    out.mkdir(parents=True, exist_ok=True)
    stamp.write_text(json.dumps(inputs, indent=1))
    return None, False


SPH_RUN_FORMAT = 1  # bump when a cached SPH run folder's layout changes


def interrupted(summary: dict) -> bool:
    """Whether a run stopped before its end (a signal, --max-steps) and can continue from its checkpoint."""
    return str(summary.get("status", "")).startswith("interrupted")


def _left_behind(run_dir: Path) -> tuple[Path, int] | None:
    """Temporary folders of this same run (the name is the digest of everything the run is made from) that no
    process holds: one whose solver finished after its workflow died is cached as it is; the first one stopped
    with a checkpoint is returned with its lock, to continue; the others are removed."""
    found = None
    for tmp in sorted(run_dir.parent.glob(f"{run_dir.name}.tmp-*")):
        fd = hold_run_lock(tmp)
        if fd is None:
            continue
        summary = tmp / "summary.json"
        if not tmp.is_dir():  # its owner renamed it into the cache before letting go of the lock
            os.close(fd)
            continue
        if summary.is_file() and not interrupted(json.loads(summary.read_text())) and not run_dir.exists():
            tmp.rename(run_dir)
            (run_dir / RUN_LOCK).unlink(missing_ok=True)
        elif found is None and (tmp / "checkpoint.h5").is_file() and not run_dir.exists():
            found = (tmp, fd)
            continue
        else:
            shutil.rmtree(tmp, ignore_errors=True)
        os.close(fd)
    return found


def run_sph_cached(scene: dict, inputs: dict[str, tuple[Path, str]] | None = None,
                   threads: int | None = None) -> tuple[Path, SphResult | None]:
    """The run folder of `scene` (a parsed scene; written as scene.toml, with `inputs` copied beside it under
    their names), from the cache or run there under a temporary name and renamed when complete. Named by the
    scene's text, each input's digest (what the solver reads of it) and the solver binary. A run of the same
    name that was stopped part way (no process holds its folder's lock: a killed job, a Ctrl-C, the end of a
    session) continues from its checkpoint; an interrupted run is never cached. The result is None when the
    folder came from the cache."""
    from .far_field import cache_root
    text = tomli_w.dumps(scene)
    sph = find_sph()
    h = hashlib.sha256()
    h.update(json.dumps({"format": SPH_RUN_FORMAT, "scene": text}, sort_keys=True).encode())
    for name, (_, digest) in sorted((inputs or {}).items()):
        h.update(f"{name}={digest}".encode())
    h.update(sph.read_bytes())
    run_dir = cache_root() / f"sph-{h.hexdigest()[:16]}"
    if (run_dir / "summary.json").is_file():
        return run_dir, None
    run_dir.parent.mkdir(parents=True, exist_ok=True)
    left = _left_behind(run_dir)
    if (run_dir / "summary.json").is_file():  # an orphaned solver had finished it
        return run_dir, None
    if left is not None:
        tmp, lock = left
    else:
        def fill(folder: Path) -> None:
            for name, (path, _) in (inputs or {}).items():
                shutil.copyfile(path, folder / name)
            (folder / "scene.toml").write_text(text)
        tmp, lock = new_run_folder(run_dir, fill)
    try:
        result = run_sph(tmp / "scene.toml", tmp, threads=threads, extra_args=["--restart"] if left else [],
                         hold_fds=() if lock is None else (lock,))
        if interrupted(result.summary):
            raise SphRunError(f"SPH stage {result.summary['status']}; its folder {tmp} continues from its "
                              f"checkpoint when the same stage runs again")
        try:  # still holding the lock: nobody adopts a folder on its way into the cache
            tmp.rename(run_dir)
        except OSError:  # the same run finished elsewhere first
            shutil.rmtree(tmp)
        else:
            (run_dir / RUN_LOCK).unlink(missing_ok=True)
    finally:
        if lock is not None:
            os.close(lock)
    return run_dir, result
