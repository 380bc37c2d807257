"""Write an interFoam wave-flume case from the template, editing parsed dictionaries with PyFoam."""
from __future__ import annotations

import json
import shutil
from dataclasses import asdict, dataclass
from pathlib import Path

from PyFoam.Basics.DataStructures import TupleProxy, Vector
from PyFoam.RunDictionary.ParsedParameterFile import ParsedParameterFile

from .config import FlumeConfig
from .mesh import FlumeMesh
from .theory import stream_function_inlet

TEMPLATE = Path(__file__).resolve().parent / "template"
LAYOUT_FILE = "sampling.json"


@dataclass(frozen=True)
class SamplingLayout:
    """Where the probes sit: the columns' x (cell centres) and the cells' z faces."""
    x_c: float
    gauges: dict[str, float]
    z_faces: list[float]
    y: float
    depth: float
    sample_interval: float

    def save(self, case_dir: Path) -> None:
        (case_dir / LAYOUT_FILE).write_text(json.dumps(asdict(self), indent=1))

    @classmethod
    def load(cls, case_dir: Path) -> "SamplingLayout":
        return cls(**json.loads((case_dir / LAYOUT_FILE).read_text()))


def _edit(path: Path) -> ParsedParameterFile:
    return ParsedParameterFile(str(path))


def _write_mesh(case: Path, mesh: FlumeMesh) -> None:
    d = _edit(case / "system" / "blockMeshDict")
    lx, ly, lz = mesh.x.length, mesh.thickness, mesh.z.length
    d["vertices"] = [[0, 0, 0], [lx, 0, 0], [lx, ly, 0], [0, ly, 0],
                     [0, 0, lz], [lx, 0, lz], [lx, ly, lz], [0, ly, lz]]
    d["blocks"] = ["hex", list(range(8)), [mesh.x.cells, 1, mesh.z.cells], "simpleGrading",
                   [mesh.x.grading(), 1, mesh.z.grading()]]
    d.writeFile()


def _write_still_water(case: Path, mesh: FlumeMesh, depth: float) -> None:
    d = _edit(case / "system" / "setFieldsDict")
    box = d["regions"][1]
    # two bare vectors (`box (a) (b);`), not a list of them
    box["box"] = TupleProxy([Vector(-1.0, -1.0, -1.0), Vector(mesh.x.length + 1.0, mesh.thickness + 1.0, depth)])
    d.writeFile()


def set_regular_inlet(inlet: dict, theory: str, height: float, period: float, depth: float) -> None:
    """A regular wave into a parsed inlet dictionary: its model, height and period, and a stream-function wave's
    coefficients (the flume and the chamber write the one inlet)."""
    inlet["waveModel"] = theory
    inlet["waveHeight"] = height
    inlet["wavePeriod"] = period
    if theory == "streamFunction":
        inlet.update(stream_function_inlet(height, period, depth))


def _write_waves(case: Path, cfg: FlumeConfig) -> None:
    d = _edit(case / "constant" / "waveProperties")
    inlet = d["inlet"]
    inlet["waveModel"] = cfg.wave.theory
    inlet["rampTime"] = cfg.wave.ramp_time
    spectrum = cfg.wave.spectrum
    if spectrum is None:
        set_regular_inlet(inlet, cfg.wave.theory, cfg.wave.height, cfg.wave.period, cfg.wave.depth)
    else:
        for key in ("waveHeight", "wavePeriod", "waveAngle"):
            del inlet[key]
        # one row per frequency, one column per direction (a single direction here)
        inlet["wavePeriods"] = [[p] for p in spectrum.periods]
        inlet["waveHeights"] = [[h] for h in spectrum.heights]
        inlet["wavePhases"] = [[p] for p in spectrum.phases]
        inlet["waveDirs"] = [[0.0] for _ in spectrum.periods]
    d.writeFile()


def _write_numerics(case: Path, cfg: FlumeConfig) -> None:
    num = cfg.numerics
    schemes = _edit(case / "system" / "fvSchemes")
    euler = num.time_scheme == "Euler"
    schemes["ddtSchemes"]["default"] = "Euler" if euler else f"CrankNicolson {num.crank_nicolson_psi}"
    schemes.writeFile()
    solution = _edit(case / "system" / "fvSolution")
    # MULES sub-cycling keeps alpha bounded with Euler; CrankNicolson in v1912 requires a single cycle.
    solution["solvers"]["alpha.water"]["nAlphaSubCycles"] = 3 if euler else 1
    solution.writeFile()
    turbulence = _edit(case / "constant" / "turbulenceProperties")
    if num.turbulence == "laminar":
        turbulence["simulationType"] = "laminar"
    else:
        turbulence["simulationType"] = "RAS"
        turbulence["RAS"]["RASModel"] = num.turbulence
        for field in (TEMPLATE / "0.turbulence").iterdir():
            shutil.copy(field, case / "0" / field.name)
    turbulence.writeFile()
    decompose = _edit(case / "system" / "decomposeParDict")
    decompose["numberOfSubdomains"] = num.ranks
    decompose["simpleCoeffs"]["n"] = [num.ranks, 1, 1]
    decompose.writeFile()


def _write_control(case: Path, cfg: FlumeConfig, layout: SamplingLayout, mesh: FlumeMesh) -> None:
    d = _edit(case / "system" / "controlDict")
    d["endTime"] = cfg.end_time
    d["writeInterval"] = cfg.end_time  # fields once, at the end: the probes carry the data
    d["maxCo"] = cfg.numerics.max_co
    d["maxAlphaCo"] = cfg.numerics.max_co
    d["maxDeltaT"] = cfg.sample_interval
    centres = mesh.z.centres().tolist()
    functions = d["functions"]
    functions["coupling"]["writeInterval"] = cfg.sample_interval
    functions["coupling"]["probeLocations"] = [[layout.x_c, layout.y, z] for z in centres]
    functions["gauges"]["writeInterval"] = cfg.sample_interval
    functions["gauges"]["probeLocations"] = [[x, layout.y, z] for x in layout.gauges.values() for z in centres]
    d.writeFile()


def build_case(cfg: FlumeConfig, case_dir: Path) -> SamplingLayout:
    """Copy the template to `case_dir` (which must not exist) and set it up for `cfg`."""
    shutil.copytree(TEMPLATE, case_dir, ignore=shutil.ignore_patterns("0.turbulence"))
    (case_dir / "0.orig").rename(case_dir / "0")
    mesh = cfg.mesh()
    xc = mesh.x.centres()
    layout = SamplingLayout(
        x_c=float(xc[mesh.x.cell_containing(cfg.x_c)]),
        gauges={name: float(xc[mesh.x.cell_containing(x)]) for name, x in cfg.gauges.items()},
        z_faces=mesh.z.faces().tolist(), y=0.5 * mesh.thickness, depth=cfg.wave.depth,
        sample_interval=cfg.sample_interval)
    _write_mesh(case_dir, mesh)
    _write_still_water(case_dir, mesh, cfg.wave.depth)
    _write_waves(case_dir, cfg)
    _write_numerics(case_dir, cfg)
    _write_control(case_dir, cfg, layout, mesh)
    layout.save(case_dir)
    return layout
