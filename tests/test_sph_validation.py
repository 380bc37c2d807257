"""Short variants of the SPH validation cases (the full ones run in `make validate`), and the solver's
behaviour on bad input and unstable runs, through the real `sph` executable."""
from __future__ import annotations

import fcntl
import json
import os
import shutil
import signal
import subprocess
import time
import tomllib
import xml.etree.ElementTree as ET
from pathlib import Path

import h5py
import numpy as np
import pytest

from workflows import sph_run, validate
from workflows.sph_run import SphRunError, resume_run, run_inputs, run_sph, stop_gracefully
from workflows.toolchain import find_sph
from workflows.validation import dam_break, still_tank

from workflows import REPO_ROOT

SCENES = REPO_ROOT / "scenes"


@pytest.fixture(scope="module")
def still_tank_run(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("still_tank")
    run_sph(SCENES / "still_tank.toml", out, ["resolution.dp=0.04"], threads=2)
    return out


@pytest.fixture(scope="module")
def dam_break_run(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("dam_break")
    run_sph(SCENES / "dam_break.toml", out, ["resolution.dp=0.02", "output.snapshot_interval=0.25"], threads=2)
    return out


def test_still_tank_stays_hydrostatic_and_still(still_tank_run: Path) -> None:
    # Short variant: a/dp halved (dp = 0.04 m, 25 particles over the depth), the full 2 s (125 sound
    # crossings). Tolerances are the issue's: pressure within 2 %, speed below 1 % of sqrt(g h), exact mass.
    c = still_tank.check(still_tank_run, depth=1.0)
    assert c.sound_crossings > 100
    assert abs(c.pressure_error) < 0.02, c
    assert c.final_max_speed < c.speed_limit, c
    assert c.mass_error == 0.0
    summary = json.loads((still_tank_run / "summary.json").read_text())
    assert summary["status"] == "ok" and summary["particles_lost"] == 0


def test_still_tank_wall_forces(still_tank_run: Path) -> None:
    # Force gauges on the tank's segments against statics (measured at dp = 0.04 m: bottom -0.01 %,
    # right wall -2.0 %, the corner particles below the bed taking the rest).
    with h5py.File(still_tank_run / "gauges.h5") as f:
        assert f["F_bottom"].attrs["kind"] == "force"
        t = f["F_bottom/t"][:]
        last = t > 0.9 * t[-1]
        bottom_x, bottom_z = f["F_bottom/value"][:][last].mean(), f["F_bottom/value_z"][:][last].mean()
        right_x = f["F_right/value"][:][last].mean()
    weight = 1000 * 9.81 * 1.0 * 2.0
    assert bottom_z == pytest.approx(-weight, rel=0.01)
    assert abs(bottom_x) < 1e-3 * weight
    assert right_x == pytest.approx(1000 * 9.81 * 1.0**2 / 2, rel=0.05)


def test_dam_break_surge_front(dam_break_run: Path) -> None:
    # Short variant at a/dp = 25. Measured here: 11.2 % mean error (the model leads the experiments,
    # which have a gate and bed friction). Stated tolerance for this coarse variant: 15 %; never ahead of Ritter.
    cmp = dam_break.compare(dam_break_run / "gauges.h5", a=0.5)
    assert cmp.n_points >= 10
    assert cmp.mean_relative_error < 0.15, cmp
    assert cmp.mean_signed_error > 0, "a frictionless model should lead the measured front"
    assert cmp.ahead_of_ritter_by <= 1e-9, cmp


def test_summary_contract(dam_break_run: Path) -> None:
    s = json.loads((dam_break_run / "summary.json").read_text())
    for key in ("status", "particles", "steps", "sim_time_s", "wall_time_s", "particle_steps_per_s", "mass_error",
                "max_density_deviation", "particles_lost", "threads", "ranks", "dp", "h", "c0", "dt_min", "dt_max"):
        assert key in s, key
    assert s["status"] == "ok"
    assert s["sim_time_s"] == pytest.approx(0.5)
    assert 0 < s["dt_min"] <= s["dt_max"]
    assert s["max_density_deviation"] < 0.05


def test_gauges_and_snapshots_open_as_documented(dam_break_run: Path) -> None:
    with h5py.File(dam_break_run / "gauges.h5") as f:
        g = f["surge_front"]
        assert g.attrs["kind"] == "surge_front"
        t, v = g["t"][:], g["value"][:]
    assert np.all(np.diff(t) > 0) and v[0] == pytest.approx(0.5, abs=1e-6)  # starts at a
    xdmf = ET.parse(dam_break_run / "particles.xdmf").getroot()
    grids = xdmf.findall(".//Grid[@GridType='Uniform']")
    assert len(grids) == 3  # t = 0, 0.25, 0.5
    for item in xdmf.iter("DataItem"):
        file, _, dataset = item.text.partition(":/")
        with h5py.File(dam_break_run / file) as f:
            assert f[dataset].shape == (int(item.get("Dimensions")),)


def test_scene_errors_are_one_clear_message(tmp_path: Path) -> None:
    with pytest.raises(SphRunError, match=r"physics\.kernal: unknown key"):
        run_sph(SCENES / "dam_break.toml", tmp_path / "a", ["physics.kernal=quadratic"])
    with pytest.raises(SphRunError, match=r"physics\.c0: .* below 10 x the expected flow speed"):
        run_sph(SCENES / "dam_break.toml", tmp_path / "b", ["physics.c0=10"])
    assert not (tmp_path / "a").exists() and not (tmp_path / "b").exists()  # nothing written before the check


def test_unstable_run_stops_with_a_diagnosis_and_keeps_last_good_output(tmp_path: Path, sph_bin: Path) -> None:
    out = tmp_path / "unstable"
    # A density band this narrow is crossed within the first steps of the collapse.
    proc = subprocess.run([str(sph_bin), "run", str(SCENES / "dam_break.toml"), "--out", str(out), "--no-progress",
                           "--set", "resolution.dp=0.04", "--set", "physics.density_band=[999.5, 1030.0]"],
                          capture_output=True, text=True)
    assert proc.returncode == 3
    s = json.loads((out / "summary.json").read_text())
    assert s["status"].startswith("unstable: density outside the band")
    assert "particle id" in s["status"] and "step" in s["status"]
    assert (out / "particles" / "snap_00000.h5").exists()  # the last good snapshot (t = 0) is kept
    assert (out / "gauges.h5").exists()


def test_particles_leaving_the_domain_are_removed_and_counted(tmp_path: Path) -> None:
    scene = tmp_path / "spill.toml"
    scene.write_text("""
[domain]
min = [-0.5, -0.2]
max = [1.0, 1.2]
[resolution]
dp = 0.05
[time]
end = 0.6
[[fluid]]
min = [0.0, 0.0]
max = [0.5, 1.0]
[[wall]]
name = "floor"
min = [-0.5, -0.15]
max = [0.8, 0.0]
""")
    run = run_sph(scene, tmp_path / "out")
    s = run.summary
    assert s["status"] == "ok"
    assert s["particles_lost"] > 0
    assert s["fluid_particles"] + s["particles_lost"] == 200
    assert all(p["x"] > 1.0 or p["x"] < -0.5 or p["z"] < -0.2 for p in s["lost"])
    assert s["mass_error"] < 1e-12  # kept + lost fluid mass, summed in double


def _catches(pid: int, signum: int) -> bool:
    """Whether process `pid` has a handler installed for `signum` (Linux: SigCgt in /proc/PID/status)."""
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("SigCgt:"):
            return bool(int(line.split()[1], 16) >> (signum - 1) & 1)
    return False


def test_a_stopped_validation_case_continues_from_its_checkpoint(tmp_path, monkeypatch) -> None:
    # The still-water stress scene cut to 3 s (about 6 s of wall time on one thread), stopped part way the way
    # a Ctrl-C of `make validate` stops it, then run again by the validation: it continues, then is reused.
    scene = tmp_path / "still_water.toml"
    scene.write_text((SCENES / "stress" / "still_water.toml").read_text().replace("end = 1000.0", "end = 3.0"))
    out = tmp_path / "run"
    assert resume_run(out, run_inputs(scene)) == (None, False)
    with subprocess.Popen([str(find_sph()), "run", str(scene), "--out", str(out), "--threads", "1",
                           "--no-progress"]) as proc:
        deadline = time.monotonic() + 60
        while not _catches(proc.pid, signal.SIGTERM) and proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.02)
        time.sleep(0.5)
        stop_gracefully(proc, grace_s=0)  # as after a SIGINT sent to the workflow alone: one SIGTERM
    assert proc.returncode == 4
    cut = json.loads((out / "summary.json").read_text())
    assert cut["status"].startswith("interrupted: SIGTERM at t = ") and 0 < cut["sim_time_s"] < 3.0
    resumed = validate.run_case(scene, out)
    assert resumed.ok and resumed.summary["restarts"] == 1 and resumed.summary["sim_time_s"] == pytest.approx(3.0)

    def must_not_run(*args, **kwargs):
        raise AssertionError("a finished case was run again")

    monkeypatch.setattr(validate, "run_sph", must_not_run)
    assert validate.run_case(scene, out).summary["steps"] == resumed.summary["steps"]


def test_a_cached_stage_stopped_part_way_continues_from_its_checkpoint(tmp_path, monkeypatch) -> None:
    # A workflow stage (run_sph_cached: the coupled near field, a chamber case) cut short, here by --max-steps
    # where a killed job or the end of a session would cut it: it is not cached, and the next call of the same
    # stage continues from its checkpoint instead of starting again.
    monkeypatch.setenv("OWC_CACHE_DIR", str(tmp_path / "cache"))
    scene = tomllib.loads((SCENES / "stress" / "still_water.toml").read_text().replace("end = 1000.0", "end = 3.0"))
    steps_cap: list[str] = ["--max-steps", "400"]
    monkeypatch.setattr(sph_run, "run_sph", lambda scene_path, out, threads=None, extra_args=(), hold_fds=(): run_sph(
        scene_path, out, threads=1, extra_args=[*extra_args, *steps_cap], hold_fds=hold_fds))
    with pytest.raises(SphRunError, match="stopped after 400 steps .*continues from its checkpoint"):
        sph_run.run_sph_cached(scene, threads=1)
    [left] = (tmp_path / "cache").glob("sph-*.tmp-*")
    assert (left / "checkpoint.h5").is_file() and [d.name for d in (tmp_path / "cache").iterdir()] == [left.name]
    # a folder of the same run that a live process holds (its lock taken) is left alone; one with nothing to
    # continue from is removed
    busy = left.with_name(left.name.replace(".tmp-", ".tmp-0"))
    shutil.copytree(left, busy)
    held = os.open(busy / sph_run.RUN_LOCK, os.O_RDWR | os.O_CREAT)
    fcntl.flock(held, fcntl.LOCK_EX)
    empty = left.with_name(left.name.replace(".tmp-", ".tmp-1"))
    empty.mkdir()
    steps_cap.clear()
    run_dir, result = sph_run.run_sph_cached(scene, threads=1)
    os.close(held)
    assert result.ok and result.summary["restarts"] == 1 and result.summary["sim_time_s"] == pytest.approx(3.0)
    assert result.summary["steps"] > 400 and run_dir.name == left.name.split(".tmp-", 1)[0]
    assert busy.is_dir() and not empty.exists() and not left.exists() and not (run_dir / sph_run.RUN_LOCK).exists()
    assert sph_run.run_sph_cached(scene, threads=1) == (run_dir, None)  # finished: from the cache
    # a run whose solver finished after its workflow was killed is cached as it is, not run again
    run_dir.rename(run_dir.with_name(run_dir.name + ".tmp-orphan"))
    monkeypatch.setattr(sph_run, "run_sph", lambda *args, **kwargs: pytest.fail("a finished run was run again"))
    assert sph_run.run_sph_cached(scene, threads=1) == (run_dir, None) and (run_dir / "gauges.h5").is_file()


def test_a_validation_case_stopped_again_gives_no_verdict(tmp_path, monkeypatch, capsys) -> None:
    # A case whose run stops before its end (here after 20 steps, where a Ctrl-C would stop it) is reported as
    # interrupted, with how to continue it, and writes no json: its figures would be a part-run's.
    monkeypatch.setattr(validate, "RUNS", tmp_path / "runs")
    monkeypatch.setattr(validate, "run_sph", lambda scene, out, extra_args=(): run_sph(
        scene, out, threads=1, extra_args=[*extra_args, "--max-steps", "20"]))
    assert validate.validate(tmp_path / "out", ["still_tank"]) == 1
    said = capsys.readouterr().out
    assert "stopped before its end (interrupted: stopped after 20 steps" in said
    assert "`make validate CASES=still_tank` continues it from its checkpoint" in said
    assert said.rstrip().endswith("validation: still_tank interrupted")
    assert not (tmp_path / "out" / "still_tank.json").exists()
    assert (tmp_path / "runs" / "still_tank" / "checkpoint.h5").is_file()


def test_a_run_of_other_inputs_is_kept_as_the_previous_run(tmp_path) -> None:
    # A rebuilt solver or a changed scene starts the case afresh, but the hours-long run already there is kept.
    out = tmp_path / "case"
    assert resume_run(out, {"scene_sha256": "a"}) == (None, False)
    (out / "summary.json").write_text(json.dumps({"status": "ok"}))
    assert resume_run(out, {"scene_sha256": "a"})[0].summary == {"status": "ok"}  # the same inputs: reused
    assert resume_run(out, {"scene_sha256": "b"}) == (None, False)
    assert sorted(p.name for p in out.iterdir()) == ["run_inputs.json"]
    kept = tmp_path / "case.previous"
    assert json.loads((kept / "summary.json").read_text()) == {"status": "ok"}
    assert json.loads((kept / "run_inputs.json").read_text()) == {"scene_sha256": "a"}
    (out / "summary.json").write_text(json.dumps({"status": "ok", "run": 2}))
    assert resume_run(out, {"scene_sha256": "c"}) == (None, False)  # only the last one is kept
    assert json.loads((kept / "summary.json").read_text()) == {"status": "ok", "run": 2}
