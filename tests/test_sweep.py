"""The study sweep's bookkeeping: every finished case is kept the moment it finishes (local pool, SLURM array
task, MPI rank), an interrupted sweep runs only what it lacks, the ranks of an MPI sweep share the cases, and a
full study's record (validation/studies/) carries its finished rows to a sweep on a fresh machine while their code
is that of now.

The chamber runs themselves are replaced by a stand-in that records its calls (each takes minutes for real;
tests/test_owc_study.py runs a real one end to end): what is under test here is which cases run, where their
rows go and what a resumed sweep reads back.
"""
from __future__ import annotations

import json
import multiprocessing
import os
import shutil
import subprocess
import sys
import textwrap
from dataclasses import asdict
from pathlib import Path

import pytest

from workflows import REPO_ROOT, studies
from workflows.owc_rans import OWCRansError

QUICK_CASES = len(studies.study_cases("resonance", quick=True).cases)


def stand_in(calls: Path, fail_period: float | None = None, stop_period: float | None = None,
             rans_fail_period: float | None = None):
    """A run_case that appends the case's period to `calls` and returns one finished row per model."""
    def run_case(spec, out_dir, progress=True, threads=None, models=("sph", "rans"), rans_ranks=1):
        with calls.open("a") as f:
            f.write(f"{spec.period} {os.getpid()} {rans_ranks}\n")
        if spec.period == stop_period:
            raise KeyboardInterrupt  # the sweep is stopped while this case runs
        if spec.period == fail_period:
            raise RuntimeError("interFoam diverged")
        if spec.period == rans_fail_period and "rans" in models:
            raise OWCRansError("interFoam diverged: its time step collapsed")  # after the SPH stage, as run_case runs
        Path(out_dir).mkdir(parents=True, exist_ok=True)
        return [{"model": m, "T": spec.period, "H": spec.height, "status": "ok", "K": 1.0 + spec.period / 100,
                 "phi_deg": 90.0, "run_dir": str(out_dir), "spec": asdict(spec)} for m in models]
    return run_case


@pytest.fixture
def sweep(monkeypatch, tmp_path):
    """(calls file, results.json path); the report is not drawn (it needs real series)."""
    calls = tmp_path / "calls.txt"
    calls.touch()
    monkeypatch.setattr(studies, "report", lambda study, out, rows: out / "index.html")
    return calls, tmp_path / "study" / "results.json"


def periods_run(calls: Path) -> list[float]:
    return [float(line.split()[0]) for line in calls.read_text().splitlines()]


def rows_of(results: Path) -> dict[tuple[str, float], dict]:
    return {(r["model"], r["T"]): r for r in json.loads(results.read_text())["cases"]}


def test_an_interrupted_sweep_keeps_finished_cases_and_runs_only_the_rest(sweep, monkeypatch):
    calls, results = sweep
    out = results.parent
    periods = [c.period for c in studies.study_cases("resonance", quick=True).cases]
    monkeypatch.setattr(studies, "run_case", stand_in(calls, stop_period=periods[1]))
    with pytest.raises(KeyboardInterrupt):
        studies.run_study("resonance", out, quick=True, jobs=1)
    assert periods_run(calls) == periods[:2]
    assert set(rows_of(results)) == {("sph", periods[0]), ("rans", periods[0])}  # the first case, kept at once
    assert (studies._case_dir(out, studies.study_cases("resonance", quick=True).cases[0]) / studies.ROWS_FILE).is_file()

    calls.write_text("")
    monkeypatch.setattr(studies, "run_case", stand_in(calls, fail_period=periods[2]))
    assert studies.run_study("resonance", out, quick=True, jobs=1) == out / "index.html"
    assert periods_run(calls) == periods[1:]  # not the finished first case
    rows = rows_of(results)
    assert len(rows) == 2 * QUICK_CASES
    failed = rows[("rans", periods[2])]
    assert failed["status"] == "failed: interFoam diverged" and "run_dir" in failed and "traceback" in failed

    calls.write_text("")
    monkeypatch.setattr(studies, "run_case", stand_in(calls))
    # a case folder of an earlier definition of the study (another analysis window) is not one of its cases
    old = studies.study_cases("resonance", quick=True).cases[0]
    old = studies.spec_with(old, analysis_periods=old.analysis_periods + 1)
    foreign = out / "cases" / "earlier" / studies.ROWS_FILE
    foreign.parent.mkdir(parents=True)
    foreign.write_text(json.dumps({"cases": stand_in(calls)(old, foreign.parent)}))
    calls.write_text("")
    studies.run_study("resonance", out, quick=True, jobs=1)
    assert periods_run(calls) == [periods[2]]  # a failed case runs again, the finished ones do not
    assert all(r["status"] == "ok" for r in rows_of(results).values())
    assert len(json.loads(results.read_text())["cases"]) == 2 * QUICK_CASES  # and the earlier one is left out


FULL_CASES = len(studies.study_cases("resonance", quick=False).cases)


def test_a_full_study_is_assembled_from_its_record_across_machines(sweep, monkeypatch, tmp_path):
    calls, _ = sweep
    monkeypatch.setattr(studies, "RECORD", tmp_path / "record")
    record = tmp_path / "record" / "resonance.json"
    periods = [c.period for c in studies.study_cases("resonance", quick=False).cases]
    monkeypatch.setattr(studies, "run_case", stand_in(calls, stop_period=periods[2]))
    with pytest.raises(KeyboardInterrupt):  # a session ends during the third case
        studies.run_study("resonance", tmp_path / "first", jobs=1)
    assert {(m, T) for m, T in rows_of(record)} == {(m, T) for T in periods[:2] for m in ("sph", "rans")}
    assert all(r["key"] and r["commit"] for r in rows_of(record).values())

    # the next session, on a machine without the first's run folders: only the rest runs
    calls.write_text("")
    monkeypatch.setattr(studies, "run_case", stand_in(calls))
    out = tmp_path / "second"
    studies.run_study("resonance", out, jobs=1)
    assert periods_run(calls) == periods[2:]
    assert len(rows_of(out / "results.json")) == len(rows_of(record)) == 2 * FULL_CASES
    assert rows_of(out / "results.json")[("sph", periods[0])]["run_dir"].startswith(str(tmp_path / "first"))

    # the SPH solver's sources changed: every case has an SPH row, so every case runs again, and the record's
    # rows are replaced, not added to
    code = studies.chamber_code_digests()
    monkeypatch.setattr(studies, "chamber_code_digests", lambda: (code[0], "another solver"))
    calls.write_text("")
    studies.run_study("resonance", tmp_path / "third", jobs=1)
    assert periods_run(calls) == periods
    assert len(rows_of(record)) == 2 * FULL_CASES
    # a SLURM array task adds its case to the record too
    monkeypatch.setattr(studies, "chamber_code_digests", lambda: (code[0], "a third solver"))
    studies.run_single("resonance", tmp_path / "array", False, 0, threads=1)
    fresh = {k for k in rows_of(record) if k[1] == periods[0]}
    assert all(rows_of(record)[k]["key"] == studies.row_key(k[0], studies.study_cases("resonance", False).cases[0],
                                                             studies.find_openfoam().version, (code[0], "a third solver"))
               for k in fresh)


def test_a_row_recorded_before_a_spec_field_was_added_is_replaced_not_kept_beside(sweep, monkeypatch, tmp_path):
    calls, _ = sweep
    monkeypatch.setattr(studies, "RECORD", tmp_path / "record")
    record = tmp_path / "record" / "resonance.json"
    monkeypatch.setattr(studies, "run_case", stand_in(calls))
    studies.run_study("resonance", tmp_path / "first", jobs=1)
    old = json.loads(record.read_text())
    for r in old["cases"]:  # as written before ChamberSpec had the field, by code whose digest was another
        del r["spec"]["rans_flume_wavelengths"]
        r["key"] = "from older code"
    record.write_text(json.dumps(old))
    calls.write_text("")
    studies.run_study("resonance", tmp_path / "second", jobs=1)
    assert len(periods_run(calls)) == FULL_CASES
    cases = json.loads(record.read_text())["cases"]
    assert len(cases) == 2 * FULL_CASES and all(r["key"] != "from older code" for r in cases)


def _record_two_periods(calls: Path, monkeypatch, tmp_path) -> list[float]:
    """A full resonance study stopped during its third case: the record holds the first two; the periods."""
    monkeypatch.setattr(studies, "RECORD", tmp_path / "record")
    periods = [c.period for c in studies.study_cases("resonance", quick=False).cases]
    monkeypatch.setattr(studies, "run_case", stand_in(calls, stop_period=periods[2]))
    with pytest.raises(KeyboardInterrupt):
        studies.run_study("resonance", tmp_path / "first", jobs=1)
    calls.write_text("")
    return periods


def test_a_record_only_study_runs_no_case_and_reports_what_the_record_has(sweep, monkeypatch, tmp_path):
    calls, _ = sweep
    periods = _record_two_periods(calls, monkeypatch, tmp_path)
    record = tmp_path / "record" / "resonance.json"
    data = json.loads(record.read_text())
    data["cases"].reverse()  # rows recorded in another order, as sessions add them
    record.write_text(json.dumps(data))
    out = tmp_path / "assessed"
    studies.run_study("resonance", out, jobs=1, record_only=True)
    assert periods_run(calls) == []
    cases = json.loads((out / "results.json").read_text())["cases"]
    assert [(r["T"], r["model"]) for r in cases] == [(T, m) for T in periods[:2] for m in ("sph", "rans")]


def test_a_record_only_study_reports_rows_of_other_code_flagged_stale(sweep, monkeypatch, tmp_path):
    """The record outlives the run folders: after a code change a record-only study still reports its rows, each
    flagged stale with its commit, where no row of now stands; a study run reruns them and the flag goes."""
    calls, _ = sweep
    periods = _record_two_periods(calls, monkeypatch, tmp_path)
    code = studies.chamber_code_digests()
    monkeypatch.setattr(studies, "chamber_code_digests", lambda: ("other chamber code", code[1]))
    studies.run_study("resonance", tmp_path / "assessed", jobs=1, record_only=True)
    assert periods_run(calls) == []
    cases = rows_of(tmp_path / "assessed" / "results.json")
    assert set(cases) == {(m, T) for T in periods[:2] for m in ("sph", "rans")}
    assert all(r["stale"] and r["commit"] for r in cases.values())
    monkeypatch.setattr(studies, "run_case", stand_in(calls))
    studies.run_study("resonance", tmp_path / "rerun", jobs=1)
    assert periods_run(calls) == periods
    assert not any(r.get("stale") for r in rows_of(tmp_path / "rerun" / "results.json").values())
    assert not any(r.get("stale") for r in rows_of(tmp_path / "record" / "resonance.json").values())


def test_a_failed_row_here_gives_way_to_the_records_finished_one(sweep, monkeypatch, tmp_path):
    calls, _ = sweep
    monkeypatch.setattr(studies, "RECORD", tmp_path / "record")
    periods = [c.period for c in studies.study_cases("resonance", quick=False).cases]
    monkeypatch.setattr(studies, "run_case", stand_in(calls, fail_period=periods[0]))
    out = tmp_path / "here"
    studies.run_study("resonance", out, jobs=1)
    assert rows_of(out / "results.json")[("sph", periods[0])]["status"].startswith("failed")
    assert ("sph", periods[0]) not in rows_of(tmp_path / "record" / "resonance.json")  # only finished rows go there
    # another machine finishes the case and records it; this folder's failed row gives way to it
    monkeypatch.setattr(studies, "run_case", stand_in(calls))
    studies.run_single("resonance", tmp_path / "elsewhere", False, 0, threads=1)
    calls.write_text("")
    studies.run_study("resonance", out, jobs=1)
    assert periods_run(calls) == []
    assert rows_of(out / "results.json")[("sph", periods[0])]["status"] == "ok"


def test_a_quick_study_leaves_the_record_alone(sweep, monkeypatch, tmp_path):
    calls, results = sweep
    monkeypatch.setattr(studies, "RECORD", tmp_path / "record")
    monkeypatch.setattr(studies, "run_case", stand_in(calls))
    studies.run_study("resonance", results.parent, quick=True, jobs=1)
    assert len(rows_of(results)) == 2 * QUICK_CASES and not (tmp_path / "record").exists()


def test_a_damaged_record_is_named_before_any_case_runs(sweep, monkeypatch, tmp_path):
    calls, _ = sweep
    monkeypatch.setattr(studies, "RECORD", tmp_path)
    (tmp_path / "resonance.json").write_text('{"cases": [')
    monkeypatch.setattr(studies, "run_case", stand_in(calls))
    with pytest.raises(ValueError, match=r"resonance.json: not a study record .*move it away"):
        studies.run_study("resonance", tmp_path / "out", jobs=1)
    assert periods_run(calls) == []


@pytest.mark.skipif(multiprocessing.get_start_method() != "fork",
                    reason="the pool's workers see the stand-in only when they are forked from this process")
def test_the_local_pool_keeps_every_case(sweep, monkeypatch):
    calls, results = sweep
    monkeypatch.setattr(studies, "run_case", stand_in(calls))
    studies.run_study("resonance", results.parent, quick=True, jobs=2)
    assert sorted(periods_run(calls)) == sorted(c.period for c in studies.study_cases("resonance", quick=True).cases)
    assert len(rows_of(results)) == 2 * QUICK_CASES


def test_array_tasks_leave_rows_that_the_report_job_collects(sweep, monkeypatch):
    calls, results = sweep
    out = results.parent
    array, report_job = studies.slurm_script("resonance", out, quick=True, threads=4, rans_ranks=2)
    text = array.read_text()
    assert f"#SBATCH --array=0-{QUICK_CASES - 1}" in text and "--case $SLURM_ARRAY_TASK_ID" in text
    assert "#SBATCH --ntasks=2" in text and "#SBATCH --cpus-per-task=4" in text and "--rans-ranks 2" in text
    assert f"--dependency=afterany:$jobid {report_job}" in text
    assert "--case" not in report_job.read_text() and "--rans-ranks 2" in report_job.read_text()

    monkeypatch.setattr(studies, "run_case", stand_in(calls))
    for index in range(QUICK_CASES):  # the array's tasks, each in its own process on a cluster
        studies.run_single("resonance", out, True, index, threads=4, rans_ranks=2)
    assert not results.exists()
    assert {line.split()[2] for line in calls.read_text().splitlines()} == {"2"}
    calls.write_text("")
    studies.run_study("resonance", out, quick=True, jobs=1, rans_ranks=2)  # the report job
    assert periods_run(calls) == []
    assert len(rows_of(results)) == 2 * QUICK_CASES
    with pytest.raises(ValueError, match=f"--case {QUICK_CASES}: the resonance study has cases 0 to {QUICK_CASES - 1}"):
        studies.run_single("resonance", out, True, QUICK_CASES, threads=1)


def test_one_model_of_one_case_runs_alone(sweep, monkeypatch, tmp_path):
    """`sweep STUDY --case N --model M`: a case's one model, into the case folder and the record beside the other's."""
    calls, _ = sweep
    monkeypatch.setattr(studies, "RECORD", tmp_path / "record")
    models = []
    real = stand_in(calls)
    monkeypatch.setattr(studies, "run_case", lambda spec, out_dir, models_=None, **kw: (
        models.append(kw["models"]), real(spec, out_dir, **kw))[1])
    rows = studies.run_single("resonance", tmp_path / "study", False, 1, threads=1, models=("rans",))
    assert models == [("rans",)] and [r["model"] for r in rows] == ["rans"]
    assert set(rows_of(tmp_path / "record" / "resonance.json")) == {("rans", rows[0]["T"])}
    # the resolution study's SPH cases have no RANS model
    with pytest.raises(ValueError, match=r"--model rans: case 0 of the resolution study runs sph"):
        studies.run_single("resolution", tmp_path / "res", False, 0, threads=1, models=("rans",))


MPI_SWEEP = textwrap.dedent("""
    import sys
    from pathlib import Path
    sys.path.insert(0, {tests!r})
    from test_sweep import stand_in
    from workflows import cli, studies
    studies.run_case = stand_in(Path({calls!r}))
    studies.report = lambda study, out, rows: out / "index.html"
    sys.exit(cli.main(["sweep", "resonance", "--quick", "--out", {out!r}]))
""")


@pytest.mark.skipif(shutil.which("mpirun") is None, reason="mpirun not found (make setup installs openmpi-bin)")
def test_mpi_ranks_share_the_cases_and_rank_0_reports(tmp_path):
    from workflows.toolchain import find_mpi
    pytest.importorskip("mpi4py")
    calls, out = tmp_path / "calls.txt", tmp_path / "study"
    calls.touch()
    script = tmp_path / "sweep.py"
    script.write_text(MPI_SWEEP.format(tests=str(Path(__file__).parent), calls=str(calls), out=str(out)))
    cmd = find_mpi().command(2, [sys.executable, str(script)], oversubscribe=True)
    run = subprocess.run(cmd, capture_output=True, text=True, cwd=REPO_ROOT, timeout=300,
                         env={**os.environ, "PYTHONPATH": str(REPO_ROOT)})
    assert run.returncode == 0, run.stdout + run.stderr
    lines = calls.read_text().splitlines()
    assert sorted(float(line.split()[0]) for line in lines) == sorted(
        c.period for c in studies.study_cases("resonance", quick=True).cases)  # each case once
    assert len({line.split()[1] for line in lines}) == 2  # on both ranks
    assert len(rows_of(out / "results.json")) == 2 * QUICK_CASES
    assert run.stdout.count("resonance: ") == 1  # rank 0 alone prints the summary


def test_the_report_names_recorded_rows_whose_run_folders_are_elsewhere(tmp_path):
    study = studies.study_cases("resonance", quick=True)
    rows = [{"model": m, "T": c.period, "H": c.height, "dp": c.dp, "status": "ok", "K": 1.0, "phi_deg": 100.0,
             "phi_out_in_deg": 120.0, "phi_out_in_well_conditioned": True, "cells": 1000, "window": [0.0, 1.0],
             "run_dir": str(tmp_path / "another machine"), "spec": asdict(c)} for c in study.cases for m in ("sph", "rans")]
    page = studies.report(study, tmp_path / "report", rows)  # no series to read: it must not try
    text = (page.parent / "report.md").read_text()
    assert f"{2 * QUICK_CASES} finished row(s) come from the study's record" in text
    assert not list(page.parent.glob("timeseries_*.png")) and (page.parent / "sweep.png").is_file()


def test_a_failed_rans_chamber_keeps_the_cases_sph_row(sweep, monkeypatch, tmp_path):
    calls, results = sweep
    periods = [c.period for c in studies.study_cases("resonance", quick=True).cases]
    monkeypatch.setattr(studies, "run_case", stand_in(calls, rans_fail_period=periods[0]))
    studies.run_study("resonance", results.parent, quick=True, jobs=1)
    rows = rows_of(results)
    assert rows[("sph", periods[0])]["status"] == "ok"  # from the SPH's cached stages, run again alone
    assert rows[("rans", periods[0])]["status"] == "failed: interFoam diverged: its time step collapsed"
    assert periods_run(calls) == [periods[0], periods[0], *periods[1:]]
    # the next sweep runs that case's RANS alone: its SPH row is finished
    models_run = []
    monkeypatch.setattr(studies, "run_case", lambda spec, out_dir, models, **kw: models_run.append(models) or
                        stand_in(calls)(spec, out_dir, models=models, **kw))
    studies.run_study("resonance", results.parent, quick=True, jobs=1)
    assert models_run == [("rans",)] and all(r["status"] == "ok" for r in rows_of(results).values())
