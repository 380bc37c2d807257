"""Study reports: one HTML page and its Markdown twin with PNG plots, a results table and the settings
table a reader needs to rerun the study. Plots are made here from the study's results rows and the run
folders they name (SPH gauges.h5 and particle snapshots, the RANS series.h5, the far field's coupling.h5)."""
from __future__ import annotations

import html
import json
import os
from pathlib import Path
from typing import Any, Sequence

import matplotlib

matplotlib.use("Agg")
import h5py
import matplotlib.pyplot as plt
import numpy as np

__all__ = ["plot_convergence", "plot_cost_error", "plot_force_peaks", "plot_snapshot", "plot_sweep", "plot_timeseries", "write_report"]

COLUMNS = ("model", "variant", "T", "H", "inlet_height", "H_incident_far_field", "dp", "cells", "K", "K_zero_crossing", "K_separated", "K_period_spread",
           "phi_deg", "phi_deg_separated", "phi_out_in_deg", "reflection", "force_front_max_N_per_m", "force_back_max_N_per_m",
           "overtopping_m3_per_m", "particle_steps", "wall_time_s", "status")


def _fmt(v: Any) -> str:
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        return f"{v:.4g}"
    return "" if v is None else str(v)


def _cell(row: dict, col: str) -> str:
    text = _fmt(row.get(col))
    if col == "phi_out_in_deg" and text and not row.get("phi_out_in_well_conditioned", True):
        text += " (ill-conditioned)"
    return text


def write_report(out: Path, title: str, summary: Sequence[str], rows: list[dict], settings: dict[str, Any],
                 plots: Sequence[tuple[str, Path]]) -> Path:
    """out/index.html and out/report.md (written under temporary names, then renamed); returns the HTML path."""
    out.mkdir(parents=True, exist_ok=True)
    cols = [c for c in COLUMNS if any(c in r for r in rows)]
    md = [f"# {title}", "", *summary, "", "## Results", "", "| " + " | ".join(cols) + " |",
          "|" + "---|" * len(cols)]
    md += ["| " + " | ".join(_cell(r, c) for c in cols) + " |" for r in rows]
    md += ["", "## Plots", ""] + [f"![{cap}]({p.name})\n\n{cap}\n" for cap, p in plots]
    md += ["## Settings (to rerun)", "", "| setting | value |", "|---|---|"]
    md += [f"| {k} | `{json.dumps(v, default=str)}` |" for k, v in settings.items()]
    h = [f"<!doctype html><html><head><meta charset='utf-8'><title>{html.escape(title)}</title>",
         "<style>body{font-family:sans-serif;max-width:70em;margin:auto}table{border-collapse:collapse}"
         "td,th{border:1px solid #aaa;padding:2px 6px;text-align:right}img{max-width:100%}</style></head><body>",
         f"<h1>{html.escape(title)}</h1>", *[f"<p>{html.escape(s)}</p>" for s in summary], "<h2>Results</h2><table>",
         "<tr>" + "".join(f"<th>{html.escape(c)}</th>" for c in cols) + "</tr>"]
    h += ["<tr>" + "".join(f"<td>{html.escape(_cell(r, c))}</td>" for c in cols) + "</tr>" for r in rows]
    h += ["</table><h2>Plots</h2>"] + [f"<figure><img src='{p.name}'><figcaption>{html.escape(cap)}</figcaption></figure>"
                                       for cap, p in plots]
    h += ["<h2>Settings (to rerun)</h2><table>"]
    h += [f"<tr><th>{html.escape(k)}</th><td><code>{html.escape(json.dumps(v, default=str))}</code></td></tr>"
          for k, v in settings.items()]
    h += ["</table></body></html>"]
    for name, text in (("report.md", "\n".join(md) + "\n"), ("index.html", "\n".join(h) + "\n")):
        tmp = out / f".{name}.tmp-{os.getpid()}"
        tmp.write_text(text)
        tmp.rename(out / name)
    return out / "index.html"


def _save(fig: plt.Figure, path: Path) -> Path:
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)
    return path


def _unwrapped(name: str, values: Sequence[float]) -> np.ndarray:
    """A phase lag (a name ending in _deg) without its 360-degree jumps along the sweep, its first value in
    (-90, 270] (a chamber lags its wave by 0 to about 200 degrees: -176 is drawn as 184, beside 175)."""
    v = np.asarray(values, dtype=float)
    if not name.endswith("_deg") or v.size == 0 or not np.all(np.isfinite(v)):
        return v
    v = np.unwrap(v, period=360.0)
    return v - 360.0 * np.ceil((v[0] - 270.0) / 360.0)


def plot_sweep(rows: list[dict], x: str, ys: Sequence[str], path: Path, xlabel: str,
               reference: tuple[str, Sequence[float], dict[str, Sequence[float]]] | None = None) -> Path:
    """Each y in ys against x, SPH and RANS as two lines; `reference` (label, x values, {y: values}) as a
    third, thin line where it has that y."""
    fig, axes = plt.subplots(len(ys), 1, figsize=(6, 2.6 * len(ys)), sharex=True, squeeze=False)
    for ax, y in zip(axes[:, 0], ys):
        for model, style in (("sph", "o-"), ("rans", "s--")):
            pts = sorted((r[x], r[y]) for r in rows if r.get("model") == model and y in r and r.get(x) is not None)
            if pts:
                xs, vs = zip(*pts)
                ax.plot(xs, _unwrapped(y, vs), style, label=model.upper())
        if reference and y in reference[2]:
            ax.plot(reference[1], _unwrapped(y, reference[2][y]), "k-", lw=0.8, label=reference[0])
        ax.set_ylabel(y)
        ax.grid(alpha=0.3)
        ax.legend()
    axes[-1, 0].set_xlabel(xlabel)
    return _save(fig, path)


def plot_force_peaks(rows: list[dict], path: Path) -> Path:
    """The distribution of the wall-force peaks against H: each wave's low-passed peak (one point per period of
    the window) on the front and the back wall, SPH and RANS side by side."""
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.5))  # the back wall carries the still water's thrust too
    for ax, wall in zip(axes, ("front", "back")):
        for k, (model, marker) in enumerate((("sph", "o"), ("rans", "s"))):
            h, peaks = [], []
            for r in (r for r in rows if r.get("model") == model):
                per_wave = r.get(f"force_{wall}_per_wave_max_N_per_m") or []
                h += [r["H"] + (k - 0.5) * 0.12] * len(per_wave)  # the two models side by side at each H
                peaks += per_wave
            if peaks:
                ax.plot(h, np.asarray(peaks) / 1e3, marker, color=f"C{k}", ms=4, alpha=0.7, label=model.upper())
        ax.set(xlabel="H (m)", ylabel="F_x (kN/m)", title=f"{wall} wall: peak force of each wave")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    return _save(fig, path)


def plot_timeseries(sph_gauges: Path, rans_series: Path, coupling: Path, window: Sequence[float], path: Path,
                    rans_shift: float = 0.0) -> Path:
    """eta_in, eta_out and the front-wall force of both models, and the SPH's far field's incident wave. The RANS
    series is drawn `rans_shift` seconds earlier: whole periods, so that its (later) window lies on the SPH's."""
    fig, axes = plt.subplots(3, 1, figsize=(8, 7), sharex=True)
    with h5py.File(sph_gauges, "r") as s, h5py.File(rans_series, "r") as r, h5py.File(coupling, "r") as c:
        axes[0].plot(c["t"][()], c["gauges"]["incident_front"]["eta"][()], "k:", lw=1, label="incident (far field)")
        for ax, name, rname in ((axes[0], "eta_in", "eta/eta_in"), (axes[1], "eta_out", "eta/eta_out"),
                                (axes[2], "force_front_wall", "force/front_wall")):
            ax.plot(s[name]["t"][()], s[name]["value"][()], label="SPH")
            ax.plot(r["t"][()] - rans_shift, r[rname][()], "--",
                    label=f"RANS (t - {rans_shift:g} s)" if rans_shift else "RANS")
            ax.set_ylabel(name + (" (N/m)" if "force" in name else " (m)"))
            ax.axvspan(*window, color="0.92")
            ax.legend(loc="upper left", fontsize=8)
    axes[-1].set_xlabel("t (s)")
    return _save(fig, path)


def plot_snapshot(particles_dir: Path, path: Path, at: float | None = None) -> Path | None:
    """The SPH snapshot nearest `at` (default: the last), fluid coloured by pressure."""
    snaps = sorted(particles_dir.glob("snap_*.h5"))
    if not snaps:
        return None
    times = []
    for p in snaps:
        with h5py.File(p, "r") as f:
            times.append(float(f.attrs["time"]))
    i = int(np.argmin(np.abs(np.array(times) - at))) if at is not None else len(snaps) - 1
    with h5py.File(snaps[i], "r") as f:
        x, z, pr, kind = f["x"][()], f["z"][()], f["pressure"][()], f["kind"][()]
    fig, ax = plt.subplots(figsize=(10, 3))
    fluid = kind == 0
    lo, hi = np.percentile(pr[fluid] / 1e3, [2, 98])  # the colour range of the bulk, not of a few outliers
    sc = ax.scatter(x[fluid], z[fluid], c=pr[fluid] / 1e3, s=1, cmap="viridis", vmin=lo, vmax=hi)
    ax.scatter(x[~fluid], z[~fluid], c="0.4", s=1)
    fig.colorbar(sc, ax=ax, label="p (kPa)")
    ax.set(aspect="equal", xlabel="x (m)", ylabel="z (m)", title=f"SPH particles at t = {times[i]:.2f} s")
    return _save(fig, path)


def plot_convergence(rows: list[dict], path: Path) -> Path:
    """K and phi against resolution: SPH against dp, RANS against cells (top axis)."""
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.5))
    sph = sorted((r["dp"], r["K"], r["phi_deg"]) for r in rows if r["model"] == "sph")
    rans = sorted((r["cells"], r["K"], r["phi_deg"]) for r in rows if r["model"] == "rans")
    for ax, idx, label in ((axes[0], 1, "K"), (axes[1], 2, "phi (deg)")):
        if sph:
            ax.plot([s[0] for s in sph], [s[idx] for s in sph], "o-", label="SPH (x: dp, m)")
        ax.set(xlabel="SPH dp (m)", ylabel=label)
        ax.invert_xaxis()
        if rans:
            top = ax.twiny()
            top.plot([r[0] for r in rans], [r[idx] for r in rans], "s--", color="C1", label="RANS (top: cells)")
            top.set_xlabel("RANS cells")
            top.legend(loc="lower right", fontsize=8)
        ax.legend(loc="upper left", fontsize=8)
    return _save(fig, path)


def plot_cost_error(rows: list[dict], path: Path, reference: dict[str, float]) -> Path:
    """|K - K_ref| against wall time, per model, log-log (`reference`: each model's K_ref)."""
    fig, ax = plt.subplots(figsize=(6, 4))
    for model, style in (("sph", "o-"), ("rans", "s--")):
        pts = sorted((r["wall_time_s"], abs(r["K"] - reference[model])) for r in rows
                     if r["model"] == model and abs(r["K"] - reference[model]) > 0)
        if pts:
            ax.loglog(*zip(*pts), style, label=model.upper())
    ax.set(xlabel="wall time (s)", ylabel="|K - K_ref|")
    ax.grid(alpha=0.3, which="both")
    ax.legend()
    return _save(fig, path)
