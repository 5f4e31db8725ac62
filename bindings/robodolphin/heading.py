"""Heading control of a spatial robot through a yaw joint's bias (docs/model.md §19.4): the step
response of the heading loop, run in the C++ core inside one continuous integration.

The robot starts on its straight steady cycle (the spatial steady solver, as ``rd.maneuver``): O1
at the origin, heading 0 (+ towards port).  At every control instant the core measures the heading
of the mass centre's path over the last period (``psi = atan2(-dz, dx)`` of its displacement), a PI
law turns the wrapped error into the yaw joint's bias (bounded), and the bias moves to each new
command by the quintic smootherstep over one control step, one step after it is decided.  With a
planar configuration the loop runs the report's turning robot (``maneuver_study.yaw_config``: the
paper's body with five links and a yaw joint at the peduncle).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from . import _core
from . import config as _config
from . import spatial as _spatial
from .schema import ConfigError

_check = _config.check_number

# Tuned by hand on the report's turning robot (docs/model.md §19.4): kp in deg of bias per deg of
# heading error, ki per second as well; the bias limits in deg.  The plant integrates (a held
# bias is a steady turn, rd.turn), so a P law has no steady error: ki defaults to 0.
DEFAULTS: dict[str, Any] = dict(before=0.0, after=45.0, kp=0.4, ki=0.0, kd=0.2, u_min=-20.0, u_max=20.0,
                                t_step=1.0, duration=25.0, control_dt=0.1)
MAX_GAIN = 100.0        # kp (deg/deg), ki (1/s) and kd (s) in [0, 100]
MAX_BIAS_DEG = 60.0     # the bias limits within [-60, 60] deg
MAX_STEP_DEG = 180.0    # |after - before| <= 180 deg (a larger step is the smaller one the other way)


def heading_config(cfg: dict) -> tuple[dict, int]:
    """The loop's configuration and its yaw joint (0-based): ``cfg`` if it is spatial with a yaw joint
    (the first one), else the report's turning robot of its body (maneuver_study.yaw_config)."""
    axes = _spatial.joint_axes(cfg)
    if axes is None:
        from .maneuver_study import YAW, yaw_config

        return yaw_config(cfg), YAW
    if "yaw" not in axes:
        raise ConfigError(f"heading control needs a yaw joint: robot.joint_axes is {list(axes)}")
    return cfg, axes.index("yaw")


def run(cfg: dict | None = None, *, before: float | None = None, after: float | None = None,
                     t_step: float | None = None, duration: float | None = None, control_dt: float | None = None,
                     kp: float | None = None, ki: float | None = None, kd: float | None = None,
                     u_min: float | None = None, u_max: float | None = None, band: float = 0.05, window: float = 2.0,
                     b0: float = 0.0,
                     start: dict | None = None, robot=None):
    """The heading loop's step response: ``(series, figures, settings, units)`` of a
    ``robodolphin.control.StepResponse`` (``control.heading_response`` makes one).

    Args:
        cfg: A configuration: spatial with a yaw joint, or planar (then the report's turning robot).
        before, after: The heading setpoint before and after the step (deg, + towards port), each in
            [-180, 180], |after - before| in (0, 180].
        t_step: The step's time (s), in [T, duration) (one period for the first measurement).
        duration: The run's length (s), in (0, 1000].
        control_dt: The control step (s), in [T/16, 1] (T the gait period; the integrator's steps are
            at most T/16).
        kp: Proportional gain, deg of bias per deg of heading error, in [0, 100].
        ki: Integral gain (1/s), in [0, 100].
        kd: Derivative gain on the measured heading's rate (s: deg of bias per deg/s), in [0, 100].
        u_min, u_max: The yaw bias's limits (deg), within [-60, 60], u_min <= b0 <= u_max, u_min < u_max.
        band: The settling band, a fraction of the step in (0, 0.5].
        window: The steady error's averaging window at the end (s), in (0, duration - t_step].
        b0: The bias the law acts about and starts at (deg).
        start: A ``rd.turn`` result to start on (its steady cycle's y0); default the straight cycle's.
        robot: The ``_core.SpatialRobot`` of the loop's configuration (to reuse one).

    Returns:
        The StepResponse's parts: series at every control instant (``t`` s, ``setpoint``, ``measured`` and
        ``head_heading`` deg, ``command`` and ``bias`` deg, ``turn_rate`` deg/s, ``com`` m) and the
        figures (rise, overshoot, settling time, steady error in deg).
    """
    from .turn import turn as steady_turn

    cfg = _config.default_config() if cfg is None else cfg
    hcfg, yaw = heading_config(cfg)
    d = DEFAULTS
    period = 1.0 / float(hcfg["wave"]["f"])
    before = _check("setpoint before", d["before"] if before is None else before, -180.0, 180.0, "deg")
    after = _check("setpoint after", d["after"] if after is None else after, -180.0, 180.0, "deg")
    if before == after:
        raise ConfigError("the setpoint must step: before and after are equal")
    if abs(after - before) > MAX_STEP_DEG:
        raise ConfigError(f"the heading step |after - before| must be at most {MAX_STEP_DEG:g} deg, got "
                          f"{abs(after - before):g} deg")
    duration = _check("duration", d["duration"] if duration is None else duration, 0.0, 1000.0, "s", lo_open=True)
    t_step = d["t_step"] if t_step is None else t_step
    if isinstance(t_step, (int, float)) and not isinstance(t_step, bool) and math.isfinite(t_step) \
            and t_step >= duration:
        raise ConfigError(f"the step time must come before the end of the run (step time < duration = {duration:g} s), "
                          f"got {t_step!r}")
    t_step = _check("step time", t_step, period, duration, "s (at least one gait period)")
    control_dt = _check("control_dt", d["control_dt"] if control_dt is None else control_dt, period / 16, 1.0,
                        f"s (T/16 = {period / 16:.4g} s to 1 s)")
    kp = _check("kp", d["kp"] if kp is None else kp, 0.0, MAX_GAIN, "deg of bias per deg")
    ki = _check("ki", d["ki"] if ki is None else ki, 0.0, MAX_GAIN, "1/s")
    kd = _check("kd", d["kd"] if kd is None else kd, 0.0, MAX_GAIN, "s")
    u_min = _check("u_min", d["u_min"] if u_min is None else u_min, -MAX_BIAS_DEG, MAX_BIAS_DEG, "deg (yaw bias)")
    u_max = _check("u_max", d["u_max"] if u_max is None else u_max, -MAX_BIAS_DEG, MAX_BIAS_DEG, "deg (yaw bias)")
    if not u_min < u_max:
        raise ConfigError(f"u_min must be below u_max (deg), got [{u_min:g}, {u_max:g}]")
    b0 = _check("b0", b0, u_min, u_max, "deg (within the bias limits)")
    band = _check("band", band, 0.0, 0.5, "(fraction of the step)", lo_open=True)
    window = _check("window", window, 0.0, duration - t_step, "s", lo_open=True)
    robot = robot if robot is not None else _config.robot(hcfg)
    warnings: list[str] = []
    if start is None:
        start = steady_turn(hcfg, robot=robot, cycle_samples=8)
        if start["status"] not in ("newton", "integration"):
            raise ConfigError(f"heading: the gait has no steady cycle to start from ({start['status']}: "
                              f"{start['message']})")
        if not start["straight"]:
            warnings.append(f"the start gait turns already ({start['turn_rate_deg_s']:.3g} deg/s): the heading "
                            "drifts before the step")
    elif not isinstance(start, dict) or start.get("status") not in ("newton", "integration") or "steady" not in start:
        raise ConfigError("start must be a converged rd.turn result of the loop's robot (status newton or "
                          "integration)")
    y0 = list(start["steady"].y0)
    sim = hcfg["sim"]
    integrator = sim["integrator"] if sim["integrator"] in ("dopri5", "dop853") else "dopri5"
    rad = math.radians
    try:
        raw = _core.run_heading_loop(robot, _config.core_gait(_config.gait(hcfg)), yaw, kp, ki, rad(u_min),
                                     rad(u_max), b0=rad(b0), kd=kd, before=rad(before), after=rad(after),
                                     t_step=t_step, control_dt=control_dt, duration=duration, y0=y0,
                                     rtol=sim["rtol"], atol=sim["atol"], integrator=integrator)
    except ValueError as e:
        raise ConfigError(str(e)) from None
    deg = np.degrees
    t = np.asarray(raw["t"])
    measured = deg(np.asarray(raw["heading"]))
    f = dict(_core.step_figures(t, np.nan_to_num(measured, nan=before), before, after, t_step, band, window))
    # The turn rate over the last period at each instant (deg/s), from the measured heading.
    rate = np.full(t.size, np.nan)
    k = int(round(period / control_dt))
    if 0 < k < t.size:
        rate[k:] = (np.interp(t[k:], t, measured) - np.interp(t[k:] - period, t, measured)) / period
    series = {"t": t, "setpoint": deg(np.asarray(raw["setpoint"])), "measured": measured,
              "error": deg(np.asarray(raw["error"])), "command": deg(np.asarray(raw["command"])),
              "bias": deg(np.asarray(raw["bias"])), "head_heading": deg(np.asarray(raw["head_heading"])),
              "turn_rate": rate, "com": np.asarray(raw["com"])}
    units = {"t": "s", "setpoint": "deg", "measured": "deg", "error": "deg", "command": "deg", "bias": "deg",
             "head_heading": "deg", "turn_rate": "deg/s", "com": "m", "rise_time": "s", "overshoot": "%",
             "settling_time": "s", "steady_error": "deg"}
    bias_peak = math.degrees(raw["bias_peak"])
    settings = dict(loop="heading", before=before, after=after, t_step=t_step, duration=duration,
                    control_dt=control_dt, kp=kp, ki=ki, kd=kd, u_min=u_min, u_max=u_max, b0=b0, band=band,
                    window=window,
                    output="bias", output_unit="deg", yaw_joint=yaw, period=period, rhs_evals=int(raw["rhs_evals"]),
                    steps=int(raw["steps"]), bias_peak_deg=bias_peak, integrator=integrator,
                    final_bias_deg=float(series["command"][-1]),
                    final_turn_rate_deg_s=float(rate[-1]),
                    measurement="cycle-averaged: the heading of the mass centre's displacement over the last "
                                "gait period", warnings=warnings,
                    law="bias = b0 - (kp e + ki I - kd heading'), e = wrap(setpoint - heading); each command "
                        "ramped (quintic, C2) "
                        "over one control step, one step after it is decided")
    return series, f, settings, units


def write_csv(resp, path: str) -> None:
    """The heading loop's series (a StepResponse's), one row per control instant, units in the header."""
    s, u = resp.series, resp.units
    cols = ["t", "setpoint", "measured", "error", "command", "bias", "head_heading", "turn_rate"]
    header = [f"{c} ({u[c]})" for c in cols] + ["com_x (m)", "com_y (m)", "com_z (m)"]
    data = np.column_stack([s[c] for c in cols] + [s["com"]])
    np.savetxt(path, data, delimiter=",", header=",".join(header), comments="", fmt="%.10g")
