"""coupling/: bound-harmonic separation, checks, probe parsing and the coupling.h5 round trip."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from coupling.checks import (CheckLimits, Window, analysis_window, fit_window, incident_height,
                             run_checks, separate_bound_harmonics)
from coupling.coupling_file import SCHEMA, CouplingData, read_coupling, volume_flux, write_coupling
from coupling.foam_output import FoamOutputError, elevation, read_column, read_gauges, read_probe_file
from foam_cases.wave_flume import wavenumber

RECORDED = Path(__file__).parent / "data" / "far_field" / "case"
T, H, DEPTH = 7.0, 2.0, 10.0
OMEGA = 2 * np.pi / T
K = wavenumber(T, DEPTH)


def wave_field(t: np.ndarray, x: float, a_i: float, a_r: float, phase_r: float = 0.7) -> np.ndarray:
    return a_i * np.cos(K * x - OMEGA * t) + a_r * np.cos(-K * x - OMEGA * t + phase_r)


def test_fit_window_uses_whole_periods_once():
    t = np.arange(0, 10 * T + 1e-9, T / 50)
    y = 0.1 + 0.01 * (t - 8 * T) + 0.8 * np.cos(OMEGA * t - 0.3)
    fit = fit_window(t, y, T, Window(start=6 * T, end=10 * T, periods=4))
    assert fit.n_periods == 4 and fit.n_samples == 4 * 50  # the end sample repeats the start's phase
    assert fit.mean == pytest.approx(0.1, abs=1e-9) and fit.trend == pytest.approx(0.01, abs=1e-9)
    assert fit.amplitudes[0] == pytest.approx(0.8, rel=1e-9) and fit.phases[0] == pytest.approx(0.3, abs=1e-9)


@pytest.mark.parametrize("gauges", [(0.0, 0.1), (0.0, 0.1, 0.25)], ids=["two_gauges", "mansard_funke"])
def test_separation_recovers_incident_and_reflected(gauges):
    L = 2 * np.pi / K
    x = 40.0 + L * np.array(gauges)
    t = np.arange(0, 8 * T, T / 50)
    window = Window(start=0.0, end=8 * T, periods=8)
    sep = separate_bound_harmonics([fit_window(t, wave_field(t, xi, 1.0, 0.12), T, window) for xi in x], x - x[0], K)
    assert abs(sep.incident[0]) == pytest.approx(1.0, rel=1e-8)
    assert sep.reflection == pytest.approx(0.12, rel=1e-7)


def test_incident_height_of_bound_second_harmonic_is_crest_to_trough():
    L = 2 * np.pi / K
    x = 30.0 + L * np.array([0.0, 0.1, 0.25])
    t = np.arange(0, 8 * T, T / 50)
    window = Window(start=0.0, end=8 * T, periods=8)
    a1, a2 = 1.0, 0.15
    eta = [a1 * np.cos(K * xi - OMEGA * t) + a2 * np.cos(2 * (K * xi - OMEGA * t)) for xi in x]
    sep = separate_bound_harmonics([fit_window(t, e, T, window) for e in eta], x - x[0], K)
    assert abs(sep.reflected).max() < 1e-9  # bound harmonics separate with wavenumber n·k
    # crest a1 + a2, trough -a1 + a2: height 2 a1
    assert incident_height(sep, K, 0.0) == pytest.approx(2 * a1, rel=1e-4)
    assert incident_height(sep, K, 0.3 * L) == pytest.approx(2 * a1, rel=1e-4)


def synthetic_record(height: float = H, reflection: float = 0.02, interval: float = T / 50, end: float = 20 * T):
    L = 2 * np.pi / K
    xs = {"x_c": L, "refl_1": 1.1 * L, "refl_2": 1.25 * L}
    t = np.arange(1, round(end / interval) + 1) * interval
    eta = {n: wave_field(t, x, height / 2, reflection * height / 2) for n, x in xs.items()}
    q = (OMEGA / K) * eta["x_c"] + 0.01
    return t, eta, xs, q


def checks_for(record, **kw):
    t, eta, xs, q = record
    limits = CheckLimits(height_tolerance=0.03, reflection_max=0.05, flux_tolerance=0.1, min_periods=3,
                         accept=kw.pop("accept", ()))
    args = dict(t=t, eta=eta, x=xs, q=q, height=H, period=T, k=K, theory="StokesII", sample_interval=T / 50,
                end_time=t[-1], settled_after=5 * T, limits=limits, reflection_gauges=("x_c", "refl_1", "refl_2"))
    args.update(kw)
    checks, numbers = run_checks(**args)
    return {c.name: c for c in checks}, numbers


def test_checks_pass_on_a_clean_record():
    checks, numbers = checks_for(synthetic_record())
    assert all(c.passed for c in checks.values()), [c.detail for c in checks.values() if not c.passed]
    assert numbers["reflection"] == pytest.approx(0.02, rel=1e-6)
    assert numbers["incident_height_first_harmonic"] == pytest.approx(H, rel=1e-9)
    assert numbers["window_periods"] == 15


def test_checks_fail_with_the_numbers():
    checks, _ = checks_for(synthetic_record(height=1.8, reflection=0.08))
    assert not checks["incident_height"].passed and "-10.00 %" in checks["incident_height"].detail
    assert not checks["reflection"].passed and "0.0800" in checks["reflection"].detail


def test_a_failed_check_can_be_accepted():
    checks, _ = checks_for(synthetic_record(reflection=0.08), accept=("reflection",))
    assert not checks["reflection"].passed and checks["reflection"].ok


def test_sampling_coarser_than_T_over_50_fails():
    record = synthetic_record(interval=T / 40)
    checks, _ = checks_for(record, sample_interval=T / 40)
    assert not checks["sampling_interval"].passed


def test_short_record_fails_time_coverage():
    checks, numbers = checks_for(synthetic_record(end=7 * T))
    assert not checks["time_coverage"].passed and numbers["window_periods"] == 2


def test_analysis_window_is_whole_periods_ending_at_the_last_sample():
    t = np.arange(1, 1001) * 0.1
    w = analysis_window(t, 7.0, 30.0)
    assert w.end == pytest.approx(100.0) and w.periods == 10 and w.start == pytest.approx(30.0)


# --- recorded real output (tests/data/far_field, regenerate with its regenerate.py) ---

def recorded_layout() -> dict:
    return json.loads((RECORDED / "sampling.json").read_text())


def test_recorded_probe_files_parse():
    t, U = read_probe_file(RECORDED / "postProcessing" / "coupling" / "0" / "U")
    nz = len(recorded_layout()["z_faces"]) - 1
    assert U.shape == (len(t), nz, 3)
    assert np.allclose(np.diff(t), recorded_layout()["sample_interval"], atol=1e-9)
    assert np.all(U[:, :, 1] == 0)  # 2D: no y velocity


def test_recorded_column_and_gauges():
    lay = recorded_layout()
    z_faces = np.asarray(lay["z_faces"])
    col = read_column(RECORDED, z_faces)
    t, etas = read_gauges(RECORDED, list(lay["gauges"]), z_faces, lay["depth"])
    assert np.array_equal(t, col.t)
    eta_c = elevation(col.alpha, col.dz, lay["depth"])
    # the coupling column and the gauge column at x_c are the same cells
    assert np.allclose(eta_c, etas["x_c"], atol=1e-9)
    assert 1.0 < eta_c.max() - eta_c.min() < 3.0   # a wave of the order of H = 2 m
    assert abs(eta_c.mean()) < 0.2
    assert np.all((col.alpha > -1e-6) & (col.alpha < 1 + 1e-3))
    q = volume_flux(col.u, col.alpha, col.dz)
    wet = col.alpha > 0.5
    assert np.all(np.abs(q) <= (np.abs(col.u) * wet).sum(axis=1).max() * col.dz.max() * 1.01 + 1e-12)


def test_truncated_last_row_is_dropped(tmp_path):
    src = (RECORDED / "postProcessing" / "coupling" / "0" / "alpha.water").read_text()
    path = tmp_path / "alpha.water"
    path.write_text(src[: src.rstrip().rfind(" ")])  # cut the last row mid-way
    t_full, _ = read_probe_file(RECORDED / "postProcessing" / "coupling" / "0" / "alpha.water")
    t, _ = read_probe_file(path)
    assert len(t) == len(t_full) - 1


def test_probe_count_mismatch_is_an_error():
    z_faces = np.asarray(recorded_layout()["z_faces"])[:-2]
    with pytest.raises(FoamOutputError, match="probes in the coupling column"):
        read_column(RECORDED, z_faces)


def test_missing_output_is_an_error(tmp_path):
    with pytest.raises(FoamOutputError, match="no probe output"):
        read_column(tmp_path, np.linspace(0, 1, 5))


def test_coupling_file_round_trip(tmp_path):
    nt, nz = 5, 4
    rng = np.random.default_rng(1)
    data = CouplingData(t=np.arange(1, nt + 1) * 0.1, z=np.arange(nz) + 0.5, dz=np.ones(nz),
                        u=rng.normal(size=(nt, nz)), w=rng.normal(size=(nt, nz)), alpha=rng.uniform(size=(nt, nz)),
                        eta=rng.normal(size=nt), Q=rng.normal(size=nt), gauges={"g1": (3.5, rng.normal(size=nt))},
                        metadata={"depth": 10.0, "theory": "StokesII"},
                        checks=[{"name": "reflection", "value": 0.01, "limit": 0.05, "passed": True,
                                 "accepted": False, "detail": "d", "ok": True}],
                        numbers={"reflection": 0.01})
    write_coupling(tmp_path / "c.h5", data)
    back = read_coupling(tmp_path / "c.h5")
    assert back.metadata["schema"] == SCHEMA and back.metadata["theory"] == "StokesII"
    assert np.array_equal(back.u, data.u) and back.gauges["g1"][0] == 3.5
    assert back.checks[0]["ok"] and back.numbers == {"reflection": 0.01}
