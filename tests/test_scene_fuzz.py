"""Fuzzing the SPH scene reader: over a thousand seeded mutants of the repository's scenes through `sph check`.

Each mutant (tests/scene_fuzz.py: wrong types, missing and misspelt keys, extreme values, truncated and
junk files, broken polygons, gauges outside the domain, absurd resolutions, bad coupling and series files,
bad --set overrides) must end in one of two ways, within the time limit and without a signal:
- exit 0, a valid scene, with its particle count (and never for a mutant that cannot be valid);
- exit 2 with ONE line `sph: scene error: FILE: KEY: what is wrong; what would be valid`, naming the key
  the mutation touched (or file:line:column for a TOML syntax error).
The counts (valid, errors, per operator) are printed and written to scene_fuzz_summary.json in the
test's tmp folder.
"""
from __future__ import annotations

import json
import os
import re
import resource
import subprocess
import threading
import time
from collections import Counter
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

from scene_fuzz import Mutant, make_mutants

TIMEOUT_S = 10           # wall seconds a check may take before it counts as a hang
CPU_LIMIT_S = 3          # CPU seconds and memory a check may use: scenes that would take more are refused
RSS_LIMIT_MB = 1024
WORKERS = 4              # checks at a time (most take milliseconds, the start-up dominates)
MEMORY_LIMIT = 3 << 30   # an absurd scene must be refused, not allocated
SEED = int(os.environ.get("SCENE_FUZZ_SEED", "9"))  # another seed explores other mutants
HINT = re.compile(r"valid|expected|must|missing|needs|limit|cannot|outside|beyond|below|unknown|not |no |at least|"
                  r"differs|inconsistent|increase|crosses|cross|encloses|thinner|exceed|bracket|used by")


def _limits() -> None:
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY_LIMIT, MEMORY_LIMIT))
    resource.setrlimit(resource.RLIMIT_CORE, (0, 0))


def run_check(sph: Path, work: Path, i: int, m: Mutant) -> dict:
    """`sph check` on one mutant, with its exit status, output, CPU seconds and peak memory (os.wait4)."""
    path = work / f"m{i:04d}.toml"
    if m.path_kind == "directory":
        path.mkdir(exist_ok=True)
    elif m.path_kind == "file":
        path.write_bytes(m.text)
    env = dict(os.environ, OMP_NUM_THREADS="1")
    out_path, err_path = work / f"m{i:04d}.out", work / f"m{i:04d}.err"
    start = time.monotonic()
    with open(out_path, "wb") as out, open(err_path, "wb") as err:
        proc = subprocess.Popen([str(sph), "check", str(path), *m.args], stdout=out, stderr=err, env=env,
                                preexec_fn=_limits, cwd=work)
        timer = threading.Timer(TIMEOUT_S, proc.kill)
        timer.start()
        _, status, usage = os.wait4(proc.pid, 0)
        timed_out = not timer.is_alive()
        timer.cancel()
        proc.returncode = os.waitstatus_to_exitcode(status)  # reaped here: keep Popen from waiting again
    return {"mutant": m, "path": str(path), "rc": None if timed_out else proc.returncode,
            "out": out_path.read_text(errors="replace"), "err": err_path.read_text(errors="replace"),
            "wall_s": time.monotonic() - start, "cpu_s": usage.ru_utime + usage.ru_stime, "rss_mb": usage.ru_maxrss / 1024}


def judge(r: dict) -> str | None:
    """None if the outcome is acceptable, else what is wrong with it."""
    m: Mutant = r["mutant"]
    rc, err = r["rc"], r["err"]
    if rc is None:
        return f"hang: no result in {TIMEOUT_S} s"
    if rc < 0:
        return f"crash: killed by signal {-rc}; stderr: {err[-500:]!r}"
    lines = [ln for ln in err.splitlines() if not ln.startswith("sph: warning: ")]
    if m.usage:  # a command-line mistake: the usage code 1, the mistake first, then the usage text
        if rc != 1 or not lines or not lines[0].startswith("sph: ") or not any(n in lines[0] for n in m.names):
            return f"expected the usage error (exit 1) naming {m.names}: exit {rc}, {err[:300]!r}"
        return None
    if rc == 0:
        if m.must_fail:
            return "accepted a scene that cannot be valid: " + r["out"].strip()[:300]
        if ": ok: " not in r["out"]:
            return f"exit 0 without the ok line: {r['out'][:300]!r}"
        return None
    if rc != 2:
        return f"exit {rc} (not the scene-error code 2): {err[-600:]!r}"
    if len(lines) != 1:
        return f"{len(lines)} lines on stderr, expected one message: {err[:800]!r}"
    msg = lines[0]
    if not msg.startswith("sph: scene error: "):
        return f"not a scene error line: {msg[:300]!r}"
    if len(msg) > 2000:
        return f"message of {len(msg)} characters"
    if r["path"] not in msg:
        return f"message does not name the file {r['path']}: {msg[:300]!r}"
    if "not valid TOML" in msg:
        if not re.search(re.escape(r["path"]) + r":\d+:\d+: not valid TOML: \S", msg):
            return f"TOML error without file:line:column: {msg[:300]!r}"
        if not m.parse:
            return f"a TOML writer's output rejected as TOML: {msg[:300]!r}"
        return None
    if m.names and not any(n in msg for n in m.names):
        return f"message does not name {' or '.join(m.names)}: {msg[:400]!r}"
    if not HINT.search(msg.split(r["path"], 1)[1]):
        return f"message does not say what would be valid: {msg[:400]!r}"
    return None


@pytest.fixture(scope="module")
def fuzz_work(tmp_path_factory):
    work = tmp_path_factory.mktemp("scene_fuzz")
    return work, make_mutants(work, SEED)


@pytest.fixture(scope="module")
def fuzz_results(sph_bin, fuzz_work):
    work, mutants = fuzz_work
    start = time.monotonic()
    with ThreadPoolExecutor(max_workers=WORKERS) as pool:
        results = list(pool.map(lambda im: run_check(sph_bin, work, *im), enumerate(mutants)))
    wall = time.monotonic() - start
    for r in results:
        r["problem"] = judge(r)
    by_op: dict[str, Counter] = {}
    outcome = lambda r: {0: "valid", 2: "error"}.get(r["rc"], "usage" if r["mutant"].usage and r["rc"] == 1 else "other")
    for r in results:
        by_op.setdefault(r["mutant"].op, Counter())[outcome(r)] += 1
    total = Counter(outcome(r) for r in results)
    summary = {"seed": SEED, "mutants": len(results), "valid": total["valid"], "errors": total["error"],
               "usage_errors": total["usage"], "other": total["other"],
               "problems": sum(r["problem"] is not None for r in results), "wall_s": round(wall, 1),
               "cpu_s": round(sum(r["cpu_s"] for r in results), 1),
               "max_cpu_s": round(max(r["cpu_s"] for r in results), 2),
               "max_rss_mb": round(max(r["rss_mb"] for r in results)),
               "by_operator": {op: dict(c) for op, c in sorted(by_op.items())},
               "failures": [{"mutant": r["mutant"].name, "key": r["mutant"].key, "rc": r["rc"], "problem": r["problem"],
                             "file": r["path"]} for r in results if r["problem"]]}
    (work / "scene_fuzz_summary.json").write_text(json.dumps(summary, indent=1))
    print(f"\nscene fuzz: {summary['mutants']} mutants, {summary['valid']} valid, {summary['errors']} scene errors, "
          f"{summary['usage_errors']} usage errors, {summary['other']} other, {summary['problems']} problems in "
          f"{summary['wall_s']} s ({summary['cpu_s']} s CPU; at most {summary['max_cpu_s']} s and {summary['max_rss_mb']} MB "
          f"a check); "
          f"summary {work / 'scene_fuzz_summary.json'}")
    return results, summary


def test_mutants_are_many_and_deterministic(fuzz_work, tmp_path):
    a, b = fuzz_work[1], make_mutants(tmp_path, SEED)
    assert len(a) >= 1000
    assert [(m.name, m.text, m.args) for m in a] == [(m.name, m.text, m.args) for m in b]
    ops = Counter(m.op for m in a)
    for op in ("wrong_type", "missing", "unknown", "extreme", "truncate", "polygon", "outside", "absurd"):
        assert ops[op] >= 20, ops


def test_every_mutant_is_valid_or_one_clear_error(fuzz_results):
    results, summary = fuzz_results
    bad = [r for r in results if r["problem"]]
    report = "\n".join(f"{r['mutant'].name} [{r['mutant'].key}] {r['path']}: {r['problem']}" for r in bad[:40])
    assert not bad, f"{len(bad)} of {len(results)} mutants misbehaved:\n{report}"
    assert summary["valid"] > 50 and summary["errors"] > 500   # the mutator reaches both outcomes


def test_checks_stay_cheap(fuzz_results):
    """Valid but absurd scenes (10^12 particles, a wall 10^18 m long) are refused before the work: no check
    of any mutant takes seconds of CPU or a GB of memory."""
    results, summary = fuzz_results
    slow = sorted(results, key=lambda r: -r["cpu_s"])[:5]
    assert summary["max_cpu_s"] < CPU_LIMIT_S, [(r["mutant"].name, round(r["cpu_s"], 2)) for r in slow]
    big = sorted(results, key=lambda r: -r["rss_mb"])[:5]
    assert summary["max_rss_mb"] < RSS_LIMIT_MB, [(r["mutant"].name, round(r["rss_mb"])) for r in big]
