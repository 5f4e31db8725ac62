"""Actuators and tracking runs (docs/model.md §16): each actuator's formula on its own, the ideal
actuator bit for bit, the servo's limit as its gains grow, the energy balance with motor losses,
limits never exceeded, the motor constants against the datasheet, steady states with actuator
states, the configuration's checks."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import robodolphin as rd
from robodolphin import _core, actuators, canonical

REPO = Path(__file__).resolve().parents[1]
XH430 = REPO / "configs" / "xh430_w350.toml"
STIFF = ["actuator.torque_limit=1e6", "actuator.speed_limit=1e4"]


def servo(kp: float, kd: float, *extra: str) -> dict:
    return rd.load_config(overrides=['actuator.model="position_servo"', f"actuator.kp={kp}", f"actuator.kd={kd}",
                                     *extra])


@pytest.fixture(scope="module")
def ideal_run():
    return rd.simulate(rd.load_config(), periods=2, samples_per_period=100)


def test_ideal_actuators_are_the_prescribed_mode_bit_for_bit(ideal_run):
    """actuator.model = "ideal" ignores every other actuator key: the run, the steady state and the
    configuration's identity (its hash) are those of the configuration without the section."""
    cfg = rd.load_config(overrides=["actuator.kp=123.0", "actuator.gear_ratio=[10, 20, 30]"])
    robot = rd.config_robot(cfg)
    assert not robot.tracking and robot.actuators == []
    r = rd.simulate(cfg, periods=2, samples_per_period=100)
    for k in _core.SimResult.SERIES:
        np.testing.assert_array_equal(r.series[k], ideal_run.series[k], err_msg=k)
    assert r.summary["torque_amplitude_from_rest"] == ideal_run.summary["torque_amplitude_from_rest"]
    assert "tracking" not in r.summary and "theta_ref" not in r.series
    gait = rd.config.core_gait(rd.config.gait(cfg))
    a, b = (_core.steady_state(rob, gait, max_newton=2, fallback_periods=4)
            for rob in (robot, rd.config_robot(rd.load_config())))
    assert a.tracking is None and a.status == b.status
    for f in ("mean_speed", "z", "residual", "jacobian", "torque_amplitude", "rhs_evals"):
        np.testing.assert_array_equal(a[f], b[f], err_msg=f)
    base = rd.load_config()
    assert "actuator" not in canonical.numbers_part(base)  # results stored before [actuator] resume
    # Only the later section goes: identities stored since the spatial core hold [flippers] emptied.
    assert canonical.numbers_part(base)["flippers"] == {}
    assert canonical.digest(canonical.numbers_part(base)) == canonical.digest(canonical.numbers_part(
        rd.load_config(overrides=['actuator.model="ideal"'])))
    tracked = canonical.numbers_part(servo(50.0, 1.0))["actuator"]
    assert tracked == {"model": "position_servo", "kp": [50.0] * 3, "kd": [1.0] * 3}


def test_position_servo_formula():
    """PD in cascade form: unclamped it is kp e + kd (w_ref - w); the clamps bound tau and w_cmd."""
    a = rd.config_robot(servo(40.0, 2.0, "actuator.torque_limit=1.5", "actuator.speed_limit=3.0")).actuators[1]
    assert a.name == "position_servo" and a.states == 0 and a.armature == 0.0 and not a.has_motor
    o = a.evaluate(0.10, 0.5, 0.12, 0.7)
    assert o["tau"] == pytest.approx(40.0 * 0.02 + 2.0 * 0.2, rel=1e-14) and o["limit"] == 0
    assert math.isnan(o["current"]) and o["electrical_power"] == 0.0
    o = a.evaluate(0.0, 0.0, 0.3, 0.0)  # 12 N m asked: the torque limit
    assert o["tau"] == 1.5 and o["limit"] & 1
    o = a.evaluate(0.0, 2.9, 0.5, 0.0)  # w_cmd = 10 rad/s asked: clamped at 3
    assert o["tau"] == pytest.approx(2.0 * (3.0 - 2.9), rel=1e-12) and o["limit"] == 2
    assert a.torque_bound(7.0) == 1.5


def test_dc_motor_formula_and_its_power_balance():
    """At random states: V I = I^2 R + friction and gear loss + tau w, every loss >= 0, the torque within
    the envelope at the supply voltage, and the winding's and gear's laws by hand."""
    cfg = rd.load_config(XH430, overrides=["actuator.motor_ki=30.0", "actuator.motor_kd=0.2"])
    a = rd.config_robot(cfg).actuators[0]
    p = cfg["actuator"]
    assert a.has_motor and a.states == 1
    assert a.armature == pytest.approx(p["gear_ratio"] ** 2 * p["rotor_inertia"], rel=1e-15)
    rng = np.random.default_rng(4)
    for _ in range(200):
        th, w, thr, wr, x = rng.normal(0, [0.3, 3.0, 0.3, 3.0, 2.0])
        o = a.evaluate(th, w, thr, wr, [x])
        assert o["electrical_power"] == pytest.approx(o["copper_loss"] + o["friction_loss"] + o["tau"] * w,
                                                      rel=1e-12, abs=1e-12)
        assert o["copper_loss"] >= 0 and o["friction_loss"] >= -1e-15
        assert abs(o["voltage"]) <= p["supply_voltage"] and abs(o["tau"]) <= a.torque_bound(w) * (1 + 1e-14)
        V = o["voltage"]
        wm = p["gear_ratio"] * w
        current = (V - p["torque_constant"] * wm) / p["resistance"]
        assert o["current"] == pytest.approx(current, rel=1e-12, abs=1e-15)
        cmd = p["motor_kp"] * (thr - th) + p["motor_kd"] * (wr - w) + x
        assert V == pytest.approx(max(-12.0, min(12.0, cmd)), rel=1e-14)
        assert o["xdot"][0] == pytest.approx(p["motor_ki"] * (thr - th) + (V - cmd) / 0.01, rel=1e-12, abs=1e-12)
        assert bool(o["limit"] & 1) == (abs(cmd) > 12.0)
        tau_in = p["torque_constant"] * current - p["viscous_friction"] * wm - p["coulomb_friction"] * math.tanh(wm)
        s = math.copysign(1.0, tau_in) * math.tanh(wm)
        assert o["tau"] == pytest.approx(p["gear_ratio"] * tau_in * p["gear_efficiency"] ** s, rel=1e-12)


def test_motor_constants_reproduce_the_datasheet():
    """The XH430-W350's constants, derived at 12 V, give the sheet's 11.1 V and 14.8 V stall torques and
    no-load speeds within 3 % (the sheet's own rounding is 2-4 %), and the example file holds them."""
    m = actuators.dc_motor_from_datasheet(gear_ratio=353.5, voltage=12.0, stall_torque=3.4, stall_current=1.3,
                                          no_load_speed_rpm=30.0, standby_current=0.040,
                                          coulomb_friction=0.1035, viscous_friction=0.0352)
    for volts, torque, rpm in ((11.1, 3.1, 27.0), (12.0, 3.4, 30.0), (14.8, 4.2, 37.0)):
        got = actuators.datasheet_point(m, volts)
        assert got["stall_torque"] == pytest.approx(torque, rel=0.03)
        assert got["no_load_speed_rpm"] == pytest.approx(rpm, rel=0.03)
    file = rd.load_config(XH430)["actuator"]
    for key, value in m.items():
        assert file[key] == pytest.approx(value, rel=1e-4), key
    assert file["motor_kp"] == pytest.approx(actuators.dynamixel_position_gain(900, 12.0), rel=1e-4)
    # The C++ motor at full voltage (a large error): the stall torque with the joint creeping forward
    # (1 % of the no-load speed), no torque at the no-load speed.
    a = rd.config_robot(rd.load_config(XH430)).actuators[0]
    w0 = 30.0 * 2 * math.pi / 60
    creep = a.evaluate(0.0, 0.01 * w0, 1.0, 0.0)
    assert creep["voltage"] == 12.0 and creep["tau"] == pytest.approx(0.99 * 3.4, rel=2e-3)
    assert a.evaluate(0.0, w0, 1.0, 0.0)["tau"] == pytest.approx(0.0, abs=1e-3)  # the file rounds K, eta
    with pytest.raises(ValueError, match="gear efficiency"):
        actuators.dc_motor_from_datasheet(gear_ratio=10, voltage=12, stall_torque=30, stall_current=1,
                                          no_load_speed_rpm=100)


def test_position_servo_converges_to_the_ideal_gait_as_the_gains_grow(ideal_run):
    """kp = 1e3, 1e4, 1e5 N m/rad (kd critical for a 2e-3 kg m^2 joint): the mean speed and the last
    period's torque amplitudes approach the ideal gait's as 1/kp (each decade ~10x), within 1e-4 at 1e5."""
    ref_v = ideal_run.summary["mean_speed"]
    ref_tau = np.array(ideal_run.summary["torque_amplitude_from_rest"])
    dv, dtau = [], []
    for kp in (1e3, 1e4, 1e5):
        r = rd.simulate(servo(kp, 2 * math.sqrt(kp * 2e-3), *STIFF), periods=2, samples_per_period=100)
        dv.append(abs(r.summary["mean_speed"] - ref_v) / abs(ref_v))
        dtau.append(np.max(np.abs(np.array(r.summary["torque_amplitude_from_rest"]) - ref_tau) / ref_tau))
    for errs in (dv, dtau):
        assert 5 < errs[0] / errs[1] < 20 and 5 < errs[1] / errs[2] < 20, errs
    assert dv[-1] < 1e-4 and dtau[-1] < 1e-4, (dv, dtau)


def test_energy_balance_with_motor_losses():
    """A tracking run with every loss on: electrical input = copper + friction and gear losses + joint
    work, and joint work + the loads' work = the change of kinetic energy (the rotors' reflected inertia
    included), within the integrator's tolerance."""
    cfg = rd.load_config(XH430, overrides=["actuator.motor_ki=200.0", "actuator.motor_kd=0.5",
                                           "actuator.motor_kp=150.0", "hydro.C_f=0.005"])
    r = rd.simulate(cfg, periods=2, samples_per_period=100, rtol=1e-10, atol=1e-12)
    E = r.energy
    assert E.shape == (r.t.size, 5) and np.all(E[0] == 0)
    assert min(E[-1, 0], E[-1, 1], E[-1, 2]) > 0.1  # every term matters
    motor = E[:, 0] - E[:, 1] - E[:, 2] - E[:, 3]
    chain = E[:, 3] + E[:, 4] - (r.kinetic_energy - r.kinetic_energy[0])
    assert np.abs(motor).max() < 1e-9 * E[-1, 0]
    assert np.abs(chain).max() < 1e-8 * E[-1, 0], np.abs(chain).max()
    np.testing.assert_allclose(r.electrical_power, r.copper_loss + r.friction_loss + r.power, rtol=0, atol=1e-12)
    # Without the rotors' inertia in the kinetic energy the balance is off by their energy.
    jr = cfg["actuator"]["rotor_inertia"] * cfg["actuator"]["gear_ratio"] ** 2
    w = r.u[:, 3:] - r.u[:, 2:-1]
    rotor = 0.5 * jr * (w**2).sum(axis=1)
    assert np.abs(chain + (rotor - rotor[0])).max() > 1e3 * np.abs(chain).max()


def test_saturated_actuators_never_exceed_their_limits():
    """A servo with torque limits below the gait's torques, a motor on a 4 V supply: every sample's torque
    within its limit (the motor's: its envelope at that joint rate), the voltage within the supply, and the
    limits active for a good part of the period."""
    r = rd.simulate(servo(200.0, 2.0, "actuator.torque_limit=[0.8, 0.5, 0.2]", "actuator.speed_limit=2.0"),
                    periods=2, samples_per_period=400)
    assert np.all(np.abs(r.tau) <= [0.8, 0.5, 0.2])
    t = r.summary["tracking"]
    assert min(t["limit_fraction"]) > 0.1 and max(t["speed_limit_fraction"]) > 0.5
    assert np.all(r.at_limit[r.t >= r.t[-1] - r.summary["period"]] < 4)
    cfg = rd.load_config(XH430, overrides=["actuator.supply_voltage=4.0", "actuator.motor_kp=300.0"])
    r = rd.simulate(cfg, periods=2, samples_per_period=400)
    robot = rd.config_robot(cfg)
    w = r.u[:, 3:] - r.u[:, 2:-1]
    bound = np.array([[a.torque_bound(x) for a, x in zip(robot.actuators, row)] for row in w])
    assert np.all(np.abs(r.voltage) <= 4.0) and np.all(np.abs(r.tau) <= bound * (1 + 1e-12))
    assert min(r.summary["tracking"]["limit_fraction"]) > 0.5


def test_steady_state_with_actuator_states():
    """Shooting on the tracking state (q, u and the PI controller's states, less x and y): converged, and one
    period from its z returns to z, with the cycle's speed and tracking figures."""
    cfg = rd.load_config(XH430, overrides=["actuator.motor_ki=100.0"])
    robot = rd.config_robot(cfg)
    assert robot.steady_size == 2 * 6 - 2 + 3
    gait = rd.config.core_gait(rd.config.gait(cfg))
    st = _core.steady_state(robot, gait)
    assert st.status in ("newton", "integration") and len(st.z) == 13, st.message
    one = rd.simulate(cfg, periods=1, y0=[0.0, 0.0, *st.z], rtol=1e-10, atol=1e-12, samples_per_period=200)
    np.testing.assert_allclose(one.summary["y_end"][2:15], st.z, atol=1e-7)
    assert one.summary["mean_speed"] == pytest.approx(st.mean_speed, rel=1e-6)
    t = st.tracking
    assert t.mean_electrical_power == pytest.approx(one.summary["tracking"]["mean_electrical_power"], rel=1e-4)
    assert t.rms_error == pytest.approx(one.summary["tracking"]["rms_error"], rel=1e-4)
    with pytest.raises(ValueError, match="13 entries of the tracking state"):
        _core.steady_state(robot, gait, guess=[0.0] * 4)
    # A run on the steady cycle (animate --steady, the report's cycle) starts from the whole z.
    from robodolphin import study

    point = {"cycle": one, "robot": robot, "gait": rd.config.gait(cfg), "steady_z": list(st.z)}
    again = study.steady_run(cfg, point, 1.0, samples_per_period=20)
    assert again.summary["y_end"] == pytest.approx(one.summary["y_end"], rel=1e-5, abs=1e-6)


def test_tracking_figures_by_hand():
    """RMS and peak error, phase lag and the limit fraction of the last period, from the series."""
    r = rd.simulate(rd.load_config(XH430), periods=2, samples_per_period=400)
    t = r.summary["tracking"]
    last = r.t >= r.t[-1] - r.summary["period"] * (1 + 1e-9)
    e = (r.q[:, 3:] - r.theta_ref)[last]
    tt = r.t[last]
    e2 = e**2
    trapezoid = (0.5 * (e2[1:] + e2[:-1]) * np.diff(tt)[:, None]).sum(axis=0) / (tt[-1] - tt[0])
    np.testing.assert_allclose(t["rms_error"], np.sqrt(trapezoid), rtol=1e-12)
    np.testing.assert_allclose(t["peak_error"], np.abs(e).max(axis=0), rtol=1e-12)
    w = 2 * np.pi / r.summary["period"]
    weights = np.r_[0.5, np.ones(tt.size - 2), 0.5]

    def phase(x):  # of the fundamental, by the trapezoid rule: x ~ c cos(w t - phase)
        return np.angle(np.sum(weights[:, None] * x * np.exp(-1j * w * tt[:, None]), axis=0))

    lag = phase(r.theta_ref[last]) - phase(r.q[last, 3:])
    np.testing.assert_allclose(t["phase_lag"], (lag + np.pi) % (2 * np.pi) - np.pi, atol=1e-12)
    assert 0.3 < min(t["phase_lag"]) and max(t["phase_lag"]) < 1.5  # the default gain lags by 20-90 deg
    assert t["peak_current"] == pytest.approx(np.abs(r.current[last]).max(axis=0).tolist(), rel=1e-12)
    fig = actuators.tracking_figure(r)  # what `simulate --out` draws: each joint and its reference, degrees
    lines = fig.axes[0].get_lines()
    np.testing.assert_array_equal(lines[1].get_ydata(), np.degrees(r.q[:, 3]))
    np.testing.assert_array_equal(lines[0].get_ydata(), np.degrees(r.theta_ref[:, 0]))
    with pytest.raises(ValueError, match="needs a tracking run"):
        actuators.tracking_figure(rd.simulate(rd.load_config(), periods=1))


@pytest.mark.parametrize("override, match", [
    ("actuator.kp=-1.0", r"actuator\.kp must be in \(0, 1000000000\] N m/rad, got -1"),
    ("actuator.gear_efficiency=1.5", r"actuator\.gear_efficiency must be in \(0, 1\]"),
    ("actuator.kd=[1.0, 2.0]", r"actuator\.kd must have one entry per joint \(or one number for all\): robot\.mass gives 4 links"),
    ('actuator.model="hydraulic"', r'actuator\.model must be one of "ideal", "position_servo", "dc_motor", got'),
])
def test_bad_actuator_values_name_the_key(override, match):
    with pytest.raises(rd.ConfigError, match=match):
        rd.config_robot(rd.load_config(overrides=['actuator.model="position_servo"', override]))


def test_actuators_drive_the_planar_chain_only():
    with pytest.raises(rd.ConfigError, match=r'actuator\.model must be "ideal" with robot\.joint_axes'):
        rd.config_robot(rd.load_config(overrides=['actuator.model="position_servo"',
                                                  'robot.joint_axes=["pitch", "yaw", "pitch"]']))


def test_a_torque_table_and_actuators_exclude_each_other():
    with pytest.raises(ValueError, match="exclude each other"):
        rd.simulate(servo(10.0, 1.0), periods=1, torques=([0.0, 1.0], np.zeros((2, 3))))
    with pytest.raises(ValueError, match="y0 must have 12 or 17 entries"):
        rd.simulate(servo(10.0, 1.0), periods=1, y0=[0.0] * 6)


def test_simulate_reports_the_steady_cycles_tracking_against_the_ideal_gait():
    """`robodolphin simulate` with the example servo: the steady cycle's tracking table (degrees, A, W),
    its speed against the ideal gait's steady speed, the electrical cost of transport beside the
    mechanical one; the figures agree with an independent steady solve started from rest."""
    from helpers import run_json

    s = run_json(["simulate", "--config", XH430, "--periods", "2"])
    t = s["tracking"]
    cfg = rd.load_config(XH430)
    gait = rd.config.core_gait(rd.config.gait(cfg))
    ideal = _core.steady_state(rd.config_robot(actuators.ideal_config(cfg)), gait)
    st = _core.steady_state(rd.config_robot(cfg), gait)  # from rest, not from the run's end
    assert t["ideal_speed"] == ideal.mean_speed and t["steady_speed"] == s["steady_speed"]
    assert t["steady_speed"] == pytest.approx(st.mean_speed, rel=1e-6)
    assert t["speed_ratio"] == pytest.approx(st.mean_speed / ideal.mean_speed, rel=1e-6)
    assert t["rms_error_deg"] == pytest.approx(np.degrees(st.tracking.rms_error).tolist(), rel=1e-4)
    assert t["phase_lag_deg"] == pytest.approx(np.degrees(st.tracking.phase_lag).tolist(), rel=1e-4)
    mass = rd.config_robot(cfg).total_mass
    assert t["electrical_cost_of_transport"] == pytest.approx(
        t["mean_electrical_power_w"] / (mass * 9.81 * st.mean_speed), rel=1e-3)
    assert t["mean_electrical_power_w"] > t["mean_joint_power_w"] > 0
    text = "\n".join(actuators.tracking_lines(t))  # what the command prints (built for --json too)
    assert f"{t['rms_error_deg'][0]:11.3f}" in text and "against the ideal gait's" in text


def test_feasibility_map_marks_where_the_servo_tracks(tmp_path, capsys):
    """`robodolphin feasibility` over two fluke amplitudes: feasible exactly where the worst joint's
    peak error is within the bound (here one point of two), the ideal speeds those of the prescribed
    gait, the map written; bad arguments exit 2 naming the option."""
    from helpers import is_png, run_json
    from robodolphin import gridded

    out = tmp_path / "feas"
    args = ["feasibility", "--config", XH430, "--set", "actuator.motor_kp=400.0", "--k-amp", "0.4:1.2:2",
            "--psi-deg", "0", "--max-error-deg", "3", "--jobs", "2"]
    s = run_json([*args, "--out", out])
    ds = gridded.read_netcdf(out / "feasibility.nc")
    err = ds["peak_error_deg"].values
    assert ds["feasible"].values.tolist() == (err <= 3.0).tolist() == [[True], [False]], err
    assert s["feasible"] == 1 and s["best_feasible"]["k_amp"] == 0.4 and is_png(out / "feasibility.png")
    cfg = rd.load_config(XH430)
    ideal = _core.steady_state(rd.config_robot(actuators.ideal_config(cfg)),
                               rd.config.core_gait(rd.config.gait(cfg, 1.2, 0.0)))
    assert ds["ideal_speed"].values[1, 0] == pytest.approx(ideal.mean_speed, rel=1e-6)
    from robodolphin import cli

    for bad, match in ((["--max-error-deg", "-1"], "--max-error-deg must be in"),
                       (["--jobs", "0"], "--jobs must be in"),
                       (["--set", 'actuator.model="ideal"'], "feasibility needs actuators")):
        assert cli.main([*map(str, args), *bad]) == 2
        err = capsys.readouterr().err
        assert match in err and "Traceback" not in err, err
