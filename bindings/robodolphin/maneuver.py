"""Transient maneuvers of a spatial robot: a C-turn or a dive from straight steady swimming
(issue #20 item 3; docs/model.md §15.12).

The robot starts on its straight steady cycle (the spatial steady solver, ``robodolphin.turn``),
at gait phase 0, O1 at the origin, heading 0.  At ``t_switch`` its steering inputs (a joint's bias
``gait.bias_deg[j]``, the flippers' constant deflections ``flippers.starboard_deg[0]`` and
``flippers.port_deg[0]``, a link's displaced volume ``hydro.volume[i]``: its net buoyancy) leave their
configured values for the maneuver's over ``t_ramp``, by
the quintic smootherstep ``s(x) = 10 x^3 - 15 x^4 + 6 x^5`` evaluated inside the core's
right-hand side (``_core.InputRamp``: one run, no restart).

The per-stroke wiggle of the path is averaged out: the mean path ``c_bar(t)`` is the mass centre
``c(t)`` averaged over the centred one-period window ``[t - T/2, t + T/2]`` (trapezoidal rule on the
samples), defined for ``t`` in ``[T/2, t_end - T/2]``.  From it:

* the heading ``psi_bar = atan2(-dz, dx)`` of ``c_bar'``'s horizontal part (+ towards port, as
  the head's heading), unwrapped, and its change from the straight cycle's direction of travel;
* the turn rate ``psi_bar'`` (deg/s) and the path's radius ``R = |c_bar_h'| / |psi_bar'|`` (m and body
  lengths), the speed ``|c_bar'|`` (m/s), the depth change ``-(c_bar_y - c_bar_y(start))`` (m, + deeper)
  and the path pitch ``atan2(c_bar_y', |c_bar_h'|)`` (deg, + up);
* the times to turn 90 and 180 deg (from ``t_switch``, linear between samples; NaN with a warning
  giving the heading reached when not reached), the minimum radius and the minimum speed after
  the switch, the final speed and pitch (the mean over the last whole period of the window), the
  speed lost (before minus the minimum, m/s and %), and the late turn rate: the mean path's heading
  change over the last ``late_periods`` whole periods divided by their time, which on a steady turn
  is the steady turn solver's ``dpsi / T`` exactly.
"""

from __future__ import annotations

import copy
import math
import re
from typing import Any, Mapping

import numpy as np

from . import _core
from . import config as _config
from . import keys as _keys
from . import spatial as _spatial
from .turn import turn as steady_turn
from .sim import simulate

MAX_SWITCH_PERIODS = 200.0   # t_switch in [0, 200 T]
MAX_RAMP_PERIODS = 20.0      # t_ramp in (0, 20 T]
MAX_AFTER_PERIODS = 500.0    # the run goes on at most 500 T after the ramp
MIN_AFTER_PERIODS = 2.0      # and at least 2 T (one for the window's half-periods, one to measure)
MAX_SAMPLES_PER_PERIOD = 1000
LATE_PERIODS = 2
_STEER = re.compile(r"^(gait\.bias_deg\[\d+\]|flippers\.starboard_deg\[0\]|flippers\.port_deg\[0\]|hydro\.volume\[\d+\])$")


def _number(name: str, value: Any, lo: float, hi: float, *, open_lo: bool = False, unit: str = "s") -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ValueError(f"{name} must be a finite number ({unit}), got {value!r}")
    if not ((lo < value) if open_lo else (lo <= value)) or not value <= hi:
        raise ValueError(f"{name} must be in {'(' if open_lo else '['}{lo:g}, {hi:g}] {unit}, got {value:g}")
    return float(value)


def steering_config(cfg: dict, to: Mapping[str, float]) -> dict:
    """The maneuver's configuration: ``cfg`` with the steering keys of ``to`` set (validated).

    Raises:
        ValueError: A key that is not a steering key, or a value out of its key's range.
    """
    if not isinstance(to, Mapping):
        raise ValueError(f"to must map steering keys to values, e.g. {{'gait.bias_deg[2]': 20}}, got {to!r}")
    out = copy.deepcopy(cfg)
    for key, value in to.items():
        if not isinstance(key, str) or not _STEER.match(key.strip()):
            raise ValueError(f"maneuver key {key!r} is not a steering key: gait.bias_deg[j] (deg), "
                             "flippers.starboard_deg[0] or flippers.port_deg[0] (deg, the constant deflection), "
                             "hydro.volume[i] (m^3, link i's displaced volume: its net buoyancy)")
        unit = "m^3" if key.startswith("hydro") else "deg"
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise ValueError(f"maneuver value of {key} must be a finite number ({unit}), got {value!r}")
        if key.startswith("flippers") and not out["flippers"]["enabled"]:
            raise ValueError(f"maneuver key {key} needs the flippers: set flippers.enabled = true")
        if key.startswith("hydro"):
            if not out["hydro"]["buoyancy"]:
                raise ValueError(f"maneuver key {key} needs gravity and buoyancy: set hydro.buoyancy = true")
            out["hydro"]["volume"] = _volumes(out).tolist()  # [] is the rule, every link neutral: its values
        _keys.set_value(out, key.strip(), float(value))
    try:
        _config.validate(out)
    except _config.ConfigError as e:
        raise ValueError(f"maneuver: {e}") from None
    return out


def _bias_rad(cfg: dict, joints: int) -> np.ndarray:
    return np.radians(np.asarray(cfg["gait"].get("bias_deg") or [0.0] * joints, dtype=float))


def _flippers_rad(cfg: dict) -> np.ndarray:
    f = cfg["flippers"]
    return np.radians([float((f["starboard_deg"] or [0.0])[0]), float((f["port_deg"] or [0.0])[0])])


def _volumes(cfg: dict) -> np.ndarray:
    v = cfg["hydro"]["volume"]
    return np.asarray(v, dtype=float) if v else np.asarray(cfg["robot"]["mass"], dtype=float) / cfg["hydro"]["rho"]


def input_ramp(cfg: dict, cfg_to: dict, t_switch: float, t_ramp: float, joints: int) -> "_core.InputRamp":
    """The core's ramp from ``cfg``'s steering inputs to ``cfg_to``'s (bias and flippers in rad, net buoyancy
    ``rho g dV`` in N per link), over [t_switch, t_switch + t_ramp]."""
    bias = _bias_rad(cfg_to, joints) - _bias_rad(cfg, joints)
    flippers = _flippers_rad(cfg_to) - _flippers_rad(cfg)
    h = cfg["hydro"]
    buoyancy = h["rho"] * h["g"] * (_volumes(cfg_to) - _volumes(cfg)) if h["buoyancy"] else np.zeros(1)
    none = not (flippers.any() or buoyancy.any())
    return _core.InputRamp(t_switch, t_ramp, bias.tolist() if bias.any() or none else [],
                           flippers.tolist() if flippers.any() else [], buoyancy.tolist() if buoyancy.any() else [])


def mass_centre(res, masses) -> np.ndarray:
    """The chain's mass centre (S, 3) in N (m): G_1 = O1, G_2.. the model's points."""
    names = list(res.point_names)
    m = np.asarray(masses, dtype=float)
    pos = res.positions
    g = [pos[:, names.index("O1")]] + [pos[:, names.index(f"G{i}")] for i in range(2, m.size + 1)]
    return np.einsum("i,isk->sk", m, np.asarray(g)) / m.sum()


def window_mean(x: np.ndarray, spp: int) -> np.ndarray:
    """The centred one-period moving mean of samples ``x`` (S, ...) at ``spp`` per period: the trapezoidal
    rule over ``spp`` intervals; (S - spp, ...) values, the k-th centred on sample k + spp / 2."""
    c = np.concatenate([np.zeros((1,) + x.shape[1:]), np.cumsum(0.5 * (x[1:] + x[:-1]), axis=0)])
    return (c[spp:] - c[:-spp]) / spp


def _crossing(t: np.ndarray, y: np.ndarray, level: float) -> float:
    above = np.nonzero(np.abs(y) >= level)[0]
    if above.size == 0:
        return math.nan
    k = int(above[0])
    if k == 0:
        return float(t[0])
    a, b = abs(y[k - 1]), abs(y[k])
    return float(t[k - 1] + (level - a) / (b - a) * (t[k] - t[k - 1]))


def maneuver(cfg: dict | None = None, to: Mapping[str, float] | None = None, *, t_switch: float | None = None,
             t_ramp: float | None = None, after: float | None = None, samples_per_period: int = 50,
             late_periods: int = LATE_PERIODS, robot=None, warm_periods: float = 30.0) -> dict[str, Any]:
    """A transient maneuver of a spatial robot from its straight steady cycle.

    Args:
        cfg: A spatial configuration (the straight gait; ``robot.joint_axes`` set).
        to: The maneuver's steering values by key: ``gait.bias_deg[j]``, ``flippers.starboard_deg[0]``,
            ``flippers.port_deg[0]`` (deg), ``hydro.volume[i]`` (m^3: link i's net buoyancy); ``{}`` keeps every
            input (a straight control run).
        t_switch: When the ramp starts (s), in [0, 200 T]; default 2 T.
        t_ramp: The ramp's duration (s), in (0, 20 T]; default T / 2.  A step (0) is refused: a jump in
            a prescribed joint angle is an impulse the prescribed-motion model cannot take.
        after: How long the run goes on after the ramp (s), in [2 T, 500 T]; default 20 T.
        samples_per_period: Recorded samples per period, an even integer in [8, 1000].
        late_periods: Whole periods at the end over which the late turn rate is measured, in [1, 50].
        robot: The ``_core.SpatialRobot`` of ``cfg`` (to reuse one).
        warm_periods: The run from rest that warm-starts the straight steady solve (periods), in (0, 1e4].

    Returns:
        A dict: ``summary`` (the figures, units in the names, and ``warnings``), ``series`` (arrays by
        column name, units in the names), ``run`` (the ``SimulationResult``), ``start`` (the straight
        ``turn`` result) and ``config_to`` (the maneuver's configuration).

    Raises:
        ValueError: A bad argument (named, with its range), or a planar robot.
    """
    cfg = cfg if cfg is not None else _config.load_config()
    to = {} if to is None else to
    if not _spatial.joint_axes(cfg):
        raise ValueError("maneuver needs a spatial robot (robot.joint_axes, e.g. init --axes pitch,pitch,yaw,pitch): "
                         "a planar chain cannot steer")
    if isinstance(samples_per_period, bool) or not isinstance(samples_per_period, int) or \
            not 8 <= samples_per_period <= MAX_SAMPLES_PER_PERIOD or samples_per_period % 2:
        raise ValueError(f"samples_per_period must be an even integer in [8, {MAX_SAMPLES_PER_PERIOD}], "
                         f"got {samples_per_period!r}")
    if isinstance(late_periods, bool) or not isinstance(late_periods, int) or not 1 <= late_periods <= 50:
        raise ValueError(f"late_periods must be an integer in [1, 50], got {late_periods!r}")
    period = 1.0 / float(cfg["wave"]["f"])
    t_switch = 2.0 * period if t_switch is None else t_switch
    t_ramp = 0.5 * period if t_ramp is None else t_ramp
    after = 20.0 * period if after is None else after
    t_switch = _number("t_switch", t_switch, 0.0, MAX_SWITCH_PERIODS * period)
    t_ramp = _number("t_ramp", t_ramp, 0.0, MAX_RAMP_PERIODS * period, open_lo=True)
    after = _number("after", after, MIN_AFTER_PERIODS * period, MAX_AFTER_PERIODS * period)
    if late_periods * period > after:
        raise ValueError(f"late_periods ({late_periods}) must fit in the run after the ramp ({after / period:g} periods)")
    cfg_to = steering_config(cfg, to)
    robot = robot if robot is not None else _config.robot(cfg)
    start = steady_turn(cfg, robot=robot, periods=warm_periods, cycle_samples=8)
    warnings: list[str] = []
    if start["status"] not in ("newton", "integration"):
        raise ValueError(f"maneuver: the straight gait has no steady cycle to start from ({start['status']}: "
                         f"{start['message']})")
    if not start["straight"]:
        warnings.append(f"the start gait turns already ({start['turn_rate_deg_s']:.3g} deg/s, radius "
                        f"{start['turn_radius_m']:.3g} m): its heading drifts before the switch")
    st = start["steady"]
    gait = _config.gait(cfg)
    joints = robot.links - 1
    ramp = input_ramp(cfg, cfg_to, t_switch, t_ramp, joints)
    spp = samples_per_period
    periods = (t_switch + t_ramp + after) / period
    res = simulate(cfg, robot=robot, gait=gait, periods=periods, samples_per_period=spp, y0=list(st.y0),
                   ramp=ramp)
    summary, series = analyse(res, cfg["robot"]["mass"], period, spp, t_switch, t_ramp, st, late_periods,
                              float(sum(cfg["robot"]["length"])), ramp, warnings)
    return {"summary": summary, "series": series, "run": res, "start": start, "config_to": cfg_to}


def analyse(res, masses, period: float, spp: int, t_switch: float, t_ramp: float, st, late_periods: int,
            body_length: float, ramp, warnings: list[str]) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """The maneuver's figures and series from its run (see the module's docstring)."""
    t = np.asarray(res.t)
    c = mass_centre(res, masses)
    half = spp // 2
    cb = window_mean(c, spp)
    tb = t[half:half + cb.shape[0]]
    h = t[1] - t[0]
    v = np.gradient(cb, h, axis=0, edge_order=2)
    vh = np.hypot(v[:, 0], v[:, 2])
    speed = np.linalg.norm(v, axis=1)
    dx, _, dz = st.displacement
    psi0 = math.atan2(-dz, dx)  # the straight cycle's direction of travel (heading 0 at the start)
    psi = np.unwrap(np.arctan2(-v[:, 2], v[:, 0]))
    psi += 2 * math.pi * round((psi0 - psi[0]) / (2 * math.pi))
    dpsi = np.degrees(psi - psi0)
    rate = np.gradient(psi, h, edge_order=2)
    with np.errstate(divide="ignore", invalid="ignore"):
        radius = np.where(np.abs(rate) > 0, vh / np.abs(rate), np.inf)
    depth = -(cb[:, 1] - cb[0, 1])
    pitch = np.degrees(np.arctan2(v[:, 1], vh))
    head = np.array([_core.spatial_attitude(q)[0] for q in np.asarray(res.q)[:, 3:7]])
    head = np.unwrap(head)
    head_change = np.degrees(head - head[0])
    after = tb >= t_switch
    ta, pa = tb[after], dpsi[after]
    times = {}
    for level in (90, 180):
        tc = _crossing(ta, pa, level)
        times[level] = tc - t_switch if math.isfinite(tc) else math.nan
        if not math.isfinite(tc):
            reached = pa[np.argmax(np.abs(pa))] if pa.size else math.nan
            warnings.append(f"the heading did not turn {level} deg by the end of the mean path "
                            f"(t = {tb[-1]:.3g} s): it reached {reached:.3g} deg")
    before = tb < t_switch
    speed_before = float(st.path_speed) if math.isfinite(st.path_speed) else float(np.mean(speed[before]))
    k_last = spp  # the last whole period of the mean path
    speed_min = float(np.min(speed[after])) if after.any() else math.nan
    speed_final = float(np.mean(speed[-k_last:]))
    late = min(late_periods * spp, tb.size - 2)
    # ending one sample inside the mean path, where its derivative is the central difference
    late_rate = math.degrees((psi[-2] - psi[-2 - late]) / (tb[-2] - tb[-2 - late]))
    r_after = radius[after]
    i_min = int(np.argmin(r_after)) if r_after.size else 0
    min_radius = float(r_after[i_min]) if r_after.size else math.nan
    summary = {
        "t_switch_s": t_switch, "t_ramp_s": t_ramp, "duration_s": float(t[-1] - t[0]), "period_s": period,
        "ramp": "quintic smootherstep s(x) = 10x^3 - 15x^4 + 6x^5 (C2), x = (t - t_switch) / t_ramp",
        "bias_change_deg": np.degrees(ramp.bias).tolist(), "flipper_change_deg": np.degrees(ramp.flippers).tolist(),
        "buoyancy_change_n": list(ramp.buoyancy),
        "heading_change_final_deg": float(dpsi[-1]),
        "head_heading_change_final_deg": float(head_change[-1]),
        "time_to_90_deg_s": times[90], "time_to_180_deg_s": times[180],
        "min_radius_m": min_radius, "min_radius_body_lengths": min_radius / body_length,
        "min_radius_time_s": float(ta[i_min]) if r_after.size else math.nan,
        "speed_before_m_s": speed_before, "speed_min_m_s": speed_min, "speed_final_m_s": speed_final,
        "speed_lost_m_s": speed_before - speed_min,
        "speed_lost_percent": 100.0 * (speed_before - speed_min) / speed_before if speed_before > 0 else math.nan,
        "late_turn_rate_deg_s": late_rate, "late_periods": late_periods,
        "depth_change_final_m": float(depth[-1]),
        "path_pitch_final_deg": float(np.mean(pitch[-k_last:])),
        "body_length_m": body_length, "mean_path_window": "centred one-period moving mean of the mass centre",
        "mean_path_from_s": float(tb[0]), "mean_path_to_s": float(tb[-1]),
        "warnings": warnings,
    }
    nan = np.full(half, np.nan)

    def full(a):  # the mean path's series on the run's samples (NaN where the window does not fit)
        return np.concatenate([nan, a, np.full(t.size - half - a.size, np.nan)])

    series = {
        "t_s": t, "ramp_s_1": np.array([ramp.value(x) for x in t]),
        "com_x_m": c[:, 0], "com_y_m": c[:, 1], "com_z_m": c[:, 2],
        "mean_path_x_m": full(cb[:, 0]), "mean_path_y_m": full(cb[:, 1]), "mean_path_z_m": full(cb[:, 2]),
        "heading_change_deg": full(dpsi), "head_heading_change_deg": head_change,
        "turn_rate_deg_s": full(np.degrees(rate)), "path_radius_m": full(radius),
        "path_speed_m_s": full(speed), "depth_change_m": full(depth), "path_pitch_deg": full(pitch),
    }
    return summary, series
