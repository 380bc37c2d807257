"""Full RANS reference of the OWC chamber: interFoam flume with active-absorbing generation and the chamber at its end."""
from .case import FORCE_PATCHES, OVERTOPPING_FUNCTION, ChamberLayout, build_case
from .config import (DEFAULT_NUMERICS, LEVEL_RATIO, REQUIRED_GAUGES, ChamberCase, ChamberCaseError, ChamberShape,
                     band_cell_height, check_case)
from .mesh import ChamberMesh, chamber_mesh
from .output import read_forces, read_surface_value

__all__ = ["DEFAULT_NUMERICS", "FORCE_PATCHES", "LEVEL_RATIO", "OVERTOPPING_FUNCTION", "REQUIRED_GAUGES", "ChamberCase", "ChamberCaseError", "ChamberShape",
           "ChamberLayout", "ChamberMesh", "band_cell_height", "build_case", "chamber_mesh", "check_case", "read_forces", "read_surface_value"]
