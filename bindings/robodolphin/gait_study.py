"""The paper's question answered further: how much faster is the whole gait than the fluke alone,
at the baseline's torques, and what does speed cost (the report's "beyond the paper" gait section).

* **Fluke only** (the paper's method): ``gait.k_amp`` in [0, 0.5 pi / b] and
  ``gait.psi_deg`` in [0, 180], every other joint as fitted.
* **Whole gait**: every prescribed joint's amplitude factor (``gait.amp_factor``,
  0.5 to 1.5), the phases of joints 2..N-1 (theta_3..theta_N) relative to joint 1
  (``gait.phase_deg``, -90 to 90 deg; a common phase of all joints is only a
  shift in time) and the frequency (``wave.f``, 0.7 to 1.4 times the fitted
  one), the fluke's k_amp and psi at 1 and 0.

Both maximize the steady speed by CMA-ES (``robodolphin.gaitopt``) under
the same limits: each joint's torque amplitude on the steady cycle at most
the baseline's (the baseline is feasible, so neither can lose to it).  The
Pareto front (``robodolphin.pareto``) is taken over the report's two speed
maps.
"""

from __future__ import annotations

import os

from . import evaluate
from . import gaitopt
from . import pareto
from . import vary
from .writers import fixed

# (generations, population) of each report size.
BUDGET = {"quick": (2, 4), "default": (15, None), "full": (40, None)}


def whole_gait_axes(cfg: dict) -> list[vary.Axis]:
    joints = len(cfg["robot"]["mass"]) - 1
    f = float(cfg["wave"]["f"])
    axes = [vary.Axis(f"gait.amp_factor[{j}]", (0.5, 1.5)) for j in range(joints)]
    axes += [vary.Axis(f"gait.phase_deg[{j}]", (-90.0, 90.0)) for j in range(1, joints)]
    return axes + [vary.Axis("wave.f", (round(0.7 * f, 6), round(1.4 * f, 6)))]


def baseline_limits(cfg: dict) -> tuple[dict[int, float], dict]:
    """The baseline's torque amplitudes on its steady cycle (as the optimizers evaluate it) as limits."""
    settings = gaitopt.settings_for(cfg, "steady", {1: 1.0})
    row = evaluate.rows_at(cfg, [(1.0, 0.0)], settings)[0]
    return {k: row[f"tau{k}_amplitude"] for k in range(1, len(cfg["robot"]["mass"]))}, row


def run(cfg: dict, ks_max: float, map_rows: list[dict], out: str, size: str, jobs: int, progress: bool) -> dict:
    generations, population = BUDGET[size]
    limits, base_row = baseline_limits(cfg)
    fluke_axes = [vary.Axis("gait.k_amp", (0.0, ks_max)), vary.Axis("gait.psi_deg", (0.0, 180.0))]
    # The baseline (1, 0) is feasible by construction; the rest spread over the box.
    fluke_seeds = [(1.0, 0.0)] + [(k * ks_max / 4, p) for k in range(5) for p in (0.0, 30.0, 60.0)]
    fluke = gaitopt.optimize_gait(cfg, fluke_axes, "steady", max_torque=limits, generations=generations,
                                  population=population, jobs=jobs, out_dir=os.path.join(out, "fluke_only"),
                                  progress=progress, seeds=fluke_seeds)
    axes = whole_gait_axes(cfg)
    joints = len(limits)
    start = tuple([1.0] * joints + [0.0] * (joints - 1) + [float(cfg["wave"]["f"])])
    whole = gaitopt.optimize_gait(cfg, axes, "steady", max_torque=limits, generations=generations,
                                  population=population, jobs=jobs, out_dir=os.path.join(out, "whole_gait"),
                                  progress=progress, seeds=[start])
    front = pareto.front(map_rows)
    return {
        "limits": limits,
        "baseline": _summary(base_row, joints),
        "fluke_only": {**_summary(fluke["row"], joints), "point": fluke["point"], "evaluations": fluke["evaluations"]},
        "whole_gait": {**_summary(whole["row"], joints), "point": whole["point"], "evaluations": whole["evaluations"],
                       "bounds": whole["bounds"]},
        "pareto": {"front": [{k: map_rows[i][k] for k in ("k_amp", "psi_deg", "steady_speed", "cost_of_transport")}
                             for i in front], "candidates": len(pareto.candidates(map_rows)), "points": len(map_rows)},
        "front_index": front,
        "generations": generations,
    }


def _summary(row: dict, joints: int) -> dict:
    return {"steady_speed": row["steady_speed"], "cost_of_transport": row["cost_of_transport"],
            "mean_power_w": row["mean_power_w"],
            "torque_amplitude_steady": [row[f"tau{k}_amplitude"] for k in range(1, joints + 1)]}


def _f(x, nd=4) -> str:
    """These tables' numbers: 4 decimals by default, torque lists at 3."""
    return fixed(x, nd, list_nd=3)


def markdown(sec: dict) -> list[str]:
    b, f, w = sec["baseline"], sec["fluke_only"], sec["whole_gait"]
    gain = w["steady_speed"] - f["steady_speed"]
    pts = ", ".join(f"{k} = {v:.3g}" for k, v in w["point"].items())
    lines = [
        "## The whole gait against the fluke alone (beyond the paper)",
        "",
        "The paper's method modifies only the fluke (k_amp, psi). Here the fastest steady gait is searched",
        "by CMA-ES twice under the same limits, each joint's torque amplitude at most the baseline's",
        f"({_f(list(sec['limits'].values()))} N m): over the fluke's (k_amp, psi) alone, and over the whole",
        "gait (every joint's amplitude factor, the phases of joints 2..N-1 (θ3..θN), the frequency)"
        f" ({sec['generations']} generations each).",
        "",
        "| gait | steady speed (m/s) | torque amplitudes (N m) | cost of transport | evaluations |",
        "|---|---|---|---|---|",
        f"| baseline | {_f(b['steady_speed'])} | {_f(b['torque_amplitude_steady'])} | {_f(b['cost_of_transport'])} | |",
        f"| fluke only: k_amp = {f['point']['gait.k_amp']:.3f}, psi = {f['point']['gait.psi_deg']:.2f} deg | "
        f"{_f(f['steady_speed'])} | {_f(f['torque_amplitude_steady'])} | {_f(f['cost_of_transport'])} | {f['evaluations']} |",
        f"| whole gait: {pts} | {_f(w['steady_speed'])} | {_f(w['torque_amplitude_steady'])} | "
        f"{_f(w['cost_of_transport'])} | {w['evaluations']} |",
        "",
        f"At the baseline's torques the whole gait swims {gain:+.4f} m/s faster than the best fluke-only gait "
        f"({100 * gain / f['steady_speed']:+.1f}%).",
        "",
        "## Speed against efficiency (beyond the paper)",
        "",
        f"Of the {sec['pareto']['candidates']} forward-swimming gaits of the two speed maps "
        f"({sec['pareto']['points']} points), {len(sec['pareto']['front'])} are not dominated in (steady speed,",
        "cost of transport) (`fig11_pareto.png`; `robodolphin pareto` does this over any keys):",
        "",
        "| k_amp | psi (deg) | steady speed (m/s) | cost of transport |",
        "|---|---|---|---|",
        *[f"| {r['k_amp']:.3f} | {r['psi_deg']:.1f} | {r['steady_speed']:.4f} | {r['cost_of_transport']:.4f} |"
          for r in sec["pareto"]["front"]],
    ]
    return lines
