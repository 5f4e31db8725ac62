"""Train a linear swimming policy for robodolphin/Swim-v0 with CMA-ES (docs/envs.md).

    python examples/swim_cmaes.py [--generations 40] [--seconds 4] [--seed 0] [--action torque|cpg]

The torque policy maps the observation and a clock at the paper gait's frequency to joint torques:

    tau = clip(W [obs, sin(w t), cos(w t), 1], -torque_limit, torque_limit)

(W: joints x (obs + 3) numbers).  With ``--action cpg`` the policy sets the CPG's drive about the
fitted gait's (the CPG is its own clock):

    drive = clip((1, 1, 0) + W [obs, 1], low, high)     (frequency ratio, amplitude, offset in deg)

(W: 3 x (obs + 1) numbers; W = 0, CMA-ES's start, is the fitted gait).  CMA-ES (the ``cmaes`` package, as robodolphin's gait optimizer)
searches W; each generation's candidates swim at once, one per sub-environment of a SwimVectorEnv
(one C++ call steps them all).  A candidate's fitness is its episode return (the sum of
mean forward speed minus w_energy times mean absolute joint power, per step).  The random policy
(uniform torques in the Box) is scored on the same episodes.  Prints the best return, the random
policy's, the best policy's mean forward speed (m/s) and the wall time.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from cmaes import CMA

import robodolphin as rd
from robodolphin.envs import SwimVectorEnv


def features(obs: np.ndarray, t: float, omega: float) -> np.ndarray:
    """(B, obs + 3): the observations, sin(w t), cos(w t) and 1."""
    B = obs.shape[0]
    clock = np.broadcast_to([np.sin(omega * t), np.cos(omega * t), 1.0], (B, 3))
    return np.concatenate([obs, clock], axis=1)


def episode_returns(env: SwimVectorEnv, policy, steps: int, seed: int, omega: float) -> tuple[np.ndarray, np.ndarray]:
    """Each sub-environment's return over ``steps`` steps from reset(seed), and its mean forward speed (m/s)."""
    obs, _ = env.reset(seed=seed)
    total = np.zeros(env.num_envs)
    x = np.zeros(env.num_envs)
    for k in range(steps):
        obs, reward, term, trunc, info = env.step(policy(obs, k * env.config.dt))
        total += reward
        x = info["x"]
        if term.any():  # a failed integration ends that candidate's episode where it is
            raise RuntimeError(f"integration failed: {info['failure'][term][0]}")
    return total, x / (steps * env.config.dt)


def train(generations: int = 40, seconds: float = 4.0, seed: int = 0, popsize: int = 12, sigma: float = 0.1,
          w_energy: float = 0.0, action: str = "torque",
          verbose: bool = True) -> dict:
    """CMA-ES on the linear policy; returns the best and the random policy's returns, the best
    policy's mean forward speed (m/s), the generations' best returns and the wall time (s)."""
    if not (isinstance(generations, int) and 1 <= generations <= 10000):
        raise ValueError(f"generations must be an integer in [1, 10000], got {generations!r}")
    if not 0 < seconds <= 600:
        raise ValueError(f"seconds must be in (0, 600], got {seconds!r}")
    if not (isinstance(popsize, int) and 2 <= popsize <= 1000):
        raise ValueError(f"popsize must be an integer in [2, 1000], got {popsize!r}")
    if not 0 < sigma <= 10:
        raise ValueError(f"sigma must be in (0, 10], got {sigma!r}")
    if action not in ("torque", "cpg"):
        raise ValueError(f"action must be 'torque' or 'cpg', got {action!r}")
    if action == "cpg":
        return _train_cpg(generations, seconds, seed, popsize, sigma, w_energy, verbose)
    t0 = time.perf_counter()
    omega = rd.config_gait(rd.default_config()).omega  # the paper gait's, rad/s
    env = SwimVectorEnv(popsize, episode_steps=10**6, w_energy=w_energy, init_noise=0.0)  # the same start: a deterministic fitness
    dt, lim = env.config.dt, env.config.torque_limit
    steps = max(1, int(round(seconds / dt)))
    J, F = env.config.joints, env.single_observation_space.shape[0] + 3

    rng = np.random.default_rng(seed)
    random_returns, _ = episode_returns(env, lambda o, t: rng.uniform(-lim, lim, size=(popsize, J)), steps, seed, omega)

    opt = CMA(mean=np.zeros(J * F), sigma=sigma, seed=seed, population_size=popsize)
    best, best_w, history = -np.inf, None, []
    for g in range(generations):
        cands = np.array([opt.ask() for _ in range(popsize)])
        W = cands.reshape(popsize, J, F)

        def policy(obs, t):
            return np.clip(np.einsum("bjf,bf->bj", W, features(obs, t, omega)), -lim, lim)

        returns, _ = episode_returns(env, policy, steps, seed, omega)
        opt.tell([(c, -r) for c, r in zip(cands, returns)])  # cmaes minimizes
        i = int(np.argmax(returns))
        if returns[i] > best:
            best, best_w = float(returns[i]), W[i].copy()
        history.append(float(returns.max()))
        if verbose:
            print(f"generation {g + 1:3d}: best return {returns.max():8.3f}, mean {returns.mean():8.3f}")
    Wb = np.broadcast_to(best_w, (popsize, J, F))
    _, speed = episode_returns(env, lambda o, t: np.clip(np.einsum("bjf,bf->bj", Wb, features(o, t, omega)), -lim, lim),
                               steps, seed, omega)
    return {"best_return": best, "random_return": float(random_returns.mean()),
            "best_speed": float(speed[0]), "history": history, "episode_s": steps * dt,
            "wall_s": time.perf_counter() - t0}


def _train_cpg(generations, seconds, seed, popsize, sigma, w_energy, verbose) -> dict:
    """CMA-ES on the linear drive policy about the fitted gait's drive (action="cpg")."""
    t0 = time.perf_counter()
    env = SwimVectorEnv(popsize, action="cpg", episode_steps=10**6, w_energy=w_energy, init_noise=0.0)
    space = env.single_action_space
    dt, low, high = env.config.dt, space.low, space.high
    steps = max(1, int(round(seconds / dt)))
    A, F = space.shape[0], env.single_observation_space.shape[0] + 1
    d0 = np.array([1.0, 1.0, 0.0])  # the fitted gait's drive

    def drives(W):
        return lambda obs, t: np.clip(d0 + np.einsum("baf,bf->ba", W, np.concatenate([obs, np.ones((len(obs), 1))], 1)),
                                      low, high)

    rng = np.random.default_rng(seed)
    random_returns, _ = episode_returns(env, lambda o, t: rng.uniform(low, high, size=(popsize, A)), steps, seed, 0.0)
    fitted_returns, fitted_speed = episode_returns(env, drives(np.zeros((popsize, A, F))), steps, seed, 0.0)
    opt = CMA(mean=np.zeros(A * F), sigma=sigma, seed=seed, population_size=popsize)
    best, best_w, history = -np.inf, None, []
    for g in range(generations):
        cands = np.array([opt.ask() for _ in range(popsize)])
        W = cands.reshape(popsize, A, F)
        returns, _ = episode_returns(env, drives(W), steps, seed, 0.0)
        opt.tell([(c, -r) for c, r in zip(cands, returns)])
        i = int(np.argmax(returns))
        if returns[i] > best:
            best, best_w = float(returns[i]), W[i].copy()
        history.append(float(returns.max()))
        if verbose:
            print(f"generation {g + 1:3d}: best return {returns.max():8.3f}, mean {returns.mean():8.3f}")
    _, speed = episode_returns(env, drives(np.broadcast_to(best_w, (popsize, A, F))), steps, seed, 0.0)
    return {"best_return": best, "random_return": float(random_returns.mean()),
            "fitted_return": float(fitted_returns[0]), "fitted_speed": float(fitted_speed[0]),
            "best_speed": float(speed[0]), "history": history, "episode_s": steps * dt,
            "wall_s": time.perf_counter() - t0}


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--generations", type=int, default=40)
    ap.add_argument("--seconds", type=float, default=4.0, help="episode length, s of simulated time")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--action", choices=("torque", "cpg"), default="torque",
                    help="joint torques, or the CPG's drive about the fitted gait's")
    a = ap.parse_args(argv)
    try:
        r = train(a.generations, a.seconds, a.seed, action=a.action)
    except ValueError as e:
        ap.exit(2, f"swim_cmaes.py: error: {e}\n")
    print(f"best return {r['best_return']:.3f} (random policy: {r['random_return']:.3f}) over {r['episode_s']:.1f} s "
          f"episodes; best policy's mean forward speed {r['best_speed']:.3f} m/s; took {r['wall_s']:.1f} s wall")
    if "fitted_return" in r:
        print(f"the fitted gait's drive held: return {r['fitted_return']:.3f}, mean forward speed "
              f"{r['fitted_speed']:.3f} m/s")


if __name__ == "__main__":
    main()
