"""The stability suite (workflows/stress.py, `make stress`): its quick subset, and that a failing or
rejected case becomes a diagnosed row while the suite carries on."""
from __future__ import annotations

import json
from dataclasses import replace

import pytest

from workflows import stress

QUICK_SUBSET = ("still_water", "still_water_adami2012", "dam_break_wall", "cfl_0.4", "cfl_1")


@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    out = tmp_path_factory.mktemp("stress")
    cases = {c.name: c for c in stress.stress_cases()}
    broken = replace(cases["dam_break_wall"], name="dam_break_narrow_band",
                     overrides=("physics.density_band=[995.0, 1005.0]",))
    too_steep = replace(cases["steep_flume"], name="too_steep",
                        overrides=(f"wall[1].motion.height={1.02 * stress.steepest_height() / stress.STEEPNESS_MARGIN:.4f}",))
    rows, page = stress.run_stress(out, quick=True, jobs=2, cases=[cases[n] for n in QUICK_SUBSET] + [broken, too_steep],
                                   case_timeout_s=900)
    return {r["name"]: r for r in rows}, out, page


def test_dam_break_against_the_wall_is_stable(quick):
    r = quick[0]["dam_break_wall"]
    assert r["verdict"] == "pass", r["failures"]
    assert r["mass_error"] < 1e-12 and r["particles_lost"] == 0
    assert 0 < r["dt_min"] <= r["dt_max"]
    # it dissipates energy (measured 24 % of its initial potential energy by T* = 7.5), never gains it
    assert -0.35 < r["energy_change"] < -0.1


@pytest.mark.parametrize("name", ["still_water", "still_water_adami2012"])
def test_still_water_stays_at_rest(quick, name):
    # With the wave scenes' former physics (quadratic kernel at h = 1.3 dp, no density diffusion) this
    # failed: kinetic energy 1.2e-3 of the potential energy after 20 s (limit 1e-4), 319 kJ/m after 60 s.
    r = quick[0][name]
    assert r["completed"] and r["mass_error"] < 1e-12 and r["particles_lost"] == 0
    assert r["verdict"] == "pass", r["failures"]


def test_large_cfl_is_explored_not_failed(quick):
    r, _, _ = quick
    assert not r["cfl_1"]["expect_stable"]
    assert r["cfl_1"]["verdict"].startswith("explored")


def test_a_run_that_goes_unstable_is_a_diagnosed_failure(quick):
    r = quick[0]["dam_break_narrow_band"]
    assert r["verdict"] == "FAIL" and not r["completed"]
    assert r["status"].startswith("unstable: density outside the band")
    assert "particle id" in r["status"] and "step" in r["status"]


def test_a_rejected_scene_is_a_row_naming_the_key(quick):
    r = quick[0]["too_steep"]
    assert r["status"].startswith("rejected:")
    assert "motion.height" in r["status"] and "breaking limit" in r["status"]


def test_results_and_page(quick):
    rows, out, page = quick
    data = json.loads((out / "results.json").read_text())
    assert {c["name"] for c in data["cases"]} == set(rows)
    # up to the declared stable limit every CFL completes; CFL 1 is past it and chaotic: measured completing
    # with one build and going unstable at t = 1.14 s of 1.2 s with a build whose pair loop differs only by a
    # mask that is true for every pair of this scene
    assert data["cfl"]["largest_completed"] >= stress.CFL_STABLE_LIMIT
    text = page.read_text()
    assert "dam_break_narrow_band" in text and "Failures" in text
    assert list(out.glob("group_*.png"))


def test_an_interrupted_suite_resumes_and_a_finished_case_is_not_rerun(tmp_path, monkeypatch):
    case = replace(next(c for c in stress.stress_cases() if c.name == "still_water"), name="resume",
                   quick=("time.end=4",))
    whole = stress.run_case(replace(case, name="whole"), tmp_path, quick=True)
    real = stress.run_sph

    def cut_short(*args, **kwargs):
        return real(*args, **{**kwargs, "extra_args": [*kwargs.get("extra_args", []), "--max-steps", "400"]})

    monkeypatch.setattr(stress, "run_sph", cut_short)
    cut = stress.run_case(case, tmp_path, quick=True)
    assert cut["status"].startswith("interrupted") and not cut["restarted"]
    monkeypatch.setattr(stress, "run_sph", real)
    resumed = stress.run_case(case, tmp_path, quick=True)
    assert resumed["restarted"] and resumed["completed"]
    assert json.loads((tmp_path / "resume" / "summary.json").read_text())["restarts"] == 1
    # the restart continues bit for bit
    for key in ("steps", "worst_density_deviation", "max_speed", "final_max_speed", "dt_min"):
        assert resumed[key] == whole[key], key

    def must_not_run(*args, **kwargs):
        raise AssertionError("a finished case was run again")

    monkeypatch.setattr(stress, "run_sph", must_not_run)
    again = stress.run_case(case, tmp_path, quick=True)
    assert again["reused"] and again["steps"] == resumed["steps"]
    # other inputs in the same folder: a fresh run
    monkeypatch.setattr(stress, "run_sph", real)
    other = stress.run_case(replace(case, quick=("time.end=3",)), tmp_path, quick=True)
    assert not other["reused"] and not other["restarted"] and other["sim_time_s"] == pytest.approx(3.0)


def test_a_case_past_its_wall_clock_limit_fails_and_continues_next_time(tmp_path):
    case = replace(next(c for c in stress.stress_cases() if c.name == "still_water"), name="slow",
                   # about 5 s on one thread here, well past the 1 s limit; not yet settled, so no energy limits
                   quick=("time.end=8",), limits=stress.Limits())
    cut = stress.run_case(case, tmp_path, quick=True, timeout_s=1.0)
    assert cut["timed_out"] and not cut["completed"] and cut["verdict"] == "FAIL"
    assert cut["status"].startswith("timed out: the wall-clock limit of 1 s") and 0 < cut["sim_time_s"] < 8
    assert cut["failures"] == [cut["status"]]
    assert (tmp_path / "slow" / "checkpoint.h5").is_file()
    resumed = stress.run_case(case, tmp_path, quick=True)
    assert resumed["restarted"] and resumed["completed"] and resumed["verdict"] == "pass"
    assert resumed["sim_time_s"] == pytest.approx(8.0)
    explored = stress.run_case(replace(case, name="slow_explored", expect_stable=False), tmp_path, quick=True,
                               timeout_s=1.0)
    assert explored["verdict"] == "explored: timed out" and explored["failures"] == [] and explored["stable"] is None
    # stopped before its time loop began, the solver dies of the signal: the finished run's summary.json still
    # in the folder is not this run's
    with pytest.raises(stress.SphRunError, match=r"killed by signal 15 \(stopped by the wall-clock limit of 0.001 s\)"):
        stress.run_sph(stress.SCENES / case.scene, tmp_path / "slow", list(case.overrides) + list(case.quick),
                       threads=1, ranks=1, timeout_s=0.001)


def test_a_case_timeout_must_be_positive(tmp_path):
    for bad in (0.0, -5.0, float("nan")):
        with pytest.raises(ValueError, match="case timeout .* valid: a number of seconds > 0"):
            stress.run_stress(tmp_path, quick=True, cases=[], case_timeout_s=bad)


def test_the_record_keeps_finished_cases_and_is_written_as_each_case_ends(tmp_path, monkeypatch):
    """A case whose row in results.json has its key and reached its end is not run again (its verdict judged
    with the limits of now); another key, or a run cut short, runs; the file holds each case as it finishes."""
    base = next(c for c in stress.stress_cases() if c.name == "still_water")
    first = replace(base, name="first", quick=("time.end=2",), limits=stress.Limits())
    second = replace(base, name="second", quick=("time.end=2",), limits=stress.Limits())
    real = stress.run_case

    def second_breaks(case, *args, **kwargs):
        if case.name == "second":
            raise RuntimeError("stopped")
        return real(case, *args, **kwargs)

    monkeypatch.setattr(stress, "run_case", second_breaks)
    with pytest.raises(RuntimeError, match="stopped"):
        stress.run_stress(tmp_path, quick=True, jobs=1, cases=[first, second])
    data = json.loads((tmp_path / "results.json").read_text())
    assert [r["name"] for r in data["cases"]] == ["first"] and data["cases"][0]["completed"]
    ran = []
    monkeypatch.setattr(stress, "run_case", lambda case, *a, **k: ran.append(case.name) or real(case, *a, **k))
    strict = replace(first, limits=stress.Limits(max_final_kinetic=0.0))  # the same key, a limit it cannot meet
    rows, _ = stress.run_stress(tmp_path, quick=True, jobs=1, cases=[strict, second])
    assert ran == ["second"]
    assert rows[0]["from_record"] and rows[0]["verdict"] == "FAIL" and "final kinetic energy" in rows[0]["failures"][0]
    assert rows[0]["key"] == stress.case_key(first, True, stress.code_digest(stress.SPH_SOURCES))
    # another key (an override changed) runs again; asking for one case keeps the other's row in the file
    rows, _ = stress.run_stress(tmp_path, quick=True, jobs=1, only=["first"],
                                cases=[replace(first, quick=("time.end=1",)), second])
    assert ran == ["second", "first"] and rows[0]["sim_time_s"] == pytest.approx(1.0)
    assert [r["name"] for r in json.loads((tmp_path / "results.json").read_text())["cases"]] == ["first", "second"]
    # the full suite's record is not the quick one's
    assert stress._record(tmp_path / "results.json", quick=False) == {}


def test_a_stopped_suite_starts_no_further_case(tmp_path, monkeypatch):
    """A Ctrl-C reaching the suite while a case runs: the cases not yet begun are never begun (Executor.map
    cancels its pending futures when its results stop being read; a pool left to shut down would start them)."""
    import time
    base = next(c for c in stress.stress_cases() if c.name == "still_water")
    cases = [replace(base, name=n) for n in ("stopped", "running", "pending")]
    ran = []

    def fake_run(case, *args, **kwargs):
        ran.append(case.name)
        if case.name == "stopped":
            raise KeyboardInterrupt
        time.sleep(1.0)  # the worker holds this case while the interrupt reaches the suite
        return {"name": case.name, "group": case.group, "status": "ok", "verdict": "pass"}

    monkeypatch.setattr(stress, "run_case", fake_run)
    with pytest.raises(KeyboardInterrupt):
        stress.run_stress(tmp_path, quick=True, jobs=1, cases=cases)
    assert "pending" not in ran
