"""The reference and saving of `make bench-accuracy` (workflows.bench_accuracy): Richardson extrapolation
and the wall-time ratio at equal error, on series with known answers; the stage keys and the resume from an
earlier accuracy.json (with stood-in stage runs: the plan's real stages take hours)."""
from __future__ import annotations

import json
import math
import os
import shutil
import types
from datetime import datetime, timezone
from pathlib import Path

import pytest

import workflows.bench_accuracy as ba
from workflows import REPO_ROOT
from workflows.analysis.richardson import richardson
from workflows.bench_accuracy import time_ratio_at_equal_error
from workflows.provenance import CHAMBER_SOURCES, SPH_SOURCES, chamber_code_digests


@pytest.mark.parametrize("order", [1.0, 2.0, 3.3])
def test_richardson_recovers_the_limit_and_order_at_uneven_spacing(order: float) -> None:
    h = [0.33, 0.25, 0.2, 0.15]  # the full plan's particle sizes; the three finest are used
    q = [1.2 - 0.8 * x ** order for x in h]
    ref = richardson(h, q)
    assert ref["method"] == "richardson"
    assert ref["order"] == pytest.approx(order, abs=1e-6)
    assert ref["value"] == pytest.approx(1.2, abs=1e-9)


def test_richardson_falls_back_to_the_finest_when_not_monotone_or_out_of_order() -> None:
    assert richardson([0.3, 0.2, 0.1], [1.0, 1.1, 1.05]) == {"value": 1.05, "method": "finest (not monotone)", "order": None}
    # q = h^6: monotone, but the order is outside 0.5-4: no extrapolation
    assert richardson([0.3, 0.2, 0.1], [x ** 6 for x in (0.3, 0.2, 0.1)])["method"] == "finest (order outside 0.5-4)"
    assert richardson([0.3, 0.2], [1.0, 1.1]) == {"value": 1.1, "method": "finest", "order": None}
    # three close points (the quick plan's 0.30 / 0.27 / 0.25) on q = 1 + h: the limit lies 5x their spread away
    h = [0.3, 0.27, 0.25]
    assert richardson(h, [1 + x for x in h])["method"] == "finest (extrapolation beyond twice the observed change)"


def test_time_ratio_at_equal_error_interpolates_log_log() -> None:
    # coupled: error = 10 / wall time (a straight line log-log); full domain 3x slower at every error
    coupled = [(w, 10.0 / w) for w in (100.0, 200.0, 400.0, 800.0)]
    full = [(3 * 150.0, 10.0 / 150.0), (3 * 600.0, 10.0 / 600.0), (5000.0, 1.0)]
    rows = time_ratio_at_equal_error(coupled, full)
    assert [r["ratio_full_over_coupled"] for r in rows[:2]] == [pytest.approx(3.0), pytest.approx(3.0)]
    assert rows[0]["coupled_wall_s_at_equal_error"] == pytest.approx(150.0)
    # an error outside the coupled curve's range has no equal-error point
    assert rows[2]["coupled_wall_s_at_equal_error"] is None and rows[2]["ratio_full_over_coupled"] is None
    assert math.isclose(rows[1]["K_error"], 10.0 / 600.0)


def _copy_row_code(root: Path) -> None:
    for top in CHAMBER_SOURCES + SPH_SOURCES:
        src = REPO_ROOT / top
        if src.is_file():
            (root / top).parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(src, root / top)
        else:
            shutil.copytree(src, root / top, ignore=shutil.ignore_patterns("__pycache__", "build*"))


def test_stage_key_follows_the_spec_and_the_code_that_ran_it(tmp_path: Path) -> None:
    _copy_row_code(tmp_path)
    coupled, *_, rans = ba.plan_stages(ba.QUICK)
    def key(stage: ba.Stage, threads: int = 2, foam: str = "v1912") -> str:
        return ba.stage_key(stage, threads, foam, chamber_code_digests(tmp_path))

    keys = {s.name: key(s) for s in (coupled, rans)}
    assert key(coupled) == keys[coupled.name]
    assert key(coupled, threads=1) != keys[coupled.name]          # the wall time depends on it
    assert key(rans, foam="v2012") != keys[rans.name]
    # a solver source edit invalidates the SPH rows only; a test edit nothing
    cpp = next((tmp_path / "sph_solver" / "src").rglob("*.cpp"))
    cpp.write_text(cpp.read_text() + "\n")
    assert key(coupled) != keys[coupled.name]
    assert key(rans) == keys[rans.name]
    test_file = tmp_path / "sph_solver" / "tests" / "extra.cpp"
    test_file.parent.mkdir(exist_ok=True)
    test_file.write_text("// a test\n")
    assert key(rans) == keys[rans.name]
    analysis = tmp_path / "workflows" / "analysis" / "harmonic_fit.py"
    analysis.write_text(analysis.read_text() + "\n")
    assert key(rans) != keys[rans.name]


def _stood_in_row(stage: ba.Stage) -> dict:
    """A row shaped as a real stage's (K falling with the resolution), without running anything."""
    size = stage.spec.dp if stage.group != "rans" else 1.0 / (1 + stage.spec.rans_mesh_level)
    row = {"model": "rans" if stage.group == "rans" else "sph", "dp": stage.spec.dp, "status": "ok",
           "wall_time_s": 10.0 / size, "K": 1.0 + size, "phi_deg": 120.0 + size, "H_incident_far_field": 2.0,
           "H_incident_separated": 1.9, "variant": stage.spec.rans_time_scheme if stage.group == "rans" else stage.group}
    if stage.group == "rans":
        row["cell_size_m"] = size
    return row


def _stand_in_for_the_stages(monkeypatch, run_stage) -> None:
    """The bench with `run_stage` for its stages, OpenFOAM v1912 and a fixed speed probe (7 M particle-steps/s)."""
    monkeypatch.setattr(ba, "_run_stage", run_stage)
    monkeypatch.setattr(ba, "find_openfoam", lambda: types.SimpleNamespace(version="v1912"))
    probe = {"at": "2026-12-20T10:00:00+00:00", "boot": None, "particles": 21688, "threads": 2,
             "particle_steps_per_s": 7e6}
    monkeypatch.setattr(ba, "speed_probe", lambda threads, runs: probe)


def test_a_stopped_bench_resumes_from_its_accuracy_json(tmp_path: Path, monkeypatch) -> None:
    ran: list[str] = []

    def run_stage(stage: ba.Stage, runs: Path, threads) -> dict:
        ran.append(stage.name)
        return _stood_in_row(stage)

    _stand_in_for_the_stages(monkeypatch, run_stage)
    names = [s.name for s in ba.plan_stages(ba.QUICK)]
    # first session: the RANS only
    ba.run_bench_accuracy(tmp_path, quick=True, threads=2, runs=tmp_path / "runs", only=("rans",))
    first = json.loads((tmp_path / "accuracy.json").read_text())
    assert ran == [n for n in names if n.startswith("rans")]
    assert not first["complete"] and first["missing_stages"] == [n for n in names if not n.startswith("rans")]
    assert "sph_K" not in first["references"] and "rans_Euler_K" in first["references"]
    assert all(r["stage_key"] and r["measured_at"] and r["threads"] == 2 and r["probe"]["particle_steps_per_s"] == 7e6
               for r in first["rows"])
    # second: the rest; the RANS rows come from the file as they were measured
    ran.clear()
    ba.run_bench_accuracy(tmp_path, quick=True, threads=2, runs=tmp_path / "runs")
    second = json.loads((tmp_path / "accuracy.json").read_text())
    assert ran == [n for n in names if not n.startswith("rans")]
    assert second["complete"] and second["missing_stages"] == []
    old = {r["stage_key"]: r for r in first["rows"]}
    for r in second["rows"]:
        if r["model"] == "rans":
            assert r["measured_at"] == old[r["stage_key"]]["measured_at"] and r["K"] == old[r["stage_key"]]["K"]
    assert second["coupling_saving_at_equal_dp"] and (tmp_path / "accuracy" / "index.html").is_file()
    # another thread count is another measurement, which would replace every row: refused before any work,
    # and a run without --threads keys its rows by the threads it gets
    ran.clear()
    with pytest.raises(ValueError, match=r"holds rows measured on 2 thread\(s\), and this run would use 1 .*--threads 2"):
        ba.run_bench_accuracy(tmp_path, quick=True, threads=1, runs=tmp_path / "runs", only=("rans",))
    assert ran == [] and json.loads((tmp_path / "accuracy.json").read_text()) == second
    monkeypatch.setenv("OMP_NUM_THREADS", "2")
    ba.run_bench_accuracy(tmp_path, quick=True, threads=None, runs=tmp_path / "runs")
    assert ran == [] and json.loads((tmp_path / "accuracy.json").read_text())["complete"]
    # a row that never recorded its thread count: no count to offer, only moving the file away
    kept = json.loads((tmp_path / "accuracy.json").read_text())
    del kept["rows"][0]["threads"]
    (tmp_path / "accuracy.json").write_text(json.dumps(kept))
    with pytest.raises(ValueError, match=r"measured on an unrecorded number of thread\(s\).*replaced: move the file away"):
        ba.run_bench_accuracy(tmp_path, quick=True, threads=2, runs=tmp_path / "runs")
    assert ran == []
    # moved away, the file no longer holds the plan: a 1-thread bench measures everything afresh
    (tmp_path / "accuracy.json").rename(tmp_path / "accuracy.2-threads.json")
    ba.run_bench_accuracy(tmp_path, quick=True, threads=1, runs=tmp_path / "runs", only=("rans",))
    assert ran == [n for n in names if n.startswith("rans")]


def test_a_bench_without_threads_gets_the_solver_default(monkeypatch) -> None:
    assert ba.effective_threads(3) == 3
    monkeypatch.setenv("OMP_NUM_THREADS", "4,2")
    assert ba.effective_threads(None) == 4
    monkeypatch.delenv("OMP_NUM_THREADS")
    assert ba.effective_threads(None) == len(os.sched_getaffinity(0))


def test_a_bench_stopped_part_way_keeps_the_rows_it_had(tmp_path: Path, monkeypatch) -> None:
    # The RANS stages come last in the plan: a later session stopped in the SPH stages must not lose them.
    ran: list[str] = []

    def run_stage(stage: ba.Stage, runs: Path, threads) -> dict:
        if stage.group != "rans" and ran and ran[-1] != "rans":
            raise KeyboardInterrupt
        ran.append(stage.group)
        return _stood_in_row(stage)

    _stand_in_for_the_stages(monkeypatch, run_stage)
    ba.run_bench_accuracy(tmp_path, quick=True, threads=2, runs=tmp_path / "runs", only=("rans",))
    rans_rows = {r["stage_key"] for r in json.loads((tmp_path / "accuracy.json").read_text())["rows"]}
    with pytest.raises(KeyboardInterrupt):
        ba.run_bench_accuracy(tmp_path, quick=True, threads=2, runs=tmp_path / "runs")
    stopped = json.loads((tmp_path / "accuracy.json").read_text())
    assert ran.count("coupled") == 1
    assert rans_rows < {r["stage_key"] for r in stopped["rows"]}
    assert not any(n.startswith("rans") for n in stopped["missing_stages"]) and stopped["missing_stages"]


def test_bench_accuracy_refuses_an_unknown_group_before_any_work(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="--only: sph is not a stage group; valid: coupled, full_domain, rans"):
        ba.run_bench_accuracy(tmp_path, quick=True, only=("sph",))
    assert not (tmp_path / "accuracy.json").exists()


def test_a_probe_speaks_for_the_rows_measured_since_its_machine_booted() -> None:
    probe = {"boot": "2026-12-20T21:54:00+00:00", "particle_steps_per_s": 6e6}
    rows = [{"measured_at": "2026-12-20T22:05:00+00:00"}, {"measured_at": "2026-12-14T12:00:00+00:00"},
            {"measured_at": "2026-12-20T22:30:00+00:00", "probe": {"particle_steps_per_s": 5e6}}]
    ba._attach_probe(rows, probe)
    assert rows[0]["probe"] is probe and "probe" not in rows[1] and rows[2]["probe"]["particle_steps_per_s"] == 5e6


def _row(variant: str, dp: float, wall: float, K: float, particle_steps: float) -> dict:
    return {"model": "sph", "variant": variant, "dp": dp, "wall_time_s": wall, "K": K, "phi_deg": 120.0,
            "particle_steps": particle_steps}


def test_the_coupling_saving_states_its_work_ratio_and_whether_the_window_resolves_it() -> None:
    rows = [_row("coupled", 0.33, 100.0, 1.30, 6e8), _row("coupled", 0.25, 200.0, 1.18, 1.3e9),
            _row("coupled", 0.2, 400.0, 1.22, 2.6e9), _row("full_domain", 0.33, 170.0, 1.28, 1.05e9)]
    data, _ = ba.assemble(ba.QUICK, True, rows, [])
    same_dp = data["coupling_saving_at_equal_dp"][0]
    assert same_dp["ratio_full_over_coupled"] == pytest.approx(1.7) and same_dp["particle_steps_ratio"] == pytest.approx(1.75)
    # not monotone: the reference is the finest (1.22), and the full domain's K error 0.06 sits between the
    # coupled 0.08 (100 s) and 0.04 (200 s), log-log
    assert data["references"]["sph_K"]["value"] == 1.22
    coupled_at = math.exp(math.log(100.0) + (math.log(0.06) - math.log(0.08)) / (math.log(0.04) - math.log(0.08))
                          * (math.log(200.0) - math.log(100.0)))
    saving = data["coupling_saving_at_equal_K_error"][0]
    assert saving["coupled_wall_s_at_equal_error"] == pytest.approx(coupled_at)
    assert saving["K_error_noise"] is None and saving["resolved"] is None  # no per-period K: noise unknown
    # per-period K 0.04 either side of the mean (standard error 0.04 / sqrt(3) in each run): twice their
    # combined 0.033 covers the error of 0.06 ...
    rows[2]["K_per_period"] = [1.18, 1.26, 1.18, 1.26]
    rows[3]["K_per_period"] = [1.24, 1.32, 1.24, 1.32]
    data, _ = ba.assemble(ba.QUICK, True, rows, [])
    saving = data["coupling_saving_at_equal_K_error"][0]
    assert saving["K_error_noise"] == pytest.approx(2 * math.sqrt(2) * 0.04 / math.sqrt(3)) and saving["resolved"] is False
    assert data["rows"][3]["K_standard_error"] == pytest.approx(0.04 / math.sqrt(3))
    # at equal dp (0.33 m) the coupled run has no per-period K: whether the two reach the same accuracy is unknown
    same_dp = data["coupling_saving_at_equal_dp"][0]
    assert same_dp["K_difference"] == pytest.approx(-0.02) and same_dp["same_accuracy"] is None
    # with it, the difference of -0.02 is within twice the combined standard error (0.065): equal dp is equal accuracy
    rows[0]["K_per_period"] = [1.26, 1.34, 1.26, 1.34]
    same_dp = ba.assemble(ba.QUICK, True, rows, [])[0]["coupling_saving_at_equal_dp"][0]
    assert same_dp["K_difference_noise"] == pytest.approx(2 * math.sqrt(2) * 0.04 / math.sqrt(3))
    assert same_dp["same_accuracy"] is True
    # a steadier full-domain run resolves its saving at equal error, and the two no longer agree at equal dp
    rows[3]["K_per_period"] = [1.279, 1.281]
    data, _ = ba.assemble(ba.QUICK, True, rows, [])
    assert data["coupling_saving_at_equal_K_error"][0]["resolved"] is True
    rows[0]["K_per_period"] = [1.299, 1.301]
    assert ba.assemble(ba.QUICK, True, rows, [])[0]["coupling_saving_at_equal_dp"][0]["same_accuracy"] is False
    # a row kept from before rows had particle-steps: the work ratio is unknown, the wall-time ratio stands
    del rows[0]["particle_steps"]
    same_dp = ba.assemble(ba.QUICK, True, rows, [])[0]["coupling_saving_at_equal_dp"][0]
    assert same_dp["particle_steps_ratio"] is None and same_dp["ratio_full_over_coupled"] == pytest.approx(1.7)


def test_each_k_error_carries_the_noise_of_its_window_and_its_reference() -> None:
    spread = [-0.04, 0.04, -0.04, 0.04]  # standard error 0.04 / sqrt(3) in every run
    rows = [_row("coupled", dp, 100.0 / dp, 1.2 - 0.8 * dp ** 2, 1e9) for dp in (0.33, 0.25, 0.2, 0.15)]
    for r in rows:
        r["K_per_period"] = [r["K"] + d for d in spread]
    se = 0.04 / math.sqrt(3)
    # a converging series extrapolates: the reference is no run, and each error's noise is its own window's
    data, _ = ba.assemble(ba.QUICK, True, rows, [])
    assert data["references"]["sph_K"]["method"] == "richardson"
    assert [r["K_error_noise"] for r in data["rows"]] == pytest.approx([2 * se] * 4)
    # not monotone: the finest run is the reference; its own error is zero by construction and has no noise,
    # the others' combine both windows
    rows[-1]["K"] = 1.25
    rows[-1]["K_per_period"] = [1.25 + d for d in spread]
    data, _ = ba.assemble(ba.QUICK, True, rows, [])
    assert data["rows"][-1]["K_error"] == 0 and data["rows"][-1]["K_error_noise"] is None
    assert [r["K_error_noise"] for r in data["rows"][:-1]] == pytest.approx([2 * math.sqrt(2) * se] * 3)


def test_an_sph_row_from_a_run_cache_is_dated_when_its_run_finished(tmp_path: Path, monkeypatch) -> None:
    run_dir = tmp_path / "sph-0123"
    run_dir.mkdir()
    (run_dir / "summary.json").write_text(json.dumps({"particles": 7752, "steps": 77513, "threads": 1}))
    finished = 1_798_000_000  # 2026-12-23 ...: before the stage starts
    os.utime(run_dir / "summary.json", (finished, finished))
    monkeypatch.setattr(ba, "run_case", lambda spec, out, **kw: [{"model": "sph", "dp": spec.dp, "run_dir": str(run_dir)}])
    stage = next(s for s in ba.plan_stages(ba.QUICK) if s.group == "coupled")
    row = ba._run_stage(stage, tmp_path / "runs", 2)
    assert row["particle_steps"] == 7752 * 77513 and row["variant"] == "coupled"
    assert row["run_threads"] == 1  # the run's own count (a study's, say), whatever the bench's
    assert row["measured_at"] == datetime.fromtimestamp(finished, timezone.utc).isoformat(timespec="seconds")
    # a run that finishes during the stage is the stage's own measurement: dated by the bench, as any row
    os.utime(run_dir / "summary.json")
    monkeypatch.setattr(ba, "datetime", types.SimpleNamespace(now=lambda tz: datetime.fromtimestamp(finished, tz),
                                                              fromtimestamp=datetime.fromtimestamp))
    assert "measured_at" not in ba._run_stage(stage, tmp_path / "runs", 2)


def test_a_row_whose_run_had_another_thread_count_says_so(tmp_path: Path, monkeypatch, capsys) -> None:
    """A coupled stage's run can come from the run cache (a study's run of the same case, on 1 thread): its row
    keeps the bench's key and thread count, and says the count its wall time is of, on the terminal and the page."""
    def run_stage(stage: ba.Stage, runs: Path, threads) -> dict:
        return {**_stood_in_row(stage), **({"run_threads": 1} if stage.group == "coupled" else {})}

    _stand_in_for_the_stages(monkeypatch, run_stage)
    ba.run_bench_accuracy(tmp_path, quick=True, threads=2, runs=tmp_path / "runs")
    rows = json.loads((tmp_path / "accuracy.json").read_text())["rows"]
    coupled = [r for r in rows if r["variant"] == "coupled"]
    assert coupled and all(r["threads"] == 2 and r["run_threads"] == 1 for r in coupled)
    assert all("run_threads" not in r for r in rows if r["variant"] != "coupled")
    out = capsys.readouterr().out
    assert f"stage 1/{len(ba.plan_stages(ba.QUICK))} {coupled[0]['stage']}" in out
    assert "measured on 1 thread(s), not 2: its wall time is that run's" in out
    page = (tmp_path / "accuracy" / "report.md").read_text()
    assert "on another thread count than the bench's 2" in page and f"{coupled[0]['stage']} (1)" in page
