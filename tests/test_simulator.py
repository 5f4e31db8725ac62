"""Physics tests of the simulator core (docs/model.md §2-§6, §8, §9).

Conservation laws in vacuum, the energy balance, the prescribed -> torque-driven
round trip, consistency of the generated Kane equations with the kinematics,
CVODE (root finding + Filippov sliding) against the fixed-step RK4 reference
of the hard stall switch, the load models checked by hand, input validation
and the result outputs.

Every reference quantity is recomputed here from the formulas of docs/model.md or from
the generated kinematics (positions / velocities), never copied from the core.
"""

import csv
import json
import math

import numpy as np
import pytest

import robodolphin as rd
from robodolphin import _core
from helpers import discontinuity_mask, energy_balance_residual, momenta

VACUUM = [
    "hydro.head_drag=false",
    "hydro.tail_drag=false",
    "hydro.fluke_force=false",
    "hydro.buoyancy=false",
]
OMEGA = 2 * math.pi * 2.22
SINE_AMP = [0.17, 0.09, 0.5]
SINE_PHASE = [-2.0, -2.4, -2.6]
MASS_POINTS = ("O1", "G2", "G3", "G4")   # mass centres of links 1..4
HYDRO_POINTS = ("O1", "H2", "H3", "H4")  # points where the link loads act


# The integrators the conservation, energy and round-trip checks run under:
# CVODE (the reference) and the default one-step method.
INTEGRATORS = ["cvode", "dopri5"]


def sine_gait():
    return _core.FourierGait.sinusoids(OMEGA, SINE_AMP, SINE_PHASE)


# --------------------------------------------------------------------------
# fixtures and helpers
# --------------------------------------------------------------------------
@pytest.fixture(scope="module")
def fitted(cfg):
    """The fitted body-wave gait (Python object) and its C++ evaluator."""
    g = rd.config_gait(cfg, 1.0, 0.0)
    return g, rd.config.core_gait(g)


@pytest.fixture(scope="module")
def vac_cfg():
    return rd.load_config(overrides=VACUUM)


@pytest.fixture(scope="module")
def vac_robot(vac_cfg):
    return rd.config_robot(vac_cfg)


def gait_pair(name, fitted):
    """(gait passed to simulate, C++ gait for evaluations)."""
    if name == "fitted":
        return fitted
    g = sine_gait()
    return g, g


def idx(robot, names):
    pn = list(robot.model.point_names)
    return [pn.index(n) for n in names]


def phis(q):
    """Absolute link angles phi_i = theta_1 + ... + theta_i."""
    return np.cumsum(np.asarray(q)[2:])


def qdot_of(u):
    """q' from the generalized speeds: x' = u1, y' = u2, theta_1' = u3, theta_i' = u_(i+2) - u_(i+1)."""
    u = np.asarray(u, dtype=float)
    return np.r_[u[0], u[1], u[2], np.diff(u[2:])]


def rest_state(gait, t=0.0):
    """docs/model.md §8 rest state as (q, u): head at rest, joints at the gait's theta(t), theta'(t)."""
    th, dth, _ = gait.eval(t)
    q = np.r_[0.0, 0.0, 0.0, th]
    u = np.r_[0.0, 0.0, 0.0, np.cumsum(dth)]
    return q, u


# ----- docs/model.md §5 load formulas, written out independently ---------------------
RHO = 1000.0


def spec_head_drag(v, e):
    n = np.array([-e[1], e[0]])
    vp, vn = v @ e, v @ n
    return -0.5 * RHO * 0.0155 * 0.295 * abs(vp) * vp * e - 0.5 * RHO * 6.72e-2 * 0.5 * abs(vn) * vn * n


def spec_plate_drag(v, e, area=4.255e-3, cn=1.28):
    n = np.array([-e[1], e[0]])
    vn = v @ n
    return -0.5 * RHO * area * cn * abs(vn) * vn * n


def spec_fluke(v, e, stall_deg=15.0, c_dx=0.02, plate="paper", regime="auto"):
    """docs/model.md §5 fluke force (defaults of docs/model.md §5/§9: A = 3.24e-2, AR = 2, e = 1, C_N4 = 1.28)."""
    A, AR, osw, cn4 = 3.24e-2, 2.0, 1.0, 1.28
    n = np.array([-e[1], e[0]])
    U = np.linalg.norm(v)
    q = 0.5 * RHO * U**2
    alpha = math.atan2(v @ n, v @ e)
    if regime == "auto":
        regime = "lift" if abs(alpha) < math.radians(stall_deg) else "plate"
    if regime == "lift":
        a = 2 * math.pi / (1 + 2 / AR)
        cl = a * alpha
        vhat = v / U
        lift = q * A * cl * np.array([vhat[1], -vhat[0]])
        drag = -q * A * (cl**2 / (math.pi * osw * AR) + c_dx) * vhat
        return lift + drag, alpha
    mag = q * A * cn4 * (abs(math.sin(alpha)) if plate == "sin" else 1.0)
    return -np.sign(v @ n) * mag * n, alpha


def unit(angle):
    return np.array([math.cos(angle), math.sin(angle)])


# --------------------------------------------------------------------------
# 1. vacuum: momentum conservation under prescribed shape change
# --------------------------------------------------------------------------
def zero_momentum_head_speeds(robot, gait):
    """(u1, u2, u3) at t = 0 that make P = 0 and H = 0 (P, H are affine in them)."""
    q0, u0 = rest_state(gait)

    def f(h):
        u = u0.copy()
        u[:3] = h
        u[3:] = h[2] + u0[3:]
        P, H, *_ = momenta(robot, q0, u)
        return np.r_[P, H]

    f0 = f(np.zeros(3))
    J = np.column_stack([f(e) - f0 for e in np.eye(3)])
    return np.linalg.solve(J, -f0)


@pytest.mark.parametrize("integrator", INTEGRATORS)
@pytest.mark.parametrize("gait_name", ["fitted", "sine"])
@pytest.mark.parametrize("start", ["zero-momentum", "rest"])
def test_vacuum_prescribed_conserves_momentum(vac_cfg, vac_robot, fitted, gait_name, start, integrator):
    gait, core = gait_pair(gait_name, fitted)
    periods = 10
    if start == "zero-momentum":
        h0 = zero_momentum_head_speeds(vac_robot, core)
        y0 = np.r_[0.0, 0.0, 0.0, h0]
    else:
        y0 = None  # the rest state (docs/model.md §4.1): the joints move, so P and H start non-zero
    # The drift grows linearly in time and shrinks with the tolerance (integration
    # error, not model error): after 10 periods it is up to 1.2e-8 relative at
    # rtol 1e-11, 7e-10 at 1e-12 and 2.5e-10 at 1e-13 (used here, ~9000 RHS calls).
    res = rd.simulate(vac_cfg, robot=vac_robot, gait=gait, periods=periods, samples_per_period=50,
                      rtol=1e-13, atol=1e-15, y0=y0, integrator=integrator)
    assert len(res.t) == periods * 50 + 1
    P0, H0, rc0, *_ = momenta(vac_robot, res.q[0], res.u[0])
    if start == "zero-momentum":
        assert np.abs(P0).max() < 1e-14 and abs(H0) < 1e-14
    else:
        assert np.linalg.norm(P0) > 1e-2 and abs(H0) > 1e-2  # a real test of conservation
    M = vac_robot.total_mass
    worst_P = worst_H = worst_c = 0.0
    for t, q, u in zip(res.t, res.q, res.u):
        P, H, rc, sP, sH = momenta(vac_robot, q, u)
        worst_P = max(worst_P, np.linalg.norm(P - P0) / sP)
        worst_H = max(worst_H, abs(H - H0) / sH)
        # the mass centre moves uniformly with P0 / M
        worst_c = max(worst_c, np.linalg.norm(rc - rc0 - P0 / M * t) / vac_robot.total_length)
    # achieved (the integration error at rtol 1e-13): 2.9e-10, 2.9e-10, 5.3e-12
    assert worst_P < 1e-9, f"linear momentum drift {worst_P:.2e}"
    assert worst_H < 1e-9, f"angular momentum drift {worst_H:.2e}"
    assert worst_c < 5e-11, f"mass-centre drift {worst_c:.2e}"
    # the head really moves and turns (the body reacts to the shape change)
    assert np.ptp(res.q[:, 2]) > 0.05 and np.ptp(res.u[:, 1]) > 0.02


@pytest.mark.parametrize("integrator", INTEGRATORS)
def test_vacuum_torque_driven_conserves_momentum(vac_cfg, vac_robot, integrator):
    """Free chain, arbitrary joint torques: internal torques cannot change P or H."""
    gait = sine_gait()
    T = gait.period
    rng = np.random.default_rng(7)
    q0 = np.r_[0.1, -0.2, 0.3, rng.uniform(-0.3, 0.3, 3)]
    u0 = np.r_[0.2, -0.1, rng.uniform(-1, 1, 4)]
    tt = np.linspace(0.0, 3 * T, 601)
    tau = np.column_stack([0.02 * np.sin(OMEGA * tt + k) for k in range(3)])
    res = rd.simulate(vac_cfg, robot=vac_robot, gait=gait, periods=3, samples_per_period=50,
                      rtol=1e-12, atol=1e-14, y0=np.r_[q0, u0], torques=(tt, tau), integrator=integrator)
    np.testing.assert_allclose(res.q[0], q0, rtol=0, atol=0)
    P0, H0, rc0, *_ = momenta(vac_robot, q0, u0)
    for t, q, u in zip(res.t, res.q, res.u):
        P, H, rc, sP, sH = momenta(vac_robot, q, u)
        assert np.linalg.norm(P - P0) / sP < 1e-9
        assert abs(H - H0) / sH < 1e-9
        assert np.linalg.norm(rc - rc0 - P0 / vac_robot.total_mass * t) < 2e-12  # m; 2.1e-13 achieved
    # the recorded torques are the table, interpolated linearly
    expected = np.column_stack([np.interp(res.t, tt, tau[:, j]) for j in range(3)])
    np.testing.assert_allclose(res.tau, expected, rtol=0, atol=1e-15)
    assert np.ptp(res.q[:, 3:], axis=0).min() > 1e-2  # the torques moved the joints


# --------------------------------------------------------------------------
# 2. energy balance and drag dissipation
# --------------------------------------------------------------------------
@pytest.fixture(scope="module")
def steady_fitted(cfg, robot, fitted):
    """60 periods from rest with the fitted gait (CVODE): the grazing (sliding) steady cycle."""
    return rd.simulate(cfg, robot=robot, gait=fitted[0], periods=60, integrator="cvode")


@pytest.mark.parametrize("integrator", INTEGRATORS)
@pytest.mark.parametrize("case", ["fitted-rest", "sine-rest", "fitted-steady"])
def test_energy_balance(cfg, robot, fitted, steady_fitted, case, integrator):
    """KE(t_k+2) - KE(t_k) = integral of (joint power + load power) (Simpson)."""
    spp = 2000
    if case == "fitted-steady":
        T = fitted[1].period
        res = rd.simulate(cfg, robot=robot, gait=fitted[0], periods=1, samples_per_period=spp,
                          t0=60 * T, y0=steady_fitted.summary["y_end"], rtol=1e-11, atol=1e-13,
                          integrator=integrator)
        assert (res.branch == 2).sum() > 50, "the steady cycle should slide on the stall boundary"
    else:
        gait = fitted[0] if case.startswith("fitted") else sine_gait()
        res = rd.simulate(cfg, robot=robot, gait=gait, periods=3, samples_per_period=spp,
                          rtol=1e-11, atol=1e-13, integrator=integrator)
    t, ke = res.t, res.kinetic_energy
    jump = discontinuity_mask(res)
    # kinetic energy recomputed from the kinematics: 1/2 sum m |v_G|^2 + I phi'^2
    m, inertia = np.asarray(robot.robot.mass), np.asarray(robot.robot.inertia)
    gi = idx(robot, MASS_POINTS)
    for k in range(0, len(t), 97):
        vel = robot.model.velocities(res.q[k], res.u[k], robot.p)[gi]
        ke_hand = 0.5 * (m * (vel**2).sum(1)).sum() + 0.5 * (inertia * res.u[k, 2:] ** 2).sum()
        assert ke[k] == pytest.approx(ke_hand, rel=1e-12)
    worst, tested = energy_balance_residual(res, jump)
    assert tested > 0.95 * (len(t) // 2)
    assert worst < 4e-7, f"energy balance residual {worst:.2e}"  # 4.2e-8 achieved (Simpson over 2 samples)
    # drag dissipates at every sample
    assert np.all(res.drag_power <= 1e-14 * np.abs(res.power).max())
    assert res.drag_power.min() < -1e-3


def test_power_outputs_match_loads_and_kinematics(cfg, robot, fitted):
    """load_power = sum R_i.v_Hi + T_i phi_i', drag_power = the head and tail share,
    power = sum tau_k theta'_(k+1), recomputed from the recorded loads."""
    res = rd.simulate(cfg, robot=robot, gait=fitted[0], periods=2, samples_per_period=40)
    hi = idx(robot, HYDRO_POINTS)
    for k in range(len(res.t)):
        q, u = res.q[k], res.u[k]
        vel = robot.model.velocities(q, u, robot.p)[hi]
        F, T = res.link_force[k], res.link_moment[k]
        lp = (F * vel).sum() + (T * u[2:]).sum()
        dp = (F[:-1] * vel[:-1]).sum()
        jp = (res.tau[k] * np.diff(u[2:])).sum()
        scale = (np.abs(F * vel).sum() + np.abs(T * u[2:]).sum()) + 1e-12
        assert abs(res.load_power[k] - lp) <= 1e-12 * scale
        assert abs(res.drag_power[k] - dp) <= 1e-12 * scale
        assert res.power[k] == pytest.approx(jp, rel=1e-12, abs=1e-14)


def test_drag_power_nonpositive_at_random_states(robot, fitted):
    rng = np.random.default_rng(11)
    # the load models alone
    for _ in range(500):
        v = rng.normal(0, 1.5, 2)
        e = unit(rng.uniform(-math.pi, math.pi))
        fh = np.array(_core.head_drag(robot, v, e))
        assert fh @ v <= 0.0
        np.testing.assert_allclose(fh, spec_head_drag(v, e), rtol=1e-12, atol=1e-14)
        for link in (2, 3):
            fp = np.array(_core.plate_drag(robot, link, v, e))
            assert fp @ v <= 0.0
            assert abs(fp @ e) < 1e-12 * (np.linalg.norm(fp) + 1e-300)  # purely normal
            np.testing.assert_allclose(fp, spec_plate_drag(v, e), rtol=1e-12, atol=1e-14)
    # inside the dynamics, at random states of both modes
    d = _core.Dynamics(robot)
    core = fitted[1]
    for _ in range(200):
        y = np.r_[rng.normal(0, 0.5, 2), rng.uniform(-1, 1), rng.normal(0, 1.0, 3)]
        e = d.prescribed(rng.uniform(0, 5), y, core, "auto")
        assert e["drag_power"] < 0.0
        yt = np.r_[rng.normal(0, 0.5, 2), rng.uniform(-1, 1, 4), rng.normal(0, 1.0, 6)]
        e = d.torque_driven(yt, rng.normal(0, 1, 3), "auto")
        assert e["drag_power"] < 0.0


# --------------------------------------------------------------------------
# 3. round trip: prescribed-gait torques drive the torque mode along the same motion
# --------------------------------------------------------------------------
def refined_sample_times(res, sub=1000):
    """The run's sample times plus `sub` extra knots inside every interval where
    the fluke force (hence the torque) jumps, so that the linearly interpolated
    torque table keeps the jump sharp."""
    ts = [res.t]
    for k in np.nonzero(discontinuity_mask(res))[0]:
        ts.append(np.linspace(res.t[k], res.t[k + 1], sub + 1)[1:-1])
    return np.unique(np.concatenate(ts))


NO_FLUKE = ["hydro.fluke_force=false"]


@pytest.mark.parametrize("integrator", INTEGRATORS)
@pytest.mark.parametrize("overrides", [[], ['hydro.plate_model="sin"'], NO_FLUKE],
                         ids=["default-hydro", "sin-plate", "no-fluke"])
def test_torque_round_trip(fitted, overrides, integrator):
    """Torques of a prescribed run from rest, fed to the torque-driven mode from
    (q(0), u(0)), reproduce x, y, theta_1..theta_4 and u1..u3 to 1e-6 over 5 periods.

    The fluke force (and so the prescribed torque) jumps at every stall switch
    and, with the paper's plate, where the fluke turns edge-on; a piecewise-linear
    table through samples alone smears each jump over one sample interval, which
    makes the round trip first order (~1e-4 at 2000 samples/period).  The table
    therefore gets extra knots inside the intervals that contain a jump; between
    jumps the 8000 samples/period keep the linear-interpolation error ~2e-7.

    (Not in vacuum: without drag the torque-driven chain amplifies the table's
    interpolation error ~100-fold over 5 periods, 1.2e-5 at 8000 samples/period.
    The sinusoidal gait is worse still, in water too: its error grows from 1e-6
    to O(1) within 5 periods, an instability of the open-loop torque-driven
    motion, so it is only round-tripped instant by instant below.)"""
    c = rd.load_config(overrides=overrides)
    r = rd.config_robot(c)
    gait = rd.config_gait(c, 1.0, 0.0)
    P, spp, tol = 5, 8000, dict(rtol=1e-11, atol=1e-13, integrator=integrator)
    pres = rd.simulate(c, robot=r, gait=gait, periods=P, samples_per_period=spp, **tol)
    if overrides != NO_FLUKE:
        assert discontinuity_mask(pres).sum() >= 10  # the run crosses the stall switch
    ts = refined_sample_times(pres)
    table = rd.simulate(c, robot=r, gait=gait, periods=P, sample_times=ts, **tol)
    np.testing.assert_array_equal(table.t, ts)
    y0 = np.r_[pres.q[0], pres.u[0]]
    drv = rd.simulate(c, robot=r, gait=gait, periods=P, samples_per_period=spp, y0=y0,
                      torques=(table.t, table.tau), **tol)
    assert drv.q.shape == pres.q.shape
    np.testing.assert_array_equal(drv.t, pres.t)
    err_q = np.abs(drv.q - pres.q).max(0)
    err_u = np.abs(drv.u[:, :3] - pres.u[:, :3]).max(0)
    assert err_q.max() < 1e-6, f"q round-trip error {err_q}"
    assert err_u.max() < 1e-6, f"u1..u3 round-trip error {err_u}"
    # the torque-driven run took the same fluke branches
    assert np.mean(drv.branch == pres.branch) > 0.999
    # and the motion is not trivial
    assert np.ptp(pres.q[:, 5]) > 0.3 and np.ptp(pres.q[:, 2]) > 0.01


def test_rhs_round_trip_prescribed_to_torque_driven(robot, fitted):
    """At one instant: the torques solved in prescribed mode, applied in the
    torque-driven mode at the same full state, give back the same u' (head and joints)."""
    rng = np.random.default_rng(3)
    d = _core.Dynamics(robot)
    for core in (fitted[1], sine_gait()):
        for _ in range(50):
            t = rng.uniform(0, 3)
            y = np.r_[rng.normal(0, 0.3, 2), rng.uniform(-0.5, 0.5), rng.normal(0.4, 0.3), rng.normal(0, 0.3, 2)]
            for regime in ("lift", "plate", "auto"):
                p = d.prescribed(t, y, core, regime)
                q, u, udot, tau = p["q"], p["u"], p["udot"], p["tau"]
                e = d.torque_driven(np.r_[q, u], tau, regime)
                scale = np.abs(udot).max()
                np.testing.assert_allclose(e["udot"], udot, rtol=0, atol=1e-10 * scale)
                np.testing.assert_allclose(e["loads"], p["loads"], rtol=1e-12, atol=1e-13)


# --------------------------------------------------------------------------
# 4. the generated Kane equations against the kinematics (Pinocchio-style)
# --------------------------------------------------------------------------
def random_qu(rng, n=4):
    q = np.r_[rng.normal(0, 1, 2), rng.uniform(-math.pi, math.pi), rng.uniform(-0.8, 0.8, n - 1)]
    u = rng.normal(0, 1, n + 2)
    return q, u


def test_velocities_are_time_derivatives_of_positions(robot):
    rng = np.random.default_rng(21)
    for _ in range(20):
        q, u = random_qu(rng)
        qd = qdot_of(u)
        h = 1e-4
        fd = (-robot.model.positions(q + 2 * h * qd, robot.p) + 8 * robot.model.positions(q + h * qd, robot.p)
              - 8 * robot.model.positions(q - h * qd, robot.p) + robot.model.positions(q - 2 * h * qd, robot.p)) / (12 * h)
        # the differences' round-off, eps |x| / h ~ 2e-12 (2e-12 achieved; it varies with the libm)
        np.testing.assert_allclose(robot.model.velocities(q, u, robot.p), fd, rtol=0, atol=2e-11)


def test_mass_matrix_from_kinematics(robot):
    """M_jk = sum m_i V_Gi(e_j).V_Gi(e_k) + I_i w_i(e_j) w_i(e_k), with V from the
    generated velocities (partial velocities) and w_i = u_(i+2)."""
    rng = np.random.default_rng(5)
    m, inertia = np.asarray(robot.robot.mass), np.asarray(robot.robot.inertia)
    gi = idx(robot, MASS_POINTS)
    nu = 6
    for _ in range(20):
        q, _u = random_qu(rng)
        V = np.array([robot.model.velocities(q, e, robot.p)[gi] for e in np.eye(nu)])  # (nu, 4, 2)
        W = np.eye(nu)[:, 2:]  # link angular rates per unit speed
        M_hand = np.einsum("i,jia,kia->jk", m, V, V) + np.einsum("i,ji,ki->jk", inertia, W, W)
        M = robot.model.mass_matrix(q, robot.p)
        np.testing.assert_allclose(M, M_hand, rtol=1e-12, atol=1e-14)
        np.testing.assert_allclose(M, M.T, atol=1e-15)
        assert np.linalg.eigvalsh(M).min() > 0
        # docs/model.md §3: X11 = X22 = -sum m, X12 = 0
        assert M[0, 0] == pytest.approx(robot.total_mass) and M[1, 1] == pytest.approx(robot.total_mass)
        assert M[0, 1] == 0.0


def test_forcing_from_kinematics(robot):
    """F(q, u, loads) = F_vel + sum_i V_Hi(e_j).R_i + w_i(e_j) T_i + joint torques,
    and F_vel_j = -sum m_i V_Gi(e_j).a_Gi with a_Gi the acceleration at u' = 0."""
    rng = np.random.default_rng(8)
    m = np.asarray(robot.robot.mass)
    gi, hi = idx(robot, MASS_POINTS), idx(robot, HYDRO_POINTS)
    nu, nl = 6, len(robot.model.load_names)
    assert list(robot.model.load_names) == ["R1x", "R1y", "T1", "R2x", "R2y", "T2", "R3x", "R3y", "T3",
                                            "R4x", "R4y", "T4", "tau1", "tau2", "tau3"]
    for _ in range(20):
        q, u = random_qu(rng)
        loads = rng.normal(0, 1, nl)
        F = robot.model.forcing(q, u, robot.p, loads)
        F0 = robot.model.forcing(q, u, robot.p, np.zeros(nl))
        np.testing.assert_allclose(F0, robot.model.forcing_velocity(q, u, robot.p), rtol=1e-13, atol=1e-13)
        # generalized active forces of the loads, by partial velocities
        VH = np.array([robot.model.velocities(q, e, robot.p)[hi] for e in np.eye(nu)])  # (nu, 4, 2)
        W = np.eye(nu)[:, 2:]
        R = loads[:12].reshape(4, 3)
        tau = loads[12:]
        G = np.einsum("jia,ia->j", VH, R[:, :2]) + W @ R[:, 2]
        # tau_k acts on link k+1 (+) and on link k (-)
        G += W[:, 1:] @ tau - W[:, :-1] @ tau
        np.testing.assert_allclose(F - F0, G, rtol=1e-12, atol=1e-12)
        # velocity-dependent part: acceleration of G_i along q' at fixed u
        qd = qdot_of(u)
        h = 1e-4

        def vg(s):
            return robot.model.velocities(q + s * qd, u, robot.p)[gi]

        acc = (-vg(2 * h) + 8 * vg(h) - 8 * vg(-h) + vg(-2 * h)) / (12 * h)
        VG = np.array([robot.model.velocities(q, e, robot.p)[gi] for e in np.eye(nu)])
        F_hand = -np.einsum("i,jia,ia->j", m, VG, acc)
        # the differences' round-off (3.7e-11 of the largest entry achieved)
        np.testing.assert_allclose(F0, F_hand, rtol=0, atol=3e-10 * np.abs(F_hand).max())
        # vacuum energy identity: u.F_vel = -1/2 u.M'.u (M' by central differences: 1e-8 achieved, their h^2 error)
        Mp = (robot.model.mass_matrix(q + h * qd, robot.p) - robot.model.mass_matrix(q - h * qd, robot.p)) / (2 * h)
        assert u @ F0 == pytest.approx(-0.5 * u @ Mp @ u, rel=1e-7, abs=1e-10)


def test_torque_driven_solves_kane_equations(robot, vac_robot):
    rng = np.random.default_rng(13)
    for r in (robot, vac_robot):
        d = _core.Dynamics(r)
        for _ in range(30):
            q, u = random_qu(rng)
            u *= 0.5
            tau = rng.normal(0, 0.5, 3)
            for regime in ("auto", "lift", "plate"):
                e = d.torque_driven(np.r_[q, u], tau, regime)
                M = r.model.mass_matrix(q, r.p)
                np.testing.assert_allclose(e["mass_matrix"], M, rtol=1e-14, atol=1e-16)  # fused kernel: same M, other rounding
                np.testing.assert_array_equal(e["loads"][12:], tau)
                F = r.model.forcing(q, u, r.p, e["loads"])
                np.testing.assert_allclose(M @ e["udot"], F, rtol=0, atol=1e-12 * np.abs(F).max())
                np.testing.assert_allclose(e["ydot"][:6], qdot_of(u), rtol=0, atol=1e-15)
                np.testing.assert_array_equal(e["ydot"][6:], e["udot"])
                assert e["kinetic_energy"] == pytest.approx(0.5 * u @ M @ u, rel=1e-13)
        # vacuum, no torques: the generalized momentum M u is what the forcing changes
        if r is vac_robot:
            q, u = random_qu(rng)
            e = d.torque_driven(np.r_[q, u], np.zeros(3))
            assert np.all(e["loads"] == 0.0)
            np.testing.assert_allclose(e["udot"], np.linalg.solve(r.model.mass_matrix(q, r.p),
                                                                  r.model.forcing_velocity(q, u, r.p)),
                                       rtol=1e-10, atol=1e-12)


@pytest.mark.parametrize("gait_name", ["fitted", "sine"])
def test_prescribed_solves_kane_equations(robot, fitted, gait_name):
    """d.prescribed: joints follow the gait (theta, theta', theta''), and the returned
    u' and torques satisfy all N+2 equations M u' = F(q, u, loads incl. tau)."""
    _g, core = gait_pair(gait_name, fitted)
    rng = np.random.default_rng(17)
    d = _core.Dynamics(robot)
    for _ in range(40):
        t = rng.uniform(0, 4)
        y = np.r_[rng.normal(0, 0.5, 2), rng.uniform(-0.5, 0.5), rng.normal(0.3, 0.3), rng.normal(0, 0.3, 2)]
        th, dth, ddth = core.eval(t)
        for regime in ("auto", "lift", "plate"):
            e = d.prescribed(t, y, core, regime)
            q, u, udot = e["q"], e["u"], e["udot"]
            np.testing.assert_array_equal(q[:3], y[:3])
            np.testing.assert_allclose(q[3:], th, rtol=0, atol=1e-15)
            np.testing.assert_array_equal(u[:3], y[3:])
            np.testing.assert_allclose(np.diff(u[2:]), dth, rtol=0, atol=1e-13)
            np.testing.assert_allclose(np.diff(udot[2:]), ddth, rtol=0, atol=1e-10 * np.abs(ddth).max())
            np.testing.assert_array_equal(e["ydot"], np.r_[y[3:], udot[:3]])
            np.testing.assert_array_equal(e["loads"][12:], e["tau"])
            M = robot.model.mass_matrix(q, robot.p)
            F = robot.model.forcing(q, u, robot.p, e["loads"])
            np.testing.assert_allclose(M @ udot, F, rtol=0, atol=1e-11 * (np.abs(F).max() + 1))
            # the joint power output is sum tau_k theta'_(k+1)
            assert e["joint_power"] == pytest.approx(e["tau"] @ dth, rel=1e-12, abs=1e-15)


# --------------------------------------------------------------------------
# 5. CVODE (root finding + Filippov sliding) against the RK4 hard switch
# --------------------------------------------------------------------------
@pytest.fixture(scope="module")
def cvode_rk4_runs(cfg, robot, fitted, steady_fitted):
    runs = {}
    for name in ("sine", "fitted"):
        gait = fitted[0] if name == "fitted" else sine_gait()
        cv = steady_fitted if name == "fitted" else rd.simulate(cfg, robot=robot, gait=gait, periods=60,
                                                               integrator="cvode")
        rk = rd.simulate(cfg, robot=robot, gait=gait, periods=60, integrator="rk4", rk4_steps_per_period=4000)
        runs[name] = (cv, rk)
    return runs


@pytest.mark.parametrize("gait_name", ["sine", "fitted"])
def test_cvode_matches_rk4_speed(cvode_rk4_runs, gait_name):
    cv, rk = cvode_rk4_runs[gait_name]
    a, b = cv.summary, rk.summary
    assert a["stall_switches"] > 10 and b["stall_switches"] > 10  # the switch is exercised
    assert a["mean_speed"] > 0.2
    # RK4's hard switch against CVODE's located switch with sliding, 4000 steps per period: 4.3e-5
    # of the mean speed and 1.7e-4 of a period's achieved (the hard switch's first-order error)
    assert a["mean_speed"] == pytest.approx(b["mean_speed"], rel=4e-4)
    # every period's mean speed, and the final state
    np.testing.assert_allclose(a["period_mean_speed"], b["period_mean_speed"], rtol=0,
                               atol=1.5e-3 * abs(b["mean_speed"]))
    np.testing.assert_allclose(a["y_end"][:3], b["y_end"][:3], rtol=5e-3, atol=5e-3)
    assert np.abs(cv.q[:, 3:] - rk.q[:, 3:]).max() < 1e-12  # same prescribed joints at the same times


def test_cvode_matches_rk4_torque_amplitude_sine(cvode_rk4_runs):
    """The sinusoid's steady cycle stays (just) below stall: the torques agree closely."""
    cv, rk = cvode_rk4_runs["sine"]
    np.testing.assert_allclose(cv.summary["torque_amplitude_from_rest"], rk.summary["torque_amplitude_from_rest"], rtol=3e-4)
    last = cv.t >= cv.t[-1] - cv.summary["period"] * (1 + 1e-9)
    assert np.all(cv.branch[last] == 0)


def test_cvode_matches_rk4_recorded_torque_amplitude_fitted(cfg, robot, fitted):
    """Fitted gait: the steady cycle slides on the stall boundary, where the hard switch
    chatters from step to step.  RK4 records the stage-weighted loads of each step (what
    moved the state); averaged over windows of T/100 the chatter cancels and the torque
    amplitudes agree with CVODE's Filippov torques within 5e-3 (1.7e-3 achieved: what is left of
    the chatter after the windows), the mean speed within 1e-4 (1.1e-5) and the mean power within
    1.5e-3 (1.6e-4)."""
    n, win = 4000, 40
    kw = dict(robot=robot, gait=fitted[0], periods=60, samples_per_period=n)
    cv = rd.simulate(cfg, integrator="cvode", **kw)
    rk = rd.simulate(cfg, integrator="rk4", rk4_steps_per_period=16000, **kw)

    def windowed_amplitude(res):
        tau = res.tau[-n - 1:-1].reshape(-1, win, 3).mean(axis=1)
        return 0.5 * (tau.max(axis=0) - tau.min(axis=0))

    np.testing.assert_allclose(windowed_amplitude(cv), windowed_amplitude(rk), rtol=5e-3)
    np.testing.assert_allclose(cv.summary["mean_speed"], rk.summary["mean_speed"], rtol=1e-4)
    np.testing.assert_allclose(cv.summary["mean_power"], rk.summary["mean_power"], rtol=1.5e-3)


def test_cvode_filippov_torque_is_rk4_effective_torque(cfg, robot, fitted, steady_fitted):
    """Fitted gait, steady cycle with sliding.  The hard switch chatters; the torque that
    goes with RK4's realized motion is w tau_lift + (1 - w) tau_plate with w fitted to its
    realized head acceleration (finite differences of u on the step grid).  Averaged over
    windows of T/100 (the chatter averages out) it matches CVODE's Filippov torque, and so do
    the torque amplitudes, within 2e-3 (2e-4 achieved)."""
    core = fitted[1]
    n = 4000
    T = core.period
    rk = rd.simulate(cfg, robot=robot, gait=fitted[0], periods=60, integrator="rk4",
                     rk4_steps_per_period=n, samples_per_period=n)
    cv = rd.simulate(cfg, robot=robot, gait=fitted[0], periods=60, samples_per_period=n, integrator="cvode")
    np.testing.assert_allclose(cv.t, rk.t, rtol=1e-12)
    h = T / n
    ks = np.arange(len(rk.t) - n - 1, len(rk.t) - 1)  # last period
    d = _core.Dynamics(robot)
    eff = np.empty((n, 3))
    for j, k in enumerate(ks):
        y = np.r_[rk.q[k, :3], rk.u[k, :3]]
        acc = (rk.u[k + 1, :3] - rk.u[k - 1, :3]) / (2 * h)
        lift, plate = d.prescribed(rk.t[k], y, core, "lift"), d.prescribed(rk.t[k], y, core, "plate")
        dl = lift["udot"][:3] - plate["udot"][:3]
        w = 1.0 if dl @ dl < 1e-20 else float(np.clip((acc - plate["udot"][:3]) @ dl / (dl @ dl), 0, 1))
        eff[j] = w * lift["tau"] + (1 - w) * plate["tau"]
    win = 40
    a = cv.tau[ks].reshape(-1, win, 3).mean(1)
    b = eff.reshape(-1, win, 3).mean(1)
    amp_a, amp_b = np.ptp(a, axis=0) / 2, np.ptp(b, axis=0) / 2
    assert (cv.branch[ks] == 2).sum() > 200  # sliding for a good part of the period
    np.testing.assert_allclose(amp_a, amp_b, rtol=2e-3)
    assert np.abs(a - b).max() < 5e-3 * amp_b.max()


# --------------------------------------------------------------------------
# 6. load models by hand
# --------------------------------------------------------------------------
@pytest.mark.parametrize("alpha_deg", [5.0, -5.0, 12.0, -14.9])
@pytest.mark.parametrize("chord_deg", [0.0, 23.0, -140.0])
def test_fluke_lift_branch_by_hand(robot, alpha_deg, chord_deg):
    phi = math.radians(chord_deg)
    e = unit(phi)
    U = 0.83
    v = U * unit(phi + math.radians(alpha_deg))
    (fx, fy), alpha, branch = _core.fluke_force(robot, v, e)
    assert branch == 0
    assert alpha == pytest.approx(math.radians(alpha_deg), abs=1e-14)
    ref, _ = spec_fluke(v, e)
    np.testing.assert_allclose([fx, fy], ref, rtol=1e-12, atol=1e-14)
    # numbers written out for alpha = 5 deg along x0: a = pi, C_L = pi alpha
    if chord_deg == 0.0 and alpha_deg == 5.0:
        a5 = math.radians(5.0)
        qA = 0.5 * 1000 * U**2 * 3.24e-2
        cl = math.pi * a5
        cd = cl**2 / (2 * math.pi) + 0.02
        assert fx == pytest.approx(qA * (cl * math.sin(a5) - cd * math.cos(a5)), rel=1e-12)
        assert fy == pytest.approx(qA * (-cl * math.cos(a5) - cd * math.sin(a5)), rel=1e-12)


@pytest.mark.parametrize("alpha_deg", [5.0, -5.0, 10.0, -10.0])
def test_lift_gives_forward_thrust_for_either_sign(alpha_deg):
    """Chord along x0, the fluke moving forward and up (alpha > 0) or forward and down
    (alpha < 0): the lift (force component normal to v) points forward (+x0); with no
    profile drag the whole force does."""
    r = rd.config_robot(rd.load_config(overrides=["hydro.C_Dx=0"]))
    e = np.array([1.0, 0.0])
    v = 1.2 * unit(math.radians(alpha_deg))
    (fx, fy), alpha, branch = _core.fluke_force(r, v, e)
    assert branch == 0 and math.copysign(1, alpha) == math.copysign(1, alpha_deg)
    f = np.array([fx, fy])
    vhat = v / np.linalg.norm(v)
    lift = f - (f @ vhat) * vhat
    assert lift[0] > 0 and fx > 0
    assert f @ vhat < 0  # the drag part opposes the motion
    np.testing.assert_allclose(f, spec_fluke(v, e, c_dx=0.0)[0], rtol=1e-12)
    # the lift pushes the fluke back toward alpha = 0 (against v_perp)
    assert np.sign(lift[1]) == -np.sign(v[1])


@pytest.mark.parametrize("alpha_deg", [30.0, -30.0, 15.001, -90.0, 170.0, -120.0])
@pytest.mark.parametrize("plate_model", ["paper", "sin"])
def test_fluke_plate_branch_by_hand(alpha_deg, plate_model):
    r = rd.config_robot(rd.load_config(overrides=[f'hydro.plate_model="{plate_model}"']))
    chord = math.radians(-37.0)
    e = unit(chord)
    n = np.array([-e[1], e[0]])
    U = 0.64
    v = U * unit(chord + math.radians(alpha_deg))
    (fx, fy), alpha, branch = _core.fluke_force(r, v, e)
    assert branch == 1
    assert alpha == pytest.approx(math.radians(alpha_deg), abs=1e-12)
    mag = 0.5 * 1000 * U**2 * 3.24e-2 * 1.28
    if plate_model == "sin":
        mag *= abs(math.sin(math.radians(alpha_deg)))
    expected = -math.copysign(1, alpha_deg) * mag * n
    np.testing.assert_allclose([fx, fy], expected, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose([fx, fy], spec_fluke(v, e, plate=plate_model)[0], rtol=1e-12, atol=1e-15)
    # the fixed-branch regimes give the same, and the blend interpolates
    np.testing.assert_allclose(_core.fluke_force(r, v, e, "plate")[0], expected, rtol=1e-12, atol=1e-15)
    lift_ref, _ = spec_fluke(v, e, regime="lift")
    np.testing.assert_allclose(_core.fluke_force(r, v, e, "lift")[0], lift_ref, rtol=1e-12, atol=1e-15)
    (bx, by), _, bb = _core.fluke_force(r, v, e, "blend", 0.3)
    assert bb == 2
    np.testing.assert_allclose([bx, by], 0.3 * lift_ref + 0.7 * expected, rtol=1e-12, atol=1e-15)


def test_fluke_stall_threshold_and_zero_speed(robot):
    e = unit(0.4)
    for a_deg, branch in ((14.999, 0), (15.001, 1), (-14.999, 0), (-15.001, 1)):
        assert _core.fluke_force(robot, 0.7 * unit(0.4 + math.radians(a_deg)), e)[2] == branch
    (fx, fy), _, _ = _core.fluke_force(robot, [0.0, 0.0], e)
    assert fx == 0.0 and fy == 0.0
    # a different stall angle moves the threshold
    r = rd.config_robot(rd.load_config(overrides=["hydro.alpha_stall_deg=25"]))
    assert _core.fluke_force(r, 0.7 * unit(0.4 + math.radians(20.0)), e)[2] == 0


def test_head_and_plate_drag_by_hand(robot):
    # head along x0, moving forward and up: v_par = 0.5, v_perp = 0.2
    v, e = np.array([0.5, 0.2]), np.array([1.0, 0.0])
    fx, fy = _core.head_drag(robot, v, e)
    assert fx == pytest.approx(-0.5 * 1000 * 0.0155 * 0.295 * 0.25, rel=1e-13)   # -0.5715625 N
    assert fy == pytest.approx(-0.5 * 1000 * 6.72e-2 * 0.5 * 0.04, rel=1e-13)    # -0.672 N
    # rotated head, moving backward and down relative to its axis
    phi = math.radians(30.0)
    e = unit(phi)
    n = np.array([-e[1], e[0]])
    v = -0.3 * e - 0.4 * n
    f = np.array(_core.head_drag(robot, v, e))
    np.testing.assert_allclose(f, 0.5 * 1000 * (0.0155 * 0.295 * 0.09 * e + 6.72e-2 * 0.5 * 0.16 * n), rtol=1e-13)
    # tail plate: only the normal component, C_N = 1.28, A = 4.255e-3
    for link in (2, 3):
        f = np.array(_core.plate_drag(robot, link, v, e))
        np.testing.assert_allclose(f, 0.5 * 1000 * 4.255e-3 * 1.28 * 0.16 * n, rtol=1e-13)
    with pytest.raises(ValueError, match="link"):
        _core.plate_drag(robot, 4, v, e)


def test_buoyancy_moment_by_hand(robot):
    for phi in (0.0, 0.3, -1.1, 2.5):
        assert _core.buoyancy_moment(robot, phi) == pytest.approx(-7.23 * 9.81 * 0.01 * math.sin(phi),
                                                                   rel=1e-14, abs=1e-16)
    r = rd.config_robot(rd.load_config(overrides=["hydro.d=-0.02", "hydro.g=9.0"]))
    assert _core.buoyancy_moment(r, 0.3) == pytest.approx(7.23 * 9.0 * 0.02 * math.sin(0.3), rel=1e-14)


def test_dynamics_applies_loads_at_the_right_points(robot):
    """At random states the loads inside the dynamics equal the formulas of docs/model.md applied
    with the velocity of O1, H2, H3, H4 and the axis of each link."""
    rng = np.random.default_rng(19)
    d = _core.Dynamics(robot)
    hi = idx(robot, HYDRO_POINTS)
    seen = set()
    for _ in range(300):
        q, u = random_qu(rng)
        tau = rng.normal(0, 1, 3)
        e = d.torque_driven(np.r_[q, u], tau, "auto")
        vel = robot.model.velocities(q, u, robot.p)[hi]
        ph = phis(q)
        L = e["loads"].reshape(-1)
        np.testing.assert_allclose(L[0:2], spec_head_drag(vel[0], unit(ph[0])), rtol=1e-12, atol=1e-13)
        assert L[2] == pytest.approx(-7.23 * 9.81 * 0.01 * math.sin(ph[0]), rel=1e-12, abs=1e-15)
        for i in (1, 2):
            np.testing.assert_allclose(L[3 * i:3 * i + 2], spec_plate_drag(vel[i], unit(ph[i])),
                                       rtol=1e-12, atol=1e-13)
            assert L[3 * i + 2] == 0.0
        ref, alpha = spec_fluke(vel[3], unit(ph[3]))
        np.testing.assert_allclose(L[9:11], ref, rtol=1e-12, atol=1e-13)
        assert L[11] == 0.0
        assert e["alpha"] == pytest.approx(alpha, abs=1e-13)
        seen.add(e["branch"])
        np.testing.assert_array_equal(L[12:], tau)
    assert seen == {0, 1}


@pytest.mark.parametrize("switch", ["head_drag", "tail_drag", "fluke_force", "buoyancy"])
def test_load_switches(switch):
    """Each switch off zeroes exactly its loads; all off leaves only the joint torques."""
    r_on = rd.config_robot(rd.load_config())
    r_off = rd.config_robot(rd.load_config(overrides=[f"hydro.{switch}=false"]))
    r_none = rd.config_robot(rd.load_config(overrides=VACUUM))
    slots = {"head_drag": [0, 1], "tail_drag": [3, 4, 6, 7], "fluke_force": [9, 10], "buoyancy": [2]}[switch]
    rng = np.random.default_rng(23)
    for _ in range(20):
        q, u = random_qu(rng)
        y, tau = np.r_[q, u], rng.normal(0, 1, 3)
        on = _core.Dynamics(r_on).torque_driven(y, tau)["loads"]
        off = _core.Dynamics(r_off).torque_driven(y, tau)["loads"]
        none = _core.Dynamics(r_none).torque_driven(y, tau)
        assert np.all(np.abs(on[slots]) > 0)
        assert np.all(off[slots] == 0.0)
        keep = np.setdiff1d(np.arange(15), slots)
        np.testing.assert_array_equal(off[keep], on[keep])
        assert np.all(none["loads"][:12] == 0.0)
        np.testing.assert_array_equal(none["loads"][12:], tau)
        assert none["load_power"] == 0.0 and none["drag_power"] == 0.0


# --------------------------------------------------------------------------
# 7. bad inputs
# --------------------------------------------------------------------------
def test_bad_inputs_give_clear_errors(cfg, robot, fitted):
    with pytest.raises(rd.ConfigError, match=r"hydro\.nope"):
        rd.load_config(overrides=["hydro.nope=1"])
    with pytest.raises(rd.ConfigError, match=r"foo"):
        rd.load_config(overrides=["foo.bar=1"])
    with pytest.raises(rd.ConfigError, match=r"robot\.mass"):
        rd.config_robot(rd.load_config(overrides=["robot.mass=[7.23, -1, 0.0845, 0.4845]"]))
    with pytest.raises(rd.ConfigError, match=r"plate_model"):
        rd.load_config(overrides=['hydro.plate_model="wedge"'])
    with pytest.raises(ValueError, match=r"rtol"):
        rd.simulate(cfg, robot=robot, periods=1, rtol=-1)
    with pytest.raises(ValueError, match=r"atol"):
        rd.simulate(cfg, robot=robot, periods=1, atol=0.0)
    with pytest.raises(ValueError, match=r"y0.*finite"):
        rd.simulate(cfg, robot=robot, periods=1, y0=[0, 0, math.nan, 0, 0, 0])
    with pytest.raises(ValueError, match=r"y0.*6"):
        rd.simulate(cfg, robot=robot, periods=1, y0=[0, 0, 0])
    two = _core.FourierGait.sinusoids(OMEGA, [0.1, 0.2], [0.0, 0.0])
    with pytest.raises(ValueError, match=r"gait has 2 joints"):
        rd.simulate(cfg, robot=robot, gait=two, periods=1)
    d = _core.Dynamics(robot)
    with pytest.raises(ValueError, match=r"joints"):
        d.prescribed(0.1, np.zeros(6), two)
    for periods in (0, -2.0, math.nan):
        with pytest.raises(ValueError, match=r"periods"):
            rd.simulate(cfg, robot=robot, periods=periods)
    with pytest.raises(ValueError, match=r"regime"):
        d.prescribed(0.1, np.zeros(6), fitted[1], "stalled")
    with pytest.raises(ValueError, match=r"regime"):
        d.torque_driven(np.zeros(12), np.zeros(3), "turbulent")
    with pytest.raises(ValueError, match=r"regime"):
        _core.fluke_force(robot, [1.0, 0.0], [1.0, 0.0], "stall")
    with pytest.raises(ValueError, match=r"y must be finite"):
        d.torque_driven(np.r_[math.nan, np.zeros(11)], np.zeros(3))
    with pytest.raises(ValueError, match=r"integrator"):
        rd.simulate(cfg, robot=robot, periods=1, integrator="euler")
    with pytest.raises(ValueError, match=r"torque table.*3 joint columns"):
        rd.simulate(cfg, robot=robot, periods=1, torques=([0.0, 1.0], np.zeros((2, 2))))
    with pytest.raises(ValueError, match=r"sample_times"):
        rd.simulate(cfg, robot=robot, periods=1, sample_times=[0.2, 0.1])
    with pytest.raises(ValueError, match=r"rk4_steps_per_period"):
        rd.simulate(cfg, robot=robot, periods=1, integrator="rk4", rk4_steps_per_period=1001)


# --------------------------------------------------------------------------
# 8. outputs
# --------------------------------------------------------------------------
@pytest.fixture(scope="module")
def short_run(cfg, robot, fitted):
    # CVODE: its last-period figures come from the samples (test_summary_fields);
    # the one-step methods' dense figures are checked in test_integrators.py.
    return rd.simulate(cfg, robot=robot, gait=fitted[0], periods=3, samples_per_period=40, integrator="cvode")


def test_sample_count_and_times(cfg, robot, fitted, short_run):
    res = short_run
    T = fitted[1].period
    assert len(res.t) == 3 * 40 + 1
    np.testing.assert_allclose(res.t, np.arange(121) * T / 40, rtol=0, atol=1e-12)
    S = len(res.t)
    shapes = {"q": (S, 6), "u": (S, 6), "udot": (S, 6), "tau": (S, 3), "positions": (S, 12, 2),
              "link_force": (S, 4, 2), "link_moment": (S, 4), "alpha": (S,), "branch": (S,), "power": (S,),
              "kinetic_energy": (S,), "load_power": (S,), "drag_power": (S,)}
    for key, shape in shapes.items():
        assert getattr(res, key).shape == shape, key
        assert np.all(np.isfinite(getattr(res, key))), key
    # non-integer periods: round(periods * spp) + 1 samples, the last at the end
    r2 = rd.simulate(cfg, robot=robot, gait=fitted[0], periods=2.5, samples_per_period=20)
    assert len(r2.t) == 51 and r2.t[-1] == pytest.approx(2.5 * T, rel=1e-12)
    # rest start (docs/model.md §8)
    th, dth, _ = fitted[1].eval(0.0)
    np.testing.assert_array_equal(res.q[0, :3], 0.0)
    np.testing.assert_array_equal(res.u[0, :3], 0.0)
    np.testing.assert_allclose(res.q[0, 3:], th, atol=1e-15)
    np.testing.assert_allclose(np.diff(res.u[0, 2:]), dth, atol=1e-13)


def test_positions_consistent_with_geometry(robot, short_run):
    res = short_run
    Ls = np.asarray(robot.robot.length)
    c = np.asarray(robot.robot.mass_centre)
    hc = np.asarray(robot.robot.hydro_centre)
    for k in range(len(res.t)):
        q = res.q[k]
        ph = phis(q)
        P = {n: res.point(n)[k] for n in res.point_names}
        np.testing.assert_allclose(P["O1"], q[:2], atol=1e-14)
        np.testing.assert_allclose(P["nose"] - P["O1"], 0.5 * Ls[0] * unit(ph[0]), atol=1e-14)
        np.testing.assert_allclose(P["O1"] - P["J1"], 0.5 * Ls[0] * unit(ph[0]), atol=1e-14)
        assert np.linalg.norm(P["nose"] - P["J1"]) == pytest.approx(Ls[0], rel=1e-13)
        for i in (2, 3, 4):
            Jp, Ji = P[f"J{i - 1}"], P[f"J{i}"]
            assert np.linalg.norm(Jp - Ji) == pytest.approx(Ls[i - 1], rel=1e-13)
            np.testing.assert_allclose(Jp - Ji, Ls[i - 1] * unit(ph[i - 1]), atol=1e-14)
            np.testing.assert_allclose(P[f"G{i}"], Jp - c[i - 1] * Ls[i - 1] * unit(ph[i - 1]), atol=1e-14)
            np.testing.assert_allclose(P[f"H{i}"], Jp - hc[i - 1] * Ls[i - 1] * unit(ph[i - 1]), atol=1e-14)
    # nose to fluke tip along the chain is the body length
    np.testing.assert_allclose(robot.total_length, Ls.sum())
    assert robot.total_mass == pytest.approx(7.23 + 2 * 8.45e-2 + 0.4845)


def test_summary_fields(robot, short_run):
    res = short_run
    s = res.summary
    T = s["period"]
    assert T == pytest.approx(1 / 2.22, rel=1e-12)
    assert s["duration"] == pytest.approx(3 * T)
    for key in ("mean_speed", "mean_power", "settle_time", "wall_time", "duration"):
        assert math.isfinite(s[key]), key
    assert all(math.isfinite(x) for x in s["period_mean_speed"] + s["torque_amplitude_from_rest"] + list(s["y_end"]))
    assert len(s["period_mean_speed"]) == 3 and len(s["torque_amplitude_from_rest"]) == 3 and len(s["y_end"]) == 6
    assert s["rhs_evals"] > 0 and s["steps"] > 0
    # mean speed = x(end) / duration; period means from x at the period boundaries
    assert s["mean_speed"] == pytest.approx(res.q[-1, 0] / s["duration"], rel=1e-12)
    xb = res.q[::40, 0]
    np.testing.assert_allclose(s["period_mean_speed"], np.diff(xb) / T, rtol=1e-10)
    np.testing.assert_allclose(s["y_end"], np.r_[res.q[-1, :3], res.u[-1, :3]], rtol=0, atol=1e-14)
    # torque amplitude: half peak-to-peak over the last period's samples
    last = res.tau[-41:]
    np.testing.assert_allclose(s["torque_amplitude_from_rest"], np.ptp(last, axis=0) / 2, rtol=1e-12)
    # mean power: trapezoid mean of the joint power over the last period
    p = res.power[-41:]
    assert s["mean_power"] == pytest.approx(np.trapezoid(p, res.t[-41:]) / T, rel=1e-9)
    assert 0 <= s["settle_time"] <= s["duration"] + 1e-12


def test_save_round_trip(tmp_path, short_run):
    res = short_run
    files = res.save(tmp_path / "out")
    with np.load(files["npz"]) as z:
        for key in ("t", "q", "u", "udot", "tau", "positions", "link_force", "alpha", "power",
                    "kinetic_energy", "load_power", "drag_power", "branch"):
            np.testing.assert_array_equal(z[key], getattr(res, key))
        assert list(z["point_names"]) == res.point_names
    with open(files["summary"]) as fh:
        summary = json.load(fh)
    assert summary["mean_speed"] == res.summary["mean_speed"]
    assert summary["torque_amplitude_from_rest"] == list(res.summary["torque_amplitude_from_rest"])
    with open(files["csv"], newline="") as fh:
        rows = list(csv.reader(fh))
    header, body = rows[0], np.array(rows[1:], dtype=float)
    assert body.shape == (len(res.t), len(header))
    col = {name: body[:, i] for i, name in enumerate(header)}
    np.testing.assert_array_equal(col["t_s"], res.t)
    np.testing.assert_array_equal(col["x_m"], res.q[:, 0])
    np.testing.assert_array_equal(col["theta4_rad"], res.q[:, 5])
    np.testing.assert_array_equal(col["tau2_n_m"], res.tau[:, 1])
    np.testing.assert_array_equal(col["J4_y_m"], res.point("J4")[:, 1])
    np.testing.assert_array_equal(col["branch"], res.branch)
    if "config" in files:
        with open(files["config"]) as fh:
            assert json.load(fh)["hydro"]["C_N"] == [0.5, 1.28, 1.28, 1.28]


# --- regressions from the code review ------------------------------------------

def test_run_ends_at_t_end_for_fractional_periods(cfg):
    """The last stop is t0 + periods T even when the sample grid stops short of it."""
    for periods, spp in ((2.4, 1), (0.4, 1), (2.5, 3)):
        r = rd.simulate(cfg, periods=periods, samples_per_period=spp)
        T = r.summary["period"]
        assert r.t[-1] == pytest.approx(periods * T, rel=1e-12)
        assert r.summary["mean_speed"] == pytest.approx(r.q[-1, 0] / (periods * T), rel=1e-12)
        assert r.summary["y_end"][0] == r.q[-1, 0]


def test_dynamics_gait_cache_is_per_profile_not_per_address(robot, fitted):
    """Temporaries reuse addresses; the cached gait values must not leak across them."""
    core = fitted[1]
    y = np.array([0.0, 0.0, 0.05, 0.6, -0.03, 1.3])
    d = _core.Dynamics(robot)
    got = [d.prescribed(0.1, y, core.with_fluke(k, 0.0))["q"][-1] for k in (0.5, 1.0, 2.0)]
    want = [_core.Dynamics(robot).prescribed(0.1, y, core.with_fluke(k, 0.0))["q"][-1] for k in (0.5, 1.0, 2.0)]
    np.testing.assert_allclose(got, want, rtol=0, atol=0)
    assert got[2] == pytest.approx(4 * got[0], rel=1e-12)


def test_robot_parameters_cannot_be_mutated_from_python(robot):
    rho, area = robot.params["hydro.rho"], list(robot.robot.area)
    p = robot.params
    p.set_number("hydro.rho", float("nan"))
    r = robot.robot
    r.area = [0.0] * len(area)
    assert robot.params["hydro.rho"] == rho and list(robot.robot.area) == area


def test_simulation_error_carries_the_time_reached(cfg, fitted):
    with pytest.raises(rd.SimulationError) as info:
        rd.simulate(cfg, gait=fitted[1].with_fluke(1e6, 0.0), periods=1)
    assert 0 < info.value.t_reached < fitted[1].period
    assert "t = " in str(info.value)


def test_failed_steady_state_reports_no_cycle_figures(robot, fitted):
    s = _core.steady_state(robot, fitted[1], tol=1e-17, max_newton=2, fallback_periods=5)
    assert s["status"] == "failed" and "residual" in s["message"]
    assert math.isnan(s["mean_speed"]) and math.isnan(s["mean_power"]) and s["torque_amplitude"] == []


def test_result_pickles_and_copies(cfg):
    import copy
    import pickle

    r = rd.simulate(cfg, periods=1)
    for other in (pickle.loads(pickle.dumps(r)), copy.deepcopy(r)):
        np.testing.assert_array_equal(other.tau, r.tau)
        assert other.summary["mean_speed"] == r.summary["mean_speed"]
