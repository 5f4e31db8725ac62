"""Benchmark section k: the integrators side by side (benchmarks/integrators.py, benchmarks/README.md).

The 60-period run from rest under each integrator and, in a full run, the work-precision data
(error of the mean speed from rest against wall time).  `python benchmarks/integrators.py` runs
the whole integrator benchmark (the k_s = 1 map both ways, the NumPy and MuJoCo ratios) and draws
benchmarks/results/work_precision.png.
"""

from __future__ import annotations

import integrators
from common import Setup

KEY = "k_integrators"
TITLE = "the integrators side by side"


def run(S: Setup, quick: bool, nproc: int = 1) -> dict:
    out = integrators.run(quick, only=("run60",) if quick else ("run60", "work_precision"), S=S)
    out["figures"] = [[label, f"{before} -> {after}" if before else after]
                      for label, before, after in integrators.table(out)]
    return out
