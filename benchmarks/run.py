#!/usr/bin/env python
"""robodolphin benchmark suite: one command, figures on stdout, a dated results file.

    python benchmarks/run.py [--quick] [--out benchmarks/results]

Sections (benchmarks/sections/, one module each; see benchmarks/README.md):
  a  cost of one right-hand-side evaluation (lift / plate branch) and of the
     generated mass matrix + forcing alone (C++-side timing loops)
  b  one 60-period run from rest of the default robot and fitted gait
     (median wall time, RHS evaluations) at rtol 1e-8 / atol 1e-10 and rtol 1e-6
  c  one `steady` sweep point (threads=1), and one point with both objectives
  d  the paper's full k_s = 1 map, 21 x 181 points, steady only, threads = nproc
     (--quick: 3 x 5 points)
  e  1 vs 2 threads on the same points: times, speedup, identical results
  f  derivation + emission time and operations after CSE per N
  g  the NumPy/SciPy reference (tests/numpy_reference.py) against the
     C++ core on the same 60-period run: wall times, ratio, agreement
  h  MuJoCo stepping a comparable 4-link planar chain with its fluid model
     (if the `mujoco` package is importable; otherwise the quoted figure)
  i  models compiled at run time: derive + emit + compile and the cache load
     per N, the RHS per N, and a runtime-built 4-link model against the
     compiled-in one
  l  spatial models: emission time and operations per N (and KanesMethod's
     reference), the 5-link spatial kernels + head solve against the planar ones
  n  the Gymnasium environment robodolphin/Swim-v0 against MuJoCo's Swimmer-v5
     at the same control step: steps and simulated seconds per wall second
  o  start-up: `robodolphin --version`, `--help`, `simulate` and a one-point
     `sweep --out`, each a fresh process, beside the interpreter alone

Writes OUT/YYYY-MM-DD.json, OUT/YYYY-MM-DD.md and OUT/latest.json. Nothing
here fails on slowness; a section that raises is recorded with its error and
the others still run (the exit code is then 1).
"""

from __future__ import annotations

import argparse
import datetime as _dt
import json
import os
import sys
import time
import traceback
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from common import BENCH, Setup, clean, fmt_s, log, machine_info  # noqa: E402
from sections import registry  # noqa: E402

SECTIONS = registry()


def markdown(results: dict) -> str:
    m = results["machine"]
    lines = [
        f"# robodolphin benchmarks, {results['date']}" + (" (QUICK variant)" if results["quick"] else ""),
        "",
        f"Machine: {m['nproc']} CPUs ({m['cpu_model']}), {m['memory_gib']} GiB, {m['os']}; "
        f"Python {m['python']}, NumPy {m['numpy']}, SciPy {m['scipy']}, SymPy {m['sympy']}; "
        f"git {m['git_revision'] or '?'}{' (dirty)' if m['git_dirty'] else ''}; "
        f"load average at start {', '.join(f'{x:.2f}' for x in (m['loadavg_start'] or []))}.",
        "",
        "| section | figure | value |",
        "|---|---|---|",
    ]
    for key, title, _ in SECTIONS:
        sec = results["sections"].get(key, {})
        if "error" in sec:
            lines.append(f"| {key[0]} {title} | ERROR | {sec['error']} |")
            continue
        for label, value in sec.get("figures", []):
            lines.append(f"| {key[0]} | {label.strip()} | {value.replace('|', '/')} |")
    lines.append("")
    lines.append(f"Total benchmark wall time: {fmt_s(results['total_wall_s'])}.")
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description="robodolphin benchmarks (see benchmarks/README.md)")
    ap.add_argument("--quick", action="store_true", help="tiny variant of every section (smoke test)")
    ap.add_argument("--out", default=str(BENCH / "results"), help="results directory (default benchmarks/results)")
    ap.add_argument("--only", default=None, help="comma-separated section letters to run (e.g. a,b)")
    args = ap.parse_args(argv)
    only = set(args.only.split(",")) if args.only else None

    t_start = time.perf_counter()
    now = _dt.datetime.now().astimezone()
    machine = machine_info()
    log(f"robodolphin benchmarks{' (quick)' if args.quick else ''}: {machine['nproc']} CPUs, "
        f"{machine['cpu_model']}, git {machine['git_revision']}")
    S = Setup()
    results = {"date": now.date().isoformat(), "datetime": now.isoformat(timespec="seconds"),
               "quick": args.quick, "machine": machine, "sections": {}}
    failed = False
    for key, title, fn in SECTIONS:
        if only is not None and key[0] not in only:
            continue
        log(f"[{key[0]}] {title} ...")
        t0 = time.perf_counter()
        try:
            data = fn(S, args.quick, machine["nproc"])
        except Exception as e:  # noqa: BLE001 - record and go on
            failed = True
            data = {"error": f"{type(e).__name__}: {e}", "traceback": traceback.format_exc()}
            log(f"[{key[0]}] FAILED: {data['error']}")
        data["section_wall_s"] = time.perf_counter() - t0
        results["sections"][key] = data
        for label, value in data.get("figures", []):
            log(f"    {label}: {value}")
    machine["loadavg_end"] = list(os.getloadavg()) if hasattr(os, "getloadavg") else None
    results["total_wall_s"] = time.perf_counter() - t_start
    results = clean(results)

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    stem = results["date"] + ("-quick" if args.quick else "")
    js = json.dumps(results, indent=2, allow_nan=False) + "\n"
    md = markdown(results)
    paths = {"json": out / f"{stem}.json", "md": out / f"{stem}.md", "latest": out / "latest.json"}
    paths["json"].write_text(js)
    paths["md"].write_text(md)
    paths["latest"].write_text(js)
    print(md, end="")
    print("Results: " + ", ".join(str(p) for p in paths.values()))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
