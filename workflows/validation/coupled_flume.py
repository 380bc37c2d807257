"""Coupled empty flume at other periods: scenes/coupled_flume.toml (T = 7 s) rescaled to the wavelength
of period T, so that the SPH domain stays two wavelengths long with its damping zone and gauges at the same
fractions of L (damping strength scaled with 1/T), and the run long enough for the 1 L gauge to see four settled periods."""
from __future__ import annotations

import copy

from .. import REPO_ROOT, scene_file
from ..analysis import group_velocity, wavelength

SCENE = REPO_ROOT / "scenes" / "coupled_flume.toml"
BASE_PERIOD = 7.0


def scene_for(period: float, mode: str = "flux_piston", transfer_correction: bool = True,
              dp: float | None = None, settled_periods: float = 4.0, absorption: bool = True,
              energy_calibration: bool = True) -> dict:
    """absorption = False: the paddle follows the far field open loop (no active absorption), so that the
    generation of the paddle signal alone is measured (the absorption's feedback makes up part of any
    generation error: at T = 4 s it turned a 27 % smaller paddle signal into a 10 % smaller wave).
    energy_calibration = False: a judged case runs once at signal gain 1 (a calibration is a few runs, each
    37-49 min on 2 threads at T = 12 s here)."""
    base = scene_file.load(SCENE)
    depth = float(base["far_field"]["wave"]["depth"])
    L0, L, cg = wavelength(BASE_PERIOD, depth), wavelength(period, depth), group_velocity(period, depth)
    s = copy.deepcopy(base)
    f = L / L0

    def scaled_x(pt: list[float]) -> list[float]:
        return [pt[0] * f if pt[0] > 0 else pt[0], pt[1]]

    s["domain"]["max"] = scaled_x(s["domain"]["max"])
    for table in s["fluid"] + [w for w in s["wall"] if w.get("shape") == "tank"]:
        table["max"] = scaled_x(table["max"])
    for zone in s["damping"]:
        zone["x_start"] *= f
        zone["x_end"] *= f
        zone["strength"] *= BASE_PERIOD / period  # about 10/T
    for g in s["gauge"]:
        g["x"] *= f
    s["far_field"]["wave"]["period"] = period
    motion = s["wall"][1]["motion"]
    # The judged cases calibrate the paddle's power to the far field's energy flux; the transfer correction's
    # proof (open loop, with and without kh/m1) measures the signal as read.
    motion.update(coupling_mode=mode, transfer_correction=transfer_correction,
                  energy_calibration=energy_calibration and transfer_correction and absorption)
    if mode != "profile":
        motion.pop("profile_linear_band", None)  # the layered paddle's key; a flux piston refuses it
    if not absorption:
        motion["absorption"] = "none"
    if dp is not None:
        s["resolution"]["dp"] = dp
    ramp = float(s["far_field"]["wave"]["ramp_periods"]) * period
    x_far = L + max(g["x"] for g in s["gauge"])  # x_c is one wavelength from the far field's inlet
    s["time"]["end"] = round(ramp + x_far / cg + (1 + settled_periods) * period, 1)
    s["output"]["gauge_interval"] = period / 100
    H, dp_used = float(s["far_field"]["wave"]["height"]), float(s["resolution"]["dp"])
    s["scene"]["description"] = f"coupled empty flume, h = {depth:g} m, H = {H:g} m, T = {period:g} s, H/dp = {H / dp_used:g}"
    s["scene"]["name"] = (f"coupled_flume_T{period:g}_{mode}{'' if transfer_correction else '_no_transfer'}"
                          f"{'' if absorption else '_open_loop'}")
    return s

