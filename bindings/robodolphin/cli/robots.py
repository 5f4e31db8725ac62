"""``init``, ``models`` and ``links-study``: robots of any link count and their compiled models."""

from __future__ import annotations

import os

from .. import _core
from .. import config as _config
from .. import schema
from .. import figures
from .. import links_study
from .. import models as _models
from .. import robots
from ..derive.definition import MAX_LINKS, MIN_LINKS
from ..provenance import provenance
from ..writers import write_csv, write_json
from .common import add_common, emit, load, out_dir, parser, prepare_file


def cmd_init(args, argv) -> int:
    links = robots.check_links(args.links)
    prepare_file(args.out)  # under a file, read-only, '': exit code 2 before anything is built
    axes = None if args.axes is None else robots.check_axes(args.axes, links)
    cfg = robots.write(args.out, links, args.like, force=args.force, axes=axes)
    r = cfg["robot"]
    s = {"file": os.path.abspath(args.out), "links": links, "like": args.like, "joint_axes": r["joint_axes"],
         "total_length_m": sum(r["length"]), "total_mass_kg": sum(r["mass"]),
         "rule": robots.rule_text(links)}
    emit(args, s, [
        f"init: {links}-link robot like the {args.like} robot"
        + (f", spatial (joints {','.join(axes)})" if axes else "") + f" -> {args.out}",
        f"  {robots.rule_text(links)}; total length {s['total_length_m']:.4g} m, mass {s['total_mass_kg']:.5g} kg",
        f"  next: edit it, then `robodolphin simulate --config {args.out}`",
    ])
    return 0


def _build_line(b: "_models.ModelBuild") -> str:
    t = b.timings
    if b.source == "compiled-in":
        return f"{b.links} links: compiled into the package"
    if b.compiled:
        return (f"{b.links} links: built ({b.reason}) in {t.get('total_s', 0):.1f} s (derive {t['derive_s']:.1f} s, "
                f"emit {t['emit_s']:.1f} s, compile {t['compile_s']:.1f} s) -> {b.path}")
    return f"{b.links} links: loaded from the cache in {t.get('total_s', t.get('load_s', 0)) * 1e3:.1f} ms ({b.path})"


def cmd_models(args, argv) -> int:
    if args.action == "list":
        entries = _models.cached()
        s = {"compiled_in": list(_core.compiled_models()), "cache": str(_models.models_dir()),
             "cached": entries}
        lines = [f"compiled in: {', '.join(map(str, s['compiled_in']))} links",
                 f"cache: {s['cache']}" + ("" if entries else " (empty)")]
        for e in entries:
            state = "ok" if e.get("intact") else f"BROKEN ({e.get('problem')}; rebuilt on next use)"
            lines.append(f"  {e.get('links', '?')} links  {state}  {e.get('size') or 0:>8} bytes  "
                         f"{e.get('built') or ''}  {e['path']}")
        emit(args, s, lines)
        return 0
    if args.action == "build":
        if args.links is None:
            raise _config.ConfigError(f"models build needs --links N (N in [{MIN_LINKS}, {MAX_LINKS}])")
        links = robots.check_links(args.links)
        b = _models.library(links, force=args.force, progress=True)  # stderr: --json output stays clean
        s = {**b.as_dict(), "compiled_in": links in _core.compiled_models()}
        line = _build_line(b)
        if s["compiled_in"]:
            line += f" (the package's compiled-in {links}-link model is the one simulations use)"
        emit(args, s, [line])
        return 0
    done = _models.clean()
    lines = [f"models clean: removed {done['removed']} cached model(s) from {_models.models_dir()}"
             + (f" and {done['stale_builds']} leftover build director{'y' if done['stale_builds'] == 1 else 'ies'}"
                if done["stale_builds"] else "")]
    if done["in_progress"]:
        lines.append(f"  skipped {len(done['in_progress'])} being built by another process (removed once it has "
                     f"finished, by the next clean): {', '.join(done['in_progress'])}")
    emit(args, {**done, "cache": str(_models.models_dir())}, lines)
    return 0


def cmd_links_study(args, argv) -> int:
    cfg = load(args)
    links = links_study.parse_links(args.links)
    if args.periods is not None:
        schema.KEYS["sim.periods"].check(args.periods, name="--periods")
    out = out_dir(args)  # a bad --out is refused before the study, as every other command does
    rows = links_study.run(cfg, links, k_amp=args.k_amp, psi_deg=args.psi_deg, periods=args.periods,
                           jobs=args.jobs, progress=True)
    enough = links_study.enough_links(rows)
    if out:
        write_csv(os.path.join(out, "links_study.csv"), links_study.COLUMNS, links_study.table_rows(rows))
        figures.save(figures.links_study(rows), os.path.join(out, "links_study.png"))
        write_json(os.path.join(out, "links_study.json"), {"rows": rows, "enough_links": enough,
                                                           "robot": links_study.robot_text(cfg),
                                                           "tolerance": links_study.TOLERANCE,
                                                           "provenance": provenance(cfg, argv)})
    like = links_study.robot_text(cfg)
    s = {"rows": rows, "enough_links": enough, "tolerance": links_study.TOLERANCE, "robot": like}
    lines = [f"links-study: k_amp={args.k_amp:g} psi={args.psi_deg:g} deg, chains like {like}"]
    lines += ["   N  steady m/s  ratio   power W   CoT     tau1 N m  tau(N-1) N m  tail wave-fit residual mm"]
    lines += [f"  {r['links']:2d}  {r['steady_speed']:10.5f}  {r['speed_ratio']:.4f}  {r['mean_power_w']:7.3f}  "
              f"{r['cost_of_transport']:.4f}  {r['tau1_amplitude']:8.4f}  {r['fluke_joint_torque_amplitude']:12.4f}  "
              f"{r['wave_fit_residual_m'] * 1e3:8.3f}" for r in rows]
    lines.append("  " + links_study.answer(rows) + (f" Wrote {out}." if out else ""))
    emit(args, s, lines)
    return 0


def cmd_export_mjcf(args, argv) -> int:
    from .. import mjcf
    from ..writers import atomic_open

    prepare_file(args.out)
    cfg = load(args)
    robot = _config.robot(cfg)
    try:
        text = mjcf.to_xml(robot, name=os.path.splitext(os.path.basename(args.out))[0] or "robodolphin")
        ch = mjcf.chain(robot)
    except ValueError as e:
        raise _config.ConfigError(str(e)) from None
    with atomic_open(args.out) as fh:
        fh.write(text)
    s = {"file": os.path.abspath(args.out), "links": robot.links, "joint_axes": ch["axes"],
         "total_mass_kg": sum(ch["mass"]), "total_length_m": sum(ch["length"])}
    emit(args, s, [f"export-mjcf: {robot.links}-link chain (joints {','.join(ch['axes'])}), "
                   f"{s['total_mass_kg']:.4g} kg -> {args.out} (links, joints and inertias; no loads)"])
    return 0


def add_parsers(sub) -> None:
    p = parser(sub, "export-mjcf", "write the robot's links, joints and inertias as MuJoCo XML (MJCF)",
               "FILE (--out): the MJCF XML of the chain (bodies, hinge joints, masses and inertias; no fluid loads).",
               description="Write a spatial robot's chain (robot.joint_axes) as MuJoCo XML: one body per link with its "
                           "mass and inertia, one hinge per joint on its axis. The loads stay in robodolphin.")
    p.add_argument("--config", metavar="F", help="TOML configuration of a spatial robot (robot.joint_axes)")
    p.add_argument("--set", metavar="KEY=VALUE", action="append", default=[], help="override a value (repeatable)")
    p.add_argument("--out", metavar="FILE", required=True, help="the XML file to write, e.g. robot.xml")
    p.add_argument("--json", action="store_true", help="print the summary as JSON on stdout")
    p.set_defaults(func=cmd_export_mjcf)

    p = parser(sub, "init", "write a complete, commented configuration for an N-link robot",
               "FILE (--out): a TOML configuration with every key, each per-link value on its own line with its "
               "unit in a comment; it loads with --config unchanged.",
               description="Write a complete configuration for an N-link robot made by a rule (--like paper: the "
                           "paper's head and fluke, its total length 0.68 m and mass 7.88 kg, the tail cut into "
                           "N - 2 equal segments; robodolphin.robots), to edit into your own robot.")
    p.add_argument("--links", type=int, required=True, help=f"number of links N ({MIN_LINKS}..{MAX_LINKS})")
    p.add_argument("--like", choices=robots.LIKES, default="paper",
                   help="keep this robot's head, total length and mass (default: paper)")
    p.add_argument("--out", metavar="FILE", required=True, help="the TOML file to write, e.g. robot.toml")
    p.add_argument("--axes", metavar="A,B,...", default=None,
                   help="a spatial robot: one joint axis (pitch, yaw, roll) per joint, in order from the head, "
                        "e.g. pitch,yaw,pitch (default: the planar chain)")
    p.add_argument("--force", action="store_true", help="overwrite an existing file")
    p.add_argument("--json", action="store_true", help="print the summary as JSON on stdout")
    p.set_defaults(func=cmd_init)

    p = parser(sub, "models", "the compiled models: list the cache, build one, clean the cache",
               "build: the model's shared library and its sources in the model cache (ROBODOLPHIN_CACHE_DIR, "
               "`models list` shows where); clean removes them; list writes nothing.",
               description="The equations of motion of each link count: 2, 3 and 4 links are compiled into the "
                           "package, others are derived, compiled and cached on first use (robodolphin.models).")
    p.add_argument("action", choices=("list", "build", "clean"), help="list | build --links N | clean")
    p.add_argument("--links", type=int, default=None, help="build: the link count")
    p.add_argument("--force", action="store_true", help="build: rebuild even when cached")
    p.add_argument("--json", action="store_true", help="print the result as JSON on stdout")
    p.set_defaults(func=cmd_models)

    p = parser(sub, "links-study", "the same body wave on chains of N links (beyond the paper)",
               "with --out DIR: links_study.csv (one row per N), links_study.json (the rows, the answer, the robot "
               "used, provenance), links_study.png.",
               description="How many joints does the robot need? Each N-link chain is made from the robot of the "
                           "configuration (the paper's without --config; with --config, the file's: its head, "
                           "fluke, total length and mass kept, its tail cut into N - 2 equal segments), fitted "
                           "to the same body wave and simulated; the output names the robot used.")
    add_common(p)
    p.add_argument("--links", metavar="START:STOP", default="2:10",
                   help="link counts, inclusive (default 2:10), or a list like 2,4,8")
    p.add_argument("--k-amp", type=float, default=1.0, help="fluke amplitude factor (default 1)")
    p.add_argument("--psi-deg", type=float, default=0.0, help="fluke phase advance, degrees (default 0)")
    p.add_argument("--periods", type=float, default=None, help="from-rest run length (default sim.periods)")
    p.add_argument("--jobs", type=int, default=os.cpu_count() or 1, help="threads")
    p.set_defaults(func=cmd_links_study)
