"""``robodolphin/Swim-v0``: the torque-driven robot as a Gymnasium environment (docs/envs.md).

One step is one control step of ``dt`` seconds with the joint torques held (the C++ stepper,
docs/model.md §17: Dormand-Prince 5(4) at the project's tolerances, the fluke's stall switches
located).  Everything a step computes comes from the stepper; this module only maps its state to
the observation and its work to the reward.

State and observation (N links; the state is y = (q, u) of docs/model.md §4, q = (x, y, theta_1,
theta_2..theta_N), u = (x', y', phi_1', phi_2'..phi_N')): the observation leaves out the head's
position (x, y) and is, in this order,

    theta_1                       head's heading, rad
    theta_2..theta_N              joint angles, rad
    v_fwd, v_lat                  head's (O1) velocity along and across its axis e_1, m/s
    phi_1'                        head's angular rate, rad/s
    theta_2'..theta_N'            joint rates, rad/s
    alpha                         (observe_alpha=True) the fluke's angle of attack, rad

so 2N + 2 entries (2N + 3 with alpha).  Actions (``action="torque"``): the N - 1 joint torques, N m,
in the Box [-torque_limit, torque_limit]; values beyond it are clipped by the stepper (counted in
``info["clipped"]``).  Reward per step::

    r = dx / dt - w_energy * E / dt

with dx the head's displacement along +x over the step (m), E = int sum_k |tau_k theta_(k+1)'| dt the
actuators' absolute work over the step (J, integrated with the state; the joint stops' and the joint
damping's work are reported apart, in ``info``, and are not in the reward), so r is the step's mean forward
speed (m/s) minus w_energy ((m/s)/W) times its mean absolute joint power (W).  Termination: a step
whose integration fails (non-finite state, step-size underflow, chattering; ``info["failure"]``
says which, with the time reached; the observation is then the last good state and r = 0).
Truncation: after ``episode_steps`` steps.

CPG action (``action="cpg"``; docs/model.md §17 (the CPG action)): the action is the CPG's drive
(frequency ratio, amplitude, joint offsets in deg: one common or one per joint), held over the step;
the chain follows the CPG's output, the CPG's states integrated with it (_core.CpgStepper), and the
observation adds cos and sin of each oscillator's phase and its amplitude (3 (N - 1) entries).  The
observation is computed in C++ with the step for both actions.

Joint stops (on by default, at +-100 deg as Swimmer-v5's joint ranges): a one-sided spring-damper
beyond +-joint_limit_deg adds its torque to the actuator's, and optional viscous joint damping c_joint
(docs/model.md §17 (joint stops) has the formula).
"""

from __future__ import annotations

import math
import numbers
from typing import Any, Sequence

import gymnasium
import numpy as np
from gymnasium import spaces

from .. import _core
from .. import config as _config
from .. import schema as _schema

# The action spaces: the joint torques (N m), or the CPG's drive (docs/model.md §17 (the CPG action), §18): the
# frequency ratio, the amplitude and the joint offsets (deg, one common or one per joint).
ACTIONS = ("torque", "cpg")
CPG_OFFSETS = ("common", "joint")

# The CPG action's default Box: the frequency ratio rho (f = rho f_0, f_0 the fitted gait's), the
# amplitude A (1 = the fitted wave's) and the offsets (deg); the fitted gait (1, 1, 0) inside.
DEFAULT_FREQUENCY_RATIO_RANGE = (0.25, 2.0)
DEFAULT_AMPLITUDE_RANGE = (0.0, 2.0)
DEFAULT_OFFSET_RANGE_DEG = (-30.0, 30.0)

# Default joint torque limit, N m: about 1.7 x the paper gait's largest steady joint torque amplitude
# (1.184 N m, the first joint's, docs/measured.md), so the prescribed gait's torques are reachable.
DEFAULT_TORQUE_LIMIT = 2.0

# Default joint stops (docs/model.md §17 (joint stops)): at +-100 deg as MuJoCo's Swimmer-v5's joint ranges (the
# paper gait's joint angles stay well inside); k_stop 20 N m/rad holds the default 2 N m torque limit
# within 0.1 rad (5.7 deg) past the stop; c_stop 0.1 N m s/rad is about critical for the lightest
# joint (2 sqrt(k_stop I) = 0.094 N m s/rad with I = 1.1e-4 kg m^2, its effective inertia with the
# fluid's added mass, the rest of the chain free) and 0.5 of it for the heaviest (4.5e-4 kg m^2).
# No joint damping by default: the paper's chain has none, and any value would be invented.
DEFAULT_JOINT_LIMIT_DEG = 100.0
DEFAULT_K_STOP = 20.0
DEFAULT_C_STOP = 0.1


def _number(name: str, value: Any, lo: float, hi: float, lo_open: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ValueError(f"{name} must be a number in {'(' if lo_open else '['}{lo:g}, {hi:g}], got {value!r}")
    v = float(value)
    if not math.isfinite(v) or (v <= lo if lo_open else v < lo) or v > hi:
        raise ValueError(f"{name} must be in {'(' if lo_open else '['}{lo:g}, {hi:g}], got {value!r}")
    return v


def _integer(name: str, value: Any, lo: int, hi: int) -> int:
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise ValueError(f"{name} must be an integer in [{lo}, {hi}], got {value!r}")
    if not lo <= int(value) <= hi:
        raise ValueError(f"{name} must be in [{lo}, {hi}], got {value!r}")
    return int(value)


def _range(name: str, value: Any, lo: float, hi: float, lo_open: bool = False) -> tuple[float, float]:
    """A (low, high) pair, each in [lo, hi] ((lo, hi] with lo_open), low <= high."""
    interval = f"{'(' if lo_open else '['}{lo:g}, {hi:g}]"
    try:
        a, b = value
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be (low, high), each in {interval}, got {value!r}") from None
    a, b = _number(name, a, lo, hi, lo_open), _number(name, b, lo, hi, lo_open)
    if a > b:
        raise ValueError(f"{name} must have low <= high, got {value!r}")
    return a, b


class SwimConfig:
    """The checked settings of a swim environment, its robot, spaces and maps (shared by the
    single and the vector environment).

    Args:
        cfg: A configuration (``rd.load_config()``); default the paper preset. A planar robot with
            ideal actuators (the stepper sets the joint torques).
        dt: The control step, s, in (0, 1].
        episode_steps: Steps before truncation, in [1, 10^7].
        torque_limit: The joint torque limit, N m, in (0, 10^4]: one for all joints or one per joint.
        w_energy: The energy weight of the reward, (m/s)/W, in [0, 10^6].
        observe_alpha: Append the fluke's angle of attack (rad) to the observation.
        init_noise: Half-width of the uniform noise on the initial joint angles (rad) and joint
            rates (rad/s) at reset, in [0, 1]; 0 starts exactly at rest.
        action: The action space, one of ``ACTIONS``: ``"torque"`` (the joint torques, N m) or ``"cpg"``
            (the CPG's drive, held over a step: frequency ratio, amplitude, offsets in deg; the chain
            follows the CPG's output, docs/model.md §17 (the CPG action); torque_limit, the joint stops and
            ``integrator="rk4"`` are the torque action's).
        rtol, atol: The integrator's tolerances, each in (0, 1); default the project's (sim.rtol, sim.atol).
        integrator: ``"dopri5"`` (the default: error control at rtol/atol, stall switches located) or
            ``"rk4"`` (classic RK4 in ``substeps`` equal steps per control step, the hard switch at every
            stage, no error control: faster and as accurate as its step; docs/envs.md gives its error).
        substeps: RK4's steps per control step, in [1, 100000] (``integrator="rk4"`` only).
        joint_limit_deg: The joint stops' angle |theta_k|, deg, in (0, 180].
        k_stop: The stops' stiffness, N m/rad, in [0, 10^6] (0 and c_stop 0: no stops).
        c_stop: The stops' damping, N m s/rad, in [0, 10^6] (ramped in over the first 0.01 rad past
            the stop, so the torque is continuous; docs/model.md §17 (joint stops)).
        c_joint: Viscous damping at every joint, N m s/rad, in [0, 10^6].
        cpg_offsets: ``action="cpg"``: ``"common"`` (one offset for every joint) or ``"joint"`` (one per joint).
        frequency_ratio_range: ``action="cpg"``: the Box of the frequency ratio rho = f / f_0 (f_0 the
            fitted gait's frequency), each bound in (0, 10] with rho f_0 <= 20 Hz.
        amplitude_range: ``action="cpg"``: the Box of the amplitude (1 = the fitted wave's), in [0, 10].
        offset_range_deg: ``action="cpg"``: the Box of each joint offset, deg, in [-90, 90].
    """

    def __init__(self, cfg: dict | None = None, *, dt: float = 0.04, episode_steps: int = 1000,
                 torque_limit: float | Sequence[float] = DEFAULT_TORQUE_LIMIT, w_energy: float = 0.1,
                 observe_alpha: bool = False, init_noise: float = 0.01, action: str = "torque",
                 rtol: float | None = None, atol: float | None = None, integrator: str = "dopri5",
                 substeps: int = 16, joint_limit_deg: float = DEFAULT_JOINT_LIMIT_DEG,
                 k_stop: float = DEFAULT_K_STOP, c_stop: float = DEFAULT_C_STOP, c_joint: float = 0.0,
                 cpg_offsets: str = "common", frequency_ratio_range: Sequence[float] = DEFAULT_FREQUENCY_RATIO_RANGE,
                 amplitude_range: Sequence[float] = DEFAULT_AMPLITUDE_RANGE,
                 offset_range_deg: Sequence[float] = DEFAULT_OFFSET_RANGE_DEG):
        self.dt = _number("dt", dt, 0.0, 1.0, lo_open=True)
        self.episode_steps = _integer("episode_steps", episode_steps, 1, 10**7)
        self.w_energy = _number("w_energy", w_energy, 0.0, 1e6)
        if not isinstance(observe_alpha, (bool, np.bool_)):
            raise ValueError(f"observe_alpha must be True or False, got {observe_alpha!r}")
        self.observe_alpha = bool(observe_alpha)
        self.init_noise = _number("init_noise", init_noise, 0.0, 1.0)
        if action not in ACTIONS:
            raise ValueError(f"action must be one of {', '.join(map(repr, ACTIONS))}, got {action!r}")
        self.action = action
        if integrator not in ("dopri5", "rk4"):
            raise ValueError(f"integrator must be 'dopri5' or 'rk4', got {integrator!r}")
        self.integrator = integrator
        self.substeps = _integer("substeps", substeps, 1, 100000)
        self.joint_limit_deg = _number("joint_limit_deg", joint_limit_deg, 0.0, 180.0, lo_open=True)
        self.k_stop = _number("k_stop", k_stop, 0.0, 1e6)
        self.c_stop = _number("c_stop", c_stop, 0.0, 1e6)
        self.c_joint = _number("c_joint", c_joint, 0.0, 1e6)
        self.cfg = _config.default_config() if cfg is None else cfg
        _config.check_structure(self.cfg)
        sim = self.cfg["sim"]
        self.rtol = _schema.KEYS["sim.rtol"].check(sim["rtol"] if rtol is None else rtol, name="rtol")
        self.atol = _schema.KEYS["sim.atol"].check(sim["atol"] if atol is None else atol, name="atol")
        if self.cfg["robot"].get("joint_axes"):
            raise _schema.ConfigError("robot.joint_axes must be empty: the swim environment drives the planar chain")
        if self.cfg["actuator"]["model"] != "ideal":
            raise _schema.ConfigError('actuator.model must be "ideal": the swim environment sets the joint torques')
        self.robot = _config.robot(self.cfg)
        self.links = self.robot.links
        self.joints = self.links - 1
        self.state_size = 2 * (self.links + 2)
        lim = np.atleast_1d(np.asarray(torque_limit, dtype=object))
        if lim.ndim != 1 or lim.size not in (1, self.joints):
            raise ValueError(f"torque_limit must be one number or {self.joints} (one per joint), N m")
        self.torque_limit = np.array([_number("torque_limit", v, 0.0, 1e4, lo_open=True) for v in lim]) * np.ones(self.joints)
        obs_size = 2 * self.links + 2 + int(self.observe_alpha)
        if self.action == "cpg":
            if integrator != "dopri5":
                raise ValueError(f"integrator must be 'dopri5' with action='cpg' (rk4 is the torque action's), got {integrator!r}")
            if cpg_offsets not in CPG_OFFSETS:
                raise ValueError(f"cpg_offsets must be one of {', '.join(map(repr, CPG_OFFSETS))}, got {cpg_offsets!r}")
            self.cpg_offsets = cpg_offsets
            self.cpg = _config.cpg(self.cfg)  # its constants and start (gait.cpg_*); each action replaces its drive
            self.base_frequency = _config.core_gait(_config.gait(self.cfg)).omega / (2 * math.pi)
            ratio = _range("frequency_ratio_range", frequency_ratio_range, 0.0, min(10.0, 20.0 / self.base_frequency),
                           lo_open=True)
            amp = _range("amplitude_range", amplitude_range, 0.0, 10.0)
            off = _range("offset_range_deg", offset_range_deg, -90.0, 90.0)
            m = 1 if cpg_offsets == "common" else self.joints
            low = np.array([ratio[0], amp[0]] + [off[0]] * m)
            high = np.array([ratio[1], amp[1]] + [off[1]] * m)
            self.action_space = spaces.Box(low, high, dtype=np.float64)
            self.state_size = 6 + self.cpg.states
            obs_size += 3 * self.joints
        else:
            self.action_space = spaces.Box(-self.torque_limit, self.torque_limit, dtype=np.float64)
        self.observation_space = spaces.Box(-np.inf, np.inf, shape=(obs_size,), dtype=np.float64)

    def cpg_stepper_args(self) -> dict:
        return dict(dt=self.dt, base_frequency=self.base_frequency, common_offset=self.cpg_offsets == "common",
                    low=self.action_space.low.tolist(), high=self.action_space.high.tolist(),
                    observe_alpha=self.observe_alpha, rtol=self.rtol, atol=self.atol)

    def stepper_args(self) -> dict:
        return dict(dt=self.dt, torque_limit=self.torque_limit.tolist(), rtol=self.rtol, atol=self.atol,
                    integrator=self.integrator, substeps=self.substeps,
                    joint_limit=math.radians(self.joint_limit_deg), k_stop=self.k_stop, c_stop=self.c_stop,
                    c_joint=self.c_joint)

    def initial_state(self, rng: np.random.Generator) -> np.ndarray:
        """Rest (docs/model.md §4.1) with uniform noise of half-width init_noise on the joint angles
        theta_2..theta_N (rad) and joint rates (rad/s); the head at the origin, heading 0, still.
        ``action="cpg"``: the head at rest and the CPG at its start state (gait.cpg_start) with the
        noise on its phases (rad)."""
        n, nu = self.links, self.links + 2
        y = np.zeros(self.state_size)
        if self.action == "cpg":  # the chain at rest, the CPG at its start state, noise on its phases (rad)
            y[6:] = self.cpg.start_state(0.0)
            if self.init_noise > 0:
                y[6:6 + n - 1] += rng.uniform(-self.init_noise, self.init_noise, size=n - 1)
            return y
        if self.init_noise > 0:
            y[3:nu] = rng.uniform(-self.init_noise, self.init_noise, size=n - 1)
            y[nu + 3:] = np.cumsum(rng.uniform(-self.init_noise, self.init_noise, size=n - 1))  # phi_k' = sum of theta'
        return y

    def observe(self, y: np.ndarray, alpha: np.ndarray | float | None) -> np.ndarray:
        """The observation of state(s) y (..., 2 (N + 2)) (the module's docstring lists it)."""
        nu = self.links + 2
        th1 = y[..., 2]
        c, s = np.cos(th1), np.sin(th1)
        vx, vy = y[..., nu], y[..., nu + 1]
        rates = y[..., nu + 2:]
        parts = [y[..., 2:nu], (c * vx + s * vy)[..., None], (c * vy - s * vx)[..., None], rates[..., :1],
                 np.diff(rates, axis=-1)]
        if self.observe_alpha:
            parts.append(np.asarray(alpha, dtype=float).reshape(th1.shape)[..., None])
        return np.concatenate(parts, axis=-1)

    def reward(self, dx, abs_work):
        """dx / dt - w_energy * abs_work / dt: the mean forward speed (m/s) less the weighted mean
        absolute joint power (W)."""
        return dx / self.dt - self.w_energy * abs_work / self.dt


class SwimEnv(gymnasium.Env):
    """The robot swimming under joint torques (the module's docstring states the spaces, the reward,
    termination and truncation). Keyword arguments are :class:`SwimConfig`'s.

    ``info`` of a step: ``x`` (m, the head's O1 after the step), ``forward_speed`` (dx / dt, m/s),
    ``mean_abs_power`` (W), ``abs_work`` and ``net_work`` (J, over the step: the actuators'),
    ``stop_work`` and ``damping_work`` (J, over the step: the joint stops' and the joint damping's work
    on the chain), ``clipped`` (joints held at the torque limit), and ``failure`` (a message) when the
    integration failed.
    """

    metadata = {"render_modes": []}

    def __init__(self, cfg: dict | None = None, **kwargs: Any):
        self.config = SwimConfig(cfg, **kwargs)
        self.action_space = self.config.action_space
        self.observation_space = self.config.observation_space
        self._cpg = self.config.action == "cpg"
        if self._cpg:
            self._stepper = _core.CpgStepper(self.config.robot, self.config.cpg, **self.config.cpg_stepper_args())
        else:
            self._stepper = _core.TorqueStepper(self.config.robot, **self.config.stepper_args())
        self._steps = 0

    def _observation(self) -> np.ndarray:
        if self._cpg:
            return self._stepper.observation()
        return self._stepper.observation(self.config.observe_alpha)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        self._stepper.reset(self.config.initial_state(self.np_random))
        self._steps = 0
        return self._observation(), {"x": 0.0}

    def step(self, action):
        # One C++ call does the step and the observation after it (the GIL released); it refuses an
        # action of the wrong size or not finite before any work (ValueError), said here in its terms.
        a = np.asarray(action, dtype=np.float64).reshape(-1)
        try:
            if self._cpg:
                obs, out = self._stepper.step(a)
            else:
                obs, out = self._stepper.step_observe(a, self.config.observe_alpha)
        except ValueError:
            if self._cpg:
                raise ValueError(f"action must be {self.action_space.shape[0]} finite numbers (frequency ratio, "
                                 f"amplitude, offsets in deg), got {action!r}") from None
            raise ValueError(f"action must be {self.config.joints} finite joint torques (N m), got {action!r}") from None
        self._steps += 1
        truncated = self._steps >= self.config.episode_steps
        dt = self.config.dt
        info = {"x": self._stepper.x, "forward_speed": out.dx / dt,
                "mean_abs_power": out.abs_work / dt, "abs_work": out.abs_work,
                "net_work": out.net_work, "stop_work": out.stop_work, "damping_work": out.damping_work,
                "clipped": out.clipped}
        if not out.ok:
            info["failure"] = out.message
            return obs, 0.0, True, truncated, info
        return obs, float(self.config.reward(out.dx, out.abs_work)), False, truncated, info
