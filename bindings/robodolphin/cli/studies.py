"""``sweep``, ``optimize``, ``ks-study`` and ``report``: studies over many gaits."""

from __future__ import annotations

import math
import os
import sys
import time

import numpy as np

from .. import config as _config
from .. import evidence
from .. import figures
from .. import gaitopt
from .. import gridded
from .. import pareto
from .. import links_study
from .. import report
from .. import spatial as _spatial
from .. import study
from .. import sweep as _sweep
from ..point import NO_ORBIT, objective_value, reported_value
from .. import vary
from ..provenance import provenance
from ..writers import cell, write_csv, write_json
from .common import Interrupted, add_common, add_format, add_ranges, emit, grid, load, out_dir, parser


def _sweep_rows(args, cfg, argv, grid_axes, pts, out, label="sweep", stats=None):
    settings = _sweep.settings_from_config(cfg, args.objective, both=not args.only_objective, chunk=args.chunk,
                                           floquet=args.floquet)
    keys = [a.key for a in grid_axes]
    _config.robot(cfg)  # builds or loads a runtime model first, so the provenance names its library
    meta = {"provenance": provenance(cfg, argv), "axes": {a.key: list(a.values) for a in grid_axes}}
    stats = {} if stats is None else stats
    try:
        rows = _sweep.run_sweep(
            cfg, pts, settings, keys=keys, jobs=args.jobs, out_dir=out,
            progress=not args.no_progress, backend=args.backend, scheduler=args.scheduler,
            meta_extra=meta, label=label, stats=stats, grid_axes=grid_axes,
        )
    except KeyboardInterrupt:
        db = os.path.join(out, _sweep.DB_NAME) if out else None
        if db is None:
            where = "nothing was kept (no --out)"
        elif not os.path.exists(db):
            where = "before the first point was stored; nothing was kept"
        elif "finished" not in stats:  # before this run's store opened: an earlier run's points stay
            where = f"before the sweep started; the points of earlier runs stay in {db}"
        else:
            exported = stats.get("exported") or []
            export = (f"exported to {', '.join(exported)}; sweep.nc is written when the sweep completes"
                      if exported else f"the exports were not updated: {stats.get('export_error', 'skipped')}")
            where = (f"{stats['finished']} of {len(pts)} points are kept in {db} ({export}); "
                     "rerun the same command to resume")
        raise Interrupted(f"interrupted: {where}") from None
    return rows, settings


def _point(row, grid_axes) -> dict:
    return {a.key: row[a.key] if a.key not in vary.FLUKE_KEYS else row[a.key.split(".")[1]] for a in grid_axes}


def _save_map(rows, objective, path, *args, formats=()) -> str | None:
    """The speed map, or a one-line notice on stderr when no point has a finite speed."""
    key = "steady_speed" if objective == "steady" else "mean_speed_from_rest"
    if not any(math.isfinite(r[key]) for r in rows):
        print(f"notice: no point has a finite {objective} speed; {os.path.basename(path)} not drawn", file=sys.stderr)
        return None
    return figures.save(figures.speed_map(rows, objective, *args), path, formats)


# Each objective's own output: the column a sweep's figure draws, and its unit.
_OBJECTIVE_VAR = {"steady": "steady_speed", "from-rest": "mean_speed_from_rest",
                  "cost-of-transport": "cost_of_transport", "speed-per-power": "speed_per_power",
                  "turn-radius": "turn_radius_m", "turn-rate": "turn_rate_deg_s"}
_OBJECTIVE_UNIT = {"steady": "m/s", "from-rest": "m/s", "cost-of-transport": "(dimensionless)",
                   "speed-per-power": "m/s per W", "turn-radius": "m", "turn-rate": "deg/s"}


def _save_grid(rows, grid_axes, cfg, objective, path, formats=()) -> str | None:
    """A 2-D grid of any keys as a map of the objective's own variable, a 1-D grid as line plots."""
    var = _OBJECTIVE_VAR[objective]
    values = [reported_value(r, objective) for r in rows]
    if not any(math.isfinite(v) for v in values):
        print(f"notice: no point has a finite {var}; {os.path.basename(path)} not drawn", file=sys.stderr)
        return None
    ds = gridded.to_dataset(rows, [a.key for a in grid_axes], [a.values for a in grid_axes],
                            len(cfg["robot"]["mass"]) - 1)
    if var not in ds:  # speed per power is no column: the objective's own values, on the grid
        ds[var] = (ds["steady_speed"].dims,
                   np.asarray(values, dtype=float).reshape(ds["steady_speed"].shape), {"units": "m s-1 W-1"})
    fig = figures.grid_map(ds, var) if len(grid_axes) == 2 else figures.grid_lines(ds)
    if len(grid_axes) == 1 and "turn_rate_deg_s" in ds:  # a spatial robot's sweep: its turns too
        figures.save(figures.turn_lines(ds), os.path.join(os.path.dirname(path), "turn.png"), formats)
    return figures.save(fig, path, formats)


def _best(rows, objective):
    finite = [r for r in rows if math.isfinite(objective_value(r, objective))]
    return max(finite, key=lambda r: objective_value(r, objective)) if finite else None


def _print_plan(args, cfg, grid_axes, points) -> int:
    """``sweep --plan``: what the sweep would compute and what its store already holds; nothing is
    computed, created or written."""
    settings = _sweep.settings_from_config(cfg, args.objective, both=not args.only_objective, chunk=args.chunk,
                                           floquet=args.floquet)
    plan = _sweep.plan_sweep(cfg, points, settings, keys=[a.key for a in grid_axes], out_dir=args.out)
    where = f"{args.backend}, {args.jobs} {'thread' if args.backend == 'threads' else 'worker'}" \
            f"{'s' if args.jobs != 1 else ''} (the numbers do not depend on it)"
    emit(args, {**plan.as_dict(), "store": os.path.join(args.out, _sweep.DB_NAME), "backend": args.backend,
                "jobs": args.jobs},
         [*plan.lines(store=os.path.join(args.out, _sweep.DB_NAME)), f"  runs on     {where}"])
    return 0


def cmd_sweep(args, argv) -> int:
    cfg = load(args)
    grid_axes, points = grid(args)
    if args.plan:
        return _print_plan(args, cfg, grid_axes, points)
    out = out_dir(args)
    t0 = time.perf_counter()
    stats: dict = {}
    rows, _ = _sweep_rows(args, cfg, argv, grid_axes, points, out, stats=stats)
    wall = time.perf_counter() - t0
    best = _best(rows, args.objective)
    failed = sum(r["status"] in ("failed", "error") for r in rows)
    orbitless = sum(r["status"] == NO_ORBIT for r in rows)
    keys = [a.key for a in grid_axes]
    if out and keys == list(vary.FLUKE_KEYS) and args.objective in ("steady", "from-rest"):
        _save_map(rows, args.objective, os.path.join(out, "speed_map.png"), formats=args.format)
    elif out and len(keys) <= 2:
        _save_grid(rows, grid_axes, cfg, args.objective, os.path.join(out, "sweep.png"), args.format)
    s = {
        "points": len(rows), "failed": failed, "no_periodic_orbit": orbitless, "objective": args.objective,
        "wall_time_s": wall,
        "computed": stats.get("computed"), "resumed": stats.get("resumed"), "backend": args.backend,
        "keys": keys,
        "best": None if best is None else {
            **_point(best, grid_axes), "k_amp": best["k_amp"], "psi_deg": best["psi_deg"],
            "value": reported_value(best, args.objective), "unit": _OBJECTIVE_UNIT[args.objective],
            "speed": best["mean_speed_from_rest" if args.objective == "from-rest" else "steady_speed"],
            "cost_of_transport": best["cost_of_transport"], "mean_power_w": best["mean_power_w"],
            "steady_speed": best["steady_speed"], "mean_speed_from_rest": best["mean_speed_from_rest"],
        },
        "csv": os.path.join(out, "sweep.csv") if out else None,
        "netcdf": os.path.join(out, "sweep.nc") if out else None,
        "warnings": _grid_warnings(cfg, rows, keys, args.objective),
        # Not a warning of the result (its numbers stand): what the sweep did not check (docs/model.md §8.3).
        "stability_note": evidence.stability_note(rows),
    }
    if out:
        s["summary_json"] = write_json(os.path.join(out, "summary.json"), s)
    lines = [f"sweep: {len(rows)} points ({failed} failed"
             + (f", {orbitless} without a periodic orbit" if orbitless else "") + f") in {wall:.1f} s"]
    if best is not None:
        where = " ".join(f"{k}={v:g}" for k, v in _point(best, grid_axes).items())
        b = s["best"]
        if args.objective in ("steady", "from-rest"):
            lines.append(f"  best {args.objective}: {where} speed {b['speed']:.5f} m/s")
        else:
            lines.append(f"  best {args.objective}: {where} {args.objective} {b['value']:.5g} {b['unit']} "
                         f"(steady speed {b['steady_speed']:.5f} m/s, power {b['mean_power_w']:.4g} W)")
    if s["stability_note"]:
        lines.append(f"  {s['stability_note']}")
    emit(args, s, lines)
    return 0


def _grid_warnings(cfg, rows, keys, objective, extra=()) -> list[str]:
    """A grid's warnings (``robodolphin.evidence``: its best point on the boundary, jumps between neighbours, then
    its points' warnings counted), printed on stderr; the summary's ``warnings``."""
    lim = evidence.limits(cfg)
    ws = [*evidence.grid_warnings(rows, keys, objective, lim), *extra, *evidence.row_warnings(rows)]
    evidence.emit(ws)
    return ws


def _max_torque(args) -> dict[int, float]:
    out = {}
    for text in args.max_torque:
        try:
            j, v = text.split("=", 1)
            out[int(j)] = float(v)
        except ValueError:
            raise _config.ConfigError(f"--max-torque {text!r}: expected JOINT=N_M, e.g. 1=1.2 (tau1 <= 1.2 N m)") \
                from None
    return out


def cmd_optimize(args, argv) -> int:
    cfg = load(args)
    grid_axes, points = grid(args)
    limits = _max_torque(args)
    if [a.key for a in grid_axes] != list(vary.FLUKE_KEYS) or limits or args.objective not in ("steady", "from-rest"):
        return _optimize_gait(args, argv, cfg, grid_axes, limits)
    out = out_dir(args)
    if out and os.path.exists(os.path.join(out, gaitopt.IDENTITY)):
        raise _config.ConfigError(f"--out {out} holds a CMA-ES optimization ({gaitopt.IDENTITY}); its optimum.json "
                                  "would be overwritten: use another --out")
    rows, settings = _sweep_rows(args, cfg, argv, grid_axes, points, out)
    k_vals, p_vals = grid_axes[0].values, grid_axes[1].values
    opt = _sweep.optimize(cfg, rows, args.objective, study.bounds(k_vals, p_vals), settings,
                          progress=not args.no_progress)
    s = {k: opt[k] for k in ("objective", "k_amp", "psi_deg", "speed", "grid_best", "evaluations")}
    s["steady_speed"] = opt["row"]["steady_speed"]
    s["mean_speed_from_rest"] = opt["row"]["mean_speed_from_rest"]
    s["warnings"] = _grid_warnings(cfg, rows, list(vary.FLUKE_KEYS), args.objective,
                                   evidence.boundary_warning(opt["row"], rows, vary.FLUKE_KEYS, "the refined optimum")
                                   + evidence.point_warnings(opt["row"], evidence.limits(cfg)))
    if out:
        write_json(os.path.join(out, "optimum.json"), {**s, "row": opt["row"], "provenance": provenance(cfg, argv)})
        figures.save(figures.optimize_map(rows, grid_axes, opt["trace"], args.objective, start=opt["grid_best"],
                                          optimum=opt), os.path.join(out, "optimize_map.png"), args.format)
    emit(args, s, [
        f"optimize ({args.objective}): k_amp={s['k_amp']:.4f} psi={s['psi_deg']:.3f} deg speed {s['speed']:.5f} m/s",
        f"  grid best k_amp={s['grid_best']['k_amp']:g} psi={s['grid_best']['psi_deg']:g} deg "
        f"speed {s['grid_best']['speed']:.5f} m/s; {s['evaluations']} refinement evaluations",
    ])
    return 0


def _optimize_gait(args, argv, cfg, grid_axes, limits) -> int:
    if args.floquet:
        raise _config.ConfigError("--floquet is taken by the grid and its Nelder-Mead refinement, not by the CMA-ES "
                                  "search (other keys, objectives or torque limits); run sweep --floquet on its grid")
    gaitopt.check_limits(cfg, limits)
    out = out_dir(args)
    t0 = time.perf_counter()
    try:
        opt = gaitopt.optimize_gait(cfg, grid_axes, args.objective, max_torque=limits, generations=args.generations,
                                    population=args.population, seed=args.seed, jobs=args.jobs,
                                    backend=args.backend, scheduler=args.scheduler, out_dir=out,
                                    progress=not args.no_progress)
    except KeyboardInterrupt:
        where = (f"every finished evaluation is kept in {os.path.join(out, 'evaluations', _sweep.DB_NAME)}; "
                 "rerun the same command to continue") if out else "nothing was kept (no --out)"
        raise Interrupted(f"interrupted: {where}") from None
    wall = time.perf_counter() - t0
    row = opt["row"]
    joints = len(cfg["robot"]["mass"]) - 1
    s = {
        "objective": opt["objective"], "method": "cma-es", "point": opt["point"], "value": opt["value"],
        "k_amp": row["k_amp"], "psi_deg": row["psi_deg"], "speed": row["steady_speed"],
        "steady_speed": row["steady_speed"], "mean_speed_from_rest": row["mean_speed_from_rest"],
        "torque_amplitude_steady": [row[f"tau{k}_amplitude"] for k in range(1, joints + 1)],
        "cost_of_transport": row["cost_of_transport"], "mean_power_w": row["mean_power_w"],
        "max_torque": limits, "seed_best": opt["seed_best"], "evaluations": opt["evaluations"],
        "feasible_evaluations": opt["feasible_evaluations"], "wall_time_s": wall,
        "wall_time_per_evaluation_s": wall / max(1, opt["evaluations"]),
    }
    if out:
        write_json(os.path.join(out, "optimum.json"), {**s, "row": row, "path": opt["path"],
                                                       "bounds": opt["bounds"], "provenance": provenance(cfg, argv)})
        write_csv(os.path.join(out, "optimize_path.csv"), ["generation", "evaluations", "best_value", *opt["keys"]],
                  ([p["generation"], p["evaluations"], p["best_value"],
                    *[(p["best_point"] or {}).get(k) for k in opt["keys"]]] for p in opt["path"]))
        figures.save(figures.optimize_map(opt["seed_rows"], grid_axes, opt["trace"], args.objective,
                                          start=(opt["seed_best"] or {}).get("point"),
                                          optimum={**opt["point"], "value": opt["value"]}, joined=False),
                     os.path.join(out, "optimize_map.png"), args.format)
    where = " ".join(f"{k}={v:.4g}" for k, v in opt["point"].items())
    taus = " / ".join(f"{t:.3f}" for t in s["torque_amplitude_steady"])
    emit(args, s, [
        f"optimize ({args.objective}, CMA-ES): {where}",
        f"  {args.objective} {s['value']:.5g}; steady speed {s['steady_speed']:.5f} m/s, torques {taus} N m, "
        f"CoT {s['cost_of_transport']:.4f}",
        f"  {s['evaluations']} evaluations ({s['feasible_evaluations']} feasible) in {wall:.1f} s",
    ])
    return 0


def cmd_pareto(args, argv) -> int:
    cfg = load(args)
    grid_axes, points = grid(args)
    out = out_dir(args)
    args.only_objective = True
    args.objective = "steady"
    rows, _ = _sweep_rows(args, cfg, argv, grid_axes, points, out, label="pareto")
    idx = pareto.front(rows)
    keys = [a.key for a in grid_axes]
    front_rows = [rows[i] for i in idx]
    reference = study.reference_gaits(cfg)
    s = {"points": len(rows), "candidates": len(pareto.candidates(rows)), "front": len(idx), "keys": keys,
         "front_points": [{**_point(rows[i], grid_axes), "steady_speed": rows[i]["steady_speed"],
                           "cost_of_transport": rows[i]["cost_of_transport"]} for i in idx],
         "reference": reference,
         "warnings": _grid_warnings(cfg, rows, keys, "steady")}
    if out:
        cols = _sweep.columns(len(cfg["robot"]["mass"]) - 1, keys, bool(_spatial.joint_axes(cfg)))
        write_csv(os.path.join(out, "pareto.csv"), cols, ([cell(r[c]) for c in cols] for r in front_rows))
        if idx:
            figures.save(figures.pareto_front(rows, idx, reference), os.path.join(out, "pareto.png"), args.format)
        write_json(os.path.join(out, "pareto.json"), {**s, "provenance": provenance(cfg, argv)})
    lines = [f"pareto: {len(idx)} non-dominated of {s['candidates']} forward-swimming gaits ({len(rows)} points)"]
    lines += [f"  {r['steady_speed']:.4f} m/s, CoT {r['cost_of_transport']:.4f}: "
              + " ".join(f"{k}={r[k]:.4g}" for k in keys) for r in s["front_points"][:10]]
    emit(args, s, lines)
    return 0


def cmd_ks_study(args, argv) -> int:
    cfg = load(args)
    ks_max = study.ks_max(cfg)
    ks_values = (_sweep.parse_range(args.ks, "--ks") if args.ks else np.linspace(1.0, ks_max, 6))
    if np.any(ks_values <= 0):
        raise _config.ConfigError("--ks values must be > 0")
    if args.vary:
        raise _config.ConfigError("ks-study varies k_s, k_amp and psi itself; --vary is not taken here")
    p_vals = _sweep.parse_range(args.psi_deg or args.psi_default, "--psi-deg")
    if args.k_amp_count < 2:
        raise _config.ConfigError(f"--k-amp-count must be >= 2, got {args.k_amp_count}")
    out = out_dir(args)
    settings = _sweep.settings_from_config(cfg, args.objective, both=not args.only_objective, chunk=args.chunk,
                                           floquet=args.floquet)
    rows = study.ks_study(cfg, ks_values, p_vals, args.k_amp_count, args.objective, args.jobs, out,
                          not args.no_progress, args.backend, args.scheduler, settings)
    if out:
        write_csv(os.path.join(out, "ks_study.csv"), list(rows[0]), ([r[c] for c in rows[0]] for r in rows))
        figures.save(figures.ks_curve(rows), os.path.join(out, "ks_study.png"), args.format)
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
    sections = report.selected(args.sections.split(",")) if args.sections is not None else None
    links = links_study.parse_links(args.links) if args.links else None
    out = out_dir(args, "results")
    s = report.run(cfg, out, quick=args.quick, full=args.full, jobs=args.jobs,
                   progress=not args.no_progress, argv=argv, formats=args.format, links=links,
                   sections=None if sections is None else [sec.name for sec in sections])
    emit(args, s, report.summary_lines(s, out))
    return 0


def add_parsers(sub) -> None:
    p = parser(sub, "sweep", "mean speeds over a (k_amp, psi) grid (resumable)",
               f"{_sweep.DB_NAME} (the results store: every finished point; rerunning resumes), its exports "
               "sweep.csv (one row per grid point), sweep.json (grid, settings, provenance) and sweep.nc "
               "(the gridded results), summary.json, and speed_map.png for a (k_amp, psi) grid, sweep.png "
               "(a map or line plots) for another 1-D or 2-D grid (--format adds .svg/.pdf).")
    add_common(p, out_required=True)
    add_ranges(p, "0:1:21", "0:180:181", "the default grid, 21 x 181 (k_amp step 0.05, psi step 1 deg), is the "
               "paper's map resolution: a map is read point by point")
    add_format(p)
    p.add_argument("--plan", action="store_true",
                   help="print the sweep's plan (groups, chunks, warm-start chains, what --out already holds) "
                        "and exit: nothing is computed or written")
    p.set_defaults(func=cmd_sweep)

    p = parser(sub, "optimize", "grid sweep then bounded local refinement; with --vary, CMA-ES over "
                                "any keys with torque limits",
               "with --out DIR: the grid's store and exports (as `sweep`), optimum.json (the optimum, its "
               "row, provenance) and optimize_map.png (the grid's map with the search's path; --format adds "
               ".svg/.pdf); with CMA-ES, evaluations/ (its store) and optimize_path.csv.")
    add_common(p)
    add_format(p)
    add_ranges(p, "0:1:11", "0:180:37", "the default grid, 11 x 37 (k_amp step 0.1, psi step 5 deg), is coarser "
               "than sweep's: it only seeds the refinement, which finds the optimum between its points")
    p.add_argument("--max-torque", metavar="J=N_M", action="append", default=[],
                   help="torque limit on joint J (tau_J amplitude on the steady cycle, N m); repeatable")
    p.add_argument("--generations", type=int, default=gaitopt.DEFAULT_GENERATIONS,
                   help="CMA-ES generations (default %(default)s)")
    p.add_argument("--population", type=int, default=None, help="CMA-ES population, 4..10000 (default 4 + 3 ln d)")
    p.add_argument("--seed", type=int, default=0, help="CMA-ES random seed (default %(default)s)")
    p.set_defaults(func=cmd_optimize)

    p = parser(sub, "pareto", "gaits not dominated in (steady speed, cost of transport) over a grid",
               "with --out DIR: the grid's store and exports (as `sweep`), pareto.csv (the front's rows), "
               "pareto.json and pareto.png (--format adds .svg/.pdf).")
    add_common(p)
    add_ranges(p, "0:1:11", "0:180:19", "the default grid, 11 x 19 (k_amp step 0.1, psi step 10 deg), is coarse: "
               "a front needs gaits spread over the trade-off, not a fine map")
    add_format(p)
    p.set_defaults(func=cmd_pareto)

    p = parser(sub, "ks-study", "optimized speed against the amplitude bound k_s (paper Fig. 9)",
               "with --out DIR: ks_NN/ (one resumable sweep per k_s value), ks_study.csv, ks_study.json, "
               "ks_study.png (--format adds .svg/.pdf).")
    add_common(p)
    add_ranges(p, None, "0:180:19")
    p.add_argument("--ks", metavar="START:STOP:COUNT", default=None,
                   help="k_s values (default: 6 values from 1 to 0.5 pi / b)")
    p.add_argument("--k-amp-count", type=int, default=6, help="k_amp grid points in [0, k_s]")
    add_format(p)
    p.set_defaults(func=cmd_ks_study)

    p = parser(sub, "report", "the paper's study end to end: figures and report.md",
               "into --out (default results/): report.md, report.json, fig3_speed_map_ks1.png, "
               "fig3_speed_map_ks1_from_rest.png, fig4_joint_angles.png, fig5_speeds.png, "
               "fig6_snapshots.png, fig7_torques.png, fig8_speed_map_ksmax.png, fig9_ks_study.png "
               "(--format adds .svg/.pdf of each), baseline_swim.gif (the baseline's steady cycle), "
               "the resumable sweeps sweep_ks1/, sweep_ksmax/, ks_study/, and reconcile/ (the paper's "
               "features under other readings of the paper, as `robodolphin reconcile` writes them).")
    add_common(p)
    size = p.add_mutually_exclusive_group()
    size.add_argument("--quick", action="store_true", help="small grids (a smoke run)")
    size.add_argument("--full", action="store_true", help="the paper's full grids (slower)")
    p.add_argument("--jobs", type=int, default=os.cpu_count() or 1, help="threads")
    p.add_argument("--no-progress", action="store_true", help="no progress bars on stderr")
    p.add_argument("--links", metavar="START:STOP", default=None,
                   help="the links study's link counts (default 2:4 with --quick, 2:8, 2:12 with --full)")
    p.add_argument("--sections", metavar="A,B", default=None,
                   help=f"run only these sections (and those they need): {', '.join(report.NAMES)}; default all")
    add_format(p)
    p.set_defaults(func=cmd_report)
