"""Sweeps over a grid, in one direction: parse, validate, plan, run on a backend, store, export.

=========  =============================  =====================================================
step       module                         what it does
=========  =============================  =====================================================
parse      ``robodolphin.vary``           keys and ``--vary`` ranges into axes, axes into points
validate   ``robodolphin.request``        every input checked, every configuration built
plan       ``robodolphin.plan``           groups, chunks, warm-start chains, hashes, what is stored
run        ``robodolphin.evaluate``       the plan's points on the C++ core, through a backend
store      ``robodolphin.store``          each finished point committed (SQLite)
export     ``robodolphin.export``         sweep.csv, sweep.json, sweep.nc read back from the store
=========  =============================  =====================================================

This module is the driver that calls them in that order (``run_sweep``, ``run_grid``), and the
plan of a sweep without running it (``plan_sweep``).  What one point computes and the columns it
reports are ``robodolphin.point``; the refinement of the best grid point is
``robodolphin.optimize``.
"""

from __future__ import annotations

import contextlib
import functools
import json
from typing import Sequence

from . import _core
from . import evaluate
from . import evidence
from . import export
from . import plan as _plan
from . import request
from . import spatial as _spatial
from . import vary
from .backends import dask as _dask
from .backends import threads as _threads
from .canonical import digest
from .optimize import optimize  # noqa: F401  (the sweep's vocabulary, re-exported)
from .point import (  # noqa: F401  (the sweep's vocabulary, re-exported)
    OBJECTIVES, SweepSettings, columns, objective_value, reported_value, settings_from_config,
)
from .progress import Progress
from .export import read_csv_rows  # noqa: F401  (re-exported)
from .store import DB_NAME, SweepStore, stored_rows
from .vary import FLUKE_KEYS, MAX_POINTS, Axis, grid_points  # noqa: F401  (the grid's vocabulary, re-exported)
from .evaluate import evaluate_points  # noqa: F401  (re-exported)


def parse_range(text: str, name: str):
    """The values of a range: ``START:STOP:COUNT`` (inclusive) or a single value (``vary.parse_values``).

    Args:
        text: The range as written.
        name: The option it came from, for the error message.

    Returns:
        The values.
    """
    return vary.parse_values(text, name)


def _axes(axes) -> list[Axis]:
    if isinstance(axes, (str, bytes)) or not hasattr(axes, "__iter__"):
        raise TypeError(f"axes must be a list of robodolphin.vary.Axis, got {type(axes).__name__} {axes!r}"[:160])
    axes = list(axes)
    for a in axes:
        if not isinstance(a, Axis):
            raise TypeError(f"axes must hold robodolphin.vary.Axis values (rd.vary.parse_vary({a!r}) makes one "
                            f"from text), got {type(a).__name__} {a!r}"[:200])
    return axes


def run_grid(cfg: dict, axes: Sequence[Axis], settings: SweepSettings, **kwargs):
    """Sweep the Cartesian grid of ``axes`` and return it as an xarray Dataset.

    Args:
        cfg: The configuration.
        axes: The grid's axes (``vary.parse_vary("KEY=START:STOP:COUNT")``), the first varying slowest.
        settings: The sweep settings (``sweep.settings_from_config``).
        **kwargs: The options of ``run_sweep`` (``jobs``, ``out_dir``, ``backend``, ...); with
            ``out_dir`` the Dataset is also written as ``sweep.nc``.

    Returns:
        The Dataset: one dimension per key with its values, every output column a variable with its
        unit, the configuration and the settings as attributes (``robodolphin.gridded``).

    Raises:
        TypeError: ``axes`` is not a list of ``vary.Axis`` (a string such as ``"hydro.rho=1:2:2"`` is
            made into one by ``vary.parse_vary``).
        ValueError: A bad key, value or option (``run_sweep``'s checks).
    """
    from .gridded import to_dataset

    axes = _axes(axes)
    points = vary.grid(axes)
    request.check_axes(axes)
    keys = [a.key for a in axes]
    rows = run_sweep(cfg, points, settings, keys=keys, grid_axes=axes, **kwargs)
    return to_dataset(rows, keys, [a.values for a in axes], len(cfg["robot"]["mass"]) - 1,
                      {"config": cfg, "settings": settings.as_dict(), "keys": keys})


def plan_sweep(cfg: dict, points: Sequence[Sequence[float]], settings: SweepSettings, *,
               keys: Sequence[str] = FLUKE_KEYS, out_dir: str | None = None) -> _plan.Plan:
    """The plan of a sweep, nothing computed and nothing written: ``robodolphin sweep --plan``.

    Args:
        cfg: The configuration.
        points: The points, each a value of every key in ``keys``.
        settings: What each point computes.
        keys: The varied keys.
        out_dir: The sweep's directory: the plan says which points its store already holds (read
            without its lock; a directory that does not exist holds none).

    Returns:
        The plan (``plan.Plan``: ``lines()`` to print, ``as_dict()`` for JSON).

    Raises:
        ConfigError: A bad key, value or point, or ``out_dir`` holds another sweep.
    """
    p = _plan.make(request.check(cfg, keys, points, settings))
    return p if out_dir is None else p.with_stored(stored_rows(out_dir, p.base, p.hashes))


def run_sweep(
    cfg: dict,
    points: Sequence[Sequence[float]],
    settings: SweepSettings,
    *,
    keys: Sequence[str] = FLUKE_KEYS,
    jobs: int = 1,
    out_dir: str | None = None,
    progress: bool = True,
    backend: str = "threads",
    scheduler: str | None = None,
    meta_extra: dict | None = None,
    label: str = "sweep",
    stats: dict | None = None,
    grid_axes: Sequence[Axis] | None = None,
) -> list[dict]:
    """Evaluate every point; rows in point order.

    Every point is checked before anything is computed. With ``out_dir`` the points are stored as
    they finish (``DIR/sweep.sqlite``) and a rerun resumes: a point is reused only when the hash
    of everything that defines its numbers matches. On an interruption (KeyboardInterrupt) or a
    store error, every finished point is already in the store and the exports hold them.

    Args:
        cfg: The configuration.
        points: The points, each a value of every key in ``keys``.
        settings: What each point computes (``settings_from_config``: the objectives, the chunks).
        keys: The varied keys: default the paper's ``(gait.k_amp, gait.psi_deg)``; any numeric
            configuration keys (``robodolphin.vary``).
        jobs: Threads, or Dask workers.
        out_dir: A directory for the store and its exports: ``sweep.sqlite``, ``sweep.csv`` and
            ``sweep.json`` (and ``sweep.nc`` with ``grid_axes``). The CLI's ``sweep`` also draws
            its map (``speed_map.png``/``sweep.png``); this function draws no figure.
        progress: Show a progress bar (on stderr, or in a notebook).
        backend: ``threads`` (in this process) or ``dask``.
        scheduler: The Dask scheduler's address (None: a LocalCluster of ``jobs`` workers).
        meta_extra: Entries added to ``sweep.json``.
        label: The progress bar's label.
        stats: If given, receives ``computed`` (points computed by this call), ``resumed`` (points
            found finished in the store) and ``finished``.
        grid_axes: The axes whose grid the points are: then ``sweep.nc`` is exported too.

    Returns:
        One row (dict) per point: the columns of ``point.columns`` (``steady_speed``,
        ``mean_speed_from_rest``, ``tau1_amplitude``.., ``status``, ``error``, ...).

    Raises:
        ConfigError: A point's value is out of range, or ``out_dir`` holds another sweep.
        KeyboardInterrupt: Ctrl-C; the finished points are kept.
    """
    p = _plan.make(request.check(cfg, keys, points, settings, jobs=jobs, backend=backend, scheduler=scheduler))
    results: list[dict | None] = [None] * len(p.points)
    store = None
    if out_dir is not None:
        store = SweepStore(out_dir, p.base)
        stored = store.done(p.hashes)
        p = p.with_stored(stored)
        for i in p.stored:
            results[i] = stored[p.hashes[i]]
    tasks = p.tasks()
    n_todo = sum(len(t) for _, t in tasks)
    if stats is not None:
        stats.update(computed=n_todo, resumed=len(p.points) - n_todo)
    bar = Progress(len(p.points), label, progress, already=len(p.points) - n_todo)

    def finished(items) -> None:
        for i, r in items:
            if store is not None and results[i] is None:
                store.add(p.hashes[i], p.points[i], r, p.code)
            results[i] = r
        bar.update(len(items))

    failure: BaseException | None = None
    try:
        _run(p, tasks, finished, jobs, backend, scheduler)
    except BaseException as e:
        failure = e
        raise
    finally:
        bar.close()
        _judge(results, p)
        if store is not None:
            _export(store, results, p, cfg, meta_extra, grid_axes, stats, failure)
        elif stats is not None:
            stats["finished"] = sum(r is not None for r in results)
    return results  # every entry is a row: an interruption raised above


def _judge(results: list, p: _plan.Plan) -> None:
    """Each row's ``warnings`` column from its group's configuration (``robodolphin.evidence``), in place: a row
    resumed from the store is judged by today's ``[warnings]`` thresholds (they are not part of its identity)."""
    lims: dict[int, evidence.Limits] = {}
    for i, r in enumerate(results):
        if r is None:
            continue
        g = p.group[i]
        if g not in lims:
            lims[g] = evidence.limits(json.loads(p.groups[g].config), p.settings.from_rest_periods)
        r["warnings"] = evidence.point_text(r, lims[g])


def _run(p: _plan.Plan, tasks, finished, jobs: int, backend: str, scheduler: str | None) -> None:
    """Step 4: the plan's chunks left to compute, on the backend; ``finished`` gets (grid index, row) pairs."""
    if backend == "threads":
        flag = _core.StopFlag()

        def evaluate_batch(batch, threads, put):
            points = [t for _, chunk in batch for t in chunk]
            evaluate.run(p.groups, p.keys, p.settings, points, threads=threads,
                         on_row=lambda i, row: put((i, row)), stop=flag)

        _threads.run_chunks(tasks, evaluate_batch, finished, jobs=jobs, stop=flag.set)
    else:
        compute = functools.partial(evaluate.compute_chunk, p.groups, p.keys, p.settings.as_dict())
        _dask.run_chunks(tasks, compute, finished, scheduler=scheduler, workers=jobs)


def _export(store, results, p: _plan.Plan, cfg, meta_extra, grid_axes, stats, failure: BaseException | None) -> None:
    """Step 6, after the run however it ended: read back what is stored, export it, checkpoint and close.

    The exports are read back from the database, so they hold exactly what is stored (a point
    committed just as an interruption arrived included).  After an interruption only sweep.csv and
    sweep.json are written (the NetCDF export costs a second of imports: it is written when the sweep
    completes).  An error of the run (a full disk in the store) is never masked by one of the exports:
    it is the one raised, with a note when the exports could not be updated.
    """
    stats = {} if stats is None else stats
    try:
        with contextlib.suppress(Exception):
            stored = store.done(p.hashes)
            for i, h in enumerate(p.hashes):
                if results[i] is None and h in stored:
                    results[i] = stored[h]
        stats["finished"] = sum(r is not None for r in results)
        stats["exported"] = []
        keys = list(p.keys)
        meta = {"config": cfg, "settings": p.settings.as_dict(), "keys": keys,
                "points": digest([list(q) for q in p.points]), "store": DB_NAME, "finished": stats["finished"],
                "total": len(p.points), **(meta_extra or {})}
        grid = None
        if grid_axes is not None and failure is None:
            grid = (keys, [a.values for a in grid_axes], p.joints,
                    {k: meta[k] for k in ("config", "settings", "keys", "provenance") if k in meta})
        try:
            spatial = bool(_spatial.joint_axes(cfg))  # a spatial robot's rows carry the path's columns
            export.write(store.dir, columns(p.joints, keys, spatial), results, meta, store.path, grid,
                         stats["exported"])
        except (Exception, KeyboardInterrupt) as e:
            if failure is None:
                raise
            stats["export_error"] = f"{type(e).__name__}: {e}" if not str(e) else str(e)
    finally:
        store.close()
