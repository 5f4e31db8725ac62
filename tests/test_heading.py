"""Heading control of a spatial robot (docs/model.md §19.4): the loop settles within its reported
figures, a mirrored step gives the mirrored response, zero gains are the open-loop run bit for bit,
the bias stays within its limit, a held bias turns at rd.turn's steady rate, and the bounds."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import robodolphin as rd
from robodolphin import _core, config as _config, control, heading
from robodolphin.cli import main
from robodolphin.turn import turn as steady_turn

# A short step response (the shipped gains, a shorter run and tighter bias limits, which the 45 deg step
# reaches: the figures of the default run are
# in docs/model.md §19.4).
RUN = dict(duration=14.0, t_step=1.0, window=1.0, u_min=-15.0, u_max=15.0)


@pytest.fixture(scope="module")
def plant():
    cfg, yaw = heading.heading_config(rd.load_config())
    robot = _config.robot(cfg)
    start = steady_turn(cfg, robot=robot, cycle_samples=8)
    return cfg, yaw, robot, start


@pytest.fixture(scope="module")
def steps(plant):
    cfg, _, robot, start = plant
    return {sign: control.heading_response(cfg, after=sign * 45.0, robot=robot, start=start, **RUN)
            for sign in (1, -1)}


def test_heading_loop_settles_within_its_figures(steps):
    """From t_step + settling_time to the end every measured heading is within band x |step| of the
    setpoint; the steady error is inside the band; the overshoot is the largest excursion past the
    setpoint; the bias stays within its limits; and the loop's steady state at zero error is a
    straight path: the bias command back near 0 and the turn rate near 0 at the end."""
    r = steps[1]
    f, s, st = r.figures, r.series, r.settings
    step = st["after"] - st["before"]
    assert f["settled"], f
    band = f["band"] * abs(step)
    after = s["t"] >= st["t_step"] + f["settling_time"]
    assert np.all(np.abs(s["measured"][after] - st["after"]) <= band + 1e-12)
    assert abs(f["steady_error"]) < band
    past = (s["measured"][s["t"] >= st["t_step"]] - st["after"]) / step
    assert f["overshoot"] == pytest.approx(max(0.0, 100 * past.max()), abs=1e-9)
    assert 0 < f["rise_time"] <= f["settling_time"]
    # The bias never leaves its limits (the samples' peak, 4 per control step, and the commands).
    assert st["bias_peak_deg"] <= st["u_max"] * (1 + 1e-12)
    assert np.all(np.abs(s["command"]) <= st["u_max"] * (1 + 1e-12))
    assert np.max(np.abs(s["bias"])) == pytest.approx(st["u_max"], rel=1e-12)  # a 45 deg step saturates it
    # At zero error the command is kp e ~ 0: the path straightens.
    assert abs(st["final_bias_deg"]) < 0.1 * st["u_max"]
    assert abs(st["final_turn_rate_deg_s"]) < 0.5


def test_mirrored_step_gives_the_mirrored_response(steps):
    """The straight start cycle is symmetric under the mirror z -> -z (the pitch gait swims in the
    vertical x-y plane) and a yaw bias b mirrors to -b, so the -45 deg step's heading is the +45 deg
    step's negated.  IEEE arithmetic is sign-symmetric, and on the machine this was written on the two
    runs mirror to the bit; the tolerance (1e-6 deg, far inside the integrator's) leaves room for a
    libm whose sin, cos or atan2 are not exactly odd in the last bit."""
    p, m = steps[1].series, steps[-1].series
    ok = np.isfinite(p["measured"])
    assert np.max(np.abs(p["measured"][ok] + m["measured"][ok])) < 1e-6
    assert np.max(np.abs(p["bias"] + m["bias"])) < 1e-6
    for k in ("rise_time", "settling_time", "overshoot"):
        assert steps[1].figures[k] == pytest.approx(steps[-1].figures[k], abs=1e-6)


def test_zero_gains_are_the_open_loop_run_bit_for_bit(plant):
    """With kp = ki = 0 (and b0 = 0) the bias schedule is exactly 0 and the observer only reads:
    the loop's run is the open-loop spatial run from the same state, step for step."""
    cfg, yaw, robot, start = plant
    gait = _config.core_gait(_config.gait(cfg))
    y0 = list(start["steady"].y0)
    dt, duration = 0.1, 3.0
    loop = _core.run_heading_loop(robot, gait, yaw, 0.0, 0.0, -0.3, 0.3, before=0.0, after=0.5, t_step=1.0,
                                  control_dt=dt, duration=duration, y0=y0)
    open_loop = _core.simulate(robot, gait, periods=round(duration / dt) * dt / gait.period, y0=y0,
                               samples_per_period=10)
    assert [v.hex() for v in loop["y_end"]] == [v.hex() for v in open_loop.y_end]
    assert loop["rhs_evals"] == open_loop.rhs_evals
    assert np.all(loop["bias"] == 0.0)


def test_held_bias_turns_at_the_steady_turn_rate(plant):
    """A bias held by the loop (b0 = 12 deg, kp = ki = kd = 0) on rd.turn's orbit for that bias: the heading of
    the mass centre's path turns by the orbit's dpsi per period.  control_dt = T/4 puts instants one
    period apart, where a relative periodic orbit's chord turns by dpsi exactly (to the shooting and
    integration tolerances: 1e-6 relative)."""
    cfg, yaw, robot, _ = plant
    bias = 12.0
    bcfg = json.loads(json.dumps(cfg))
    bcfg["gait"]["bias_deg"] = [bias if j == yaw else 0.0 for j in range(len(cfg["robot"]["joint_axes"]))]
    tr = steady_turn(bcfg, robot=robot, cycle_samples=8)
    assert tr["status"] in ("newton", "integration")
    T = 1.0 / cfg["wave"]["f"]
    r = control.heading_response(cfg, before=0.0, after=10.0, t_step=T, duration=4 * T + 1e-9, control_dt=T / 4,
                                 kp=0.0, ki=0.0, kd=0.0, b0=bias, window=T, start=tr, robot=robot)
    s = r.series
    rate = (s["measured"][-1] - s["measured"][-5]) / (s["t"][-1] - s["t"][-5])
    assert rate == pytest.approx(tr["turn_rate_deg_s"], rel=1e-6)
    assert np.all(s["bias"] == pytest.approx(bias, rel=1e-15))


@pytest.mark.parametrize("kw, match", [
    (dict(after=200.0), "setpoint after"),
    (dict(before=-90.0, after=100.0), "at most 180"),
    (dict(after=0.0), "must step"),
    (dict(kp=-1.0), "kp"),
    (dict(ki=float("nan")), "ki"),
    (dict(u_min=-70.0), "u_min"),
    (dict(u_min=5.0, u_max=1.0), "below u_max"),
    (dict(control_dt=0.01), "control_dt"),
    (dict(control_dt=2.0), "control_dt"),
    (dict(t_step=0.1), "step time"),
    (dict(duration=2000.0), "duration"),
])
def test_bounds(kw, match):
    with pytest.raises(rd.ConfigError, match=match):
        control.heading_response(None, **kw)


def test_heading_command(tmp_path, capsys):
    out = tmp_path / "h"
    rc = main(["control", "--loop", "heading", "--duration", "4", "--step-time", "1", "--after", "10",
               "--out", str(out)])
    assert rc == 0
    text = capsys.readouterr().out
    assert "heading step 0 -> 10 deg" in text and "yaw bias" in text
    summary = json.loads((out / "summary.json").read_text())
    assert summary["loop"] == "heading" and summary["setpoint_unit"] == "deg"
    header = (out / "step_response.csv").read_text().splitlines()[0]
    assert "measured (deg)" in header and "bias (deg)" in header and "com_x (m)" in header
    assert (out / "step_response.png").exists()
    assert main(["control", "--loop", "heading", "--kp", "-1"]) == 2
