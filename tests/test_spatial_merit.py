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
    (test_spatial_sim.py), and so do the smooth figures (the fluke's mean force, Froude's eta).
    The joint power's parts are kinked where tau_k theta_k' changes sign, and there Simpson's rule
    on a step of width h errs by about |p'| h^2 / 8: with |p'| ~ 2 pi / T W, h ~ T / 240 (the
    default tolerances' steps) and six kinks per period, 1e-4 W of 1.2 W; the two models' steps
    differ, so the bound is 2e-4 relative.  The tip's excursion adds the 1000 samples' bound (5e-6)
    and the tilt of the mean velocity by the cycle's vertical drift d_y / d_x."""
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
    assert sa.mean_positive_power == pytest.approx(sb.mean_positive_power, rel=2e-4)
    assert sa.mean_absolute_power == pytest.approx(sb.mean_absolute_power, rel=2e-4)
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
