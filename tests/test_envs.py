"""The control-step API (_core.TorqueStepper, StepperBatch; docs/model.md §17) and the Gymnasium
environment robodolphin/Swim-v0 (robodolphin.envs; docs/envs.md)."""

from __future__ import annotations

import subprocess
import sys
import warnings

import numpy as np
import pytest

gymnasium = pytest.importorskip("gymnasium")
from gymnasium.utils.env_checker import check_env  # noqa: E402

import robodolphin as rd  # noqa: E402
from robodolphin import _core  # noqa: E402
from robodolphin.envs import ENV_ID, SwimEnv, SwimVectorEnv  # noqa: E402

N = 4
NU = N + 2


@pytest.fixture(scope="module")
def robot():
    return rd.config_robot(rd.default_config())


def swim_state():
    """A swimming state: the end of 3 periods of the prescribed gait from rest, and its joint torques."""
    cfg = rd.default_config()
    res = rd.simulate(cfg, periods=3, samples_per_period=4)
    q, u = np.asarray(res.q)[-1], np.asarray(res.u)[-1]
    return np.concatenate([q, u]), np.asarray(res.tau)[-1]


def test_import_robodolphin_stays_light():
    code = "import sys, robodolphin; assert 'gymnasium' not in sys.modules and 'robodolphin.envs' not in sys.modules"
    subprocess.run([sys.executable, "-c", code], check=True)


def test_registered_and_checker_passes():
    env = gymnasium.make(ENV_ID, episode_steps=5)
    assert env.spec.id == ENV_ID
    with warnings.catch_warnings():
        # The checker recommends a [-1, 1] action Box and finite observation bounds; ours is in N m and
        # the state is unbounded, by design (docs/envs.md; MuJoCo's Swimmer-v5 has the same bounds).
        warnings.filterwarnings("ignore", message=".*symmetric and normalized.*")
        warnings.filterwarnings("ignore", message=".*Box observation space (minimum|maximum) value is.*")
        check_env(env.unwrapped, skip_render_check=True)
        check_env(SwimEnv(observe_alpha=True, episode_steps=5), skip_render_check=True)


def test_same_seed_same_trajectory_other_seed_differs():
    def run(seed):
        env = SwimEnv(episode_steps=50)
        env.action_space.seed(11)
        obs, _ = env.reset(seed=seed)
        out = [obs]
        for _ in range(8):
            obs, r, *_ = env.step(env.action_space.sample())
            out.append(np.append(obs, r))
        return np.concatenate(out)
    a, b, c = run(5), run(5), run(6)
    assert np.array_equal(a, b)
    assert not np.array_equal(a, c)


def test_zero_torque_from_rest_stays_at_rest():
    env = SwimEnv(init_noise=0.0)
    obs, _ = env.reset(seed=0)
    assert np.all(obs == 0.0)
    for _ in range(5):
        obs, r, term, trunc, info = env.step(np.zeros(N - 1))
        assert not term
        assert np.all(obs == 0.0) and r == 0.0 and info["abs_work"] == 0.0 and info["x"] == 0.0
        assert info["stop_work"] == 0.0 and info["damping_work"] == 0.0


def test_vector_env_equals_single_envs_any_thread_count():
    B, steps = 3, 7  # episode_steps 3: two autoresets per sub-environment inside the run
    kw = dict(episode_steps=3, observe_alpha=True)
    ref = gymnasium.vector.SyncVectorEnv([lambda: SwimEnv(**kw) for _ in range(B)])
    vecs = [SwimVectorEnv(B, threads=t, **kw) for t in (1, 2)]
    rng = np.random.default_rng(2)
    acts = rng.uniform(-1.0, 1.0, size=(steps, B, N - 1))
    o_ref, _ = ref.reset(seed=40)
    outs = [v.reset(seed=40)[0] for v in vecs]
    for o in outs:
        assert np.array_equal(o, o_ref)
    for a in acts:
        r_ref = ref.step(a)
        for v in vecs:
            r = v.step(a)
            for got, want in zip(r[:4], r_ref[:4]):
                assert np.array_equal(got, want)
            for key in ("forward_speed", "abs_work", "x"):
                # SyncVectorEnv leaves a key out when no sub-environment has it (all resetting).
                m = r_ref[4].get("_" + key, np.zeros(B, dtype=bool))
                assert np.array_equal(r[4]["_" + key], m), key
                if m.any():
                    assert np.array_equal(r[4][key][m], r_ref[4][key][m]), key


def test_vector_env_make_vec_and_reset_mask():
    envs = gymnasium.make_vec(ENV_ID, num_envs=2, vectorization_mode="vector_entry_point", episode_steps=4)
    obs, _ = envs.reset(seed=1)
    obs2, *_ = envs.step(np.full((2, N - 1), 0.3))
    again, _ = envs.reset(options={"reset_mask": np.array([False, True])})
    assert np.array_equal(again[0], obs2[0]) and not np.array_equal(again[1], obs2[1])


def test_reward_terms_and_energy_is_the_integrated_joint_power(robot):
    """The reward's energy term: the absolute joint work int sum_k |tau_k theta_k'| dt of the step,
    against the same integral over a dense CVODE run of the torque-driven chain (an independent
    integrator and quadrature), from a swimming state with torques that reverse the joints' motion."""
    y0, tau_gait = swim_state()
    tau = np.array([0.4, -0.7, 0.9])
    dt = 0.08
    st = _core.TorqueStepper(robot, dt=dt, torque_limit=[1.0])
    st.reset(y0)
    info = st.step(tau)
    assert info.ok and info.events >= 0
    ts = np.linspace(0.0, dt, 4001)
    res = rd.simulate(robot=robot, y0=y0, torques=([0.0, dt], np.vstack([tau, tau])), sample_times=ts,
                      periods=dt / rd.config_gait(rd.default_config()).period, integrator="cvode", rtol=1e-10,
                      atol=1e-12)
    u = np.asarray(res.u)
    omega = np.diff(u[:, 2:], axis=1)  # theta_(k+1)' = phi_(k+1)' - phi_k'
    p_abs = np.abs(omega * tau).sum(axis=1)
    p_net = (omega * tau).sum(axis=1)
    integral = lambda p: float(np.sum(0.5 * (p[1:] + p[:-1]) * np.diff(ts)))  # noqa: E731
    # Both quadratures share the step's end state with CVODE's run.
    assert np.allclose(st.state, np.concatenate([np.asarray(res.q)[-1], u[-1]]), rtol=1e-6, atol=1e-8)
    assert np.sign(omega).min() < 0 < np.sign(omega).max()  # |.| is not the signed work here
    assert info.abs_work == pytest.approx(integral(p_abs), rel=1e-5)
    assert info.net_work == pytest.approx(integral(p_net), rel=1e-5, abs=1e-8)
    assert info.dx == pytest.approx(res.q[-1][0] - y0[0], rel=1e-6)
    # And the environment's reward is made of them as documented.
    env = SwimEnv(dt=dt, w_energy=0.25, init_noise=0.0, k_stop=0.0, c_stop=0.0)  # the plain stepper above
    env.reset(seed=0)
    env._stepper.reset(y0)
    _, r, _, _, inf = env.step(tau)
    assert inf["abs_work"] == info.abs_work and inf["forward_speed"] == info.dx / dt
    assert r == pytest.approx(info.dx / dt - 0.25 * info.abs_work / dt, rel=1e-14)


def test_torque_limit_clips(robot):
    y0, _ = swim_state()
    a = _core.TorqueStepper(robot, dt=0.04, torque_limit=[0.5, 0.6, 0.7])
    b = _core.TorqueStepper(robot, dt=0.04, torque_limit=[0.5, 0.6, 0.7])
    a.reset(y0)
    b.reset(y0)
    ia = a.step(np.array([5.0, -0.2, -9.0]))
    ib = b.step(np.array([0.5, -0.2, -0.7]))
    assert ia.clipped == 2 and ib.clipped == 0
    assert np.array_equal(a.state, b.state) and ia.abs_work == ib.abs_work


def test_alpha_observation_is_the_fluke_angle_of_attack(robot):
    y0, _ = swim_state()
    env = SwimEnv(observe_alpha=True)
    env.reset(seed=0)
    env._stepper.reset(y0)
    obs = env._observation()
    assert obs.shape == (2 * N + 3,)
    ev = _core.Dynamics(robot).torque_driven(y0, np.zeros(N - 1))
    assert obs[-1] == pytest.approx(ev["alpha"], abs=1e-15)
    # The body velocity in the head's frame: the speed along e_1 and across it.
    th = y0[2]
    assert obs[N] == pytest.approx(np.cos(th) * y0[NU] + np.sin(th) * y0[NU + 1])
    assert np.allclose(obs[N + 3:N + 2 + N], np.diff(y0[NU + 2:]))


def test_failed_lane_fails_alone(robot):
    batch = _core.StepperBatch(robot, 2, dt=0.04, torque_limit=[1.0])
    y0, _ = swim_state()
    batch.reset(0, y0)
    batch.reset(1, y0)
    out = batch.step(np.array([[0.1, 0.2, np.nan], [0.1, 0.2, 0.3]]), threads=2)
    assert list(out["ok"]) == [False, True]
    assert "torque 3 is not finite" in out["messages"][0]
    assert np.array_equal(batch.states()[0], y0)


@pytest.mark.parametrize("kwargs, words", [
    (dict(dt=0.0), "dt must be in (0, 1]"),
    (dict(dt=2.0), "dt must be in (0, 1]"),
    (dict(episode_steps=0), "episode_steps must be in [1, 10000000]"),
    (dict(episode_steps=2.5), "episode_steps must be an integer"),
    (dict(torque_limit=-1.0), "torque_limit must be in (0, 10000]"),
    (dict(torque_limit=[1.0, 2.0]), "torque_limit must be one number or 3"),
    (dict(w_energy=-0.1), "w_energy must be in [0, 1e+06]"),
    (dict(init_noise=2.0), "init_noise must be in [0, 1]"),
    (dict(observe_alpha="yes"), "observe_alpha must be True or False"),
    (dict(action="fin"), "action must be one of 'torque', 'cpg'"),
    (dict(rtol=2.0), "rtol"),
    (dict(integrator="euler"), "integrator must be 'dopri5' or 'rk4'"),
    (dict(integrator="rk4", substeps=0), "substeps must be in [1, 100000]"),
    (dict(joint_limit_deg=0.0), "joint_limit_deg must be in (0, 180]"),
    (dict(joint_limit_deg=181.0), "joint_limit_deg must be in (0, 180]"),
    (dict(k_stop=-1.0), "k_stop must be in [0, 1e+06]"),
    (dict(c_stop=float("nan")), "c_stop must be in [0, 1e+06]"),
    (dict(c_joint=-0.1), "c_joint must be in [0, 1e+06]"),
    (dict(threads=-1), "threads must be in [0, 256]"),
    (dict(num_envs=0), "num_envs must be in [1, 65536]"),
])
def test_bad_settings_one_line(kwargs, words):
    vector = "threads" in kwargs or "num_envs" in kwargs
    with pytest.raises(ValueError) as e:
        SwimVectorEnv(**kwargs) if vector else SwimEnv(**kwargs)
    msg = str(e.value)
    assert words in msg and "\n" not in msg


def test_bad_robot_and_action_one_line():
    cfg = rd.load_config(overrides=['actuator.model="position_servo"'])
    with pytest.raises(rd.ConfigError, match='actuator.model must be "ideal"'):
        SwimEnv(cfg)
    env = SwimEnv()
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action must be 3 finite joint torques"):
        env.step(np.array([0.0, np.inf, 0.0]))
    with pytest.raises(ValueError, match="dt must be in"):
        _core.TorqueStepper(rd.config_robot(rd.default_config()), dt=-1.0, torque_limit=[1.0])


def test_cmaes_example_beats_random():
    """examples/swim_cmaes.py, three generations on 1 s episodes: CMA-ES's best linear policy earns more
    than the random policy on the same episodes."""
    sys.path.insert(0, str(__import__("pathlib").Path(__file__).resolve().parents[1] / "examples"))
    try:
        import swim_cmaes
    finally:
        sys.path.pop(0)
    r = swim_cmaes.train(generations=3, seconds=1.0, popsize=6, verbose=False)
    assert len(r["history"]) == 3 and r["wall_s"] > 0
    assert r["best_return"] > r["random_return"]


def test_rk4_converges_to_dopri5(robot):
    """The fixed-step option: one control step from a swimming state with held torques and no stall
    switch inside it, RK4's error against dopri5 at rtol 1e-12 falls as h^4 (16x per halving; > 10x
    asserted).  (With a switch inside the step the unlocated hard switch costs the order: docs/envs.md.)"""
    y0, _ = swim_state()
    tau = np.array([0.3, 0.2, 0.1])
    ref = _core.TorqueStepper(robot, dt=0.02, torque_limit=[2.0], rtol=1e-12, atol=1e-14)
    ref.reset(y0)
    assert ref.step(tau).events == 0
    errs = []
    for sub in (4, 8, 16):
        s = _core.TorqueStepper(robot, dt=0.02, torque_limit=[2.0], integrator="rk4", substeps=sub)
        s.reset(y0)
        info = s.step(tau)
        assert info.ok and info.rhs_evals == 4 * sub
        errs.append(np.abs(s.state - ref.state).max())
    assert errs[0] / errs[1] > 10 and errs[1] / errs[2] > 10, errs


def test_joint_stops_hold_the_max_torque():
    """The default stops (+-100 deg, k_stop 20 N m/rad, c_stop 0.1 N m s/rad) under the default torque
    limit (2 N m) on every joint, the signs alternating, held 1.5 s from rest: the joints reach the
    stops at about 100 rad/s and none passes its stop by more than 0.6 rad (measured 0.47: the impact's
    kinetic energy, 1/2 I w^2 = 0.55 J for the lightest joint, into the spring, with the actuator still
    pushing), and at the end each sits past it by 0.05-0.15 rad (the static k_stop penetration is
    2 / 20 = 0.1 rad; the fluid's share is small).  Without stops the same torques spin the joints far
    past 100 deg."""
    tau = np.array([2.0, -2.0, 2.0])
    lim = np.radians(100.0)
    env = SwimEnv(init_noise=0.0, episode_steps=100)
    env.reset(seed=0)
    angles = []
    for _ in range(38):
        _, _, term, _, info = env.step(tau)
        assert not term, info.get("failure")
        angles.append(env._stepper.state[3:NU].copy())
    angles = np.array(angles)
    past = np.abs(angles) - lim
    assert past.max() < 0.6, past.max()
    assert np.all(np.sign(angles[-1]) == np.sign(tau))
    assert np.all((past[-1] > 0.05) & (past[-1] < 0.15)), past[-1]
    free = SwimEnv(init_noise=0.0, k_stop=0.0, c_stop=0.0)
    free.reset(seed=0)
    for _ in range(38):
        free.step(tau)
    assert np.abs(free._stepper.state[3:NU]).max() > lim + 1.0


def test_elastic_stops_do_no_net_work(robot):
    """A spring-only stop (c_stop 0) is conservative: its work over a run from inside the stops equals
    minus its stored energy after every step, 1/2 k_stop sum_k d_k^2 (d_k the penetration), to the
    integrator's tolerance, while the joints hit the stop and bounce (general non-zero torques).  With
    c_stop and c_joint the stops' and the damping's work are dissipative (< 0), and the actuators' work
    (the reward's term) stays apart: reported as before, the same formula."""
    k, lim = 30.0, np.radians(40.0)
    st = _core.TorqueStepper(robot, dt=0.04, torque_limit=[2.0], joint_limit=lim, k_stop=k)
    st.reset(np.zeros(2 * NU))
    taus = np.array([[1.5, -1.2, 0.8], [-1.0, 1.4, -0.6], [0.9, 0.7, -1.3]])
    w_stop, stored, gaps = 0.0, [], []
    for i in range(30):
        info = st.step(taus[(i // 5) % 3])
        assert info.ok and info.damping_work == 0.0
        w_stop += info.stop_work
        d = np.maximum(np.abs(st.state[3:NU]) - lim, 0.0)
        stored.append(0.5 * k * float(np.sum(d**2)))
        gaps.append(abs(w_stop + stored[-1]))
    assert max(stored) > 0.5  # J: the joints were pressed into the stops, hard
    # the integrator's error (rtol 1e-8) accumulated over 30 steps and the stops' kinks
    assert max(gaps) < 1e-5 * max(stored), (max(gaps), max(stored))  # measured 8e-7 of it
    damped = _core.TorqueStepper(robot, dt=0.04, torque_limit=[2.0], joint_limit=lim, k_stop=k, c_stop=0.1,
                                 c_joint=0.01)
    damped.reset(np.zeros(2 * NU))
    w_stop, w_damp = 0.0, 0.0
    for i in range(30):
        info = damped.step(taus[(i // 5) % 3])
        assert info.ok and info.damping_work < 0.0
        w_stop += info.stop_work
        w_damp += info.damping_work
    d = np.maximum(np.abs(damped.state[3:NU]) - lim, 0.0)
    assert w_stop < -0.5 * k * float(np.sum(d**2))  # the stops' damper dissipated energy


def test_env_without_stops_is_the_plain_stepper(robot):
    """k_stop = c_stop = c_joint = 0: the env's stepper is the plain torque-driven chain, bit for bit."""
    env = SwimEnv(k_stop=0.0, c_stop=0.0, init_noise=0.0)
    env.reset(seed=0)
    plain = _core.TorqueStepper(robot, dt=0.04, torque_limit=[2.0])
    plain.reset(np.zeros(2 * NU))
    rng = np.random.default_rng(3)
    for _ in range(10):
        tau = rng.uniform(-2.0, 2.0, size=N - 1)
        env.step(tau)
        plain.step(tau)
    assert np.array_equal(env._stepper.state, plain.state)
