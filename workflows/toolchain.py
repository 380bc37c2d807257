"""The one place that finds the external programs: OpenFOAM, Open MPI and the `sph` executable.

Each finder returns what a caller needs to launch the program, or raises ToolchainError naming
what is missing and the one command that installs it.
"""
from __future__ import annotations

import os
import shutil
import subprocess
from dataclasses import dataclass, field
from pathlib import Path

from . import REPO_ROOT

DEBIAN_OPENFOAM_DIR = Path("/usr/share/openfoam")


class ToolchainError(RuntimeError):
    """A required external program is missing or unusable."""


@dataclass(frozen=True)
class OpenFOAM:
    project_dir: Path
    version: str
    env: dict[str, str] = field(repr=False)

    def run(self, args: list[str], cwd: Path, log: Path) -> subprocess.CompletedProcess:
        """Run an OpenFOAM utility in `cwd`, its output kept in `log`."""
        with open(log, "w") as out:
            return subprocess.run(args, cwd=cwd, env=self.env, stdout=out, stderr=subprocess.STDOUT)


def _openfoam_version(project_dir: Path) -> str:
    # Debian ships etc/controlDict only; the packaged build is v1912. A user build names itself in its path.
    for candidate in (os.environ.get("WM_PROJECT_VERSION"), project_dir.name.removeprefix("OpenFOAM-")):
        if candidate and candidate[0] in "v0123456789":
            return candidate
    return "v1912"


def find_openfoam() -> OpenFOAM:
    """Debian's packaged OpenFOAM, or a user installation named by WM_PROJECT_DIR / FOAM_INST_DIR."""
    candidates: list[Path] = []
    if os.environ.get("WM_PROJECT_DIR"):
        candidates.append(Path(os.environ["WM_PROJECT_DIR"]))
    if os.environ.get("FOAM_INST_DIR"):
        inst = Path(os.environ["FOAM_INST_DIR"])
        candidates += sorted(inst.glob("OpenFOAM-*"), reverse=True) + [inst]
    candidates.append(DEBIAN_OPENFOAM_DIR)
    solver = shutil.which("interFoam")
    for project_dir in candidates:
        if (project_dir / "etc" / "controlDict").is_file() and solver:
            env = dict(os.environ)
            version = _openfoam_version(project_dir)
            env["WM_PROJECT_DIR"] = str(project_dir)
            env.setdefault("WM_PROJECT_VERSION", version)  # PyFoam warns without it
            return OpenFOAM(project_dir=project_dir, version=version, env=env)
    looked = ", ".join(str(c) for c in candidates)
    if not solver:
        raise ToolchainError(
            "OpenFOAM not found: `interFoam` is not on PATH. Install it with `make setup` "
            "(runs `apt-get install openfoam`), or put your own build's bin folder on PATH and set WM_PROJECT_DIR.")
    raise ToolchainError(
        f"OpenFOAM not found: no etc/controlDict under {looked}. Set WM_PROJECT_DIR to your installation "
        "(Debian's package: WM_PROJECT_DIR=/usr/share/openfoam, installed by `make setup`).")


@dataclass(frozen=True)
class MPI:
    mpirun: str
    flags: tuple[str, ...]

    def command(self, ranks: int, program: list[str], oversubscribe: bool = False,
                bind_to_none: bool = False) -> list[str]:
        extra = ("--oversubscribe",) if oversubscribe else ()
        if bind_to_none:  # OpenMP threads of one rank would otherwise share the one core the rank is bound to
            extra += ("--bind-to", "none")
        return [self.mpirun, *self.flags, *extra, "-np", str(ranks), *program]


def find_mpi() -> MPI:
    """Open MPI's launcher; `--allow-run-as-root` only when running as root."""
    mpirun = shutil.which("mpirun") or shutil.which("mpiexec")
    if not mpirun:
        raise ToolchainError("MPI not found: `mpirun` is not on PATH. Install it with `make setup` "
                             "(runs `apt-get install openmpi-bin libopenmpi-dev`).")
    flags = ("--allow-run-as-root",) if os.geteuid() == 0 else ()
    return MPI(mpirun=mpirun, flags=flags)


def find_sph() -> Path:
    """The `sph` executable: $SPH_BIN, else the build folder of this checkout."""
    path = Path(os.environ.get("SPH_BIN", REPO_ROOT / "build" / "bin" / "sph"))
    if not path.is_file() or not os.access(path, os.X_OK):
        raise ToolchainError(f"SPH solver not found at {path}: build it with `make setup` "
                             "(or point SPH_BIN at an `sph` executable).")
    return path
