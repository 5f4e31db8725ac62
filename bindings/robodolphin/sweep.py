"""Sweeps of the fluke modification (k_amp, psi) over a grid (docs/model.md, "Speed optimization").

This module owns the grid and the run: it builds the chunks, skips what the
store in ``out_dir`` already holds, hands the rest to a backend (threads or
Dask) with an evaluator from :mod:`robodolphin.evaluate`, and writes each
chunk's rows to the store as it completes.  The refinement of the best grid
point is :func:`optimize` (from :mod:`robodolphin.optimize`).
"""

from __future__ import annotations

import functools
import hashlib
import json
from typing import Sequence

import numpy as np

from . import config as _config
from .backends import BACKENDS
from .backends import dask as _dask
from .backends import threads as _threads
from .evaluate import (  # noqa: F401  (the sweep's vocabulary, re-exported)
    COLUMNS, G, OBJECTIVES, SweepSettings, chain_ids, columns, compute_chunk, evaluate_points,
    objective_value, row_length, settings_from_config,
)
from .optimize import optimize  # noqa: F401
from .progress import Progress
from .store import SweepStore, _key, read_rows  # noqa: F401

MAX_AXIS = 100_000      # values per grid axis
MAX_POINTS = 1_000_000  # points per sweep (about an hour of steady-only work on 2 cores)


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
    if backend not in BACKENDS:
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
        def evaluate_batch(batch, threads):
            pts = [p for _, c in batch for p in c]
            ids = [cid for i, c in batch for cid in chain_ids(c, i)]
            return evaluate_points(robot, base, pts, settings, threads=threads, chains=ids)

        _threads.run_chunks(todo, evaluate_batch, finished, jobs=jobs)
    else:
        evaluate = functools.partial(compute_chunk, json.dumps(cfg, sort_keys=True), settings.as_dict())
        _dask.run_chunks(todo, evaluate, finished, scheduler=scheduler, workers=jobs)
    if store is not None:
        return store.finish(points)
    return [results[_key(*p)] for p in points]
