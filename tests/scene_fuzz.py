"""A seeded mutator of the repository's SPH scenes, for tests/test_scene_fuzz.py.

`make_mutants(work, seed)` writes nothing but the side files some mutants need (coupling.h5 and series CSV
variants, in `work`) and returns a list of `Mutant`s: the scene text to feed `sph check`, the key it
broke (as the solver names keys: `wall[1].motion.depth`) and the words an error about it must contain.
Same seed, same mutants: a failure names its mutant, and `regenerate(name)` gives it back.
"""
from __future__ import annotations

import copy
import datetime
import math
import random
import string
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import tomli_w

REPO = Path(__file__).resolve().parents[1]
SCENES = REPO / "scenes"
# The scenes an SPH run starts from; coupled_flume's SPH part as workflows.coupled checks it (paddle as a
# Biesel piston), and once more with its paddle on a coupling file (`coupled_file`).
BASES = ("still_tank", "dam_break", "dam_break_dualsphysics", "wave_flume", "wave_reflection", "owc_standalone",
         "coupled_flume", "coupled_file")


@dataclass
class Mutant:
    name: str                     # base/op/index: unique, stable for a seed
    base: str
    op: str
    text: bytes                   # the scene file
    key: str | None = None        # the key the mutation touched, dotted as the solver names it
    names: tuple[str, ...] = ()   # an error must mention one of these (empty: the file name is enough)
    args: list[str] = field(default_factory=list)  # extra `sph check` arguments (--set ...)
    path_kind: str = "file"       # "file", "directory" (the scene path is a folder), "missing"
    parse: bool = False           # may fail as TOML: then the message must give file:line:column
    must_fail: bool = False       # a valid result would be wrong (an impossible scene accepted)
    usage: bool = False           # a command-line mistake: exit 1 with the usage text


Path_ = list  # [str | int, ...]: table keys and array indices


def dotted(path: Path_) -> str:
    """The solver's name for a key: table keys joined by dots, [[array]] entries as key[i]; an index into
    a value array (a point, a polygon) names the key that holds it."""
    out = ""
    for i, seg in enumerate(path):
        if isinstance(seg, int):
            if not _is_table_index(path, i):
                break
            out += f"[{seg}]"
        else:
            out += ("." if out else "") + seg
    return out


_TABLE_INDEX: set[tuple] = set()


def _is_table_index(path: Path_, i: int) -> bool:
    return tuple(path[: i + 1]) in _TABLE_INDEX


def get(d, path: Path_):
    for seg in path:
        d = d[seg]
    return d


def put(d, path: Path_, value) -> None:
    get(d, path[:-1])[path[-1]] = value


def delete(d, path: Path_) -> None:
    parent = get(d, path[:-1])
    del parent[path[-1]]


def leaves(d, prefix: Path_ = ()) -> list[Path_]:
    """Every value that is not a table or an array of tables, with its path; array-of-table indices are
    remembered in _TABLE_INDEX so that `dotted` can tell them from value indices."""
    out = []
    items = d.items() if isinstance(d, dict) else enumerate(d)
    for k, v in items:
        p = [*prefix, k]
        if isinstance(v, dict):
            out += leaves(v, p)
        elif isinstance(v, list) and v and all(isinstance(x, dict) for x in v):
            for i, x in enumerate(v):
                _TABLE_INDEX.add(tuple([*p, i]))
                out += leaves(x, [*p, i])
        else:
            out.append(p)
    return out


def numbers_in(d, path: Path_) -> list[Path_]:
    """Paths of the numbers at `path`: the value itself or the coordinates of a point / polygon."""
    v = get(d, path)
    if isinstance(v, bool):
        return []
    if isinstance(v, (int, float)):
        return [path]
    if isinstance(v, list):
        return [q for i in range(len(v)) for q in numbers_in(d, [*path, i])]
    return []


def dumps(scene: dict) -> bytes:
    return tomli_w.dumps(scene).encode()


# ---- the base scenes ------------------------------------------------------------------------------------

T_WAVE, DEPTH, X_C = 7.0, 10.0, 40.0


def write_coupling(path: Path, t_end: float = 80.0, **changes) -> None:
    """A coupling file as the far field writes it (coupling/SCHEMA.md), from a linear wave of H = 2 m,
    T = 7 s in h = 10 m; `changes` replace attributes (None deletes one) or datasets."""
    import h5py

    omega = 2 * math.pi / T_WAVE
    k = 0.0744  # linear dispersion at T = 7 s, h = 10 m (close enough for a fuzz fixture)
    si = T_WAVE / 50
    t = np.arange(1, int(t_end / si) + 1) * si
    z = np.arange(0.125, 15, 0.25)
    eta = np.cos(omega * t)
    wet = z[None, :] < DEPTH + eta[:, None]
    u = np.where(wet, omega * np.cosh(k * z)[None, :] / math.sinh(k * DEPTH) * np.cos(omega * t)[:, None], 0.0)
    data = {"t": t, "z": z, "dz": np.full_like(z, 0.25), "u": u, "w": np.zeros_like(u), "alpha": wet.astype(float),
            "eta": eta, "Q": omega / k * np.cos(omega * t)}
    attrs = {"schema": "owc-coupling/1", "depth": DEPTH, "x_c": X_C, "x_c_requested": X_C, "wave_height": 2.0,
             "wave_period": T_WAVE, "wavelength": 2 * math.pi / k, "sample_interval": si, "cells_per_wavelength": 60.0,
             "source_case_hash": "fuzz"}
    for key, value in changes.items():
        target = data if key in data else attrs
        if value is None:
            target.pop(key, None)
        else:
            target[key] = value
    with h5py.File(path, "w") as f:
        for key, value in attrs.items():
            f.attrs[key] = value
        for key, value in data.items():
            f.create_dataset(key, data=value)


def load_bases(work: Path) -> dict[str, tuple[dict, bytes]]:
    """Each base scene as a dict and as the text the mutants start from."""
    out = {}
    for name in BASES[:-2]:
        text = (SCENES / f"{name}.toml").read_bytes()
        out[name] = (tomllib.loads(text.decode()), text)
    coupled = tomllib.loads((SCENES / "coupled_flume.toml").read_text())
    coupled.pop("far_field")
    coupled["scene"].pop("type")
    coupled["wall"][1]["motion"].pop("energy_calibration")  # the workflow's key, not the solver's
    biesel = copy.deepcopy(coupled)
    motion = biesel["wall"][1]["motion"]
    for key in ("coupling_mode", "transfer_correction", "profile_linear_band"):
        motion.pop(key, None)
    motion.update(theory="biesel", height=2.0, period=T_WAVE)
    out["coupled_flume"] = (biesel, dumps(biesel))
    coupled["wall"][1]["motion"].update(coupling_file="coupling.h5", coupling_x=X_C)
    write_coupling(work / "coupling.h5")
    out["coupled_file"] = (coupled, dumps(coupled))
    return out


# ---- mutation operators ---------------------------------------------------------------------------------

WRONG_TYPES = ["1.0", "", [1.0, 2.0], [], True, {"x": 1.0}, 1.5, 2, datetime.date(2024, 1, 1), [[0.0, 0.0]],
               ["a", "b"]]
EXTREMES = [0, 0.0, -1, -1.0, 1e300, -1e300, 1e-300, 5e-324, math.nan, math.inf, -math.inf, 2**63 - 1, -2**63,
            2**31, 10**15, 1e12, -1e-9]


def same_type(a, b) -> bool:
    if isinstance(a, bool) or isinstance(b, bool):
        return isinstance(a, bool) and isinstance(b, bool)
    if isinstance(a, (int, float)) and isinstance(b, (int, float)):
        return isinstance(a, float) == isinstance(b, float) or isinstance(a, float)  # an int where a float goes is fine
    return type(a) is type(b)


def typo(rng: random.Random, key: str) -> str:
    k = list(key)
    op = rng.choice(["swap", "drop", "add", "case", "dash", "plural"])
    if op == "swap" and len(k) > 1:
        i = rng.randrange(len(k) - 1)
        k[i], k[i + 1] = k[i + 1], k[i]
    elif op == "drop" and len(k) > 1:
        del k[rng.randrange(len(k))]
    elif op == "add":
        k.insert(rng.randrange(len(k) + 1), rng.choice(string.ascii_lowercase))
    elif op == "case":
        k = list(key.capitalize() if key != key.capitalize() else key.upper())
    elif op == "dash":
        k = list(key.replace("_", "-") if "_" in key else key + "_")
    else:
        k = list(key + "s")
    out = "".join(k)
    return out if out != key else key + "x"


class Mutator:
    def __init__(self, bases: dict[str, tuple[dict, bytes]], work: Path, seed: int):
        self.bases, self.work, self.seed = bases, work, seed
        self.out: list[Mutant] = []

    def add(self, base: str, op: str, text: bytes, **kw) -> None:
        self.out.append(Mutant(name=f"{base}/{op}/{sum(m.base == base and m.op == op for m in self.out)}",
                               base=base, op=op, text=text, **kw))

    def scene(self, base: str) -> dict:
        return copy.deepcopy(self.bases[base][0])

    # A value of the wrong type at a random key.
    def wrong_type(self, rng, base, n):
        for _ in range(n):
            s = self.scene(base)
            path = rng.choice(leaves(s))
            old = get(s, path)
            new = rng.choice([v for v in WRONG_TYPES if not same_type(v, old)])
            # a number where a point goes, or a point coordinate as a string
            if isinstance(old, list) and old and isinstance(old[0], (int, float)) and rng.random() < 0.5:
                path = [*path, rng.randrange(len(old))]
                new = rng.choice(["1.0", True, [1.0], {"x": 1.0}])
            put(s, path, new)
            self.add(base, "wrong_type", dumps(s), key=dotted(path), names=(dotted(path),))

    # A key removed: a required one is an error naming it; an optional one takes its default.
    def missing(self, rng, base, n):
        for _ in range(n):
            s = self.scene(base)
            r = rng.random()
            if r < 0.75:
                path = rng.choice(leaves(s))
            elif r < 0.9:
                path = [rng.choice([k for k in s])]  # a whole section or [[array]]
            else:
                arrays = [k for k, v in s.items() if isinstance(v, list)]
                k = rng.choice(arrays)
                path = [k, rng.randrange(len(s[k]))]
            key = dotted(path)
            delete(s, path)
            if len(path) == 1 or isinstance(path[-1], int):
                names = ()  # a whole section or entry: what is missing then shows wherever it is needed
            elif path[0] == "wall" and path[-1] == "name":
                names = (key, "is not a wall of this scene")  # a force gauge names the wall it measures
            else:
                names = (key, path[-1])  # a required key, or the key its default changes the meaning of
            self.add(base, "missing", dumps(s), key=key, names=names)

    # A real key misspelt (renamed), or a misspelt section added.
    def unknown(self, rng, base, n):
        for _ in range(n):
            s = self.scene(base)
            path = rng.choice(leaves(s) + [[k] for k in s if isinstance(s[k], dict)])
            parent = get(s, path[:-1])
            new = typo(rng, path[-1])
            if new in parent:
                continue
            parent[new] = parent.pop(path[-1])
            new_path = [*path[:-1], new]
            self.add(base, "unknown", dumps(s), key=dotted(new_path), names=(dotted(new_path), dotted(path)))

    # 0, -1, 1e300, nan, inf, the integer limits at a number or a coordinate.
    def extreme(self, rng, base, n):
        for _ in range(n):
            s = self.scene(base)
            nums = [q for p in leaves(s) for q in numbers_in(s, p)]
            path = rng.choice(nums)
            put(s, path, rng.choice(EXTREMES))
            self.add(base, "extreme", dumps(s), key=dotted(path), names=(dotted(path),))

    # The file cut at a random byte.
    def truncate(self, rng, base, n):
        text = self.bases[base][1]
        for _ in range(n):
            cut = rng.randrange(len(text))
            self.add(base, "truncate", text[:cut], parse=True)

    # Regions as polygons that cannot be filled: too few vertices, self-crossing, collinear, or bad vertices.
    def polygon(self, rng, base, n):
        s0 = self.scene(base)
        regions = [("fluid", i) for i in range(len(s0.get("fluid", [])))] + \
                  [("wall", i) for i, w in enumerate(s0.get("wall", [])) if "motion" not in w]
        for _ in range(n):
            s = self.scene(base)
            sec, i = rng.choice(regions)
            r = s[sec][i]
            if "polygon" in r:
                pts = [list(p) for p in r["polygon"]]
            else:
                (x0, z0), (x1, z1) = r["min"], r["max"]
                pts = [[x0, z0], [x1, z0], [x1, z1], [x0, z1]]
            for k in ("min", "max", "shape"):
                r.pop(k, None)
            r["shape"] = "polygon"
            kind = rng.choice(["two", "one", "none", "bowtie", "closed", "collinear", "repeated", "three_coords",
                               "string_vertex", "flat", "nan_vertex", "not_array", "spike"])
            must_fail = True
            if kind == "two":
                pts = pts[:2]
            elif kind == "one":
                pts = pts[:1]
            elif kind == "none":
                pts = []
            elif kind == "bowtie":
                pts[1], pts[2] = pts[2], pts[1]
            elif kind == "closed":  # the first vertex repeated at the end: closed explicitly, still valid
                pts = pts + [list(pts[0])]
                must_fail = False
            elif kind == "collinear":
                (xa, za), (xb, zb) = pts[0], pts[1]
                pts = [[xa + (xb - xa) * f, za + (zb - za) * f] for f in (0, 0.25, 0.5, 1)]
            elif kind == "repeated":  # all vertices at one point
                pts = [list(pts[0]) for _ in pts]
            elif kind == "three_coords":
                pts[rng.randrange(len(pts))].append(0.0)
            elif kind == "string_vertex":
                pts[rng.randrange(len(pts))][rng.randrange(2)] = "1.0"
            elif kind == "flat":  # thinner than a particle
                pts = [[x, pts[0][1] + (z - pts[0][1]) * 1e-9] for x, z in pts]
                must_fail = False  # may be accepted (no particles) or rejected; either is clear
            elif kind == "nan_vertex":
                pts[rng.randrange(len(pts))][rng.randrange(2)] = math.nan
            elif kind == "not_array":
                pts = [[p[0], p[1]] for p in pts]
                r["polygon"] = {"x": [p[0] for p in pts], "z": [p[1] for p in pts]}
                self.add(base, "polygon", dumps(s), key=f"{sec}[{i}].polygon", names=(f"{sec}[{i}].polygon",),
                         must_fail=True)
                continue
            elif kind == "spike":  # an outline crossing itself once, far from its first edge
                pts = pts + [[pts[0][0] + 0.5 * (pts[2][0] - pts[0][0]), pts[0][1] - 0.1]]
                must_fail = False  # a notch below the first edge need not cross; either result is clear
            r["polygon"] = pts
            self.add(base, "polygon", dumps(s), key=f"{sec}[{i}].polygon", names=(f"{sec}[{i}].polygon", f"{sec}[{i}]"),
                     must_fail=must_fail)

    # Gauges (and damping zones) outside the domain.
    def outside(self, rng, base, n):
        s0 = self.scene(base)
        if not s0.get("gauge"):
            return
        (dx0, dz0), (dx1, dz1) = s0["domain"]["min"], s0["domain"]["max"]
        for _ in range(n):
            s = self.scene(base)
            i = rng.randrange(len(s["gauge"]))
            g = s["gauge"][i]
            far = rng.choice([dx1 + 1.0, dx0 - 1.0, 1e9, -1e9, dx1 + 1e-6])
            kind = g.get("kind", "pressure")
            if kind == "elevation":
                g["x"] = far
                key = f"gauge[{i}].x"
            elif kind in ("pressure", "velocity"):
                g["position"] = [g["position"][0], rng.choice([dz1 + 1.0, dz0 - 1.0, 1e9])] if rng.random() < 0.5 \
                    else [far, g["position"][1]]
                key = f"gauge[{i}].position"
            elif kind == "surge_front":
                g["origin"] = far
                key = f"gauge[{i}].origin"
            elif kind == "overtopping":  # no position of its own: a wall the scene does not have
                g["wall"] = "no_such_wall"
                key = f"gauge[{i}].wall"
            else:  # force: a segment that misses the domain
                g["min"], g["max"] = [far, dz0], [far + 1.0, dz1]
                key = f"gauge[{i}].min"
            self.add(base, "outside", dumps(s), key=key, names=(key, f"gauge \"{g['name']}\"", f"gauge[{i}]"),
                     must_fail=True)

    # Valid-looking scenes that would make absurd numbers of particles or cells.
    def absurd(self, rng, base, n):
        s0 = self.scene(base)
        dp = s0["resolution"]["dp"]
        cases = []
        for f in (1e-2, 1e-3, 1e-4, 1e-7, 1e-12):
            cases.append(("resolution.dp", lambda s, f=f: s["resolution"].update(dp=dp * f)))
        for f in (1e3, 1e6, 1e12):
            def big_domain(s, f=f):
                (x0, z0), (x1, z1) = s["domain"]["min"], s["domain"]["max"]
                s["domain"]["max"] = [x0 + (x1 - x0) * f, z0 + (z1 - z0) * f]
            cases.append(("domain.max", big_domain))
        for i, w in enumerate(s0.get("wall", [])):
            for far in (1e5, 1e9, 1e18):
                def big_wall(s, i=i, far=far):
                    s["wall"][i]["max"] = [s["wall"][i]["max"][0] + far, s["wall"][i]["max"][1]]
                cases.append((f"wall[{i}].max", big_wall))
            cases.append((f"wall[{i}].layers", lambda s, i=i: s["wall"][i].update(layers=20) or s["resolution"].update(dp=dp / 1000)))
            if w.get("motion", {}).get("type") == "piston":
                cases.append((f"wall[{i}].motion.depth", lambda s, i=i: s["wall"][i]["motion"].update(depth=1e9)))
                cases.append((f"wall[{i}].motion.height", lambda s, i=i: s["wall"][i]["motion"].update(height=1e6)))
                cases.append((f"wall[{i}].motion.period", lambda s, i=i: s["wall"][i]["motion"].update(period=1e-9)))
            else:
                def shaking(s, i=i, amp=rng.choice([1e300, 1e12, 1e6])):
                    s["wall"][i]["motion"] = {"type": "sinusoidal", "amplitude": amp, "period": 1.0}
                cases.append((f"wall[{i}].motion.amplitude", shaking))
        for i in range(len(s0.get("fluid", []))):
            if "max" in s0["fluid"][i]:
                cases.append((f"fluid[{i}]", lambda s, i=i: s["fluid"][i].update(max=[1e12, 1e12])))
        cases.append(("time.end", lambda s: s["time"].update(end=1e300)))
        cases.append(("output.gauge_interval", lambda s: s.setdefault("output", {}).update(gauge_interval=1e-300)))
        cases.append(("physics.c0", lambda s: s["physics"].update(c0=1e300)))
        cases.append(("physics.gravity", lambda s: s["physics"].update(gravity=[0.0, -1e300])))
        cases.append(("physics.gravity", lambda s: s["physics"].update(gravity=[0.0, 0.0])))
        cases.append(("physics.rho0", lambda s: s["physics"].update(rho0=1e-300)))
        for key, f in rng.sample(cases, min(n, len(cases))):
            s = self.scene(base)
            f(s)
            section = key.split(".")[0].split("[")[0]
            self.add(base, "absurd", dumps(s), key=key, names=(key, section, "resolution.dp", "domain", "particles"))

    # Tables where arrays go and the reverse, empty arrays, invalid choices, duplicate names, swapped corners.
    def structure(self, rng, base, n):
        s0 = self.scene(base)
        cases = []
        empty = []  # emptied arrays: valid without gauges, damping or walls; what goes missing shows elsewhere
        for k in ("fluid", "wall", "gauge", "damping"):
            if k in s0:
                cases.append((k, lambda s, k=k: s.update({k: s[k][0]})))       # [fluid] instead of [[fluid]]
                empty.append((k, lambda s, k=k: s.update({k: []})))
                cases.append((k, lambda s, k=k: s.update({k: [s[k][0], 1.0]})))  # a number among the tables
        for sec in ("domain", "resolution", "physics", "time", "output", "scene"):
            if sec in s0:
                cases.append((sec, lambda s, sec=sec: s.update({sec: [s[sec]]})))  # [[physics]]
                cases.append((sec, lambda s, sec=sec: s.update({sec: "x"})))
        for path in leaves(s0):
            v = get(s0, path)
            if isinstance(v, str) and path[-1] in ("kernel", "viscosity", "density_diffusion", "integrator", "type",
                                                   "theory", "absorption", "kind", "shape", "coupling_mode"):
                cases.append((dotted(path), lambda s, path=path: put(s, path, get(s, path) + "_x")))
                cases.append((dotted(path), lambda s, path=path: put(s, path, get(s, path).upper())))
        for i, g in enumerate(s0.get("gauge", [])):
            if i:
                cases.append((f"gauge[{i}].name", lambda s, i=i: s["gauge"][i].update(name=s["gauge"][0]["name"])))
            if g.get("kind") == "force":
                cases.append((f"gauge[{i}].wall", lambda s, i=i: s["gauge"][i].update(wall="no_such_wall")))
            cases.append((f"gauge[{i}].name", lambda s, i=i: s["gauge"][i].update(name="")))
        for sec, regions in (("fluid", s0.get("fluid", [])), ("wall", s0.get("wall", []))):
            for i, r in enumerate(regions):
                if "min" in r:
                    cases.append((f"{sec}[{i}].max", lambda s, sec=sec, i=i: s[sec][i].update(min=s[sec][i]["max"], max=s[sec][i]["min"])))
                    cases.append((f"{sec}[{i}].max", lambda s, sec=sec, i=i: s[sec][i].update(max=s[sec][i]["min"])))
                    cases.append((f"{sec}[{i}].min", lambda s, sec=sec, i=i: s[sec][i].update(min=[s[sec][i]["min"][0]])))
        for i, d in enumerate(s0.get("damping", [])):
            cases.append((f"damping[{i}].x_end", lambda s, i=i: s["damping"][i].update(x_end=s["damping"][i]["x_start"])))
        cases.append(("domain.max", lambda s: s["domain"].update(max=s["domain"]["min"])))
        cases.append(("domain.max", lambda s: s["domain"].update(min=s["domain"]["max"], max=s["domain"]["min"])))
        cases.append(("physics.density_band", lambda s: s["physics"].update(density_band=[1300.0, 700.0])))
        for key, f in rng.sample(cases, min(n, len(cases))):
            s = self.scene(base)
            f(s)
            self.add(base, "structure", dumps(s), key=key, names=(key,), must_fail=True)
        for key, f in empty:
            s = self.scene(base)
            f(s)
            self.add(base, "structure", dumps(s), key=key, must_fail=key == "fluid", names=("fluid",) if key == "fluid" else ())

    # Bytes no TOML writer makes: junk, NUL, bad UTF-8, deep nesting, a huge line; and harmless ones (BOM, CRLF).
    def raw(self, rng, base):
        text = self.bases[base][1]
        lines = text.split(b"\n")
        at = rng.randrange(len(lines))
        bad = [
            b"", b"\x00" * 64, bytes(rng.randrange(256) for _ in range(512)), b"\xff\xfe" + text,
            b"\n".join(lines[:at] + [lines[at] + b"\x00"] + lines[at + 1:]),
            text.replace(b'"', b'"\xc3\x28', 1),
            b"deep = " + b"[" * 5000 + b"]" * 5000 + b"\n" + text,
            b"deep = " + b"{ a = " * 2000 + b"1" + b" }" * 2000 + b"\n" + text,
            text + b"\n[scene]\nname = \"again\"\n",            # a table defined twice
            text.replace(b"[domain]\n", b"[domain]\nmin = [0.0, 0.0]\n", 1),  # a key defined twice
            text + b'\n[scene2]\nx = "' + b"a" * 2_000_000 + b'"\n',
            text + b"\nbig = 1e999\n",
            text + b"\nbig = 99999999999999999999\n",
        ]
        for b in bad:
            self.add(base, "raw", b, parse=True, must_fail=True)
        for b in (b"\xef\xbb\xbf" + text, text.replace(b"\n", b"\r\n"), b"# comment\n" * 100 + text,
                  text.replace(b"\n", b"\n\t  ")):  # a BOM, CRLF, comments, indentation: all valid TOML
            self.add(base, "raw_valid", b, parse=True)

    # --set overrides on the command line.
    def overrides(self, base):
        text = self.bases[base][1]
        sets = [
            ("resolution.dp", "resolution.dp=-1"), ("resolution.dp", "resolution.dp=abc"),
            ("resolution.dp", "resolution.dp=nan"), ("resolution.dp", "resolution.dp=[1, 2"),
            ("resolution.dp", "resolution.dp="), ("time.end", "time.end=inf"), ("nosuch.key", "nosuch.key=1"),
            ("wall[9]", "wall[9].layers=2"), ("wall[x].layers", "wall[x].layers=2"),
            ("wall[-1].layers", "wall[-1].layers=2"), ("=3", "=3"), ("domain.min.x", "domain.min.x=1"),
            ("physics.kernel", "physics.kernel=wendland"), ("resolution..dp", "resolution..dp=1"),
            ("resolution.dp", "resolution.dp"), ("resolution.", "resolution.=1"),
            ("gauge[0].name", "gauge[0].name=\"\""), ("fluid[0].max", "fluid[0].max=[1e300, 1e300]"),
        ]
        for key, arg in sets:
            self.add(base, "override", text, key=key, args=["--set", arg], names=(key, arg, key.split(".")[0]),
                     must_fail=True)
        self.add(base, "override", text, key="--set", args=["--set"], names=("--set",), must_fail=True, usage=True)

    # The scene path is a folder or does not exist.
    def paths(self, base):
        self.add(base, "path", b"", path_kind="directory", must_fail=True, names=("is a directory",))
        self.add(base, "path", b"", path_kind="missing", must_fail=True, names=("cannot open",))

    # A coupling file that is not what the paddle needs.
    def coupling(self, rng, base):
        s0 = self.scene(base)
        variants = {
            "depth_nan": dict(depth=math.nan), "depth_0": dict(depth=0.0), "period_0": dict(wave_period=0.0),
            "period_neg": dict(wave_period=-7.0), "period_nan": dict(wave_period=math.nan),
            "height_inf": dict(wave_height=math.inf), "no_schema": dict(schema=None), "schema_2": dict(schema="owc-coupling/2"),
            "schema_number": dict(schema=1.0), "depth_string": dict(depth="10"), "no_depth": dict(depth=None),
            "no_x_c": dict(x_c=None), "no_cells": dict(cells_per_wavelength=None), "cells_0": dict(cells_per_wavelength=0.0),
            "x_c_nan": dict(x_c=math.nan), "wavelength_nan": dict(wavelength=math.nan),
            "t_short": dict(t_end=10.0), "t_nan": dict(t=np.full(571, math.nan)), "t_desc": dict(t=np.linspace(80, 0.14, 571)),
            "t_zero": dict(t=np.linspace(0, 80, 571)), "t_2d": dict(t=np.ones((571, 2))), "t_int": dict(t=np.arange(1, 572)),
            "t_strings": dict(t=np.array([b"a"] * 571)), "t_empty": dict(t=np.zeros(0)), "z_empty": dict(z=np.zeros(0)),
            "z_desc": dict(z=np.arange(0.125, 15, 0.25)[::-1].copy()), "z_nan": dict(z=np.full(60, math.nan)),
            "u_short": dict(u=np.zeros((571, 3))), "u_nan": dict(u=np.full((571, 60), math.nan)),
            "eta_inf": dict(eta=np.full(571, math.inf)), "no_Q": dict(Q=None), "no_alpha": dict(alpha=None),
            "z_one": dict(z=np.array([5.0]), u=np.zeros((571, 1)), alpha=np.ones((571, 1))),
        }
        for name, changes in variants.items():
            fname = f"coupling_{name}.h5"
            write_coupling(self.work / fname, **changes)
            s = self.scene(base)
            s["wall"][1]["motion"]["coupling_file"] = fname
            self.add(base, "coupling", dumps(s), key="wall[1].motion.coupling_file",
                     names=("wall[1].motion.coupling_file", fname, "coupling file", "wall[1].motion"))
        good = (self.work / "coupling.h5").read_bytes()
        for name, data in (("truncated", good[: len(good) // 2]), ("empty", b""), ("text", b"not hdf5\n"),
                           ("junk", bytes(rng.randrange(256) for _ in range(4096)))):
            fname = f"coupling_{name}.h5"
            (self.work / fname).write_bytes(data)
            s = self.scene(base)
            s["wall"][1]["motion"]["coupling_file"] = fname
            self.add(base, "coupling", dumps(s), key="wall[1].motion.coupling_file",
                     names=("wall[1].motion.coupling_file",), must_fail=True)
        for name, value in (("folder", "."), ("missing", "no_such.h5"), ("empty_name", "")):
            s = self.scene(base)
            s["wall"][1]["motion"]["coupling_file"] = value
            self.add(base, "coupling", dumps(s), key="wall[1].motion.coupling_file",
                     names=("wall[1].motion.coupling_file",), must_fail=True)
        s = self.scene(base)
        s["wall"][1]["motion"]["coupling_mode"] = "profile"
        s["resolution"]["dp"] = 15.0 / 70000  # more paddle rows than the body index holds
        self.add(base, "coupling", dumps(s), key="resolution.dp", names=("resolution.dp", "wall[1]", "paddle"))
        s = self.scene(base)
        s["time"]["end"] = 1e300
        self.add(base, "coupling", dumps(s), key="time.end", names=("time.end",), must_fail=True)
        # The layered paddle's band under the trough: below the bed, negative, or named for a flux piston.
        for mode, band in (("profile", -1.0), ("profile", 1e6), ("flux_piston", 1.0)):
            s = self.scene(base)
            s["wall"][1]["motion"].update(coupling_mode=mode, profile_linear_band=band)
            self.add(base, "coupling", dumps(s), key="wall[1].motion.profile_linear_band",
                     names=("wall[1].motion.profile_linear_band",), must_fail=True)

    # A paddle driven by a CSV series that is not two increasing columns of numbers.
    def series(self, rng, base):
        s0 = self.scene(base)
        good = "t,x\n" + "".join(f"{0.1 * i:.2f},{0.1 * math.sin(0.1 * i):.6f}\n" for i in range(200))
        variants = {"good": good, "empty": "", "one_row": "0,0\n", "words": "t,x\n0,0\nabc,1\n", "nan": "0,0\n0.1,nan\n",
                    "inf": "0,0\n0.1,inf\n0.2,0\n", "desc": "0,0\n0.2,0\n0.1,0\n", "one_column": "0\n0.1\n0.2\n",
                    "semicolon": "0;0\n0.1;0\n", "huge": "0,0\n1e300,1e300\n", "binary": "\x00\x01\x02\n0,0\n",
                    "negative_t": "-1,0\n-0.5,0\n0,0\n1,0\n", "dup_t": "0,0\n0,1\n"}
        for name, csv in variants.items():
            fname = f"series_{name}.csv"
            (self.work / fname).write_text(csv)
            s = self.scene(base)
            m = s["wall"][1]["motion"]
            for k in ("height", "absorption"):
                m.pop(k, None)
            m.update(theory="series", series_file=fname)
            s["physics"]["expected_speed"] = 1.0  # a series has no wave height to take the flow speed from
            self.add(base, "series", dumps(s), key="wall[1].motion.series_file",
                     names=("wall[1].motion.series_file", fname), must_fail=name not in ("good", "negative_t", "huge"))

    # A polygon with very many vertices: the reader and the particle builder must stay fast.
    def big_polygon(self, base):
        s = self.scene(base)
        (x0, z0), (x1, z1) = s["fluid"][0]["min"], s["fluid"][0]["max"]
        for nv in (20_000, 100_000):
            ang = np.linspace(0, 2 * math.pi, nv, endpoint=False)
            cx, cz, rx, rz = (x0 + x1) / 2, (z0 + z1) / 2, (x1 - x0) / 2, (z1 - z0) / 2
            pts = [[float(cx + rx * math.cos(a)), float(cz + rz * math.sin(a))] for a in ang]
            r = {"shape": "polygon", "polygon": pts}
            s2 = copy.deepcopy(s)
            s2["fluid"][0] = r
            self.add(base, "big_polygon", dumps(s2), key="fluid[0].polygon", names=("fluid[0].polygon",))


# How many mutants of each kind per base scene (the fixed-list operators add their own).
COUNTS = {"wrong_type": 20, "missing": 16, "unknown": 12, "extreme": 22, "truncate": 12, "polygon": 12,
          "outside": 6, "absurd": 14, "structure": 12}
OVERRIDE_BASES = ("still_tank", "wave_flume", "coupled_file")  # --set parsing does not depend on the scene


def make_mutants(work: Path, seed: int = 9) -> list[Mutant]:
    work.mkdir(parents=True, exist_ok=True)
    bases = load_bases(work)
    m = Mutator(bases, work, seed)
    for base in BASES:
        rng = random.Random(f"{seed}/{base}")
        for op, n in COUNTS.items():
            getattr(m, op)(rng, base, n)
        m.raw(rng, base)
        if base in OVERRIDE_BASES:
            m.overrides(base)
        m.paths(base)
    m.coupling(random.Random(f"{seed}/coupling"), "coupled_file")
    m.series(random.Random(f"{seed}/series"), "wave_flume")
    m.big_polygon("dam_break")
    return m.out
