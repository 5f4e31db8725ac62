"""Where the chunks of a sweep are computed: threads in this process, or Dask workers.

A backend receives the chunks to compute, an evaluator and a ``finished``
callback that it calls with the rows of each chunk as they complete; it knows
nothing of grids, stores or objectives.
"""

BACKENDS = ("threads", "dask")
