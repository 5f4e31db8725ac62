"""B swim environments stepped in one C++ call (``_core.StepperBatch``, the GIL released, lanes on
``threads`` std::threads): ``gymnasium.make_vec("robodolphin/Swim-v0", num_envs=B,
vectorization_mode="vector_entry_point")``.

Each sub-environment is a :class:`~robodolphin.envs.swim.SwimEnv` in everything but the loop: the
same spaces, reward, termination, truncation and info keys (as (B,) arrays, each with its ``_key``
mask), the same initial states for the same seeds (``reset(seed=s)`` seeds sub-environment i with
s + i, as ``SyncVectorEnv`` does), so its numbers equal B single environments' bit for bit, for any
thread count.  Autoreset: Gymnasium's default next-step mode (the step after an episode's end resets
that sub-environment, ignores its action and returns its first observation with reward 0).
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from .. import _core
from .swim import SwimConfig, _integer

_INFO_KEYS = ("x", "forward_speed", "mean_abs_power", "abs_work", "net_work", "stop_work", "damping_work", "clipped")


class SwimVectorEnv(VectorEnv):
    """``num_envs`` swim environments in one batch (keyword arguments: :class:`SwimConfig`'s, and
    ``threads``: the C++ threads of a step, in [0, 256], 0 for one per core; 1 by default, the
    numbers are the same for any count)."""

    metadata = {"render_modes": [], "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(self, num_envs: int = 1, cfg: dict | None = None, *, threads: int = 1, **kwargs: Any):
        self.num_envs = _integer("num_envs", num_envs, 1, 65536)
        self.threads = _integer("threads", threads, 0, 256)
        self.config = SwimConfig(cfg, **kwargs)
        self.single_action_space = self.config.action_space
        self.single_observation_space = self.config.observation_space
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self._cpg = self.config.action == "cpg"
        if self._cpg:
            self._batch = _core.CpgStepperBatch(self.config.robot, self.config.cpg, self.num_envs,
                                                **self.config.cpg_stepper_args())
        else:
            self._batch = _core.StepperBatch(self.config.robot, self.num_envs, **self.config.stepper_args())
        self._rngs: list[np.random.Generator] = [seeding.np_random()[0] for _ in range(self.num_envs)]
        self._steps = np.zeros(self.num_envs, dtype=np.int64)
        self._autoreset = np.zeros(self.num_envs, dtype=bool)

    def _observation(self) -> np.ndarray:
        if self._cpg:
            return self._batch.observations()
        alpha = self._batch.alpha() if self.config.observe_alpha else None
        return self.config.observe(self._batch.states(), alpha)

    def _step_batch(self, actions: np.ndarray) -> dict:
        if self._cpg:
            return self._batch.step(actions, self.threads)
        return self._batch.step(actions, self.threads, observe=self.config.observe_alpha)

    def _reset_lane(self, i: int) -> None:
        self._batch.reset(i, self.config.initial_state(self._rngs[i]))
        self._steps[i] = 0

    def reset(self, *, seed: int | Sequence[int | None] | None = None, options: dict | None = None):
        B = self.num_envs
        if seed is None:
            seeds: list[int | None] = [None] * B
        elif isinstance(seed, (int, np.integer)) and not isinstance(seed, bool):
            seeds = [int(seed) + i for i in range(B)]
        else:
            seeds = list(seed)
            if len(seeds) != B:
                raise ValueError(f"seed must be an int or {B} seeds (one per sub-environment), got {len(seeds)}")
        mask = np.ones(B, dtype=bool)
        if options and "reset_mask" in options:
            mask = np.asarray(options["reset_mask"])
            if mask.shape != (B,) or mask.dtype != np.bool_:
                raise ValueError(f"options['reset_mask'] must be a ({B},) bool array")
        for i in range(B):
            if not mask[i]:
                continue
            if seeds[i] is not None:
                self._rngs[i], _ = seeding.np_random(seeds[i])
            self._reset_lane(i)
        self._autoreset[mask] = False
        info = {"x": np.zeros(B), "_x": mask.copy()}
        return self._observation(), info

    def step(self, actions):
        B, J = self.num_envs, self.single_action_space.shape[0]
        tau = np.asarray(actions, dtype=np.float64)
        what = "actions (frequency ratio, amplitude, offsets in deg)" if self._cpg else "joint torques (N m)"
        if tau.shape != (B, J) or not np.all(np.isfinite(tau)):
            raise ValueError(f"actions must be ({B}, {J}) finite {what}, got shape {tau.shape}")
        resetting = self._autoreset.copy()
        # A resetting lane's action is ignored: zero torques, or the CPG's own drive (inside the Box).
        idle = self._idle_action()
        tau = np.where(resetting[:, None], idle, tau)
        out = self._step_batch(tau)  # the observations after the step with it, in C++
        self._steps += 1
        ok = out["ok"]
        dt = self.config.dt
        rewards = np.where(ok, self.config.reward(out["dx"], out["abs_work"]), 0.0)
        terminations = ~ok
        truncations = self._steps >= self.config.episode_steps
        states = self._batch.states()
        info: dict[str, Any] = {"x": states[:, 0].copy(), "forward_speed": out["dx"] / dt,
                                "mean_abs_power": out["abs_work"] / dt, "abs_work": out["abs_work"],
                                "net_work": out["net_work"], "stop_work": out["stop_work"],
                                "damping_work": out["damping_work"], "clipped": out["clipped"]}
        if not ok.all():
            info["failure"] = np.array(out["messages"], dtype=object)
            info["_failure"] = ~ok
        for i in np.flatnonzero(resetting):
            self._reset_lane(i)
        if resetting.any():
            rewards[resetting] = 0.0
            terminations[resetting] = False
            truncations[resetting] = False
            info["x"][resetting] = 0.0
        live = ~resetting
        for k in _INFO_KEYS:
            info["_" + k] = live.copy()
        info["_x"] = np.ones(B, dtype=bool)
        self._autoreset = terminations | truncations
        if not resetting.any():
            return out["obs"], rewards, terminations, truncations, info
        return self._observation(), rewards, terminations, truncations, info

    def _idle_action(self) -> np.ndarray:
        if not self._cpg:
            return np.zeros(self.single_action_space.shape[0])
        return np.clip(np.zeros(self.single_action_space.shape[0]), self.single_action_space.low,
                       self.single_action_space.high)


__all__ = ["SwimVectorEnv"]
