"""The SPH stage: run the `sph` executable on a scene and read its summary."""
from __future__ import annotations

import json
import os
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

from .toolchain import ToolchainError, find_mpi, find_sph


class SphRunError(RuntimeError):
    """The solver rejected the scene or stopped without a summary."""


@dataclass(frozen=True)
class SphResult:
    out_dir: Path
    summary: dict
    returncode: int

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
            extra_args: list[str] = (), ranks: int | None = None) -> SphResult:
    """Run one SPH scene, on `ranks` MPI ranks (default: $SPH_RANKS, else 1) of `threads` threads each;
    scene errors raise SphRunError with the solver's message, an unstable run returns its summary
    (status names the cause) so the caller decides."""
    cmd = [str(find_sph()), "run", str(scene), "--out", str(out_dir)]
    for o in overrides:
        cmd += ["--set", o]
    if threads:
        cmd += ["--threads", str(threads)]
    if not progress_wanted():
        cmd.append("--no-progress")
    cmd += list(extra_args)
    cmd = sph_command(cmd, ranks_wanted(ranks), threads)
    proc = subprocess.run(cmd, stderr=None if progress_wanted() else subprocess.PIPE, text=True)
    summary_path = out_dir / "summary.json"
    if proc.returncode in (1, 2, 5, 6) or not summary_path.exists():
        raise SphRunError((proc.stderr or "").strip() or f"sph exited with {proc.returncode} and wrote no summary")
    return SphResult(out_dir=out_dir, summary=json.loads(summary_path.read_text()), returncode=proc.returncode)
