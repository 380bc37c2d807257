"""`make validate`: the full-resolution validation cases, each writing validation/<case>.json and a plot.
Not part of `make test` (which runs the short variants in tests/)."""
from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import h5py
import matplotlib.pyplot as plt
import numpy as np

from . import REPO_ROOT
from .analysis import piston_m1, wavenumber, wrap_phase_deg
from .coupled import write_json
from .provenance import git_commit
from .sph_run import SphResult, interrupted, resume_run, run_inputs, run_sph
from .validation import dam_break, still_tank, wave_flume, wave_reflection

SCENES = REPO_ROOT / "scenes"
RUNS = REPO_ROOT / "runs" / "validation"


class RunInterrupted(Exception):
    """A case's run stopped before its end (Ctrl-C, SIGTERM): nothing to judge yet, and it can continue."""


def run_case(scene: Path, out: Path) -> SphResult:
    """`scene` run into `out`; the finished run of the same scene and solver there is reused, and one cut short
    (Ctrl-C, or killed) continues from its last checkpoint: the full cases run for hours. A run stopped again
    raises RunInterrupted, so that no verdict is drawn from part of it."""
    done, restart = resume_run(out, run_inputs(scene))
    if done is not None:
        print(f"{scene.stem}: reusing the finished run in {out} (same scene and solver)")
        return done
    if restart:
        print(f"{scene.stem}: continuing the run in {out} from its checkpoint")
    result = run_sph(scene, out, extra_args=["--restart"] if restart else [])
    if interrupted(result.summary):
        raise RunInterrupted(f"{scene.stem}: the run in {out} stopped before its end ({result.summary['status']}); "
                             f"`make validate CASES={scene.stem}` continues it from its checkpoint")
    return result


def validate_dam_break(out: Path) -> bool:
    run = run_case(SCENES / "dam_break.toml", RUNS / "dam_break")
    cmp = dam_break.compare(run.out_dir / "gauges.h5", a=0.5)
    passed = run.ok and cmp.mean_relative_error <= 0.10 and cmp.ahead_of_ritter_by <= 0
    result = {"case": "dam_break", "criteria": "mean |error| of x_front/a <= 10 % over 0.5 <= T* <= 3; never ahead of Ritter",
              "passed": passed, "comparison": cmp.__dict__, "summary": run.summary}
    write_json(out / "dam_break.json", result)
    with h5py.File(run.out_dir / "gauges.h5") as f:
        t, x = f["surge_front/t"][:], f["surge_front/value"][:]
    ts = t * np.sqrt(2 * 9.81 / 0.5)
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(ts, x / 0.5, label=f"SPH, a/dp = {0.5 / run.summary['dp']:.0f}")
    ax.plot(ts, 1 + 2 * ts, "k:", label="Ritter (inviscid)")
    for name, pts in dam_break.read_reference().items():
        ax.plot(pts[:, 0], pts[:, 1], "o", ms=4, label=name)
    ax.set(xlabel="T* = t sqrt(2g/a)", ylabel="x_front / a", xlim=(0, 3.3), ylim=(0.9, 5))
    ax.legend()
    fig.savefig(out / "dam_break.png", dpi=120, bbox_inches="tight")
    print(f"dam_break: mean error {100 * cmp.mean_relative_error:.1f} % (criterion 10 %) -> {'passed' if passed else 'FAILED'}")
    return passed


def validate_still_tank(out: Path) -> bool:
    run = run_case(SCENES / "still_tank.toml", RUNS / "still_tank")
    c = still_tank.check(run.out_dir, depth=1.0)
    passed = run.ok and abs(c.pressure_error) <= 0.02 and c.final_max_speed < c.speed_limit and c.mass_error < 1e-12
    write_json(out / "still_tank.json", {"case": "still_tank", "passed": passed, "check": c.__dict__,
                                         "summary": run.summary})
    with h5py.File(run.out_dir / "gauges.h5") as f:
        t, p, eta = f["p_quarter/t"][:], f["p_quarter/value"][:], f["eta_centre/value"][:]
    fig, ax = plt.subplots(figsize=(6, 3.5))
    ax.plot(t, p / (1000 * 9.81 * (eta - 0.25)), label="p / rho0 g (eta - z)")
    ax.axhspan(0.98, 1.02, color="0.9", label="±2 %")
    ax.set(xlabel="t (s)", ylabel="probe pressure / hydrostatic")
    ax.legend()
    fig.savefig(out / "still_tank.png", dpi=120, bbox_inches="tight")
    print(f"still_tank: pressure {100 * c.pressure_error:+.2f} %, final max speed {c.final_max_speed:.4f} m/s "
          f"(limit {c.speed_limit:.4f}) -> {'passed' if passed else 'FAILED'}")
    return passed


def validate_wave_flume(out: Path) -> bool:
    run = run_case(SCENES / "wave_flume.toml", RUNS / "wave_flume")
    c = wave_flume.analyse(run.out_dir / "gauges.h5", height=2.0, period=7.0, depth=10.0)
    e1, e2 = c.height_error_at(c.wavelength), c.height_error_at(2 * c.wavelength)
    passed = run.ok and abs(e1) <= 0.05 and abs(e2) <= 0.05 and c.loss_over_3L <= 0.05 and c.free_to_bound <= 0.10
    write_json(out / "wave_flume.json", {
        "case": "wave_flume", "criteria": "H1 at 1 L and 2 L within ±5 %; loss over 3 L <= 5 %; free/bound 2nd harmonic <= 10 %",
        "passed": passed, "height_error_1L": e1, "height_error_2L": e2, "loss_over_3L": c.loss_over_3L,
        "decay_per_wavelength": c.decay_per_wavelength, "free_to_bound_second_harmonic": c.free_to_bound,
        "free_wave_gauges": c.free_wave_gauges, "end_reflection": c.end_reflection,
        "wavenumber_ratio": c.wavenumber_ratio,
        "gauges": [{"name": g.name, "x": g.x, "height": g.height, "window": g.window} for g in c.gauges],
        "summary": run.summary})
    fig, ax = plt.subplots(figsize=(6, 3.5))
    ax.plot([g.x / c.wavelength for g in c.gauges], [g.height for g in c.gauges], "o-", label="SPH first harmonic")
    ax.axhline(2.0, color="k", ls=":", label="target")
    ax.axhspan(1.9, 2.1, color="0.9", label="±5 %")
    ax.set(xlabel="x / L", ylabel="H1 (m)", ylim=(0, 2.4))
    ax.legend()
    fig.savefig(out / "wave_flume.png", dpi=120, bbox_inches="tight")
    print(f"wave_flume: H1 error {100 * e1:+.1f} % at 1 L, {100 * e2:+.1f} % at 2 L, loss over 3 L {100 * c.loss_over_3L:.1f} % "
          f"(the far end reflecting {c.end_reflection:.3f}), "
          f"free/bound {c.free_to_bound:.2f} (over the {c.free_wave_gauges} gauges the free wave has reached) "
          f"-> {'passed' if passed else 'FAILED'}")
    return passed


def validate_wave_reflection(out: Path) -> bool:
    run = run_case(SCENES / "wave_reflection.toml", RUNS / "wave_reflection")
    stroke = 1.9464  # Biesel's H / m1 at T = 7 s, h = 10 m
    c = wave_reflection.analyse(run.out_dir, height=2.0, period=7.0, depth=10.0, stroke=stroke,
                                gauges=["eta_a", "eta_b", "eta_c"],
                                reflector_x=wave_reflection.reflector_x(SCENES / "wave_reflection.toml"))
    passed = (run.ok and c.re_reflection <= 0.10 and abs(c.paddle_mean_over_stroke) <= 0.05
              and abs(c.mean_level_change) <= 0.005 * 10.0 and c.particles_lost == 0)
    write_json(out / "wave_reflection.json", {
        "case": "wave_reflection", "criteria": "re-reflection <= 10 %; paddle mean within ±5 % of stroke; "
        "mean level change <= 0.5 % of depth; no particles lost", "passed": passed, "check": c.__dict__,
        "summary": run.summary})
    wave_reflection.plot(run.out_dir, c, stroke=stroke, period=7.0, path=out / "wave_reflection.png")
    print(f"wave_reflection: re-reflection {c.re_reflection:.3f} (against the target wave "
          f"{c.re_reflection_vs_target:.3f}), paddle mean {100 * c.paddle_mean_over_stroke:+.1f} % of stroke, "
          f"mean level {c.mean_level_change:+.3f} m ({c.mean_level_at_gauges:+.3f} m at the gauges less the waves' "
          f"set-up {c.standing_wave_setup:+.3f} m) -> {'passed' if passed else 'FAILED'}")
    return passed


def validate_coupled_flume(out: Path, periods: tuple[float, ...] = (4.0, 7.0, 12.0),
                           modes: tuple[str, ...] = ("flux_piston", "profile"), energy_calibration: bool = True) -> bool:
    """Both coupling modes at T = 4, 7, 12 s (H/dp = 10), and the transfer correction's proof: flux_piston at
    T = 4 s open loop (no absorption, whose feedback would make up part of the deficit) with and without the
    correction, the second generating m1/kh = 0.73 of the first (1 - m1/kh = 27 % under-generation), within 0.05.
    The judged cases calibrate the paddle's power to the far field's energy flux (`energy_calibration`, a few SPH
    runs each; `energy_calibration = False` runs each once at gain 1, and its rows say so); the proof's two runs follow
    the signal as read. `periods` and `modes` run a subset; the json keeps its rows of the cases not run (each names
    its commit)."""
    from .coupled import run_coupled
    from .validation.coupled_flume import scene_for
    cases = ([(T, mode, True, True) for T in periods for mode in modes]
             + ([(4.0, "flux_piston", True, False), (4.0, "flux_piston", False, False)]
                if 4.0 in periods and "flux_piston" in modes else []))
    rows, commit = [], git_commit()
    for T, mode, transfer, absorption in cases:
        scene = scene_for(T, mode, transfer, absorption=absorption, energy_calibration=energy_calibration)
        name = scene["scene"]["name"]
        try:
            r = json.loads(run_coupled(scene, RUNS / name, progress=True).read_text())
        except Exception as exc:  # a failed case is reported and the others still run
            rows.append({"case": name, "T": T, "mode": mode, "transfer_correction": transfer, "absorption": absorption,
                         "commit": commit, "status": str(exc)})
            print(f"{name}: FAILED to run: {exc}")
            continue
        g = {x["name"]: x for x in r["gauges"]}
        amp = [g[n]["amplitude_ratio"] for n in ("eta_0.5L", "eta_1L")]
        phase = [g[n]["phase_diff_deg"] for n in ("eta_0.5L", "eta_1L")]
        row = {"case": name, "T": T, "mode": mode, "transfer_correction": transfer, "absorption": absorption,
               "commit": commit, "amplitude_ratio": amp, "phase_diff_deg": phase, "paddle_mean_over_stroke": r["paddle_mean_over_stroke"],
               "mean_level_change_over_depth": r["mean_level_change_over_depth"], "run": str(RUNS / name),
               "sph_wall_time_s": r["sph_summary"]["wall_time_s"]}
        if r.get("energy_calibration"):
            cal = r["energy_calibration"]
            row.update(signal_gain=cal["signal_gain"], paddle_power_over_flux=cal["power_over_target"],
                       calibration_runs=len(cal["gains"]), calibration_converged=cal["converged"])
        if absorption:
            row["energy_calibrated"] = "signal_gain" in row
            row["passed"] = (all(abs(a - 1) <= 0.05 for a in amp) and all(abs(p) <= 10 for p in phase)
                             and abs(r["paddle_mean_over_stroke"]) <= 0.05 and r["mean_level_change_over_depth"] <= 0.005)
        elif not transfer:
            with_correction = next((x for x in rows if x["T"] == T and not x["absorption"] and x["transfer_correction"]
                                    and "amplitude_ratio" in x), None)
            depth = float(scene["far_field"]["wave"]["depth"])
            predicted = piston_m1(T, depth) / (float(wavenumber(2 * np.pi / T, depth)) * depth)
            if with_correction is not None:
                row["amplitude_over_corrected"] = [a / b for a, b in zip(amp, with_correction["amplitude_ratio"])]
                row["predicted_m1_over_kh"] = float(predicted)
                row["passed"] = all(abs(x - predicted) <= 0.05 for x in row["amplitude_over_corrected"])
            else:
                row["passed"] = False
        rows.append(row)
        verdict = {True: "passed", False: "FAILED"}.get(row.get("passed"), "reference for the next case")
        print(f"{name}: SPH/RANS amplitude {amp[0]:.3f} (0.5 L), {amp[1]:.3f} (1 L); phase {phase[0]:+.1f}, {phase[1]:+.1f} deg; "
              f"paddle mean {100 * r['paddle_mean_over_stroke']:+.1f} % stroke"
              + (f"; over the corrected run {row['amplitude_over_corrected'][0]:.3f}, {row['amplitude_over_corrected'][1]:.3f} "
                 f"(m1/kh = {row['predicted_m1_over_kh']:.3f})" if "amplitude_over_corrected" in row else "")
              + (f"; signal gain {row['signal_gain']:.3f} after {row['calibration_runs']} runs, paddle power "
                 f"{row['paddle_power_over_flux']:.3f} of the far field's flux" if "signal_gain" in row else "")
              + f" -> {verdict}")
    # A subset run keeps the json's rows of the cases it did not run (each row names the commit it ran at); a case
    # that failed to run keeps its earlier measured row, which then names the failed attempt.
    target = out / "coupled_flume.json"
    merged = {r["case"]: r for r in json.loads(target.read_text())["cases"]} if target.exists() else {}
    for r in rows:
        earlier = merged.get(r["case"])
        if "status" in r and earlier is not None and "status" not in earlier:
            merged[r["case"]] = {**earlier, "last_attempt": {"commit": r["commit"], "status": r["status"]}}
        else:
            merged[r["case"]] = r
    rows = sorted(merged.values(), key=lambda r: r["T"])
    # passed: every row that has a verdict passed, and every case ran at its latest attempt
    passed = all(r.get("passed", True) and "status" not in r and "last_attempt" not in r for r in rows)
    write_json(target, {
        "case": "coupled_flume", "criteria": "SPH first harmonic at 0.5 L and 1 L within 5 % of the far field's, phase "
        "within 10 deg; paddle mean within 5 % of the stroke; mean level change <= 0.5 % of depth; open loop at T = 4 s: "
        "the amplitude without the transfer correction over the amplitude with it = m1/kh +- 0.05; a judged row with "
        "signal_gain ran energy-calibrated, one without at signal gain 1", "passed": passed, "cases": rows})
    done = [r for r in rows if "amplitude_ratio" in r]
    fig, ax = plt.subplots(figsize=(6, 3.5))
    for mode, marker in (("flux_piston", "o"), ("profile", "s")):
        pts = [(r["T"], r["amplitude_ratio"][1]) for r in done if r["mode"] == mode and r["transfer_correction"] and r["absorption"]]
        if pts:
            ax.plot(*zip(*pts), marker, label=f"{mode}, 1 L")
    ax.axhspan(0.95, 1.05, color="0.9", label="±5 %")
    ax.set(xlabel="T (s)", ylabel="SPH / RANS first-harmonic amplitude")
    ax.legend()
    fig.savefig(out / "coupled_flume.png", dpi=120, bbox_inches="tight")
    return passed


def phase_difference_deg(a: float, b: float) -> float:
    """|a − b| of two phases in degrees, the short way round (0 ... 180): 174.6 and −176.4 differ by 9."""
    return abs(float(wrap_phase_deg(a - b)))


def window_noise(s: dict, r: dict) -> dict[str, Any]:
    """Not a criterion: how far apart the two models' K and phi_deg could be from the scatter of their windows'
    periods alone (twice the combined standard error of each difference; None where a row has no per-period
    values), and whether the difference is larger (resolved) or within it."""
    from .studies import difference_noise, phase_standard_error, standard_error
    se = {m: (standard_error(row.get("K_per_period")),
              phase_standard_error(row.get("phi_deg_per_period"), row["phi_deg"])) for m, row in (("sph", s), ("rans", r))}
    out: dict[str, Any] = {}
    for i, (name, diff) in enumerate((("dK", abs(s["K"] - r["K"])),
                                      ("dphi_deg", phase_difference_deg(s["phi_deg"], r["phi_deg"])))):
        noise = difference_noise(se["sph"][i], se["rans"][i])
        out[f"{name}_noise"] = noise
        out[f"{name}_resolved"] = None if noise is None else diff > noise
    return out


def validate_owc(out: Path, from_record: bool = False) -> bool:
    """The chamber acceptance at the study resolution: the resonance and resolution studies, then
    |K_SPH - K_RANS| <= max(0.10, 10 %) and |phi_SPH - phi_RANS| <= 15 deg at every T (phi_out_in too where
    well conditioned), K at T = 7 s within 5 % between the two finest SPH resolutions, natural periods of the
    free decay within 3 %. `from_record` runs no study case and no free decay (validation/free_decay.json, which a
    run here rewrites): the assessment of the rows the studies' records hold with the key of now, or else of other
    code, flagged stale (a period or size without both is a failed criterion, as ever)."""
    from .free_decay import run_and_report
    from .studies import convergence, linear_reference, run_study, sph_sizes, study_cases
    studies = REPO_ROOT / "runs" / "studies"
    run_study("resonance", studies / "resonance", record_only=from_record)
    run_study("resolution", studies / "resolution", record_only=from_record)
    # the free decay's record is validation/free_decay.json (`make validate CASES=free_decay`, or a run here)
    decay_record = out / "free_decay.json"
    if from_record and decay_record.is_file():
        decay = json.loads(decay_record.read_text())
    else:
        decay = run_and_report(studies / "free_decay", quick=False)
        write_json(decay_record, {"case": "free_decay", "commit": git_commit(), **decay})
    rows = json.loads((studies / "resonance" / "results.json").read_text())["cases"]
    checks, passed = [], True
    # every period the study asks for: one that has no row (a sweep cut short) fails, it is not skipped
    for T in [c.period for c in study_cases("resonance", quick=False).cases]:
        pair = {r["model"]: r for r in rows if r["T"] == T and r.get("status") == "ok"}
        if set(pair) != {"sph", "rans"}:
            checks.append({"T": T, "passed": False, "reason": "a model has no finished row",
                           "finished": sorted(pair)})
            passed = False
            continue
        s, r = pair["sph"], pair["rans"]
        dk, dphi = abs(s["K"] - r["K"]), phase_difference_deg(s["phi_deg"], r["phi_deg"])
        well = s["phi_out_in_well_conditioned"] and r["phi_out_in_well_conditioned"]
        dphi_oi = phase_difference_deg(s["phi_out_in_deg"], r["phi_out_in_deg"]) if well else None
        ok = dk <= max(0.10, 0.10 * r["K"]) and dphi <= 15 and (dphi_oi is None or dphi_oi <= 15)
        passed &= ok
        checks.append({"T": T, "K_sph": s["K"], "K_rans": r["K"], "dK": dk, "dphi_deg": dphi,
                       "dphi_out_in_deg": dphi_oi, "passed": ok, **window_noise(s, r),
                       # a record's row of other code than now's (studies.run_study, record_only)
                       "stale": [m for m, row in pair.items() if row.get("stale")],
                       # for context, not a criterion: the lag behind each model's own separated incident wave
                       "dphi_separated_deg": phase_difference_deg(s["phi_deg_separated"], r["phi_deg_separated"])
                       if "phi_deg_separated" in s and "phi_deg_separated" in r else None})
    # for context, not a criterion: the lossless chamber both models should sit under near resonance
    linear = {c["T"]: c for c in linear_reference(study_cases("resonance", quick=False).cases)}
    for c in checks:
        if c["T"] in linear:
            c["K_linear_inviscid"], c["phi_deg_linear_inviscid"] = linear[c["T"]]["K"], linear[c["T"]]["phi_deg"]
    res = json.loads((studies / "resolution" / "results.json").read_text())["cases"]
    resolution = convergence([r for r in res if r.get("status") == "ok"])
    # the study's own two finest sizes, both finished (a row missing fails, the next size does not stand in)
    sph = resolution.get("sph")
    finished = sph is not None and sph["h"][:2] == sph_sizes(study_cases("resolution", quick=False))[:2]
    conv = abs(sph["change_finest_two"]) if finished else None
    passed &= conv is not None and conv <= 0.05
    passed &= decay["comparison"]["passed"]
    stale = {"resonance": sum(bool(r.get("stale")) for r in rows), "resolution": sum(bool(r.get("stale")) for r in res)}
    write_json(out / "owc.json", {
        "case": "owc", "criteria": "|dK| <= max(0.10, 10 %), |dphi| <= 15 deg per T; K(T = 7 s) within 5 % between "
        "the two finest SPH resolutions; free-decay natural periods within 3 %",
        "rows": "the studies' records (validation/studies/), no case run" if from_record else "the studies, run",
        "commit": git_commit(), "passed": passed, "stale_rows": stale, "per_period": checks, "K_change_finest_two_sph": conv,
        "resolution": resolution,
        "free_decay": {**decay["comparison"], "cases": decay["cases"]}})
    print(f"owc: {sum(c['passed'] for c in checks)}/{len(checks)} periods within tolerance, K change between the two "
          f"finest SPH resolutions {conv}, free-decay natural-period ratio "
          f"{decay['comparison']['natural_period_ratio']:.4f} -> {'passed' if passed else 'FAILED'}"
          + (f"; rows that ran with other code than now's (stale): {stale['resonance']} resonance, "
             f"{stale['resolution']} resolution" if any(stale.values()) else ""))
    return passed


def validate_free_decay(out: Path) -> bool:
    """The chamber's free decay at the study resolution: natural periods within 3 % between the models."""
    import shutil
    from .free_decay import run_and_report
    runs = REPO_ROOT / "runs" / "studies" / "free_decay"
    decay = run_and_report(runs, quick=False)
    write_json(out / "free_decay.json", {"case": "free_decay", "commit": git_commit(), **decay})
    shutil.copyfile(runs / "free_decay.png", out / "free_decay.png")
    c = decay["comparison"]
    print(f"free_decay: SPH / RANS natural period {c['natural_period_ratio']:.4f}, damping ratio "
          f"{c['damping_ratio_sph']:.3f} / {c['damping_ratio_rans']:.3f} -> {'passed' if c['passed'] else 'FAILED'}")
    return bool(c["passed"])


def validate_far_field(out: Path) -> bool:
    from . import far_field
    return bool(far_field.validate(out / "far_field.json")["passed"])


CASES = {"dam_break": validate_dam_break, "still_tank": validate_still_tank, "wave_flume": validate_wave_flume,
         "wave_reflection": validate_wave_reflection, "far_field": validate_far_field,
         "coupled_flume": validate_coupled_flume, "free_decay": validate_free_decay, "owc": validate_owc}


def validate(out: Path, which: list[str], from_record: bool = False) -> int:
    out.mkdir(parents=True, exist_ok=True)
    unknown = set(which) - set(CASES)
    if unknown:
        raise SystemExit(f"validate: unknown case(s) {sorted(unknown)}; valid: {', '.join(CASES)}")
    if from_record and set(which) != {"owc"}:
        raise SystemExit(f"validate --from-record: only the owc case is assembled from records; asked for "
                         f"{', '.join(which) or 'every case'}: run `validate owc --from-record`")
    results: dict[str, str] = {}
    for name in which or CASES:
        try:
            results[name] = "passed" if (validate_owc(out, from_record) if from_record else CASES[name](out)) else "FAILED"
        except RunInterrupted as stopped:  # no json for it: its figures would be a part-run's
            print(stopped)
            results[name] = "interrupted"
    print("validation: " + ", ".join(f"{k} {v}" for k, v in results.items()))
    return 0 if all(v == "passed" for v in results.values()) else 1
