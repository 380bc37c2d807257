"""The SPH stage: run the `sph` executable on a scene and read its summary."""
from __future__ import annotations

import json
import os
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

from .toolchain import find_sph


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


def run_sph(scene: Path, out_dir: Path, overrides: list[str] = (), threads: int | None = None,
            extra_args: list[str] = ()) -> SphResult:
    """Run one SPH scene; scene errors raise SphRunError with the solver's message, an unstable run
    returns its summary (status names the cause) so the caller decides."""
    cmd = [str(find_sph()), "run", str(scene), "--out", str(out_dir)]
    for o in overrides:
        cmd += ["--set", o]
    if threads:
        cmd += ["--threads", str(threads)]
    if not progress_wanted():
        cmd.append("--no-progress")
    cmd += list(extra_args)
    proc = subprocess.run(cmd, stderr=None if progress_wanted() else subprocess.PIPE, text=True)
    summary_path = out_dir / "summary.json"
    if proc.returncode in (1, 2, 5, 6) or not summary_path.exists():
        raise SphRunError((proc.stderr or "").strip() or f"sph exited with {proc.returncode} and wrote no summary")
    return SphResult(out_dir=out_dir, summary=json.loads(summary_path.read_text()), returncode=proc.returncode)
