"""The Dask backend: chunks of points on Dask workers.

Without a scheduler address a ``LocalCluster`` of worker processes is started
(one thread each), so it works on one machine with nothing else running.  For
a real cluster start ``dask scheduler`` on one host and ``dask worker
tcp://HOST:8786 --nthreads 1`` on each node (with this package installed),
then pass ``--scheduler tcp://HOST:8786``.

Each chunk is computed by the evaluator exactly as the threads backend
computes it, so the numbers are identical.  Results reach the client as each
chunk completes; a chunk on a worker that dies is rescheduled by Dask and
redone, and finished chunks are never lost.
"""

from __future__ import annotations

import os
from typing import Callable, Sequence

# Fault injection for the tests: when set to a path, the first worker to start a
# chunk after the first one computes one point, creates that file and dies.
KILL_ONCE_ENV = "ROBODOLPHIN_TEST_KILL_WORKER_ONCE"

Chunk = tuple[int, Sequence[tuple[float, float]]]


def _on_worker(evaluate: Callable, first_index: int, chunk: list) -> list[dict]:
    marker = os.environ.get(KILL_ONCE_ENV)
    if marker and first_index > 0:
        try:
            os.close(os.open(marker, os.O_CREAT | os.O_EXCL | os.O_WRONLY))
        except FileExistsError:
            pass
        else:
            evaluate(first_index, chunk[:1])
            os._exit(1)  # dies mid-chunk, without a word to the scheduler
    return evaluate(first_index, chunk)


def run_chunks(
    chunks: Sequence[Chunk],
    evaluate: Callable[[int, list], list[dict]],
    finished: Callable[[list[dict]], None],
    *,
    scheduler: str | None = None,
    workers: int = 2,
) -> None:
    """``evaluate(first_index, points)`` must be picklable (a module-level function or a partial of one)."""
    try:
        from dask.distributed import Client, LocalCluster, as_completed
    except ImportError as e:  # pragma: no cover - dask is a declared extra
        raise RuntimeError("the dask backend needs `pip install robodolphin[dask]`") from e
    if not chunks:
        return
    cluster = None
    if scheduler is None:
        cluster = LocalCluster(
            n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None,
            silence_logs=40,
        )
        client = Client(cluster)
    else:
        client = Client(scheduler)
    try:
        futures = [
            client.submit(_on_worker, evaluate, i, [list(p) for p in c], pure=False, retries=2)
            for i, c in chunks
        ]
        for fut in as_completed(futures):
            finished(fut.result())
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
