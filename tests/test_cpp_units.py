"""The C++ GoogleTest cases, collected through ctest so that one pytest summary counts both languages."""
from __future__ import annotations

import json
import subprocess

import pytest

from workflows import REPO_ROOT

BUILD = REPO_ROOT / "build"


def ctest_names() -> list[str]:
    try:
        out = subprocess.run(["ctest", "--test-dir", str(BUILD), "--show-only=json-v1"], capture_output=True,
                             text=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError) as exc:
        raise RuntimeError(f"cannot list the C++ tests in {BUILD} (run `make setup`): {exc}") from exc
    names = [t["name"] for t in json.loads(out)["tests"]]
    if not names:
        raise RuntimeError(f"ctest found no C++ tests in {BUILD}; rebuild with `make setup`")
    return names


@pytest.mark.parametrize("name", ctest_names())
def test_cpp(name: str) -> None:
    proc = subprocess.run(["ctest", "--test-dir", str(BUILD), "-R", f"^{name}$", "--output-on-failure"],
                          capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout[-4000:] + proc.stderr[-2000:]
