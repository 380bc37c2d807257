"""The chamber study end to end on a tiny case: far field -> coupled SPH near field, the RANS chamber, both
analysed against the same incident wave, results.json and the report.

Tiny on purpose (T = 7 s, SPH dp = 0.33 m: three particles across the front wall, H/dp = 6; RANS and far
field 5 cells per H; two analysis periods; at T = 5 s this RANS mesh diverged, which the far-field runner
now detects from interFoam's collapsing time step): it asserts the pipeline and physical sanity bounds, not the
study's accuracy (`make validate` / `make study-*` at the study resolution do that). Bounds: 0.3 < K < 3
(the RANS chamber on its default mesh measured K = 0.95 at T = 7 s); a model's harmonic and zero-crossing
K agree within 25 %; the window's K within 10 % of the range of its per-period K; every figure finite;
the far field's incident height at the wall within 15 % of H; no SPH overtopping (crest 6 m above still water).
"""
from __future__ import annotations

import json
import math

import h5py
import numpy as np
import pytest

from workflows.analysis import group_velocity, wavelength
from workflows.analysis.stream_function_rienecker_fenton1981 import solve as solve_stream_function
from workflows import owc_study
from workflows.chamber import chamber_geometry
from workflows.far_field_scene import plan
from workflows.owc_study import (ChamberSpec, REFLECTION_LEAD_PERIODS, coupled_chamber_scene, rans_case,
                                 rans_far_field_scene, run_case, spec_with)
from workflows.studies import FULL, QUICK, Study, _convergence_line, convergence, report, study_cases

TINY = ChamberSpec(period=7.0, dp=0.33, rans_cells_per_height=5.0, far_field_dp=0.2, analysis_periods=2.0,
                   rans_flume_wavelengths=2.0)


@pytest.fixture(scope="module")
def tiny_case(cache, tmp_path_factory):
    out = tmp_path_factory.mktemp("owc")
    return out, run_case(TINY, out / "case", progress=False)


def test_coupled_scene_puts_the_paddle_at_the_coupling_section():
    s = coupled_chamber_scene(QUICK)
    paddle = next(w for w in s["wall"] if w["name"] == "paddle")
    assert paddle["motion"]["theory"] == "coupled"
    assert s["far_field"]["flume"]["x_c"] == paddle["max"][0]
    assert "incident_front" in s["far_field"]["flume"]["gauges"]
    assert s["time"]["end"] > QUICK.window()[1]


def _reflection_back_at_inlet(x_front: float, period: float, depth: float) -> float:
    return 2 * x_front / float(group_velocity(period, depth)) - REFLECTION_LEAD_PERIODS * period


@pytest.mark.parametrize("base", [FULL, QUICK, TINY], ids=["full", "quick", "tiny"])
def test_the_rans_flume_is_the_shortest_whose_inlet_the_reflection_misses(base):
    """At every study period the chamber's reflection is back at the RANS inlet only after the run's end, and a
    wavelength less would not do; the SPH frame keeps its 2 L."""
    for T in range(4, 13):
        spec = spec_with(base, period=float(T), rans_flume_wavelengths=None)
        n, g = spec.rans_flume(), spec.rans_chamber()
        L = float(wavelength(T, g.depth))
        assert n == int(n) >= 2 and g.x_front_outer == pytest.approx(n * L)
        assert _reflection_back_at_inlet(g.x_front_outer, T, g.depth) >= spec.rans_end_time
        shorter = chamber_geometry(T, flume_wavelengths=n - 1)
        assert n == 2 or _reflection_back_at_inlet(shorter.x_front_outer, T, g.depth) < spec.window(shorter)[1] + 0.5
        assert spec.chamber().x_front_outer == pytest.approx(2 * L)
        # the RANS case runs to its own window's end, with its gauges where the long flume puts them
        case = rans_case(spec)
        assert case.end_time >= spec.rans_window()[1] and case.x_back == pytest.approx(g.x_back)
        # along the flume at least as fine as its incident-only far field, so that both carry the wave alike
        assert case.cells_per_wavelength >= plan(rans_far_field_scene(spec)).cells_per_wavelength
        assert spec.rans_window()[0] > spec.window()[0]


def test_the_rans_incident_wave_is_the_sph_far_field_moved_to_the_long_flume_wall():
    spec = spec_with(FULL, period=7.0)
    sph_ff = plan(dict(coupled_chamber_scene(spec)["far_field"], scene={"type": "far_field"},
                       time={"end": spec.end_time}))
    rans_ff = plan(rans_far_field_scene(spec))
    assert rans_ff.flume.gauges["incident_front"] == pytest.approx(spec.rans_chamber().x_front_outer)
    assert rans_ff.flume.end_time >= spec.rans_window()[1]
    assert rans_ff.flume.wave == sph_ff.flume.wave and rans_ff.flume.mesh_spec.dx == sph_ff.flume.mesh_spec.dx
    assert rans_ff.flume.mesh_spec.dz == sph_ff.flume.mesh_spec.dz


def test_the_rans_inlet_is_calibrated_to_the_height_its_far_field_had_at_the_wall(monkeypatch, tmp_path):
    """In the long flume the far field runs at H, then at H a1(H) / a1(at the wall in the RANS window), a1(H) the first
    harmonic of the stream-function wave of H (1.963 of 2 m at T = 7 s), with the same cell sizes and wave theory; the
    chamber's inlet makes that wave on the mesh of H. At 2 L (the SPH's frame) or with the calibration off, the inlet
    makes H."""
    spec = spec_with(FULL, period=7.0)
    window = spec.rans_window()
    runs: list[dict] = []

    def far_field(scene: dict, out, progress):
        runs.append(scene)
        t = np.arange(0.0, spec.rans_end_time, spec.period / 50)
        height = 2.2 if len(runs) == 1 else 2.0  # the first at H grows to 2.2 m at the wall
        path = tmp_path / f"coupling{len(runs)}.h5"
        with h5py.File(path, "w") as f:
            f["t"] = t
            f.create_group("gauges/incident_front")["eta"] = 0.5 * height * np.cos(2 * np.pi * t / spec.period)
        return path

    monkeypatch.setattr(owc_study, "run_far_field", far_field)
    path, inlet = owc_study._rans_incident(spec, tmp_path, progress=False)
    first_harmonic = 2 * solve_stream_function(2.0, 7.0, 10.0).first_harmonic_amplitude
    assert first_harmonic == pytest.approx(1.963, abs=1e-3)
    assert inlet == pytest.approx(2.0 * first_harmonic / 2.2) and path.name == "coupling2.h5" and window[1] < spec.rans_end_time
    nominal, calibrated = plan(runs[0]), plan(runs[1])
    assert nominal.flume.wave.height == 2.0 and calibrated.flume.wave.height == pytest.approx(inlet)
    assert calibrated.flume.wave.theory == nominal.flume.wave.theory
    assert calibrated.flume.mesh_spec.dx == pytest.approx(nominal.flume.mesh_spec.dx)
    assert calibrated.flume.mesh_spec.dz == pytest.approx(nominal.flume.mesh_spec.dz)
    assert calibrated.flume.gauges == nominal.flume.gauges and calibrated.name != nominal.name
    case, plain = rans_case(spec, inlet_height=inlet), rans_case(spec)
    assert case.inlet_height == pytest.approx(inlet) and plain.inlet_height is None
    assert case.mesh() == plain.mesh() and case.theory == plain.theory
    runs.clear()
    assert owc_study._rans_incident(spec_with(spec, rans_calibrate_inlet=False), tmp_path, False)[1] == 2.0
    assert len(runs) == 1


@pytest.mark.slow
def test_tiny_chamber_runs_both_models_and_reports(tiny_case, tmp_path):
    out, rows = tiny_case
    assert [r["model"] for r in rows] == ["sph", "rans"]
    for r in rows:
        assert r["status"] == "ok"
        for key in ("K", "K_zero_crossing", "phi_deg", "phi_deg_separated", "phi_out_in_deg", "reflection",
                    "force_front_max_N_per_m"):
            assert math.isfinite(r[key]), (r["model"], key, r[key])
        assert 0.3 < r["K"] < 3.0, r
        assert abs(r["K_zero_crossing"] / r["K"] - 1) < 0.25, r
        # one K per whole period of the window; the whole window's fit lies among them (10 % for phase drift)
        kp = r["K_per_period"]
        assert len(kp) == round(TINY.analysis_periods) and all(math.isfinite(k) for k in kp), r
        assert 0.9 * min(kp) <= r["K"] <= 1.1 * max(kp), r
        assert len(r["phi_deg_per_period"]) == len(kp) and all(map(math.isfinite, r["phi_deg_per_period"])), r
        # the force peaks' distribution: one low-passed peak per wave of the window, the largest the window's
        for wall in ("front", "back"):
            per_wave = r[f"force_{wall}_per_wave_max_N_per_m"]
            assert len(per_wave) == round(TINY.analysis_periods), r
            assert max(per_wave) == pytest.approx(r[f"force_{wall}_max_N_per_m"], rel=1e-12), r
        assert r["window"][0] <= r["force_front_max_time_s"] <= r["window"][1], r
        # the incident wave the far field delivers at the wall is the one asked for (coarse mesh: 15 %)
        assert abs(r["H_incident_far_field"] / TINY.height - 1) < 0.15, r
    # both models count the water over the front wall: none at H = 2 m under a crest 6 m above still water
    sph_row, rans_row = rows
    assert rans_row["cell_size_m"] == pytest.approx(TINY.height / TINY.rans_cells_per_height)  # mesh level 0
    assert rans_row["flume_wavelengths"] == TINY.rans_flume() and rans_row["window"] == list(TINY.rans_window())
    assert sph_row["overtopping_total_m3_per_m"] == 0.0 and sph_row["overtopping_m3_per_m"] == 0.0, sph_row
    assert abs(rans_row["overtopping_total_m3_per_m"]) < 1e-6 and abs(rans_row["overtopping_m3_per_m"]) < 1e-6, rans_row
    study = Study("resonance", "tiny", (TINY,), (("sph", "rans"),))
    page = report(study, tmp_path, rows)
    assert page.is_file() and (tmp_path / "report.md").is_file()
    text = (tmp_path / "report.md").read_text()
    assert "| sph |" in text and "| rans |" in text
    assert "Linear, inviscid theory" in text and (tmp_path / "sweep.png").is_file()
    rough = report(Study("rough", "tiny", (TINY,), (("sph", "rans"),)), tmp_path / "rough", rows)
    assert (tmp_path / "rough" / "force_peaks.png").stat().st_size > 10_000 and "force_peaks.png" in rough.read_text()
    assert (tmp_path / "timeseries_T7_H2_dp0.33.png").stat().st_size > 10_000
    assert (tmp_path / "snapshot_T7_H2_dp0.33.png").is_file()


def test_study_definitions_cover_the_paper():
    assert [c.period for c in study_cases("resonance", quick=False).cases] == [float(T) for T in range(4, 13)]
    assert [c.height for c in study_cases("rough", quick=False).cases] == [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]
    res = study_cases("resolution", quick=False)
    assert len({c.dp for c, m in zip(res.cases, res.models) if m == ("sph",)}) >= 3
    assert len({c.rans_mesh_level for c, m in zip(res.cases, res.models) if m == ("rans",)}) >= 2
    with pytest.raises(ValueError, match="study 'tidal' is not valid"):
        study_cases("tidal", quick=True)
    json.dumps([c.__dict__ for c in res.cases])  # specs are plain data (results.json rows carry them)


@pytest.mark.parametrize("quick", [True, False])
def test_every_study_case_passes_its_scene_checks_before_it_runs(quick):
    """Each case's coupled scene, its RANS chamber and the RANS's incident far field, also at the lowest inlet
    height its calibration has asked for (0.72 H: the full rough study at H = 1 m, whose far field then had 3.61
    cells per inlet height, and the quick one's 2.5 cells per H at H = 1 m, were refused hours into a study)."""
    from workflows.coupled import plan_coupled
    from workflows.studies import STUDIES
    for name in STUDIES:
        for c in study_cases(name, quick=quick).cases:
            plan_coupled(coupled_chamber_scene(c))
            rans_case(c)
            if c.rans_flume() != owc_study.FLUME_WAVELENGTHS:
                for inlet in (c.height, 0.72 * c.height):
                    plan(rans_far_field_scene(c, inlet))


def test_the_acceptance_compares_phases_the_short_way_round():
    from workflows.validate import phase_difference_deg
    # the quick resonance study at T = 5 s: SPH 174.6 deg, RANS -176.4 deg, 9 deg apart (not 351)
    assert phase_difference_deg(174.6, -176.4) == pytest.approx(9.0)
    assert phase_difference_deg(10.0, 350.0) == pytest.approx(20.0)
    assert phase_difference_deg(0.0, 180.0) == pytest.approx(180.0)


def test_the_acceptance_reads_each_difference_against_the_scatter_of_the_windows_periods():
    from workflows.studies import phase_standard_error
    from workflows.validate import window_noise
    # periods either side of 180 deg are 10 deg apart, not 350: their phase scatters like 175 / 185
    assert phase_standard_error([175.0, -175.0], 180.0) == pytest.approx(5.0)
    assert phase_standard_error([175.0], 175.0) is None and phase_standard_error(None, 0.0) is None
    sph = {"K": 1.20, "K_per_period": [1.18, 1.22, 1.18, 1.22], "phi_deg": -170.0,
           "phi_deg_per_period": [-150.0, 170.0, -170.0, -170.0]}
    rans = {"K": 1.00, "K_per_period": [1.01, 0.99, 1.01, 0.99], "phi_deg": 178.0,
            "phi_deg_per_period": [178.0, 178.0, 178.0, 178.0]}
    n = window_noise(sph, rans)
    # K: standard errors 0.0115 and 0.0058, the difference 0.20 well outside twice their sum in quadrature
    assert n["dK_noise"] == pytest.approx(2 * math.hypot(0.04 / math.sqrt(12), 0.02 / math.sqrt(12)))
    assert n["dK_resolved"] is True
    # phase: deviations +20 / -20 / 0 / 0 deg about -170 (SE 8.2 deg), the RANS steady: 12 deg apart is noise
    assert n["dphi_deg_noise"] == pytest.approx(2 * math.sqrt(800 / 3) / 2)
    assert n["dphi_deg_resolved"] is False
    # a row recorded without per-period phases has no noise to read against
    del rans["phi_deg_per_period"]
    assert window_noise(sph, rans)["dphi_deg_noise"] is None and window_noise(sph, rans)["dphi_deg_resolved"] is None


def test_convergence_reads_each_model_against_its_own_resolution():
    # K = 1 + 2 h^1.5 at dp 0.2 / 0.15 / 0.125 m (and a coarser point the limit must not use); two RANS meshes
    sph = [{"model": "sph", "dp": h, "K": 1 + 2 * h ** 1.5} for h in (0.33, 0.2, 0.15, 0.125)]
    rans = [{"model": "rans", "cell_size_m": h, "cells": n, "K": k} for h, n, k in ((0.2, 13142, 0.92), (0.1414, 25840, 1.01))]
    # a RANS row from before rows carried their cell size has it from its spec (10 cells per H, level 2: 0.1 m);
    # one with neither is left out
    old = {"model": "rans", "K": 1.05, "spec": {"height": 2.0, "rans_cells_per_height": 10.0, "rans_mesh_level": 2}}
    c = convergence(sph + rans + [old, {"model": "rans", "K": 5.0}])
    assert c["sph"]["h"] == [0.125, 0.15, 0.2, 0.33]
    assert c["sph"]["change_finest_two"] == pytest.approx((1 + 2 * 0.125 ** 1.5) / (1 + 2 * 0.15 ** 1.5) - 1)
    assert c["sph"]["richardson"]["method"] == "richardson"
    assert c["sph"]["richardson"]["value"] == pytest.approx(1.0, abs=1e-9)
    assert c["sph"]["richardson"]["order"] == pytest.approx(1.5, abs=1e-6)
    assert c["rans"]["h"] == pytest.approx([0.1, 0.1414, 0.2]) and c["rans"]["K"] == [1.05, 1.01, 0.92]
    assert c["rans"]["change_finest_two"] == pytest.approx(1.05 / 1.01 - 1)
    assert "Richardson's limit K(0) = 1.000 (order 1.50)" in _convergence_line("sph", c["sph"])
    assert c["sph"]["K_standard_error"] == [None] * 4 and "scatter" not in _convergence_line("sph", c["sph"])
    # the measured dp = 0.2 / 0.15 m rows' periods (README, chamber section): -9.4 % against +- 4.2 %
    measured = [{"model": "sph", "dp": 0.2, "K": 1.3195, "K_per_period": [1.391, 1.281, 1.331, 1.379]},
                {"model": "sph", "dp": 0.15, "K": 1.1949, "K_per_period": [1.227, 1.184, 1.097, 1.339]}]
    m = convergence(measured)["sph"]
    assert m["K_standard_error"] == pytest.approx([0.0503, 0.0251], abs=2e-4)
    assert "differ by -9.4 % (± 4.2 % from the scatter of their periods' K)" in _convergence_line("sph", m)
    two = convergence(rans)["rans"]
    assert two["richardson"]["method"] == "finest"  # two meshes: nothing to extrapolate
    line = _convergence_line("rans", two)
    assert line.startswith("RANS free-surface cell = 0.141 / 0.2 m: K = 1.010 / 0.920") and "+9.8 %" in line
    assert "Richardson" not in line and "extrapolation" not in line


def _acceptance(monkeypatch, tmp_path, skip_period: float | None = None, k_finest: float = 1.10,
                skip_dp: float | None = None, stale_period: float | None = None):
    """validate_owc on stand-in studies (each is hours for real): the resonance rows agree at every period
    (SPH K 0.05 above the RANS, 5 deg apart), the resolution rows' two finest SPH K are 1.15 and `k_finest`."""
    from workflows import free_decay, studies, validate

    def run_study(name, out, **kwargs):
        spec = study_cases(name, quick=False)
        rows = []
        for c, models in zip(spec.cases, spec.models):
            for m in models:
                if m == "sph" and (c.period == skip_period or (name == "resolution" and c.dp == skip_dp)):
                    continue
                k = 1.0 + (0.05 if m == "sph" else 0.0)
                if name == "resolution" and m == "sph":
                    k = {0.15: 1.15, 0.125: k_finest}.get(c.dp, 1.3)
                rows.append({"model": m, "T": c.period, "H": c.height, "dp": c.dp, "status": "ok", "K": k,
                             "phi_deg": 120.0 + (5.0 if m == "sph" else 0.0), "phi_out_in_deg": 140.0,
                             "phi_out_in_well_conditioned": True, "spec": {"height": c.height,
                             "rans_cells_per_height": c.rans_cells_per_height, "rans_mesh_level": c.rans_mesh_level}})
                if c.period == stale_period and name == "resonance" and m == "rans":
                    rows[-1]["stale"] = True  # a record's row of other code (run_study, record_only)
        out.mkdir(parents=True, exist_ok=True)
        (out / "results.json").write_text(json.dumps({"study": name, "cases": rows}))

    monkeypatch.setattr(validate, "REPO_ROOT", tmp_path)
    monkeypatch.setattr(studies, "run_study", run_study)
    monkeypatch.setattr(free_decay, "run_and_report", lambda out, quick: {
        "comparison": {"passed": True, "natural_period_ratio": 1.01}, "cases": []})
    passed = validate.validate_owc(tmp_path)
    return passed, json.loads((tmp_path / "owc.json").read_text())


def test_the_owc_acceptance_from_the_record_runs_no_free_decay(monkeypatch, tmp_path):
    """FROM_RECORD=1 reads the free decay's record (validation/free_decay.json); a run without it writes it."""
    from workflows import free_decay
    _acceptance(monkeypatch, tmp_path)
    assert json.loads((tmp_path / "free_decay.json").read_text())["comparison"]["natural_period_ratio"] == 1.01

    def no_run(out, quick):
        raise AssertionError("the free decay ran")
    monkeypatch.setattr(free_decay, "run_and_report", no_run)
    from workflows import validate
    recorded = json.loads((tmp_path / "free_decay.json").read_text())
    recorded["comparison"]["natural_period_ratio"] = 1.02
    (tmp_path / "free_decay.json").write_text(json.dumps(recorded))
    assert validate.validate_owc(tmp_path, from_record=True)
    assert json.loads((tmp_path / "owc.json").read_text())["free_decay"]["natural_period_ratio"] == 1.02


def test_the_owc_acceptance_needs_every_period_and_the_finest_sizes_within_5_percent(monkeypatch, tmp_path):
    passed, result = _acceptance(monkeypatch, tmp_path)
    assert passed and result["passed"] and len(result["per_period"]) == 9
    assert result["K_change_finest_two_sph"] == pytest.approx(1 - 1.10 / 1.15)  # 0.125 against 0.15 m
    assert result["resolution"]["sph"]["h"][:2] == [0.125, 0.15]
    assert result["resolution"]["rans"]["h"] == pytest.approx([2.0 / 10 / 2 ** 0.5, 0.2])
    assert result["stale_rows"] == {"resonance": 0, "resolution": 0}
    # a stale row counts as measured, and is named so
    passed, result = _acceptance(monkeypatch, tmp_path, stale_period=7.0)
    assert passed and result["stale_rows"] == {"resonance": 1, "resolution": 0}
    assert [c["stale"] for c in result["per_period"] if c["stale"]] == [["rans"]]
    # a period whose SPH did not finish fails the acceptance, it is not skipped
    passed, result = _acceptance(monkeypatch, tmp_path, skip_period=9.0)
    assert not passed and next(c for c in result["per_period"] if c["T"] == 9.0)["reason"] == "a model has no finished row"
    # the two finest 8 % apart
    passed, result = _acceptance(monkeypatch, tmp_path, k_finest=1.058)
    assert not passed and result["K_change_finest_two_sph"] == pytest.approx(0.08)
    # the finest size not finished: the next two do not stand in for the study's two finest
    passed, result = _acceptance(monkeypatch, tmp_path, skip_dp=0.125)
    assert not passed and result["K_change_finest_two_sph"] is None


def test_both_phase_lags_read_a_linear_chamber_against_its_incident_wave_at_the_wall():
    """A partial standing wave in front of a chamber that lags the incident wave at its wall by 40 degrees: the
    lag against the far field's incident series and against the wave separated from the three gauges agree."""
    from workflows.analysis import wavenumber
    from workflows.owc_study import ModelSeries, chamber_metrics
    T, a, K, lag, R = 7.0, 1.0, 1.3, 40.0, 0.6
    g = chamber_geometry(T, flume_wavelengths=2.0)
    omega = 2 * math.pi / T
    k = float(wavenumber(omega, g.depth))
    t = np.arange(0.0, 30 * T, T / 50)

    def sea(x: float) -> np.ndarray:
        return (a * np.cos(omega * t - k * (x - g.x_front_outer))
                + R * a * np.cos(omega * t + k * (x - g.x_front_outer) + 0.7))
    xs = [g.gauges[f"eta_r{i}"] for i in (1, 2, 3)]
    s = ModelSeries(t=t, eta_in=K * a * np.cos(omega * t - math.radians(lag)), eta_out=sea(g.gauges["eta_out"]),
                    eta_reflection=[sea(x) for x in xs], x_reflection=xs, force_front=np.zeros_like(t),
                    force_back=np.zeros_like(t))
    m = chamber_metrics(s, t, a * np.cos(omega * t), T, g, (20 * T, 24 * T))
    assert m["phi_deg"] == pytest.approx(lag, abs=1e-6)
    assert m["phi_deg_separated"] == pytest.approx(lag, abs=0.5)
    assert m["K"] == pytest.approx(K, rel=1e-9) and m["K_separated"] == pytest.approx(K, rel=0.01)
    assert m["reflection"] == pytest.approx(R, rel=0.01)
