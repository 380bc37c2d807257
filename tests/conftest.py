"""Shared fixtures: the repository paths and the built solver (make setup builds it)."""
from __future__ import annotations

from pathlib import Path

import pytest

from workflows import REPO_ROOT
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
