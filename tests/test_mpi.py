"""The SPH solver across MPI ranks (issue 8): 2-rank runs against the 1-rank run of the same scene, a
checkpoint written on 2 ranks restarted on 1 and on 2, and a stability stop on every rank together.

Tolerances. The physics runs in float32; on 2 ranks the per-particle pair sums visit the same neighbours
in another order (ghosts first, migrated particles last in their cells), so results differ from the
1-rank run by round-off that the weakly compressible dynamics then amplifies step by step. Over the
short spans compared here the measured differences are about 2e-8 m (surge front), 3e-7 m (positions)
and 2e-5 m/s (velocities) for the dam break, and below 1e-5 m for the flume's elevations; the
tolerances below sit one to two orders of magnitude above them and orders of magnitude below what a
missing halo, a double-counted ghost or a lost migration produces (errors of order dp and of the
velocity itself). Particle counts, step counts and sample times must agree exactly or to round-off.
"""
from __future__ import annotations

import json
import os
import shutil
import subprocess
from pathlib import Path

import h5py
import numpy as np
import pytest

from workflows import REPO_ROOT
from workflows.sph_run import run_sph
from workflows.toolchain import find_mpi, find_sph

SCENES = REPO_ROOT / "scenes"


def _mpi_skip_reason() -> str | None:
    if not (shutil.which("mpirun") or shutil.which("mpiexec")):
        return "mpirun not found (apt-get install openmpi-bin libopenmpi-dev, or `make setup`)"
    try:
        version = subprocess.run([str(find_sph()), "--version"], capture_output=True, text=True).stdout
    except Exception as exc:  # noqa: BLE001 - the sph fixture elsewhere reports a missing build
        return f"sph not runnable: {exc}"
    if "(MPI)" not in version:
        return "sph was built without MPI (SPH_WITH_MPI=OFF)"
    return None


pytestmark = pytest.mark.skipif(_mpi_skip_reason() is not None, reason=str(_mpi_skip_reason()))

DAM = ["resolution.dp=0.02", "time.end=0.1", "output.snapshot_interval=0"]  # 2,318 particles, 1,219 steps
FLUME = ["resolution.dp=1.0", "time.end=10"]  # 3,678 particles, 3,835 steps: the wave front passes 0.5 L


def sph_mpi(ranks: int, *args: str) -> subprocess.CompletedProcess:
    """`mpirun -np ranks sph ...`, one thread per rank, oversubscribed (a 2-core machine may be busy)."""
    cmd = find_mpi().command(ranks, [str(find_sph()), *args, "--threads", "1", "--no-progress"], oversubscribe=True)
    return subprocess.run(cmd, capture_output=True, text=True, env={**os.environ, "OMP_NUM_THREADS": "1"})


def summary(out: Path) -> dict:
    return json.loads((out / "summary.json").read_text())


def final_particles(out: Path) -> dict[str, np.ndarray]:
    snaps = sorted((out / "particles").glob("snap_*.h5"))
    with h5py.File(snaps[-1]) as f:
        order = np.argsort(f["id"][:])
        return {k: f[k][:][order] for k in ("id", "x", "z", "vx", "vz", "rho")}


def gauges(out: Path) -> dict[str, dict[str, np.ndarray]]:
    with h5py.File(out / "gauges.h5") as f:
        return {g: {k: f[g][k][:] for k in f[g]} for g in f}


@pytest.fixture(scope="module")
def dam(tmp_path_factory) -> dict[str, Path]:
    root = tmp_path_factory.mktemp("mpi_dam")
    one, two = root / "one", root / "two"
    run_sph(SCENES / "dam_break.toml", one, DAM, threads=1, ranks=1)
    # The 2-rank run goes through the workflows' launcher, as `SPH_RANKS=2 make ...` would; re-cut often.
    os.environ["SPH_RANKS"] = "2"
    try:
        run_sph(SCENES / "dam_break.toml", two, DAM, threads=1, extra_args=["--rebalance-every", "50"])
    finally:
        del os.environ["SPH_RANKS"]
    return {"one": one, "two": two}


def test_dam_break_on_two_ranks_matches_one_rank(dam: dict[str, Path]) -> None:
    s1, s2 = summary(dam["one"]), summary(dam["two"])
    assert s1["ranks"] == 1 and s2["ranks"] == 2
    assert s2["status"] == "ok"
    for key in ("particles", "fluid_particles", "boundary_particles", "steps", "particles_lost"):
        assert s2[key] == s1[key], key
    assert s2["mass_error"] == pytest.approx(s1["mass_error"], abs=1e-12)
    # Reduced over ranks every step: the largest speed of the run, not only the last step's.
    assert s1["max_speed"] >= s1["final_max_speed"] * (1 - 1e-6) > 0  # float speeds against doubles
    assert s2["max_speed"] == pytest.approx(s1["max_speed"], rel=1e-4)
    mpi = s2["mpi"]
    assert mpi["rebalances"] >= 10 and mpi["migrated"] > 0 and mpi["mean_ghosts_per_rank"] > 0
    assert 0 < mpi["slab_cuts"][1] < mpi["slab_cuts"][2]
    g1, g2 = gauges(dam["one"])["surge_front"], gauges(dam["two"])["surge_front"]
    assert len(g1["t"]) == len(g2["t"]) == 21
    np.testing.assert_allclose(g2["t"], g1["t"], rtol=0, atol=1e-7)  # s; dt is about 8e-5 s
    np.testing.assert_allclose(g2["value"], g1["value"], rtol=0, atol=1e-6)  # m; measured 2e-8
    p1, p2 = final_particles(dam["one"]), final_particles(dam["two"])
    np.testing.assert_array_equal(p2["id"], p1["id"])
    for k, tol in (("x", 1e-5), ("z", 1e-5), ("vx", 1e-3), ("vz", 1e-3), ("rho", 0.05)):  # m, m/s, kg/m^3
        assert np.abs(p2[k] - p1[k]).max() < tol, (k, np.abs(p2[k] - p1[k]).max())
    # The slab boundary cuts the water column: particles did cross it and the front moved.
    assert p1["x"].max() > 0.55


def test_checkpoint_on_two_ranks_restarts_on_one_and_on_two(dam: dict[str, Path], tmp_path: Path) -> None:
    a, b = tmp_path / "to_one", tmp_path / "to_two"
    args = ["run", str(SCENES / "dam_break.toml"), *sum((["--set", o] for o in DAM), []), "--rebalance-every", "50"]
    for out in (a, b):
        proc = sph_mpi(2, *args, "--out", str(out), "--max-steps", "600")
        assert proc.returncode == 4, proc.stderr[-2000:]
    with h5py.File(a / "checkpoint.h5") as f:
        ids = f["particles/field_09"][:]  # the id field: one file, global id order, whatever the rank count
        assert f.attrs["ranks"] == 2 and np.all(np.diff(ids.astype(np.int64)) > 0)
    shutil.copy(a / "checkpoint.h5", tmp_path / "written_on_2.h5")
    # ... continued on 1 rank: consistent with the 1-rank run from the start, to round-off.
    proc = subprocess.run([str(find_sph()), *args, "--out", str(a), "--restart", "--threads", "1", "--no-progress"],
                          capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr[-2000:]
    s = summary(a)
    assert s["ranks"] == 1 and s["restarts"] == 1 and s["status"] == "ok"
    assert s["steps"] == summary(dam["one"])["steps"] and s["particles"] == summary(dam["one"])["particles"]
    g1, ga = gauges(dam["one"])["surge_front"], gauges(a)["surge_front"]
    np.testing.assert_allclose(ga["value"], g1["value"], rtol=0, atol=1e-6)
    p1, pa = final_particles(dam["one"]), final_particles(a)
    for k, tol in (("x", 1e-5), ("z", 1e-5), ("vx", 1e-3), ("vz", 1e-3)):
        assert np.abs(pa[k] - p1[k]).max() < tol, (k, np.abs(pa[k] - p1[k]).max())
    # ... continued on 2 ranks: the stored slab cuts are reused and the run continues bit for bit.
    proc = sph_mpi(2, *args, "--out", str(b), "--restart")
    assert proc.returncode == 0, proc.stderr[-2000:]
    p2, pb = final_particles(dam["two"]), final_particles(b)
    for k in p2:
        np.testing.assert_array_equal(pb[k], p2[k])
    np.testing.assert_array_equal(gauges(b)["surge_front"]["value"], gauges(dam["two"])["surge_front"]["value"])


@pytest.mark.parametrize("diffusion, boundary, correction", [("none", "dbc", "none"), ("antuono2010", "dbc", "none"),
                                                            ("antuono2010", "adami2012", "none"),
                                                            ("antuono2010", "dbc", "bonet_lok1999")])
def test_wave_flume_on_two_ranks_matches_one_rank(tmp_path: Path, diffusion: str, boundary: str, correction: str) -> None:
    # The piston's absorption gauge is read on the rank owning its x and shared, so every rank moves
    # the paddle alike; the elevation gauges are read on their owners. Antuono's delta-SPH reads the
    # renormalised density gradient of ghosts, Adami's wall pressure the walls' density and the gradient
    # correction the ghosts' matrices B, which their owners compute and send (a ghost's own neighbourhood is
    # cut at the halo's rim).
    one, two = tmp_path / "one", tmp_path / "two"
    args = [*FLUME, f"physics.density_diffusion={diffusion}", f"physics.boundary={boundary}",
            f"physics.gradient_correction={correction}"]
    run_sph(SCENES / "wave_flume.toml", one, args, threads=1, ranks=1)
    run_sph(SCENES / "wave_flume.toml", two, args, threads=1, ranks=2)
    s1, s2 = summary(one), summary(two)
    assert s2["ranks"] == 2 and s2["status"] == "ok"
    for key in ("particles", "steps", "particles_lost"):
        assert s2[key] == s1[key], key
    g1, g2 = gauges(one), gauges(two)
    assert set(g1) == set(g2)
    for name, a in g1.items():
        b = g2[name]
        assert len(a["t"]) == len(b["t"]) > 100, name
        np.testing.assert_allclose(b["t"], a["t"], rtol=0, atol=1e-6)
        np.testing.assert_allclose(b["value"], a["value"], rtol=0, atol=1e-4, err_msg=name)  # m; measured < 1e-5
    paddle1, paddle2 = g1["paddle"], g2["paddle"]
    np.testing.assert_allclose(paddle2["velocity"], paddle1["velocity"], rtol=0, atol=1e-4)
    np.testing.assert_allclose(paddle2["eta_gauge"], paddle1["eta_gauge"], rtol=0, atol=1e-4)
    # The wave has reached the first gauge (so the comparison is not of still water only).
    assert np.abs(g1["eta_0.5L"]["value"]).max() > 0.05
    assert np.abs(paddle1["value"]).max() > 0.1


# A tank with a submerged two-sided shelf three particles thick across its middle (the slab cut falls on it)
# and the water 0.4 m higher on the left, which breaks over the shelf. With adami2012 every particle of the
# shelf acts on each side with that side's pressure; its owner computes both and sends them to the
# neighbour's ghosts, whose own neighbourhood is cut at the halo's rim. Measured against 1 rank: 1.5e-6 m,
# 1.2e-4 m/s; with no wall pressure sent to the ghosts 2.8e-5 m (fails). Not sending the second value alone
# stays within the tolerances (2.6e-6 m, 1.8e-4 m/s): eq. 27 is normalised, so a ghost's value from the part
# of its neighbourhood it has is close to its owner's.
SHELF_TANK = """
[domain]
min = [-0.2, -0.2]
max = [2.2, 1.5]
[resolution]
dp = 0.02
h_factor = 1.7
[physics]
kernel = "wendland_c2"
viscosity = "artificial"
density_diffusion = "antuono2010"
boundary = "adami2012"
c0_coef = 10
expected_speed = 2.8  # sqrt(2 g 0.4 m): the head difference
[time]
end = 0.2
[output]
snapshot_interval = 0
[[fluid]]
min = [0.0, 0.0]
max = [1.0, 1.0]
[[fluid]]
min = [1.0, 0.0]
max = [2.0, 0.6]
[[wall]]
name = "tank"
shape = "tank"
min = [0.0, 0.0]
max = [2.0, 1.4]
[[wall]]
name = "shelf"
min = [0.5, 0.47]
max = [1.5, 0.53]
two_sided = true
"""


def test_two_sided_wall_on_two_ranks_matches_one_rank(tmp_path: Path) -> None:
    scene = tmp_path / "shelf_tank.toml"
    scene.write_text(SHELF_TANK)
    one, two = tmp_path / "one", tmp_path / "two"
    run_sph(scene, one, threads=1, ranks=1)
    run_sph(scene, two, threads=1, ranks=2)
    s1, s2 = summary(one), summary(two)
    assert s2["ranks"] == 2 and s2["status"] == "ok" and s2["steps"] == s1["steps"]
    x_cut = -0.2 + s2["mpi"]["slab_cuts"][1] * 2 * 1.7 * 0.02  # a cell column's edge (cells 2h wide)
    assert 0.6 < x_cut < 1.4, x_cut
    p1, p2 = final_particles(one), final_particles(two)
    np.testing.assert_array_equal(p2["id"], p1["id"])
    for k, tol in (("x", 1e-5), ("z", 1e-5), ("vx", 1e-3), ("vz", 1e-3), ("rho", 0.05)):  # m, m/s, kg/m^3
        assert np.abs(p2[k] - p1[k]).max() < tol, (k, np.abs(p2[k] - p1[k]).max())
    # the water runs over the shelf at the cut (so the comparison is not of still water)
    over = (np.abs(p1["x"] - x_cut) < 0.1) & (p1["z"] > 0.55) & (p1["z"] < 0.9)
    assert over.any() and p1["vx"][over].mean() > 0.02, p1["vx"][over].mean()


def test_stability_stop_is_the_same_on_every_rank(tmp_path: Path) -> None:
    args = ["run", str(SCENES / "dam_break.toml"), "--set", "resolution.dp=0.04",
            "--set", "physics.density_band=[999.5, 1030.0]"]
    proc1 = subprocess.run([str(find_sph()), *args, "--out", str(tmp_path / "one"), "--threads", "1", "--no-progress"],
                           capture_output=True, text=True)
    proc2 = sph_mpi(2, *args, "--out", str(tmp_path / "two"))
    assert proc1.returncode == 3 and proc2.returncode == 3, proc2.stderr[-2000:]
    s1, s2 = summary(tmp_path / "one"), summary(tmp_path / "two")
    assert s2["status"].startswith("unstable: density outside the band")
    # Same step, same particle: the first bad one in the global cell order (printed values may differ
    # in the last digit).
    assert s2["status"].split(" at (")[0] == s1["status"].split(" at (")[0]
    assert s2["steps"] == s1["steps"]
    assert proc2.stderr.count("sph: unstable") == 1  # said once, by rank 0
