"""Turning against the yaw bias, and the fastest turn under the baseline's torques (issue #20's report section).

The paper's robot with a fifth link, a yaw joint at the peduncle (``init --links 5 --like paper --axes
pitch,pitch,yaw,pitch``).  A steady-only sweep of the yaw joint's bias ``gait.bias_deg[2]`` gives the turn's
radius and rate on each steady cycle (robodolphin.spatial_sweep: the chord of the steady solver's symmetry
element per period); CMA-ES over the bias and the yaw joint's own sinusoid finds the fastest turn whose pitch
joints' torque amplitudes stay within the straight baseline's.  Writes docs/figures/turn_vs_bias.png and prints
the table and the optimum (JSON).

    .venv/bin/python scripts/turn_study.py [--count 11] [--generations 8] [--out docs/figures/turn_vs_bias.png]
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import tempfile
import time

import numpy as np

import robodolphin as rd
from robodolphin import figures, gaitopt, robots, vary
from robodolphin import sweep as sw

DOLPHIN = {"radius_body_lengths": (0.11, 0.20), "rate_deg_s": (450.0, 560.0)}  # issue #20, live dolphins


def base_config() -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "robot.toml")
        robots.write(path, 5, "paper", axes=["pitch", "pitch", "yaw", "pitch"])
        return rd.load_config(path)


@figures.styled
def draw(rows, path: str) -> None:
    fig = figures.new_figure(6.4, 3.2)
    ax_r, ax_w = fig.subplots(1, 2)
    b = np.array([r["gait.bias_deg[2]"] for r in rows])
    R = np.array([r["turn_radius_body_lengths"] for r in rows])
    w = np.array([abs(r["turn_rate_deg_s"]) for r in rows])
    ok = np.isfinite(R)
    ax_r.semilogy(b[ok], R[ok], "o-", ms=3)
    ax_r.set_xlabel("yaw bias at the peduncle (deg)")
    ax_r.set_ylabel("turn radius (body lengths)")
    ax_r.axhspan(*DOLPHIN["radius_body_lengths"], color="0.85", label="dolphins, 0.11-0.20")
    ax_r.legend(fontsize="small")
    ax_w.plot(b, w, "o-", ms=3)
    ax_w.set_xlabel("yaw bias at the peduncle (deg)")
    ax_w.set_ylabel("|turn rate| (deg/s)")
    ax_w.set_title("(dolphins: 450-560 deg/s)", fontsize="small")
    fig.suptitle("steady turns of the baseline robot with a yaw joint (one steady solve per bias)")
    figures.save(fig, path)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--count", type=int, default=11)
    ap.add_argument("--generations", type=int, default=8)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--out", default=os.path.join("docs", "figures", "turn_vs_bias.png"))
    args = ap.parse_args(argv)
    cfg = base_config()
    settings = sw.settings_from_config(cfg, "turn-rate", both=False)
    axis = vary.parse_vary(f"gait.bias_deg[2]=0:20:{args.count}")
    t0 = time.perf_counter()
    rows = sw.run_sweep(cfg, vary.grid([axis]), settings, keys=[axis.key], jobs=args.jobs, progress=False)
    sweep_s = time.perf_counter() - t0
    draw(rows, args.out)
    cols = ["gait.bias_deg[2]", "turn_radius_m", "turn_radius_body_lengths", "turn_rate_deg_s", "steady_speed",
            "path_speed", "tau1_amplitude", "tau2_amplitude", "tau3_amplitude", "tau4_amplitude", "head_roll_deg",
            "status"]
    straight = rows[0]
    limits = {k: straight[f"tau{k}_amplitude"] for k in (1, 2, 4)}  # the pitch joints; the yaw joint is idle
    t0 = time.perf_counter()
    opt = gaitopt.optimize_gait(cfg, [vary.parse_vary("gait.bias_deg[2]=0:60:3"),
                                      vary.parse_vary("gait.lateral_amp_deg[2]=0:30:3")],
                                "turn-rate", max_torque=limits, generations=args.generations, jobs=args.jobs,
                                progress=False)
    opt_s = time.perf_counter() - t0
    best = opt["row"]
    out = {
        "table": [{c: r[c] for c in cols} for r in rows], "sweep_wall_s": sweep_s,
        "torque_limits_n_m": limits,
        "fastest_turn": {"point": opt["point"], "turn_rate_deg_s": best["turn_rate_deg_s"],
                         "turn_radius_m": best["turn_radius_m"],
                         "turn_radius_body_lengths": best["turn_radius_body_lengths"],
                         "steady_speed": best["steady_speed"],
                         "torque_amplitude_steady": [best[f"tau{k}_amplitude"] for k in range(1, 5)],
                         "evaluations": opt["evaluations"], "feasible_evaluations": opt["feasible_evaluations"],
                         "wall_s": opt_s},
        "dolphins": DOLPHIN, "body_length_m": float(sum(cfg["robot"]["length"])),
    }
    json.dump(out, sys.stdout, indent=2, allow_nan=True)
    print()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
