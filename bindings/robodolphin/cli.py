"""The ``robodolphin`` command line.

Every subcommand takes ``--config F`` (TOML; the paper preset is built in)
and ``--set section.key=value`` overrides, writes into ``--out DIR`` and
prints a short summary (``--json``: the summary as JSON on stdout).  Bad
arguments or configuration values exit with code 2 and name the key.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import time
from typing import Any, Sequence

import numpy as np

from . import config as _config
from . import sweep as _sweep

EXIT_USAGE = 2


class UsageError(ValueError):
    pass


# --- provenance ------------------------------------------------------------------

def git_revision() -> str:
    for where in (os.path.dirname(os.path.abspath(__file__)), os.getcwd()):
        try:
            out = subprocess.run(
                ["git", "rev-parse", "HEAD"], cwd=where, capture_output=True, text=True, timeout=5
            )
            if out.returncode == 0:
                return out.stdout.strip()
        except (OSError, subprocess.SubprocessError):
            pass
    return "unknown"


def provenance(cfg: dict, argv: Sequence[str] | None) -> dict:
    import scipy
    import sympy

    from . import __version__

    return {
        "robodolphin": __version__,
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "sympy": sympy.__version__,
        "python": sys.version.split()[0],
        "git_revision": git_revision(),
        "command": ["robodolphin", *(argv if argv is not None else sys.argv[1:])],
        "date": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
        "config": cfg,
    }


def write_json(path: str, doc: Any) -> str:
    with open(path, "w") as fh:
        json.dump(_clean(doc), fh, indent=2)
        fh.write("\n")
    return path


def _clean(x):
    """JSON-safe: NaN/inf become null, NumPy types become Python ones."""
    if isinstance(x, dict):
        return {k: _clean(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_clean(v) for v in x]
    if isinstance(x, np.ndarray):
        return _clean(x.tolist())
    if isinstance(x, (np.floating, float)):
        return float(x) if math.isfinite(x) else None
    if isinstance(x, np.integer):
        return int(x)
    return x


# --- shared options --------------------------------------------------------------

def _common(p: argparse.ArgumentParser, out_required: bool = False) -> None:
    p.add_argument("--config", metavar="F", help="TOML configuration (default: the paper preset)")
    p.add_argument("--set", metavar="KEY=VALUE", action="append", default=[],
                   help="override a value, e.g. hydro.alpha_stall_deg=12 (repeatable)")
    p.add_argument("--out", metavar="DIR", required=out_required, help="output directory")
    p.add_argument("--json", action="store_true", help="print the summary as JSON on stdout")


def _ranges(p: argparse.ArgumentParser, k_default: str | None, psi_default: str) -> None:
    if k_default is not None:
        p.add_argument("--k-amp", metavar="START:STOP:COUNT", default=k_default,
                       help=f"k_amp values, inclusive (default {k_default})")
    p.add_argument("--psi-deg", metavar="START:STOP:COUNT", default=psi_default,
                   help=f"psi values in degrees, inclusive (default {psi_default})")
    p.add_argument("--objective", choices=_sweep.OBJECTIVES, default="steady",
                   help="speed to maximize: steady (limit cycle) or from-rest (n-period average)")
    p.add_argument("--jobs", type=int, default=os.cpu_count() or 1, help="threads (or Dask workers)")
    p.add_argument("--backend", choices=("threads", "dask"), default="threads",
                   help="threads in this process, or Dask workers (a LocalCluster without --scheduler)")
    p.add_argument("--scheduler", metavar="ADDRESS", help="Dask scheduler address (default: a LocalCluster)")
    p.add_argument("--chunk", type=int, default=None,
                   help="points per chunk: the unit of resume and of Dask work (default: one grid row)")
    p.add_argument("--only-objective", action="store_true",
                   help="compute only the --objective speed (faster; the other column is left empty)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")


def _load(args) -> dict:
    return _config.load_config(args.config, args.set)


def _out(args, default: str | None = None) -> str | None:
    out = args.out or default
    if out is not None:
        os.makedirs(out, exist_ok=True)
    return out


def _emit(args, summary: dict, lines: Sequence[str]) -> None:
    if args.json:
        print(json.dumps(_clean(summary), indent=2))
    else:
        for line in lines:
            print(line)


# --- simulate -------------------------------------------------------------------

def _k_psi(args, cfg) -> tuple[float, float]:
    k = cfg["gait"]["k_amp"] if args.k_amp is None else args.k_amp
    p = cfg["gait"]["psi_deg"] if args.psi_deg is None else args.psi_deg
    if not math.isfinite(k) or k < 0:
        raise _config.ConfigError(f"--k-amp must be finite and >= 0, got {k}")
    if not math.isfinite(p):
        raise _config.ConfigError(f"--psi-deg must be finite, got {p}")
    return float(k), float(p)


def study_point(cfg: dict, k_amp: float, psi_deg: float, periods: float | None = None,
                samples_per_period: int | None = None) -> dict:
    """One gait end to end: the run from rest, the steady cycle, and their figures' data."""
    from . import _core
    from . import gait as _gait
    from .sim import simulate

    robot = _config.robot(cfg)
    g = _config.gait(cfg, k_amp, psi_deg)
    res = simulate(cfg, robot=robot, gait=g, periods=periods, samples_per_period=samples_per_period)
    cg = _config.core_gait(g)
    st = _core.steady_state(robot, cg, guess=res.summary["y_end"][2:])
    cycle = None
    if st["status"] != "failed":
        z = st["z"]
        cycle = simulate(cfg, robot=robot, gait=g, periods=1, samples_per_period=200, y0=[0.0, 0.0, *z])
    ok = st["status"] != "failed"
    speed = st["mean_speed"] if ok else math.nan
    power = st["mean_power"] if ok else math.nan
    summary = {
        "k_amp": k_amp,
        "psi_deg": psi_deg,
        "steady_speed": speed,
        "mean_speed_from_rest": res.summary["mean_speed"],
        "periods": res.summary["duration"] / res.summary["period"],
        "torque_amplitude": st["torque_amplitude"] if ok else [math.nan] * (robot.links - 1),
        "torque_amplitude_from_rest_last_period": res.summary["torque_amplitude"],
        "settle_time_s": res.summary["settle_time"],
        "fluke_amplitude_deg": _gait.gait_summary(g)["fluke_amplitude_deg"],
        "mean_power_w": power,
        "cost_of_transport": power / (robot.total_mass * _sweep.G * abs(speed)) if speed else math.nan,
        "steady_status": st["status"],
        "steady_newton_iterations": st["iterations"],
        "steady_mean_u2": st["mean_u2"],
        "steady_peak_alpha_deg": math.degrees(st["peak_alpha"]) if ok else math.nan,
        "period_s": res.summary["period"],
        "period_mean_speed": res.summary["period_mean_speed"],
        "rhs_evals": res.summary["rhs_evals"],
        "stall_switches": res.summary["stall_switches"],
        "wall_time_s": res.summary["wall_time"],
    }
    if st["message"]:
        summary["steady_message"] = st["message"]
    return {"summary": summary, "result": res, "cycle": cycle, "gait": g, "robot": robot}


def cmd_simulate(args, argv) -> int:
    from . import figures

    cfg = _load(args)
    if args.periods is not None and not (0 < args.periods <= 1e5):
        raise _config.ConfigError(f"--periods must be in (0, 1e5], got {args.periods}")
    k, p = _k_psi(args, cfg)
    pt = study_point(cfg, k, p, periods=args.periods)
    s = pt["summary"]
    out = _out(args)
    if out:
        files = pt["result"].save(out)
        links = pt["robot"].links
        files["speeds_png"] = figures.speeds_over_time(pt["result"], os.path.join(out, "speeds.png"))
        files["tracks_png"] = figures.tracks(pt["result"], os.path.join(out, "tracks.png"), links)
        if pt["cycle"] is not None:
            c = pt["cycle"]
            files["torques_png"] = figures.torques_over_period({"": (c.t, c.tau)}, os.path.join(out, "torques.png"))
        files["joint_angles_png"] = figures.joint_angles(_config.base_gait(cfg), os.path.join(out, "joint_angles.png"),
                                                         modified=pt["gait"] if (k, p) != (1.0, 0.0) else None)
        write_json(os.path.join(out, "summary.json"), {**s, "files": files, "provenance": provenance(cfg, argv)})
    taus = ", ".join(f"{v:.4f}" for v in s["torque_amplitude"])
    _emit(args, s, [
        f"simulate: k_amp={k:g} psi={p:g} deg, fluke amplitude {s['fluke_amplitude_deg']:.3f} deg",
        f"  steady speed {s['steady_speed']:.5f} m/s ({s['steady_status']}), "
        f"from rest over {s['periods']:g} periods {s['mean_speed_from_rest']:.5f} m/s, settle {s['settle_time_s']:.2f} s",
        f"  torque amplitudes [{taus}] N m, mean power {s['mean_power_w']:.4f} W, CoT {s['cost_of_transport']:.4f}",
        f"  {s['rhs_evals']} RHS evaluations, {s['wall_time_s'] * 1e3:.1f} ms" + (f"; wrote {out}" if out else ""),
    ])
    return 0


# --- sweep / optimize -------------------------------------------------------------

def _sweep_rows(args, cfg, argv, k_vals, p_vals, out, label="sweep", stats=None):
    settings = _sweep.settings_from_config(cfg, args.objective, both=not args.only_objective, chunk=args.chunk)
    pts = _sweep.grid_points(k_vals, p_vals)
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
    from . import figures

    cfg = _load(args)
    k_vals = _sweep.parse_range(args.k_amp, "--k-amp")
    p_vals = _sweep.parse_range(args.psi_deg, "--psi-deg")
    out = _out(args)
    t0 = time.perf_counter()
    stats: dict = {}
    rows, _ = _sweep_rows(args, cfg, argv, k_vals, p_vals, out, stats=stats)
    wall = time.perf_counter() - t0
    best = _best(rows, args.objective)
    failed = sum(r["status"] in ("failed", "error") for r in rows)
    if out:
        figures.speed_map(rows, os.path.join(out, "speed_map.png"), args.objective)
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
    _emit(args, s, lines)
    return 0


def _bounds(k_vals, p_vals):
    return (float(min(k_vals)), float(max(k_vals))), (float(min(p_vals)), float(max(p_vals)))


def cmd_optimize(args, argv) -> int:
    cfg = _load(args)
    k_vals = _sweep.parse_range(args.k_amp, "--k-amp")
    p_vals = _sweep.parse_range(args.psi_deg, "--psi-deg")
    out = _out(args)
    rows, settings = _sweep_rows(args, cfg, argv, k_vals, p_vals, out)
    opt = _sweep.optimize(cfg, rows, args.objective, _bounds(k_vals, p_vals), settings)
    s = {k: opt[k] for k in ("objective", "k_amp", "psi_deg", "speed", "grid_best", "evaluations")}
    s["steady_speed"] = opt["row"]["steady_speed"]
    s["mean_speed_from_rest"] = opt["row"]["mean_speed_from_rest"]
    if out:
        write_json(os.path.join(out, "optimum.json"), {**s, "row": opt["row"], "provenance": provenance(cfg, argv)})
    _emit(args, s, [
        f"optimize ({args.objective}): k_amp={s['k_amp']:.4f} psi={s['psi_deg']:.3f} deg speed {s['speed']:.5f} m/s",
        f"  grid best k_amp={s['grid_best']['k_amp']:g} psi={s['grid_best']['psi_deg']:g} deg "
        f"speed {s['grid_best']['speed']:.5f} m/s; {s['evaluations']} refinement evaluations",
    ])
    return 0


def ks_study(cfg: dict, ks_values, psi_vals, k_count: int, objective: str, jobs: int, out: str | None,
             progress: bool, backend: str = "threads", scheduler: str | None = None,
             settings: "_sweep.SweepSettings | None" = None) -> list[dict]:
    """For each k_s: sweep k_amp in [0, k_s] x psi, refine; and amplitude scaling alone."""
    settings = settings or _sweep.settings_from_config(cfg, objective)
    rows = []
    for i, ks in enumerate(ks_values):
        k_vals = np.linspace(0.0, ks, k_count)
        pts = _sweep.grid_points(k_vals, psi_vals)
        sub = os.path.join(out, f"ks_{i:02d}") if out else None
        grid = _sweep.run_sweep(cfg, pts, settings, jobs=jobs, out_dir=sub, progress=progress,
                                backend=backend, scheduler=scheduler, label=f"k_s={ks:.3g}",
                                meta_extra={"k_s": float(ks)})
        opt = _sweep.optimize(cfg, grid, objective, _bounds(k_vals, psi_vals), settings)
        scale = _sweep.evaluate_points(_config.robot(cfg), _config.core_gait(_config.base_gait(cfg)),
                                       [(float(ks), 0.0)], settings)[0]
        rows.append({
            "k_s": float(ks), "optimized_speed": opt["speed"], "k_amp": opt["k_amp"], "psi_deg": opt["psi_deg"],
            "scaling_only_speed": _sweep.objective_value(scale, objective),
        })
    return rows


def cmd_ks_study(args, argv) -> int:
    import csv

    from . import figures
    from . import gait as _gait

    cfg = _load(args)
    b = _gait.gait_summary(_config.base_gait(cfg))["fluke_amplitude_rad"]
    ks_max = 0.5 * math.pi / b
    ks_values = (_sweep.parse_range(args.ks, "--ks") if args.ks else np.linspace(1.0, ks_max, 6))
    if np.any(ks_values <= 0):
        raise _config.ConfigError("--ks values must be > 0")
    p_vals = _sweep.parse_range(args.psi_deg, "--psi-deg")
    if args.k_amp_count < 2:
        raise _config.ConfigError(f"--k-amp-count must be >= 2, got {args.k_amp_count}")
    out = _out(args)
    settings = _sweep.settings_from_config(cfg, args.objective, both=not args.only_objective, chunk=args.chunk)
    rows = ks_study(cfg, ks_values, p_vals, args.k_amp_count, args.objective, args.jobs, out,
                    not args.no_progress, args.backend, args.scheduler, settings)
    if out:
        with open(os.path.join(out, "ks_study.csv"), "w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows(rows)
        figures.ks_curve(rows, os.path.join(out, "ks_study.png"))
        write_json(os.path.join(out, "ks_study.json"), {"rows": rows, "ks_max": ks_max,
                                                        "provenance": provenance(cfg, argv)})
    best = max(rows, key=lambda r: r["optimized_speed"])
    s = {"ks_max": ks_max, "rows": rows, "k_amp": best["k_amp"], "psi_deg": best["psi_deg"],
         "speed": best["optimized_speed"]}
    lines = [f"ks-study ({args.objective}), ks_max = 0.5 pi / b = {ks_max:.4f}"]
    lines += [f"  k_s={r['k_s']:.3f}: optimized {r['optimized_speed']:.4f} m/s at k_amp={r['k_amp']:.3f} "
              f"psi={r['psi_deg']:.2f}; scaling only {r['scaling_only_speed']:.4f} m/s" for r in rows]
    _emit(args, s, lines)
    return 0


# --- derive / gait / report ---------------------------------------------------------

def cmd_derive(args, argv) -> int:
    from .derive import cli as derive_cli

    if args.config or args.set:
        raise _config.ConfigError("derive takes no --config/--set: the derivation is symbolic")
    return derive_cli.run(args)


def cmd_gait(args, argv) -> int:
    from . import gait as _gait

    # The same --config/--set as every other command: all keys are checked
    # here; the gait itself reads the [robot], [wave] and [gait] ones.
    cfg = _config.load_config(args.config, args.set)
    args.set = [item for item in args.set if item.split(".", 1)[0].strip() in ("robot", "wave", "gait")]
    rc = _gait.gait_command(args)
    path = os.path.join(args.out, "gait.json")
    with open(path) as fh:
        doc = json.load(fh)
    doc["provenance"] = provenance(cfg, argv)
    write_json(path, doc)
    return rc


def cmd_report(args, argv) -> int:
    from . import report

    cfg = _load(args)
    out = _out(args, "results")
    s = report.run(cfg, out, quick=args.quick, full=args.full, jobs=args.jobs,
                   progress=not args.no_progress, argv=argv)
    _emit(args, s, report.summary_lines(s, out))
    return 0


# --- entry -------------------------------------------------------------------------

def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="robodolphin",
        description="Kane-method robotic dolphin (Shen et al. 2012): simulate a gait, sweep and optimize "
        "the fluke's amplitude and phase, reproduce the paper's study. Each command takes --config F and "
        "--set section.key=value; bad values exit with code 2.",
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = sub.add_parser("simulate", help="one gait: run from rest and the steady cycle")
    _common(p)
    p.add_argument("--periods", type=float, default=None, help="from-rest run length (default sim.periods)")
    p.add_argument("--k-amp", type=float, default=None, help="fluke amplitude factor (default gait.k_amp)")
    p.add_argument("--psi-deg", type=float, default=None, help="fluke phase advance, degrees (default gait.psi_deg)")
    p.set_defaults(func=cmd_simulate)

    p = sub.add_parser("sweep", help="mean speeds over a (k_amp, psi) grid (resumable)")
    _common(p, out_required=True)
    _ranges(p, "0:1:21", "0:180:181")
    p.set_defaults(func=cmd_sweep)

    p = sub.add_parser("optimize", help="grid sweep then bounded local refinement")
    _common(p)
    _ranges(p, "0:1:11", "0:180:37")
    p.set_defaults(func=cmd_optimize)

    p = sub.add_parser("ks-study", help="optimized speed against the amplitude bound k_s (paper Fig. 9)")
    _common(p)
    _ranges(p, None, "0:180:19")
    p.add_argument("--ks", metavar="START:STOP:COUNT", default=None,
                   help="k_s values (default: 6 values from 1 to 0.5 pi / b)")
    p.add_argument("--k-amp-count", type=int, default=6, help="k_amp grid points in [0, k_s]")
    p.set_defaults(func=cmd_ks_study)

    p = sub.add_parser("derive", help="derive and emit the equations for N links")
    from .derive import cli as derive_cli

    derive_cli.add_arguments(p)
    p.add_argument("--config", help=argparse.SUPPRESS)
    p.add_argument("--set", action="append", default=[], help=argparse.SUPPRESS)
    p.set_defaults(func=cmd_derive)

    p = sub.add_parser("gait", help="fit the body wave; joint-angle table and figure")
    from . import gait as _gait

    _gait.add_gait_arguments(p)
    p.set_defaults(func=cmd_gait)

    p = sub.add_parser("report", help="the paper's study end to end: figures and report.md")
    _common(p)
    size = p.add_mutually_exclusive_group()
    size.add_argument("--quick", action="store_true", help="small grids (a smoke run)")
    size.add_argument("--full", action="store_true", help="the paper's full grids (slower)")
    p.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    p.add_argument("--no-progress", action="store_true")
    p.set_defaults(func=cmd_report)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    argv = list(sys.argv[1:] if argv is None else argv)
    try:
        args = parser.parse_args(argv)
    except SystemExit as e:
        return int(e.code) if isinstance(e.code, int) else EXIT_USAGE
    if hasattr(args, "jobs") and args.jobs is not None and not 1 <= args.jobs <= 256:
        print(f"robodolphin {args.command}: error: --jobs must be in [1, 256], got {args.jobs}", file=sys.stderr)
        return EXIT_USAGE
    try:
        return args.func(args, argv)
    except ValueError as e:  # ConfigError and every validation error name the key
        print(f"robodolphin {args.command}: error: {e}", file=sys.stderr)
        return EXIT_USAGE
    except RuntimeError as e:  # SimulationError: the time reached is in the message
        print(f"robodolphin {args.command}: simulation failed: {e}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(f"\nrobodolphin {args.command}: interrupted; finished results are kept in --out", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
