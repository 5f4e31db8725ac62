"""Refinement of the best grid point: bounded Nelder-Mead on (k_amp, psi_deg)."""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from . import config as _config
from . import evidence
from .evaluate import evaluate_points
from .point import SweepSettings, objective_value
from .progress import Progress


def optimize(
    cfg: dict,
    rows: Sequence[dict],
    objective: str,
    bounds: tuple[tuple[float, float], tuple[float, float]],
    settings: SweepSettings,
    *,
    max_evals: int = 60,
    progress: bool = False,
) -> dict:
    """Refine the best grid point with bounded Nelder-Mead on (k_amp, psi_deg).

    The result is never worse than the best grid point (the best evaluation seen is returned) and
    always inside the bounds.

    Args:
        cfg: The configuration.
        rows: The grid's sweep rows (``sweep.run_sweep``).
        objective: ``steady`` or ``from-rest``.
        bounds: ``((k_lo, k_hi), (psi_lo, psi_hi))``, psi in degrees (``study.bounds``).
        settings: The sweep settings of the evaluations.
        max_evals: The most evaluations of the refinement.
        progress: Show a progress bar.

    Returns:
        A dict: ``objective``, the optimum's ``k_amp``, ``psi_deg`` and ``speed`` (its objective value),
        ``grid_best`` (the best grid point), ``evaluations``, ``row`` (the optimum's sweep row) and
        ``trace`` (every evaluation in the order it was made: ``k_amp``, ``psi_deg``, ``value``, the
        objective there; what ``figures.search_path`` draws).

    Raises:
        RuntimeError: Every grid point failed, so there is nothing to refine.
    """
    from scipy.optimize import minimize

    _config.require_fitted_cycle(cfg, "optimize")
    robot = _config.robot(cfg)
    base = _config.core_gait(_config.base_gait(cfg))
    fluke = _config.fluke_modification(cfg)
    lim = evidence.limits(cfg, settings.from_rest_periods)
    finite = [r for r in rows if math.isfinite(objective_value(r, objective))]
    if not finite:
        raise RuntimeError("no grid point has a finite objective; nothing to refine")
    best_row = max(finite, key=lambda r: objective_value(r, objective))
    (k_lo, k_hi), (p_lo, p_hi) = bounds
    ks = sorted({r["k_amp"] for r in rows})
    ps = sorted({r["psi_deg"] for r in rows})
    dk = (ks[1] - ks[0]) if len(ks) > 1 else max(0.05, 0.05 * (k_hi - k_lo))
    dp = (ps[1] - ps[0]) if len(ps) > 1 else 2.0
    seen: dict[tuple[float, float], dict] = {}
    best = dict(best_row)
    bar = Progress(max_evals, "refine", progress, unit="eval")

    def f(x):
        k = float(np.clip(x[0], k_lo, k_hi))
        p = float(np.clip(x[1], p_lo, p_hi))
        key = (k, p)
        if key not in seen:
            seen[key] = evaluate_points(robot, base, [key], settings, fluke=fluke, limits=lim)[0]
            bar.update(1)
        row = seen[key]
        v = objective_value(row, objective)
        nonlocal best
        if v > objective_value(best, objective):
            best = dict(row)
        return -v if math.isfinite(v) else 1e6

    x0 = np.array([best_row["k_amp"], best_row["psi_deg"]])
    simplex = np.array([x0, x0 + [dk / 2, 0.0], x0 + [0.0, dp / 2]])
    simplex[:, 0] = np.clip(simplex[:, 0], k_lo, k_hi)
    simplex[:, 1] = np.clip(simplex[:, 1], p_lo, p_hi)
    if np.allclose(simplex[1], simplex[0]):
        simplex[1, 0] = np.clip(x0[0] - dk / 2, k_lo, k_hi)
    if np.allclose(simplex[2], simplex[0]):
        simplex[2, 1] = np.clip(x0[1] - dp / 2, p_lo, p_hi)
    with bar:
        minimize(
            f, x0, method="Nelder-Mead", bounds=[(k_lo, k_hi), (p_lo, p_hi)],
            options={"initial_simplex": simplex, "maxfev": max_evals, "xatol": 1e-3, "fatol": 1e-7},
        )
        bar.finish()
    return {
        "objective": objective,
        "k_amp": best["k_amp"],
        "psi_deg": best["psi_deg"],
        "speed": objective_value(best, objective),
        "grid_best": {"k_amp": best_row["k_amp"], "psi_deg": best_row["psi_deg"],
                      "speed": objective_value(best_row, objective)},
        "evaluations": len(seen),
        "row": best,
        "trace": [{"k_amp": k, "psi_deg": p, "value": objective_value(r, objective)} for (k, p), r in seen.items()],
    }
