"""The spatial steady cycle's figures of merit (docs/model.md §15.9), checked by physics:

* reduction: a pitch-only spatial chain in its plane gives the planar figures (§8);
* a yaw + pitch robot: the figures are finite, the parts' identity P = 2 P+ - P_abs holds, the tip's
  excursion is the diameter of its path across the mean velocity (recomputed from a run here);
* mirror symmetry: with no lateral input the fluke pushes in the vertical plane only; mirrored
  yaw biases give the same figures and the mirrored fluke force.

Every comparison is between two computations made in this process (no recorded numbers).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import robodolphin as rd
from robodolphin import _core, config, robots

FIGURES = ("mean_positive_power", "mean_absolute_power", "tip_excursion", "fluke_thrust", "strouhal",
           "froude_efficiency")


def spatial_cfg(axes, overrides=()):
    cfg = robots.config_like(None, len(axes) + 1, axes=axes)
    config.apply_overrides(cfg, list(overrides))
    config.validate(cfg)
    return cfg


def solve(cfg):
    robot = rd.config_robot(cfg)
    g = config.core_gait(config.gait(cfg))
    rest = _core.simulate(robot, g, periods=30, samples_per_period=1)
    st = _core.steady_state(robot, g, guess=list(rest.y_end))
    assert st.status == "newton", st.message
    return cfg, robot, g, st


@pytest.mark.parametrize("k, psi", [(1.0, 0.0), (1.4, 30.0)])
def test_a_pitch_only_spatial_chain_gives_the_planar_figures(k, psi):
    """At the default tolerances the two models agree to 1e-6 in speed and torques
    (test_spatial_sim.py), and so do the smooth figures (the fluke's mean force, Froude's eta)
    and the joint power's parts: they are kinked where tau_k theta_k' changes sign, and the
    quadrature splits a step there (Simpson's rule across the kink erred by |p'| h^2 / 8, 4e-5
    relative here with the two models' different steps; 1e-8 with the split).  The tip's
    excursion adds the 1000 samples' bound (5e-6) and the tilt of the mean velocity by the
    cycle's vertical drift d_y / d_x."""
    planar_cfg = rd.load_config()
    planar = rd.config_robot(planar_cfg)
    spatial = rd.config_robot(spatial_cfg(("pitch",) * 3))
    g = config.core_gait(config.base_gait(planar_cfg)).with_fluke(k, math.radians(psi))
    a = _core.simulate(spatial, g, periods=30, samples_per_period=1)
    b = _core.simulate(planar, g, periods=30, samples_per_period=1)
    sa = _core.steady_state(spatial, g, guess=list(a.y_end))
    sb = _core.steady_state(planar, g, guess=list(b.y_end[2:]))
    assert sa.status != "failed" and sb.status != "failed", (sa.message, sb.message)
    bound = 1e-6
    assert sa.mean_positive_power == pytest.approx(sb.mean_positive_power, rel=bound)
    assert sa.mean_absolute_power == pytest.approx(sb.mean_absolute_power, rel=bound)
    fx, fy, fz = sa.fluke_force
    assert fx == pytest.approx(sb.fluke_thrust, rel=bound) and abs(fz) < 1e-12 * abs(fx)
    tilt = abs(sa.displacement[1] / sa.displacement[0])
    assert abs(sa.fluke_thrust - sb.fluke_thrust) <= bound * abs(sb.fluke_thrust) + tilt * abs(fy)
    # The tip's path spans about d_x + A along x: the tilt moves its projection by at most that much.
    tip_bound = (bound + 1e-5) * sb.tip_excursion + tilt * (sa.displacement[0] + sb.tip_excursion)
    assert abs(sa.tip_excursion - sb.tip_excursion) <= tip_bound
    rel = tip_bound / sb.tip_excursion + 2 * bound + tilt ** 2
    assert sa.strouhal == pytest.approx(sb.strouhal, rel=rel)
    assert sa.froude_efficiency == pytest.approx(sb.froude_efficiency, rel=rel + tilt * abs(fy / fx))
    assert 0 < sa.froude_efficiency < 1 and 0.1 < sa.strouhal < 1.0
    assert sa.merit_rhs_evals > 0


@pytest.fixture(scope="module")
def turns():
    axes = ("pitch", "yaw", "pitch")
    # The mirror (x, y, z) -> (x, y, -z) turns the yaw joint's angle to its negative: the bias and
    # the lateral sinusoid (its phase moved by 180 degrees) change sign.
    def inputs(sign):
        return ["gait.lateral_amp_deg=[0.0, 10.0, 0.0]", f"gait.lateral_phase_deg=[0.0, {40.0 if sign > 0 else 220.0}, 0.0]",
                f"gait.bias_deg=[0.0, {6.0 * sign}, 0.0]"]
    return {sign: solve(spatial_cfg(axes, inputs(sign))) for sign in (1, -1)}


def test_a_yaw_and_pitch_robot_has_finite_figures_and_its_tip_excursion_is_the_paths_diameter(turns):
    cfg, robot, g, st = turns[1]
    for name in FIGURES:
        assert math.isfinite(getattr(st, name)), name
    assert abs(st.heading_change) > 1e-3  # it turns
    P, Ppos, Pabs = st.mean_power, st.mean_positive_power, st.mean_absolute_power
    assert Pabs >= Ppos >= max(P, 0.0)
    assert 2 * Ppos - Pabs == pytest.approx(P, rel=1e-9)  # max(p, 0) = (|p| + p) / 2 joint by joint
    U = st.path_speed
    assert st.strouhal == pytest.approx(st.tip_excursion / (g.period * U), rel=1e-14)
    assert st.froude_efficiency == pytest.approx(st.fluke_thrust * U / P, rel=1e-14)
    e = np.array(st.displacement) / np.linalg.norm(st.displacement)
    assert st.fluke_thrust == pytest.approx(float(np.dot(st.fluke_force, e)), rel=1e-14)
    # The tip's path on the cycle, recomputed: 2000 samples of a period from the cycle's state,
    # projected on the plane normal to e, and the largest distance between two of them.
    run = rd.simulate(cfg, robot=robot, periods=1, samples_per_period=2000, y0=list(st.y0))
    tip = np.asarray(run.positions)[:, list(run.point_names).index(f"J{robot.links}"), :]
    perp = tip - np.outer(tip @ e, e)
    diam = max(np.linalg.norm(perp - p, axis=1).max() for p in perp)
    assert st.tip_excursion == pytest.approx(diam, rel=2e-5)
    # ... which is more than its excursion along any one fixed axis normal to e (a lower bound).
    assert st.tip_excursion >= np.ptp(perp[:, 1]) * (1 - 2e-5)


def test_mirrored_yaw_biases_give_the_same_figures_and_no_lateral_input_no_lateral_thrust(turns):
    left, right = turns[1][-1], turns[-1][-1]
    for name in FIGURES:
        assert getattr(left, name) == pytest.approx(getattr(right, name), rel=1e-6), name
    np.testing.assert_allclose(left.fluke_force, np.array(right.fluke_force) * [1, 1, -1],
                               rtol=0, atol=1e-6 * abs(left.fluke_force[0]))
    assert abs(left.fluke_force[2]) > 1e-4 * abs(left.fluke_force[0])  # the yaw joint does push sideways
    sym = solve(spatial_cfg(("pitch", "yaw", "pitch")))[-1]
    assert abs(sym.heading_change) < 1e-12 and abs(sym.fluke_force[2]) < 1e-12 * abs(sym.fluke_force[0])
    for name in FIGURES:
        assert math.isfinite(getattr(sym, name)), name


def test_cvode_gives_the_dense_figures_from_its_samples(turns):
    """Without dense output (CVODE) the figures come from samples_per_period samples of the cycle by the trapezoid
    rule, the fluke's force from its own record.  On a smooth periodic integrand the rule is spectrally accurate;
    here its error is O(h^2) from the kinks (the stall switches, max(p, 0)): 1.6e-3 at the default 100 samples,
    a quarter of that at 200 (checked), so 3e-3 bounds it.  The tip's diameter from K samples is short by at most
    (pi / K)^2 / 4 (2.5e-4 at 100)."""
    cfg, robot, g, st = turns[1]
    cv = _core.steady_state(robot, g, guess=list(st.z), integrator="cvode")
    assert cv.status != "failed", cv.message
    for name in FIGURES:
        assert math.isfinite(getattr(cv, name)), name
    names = ("mean_positive_power", "mean_absolute_power", "fluke_thrust", "froude_efficiency")
    for name in names:
        assert getattr(cv, name) == pytest.approx(getattr(st, name), rel=3e-3), name
    np.testing.assert_allclose(cv.fluke_force, st.fluke_force, rtol=0, atol=3e-3 * np.linalg.norm(st.fluke_force))
    assert st.tip_excursion * (1 - 2.5e-4) <= cv.tip_excursion <= st.tip_excursion * (1 + 1e-6)
    assert cv.strouhal == pytest.approx(st.strouhal, rel=2.5e-4)
    fine = _core.steady_state(robot, g, guess=list(st.z), integrator="cvode", samples_per_period=200)
    for name in names:  # O(h^2): half the step, about a quarter of the error
        assert abs(getattr(fine, name) / getattr(st, name) - 1) < 0.4 * abs(getattr(cv, name) / getattr(st, name) - 1)


def test_a_spatial_run_reports_its_last_periods_figures_along_its_own_direction(turns):
    """A run of one period from the cycle's state: its last period is the cycle, its own direction the cycle's, so
    its figures are the steady solve's (dense output: to the two runs' tolerances; the tip from 400 samples: short
    by at most (pi / 400)^2 / 4 = 1.5e-5).  Without dense output, from the samples; too few samples: no tip."""
    cfg, robot, g, st = turns[1]
    run = rd.simulate(cfg, robot=robot, periods=1, samples_per_period=400, y0=list(st.y0)).summary
    for name in ("mean_positive_power", "mean_absolute_power"):
        assert run[name] == pytest.approx(getattr(st, name), rel=1e-5), name  # as the smooth force (8e-8 here)
    assert run["fluke_thrust"] == pytest.approx(st.fluke_thrust, rel=1e-5)
    assert run["tip_excursion"] == pytest.approx(st.tip_excursion, rel=3e-5)
    cv = _core.simulate(robot, g, periods=1, samples_per_period=100, y0=list(st.y0), integrator="cvode")
    for name in ("mean_positive_power", "mean_absolute_power", "fluke_thrust"):
        assert getattr(cv, name) == pytest.approx(getattr(st, name), rel=3e-3), name  # as above
    few = _core.simulate(robot, g, periods=1, samples_per_period=8, y0=list(st.y0))
    assert math.isnan(few.tip_excursion) and few.fluke_thrust == pytest.approx(st.fluke_thrust, rel=1e-5)


def test_the_quotient_maps_floquet_multipliers():
    """Reduction: a pitch-only chain in its plane has the planar chain's four multipliers (§8.1) among its eight,
    the other four out of the plane.  One of those is a pair of modulus 1.005: the straight swim is weakly unstable
    in roll and yaw, and a direct run says so: a small roll grows by that factor per period."""
    planar_cfg = rd.load_config()
    spatial = rd.config_robot(spatial_cfg(("pitch",) * 3))
    g = config.core_gait(config.base_gait(planar_cfg))
    st = _core.steady_state(spatial, g, guess=list(_core.simulate(spatial, g, periods=30, samples_per_period=1).y_end),
                            floquet=True)
    pl = _core.steady_state(rd.config_robot(planar_cfg), g, floquet=True)
    lam = np.array(st.floquet_modulus) * np.exp(1j * np.array(st.floquet_angle))
    assert len(lam) == 8 and st.floquet_rhs_evals > 0
    for m, a in zip(pl.floquet_modulus, pl.floquet_angle):  # to the differences' resolution, 1e-6
        assert np.min(np.abs(lam - m * np.exp(1j * a))) < 1e-6
    assert st.stability == "unstable" and 1.003 < st.floquet_max_modulus < 1.007
    # The growth of a roll of 1e-6 rad, from the envelope of the out-of-plane coordinates over 200 periods: the
    # other out-of-plane pair (modulus 0.995) beats with it, so the rate is read over windows of 50 periods.
    z = np.array(st.z)
    z[1] += 1e-6
    run = _core.simulate(spatial, g, periods=200, samples_per_period=1, y0=_core.spatial_state(list(z)))
    q, u = np.asarray(run.q), np.asarray(run.u)
    zs = np.array([_core.spatial_quotient([*q[k, :7], *u[k, :6]]) for k in range(len(q))])
    out = np.abs(zs[:, [1, 4, 5, 6]] - z[[1, 4, 5, 6]])
    env = [out[k * 50:(k + 1) * 50].max() for k in range(4)]
    assert (env[3] / env[0]) ** (1 / 150) == pytest.approx(st.floquet_max_modulus, abs=1e-3)
