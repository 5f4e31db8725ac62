"""Transient maneuvers (issue #20 item 3; docs/model.md §15.12): C-turns and dives from straight steady
swimming, the steering inputs ramped inside the core's right-hand side.

* the ramp: s(x) = 10x^3 - 15x^4 + 6x^5 and its derivatives (C2), and a run with a ramp of zero
  change is bit for bit the run without one;
* mirrored inputs give a mirrored maneuver: heading(t) opposite, radius and speed equal (1e-9);
* zero steering keeps the heading at 0;
* after the transient the maneuver's turn rate approaches the steady turn solver's (rd.turn) for the
  same inputs: on a relative periodic orbit the mean path's heading change per whole period is
  exactly the solver's dpsi, and the transient decays as the largest Floquet multiplier's power;
* a dive with the opposite flipper sign gives the opposite depth change;
* bad inputs: one line naming the input and its range (ValueError; CLI exit code 2).

Every comparison is between two computations made in this process (no recorded numbers).
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import robodolphin as rd
from robodolphin import _core, config, robots
from robodolphin.maneuver import input_ramp, maneuver, steering_config, window_mean
from helpers import run_ok, run_cli

AXES = ("pitch", "yaw", "pitch")
# Flippers damp the sway-roll mode (tests/test_spatial_turn.py): the turn's largest Floquet multiplier
# is about 0.92, so a transient decays within tens of periods.
FLIPPERS = ["flippers.enabled=true"]


def spatial_cfg(overrides=()):
    cfg = robots.config_like(None, len(AXES) + 1, axes=AXES)
    config.apply_overrides(cfg, FLIPPERS + list(overrides))
    config.validate(cfg)
    return cfg


@pytest.fixture(scope="module")
def cfg():
    return spatial_cfg()


@pytest.fixture(scope="module")
def robot(cfg):
    return rd.config_robot(cfg)


@pytest.fixture(scope="module")
def period(cfg):
    return 1.0 / cfg["wave"]["f"]


def test_the_ramp_is_the_quintic_smootherstep_and_c2():
    r = _core.InputRamp(1.0, 0.5, [0.0, 0.1, 0.0])
    for t, x in ((0.9, 0.0), (1.0, 0.0), (1.2, 0.4), (1.25, 0.5), (1.5, 1.0), (2.0, 1.0)):
        s, sd, sdd = r.blend(t)
        assert s == pytest.approx(10 * x**3 - 15 * x**4 + 6 * x**5, abs=1e-15)
        assert sd == pytest.approx(30 * x**2 * (1 - x) ** 2 / 0.5, abs=1e-12)
        assert sdd == pytest.approx(60 * x * (1 - x) * (1 - 2 * x) / 0.25, abs=1e-12)
    h = 1e-6  # the derivatives are those of s (central differences)
    for t in (1.1, 1.3, 1.45):
        assert r.blend(t)[1] == pytest.approx((r.value(t + h) - r.value(t - h)) / (2 * h), rel=1e-6)
        assert r.blend(t)[2] == pytest.approx((r.blend(t + h)[1] - r.blend(t - h)[1]) / (2 * h), rel=1e-5)
    # continuous with its two derivatives at both ends (C2): s'' is 0 there
    for t in (1.0, 1.5):
        assert r.blend(t - 1e-12)[2] == pytest.approx(0.0, abs=1e-9) and r.blend(t + 1e-12)[2] == pytest.approx(0.0, abs=1e-9)


def test_a_ramp_of_no_change_is_bit_identical_to_no_ramp(cfg, robot, period):
    """The ramp only adds: with zero bias and flipper changes the run is the run without a ramp, bit for bit."""
    g = config.core_gait(config.gait(cfg))
    plain = _core.simulate(robot, g, periods=3, samples_per_period=10)
    zero = _core.simulate(robot, g, periods=3, samples_per_period=10,
                          ramp=_core.InputRamp(period, 0.5 * period, [0.0, 0.0, 0.0], [0.0, 0.0]))
    assert np.array_equal(plain.q, zero.q) and np.array_equal(plain.tau, zero.tau)
    assert plain.rhs_evals == zero.rhs_evals


def test_the_ramp_moves_the_joint_bias_continuously(cfg, robot, period):
    """theta_3 (the yaw joint) follows its gait plus bias s(t): 0 before, the whole change after."""
    g = config.core_gait(config.gait(cfg))
    b = math.radians(12.0)
    ramp = _core.InputRamp(period, period, [0.0, b, 0.0])
    ts = np.linspace(0, 3 * period, 61)
    run = _core.simulate(robot, g, periods=3, sample_times=ts.tolist(), ramp=ramp)
    plain = _core.simulate(robot, g, periods=3, sample_times=ts.tolist())
    yaw = np.asarray(run.q)[:, 8] - np.asarray(plain.q)[:, 8]  # the gait's yaw profile is the same in both
    np.testing.assert_allclose(yaw, [b * ramp.value(t) for t in ts], atol=1e-14)


@pytest.mark.parametrize("to", [{"gait.bias_deg[1]": 9.0},
                                {"flippers.starboard_deg[0]": 4.0, "flippers.port_deg[0]": -2.0},
                                {"hydro.volume[0]": 0.0006}], ids=["bias", "flippers", "volume"])
def test_after_the_ramp_the_run_is_the_maneuver_configurations(period, to):
    """Once s = 1 the ramped right-hand side is the maneuver configuration's own: continued from one state,
    the ramped run and a run of the maneuver's robot and gait (no ramp) agree to round-off (1e-9)."""
    cfg = spatial_cfg()
    cfg_to = steering_config(cfg, to)
    robot, robot_to = rd.config_robot(cfg), rd.config_robot(cfg_to)
    g, g_to = config.core_gait(config.gait(cfg)), config.core_gait(config.gait(cfg_to))
    ramp = input_ramp(cfg, cfg_to, 0.2 * period, 0.5 * period, robot.links - 1)
    first = _core.simulate(robot, g, periods=1, samples_per_period=4, ramp=ramp)
    y1 = list(first.y_end)
    a = _core.simulate(robot, g, periods=2, samples_per_period=10, t0=period, y0=y1, ramp=ramp)
    b = _core.simulate(robot_to, g_to, periods=2, samples_per_period=10, t0=period, y0=y1)
    np.testing.assert_allclose(np.asarray(a.q), np.asarray(b.q), rtol=0, atol=1e-9)
    np.testing.assert_allclose(np.asarray(a.tau), np.asarray(b.tau), rtol=0, atol=1e-9)
    plain = _core.simulate(robot, g, periods=2, samples_per_period=10, t0=period, y0=y1)
    assert np.abs(np.asarray(plain.q) - np.asarray(b.q)).max() > 1e-6  # the inputs did change the motion


def test_more_buoyancy_in_the_head_makes_it_rise(cfg, robot, period):
    v0 = cfg["robot"]["mass"][0] / cfg["hydro"]["rho"]
    m = maneuver(cfg, {"hydro.volume[0]": 1.05 * v0}, t_switch=period, t_ramp=0.5 * period, after=4 * period,
                 robot=robot, samples_per_period=20)
    s = m["summary"]
    assert s["buoyancy_change_n"][0] == pytest.approx(0.05 * cfg["robot"]["mass"][0] * cfg["hydro"]["g"], rel=1e-12)
    assert s["buoyancy_change_n"][1:] == [0.0] * (robot.links - 1)
    assert s["depth_change_final_m"] < 0 and s["path_pitch_final_deg"] > 0


@pytest.fixture(scope="module")
def c_turns(robot, period):
    # Two adaptive runs whose steps may round apart: at rtol 1e-10 they mirror to ~1e-10 of what they
    # turned (at the default 1e-8, to ~2e-9), far inside the test's 1e-9.
    cfg = spatial_cfg(["sim.rtol=1e-10", "sim.atol=1e-12"])
    common = dict(t_switch=period, t_ramp=0.5 * period, after=6 * period, robot=robot, samples_per_period=40)
    return {b: maneuver(cfg, {"gait.bias_deg[1]": b}, **common) for b in (15.0, -15.0)}


def test_mirrored_inputs_give_a_mirrored_maneuver(c_turns):
    a, b = c_turns[15.0], c_turns[-15.0]
    sa, sb = a["series"], b["series"]
    ok = np.isfinite(sa["heading_change_deg"])
    h = sa["heading_change_deg"][ok]
    assert np.abs(h).max() > 1  # it turns
    rel = 1e-9
    assert np.abs(h + sb["heading_change_deg"][ok]).max() <= rel * np.abs(h).max()
    scale = np.abs(sa["com_x_m"]).max()  # positions: to ~1e-9 of the distance swum
    assert np.abs(sa["com_z_m"] + sb["com_z_m"]).max() <= rel * scale
    assert np.abs(sa["com_x_m"] - sb["com_x_m"]).max() <= rel * scale
    ka, kb = 1 / sa["path_radius_m"][ok], 1 / sb["path_radius_m"][ok]  # curvature: R is inf where the rate turns
    assert np.abs(ka - kb).max() <= rel * ka.max()
    np.testing.assert_allclose(sa["path_speed_m_s"][ok], sb["path_speed_m_s"][ok], rtol=rel)
    for key in ("min_radius_m", "speed_min_m_s", "speed_final_m_s"):
        assert a["summary"][key] == pytest.approx(b["summary"][key], rel=rel)
    assert a["summary"]["speed_lost_m_s"] == pytest.approx(b["summary"]["speed_lost_m_s"],
                                                           abs=rel * a["summary"]["speed_before_m_s"])
    assert a["summary"]["late_turn_rate_deg_s"] == pytest.approx(-b["summary"]["late_turn_rate_deg_s"], rel=rel)
    # a positive yaw bias turns to starboard (docs/spatial.md): a negative heading change, after the mean
    # path's first drift to port (the bent body's recoil) and with the head yawed to starboard at once
    assert a["summary"]["heading_change_final_deg"] < 0 and a["summary"]["head_heading_change_final_deg"] < 0


def test_the_summary_reports_what_was_not_reached(c_turns):
    s = c_turns[15.0]["summary"]
    assert math.isnan(s["time_to_180_deg_s"]) or s["time_to_180_deg_s"] > 0
    if math.isnan(s["time_to_180_deg_s"]):
        assert any("did not turn 180 deg" in w and "reached" in w for w in s["warnings"])
    assert s["speed_min_m_s"] < s["speed_before_m_s"] and s["speed_lost_percent"] > 0
    assert s["min_radius_m"] > 0 and s["min_radius_body_lengths"] == pytest.approx(s["min_radius_m"] / s["body_length_m"])


def test_zero_steering_keeps_the_heading(cfg, robot, period):
    r = maneuver(cfg, {"gait.bias_deg[1]": 0.0}, t_switch=period, t_ramp=0.5 * period, after=3 * period,
                 robot=robot, samples_per_period=20)
    h = r["series"]["heading_change_deg"]
    assert np.nanmax(np.abs(h)) < 1e-6
    assert np.nanmax(np.abs(r["series"]["com_z_m"])) < 1e-9
    s = r["summary"]
    assert math.isnan(s["time_to_90_deg_s"]) and any("did not turn 90 deg" in w for w in s["warnings"])
    # on the straight steady cycle the mean path's speed is the solver's path speed
    assert s["speed_final_m_s"] == pytest.approx(s["speed_before_m_s"], rel=1e-5)


def test_the_late_turn_rate_approaches_the_steady_turn_solvers(cfg, robot, period):
    """On the relative periodic orbit the mean path's heading change over whole periods is the solver's
    dpsi per period.  The maneuver starts off that orbit; its distance decays as rho^n (rho the largest
    Floquet multiplier, about 0.925 here: measured 2.6e-2, 1.3e-3, 6e-5, 1.3e-6 at 20, 60, 100, 150
    periods after the ramp), so from 60 periods to 120 the late rate's error falls by about rho^60 ~ 0.01:
    the test asks that it falls by 20 times and ends within 1e-4 of the solver's."""
    to = {"gait.bias_deg[1]": 8.0}
    steady = rd.turn(config.apply_overrides(spatial_cfg(), ["gait.bias_deg=[0.0, 8.0, 0.0]"]), cycle_samples=8)
    assert steady["status"] == "newton"
    errs = []
    for n in (60, 120):
        m = maneuver(cfg, to, t_switch=period, t_ramp=period, after=n * period, robot=robot, samples_per_period=20)
        errs.append(abs(m["summary"]["late_turn_rate_deg_s"] / steady["turn_rate_deg_s"] - 1))
    assert errs[1] < 1e-4 and errs[1] < 0.05 * errs[0], errs


def test_a_dive_and_its_opposite(period):
    cfg = spatial_cfg()
    robot = rd.config_robot(cfg)
    out = {}
    for d in (6.0, -6.0):
        m = maneuver(cfg, {"flippers.starboard_deg[0]": d, "flippers.port_deg[0]": d}, t_switch=period,
                     t_ramp=0.5 * period, after=4 * period, robot=robot, samples_per_period=20)
        out[d] = m["summary"]
        assert np.nanmax(np.abs(m["series"]["heading_change_deg"])) < 1e-6  # symmetric flippers: no turn
    # leading edge up (+) pitches the nose up: the robot climbs (negative depth change, positive path pitch)
    assert out[6.0]["depth_change_final_m"] < 0 < out[-6.0]["depth_change_final_m"]
    assert out[6.0]["path_pitch_final_deg"] > 0 > out[-6.0]["path_pitch_final_deg"]


def test_window_mean_is_exact_on_a_sinusoid():
    """A one-period trapezoidal mean removes every harmonic of the period: a line plus a stroke's wiggle."""
    spp = 20
    t = np.linspace(0, 5, 5 * spp + 1)
    x = 0.3 * t + 0.1 * np.sin(2 * np.pi * t) + 0.05 * np.cos(6 * np.pi * t)
    np.testing.assert_allclose(window_mean(x, spp), 0.3 * t[spp // 2: spp // 2 + x.size - spp], atol=1e-14)


@pytest.mark.parametrize("kwargs, match", [
    (dict(t_switch=-1.0), r"t_switch must be in \[0, "),
    (dict(t_switch=math.nan), "t_switch must be a finite number"),
    (dict(t_ramp=0.0), r"t_ramp must be in \(0, "),
    (dict(t_ramp=1e6), r"t_ramp must be in \(0, "),
    (dict(after=0.1), r"after must be in \["),
    (dict(samples_per_period=7), "samples_per_period must be an even integer"),
    (dict(late_periods=0), r"late_periods must be an integer in \[1, 50\]"),
    (dict(to={"hydro.C_D": 1.0}), "is not a steering key"),
    (dict(to={"gait.bias_deg[1]": 1e3}), r"gait.bias_deg\[1\] must be in"),
    (dict(to={"gait.bias_deg[1]": math.inf}), "must be a finite number"),
    (dict(to={"gait.bias_deg[7]": 1.0}), "gait.bias_deg"),
    (dict(to={"hydro.volume[0]": -1.0}), "hydro.volume"),
])
def test_bad_inputs_are_named(cfg, kwargs, match):
    with pytest.raises(ValueError, match=match):
        maneuver(cfg, **kwargs)


def test_flipper_keys_need_the_flippers_and_a_planar_robot_is_refused():
    cfg = robots.config_like(None, 4, axes=AXES)
    with pytest.raises(ValueError, match="flippers.enabled"):
        maneuver(cfg, {"flippers.port_deg[0]": 5.0})
    with pytest.raises(ValueError, match="spatial robot"):
        maneuver(rd.load_config(), {"gait.bias_deg[1]": 5.0})
    with pytest.raises(ValueError, match="spatial chain"):
        _core.simulate(rd.config_robot(rd.load_config()), config.core_gait(config.gait(rd.load_config())),
                       periods=1, ramp=_core.InputRamp(0.0, 0.1, [0.0, 0.1, 0.0]))


def test_cli_maneuver_writes_its_files(tmp_path, cfg):
    path = tmp_path / "yaw.toml"
    run_ok(["init", "--links", "4", "--like", "paper", "--axes", ",".join(AXES), "--out", str(path)])
    out = tmp_path / "m"
    p = run_ok(["maneuver", "--config", str(path), "--set", "flippers.enabled=true", "--to", "gait.bias_deg[1]=10",
                "--t-switch", "0.5", "--t-ramp", "0.2", "--after", "2", "--samples-per-period", "20", "--out", str(out),
                "--json"])
    s = json.loads(p.stdout)
    assert s["to"] == {"gait.bias_deg[1]": 10.0} and s["head_heading_change_final_deg"] < 0
    for name in ("summary.json", "maneuver.csv", "maneuver_path.png", "maneuver.png"):
        assert (out / name).is_file(), name
    header = (out / "maneuver.csv").read_text().splitlines()[0].split(",")
    assert header[0] == "t_s" and "heading_change_deg" in header and "path_radius_m" in header


@pytest.mark.parametrize("argv, match", [
    (["--to", "gait.bias_deg[1]"], "must be KEY=VALUE"),
    (["--to", "gait.bias_deg[1]=x"], "is not a number"),
    (["--t-ramp", "0"], "t_ramp must be in"),
])
def test_cli_bad_inputs_exit_2(tmp_path, argv, match):
    path = tmp_path / "yaw.toml"
    run_ok(["init", "--links", "4", "--like", "paper", "--axes", ",".join(AXES), "--out", str(path)])
    p = run_cli(["maneuver", "--config", str(path), *argv])
    assert p.returncode == 2, p.stderr
    assert match in p.stderr and len(p.stderr.strip().splitlines()) == 1


def test_the_figures_return_a_figure_and_use_the_given_axes(c_turns):
    from matplotlib.figure import Figure

    from robodolphin import figures

    m = c_turns[15.0]
    fig = figures.maneuver_path(m)
    assert isinstance(fig, Figure) and fig.axes[0].collections
    host = figures.new_figure()
    ax = host.add_subplot(111)
    assert figures.maneuver_path(m, ax=ax, t_max=1.0) is host and ax.collections
    fig = figures.maneuver_lines(m)
    assert isinstance(fig, Figure) and len(fig.axes) == 3
    host = figures.new_figure()
    axes = host.subplots(3, 1)
    assert figures.maneuver_lines(m, ax=axes) is host and all(a.lines for a in axes)
