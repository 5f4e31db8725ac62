"""The CPG action of the swim environment (action="cpg", robodolphin/SwimCPG-v0; _core.CpgStepper,
CpgStepperBatch; docs/model.md §17 (the CPG action), docs/envs.md): the chain prescribed by the CPG's output, the
CPG's states in the same ODE, the drive held over a control step."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

gymnasium = pytest.importorskip("gymnasium")
from gymnasium.utils.env_checker import check_env  # noqa: E402

import robodolphin as rd  # noqa: E402
from robodolphin import _core  # noqa: E402
from robodolphin.envs import CPG_ENV_ID, ENV_ID, SwimEnv, SwimVectorEnv  # noqa: E402

N = 4
J = N - 1
DEFAULT = np.array([1.0, 1.0, 0.0])  # frequency ratio, amplitude, common offset (deg): the fitted gait


def cpg_cfg(**gait):
    cfg = rd.default_config()
    return {**cfg, "gait": {**cfg["gait"], **gait}}


def test_registered_and_checker_passes():
    env = gymnasium.make(CPG_ENV_ID, episode_steps=5)
    assert env.unwrapped.config.action == "cpg"
    assert gymnasium.make(ENV_ID, action="cpg", episode_steps=5).unwrapped.config.action == "cpg"
    with warnings.catch_warnings():
        # The checker recommends a [-1, 1] action Box and finite observation bounds; the drive's Box is
        # in its own units (ratio, 1, deg) and the body state is unbounded, by design (docs/envs.md).
        warnings.filterwarnings("ignore", message=".*symmetric and normalized.*")
        warnings.filterwarnings("ignore", message=".*Box observation space (minimum|maximum) value is.*")
        check_env(env.unwrapped, skip_render_check=True)
        check_env(SwimEnv(action="cpg", cpg_offsets="joint", observe_alpha=True, episode_steps=5),
                  skip_render_check=True)
    e = SwimEnv(action="cpg", cpg_offsets="joint", observe_alpha=True)
    assert e.action_space.shape == (2 + J,) and e.observation_space.shape == (2 * N + 3 + 3 * J,)


def test_constant_action_is_one_continuous_cpg_run():
    """A constant drive held step after step is the CPG run of that drive (rd.simulate, gait.generator
    "cpg", from the same rest state): the state carries over (the CPG's included), to the integrator's
    tolerance.  Also maps the action's units: ratio x the fitted frequency, the amplitude, deg."""
    dt, steps = 0.04, 25
    for action, keys in ((DEFAULT, {}),
                         (np.array([1.3, 0.8, 5.0]), dict(cpg_frequency_ratio=1.3, cpg_amplitude=0.8,
                                                          cpg_offset_deg=[5.0, 5.0, 5.0]))):
        env = SwimEnv(action="cpg", init_noise=0.0, dt=dt)
        env.reset(seed=0)
        xs = [env.step(action)[4]["x"] for _ in range(steps)]
        cfg = cpg_cfg(generator="cpg", **keys)
        period = 1.0 / (action[0] * env.config.base_frequency)
        ts = dt * np.arange(1, steps + 1)
        res = rd.simulate(cfg, periods=steps * dt / period, sample_times=ts)
        assert np.abs(np.asarray(res.q)[:, 0] - xs).max() < 1e-7
        # The whole state, the CPG's included, against the core's run of the same CPG and drive.
        cpg = env.config.cpg.with_drive(frequency=1 / period, amplitude=action[1], offset=[math.radians(action[2])] * J)
        core = _core.simulate(env.config.robot, cpg.gait(), periods=steps * dt / period, sample_times=ts)
        y = env._stepper.state
        assert np.abs(y - np.asarray(core.y_end)).max() < 1e-6
        assert env._stepper.frequency == pytest.approx(action[0] * env.config.base_frequency, rel=1e-15)


def test_default_drive_from_the_locked_state_swims_the_fitted_gait():
    """From its locked state the CPG at the default drive is the fitted gait (docs/model.md §18): the
    environment's motion equals rd.simulate of the plain Fourier gait from the same rest state (an
    independent gait evaluation), and its absolute joint work over the last period that run's (the
    prescribed motion's torques, by the trapezoidal rule on its samples)."""
    cfg = cpg_cfg(cpg_start="locked")
    T = rd.config_gait(cfg).period
    per, periods = 10, 2
    env = SwimEnv(cfg, action="cpg", init_noise=0.0, dt=T / per)
    env.reset(seed=0)
    out = [env.step(DEFAULT) for _ in range(per * periods)]
    xs = np.array([o[4]["x"] for o in out])
    res = rd.simulate(cfg, periods=periods, sample_times=T / per * np.arange(1, per * periods + 1))
    assert res.config["gait"]["generator"] == "fourier"
    q = np.asarray(res.q)
    assert np.abs(q[:, 0] - xs).max() < 1e-7
    assert np.abs(q[-1, 3:] - out[-1][0][1:N]).max() < 1e-9  # the joint angles observed: the gait's
    # E_abs over the last period against the trapezoid of |tau_k theta_k'| on a dense run of the
    # fitted gait (its torques from simulate's outputs).
    ts = np.linspace(0.0, periods * T, 4001)[1:]
    dense = rd.simulate(cfg, periods=periods, sample_times=ts)
    last = ts >= (periods - 1) * T - 1e-12
    p_abs = np.abs(np.asarray(dense.tau) * np.diff(np.asarray(dense.u)[:, 2:], axis=1)).sum(axis=1)[last]
    e_dense = float(np.sum(0.5 * (p_abs[1:] + p_abs[:-1]) * np.diff(ts[last])))
    assert sum(o[4]["abs_work"] for o in out[-per:]) == pytest.approx(e_dense, rel=1e-5)
    rewards = np.array([o[1] for o in out])
    speeds = np.array([o[4]["forward_speed"] for o in out])
    assert np.allclose(rewards, speeds - env.config.w_energy * np.array([o[4]["mean_abs_power"] for o in out]),
                       rtol=1e-14, atol=1e-15)


def test_same_seed_same_trajectory_other_seed_differs():
    def run(seed):
        env = SwimEnv(action="cpg", episode_steps=50)
        env.action_space.seed(11)
        obs, _ = env.reset(seed=seed)
        out = [obs]
        for _ in range(6):
            obs, r, *_ = env.step(env.action_space.sample())
            out.append(np.append(obs, r))
        return np.concatenate(out)
    a, b, c = run(5), run(5), run(6)
    assert np.array_equal(a, b)
    assert not np.array_equal(a, c)


def test_vector_env_equals_single_envs_any_thread_count():
    B, steps = 3, 7  # episode_steps 3: two autoresets per sub-environment inside the run
    kw = dict(action="cpg", episode_steps=3, observe_alpha=True, cpg_offsets="joint")
    ref = gymnasium.vector.SyncVectorEnv([lambda: SwimEnv(**kw) for _ in range(B)])
    vecs = [SwimVectorEnv(B, threads=t, **kw) for t in (1, 2)]
    space = ref.single_action_space
    rng = np.random.default_rng(2)
    acts = rng.uniform(space.low, space.high, size=(steps, B, 2 + J))
    o_ref, _ = ref.reset(seed=40)
    for v in vecs:
        assert np.array_equal(v.reset(seed=40)[0], o_ref)
    for a in acts:
        r_ref = ref.step(a)
        for v in vecs:
            r = v.step(a)
            for got, want in zip(r[:4], r_ref[:4]):
                assert np.array_equal(got, want)
            m = r_ref[4].get("_abs_work", np.zeros(B, dtype=bool))
            if m.any():
                assert np.array_equal(r[4]["abs_work"][m], r_ref[4]["abs_work"][m])
    envs = gymnasium.make_vec(CPG_ENV_ID, num_envs=2, vectorization_mode="vector_entry_point", episode_steps=4)
    assert envs.single_action_space.shape == (3,)


def test_observation_and_clipping():
    env = SwimEnv(action="cpg", init_noise=0.0)
    env.reset(seed=0)
    for _ in range(5):
        obs, *_ = env.step(np.array([1.2, 0.9, 3.0]))
    y = env._stepper.state
    s = y[6:]
    cpg = env.config.cpg.with_drive(frequency=env._stepper.frequency, amplitude=0.9, offset=[math.radians(3.0)] * J)
    q, qd, _ = cpg.output(s)
    th, c, sn = y[2], math.cos(y[2]), math.sin(y[2])
    want = np.concatenate([[th], q, [c * y[3] + sn * y[4], c * y[4] - sn * y[3], y[5]], qd,
                           np.cos(s[:J]), np.sin(s[:J]), s[J:2 * J]])
    assert np.allclose(obs, want, rtol=1e-14, atol=1e-15)
    # An action beyond the Box is the action at its bounds, bit for bit, and counted.
    a, b = SwimEnv(action="cpg"), SwimEnv(action="cpg")
    a.reset(seed=1)
    b.reset(seed=1)
    oa, ra, _, _, ia = a.step(np.array([9.0, -1.0, 50.0]))
    ob, rb, _, _, ib = b.step(a.action_space.high * [1, 0, 1])
    assert ia["clipped"] == 3 and ib["clipped"] == 0
    assert np.array_equal(oa, ob) and ra == rb


@pytest.mark.parametrize("kwargs, words", [
    (dict(action="fin"), "action must be one of 'torque', 'cpg'"),
    (dict(cpg_offsets="each"), "cpg_offsets must be one of 'common', 'joint'"),
    (dict(frequency_ratio_range=(0.0, 1.0)), "frequency_ratio_range must be in (0, "),
    (dict(frequency_ratio_range=(1.0, 9.5)), "frequency_ratio_range must be in (0, "),
    (dict(frequency_ratio_range=(1.5, 1.0)), "frequency_ratio_range must have low <= high"),
    (dict(frequency_ratio_range=1.0), "frequency_ratio_range must be (low, high)"),
    (dict(amplitude_range=(-1.0, 1.0)), "amplitude_range must be in [0, 10]"),
    (dict(offset_range_deg=(-100.0, 0.0)), "offset_range_deg must be in [-90, 90]"),
    (dict(integrator="rk4"), "integrator must be 'dopri5' with action='cpg'"),
])
def test_bad_settings_one_line(kwargs, words):
    with pytest.raises(ValueError) as e:
        SwimEnv(**{"action": "cpg", **kwargs})
    msg = str(e.value)
    assert words in msg and "\n" not in msg


def test_bad_action_one_line():
    env = SwimEnv(action="cpg")
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action must be 3 finite numbers"):
        env.step(np.array([1.0, np.nan, 0.0]))
    with pytest.raises(ValueError, match="action must be 3 finite numbers"):
        env.step(np.ones(4))


def test_random_drives_swim_without_failure():
    """A new frequency makes the joint rates jump (the phase rate is 2 pi f): the fluke's branch is
    picked afresh there, so 100 random drives from rest integrate without a failed step (before,
    a sliding branch carried across such a jump drove the step size to underflow within 30 steps)."""
    env = SwimEnv(action="cpg")
    env.action_space.seed(0)
    env.reset(seed=0)
    for _ in range(100):
        obs, r, term, trunc, info = env.step(env.action_space.sample())
        assert not term, info.get("failure")
        assert np.all(np.isfinite(obs))


def test_cmaes_example_on_the_drive_beats_random():
    """examples/swim_cmaes.py --action cpg, two generations on 1 s episodes: the best drive policy
    earns more than random drives on the same episodes."""
    import sys
    sys.path.insert(0, str(__import__("pathlib").Path(__file__).resolve().parents[1] / "examples"))
    try:
        import swim_cmaes
    finally:
        sys.path.pop(0)
    r = swim_cmaes.train(generations=2, seconds=1.0, popsize=4, action="cpg", verbose=False)
    assert len(r["history"]) == 2 and r["best_return"] > r["random_return"]
