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
