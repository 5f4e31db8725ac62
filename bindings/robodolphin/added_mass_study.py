"""Added mass on against off (beyond the paper): the report's section on how much the paper's speeds
and optimum depend on leaving the fluid's inertia out (docs/model.md §5.5).

With ``hydro.C_a = 1`` (the strip-theory value) the baseline gait, the k_s = 1 map and its refined
optimum are computed again, on the same grid as the report's Fig. 3.
"""

from __future__ import annotations

import math
import os

from . import config as _config
from . import point
from . import study
from .writers import fixed

C_A = 1.0


def run(cfg: dict, k_vals, psi_vals, out: str, jobs: int, progress: bool) -> dict:
    on = _config.apply_overrides({k: dict(v) for k, v in cfg.items()}, [f"hydro.C_a={C_A}"])
    _config.validate(on)
    robot = _config.robot(on)
    settings = point.settings_from_config(on, "steady")
    bl = study.study_point(on, 1.0, 0.0)
    m = study.map_and_optimize(on, k_vals, psi_vals, "steady", settings, jobs=jobs,
                               out_dir=os.path.join(out, "sweep_ks1_added_mass"), progress=progress,
                               label="k_s=1, added mass")
    rows, opt = m.rows, m.optimum
    at_one = [r for r in rows if r["k_amp"] == 1.0]
    neg = [r["psi_deg"] for r in at_one if math.isfinite(r["steady_speed"]) and r["steady_speed"] < 0]
    return {
        "C_a": C_A,
        "added_mass_per_length": robot.model_parameter("ma"),
        "added_mass_kg": [m * L for m, L in zip(robot.model_parameter("ma"), on["robot"]["length"])],
        "baseline": {**{k: bl["summary"][k] for k in ("steady_speed", "mean_speed_from_rest")},
                     "torque_amplitude_steady": point.torques(bl["summary"], robot.links - 1),
                     **{k: bl["summary"][k] for k in ("mean_power_w", "cost_of_transport", "status")}},
        "optimum": {k: opt[k] for k in ("k_amp", "psi_deg", "speed", "grid_best")},
        "negative_psi_range": [min(neg), max(neg)] if neg else None,
        "rows": rows,
    }


def _f(x, nd=4) -> str:
    """These tables' numbers: 4 decimals by default, torque lists at 3."""
    return fixed(x, nd, list_nd=3)


def markdown(sec: dict, off: dict) -> list[str]:
    """``off``: the report's own figures without added mass (baseline, optimum, negative range)."""
    b1, b0 = sec["baseline"], off["baseline"]
    o1, o0 = sec["optimum"], off["optimum"]
    kg = " / ".join(f"{m:.2f}" for m in sec["added_mass_kg"])
    neg1 = "none" if sec["negative_psi_range"] is None else f"{sec['negative_psi_range'][0]:g} to {sec['negative_psi_range'][1]:g}"
    neg0 = off["negative"]
    change = b1["steady_speed"] - b0["steady_speed"]
    return [
        "## Added mass on against off (beyond the paper)",
        "",
        f"The paper's model has no added mass. With C_a = {sec['C_a']:g} (strip theory: m_a = C_a rho pi (w/2)^2",
        f"per unit length; {kg} kg of water on the head, tail segments and fluke, against the links'",
        "own masses of 7.23 / 0.085 / 0.085 / 0.485 kg) the same prescribed gait also accelerates the water",
        "around the body (docs/model.md §5.5; `fig12_speed_map_added_mass.png`):",
        "",
        "| | added mass off (the paper's model) | on (C_a = 1) |",
        "|---|---|---|",
        f"| baseline steady speed (m/s) | {_f(b0['steady_speed'])} | {_f(b1['steady_speed'])} |",
        f"| baseline torque amplitudes (N m) | {_f(b0['torque_amplitude_steady'])} | {_f(b1['torque_amplitude_steady'])} |",
        f"| baseline mean joint power (W) | {_f(b0['mean_power_w'])} | {_f(b1['mean_power_w'])} |",
        f"| baseline cost of transport | {_f(b0['cost_of_transport'])} | {_f(b1['cost_of_transport'])} |",
        f"| k_s = 1 optimum (k_amp, psi) | ({_f(o0['k_amp'], 3)}, {_f(o0['psi_deg'], 2)} deg) | "
        f"({_f(o1['k_amp'], 3)}, {_f(o1['psi_deg'], 2)} deg) |",
        f"| k_s = 1 optimum speed (m/s) | {_f(o0['speed'])} | {_f(o1['speed'])} |",
        f"| psi with negative speed at k_amp = 1 (deg) | {neg0} | {neg1} |",
        "",
        f"Added mass changes the baseline's steady speed by {change:+.4f} m/s "
        f"({100 * change / b0['steady_speed']:+.0f}%).",
    ]

