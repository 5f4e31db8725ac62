"""The limit cycle's figures of merit and Floquet multipliers (docs/model.md §8, §8.1): the core's
monodromy against one built here from another integrator and step, the power identities, and the
Strouhal number against the trailing tip's excursion on a sampled cycle."""

from __future__ import annotations

import math

import numpy as np
import pytest

import robodolphin as rd
from robodolphin import _core, point, study


@pytest.fixture(scope="module")
def baseline(robot):
    cfg = rd.load_config()
    g = rd.config.gait(cfg, 1.0, 0.0)
    st = _core.steady_state(robot, rd.config.core_gait(g), floquet=True)
    assert st.status in ("newton", "integration"), st.message
    return cfg, g, st


def _period_map(cfg, robot, g, z, integrator, rtol, atol):
    r = rd.simulate(cfg, robot=robot, gait=g, periods=1, samples_per_period=1, y0=[0.0, 0.0, *z],
                    integrator=integrator, rtol=rtol, atol=atol)
    return np.r_[r.series["q"][-1, 2], r.series["u"][-1, :3]]


def test_the_baseline_multipliers_agree_with_an_independent_monodromy(robot, baseline):
    """Central differences of P built here (dop853 at rtol 1e-12, step 3e-5: another integrator,
    tolerance and step than the core's dopri5 at 1e-11 with 1e-4) give the same multipliers to
    1e-5 (the issue's bound; they agree to ~1e-7)."""
    cfg, g, st = baseline
    z = np.asarray(st.z)
    M = np.empty((4, 4))
    for j in range(4):
        h = 3e-5 * max(1.0, abs(z[j]))
        e = np.zeros(4)
        e[j] = h
        M[:, j] = (_period_map(cfg, robot, g, z + e, "dop853", 1e-12, 1e-14)
                   - _period_map(cfg, robot, g, z - e, "dop853", 1e-12, 1e-14)) / (2 * h)
    np.testing.assert_allclose(np.asarray(st.monodromy).reshape(4, 4), M, atol=1e-5)
    lam = np.linalg.eigvals(M)
    lam = lam[np.argsort(-np.abs(lam))]
    np.testing.assert_allclose(st.floquet_modulus, np.abs(lam), atol=1e-5)
    assert st.floquet_max_modulus == st.floquet_modulus[0] < 1 and st.stability == "stable"
    # Real multipliers here: angle 0 or pi; the product of the moduli is |det| of the core's matrix.
    assert all(a in (0.0, math.pi) for a in st.floquet_angle)
    Mc = np.asarray(st.monodromy).reshape(4, 4)
    assert np.prod(st.floquet_modulus) == pytest.approx(abs(np.linalg.det(Mc)), abs=1e-12)
    # The fourth is a strongly damped direction, below the differences' resolution (§8.1).
    assert st.floquet_modulus[3] < 1e-6


def test_the_monodromy_is_computed_only_when_asked(robot, baseline):
    cfg, g, st = baseline
    off = _core.steady_state(robot, rd.config.core_gait(g))
    assert off.monodromy == [] and off.floquet_modulus == [] and off.stability == ""
    assert math.isnan(off.floquet_max_modulus) and off.floquet_rhs_evals == 0 and st.floquet_rhs_evals > 0
    # The solve itself is the same, bit for bit (the Floquet maps run after it, apart).
    assert (off.mean_speed, off.z, off.residual, off.rhs_evals) == (st.mean_speed, st.z, st.residual, st.rhs_evals)
    with pytest.raises(ValueError, match="floquet_step"):
        _core.steady_state(robot, rd.config.core_gait(g), floquet=True, floquet_step=0.5)


def test_the_power_parts_and_the_strouhal_number(robot, baseline):
    """P = 2 P+ - P_abs (max(p, 0) = (|p| + p) / 2 joint by joint); P+ >= max(P, 0); the tip's
    excursion against a sampled cycle; St and eta from their definitions."""
    cfg, g, st = baseline
    P, Ppos, Pabs = st.mean_power, st.mean_positive_power, st.mean_absolute_power
    assert P > 0 and Pabs >= Ppos >= P
    assert 2 * Ppos - Pabs == pytest.approx(P, rel=1e-12)
    cyc = rd.simulate(cfg, robot=robot, gait=g, periods=1, samples_per_period=2000, y0=[0.0, 0.0, *st.z])
    names = list(cyc.point_names)
    tip = cyc.series["positions"][:, names.index(f"J{robot.links}"), 1]
    # The extrema located on the dense output against 2000 samples of a run at the same tolerance.
    assert st.tip_excursion == pytest.approx(np.ptp(tip), rel=1e-5)
    T = g.period
    assert st.strouhal == pytest.approx(st.tip_excursion / (T * abs(st.mean_speed)), rel=1e-14)
    assert 0.2 < st.strouhal < 0.5, "a cruising swimmer's range"
    assert st.froude_efficiency == pytest.approx(st.fluke_thrust * st.mean_speed / P, rel=1e-14)
    assert 0 < st.froude_efficiency < 1 and st.fluke_thrust > 0
    # The fluke's mean x force against the sampled link force of link N (the fluke load alone acts there).
    fx = cyc.series["link_force"][:, robot.links - 1, 0]
    t = cyc.series["t"]
    assert st.fluke_thrust == pytest.approx(np.sum(0.5 * (fx[1:] + fx[:-1]) * np.diff(t)) / (t[-1] - t[0]), rel=1e-4)



def _sampled_power(cfg, robot, g, z, times):
    r = rd.simulate(cfg, robot=robot, gait=g, periods=1, sample_times=times, y0=[0.0, 0.0, *z])
    p = np.asarray(r.series["tau"]) * np.diff(np.asarray(r.series["u"])[:, 2:], axis=1)  # p_k = tau_k theta_k+1'
    return r, p, np.asarray(r.series["branch"])


def test_the_power_parts_against_a_fine_quadrature_of_the_same_run(robot, baseline):
    """The dense figures of a one-period run (Simpson per step, the steps split where a joint's
    power changes sign) against the trapezoid rule on 8000 samples of the same run (the outputs
    are interpolated: the steps do not depend on them), 1000 times finer around each branch
    switch (where the torques jump).  Over one period of the cycle the trapezoid rule is
    spectrally accurate for the smooth parts; it errs by |p'| h^2 / 8 at each kink of |p_k|
    (|p'| < 40 W/s, h = T/8000, 8 kinks: 2e-7 relative) and by J h / 2000 at each jump
    (J ~ 0.3 W): tolerance 1e-6.  Simpson's rule across the kinks (the core before the split)
    was 2e-5 off."""
    cfg, g, st = baseline
    T = g.period
    n = 8000
    t = np.linspace(0.0, T, n + 1)
    r, p, branch = _sampled_power(cfg, robot, g, st.z, t)
    jumps = np.nonzero(branch[1:] != branch[:-1])[0]
    assert len(jumps) >= 2  # the fluke stalls and recovers: the torques jump
    t = np.unique(np.concatenate([t, *(np.linspace(t[j], t[j + 1], 1001)[1:-1] for j in jumps)]))
    r, p, _ = _sampled_power(cfg, robot, g, st.z, t)
    s = r.summary
    assert 0 < s["mean_power"] < s["mean_positive_power"] < s["mean_absolute_power"]
    for key, f in (("mean_power", p.sum(1)), ("mean_positive_power", np.maximum(p, 0).sum(1)),
                   ("mean_absolute_power", np.abs(p).sum(1))):
        assert s[key] == pytest.approx(np.sum(0.5 * (f[1:] + f[:-1]) * np.diff(t)) / T, rel=1e-6), key
    assert 2 * s["mean_positive_power"] - s["mean_absolute_power"] == pytest.approx(s["mean_power"], rel=1e-12)

def test_the_study_point_summary_carries_them_with_units(cfg_fast):
    """The summary is the point's row (robodolphin.point.COLUMNS), the Floquet columns filled."""
    s = study.study_point(cfg_fast, 1.0, 0.0)["summary"]
    for key in ("mean_positive_power_w", "mean_absolute_power_w", "fluke_thrust_n", "tip_excursion_m", "strouhal",
                "froude_efficiency", "floquet_max_modulus", *(f"floquet{k}_modulus" for k in range(1, 5))):
        assert math.isfinite(s[key]), key
    assert s["stability"] == "stable" and s["floquet1_modulus"] == s["floquet_max_modulus"]
    assert math.isnan(s["section_spread"])
    assert point.column("strouhal").unit == "1" and point.column("mean_positive_power_w").unit == "W"
