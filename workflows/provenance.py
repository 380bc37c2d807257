"""What a recorded result was made from: the digest of the code that produced it, and the checkout's commit.

bench/accuracy.json and stress/results.json, kept in the repository, reuse a row only while the code it was
measured with is unchanged, so that a later session, or another machine, skips work already done; the rows of
validation/*.json name the commit they ran at.
"""
from __future__ import annotations

import hashlib
import subprocess
from pathlib import Path
from typing import Sequence

from . import REPO_ROOT

__all__ = ["SPH_SOURCES", "code_digest", "git_commit"]

SPH_SOURCES = ("sph_solver", "workflows/sph_run.py")  # what builds and runs the SPH solver


def code_digest(paths: Sequence[str], root: Path = REPO_ROOT) -> str:
    """Digest of every source file under `paths` (tests and caches left out)."""
    h = hashlib.sha256()
    for top in paths:
        base = root / top
        files = [base] if base.is_file() else sorted(f for f in base.rglob("*") if f.is_file())
        for f in files:
            rel = f.relative_to(root)
            if {"tests", "__pycache__"} & set(rel.parts) or f.suffix == ".pyc":
                continue
            h.update(str(rel).encode())
            h.update(f.read_bytes())
    return h.hexdigest()


def git_commit() -> str:
    """The checkout's commit (with '+changes' when the tree differs from it), or 'unknown' outside git."""
    def git(*args: str) -> str:
        return subprocess.run(["git", *args], cwd=REPO_ROOT, capture_output=True, text=True, check=True,
                              timeout=10).stdout.strip()
    try:
        return git("rev-parse", "--short", "HEAD") + ("+changes" if git("status", "--porcelain", "--untracked-files=no") else "")
    except (OSError, subprocess.SubprocessError):
        return "unknown"
