"""The report's turning section (issue #20 item 4): the baseline robot with a yaw joint at the peduncle.

The paper's robot with a fifth link, its third joint a yaw joint (``init --links 5 --like paper --axes
pitch,pitch,yaw,pitch``: the peduncle), no flippers (the baseline has none):

* the steady turn (``rd.turn``) against the yaw bias on a small grid: radius and rate, a figure and
  a table;
* the fastest tight turn under the baseline's torque limits: over a bias grid, the largest |rate| of
  the steady turns that are *tight* (radius at most ``TIGHT_BODY_LENGTHS`` body lengths) and whose
  pitch joints' torque amplitudes are at most the straight baseline's (the yaw joint, idle when
  straight, is not limited);
* a C-turn (``rd.maneuver``) from straight steady swimming to that bias, its path from above coloured
  by time;
* the comparison with live dolphins (radius 0.11-0.20 body lengths, 450-560 deg/s; issue #20).
"""

from __future__ import annotations

import math
import time

import numpy as np

from . import figures
from .maneuver import maneuver as run_maneuver
from . import robots
from .turn import turn as steady_turn
from . import config as _config
from .figures._common import _axes_grid
from .style import styled
from .writers import fixed

AXES = ("pitch", "pitch", "yaw", "pitch")
YAW = 2  # the yaw joint's index in gait.bias_deg
TIGHT_BODY_LENGTHS = 1.0  # a tight turn: radius at most one body length
DOLPHIN = {"radius_body_lengths": (0.11, 0.20), "rate_deg_s": (450.0, 560.0)}
GRIDS = {  # the bias curve, the search for the fastest tight turn, the C-turn's periods after the ramp
    "quick": ((0.0, 10.0, 20.0), (30.0, 60.0), 80),
    "default": ((0.0, 4.0, 8.0, 12.0, 16.0, 20.0), (30.0, 40.0, 50.0, 60.0), 300),
    "full": (tuple(np.linspace(0.0, 20.0, 11)), tuple(np.linspace(25.0, 60.0, 8)), 500),
}


def yaw_config(cfg: dict) -> dict:
    """The report's robot: ``cfg``'s body rule with five links and a yaw joint at the peduncle."""
    out = robots.config_like(cfg, len(AXES) + 1, axes=list(AXES))
    _config.validate(out)
    return out


def _with_bias(cfg: dict, bias: float) -> dict:
    c = {k: dict(v) for k, v in cfg.items()}
    b = [0.0] * len(AXES)
    b[YAW] = float(bias)
    c["gait"]["bias_deg"] = b
    return c


def _row(bias: float, tr: dict) -> dict:
    keys = ("status", "turn_radius_m", "turn_radius_body_lengths", "turn_rate_deg_s", "speed_along_path_m_s",
            "mean_bank_deg", "torque_amplitude_n_m")
    return {"bias_deg": float(bias), **{k: tr[k] for k in keys}}


def _turns(cfg: dict, robot, biases) -> list[dict]:
    rows, guess = [], None
    for b in biases:  # each solve warm-started from the last orbit (a 30-period run for the first)
        tr = steady_turn(_with_bias(cfg, b), robot=robot, guess=guess, cycle_samples=16)
        guess = list(tr["steady"].y0) if tr["status"] in ("newton", "integration") else None
        rows.append(_row(b, tr))
    return rows


def run(cfg: dict, size: str = "default") -> tuple[dict, dict]:
    """The section's numbers (report.json's ``turning``) and its figures by name."""
    t0 = time.perf_counter()
    biases, search, after = GRIDS[size]
    ycfg = yaw_config(cfg)
    robot = _config.robot(ycfg)
    body_length = float(sum(ycfg["robot"]["length"]))
    period = 1.0 / float(ycfg["wave"]["f"])
    curve = _turns(ycfg, robot, biases)
    limits = curve[0]["torque_amplitude_n_m"] if curve[0]["bias_deg"] == 0.0 else \
        _turns(ycfg, robot, (0.0,))[0]["torque_amplitude_n_m"]
    pitch = [j for j, a in enumerate(AXES) if a == "pitch"]
    candidates = curve + _turns(ycfg, robot, search)
    for r in candidates:
        taus = r["torque_amplitude_n_m"]
        r["within_torque_limits"] = bool(all(math.isfinite(taus[j]) and taus[j] <= limits[j] * (1 + 1e-9)
                                             for j in pitch))
        r["tight"] = bool(math.isfinite(r["turn_radius_body_lengths"])
                          and r["turn_radius_body_lengths"] <= TIGHT_BODY_LENGTHS)
    ok = [r for r in candidates if r["tight"] and r["within_torque_limits"] and math.isfinite(r["turn_rate_deg_s"])]
    best = max(ok, key=lambda r: abs(r["turn_rate_deg_s"])) if ok else None
    c_bias = best["bias_deg"] if best else max(candidates, key=lambda r: abs(r["turn_rate_deg_s"])
                                               if math.isfinite(r["turn_rate_deg_s"]) else -1)["bias_deg"]
    m = run_maneuver(ycfg, {f"gait.bias_deg[{YAW}]": c_bias}, t_switch=2 * period, t_ramp=0.5 * period,
                           after=after * period, robot=robot, samples_per_period=40)
    s = m["summary"]
    c_turn = {k: s[k] for k in ("t_switch_s", "t_ramp_s", "duration_s", "heading_change_final_deg",
                                "time_to_90_deg_s", "time_to_180_deg_s", "min_radius_m", "min_radius_body_lengths",
                                "speed_before_m_s", "speed_min_m_s", "speed_final_m_s", "speed_lost_m_s",
                                "speed_lost_percent", "late_turn_rate_deg_s", "warnings")}
    c_turn["bias_deg"] = c_bias
    steady = next(r for r in candidates if r["bias_deg"] == c_bias)
    c_turn["steady_turn_rate_deg_s"] = steady["turn_rate_deg_s"]
    c_turn["steady_turn_radius_m"] = steady["turn_radius_m"]
    c_turn["late_rate_relative_difference"] = abs(s["late_turn_rate_deg_s"] / steady["turn_rate_deg_s"] - 1)
    c_turn["periods_after_ramp"] = after
    sec = {
        "axes": list(AXES), "body_length_m": body_length, "period_s": period,
        "tight_body_lengths": TIGHT_BODY_LENGTHS, "torque_limits_n_m": [limits[j] for j in pitch],
        "curve": curve, "search": candidates[len(curve):], "fastest_tight": best, "c_turn": c_turn,
        "dolphin": DOLPHIN, "wall_time_s": time.perf_counter() - t0,
    }
    t180 = s["time_to_180_deg_s"]
    t_max = s["t_switch_s"] + 2 * t180 if math.isfinite(t180) else None  # the turn, not the long settling after it
    figs = {"fig13_turn_vs_bias": turn_against_bias(sorted(candidates, key=lambda r: r["bias_deg"]), body_length),
            "fig14_c_turn": figures.maneuver_path(m, f"C-turn from straight swimming to a {c_bias:g} deg yaw bias "
                                                     "(mass centre from above)", t_max=t_max)}
    return sec, figs


@styled
def turn_against_bias(rows, body_length: float, title: str = "", *, ax=None):
    """The steady turn's radius (body lengths, log) and rate (deg/s) against the yaw bias (deg).

    Args:
        rows: The section's ``curve`` rows.
        body_length: The robot's length (m).
        title: The figure's title.
        ax: Two axes to draw on; default a new figure.

    Returns:
        The matplotlib Figure.
    """
    fig, (a1, a2) = _axes_grid(ax, 2, 1, 6.4, 4.8, sharex=True)
    b = np.array([r["bias_deg"] for r in rows])
    radius = np.array([r["turn_radius_body_lengths"] for r in rows], dtype=float)
    rate = np.array([r["turn_rate_deg_s"] for r in rows], dtype=float)
    fin = np.isfinite(radius)
    a1.plot(b[fin], radius[fin], "o-", ms=3.5)
    if fin.any():
        a1.set_yscale("log")
    a1.axhspan(*DOLPHIN["radius_body_lengths"], color="tab:orange", alpha=0.25, label="live dolphins")
    a1.set_ylabel("radius (body lengths)")
    a1.legend(loc="best", fontsize="small")
    a2.plot(b, np.abs(rate), "o-", ms=3.5, color="tab:green")
    a2.set_ylabel("|turn rate| (deg/s)")
    a2.set_xlabel("yaw bias at the peduncle (deg)")
    a1.set_title(title or f"steady turns against the yaw bias (body length {body_length:.3g} m; "
                          f"dolphins turn at {DOLPHIN['rate_deg_s'][0]:g}-{DOLPHIN['rate_deg_s'][1]:g} deg/s)",
                 fontsize="medium")
    return fig


def _f(x, nd=3) -> str:
    return "inf" if x == math.inf else "-" if x is None or not math.isfinite(x) else fixed(x, nd)


def _after(x) -> str:
    return "(not reached)" if x is None or not math.isfinite(x) else f"after {fixed(x, 2)} s"


def markdown(sec: dict) -> list[str]:
    lines = ["## Turning: the baseline with a yaw joint at the peduncle (issue #20)", "",
             f"The paper's robot with five links, the third joint a yaw joint (axes {', '.join(sec['axes'])}; body "
             f"length {sec['body_length_m']:.3f} m, period {sec['period_s']:.3f} s), no flippers. Steady turns "
             "from the turn solver (the relative periodic orbit, docs/model.md §15.11), a positive bias turning "
             "to starboard:", "",
             "| yaw bias (deg) | radius (m) | radius (body lengths) | rate (deg/s) | speed along the path (m/s) | "
             "torque amplitudes (N m) |", "|---|---|---|---|---|---|"]
    for r in sec["curve"]:
        taus = " / ".join(f"{t:.3f}" for t in r["torque_amplitude_n_m"])
        lines.append(f"| {r['bias_deg']:g} | {_f(r['turn_radius_m'])} | {_f(r['turn_radius_body_lengths'])} | "
                     f"{_f(r['turn_rate_deg_s'])} | {_f(r['speed_along_path_m_s'], 4)} | {taus} |")
    lim = " / ".join(f"{t:.3f}" for t in sec["torque_limits_n_m"])
    best = sec["fastest_tight"]
    searched = ", ".join(f"{r['bias_deg']:g}" for r in sec["curve"] + sec["search"])
    lines += ["", f"**The fastest tight turn under the baseline's torque limits.** *Tight*: a steady radius of at "
                  f"most {sec['tight_body_lengths']:g} body length. The limits: the pitch joints' torque amplitudes "
                  f"at most the straight baseline's ({lim} N m; the yaw joint, idle when straight, unlimited). "
                  f"Searched over the yaw bias ({searched} deg). "]
    if best:
        lines[-1] += (f"The fastest is at {best['bias_deg']:g} deg: {_f(abs(best['turn_rate_deg_s']))} deg/s on "
                      f"{_f(best['turn_radius_m'])} m ({_f(best['turn_radius_body_lengths'])} body lengths) at "
                      f"{_f(best['speed_along_path_m_s'], 4)} m/s.")
        top = max(r["bias_deg"] for r in sec["curve"] + sec["search"])
        binding = [r for r in sec["curve"] + sec["search"] if not r["within_torque_limits"]]
        if best["bias_deg"] == top:
            where = ", ".join(f"{r['bias_deg']:g}" for r in binding)
            lines[-1] += (" That is the searched range's edge: the rate still grows with the bias there, so the "
                          "bias's own range (the joint's travel, which the configuration does not know) decides, "
                          "not a torque limit" + (f" (the limits bind only at {where} deg, where the pitch joints "
                                                  "work harder than straight)." if binding else "."))
    else:
        lines[-1] += "No searched bias gives a tight turn within the limits."
    c = sec["c_turn"]
    lines += ["", f"**A C-turn** from straight steady swimming: the yaw bias ramped from 0 to {c['bias_deg']:g} deg "
                  f"at t = {c['t_switch_s']:.3g} s over {c['t_ramp_s']:.3g} s (docs/model.md §15.12, the figures on "
                  f"the one-period mean path of the mass centre, {c['periods_after_ramp']} periods after the ramp): 90 deg "
                  f"turned {_after(c['time_to_90_deg_s'])}, 180 deg {_after(c['time_to_180_deg_s'])}; minimum "
                  f"radius {_f(c['min_radius_m'], 4)} m ({_f(c['min_radius_body_lengths'], 4)} body lengths); speed "
                  f"{_f(c['speed_before_m_s'], 4)} m/s before, {_f(c['speed_min_m_s'], 4)} m/s at least, "
                  f"{_f(c['speed_final_m_s'], 4)} m/s at the end, {_f(c['speed_lost_percent'], 1)} % lost. Its late "
                  f"turn rate, {_f(abs(c['late_turn_rate_deg_s']))} deg/s over the last two periods, is the steady "
                  f"turn solver's {_f(abs(c['steady_turn_rate_deg_s']))} deg/s to "
                  f"{c['late_rate_relative_difference']:.1e} (relative; the transient decays slowly without "
                  "flippers). `fig14_c_turn.png`."]
    lines += [f"  Warning: {w}" for w in c["warnings"]]
    d = sec["dolphin"]
    rb, rr = d["radius_body_lengths"], d["rate_deg_s"]
    lines += ["", "| | radius (body lengths) | rate (deg/s) |", "|---|---|---|",
              f"| live dolphins (issue #20) | {rb[0]:g} to {rb[1]:g} | {rr[0]:g} to {rr[1]:g} |"]
    if best:
        lines.append(f"| this robot, fastest tight steady turn ({best['bias_deg']:g} deg bias) | "
                     f"{_f(best['turn_radius_body_lengths'])} | {_f(abs(best['turn_rate_deg_s']))} |")
    lines.append(f"| this robot, C-turn to {c['bias_deg']:g} deg (minimum radius, late rate) | "
                 f"{_f(c['min_radius_body_lengths'])} | {_f(abs(c['late_turn_rate_deg_s']))} |")
    rate = abs(best["turn_rate_deg_s"]) if best else abs(c["late_turn_rate_deg_s"])
    straight = sec["curve"][0]["speed_along_path_m_s"] if sec["curve"][0]["bias_deg"] == 0.0 else math.nan
    tight = (f" Its tightest steady turn ({_f(best['turn_radius_body_lengths'])} body lengths) is as tight as a "
             f"dolphin's or tighter, but at {_f(best['speed_along_path_m_s'], 4)} m/s, "
             f"{100 * best['speed_along_path_m_s'] / straight:.0f} % of its straight speed: it turns on the spot."
             if best and math.isfinite(straight) else "")
    lines += ["", f"The robot is far from the animal in rate: at best {_f(rate, 1)} deg/s, {rr[0] / rate:.0f} to "
                  f"{rr[1] / rate:.0f} times slower than a dolphin.{tight} A steady "
                  "turn's rate is its path speed over its radius, and the statically bent body loses its speed as it "
                  "bends: the pitch wave keeps its amplitude and the yaw joint only holds a bend, so the tighter "
                  "turn is also the slower swim. A dolphin's C-turn is a fast, whole-body flexion from speed, "
                  "with flippers and a flexible body; this chain bends at one joint, slowly, by a ramped bias.",
              "", f"Section time: {sec['wall_time_s']:.1f} s."]
    return lines
