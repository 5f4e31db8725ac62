"""``simulate`` and ``gait``: one gait, its run and its servo table."""

from __future__ import annotations

import math
import os
import time

from .. import actuators
from .. import config as _config
from .. import schema
from .. import body
from .. import evidence
from .. import figures
from .. import point
from .. import study
from ..gait.export import gait_summary, write_joint_table
from ..provenance import provenance
from ..writers import write_json
from .common import Interrupted, add_common, add_format, emit, k_psi, load, out_dir, parser


def _figure(files: dict, name: str, fig, out: str, formats) -> None:
    """Save ``fig`` as out/name.png (plus the --format files) and record the files."""
    for path in figures.save_all(fig, os.path.join(out, f"{name}.png"), formats):
        files[f"{name}_{os.path.splitext(path)[1][1:]}"] = path


def cmd_simulate(args, argv) -> int:
    cfg = load(args)
    if args.periods is not None:
        schema.KEYS["sim.periods"].check(args.periods, name="--periods")
    k, p = k_psi(args, cfg)
    out = out_dir(args)
    try:
        pt = study.study_point(cfg, k, p, periods=args.periods)
    except KeyboardInterrupt:
        raise Interrupted("interrupted; nothing was written" + (f" to {out}" if out else "")) from None
    s = pt["summary"]
    if out and "joint_axes" in s:  # a spatial robot: its run, the 3D track and the speeds
        files = pt["result"].save(out)
        res = pt["result"]
        _figure(files, "track_3d", figures.track_3d(res), out, args.format)
        _figure(files, "speeds", figures.speeds_over_time(res, steady_speed=s["steady_speed"]), out, args.format)
        write_json(os.path.join(out, "summary.json"), {**s, "files": files, "provenance": provenance(cfg, argv)})
    elif out:
        files = pt["result"].save(out)
        res = pt["result"]
        geom = body.Geometry.from_config(cfg, res.point_names)
        fmt = args.format
        _figure(files, "speeds", figures.speeds_over_time(res, steady_speed=s["steady_speed"]), out, fmt)
        _figure(files, "tracks", figures.tracks(res, pt["robot"].links, periods=min(3.0, s["periods"]),
                                                geometry=geom), out, fmt)
        if pt["cycle"] is not None:
            c = pt["cycle"]
            _figure(files, "torques", figures.torques_over_period({f"k_amp = {k:g}, psi = {p:g} deg": (c.t, c.tau)}),
                    out, fmt)
            _figure(files, "phase_portrait", figures.phase_portrait(c, res), out, fmt)
            if "theta_ref" in c.series:  # actuators on the joints: the angles against the gait's
                _figure(files, "tracking", actuators.tracking_figure(c), out, fmt)
        modified = pt["gait"] if (k, p) != (1.0, 0.0) else None
        _figure(files, "joint_angles", figures.joint_angles(_config.base_gait(cfg), modified=modified), out, fmt)
        write_json(os.path.join(out, "summary.json"), {**s, "files": files, "provenance": provenance(cfg, argv)})
    taus = ", ".join(f"{v:.4f}" for v in point.torques(s, pt["robot"].links - 1))
    spatial = [] if "joint_axes" not in s else [
        f"  spatial ({','.join(s['joint_axes'])}): per steady period heading "
        f"{s['steady_heading_change_deg_per_period']:+.4f} deg, climb {s['steady_climb_per_period_m']:+.5f} m, "
        f"pitch {s['steady_pitch_deg']:+.3f} deg, roll {s['steady_roll_deg']:+.3f} deg",
        "  steady turn: " + ("straight (radius inf)" if s["steady_straight"] else
                             f"radius {s['steady_turn_radius_m']:.4f} m ({s['steady_turn_radius_body_lengths']:.3f} body "
                             f"lengths), rate {s['steady_turn_rate_deg_s']:+.4f} deg/s")
        + f", speed along the path {s['steady_speed_along_path_m_s']:.5f} m/s, climb {s['steady_climb_rate_m_s']:+.5f} "
          f"m/s, mean bank {s['steady_mean_bank_deg']:+.3f} deg, mean pitch {s['steady_mean_pitch_deg']:+.3f} deg"]
    lines = [
        f"simulate: k_amp={k:g} psi={p:g} deg, fluke amplitude {s['fluke_amplitude_deg']:.3f} deg",
        f"  steady speed {s['steady_speed']:.5f} m/s ({s['status']}), "
        f"from rest over {s['periods']:g} periods {s['mean_speed_from_rest']:.5f} m/s, {_settle_text(s)}",
        f"  torque amplitudes [{taus}] N m, mean power {s['mean_power_w']:.4f} W, CoT {s['cost_of_transport']:.4f}",
        *merit_lines(s),
    ]
    if "tracking" in s:  # actuators on the joints: how the steady cycle tracks the gait (docs/model.md §16.5)
        lines.append(f"  actuators {cfg['actuator']['model']}, tracking on the steady cycle:")
        lines += ["  " + line for line in actuators.tracking_lines(s["tracking"])]
    lines.append(f"  {s['rhs_evals']} RHS evaluations from rest; "
                 + ("the run from rest" if spatial else "the point") + f" computed in {s['wall_time_s'] * 1e3:.1f} ms"
                 + (f"; wrote {out}" if out else ""))
    evidence.emit(s["warnings"])  # on stderr, once the files are written; the summary carries them too
    emit(args, s, lines + spatial)
    return 0


def _settle_text(s: dict) -> str:
    """The settle time, or how far the run from rest got when it never came within 1 % of the steady speed."""
    t, last, v = s["settle_time_s"], s.get("last_period_speed_from_rest", math.nan), s["steady_speed"]
    if math.isfinite(t):
        return f"settle {t:.2f} s"
    if math.isfinite(last) and math.isfinite(v) and v:
        return f"not settled within 1 % (the last period at {last / v:.3f} of the steady speed)"
    return "settle n/a"


def merit_lines(s: dict) -> list[str]:
    """The figures of merit and the Floquet verdict of a study point's summary (or why there are none)."""
    if s["status"] == point.NO_ORBIT:
        return [f"  {s['steady_message']}"]
    if s["status"] not in point.CONVERGED or "strouhal" not in s:
        return []  # no cycle, or a spatial robot's point (no figures of merit yet)
    lines = [f"  positive power {s['mean_positive_power_w']:.4f} W, absolute {s['mean_absolute_power_w']:.4f} W; "
             f"Strouhal {s['strouhal']:.3f}, Froude efficiency {s['froude_efficiency']:.3f}"]
    if s["stability"]:
        mult = ", ".join(f"{s[f'floquet{k}_modulus']:.4f}∠{s[f'floquet{k}_angle_deg']:.0f}°"
                         for k in range(1, point.MULTIPLIERS + 1))
        lines.append(f"  Floquet multipliers {mult}: {s['stability']} (largest {s['floquet_max_modulus']:.4f})")
    return lines


def cmd_gait(args, argv) -> int:
    cfg = load(args)
    _config.require_fitted_cycle(cfg, "gait (the fitted gait's table and figure)")
    k, p = k_psi(args, cfg)
    cfg["gait"]["k_amp"], cfg["gait"]["psi_deg"] = k, p
    out = out_dir(args)
    t0 = time.perf_counter()
    base = _config.base_gait(cfg)
    fit_time = time.perf_counter() - t0
    cmd = _config.gait(cfg, k, p)
    modified = k != 1.0 or p != 0.0
    table = write_joint_table(cmd, os.path.join(out, "joint_table.csv"), samples=cfg["gait"]["samples"])
    png = figures.save(figures.joint_angles(base, modified=cmd if modified else None),
                       os.path.join(out, "joint_angles.png"), args.format)
    summary = gait_summary(base)
    summary["k_amp"], summary["psi_deg"] = k, p
    csum = gait_summary(cmd)
    summary["commanded_fluke_amplitude_deg"] = csum["fluke_amplitude_deg"]
    summary["commanded_fluke_amplitude_rad"] = csum["fluke_amplitude_rad"]
    summary["commanded_fluke_phase_deg"] = csum["phase_deg"][-1]
    jpath = write_json(os.path.join(out, "gait.json"), {
        "summary": summary,
        "commanded": csum,
        "coefficients": cmd.to_dict(),
        "base_coefficients": base.to_dict(),
        "config": cfg,
        "joint_table": "smooth commanded profile evaluated at t_i = i T / M",
        "provenance": provenance(cfg, argv),
    })
    summary["files"] = {"joint_table": table, "gait_json": jpath, "figure": png}
    lines = [
        f"gait: N = {len(cfg['robot']['length'])} links, f = {base.frequency:g} Hz"
        + (f" (gait.frequency_hz; the wave's {cfg['wave']['f']:g} Hz)" if cfg["gait"]["frequency_hz"] else "") + ", "
        f"M = {cfg['gait']['samples']} samples, H = {cfg['gait']['harmonics']} harmonics, fit residual "
        f"{summary['fit_residual_rad']:.2e} rad ({fit_time:.3f} s)",
        "joint angle     amplitude_deg   phase_deg",
        *(f"{k:<5d} theta{jn:<3d} {a:12.4f}   {ph:10.3f}"
          for k, (jn, a, ph) in enumerate(zip(summary["joints"], summary["amplitude_deg"], summary["phase_deg"]),
                                          start=1)),
        f"fluke amplitude b = {summary['fluke_amplitude_deg']:.4f} deg ({summary['fluke_amplitude_rad']:.6f} rad); "
        "ks_max = 0.5 pi / b = " + (f"{summary['ks_max']:.4f}" if summary["ks_max"] is not None else "n/a"),
    ]
    if modified:
        lines.append(f"commanded fluke: k_amp = {k:g}, psi = {p:g} deg -> amplitude "
                     f"{csum['fluke_amplitude_deg']:.4f} deg")
    lines.append(f"wrote {table}, {jpath}, {png}")
    emit(args, summary, lines)
    return 0


def add_parsers(sub) -> None:
    p = parser(sub, "simulate", "one gait: run from rest and the steady cycle",
               "with --out DIR: series.npz (every array, every tracked point's positions, and a units table), "
               "series.csv (the flat columns, each named with its unit: t_s, x_m, theta1_rad, tau1_n_m, alpha_rad, "
               "...), config.json, "
               "summary.json (summary, file list, provenance), speeds.png (u1, u2 from rest), tracks.png "
               "(head and fluke tracks with the body, equal axes), torques.png (steady period), "
               "phase_portrait.png (the limit cycle: head pitch and speeds, the approach from rest faint), "
               "joint_angles.png, with actuators tracking.png (the joints against the gait over the steady "
               "period); --format adds .svg/.pdf of each figure. Without --out only the summary is printed; its "
               "warnings (not settled, implausible, below a servo's deadband, unstable) go to stderr too. "
               "`robodolphin animate --from DIR` makes a movie of the saved run.")
    add_common(p)
    add_format(p)
    p.add_argument("--periods", type=float, default=None, help="from-rest run length (default sim.periods)")
    p.add_argument("--k-amp", type=float, default=None, help="fluke amplitude factor (default gait.k_amp)")
    p.add_argument("--psi-deg", type=float, default=None, help="fluke phase advance, degrees (default gait.psi_deg)")
    p.set_defaults(func=cmd_simulate)

    p = parser(sub, "gait", "fit the body wave; joint-angle table and figure",
               "joint_table.csv (the servo table: M samples of each joint angle), gait.json (summary, "
               "Fourier coefficients, configuration, provenance), joint_angles.png (--format adds .svg/.pdf).")
    add_common(p, out_required=True)
    add_format(p)
    p.add_argument("--k-amp", metavar="K", type=float, default=None,
                   help="fluke amplitude factor k_amp >= 0 (default: gait.k_amp)")
    p.add_argument("--psi-deg", metavar="P", type=float, default=None,
                   help="fluke phase advance psi in degrees (default: gait.psi_deg)")
    p.set_defaults(func=cmd_gait)
