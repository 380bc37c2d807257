"""Linear wave kinematics and the choice of a wave theory for the interFoam `waveModels` library."""
from __future__ import annotations

import math
from dataclasses import dataclass

# g, the wavelength and the group velocity are re-exported: the flume uses the project's one dispersion solver.
from workflows.analysis.dispersion import G, group_velocity, wavelength
from workflows.analysis.dispersion import wavenumber as wavenumber_of_omega
from workflows.analysis.stream_function_rienecker_fenton1981 import solve as solve_stream_function

# Wave models of OpenFOAM v1912's waveModels library that the flume template can drive.
REGULAR_THEORIES = ("StokesI", "StokesII", "StokesV", "cnoidal", "streamFunction")
IRREGULAR_THEORY = "irregularMultiDirectional"

# `auto` is the stream-function wave for every regular wave: the exact steady wave below breaking at any Ursell
# number, with no mean mass flux in the lab frame (stream_function_inlet). The rule before it (Le Méhauté's diagram:
# StokesII below Ur = 8π²/3, cnoidal above it for L/h >= 10, StokesV below that) fell short where it mattered, as
# measured in v1912 (h = 10 m): StokesII's inlet pushes the wave's mass transport into the flume (0.656 m²/s at
# H = 3 m, T = 9 s), which a flume closed by the chamber keeps (the RANS chamber's two incident references parted by
# 9.5° at H = 2 m, T = 9 s, 1.7° with this inlet); cnoidal blew up at H = 4 m, T = 9 s; StokesV's first harmonic
# was 10 % / 13 % short of the steady wave's at H = 4 / 5 m, T = 9 s. The others stay, by name.


def wavenumber(period: float, depth: float) -> float:
    """Linear-dispersion wavenumber (rad/m) of period T (s) in depth h (m): the flume's wave is given by T."""
    return float(wavenumber_of_omega(2.0 * math.pi / period, depth, G))


@dataclass(frozen=True)
class TheoryChoice:
    theory: str
    ursell: float
    steepness: float
    reason: str


def choose_theory(height: float, period: float, depth: float) -> TheoryChoice:
    """The wave theory `auto` resolves to, with the wave's Ursell number and steepness (recorded with the run)."""
    length = wavelength(period, depth)
    ursell = height * length ** 2 / depth ** 3
    steepness = height / length
    return TheoryChoice(theory="streamFunction", ursell=ursell, steepness=steepness,
                        reason=f"the steady wave of any regular sea (Ursell number {ursell:.1f}, H/L = {steepness:.4f})")


def stokes_wavenumber(height: float, period: float, depth: float) -> float:
    """Wavenumber of a regular Stokes wave of height H and period T in a flume that carries no mean flux.

    A steep wave is longer than linear dispersion says: third-order Stokes celerity (Fenton 1985,
    Eulerian mean velocity zero) c_E = √(g tanh(kh)/k)·[1 + (ka)²(2 + 7S²)/(4(1 − S)²)], S = sech(2kh),
    less the depth-averaged return current g a²/(2 c h) that cancels the waves' mass transport (the
    flume's inlet and outlet pass no net flux). Solved for k at ω = 2π/T by fixed-point iteration from
    the linear k. Measured in the flume (h = 10 m, H = 2 m, T = 4 s, H/L = 0.081): the first harmonic's
    phase along 0.5–1.9 L gives k/k_linear = 0.958–0.962; this gives 0.966. Only meaningful where the
    Stokes expansion holds (Ursell number below the cnoidal limit).
    """
    omega = 2.0 * math.pi / period
    a = 0.5 * height
    k = k_linear = wavenumber(period, depth)
    for _ in range(100):
        s = 1.0 / math.cosh(2.0 * k * depth) if k * depth < 350.0 else 0.0  # deep water: sech underflows to 0
        c_euler = math.sqrt(G * math.tanh(k * depth) / k) * (1.0 + (k * a) ** 2 * (2.0 + 7.0 * s * s) / (4.0 * (1.0 - s) ** 2))
        c_linear = omega / k
        c = c_euler - G * a * a / (2.0 * c_linear * depth)
        k_new = 0.5 * (k + omega / c)  # damped: converges for every Stokes-range wave
        if abs(k_new - k) < 1e-12 * k_linear:
            return float(k_new)
        k = k_new
    raise ValueError(f"stokes_wavenumber did not converge for H = {height}, T = {period}, h = {depth}")


def stream_function_inlet(height: float, period: float, depth: float) -> dict[str, float | list[float]]:
    """The coefficients v1912's `streamFunction` inlet reads, for the Rienecker & Fenton (1981) wave of H, T, h.

    That inlet makes η = (1/k) Σ Ejs_j cos jθ and u = L/T − uMean + √(g/k) Σ j Bjs_j cosh(jkz)/cosh(jkh) cos jθ,
    θ = kx − ωt, z from the bed; the solver's lab-frame wave is η = Σ E_j cos jθ and u = c − Ū + Σ jk B_j
    cosh(jkz)/cosh(jkh) cos jθ, crest at θ = 0 in both. So uMean = Ū, Bjs_j = k^(3/2) B_j/√g and Ejs_j = k E_j.
    The solver's wave carries no mean mass flux in the lab frame (Q = c h): StokesII's carries the wave's mass
    transport into the flume (in the tiny test flume 0.55 m²/s at 1 L; this inlet 0.044 m²/s).
    """
    wave = solve_stream_function(height, period, depth)
    k = wave.k
    return {"uMean": wave.mean_speed, "waveLength": 2.0 * math.pi / k,
            "Bjs": (wave.b * k ** 1.5 / math.sqrt(G)).tolist(),
            "Ejs": (k * wave.eta_cosine_coefficients()[1:]).tolist()}


def first_harmonic_height(theory: str, height: float, period: float, depth: float) -> float:
    """2a₁ (m), the first-harmonic height of the regular wave of height H an inlet of `theory` is asked for: the
    stream-function wave's own (1.940 m for H = 2 m, 4.143 m for H = 5 m at T = 9 s, h = 10 m), H for the Stokes
    and cnoidal inlets (StokesI and II put all of H into it)."""
    if theory == "streamFunction":
        return 2.0 * solve_stream_function(height, period, depth).first_harmonic_amplitude
    return height
