"""Tests of robodolphin.gait: wave, link-based fit, Fourier profiles, export, CLI."""

import ast
import csv
import json
import math
from pathlib import Path

import numpy as np
import pytest

from robodolphin import gait

LENGTHS = [0.36, 0.10, 0.10, 0.12]
LR = sum(LENGTHS)
REPO = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def default_gait():
    return gait.fit_gait(LENGTHS)


# --------------------------------------------------------------------------
# module hygiene
# --------------------------------------------------------------------------
def test_module_imports_nothing_from_the_package():
    src = Path(gait.__file__).read_text()
    for node in ast.walk(ast.parse(src)):
        if isinstance(node, ast.ImportFrom):
            assert node.level == 0, "relative import in gait.py"
            assert not (node.module or "").startswith("robodolphin")
        elif isinstance(node, ast.Import):
            for alias in node.names:
                assert not alias.name.startswith("robodolphin")


# --------------------------------------------------------------------------
# the wave
# --------------------------------------------------------------------------
def test_wave_defaults_are_tursiops():
    w = gait.WaveParams()
    assert (w.U, w.hn_over_ht, w.b0, w.gamma, w.ht_over_L, w.Cn_over_U, w.f, w.L) == \
        (4.3, 0.21, 0.23, 4.2, 0.112, 0.97, 2.22, 2.2)
    assert w.omega == pytest.approx(2 * math.pi * 2.22, rel=1e-15)
    assert w.C_n == pytest.approx(0.97 * 4.3, rel=1e-15)
    with pytest.raises(dataclass_frozen_error()):
        w.f = 3.0


def dataclass_frozen_error():
    import dataclasses
    return dataclasses.FrozenInstanceError


def test_envelope_is_hn_at_nose_and_ht_at_tail():
    rw = gait.RobotWave(gait.WaveParams(), LR)
    assert rw.h_t == pytest.approx(0.112 * LR, rel=1e-15)
    assert rw.h_n == pytest.approx(0.21 * 0.112 * LR, rel=1e-15)
    assert rw.amplitude(0.0) == pytest.approx(rw.h_n, rel=1e-14)
    assert rw.amplitude(LR) == pytest.approx(rw.h_t, rel=1e-14)
    # the envelope really bounds the motion: max_t |y| reaches it at both ends
    t = np.linspace(0, 1 / 2.22, 20001)
    assert np.max(np.abs(rw.y(0.0, t))) == pytest.approx(rw.h_n, rel=1e-7)
    assert np.max(np.abs(rw.y(LR, t))) == pytest.approx(rw.h_t, rel=1e-7)
    # and it grows monotonically from nose to tail
    assert np.all(np.diff(rw.amplitude(np.linspace(0, LR, 200))) > 0)


def test_robot_mapping_scales_amplitude_keeps_phase():
    w = gait.WaveParams()
    s = np.linspace(0, LR, 37)[:, None]
    t = np.linspace(0, 0.45, 11)[None, :]
    x = s / LR * w.L  # phase in dolphin metres
    expected = (LR / w.L) * w.h(x, t)  # same shape, amplitude scaled by L_r / L
    np.testing.assert_allclose(gait.robot_wave_y(s, t, w, LR), expected, rtol=0, atol=1e-15)
    # Romanenko's formula written out once more, independently
    ht = 0.112 * LR
    env = 0.21 - 1 + (2 - 0.21) ** ((s / LR) ** 4.2)
    k = w.omega / (0.97 * 4.3 * (1 + 0.23 * x))
    np.testing.assert_allclose(gait.robot_wave_y(s, t, w, LR),
                               ht * env * np.sin(w.omega * t - k * x), atol=1e-15)


@pytest.mark.parametrize("gamma", [4.2, 1.0, 2.5])
def test_slope_matches_finite_difference(gamma):
    w = gait.WaveParams(gamma=gamma)
    s = np.linspace(0.01, LR - 0.01, 41)
    for t in (0.0, 0.1, 0.33):
        h = 1e-6
        fd = (gait.robot_wave_y(s + h, t, w, LR) - gait.robot_wave_y(s - h, t, w, LR)) / (2 * h)
        np.testing.assert_allclose(gait.robot_wave_slope(s, t, w, LR), fd, atol=1e-8)
    # at the nose (one-sided) for gamma > 1 the envelope is flat
    h = 1e-7
    fd0 = (gait.robot_wave_y(h, 0.1, w, LR) - gait.robot_wave_y(0.0, 0.1, w, LR)) / h
    assert gait.robot_wave_slope(0.0, 0.1, w, LR) == pytest.approx(fd0, abs=1e-5)


@pytest.mark.parametrize("name,value", [
    ("f", 0.0), ("f", -2.0), ("L", 0.0), ("L", -1.0), ("U", 0.0), ("Cn_over_U", -0.5),
    ("ht_over_L", 0.0), ("gamma", 0.0), ("hn_over_ht", 0.0), ("hn_over_ht", 2.0),
    ("hn_over_ht", -0.1), ("hn_over_ht", 2.5), ("f", float("nan")), ("U", float("inf")),
    ("b0", float("nan")), ("b0", -1.0), ("f", "2.2"), ("gamma", True),
])
def test_bad_wave_parameters_are_refused_by_name(name, value):
    with pytest.raises(ValueError, match=rf"wave\.{name}\b"):
        gait.WaveParams(**{name: value})
    with pytest.raises(ValueError, match=rf"wave\.{name}\b"):
        gait.WaveParams.from_dict({name: value})


def test_range_is_stated_in_message():
    with pytest.raises(ValueError, match=r"\(0, inf\)"):
        gait.WaveParams(f=-1)
    with pytest.raises(ValueError, match=r"\(0, 2\)"):
        gait.WaveParams(hn_over_ht=3)


def test_from_dict():
    w = gait.WaveParams.from_dict({"f": 2, "L": 2.5})
    assert w == gait.WaveParams(f=2.0, L=2.5)
    assert isinstance(w.f, float)
    assert gait.WaveParams.from_dict({}) == gait.WaveParams()
    with pytest.raises(ValueError, match="frequency"):
        gait.WaveParams.from_dict({"frequency": 2.0})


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


# --------------------------------------------------------------------------
# Fourier profiles
# --------------------------------------------------------------------------
def test_coefficient_layout():
    om = 3.0
    c = np.array([[0.1, 0.2, 0.3, 0.4, 0.5]])  # a0, a1, b1, a2, b2
    g = gait.FourierGait(om, c)
    t = 0.37
    expect = 0.1 + 0.2 * math.cos(om * t) + 0.3 * math.sin(om * t) \
        + 0.4 * math.cos(2 * om * t) + 0.5 * math.sin(2 * om * t)
    assert g.theta(t)[0] == pytest.approx(expect, abs=1e-15)
    assert g.harmonics == 2 and g.n_joints == 1 and g.joints == [2]
    with pytest.raises(ValueError):
        gait.FourierGait(om, np.zeros((2, 4)))


def test_shapes(default_gait):
    g = default_gait
    assert g.coeffs.shape == (3, 2 * gait.DEFAULT_HARMONICS + 1)
    assert g.theta(0.1).shape == (3,)
    assert g.theta_dot(np.array(0.1)).shape == (3,)
    assert g.theta_ddot(np.linspace(0, 1, 7)).shape == (7, 3)
    assert g.theta([0.1, 0.2]).shape == (2, 3)
    with pytest.raises(ValueError):
        g.coeffs[0, 0] = 1.0  # read-only


def test_profiles_periodic(default_gait):
    g = default_gait
    t = np.linspace(0, g.period, 53)
    for f in (g.theta, g.theta_dot, g.theta_ddot):
        ref = f(t)
        scale = np.max(np.abs(ref))
        np.testing.assert_allclose(f(t + g.period), ref, atol=1e-12 * scale)
        np.testing.assert_allclose(f(t + 7 * g.period), ref, atol=1e-11 * scale)


def test_derivatives_match_central_differences(default_gait):
    g = default_gait
    t = np.linspace(0, g.period, 41)
    h = 1e-5
    fd1 = (g.theta(t + h) - g.theta(t - h)) / (2 * h)
    fd2 = (g.theta_dot(t + h) - g.theta_dot(t - h)) / (2 * h)
    np.testing.assert_allclose(g.theta_dot(t), fd1, atol=1e-6)
    np.testing.assert_allclose(g.theta_ddot(t), fd2, atol=1e-6)
    assert np.max(np.abs(g.theta_ddot(t))) > 10  # derivatives are not trivially small


def test_samples_reproduced_to_documented_truncation_error(default_gait):
    g = default_gait
    err = np.max(np.abs(g.theta(g.samples.t) - g.samples.theta))
    assert err == g.fit_residual()
    assert err < gait.TRUNCATION_ERROR_BOUND
    # fewer harmonics are visibly worse; all resolvable ones interpolate
    coarse = gait.FourierGait.fit(g.samples, harmonics=3)
    assert coarse.fit_residual() > 100 * gait.TRUNCATION_ERROR_BOUND
    full = gait.FourierGait.fit(g.samples, harmonics=49)
    assert full.fit_residual() < 1e-14
    # the profile between the samples agrees with a direct chain fit there
    w = gait.WaveParams()
    fine = gait.sample_gait(LENGTHS, w, samples=300)
    np.testing.assert_allclose(g.theta(fine.t), fine.theta, atol=10 * gait.TRUNCATION_ERROR_BOUND)


def test_fit_recovers_known_coefficients():
    rng = np.random.default_rng(1)
    c = rng.normal(size=(2, 2 * 5 + 1))
    om = 2.5
    g = gait.FourierGait(om, c)
    M = 16
    t = np.arange(M) * (2 * math.pi / om / M)
    g2 = gait.FourierGait.fit(g.theta(t), om, 5)
    np.testing.assert_allclose(g2.coeffs, c, atol=1e-13)
    # one joint as a 1-D array
    g3 = gait.FourierGait.fit(g.theta(t)[:, 0], om, 5)
    np.testing.assert_allclose(g3.coeffs[0], c[0], atol=1e-13)


def test_harmonics_validated():
    x = np.zeros((100, 3))
    with pytest.raises(ValueError, match="harmonics"):
        gait.FourierGait.fit(x, 1.0, 50)
    with pytest.raises(ValueError, match="harmonics"):
        gait.FourierGait.fit(x, 1.0, 0)
    with pytest.raises(ValueError, match="harmonics"):
        gait.fit_gait(LENGTHS, samples=20, harmonics=10)
    assert gait.FourierGait.fit(x, 1.0, 49).harmonics == 49


def test_amplitudes_and_phases_of_known_series():
    om = 4.0
    # theta = 0.3 sin(wt + 0.7) + 0.05 cos(3wt) + 0.2
    a1, b1 = 0.3 * math.sin(0.7), 0.3 * math.cos(0.7)
    g = gait.FourierGait(om, [[0.2, a1, b1, 0, 0, 0.05, 0.0],
                              [0.0, 0.0, -0.1, 0, 0, 0, 0]])
    assert g.phases()[0] == pytest.approx(0.7, abs=1e-14)
    assert g.phases()[1] == pytest.approx(math.pi, abs=1e-14)  # -0.1 sin = 0.1 sin(+pi)
    t = np.linspace(0, g.period, 400001)
    th = g.theta(t)
    ref = 0.5 * (th.max(axis=0) - th.min(axis=0))
    amp = g.amplitudes()
    np.testing.assert_allclose(amp, ref, atol=1e-10)
    assert amp[1] == pytest.approx(0.1, abs=1e-15)


def test_default_phases_lag_toward_tail(default_gait):
    ph = np.unwrap(default_gait.phases())
    assert np.all(np.diff(ph) < 0)


# --------------------------------------------------------------------------
# fluke modification
# --------------------------------------------------------------------------
def test_psi_two_pi_is_identity(default_gait):
    g2 = default_gait.with_fluke(1.0, 2 * math.pi)
    np.testing.assert_allclose(g2.coeffs, default_gait.coeffs, atol=1e-12, rtol=0)
    assert g2.samples is None


def test_k_amp_zero_freezes_fluke(default_gait):
    g0 = default_gait.with_fluke(0.0, 0.4)
    t = np.linspace(0, 1, 97)
    assert np.all(g0.theta(t)[:, -1] == 0.0)
    assert np.all(g0.theta_dot(t)[:, -1] == 0.0)
    np.testing.assert_array_equal(g0.coeffs[:-1], default_gait.coeffs[:-1])


@pytest.mark.parametrize("k_amp,psi", [(1.0, math.radians(25)), (3.8, math.radians(2)),
                                       (0.5, -1.3), (2.0, 9.0)])
def test_fluke_shift_is_exact(default_gait, k_amp, psi):
    g = default_gait
    gm = g.with_fluke(k_amp, psi)
    om = g.omega
    t = np.linspace(-0.3, 0.9, 61)
    np.testing.assert_allclose(gm.theta(t)[:, -1], k_amp * g.theta(t + psi / om)[:, -1],
                               atol=1e-13)
    np.testing.assert_allclose(gm.theta_dot(t)[:, -1],
                               k_amp * g.theta_dot(t + psi / om)[:, -1], atol=1e-11)
    np.testing.assert_array_equal(gm.theta(t)[:, :-1], g.theta(t)[:, :-1])
    # coefficient shift == resampling the shifted function
    M = 100
    ts = np.arange(M) * (g.period / M)
    samp = g.theta(ts).copy()
    samp[:, -1] = k_amp * g.theta(ts + psi / om)[:, -1]
    refit = gait.FourierGait.fit(samp, om, g.harmonics)
    np.testing.assert_allclose(refit.coeffs, gm.coeffs, atol=1e-12, rtol=0)
    assert gm.amplitudes()[-1] == pytest.approx(k_amp * g.amplitudes()[-1], rel=1e-12)


def test_fluke_arguments_validated(default_gait):
    with pytest.raises(ValueError, match="k_amp"):
        default_gait.with_fluke(-0.1, 0.0)
    with pytest.raises(ValueError, match="psi"):
        default_gait.with_fluke(1.0, float("nan"))


# --------------------------------------------------------------------------
# export and figure
# --------------------------------------------------------------------------
def read_csv(path):
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    return rows[0], np.array(rows[1:], dtype=float)


def test_joint_table_from_profile(default_gait, tmp_path):
    g = default_gait
    p = gait.write_joint_table(g, tmp_path / "table.csv")
    header, data = read_csv(p)
    assert header == ["i", "t_s", "theta2_deg", "theta3_deg", "theta4_deg",
                      "theta2_rad", "theta3_rad", "theta4_rad"]
    assert data.shape == (100, 8)
    np.testing.assert_array_equal(data[:, 0], np.arange(100))
    np.testing.assert_allclose(data[:, 1], g.samples.t, rtol=1e-15)
    np.testing.assert_allclose(data[:, 5:], g.theta(g.samples.t), rtol=0, atol=1e-15)
    np.testing.assert_allclose(data[:, 2:5], np.degrees(data[:, 5:]), rtol=1e-14)
    # smooth profile vs samples: different only by the truncation error
    assert np.max(np.abs(data[:, 5:] - g.samples.theta)) < gait.TRUNCATION_ERROR_BOUND
    # another M
    _, d2 = read_csv(gait.write_joint_table(g, tmp_path / "t2.csv", samples=20))
    assert d2.shape == (20, 8)


def test_joint_table_from_samples(default_gait, tmp_path):
    gs = default_gait.samples
    _, data = read_csv(gait.write_joint_table(gs, tmp_path / "s.csv"))
    np.testing.assert_array_equal(data[:, 5:], gs.theta)  # repr round-trips exactly


def test_summary(default_gait):
    s = gait.gait_summary(default_gait)
    amp = default_gait.amplitudes()
    b = amp[-1]
    assert s["fluke_amplitude_rad"] == b
    assert s["fluke_amplitude_deg"] == pytest.approx(math.degrees(b), rel=1e-15)
    assert s["ks_max"] == pytest.approx(0.5 * math.pi / b, rel=1e-15)
    assert s["joints"] == [2, 3, 4]
    np.testing.assert_allclose(s["amplitude_deg"], np.degrees(amp), rtol=1e-15)
    np.testing.assert_allclose(s["phase_deg"], np.degrees(default_gait.phases()), rtol=1e-15)
    assert 5.0 < s["fluke_amplitude_deg"] < 30.0  # a plausible fluke swing
    json.dumps(s)  # JSON-serializable
    assert gait.gait_summary(default_gait.with_fluke(0.0, 0.0))["ks_max"] is None


def test_plot(default_gait, tmp_path):
    p = gait.plot_joint_angles(default_gait, tmp_path / "f.png",
                               modified=default_gait.with_fluke(1.5, 0.4))
    data = Path(p).read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 5000


# --------------------------------------------------------------------------
# configuration and CLI
# --------------------------------------------------------------------------
def test_embedded_defaults_match_configs_paper_toml():
    path = REPO / "configs" / "paper.toml"
    if not path.exists():
        pytest.skip("configs/paper.toml not present")
    assert gait.load_config(path) == gait.load_config(None)


def test_cli_writes_files_and_json(tmp_path, capsys, default_gait):
    out = tmp_path / "out"
    rc = gait.main(["--out", str(out), "--json"])
    assert rc == 0
    summary = json.loads(capsys.readouterr().out)
    ref = gait.gait_summary(default_gait)
    assert summary["fluke_amplitude_deg"] == pytest.approx(ref["fluke_amplitude_deg"], rel=1e-14)
    assert summary["ks_max"] == pytest.approx(ref["ks_max"], rel=1e-14)
    for name in ("joint_table.csv", "gait.json", "joint_angles.png"):
        assert (out / name).stat().st_size > 0
    doc = json.loads((out / "gait.json").read_text())
    assert doc["config"]["robot"]["length"] == LENGTHS
    assert doc["config"]["gait"]["harmonics"] == gait.DEFAULT_HARMONICS
    np.testing.assert_allclose(doc["coefficients"]["coeffs"], default_gait.coeffs, atol=0)


def test_cli_modified_fluke_and_overrides(tmp_path, capsys, default_gait):
    out = tmp_path / "o"
    rc = gait.main(["--out", str(out), "--k-amp", "2", "--psi-deg", "25",
                    "--set", "gait.harmonics=9", "--set", "wave.f=2.0"])
    assert rc == 0
    text = capsys.readouterr().out
    assert "fluke amplitude" in text
    doc = json.loads((out / "gait.json").read_text())
    assert doc["config"]["wave"]["f"] == 2.0
    assert doc["config"]["gait"]["harmonics"] == 9
    g = gait.FourierGait.from_dict(doc["coefficients"])
    base = gait.FourierGait.from_dict(doc["base_coefficients"])
    assert g.omega == pytest.approx(2 * math.pi * 2.0)
    np.testing.assert_allclose(g.coeffs, base.with_fluke(2.0, math.radians(25)).coeffs,
                               atol=1e-15)
    assert doc["summary"]["commanded_fluke_amplitude_rad"] == pytest.approx(
        2 * doc["summary"]["fluke_amplitude_rad"], rel=1e-12)
    # the servo table holds the commanded (modified) gait
    header, data = read_csv(out / "joint_table.csv")
    np.testing.assert_allclose(data[:, -1], g.theta(data[:, 1])[:, -1], atol=1e-15)


def test_cli_robot_length_override(tmp_path, capsys):
    rc = gait.main(["--out", str(tmp_path), "--json",
                    "--set", "robot.length=[0.3, 0.1, 0.1, 0.1, 0.12]"])
    assert rc == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["joints"] == [2, 3, 4, 5]
    header, data = read_csv(tmp_path / "joint_table.csv")
    assert header[-1] == "theta5_rad" and data.shape == (100, 10)


def test_cli_config_file(tmp_path, capsys):
    cfg = tmp_path / "c.toml"
    cfg.write_text("[wave]\nf = 1.5\n[gait]\nsamples = 40\nharmonics = 7\n"
                   "[hydro]\nrho = 1025.0\n")
    rc = gait.main(["--config", str(cfg), "--out", str(tmp_path / "o"), "--json"])
    assert rc == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["frequency_hz"] == 1.5 and summary["samples"] == 40
    assert summary["harmonics"] == 7


@pytest.mark.parametrize("argv,key", [
    (["--set", "wave.frequency=2"], "wave.frequency"),
    (["--set", "gait.harmonic=3"], "gait.harmonic"),
    (["--set", "hydro.rho=1000"], "hydro"),
    (["--set", "wave.f=-1"], "wave.f"),
    (["--set", "wave.hn_over_ht=2.5"], "wave.hn_over_ht"),
    (["--set", "gait.samples=5"], "gait.samples"),
    (["--set", "gait.harmonics=50"], "gait.harmonics"),
    (["--set", "robot.length=[0.36, -0.1]"], "robot.length"),
    (["--set", "wave.f=abc"], "wave.f"),
    (["--set", "wave.f"], "wave.f"),
    (["--k-amp", "-1"], "k_amp"),
])
def test_cli_bad_values_return_2(tmp_path, capsys, argv, key):
    rc = gait.main(["--out", str(tmp_path / "o")] + argv)
    assert rc == 2
    err = capsys.readouterr().err
    assert key in err
    assert not (tmp_path / "o" / "gait.json").exists()


def test_cli_bad_config_file(tmp_path, capsys):
    cfg = tmp_path / "bad.toml"
    cfg.write_text("[wave]\nspeed = 4.3\n")
    assert gait.main(["--config", str(cfg), "--out", str(tmp_path)]) == 2
    assert "wave.speed" in capsys.readouterr().err
    assert gait.main(["--config", str(tmp_path / "missing.toml"), "--out", str(tmp_path)]) == 2


def test_cli_usage_error_returns_2(capsys):
    assert gait.main([]) == 2  # --out is required
    assert "--out" in capsys.readouterr().err
