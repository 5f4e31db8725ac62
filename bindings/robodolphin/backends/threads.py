"""The threads backend: C++ worker threads in this process (GIL released).

The C++ calls run on a helper thread, which hands each finished point's row
to this (the main) thread through a queue as it completes; the main thread
stores it and stays responsive to Ctrl-C.  On an interruption ``stop()`` makes
the C++ threads take no new points; the points in flight finish (each is well
under a second) and are handed over too, then the interruption is re-raised.
"""

from __future__ import annotations

import queue
import threading
from typing import Callable, Sequence

Chunk = tuple[int, Sequence[tuple[float, float]]]
_DONE = object()


class _Failure:
    def __init__(self, exc: BaseException):
        self.exc = exc


def run_chunks(chunks: Sequence[Chunk], evaluate: Callable[[Sequence[Chunk], int, Callable], object],
               finished: Callable[[list[dict]], None], *, jobs: int = 1,
               stop: Callable[[], None] = lambda: None) -> None:
    """``evaluate(chunks, threads, on_row)`` computes several chunks in one C++ call on
    ``threads`` threads, calling ``on_row(row)`` as each point finishes; ``stop()``
    asks a running call to take no new points."""
    rows: queue.Queue = queue.Queue()
    halted = threading.Event()
    per_call = 2 * jobs  # several chunks per call keep every thread busy

    def work():
        try:
            for b in range(0, len(chunks), per_call):
                if halted.is_set():
                    break
                evaluate(chunks[b : b + per_call], jobs, rows.put)
        except BaseException as e:  # noqa: BLE001 - re-raised on the main thread
            rows.put(_Failure(e))
        finally:
            rows.put(_DONE)

    worker = threading.Thread(target=work, name="robodolphin-sweep", daemon=True)
    worker.start()
    try:
        while (item := rows.get()) is not _DONE:
            if isinstance(item, _Failure):
                raise item.exc
            finished([item])
    except BaseException:
        halted.set()
        stop()
        # Keep what finishes while the C++ threads wind down, unless storing is what
        # failed (a second Ctrl-C leaves at once).
        storing = True
        while (item := rows.get()) is not _DONE:
            if storing and not isinstance(item, _Failure):
                try:
                    finished([item])
                except Exception:  # noqa: BLE001 - the first error is the one raised
                    storing = False
        raise
