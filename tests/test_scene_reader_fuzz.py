"""The Python side's scene readers under mutation (the SPH reader has tests/test_scene_fuzz.py): every key of
the far-field scene and of the coupled scene's [far_field] tables deleted, given a value of the wrong type,
a negative, zero, non-finite, tiny or huge one, and an unknown key beside it. Each mutant must plan (a valid
scene) or raise one SceneError; where the value itself is wrong (not merely one whose consequences are, such as
a period short enough to break the wave) the message names the key. No OpenFOAM or SPH runs: these checks
happen before any work starts, which is the point.
"""
from __future__ import annotations

import copy
import math
import tomllib
from collections.abc import Iterator

import pytest

from workflows import REPO_ROOT
from workflows.coupled import plan_coupled
from workflows.far_field import SceneError
from workflows.far_field_scene import plan

SCENES = REPO_ROOT / "scenes"
# values whose type or sign is wrong for every key of these tables, then values of the right type whose
# consequences may be refused (a 1e-12 s period, a 1e6 m depth)
WRONG = ("abc", "", [1.0], {}, True, -1.0, 0, float("nan"), float("inf"), -float("inf"))
EXTREME = (1e-12, 2.5, 1e6, 1e30)


def leaves(tables: dict, prefix: tuple[str, ...] = ()) -> Iterator[tuple[str, ...]]:
    for key, value in tables.items():
        if isinstance(value, dict) and value:
            yield from leaves(value, prefix + (key,))
        else:
            yield prefix + (key,)


def mutants(scene: dict, root: tuple[str, ...]) -> Iterator[tuple[str, dict, bool]]:
    """(name, mutated scene, whether the error must name the key) for every leaf under `root`."""
    tables = scene
    for k in root:
        tables = tables[k]
    for path in leaves(tables):
        for op, value in [("delete", None), *(("wrong", v) for v in WRONG), *(("extreme", v) for v in EXTREME)]:
            s = copy.deepcopy(scene)
            d = s
            for k in root + path[:-1]:
                d = d[k]
            if op == "delete":
                del d[path[-1]]
            else:
                d[path[-1]] = value
            yield ".".join(root + path) + f" {op} {value!r}", s, op != "extreme"
        s = copy.deepcopy(scene)
        d = s
        for k in root + path[:-1]:
            d = d[k]
        d["colour"] = "blue"
        yield ".".join(root + path[:-1]) + ".colour unknown", s, True


def outcome(reader, scene: dict, name: str, named: bool) -> str | None:
    """None when the reader planned the scene or refused it as it must; else what went wrong."""
    try:
        reader(scene)
    except SceneError as exc:
        leaf = name.split(" ")[0].split(".")[-1]
        if named and leaf not in str(exc) and not name.startswith(("scene.", "far_field.scene.")):
            return f"{name}: the error does not name {leaf}: {exc}"
        return None
    except Exception as exc:  # noqa: BLE001 - any other exception is the finding
        return f"{name}: {type(exc).__name__}: {exc}"
    return None


def test_far_field_scene_mutants_plan_or_name_the_key():
    scene = tomllib.loads((SCENES / "far_field.toml").read_text())
    cases = list(mutants(scene, ()))
    assert len(cases) > 400
    problems = [p for name, s, named in cases if (p := outcome(plan, s, name, named))]
    assert not problems, "\n".join(problems[:20])


def test_coupled_scene_far_field_mutants_plan_or_name_the_key():
    scene = tomllib.loads((SCENES / "coupled_flume.toml").read_text())
    cases = list(mutants(scene, ("far_field",)))
    assert len(cases) > 100
    problems = [p for name, s, named in cases if (p := outcome(plan_coupled, s, name, named))]
    assert not problems, "\n".join(problems[:20])


@pytest.mark.parametrize("key,value", [("resolution.dp", 1e-4), ("wave.depth", math.inf)])
def test_the_far_field_refuses_what_no_run_here_could_do(key, value):
    scene = tomllib.loads((SCENES / "far_field.toml").read_text())
    section, leaf = key.split(".")
    scene[section][leaf] = value
    with pytest.raises(SceneError, match=key.replace(".", r"\.")):
        plan(scene)
