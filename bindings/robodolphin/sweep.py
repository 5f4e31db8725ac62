"""Sweeps of the fluke modification (k_amp, psi) and the speed optimization (SPEC §6).

Each point is computed independently in C++ (threads, GIL released): the
n-period average speed from rest and the periodic steady state (shooting,
warm-started from the end of the from-rest run).  A sweep written to an
output directory is appended chunk by chunk to ``sweep.csv``; rerunning the
same command resumes and recomputes nothing already finished.
"""

from __future__ import annotations

import csv
import hashlib
import json
import math
import os
import sys
import time
from dataclasses import dataclass
from typing import Any, Iterable, Sequence

import numpy as np

from . import _core
from . import config as _config

OBJECTIVES = ("steady", "from-rest")
MAX_AXIS = 100_000      # values per grid axis
MAX_POINTS = 1_000_000  # points per sweep (about an hour of steady-only work on 2 cores)
G = 9.81

def columns(joints: int = 3) -> tuple[str, ...]:
    """sweep.csv's columns: one torque-amplitude column per joint (3 for the paper's robot)."""
    return (
        "k_amp", "psi_deg", "fluke_amplitude_deg", "steady_speed", "mean_speed_from_rest",
        *(f"tau{k}_amplitude" for k in range(1, joints + 1)), "mean_power_w", "cost_of_transport",
        "settle_time_s", "mean_u2", "peak_alpha_deg", "status", "newton_iterations", "wall_time_s", "error",
    )


COLUMNS = columns(3)


def parse_range(text: str, name: str) -> np.ndarray:
    """``START:STOP:COUNT`` (inclusive) or a single value."""
    parts = text.split(":")
    try:
        if len(parts) == 1:
            vals = np.array([float(parts[0])])
        elif len(parts) == 3:
            start, stop, count = float(parts[0]), float(parts[1]), int(parts[2])
            if not 1 <= count <= MAX_AXIS:
                raise ValueError
            vals = np.linspace(start, stop, count)
        else:
            raise ValueError
    except ValueError:
        raise _config.ConfigError(
            f"{name} must be START:STOP:COUNT (inclusive, 1 <= COUNT <= {MAX_AXIS}) or one value, got {text!r}"
        ) from None
    if not np.all(np.isfinite(vals)):
        raise _config.ConfigError(f"{name} must be finite, got {text!r}")
    return vals


def grid_points(k_amp: Sequence[float], psi_deg: Sequence[float]) -> list[tuple[float, float]]:
    k = [float(v) for v in k_amp]
    p = [float(v) for v in psi_deg]
    if len(k) * len(p) > MAX_POINTS:
        raise _config.ConfigError(
            f"the grid has {len(k)} x {len(p)} = {len(k) * len(p)} points; at most {MAX_POINTS} per sweep"
        )
    if any(v < 0 for v in k):
        raise _config.ConfigError(f"k_amp values must be >= 0, got min {min(k)}")
    return [(a, b) for a in k for b in p]


@dataclass(frozen=True)
class SweepSettings:
    """What a sweep computes; part of the resume check."""

    steady: bool = True
    from_rest: bool = True
    from_rest_periods: float = 60.0
    rtol: float = 1e-8
    atol: float = 1e-10
    steady_rtol: float = 1e-9
    steady_atol: float = 1e-11
    steady_tol: float = 1e-8
    integrator: str = "dopri5"  # "dopri5" | "dop853" | "cvode" (from-rest runs and the steady solver)
    # Points per chunk: the unit of resume and of Dask work.  In steady-only
    # sweeps each run of equal k_amp inside a chunk is a warm-start chain, so
    # the chunking is part of what defines the numbers (never the thread count).
    # 0: one grid row (the points sharing the first k_amp), within [8, 256].
    chunk: int = 0

    def as_dict(self) -> dict:
        return dict(self.__dict__)


def settings_from_config(cfg: dict, objective: str = "steady", both: bool = True,
                         chunk: int | None = None) -> SweepSettings:
    """Both objectives by default; both=False computes only the chosen one."""
    if objective not in OBJECTIVES:
        raise _config.ConfigError(f"objective must be one of {', '.join(OBJECTIVES)}, got {objective!r}")
    if chunk is not None and not 0 <= chunk <= 100000:
        raise _config.ConfigError(f"--chunk must be in [0, 100000] (0: one grid row), got {chunk}")
    s = cfg["sim"]
    return SweepSettings(
        steady=both or objective == "steady",
        from_rest=both or objective == "from-rest",
        from_rest_periods=float(s["periods"]),
        rtol=float(s["rtol"]),
        atol=float(s["atol"]),
        integrator=str(s["integrator"]),
        chunk=chunk or SweepSettings.chunk,
    )


def row_length(points: Sequence[tuple[float, float]]) -> int:
    """Points sharing the first k_amp (a grid row), clamped to [8, 256]."""
    n = 1
    while n < len(points) and points[n][0] == points[0][0]:
        n += 1
    return min(256, max(8, n))


def chain_ids(points: Sequence[tuple[float, float]], first_index: int) -> list[int]:
    """Warm-start chains of one chunk: each run of equal k_amp, named by the
    grid index of its first point."""
    ids, start = [], first_index
    for j, p in enumerate(points):
        if j > 0 and p[0] != points[j - 1][0]:
            start = first_index + j
        ids.append(start)
    return ids


def _row(rec: dict, total_mass: float, joints: int) -> dict:
    st = rec["steady"] or {}
    ok = bool(st) and st.get("status") != "failed"
    steady_speed = st["mean_speed"] if ok else math.nan
    # Torques on the steady cycle; from the run's last period when only from-rest is computed.
    taus = (st.get("torque_amplitude") or []) if st else (rec["torque_amplitude_from_rest"] or [])
    power = st["mean_power"] if ok else math.nan
    speed_for_cot = steady_speed if st else rec["mean_speed_from_rest"]
    cot = power / (total_mass * G * abs(speed_for_cot)) if speed_for_cot and math.isfinite(power) else math.nan
    row = {
        "k_amp": rec["k_amp"],
        "psi_deg": math.degrees(rec["psi"]),
        "fluke_amplitude_deg": math.degrees(rec["fluke_amplitude"]),
        "steady_speed": steady_speed,
        "mean_speed_from_rest": rec["mean_speed_from_rest"],
        "mean_power_w": power,
        "cost_of_transport": cot,
        "settle_time_s": rec["settle_time"],
        "mean_u2": st["mean_u2"] if ok else math.nan,
        "peak_alpha_deg": math.degrees(st["peak_alpha"]) if ok else math.nan,
        "status": st["status"] if st else ("error" if rec["error"] else "ok"),
        "newton_iterations": st.get("iterations", 0) if st else 0,
        "wall_time_s": rec["wall_time"],
        "error": rec["error"],
    }
    for k in range(joints):
        row[f"tau{k + 1}_amplitude"] = taus[k] if k < len(taus) else math.nan
    return row


def evaluate_points(
    robot, base_gait, points: Sequence[tuple[float, float]], settings: SweepSettings, threads: int = 1,
    chains: Sequence[int] | None = None,
) -> list[dict]:
    """Compute the rows of the given (k_amp, psi_deg) points (C++, GIL released).

    chains: optional warm-start chain id per point (used in steady-only sweeps).
    """
    if not points:
        return []
    k = np.array([p[0] for p in points], dtype=float)
    psi = np.radians([p[1] for p in points])
    chain = None
    if chains is not None and not settings.from_rest:
        chain = np.asarray(chains, dtype=np.int64)
    recs = _core.sweep(
        robot, base_gait, k, psi,
        steady=settings.steady, from_rest=settings.from_rest,
        from_rest_periods=settings.from_rest_periods, rtol=settings.rtol, atol=settings.atol,
        steady_rtol=settings.steady_rtol, steady_atol=settings.steady_atol,
        steady_tol=settings.steady_tol, threads=threads, chain=chain, integrator=settings.integrator,
    )
    rows = [_row(r, robot.total_mass, robot.links - 1) for r in recs]
    # The row keeps the requested psi exactly (not radians round-tripped).
    for row, p in zip(rows, points):
        row["k_amp"], row["psi_deg"] = float(p[0]), float(p[1])
    return rows


def objective_value(row: dict, objective: str) -> float:
    v = row["steady_speed"] if objective == "steady" else row["mean_speed_from_rest"]
    return v if v is not None and math.isfinite(v) else -math.inf


# --- persistence -------------------------------------------------------------

def _key(k_amp: float, psi_deg: float) -> tuple[str, str]:
    return (repr(float(k_amp)), repr(float(psi_deg)))


def _fmt(v: Any) -> str:
    if isinstance(v, float):
        return repr(v)
    return str(v)


def _repair_tail(path: str) -> None:
    """Drop a last line cut off mid-write (no newline): it is not a finished row,
    and the next append must start on a line of its own."""
    with open(path, "rb+") as fh:
        data = fh.read()
        if data and not data.endswith(b"\n"):
            fh.truncate(data.rfind(b"\n") + 1)


_STATUSES = ("newton", "integration", "failed", "error", "ok")


def read_rows(path: str, joints: int = 3) -> list[dict]:
    """The finished rows of a sweep.csv; incomplete or malformed lines are skipped."""
    cols = columns(joints)
    if not os.path.exists(path):
        return []
    _repair_tail(path)
    rows = []
    with open(path, newline="") as fh:
        reader = csv.reader(fh)
        header = next(reader, None)
        if header != list(cols):
            raise _config.ConfigError(f"{path} is not a sweep.csv of this version and robot (unexpected header)")
        for fields in reader:
            if len(fields) != len(cols):
                continue
            r = dict(zip(cols, fields))
            if r["status"] not in _STATUSES:
                continue
            row: dict[str, Any] = {}
            try:
                for c in cols:
                    v = r[c]
                    if c in ("status", "error"):
                        row[c] = v
                    elif c == "newton_iterations":
                        row[c] = int(v) if v else 0
                    else:
                        row[c] = float(v) if v != "" else math.nan
            except ValueError:
                continue
            rows.append(row)
    return rows


class SweepStore:
    """sweep.csv + sweep.json in an output directory; appends finished chunks."""

    def __init__(self, out_dir: str, meta: dict, joints: int = 3):
        self.dir = out_dir
        self.columns = columns(joints)
        os.makedirs(out_dir, exist_ok=True)
        self.csv = os.path.join(out_dir, "sweep.csv")
        self.meta_path = os.path.join(out_dir, "sweep.json")
        fingerprint = {k: meta[k] for k in ("config", "settings", "points")}
        if os.path.exists(self.meta_path):
            with open(self.meta_path) as fh:
                old = json.load(fh)
            if {k: old.get(k) for k in ("config", "settings", "points")} != json.loads(json.dumps(fingerprint)):
                raise _config.ConfigError(
                    f"--out {out_dir} holds a sweep with a different configuration, settings or grid; "
                    "use a new directory (or delete sweep.json and sweep.csv)"
                )
        else:
            with open(self.meta_path, "w") as fh:
                json.dump(meta, fh, indent=2)
                fh.write("\n")
        self.rows = {(_key(r["k_amp"], r["psi_deg"])): r for r in read_rows(self.csv, joints)}
        if not os.path.exists(self.csv):
            with open(self.csv, "w", newline="") as fh:
                csv.writer(fh).writerow(self.columns)

    def done(self, point) -> bool:
        return _key(*point) in self.rows

    def append(self, rows: Iterable[dict]) -> None:
        rows = list(rows)
        with open(self.csv, "a", newline="") as fh:
            w = csv.writer(fh)
            for r in rows:
                w.writerow([_fmt(r[c]) for c in self.columns])
            fh.flush()
            os.fsync(fh.fileno())
        for r in rows:
            self.rows[_key(r["k_amp"], r["psi_deg"])] = r

    def finish(self, points) -> list[dict]:
        """Rewrite sweep.csv in point order (the same file whatever the backend)."""
        ordered = [self.rows[_key(*p)] for p in points]
        tmp = self.csv + ".tmp"
        with open(tmp, "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(self.columns)
            for r in ordered:
                w.writerow([_fmt(r[c]) for c in self.columns])
        os.replace(tmp, self.csv)
        return ordered


class Progress:
    """A one-line progress bar on stderr."""

    def __init__(self, total: int, label: str = "sweep", enabled: bool = True, already: int = 0):
        self.total, self.label, self.enabled = total, label, enabled
        self.done = already
        self.t0 = time.perf_counter()
        self.start_done = already

    def update(self, n: int) -> None:
        self.done += n
        if not self.enabled:
            return
        el = time.perf_counter() - self.t0
        rate = (self.done - self.start_done) / el if el > 0 else 0.0
        eta = (self.total - self.done) / rate if rate > 0 else math.inf
        width = 30
        fill = int(width * self.done / max(1, self.total))
        bar = "#" * fill + "-" * (width - fill)
        eta_s = f"{eta:.0f}s" if math.isfinite(eta) else "?"
        sys.stderr.write(f"\r{self.label} [{bar}] {self.done}/{self.total} {el:.1f}s eta {eta_s}")
        if self.done >= self.total:
            sys.stderr.write("\n")
        sys.stderr.flush()


def run_sweep(
    cfg: dict,
    points: Sequence[tuple[float, float]],
    settings: SweepSettings,
    *,
    jobs: int = 1,
    out_dir: str | None = None,
    progress: bool = True,
    backend: str = "threads",
    scheduler: str | None = None,
    meta_extra: dict | None = None,
    label: str = "sweep",
    stats: dict | None = None,
) -> list[dict]:
    """Rows for every point, in point order.  With out_dir: resumable on disk.

    stats, if given, receives ``computed`` (points computed by this call) and
    ``resumed`` (points found finished in out_dir).
    """
    if jobs < 1:
        raise _config.ConfigError(f"--jobs must be >= 1, got {jobs}")
    if backend not in ("threads", "dask"):
        raise _config.ConfigError(f"--backend must be threads or dask, got {backend!r}")
    robot = _config.robot(cfg)
    base = _config.core_gait(_config.base_gait(cfg))
    store = None
    if out_dir is not None:
        grid = hashlib.sha256(repr([(float(k), float(p)) for k, p in points]).encode()).hexdigest()
        meta = {"config": cfg, "settings": settings.as_dict(), "points": grid, **(meta_extra or {})}
        store = SweepStore(out_dir, json.loads(json.dumps(meta)), robot.links - 1)
    # Chunks are fixed on the whole grid (not on what is left), so a resumed
    # sweep recomputes whole chunks with the same warm-start chains.
    size = settings.chunk or row_length(points)
    chunks = [(i, list(points[i : i + size])) for i in range(0, len(points), size)]
    todo = [(i, c) for i, c in chunks if store is None or not all(store.done(p) for p in c)]
    n_todo = sum(len(c) for _, c in todo)
    if stats is not None:
        stats.update(computed=n_todo, resumed=len(points) - n_todo)
    results: dict[tuple[str, str], dict] = {}
    bar = Progress(len(points), label, progress, already=len(points) - n_todo)

    def finished(rows):
        if store is not None:
            store.append(rows)
        for r in rows:
            results[_key(r["k_amp"], r["psi_deg"])] = r
        bar.update(len(rows))

    if backend == "threads":
        # Several chunks per C++ call keep every thread busy; rows are stored per call.
        per_call = 2 * jobs
        for b in range(0, len(todo), per_call):
            batch = todo[b : b + per_call]
            pts = [p for _, c in batch for p in c]
            ids = [cid for i, c in batch for cid in chain_ids(c, i)]
            finished(evaluate_points(robot, base, pts, settings, threads=jobs, chains=ids))
    else:
        from . import distributed

        distributed.run_chunks(cfg, todo, settings, finished, scheduler=scheduler, workers=jobs)
    if store is not None:
        return store.finish(points)
    return [results[_key(*p)] for p in points]


# --- optimization --------------------------------------------------------------

def optimize(
    cfg: dict,
    rows: Sequence[dict],
    objective: str,
    bounds: tuple[tuple[float, float], tuple[float, float]],
    settings: SweepSettings,
    *,
    max_evals: int = 60,
) -> dict:
    """Refine the best grid point with bounded Nelder-Mead on (k_amp, psi_deg).

    The result is never worse than the best grid point (the best evaluation
    seen is returned) and always inside the bounds.
    """
    from scipy.optimize import minimize

    robot = _config.robot(cfg)
    base = _config.core_gait(_config.base_gait(cfg))
    finite = [r for r in rows if math.isfinite(objective_value(r, objective))]
    if not finite:
        raise RuntimeError("no grid point has a finite objective; nothing to refine")
    best_row = max(finite, key=lambda r: objective_value(r, objective))
    (k_lo, k_hi), (p_lo, p_hi) = bounds
    ks = sorted({r["k_amp"] for r in rows})
    ps = sorted({r["psi_deg"] for r in rows})
    dk = (ks[1] - ks[0]) if len(ks) > 1 else max(0.05, 0.05 * (k_hi - k_lo))
    dp = (ps[1] - ps[0]) if len(ps) > 1 else 2.0
    seen: dict[tuple[float, float], dict] = {}
    best = dict(best_row)

    def f(x):
        k = float(np.clip(x[0], k_lo, k_hi))
        p = float(np.clip(x[1], p_lo, p_hi))
        key = (k, p)
        if key not in seen:
            seen[key] = evaluate_points(robot, base, [key], settings)[0]
        row = seen[key]
        v = objective_value(row, objective)
        nonlocal best
        if v > objective_value(best, objective):
            best = dict(row)
        return -v if math.isfinite(v) else 1e6

    x0 = np.array([best_row["k_amp"], best_row["psi_deg"]])
    simplex = np.array([x0, x0 + [dk / 2, 0.0], x0 + [0.0, dp / 2]])
    simplex[:, 0] = np.clip(simplex[:, 0], k_lo, k_hi)
    simplex[:, 1] = np.clip(simplex[:, 1], p_lo, p_hi)
    if np.allclose(simplex[1], simplex[0]):
        simplex[1, 0] = np.clip(x0[0] - dk / 2, k_lo, k_hi)
    if np.allclose(simplex[2], simplex[0]):
        simplex[2, 1] = np.clip(x0[1] - dp / 2, p_lo, p_hi)
    minimize(
        f, x0, method="Nelder-Mead", bounds=[(k_lo, k_hi), (p_lo, p_hi)],
        options={"initial_simplex": simplex, "maxfev": max_evals, "xatol": 1e-3, "fatol": 1e-7},
    )
    return {
        "objective": objective,
        "k_amp": best["k_amp"],
        "psi_deg": best["psi_deg"],
        "speed": objective_value(best, objective),
        "grid_best": {"k_amp": best_row["k_amp"], "psi_deg": best_row["psi_deg"],
                      "speed": objective_value(best_row, objective)},
        "evaluations": len(seen),
        "row": best,
    }
