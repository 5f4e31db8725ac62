#!/usr/bin/env python
"""robodolphin benchmark suite: one command, figures on stdout, a dated results file.

    python benchmarks/run.py [--quick] [--out benchmarks/results]

Sections (see benchmarks/README.md):
  a  cost of one right-hand-side evaluation (lift / plate branch) and of the
     generated mass matrix + forcing alone (C++-side timing loops)
  b  one 60-period run from rest of the default robot and fitted gait
     (median wall time, RHS evaluations) at rtol 1e-8 / atol 1e-10 and rtol 1e-6
  c  one `steady` sweep point (threads=1), and one point with both objectives
  d  the paper's full k_s = 1 map, 21 x 181 points, steady only, threads = nproc
     (--quick: 3 x 5 points)
  e  1 vs 2 threads on the same points: times, speedup, identical results
  f  derivation + emission time and operations after CSE per N
  g  the NumPy/SciPy reference (benchmarks/numpy_reference.py) against the
     C++ core on the same 60-period run: wall times, ratio, agreement
  h  MuJoCo stepping a comparable 4-link planar chain with its fluid model
     (if the `mujoco` package is importable; otherwise the quoted figure)

Writes OUT/YYYY-MM-DD.json, OUT/YYYY-MM-DD.md and OUT/latest.json. Nothing
here fails on slowness; a section that raises is recorded with its error and
the others still run (the exit code is then 1).
"""

from __future__ import annotations

import argparse
import datetime as _dt
import json
import math
import os
import platform
import resource
import statistics
import subprocess
import sys
import tempfile
import time
import traceback
from importlib import metadata
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
BENCH = ROOT / "benchmarks"
if str(BENCH) not in sys.path:
    sys.path.insert(0, str(BENCH))

import robodolphin as rd  # noqa: E402
from robodolphin import _core  # noqa: E402

import numpy_reference as nr  # noqa: E402

RTOL, ATOL = 1e-8, 1e-10
QUOTED_MUJOCO = "about 5 ms per simulated second at a 1 ms Euler step"


# --------------------------------------------------------------------------- helpers
def log(msg: str) -> None:
    sys.stderr.write(msg + "\n")
    sys.stderr.flush()


def cpu_time() -> float:
    """User + system CPU time of this process, all threads (s)."""
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def timed(fn, *args, **kwargs):
    """(wall s, process CPU s, result) of one call."""
    c0 = cpu_time()
    t0 = time.perf_counter()
    out = fn(*args, **kwargs)
    return time.perf_counter() - t0, cpu_time() - c0, out


def median(xs):
    return float(statistics.median(xs))


def rel(a, b):
    """|a - b| / |b| (b the C++ value)."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    return (np.abs(a - b) / np.maximum(np.abs(b), 1e-300)).tolist()


def fmt_s(s: float) -> str:
    if s is None or not math.isfinite(s):
        return "n/a"
    if s < 1e-3:
        return f"{s * 1e6:.1f} us"
    if s < 1.0:
        return f"{s * 1e3:.1f} ms"
    return f"{s:.2f} s"


def clean(obj):
    """JSON-safe: NaN/inf -> None, numpy scalars/arrays -> Python."""
    if isinstance(obj, dict):
        return {str(k): clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [clean(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return clean(obj.tolist())
    if isinstance(obj, (np.floating, float)):
        v = float(obj)
        return v if math.isfinite(v) else None
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, (np.bool_,)):
        return bool(obj)
    return obj


def _version(dist: str) -> str | None:
    try:
        return metadata.version(dist)
    except metadata.PackageNotFoundError:
        return None


def _git(*args) -> str | None:
    try:
        out = subprocess.run(["git", "-C", str(ROOT), *args], capture_output=True, text=True, timeout=30)
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout.strip() if out.returncode == 0 else None


def machine_info() -> dict:
    cpu = None
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.lower().startswith(("model name", "hardware", "cpu model")):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    mem = None
    try:
        for line in Path("/proc/meminfo").read_text().splitlines():
            if line.startswith("MemTotal:"):
                mem = int(line.split()[1]) * 1024
                break
    except OSError:
        pass
    os_name = platform.platform()
    try:
        for line in Path("/etc/os-release").read_text().splitlines():
            if line.startswith("PRETTY_NAME="):
                os_name = f"{line.split('=', 1)[1].strip(chr(34))} ({platform.system()} {platform.release()})"
    except OSError:
        pass
    try:
        nproc = len(os.sched_getaffinity(0))
    except AttributeError:
        nproc = os.cpu_count() or 1
    rev = _git("rev-parse", "HEAD")
    status = _git("status", "--porcelain", "--untracked-files=no")
    try:
        import mujoco  # noqa: F401
        mj = _version("mujoco")
    except ImportError:
        mj = None
    return {
        "nproc": nproc,
        "cpu_count": os.cpu_count(),
        "cpu_model": cpu or platform.processor() or None,
        "memory_bytes": mem,
        "memory_gib": round(mem / 2**30, 2) if mem else None,
        "os": os_name,
        "machine": platform.machine(),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "scipy": _version("scipy"),
        "sympy": _version("sympy"),
        "robodolphin": _version("robodolphin"),
        "mujoco": mj,
        "git_revision": rev,
        "git_dirty": bool(status) if status is not None else None,
        "loadavg_start": list(os.getloadavg()) if hasattr(os, "getloadavg") else None,
    }


class Setup:
    """The default robot and gaits, built once."""

    def __init__(self):
        self.cfg = rd.load_config()
        self.robot = rd.config.robot(self.cfg)
        self.base_py = rd.config.base_gait(self.cfg)
        self.base = rd.config.core_gait(self.base_py)
        self.gait_py = rd.config.gait(self.cfg)          # commanded gait (k_amp = 1, psi = 0)
        self.gait = rd.config.core_gait(self.gait_py)
        self.period = self.gait_py.period


def sweep_points(robot, base, points, *, steady=True, from_rest=False, threads=1):
    k = np.array([p[0] for p in points], dtype=float)
    psi = np.radians([p[1] for p in points])
    return _core.sweep(robot, base, k, psi, steady=steady, from_rest=from_rest, threads=threads)


# --------------------------------------------------------------------------- sections
def sec_a_rhs(S: Setup, quick: bool) -> dict:
    evals = 200_000 if quick else 1_000_000
    reps = 3 if quick else 5
    out = {"evaluations_per_repeat": evals, "repeats": reps}
    for name, fn in (
        ("rhs_lift", lambda: _core.bench_rhs(S.robot, S.gait, evals, "lift")),
        ("rhs_plate", lambda: _core.bench_rhs(S.robot, S.gait, evals, "plate")),
        ("mass_forcing", lambda: _core.bench_model(S.robot, evals)),
    ):
        fn()  # warm-up
        ns = [float(fn()[0]) for _ in range(reps)]
        out[name] = {"ns_median": median(ns), "ns_min": min(ns), "ns_all": ns}
    out["figures"] = [
        ["RHS evaluation, lift branch", f"{out['rhs_lift']['ns_median']:.0f} ns"],
        ["RHS evaluation, plate branch", f"{out['rhs_plate']['ns_median']:.0f} ns"],
        ["generated mass matrix + forcing alone", f"{out['mass_forcing']['ns_median']:.0f} ns"],
    ]
    return out


def sec_b_simulate(S: Setup, quick: bool) -> dict:
    reps = 3 if quick else 7
    periods = 60.0
    out = {"periods": periods, "repeats": reps, "simulated_seconds": periods * S.period, "runs": {}}
    figs = []
    for label, rtol, atol in (("rtol1e-8", RTOL, ATOL), ("rtol1e-6", 1e-6, ATOL)):
        walls, cpus, cwalls, res = [], [], [], None
        _core.simulate(S.robot, S.gait, periods=periods, rtol=rtol, atol=atol)  # warm-up
        for _ in range(reps):
            w, c, res = timed(_core.simulate, S.robot, S.gait, periods=periods, rtol=rtol, atol=atol)
            walls.append(w)
            cpus.append(c)
            cwalls.append(float(res["wall_time"]))
        m = median(walls)
        out["runs"][label] = {
            "rtol": rtol, "atol": atol,
            "wall_s_median": m, "wall_s_min": min(walls), "wall_s_all": walls,
            "cpu_s_median": median(cpus), "core_wall_s_median": median(cwalls),
            "rhs_evals": int(res["rhs_evals"]), "steps": int(res["steps"]),
            "stall_switches": res["stall_switches"],
            "mean_speed_from_rest": float(res["mean_speed"]),
            "ms_per_simulated_second": 1e3 * m / (periods * S.period),
            "ns_per_rhs_eval_overall": 1e9 * m / max(1, int(res["rhs_evals"])),
        }
        r = out["runs"][label]
        figs.append([f"60-period run from rest, rtol {rtol:g}",
                     f"{fmt_s(m)} (median of {reps}), {r['rhs_evals']} RHS evals, "
                     f"{r['ms_per_simulated_second']:.2f} ms per simulated s"])
    a, b = out["runs"]["rtol1e-8"], out["runs"]["rtol1e-6"]
    out["mean_speed_rel_diff_1e-6_vs_1e-8"] = abs(b["mean_speed_from_rest"] - a["mean_speed_from_rest"]) / abs(
        a["mean_speed_from_rest"])
    figs.append(["mean speed from rest, rtol 1e-8 / 1e-6",
                 f"{a['mean_speed_from_rest']:.6f} / {b['mean_speed_from_rest']:.6f} m/s "
                 f"(rel. diff {out['mean_speed_rel_diff_1e-6_vs_1e-8']:.1e})"])
    out["figures"] = figs
    return out


C_POINTS = [(1.0, 0.0), (1.0, 25.0), (0.5, 60.0), (0.8, 120.0), (0.2, 170.0), (0.7, 90.0), (0.3, 10.0)]


def sec_c_point(S: Setup, quick: bool) -> dict:
    pts = C_POINTS[:2] if quick else C_POINTS
    out = {"points": [list(p) for p in pts]}
    for label, from_rest in (("steady", False), ("both", True)):
        per = []
        for p in pts:
            w, c, recs = timed(sweep_points, S.robot, S.base, [p], steady=True, from_rest=from_rest, threads=1)
            r = recs[0]
            st = r["steady"] or {}
            per.append({
                "k_amp": p[0], "psi_deg": p[1], "wall_s": w, "cpu_s": c, "core_wall_s": float(r["wall_time"]),
                "status": st.get("status"), "iterations": st.get("iterations"),
                "periods_integrated": st.get("periods_integrated"),
                "steady_rhs_evals": st.get("rhs_evals"),
                "steady_speed": st.get("mean_speed"),
                "mean_speed_from_rest": r["mean_speed_from_rest"] if from_rest else None,
                "error": r["error"] or None,
            })
        ws = [q["wall_s"] for q in per]
        out[label] = {"per_point": per, "wall_s_median": median(ws), "wall_s_min": min(ws),
                      "cpu_s_median": median([q["cpu_s"] for q in per]),
                      "wall_s_max": max(ws)}
    out["figures"] = [
        ["one steady sweep point (threads=1)",
         f"{fmt_s(out['steady']['wall_s_median'])} median over {len(pts)} points "
         f"({fmt_s(out['steady']['wall_s_min'])} .. {fmt_s(out['steady']['wall_s_max'])})"],
        ["one point, both objectives (steady + 60 periods from rest)",
         f"{fmt_s(out['both']['wall_s_median'])} median over {len(pts)} points"],
    ]
    return out


def _intervals(xs):
    """Contiguous runs of a sorted list of grid values (step = smallest gap)."""
    if not xs:
        return []
    step = min((b - a for a, b in zip(xs, xs[1:])), default=1.0)
    runs = [[xs[0], xs[0]]]
    for x in xs[1:]:
        if x - runs[-1][1] <= step * 1.5:
            runs[-1][1] = x
        else:
            runs.append([x, x])
    return runs


def _map_summary(pts, speeds, statuses) -> dict:
    out = {"status_counts": statuses}
    if np.any(np.isfinite(speeds)):
        i = int(np.nanargmax(speeds))
        out["best"] = {"k_amp": pts[i][0], "psi_deg": pts[i][1], "steady_speed": float(speeds[i])}
        neg = [pts[j][1] for j, p in enumerate(pts) if p[0] == 1.0 and np.isfinite(speeds[j]) and speeds[j] < 0]
        out["negative_speed_psi_intervals_at_k1"] = _intervals(neg)
    return out


def sec_d_map(S: Setup, quick: bool, nproc: int) -> dict:
    """The map twice: (1) every point independent, one _core.sweep call (as the
    brief's API); (2) the project's sweep layer (sweep.run_sweep, steady only),
    which warm-starts each grid row as a chain."""
    from robodolphin import sweep as rsweep

    if quick:
        ks = [0.0, 0.5, 1.0]
        psis = [0.0, 45.0, 90.0, 135.0, 180.0]
    else:
        ks = [round(0.05 * i, 10) for i in range(21)]
        psis = [float(i) for i in range(181)]
    pts = [(k, p) for k in ks for p in psis]
    threads = nproc
    out = {
        "variant": "quick (3 x 5 points)" if quick else "full k_s = 1 map (21 x 181 points)",
        "quick": quick, "k_amp": ks, "psi_deg": psis, "points": len(pts), "threads": threads,
        "objective": "steady (from_rest=False)",
    }
    # (1) independent points
    w, c, recs = timed(sweep_points, S.robot, S.base, pts, steady=True, from_rest=False, threads=threads)
    speeds = np.array([(r["steady"] or {}).get("mean_speed", math.nan)
                       if (r["steady"] or {}).get("status") not in (None, "failed") else math.nan
                       for r in recs], dtype=float)
    statuses: dict[str, int] = {}
    for r in recs:
        st = (r["steady"] or {}).get("status", "error") if not r["error"] else "error"
        statuses[st] = statuses.get(st, 0) + 1
    pw = float(sum(r["wall_time"] for r in recs))
    ind = {"api": "_core.sweep(robot, base, k, psi, steady=True, from_rest=False, threads=nproc)",
           "wall_s": w, "wall_s_per_point": w / len(pts), "cpu_s": c, "cpu_s_per_point": c / len(pts),
           "cpus_busy": c / w if w > 0 else None,
           "sum_point_wall_s": pw, "mean_point_wall_s": pw / len(pts),
           "periods_integrated_mean": float(np.mean([(r["steady"] or {}).get("periods_integrated", 0)
                                                     for r in recs])),
           **_map_summary(pts, speeds, statuses)}
    out["independent"] = ind
    # (2) the project's sweep layer: warm-start chains along grid rows
    settings = rsweep.settings_from_config(S.cfg, "steady", both=False)
    w2, c2, rows = timed(rsweep.run_sweep, S.cfg, pts, settings, jobs=threads, progress=False)
    speeds2 = np.array([r["steady_speed"] for r in rows], dtype=float)
    st2: dict[str, int] = {}
    for r in rows:
        st2[r["status"]] = st2.get(r["status"], 0) + 1
    diff = np.abs(speeds2 - speeds)
    ch = {"api": "robodolphin.sweep.run_sweep(cfg, points, settings_from_config(cfg, 'steady', both=False), "
                 "jobs=nproc) (rows warm-started as chains)",
          "settings": settings.as_dict(),
          "wall_s": w2, "wall_s_per_point": w2 / len(pts), "cpu_s": c2, "cpu_s_per_point": c2 / len(pts),
          "cpus_busy": c2 / w2 if w2 > 0 else None,
          "max_abs_speed_diff_vs_independent": float(np.nanmax(diff)) if np.any(np.isfinite(diff)) else None,
          **_map_summary(pts, speeds2, st2)}
    out["chained"] = ch
    label = "k_s = 1 map" + (" (QUICK variant, 15 points)" if quick else f" ({len(pts)} points)")
    figs = [
        [label + f", steady, {threads} threads, independent points",
         f"{fmt_s(w)} total, {fmt_s(w / len(pts))} per point, "
         f"{fmt_s(c / len(pts))} CPU per point; {c / w:.2f} CPUs busy"],
        [label + f", steady, {threads} threads, sweep layer (row chains)",
         f"{fmt_s(w2)} total, {fmt_s(w2 / len(pts))} per point, "
         f"{fmt_s(c2 / len(pts))} CPU per point; {c2 / w2:.2f} CPUs busy; "
         f"max abs speed diff vs independent {ch['max_abs_speed_diff_vs_independent']:.1e} m/s"],
    ]
    if "best" in ind:
        b = ind["best"]
        neg = ", ".join(f"{a:g}-{z:g}" for a, z in ind.get("negative_speed_psi_intervals_at_k1", []))
        figs.append(["  map optimum (grid)",
                     f"k_amp {b['k_amp']:g}, psi {b['psi_deg']:g} deg, {b['steady_speed']:.4f} m/s; "
                     f"negative speed at k_amp 1 for psi {neg or 'none'} deg; statuses {statuses}"])
    out["figures"] = figs
    return out


def _canonical(recs) -> str:
    keep = []
    for r in recs:
        d = {k: v for k, v in r.items() if k != "wall_time" and k != "wall_time_s"}
        keep.append(d)
    return json.dumps(clean(keep), sort_keys=True)


def sec_e_threads(S: Setup, quick: bool) -> dict:
    """Independent points through _core.sweep, and the chained sweep layer, each
    with 1 and 2 threads on the same points."""
    from robodolphin import sweep as rsweep

    if quick:
        pts = [(k, p) for k in (0.5, 1.0) for p in (0.0, 60.0, 150.0)]
    else:
        pts = [(k, p) for k in (0.2, 0.4, 0.6, 0.8, 1.0) for p in (0.0, 25.0, 50.0, 75.0, 100.0, 125.0, 150.0, 175.0)]
    out = {"points": len(pts), "objective": "steady (from_rest=False)"}
    res = {}
    for th in (1, 2):
        w, c, recs = timed(sweep_points, S.robot, S.base, pts, steady=True, from_rest=False, threads=th)
        out[f"threads{th}_wall_s"] = w
        out[f"threads{th}_cpu_s"] = c
        out[f"threads{th}_cpus_busy"] = c / w if w > 0 else None
        res[th] = recs
    out["speedup"] = out["threads1_wall_s"] / out["threads2_wall_s"]
    out["identical"] = _canonical(res[1]) == _canonical(res[2])
    settings = rsweep.settings_from_config(S.cfg, "steady", both=False)
    ch = {}
    rows = {}
    for th in (1, 2):
        w, c, rows[th] = timed(rsweep.run_sweep, S.cfg, pts, settings, jobs=th, progress=False)
        ch[f"jobs{th}_wall_s"] = w
        ch[f"jobs{th}_cpu_s"] = c
        ch[f"jobs{th}_cpus_busy"] = c / w if w > 0 else None
    ch["speedup"] = ch["jobs1_wall_s"] / ch["jobs2_wall_s"]
    ch["identical"] = _canonical(rows[1]) == _canonical(rows[2])
    out["sweep_layer"] = ch
    out["figures"] = [
        [f"{len(pts)} steady points, 1 vs 2 threads (independent)",
         f"{fmt_s(out['threads1_wall_s'])} vs {fmt_s(out['threads2_wall_s'])}: "
         f"speedup {out['speedup']:.2f}x (CPUs busy {out['threads1_cpus_busy']:.2f} / "
         f"{out['threads2_cpus_busy']:.2f}); results identical: {out['identical']}"],
        [f"{len(pts)} steady points, jobs 1 vs 2 (sweep layer, row chains)",
         f"{fmt_s(ch['jobs1_wall_s'])} vs {fmt_s(ch['jobs2_wall_s'])}: "
         f"speedup {ch['speedup']:.2f}x (CPUs busy {ch['jobs1_cpus_busy']:.2f} / "
         f"{ch['jobs2_cpus_busy']:.2f}); results identical: {ch['identical']}"],
    ]
    return out


_DERIVE_SNIPPET = r"""
import json, sys, time
sys.path.insert(0, sys.argv[1])
t0 = time.perf_counter()
import derive.emit as e
t_import = time.perf_counter() - t0
inner = e.derive
spent = {}
def timed_derive(*a, **k):
    t = time.perf_counter()
    try:
        return inner(*a, **k)
    finally:
        spent["derive"] = time.perf_counter() - t
e.derive = timed_derive
t0 = time.perf_counter()
c0 = time.process_time()
m = e.write_model(int(sys.argv[2]), sys.argv[3])
total = time.perf_counter() - t0
cpu = time.process_time() - c0
print(json.dumps({"import_s": t_import, "total_s": total, "cpu_s": cpu, "derive_s": spent.get("derive"),
                  "ops": m["operations_after_cse"], "sympy": m["sympy"]}))
"""


def sec_f_derive(S: Setup, quick: bool) -> dict:
    ns = [2, 3, 4] if quick else [2, 3, 4, 6, 8]
    out = {"method": "derive.emit.write_model(N, tmpdir) in a fresh interpreter per N", "per_N": {}}
    figs = []
    for n in ns:
        with tempfile.TemporaryDirectory() as tmp:
            p = subprocess.run([sys.executable, "-c", _DERIVE_SNIPPET, str(ROOT), str(n), tmp],
                               capture_output=True, text=True)
        if p.returncode != 0:
            raise RuntimeError(f"derivation N={n} failed: {p.stderr.strip()[-2000:]}")
        d = json.loads(p.stdout.strip().splitlines()[-1])
        d["emit_s"] = d["total_s"] - d["derive_s"] if d.get("derive_s") is not None else None
        out["per_N"][str(n)] = d
        ops = d["ops"]
        figs.append([f"derive + emit N = {n}",
                     f"{fmt_s(d['total_s'])} (derive {fmt_s(d['derive_s'])}, emit {fmt_s(d['emit_s'])}); "
                     f"ops after CSE: M {ops.get('mass_matrix')}, F {ops.get('forcing')}, "
                     f"fused M+F {ops.get('mass_forcing_sc')}"])
    out["figures"] = figs
    return out


def _params_match(cfg: dict, params: dict) -> bool:
    merged = dict(cfg["robot"])
    merged.update(cfg["hydro"])
    return all(merged.get(k) == v for k, v in params.items())


def sec_g_numpy(S: Setup, quick: bool) -> dict:
    periods = 10.0 if quick else 60.0
    reps = 2 if quick else 5
    params = nr.load_params()
    out = {"periods": periods, "rtol": RTOL, "atol": ATOL, "method": "solve_ivp DOP853 with events",
           "gait": "fitted default gait (robodolphin.config.gait(cfg), k_amp=1, psi=0)",
           "same_parameters": _params_match(S.cfg, params),
           "variant": "quick (10 periods)" if quick else "full (60 periods)"}
    # C++ core, same process, same run (50 samples per period, like the reference's output)
    _core.simulate(S.robot, S.gait, periods=periods, rtol=RTOL, atol=ATOL)
    walls, cpus = [], []
    for _ in range(reps):
        w, c, cres = timed(_core.simulate, S.robot, S.gait, periods=periods, rtol=RTOL, atol=ATOL,
                        samples_per_period=50)
        walls.append(w)
        cpus.append(c)
    cpp_wall = median(walls)
    # C++ with 400 samples per period for the torque amplitudes (the reference's dense 400)
    dense = _core.simulate(S.robot, S.gait, periods=periods, rtol=RTOL, atol=ATOL, samples_per_period=400)
    model = nr.ReferenceModel(params)
    ref_gait = nr.gait_callable(S.gait_py)
    w_ref, c_ref, (ref, ginfo) = timed(nr.simulate_retrying_guard, model, ref_gait, periods, S.gait_py.omega,
                                rtol=RTOL, atol=ATOL, amp_samples=400)
    cpp_speed = float(dense["mean_speed"])
    cpp_tau = [float(v) for v in dense["torque_amplitude"]]
    out.update({
        "cpp_wall_s_median": cpp_wall, "cpp_wall_s_all": walls, "cpp_rhs_evals": int(cres["rhs_evals"]),
        "cpp_cpu_s_median": median(cpus), "numpy_wall_s": w_ref, "numpy_cpu_s": c_ref,
        "ratio_cpu_time": c_ref / median(cpus) if median(cpus) > 0 else None, "numpy_integration_s": float(ref["integration_time"]),
        "numpy_nfev": int(ref["nfev"]), "numpy_dynamics_evals": int(ref["n_rhs"]),
        "numpy_us_per_dynamics_eval": 1e6 * float(ref["integration_time"]) / max(1, int(ref["n_rhs"])),
        "numpy_segments": int(ref["n_segments"]), "numpy_guard": ginfo["guard"],
        "numpy_failed_guards": ginfo["failed_guards"],
        "ratio_numpy_over_cpp": w_ref / cpp_wall,
        "ratio_integration_only": float(ref["integration_time"]) / cpp_wall,
        "cpp_mean_speed_from_rest": cpp_speed, "numpy_mean_speed_from_rest": float(ref["mean_u1"]),
        "mean_speed_rel_diff": rel(ref["mean_u1"], cpp_speed),
        "cpp_torque_amplitude": cpp_tau,
        "numpy_torque_amplitude": [float(v) for v in ref["torque_amplitudes"]],
        "torque_amplitude_rel_diff": rel(ref["torque_amplitudes"], cpp_tau),
        "last_period_speed_cpp": float(dense["period_mean_speed"][-1]),
        "last_period_speed_numpy": float(ref["period_mean_speeds"][-1]),
    })
    tr = ", ".join(f"{v:.1e}" for v in out["torque_amplitude_rel_diff"])
    note = "" if not ginfo["failed_guards"] else (
        f" [reference needed guard={ginfo['guard']:g}; {len(ginfo['failed_guards'])} offsets hit 'no progress']")
    out["figures"] = [
        [f"NumPy/SciPy reference vs C++, {periods:g} periods, rtol 1e-8",
         f"{fmt_s(w_ref)} vs {fmt_s(cpp_wall)}: ratio {out['ratio_numpy_over_cpp']:.0f}x "
         f"({out['numpy_dynamics_evals']} vs {out['cpp_rhs_evals']} RHS evals, "
         f"{out['numpy_us_per_dynamics_eval']:.0f} us per NumPy RHS){note}"],
        ["  agreement: mean speed from rest",
         f"{out['numpy_mean_speed_from_rest']:.7f} vs {cpp_speed:.7f} m/s (rel {out['mean_speed_rel_diff']:.1e})"],
        ["  agreement: torque amplitudes (last period)",
         " / ".join(f"{a:.4f}" for a in out["numpy_torque_amplitude"]) + " vs "
         + " / ".join(f"{a:.4f}" for a in cpp_tau) + f" N m (rel {tr})"],
    ]
    return out


MJCF = """
<mujoco model="robodolphin-4link-planar">
  <!-- comparable to the paper's robot: 4 links in a vertical plane, free head
       (x, z slides + pitch hinge), 3 hinge joints driven by position servos;
       inertia-based fluid model (geoms have fluidshape none), no gravity
       (weight and buoyancy cancel in the paper's model). -->
  <option timestep="0.001" integrator="Euler" density="1000" viscosity="0.0009" gravity="0 0 0"/>
  <worldbody>
    <body name="head" pos="0 0 0">
      <joint name="x" type="slide" axis="1 0 0"/>
      <joint name="z" type="slide" axis="0 0 1"/>
      <joint name="pitch" type="hinge" axis="0 1 0"/>
      <geom type="box" size="0.18 0.09 0.09" mass="7.23"/>
      <body name="l2" pos="-0.18 0 0">
        <joint name="j1" type="hinge" axis="0 1 0"/>
        <geom type="box" size="0.05 0.02 0.04" pos="-0.05 0 0" mass="0.0845"/>
        <body name="l3" pos="-0.10 0 0">
          <joint name="j2" type="hinge" axis="0 1 0"/>
          <geom type="box" size="0.05 0.02 0.04" pos="-0.05 0 0" mass="0.0845"/>
          <body name="fluke" pos="-0.10 0 0">
            <joint name="j3" type="hinge" axis="0 1 0"/>
            <geom type="box" size="0.06 0.12 0.005" pos="-0.03 0 0" mass="0.4845"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <position joint="j1" kp="50"/>
    <position joint="j2" kp="20"/>
    <position joint="j3" kp="20"/>
  </actuator>
</mujoco>
"""


def sec_h_mujoco(S: Setup, quick: bool) -> dict:
    quoted = {"measured": False, "quoted_reference": QUOTED_MUJOCO,
              "quoted_ms_per_simulated_second": 5.0,
              "note": "quoted in the issue, NOT measured here"}
    try:
        import mujoco
    except ImportError as e:
        out = {"available": False, "reason": f"mujoco not importable: {e}", **quoted}
        out["figures"] = [["MuJoCo 4-link chain, fluid model, 1 ms Euler",
                           f"not available; quoted (not measured): {QUOTED_MUJOCO}"]]
        return out
    m = mujoco.MjModel.from_xml_string(MJCF)
    d = mujoco.MjData(m)
    sim_s = 1.0 if quick else 10.0
    n = int(round(sim_s / m.opt.timestep))
    # the fitted gait's joint angles as the servo set points
    t = np.arange(n) * m.opt.timestep
    ctrl = np.asarray(S.gait_py.theta(t), dtype=float)
    out = {"available": True, "measured": True, "mujoco": mujoco.__version__, "timestep": m.opt.timestep,
           "integrator": "Euler", "fluid": "inertia-based (density 1000, viscosity 9e-4)",
           "simulated_seconds": sim_s, "steps": n, "model": "4 boxes, masses as Table 1, position servos",
           "quoted_reference": QUOTED_MUJOCO}
    # (1) mj_step alone in a Python loop, set points written each step
    def loop():
        mujoco.mj_resetData(m, d)
        for i in range(n):
            d.ctrl[:] = ctrl[i]
            mujoco.mj_step(m, d)

    runs = [timed(loop)[:2] for _ in range(3)]
    out["python_loop_ms_per_simulated_second"] = 1e3 * median([r[0] for r in runs]) / sim_s
    out["python_loop_cpu_ms_per_simulated_second"] = 1e3 * median([r[1] for r in runs]) / sim_s
    out["mean_forward_speed"] = float(d.qpos[0] / d.time) if d.time > 0 else None
    # (2) the C-side rollout (no Python per step), if this version has it
    try:
        from mujoco import rollout
        mujoco.mj_resetData(m, d)
        spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
        s0 = np.zeros(mujoco.mj_stateSize(m, spec))
        mujoco.mj_getState(m, d, s0, spec)
        ws, cs = [], []
        for _ in range(3):
            w, c, _r = timed(rollout.rollout, m, d, s0[None, :], ctrl[None, :, :])
            ws.append(w)
            cs.append(c)
        out["rollout_ms_per_simulated_second"] = 1e3 * median(ws) / sim_s
        out["rollout_cpu_ms_per_simulated_second"] = 1e3 * median(cs) / sim_s
        out["us_per_step"] = 1e6 * median(ws) / n
    except Exception as e:  # noqa: BLE001 - optional API
        out["rollout_error"] = repr(e)
    out["figures"] = [["MuJoCo 4-link chain, fluid model, 1 ms Euler (measured)",
                       f"{out['python_loop_ms_per_simulated_second']:.2f} ms per simulated s (Python loop, "
                       f"CPU {out['python_loop_cpu_ms_per_simulated_second']:.2f})"
                       + (f", {out['rollout_ms_per_simulated_second']:.2f} ms (C rollout, "
                          f"{out['us_per_step']:.2f} us per step)" if "us_per_step" in out else "")
                       + f"; quoted: {QUOTED_MUJOCO}"]]
    return out


SECTIONS = [
    ("a_rhs", "cost of one RHS evaluation", sec_a_rhs),
    ("b_simulate", "one 60-period run from rest", sec_b_simulate),
    ("c_sweep_point", "one sweep point", sec_c_point),
    ("d_full_map", "the k_s = 1 map", sec_d_map),
    ("e_threads", "1 vs 2 threads", sec_e_threads),
    ("f_derivation", "derivation and emission per N", sec_f_derive),
    ("g_numpy_reference", "NumPy/SciPy reference vs C++", sec_g_numpy),
    ("h_mujoco", "MuJoCo comparison", sec_h_mujoco),
]


def markdown(results: dict) -> str:
    m = results["machine"]
    lines = [
        f"# robodolphin benchmarks, {results['date']}" + (" (QUICK variant)" if results["quick"] else ""),
        "",
        f"Machine: {m['nproc']} CPUs ({m['cpu_model']}), {m['memory_gib']} GiB, {m['os']}; "
        f"Python {m['python']}, NumPy {m['numpy']}, SciPy {m['scipy']}, SymPy {m['sympy']}; "
        f"git {m['git_revision'] or '?'}{' (dirty)' if m['git_dirty'] else ''}; "
        f"load average at start {', '.join(f'{x:.2f}' for x in (m['loadavg_start'] or []))}.",
        "",
        "| section | figure | value |",
        "|---|---|---|",
    ]
    for key, title, _ in SECTIONS:
        sec = results["sections"].get(key, {})
        if "error" in sec:
            lines.append(f"| {key[0]} {title} | ERROR | {sec['error']} |")
            continue
        for label, value in sec.get("figures", []):
            lines.append(f"| {key[0]} | {label.strip()} | {value.replace('|', '/')} |")
    lines.append("")
    lines.append(f"Total benchmark wall time: {fmt_s(results['total_wall_s'])}.")
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description="robodolphin benchmarks (see benchmarks/README.md)")
    ap.add_argument("--quick", action="store_true", help="tiny variant of every section (smoke test)")
    ap.add_argument("--out", default=str(BENCH / "results"), help="results directory (default benchmarks/results)")
    ap.add_argument("--only", default=None, help="comma-separated section letters to run (e.g. a,b)")
    args = ap.parse_args(argv)
    only = set(args.only.split(",")) if args.only else None

    t_start = time.perf_counter()
    now = _dt.datetime.now().astimezone()
    machine = machine_info()
    log(f"robodolphin benchmarks{' (quick)' if args.quick else ''}: {machine['nproc']} CPUs, "
        f"{machine['cpu_model']}, git {machine['git_revision']}")
    S = Setup()
    results = {"date": now.date().isoformat(), "datetime": now.isoformat(timespec="seconds"),
               "quick": args.quick, "machine": machine, "sections": {}}
    failed = False
    for key, title, fn in SECTIONS:
        if only is not None and key[0] not in only:
            continue
        log(f"[{key[0]}] {title} ...")
        t0 = time.perf_counter()
        try:
            if key == "d_full_map":
                data = fn(S, args.quick, machine["nproc"])
            else:
                data = fn(S, args.quick)
        except Exception as e:  # noqa: BLE001 - record and go on
            failed = True
            data = {"error": f"{type(e).__name__}: {e}", "traceback": traceback.format_exc()}
            log(f"[{key[0]}] FAILED: {data['error']}")
        data["section_wall_s"] = time.perf_counter() - t0
        results["sections"][key] = data
        for label, value in data.get("figures", []):
            log(f"    {label}: {value}")
    machine["loadavg_end"] = list(os.getloadavg()) if hasattr(os, "getloadavg") else None
    results["total_wall_s"] = time.perf_counter() - t_start
    results = clean(results)

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    stem = results["date"] + ("-quick" if args.quick else "")
    js = json.dumps(results, indent=2, allow_nan=False) + "\n"
    md = markdown(results)
    paths = {"json": out / f"{stem}.json", "md": out / f"{stem}.md", "latest": out / "latest.json"}
    paths["json"].write_text(js)
    paths["md"].write_text(md)
    paths["latest"].write_text(js)
    print(md, end="")
    print("Results: " + ", ".join(str(p) for p in paths.values()))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
