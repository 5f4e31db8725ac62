"""The readings of ``robodolphin.reconcile`` several at a time, each in its own process.

With jobs >= 2, readings run up to MAX_READING_WORKERS at a time, each in a spawned process (and
each of its sweeps on ``jobs`` threads): one reading's serial parts (the Nelder-Mead refinements,
about a third of a steady reading's work) then overlap another's sweeps.  The numbers are those of
one reading at a time: each reading's computation is its own and deterministic.
"""

from __future__ import annotations

from typing import Callable, Sequence

from .progress import phase

MAX_READING_WORKERS = 4


def expected_cost(r) -> float:
    """A rough relative cost, only to start the long readings first (the results do not depend on it):
    added mass makes maps with points that have no periodic orbit (each costs the steady solver its
    whole budget, docs/model.md §8.2); a from-rest reading costs its periods."""
    cost = r.periods / 60.0 if r.objective == "from-rest" else 1.0
    return cost * (8.0 if any(k == "hydro.C_a" for k, _ in r.values) else 1.0)


def reading_in_worker(evaluate: Callable, lookup: Callable, cfg: dict, name: str, size: str, jobs: int,
                      out: str | None, progress: bool) -> dict:
    """One reading's features in a worker: ``lookup([name])[0]`` (by name: a Reading's ADDED_MASS_ON
    marker would not survive pickling), then ``evaluate`` (``reconcile.readings`` and
    ``reconcile.evaluate_reading``, passed in so that this module imports no reconcile)."""
    r = lookup([name])[0]
    phase(f"reconcile: {r.name} ({r.label})", progress)
    return evaluate(cfg, r, size, jobs=jobs, out=out, progress=False)


def run_concurrently(evaluate: Callable, lookup: Callable, cfg: dict, todo: Sequence, size: str, jobs: int,
                     out: str | None, progress: bool, workers: int) -> list[dict]:
    """Every reading's features, ``workers`` readings at a time in spawned processes (each its own main
    thread, so Ctrl-C stops its sweeps as in one process), the longest first; rows in ``todo``'s order."""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    order = sorted(range(len(todo)), key=lambda i: -expected_cost(todo[i]))
    with ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn")) as pool:
        futures = {i: pool.submit(reading_in_worker, evaluate, lookup, cfg, todo[i].name, size, jobs, out, progress)
                   for i in order}
        return [futures[i].result() for i in range(len(todo))]
