"""Points without a periodic orbit are a result (docs/model.md §8.2): on the pitch+added_mass
reading, (1, 160 deg) is classified no-periodic-orbit with its evidence, which a flow integrated
here confirms; (1, 0 deg) of the same reading converges; a solve stopped while still settling stays
failed."""

from __future__ import annotations

import math

import numpy as np
import pytest

import robodolphin as rd
from robodolphin import _core, reconcile

TOL_FLOOR = 1e-5  # max(1e3 tol, 1e-5) at the default tol 1e-8


@pytest.fixture(scope="module")
def reading():
    r = next(r for r in reconcile.COMBINED if r.name == "pitch+added_mass")
    cfg = r.config(rd.load_config())
    return cfg, rd.config.robot(cfg)


def test_a_point_without_a_periodic_orbit_is_classified_with_its_evidence(reading):
    cfg, robot = reading
    g = rd.config.gait(cfg, 1.0, 160.0)
    st = _core.steady_state(robot, rd.config.core_gait(g))
    assert st.status == "no-periodic-orbit", st.message
    assert math.isnan(st.mean_speed) and st.monodromy == []
    assert st.section_periods == 512
    assert TOL_FLOOR <= st.best_residual < 1 and st.best_residual <= st.residual
    assert st.section_spread > 100 * st.best_residual and st.section_min_change >= TOL_FLOOR
    assert 0 < st.section_frequency <= 0.5 and 0 < st.section_peak_share <= 1
    assert "no periodic orbit" in st.message and f"{st.section_periods} more periods" in st.message
    # Independently: 512 periods of flow from where the solve stopped never come within the floor of
    # a fixed point, stay bounded, and keep spreading over the section.
    r = rd.simulate(cfg, robot=robot, gait=g, periods=512, samples_per_period=1, y0=[0.0, 0.0, *st.z])
    zk = np.c_[r.series["q"][:, 2], r.series["u"][:, :3]]
    change = np.abs(np.diff(zk, axis=0)).max(axis=1)
    assert change.min() > TOL_FLOOR
    assert np.ptp(zk, axis=0).max() > 0.1
    assert np.abs(r.series["u"][:, :3]).max() < 10.0
    # The per-period speed's spectrum: its peak is a low frequency, a slow recurrence (not a settling).
    v = np.diff(r.series["q"][:, 0]) / g.period
    assert np.ptp(v) > 0.01


def test_the_early_verdict_reads_the_same_motion_sooner(reading):
    """early_verdict (docs/model.md §8.2): the same point is no-periodic-orbit after one Newton attempt
    and a fraction of the periods; the flow from where it stopped then stays off every fixed point for
    the whole budget the full solve would have spent (2000 + 512 periods), bounded."""
    cfg, robot = reading
    g = rd.config.gait(cfg, 1.0, 160.0)
    st = _core.steady_state(robot, rd.config.core_gait(g), early_verdict=True)
    assert st.status == "no-periodic-orbit", st.message
    assert "read after the first Newton attempt" in st.message and st.iterations <= 25
    assert st.periods_integrated < 1000  # the full solve: 2000 periods of flow + 512 (+ Newton's maps)
    assert TOL_FLOOR <= st.best_residual and st.section_min_change >= TOL_FLOOR and st.section_spread > 0.1
    r = rd.simulate(cfg, robot=robot, gait=g, periods=2512, samples_per_period=1, y0=[0.0, 0.0, *st.z])
    zk = np.c_[r.series["q"][:, 2], r.series["u"][:, :3]]
    assert np.abs(np.diff(zk, axis=0)).max(axis=1).min() > TOL_FLOOR
    assert np.abs(r.series["u"][:, :3]).max() < 10.0


def test_the_early_verdict_sets_aside_a_section_that_settles():
    """A point of the added_mass reading whose first Newton attempt fails, whose flow then settles: the
    early section stops at the floor, and the solve converges to the same cycle bit for bit."""
    r = next(r for r in reconcile.SINGLE if r.name == "added_mass")
    cfg = r.config(rd.load_config())
    robot, g = rd.config.robot(cfg), rd.config.core_gait(rd.config.gait(cfg, 4.917299907039922, 20.0))
    full = _core.steady_state(robot, g)
    early = _core.steady_state(robot, g, early_verdict=True)
    assert full.status == early.status == "newton" and full.iterations > 25  # the first attempt failed
    assert [v.hex() for v in early.z] == [v.hex() for v in full.z]
    assert early.mean_speed.hex() == full.mean_speed.hex() and early.iterations == full.iterations
    assert early.periods_integrated > full.periods_integrated  # it paid for the section set aside


def test_a_point_of_the_same_reading_converges(reading):
    cfg, robot = reading
    st = _core.steady_state(robot, rd.config.core_gait(rd.config.gait(cfg, 1.0, 0.0)))
    assert st.status in ("newton", "integration"), st.message
    assert st.section_periods == 0 and math.isnan(st.section_spread)
    assert st.best_residual <= st.residual <= 1e-8


def test_a_solve_stopped_while_settling_stays_failed(robot):
    """No flow and no Newton: the solve fails at once; the section's flow then comes near the
    cycle, so the rule keeps it failed (a failure, not a finding)."""
    cfg = rd.load_config()
    st = _core.steady_state(robot, rd.config.core_gait(rd.config.gait(cfg, 1.0, 0.0)), fallback_periods=0,
                            max_newton=0, section_periods=64)
    assert st.status == "failed"
    assert "came near a periodic orbit" in st.message or "still settling" in st.message, st.message
    assert st.section_periods == 64 and st.section_spread > 0
    off = _core.steady_state(robot, rd.config.core_gait(rd.config.gait(cfg, 1.0, 0.0)), fallback_periods=0,
                             max_newton=0, section_periods=0)
    assert off.status == "failed" and off.section_periods == 0
    with pytest.raises(ValueError, match="section_periods"):
        _core.steady_state(robot, rd.config.core_gait(rd.config.gait(cfg, 1.0, 0.0)), section_periods=3)
