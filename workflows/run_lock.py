"""A cached run's temporary folder is locked while a process (the workflow or the solver it started) works in it,
so that a folder nobody holds is one a stopped run left behind: the next run of the same stage may continue it."""
from __future__ import annotations

import fcntl
import os
import shutil
import socket
import time
from collections.abc import Callable
from pathlib import Path

__all__ = ["RUN_LOCK", "hold_run_lock", "new_run_folder"]

RUN_LOCK = ".running"


def hold_run_lock(folder: Path) -> int | None:
    """An open descriptor holding `folder`'s run lock; None when another process holds it, when the folder is
    gone, or when the file system has no flock (then nothing is ever adopted: a stopped run starts again). Pass it
    to the solver (pass_fds), so the lock lasts while the workflow or its solver is alive."""
    try:
        fd = os.open(folder / RUN_LOCK, os.O_RDWR | os.O_CREAT, 0o644)
    except FileNotFoundError:
        return None
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:  # BlockingIOError: held; ENOSYS, EOPNOTSUPP, ENOLCK: no locks on this file system
        os.close(fd)
        return None
    return fd


def new_run_folder(run_dir: Path, fill: Callable[[Path], None] = lambda folder: None) -> tuple[Path, int | None]:
    """A new temporary folder for `run_dir`'s run, <run_dir>.tmp-<stamp>, and its held lock: made, locked and
    filled (`fill`) under a name no other process looks at, so none adopts or removes it half made."""
    stamp = f"{socket.gethostname()}-{os.getpid()}-{time.time_ns()}"
    new = run_dir.with_name(f"{run_dir.name}.new-{stamp}")
    new.mkdir()
    lock = hold_run_lock(new)
    try:
        fill(new)
    except BaseException:
        if lock is not None:
            os.close(lock)
        shutil.rmtree(new, ignore_errors=True)
        raise
    tmp = run_dir.with_name(f"{run_dir.name}.tmp-{stamp}")
    new.rename(tmp)
    return tmp, lock
