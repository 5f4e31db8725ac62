"""The threads backend: C++ worker threads in this process (GIL released)."""

from __future__ import annotations

from typing import Callable, Sequence

Chunk = tuple[int, Sequence[tuple[float, float]]]


def run_chunks(chunks: Sequence[Chunk], evaluate: Callable[[Sequence[Chunk], int], list[dict]],
               finished: Callable[[list[dict]], None], *, jobs: int = 1) -> None:
    """``evaluate(chunks, threads)`` computes several chunks in one C++ call on ``threads`` threads.

    Several chunks per call keep every thread busy; rows are handed to
    ``finished`` per call.
    """
    per_call = 2 * jobs
    for b in range(0, len(chunks), per_call):
        finished(evaluate(chunks[b : b + per_call], jobs))
