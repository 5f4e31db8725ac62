"""Step 4 of a sweep (parse, validate, plan, **run**, store, export): the plan's points on the C++ core.

A backend (``robodolphin.backends``: threads in this process, or Dask workers) hands this module
the plan's chunks; each point arrives as ``(grid index, group, k_amp, psi_deg, chain)``
(``plan.Plan.tasks``).  The points of one group run as one ``_core.sweep`` call on that group's
robot and gait (the C++ threads release the GIL), and each finished point is handed on as
``(grid index, row)``, its row read from its record by ``robodolphin.point``.  The numbers do not
depend on how the points are batched or on the thread count: a point's numbers depend only on its
configuration, its (k_amp, psi) and the points of its warm-start chain before it.
"""

from __future__ import annotations

import json
import math
from concurrent.futures import ThreadPoolExecutor
from typing import Callable, Sequence

import numpy as np

from . import _core
from . import config as _config
from . import evidence
from . import point
from . import spatial as _spatial
from . import spatial_sweep as _spatial_sweep
from .gait.fluke import FlukeModification
from .point import SweepSettings, built


def evaluate_points(
    robot, base_gait, points: Sequence[tuple[float, float]], settings: SweepSettings, threads: int = 1,
    chains: Sequence[int] | None = None, on_row: Callable[[int, dict], None] | None = None,
    stop: "_core.StopFlag | None" = None, fluke: FlukeModification | None = None,
    limits: "evidence.Limits | None" = None,
) -> list[dict]:
    """The rows of the given (k_amp, psi_deg) points of one robot and base gait (C++, GIL released).

    Args:
        robot: The robot.
        base_gait: Its C++ base gait (``point.built``).
        points: The (k_amp, psi_deg) points.
        settings: What each point computes.
        threads: C++ threads.
        chains: A warm-start chain id per point (used in steady-only sweeps).
        on_row: ``on_row(i, row)`` as point ``i`` finishes (from a worker thread).
        stop: When set, the C++ threads take no new points, and the rows of the points never started
            have the error "interrupted".
        fluke: What (k_amp, psi_deg) modify (``config.fluke_modification(cfg)``; default the fluke
            joint, psi a phase lead in degrees).
        limits: The configuration's warning limits (``evidence.limits``): each row's ``warnings`` column is
            filled from them (default: the column is left out).

    Returns:
        The rows, in the points' order.
    """
    if not points:
        return []
    fluke = fluke or FlukeModification()
    k = np.array([p[0] for p in points], dtype=float)
    psi = fluke.psi_rad(np.array([p[1] for p in points], dtype=float))
    chain = None
    if chains is not None and not settings.from_rest:
        chain = np.asarray(chains, dtype=np.int64)
    joints = robot.links - 1
    period = 2.0 * math.pi / base_gait.omega
    # The run from rest's (duration, period): a settle time at its end is no settle time (point.unsettled).
    run_span = (settings.from_rest_periods * period, period) if settings.from_rest else None

    def judged(r: dict) -> dict:
        if limits is not None:
            r["warnings"] = evidence.point_text(r, limits)
        return r

    if _spatial.is_spatial(robot):  # the same point on the spatial core, plus the path's columns
        body_length = robot.total_length

        def spatial_row(i: int, rec) -> dict:
            return judged(point.row(rec, robot.total_mass, joints, points[i],
                                    path=_spatial_sweep.spatial_values(rec, body_length, period), run=run_span))

        recs = _spatial_sweep.evaluate(
            robot, base_gait, k, psi, point.sweep_options(settings, threads, fluke.reference), chains=chain,
            on_point=None if on_row is None else (lambda i, rec: on_row(i, spatial_row(i, rec))), stop=stop)
        return [spatial_row(i, r) for i, r in enumerate(recs)]

    def row_of(i: int, rec: "_core.SweepRecord") -> dict:
        return judged(point.row(rec, robot.total_mass, joints, points[i], run=run_span))

    recs = _core.sweep(
        robot, base_gait, k, psi, point.sweep_options(settings, threads, fluke.reference), chain=chain,
        on_point=None if on_row is None else (lambda i, rec: on_row(i, row_of(i, rec))), stop=stop,
    )
    return [row_of(i, r) for i, r in enumerate(recs)]


def rows_at(cfg: dict, points: Sequence[tuple[float, float]], settings: SweepSettings) -> list[dict]:
    """The rows of (k_amp, psi_deg) points of one configuration, on one thread (no store).

    Args:
        cfg: The configuration.
        points: The (k_amp, psi_deg in deg) points.
        settings: What each point computes.

    Returns:
        The points' rows, in order.
    """
    robot, base = built(cfg)
    return evaluate_points(robot, base, points, settings, fluke=_config.fluke_modification(cfg),
                           limits=evidence.limits(cfg, settings.from_rest_periods))


def run(groups: Sequence, keys: Sequence[str], settings: SweepSettings, tasks: Sequence[tuple], threads: int = 1,
        on_row: Callable[[int, dict], None] | None = None, stop: "_core.StopFlag | None" = None) -> dict[int, dict]:
    """The rows of the given points, each ``(grid index, group, k_amp, psi_deg, chain)``.

    Each group's points are one C++ sweep on its robot and gait; several groups run side by side on
    ``threads`` threads (one each), a single group uses them all.

    Args:
        groups: The plan's groups (``plan.Group``: the values of the other keys, the configuration).
        keys: The varied keys (the other keys' values become row columns).
        settings: What each point computes.
        tasks: The points.
        threads: Threads.
        on_row: ``on_row(grid index, row)`` as each point finishes (from a worker thread).
        stop: Take no new points once set (the points never started are left out).

    Returns:
        Grid index -> row, for every point computed.
    """
    other = [k for k in keys if k not in point.FLUKE_KEYS]
    by_group: dict[int, list[tuple]] = {}
    for t in tasks:
        by_group.setdefault(t[1], []).append(t)
    rows: dict[int, dict] = {}

    def run_group(gi: int, items: list[tuple], n_threads: int) -> None:
        if stop is not None and stop.is_set():
            return  # interrupted: no more groups (their points stay unreported)
        g = groups[gi]
        gcfg = json.loads(g.config)
        robot, base = built(gcfg)
        extra = dict(zip(other, g.values))
        index = [t[0] for t in items]

        def tagged(row: dict) -> dict:
            return {**extra, **row}

        got = evaluate_points(robot, base, [(t[2], t[3]) for t in items], settings, threads=n_threads,
                              chains=[t[4] for t in items],
                              on_row=None if on_row is None else (lambda i, r: on_row(index[i], tagged(r))),
                              stop=stop, fluke=_config.fluke_modification(gcfg),
                              limits=evidence.limits(gcfg, settings.from_rest_periods))
        for i, r in zip(index, got):
            rows[i] = tagged(r)

    items = list(by_group.items())
    if len(items) == 1 or threads == 1:
        for gi, its in items:
            run_group(gi, its, threads)
    else:
        with ThreadPoolExecutor(max_workers=threads) as pool:
            for f in [pool.submit(run_group, gi, its, 1) for gi, its in items]:
                f.result()
    return rows


def compute_chunk(groups: Sequence, keys: Sequence[str], settings: dict, first_index: int,
                  tasks: Sequence[Sequence]) -> list[tuple[int, dict]]:
    """The rows of one chunk on one thread, as (grid index, row) pairs: what a Dask worker runs.

    ``settings`` is a ``SweepSettings`` as a dict; ``first_index`` names the chunk (the backends'
    interface; its points carry their own chains).
    """
    rows = run(groups, keys, SweepSettings(**settings), [tuple(t) for t in tasks], threads=1)
    return sorted(rows.items())
