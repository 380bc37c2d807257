"""Scene files: TOML read into a dict, with `--set section.key=value` overrides applied the way the
solver applies them (the value is TOML; a bare word is a string)."""
from __future__ import annotations

import tomllib
from pathlib import Path


class SceneFileError(ValueError):
    """A scene file or an override that cannot be read."""


def parse_value(text: str) -> object:
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text


def apply_overrides(scene: dict, overrides: list[str], source: str) -> dict:
    for item in overrides:
        path, sep, value = item.partition("=")
        if not sep or not path:
            raise SceneFileError(f"{source}: --set {item}: expected section.key=value")
        *sections, key = path.split(".")
        table = scene
        for part in sections:
            name, bracket, index = part.partition("[")
            if bracket:  # "wall[1]": the second [[wall]] table
                tables = table.get(name)
                try:
                    table = tables[int(index.rstrip("]"))]
                except (TypeError, ValueError, IndexError, KeyError):
                    raise SceneFileError(f"{source}: --set {item}: '{name}' has no table at index {index.rstrip(']')}") from None
            else:
                table = table.setdefault(part, {})
            if not isinstance(table, dict):
                raise SceneFileError(f"{source}: --set {item}: '{part}' is not a section")
        table[key] = parse_value(value)
    return scene


def load(path: Path, overrides: list[str] = ()) -> dict:
    try:
        with open(path, "rb") as f:
            scene = tomllib.load(f)
    except FileNotFoundError:
        raise SceneFileError(f"{path}: no such scene file") from None
    except tomllib.TOMLDecodeError as exc:
        raise SceneFileError(f"{path}: not valid TOML: {exc}") from None
    return apply_overrides(scene, list(overrides), str(path))


def scene_type(scene: dict) -> str:
    return str(scene.get("scene", {}).get("type", "sph"))
