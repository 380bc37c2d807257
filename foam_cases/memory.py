"""Whether interFoam's mesh fits in this machine's memory: checked before a case is built, so that a resolution
no machine here can run is one clear error and not a blockMesh that swaps for an hour."""
from __future__ import annotations

import os
import resource
from pathlib import Path

# interFoam (2-D VOF, laminar) held 1.0-1.7 kB a cell above about 0.1 GB: maximum resident set sizes of
# 101 / 105 / 131 / 231 / 624 MB at 1,520 / 5,616 / 21,172 / 80,028 / 313,372 cells (`/usr/bin/time -v
# interFoam` on the far field of scenes/far_field.toml at resolution.dp = 0.2 ... 0.0125 m, a few steps each).
BYTES_PER_CELL = 1.7e3
BASE_BYTES = 0.1e9


def memory_limit() -> tuple[float, str]:
    """(bytes, what they are): the least of this machine's memory, this process's address-space limit and its
    control group's limit (a batch job's --mem). What other processes use of it is not subtracted."""
    limits = [(float(os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")), "this machine's memory")]
    soft, _ = resource.getrlimit(resource.RLIMIT_AS)
    if soft != resource.RLIM_INFINITY:
        limits.append((float(soft), "this process's memory limit"))
    for path in (Path("/sys/fs/cgroup/memory.max"), Path("/sys/fs/cgroup/memory/memory.limit_in_bytes")):
        text = path.read_text().strip() if path.is_file() else ""
        if text.isdigit():
            limits.append((float(text), "this job's memory limit (cgroup)"))
    return min(limits)


def mesh_memory_problem(cells: int) -> str | None:
    """None when a mesh of `cells` fits; else what it would need against what there is."""
    need = BASE_BYTES + BYTES_PER_CELL * cells
    memory, what = memory_limit()
    if need <= memory:
        return None
    return (f"a mesh of {cells:,} cells, which interFoam needs about {need / 1e9:.3g} GB for "
            f"({BYTES_PER_CELL / 1e3:g} kB a cell), more than {what} ({memory / 1e9:.3g} GB)")
