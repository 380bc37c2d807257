"""Short, coarse variants of the piston-flume validation (scenes/wave_flume.toml and
scenes/wave_reflection.toml; the full-resolution checks run in `make validate`).

At H/dp = 4 (Wendland C2, h = 1.7 dp, Antuono's delta-SPH, the scenes' physics) the SPH wave keeps its
height along the flume (1.95-2.01 m from 0.5 to 2 L over 56 s, measured); these variants check generation,
phase, absorption and drift near the paddle with the tolerances stated beside each assertion, wider than
the issue's criteria, which apply at H/dp >= 10 in `make validate`."""
from __future__ import annotations

import json
from pathlib import Path

import h5py
import numpy as np
import pytest

from workflows import REPO_ROOT
from workflows.analysis import fit_harmonics, group_velocity, wavenumber
from workflows.sph_run import SphRunError, run_sph
from workflows.validation import wave_flume, wave_reflection

SCENES = REPO_ROOT / "scenes"
H, T, DEPTH = 2.0, 7.0, 10.0
STROKE = 1.9464  # Biesel, T = 7 s, h = 10 m
SHORT_FLUME = ["resolution.dp=0.5", "time.end=35", "fluid=[{min=[0.0,0.0],max=[150.0,10.0]}]",
               "wall[0].max=[150.0,15.0]", "damping=[{x_start=120.0,x_end=150.0,strength=1.5}]"]


@pytest.fixture(scope="module")
def flume_run(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("wave_flume")
    run_sph(SCENES / "wave_flume.toml", out, SHORT_FLUME, threads=2)
    return out


def test_flume_generates_the_target_wave_near_the_paddle(flume_run: Path) -> None:
    s = json.loads((flume_run / "summary.json").read_text())
    assert s["status"] == "ok" and s["particles_lost"] == 0
    with h5py.File(flume_run / "gauges.h5") as f:
        g = f["eta_0.5L"]
        x = float(g.attrs["position"][0])
        t, eta = g["t"][:], g["value"][:]
    fit = fit_harmonics(t, eta, T, window=(2 * T + x / 6.5, t[-1]))
    # Coarse tolerance: measured -0.8 % at H/dp = 4 (generation and decay up to 0.5 L; -1.3 % with DBC walls,
    # -0.7 % with DBC and the notch at 2w alone, -3.1 % without the scene's gradient correction); full
    # criterion +-5 %.
    assert 0.9 * H < fit.height < 1.05 * H, fit.height
    # Phase against linear theory, eta = H/2 cos(wt - kx): the paddle's wave arrives on time.
    k = float(wavenumber(2 * np.pi / T, DEPTH))
    lag = np.degrees(fit.phases[0] - k * x)
    assert abs((lag + 180) % 360 - 180) < 20, lag  # measured -1.4 degrees (-3.0 with DBC walls)


def test_flume_paddle_stays_centred_and_absorbs_quietly(flume_run: Path) -> None:
    with h5py.File(flume_run / "gauges.h5") as f:
        p = f["paddle"]
        assert p.attrs["kind"] == "paddle"
        x, corr, u = p["value"][:], p["correction"][:], p["velocity"][:]
    # Measured at H/dp = 4: mean +1.2 % of the stroke, correction rms 3.1 % of the largest paddle speed (DBC walls:
    # -0.02 %, 3.3 %).
    assert abs(np.mean(x)) < 0.05 * STROKE  # the full criterion (wave_reflection)
    assert np.sqrt(np.mean(corr**2)) < 0.1 * np.max(np.abs(u))  # absorption trims, it does not drive


def test_piston_scene_errors_are_named(tmp_path: Path) -> None:
    with pytest.raises(SphRunError, match=r"wall\[1\]\.motion\.height: -1 is too small; valid: >= 0 m"):
        run_sph(SCENES / "wave_flume.toml", tmp_path / "a", ["wall[1].motion.height=-1", "resolution.dp=0.5"])
    # height = 0 is an absorbing-only paddle; without absorption it would never move
    with pytest.raises(SphRunError, match=r"wall\[1\]\.motion\.height: 0 with absorption = \"none\""):
        run_sph(SCENES / "wave_flume.toml", tmp_path / "c", ["wall[1].motion.height=0", "wall[1].motion.absorption=none"])
    with pytest.raises(SphRunError, match=r"absorption.*valid: none, long_wave, linear"):
        run_sph(SCENES / "wave_flume.toml", tmp_path / "b", ["wall[1].motion.absorption=perfect"])
    # The linear absorber's lag makes up the gauge's lead kd only up to 60 degrees (L/6 = 9.97 m at T = 7 s).
    with pytest.raises(SphRunError, match=r"wall\[1\]\.motion\.gauge_distance: 20 m puts the absorption gauge kd = 120"):
        run_sph(SCENES / "wave_flume.toml", tmp_path / "d", ["wall[1].motion.gauge_distance=20"])


def test_absorbing_paddle_facing_a_wall(tmp_path: Path) -> None:
    # Coarse, short variant of scenes/wave_reflection.toml: H/dp = 4 and 12 periods instead of H/dp = 10 and
    # 40. The wall reflects everything; the absorbing paddle must not pump energy back in or walk away.
    out = tmp_path / "reflection"
    scene = SCENES / "wave_reflection.toml"
    run = run_sph(scene, out, ["resolution.dp=0.5", "time.end=84"], threads=2)
    assert run.ok
    c = wave_reflection.analyse(out, height=H, period=T, depth=DEPTH, stroke=STROKE,
                                gauges=["eta_a", "eta_b", "eta_c"], reflector_x=wave_reflection.reflector_x(scene),
                                last_periods=4)
    assert c.particles_lost == 0
    # Measured here at H/dp = 4 with Adami's walls, the exact linear absorber, its notches at 2w and 3w and the
    # gradient correction: re-reflection 0.052, 0.025 against the target wave (which also counts what the SPH
    # wave loses on the way to the gauges). The incident wave is 1.003 m at +1.6 degrees from the target in the
    # early window and 0.996 m at -1.4 degrees in the last four periods: most of it is a 3 degree phase shift.
    # Wall reflection 1.02, paddle mean -1.8 % of the stroke, mean level at the gauges +0.026 m, of which the two
    # waves' second-order set-up there is +0.011 m: +0.015 m against the 0.05 m allowed. With DBC walls:
    # re-reflection 0.022 (0.073 against the target), paddle mean -3.8 %, level +0.036 m. The long-wave absorber
    # re-reflected 0.19 here (DBC; linear theory of its loop with the gauge 3.4 m out: 0.20).
    assert c.wall_reflection > 0.8, c                 # the wall really reflects
    assert c.re_reflection < 0.08, c                  # the full criterion is 10 %
    assert c.re_reflection_vs_target < 0.10, c        # 10 % as well (0.073 with DBC walls)
    assert abs(c.paddle_mean_over_stroke) < 0.05, c   # the full criterion
    assert abs(c.mean_level_change) < 0.005 * DEPTH, c  # the full criterion
    wave_reflection.plot(out, c, stroke=STROKE, period=T, path=tmp_path / "wave_reflection.png")
    assert (tmp_path / "wave_reflection.png").stat().st_size > 10_000


def test_standing_wave_setup_is_the_second_order_mean_level() -> None:
    # Deep water (kh = 10): the standing wave A cos kx cos wt has the second-order mean level (k A^2 / 4) cos 2kx
    # (u^2/2 + w^2/2 + eta phi_tz averaged at the surface); its two waves are A/2 each, in phase at x = 0.
    k, depth, a = 0.5, 20.0, 1.0
    for x in (0.0, 1.0, 2.5):
        setup = wave_reflection.standing_wave_setup(a / 2, a / 2, k, depth, np.array([x]))
        assert setup == pytest.approx(k * a * a / 4 * np.cos(2 * k * x), abs=1e-9)
    # it averages to zero over half a wavelength (water moved along the flume, none added), and a progressive
    # wave alone makes none
    xs = np.linspace(0, np.pi / k, 64, endpoint=False)
    assert wave_reflection.standing_wave_setup(0.3 + 0.4j, 0.2 - 0.1j, k, depth, xs) == pytest.approx(0, abs=1e-12)
    assert wave_reflection.standing_wave_setup(1.0, 0.0, k, depth, xs[:3]) == 0
    # intermediate depth: the wall's 4 m standing wave at T = 7 s, h = 10 m, at an antinode
    k7 = float(wavenumber(2 * np.pi / T, DEPTH))
    assert wave_reflection.standing_wave_setup(1.0, 1.0, k7, DEPTH, np.array([0.0])) == pytest.approx(0.108, abs=5e-4)


def test_reflection_windows_follow_the_group_velocity() -> None:
    # The scene's gauges (29.9-44.9 m) and wall (119.6 m) at T = 7 s, h = 10 m (c_g = 6.48 m/s): the ramp's end
    # reaches the farthest gauge at 14 + 6.9 s, the wall's reflection at 29.9 s; one whole period fits.
    start, end = wave_reflection.early_window(T, DEPTH, 2, [29.9, 35.9, 44.9], 119.6)
    assert start == pytest.approx(14 + 44.9 / float(group_velocity(T, DEPTH)))
    assert end == pytest.approx(start + T)
    with pytest.raises(ValueError, match="reflector_x = 60"):
        wave_reflection.early_window(T, DEPTH, 2, [29.9, 35.9, 44.9], 60.0)


@pytest.mark.parametrize("free_over_bound", [0.0, 0.05])
def test_free_second_harmonic_separated_from_a_decaying_wave(free_over_bound: float) -> None:
    # Six gauges 0.5 L apart, as the flume's. The first harmonic loses 9 % over 3 L and runs at 1.02 k (what
    # the SPH wave does); the bound part follows it (Stokes: proportional to A1^2), the free part travels with k2.
    omega = 2 * np.pi / T
    k, k2 = float(wavenumber(omega, DEPTH)), float(wavenumber(2 * omega, DEPTH))
    L = 2 * np.pi / k
    xs = L * np.arange(0.5, 3.01, 0.5)
    first = 1.0 * np.exp(-np.log(1 / 0.91) / (3 * L) * xs) * np.exp(-1.02j * k * xs)
    bound = 0.1 * np.exp(0.3j)
    second = bound * (first / np.mean(np.abs(first))) ** 2 + free_over_bound * abs(bound) * np.exp(1.1j - 1j * k2 * xs)
    (b, f), residual = wave_flume.separate_second_harmonic(xs, first, second, k2)
    assert abs(abs(f) / abs(b) - free_over_bound) < 1e-6
    assert abs(b - bound) < 1e-6 and np.max(np.abs(residual)) < 1e-9
    # (A bound part of constant amplitude at exactly 2 k, the earlier model, reads 0.029 of the bound as free
    # here when there is none, and 0.057 for 0.05.)


def test_free_second_harmonic_measured_where_it_has_arrived(tmp_path: Path) -> None:
    # The flume's gauges as in scenes/wave_flume.toml over its 70 s. The free second harmonic leaves the paddle
    # with the ramp and travels at the group velocity of 2 omega (2.8 m/s), so by the end it has reached only
    # the gauges up to 1.5 L; the first harmonic (6.5 m/s) has settled at all of them.
    omega = 2 * np.pi / T
    k, k2 = float(wavenumber(omega, DEPTH)), float(wavenumber(2 * omega, DEPTH))
    cg, cg2 = (float(group_velocity(p, DEPTH)) for p in (T, T / 2))
    L = 2 * np.pi / k
    t = np.arange(0, 70, 0.07)
    bound, free = 0.12, 0.024

    def switched_on(front: np.ndarray) -> np.ndarray:  # the paddle's ramp over 2 T, carried to x at cg
        return np.clip(front / (2 * T), 0, 1)

    with h5py.File(tmp_path / "gauges.h5", "w") as f:
        for i, x in enumerate(L * np.r_[np.arange(0.25, 1.51, 0.25), 2.0, 2.5, 3.0]):
            eta = (switched_on(t - x / cg) * (0.97 * np.cos(omega * t - k * x) + bound * np.cos(2 * (omega * t - k * x)))
                   + switched_on(t - x / cg2) * free * np.cos(2 * omega * t - k2 * x + 1.1))
            g = f.create_group(f"g{i}")
            g.attrs["kind"], g.attrs["position"] = "elevation", [x, 0.0]
            g["t"], g["value"] = t, 10 + eta
    c = wave_flume.analyse(tmp_path / "gauges.h5", height=H, period=T, depth=DEPTH)
    assert c.free_wave_gauges == 6
    assert abs(c.free_to_bound - free / bound) < 0.01, c.free_to_bound
    # Fitted over all nine gauges from the first harmonic's settling, as before, it read 0.147 for the 0.200 here.


def test_flume_decay_is_not_read_from_a_partial_standing_wave() -> None:
    # The scene's gauges (every L/4 to 1.5 L, then every L/2 to 3 L). An incident wave losing 3 % per wavelength,
    # 0.7 % longer than linear theory's (what the dp = 0.4 m SPH flume does), and 5 % of it reflected back from
    # the damping zone: heights alone, sampled every L/2 at one phase of the standing pattern, would read the
    # reflection as a change of height; the incident/reflected fit separates it.
    k = float(wavenumber(2 * np.pi / T, DEPTH))
    L = 2 * np.pi / k
    xs = L * np.array([0.25, 0.5, 0.75, 1, 1.25, 1.5, 2, 2.5, 3])
    alpha, kk = -np.log(0.97) / L, k / 1.007
    rng = np.random.default_rng(3)
    incident = np.exp(-(1j * kk + alpha) * xs)
    reflected = 0.05 * np.exp(-alpha * xs[-1]) * np.exp(0.7j) * np.exp((1j * kk + alpha) * (xs - xs[-1]))
    first = incident + reflected + 0.003 * (rng.standard_normal(xs.size) + 1j * rng.standard_normal(xs.size))
    a, r, ratio = wave_flume.fit_incident_and_reflected(xs, first, k)
    assert a * L == pytest.approx(alpha * L, abs=0.002)
    assert r == pytest.approx(0.05, abs=0.005)
    assert ratio == pytest.approx(1 / 1.007, abs=0.001)
