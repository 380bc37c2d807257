"""Linear wave kinematics and the choice of a wave theory for the interFoam `waveModels` library."""
from __future__ import annotations

import math
from dataclasses import dataclass

# g and the wavelength are re-exported: the flume uses the project's one dispersion solver.
from workflows.analysis.dispersion import G, wavelength
from workflows.analysis.dispersion import wavenumber as wavenumber_of_omega

# Wave models of OpenFOAM v1912's waveModels library that the flume template can drive.
REGULAR_THEORIES = ("StokesI", "StokesII", "StokesV", "cnoidal")
IRREGULAR_THEORY = "irregularMultiDirectional"

# Region boundaries after the Le Méhauté (1976) diagram, expressed in Ursell number and steepness:
# Stokes expansions lose validity for Ur = H L²/h³ above 8π²/3 (≈ 26); below that, linear theory
# serves small steepness H/L. `auto` does not pick StokesV: measured here (v1912, h = 10 m, H = 2 m,
# T = 4 s, H/L = 0.081, 10 cells per H, 60 per L) its generated first harmonic was 7–11 % below H
# where StokesII's was within 1–4 %; a scene can still ask for StokesV by name.
URSELL_CNOIDAL = 8.0 * math.pi ** 2 / 3.0
STEEPNESS_STOKES_I = 0.006


def wavenumber(period: float, depth: float) -> float:
    """Linear-dispersion wavenumber (rad/m) of period T (s) in depth h (m): the flume's wave is given by T."""
    return float(wavenumber_of_omega(2.0 * math.pi / period, depth, G))


def group_velocity(period: float, depth: float) -> float:
    k = wavenumber(period, depth)
    kh = k * depth
    c = 2.0 * math.pi / period / k
    return 0.5 * c * (1.0 + 2.0 * kh / math.sinh(2.0 * kh))


@dataclass(frozen=True)
class TheoryChoice:
    theory: str
    ursell: float
    steepness: float
    reason: str


def choose_theory(height: float, period: float, depth: float) -> TheoryChoice:
    """The wave theory `auto` resolves to, with the numbers that decided it."""
    length = wavelength(period, depth)
    ursell = height * length ** 2 / depth ** 3
    steepness = height / length
    if ursell >= URSELL_CNOIDAL:
        theory, reason = "cnoidal", f"Ursell number {ursell:.1f} >= {URSELL_CNOIDAL:.1f}"
    elif steepness < STEEPNESS_STOKES_I:
        theory, reason = "StokesI", f"H/L = {steepness:.4f} < {STEEPNESS_STOKES_I}"
    else:
        theory, reason = "StokesII", f"Ursell number {ursell:.1f} < {URSELL_CNOIDAL:.1f}, H/L = {steepness:.4f} >= {STEEPNESS_STOKES_I}"
    return TheoryChoice(theory=theory, ursell=ursell, steepness=steepness, reason=reason)
