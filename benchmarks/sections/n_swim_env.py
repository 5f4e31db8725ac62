"""Benchmark section n: the Gymnasium environment robodolphin/Swim-v0 against Gymnasium's MuJoCo
Swimmer-v5 at the same control step (benchmarks/README.md).

Both environments are stepped by the same Python loop with actions drawn uniformly from their action
spaces (seeded), unwrapped (the environment's own step; no TimeLimit/checker wrappers), episodes
reset when they end.  Swimmer-v5's control step is frame_skip 4 x timestep 0.01 s = 0.04 s; Swim-v0
runs at that dt, with its joint stops (the default, at +-100 deg as Swimmer-v5's joint ranges) and
without.  Figures: environment steps per wall second and simulated seconds per wall second,
and their ratio (target: Swim-v0 >= 3x per simulated second); the CPG action (action="cpg": random
drives, and the fitted gait's drive held); where a step's time goes (the environment's step against
its C++ stepper's call alone on the same actions: the difference is the Python layer); then B = 8
environments: SwimVectorEnv (one C++ call per step, 1 and 2 threads) against SyncVectorEnv of 8
Swimmer-v5.
"""

from __future__ import annotations

import time

import numpy as np

from common import median, timed

KEY = "n_swim_env"
TITLE = "Gymnasium environment vs MuJoCo Swimmer-v5"


def _loop(env, steps: int, seed: int = 0):
    env.action_space.seed(seed)
    env.reset(seed=seed)
    acts = [env.action_space.sample() for _ in range(steps)]

    def go():
        env.reset(seed=seed)
        for a in acts:
            _, _, term, trunc, _ = env.step(a)
            if term or trunc:
                env.reset()
    return go


def _vec_loop(env, steps: int, seed: int = 0):
    env.action_space.seed(seed)
    acts = [env.action_space.sample() for _ in range(steps)]

    def go():
        env.reset(seed=seed)
        for a in acts:
            env.step(a)
    return go


def _rate(go, steps: int, repeats: int, dt: float, lanes: int = 1):
    runs = [timed(go)[:2] for _ in range(repeats)]
    wall = median([r[0] for r in runs])
    return {"wall_s": wall, "steps_per_s": lanes * steps / wall, "sim_s_per_wall_s": lanes * steps * dt / wall,
            "cpu_s": median([r[1] for r in runs])}


def _profile(env, n: int) -> dict:
    """Integrator steps and RHS evaluations per control step, the share of control steps that end
    with a joint past its stop, and the median joint rate (rad/s), over n random-action steps."""
    stepper, c = env._stepper, env.config
    stepper.reset(c.initial_state(np.random.default_rng(0)))
    rng = np.random.default_rng(1)
    lim = np.radians(c.joint_limit_deg)
    evals, isteps, beyond, rates = [], [], [], []
    for _ in range(n):
        info = stepper.step(rng.uniform(-c.torque_limit, c.torque_limit))
        y = stepper.state
        evals.append(info.rhs_evals)
        isteps.append(info.steps)
        beyond.append(bool(np.any(np.abs(y[3:c.links + 2]) > lim)))
        rates.append(np.abs(np.diff(y[c.links + 4:])).max())
    return {"rhs_evals_per_step": float(np.mean(evals)), "integrator_steps_per_step": float(np.mean(isteps)),
            "share_past_stop": float(np.mean(beyond)), "median_max_joint_rate_rad_s": float(np.median(rates))}


def _fixed_loop(env, steps: int, action, seed: int = 0):
    def go():
        env.reset(seed=seed)
        for _ in range(steps):
            _, _, term, trunc, _ = env.step(action)
            if term or trunc:
                env.reset()
    return go


def _profile_cpg(env, n: int, action=None) -> dict:
    """Integrator steps, RHS evaluations and failed steps per control step of the CPG action, over n
    random drives (or the given one held)."""
    env.action_space.seed(3)
    env.reset(seed=0)
    st = env._stepper
    evals, isteps, failed = [], [], 0
    for _ in range(n):
        _, info = st.step(env.action_space.sample() if action is None else action)
        evals.append(info.rhs_evals)
        isteps.append(info.steps)
        failed += not info.ok
    return {"rhs_evals_per_step": float(np.mean(evals)), "integrator_steps_per_step": float(np.mean(isteps)),
            "failed_steps": failed}


def _split(env, twin, steps: int, seed: int = 0) -> dict:
    """Microseconds per step: the environment's step, its C++ stepper's call alone (the integration;
    the CPG stepper's call returns the observation too), and their difference, the Python layer.
    Interleaved: env and its twin (the same settings and seed, so the same states) take each action
    in turn, one by its env.step, the other by its stepper's call, and the medians over the steps
    are of pairs measured under the same load.  twin None: a peer (Swimmer-v5), its step only."""
    env.action_space.seed(seed)
    acts = [env.action_space.sample() for _ in range(steps)]
    env.reset(seed=seed)
    clock = time.perf_counter
    if twin is None:
        w = []
        for a in acts:
            t0 = clock()
            _, _, term, trunc, _ = env.step(a)
            w.append(clock() - t0)
            if term or trunc:
                env.reset()
        return {"env_step_us": 1e6 * median(w)}
    twin.reset(seed=seed)
    st = twin._stepper
    w, c, d = [], [], []
    for a in acts:
        t0 = clock()
        _, _, term, trunc, _ = env.step(a)
        t1 = clock()
        st.step(a)
        t2 = clock()
        w.append(t1 - t0)
        c.append(t2 - t1)
        d.append((t1 - t0) - (t2 - t1))
        if term or trunc:
            break
    return {"env_step_us": 1e6 * median(w), "core_step_us": 1e6 * median(c), "python_us": 1e6 * median(d),
            "steps": len(w)}


def _describe(r: dict) -> str:
    return (f"{r['steps_per_s']:.0f} steps/s, {r['sim_s_per_wall_s']:.0f} simulated s per wall s "
            f"({r['integrator_steps_per_step']:.1f} integrator steps, {r['rhs_evals_per_step']:.0f} RHS per control "
            f"step; {100 * r['share_past_stop']:.0f}% of steps end past a stop; median largest joint rate "
            f"{r['median_max_joint_rate_rad_s']:.1f} rad/s)")


def run(S, quick: bool, nproc: int = 1) -> dict:
    import gymnasium

    import robodolphin.envs  # noqa: F401  (registers robodolphin/Swim-v0)
    from robodolphin.envs import SwimEnv, SwimVectorEnv

    steps = 100 if quick else 1500
    repeats = 1 if quick else 3
    out: dict = {"steps": steps, "repeats": repeats, "policy": "uniform random actions (seeded)"}
    ours = SwimEnv()
    dt = ours.config.dt
    go = _loop(ours, steps)
    go()  # warm-up
    out["swim"] = _rate(go, steps, repeats, dt)
    # What the integrator does per control step (the same kind of actions, one more pass), with the
    # joint stops on (the default) and off.
    out["swim"].update(_profile(ours, min(steps, 300)))
    off = SwimEnv(k_stop=0.0, c_stop=0.0)
    go = _loop(off, steps)
    go()
    out["swim_no_stops"] = _rate(go, steps, repeats, dt)
    out["swim_no_stops"].update(_profile(off, min(steps, 300)))
    out["dt"] = dt
    figures = [[f"Swim-v0, 1 env (dopri5 rtol 1e-8, dt 0.04 s, joint stops at +-{ours.config.joint_limit_deg:g} deg)",
                _describe(out["swim"])],
               ["Swim-v0, 1 env, no joint stops (k_stop = c_stop = 0)", _describe(out["swim_no_stops"])]]
    # The CPG action: random drives, and the fitted gait's drive (1, 1, 0) held.
    cpg = SwimEnv(action="cpg")
    go = _loop(cpg, steps)
    go()
    out["swim_cpg"] = _rate(go, steps, repeats, dt)
    out["swim_cpg"].update(_profile_cpg(cpg, min(steps, 300)))
    held = np.array([1.0, 1.0, 0.0])
    go = _fixed_loop(cpg, steps, held)
    go()
    out["swim_cpg_fitted"] = _rate(go, steps, repeats, dt)
    out["swim_cpg_fitted"].update(_profile_cpg(cpg, min(steps, 300), held))
    for key, what in (("swim_cpg", "random drives"), ("swim_cpg_fitted", "the fitted gait's drive (1, 1, 0) held")):
        r = out[key]
        figures.append([f"Swim-v0 action=\"cpg\", 1 env, {what}",
                        f"{r['steps_per_s']:.0f} steps/s, {r['sim_s_per_wall_s']:.0f} simulated s per wall s "
                        f"({r['integrator_steps_per_step']:.1f} integrator steps, {r['rhs_evals_per_step']:.0f} RHS per "
                        f"control step; {r['failed_steps']} failed steps)"])
    # Where a step's time goes.
    for key, kw in (("split_torque", {}), ("split_cpg", {"action": "cpg"})):
        out[key] = _split(SwimEnv(**kw), SwimEnv(**kw), min(steps, 500))
        r = out[key]
        figures.append([f"Swim-v0 step's time, {'torque' if key == 'split_torque' else 'cpg'} action (random actions)",
                        f"{r['env_step_us']:.1f} us per step: the C++ stepper's call {r['core_step_us']:.1f} us, "
                        f"the Python layer {r['python_us']:.1f} us (medians over {r['steps']} interleaved steps)"])
    loose = SwimEnv(rtol=1e-6, atol=1e-8)
    go = _loop(loose, steps)
    go()
    out["swim_rtol_1e-6"] = _rate(go, steps, repeats, dt)
    figures.append(["Swim-v0, 1 env, rtol 1e-6",
                    f"{out['swim_rtol_1e-6']['steps_per_s']:.0f} steps/s, "
                    f"{out['swim_rtol_1e-6']['sim_s_per_wall_s']:.0f} simulated s per wall s"])
    for sub in (4, 16):
        go = _loop(SwimEnv(integrator="rk4", substeps=sub), steps)
        go()
        out[f"swim_rk4_{sub}"] = _rate(go, steps, repeats, dt)
    # RK4's one-step error on the random policy's states: from each state of a dopri5 trajectory,
    # one control step by rk4 (4 and 16 substeps) and by dopri5 at rtol 1e-12, the same torques.
    from robodolphin import _core
    robot = ours.config.robot
    lim = ours.config.torque_limit
    args = ours.config.stepper_args()  # the env's: its joint stops included
    walker = _core.TorqueStepper(robot, **args)
    walker.reset(ours.config.initial_state(np.random.default_rng(0)))
    rng = np.random.default_rng(2)
    err = {4: [], 16: []}
    for _ in range(20 if quick else 200):
        y, tau = walker.state, rng.uniform(-lim, lim)
        ref = _core.TorqueStepper(robot, **{**args, "rtol": 1e-12, "atol": 1e-14})
        ref.reset(y)
        r = ref.step(tau)
        for sub in err:
            s = _core.TorqueStepper(robot, **{**args, "integrator": "rk4", "substeps": sub})
            s.reset(y)
            q = s.step(tau)
            # the forward speed of the step (m/s) and the joint rates at its end (rad/s)
            err[sub].append((abs(q.dx - r.dx) / dt, float(np.abs(s.state[-3:] - ref.state[-3:]).max()),
                             float(np.abs(ref.state[-3:]).max())))
        walker.step(tau)
    for sub, e in err.items():
        e = np.array(e)
        out[f"rk4_{sub}_error"] = {"speed_median_m_s": float(np.median(e[:, 0])), "speed_max_m_s": float(e[:, 0].max()),
                                   "rate_median_rad_s": float(np.median(e[:, 1])), "rate_max_rad_s": float(e[:, 1].max()),
                                   "rate_scale_median_rad_s": float(np.median(e[:, 2]))}
    r4 = out["rk4_4_error"]
    figures.append(["Swim-v0, 1 env, rk4 4 substeps (Swimmer-v5's own scheme: RK4, 4 x 0.01 s)",
                    f"{out['swim_rk4_4']['steps_per_s']:.0f} steps/s, {out['swim_rk4_4']['sim_s_per_wall_s']:.0f} simulated "
                    f"s per wall s; one-step error against dopri5 1e-12 on random-policy states: speed median "
                    f"{r4['speed_median_m_s']:.1e} (max {r4['speed_max_m_s']:.1e}) m/s, joint rates median "
                    f"{r4['rate_median_rad_s']:.1e} (max {r4['rate_max_rad_s']:.1e}) rad/s of a typical "
                    f"{r4['rate_scale_median_rad_s']:.1f}"])
    r16 = out["rk4_16_error"]
    figures.append(["Swim-v0, 1 env, rk4 16 substeps (the rk4 default)",
                    f"{out['swim_rk4_16']['steps_per_s']:.0f} steps/s, {out['swim_rk4_16']['sim_s_per_wall_s']:.0f} "
                    f"simulated s per wall s; one-step error: speed median {r16['speed_median_m_s']:.1e} (max "
                    f"{r16['speed_max_m_s']:.1e}) m/s, joint rates median {r16['rate_median_rad_s']:.1e} (max "
                    f"{r16['rate_max_rad_s']:.1e}) rad/s"])
    B = 8
    for threads in (1, 2):
        venv = SwimVectorEnv(B, threads=threads)
        go = _vec_loop(venv, max(steps // B, 10))
        go()
        out[f"swim_vec{B}_threads{threads}"] = _rate(go, max(steps // B, 10), repeats, dt, lanes=B)
        r = out[f"swim_vec{B}_threads{threads}"]
        figures.append([f"SwimVectorEnv, {B} envs, {threads} thread(s)",
                        f"{r['steps_per_s']:.0f} env steps/s, {r['sim_s_per_wall_s']:.0f} simulated s per wall s"])
    try:
        import mujoco  # noqa: F401
        swimmer = gymnasium.make("Swimmer-v5").unwrapped
    except Exception as e:  # noqa: BLE001 - the peer is optional (bash scripts/run.sh bench installs it)
        out["swimmer"] = {"available": False, "reason": repr(e)}
        figures.append(["Swimmer-v5 (MuJoCo)", f"not available ({e!r}); no ratio"])
        out["figures"] = figures
        return out
    sdt = float(swimmer.dt)
    out["swimmer_dt"] = sdt
    go = _loop(swimmer, steps)
    go()
    out["swimmer"] = _rate(go, steps, repeats, sdt)
    out["swimmer"]["mujoco"] = mujoco.__version__
    sw = out["swimmer"]
    figures.append([f"Swimmer-v5 (MuJoCo {mujoco.__version__}), 1 env, dt {sdt:g} s",
                    f"{sw['steps_per_s']:.0f} steps/s, {sw['sim_s_per_wall_s']:.0f} simulated s per wall s"])
    ratio = out["swim"]["sim_s_per_wall_s"] / sw["sim_s_per_wall_s"]
    out["ratio_per_simulated_second"] = ratio
    figures.append(["Swim-v0 / Swimmer-v5, simulated s per wall s (target >= 3)",
                    f"{ratio:.2f}x (no stops: {out['swim_no_stops']['sim_s_per_wall_s'] / sw['sim_s_per_wall_s']:.2f}x, "
                    f"rtol 1e-6: {out['swim_rtol_1e-6']['sim_s_per_wall_s'] / sw['sim_s_per_wall_s']:.2f}x, "
                    f"rk4 4 substeps: {out['swim_rk4_4']['sim_s_per_wall_s'] / sw['sim_s_per_wall_s']:.2f}x, "
                    f"16: {out['swim_rk4_16']['sim_s_per_wall_s'] / sw['sim_s_per_wall_s']:.2f}x)"])
    figures.append(["Swim-v0 action=\"cpg\" / Swimmer-v5, simulated s per wall s",
                    f"random drives {out['swim_cpg']['sim_s_per_wall_s'] / sw['sim_s_per_wall_s']:.2f}x, the fitted "
                    f"gait's drive held {out['swim_cpg_fitted']['sim_s_per_wall_s'] / sw['sim_s_per_wall_s']:.2f}x"])
    out["cpg_ratio_per_simulated_second"] = out["swim_cpg"]["sim_s_per_wall_s"] / sw["sim_s_per_wall_s"]
    sw_split = _split(swimmer, None, min(steps, 500))
    out["swimmer_step_us"] = sw_split["env_step_us"]
    figures.append(["Swimmer-v5 step's time (random actions)", f"{sw_split['env_step_us']:.1f} us per step"])
    sync = gymnasium.vector.SyncVectorEnv([lambda: gymnasium.make("Swimmer-v5").unwrapped for _ in range(B)])
    go = _vec_loop(sync, max(steps // B, 10))
    go()
    out[f"swimmer_sync{B}"] = _rate(go, max(steps // B, 10), repeats, sdt, lanes=B)
    r = out[f"swimmer_sync{B}"]
    figures.append([f"SyncVectorEnv of {B} Swimmer-v5",
                    f"{r['steps_per_s']:.0f} env steps/s, {r['sim_s_per_wall_s']:.0f} simulated s per wall s; "
                    f"SwimVectorEnv 1 thread / it: "
                    f"{out[f'swim_vec{B}_threads1']['sim_s_per_wall_s'] / r['sim_s_per_wall_s']:.2f}x"])
    out["figures"] = figures
    return out
