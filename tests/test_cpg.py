"""CPG gaits (docs/model.md §18): the locked output is the fitted wave, q'' is the derivative of q'
along the oscillator equations, a start from rest and a frequency step are smooth, the CPG robot's
periodic orbit is the fitted-gait robot's, and the default stays the Fourier gait bit for bit."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import robodolphin as rd
from robodolphin import _core

from helpers import run_cli


@pytest.fixture(scope="module")
def shape():
    return rd.config.core_gait(rd.config.gait(rd.load_config()))


@pytest.fixture(scope="module")
def robot():
    return rd.config_robot(rd.load_config())


def make_cpg(shape, **kw):
    kw.setdefault("frequency", shape.omega / (2 * math.pi))
    return _core.Cpg(shape, **kw)


def test_locked_output_is_the_fitted_wave(shape):
    """On its locked cycle the CPG's q, q', q'' are the fitted gait's at every phase (to 1e-12 rad
    in closed form; the requirement is 1e-6), and the locked state is a fixed point of the phase
    differences: the coupling vanishes and every theta_i' = 2 pi f."""
    cpg = make_cpg(shape, start="locked")
    f = shape.omega / (2 * math.pi)
    for t in np.linspace(0.0, shape.period, 37):
        s = cpg.locked_state(t)
        q, qd, qdd = cpg.output(s)
        th, thd, thdd = shape.eval(t)
        np.testing.assert_allclose(q, th, atol=1e-12, rtol=0)
        np.testing.assert_allclose(qd, thd, atol=1e-10, rtol=0)
        np.testing.assert_allclose(qdd, thdd, atol=1e-8, rtol=0)
        np.testing.assert_allclose(cpg.rates(s)[:cpg.joints], 2 * math.pi * f, rtol=1e-14)
    # The locked gait's coefficients are the fit's (same frequency, A = 1, no offset).
    np.testing.assert_allclose(cpg.gait().coeffs, shape.coeffs, atol=1e-15, rtol=0)
    assert cpg.gait().cpg_states == 5 * shape.joints


def test_integrated_locked_run_reproduces_the_fitted_gait_run(shape, robot):
    """A prescribed run whose joints follow the integrated CPG from its locked state gives the
    fitted gait's joint angles to 1e-6 rad and the same motion of the body."""
    cpg = make_cpg(shape, start="locked")
    a = _core.simulate(robot, cpg.gait(), periods=3, samples_per_period=40)
    b = _core.simulate(robot, shape, periods=3, samples_per_period=40)
    assert np.max(np.abs(a.q[:, 3:] - b.q[:, 3:])) < 1e-6
    np.testing.assert_allclose(a.q[:, :3], b.q[:, :3], atol=1e-7)
    np.testing.assert_allclose(a.tau, b.tau, atol=1e-5 * np.max(np.abs(b.tau)))
    assert len(a.y_end) == 6 + 5 * shape.joints


def test_acceleration_is_the_derivative_of_the_rate(shape):
    """q'' (analytic, from the oscillator equations) equals the central difference of q' along the
    CPG's flow at a general transient state (r, x off their targets, phases off the lock)."""
    cpg = make_cpg(shape, amplitude=0.7, offset=[0.05, -0.1, 0.2], coupling=7.0)
    J = cpg.joints
    rng = np.random.default_rng(3)
    s = np.concatenate([np.array(cpg.phase) + rng.normal(0, 0.4, J), rng.uniform(0.1, 1.2, J),
                        rng.normal(0, 2, J), rng.normal(0, 0.2, J), rng.normal(0, 1, J)])
    h = 1e-6
    sd = cpg.rates(s)
    qp = cpg.output(s + h * sd)[1]
    qm = cpg.output(s - h * sd)[1]
    q, qd, qdd = cpg.output(s)
    # The flow to second order: s(+-h) = s +- h s' + h^2/2 s''; the central difference of q' along
    # the chord is exact to O(h^2) in its first order.
    np.testing.assert_allclose(qdd, (qp - qm) / (2 * h), rtol=1e-6, atol=1e-6)
    # And q' the derivative of q.
    np.testing.assert_allclose(qd, (cpg.output(s + h * sd)[0] - cpg.output(s - h * sd)[0]) / (2 * h),
                               rtol=1e-6, atol=1e-7)


@pytest.fixture(scope="module")
def start_and_step(shape, robot):
    """From rest (r = 0, joints straight), two periods at the fitted frequency, then 1.25 x."""
    f = shape.omega / (2 * math.pi)
    T = 1.0 / f
    cpg = make_cpg(shape)
    a = _core.simulate(robot, cpg.gait(), periods=2, samples_per_period=200)
    faster = cpg.with_drive(frequency=1.25 * f)
    g2 = faster.gait()
    b = _core.simulate(robot, g2, periods=2 * 1.25, samples_per_period=200, t0=a.t[-1], y0=a.y_end)
    return a, b, T


def test_start_from_rest_is_smooth(start_and_step, shape):
    """The joints start straight and still (q = q' = 0) and the amplitude rises without a jump:
    sample to sample the joint angle and rate change no more than their locked cycle's bound
    allows (|dq| <= max|q'| dt, |dq'| <= max|q''| dt of the fitted gait, with margin)."""
    a, _, T = start_and_step
    theta = a.q[:, 3:]
    rate = np.diff(a.u[:, 2:], axis=1)  # theta_(k+1)' = phi_(k+1)' - phi_k'
    assert np.all(theta[0] == 0.0) and np.allclose(rate[0], 0.0, atol=1e-15)
    dt = a.t[1] - a.t[0]
    _, thd, thdd = (np.array(v) for v in zip(*(shape.eval(t) for t in np.linspace(0, T, 400))))
    assert np.max(np.abs(np.diff(theta, axis=0)), axis=0).max() <= 1.5 * np.abs(thd).max() * dt
    assert np.max(np.abs(np.diff(rate, axis=0))) <= 3.0 * np.abs(thdd).max() * dt
    # The amplitude rises as r(t) = 1 - (1 + a t/2) exp(-a t/2) (a = 10 1/s): the last period's joint
    # swing lies between the fitted swing times r at that period's start and the fitted swing.
    first = np.ptp(theta[a.t < T], axis=0)
    last = np.ptp(theta[a.t >= a.t[-1] - T], axis=0)
    fitted = np.ptp(np.array([shape.eval(t)[0] for t in np.linspace(0, T, 400)]), axis=0)
    t1 = a.t[-1] - T
    r1 = 1 - (1 + 5 * t1) * math.exp(-5 * t1)
    assert np.all(first < last) and np.all(last > 0.95 * r1 * fitted) and np.all(last < 1.01 * fitted)


def test_frequency_step_keeps_the_joints_continuous(start_and_step):
    """A new drive frequency continues from the previous run's end state: the joint angles and the
    body's state are continuous across the step (the same state), and the new run beats faster."""
    a, b, T = start_and_step
    np.testing.assert_array_equal(b.q[0], a.q[-1])
    np.testing.assert_allclose(b.q[0, 3:], a.q[-1, 3:], atol=0)
    # Angle continuous; the rate q' = r g'(theta) theta' jumps with theta' (2 pi f) by 25 % at most.
    ra, rb = np.diff(a.u[-1, 2:]), np.diff(b.u[0, 2:])
    assert np.all(np.abs(rb - ra) <= 0.26 * np.abs(ra) + 1e-9)
    # Zero crossings of the last joint: the period is T / 1.25 after the step.
    z = b.q[:, -1] - np.mean(b.q[:, -1])
    ups = b.t[1:][(z[:-1] < 0) & (z[1:] >= 0)]
    assert len(ups) >= 2
    np.testing.assert_allclose(np.diff(ups)[-1], T / 1.25, rtol=0.02)


def test_cpg_robot_steady_orbit_is_the_fitted_gait_robots(shape, robot):
    """Shooting on the CPG robot (the CPG integrated beside the chain from its locked state every
    period) finds the fitted-gait robot's periodic orbit: the same steady speed and z."""
    cpg = make_cpg(shape)  # starts at rest: steady_state puts it on its locked cycle
    a = _core.steady_state(robot, cpg.gait())
    b = _core.steady_state(robot, shape)
    assert a.status == b.status == "newton"
    assert abs(a.mean_speed - b.mean_speed) < 1e-7 * abs(b.mean_speed)
    np.testing.assert_allclose(a.z, b.z, atol=1e-6)


def test_default_generator_is_the_fourier_gait_bit_for_bit():
    """gait.generator = "fourier" (the default) runs exactly the fitted gait, and the CPG keys at
    their defaults stay out of a configuration's identity."""
    base = rd.load_config()
    a = rd.simulate(base, periods=1, samples_per_period=20)
    b = rd.simulate(rd.load_config(overrides=['gait.generator="fourier"', "gait.cpg_amplitude=2"]), periods=1,
                    samples_per_period=20)
    for k in _core.SimResult.SERIES:
        np.testing.assert_array_equal(a.series[k], b.series[k], err_msg=k)
    from robodolphin import canonical
    assert "generator" not in canonical.numbers_part(base)["gait"]


def test_config_cpg_run_and_bounds():
    """gait.generator = "cpg" through the configuration: a run from rest; bad drive values are one
    line naming the key and its range."""
    cfg = rd.load_config(overrides=['gait.generator="cpg"', "gait.cpg_amplitude=0.5"])
    r = rd.simulate(cfg, periods=1, samples_per_period=20)
    assert r.series["q"][0, 3:].tolist() == [0.0, 0.0, 0.0]
    for bad, name in (("gait.cpg_amplitude=11", "gait.cpg_amplitude"), ("gait.cpg_frequency_ratio=0", "gait.cpg_frequency_ratio"),
                      ("gait.cpg_coupling=-1", "gait.cpg_coupling"), ("gait.cpg_offset_deg=[100, 0, 0]", "gait.cpg_offset_deg"),
                      ('gait.cpg_start="moving"', "gait.cpg_start")):
        with pytest.raises(rd.ConfigError, match=name):
            rd.load_config(overrides=['gait.generator="cpg"', bad])
    with pytest.raises(rd.ConfigError, match="20 Hz"):
        rd.simulate(rd.load_config(overrides=['gait.generator="cpg"', "gait.cpg_frequency_ratio=10"]), periods=1)
    with pytest.raises(ValueError, match="cpg frequency"):
        _core.Cpg(rd.config.core_gait(rd.config.gait(rd.load_config())), frequency=25.0)


# The commands that run the fitted gait's steady cycle refuse a CPG drive whose locked cycle is not the
# fitted gait (one line naming gait.generator and the key, exit 2), and run as before at the default drive.
_CPG_DRIVE = ["--set", 'gait.generator="cpg"', "--set", "gait.cpg_frequency_ratio=1.2"]
_XH430 = str(Path(__file__).resolve().parents[1] / "configs" / "xh430_w350.toml")


@pytest.mark.parametrize("argv", [
    ["simulate", "--periods", "2"],
    ["sweep", "--k-amp", "1:1:1", "--psi-deg", "0:0:1"],
    ["optimize", "--k-amp", "1:1:1", "--psi-deg", "0:0:1"],
    ["feasibility", "--config", _XH430, "--k-amp", "1:1:1", "--psi-deg", "0:0:1"],
    ["report", "--quick"],
    ["gait"],
], ids=lambda a: a[0])
def test_cli_refuses_a_cpg_drive_it_would_not_honour(argv, tmp_path):
    p = run_cli([*argv, *_CPG_DRIVE, "--out", tmp_path / "out"])
    assert p.returncode == 2, p.stderr
    line = p.stderr.strip()
    assert "\n" not in line and f"robodolphin {argv[0]}: error:" in line
    assert 'gait.generator = "cpg"' in line and "gait.cpg_frequency_ratio = 1.2" in line and "rd.simulate" in line
    assert not (tmp_path / "out").exists() or not any((tmp_path / "out").iterdir())


def test_python_refuses_a_cpg_drive_it_would_not_honour():
    from robodolphin import actuators, optimize, point, report, study, sweep

    cfg = rd.load_config(overrides=['gait.generator="cpg"', "gait.cpg_offset_deg=[0, 0, 5]"])
    s = point.settings_from_config(cfg, "steady")
    xh = rd.load_config(_XH430, overrides=['gait.generator="cpg"', "gait.cpg_amplitude=0.8"])
    for call in (lambda: study.study_point(cfg, 1.0, 0.0, periods=2),
                 lambda: sweep.run_sweep(cfg, [(1.0, 0.0)], s, progress=False),
                 lambda: optimize.optimize(cfg, [], "steady", ((0.5, 1.5), (0.0, 90.0)), s),
                 lambda: actuators.feasibility_map(xh, [1.0], [0.0], 5.0),
                 lambda: report.run(cfg, "/nonexistent/never-written", quick=True, progress=False)):
        with pytest.raises(rd.ConfigError, match=r'gait\.generator = "cpg" with gait\.cpg_(offset_deg|amplitude)'):
            call()
    # A sweep that varies the drive is refused at its first such point, before any is computed.
    with pytest.raises(rd.ConfigError, match="gait.cpg_amplitude"):
        sweep.run_sweep(rd.load_config(overrides=['gait.generator="cpg"']), [(1.0, 0.0, 1.0), (1.0, 0.0, 0.9)], s,
                        keys=("gait.k_amp", "gait.psi_deg", "gait.cpg_amplitude"), progress=False)


def test_study_point_at_the_default_drive_is_the_fitted_gaits_and_says_what_it_did_not_run():
    """At the default drive the CPG's locked cycle is the fitted gait: robodolphin simulate's numbers are the
    fourier generator's bit for bit; from gait.cpg_start = "rest" it warns that its run from rest is not the CPG's."""
    from robodolphin import study

    a = study.study_point(rd.load_config(), 1.0, 0.0, periods=2, samples_per_period=20, cycle_samples=20)["summary"]
    b = study.study_point(rd.load_config(overrides=['gait.generator="cpg"', "gait.cpg_coupling=50"]), 1.0, 0.0,
                          periods=2, samples_per_period=20, cycle_samples=20)["summary"]
    assert b["steady_speed"] == a["steady_speed"] and b["steady_speed"] > 0.5
    assert b["warnings"][:-1] == a["warnings"] and "gait.cpg_start" in b["warnings"][-1]
    c = study.study_point(rd.load_config(overrides=['gait.generator="cpg"', 'gait.cpg_start="locked"']), 1.0, 0.0,
                          periods=2, samples_per_period=20, cycle_samples=20)["summary"]
    assert c["warnings"] == a["warnings"]
