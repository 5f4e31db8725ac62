"""``maneuver``: a C-turn or a dive from straight steady swimming (docs/spatial.md, docs/model.md §15.12)."""

from __future__ import annotations

import math
import os

import numpy as np

from .. import config as _config
from .. import figures
from ..maneuver import LATE_PERIODS, maneuver as run_maneuver
from ..provenance import provenance
from ..writers import write_csv, write_json
from .common import add_common, add_format, emit, load, out_dir, parser


def _to(items) -> dict[str, float]:
    out = {}
    for text in items:
        key, sep, value = text.partition("=")
        if not sep:
            raise _config.ConfigError(f"--to {text!r} must be KEY=VALUE, e.g. gait.bias_deg[2]=30")
        try:
            out[key.strip()] = float(value)
        except ValueError:
            raise _config.ConfigError(f"--to {key.strip()}: {value!r} is not a number") from None
    return out


def cmd_maneuver(args, argv) -> int:
    cfg = load(args)
    to = _to(args.to)
    out = out_dir(args)
    period = 1.0 / float(cfg["wave"]["f"])
    try:
        r = run_maneuver(cfg, to, t_switch=args.t_switch, t_ramp=args.t_ramp, after=args.after,
                               samples_per_period=args.samples_per_period, late_periods=args.late_periods)
    except ValueError as e:
        raise _config.ConfigError(str(e)) from None
    s = dict(r["summary"])
    s["to"] = to
    if out:
        files = {"summary": os.path.join(out, "summary.json"), "csv": os.path.join(out, "maneuver.csv")}
        se = r["series"]
        cols = list(se)
        write_csv(files["csv"], cols, np.column_stack([se[c] for c in cols]).tolist())
        for name, fig in (("maneuver_path", figures.maneuver_path(r)), ("maneuver", figures.maneuver_lines(r))):
            for path in figures.save_all(fig, os.path.join(out, f"{name}.png"), args.format):
                files[f"{name}_{os.path.splitext(path)[1][1:]}"] = path
        s["files"] = files
        write_json(files["summary"], {**s, "provenance": provenance(cfg, argv)})

    def f(x, unit, nd=3):
        return "not reached" if not math.isfinite(x) else f"{x:.{nd}f} {unit}"

    lines = [
        f"maneuver: {', '.join(f'{k}={v:g}' for k, v in to.items()) or 'no steering change'} at t = "
        f"{s['t_switch_s']:.3g} s over a {s['t_ramp_s']:.3g} s ramp, {s['duration_s']:.3g} s "
        f"({s['duration_s'] / period:.3g} periods)",
        f"  heading change {s['heading_change_final_deg']:+.2f} deg (mean path; head {s['head_heading_change_final_deg']:+.2f}"
        f" deg); time to 90 deg {f(s['time_to_90_deg_s'], 's')}, to 180 deg {f(s['time_to_180_deg_s'], 's')}",
        f"  minimum radius {s['min_radius_m']:.4g} m ({s['min_radius_body_lengths']:.4g} body lengths); late turn "
        f"rate {s['late_turn_rate_deg_s']:+.4g} deg/s",
        f"  speed {s['speed_before_m_s']:.4f} m/s before, min {s['speed_min_m_s']:.4f}, final {s['speed_final_m_s']:.4f};"
        f" lost {s['speed_lost_m_s']:.4f} m/s ({s['speed_lost_percent']:.1f} %)",
        f"  depth change {s['depth_change_final_m']:+.4f} m (+: deeper), final path pitch "
        f"{s['path_pitch_final_deg']:+.3f} deg",
    ]
    lines += [f"  warning: {w}" for w in s["warnings"]]
    if out:
        lines.append(f"  wrote {out}")
    emit(args, s, lines)
    return 0


def add_parsers(sub) -> None:
    p = parser(sub, "maneuver", "a C-turn or a dive of a spatial robot from its straight steady cycle",
               "with --out DIR: summary.json (times to 90 and 180 deg, minimum radius, speeds before, minimum and "
               "final, speed lost, late turn rate, depth change, path pitch, warnings), maneuver.csv (per sample: "
               "time, ramp value, mass centre, one-period mean path, heading changes, turn rate, radius, speed, "
               "depth change, path pitch; units in the column names), maneuver_path.png (the path from above "
               "coloured by time) and maneuver.png (heading, speed and depth against time); --format adds "
               ".svg/.pdf.")
    add_common(p)
    add_format(p)
    p.add_argument("--to", metavar="KEY=VALUE", action="append", default=[],
                   help="a steering input's maneuver value: gait.bias_deg[j], flippers.starboard_deg[0], "
                        "flippers.port_deg[0] (deg), hydro.volume[i] (m^3, link i's net buoyancy) (repeatable; the "
                        "straight values are the configuration's)")
    p.add_argument("--t-switch", type=float, default=None, metavar="S",
                   help="when the ramp starts (s, in [0, 200 periods]; default 2 periods)")
    p.add_argument("--t-ramp", type=float, default=None, metavar="S",
                   help="the ramp's duration (s, in (0, 20 periods]; default half a period)")
    p.add_argument("--after", type=float, default=None, metavar="S",
                   help="the run after the ramp (s, in [2, 500] periods; default 20 periods)")
    p.add_argument("--samples-per-period", type=int, default=50, help="recorded samples per period (even, 8 to 1000)")
    p.add_argument("--late-periods", type=int, default=LATE_PERIODS,
                   help="whole periods at the end for the late turn rate (1 to 50)")
    p.set_defaults(func=cmd_maneuver)
