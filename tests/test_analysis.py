"""Analysis on synthetic gauge records built from linear wave theory.

Every record carries what real gauges do: a start-up ramp, a 30 % second harmonic, a slow linear
drift and Gaussian noise with σ = 10 % of the wave height (fixed seed). The issue's tolerances:
K within 0.5 %, φ within 0.5°, Kr within 0.02.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from workflows.analysis import (
    G,
    amplification_factor,
    amplification_from_fits,
    fit_harmonics,
    lowpass_zero_phase,
    phase_lag_deg,
    phase_lag_from_fits,
    piston_m1,
    separate_goda_suzuki,
    separate_mansard_funke,
    wavelength,
    wavenumber,
    wrap_phase_deg,
    zero_crossing_heights,
)

PERIOD = 7.0  # s, the resolution-study wave of the reference paper
DEPTH = 10.0  # m
OMEGA = 2.0 * math.pi / PERIOD
K_WAVE = float(wavenumber(OMEGA, DEPTH))
LENGTH = 2.0 * math.pi / K_WAVE
AMPLITUDE = 1.0  # m, H = 2 m
N_PERIODS = 46
WINDOW = (4.0 * PERIOD, 44.0 * PERIOD)  # after the ramp, 40 whole periods
DRIFT = 1.0e-3  # m/s: 0.28 m over the record
SECOND_HARMONIC = 0.3


def sample_times(per_period: int = 1500, jitter: float = 0.0, seed: int = 1) -> np.ndarray:
    """Uniform sample times, optionally jittered by ± jitter steps (still increasing for jitter < 0.5)."""
    step = PERIOD / per_period
    t = np.arange(N_PERIODS * per_period + 1) * step
    return t + jitter * step * np.random.default_rng(seed).uniform(-1.0, 1.0, t.size)


def disturbed(
    t: np.ndarray, linear: np.ndarray, second: np.ndarray, height: float, rng: np.random.Generator
) -> np.ndarray:
    """A gauge record: ramped linear wave plus its second harmonic, slow drift and 10 % (of H) noise."""
    ramp = np.where(t < 2.0 * PERIOD, 0.5 - 0.5 * np.cos(0.5 * OMEGA * t), 1.0)  # done before the window
    return ramp * (linear + second) + DRIFT * t + rng.normal(0.0, 0.1 * height, t.size)


def gauge(t: np.ndarray, amplitude: float, theta: float, rng: np.random.Generator) -> np.ndarray:
    """a·cos(ωt − θ) with a 30 % second harmonic locked to it."""
    phase = OMEGA * t - theta
    second = SECOND_HARMONIC * amplitude * np.cos(2.0 * phase - 0.7)
    return disturbed(t, amplitude * np.cos(phase), second, 2.0 * amplitude, rng)


def partial_standing_wave(
    t: np.ndarray, x: float, kr: float, theta_i: float, theta_r: float, rng: np.random.Generator
) -> np.ndarray:
    """Incident (+x) and reflected (−x) linear waves at x, with the incident wave's bound second harmonic."""
    incident = OMEGA * t - K_WAVE * x - theta_i
    reflected = OMEGA * t + K_WAVE * x - theta_r
    linear = AMPLITUDE * (np.cos(incident) + kr * np.cos(reflected))
    second = SECOND_HARMONIC * AMPLITUDE * np.cos(2.0 * incident)
    return disturbed(t, linear, second, 2.0 * AMPLITUDE, rng)


# --- dispersion -------------------------------------------------------------------------------


def test_wavenumber_satisfies_dispersion_for_all_kh() -> None:
    omega = np.logspace(-4, 2.5, 400)
    k = wavenumber(omega, DEPTH)
    assert (k * DEPTH).min() < 1e-3 and (k * DEPTH).max() > 1e3
    np.testing.assert_allclose(G * k * np.tanh(k * DEPTH), omega**2, rtol=1e-13)


def test_wavenumber_matches_bracketed_root_and_limits() -> None:
    for period, depth in [(4.0, 10.0), (7.0, 10.0), (12.0, 10.0), (2.0, 0.5), (20.0, 3000.0)]:
        omega = 2.0 * math.pi / period
        upper = 10.0 * omega**2 / G + 10.0 / depth
        root = brentq(lambda k: G * k * math.tanh(k * depth) - omega**2, 1e-12, upper, xtol=1e-15)
        assert wavenumber(omega, depth) == pytest.approx(root, rel=1e-12)
    assert wavenumber(1e-4, 10.0) == pytest.approx(1e-4 / math.sqrt(G * 10.0), rel=1e-6)  # shallow: k = ω/√(gh)
    assert wavenumber(20.0, 10.0) == pytest.approx(20.0**2 / G, rel=1e-12)  # deep: k = ω²/g
    assert isinstance(wavenumber(1.0, 10.0), float)
    assert wavelength(np.array([[4.0, 7.0]]), 10.0).shape == (1, 2)
    assert LENGTH == pytest.approx(59.82, abs=0.01)


def test_piston_m1_limits() -> None:
    # Biesel: a piston in shallow water makes H = kh S; in deep water H = 2 S.
    k_shallow = float(wavenumber(2.0 * math.pi / 200.0, 1.0))
    assert piston_m1(200.0, 1.0) == pytest.approx(k_shallow * 1.0, rel=1e-3)
    assert piston_m1(2.0, 100.0) == pytest.approx(2.0, rel=1e-9)
    assert piston_m1(7.0, 10.0) == pytest.approx(1.02754, rel=1e-4)  # H / 1.9464 m, the wave_reflection stroke


@pytest.mark.parametrize(
    ("omega", "depth", "name"), [(-1.0, 10.0, "omega"), (1.0, 0.0, "depth"), (math.nan, 10.0, "omega")]
)
def test_wavenumber_rejects_bad_input(omega: float, depth: float, name: str) -> None:
    with pytest.raises(ValueError, match=name):
        wavenumber(omega, depth)


# --- harmonic fit -----------------------------------------------------------------------------


def test_harmonic_fit_recovers_exact_signal_over_whole_periods() -> None:
    t = sample_times(per_period=200)
    amplitudes, thetas = np.array([1.2, 0.36, 0.1]), np.array([0.4, -2.0, 3.0])
    eta = 0.3 + 0.002 * (t - 100.0)
    eta += sum(a * np.cos(n * OMEGA * t - th) for n, a, th in zip((1, 2, 3), amplitudes, thetas))
    fit = fit_harmonics(t, eta, PERIOD, window=(30.0, 30.0 + 3.7 * PERIOD))
    assert fit.n_periods == 3 and fit.window == pytest.approx((30.0, 30.0 + 3.0 * PERIOD))
    assert fit.n_samples == 600
    np.testing.assert_allclose(fit.amplitudes, amplitudes, rtol=1e-10)
    np.testing.assert_allclose(fit.phases, thetas, atol=1e-10)
    assert fit.trend == pytest.approx(0.002, rel=1e-9)
    assert fit.mean == pytest.approx(0.3 + 0.002 * (30.0 + 1.5 * PERIOD - 100.0), rel=1e-9)
    assert fit.height == pytest.approx(2.4)
    assert fit.residual_rms < 1e-10
    np.testing.assert_allclose(fit.evaluate(t[:50]), eta[:50], atol=1e-9)


def test_harmonic_fit_on_noisy_jittered_record() -> None:
    rng = np.random.default_rng(7)
    t = sample_times(jitter=0.3)
    fit = fit_harmonics(t, gauge(t, AMPLITUDE, 1.1, rng), PERIOD, WINDOW)
    assert fit.n_periods == 40
    assert fit.amplitudes[0] == pytest.approx(AMPLITUDE, rel=2e-3)
    assert fit.phases_deg[0] == pytest.approx(math.degrees(1.1), abs=0.2)
    assert fit.amplitudes[1] == pytest.approx(SECOND_HARMONIC * AMPLITUDE, abs=5e-3)
    assert fit.trend == pytest.approx(DRIFT, rel=0.02)
    assert fit.residual_rms == pytest.approx(0.1 * 2.0 * AMPLITUDE, rel=0.02)  # only the noise is left


def test_wrap_phase_deg_range() -> None:
    wrapped = wrap_phase_deg([180.0, -180.0, 190.0, -190.0, 540.0, 0.0])
    np.testing.assert_allclose(wrapped, [180.0, 180.0, -170.0, 170.0, 180.0, 0.0])


# --- K and φ ----------------------------------------------------------------------------------


@pytest.mark.parametrize(("k_true", "lag_true"), [(1.37, 63.0), (0.42, -151.0), (2.9, 179.8)])
def test_amplification_and_phase_lag_within_issue_tolerance(k_true: float, lag_true: float) -> None:
    rng = np.random.default_rng(2016)
    t = sample_times()
    theta_incident = K_WAVE * 200.0  # the incident wave at the front-wall face, x = 200 m
    incident = gauge(t, AMPLITUDE, theta_incident, rng)
    inside = gauge(t, k_true * AMPLITUDE, theta_incident + math.radians(lag_true), rng)
    k = amplification_factor(inside, incident, t, PERIOD, WINDOW)
    lag = phase_lag_deg(incident, inside, t, PERIOD, WINDOW)
    assert abs(k / k_true - 1.0) < 0.005
    assert abs(wrap_phase_deg(lag - lag_true)) < 0.5
    assert -180.0 < lag <= 180.0


def test_phase_lag_sign_positive_when_b_lags() -> None:
    t = sample_times(per_period=100)
    a = np.cos(OMEGA * t)
    b = np.cos(OMEGA * (t - 0.1 * PERIOD))  # b's crest comes 0.1 T later
    assert phase_lag_deg(a, b, t, PERIOD) == pytest.approx(36.0, abs=1e-9)
    assert phase_lag_deg(b, a, t, PERIOD) == pytest.approx(-36.0, abs=1e-9)


def test_fits_from_different_windows_share_the_clock() -> None:
    t = sample_times(per_period=100)
    a = fit_harmonics(t, np.cos(OMEGA * t), PERIOD, (10.0, 80.0))
    b = fit_harmonics(t, 1.5 * np.cos(OMEGA * t - 0.5), PERIOD, (33.3, 120.0))
    assert phase_lag_from_fits(a, b) == pytest.approx(math.degrees(0.5), abs=1e-9)
    assert amplification_from_fits(b, a) == pytest.approx(1.5, rel=1e-12)


# --- zero crossing ----------------------------------------------------------------------------


def test_zero_crossing_heights_of_noisy_nonlinear_wave() -> None:
    rng = np.random.default_rng(3)
    t = sample_times(jitter=0.2)
    result = zero_crossing_heights(t, gauge(t, AMPLITUDE, 0.0, rng), PERIOD, WINDOW)
    dense = np.linspace(0.0, PERIOD, 20001)
    shape = AMPLITUDE * (np.cos(OMEGA * dense) + SECOND_HARMONIC * np.cos(2.0 * OMEGA * dense - 0.7))
    true_height = np.ptp(shape)
    assert result.heights.size in (39, 40)
    assert result.H_mean == pytest.approx(true_height, rel=0.01)
    assert result.H_significant == pytest.approx(true_height, rel=0.015)
    assert result.H_max < 1.05 * true_height
    assert result.T_mean == pytest.approx(PERIOD, rel=1e-3)
    assert result.cutoff_hz == pytest.approx(4.0 / PERIOD)


def test_lowpass_is_zero_phase() -> None:
    t = sample_times(per_period=50)
    noisy = np.sin(OMEGA * t) + 0.2 * np.random.default_rng(5).normal(size=t.size)
    uniform, filtered = lowpass_zero_phase(t, noisy, cutoff_hz=2.0 / PERIOD)
    fit = fit_harmonics(uniform, filtered, PERIOD, WINDOW)
    assert fit.phases_deg[0] == pytest.approx(90.0, abs=0.5)  # sin(ωt) = cos(ωt − 90°), not shifted
    assert fit.amplitudes[0] == pytest.approx(1.0, rel=0.01)


# --- reflection -------------------------------------------------------------------------------

X_REF = 100.0  # m, first gauge
KR_TRUE, THETA_I, THETA_R = 0.45, 0.3, -1.2


def test_goda_suzuki_within_issue_tolerance() -> None:
    rng = np.random.default_rng(1976)
    t = sample_times(jitter=0.2)
    dx = 0.25 * LENGTH
    eta1 = partial_standing_wave(t, X_REF, KR_TRUE, THETA_I, THETA_R, rng)
    eta2 = partial_standing_wave(t, X_REF + dx, KR_TRUE, THETA_I, THETA_R, rng)
    result = separate_goda_suzuki(t, eta1, eta2, dx, DEPTH, PERIOD, WINDOW, x1=X_REF)
    assert abs(result.Kr - KR_TRUE) < 0.02
    assert result.H_incident == pytest.approx(2.0 * AMPLITUDE, rel=0.01)
    assert result.H_reflected == pytest.approx(2.0 * KR_TRUE * AMPLITUDE, rel=0.03)
    assert result.n_periods == 40 and result.excluded_frequencies.size == 0
    assert abs(wrap_phase_deg(result.phase_incident_deg - math.degrees(THETA_I + K_WAVE * X_REF))) < 0.5
    assert abs(wrap_phase_deg(result.phase_reflected_deg - math.degrees(THETA_R - K_WAVE * X_REF))) < 2.0
    assert abs(wrap_phase_deg(result.incident_phase_deg_at(250.0) - math.degrees(THETA_I + K_WAVE * 250.0))) < 0.5


def test_mansard_funke_within_issue_tolerance() -> None:
    rng = np.random.default_rng(1980)
    t = sample_times(jitter=0.2)
    positions = [X_REF, X_REF + 6.0, X_REF + 16.0]  # ≈ L/10 and 0.27 L, as Mansard & Funke advise
    etas = [partial_standing_wave(t, x, KR_TRUE, THETA_I, THETA_R, rng) for x in positions]
    result = separate_mansard_funke(t, etas, positions, DEPTH, PERIOD, WINDOW)
    assert abs(result.Kr - KR_TRUE) < 0.02
    assert result.H_incident == pytest.approx(2.0 * AMPLITUDE, rel=0.01)
    assert result.x_ref == X_REF
    assert abs(wrap_phase_deg(result.phase_incident_deg - math.degrees(THETA_I + K_WAVE * X_REF))) < 0.5


def test_incident_from_separation_gives_k_within_tolerance() -> None:
    """The chamber workflow: K = H_inside / H_incident with the incident height from three gauges."""
    rng = np.random.default_rng(11)
    t = sample_times()
    positions = [X_REF, X_REF + 6.0, X_REF + 16.0]
    etas = [partial_standing_wave(t, x, KR_TRUE, THETA_I, THETA_R, rng) for x in positions]
    inside = gauge(t, 1.37 * AMPLITUDE, THETA_I + K_WAVE * 150.0 + math.radians(40.0), rng)
    incident = separate_mansard_funke(t, etas, positions, DEPTH, PERIOD, WINDOW)
    fit = fit_harmonics(t, inside, PERIOD, WINDOW)
    assert abs(fit.height / incident.H_incident / 1.37 - 1.0) < 0.005
    assert abs(wrap_phase_deg(fit.phases_deg[0] - incident.incident_phase_deg_at(150.0) - 40.0)) < 0.5


def test_goda_suzuki_warns_and_drops_singular_band_bins() -> None:
    rng = np.random.default_rng(4)
    t = sample_times(per_period=200)
    dx = math.pi / float(wavenumber(1.1 * OMEGA, DEPTH))  # k·Δx = π at the band edge, 0.88 π at 1/T
    eta1 = partial_standing_wave(t, 0.0, KR_TRUE, THETA_I, THETA_R, rng)
    eta2 = partial_standing_wave(t, dx, KR_TRUE, THETA_I, THETA_R, rng)
    with pytest.warns(RuntimeWarning, match="dx"):
        result = separate_goda_suzuki(t, eta1, eta2, dx, DEPTH, PERIOD, WINDOW)
    assert result.excluded_frequencies.min() > 1.0 / PERIOD
    assert abs(result.Kr - KR_TRUE) < 0.02


# --- bad input --------------------------------------------------------------------------------

TS = sample_times(per_period=50)
ETA = np.cos(OMEGA * TS)
BAD_INPUT = [
    (lambda: fit_harmonics(TS, ETA, PERIOD, window=(10.0, 10.0 + 0.5 * PERIOD)), "window.*less than one period"),
    (lambda: fit_harmonics(TS, ETA, PERIOD, window=(50.0, 20.0)), "window"),
    (lambda: fit_harmonics(TS, ETA[:-1], PERIOD), "eta: has shape"),
    (lambda: fit_harmonics(TS, np.where(TS > 30.0, np.nan, ETA), PERIOD), "eta: contains .* non-finite"),
    (lambda: fit_harmonics(np.where(TS > 30.0, np.inf, TS), ETA, PERIOD), "t: contains .* non-finite"),
    (lambda: fit_harmonics(TS[::-1], ETA, PERIOD), "t: sample times must increase"),
    (lambda: fit_harmonics(TS, ETA, -PERIOD), "period"),
    (lambda: fit_harmonics(TS[::10], ETA[::10], PERIOD), "t: sampling too coarse"),
    (lambda: fit_harmonics(TS, ETA, PERIOD, n_harmonics=0), "n_harmonics"),
    (lambda: amplification_factor(ETA, ETA[:-1], TS, PERIOD), "incident: has shape"),
    (lambda: amplification_factor(0.0 * ETA, 0.0 * ETA, TS, PERIOD), "incident: first-harmonic amplitude is zero"),
    (lambda: phase_lag_from_fits(fit_harmonics(TS, ETA, PERIOD), fit_harmonics(TS, ETA, 9.0)), "b: fitted at period"),
    (lambda: zero_crossing_heights(TS, ETA, PERIOD, cutoff_harmonics=40.0), "cutoff_harmonics"),
    (lambda: zero_crossing_heights(TS, ETA, PERIOD, window=(10.0, 13.0)), "window.*zero down-crossing"),
    (lambda: lowpass_zero_phase(TS, ETA, cutoff_hz=0.5, order=0), "order"),
    (lambda: separate_goda_suzuki(TS, ETA, ETA, 0.5 * LENGTH, DEPTH, PERIOD), "dx: singular at the wave frequency"),
    (lambda: separate_goda_suzuki(TS, ETA, ETA, 0.0, DEPTH, PERIOD), "dx"),
    (lambda: separate_goda_suzuki(TS, ETA, ETA[1:], 10.0, DEPTH, PERIOD), "eta2: has shape"),
    (lambda: separate_goda_suzuki(TS, ETA, ETA, 10.0, DEPTH, PERIOD, band_halfwidth=1.5), "band_halfwidth"),
    (lambda: separate_goda_suzuki(TS, 0.0 * ETA, 0.0 * ETA, 10.0, DEPTH, PERIOD), "no incident wave energy"),
    (lambda: separate_mansard_funke(TS, [ETA] * 3, [0, LENGTH / 2, LENGTH], DEPTH, PERIOD), "positions: singular"),
    (lambda: separate_mansard_funke(TS, [ETA] * 2, [0.0, 6.0], DEPTH, PERIOD), "positions: need 3"),
    (lambda: separate_mansard_funke(TS, [ETA] * 2, [0.0, 6.0, 16.0], DEPTH, PERIOD), "etas: 2 signals for 3"),
    (lambda: separate_mansard_funke(TS, [ETA, ETA, ETA[:-3]], [0.0, 6.0, 16.0], DEPTH, PERIOD), r"etas\[2\]"),
]


@pytest.mark.parametrize(("call", "message"), BAD_INPUT, ids=[message for _, message in BAD_INPUT])
def test_bad_input_names_the_argument(call, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        call()
