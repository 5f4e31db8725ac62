"""robodolphin.optimize: never worse than the grid it starts from, always inside its bounds."""

from __future__ import annotations



import robodolphin as rd
from robodolphin import sweep as sw


# --------------------------------------------------------------------------
# 4. the optimizer
# --------------------------------------------------------------------------
def _check_optimum(cfg, rows, objective, bounds, settings, res):
    (k_lo, k_hi), (p_lo, p_hi) = bounds
    grid_vals = [sw.objective_value(r, objective) for r in rows]
    assert k_lo <= res["k_amp"] <= k_hi and p_lo <= res["psi_deg"] <= p_hi
    assert res["speed"] >= max(grid_vals)
    assert res["grid_best"]["speed"] == max(grid_vals)
    assert (res["row"]["k_amp"], res["row"]["psi_deg"]) == (res["k_amp"], res["psi_deg"])
    # The reported speed is what the point really gives.
    robot = rd.config.robot(cfg)
    base = rd.config.core_gait(rd.config.base_gait(cfg))
    again = sw.evaluate_points(robot, base, [(res["k_amp"], res["psi_deg"])], settings)[0]
    assert sw.objective_value(again, objective) == res["speed"]


def test_optimizer_best_grid_point_on_a_corner(cfg_fast):
    settings = sw.settings_from_config(cfg_fast, "steady")
    bounds = ((0.5, 1.0), (0.0, 30.0))
    rows = sw.run_sweep(cfg_fast, sw.grid_points([0.5, 1.0], [0.0, 30.0]), settings, jobs=2, progress=False)
    best = max(rows, key=lambda r: r["steady_speed"])
    assert (best["k_amp"], best["psi_deg"]) == (1.0, 0.0)  # the corner k_amp = k_max, psi = 0
    for objective in ("steady", "from-rest"):
        res = sw.optimize(cfg_fast, rows, objective, bounds, settings, max_evals=15)
        assert res["objective"] == objective
        _check_optimum(cfg_fast, rows, objective, bounds, settings, res)


def test_optimizer_improves_inside_the_box(cfg_fast):
    settings = sw.settings_from_config(cfg_fast, "steady")
    bounds = ((2.0, 4.0), (0.0, 10.0))
    rows = sw.run_sweep(cfg_fast, sw.grid_points([2.0, 3.0, 4.0], [0.0, 10.0]), settings, jobs=2, progress=False)
    res = sw.optimize(cfg_fast, rows, "steady", bounds, settings, max_evals=20)
    _check_optimum(cfg_fast, rows, "steady", bounds, settings, res)
    assert res["evaluations"] >= 1
