"""``sweep``, ``optimize``, ``ks-study`` and ``report``: studies over many gaits."""

from __future__ import annotations

import math
import os
import time

import numpy as np

from .. import config as _config
from .. import figures
from .. import links_study
from .. import report
from .. import study
from .. import sweep as _sweep
from ..provenance import provenance
from ..writers import write_csv, write_json
from .common import add_common, add_ranges, emit, load, out_dir


def _sweep_rows(args, cfg, argv, k_vals, p_vals, out, label="sweep", stats=None):
    settings = _sweep.settings_from_config(cfg, args.objective, both=not args.only_objective, chunk=args.chunk)
    pts = _sweep.grid_points(k_vals, p_vals)
    _config.robot(cfg)  # builds or loads a runtime model first, so the provenance names its library
    meta = {"provenance": provenance(cfg, argv), "k_amp": list(k_vals), "psi_deg": list(p_vals)}
    rows = _sweep.run_sweep(
        cfg, pts, settings, jobs=args.jobs, out_dir=out,
        progress=not args.no_progress, backend=args.backend, scheduler=args.scheduler,
        meta_extra=meta, label=label, stats=stats,
    )
    return rows, settings


def _best(rows, objective):
    finite = [r for r in rows if math.isfinite(_sweep.objective_value(r, objective))]
    return max(finite, key=lambda r: _sweep.objective_value(r, objective)) if finite else None


def cmd_sweep(args, argv) -> int:
    cfg = load(args)
    k_vals = _sweep.parse_range(args.k_amp, "--k-amp")
    p_vals = _sweep.parse_range(args.psi_deg, "--psi-deg")
    out = out_dir(args)
    t0 = time.perf_counter()
    stats: dict = {}
    rows, _ = _sweep_rows(args, cfg, argv, k_vals, p_vals, out, stats=stats)
    wall = time.perf_counter() - t0
    best = _best(rows, args.objective)
    failed = sum(r["status"] in ("failed", "error") for r in rows)
    if out:
        figures.save(figures.speed_map(rows, args.objective), os.path.join(out, "speed_map.png"))
    s = {
        "points": len(rows), "failed": failed, "objective": args.objective, "wall_time_s": wall,
        "computed": stats.get("computed"), "resumed": stats.get("resumed"), "backend": args.backend,
        "best": None if best is None else {
            "k_amp": best["k_amp"], "psi_deg": best["psi_deg"],
            "speed": _sweep.objective_value(best, args.objective),
            "steady_speed": best["steady_speed"], "mean_speed_from_rest": best["mean_speed_from_rest"],
        },
        "csv": os.path.join(out, "sweep.csv") if out else None,
    }
    lines = [f"sweep: {len(rows)} points ({failed} failed) in {wall:.1f} s"]
    if best is not None:
        lines.append(f"  best {args.objective}: k_amp={best['k_amp']:g} psi={best['psi_deg']:g} deg "
                     f"speed {s['best']['speed']:.5f} m/s")
    emit(args, s, lines)
    return 0


def cmd_optimize(args, argv) -> int:
    cfg = load(args)
    k_vals = _sweep.parse_range(args.k_amp, "--k-amp")
    p_vals = _sweep.parse_range(args.psi_deg, "--psi-deg")
    out = out_dir(args)
    rows, settings = _sweep_rows(args, cfg, argv, k_vals, p_vals, out)
    opt = _sweep.optimize(cfg, rows, args.objective, study.bounds(k_vals, p_vals), settings)
    s = {k: opt[k] for k in ("objective", "k_amp", "psi_deg", "speed", "grid_best", "evaluations")}
    s["steady_speed"] = opt["row"]["steady_speed"]
    s["mean_speed_from_rest"] = opt["row"]["mean_speed_from_rest"]
    if out:
        write_json(os.path.join(out, "optimum.json"), {**s, "row": opt["row"], "provenance": provenance(cfg, argv)})
    emit(args, s, [
        f"optimize ({args.objective}): k_amp={s['k_amp']:.4f} psi={s['psi_deg']:.3f} deg speed {s['speed']:.5f} m/s",
        f"  grid best k_amp={s['grid_best']['k_amp']:g} psi={s['grid_best']['psi_deg']:g} deg "
        f"speed {s['grid_best']['speed']:.5f} m/s; {s['evaluations']} refinement evaluations",
    ])
    return 0


def cmd_ks_study(args, argv) -> int:
    cfg = load(args)
    ks_max = study.ks_max(cfg)
    ks_values = (_sweep.parse_range(args.ks, "--ks") if args.ks else np.linspace(1.0, ks_max, 6))
    if np.any(ks_values <= 0):
        raise _config.ConfigError("--ks values must be > 0")
    p_vals = _sweep.parse_range(args.psi_deg, "--psi-deg")
    if args.k_amp_count < 2:
        raise _config.ConfigError(f"--k-amp-count must be >= 2, got {args.k_amp_count}")
    out = out_dir(args)
    settings = _sweep.settings_from_config(cfg, args.objective, both=not args.only_objective, chunk=args.chunk)
    rows = study.ks_study(cfg, ks_values, p_vals, args.k_amp_count, args.objective, args.jobs, out,
                          not args.no_progress, args.backend, args.scheduler, settings)
    if out:
        write_csv(os.path.join(out, "ks_study.csv"), list(rows[0]), ([r[c] for c in rows[0]] for r in rows))
        figures.save(figures.ks_curve(rows), os.path.join(out, "ks_study.png"))
        write_json(os.path.join(out, "ks_study.json"), {"rows": rows, "ks_max": ks_max,
                                                        "provenance": provenance(cfg, argv)})
    best = max(rows, key=lambda r: r["optimized_speed"])
    s = {"ks_max": ks_max, "rows": rows, "k_amp": best["k_amp"], "psi_deg": best["psi_deg"],
         "speed": best["optimized_speed"]}
    lines = [f"ks-study ({args.objective}), ks_max = 0.5 pi / b = {ks_max:.4f}"]
    lines += [f"  k_s={r['k_s']:.3f}: optimized {r['optimized_speed']:.4f} m/s at k_amp={r['k_amp']:.3f} "
              f"psi={r['psi_deg']:.2f}; scaling only {r['scaling_only_speed']:.4f} m/s" for r in rows]
    emit(args, s, lines)
    return 0


def cmd_report(args, argv) -> int:
    cfg = load(args)
    out = out_dir(args, "results")
    links = links_study.parse_links(args.links) if args.links else None
    s = report.run(cfg, out, quick=args.quick, full=args.full, jobs=args.jobs,
                   progress=not args.no_progress, argv=argv, links=links)
    emit(args, s, report.summary_lines(s, out))
    return 0


def add_parsers(sub) -> None:
    p = sub.add_parser("sweep", help="mean speeds over a (k_amp, psi) grid (resumable)")
    add_common(p, out_required=True)
    add_ranges(p, "0:1:21", "0:180:181")
    p.set_defaults(func=cmd_sweep)

    p = sub.add_parser("optimize", help="grid sweep then bounded local refinement")
    add_common(p)
    add_ranges(p, "0:1:11", "0:180:37")
    p.set_defaults(func=cmd_optimize)

    p = sub.add_parser("ks-study", help="optimized speed against the amplitude bound k_s (paper Fig. 9)")
    add_common(p)
    add_ranges(p, None, "0:180:19")
    p.add_argument("--ks", metavar="START:STOP:COUNT", default=None,
                   help="k_s values (default: 6 values from 1 to 0.5 pi / b)")
    p.add_argument("--k-amp-count", type=int, default=6, help="k_amp grid points in [0, k_s]")
    p.set_defaults(func=cmd_ks_study)

    p = sub.add_parser("report", help="the paper's study end to end: figures and report.md")
    add_common(p)
    size = p.add_mutually_exclusive_group()
    size.add_argument("--quick", action="store_true", help="small grids (a smoke run)")
    size.add_argument("--full", action="store_true", help="the paper's full grids (slower)")
    p.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    p.add_argument("--no-progress", action="store_true")
    p.add_argument("--links", metavar="START:STOP", default=None,
                   help="the links study's link counts (default 2:4 with --quick, 2:8, 2:12 with --full)")
    p.set_defaults(func=cmd_report)
