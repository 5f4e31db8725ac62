"""The paper's map under other readings of what the paper leaves open (docs/model.md §13).

Each reading is a set of configuration values (and the objective: the limit
cycle, or the paper's eq. 26 mean over n periods from rest) applied on top of
the configuration.  For each, the paper's five headline features are computed
with the project's own machinery (resumable sweeps under the output
directory, their refinement by ``robodolphin.sweep.optimize``):

1. the baseline speed (k_amp = 1, psi = 0);
2. the k_s = 1 map (k_amp in [0, 1] x psi in [0, 180] deg) and its refined optimum;
3. the psi band of negative speed at k_amp = 1 (edges interpolated between grid points);
4. the k_s = 0.5 pi / b map and its optimum (b: the amplitude of what k_amp scales);
5. the torque amplitudes on the steady cycle at the baseline and at the k_s = 1 optimum;

and their distances from the paper's values (``robodolphin.paper``).  The
verdict (``CRITERION``) looks only at the map's shape: the speeds and
torques scale with the unstated coefficients (the report's sensitivity table).
"""

from __future__ import annotations

import copy
import math
import os
import time
from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np

from . import config as _config
from . import evaluate
from . import point
from . import reconcile_pool
from . import study
from .paper import PAPER
from .progress import phase
from .provenance import provenance
from .writers import atomic_open, cell, write_csv, write_json

ADDED_MASS_ON = object()  # hydro.C_a = 1 on every link (the other extension's key; used when it exists)


@dataclass(frozen=True)
class Reading:
    """One reading: configuration values on top of the configuration, and the objective."""

    name: str                                   # short id (its sweeps go to OUT/<name>/)
    label: str                                  # what it reads differently
    values: tuple[tuple[str, Any], ...] = ()    # (section.key, value) pairs
    objective: str = "steady"                   # "steady" (limit cycle) or "from-rest" (eq. 26)
    periods: float | None = None                # sim.periods of a from-rest reading

    @property
    def parts(self) -> tuple[str, ...]:
        return tuple(k for k, _ in self.values) + (("sim.periods",) if self.periods else ())

    def config(self, cfg: dict) -> dict:
        out = copy.deepcopy(cfg)
        for key, value in self.values:
            section, name = key.split(".")
            if value is ADDED_MASS_ON:
                old = out[section][name]
                n = len(out["robot"]["mass"])
                value = [1.0] * n if isinstance(old, list) else 1.0
            _config.set_value(out, key, value)
        if self.periods is not None:
            out["sim"]["periods"] = self.periods
        _config.validate(out)
        return out

    def describe(self) -> str:
        parts = [f"`{k}={_literal(v)}`" for k, v in self.values]
        if self.objective == "from-rest":
            parts.append(f"objective from rest, n = {self.periods:g}")
        return ", ".join(parts) or "the configuration as given"


def _literal(v: Any) -> str:
    if v is ADDED_MASS_ON:
        return "1 per link"
    return f'"{v}"' if isinstance(v, str) else f"{v}"


PITCH = ("gait.fluke_reference", "pitch")
LAG = ("gait.psi_sense", "lag")
SAMPLES = ("gait.psi_unit", "samples")
SIN = ("hydro.plate_model", "sin")
ADDED = ("hydro.C_a", ADDED_MASS_ON)

SINGLE = (
    Reading("model", "this model: fluke joint angle, psi a phase lead, limit cycle"),
    Reading("pitch", "fluke pitch relative to the head modified", (PITCH,)),
    Reading("lag", "psi a lag", (LAG,)),
    Reading("samples", "psi in fit samples (T/M each)", (SAMPLES,)),
    Reading("rest20", "mean from rest over 20 periods", (), "from-rest", 20.0),
    Reading("rest60", "mean from rest over 60 periods", (), "from-rest", 60.0),
    Reading("rest200", "mean from rest over 200 periods", (), "from-rest", 200.0),
    Reading("plate_sin", "plate force weighted by abs(sin alpha)", (SIN,)),
    Reading("added_mass", "added mass on (C_a = 1)", (ADDED,)),
)
# The most promising combinations, chosen from the single readings' results (docs/model.md §13): the
# pitch reference brings the band's lower edge to the paper's 35 deg; a lag puts the optimum of the
# mean from rest inside the map (at 23-33 deg for n = 20..60); the sin plate lifts the lagged map.
COMBINED = (
    Reading("pitch+rest60", "pitch, mean from rest over 60 periods", (PITCH,), "from-rest", 60.0),
    Reading("pitch+sin", "pitch, abs(sin alpha) plate", (PITCH, SIN)),
    Reading("lag+rest60", "lag, mean from rest over 60 periods", (LAG,), "from-rest", 60.0),
    Reading("lag+rest200", "lag, mean from rest over 200 periods", (LAG,), "from-rest", 200.0),
    Reading("pitch+lag+rest60", "pitch, lag, mean from rest over 60 periods", (PITCH, LAG), "from-rest", 60.0),
    Reading("pitch+lag+sin", "pitch, lag, abs(sin alpha) plate", (PITCH, LAG, SIN)),
    Reading("pitch+added_mass", "pitch, added mass on", (PITCH, ADDED)),
    Reading("pitch+lag+rest60+added_mass", "pitch, lag, mean from rest over 60 periods, added mass on",
            (PITCH, LAG, ADDED), "from-rest", 60.0),
)

GRIDS = {
    # (k_amp count at k_s = 1, psi count, k_amp count at k_s = 0.5 pi / b, psi count, refinement evaluations)
    "quick": (3, 13, 3, 7, 8),
    "default": (11, 37, 9, 19, 30),
    "full": (21, 181, 17, 46, 60),
}
BAND = PAPER["ks1_negative_psi_deg"]
# How near the refined k_s = 1 optimum must be to the paper's (1, 25 deg): the default grid's steps, fixed so
# that the verdict does not depend on the grid size.
TOLERANCE = {"k_amp": 0.1, "psi_deg": 5.0}
CRITERION = ("consistent: the refined k_s = 1 optimum within 0.1 in k_amp and 5 deg in psi (the default grid's "
             "steps) of the paper's (1, 25 deg), and the negative-speed band at k_amp = 1 overlapping the paper's (35, 103) deg by at "
             "least half of their union (intersection over union >= 0.5); partly: one of the two; ruled out: "
             "neither; unresolved: more than a tenth of the map points failed (the solver found no limit cycle and "
             "could not tell why), so the map's shape is not known. Points whose motion has no periodic orbit "
             "(docs/model.md §8.2: it stays bounded and never settles) are a finding, not a failure: the "
             "verdict is judged on the points with a limit cycle and states the share of the map without "
             "one. Speeds and torque amplitudes are reported with their distances but do "
             "not enter the verdict: they move with the unstated coefficients (the report's sensitivity table).")
# Above this fraction of failed map points a reading's map has holes its optimum and band may hide in.
MAX_FAILED_FRACTION = 0.1


def readings(names: Sequence[str] | None = None) -> list[Reading]:
    """The readings to evaluate: every one, or those named (ConfigError for an unknown name)."""
    every = list(SINGLE + COMBINED)
    if names is not None:
        known = {r.name for r in every}
        if isinstance(names, str) or not names:
            raise _config.ConfigError(f"--readings (names) must name at least one reading, got {names!r} "
                                      f"(known: {', '.join(sorted(known))})")
        bad = [n for n in names if n not in known]
        if bad:
            raise _config.ConfigError(f"unknown reading(s) {', '.join(bad)} (known: {', '.join(sorted(known))})")
        every = [r for r in every if r.name in names]
    return every


def negative_band(psi: Sequence[float], speed: Sequence[float]) -> list[tuple[float, float]]:
    """psi intervals (deg) of negative speed, each inner edge interpolated linearly between its grid points
    (a failed point, NaN, ends an interval at the last negative point)."""
    neg = [math.isfinite(v) and v < 0 for v in speed]
    out, i, n = [], 0, len(psi)
    while i < n:
        if not neg[i]:
            i += 1
            continue
        j = i
        while j + 1 < n and neg[j + 1]:
            j += 1
        lo = psi[i] if i == 0 or not math.isfinite(speed[i - 1]) else _zero(psi, speed, i - 1)
        hi = psi[j] if j == n - 1 or not math.isfinite(speed[j + 1]) else _zero(psi, speed, j)
        out.append((float(lo), float(hi)))
        i = j + 1
    return out


def _zero(psi, speed, i) -> float:
    a, b = speed[i], speed[i + 1]
    return float(psi[i] + (psi[i + 1] - psi[i]) * a / (a - b))


def overlap(band: Sequence[tuple[float, float]], ref: tuple[float, float] = BAND) -> float:
    """Intersection over union (0..1) of the band's intervals and ``ref``."""
    inter = sum(max(0.0, min(b, ref[1]) - max(a, ref[0])) for a, b in band)
    union = sum(b - a for a, b in band) + (ref[1] - ref[0]) - inter
    return inter / union if union > 0 else 0.0


def _speed_column(objective: str) -> str:
    return "mean_speed_from_rest" if objective == "from-rest" else "steady_speed"


def _rel(values: Sequence[float], paper: Sequence[float]) -> float:
    """Largest relative deviation from the paper's values (NaN when any value is missing)."""
    d = [abs(v / p - 1.0) for v, p in zip(values, paper)]
    return max(d) if d and all(math.isfinite(x) for x in d) else math.nan


def evaluate_reading(cfg: dict, reading: Reading, size: str = "default", *, jobs: int = 1,
                     out: str | None = None, progress: bool = True) -> dict:
    """The five features of one reading and their distances from the paper's values."""
    t0 = time.perf_counter()
    rcfg = reading.config(cfg)
    obj = reading.objective
    kc1, pc, kcm, pcm, evals = GRIDS[size]
    settings = point.settings_from_config(rcfg, obj, both=False)
    sub = (lambda name: os.path.join(out, reading.name, name)) if out else (lambda name: None)
    column = _speed_column(obj)

    m1 = study.map_and_optimize(rcfg, np.linspace(0.0, 1.0, kc1), np.linspace(0.0, 180.0, pc), obj, settings,
                                jobs=jobs, out_dir=sub("ks1"), progress=progress, label=f"{reading.name}: k_s=1",
                                max_evals=evals)
    rows1, opt1 = m1.rows, m1.optimum
    at_one = sorted((r for r in rows1 if r["k_amp"] == 1.0), key=lambda r: r["psi_deg"])
    band = negative_band([r["psi_deg"] for r in at_one], [r[column] for r in at_one])
    base_row = at_one[0]
    ref = evaluate.rows_at(rcfg, [(1.0, PAPER["ks1_psi_deg"])], settings)[0]

    ks = study.ks_max(rcfg)
    mm = study.map_and_optimize(rcfg, np.linspace(0.0, ks, kcm), np.linspace(0.0, 180.0, pcm), obj, settings,
                                jobs=jobs, out_dir=sub("ksmax"), progress=progress,
                                label=f"{reading.name}: k_s=max", max_evals=evals)
    rowsm, optm = mm.rows, mm.optimum

    # Torque amplitudes on the steady cycle (the paper's Fig. 7: after the steady state is reached).
    steady = point.settings_from_config(rcfg, "steady", both=False)
    tb, ta, t25 = evaluate.rows_at(
        rcfg, [(1.0, 0.0), (opt1["k_amp"], opt1["psi_deg"]), (1.0, PAPER["ks1_psi_deg"])], steady)
    joints = len(rcfg["robot"]["mass"]) - 1
    lead_before = fluke_lead(rcfg, 1.0, 0.0)
    lead_after = fluke_lead(rcfg, opt1["k_amp"], opt1["psi_deg"])
    tau_before, tau_after = point.torques(tb, joints), point.torques(ta, joints)
    baseline = base_row[column]
    f = {
        "name": reading.name, "label": reading.label, "definition": reading.describe(), "objective": obj,
        "periods": reading.periods,
        "baseline_speed": baseline,
        "ks1_optimum": {"k_amp": opt1["k_amp"], "psi_deg": opt1["psi_deg"], "speed": opt1["speed"],
                        "grid_best": opt1["grid_best"], "evaluations": opt1["evaluations"]},
        "speed_at_paper_optimum": ref[column],
        # The paper's optimum gait (1, 25 deg) in this reading: tau_1 against the baseline's, the fluke's lead.
        "paper_optimum_torque_ratio": t25["tau1_amplitude"] / tb["tau1_amplitude"],
        "paper_optimum_fluke_lead_deg": fluke_lead(rcfg, 1.0, PAPER["ks1_psi_deg"]),
        "negative_band_deg": band,
        "ks_max": ks,
        "ksmax_optimum": {"k_amp": optm["k_amp"], "psi_deg": optm["psi_deg"], "speed": optm["speed"],
                          "grid_best": optm["grid_best"], "evaluations": optm["evaluations"]},
        "torque_before": tau_before,
        "torque_after": tau_after,
        "torque_ratio": tau_after[0] / tau_before[0] if tau_before[0] else math.nan,
        "fluke_lead_deg": {"before": lead_before, "after": lead_after},
        "grid_steps": {"k_amp": m1.k_amp[1] - m1.k_amp[0], "psi_deg": m1.psi_deg[1] - m1.psi_deg[0]},
        "failed_points": sum(r["status"] in ("failed", "error") for r in rows1 + rowsm),
        "no_orbit_points": sum(r["status"] == point.NO_ORBIT for r in rows1 + rowsm),
        "map_points": len(rows1) + len(rowsm),
    }
    f["distance"] = distances(f)
    f["criteria"], f["verdict"] = judge(f)
    f["wall_time_s"] = time.perf_counter() - t0
    return f


def fluke_lead(cfg: dict, k_amp: float, psi_deg: float) -> float:
    """How far the commanded fluke joint leads the joint before it (deg, in (-180, 180]): the phases of
    their fundamentals (docs/model.md §7.6).  The paper: after the optimization "nearly in phase"."""
    ph = _config.gait(cfg, k_amp, psi_deg).phases()
    return math.degrees(math.remainder(float(ph[-1] - ph[-2]), 2.0 * math.pi))


def distances(f: dict) -> dict:
    """Each feature minus the paper's (relative for the torques: the largest over the joints)."""
    o1, om = f["ks1_optimum"], f["ksmax_optimum"]
    return {
        "baseline_speed": f["baseline_speed"] - PAPER["baseline_steady_speed"],
        "ks1_k_amp": o1["k_amp"] - PAPER["ks1_k_amp"],
        "ks1_psi_deg": o1["psi_deg"] - PAPER["ks1_psi_deg"],
        "ks1_speed": o1["speed"] - PAPER["ks1_speed"],
        "gain_at_paper_optimum": (f["speed_at_paper_optimum"] - f["baseline_speed"])
        - (PAPER["ks1_speed"] - PAPER["baseline_steady_speed"]),
        "band_overlap": overlap(f["negative_band_deg"]),
        "ksmax_k_amp": om["k_amp"] - PAPER["ksmax_k_amp"],
        "ksmax_psi_deg": om["psi_deg"] - PAPER["ksmax_psi_deg"],
        "torque_before_rel": _rel(f["torque_before"], PAPER["torque_before"]),
        "torque_after_rel": _rel(f["torque_after"], PAPER["torque_after"]),
        "torque_ratio": f["torque_ratio"] - PAPER["torque_after"][0] / PAPER["torque_before"][0],
    }


def judge(f: dict) -> tuple[dict, str]:
    """(the two shape criteria, the verdict) by ``CRITERION``."""
    d = f["distance"]
    optimum = abs(d["ks1_k_amp"]) <= TOLERANCE["k_amp"] and abs(d["ks1_psi_deg"]) <= TOLERANCE["psi_deg"]
    band = d["band_overlap"] >= 0.5
    verdict = "consistent" if optimum and band else "partly" if optimum or band else "ruled out"
    if f.get("failed_points", 0) > MAX_FAILED_FRACTION * f.get("map_points", math.inf):
        verdict = "unresolved"
    return {"optimum_near_25_deg": optimum, "band_overlaps_35_103": band}, verdict


def run(cfg: dict, out: str | None, *, size: str = "default", jobs: int = 1, progress: bool = True,
        names: Sequence[str] | None = None, argv=None, write: bool = True, concurrent: bool | None = None) -> dict:
    """Every reading's features; with ``out``: the sweeps under it and reconcile.csv/.json/.md.

    ``concurrent`` (default on; 17 quick readings, 2 threads: 38.8 s one at a time, 24.1 s two at a
    time): with ``jobs`` >= 2 and several readings, up to ``reconcile_pool.MAX_READING_WORKERS``
    readings run at a time, each in a spawned process (so a script calling this needs the ``if
    __name__ == "__main__":`` guard that ``multiprocessing`` asks for); the numbers are those of one
    reading at a time."""
    if size not in GRIDS:
        raise _config.ConfigError(f"size must be one of {', '.join(GRIDS)}, got {size!r}")
    t0 = time.perf_counter()
    todo = readings(names)
    if concurrent is None:
        concurrent = True
    workers = min(jobs, len(todo), reconcile_pool.MAX_READING_WORKERS) if concurrent else 1
    if workers > 1:
        rows = reconcile_pool.run_concurrently(evaluate_reading, readings, cfg, todo, size, jobs, out, progress, workers)
    else:
        rows = []
        for r in todo:
            phase(f"reconcile: {r.name} ({r.label})", progress)
            rows.append(evaluate_reading(cfg, r, size, jobs=jobs, out=out, progress=progress))
    summary = {
        "rows": rows, "criterion": CRITERION, "paper": PAPER, "size": size,
        "grids": dict(zip(("ks1_k_amp", "ks1_psi", "ksmax_k_amp", "ksmax_psi", "refinement_evaluations"),
                          GRIDS[size])),
        "jobs": jobs, "reading_workers": max(workers, 1), "wall_time_s": time.perf_counter() - t0,
    }
    if out and write:
        os.makedirs(out, exist_ok=True)
        write_json(os.path.join(out, "reconcile.json"), {**summary, "provenance": provenance(cfg, argv)})
        write_csv(os.path.join(out, "reconcile.csv"), CSV_COLUMNS, ([cell(v) for v in csv_row(f)] for f in rows))
        with atomic_open(os.path.join(out, "reconcile.md")) as fh:
            fh.write("\n".join(["# Readings of the paper: the reconciliation study", "", *markdown(summary)[2:],
                                ""]))
        summary["files"] = {k: os.path.join(out, f"reconcile.{k}") for k in ("csv", "json", "md")}
    return summary


CSV_COLUMNS = (
    "reading", "label", "definition", "objective", "baseline_speed", "d_baseline_speed",
    "ks1_k_amp", "ks1_psi_deg", "ks1_speed", "d_ks1_k_amp", "d_ks1_psi_deg", "d_ks1_speed",
    "speed_at_1_25", "d_gain_at_1_25", "negative_band_deg", "band_overlap",
    "ks_max", "ksmax_k_amp", "ksmax_psi_deg", "ksmax_speed", "d_ksmax_k_amp", "d_ksmax_psi_deg",
    "tau_before", "d_tau_before_rel", "tau_after", "d_tau_after_rel", "tau1_ratio", "d_tau1_ratio",
    "fluke_lead_before_deg", "fluke_lead_after_deg", "tau1_ratio_at_1_25", "fluke_lead_at_1_25_deg",
    "optimum_near_25_deg", "band_overlaps_35_103", "verdict", "failed_points", "no_orbit_points", "map_points",
    "wall_time_s",
)


def csv_row(f: dict) -> list:
    d, o1, om = f["distance"], f["ks1_optimum"], f["ksmax_optimum"]
    return [f["name"], f["label"], f["definition"], f["objective"], f["baseline_speed"], d["baseline_speed"],
            o1["k_amp"], o1["psi_deg"], o1["speed"], d["ks1_k_amp"], d["ks1_psi_deg"], d["ks1_speed"],
            f["speed_at_paper_optimum"], d["gain_at_paper_optimum"], band_text(f["negative_band_deg"]),
            d["band_overlap"], f["ks_max"], om["k_amp"], om["psi_deg"], om["speed"], d["ksmax_k_amp"],
            d["ksmax_psi_deg"], " / ".join(f"{v:.4f}" for v in f["torque_before"]), d["torque_before_rel"],
            " / ".join(f"{v:.4f}" for v in f["torque_after"]), d["torque_after_rel"], f["torque_ratio"],
            d["torque_ratio"], f["fluke_lead_deg"]["before"], f["fluke_lead_deg"]["after"],
            f["paper_optimum_torque_ratio"], f["paper_optimum_fluke_lead_deg"],
            f["criteria"]["optimum_near_25_deg"], f["criteria"]["band_overlaps_35_103"], f["verdict"],
            f["failed_points"], f.get("no_orbit_points", 0), f["map_points"], f["wall_time_s"]]


def band_text(band: Sequence[tuple[float, float]]) -> str:
    return " U ".join(f"[{a:.1f}, {b:.1f}]" for a, b in band) or "none"


def _n(x: Any, nd: int = 3, sign: bool = False) -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "n/a"
    return f"{x:+.{nd}f}" if sign else f"{x:.{nd}f}"


def table(rows: Sequence[dict]) -> list[str]:
    """The reconciliation table: reading -> each feature's value (its distance from the paper's)."""
    P = PAPER
    ratio = P["torque_after"][0] / P["torque_before"][0]
    lines = [
        "| reading | baseline (m/s) | k_s = 1 optimum (k*, psi*): speed | "
        "negative band at k = 1 (deg) | k_s = 0.5π/b optimum (k*, psi*) | torques before (N m) | "
        "torques after (N m): τ1 after / before | fluke lead on the joint before it, before → after | verdict |",
        "|---|---|---|---|---|---|---|---|---|",
        f"| **paper** | {P['baseline_steady_speed']} | (1, 25°): {P['ks1_speed']} | (35, 103) | "
        f"(3.8, 2°) | {' / '.join(map(str, P['torque_before']))} | {' / '.join(map(str, P['torque_after']))}: "
        f"{ratio:.3f} | not stated → nearly in phase (advanced) | |",
    ]
    for f in rows:
        d, o1, om = f["distance"], f["ks1_optimum"], f["ksmax_optimum"]
        lines.append(
            f"| {f['name']}: {f['label']} | {_n(f['baseline_speed'])} ({_n(d['baseline_speed'], sign=True)}) | "
            f"({_n(o1['k_amp'], 2)}, {_n(o1['psi_deg'], 1)}°): {_n(o1['speed'])} "
            f"(Δk {_n(d['ks1_k_amp'], 2, True)}, Δψ {_n(d['ks1_psi_deg'], 1, True)}°, "
            f"Δv {_n(d['ks1_speed'], sign=True)}) | "
            f"{band_text(f['negative_band_deg'])} (IoU {_n(d['band_overlap'], 2)}) | "
            f"({_n(om['k_amp'], 2)}, {_n(om['psi_deg'], 1)}°) of k_s {_n(f['ks_max'], 2)} "
            f"(Δk {_n(d['ksmax_k_amp'], 2, True)}, Δψ {_n(d['ksmax_psi_deg'], 1, True)}°) | "
            f"{' / '.join(_n(v) for v in f['torque_before'])} ({_n(100 * d['torque_before_rel'], 0)} %) | "
            f"{' / '.join(_n(v) for v in f['torque_after'])} ({_n(100 * d['torque_after_rel'], 0)} %): "
            f"{_n(f['torque_ratio'])} ({_n(d['torque_ratio'], sign=True)}) | "
            f"{_n(f['fluke_lead_deg']['before'], 1, True)}° → {_n(f['fluke_lead_deg']['after'], 1, True)}° | "
            f"**{f['verdict']}**{_orbit_note(f)} |")
    return lines


def paper_optimum_table(rows: Sequence[dict]) -> list[str]:
    """The paper's optimum gait (1, 25 deg) in each reading, against what the paper says of it."""
    P = PAPER
    lines = ["| reading | speed at (1, 25°) − baseline (m/s) | τ1 at (1, 25°) / baseline | "
             "fluke lead on the joint before it at (1, 25°) |", "|---|---|---|---|",
             f"| **paper** | {P['ks1_speed'] - P['baseline_steady_speed']:+.3f} | "
             f"{P['torque_after'][0] / P['torque_before'][0]:.3f} | nearly in phase (advanced) |"]
    for f in rows:
        lines.append(f"| {f['name']} | {_n(f['speed_at_paper_optimum'] - f['baseline_speed'], sign=True)} "
                     f"(Δ {_n(f['distance']['gain_at_paper_optimum'], sign=True)}) | "
                     f"{_n(f['paper_optimum_torque_ratio'])} | {_n(f['paper_optimum_fluke_lead_deg'], 1, True)}° |")
    return lines


def markdown(s: dict) -> list[str]:
    """The study's section of report.md (and the body of reconcile.md)."""
    rows = s["rows"]
    g = s["grids"]
    lines = [
        "## Readings of the paper (reconciliation)",
        "",
        "The paper's five headline features, computed under readings of what the paper leaves open (what",
        "the fluke modification acts on, the sense and unit of psi, the objective, the plate force, added",
        "mass), one at a time and in combinations (docs/model.md §13 defines each; `robodolphin reconcile`).",
        f"Grids: k_s = 1 on {g['ks1_k_amp']} x {g['ks1_psi']} points (k_amp 0..1 x psi 0..180 deg), "
        f"k_s = 0.5π/b on {g['ksmax_k_amp']} x {g['ksmax_psi']}, each optimum refined by Nelder-Mead "
        f"(at most {g['refinement_evaluations']} evaluations). Speeds are limit-cycle means, or means from rest",
        "for the from-rest readings; torque amplitudes are on the steady cycle (the paper's Fig. 7).",
        "Distances from the paper's values are in parentheses (torques: the largest relative deviation).",
        "",
        "| reading | definition |",
        "|---|---|",
        *[f"| {f['name']} | {f['definition']} |" for f in rows],
        "",
        *table(rows),
        "",
        f"Criterion: {s['criterion']}",
        "",
    ]
    for verdict in ("consistent", "partly", "ruled out", "unresolved"):
        names = [f"{f['name']}" + (f" ({f['failed_points']} of {f['map_points']} map points failed)"
                                   if verdict == "unresolved" else "") + _orbit_note(f)
                 for f in rows if f["verdict"] == verdict]
        if names or verdict != "unresolved":
            lines.append(f"- **{verdict}**: {', '.join(names) if names else 'none'}")
    lines += ["", *findings(rows), "", "The paper's own optimum gait, (k_amp, psi) = (1, 25°), in each reading "
              "(speeds as above, torques on the steady cycle):", "", *paper_optimum_table(rows)]
    failed = sum(f["failed_points"] for f in rows)
    orbitless = sum(f.get("no_orbit_points", 0) for f in rows)
    w = s.get("reading_workers", 1)
    lines += ["", f"{len(rows)} readings in {s['wall_time_s']:.1f} s on {s['jobs']} thread(s)"
              + (f", {w} readings at a time" if w > 1 else "")
              + (f"; {failed} map points failed (left out)" if failed else "")
              + (f"; {orbitless} map points have no periodic orbit (docs/model.md §8.2: left out of the speeds, "
                 "a finding)" if orbitless else "") + "."]
    return lines


def _orbit_note(f: dict) -> str:
    """`` (no periodic orbit on 21 % of the map)`` for a reading with such points, else empty."""
    n = f.get("no_orbit_points", 0)
    return f" (no periodic orbit on {100 * n / f['map_points']:.0f} % of the map)" if n else ""


def findings(rows: Sequence[dict]) -> list[str]:
    """What the table shows, feature by feature (sentences computed from the rows)."""
    if not rows:
        return []
    ok = [f for f in rows if math.isfinite(f["distance"]["ks1_psi_deg"])]
    near = min(ok, key=lambda f: abs(f["distance"]["ks1_psi_deg"])) if ok else None
    band = max(rows, key=lambda f: f["distance"]["band_overlap"])
    nearer = [f["name"] for f in rows
              if abs(f["fluke_lead_deg"]["after"]) < abs(f["fluke_lead_deg"]["before"]) - 0.5]
    grows = [f["name"] for f in rows if math.isfinite(f["torque_ratio"]) and f["torque_ratio"] > 1.05]
    out = []
    if near is not None:
        o = near["ks1_optimum"]
        out.append(f"- Closest k_s = 1 optimum: {near['name']}, ({o['k_amp']:.2f}, {o['psi_deg']:.1f}°) at "
                   f"{_n(o['speed'])} m/s, {_n(o['speed'] - near['baseline_speed'], sign=True)} m/s above its "
                   f"baseline (paper: +{PAPER['ks1_speed'] - PAPER['baseline_steady_speed']:.3f}).")
    out.append(f"- Closest negative band: {band['name']}, {band_text(band['negative_band_deg'])} deg "
               f"(intersection over union {band['distance']['band_overlap']:.2f} with (35, 103)).")
    out.append("- The optimized fluke comes nearer to in phase with the joint before it (the paper's Fig. 4b: "
               f"\"advanced to nearly in phase with θ3\") in: {', '.join(nearer) or 'none'}.")
    out.append(f"- τ1 grows by more than 5 % at the optimum (the paper: ×{PAPER['torque_after'][0] / PAPER['torque_before'][0]:.3f}) "
               f"in: {', '.join(grows) or 'none'}.")
    return out


def summary_lines(s: dict) -> list[str]:
    out = [f"reconcile: {len(s['rows'])} readings in {s['wall_time_s']:.1f} s"]
    for f in s["rows"]:
        o = f["ks1_optimum"]
        out.append(f"  {f['name']:<16} baseline {_n(f['baseline_speed'], 4)}, optimum ({o['k_amp']:.2f}, "
                   f"{o['psi_deg']:.1f} deg) {_n(o['speed'], 4)}, band {band_text(f['negative_band_deg'])}: "
                   f"{f['verdict']}{_orbit_note(f)}")
    return out
