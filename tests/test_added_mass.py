"""The optional added mass (docs/model.md §5.5) in the simulator: energy balance with the fluid's
kinetic energy, conservation of the generalized momenta in a vacuum, and the rigid chain unchanged
bit for bit when it is off.  (The generated terms against SymPy, the mechanics' own kinematics and
the single accelerated link are in tests/test_derivation.py.)"""

from __future__ import annotations

import math

import numpy as np
import pytest

import robodolphin as rd
from robodolphin import _core
from helpers import energy_balance_residual

VACUUM = ["hydro.head_drag=false", "hydro.tail_drag=false", "hydro.fluke_force=false", "hydro.buoyancy=false"]
THREE_LINKS = [
    "robot.mass=[7.23, 0.169, 0.4845]", "robot.length=[0.36, 0.20, 0.12]",
    "robot.inertia=[8.9652e-2, 6.5e-4, 1.45e-3]", "robot.area=[6.72e-2, 8.51e-3, 3.24e-2]",
    "robot.mass_centre=[0.5, 0.5, 0.25]", "robot.hydro_centre=[0.5, 0.5, 0.25]", "hydro.C_N=[0.5, 1.28, 1.28]",
]


def _rigid(robot):
    """The same robot with no hydro.C_a at all (its declared default, 0: the added-mass load is not
    active): the rigid chain's code path, which never calls the added-mass terms."""
    old, params = robot.params, _core.ParamSet()
    for key in old.keys():
        value = old[key]
        if key == "hydro.C_a":
            continue
        if isinstance(value, bool):
            params.set_flag(key, value)
        elif isinstance(value, str):
            params.set_choice(key, value)
        elif isinstance(value, list):
            params.set_list(key, value)
        else:
            params.set_number(key, value)
    return _core.Robot(robot.robot, params)


def _figures(cfg, robot, periods, integrator="dopri5"):
    """What a run's numbers are: the mean speed from rest, the end state and the torque amplitudes."""
    r = rd.simulate(cfg, robot=robot, periods=periods, integrator=integrator)
    return [r.summary["mean_speed"], *r.summary["y_end"], *r.summary["torque_amplitude_from_rest"]]


def test_without_added_mass_the_rigid_chain_is_unchanged_bit_for_bit():
    """hydro.C_a = 0 (one number, or one per link) gives the rigid chain's numbers bit for bit, and
    so does a vanishing C_a = 1e-300, which runs the added-mass terms: each of them is at most about
    1e-298 in size, below half an ulp of what it is added to, so the sums round back to the rigid
    chain's (the terms must vanish with C_a; an O(1) term that does not would show at once).

    Both sides are computed in this process: bit-for-bit equality against numbers recorded on another
    machine does not hold across CPUs (glibc's libm takes other code paths, and the located stall
    events amplify a last-bit difference to about 1e-9; README, "Reproducibility").  The rigid chain's
    own equations are checked against the independent NumPy implementation in test_numpy_reference.py.
    """
    cfg = rd.load_config(overrides=["hydro.C_a=0.0"])
    robot = rd.config_robot(cfg)
    assert "added_mass" not in robot.active_loads and robot.model_parameter("ma") == [0.0] * 4
    rigid = _rigid(robot)
    assert list(rigid.p) == list(robot.p) and "added_mass" not in rigid.active_loads
    per_link = rd.config_robot(rd.load_config(overrides=["hydro.C_a=[0, 0, 0, 0]"]))
    tiny_cfg = rd.load_config(overrides=["hydro.C_a=1e-300"])
    tiny = rd.config_robot(tiny_cfg)
    assert "added_mass" in tiny.active_loads and 0.0 < max(tiny.model_parameter("ma")) < 1e-295
    # 10 periods from rest cross the stall switch many times (the amplifier of any difference).
    ref = _figures(cfg, rigid, 10)
    assert _figures(cfg, robot, 10) == ref
    assert _figures(cfg, per_link, 10) == ref
    assert _figures(tiny_cfg, tiny, 10) == ref
    g = rd.config.core_gait(rd.config_gait(cfg))
    steady = [_core.steady_state(r, g) for r in (rigid, robot, tiny)]
    assert steady[0]["status"] in ("newton", "integration")
    for st in steady[1:]:
        assert st["mean_speed"] == steady[0]["mean_speed"] and st["torque_amplitude"] == steady[0]["torque_amplitude"]
    cfg3 = rd.load_config(overrides=[*THREE_LINKS, "hydro.C_a=0.0"])
    robot3 = rd.config_robot(cfg3)
    assert _figures(cfg3, robot3, 5) == _figures(cfg3, _rigid(robot3), 5)
    assert _figures(cfg, robot, 2, "cvode") == _figures(cfg, rigid, 2, "cvode")


def test_the_added_mass_per_unit_length_of_each_link():
    """m_a = C_a rho pi (w/2)^2: w = A_i / L_i for the head and tail, the span sqrt(AR A_N) for the fluke."""
    cfg = rd.load_config(overrides=["hydro.C_a=[1.0, 0.5, 2.0, 1.5]", "hydro.rho=1025.0"])
    r = cfg["robot"]
    widths = [r["area"][i] / r["length"][i] for i in range(3)] + [math.sqrt(cfg["hydro"]["AR"] * r["area"][3])]
    expected = [c * 1025.0 * math.pi * (w / 2) ** 2 for c, w in zip([1.0, 0.5, 2.0, 1.5], widths)]
    robot = rd.config_robot(cfg)
    np.testing.assert_allclose(robot.model_parameter("ma"), expected, rtol=1e-15)
    assert robot.p[-4:] == robot.model_parameter("ma") and "added_mass" in robot.active_loads
    for bad, match in (("hydro.C_a=-1.0", "hydro.C_a must be >= 0"), ("hydro.C_a=[1.0, 2.0]", "hydro.C_a"),
                       ('hydro.C_a="big"', "hydro.C_a must be a number")):
        with pytest.raises(rd.ConfigError, match=match):
            rd.config_robot(rd.load_config(overrides=[bad]))


@pytest.mark.parametrize("integrator", ["dopri5", "cvode"])
def test_energy_balance_with_the_fluid_kinetic_energy(integrator):
    """d/dt (body + fluid kinetic energy) = joint power + load power (Simpson, every two samples);
    the kinetic energy the core reports is 1/2 u^T (M + Ma) u, recomputed here from the kinematics
    (1/2 sum m v_G^2 + I phi'^2) plus the generated fluid energy."""
    cfg = rd.load_config(overrides=["hydro.C_a=1.0"])
    robot = rd.config_robot(cfg)
    res = rd.simulate(cfg, periods=3, samples_per_period=2000, rtol=1e-11, atol=1e-13, integrator=integrator)
    t, ke = res.t, res.kinetic_energy
    m, inertia = np.asarray(robot.robot.mass), np.asarray(robot.robot.inertia)
    gi = [res.point_names.index(n) for n in ("O1", "G2", "G3", "G4")]
    fluid = []
    for k in range(0, len(t), 211):
        vel = robot.model.velocities(res.q[k], res.u[k], robot.p)[gi]
        body = 0.5 * (m * (vel**2).sum(1)).sum() + 0.5 * (inertia * res.u[k, 2:] ** 2).sum()
        Ma, _ = robot.model.added_mass(res.q[k], res.u[k], robot.p)
        tf = 0.5 * res.u[k] @ Ma @ res.u[k]
        fluid.append(tf / (body + tf))
        assert ke[k] == pytest.approx(body + tf, rel=1e-12)
    assert max(fluid) > 0.2  # the fluid's share is large: a real test of the added terms
    jump = np.r_[res.branch[1:] != res.branch[:-1], False] | np.r_[False, res.branch[1:] != res.branch[:-1]]
    worst, tested = energy_balance_residual(res, jump, reach=3)
    assert tested > 0.9 * (len(t) // 2)
    assert worst < 5e-7, f"energy balance residual {worst:.2e}"  # 6.3e-8 achieved


def _momenta(robot, q, u):
    """The generalized momenta of x, y and of a rotation of the whole system (fluid included)."""
    M = robot.model.mass_matrix(q, robot.p)
    Ma, _ = robot.model.added_mass(q, u, robot.p)
    p = (M + Ma) @ u
    return p[0], p[1], -q[1] * p[0] + q[0] * p[1] + p[2:].sum(), np.abs(M + Ma).max() * np.abs(u).max()


@pytest.mark.parametrize("mode", ["prescribed", "torque-driven"])
def test_vacuum_conserves_the_momenta_with_the_fluid(mode):
    """No loads but the joints': the body-plus-fluid momenta along x, y and of rotation are constant
    (the fluid's kinetic energy depends on neither position nor a rotation of the whole)."""
    cfg = rd.load_config(overrides=[*VACUUM, "hydro.C_a=1.0"])
    robot = rd.config_robot(cfg)
    gait = _core.FourierGait.sinusoids(2 * math.pi * 2.22, [0.17, 0.09, 0.5], [-2.0, -2.4, -2.6])
    if mode == "prescribed":
        res = rd.simulate(cfg, robot=robot, gait=gait, periods=5, samples_per_period=50, rtol=1e-12, atol=1e-14)
    else:
        rng = np.random.default_rng(5)
        q0 = np.r_[0.1, -0.2, 0.3, rng.uniform(-0.3, 0.3, 3)]
        u0 = np.r_[0.2, -0.1, rng.uniform(-1, 1, 4)]
        tt = np.linspace(0.0, 3 * gait.period, 601)
        tau = np.column_stack([0.05 * np.sin(2 * math.pi * 2.22 * tt + k) for k in range(3)])
        res = rd.simulate(cfg, robot=robot, gait=gait, periods=3, samples_per_period=50, rtol=1e-12, atol=1e-14,
                          y0=np.r_[q0, u0], torques=(tt, tau))
    px0, py0, h0, _ = _momenta(robot, res.q[0], res.u[0])
    assert max(abs(px0), abs(py0), abs(h0)) > 1e-2
    drift = np.zeros(3)  # of p_x, p_y and the rotation's momentum, relative to |M + Ma| |u|
    for q, u in zip(res.q, res.u):
        px, py, h, scale = _momenta(robot, q, u)
        drift = np.maximum(drift, np.abs([px - px0, py - py0, h - h0]) / scale)
    assert drift.max() < 1e-8, drift
    assert np.ptp(res.q[:, 2]) > 0.01  # the head reacts


def test_added_mass_makes_the_swimmer_slower_and_costlier():
    """C_a = 1 against 0 on the baseline gait: the same prescribed motion now also accelerates water."""
    off = rd.load_config()
    on = rd.load_config(overrides=["hydro.C_a=1.0"])
    g = rd.config.core_gait(rd.config_gait(off))
    s0 = _core.steady_state(rd.config_robot(off), g)
    s1 = _core.steady_state(rd.config_robot(on), g)
    assert s0["status"] != "failed" and s1["status"] != "failed"
    assert s1["mean_speed"] < s0["mean_speed"]
    assert s1["torque_amplitude"][0] > s0["torque_amplitude"][0]
