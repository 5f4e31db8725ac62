"""robodolphin.gait.fit: the link-based fit of the chain onto the wave."""


import numpy as np
import pytest

from robodolphin import gait

LENGTHS = [0.36, 0.10, 0.10, 0.12]
LR = sum(LENGTHS)


# --------------------------------------------------------------------------
# link-based fit
# --------------------------------------------------------------------------
def check_chain(gs, tol_curve=1e-10, tol_len=1e-12):
    rw = gait.RobotWave(gs.wave, gs.body_length)
    X = gs.points[..., 0]
    Y = gs.points[..., 1]
    # on the curve
    resid = Y - rw.y(-X, gs.t[:, None])
    assert np.max(np.abs(resid)) < tol_curve
    np.testing.assert_array_equal(-X, gs.s)
    # consecutive points exactly L_i apart
    d = np.hypot(np.diff(X, axis=1), np.diff(Y, axis=1))
    assert np.max(np.abs(d - np.array(gs.lengths))) < tol_len
    # the chain runs backward along the curve, nose at s = 0
    assert np.all(gs.s[:, 0] == 0)
    assert np.all(np.diff(gs.s, axis=1) > 0)
    assert np.all(gs.s[:, -1] <= gs.body_length + 1e-15)


def test_fitted_chain_on_curve_and_links_exact(default_gait):
    gs = default_gait.samples
    assert gs.theta.shape == (100, 3)
    assert gs.beta.shape == (100, 4)
    assert gs.points.shape == (100, 5, 2)
    np.testing.assert_allclose(gs.t, np.arange(100) / 100 / 2.22, rtol=1e-15, atol=0)
    check_chain(gs)


def test_joint_angles_are_ccw_relative_angles(default_gait):
    gs = default_gait.samples
    P = gs.points
    e = (P[:, :-1, :] - P[:, 1:, :]) / np.array(LENGTHS)[None, :, None]  # rear -> front
    # beta: angle of the forward axis, ~0 for a straight body
    np.testing.assert_allclose(np.cos(gs.beta), e[..., 0], atol=1e-12)
    np.testing.assert_allclose(np.sin(gs.beta), e[..., 1], atol=1e-12)
    assert np.all(np.abs(gs.beta) < 0.6)
    # theta_i = CCW angle from e_{i-1} to e_i
    cross = e[:, :-1, 0] * e[:, 1:, 1] - e[:, :-1, 1] * e[:, 1:, 0]
    dot = np.sum(e[:, :-1] * e[:, 1:], axis=-1)
    np.testing.assert_allclose(gs.theta, np.arctan2(cross, dot), atol=1e-12)


def test_joint_sign_follows_body_curvature(default_gait):
    # X = -s: a curve bending up toward the tail (y'' > 0) rotates the rear link
    # clockwise, i.e. theta < 0 at that joint.
    gs = default_gait.samples
    rw = gait.RobotWave(gs.wave, gs.body_length)
    checked = 0
    for m in range(gs.samples):
        for j in range(1, len(LENGTHS)):  # joint j at chain point j, theta_{j+1}
            sj = gs.s[m, j]
            h = 1e-4
            ypp = (rw.slope(sj + h, gs.t[m]) - rw.slope(sj - h, gs.t[m])) / (2 * h)
            if abs(ypp) > 0.3 and abs(gs.theta[m, j - 1]) > 0.02:
                assert np.sign(gs.theta[m, j - 1]) == -np.sign(ypp)
                checked += 1
    assert checked > 150


def test_half_period_symmetry(default_gait):
    th = default_gait.samples.theta
    np.testing.assert_allclose(th[50:], -th[:50], atol=1e-13)


def test_samples_parameter_validated():
    with pytest.raises(ValueError, match="samples"):
        gait.sample_gait(LENGTHS, samples=7)
    with pytest.raises(ValueError, match="samples"):
        gait.fit_gait(LENGTHS, samples=4, harmonics=1)
    assert gait.sample_gait(LENGTHS, samples=8).theta.shape == (8, 3)


def test_link_that_does_not_fit_is_reported_by_name():
    with pytest.raises(ValueError, match=r"link 4 .*does not fit"):
        gait.sample_gait(LENGTHS, body_length=0.60)
    with pytest.raises(ValueError, match=r"link 2 .*does not fit"):
        gait.chain_points([0.36, 0.5], t=0.0, body_length=0.7)
    with pytest.raises(ValueError, match="robot_lengths"):
        gait.sample_gait([0.36, -0.1])
    with pytest.raises(ValueError, match="robot_lengths"):
        gait.sample_gait([0.36])


def test_steep_wave_takes_first_point_along_curve():
    # a huge amplitude: the circle of radius L_i around a chain point meets the
    # curve several times; the fit must take the first crossing and stay exact
    w = gait.WaveParams(ht_over_L=3.0)
    gs = gait.sample_gait(LENGTHS, w, samples=32)
    check_chain(gs, tol_len=1e-12)
    rw = gait.RobotWave(w, LR)
    several = 0
    for m in range(gs.samples):
        t = gs.t[m]
        for i in range(1, len(LENGTHS) + 1):
            sp, sn = gs.s[m, i - 1], gs.s[m, i]
            yp = rw.y(sp, t)
            q = np.linspace(sp, sn, 400)[1:-1]
            assert np.all(np.hypot(q - sp, rw.y(q, t) - yp) < LENGTHS[i - 1] + 1e-12)
            # does the circle meet the curve again further on?
            q2 = np.linspace(sn, min(sp + LENGTHS[i - 1], LR), 2000)
            d2 = np.hypot(q2 - sp, rw.y(q2, t) - yp) - LENGTHS[i - 1]
            several += bool(np.any(d2[1:] < -1e-9))
    assert several > 0  # the test case does exercise several crossings
    # the steep wave really is steep: slopes > 10 and the chain ends well short of the tail
    sg = np.linspace(0, LR, 200)[:, None]
    assert np.max(np.abs(rw.slope(sg, gs.t[None, :]))) > 10
    assert np.max(gs.s[:, -1]) < 0.8 * LR
