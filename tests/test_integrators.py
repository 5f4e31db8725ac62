"""The default integrator (dopri5: Dormand-Prince 5(4) with located stall
switches on its dense output) against CVODE at tight tolerance on map points,
RK4 of the hard switch converging toward it, the cycle figures from the dense
output, and the settle time against the limit cycle.

The accuracy criteria (issue 12, item 3), on eleven points of the maps:
mean speed from rest (60 periods) within 1e-6 relative of CVODE at rtol 1e-10,
steady speed within 1e-6, steady torque amplitudes within 1e-4 of the
converged value.
"""

import math

import numpy as np
import pytest

import robodolphin as rd
from robodolphin import _core

# (k_amp, psi_deg, what the point exercises)
MAP_POINTS = [
    (1.0, 0.0, "baseline: stall sliding at psi = 0"),
    (1.0, 25.0, "the paper's optimum"),
    (1.0, 46.0, "bistable band (fast cycle)"),
    (0.9, 46.0, "bistable band"),
    (1.0, 47.0, "bistable band (slow cycle)"),
    (1.0, 120.0, "reverse swimming"),
    (0.8, 150.0, "reverse swimming"),
    (0.25, 0.0, "k_amp = 0.25"),
    (0.25, 30.0, "k_amp = 0.25"),
    (3.57, 1.35, "the k_s = 0.5 pi/b optimum"),
    (0.5, 60.0, "slow forward swimming"),
    (0.95, 5.0, "a graze: a crossing pair inside one step at rtol 1e-8"),
]
IDS = [f"k{k}-psi{p}" for k, p, _ in MAP_POINTS]
REF = dict(integrator="cvode", rtol=1e-10, atol=1e-12)


@pytest.fixture(scope="module")
def base(cfg):
    return rd.config.core_gait(rd.config.base_gait(cfg))


def gait_at(base, k, p):
    return base.with_fluke(k, math.radians(p))


def converged_figures(robot, gait, y0, t0, periods, integrator="cvode", rtol=1e-11, atol=1e-13, n=20000):
    """Torque amplitudes and peak |alpha| over the last period, converged: CVODE
    at rtol 1e-11 sampled at n points per period plus both sides (1e-10 s) of
    every located stall switch in that period (the torques jump there, and the
    extremum is often a one-sided limit at a switch, which a uniform grid
    approaches only to first order in its spacing)."""
    T = gait.period
    t_end = t0 + periods * T
    kw = dict(periods=periods, t0=t0, y0=y0, integrator=integrator, rtol=rtol, atol=atol)
    first = _core.simulate(robot, gait, samples_per_period=1, record=False, **kw)
    sw = np.asarray(first["switch_times"])
    sw = sw[sw > t_end - T]
    ts = np.concatenate([np.linspace(t_end - T, t_end, n + 1), sw - 1e-10, sw + 1e-10])
    ts = np.unique(ts[(ts >= t_end - T) & (ts <= t_end)])
    r = _core.simulate(robot, gait, sample_times=list(ts), **kw)
    return np.ptp(r["tau"], axis=0) / 2, np.abs(r["alpha"]).max()


def test_defaults_are_dopri5(cfg):
    assert cfg["sim"]["integrator"] == "dopri5"
    assert [i.name for i in _core.integrators()] == ["dopri5", "dop853", "cvode", "arkode", "rk4"]
    with pytest.raises(rd.ConfigError, match="sim.integrator"):
        rd.load_config(overrides=['sim.integrator="euler"'])
    for name in ("dopri5", "dop853", "cvode", "rk4"):
        assert rd.load_config(overrides=[f'sim.integrator="{name}"'])["sim"]["integrator"] == name
    with pytest.raises(ValueError, match="dopri5"):
        _core.simulate(rd.config_robot(cfg), rd.config.core_gait(rd.config.gait(cfg)), periods=1,
                       integrator="euler")


@pytest.mark.parametrize("k,p,what", MAP_POINTS, ids=IDS)
def test_mean_speed_from_rest_matches_cvode(cfg, robot, base, k, p, what):
    g = gait_at(base, k, p)
    res = rd.simulate(cfg, robot=robot, gait=g, samples_per_period=1)  # the configuration's default integrator
    ref = _core.simulate(robot, g, periods=60, record=False, **REF)
    assert res.summary["stall_switches"] > 50  # the switch is exercised
    assert res.summary["stall_switches"] == ref["stall_switches"]  # no crossing missed
    # dopri5 at the default rtol 1e-8 against CVODE at 1e-10: 8e-8 and 2.1e-7 of the mean speed
    # achieved at worst over the map points (integration error: the same size on any machine)
    assert res.summary["mean_speed"] == pytest.approx(ref["mean_speed"], rel=5e-7)
    np.testing.assert_allclose(res.summary["period_mean_speed"], ref["period_mean_speed"], rtol=0,
                               atol=2e-6 * abs(ref["mean_speed"]))


@pytest.fixture(scope="module")
def steady_pairs(robot, base):
    out = {}
    for k, p, _ in MAP_POINTS:
        g = gait_at(base, k, p)
        out[(k, p)] = (_core.steady_state(robot, g), _core.steady_state(robot, g, **REF), g)
    return out


@pytest.mark.parametrize("k,p,what", MAP_POINTS, ids=IDS)
def test_steady_state_matches_cvode(robot, steady_pairs, k, p, what):
    d, c, g = steady_pairs[(k, p)]
    assert d["status"] == "newton" and c["status"] == "newton"
    assert d["mean_speed"] == pytest.approx(c["mean_speed"], rel=1e-6)
    np.testing.assert_allclose(d["z"], c["z"], rtol=0, atol=5e-7)  # 6.2e-8 achieved


@pytest.mark.parametrize("k,p,what", MAP_POINTS, ids=IDS)
def test_steady_cycle_figures_converged(robot, steady_pairs, k, p, what):
    """Item 4: the steady cycle's torque amplitudes and peak |alpha| come from the
    dense output (extrema located on the interpolant), within 4e-7 and 1e-6 of the
    converged value (4.2e-8 and 1.4e-7 achieved; they were 1.2-1.5 % low from 100 samples)."""
    d, c, g = steady_pairs[(k, p)]
    tau, alpha = converged_figures(robot, g, [0.0, 0.0, *c["z"]], 0.0, 1)
    np.testing.assert_allclose(d["torque_amplitude"], tau, rtol=4e-7)
    assert d["peak_alpha"] == pytest.approx(alpha, rel=1e-6)


def test_sampled_cycle_figures_were_low(robot, steady_pairs):
    """The reason for item 4: CVODE's cycle figures from 100 samples per period
    read more than 0.5 % low at the baseline."""
    d, c, g = steady_pairs[(1.0, 0.0)]
    assert np.all(np.asarray(c["torque_amplitude"]) < (1 - 5e-3) * np.asarray(d["torque_amplitude"]))


def test_last_period_figures_of_a_run_from_rest(cfg, robot, base):
    """The 60-period run's last-period torque amplitudes (dense output) are converged to 5e-8 (5.7e-9
    achieved)."""
    g = gait_at(base, 1.0, 0.0)
    res = rd.simulate(cfg, robot=robot, gait=g, samples_per_period=50)
    T = g.period
    # the same last period by CVODE, from its own state one period before the end
    head = _core.simulate(robot, g, periods=59, record=False, samples_per_period=1, **REF)
    tau, alpha = converged_figures(robot, g, head["y_end"], 59 * T, 1)
    np.testing.assert_allclose(res.summary["torque_amplitude_from_rest"], tau, rtol=5e-8)
    # the dense figures bound every recorded sample of the last period
    last = res.t >= res.t[-1] - T * (1 + 1e-9)
    amp_samples = np.ptp(res.tau[last], axis=0) / 2
    assert np.all(np.asarray(res.summary["torque_amplitude_from_rest"]) >= amp_samples * (1 - 1e-12))
    assert np.all(np.asarray(res.summary["torque_amplitude_from_rest"]) <= amp_samples * 1.05)
    # mean power: Simpson per step on the dense output against the samples' trapezoid
    assert res.summary["mean_power"] == pytest.approx(np.trapezoid(res.power[last], res.t[last]) / T, rel=2e-2)


@pytest.mark.parametrize("gait_name", ["fitted", "sine"])
def test_rk4_converges_to_dopri5_first_order(cfg, robot, gait_name):
    """RK4 of the hard switch (no location, chattering while sliding) converges
    toward the located-switch dopri5 solution as the step shrinks, at first
    order: the error halves with the step."""
    if gait_name == "fitted":
        g = rd.config.core_gait(rd.config.gait(cfg))
    else:
        g = _core.FourierGait.sinusoids(2 * math.pi * 2.22, [0.17, 0.09, 0.5], [-2.0, -2.4, -2.6])
    ref = _core.simulate(robot, g, periods=60, integrator="dopri5", rtol=1e-10, atol=1e-12, record=False)
    errs = []
    for n in (1000, 2000, 4000):
        r = _core.simulate(robot, g, periods=60, integrator="rk4", rk4_steps_per_period=n, samples_per_period=1,
                           record=False)
        assert r["stall_switches"] > 10
        errs.append(abs(r["mean_speed"] - ref["mean_speed"]) / abs(ref["mean_speed"]))
    assert errs[-1] < 1e-4
    for a, b in zip(errs, errs[1:]):
        assert 1.5 < a / b < 2.7, errs


@pytest.mark.parametrize("integrator", ["dop853", "arkode"])
def test_alternatives_match_cvode(robot, base, integrator):
    """The measured alternatives (DOP853; the same Dormand-Prince tableau through ARKODE) agree too."""
    g = gait_at(base, 1.0, 0.0)
    r = _core.simulate(robot, g, periods=60, integrator=integrator, rtol=1e-9, atol=1e-11, record=False)
    ref = _core.simulate(robot, g, periods=60, record=False, **REF)
    assert r["mean_speed"] == pytest.approx(ref["mean_speed"], rel=1e-7)  # 1.4e-8 achieved
    assert r["stall_switches"] == ref["stall_switches"]


def test_same_switches_as_cvode(robot, base):
    """Both locate the same stall events: the same count, at the same times."""
    g = gait_at(base, 1.0, 0.0)
    d = _core.simulate(robot, g, periods=10, integrator="dopri5", rtol=1e-10, atol=1e-12, record=False)
    c = _core.simulate(robot, g, periods=10, record=False, **REF)
    assert d["stall_switches"] == c["stall_switches"]
    sd = np.asarray(d["switch_times"])[np.asarray(d["switch_regimes"]) >= 0]
    sc = np.asarray(c["switch_times"])
    # every CVODE event has a dopri5 event within 2e-9 s (2.1e-10 s achieved; dopri5 may add a no-op
    # event at a graze)
    assert np.abs(sd[:, None] - sc[None, :]).min(axis=0).max() < 2e-9


def test_settle_time_against_the_limit_cycle(robot, base):
    pms = [0.1, 0.3, 0.5, 0.595, 0.6, 0.601, 0.6]
    assert _core.settle_time(pms, 0.5, 0.0, 0.6) == pytest.approx(1.5)
    assert _core.settle_time(pms, 0.5, 1.0, 0.6) == pytest.approx(2.5)
    assert _core.settle_time(pms, 0.5, 0.0, 0.3) == pytest.approx(3.5)  # nothing after stays within 1 % of 0.3
    assert _core.settle_time([], 0.5, 2.0, 0.6) == 2.0
    with pytest.raises(ValueError, match="period"):
        _core.settle_time(pms, 0.0, 0.0, 0.6)
    # the sweep's record measures it against the steady speed of its point
    k, p = 1.0, 25.0
    rec = _core.sweep(robot, base, np.array([k]), np.radians([p]), threads=1)[0]
    run = _core.simulate(robot, gait_at(base, k, p), periods=60, record=False, samples_per_period=1)
    assert rec["settle_time"] == _core.settle_time(run["period_mean_speed"], run["period"], 0.0,
                                                   rec["steady"]["mean_speed"])
    # a steady-less sweep keeps the run's own last period as the reference
    rec2 = _core.sweep(robot, base, np.array([k]), np.radians([p]), steady=False, threads=1)[0]
    assert rec2["settle_time"] == run["settle_time"]


def test_threads_give_identical_records(robot, base):
    k = np.array([1.0, 0.5, 0.25, 1.0, 0.8])
    p = np.radians([0.0, 60.0, 30.0, 120.0, 46.0])
    one = _core.sweep(robot, base, k, p, threads=1)
    two = _core.sweep(robot, base, k, p, threads=2)
    for a, b in zip(one, two):
        a, b = dict(a), dict(b)
        a.pop("wall_time"), b.pop("wall_time")
        assert a == b


def test_integrator_benchmark_quick_smoke():
    """benchmarks/integrators.py --quick runs every section and returns every key (no timing asserted)."""
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "benchmarks"))
    import integrators

    res = integrators.run(quick=True)
    for key in ("rhs", "run60", "steady_point", "map", "numpy", "mujoco", "work_precision"):
        assert key in res and "error" not in res[key], (key, res.get(key))
    assert res["defaults"]["integrator"] == "dopri5"
    runs = res["run60"]["runs"]
    assert {r["integrator"] for r in runs.values()} == {"cvode", "dopri5", "dop853", "arkode", "rk4"}
    assert res["map"]["both_points_steady_speed_diff_gt_1e-6"] == 0
    assert set(res["work_precision"]["methods"]) >= {"dopri5", "dop853", "CVODE (Adams)", "RK4, hard switch"}
    rows = integrators.table(res)
    assert len(rows) >= 10 and all(len(r) == 3 for r in rows)
