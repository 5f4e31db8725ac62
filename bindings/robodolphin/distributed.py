"""Dask backend of the sweeps: chunks of points on Dask workers.

Without a scheduler address a ``LocalCluster`` of worker processes is started
(one thread each), so it works on one machine with nothing else running.  For
a real cluster start ``dask scheduler`` on one host and ``dask worker
tcp://HOST:8786 --nthreads 1`` on each node (with this package installed),
then pass ``--scheduler tcp://HOST:8786``.

Every point is computed exactly as the threads backend computes it (one point
per C++ call sequence, independent of the others), so the numbers are
identical.  Results reach the client as each chunk completes and are written
to the sweep store at once; a chunk on a worker that dies is rescheduled by
Dask and redone, and finished chunks are never lost.
"""

from __future__ import annotations

import functools
import json
import os
from typing import Callable, Sequence

# Fault injection for the tests: when set to a path, the first worker to start a
# chunk after the first one computes one point, creates that file and dies.
KILL_ONCE_ENV = "ROBODOLPHIN_TEST_KILL_WORKER_ONCE"


@functools.lru_cache(maxsize=8)
def _model(cfg_json: str):
    from . import config as _config

    cfg = json.loads(cfg_json)
    return _config.robot(cfg), _config.core_gait(_config.base_gait(cfg))


def compute_chunk(cfg_json: str, first_index: int, chunk: Sequence[Sequence[float]], settings: dict) -> list[dict]:
    """Runs on a worker: the rows of one chunk (built robot and gait cached per process)."""
    from . import sweep as _sweep

    robot, base = _model(cfg_json)
    points = [(float(k), float(p)) for k, p in chunk]
    settings_ = _sweep.SweepSettings(**settings)
    marker = os.environ.get(KILL_ONCE_ENV)
    if marker and first_index > 0:
        try:
            os.close(os.open(marker, os.O_CREAT | os.O_EXCL | os.O_WRONLY))
        except FileExistsError:
            pass
        else:
            _sweep.evaluate_points(robot, base, points[:1], settings_, threads=1)
            os._exit(1)  # dies mid-chunk, without a word to the scheduler
    return _sweep.evaluate_points(robot, base, points, settings_, threads=1,
                                  chains=_sweep.chain_ids(points, first_index))


def run_chunks(
    cfg: dict,
    chunks: Sequence[tuple[int, Sequence[tuple[float, float]]]],
    settings,
    finished: Callable[[list[dict]], None],
    *,
    scheduler: str | None = None,
    workers: int = 2,
) -> None:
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
        cfg_json = json.dumps(cfg, sort_keys=True)
        futures = [
            client.submit(compute_chunk, cfg_json, i, [list(p) for p in c], settings.as_dict(), pure=False,
                          retries=2)
            for i, c in chunks
        ]
        for fut in as_completed(futures):
            finished(fut.result())
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
