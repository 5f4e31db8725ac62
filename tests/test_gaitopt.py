"""Whole-gait optimization (CMA-ES with torque limits) and the speed-efficiency Pareto front."""

from __future__ import annotations

import json
import math

import pytest

import robodolphin as rd
from robodolphin import gaitopt, pareto, vary
from robodolphin import point as rpoint
from robodolphin import sweep as sw
from helpers import FAST, run_json


@pytest.fixture(scope="module")
def limited():
    """Two joint factors and the fluke's phase under a tau1 limit below the baseline's."""
    cfg = rd.load_config(overrides=["sim.periods=10"])
    axes = [vary.Axis("gait.amp_factor[0]", (0.8, 1.2)), vary.Axis("gait.amp_factor[2]", (0.8, 1.3)),
            vary.Axis("gait.phase_deg[2]", (-20.0, 20.0))]
    limits = {1: 1.15}
    opt = gaitopt.optimize_gait(cfg, axes, "steady", max_torque=limits, generations=4, population=6, jobs=2,
                                progress=False)
    return cfg, axes, limits, opt


def test_the_constrained_optimum_keeps_its_limits_on_the_steady_cycle(limited):
    cfg, axes, limits, opt = limited
    point = opt["point"]
    assert set(point) == {a.key for a in axes}
    for a in axes:
        assert min(a.values) <= point[a.key] <= max(a.values)
    # Recompute the optimum's steady cycle on its own, from its configuration.
    cfg_p = vary.config_of(cfg, list(point), list(point.values()))
    robot, base = rpoint.built(cfg_p)
    st = rd._core.steady_state(robot, base)
    assert st["status"] in ("newton", "integration")
    assert st["torque_amplitude"][0] <= limits[1] * (1 + 1e-6)
    assert st["mean_speed"] == pytest.approx(opt["row"]["steady_speed"], rel=1e-6)
    assert opt["value"] == opt["row"]["steady_speed"]


def test_the_optimum_is_at_least_as_good_as_every_feasible_seed(limited):
    cfg, axes, limits, opt = limited
    settings = gaitopt.settings_for(cfg, "steady", limits)
    keys = [a.key for a in axes]
    seeds = sw.run_sweep(cfg, vary.grid(axes), settings, keys=keys, jobs=2, progress=False)
    feasible = [r for r in seeds if gaitopt.feasible(r, "steady", limits)]
    assert feasible and len(feasible) < len(seeds)  # the limit binds somewhere
    assert opt["value"] >= max(r["steady_speed"] for r in feasible)
    assert opt["seed_best"]["value"] == max(r["steady_speed"] for r in feasible)
    assert opt["evaluations"] > len(seeds) and [p["generation"] for p in opt["path"]] == [1, 2, 3, 4]
    best = [p["best_value"] for p in opt["path"]]
    assert best == sorted(best)  # the best-so-far never gets worse


def test_the_same_inputs_give_the_same_optimum(limited):
    cfg, axes, limits, opt = limited
    again = gaitopt.optimize_gait(cfg, axes, "steady", max_torque=limits, generations=4, population=6, jobs=1,
                                  progress=False)
    assert again["point"] == opt["point"] and again["value"] == opt["value"]


@pytest.mark.parametrize("objective", ["cost-of-transport", "speed-per-power"])
def test_efficiency_objectives(objective):
    cfg = rd.load_config(overrides=["sim.periods=10"])
    axes = [vary.Axis("gait.k_amp", (0.5, 1.5)), vary.Axis("gait.psi_deg", (0.0, 30.0))]
    opt = gaitopt.optimize_gait(cfg, axes, objective, generations=2, population=4, jobs=2, progress=False)
    row = opt["row"]
    assert row["steady_speed"] > 0
    if objective == "cost-of-transport":
        assert opt["value"] == row["cost_of_transport"] > 0
    else:
        assert opt["value"] == pytest.approx(row["steady_speed"] / row["mean_power_w"], rel=1e-15)


def test_the_pareto_front_has_no_dominated_point(tmp_path):
    out = tmp_path / "p"
    s = run_json(["pareto", *FAST, "--k-amp", "0.5:1.5:4", "--psi-deg", "0:60:4", "--vary", "hydro.C_Dx=0.0:0.04:2",
                  "--jobs", "2", "--no-progress", "--out", out, "--json"])
    rows = sw.read_csv_rows(str(out / "sweep.csv"), 3, s["keys"])
    front = pareto.front(rows)
    cands = pareto.candidates(rows)
    assert len(front) == s["front"] > 1
    for i in front:
        assert not any(pareto.dominates(rows[j], rows[i]) for j in cands), rows[i]
    for j in set(cands) - set(front):
        assert any(pareto.dominates(rows[i], rows[j]) or
                   (rows[i]["steady_speed"], rows[i]["cost_of_transport"]) ==
                   (rows[j]["steady_speed"], rows[j]["cost_of_transport"]) for i in front)
    speeds = [r["steady_speed"] for r in s["front_points"]]
    costs = [r["cost_of_transport"] for r in s["front_points"]]
    assert speeds == sorted(speeds, reverse=True) and costs == sorted(costs, reverse=True)
    labels = [r["label"] for r in s["reference"]]
    assert labels == ["baseline", "paper's k_s = 1 optimum"] and all(math.isfinite(r["steady_speed"])
                                                                      for r in s["reference"])
    assert len(json.loads((out / "pareto.json").read_text())["front_points"]) == s["front"]
    assert len((out / "pareto.csv").read_text().splitlines()) == 1 + s["front"]


def test_cli_optimize_with_limits(tmp_path):
    s = run_json(["optimize", *FAST, "--vary", "gait.amp_factor[2]=0.8:1.3:2", "--max-torque", "3=0.245",
                  "--generations", "2", "--population", "4", "--no-progress", "--out", tmp_path / "o", "--json"])
    assert s["method"] == "cma-es" and s["torque_amplitude_steady"][2] <= 0.245 * (1 + 1e-9)
    assert (tmp_path / "o" / "optimize_path.csv").is_file()
    assert (tmp_path / "o" / "optimize_map.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    doc = json.loads((tmp_path / "o" / "optimum.json").read_text())
    assert doc["point"] == s["point"] and len(doc["path"]) == 2


@pytest.mark.parametrize("arg,needle", [("--max-torque=9=1", "joint must be in 1..3"),
                                        ("--max-torque=1=-2", "positive"), ("--max-torque=x", "JOINT=N_M")])
def test_bad_limits_exit_2(tmp_path, arg, needle):
    from helpers import run_cli

    p = run_cli(["optimize", *FAST, "--vary", "gait.amp_factor[2]=0.8:1.3:2", arg, "--out", tmp_path / "o"])
    assert p.returncode == 2 and needle in p.stderr and "Traceback" not in p.stderr
