"""``control``: the step response of a speed or pitch loop on a CPG robot (docs/model.md §19)."""

from __future__ import annotations

import os
import time

from .common import add_common, add_format, emit, load, out_dir, parser

# robodolphin.control.LOOPS, spelled here so that --help loads neither NumPy nor the core (tests/test_control.py
# checks that they are the same).
LOOPS = ("speed-frequency", "speed-amplitude", "depth", "head-pitch", "heading")


def cmd_control(args, argv) -> int:
    from .. import control, figures
    from ..provenance import provenance
    from ..writers import write_json

    cfg = load(args)
    t0 = time.perf_counter()
    r = control.step_response(cfg, args.loop, before=args.before, after=args.after, t_step=args.step_time,
                              duration=args.duration, control_dt=args.control_dt, kp=args.kp, ki=args.ki, kd=args.kd,
                              u_min=args.u_min, u_max=args.u_max, band=args.band / 100.0)
    wall = time.perf_counter() - t0
    f, u = r.figures, r.units
    s = {"loop": r.loop, **{k: r.settings[k] for k in ("before", "after", "t_step", "duration", "control_dt", "kp",
                                                        "ki", "u_min", "u_max", "output", "measurement")},
         "setpoint_unit": u["setpoint"], "output_unit": r.settings["output_unit"],
         "rise_time_s": f["rise_time"], "overshoot_percent": f["overshoot"], "settling_time_s": f["settling_time"],
         "settling_band_percent": 100 * f["band"], "settled": bool(f["settled"]),
         "steady_error": f["steady_error"], "wall_time_s": wall}
    if r.loop == "heading":  # the spatial loop's own figures (deg): the bias reached and the end state
        s.update({k: r.settings[k] for k in ("kd", "b0", "yaw_joint", "bias_peak_deg", "final_bias_deg",
                                             "final_turn_rate_deg_s", "law", "warnings")})
    out = out_dir(args)
    if out:
        files = {"csv": os.path.join(out, "step_response.csv")}
        control.write_csv(r, files["csv"])
        for path in figures.save_all(control.step_figure(r), os.path.join(out, "step_response.png"), args.format):
            files[f"figure_{os.path.splitext(path)[1][1:]}"] = path
        s["files"] = files
        write_json(os.path.join(out, "summary.json"), {**s, "provenance": provenance(cfg, argv)})
    lines = [f"control: {r.loop} step {r.settings['before']:g} -> {r.settings['after']:g} {u['setpoint']} at "
             f"t = {r.settings['t_step']:g} s (control_dt {r.settings['control_dt']:g} s, "
             f"{'PID' if 'kd' in r.settings else 'PI'} kp={r.settings['kp']:g} "
             f"ki={r.settings['ki']:g}" + (f" kd={r.settings['kd']:g}" if "kd" in r.settings else "") +
             f" on the {r.settings['output']})",
             f"  rise time (10-90 %) {f['rise_time']:.3f} s, overshoot {f['overshoot']:.2f} %, settling time "
             f"({100 * f['band']:.0f} % band) {f['settling_time']:.3f} s, steady error {f['steady_error']:.4g} "
             f"{u['steady_error']} (last {r.settings['window']:g} s), {wall:.1f} s wall"]
    if r.loop == "heading":
        lines.append(f"  yaw bias (joint {r.settings['yaw_joint'] + 1}) peak {r.settings['bias_peak_deg']:.3f} deg "
                     f"(limits [{r.settings['u_min']:g}, {r.settings['u_max']:g}] deg), at the end "
                     f"{r.settings['final_bias_deg']:.4g} deg; turn rate at the end "
                     f"{r.settings['final_turn_rate_deg_s']:.4g} "
                     "deg/s")
        lines += [f"  warning: {w}" for w in r.settings["warnings"]]
    if not f["settled"]:
        lines.append(f"  warning: not settled: the measured value is outside the {100 * f['band']:.0f} % band at the "
                     "end of the run (lengthen --duration or change the gains)")
    if out:
        lines.append(f"  wrote {out}")
    emit(args, s, lines)
    return 0


def add_parsers(sub) -> None:
    p = parser(sub, "control",
               "step response of a feedback loop on the CPG gait (speed or pitch) or of a spatial robot's heading",
               "with --out DIR: step_response.csv (every control instant: setpoint, measured, the CPG's drive), "
               "step_response.png (--format adds .svg/.pdf) and summary.json.")
    add_common(p)
    add_format(p)
    p.add_argument("--loop", choices=LOOPS, default="speed-frequency",
                   help="speed through the CPG frequency or amplitude (m/s), or depth (m, + down) or the head's "
                        "pitch (deg) through the joints' offset; or heading (deg, + to port) through a yaw joint's "
                        "bias on a spatial robot (a planar configuration: the report's turning robot)")
    p.add_argument("--before", type=float, default=None, help="setpoint before the step (m/s, m or deg; default per loop)")
    p.add_argument("--after", type=float, default=None, help="setpoint after the step (default per loop)")
    p.add_argument("--step-time", type=float, default=None, help="time of the step (s; default per loop: 30 for "
                                                                  "speed, 10 for depth, 20 for head pitch, 1 for "
                                                                  "heading)")
    p.add_argument("--duration", type=float, default=None, help="run length from rest (s), at most 1000 (default "
                                                                 "per loop: 50 for speed, 40 for depth and head "
                                                                 "pitch, 25 for heading)")
    p.add_argument("--control-dt", type=float, default=None,
                   help="control step (s; default 0.05, heading 0.1), in [0.001, 1] and at most a quarter of the CPG "
                        "period; heading: in [T/16, 1] (T the gait period)")
    p.add_argument("--kp", type=float, default=None, help="proportional gain (output unit per setpoint unit)")
    p.add_argument("--ki", type=float, default=None, help="integral gain (per second)")
    p.add_argument("--kd", type=float, default=None,
                   help="heading loop only: derivative gain on the measured heading's rate (s: deg of bias per deg/s), "
                        "in [0, 100]")
    p.add_argument("--u-min", type=float, default=None, help="the output's lower limit (Hz, 1 or deg; heading: the "
                                                               "yaw bias's, deg, within [-60, 60], default -20)")
    p.add_argument("--u-max", type=float, default=None, help="the output's upper limit")
    p.add_argument("--band", type=float, default=5.0, help="settling band in percent of the step, in (0, 50]")
    p.set_defaults(func=cmd_control)
