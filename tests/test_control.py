"""Feedback control on the CPG (docs/model.md §19): the shipped loops track a step and settle within
their reported figures, the figures of a known response, the stepped loop against one continuous
run, the bounds, and the ``control`` command."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import robodolphin as rd
from robodolphin import _core, control
from robodolphin.cli import main


@pytest.fixture(scope="module")
def responses():
    cfg = rd.load_config()
    return {loop: control.step_response(cfg, loop) for loop in ("speed-frequency", "speed-amplitude", "depth",
                                                                  "head-pitch")}


@pytest.mark.parametrize("loop", ["speed-frequency", "speed-amplitude", "depth", "head-pitch"])
def test_loop_tracks_the_step_and_settles_within_its_figures(responses, loop):
    """Settling criterion: from t_step + settling_time to the end every measured value is within
    band x |step| of the new setpoint; the steady error (mean over the last 2 s) is inside that band
    too; the overshoot is the largest excursion past the setpoint, and the 10 % and 90 % crossings
    bracket the rise time."""
    r = responses[loop]
    f, s, st = r.figures, r.series, r.settings
    step = st["after"] - st["before"]
    assert f["settled"], f
    band = f["band"] * abs(step)
    after = s["t"] >= st["t_step"] + f["settling_time"]
    assert np.all(np.abs(s["measured"][after] - st["after"]) <= band + 1e-12)
    assert abs(f["steady_error"]) < band
    past = (s["measured"][s["t"] >= st["t_step"]] - st["after"]) / step
    assert f["overshoot"] == pytest.approx(max(0.0, 100 * past.max()), abs=1e-9)
    assert 0 < f["rise_time"] <= f["settling_time"] + 5.0
    # The loop did work: the output moved from its start.
    out = s[st["output"]] if st["output"] != "offset" else s["offset"][:, 0]
    assert np.ptp(out[s["t"] >= st["t_step"]]) > 0
    # Within its bounds.
    lim = (math.radians(st["u_min"]), math.radians(st["u_max"])) if st["output"] == "offset" else (st["u_min"],
                                                                                                   st["u_max"])
    assert np.all(out >= lim[0] - 1e-12) and np.all(out <= lim[1] + 1e-12)


def test_step_figures_of_a_first_order_response():
    """y = 1 - exp(-t/tau) after a unit step at 1 s: rise time tau ln 9, no overshoot, 5 % settling
    at tau ln 20 (to the sample spacing), steady error exp(-window-average) ~ 0."""
    tau, dt = 0.7, 1e-3
    t = np.arange(0, 15, dt)
    y = np.where(t < 1.0, 0.0, 1 - np.exp(-(t - 1.0) / tau))
    f = _core.step_figures(t, y, 0.0, 1.0, 1.0, 0.05, 2.0)
    assert f["rise_time"] == pytest.approx(tau * math.log(9), abs=2 * dt)
    assert f["overshoot"] == 0.0
    assert f["settling_time"] == pytest.approx(tau * math.log(20), abs=2 * dt)
    assert abs(f["steady_error"]) < 1e-6 and f["settled"]
    # A response that never enters the band has no settling time and says so.
    g = _core.step_figures(t, 0.5 * y, 0.0, 1.0, 1.0, 0.05, 2.0)
    assert not g["settled"] and math.isnan(g["settling_time"]) and math.isnan(g["rise_time"])


def test_stepped_loop_is_one_continuous_run():
    """With zero gains the drive never changes: the loop's chunks of control_dt, each a new run from
    the previous end state, give the one continuous CPG run's positions at the control instants (to
    the integrator's tolerance), and the measured speed is |r(t) - r(t - T)| / T of that run."""
    cfg = rd.load_config()
    shape = rd.config.core_gait(rd.config.gait(cfg))
    robot = rd.config_robot(cfg)
    f0 = shape.omega / (2 * math.pi)
    # Locked: a run from an exact rest starts the fluke on the lift branch and keeps it until its
    # first located switch, while a restart at a moving state picks the branch afresh; the CPG's
    # slow start from rest keeps the chain near rest (|alpha| near 90 deg on the lift branch) for
    # ~0.1 s, so chunks from there differ from one run at the 1e-6 m level.
    cpg = _core.Cpg(shape, f0, start="locked")
    dt, dur = 0.05, 3.0
    loop = _core.run_closed_loop(robot, cpg, "speed-frequency", 0.0, 0.0, 0.5, 5.0, 0.4, 0.5, 1.0, dt, dur)
    assert np.all(loop["frequency"] == f0)
    t = loop["t"]
    g = cpg.gait()
    one = _core.simulate(robot, g, periods=dur / g.period, sample_times=t[1:])
    np.testing.assert_allclose(loop["x"][1:], one.q[:, 0], atol=1e-7)
    np.testing.assert_allclose(loop["y"][1:], one.q[:, 1], atol=1e-7)
    T = 1 / f0
    k = int(np.searchsorted(t, 2.0))
    back = np.interp(t[k] - T, t, loop["x"]), np.interp(t[k] - T, t, loop["y"])
    speed = math.hypot(loop["x"][k] - back[0], loop["y"][k] - back[1]) / T
    assert loop["speed"][k] == pytest.approx(speed, rel=1e-12)


def test_cpg_drives_a_tracking_robot():
    """A servo-driven robot tracks the CPG: from its locked state the reference is the fitted gait
    (the same as a Fourier-gait tracking run's, to 1e-6 rad)."""
    cfg = rd.load_config(overrides=['actuator.model="position_servo"', "actuator.kp=200", "actuator.kd=2",
                                    "actuator.torque_limit=100", "actuator.speed_limit=100"])
    robot = rd.config_robot(cfg)
    shape = rd.config.core_gait(rd.config.gait(cfg))
    cpg = _core.Cpg(shape, shape.omega / (2 * math.pi), start="locked")
    a = _core.simulate(robot, cpg.gait(), periods=1, samples_per_period=40)
    b = _core.simulate(robot, shape, periods=1, samples_per_period=40)
    assert np.max(np.abs(a.theta_ref - b.theta_ref)) < 1e-6
    np.testing.assert_allclose(a.q, b.q, atol=1e-6)


@pytest.mark.parametrize("kw, match", [
    (dict(control_dt=5e-4), "control_dt must be in"),
    (dict(control_dt=0.2), "quarter of the CPG period"),
    (dict(duration=0.0), "duration must be in"),
    (dict(duration=10.0, t_step=12.0), "step time"),
    (dict(kp=-1.0), "kp must be in"),
    (dict(before=0.5, after=0.5), "must step"),
    (dict(after=11.0), "setpoint after"),
])
def test_bounds(kw, match):
    with pytest.raises(rd.ConfigError, match=match):
        control.step_response(rd.load_config(), "speed-frequency", **kw)


def test_control_command(tmp_path, capsys):
    """`robodolphin control` prints the figures with their units, writes the CSV, the figure and the
    summary; a bad control_dt is exit code 2 with one line naming it."""
    from robodolphin.cli import control as cli_control

    assert cli_control.LOOPS == control.LOOPS  # the parser's copy of the list
    out = tmp_path / "c"
    assert main(["control", "--loop", "head-pitch", "--duration", "30", "--out", str(out), "--json"]) == 0
    s = json.loads(capsys.readouterr().out)
    assert s["settled"] and s["setpoint_unit"] == "deg" and s["rise_time_s"] > 0
    assert (out / "step_response.csv").read_text().startswith("t (s),setpoint (deg),measured (deg)")
    assert (out / "step_response.png").stat().st_size > 0 and (out / "summary.json").exists()
    assert main(["control", "--control-dt", "0.0001"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "control_dt must be in [0.001, 1] s" in err[0]
