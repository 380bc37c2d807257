"""Write the interFoam chamber case: this folder's template plus the far-field flume's numerics files,
edited as parsed dictionaries with PyFoam."""
from __future__ import annotations

import copy
import json
import shutil
from dataclasses import asdict, dataclass
from pathlib import Path

from PyFoam.Basics.DataStructures import TupleProxy, Vector
from PyFoam.RunDictionary.ParsedParameterFile import ParsedParameterFile

from foam_cases.wave_flume.case import TEMPLATE as FLUME_TEMPLATE
from foam_cases.wave_flume.case import _write_numerics, set_regular_inlet

from .config import ChamberCase
from .mesh import ChamberMesh

TEMPLATE = Path(__file__).resolve().parent / "template"
# identical physics and numerics to the far field: taken from its template, not copied into this one
SHARED_FILES = ("constant/g", "constant/transportProperties", "constant/turbulenceProperties",
                "system/fvSchemes", "system/fvSolution", "system/decomposeParDict")
LAYOUT_FILE = "sampling.json"
FORCE_PATCHES = {"front_wall": "frontWallForce", "back_wall": "backWallForce"}  # wall -> function object
OVERTOPPING_FUNCTION = "overtopping"  # surfaceFieldValue: the water flux over the front wall's top (topoSetDict's zone)

# a hex's faces with outward normals, in blockMesh's local vertex numbering
_FACE = {"x-": (0, 4, 7, 3), "x+": (1, 2, 6, 5), "z-": (0, 3, 2, 1), "z+": (4, 5, 6, 7),
         "y-": (0, 1, 5, 4), "y+": (3, 7, 6, 2)}


@dataclass(frozen=True)
class ChamberLayout:
    """What the reader needs: the gauge columns as sampled (cell centres), the z faces, the widths."""
    gauges: dict[str, float]
    z_faces: list[float]
    y: float
    thickness: float
    depth: float
    sample_interval: float
    initial_displacement: float  # chamber level at t = 0 as setFields makes it (whole cells)
    cells: int

    def save(self, case_dir: Path) -> None:
        (case_dir / LAYOUT_FILE).write_text(json.dumps(asdict(self), indent=1))

    @classmethod
    def load(cls, case_dir: Path) -> "ChamberLayout":
        return cls(**json.loads((case_dir / LAYOUT_FILE).read_text()))


def _edit(path: Path) -> ParsedParameterFile:
    return ParsedParameterFile(str(path))


def _vertex(ix: int, iz: int, iy: int) -> int:
    return iy * 16 + iz * 4 + ix


def _hex(i: int, j: int) -> list[int]:
    return [_vertex(i, j, 0), _vertex(i + 1, j, 0), _vertex(i + 1, j, 1), _vertex(i, j, 1),
            _vertex(i, j + 1, 0), _vertex(i + 1, j + 1, 0), _vertex(i + 1, j + 1, 1), _vertex(i, j + 1, 1)]


def _face(block: tuple[int, int], side: str) -> list[int]:
    h = _hex(*block)
    return [h[k] for k in _FACE[side]]


def _patch_faces(mesh: ChamberMesh) -> dict[str, list[list[int]]]:
    blocks = mesh.blocks()
    return {
        "inlet": [_face((0, j), "x-") for j in range(3)],
        "backWall": [_face((2, j), "x+") for j in range(3)],
        "bottom": [_face((i, 0), "z-") for i in range(3)],
        "atmosphere": [_face((i, 2), "z+") for i in range(3)],
        # the hole's four sides, each the face of the fluid block next to it
        "frontWall": [_face((0, 1), "x+"), _face((2, 1), "x-"), _face((1, 0), "z+"), _face((1, 2), "z-")],
        "frontAndBack": [_face(b, s) for b in blocks for s in ("y-", "y+")],
    }


def _write_mesh(case: Path, mesh: ChamberMesh) -> None:
    # no length prefix on long lists: `blocks` mixes words and lists, and a prefix would count tokens
    d = ParsedParameterFile(str(case / "system" / "blockMeshDict"), longListOutputThreshold=None)
    xs = [mesh.columns[0].origin] + [c.origin + c.length for c in mesh.columns]
    zs = [mesh.rows[0].origin] + [r.origin + r.length for r in mesh.rows]
    ys = [0.0, mesh.thickness]
    d["vertices"] = [[xs[ix], ys[iy], zs[iz]] for iy in range(2) for iz in range(4) for ix in range(4)]
    blocks = []
    for i, j in mesh.blocks():
        col, row = mesh.columns[i], mesh.rows[j]
        blocks += ["hex", _hex(i, j), [col.cells, 1, row.cells], "simpleGrading", [col.grading(), 1, row.grading()]]
    d["blocks"] = blocks
    faces = _patch_faces(mesh)
    boundary = d["boundary"]
    for k in range(0, len(boundary), 2):
        boundary[k + 1]["faces"] = faces[boundary[k]]
    d.writeFile()


def _box(lo: tuple[float, float, float], hi: tuple[float, float, float]) -> TupleProxy:
    return TupleProxy([Vector(*lo), Vector(*hi)])  # two bare vectors (`box (a) (b);`), not a list


def _write_water(case: Path, cfg: ChamberCase, mesh: ChamberMesh, displacement: float) -> None:
    d = _edit(case / "system" / "setFieldsDict")
    regions = d["regions"]
    big = mesh.x.length + 1.0
    regions[1]["box"] = _box((-1.0, -1.0, -1.0), (big, mesh.thickness + 1.0, cfg.depth))
    if displacement != 0.0:
        # the chamber's column raised (water above still level) or lowered (air below it)
        chamber = copy.deepcopy(regions[1])
        lo, hi = sorted((cfg.depth, cfg.depth + displacement))
        chamber["box"] = _box((cfg.x_front_inner, -1.0, lo), (big, mesh.thickness + 1.0, hi))
        chamber["fieldValues"] = ["volScalarFieldValue", "alpha.water", 1 if displacement > 0 else 0]
        regions += ["boxToCell", chamber]
    d.writeFile()


def _write_crest(case: Path, mesh: ChamberMesh) -> None:
    """The overtopping zone's box: the chamber column's seaward faces above the wall row (a block interface)."""
    d = _edit(case / "system" / "topoSetDict")
    x = mesh.columns[2].origin
    z_top = mesh.rows[2].origin
    # A quarter of the wall column's cell width: the faces of the cells beside the interface, half a cell away,
    # stay out, and the box keeps its thickness when PyFoam writes it with six significant digits (5e-4 m did
    # not with the wall at x = 449.66 m: the box held no face and interFoam stopped).
    wall = mesh.columns[1]
    eps = 0.25 * wall.length / wall.cells
    d["actions"][0]["box"] = _box((x - eps, -1.0, z_top), (x + eps, mesh.thickness + 1.0, mesh.z.length + 1.0))
    d.writeFile()


def _write_inlet(case: Path, cfg: ChamberCase) -> None:
    d = _edit(case / "constant" / "waveProperties")
    inlet = d["inlet"]
    if cfg.free_decay is None:
        set_regular_inlet(inlet, cfg.theory, cfg.height if cfg.inlet_height is None else cfg.inlet_height, cfg.period,
                          cfg.depth)
        inlet["rampTime"] = cfg.ramp_periods * cfg.period
    else:
        # still sea: the inlet only absorbs what the oscillating column radiates
        inlet["waveModel"] = "shallowWaterAbsorption"
        for key in ("waveHeight", "wavePeriod", "waveAngle", "rampTime", "activeAbsorption"):
            del inlet[key]
        alpha = _edit(case / "0" / "alpha.water")
        alpha["boundaryField"]["inlet"] = {"type": "zeroGradient"}
        alpha.writeFile()
    d.writeFile()


def _turbulence_patches(case: Path) -> None:
    """The far field's turbulence fields name its own patches: give the chamber walls the bed's wall functions."""
    for name in ("k", "nut", "omega"):
        f = _edit(case / "0" / name)
        bf = f["boundaryField"]
        bf["frontWall"] = bf["backWall"] = bf["bottom"]
        del bf["outlet"]
        f.writeFile()


def _write_control(case: Path, cfg: ChamberCase, layout: ChamberLayout, mesh: ChamberMesh) -> None:
    d = _edit(case / "system" / "controlDict")
    d["endTime"] = cfg.end_time
    d["writeInterval"] = cfg.end_time  # fields once, at the end: the probes and forces carry the data
    d["maxCo"] = cfg.numerics.max_co
    d["maxAlphaCo"] = cfg.numerics.max_co
    d["maxDeltaT"] = cfg.interval
    functions = d["functions"]
    for name in ("gauges", *FORCE_PATCHES.values()):  # the overtopping flux is written every step
        functions[name]["writeInterval"] = cfg.interval
    centres = mesh.z.centres().tolist()
    functions["gauges"]["probeLocations"] = [[x, layout.y, z] for x in layout.gauges.values() for z in centres]
    d.writeFile()


def build_case(cfg: ChamberCase, case_dir: Path) -> ChamberLayout:
    """Copy the templates to `case_dir` (which must not exist) and set the case up for `cfg`."""
    shutil.copytree(TEMPLATE, case_dir)
    (case_dir / "0.orig").rename(case_dir / "0")
    for rel in SHARED_FILES:
        shutil.copy(FLUME_TEMPLATE / rel, case_dir / rel)
    mesh = cfg.mesh()
    xc = mesh.x.centres()
    layout = ChamberLayout(
        gauges={name: float(xc[mesh.x.cell_containing(x)]) for name, x in cfg.gauges.items()},
        z_faces=mesh.z.faces().tolist(), y=0.5 * mesh.thickness, thickness=mesh.thickness, depth=cfg.depth,
        sample_interval=cfg.interval, initial_displacement=cfg.initial_displacement(),
        cells=mesh.cells)
    _write_mesh(case_dir, mesh)
    _write_water(case_dir, cfg, mesh, layout.initial_displacement)
    _write_crest(case_dir, mesh)
    _write_inlet(case_dir, cfg)
    _write_numerics(case_dir, cfg)  # it reads only cfg.numerics, which the chamber shares with the flume
    if cfg.numerics.turbulence != "laminar":
        _turbulence_patches(case_dir)
    _write_control(case_dir, cfg, layout, mesh)
    layout.save(case_dir)
    return layout

