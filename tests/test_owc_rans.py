"""OWC chamber: one geometry for both models, the RANS case's build, and tiny real interFoam runs."""
from __future__ import annotations

import dataclasses
import json
import math
import subprocess
import tomllib
from types import SimpleNamespace

import numpy as np
import pytest
from PyFoam.RunDictionary.ParsedParameterFile import ParsedParameterFile

from coupling.foam_output import FoamOutputError
from foam_cases.owc_chamber import LEVEL_RATIO, ChamberCaseError, build_case, check_case, read_forces, read_surface_value
from foam_cases.wave_flume import Numerics, wavelength
from workflows.analysis import G, fit_harmonics
from workflows.analysis.stream_function_rienecker_fenton1981 import solve as solve_stream_function
from workflows.chamber import (STANDALONE_SCENE, ChamberGeometry, GeometryError, chamber_geometry, foam_case_config,
                               sph_walls_and_gauges, standalone_scene, write_standalone_scene)
from workflows import owc_rans
from workflows.far_field import refuse_non_finite
from workflows.owc_rans import fit_free_decay, run_owc_rans

RHO, H, T = 1000.0, 2.0, 7.0
# Tiny and fast (about 2,200 cells, Euler at Co 0.5: a few seconds per run on one core); too coarse for
# K or φ, fine for "it runs, the chamber moves, the physics is in the right place".
TINY = dict(cells_per_height=5.0, cells_per_wavelength=30.0, numerics=Numerics("Euler", 0.9, 0.5, "laminar", 1))


def geometry() -> ChamberGeometry:
    return chamber_geometry(T, flume_wavelengths=1.25)


# ---- one geometry, two models -------------------------------------------------------------------

def test_both_models_get_the_same_walls_and_gauges():
    g = geometry()
    case = foam_case_config(g, H, T)
    sph = sph_walls_and_gauges(g, dp=0.2)
    walls = {w["name"]: w for w in sph["wall"]}
    front = walls["front_wall"]
    assert front["min"] == [case.x_front_outer, case.z_lip] and front["max"] == [case.x_front_inner, case.z_wall_top]
    assert walls["back_wall"]["min"][0] == case.x_back
    # canonical chamber of DESIGN.md §6
    assert (case.x_front_inner - case.x_front_outer, case.x_back - case.x_front_inner) == pytest.approx((1.0, 10.0))
    assert (case.depth - case.z_lip, case.z_wall_top - case.depth) == pytest.approx((5.0, 6.0))
    elevation = {s["name"]: s["x"] for s in sph["gauge"] if s["kind"] == "elevation"}
    assert elevation == case.gauges == g.gauges
    assert {s["wall"] for s in sph["gauge"] if s["kind"] == "force"} == {"front_wall", "back_wall"}
    # the RANS mesh's block lines are the same wall faces
    mesh = case.mesh()
    assert [c.origin for c in mesh.columns[1:]] == pytest.approx([case.x_front_outer, case.x_front_inner])
    assert mesh.x.length == pytest.approx(case.x_back)
    assert [r.origin for r in mesh.rows[1:]] == pytest.approx([case.z_lip, case.z_wall_top])


def test_gauge_layout_follows_the_wavelength():
    g, L = geometry(), wavelength(T, 10.0)
    assert g.gauges["eta_in"] == pytest.approx(g.x_back - 5.0)
    assert g.gauges["eta_out"] == pytest.approx(g.x_front_outer - 1.0)
    r = [g.gauges[f"eta_r{i}"] for i in (1, 2, 3)]
    assert np.diff(r) / L == pytest.approx([0.1, 0.15])
    assert (g.x_front_outer - r[2]) / L == pytest.approx(0.5) and r[0] / L >= 0.5


@pytest.mark.parametrize("change, match", [
    (dict(draft=10.0), r"draft = 10\.0 m reaches the bed"),
    (dict(wall_thickness=-1.0), r"wall_thickness = -1\.0 is not valid"),
    (dict(x_back=10.5), r"x_back = 10\.5 m leaves no water in front of the chamber"),
    (dict(gauges_extra={"eta_wall": 75.0}), r"gauges\.eta_wall = 75\.0 m is inside the front wall"),
    (dict(gauges_extra={"eta_in": 70.0}), r"gauges\.eta_in = 70\.0 m is not inside the chamber"),
    (dict(gauges_extra={"eta_r3": 80.0}), r"gauges\.eta_r3 = 80\.0 m is not seaward of the front wall"),
    (dict(gauges_extra={"eta_r3": 90.0}), r"gauges\.eta_r3 = 90\.0 m is outside the water"),
    (dict(gauges_drop="eta_out"), r"gauges: missing eta_out"),
])
def test_invalid_geometry_is_rejected_with_the_field_named(change, match):
    g, change = geometry(), dict(change)  # the parameter's dict is shared between runs: do not pop from it
    gauges = dict(g.gauges)
    gauges.update(change.pop("gauges_extra", {}))
    gauges.pop(change.pop("gauges_drop", None), None)
    with pytest.raises(GeometryError, match=match):
        dataclasses.replace(g, gauges=gauges, **change)


def test_impossible_layouts_are_rejected():
    with pytest.raises(GeometryError, match=r"flume_wavelengths = 1\.0 is too short"):
        chamber_geometry(T, flume_wavelengths=1.0)
    with pytest.raises(GeometryError, match=r"extra_gauges uses reserved names \['eta_in'\]"):
        chamber_geometry(T, extra_gauges={"eta_in": 50.0})
    with pytest.raises(GeometryError, match=r"resolution\.dp = 0\.5 m: the front wall \(1\.0 m thick\) needs at least 3"):
        sph_walls_and_gauges(geometry(), dp=0.5)
    with pytest.raises(GeometryError, match=r"sph_wavelengths = 0\.5: the piston must be at least 1"):
        standalone_scene(geometry(), H, T, sph_wavelengths=0.5)


def test_standalone_scene_is_the_generated_one_and_passes_sph_check(tmp_path, sph_bin):
    scene = standalone_scene(chamber_geometry(T), H, T)
    regenerated = write_standalone_scene(tmp_path / "owc.toml")
    assert regenerated.read_text() == STANDALONE_SCENE.read_text(), "regenerate with `python -m workflows.chamber`"
    paddle = next(w for w in scene["wall"] if w["name"] == "paddle")
    assert chamber_geometry(T).x_front_outer - paddle["max"][0] >= wavelength(T, 10.0) - 1e-9
    check = subprocess.run([str(sph_bin), "check", str(STANDALONE_SCENE)], capture_output=True, text=True)
    assert check.returncode == 0, check.stderr


# ---- the RANS case --------------------------------------------------------------------------------

@pytest.mark.parametrize("change, match", [
    (dict(cells_per_height=2.0), r"cells_per_height = 2\.0 is not valid"),
    (dict(mesh_level=-1), r"mesh_level = -1 is not valid"),
    (dict(inlet_height=-1.0), r"inlet_height = -1\.0 is not valid: expected a finite number > 0"),
    (dict(theory="Airy"), r"theory = 'Airy' is not valid"),
    (dict(theory="streamFunction", inlet_height=7.0), r"theory = 'streamFunction': stream function wave: no solution"),
    (dict(free_decay=3.0), r"free_decay = 3\.0 is not valid"),
    (dict(sample_interval=0.5), r"sample_interval = 0\.5 is not valid: expected <= T/50"),
    (dict(dx_near=2.0, cells_per_wavelength=20.0), r"dx_near = 2 m .* is coarser than wall_thickness"),
    (dict(numerics=Numerics("Euler", 0.9, 0.5, "kEpsilon", 1)), r"numerics\.turbulence = 'kEpsilon' is not valid"),
])
def test_bad_case_values_are_named(change, match):
    with pytest.raises(ChamberCaseError, match=match):
        check_case(foam_case_config(geometry(), H, T, **change))


def test_a_wall_inside_the_free_surface_band_is_named():
    low = dataclasses.replace(foam_case_config(geometry(), H, T, **TINY), wall_top=0.4)
    with pytest.raises(ChamberCaseError, match=r"wall_top = 0\.4 m: the front wall .* must reach past the refined "
                                               r"free-surface band \(z = 7\.6 to 10\.4 m\)"):
        check_case(low)


def test_bad_input_stops_before_any_work(tmp_path, monkeypatch):
    monkeypatch.setenv("OWC_CACHE_DIR", str(tmp_path / "cache"))
    with pytest.raises(ChamberCaseError, match=r"unknown option cells_per_h; valid: "):
        foam_case_config(geometry(), H, T, cells_per_h=5)
    with pytest.raises(ChamberCaseError, match=r"height = 9\.0 m breaks"):
        run_owc_rans(foam_case_config(geometry(), 9.0, T), progress=False)
    assert not (tmp_path / "cache").exists()


def test_mesh_levels_refine_every_cell_and_keep_still_water_on_a_face():
    coarse, fine = (foam_case_config(geometry(), H, T, mesh_level=n).mesh() for n in (0, 1))
    assert fine.cells / coarse.cells == pytest.approx(LEVEL_RATIO ** 2, rel=0.1)
    for mesh in (coarse, fine):
        assert np.min(np.abs(mesh.z.faces() - 10.0)) < 1e-9
    band = lambda m: m.z.sizes()[m.z.cell_containing(10.0)]
    assert band(coarse) / band(fine) == pytest.approx(LEVEL_RATIO)
    # growth between neighbouring cells stays gradual across the block interfaces
    for axis in (coarse.x, coarse.z):
        sizes = axis.sizes()
        assert np.max(np.maximum(sizes[1:] / sizes[:-1], sizes[:-1] / sizes[1:])) < 1.35


def test_the_overtopping_zone_holds_the_faces_over_the_wall_far_from_the_inlet(tmp_path):
    """The zone's box is written with six significant digits: it must keep its thickness at any x. (With the wall
    7.5 wavelengths from the inlet at T = 7 s, 449.66 m, a box 5e-4 m thick came out as (449.659 ...) (449.659 ...),
    held no face, and interFoam stopped at its first step: 'Region has no faces'.)"""
    from workflows.toolchain import find_openfoam
    foam = find_openfoam()
    case = foam_case_config(chamber_geometry(7.0, flume_wavelengths=7.5), H, 7.0, cells_per_height=10.0)
    build_case(case, tmp_path / "case")
    for tool in ("blockMesh", "topoSet"):
        log = tmp_path / "case" / f"log.{tool}"
        assert foam.run([tool], tmp_path / "case", log).returncode == 0, log.read_text()
    assert f"faceZoneSet overtopping now size {case.mesh().rows[2].cells}" in log.read_text()


def test_the_chamber_runs_cache_key_is_its_built_case(monkeypatch):
    """Keyed on the files the builder writes: an edit of it that changes one (as the overtopping zone's mending above
    did) redoes the runs, and one that writes the same files keeps them."""
    foam = SimpleNamespace(version="v1912")
    case = foam_case_config(geometry(), H, T, **TINY)
    key = owc_rans.case_hash(case, foam)
    assert owc_rans.case_hash(dataclasses.replace(case), foam) == key
    assert owc_rans.case_hash(dataclasses.replace(case, draft=case.draft + 0.1), foam) != key
    build = owc_rans.build_case

    def rewritten(cfg, case_dir, note):
        layout = build(cfg, case_dir)
        path = case_dir / "system" / "topoSetDict"
        path.write_text(path.read_text() + note)
        return layout
    monkeypatch.setattr(owc_rans, "build_case", lambda cfg, case_dir: rewritten(cfg, case_dir, ""))
    assert owc_rans.case_hash(case, foam) == key
    monkeypatch.setattr(owc_rans, "build_case", lambda cfg, case_dir: rewritten(cfg, case_dir, "// edited\n"))
    assert owc_rans.case_hash(case, foam) != key


def test_case_dictionaries(tmp_path):
    case = foam_case_config(geometry(), H, T, free_decay=-0.55)
    layout = build_case(case, tmp_path / "case")
    read = lambda rel: ParsedParameterFile(str(tmp_path / "case" / rel))
    assert read("constant/waveProperties")["inlet"]["waveModel"] == "shallowWaterAbsorption"
    assert read("0/alpha.water")["boundaryField"]["inlet"]["type"] == "zeroGradient"
    regions = read("system/setFieldsDict")["regions"]
    assert len(regions) == 4 and regions[3]["fieldValues"][2] == 0  # the chamber's top emptied
    assert layout.initial_displacement == pytest.approx(-0.6)  # to whole 0.2 m band cells
    functions = read("system/controlDict")["functions"]
    assert functions["frontWallForce"]["patches"] == ["frontWall"] and functions["backWallForce"]["patches"] == ["backWall"]
    assert functions["overtopping"]["regionType"] == "faceZone" and functions["overtopping"]["fields"] == ["alphaPhi0.water"]
    crest = read("system/topoSetDict")["actions"][0]["box"]  # thin around the chamber side of the wall, above its top
    wall_cell = case.mesh().columns[1].length / case.mesh().columns[1].cells
    assert crest[0][0] < case.x_front_inner < crest[1][0] and crest[1][0] - crest[0][0] < wall_cell  # the cells beside stay out
    assert crest[0][2] == pytest.approx(case.z_wall_top)
    nz = len(layout.z_faces) - 1
    assert len(functions["gauges"]["probeLocations"]) == nz * len(case.gauges)
    waves = build_case(foam_case_config(geometry(), H, T), tmp_path / "waves")
    inlet = ParsedParameterFile(str(tmp_path / "waves" / "constant" / "waveProperties"))["inlet"]
    assert inlet["waveModel"] == "streamFunction" and inlet["waveHeight"] == H and inlet["activeAbsorption"]
    assert inlet["waveLength"] == pytest.approx(2 * np.pi / solve_stream_function(H, T, 10.0).k)
    assert waves.cells == case.mesh().cells
    # another inlet height changes the wave the inlet makes, not the mesh
    lower = foam_case_config(geometry(), H, T, inlet_height=0.9 * H)
    build_case(lower, tmp_path / "lower")
    inlet = ParsedParameterFile(str(tmp_path / "lower" / "constant" / "waveProperties"))["inlet"]
    assert inlet["waveHeight"] == pytest.approx(0.9 * H) and lower.mesh() == foam_case_config(geometry(), H, T).mesh()


# ---- tiny real runs ------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def waves(cache):
    return run_owc_rans(foam_case_config(geometry(), H, T, end_periods=5, ramp_periods=1, **TINY), progress=False)


@pytest.mark.slow
def test_wave_run_oscillates_the_chamber_at_the_wave_period(waves):
    assert waves.t[-1] == pytest.approx(5 * T) and len(waves.t) == 250
    for series in (waves.eta_in, waves.eta_out, waves.eta_reflection, waves.force_front, waves.force_back):
        assert np.all(np.isfinite(series))
    window = (2 * T, 5 * T)  # after the ramp and the front's travel to the chamber
    inside = fit_harmonics(waves.t, waves.eta_in, T, window)
    assert inside.amplitudes[0] > 0.1 * H / 2
    force = fit_harmonics(waves.t, waves.force_front, T, window)
    # first harmonic dominant and above a tenth of the linear pressure scale ρ g (H/2) d
    assert force.amplitudes[0] > 3 * max(force.amplitudes[1:]) and force.amplitudes[0] > 0.1 * RHO * G * H / 2 * 5.0
    # and the spectrum of the window (whole periods) peaks at 1/T: not only a fit at T finds something there
    samples = waves.force_front[(waves.t >= window[0]) & (waves.t < window[1])]
    spectrum = np.abs(np.fft.rfft(samples - samples.mean()))
    assert np.argmax(spectrum) == round((window[1] - window[0]) / T)
    assert (waves.run_dir / "series.h5").is_file() and waves.cells > 1000


@pytest.mark.slow
def test_overtopping_is_counted_over_a_low_wall_only(waves):
    # The standard wall (6 m above still water) sees none of the 2 m wave.
    assert np.all(np.isfinite(waves.overtopping)) and np.max(np.abs(waves.overtopping)) < 1e-6
    # A wall 1 m above still water: each crest goes over it, into the chamber (+x).
    low = run_owc_rans(foam_case_config(chamber_geometry(T, flume_wavelengths=1.25, wall_top=1.0), H, T, end_periods=5,
                                        ramp_periods=1, **TINY), progress=False)
    assert abs(low.overtopping[0]) < 1e-9
    window = (low.t >= 2 * T) & (low.t <= 5 * T)
    gained = np.diff(low.overtopping[window])
    total = low.overtopping[window][-1] - low.overtopping[window][0]
    assert total > 0.1  # m^3/m over three periods
    assert gained.min() > -0.05 * total  # water back over the wall is the exception
    # ... in one pulse a period: the flux rises and falls once per T
    flux = np.gradient(low.overtopping[window], low.t[window])
    spectrum = np.abs(np.fft.rfft(flux[:-1] - flux[:-1].mean()))
    assert np.argmax(spectrum) == 3


@pytest.mark.slow
def test_repeat_is_served_from_the_cache(waves):
    log = waves.run_dir / "case" / "log.interFoam"
    stamp = log.stat().st_mtime_ns
    again = run_owc_rans(foam_case_config(geometry(), H, T, end_periods=5, ramp_periods=1, **TINY), progress=False)
    assert again.run_dir == waves.run_dir and log.stat().st_mtime_ns == stamp
    assert np.array_equal(again.eta_in, waves.eta_in)


@pytest.mark.slow
def test_still_water_is_hydrostatic(cache):
    still = run_owc_rans(foam_case_config(geometry(), H, T, free_decay=0.0, end_periods=0.3, **TINY), progress=False)
    thrust = RHO * G * 10.0 ** 2 / 2.0  # 490.5 kN/m on the back wall
    assert np.max(np.abs(still.force_back / thrust - 1.0)) < 0.03
    assert np.max(np.abs(still.force_front)) < 0.01 * thrust   # the same water on both faces
    assert max(np.max(np.abs(e)) for e in still.gauges.values()) < 0.003


@pytest.mark.slow
def test_the_chamber_runs_on_two_ranks_as_on_one(cache):
    # decomposePar + mpirun interFoam -parallel (a study's --rans-ranks): the master's probes and forces are
    # read as one rank's are, and the decomposed solve is the same flow (the column released from +0.4 m falls
    # to -0.09 m in 3.5 s; measured: eta_in within 3.8e-5 m, the back wall's 523 kN/m within 44 N/m).
    one = run_owc_rans(foam_case_config(geometry(), H, T, free_decay=0.5, end_periods=0.5, **TINY), progress=False)
    numerics = dataclasses.replace(TINY["numerics"], ranks=2)
    two = run_owc_rans(foam_case_config(geometry(), H, T, free_decay=0.5, end_periods=0.5, **{**TINY, "numerics": numerics}),
                       progress=False)
    assert two.run_dir != one.run_dir and not list((two.run_dir / "case").glob("processor*"))
    assert np.array_equal(two.t, one.t)
    assert np.max(np.abs(two.eta_in - one.eta_in)) < 0.01 * np.max(np.abs(one.eta_in))
    assert np.max(np.abs(two.force_back - one.force_back)) < 1e-3 * np.max(np.abs(one.force_back))


@pytest.mark.slow
def test_a_diverging_chamber_is_reported_with_its_log_and_not_cached(tmp_path, monkeypatch):
    # a fixed deltaT of 0.5 s (Courant numbers in the thousands) blows the tiny chamber up within a second
    monkeypatch.setenv("OWC_CACHE_DIR", str(tmp_path / "cache"))
    real_build = owc_rans.build_case

    def build(case, case_dir):
        layout = real_build(case, case_dir)
        d = ParsedParameterFile(str(case_dir / "system" / "controlDict"))
        d["adjustTimeStep"], d["deltaT"] = "no", 0.5
        d.writeFile()
        return layout
    monkeypatch.setattr(owc_rans, "build_case", build)
    with pytest.raises(owc_rans.OWCRansError, match=r"interFoam diverged at t = [\d.]+ s") as err:
        run_owc_rans(foam_case_config(geometry(), H, T, end_periods=1, **TINY), progress=False)
    [failed] = (tmp_path / "cache").glob("owc_rans-*.failed")
    assert f"last 20 lines of {failed / 'case' / 'log.interFoam'}:" in str(err.value)
    assert not list((tmp_path / "cache").glob("**/series.h5")) and not list((tmp_path / "cache").glob("*.tmp-*"))


def test_a_chamber_series_that_is_not_finite_is_refused(tmp_path):
    log = tmp_path / "log.interFoam"
    log.write_text("Time = 3.5\nCourant Number mean: 0.1 max: 0.4\n")
    t = np.arange(5.0)
    arrays = {"t": t, "eta/eta_in": np.array([0, 0.1, np.nan, 0.2, 0.1]), "force/front_wall": np.zeros(5)}
    with pytest.raises(owc_rans.OWCRansError, match=r"(?s)the chamber's eta/eta_in is not finite from t = 2 s on; .*"
                                                    r"Courant Number mean: 0\.1"):
        refuse_non_finite(t, arrays, "the chamber", log, owc_rans.OWCRansError)
    refuse_non_finite(t, {**arrays, "eta/eta_in": np.zeros(5)}, "the chamber", log, owc_rans.OWCRansError)


def natural_period_estimate(g: ChamberGeometry) -> float:
    """Mass-spring (U-tube) estimate T_n = 2π √(l_eff/g): the inertia of the flow path from the chamber's
    surface down to mid-gap, l = d + (h − d)/2, then through the gap under the wall, b·t/(h − d). It leaves
    out the added mass of the sea outside, so the true period is longer."""
    gap = g.depth - g.draft
    length = g.draft + 0.5 * gap + g.chamber_length * g.wall_thickness / gap
    return 2.0 * math.pi * math.sqrt(length / G)


@pytest.mark.slow
def test_free_decay_gives_the_natural_period(cache):
    g = geometry()
    decay = run_owc_rans(foam_case_config(g, H, T, free_decay=1.0, end_periods=2.5, **TINY), progress=False)
    assert decay.eta_in[0] == pytest.approx(decay.initial_displacement, abs=0.05) and decay.initial_displacement > 0.5
    # until the wave the column radiates has come back from the inlet (long-wave speed)
    returned = 2.0 * g.x_front_outer / math.sqrt(G * g.depth)
    fit = fit_free_decay(decay.t, decay.eta_in, until=returned, period_guess=T)
    assert fit.residual_rms < 0.03 * fit.amplitude
    estimate = natural_period_estimate(g)   # 6.18 s for the canonical chamber
    # longer than the estimate (outer added mass), by less than 40 %; measured 7.8 s at 5 and 10 cells per H
    assert 1.0 < fit.natural_period / estimate < 1.4
    assert 0.05 < fit.damping_ratio < 0.6   # radiation damping into the absorbing sea


def test_function_object_files_drop_a_short_last_row_and_a_restart_keeps_the_later_time(tmp_path):
    # the rows interFoam writes (forces: the pressure vector first; surfaceFieldValue: one value), a run killed
    # mid-row, and a restart at t = 0.2 s repeating that time
    force = tmp_path / "postProcessing" / "frontWallForce"
    flux = tmp_path / "postProcessing" / "overtopping"
    for folder, lines in ((force / "0", ["# Time total pressure viscous", "0.1 ((1 2 3) (1 0 0) (0 0 0))",
                                         "0.2 ((4 5 6) (4 0 0) (0 0 0))", "0.3 ((7 8"]),
                          (force / "0.2", ["0.2 ((9 9 9) (9 0 0) (0 0 0))", "0.3 ((1 1 1) (1 0 0) (0 0 0))"]),
                          (flux / "0", ["# Time sum(alphaPhi0.water)", "0.1 0.5", "0.2 0.25", "0.3"])):
        folder.mkdir(parents=True)
        name = "surfaceFieldValue.dat" if "overtopping" in str(folder) else "force.dat"
        (folder / name).write_text("\n".join(lines) + "\n")
    t, f = read_forces(tmp_path, "frontWallForce")
    assert t.tolist() == [0.1, 0.2, 0.3] and f[:, 0].tolist() == [1.0, 9.0, 1.0]
    t, q = read_surface_value(tmp_path, "overtopping")
    assert t.tolist() == [0.1, 0.2] and q.tolist() == [0.5, 0.25]
    (flux / "0" / "surfaceFieldValue.dat").write_text("# Time sum(alphaPhi0.water)\n")
    with pytest.raises(FoamOutputError, match="no surfaceFieldValue samples"):
        read_surface_value(tmp_path, "overtopping")


@pytest.mark.slow
@pytest.mark.parametrize("ranks", [1, 2])
def test_a_stopped_chamber_continues_from_its_restart_point(waves, tmp_path, monkeypatch, stop_interfoam, ranks):
    """A chamber run killed part way (a killed job, the end of a session) continues from its last restart point,
    on one rank or decomposed; the series is the unbroken run's."""
    monkeypatch.setenv("OWC_CACHE_DIR", str(tmp_path / "cache"))
    tiny = {**TINY, "numerics": dataclasses.replace(TINY["numerics"], ranks=ranks)}
    case = foam_case_config(geometry(), H, T, end_periods=5, ramp_periods=1, **tiny)
    stopped_at = stop_interfoam(after_restart_point=True)
    with pytest.raises(owc_rans.OWCRansError, match=r"(?s)interFoam.* was stopped (by SIGTERM )?at t = .* last 20 lines"
                                                    r".* continues from t = [\d.]+ s when the same run is asked for again"):
        run_owc_rans(case, progress=False)
    [left] = (tmp_path / "cache").glob("owc_rans-*.tmp-*")
    assert not list((tmp_path / "cache").glob("*.failed")) and not list((tmp_path / "cache").glob("**/series.h5"))
    resumed = run_owc_rans(case, progress=False)
    run = json.loads((resumed.run_dir / "run.json").read_text())
    assert resumed.run_dir.name == left.name.split(".tmp-", 1)[0] and run["restarts"] == 1 and stopped_at
    assert np.allclose(resumed.t, waves.t, rtol=0, atol=1e-9)
    # the unbroken one-rank run's, to the decomposition's and the time steps' roundings (see test_far_field);
    # measured: 0.8 / 0.9 / 0.8 / 0.15 % of eta_in / eta_out / front and back wall forces, on one rank or two
    for series in ("eta_in", "eta_out", "force_front", "force_back"):
        a, b = getattr(resumed, series), getattr(waves, series)
        assert np.max(np.abs(a - b)) < 0.02 * np.max(np.abs(b)), series
