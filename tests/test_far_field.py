"""Far field: scene validation, theory choice, mesh and case building, and one tiny real interFoam run."""
from __future__ import annotations

import copy
import json
import os
import re
from pathlib import Path
from types import SimpleNamespace

import h5py
import numpy as np
import pytest
from PyFoam.RunDictionary.ParsedParameterFile import ParsedParameterFile

from coupling.coupling_file import SCHEMA, read_coupling
from foam_cases.wave_flume import build_case, choose_theory, stokes_wavenumber, wavelength, wavenumber
from workflows import far_field
from workflows.far_field import (DEFAULT_SCENE, FarFieldError, SceneError, SolverStopped, case_hash, load_scene,
                                 run_far_field, validate_scene)
from workflows.analysis.stream_function_rienecker_fenton1981 import solve as solve_stream_function
from workflows.far_field_scene import plan
from workflows.toolchain import ToolchainError

TINY = Path(__file__).parent / "data" / "far_field" / "tiny.toml"


def scene(**overrides) -> dict:
    """The default scene with dotted-key overrides, as the CLI's --set applies them."""
    s = copy.deepcopy(load_scene(DEFAULT_SCENE))
    for dotted, value in overrides.items():
        section, key = dotted.split("__")
        s.setdefault(section, {})[key] = value
    return s


def test_default_scene_is_valid():
    validate_scene(scene())


@pytest.mark.parametrize("overrides, match", [
    ({"wave__depth": -1.0}, r"wave\.depth = -1\.0 is not valid: expected a depth in m > 0"),
    ({"wave__theory": "Airy"}, r"wave\.theory = 'Airy' is not valid"),
    ({"wave__colour": 1}, r"unknown key wave\.colour; valid keys in \[wave\]"),
    ({"resolution__dp": 0.5}, r"mesh\.cells_per_height = 2\.00 \(from resolution\.dp\) does not resolve the wave"),
    ({"mesh__cells_per_wavelength": 12}, r"mesh\.cells_per_wavelength = 12\.00 does not resolve the wave"),
    ({"flume__x_c": 10.0}, r"flume\.x_c = 10\.00 m is inside the generation region"),
    ({"flume__working_length": 65.0}, r"flume\.x_c = 59\.82 m is inside the absorption region"),
    ({"flume__working_length": 120.0, "flume__gauges": {"far": 130.0}},
     r"flume\.gauges\.far = 130\.0 m lies in the absorbing beach"),
    ({"time__sample_interval": 0.2}, r"time\.sample_interval = 0\.2 s is coarser than T/50"),
    ({"wave__height": 9.0}, r"wave\.height = 9\.0 m breaks"),
    ({"wave__theory": "irregular"}, r"wave\.theory = \"irregular\" needs wave\.spectrum"),
    ({"checks__accept": ["everything"]}, r"checks\.accept = \['everything'\] is not valid"),
])
def test_bad_scene_values_are_named(overrides, match):
    with pytest.raises(SceneError, match=match):
        validate_scene(scene(**overrides))


def test_missing_required_key_is_named():
    s = scene()
    del s["time"]["end"]
    with pytest.raises(SceneError, match=r"missing time\.end"):
        validate_scene(s)


def test_auto_theory_is_the_stream_function_wave():
    for height, period, depth in ((2.0, 4.0, 10.0), (0.2, 7.0, 10.0), (1.0, 12.0, 5.0), (5.0, 9.0, 10.0)):
        assert choose_theory(height, period, depth).theory == "streamFunction"
    assert choose_theory(1.0, 12.0, 5.0).ursell == pytest.approx(1.0 * wavelength(12.0, 5.0) ** 2 / 125.0)
    p = plan(scene())
    assert p.flume.wave.theory == "streamFunction" and p.theory_reason.startswith("auto:")


def test_mesh_scales_from_dp_and_puts_x_c_on_a_cell_centre():
    fine, coarse = plan(scene(resolution__dp=0.1)), plan(scene(resolution__dp=0.2))
    assert fine.cells_per_height == pytest.approx(10) and fine.cells_per_wavelength == pytest.approx(60)
    assert coarse.cells_per_height == pytest.approx(5)
    mesh = fine.flume.mesh()
    centres = mesh.x.centres()
    assert np.min(np.abs(centres - fine.flume.x_c)) < 1e-9
    assert np.min(np.abs(mesh.z.faces() - 10.0)) < 1e-9    # still water on a face: setFields is exact
    band = mesh.z.sizes()[(mesh.z.centres() > 9.0) & (mesh.z.centres() < 11.0)]
    assert np.allclose(band, 2.0 / 10)
    sizes = mesh.x.sizes()
    assert sizes[-1] == pytest.approx(wavelength(7.0, 10.0) / 4, rel=0.1)   # beach ends at L/4 cells
    assert np.all(sizes[1:] / sizes[:-1] < 1.2)                                # gradual: no reflecting jump


def test_steep_wave_gets_more_cells_per_wavelength():
    # H/L = 0.081 at T = 4 s: cells per L rise in proportion to steepness above H/L = 0.04
    steep, mild = plan(scene(wave__period=4.0)), plan(scene(wave__period=7.0))
    assert steep.steepness == pytest.approx(0.081, abs=1e-3)
    assert steep.cells_per_wavelength == pytest.approx(60 * steep.steepness / 0.04)
    assert steep.cells_per_height == pytest.approx(10)
    assert mild.cells_per_wavelength == pytest.approx(60)          # T = 7 s (H/L = 0.033): unchanged
    assert plan(scene(wave__period=4.0, mesh__cells_per_wavelength=60)).cells_per_wavelength == 60


def test_separation_uses_the_stokes_wavenumber():
    steep = plan(scene(wave__period=4.0, wave__theory="StokesII"))
    assert steep.wave_wavenumber / steep.wavenumber == pytest.approx(0.966, abs=2e-3)  # measured 0.958-0.962
    assert stokes_wavenumber(0.02, 7.0, 10.0) == pytest.approx(wavenumber(7.0, 10.0), rel=1e-5)  # small H: linear
    assert plan(scene(wave__theory="cnoidal")).wave_wavenumber == plan(scene()).wavenumber


def test_stream_function_inlet_is_the_fourier_wave_in_openfoams_formulas(tmp_path):
    """The coefficients written for v1912's streamFunction inlet, put into that inlet's own formulas
    (streamFunctionWaveModel.C: η = (1/k) Σ Ejs_j cos jθ, u = L/T − uMean + √(g/k) Σ j Bjs_j cosh(jkz)/cosh(jkh)
    cos jθ, w = √(g/k) Σ j Bjs_j sinh(jkz)/cosh(jkh) sin jθ, θ = kx − ωt, z from the bed), give the Rienecker &
    Fenton wave's surface and lab-frame velocity; the separation reads the wave with its own k."""
    H, T, h = 5.0, 9.0, 10.0
    p = plan(scene(wave__theory="streamFunction", wave__height=H, wave__period=T, resolution__dp=0.25))
    build_case(p.flume, tmp_path / "case")
    inlet = ParsedParameterFile(str(tmp_path / "case" / "constant" / "waveProperties"))["inlet"]
    assert inlet["waveModel"] == "streamFunction" and inlet["waveHeight"] == H and inlet["wavePeriod"] == T
    wave = solve_stream_function(H, T, h)
    k = 2 * np.pi / inlet["waveLength"]
    assert k == pytest.approx(wave.k, rel=1e-12) and p.wave_wavenumber == pytest.approx(wave.k, rel=1e-12)
    e, b = np.array(inlet["Ejs"]), np.array(inlet["Bjs"])
    j = np.arange(1, len(b) + 1)
    theta = np.linspace(0, 2 * np.pi, 37)
    eta_of = (np.cos(np.outer(theta, j)) @ e) / k
    assert np.max(np.abs(eta_of - wave.surface(theta / k))) < 1e-9 * H
    assert eta_of.max() - eta_of.min() == pytest.approx(H, rel=1e-6)
    for frac in (0.1, 0.5, 0.9):
        z = frac * (h + eta_of)
        ch = np.cosh(np.outer(z, j * k)) / np.cosh(j * k * h)
        sh = np.sinh(np.outer(z, j * k)) / np.cosh(j * k * h)
        u_of = inlet["waveLength"] / T - inlet["uMean"] + np.sqrt(9.81 / k) * ((ch * np.cos(np.outer(theta, j))) @ (j * b))
        w_of = np.sqrt(9.81 / k) * ((sh * np.sin(np.outer(theta, j))) @ (j * b))
        u, w = wave.velocity(theta / k, z)
        assert np.max(np.abs(u_of - (u + wave.c))) < 1e-9 and np.max(np.abs(w_of - w)) < 1e-9


def test_a_stream_function_wave_past_breaking_is_refused_by_the_plan():
    # H/h = 0.7 passes the plan's breaking checks (0.78; H/L 0.086 against 0.142 tanh kh = 0.092), not the Fourier
    # solution (which converges at 6.8 m, not at 7 m; Fenton's (1990) fit to the highest waves gives 0.686 h here)
    with pytest.raises(SceneError, match=r'wave\.theory = "streamFunction": .*no solution.*lower wave\.height'):
        plan(scene(wave__theory="streamFunction", wave__height=7.0, wave__period=9.0, resolution__dp=0.35))


def test_case_dictionaries_are_written_from_the_scene(tmp_path):
    p = plan(scene(numerics__time_scheme="Euler", numerics__ranks=2, wave__theory="StokesV",
                   flume__gauges={"g_near": 30.0}))
    layout = build_case(p.flume, tmp_path / "case")
    read = lambda rel: ParsedParameterFile(str(tmp_path / "case" / rel))
    inlet = read("constant/waveProperties")["inlet"]
    assert inlet["waveModel"] == "StokesV" and inlet["waveHeight"] == 2.0 and inlet["wavePeriod"] == 7.0
    assert read("system/fvSchemes")["ddtSchemes"]["default"] == "Euler"
    assert read("system/fvSolution")["solvers"]["alpha.water"]["nAlphaSubCycles"] == 3
    assert read("system/decomposeParDict")["numberOfSubdomains"] == 2
    control = read("system/controlDict")
    assert control["functions"]["coupling"]["writeInterval"] == pytest.approx(0.14)
    nz = len(layout.z_faces) - 1
    assert len(control["functions"]["coupling"]["probeLocations"]) == nz
    assert len(control["functions"]["gauges"]["probeLocations"]) == nz * len(layout.gauges)
    assert set(layout.gauges) == {"x_c", "refl_1", "refl_2", "g_near"}


def test_the_cache_key_is_the_case_the_builder_writes(monkeypatch):
    p, foam = plan(scene()), SimpleNamespace(version="v1912")
    key = case_hash(p, foam)
    assert case_hash(p, foam) == key  # built twice, in two temporary folders
    assert case_hash(plan(scene(numerics__max_co=0.31)), foam) != key
    assert case_hash(p, SimpleNamespace(version="v2006")) != key
    build = far_field.build_case

    def commented(cfg, case, note):
        layout = build(cfg, case)
        (case / "system" / "fvSolution").write_text((case / "system" / "fvSolution").read_text() + note)
        return layout
    # a builder that writes the same files keeps the cached runs; one that writes any file otherwise does not
    monkeypatch.setattr(far_field, "build_case", lambda cfg, case: commented(cfg, case, ""))
    assert case_hash(p, foam) == key
    monkeypatch.setattr(far_field, "build_case", lambda cfg, case: commented(cfg, case, "// edited\n"))
    assert case_hash(p, foam) != key


def test_irregular_spectrum_reaches_wave_properties(tmp_path):
    s = scene(wave__theory="irregular",
              wave__spectrum={"periods": [6.0, 7.0, 8.0], "heights": [0.5, 1.0, 0.5], "phases": [0.0, 1.0, 2.0]})
    build_case(plan(s).flume, tmp_path / "case")
    inlet = ParsedParameterFile(str(tmp_path / "case" / "constant" / "waveProperties"))["inlet"]
    assert inlet["waveModel"] == "irregularMultiDirectional"
    assert [row[0] for row in inlet["wavePeriods"]] == [6.0, 7.0, 8.0]
    assert "waveHeight" not in inlet


def test_missing_openfoam_stops_before_any_work(tmp_path, monkeypatch):
    monkeypatch.setenv("PATH", str(tmp_path))  # no interFoam here
    monkeypatch.setenv("OWC_CACHE_DIR", str(tmp_path / "cache"))
    with pytest.raises(ToolchainError, match="OpenFOAM not found"):
        run_far_field(load_scene(TINY), tmp_path / "out", progress=False)
    assert not (tmp_path / "cache").exists() and not (tmp_path / "out").exists()


@pytest.fixture(scope="module")
def tiny_run(cache, tmp_path_factory):
    root = tmp_path_factory.mktemp("far_field")
    return root, run_far_field(load_scene(TINY), root / "out", progress=False)


@pytest.mark.slow
def test_tiny_run_writes_a_valid_coupling_file(tiny_run):
    root, path = tiny_run
    assert path == root / "out" / "coupling.h5"
    data = read_coupling(path)
    nt, nz = len(data.t), len(data.z)
    assert data.metadata["schema"] == SCHEMA and nt > 200 and nz > 10
    assert data.u.shape == data.w.shape == data.alpha.shape == (nt, nz)
    assert np.allclose(np.diff(data.t), 4.0 / 50, atol=1e-9) and data.t[-1] == pytest.approx(24.0)
    assert np.allclose(data.eta, data.alpha @ data.dz - 10.0)
    assert np.allclose(data.Q, (data.alpha * data.u) @ data.dz)
    assert set(data.gauges) == {"refl_1", "refl_2"}
    for key in ("depth", "wave_height", "wave_period", "theory", "x_c", "openfoam_version", "source_case_hash"):
        assert key in data.metadata
    assert data.metadata["theory"] == "streamFunction"
    checks = {c["name"]: c for c in data.checks}
    assert checks["sampling_interval"]["passed"] and checks["time_coverage"]["passed"]
    # coarse and short, so accepted by the scene; still a generated wave of about the right size
    assert 0.85 < data.numbers["incident_height_first_harmonic"] / 2.0 < 1.15
    assert data.numbers["reflection"] < 0.3
    with h5py.File(path) as f:
        assert f["u"].attrs["units"] == "m/s" and f["checks"].attrs["all_ok"]
    assert (root / "out" / "summary.json").is_file()
    run_folder = Path(data.metadata["source_case"])
    assert (run_folder / "case" / "log.interFoam").is_file() and (run_folder / "case" / "log.blockMesh").is_file()


@pytest.mark.slow
def test_the_stream_function_inlet_puts_no_mean_flux_into_the_flume(tiny_run):
    """StokesII's inlet pushes the wave's mass transport into the flume (measured in the tiny flume: mean flux 0.078
    of its first harmonic, 0.55 m²/s); the stream-function wave (`auto`), solved with zero mean transport, 0.0067
    (0.044 m²/s)."""
    root, path = tiny_run
    s = load_scene(TINY)
    s["wave"]["theory"] = "StokesII"
    stokes = read_coupling(run_far_field(s, root / "out_stokes", progress=False))
    sf = read_coupling(path)
    ratio = lambda data: next(c["value"] for c in data.checks if c["name"] == "mean_flux")
    assert stokes.metadata["theory"] == "StokesII"
    assert ratio(sf) < 0.02 and ratio(sf) < 0.2 * ratio(stokes)
    # harmonics 1-3, crest to trough (measured 2.07 m)
    assert 0.9 < sf.numbers["incident_height_crest_to_trough"] / 2.0 < 1.1


@pytest.mark.slow
def test_repeat_is_served_from_cache_and_failed_check_keeps_good_file(tiny_run, cache, monkeypatch):
    root, path = tiny_run
    runs = sorted(cache.iterdir())
    log = runs[0] / "case" / "log.interFoam"
    stamp = log.stat().st_mtime_ns
    strict = load_scene(TINY)
    strict["checks"]["accept"] = []  # checks are not part of the cache key: no new simulation
    strict["checks"]["height_tolerance"] = 1e-4
    with pytest.raises(FarFieldError, match=r"incident_height: .* against target 2\.0000 m"):
        run_far_field(strict, root / "out", progress=False)
    assert sorted(cache.iterdir()) == runs and log.stat().st_mtime_ns == stamp
    assert (root / "out" / "coupling.rejected.h5").is_file()
    assert read_coupling(path).metadata["schema"] == SCHEMA   # the good file is still there


def test_diverging_solver_is_stopped_with_its_log(tmp_path):
    """interFoam diverging shows as a collapsing time step: the runner kills it and reports the log tail,
    instead of waiting for a run that never ends."""
    import time as _time

    from workflows.far_field import _run_solver
    script = "echo 'Time = 12.5'; echo 'deltaT = 3e-14'; echo 'Courant Number mean: 1e9'; sleep 60"
    start = _time.monotonic()
    with pytest.raises(FarFieldError, match=r"diverged: its time step collapsed to 3e-14 s at t = 12\.5 s"):
        _run_solver(["bash", "-c", script], tmp_path, dict(os.environ), end_time=100.0, progress=False)
    assert _time.monotonic() - start < 30


# ---- a far field that diverges or is stopped is reported with its log and never used -------------------

@pytest.mark.parametrize("script, match", [
    ("echo 'Time = 3'; echo 'Courant Number mean: 1 max: 2'; kill -TERM $$",
     r"bash was stopped by SIGTERM at t = 3 s of 10 s \(killed or interrupted before the end time\)"),
    ("echo 'Time = 3'; echo 'Courant Number mean: 1e50 max: 1e60'; kill -FPE $$",
     r"bash diverged at t = 3 s of 10 s: it stopped on a floating-point exception \(SIGFPE\) with the Courant number at 1e\+60"),
    ("echo 'Time = 4'; echo 'Courant Number mean: nan max: nan'; echo End",
     r"bash diverged at t = 4 s of 10 s: it finished with the Courant number at nan"),
    ("echo 'Time = 3'; echo 'deltaT = 0.01'; echo End", r"bash stopped early at t = 3 s of 10 s with exit status 0"),
    ("echo 'Time = 3'; exit 7", r"bash -c .* failed \(exit 7\) at t = 3 s of 10 s"),
    ("exit 0", r"bash stopped early before its first time step \(of 10 s\)"),
])
def test_solver_that_does_not_reach_the_end_time_is_an_error(tmp_path, script, match):
    from workflows.far_field import _run_solver
    with pytest.raises(FarFieldError, match=match) as err:
        _run_solver(["bash", "-c", script], tmp_path, dict(os.environ), end_time=10.0, progress=False)
    assert "nothing is cached; last 20 lines of" in str(err.value)
    # only a kill or an interrupt leaves a run to continue; a diverged or short one is not
    assert isinstance(err.value, SolverStopped) == ("kill -TERM" in script)


def test_solver_that_reaches_the_end_time_is_accepted(tmp_path):
    from workflows.far_field import _run_solver
    script = "echo 'Time = 9.995'; echo 'deltaT = 0.01'; echo 'Courant Number mean: 0.1 max: 0.4'; echo End"
    assert _run_solver(["bash", "-c", script], tmp_path, dict(os.environ), end_time=10.0, progress=False) >= 0


def test_log_tail_folds_the_stack_trace(tmp_path):
    from workflows.far_field import log_tail
    log = tmp_path / "log"
    log.write_text("\n".join([f"line {i}" for i in range(40)] + [f"#{i}  Foam::frame{i}() at ??:?" for i in range(12)]) + "\n")
    tail = log_tail(log).splitlines()
    assert len(tail) == 20 and tail[0] == "line 23" and tail[16] == "line 39"
    assert tail[17:] == ["#0  Foam::frame0() at ??:?", "#1  Foam::frame1() at ??:?", "(10 more stack frames)"]


def _tiny_run_with(monkeypatch, tmp_path, control: dict):
    """run_far_field on the tiny scene with the case's controlDict changed after it is built; returns the
    FarFieldError."""
    from workflows import far_field

    monkeypatch.setenv("OWC_CACHE_DIR", str(tmp_path / "cache"))
    real_build = far_field.build_case

    def build(flume, case):
        layout = real_build(flume, case)
        d = ParsedParameterFile(str(case / "system" / "controlDict"))
        for key, value in control.items():
            d[key] = value
        d.writeFile()
        return layout
    monkeypatch.setattr(far_field, "build_case", build)
    out = tmp_path / "out"
    with pytest.raises(FarFieldError) as err:
        run_far_field(load_scene(TINY), out, progress=False)
    # never a coupling file, never a cache entry that a later run would take as finished
    assert not out.exists() or not any(out.iterdir())
    assert not list((tmp_path / "cache").glob("**/run.json"))
    failed = list((tmp_path / "cache").glob("far_field-*.failed"))
    assert len(failed) == 1 and (failed[0] / "case" / "log.interFoam").is_file()
    assert not list((tmp_path / "cache").glob("*.tmp-*"))
    msg = str(err.value)
    assert f"last 20 lines of {failed[0] / 'case' / 'log.interFoam'}:" in msg
    return msg


@pytest.mark.slow
def test_diverging_interfoam_is_reported_with_its_log_and_not_cached(monkeypatch, tmp_path):
    """A fixed deltaT of 0.5 s (Courant numbers in the thousands) blows the tiny flume up within a second:
    OpenFOAM's NaN trap stops it with SIGFPE."""
    msg = _tiny_run_with(monkeypatch, tmp_path, control={"adjustTimeStep": "no", "deltaT": 0.5})
    assert re.search(r"interFoam diverged at t = [\d.]+ s of 24 s: it stopped on a floating-point exception "
                     r"\(SIGFPE\) with the Courant number at \S+; reduce numerics.max_co", msg), msg
    assert "Courant Number mean:" in msg and "Foam::sigFpe::sigHandler" in msg


def _stopped(err: pytest.ExceptionInfo, cache: Path, out: Path) -> tuple[Path, float | None]:
    """The folder a stopped run left to continue, and the time the error says it continues from."""
    msg = str(err.value)
    assert re.search(r"interFoam was stopped by SIGTERM at t = [\d.e-]+ s of 24 s \(killed or interrupted", msg), msg
    assert "Time = " in msg  # the log's last lines
    # never a coupling file, never a cache entry that a later run would take as finished, nothing failed
    assert not out.exists() or not any(out.iterdir())
    assert not list(cache.glob("**/run.json")) and not list(cache.glob("*.failed"))
    [left] = cache.glob("far_field-*.tmp-*")
    m = re.search(rf"{re.escape(str(left))} (?:continues from t = ([\d.]+) s when the same run is asked for again|"
                  r"had written no restart point: the same run asked for again starts afresh)", msg)
    assert m, msg
    return left, float(m[1]) if m[1] else None


@pytest.mark.slow
def test_interfoam_killed_before_a_restart_point_starts_again(monkeypatch, tmp_path, stop_interfoam):
    monkeypatch.setenv("OWC_CACHE_DIR", str(tmp_path / "cache"))
    stop_interfoam(after_restart_point=False)
    out = tmp_path / "out"
    with pytest.raises(FarFieldError) as err:
        run_far_field(load_scene(TINY), out, progress=False)
    left, restart = _stopped(err, tmp_path / "cache", out)
    assert restart is None
    run_far_field(load_scene(TINY), out, progress=False)
    [run] = (tmp_path / "cache").glob("far_field-*/run.json")
    assert json.loads(run.read_text())["restarts"] == 0 and not left.exists()


@pytest.mark.slow
def test_interfoam_killed_mid_run_continues_from_its_restart_point(tiny_run, monkeypatch, tmp_path, stop_interfoam):
    """A far field stopped part way (a killed job, the end of a session) continues from its last restart point:
    the coupling file is the unbroken run's."""
    monkeypatch.setenv("OWC_CACHE_DIR", str(tmp_path / "cache"))
    stopped_at = stop_interfoam(after_restart_point=True)
    out = tmp_path / "out"
    with pytest.raises(FarFieldError) as err:
        run_far_field(load_scene(TINY), out, progress=False)
    left, restart = _stopped(err, tmp_path / "cache", out)
    assert restart is not None and 0.0 < restart < stopped_at[0] < 24.0
    resumed = read_coupling(run_far_field(load_scene(TINY), out, progress=False))
    run_dir = Path(resumed.metadata["source_case"])
    assert run_dir.name == left.name.split(".tmp-", 1)[0] and json.loads((run_dir / "run.json").read_text())["restarts"] == 1
    assert (run_dir / "case" / "log.interFoam.1").is_file()
    unbroken = read_coupling(tiny_run[1])
    assert np.allclose(resumed.t, unbroken.t, rtol=0, atol=1e-9)
    # The continued run starts from the stopped one's state: 5e-8 m at the first sample after the restart point,
    # 4e-6 m at the next (CrankNicolson's old-time alpha flux is not among the fields OpenFOAM writes). Later
    # it parts from the unbroken run as any run does whose time steps change by a rounding: interFoam rounds the
    # steps to land on the sample and write times, and one rounding the other way moves this coarse flume's
    # eta by up to 0.026 m over the run (measured with StokesII: the unbroken run writing its fields at 1.2 s or at
    # 24 s only). The stream-function wave (`auto`) parts further: 0.055 m over the run restarted at 1.2 s, its
    # first harmonic 2.0400 m against 2.0445 m (0.22 %).
    after = np.flatnonzero(resumed.t > restart + 1e-9)[:4]
    assert np.max(np.abs(resumed.eta[after] - unbroken.eta[after])) < 1e-5
    assert np.max(np.abs(resumed.eta - unbroken.eta)) < 0.08
    assert resumed.numbers["incident_height_first_harmonic"] == pytest.approx(
        unbroken.numbers["incident_height_first_harmonic"], rel=0.01)


@pytest.mark.slow
def test_interfoam_exiting_before_the_end_time_is_reported_and_not_cached(monkeypatch, tmp_path):
    """interFoam exits with status 0 once it reaches its controlDict's endTime: one edited (or a stopAt
    writeNow) ends the run early, and a short run must not pass for the scene's."""
    msg = _tiny_run_with(monkeypatch, tmp_path, control={"endTime": 0.5})
    assert re.search(r"interFoam stopped early at t = 0\.[45]\d* s of 24 s with exit status 0", msg), msg
    assert "End" in msg.splitlines()
