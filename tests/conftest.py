"""Shared fixtures: the repository paths and the built solver (make setup builds it)."""
from __future__ import annotations

import signal
import subprocess
import threading
import time
from pathlib import Path

import pytest

from workflows import REPO_ROOT
from workflows.far_field import restart_time
from workflows.toolchain import ToolchainError, find_sph


@pytest.fixture(scope="session")
def sph_bin() -> Path:
    try:
        return find_sph()
    except ToolchainError as exc:
        pytest.fail(str(exc))


@pytest.fixture(scope="module")
def cache(tmp_path_factory) -> Path:
    """A run cache (OWC_CACHE_DIR) of the test module's own: its runs are real, never a developer's cached ones."""
    with pytest.MonkeyPatch.context() as mp:
        path = tmp_path_factory.mktemp("cache")
        mp.setenv("OWC_CACHE_DIR", str(path))
        yield path


@pytest.fixture
def stop_interfoam(monkeypatch):
    """`stop_interfoam(after_restart_point)`: the next interFoam to start is sent SIGTERM (as a killed job is) a
    few time steps after its first restart point (or, False, after its start); returns the list the times
    it was stopped at go to."""
    stopped: list[float] = []

    def arm(after_restart_point: bool, steps: int = 3) -> list[float]:
        real_popen = subprocess.Popen
        armed = [True]

        def popen(args, **kw):
            proc = real_popen(args, **kw)
            if "interFoam" in args and armed[0]:  # alone or under mpirun
                armed[0] = False
                case = Path(kw["cwd"])

                def stop() -> None:
                    deadline, since = time.monotonic() + 120, None
                    while proc.poll() is None and time.monotonic() < deadline:
                        log = case / "log.interFoam"
                        steps_so_far = log.read_bytes().count(b"\nTime = ") if log.is_file() else 0
                        if since is None and (not after_restart_point or restart_time(case) is not None):
                            since = steps_so_far
                        if since is not None and steps_so_far >= since + steps:
                            proc.send_signal(signal.SIGTERM)
                            stopped.append(float(log.read_bytes().rsplit(b"\nTime = ", 1)[1].split()[0]))
                            return
                        time.sleep(0.02)
                threading.Thread(target=stop, daemon=True).start()
            return proc
        monkeypatch.setattr(subprocess, "Popen", popen)
        return stopped
    return arm
