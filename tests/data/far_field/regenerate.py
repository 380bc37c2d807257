"""Regenerate the recorded far-field output used by the parsing tests.

Runs tests/data/far_field/tiny.toml through interFoam (a few seconds) in a temporary cache and keeps
its probe files (the last ROWS samples, the wave fully arrived, to stay small) and sampling layout under
tests/data/far_field/case/.
Usage: .venv/bin/python tests/data/far_field/regenerate.py
"""
from __future__ import annotations

import os
import shutil
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
KEEP = ("sampling.json", "postProcessing/coupling/0/U", "postProcessing/coupling/0/alpha.water",
        "postProcessing/gauges/0/alpha.water")
ROWS = 100


def copy_tail(source: Path, target: Path, rows: int) -> None:
    """Header lines and the last `rows` sample rows of a probe file."""
    lines = source.read_text().splitlines(keepends=True)
    header = [line for line in lines if line.startswith("#")]
    samples = [line for line in lines if not line.startswith("#")]
    target.write_text("".join(header + samples[-rows:]))


def main() -> None:
    with tempfile.TemporaryDirectory() as cache:
        os.environ["OWC_CACHE_DIR"] = cache
        from workflows.far_field import load_scene, plan, simulate
        from workflows.toolchain import find_openfoam
        run_dir = simulate(plan(load_scene(HERE / "tiny.toml")), find_openfoam(), progress=False)
        target = HERE / "case"
        shutil.rmtree(target, ignore_errors=True)
        for rel in KEEP:
            (target / rel).parent.mkdir(parents=True, exist_ok=True)
            if rel.startswith("postProcessing"):
                copy_tail(run_dir / "case" / rel, target / rel, ROWS)
            else:
                shutil.copy(run_dir / "case" / rel, target / rel)
    print(f"wrote {target}")


if __name__ == "__main__":
    main()
