"""Benchmark section o: how long small commands take, start-up included (issue 25, benchmarks/README.md)."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from common import Setup, fmt_s, median

KEY = "o_startup"
TITLE = "start-up: small commands, wall time of the whole process"

# The goals of issue 25 (s, wall, on the project's 2-core machine).
GOALS = {"--version": 0.25, "--help": 0.25, "simulate": 0.6, "sweep --out (one point)": 1.0}


def _command() -> list[str]:
    """The installed console script (what a user runs), else ``python -m robodolphin``."""
    script = Path(sys.executable).with_name("robodolphin")
    return [str(script)] if script.exists() else [sys.executable, "-m", "robodolphin"]


def _wall(argv: list[str], cwd: str) -> float:
    t0 = time.perf_counter()
    p = subprocess.run(argv, cwd=cwd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, timeout=300)
    wall = time.perf_counter() - t0
    if p.returncode != 0:
        raise RuntimeError(f"{' '.join(argv)} exited with {p.returncode}: {p.stderr.strip()[-500:]}")
    return wall


def run(S: Setup, quick: bool, nproc: int = 1) -> dict:
    """Each command in a fresh process, the peers (the interpreter alone, ``import numpy``) alternated with
    them in the same run: median and min of the repeats. The sweep writes a new --out directory each time
    (sweep.csv, sweep.nc, speed_map.png, the store)."""
    del S, nproc
    repeats = 1 if quick else 7
    rd = _command()
    tmp = tempfile.mkdtemp(prefix="rd-startup-")
    cases = {
        "python -c pass (the interpreter alone)": lambda i: [sys.executable, "-c", "pass"],
        "python -c 'import numpy'": lambda i: [sys.executable, "-c", "import numpy"],
        "--version": lambda i: [*rd, "--version"],
        "--help": lambda i: [*rd, "--help"],
        "simulate": lambda i: [*rd, "simulate"],
        "sweep --out (one point)": lambda i: [*rd, "sweep", "--k-amp", "1:1:1", "--psi-deg", "0:0:1", "--no-progress",
                                              "--out", os.path.join(tmp, f"sweep{i}")],
    }
    times: dict[str, list[float]] = {name: [] for name in cases}
    try:
        _wall([*rd, "--version"], tmp)  # warm the file cache once
        for i in range(repeats):  # alternated: a load change hits every command alike
            for name, argv in cases.items():
                times[name].append(_wall(argv(i), tmp))
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    load = os.getloadavg() if hasattr(os, "getloadavg") else None
    out = {"repeats": repeats, "command": rd, "loadavg_end": list(load) if load else None,
           "commands": {name: {"wall_s_median": median(ts), "wall_s_min": min(ts), "goal_s": GOALS.get(name)}
                        for name, ts in times.items()}}
    base = out["commands"]["python -c pass (the interpreter alone)"]["wall_s_median"]
    figures = []
    for name, r in out["commands"].items():
        goal = f"; goal <= {r['goal_s']:g} s: {'met' if r['wall_s_median'] <= r['goal_s'] else 'missed'}" \
            if r["goal_s"] else ""
        figures.append([f"`robodolphin {name}`" if name in GOALS else name,
                        f"{fmt_s(r['wall_s_median'])} median, {fmt_s(r['wall_s_min'])} min of {repeats} "
                        f"({r['wall_s_median'] / base:.1f} x the interpreter alone){goal}"])
    if load:
        figures.append(["load average at the section's end", ", ".join(f"{x:.2f}" for x in load)])
    out["figures"] = figures
    return out
