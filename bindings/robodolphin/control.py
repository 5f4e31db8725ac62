"""Feedback control of a CPG robot (docs/model.md §19): the step response of a speed or pitch
loop, run in the C++ core at a fixed control rate, and its figures; and a spatial robot's heading
loop (``loop="heading"``, robodolphin.heading, docs/model.md §19.4).

The controllers are C++ classes (cpp/include/robodolphin/control.hpp); this module checks the
arguments, runs the loop (``_core.run_closed_loop``) and measures the response
(``_core.step_figures``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from . import _core
from . import config as _config
from .schema import ConfigError

_check = _config.check_number

LOOPS = ("speed-frequency", "speed-amplitude", "depth", "head-pitch", "heading")

# Per loop: the setpoint's unit, the defaults (setpoints, gains, output limits, step time and run
# length) and what the output is.  The gains were tuned on the paper's robot by hand, a few runs
# each (docs/model.md §19.3); kp, ki are in the core's units: the output (Hz, 1 or rad) per the
# measured quantity (m/s, m or rad), ki per second as well.  The depth plant integrates (an offset
# held at 0 holds the depth), so its loop is P only.
DEFAULTS: dict[str, dict[str, Any]] = {
    "speed-frequency": dict(unit="m/s", before=0.4, after=0.5, kp=15.0, ki=3.0, u_min=0.5, u_max=5.0,
                            t_step=30.0, duration=50.0, output="frequency", output_unit="Hz", scale=1.0),
    "speed-amplitude": dict(unit="m/s", before=0.4, after=0.5, kp=3.0, ki=0.5, u_min=0.1, u_max=2.0,
                            t_step=30.0, duration=50.0, output="amplitude", output_unit="1", scale=1.0),
    "depth": dict(unit="m", before=0.0, after=0.3, kp=0.2, ki=0.0, u_min=-20.0, u_max=20.0,
                  t_step=10.0, duration=40.0, output="offset", output_unit="deg", scale=1.0),
    "head-pitch": dict(unit="deg", before=0.0, after=-10.0, kp=0.1, ki=0.3, u_min=-20.0, u_max=20.0,
                       t_step=20.0, duration=40.0, output="offset", output_unit="deg", scale=math.radians(1.0)),
}

@dataclass
class StepResponse:
    """A step response: the series at every control instant and the figures (units in ``units``)."""

    loop: str
    series: dict[str, np.ndarray]
    figures: dict[str, Any]
    settings: dict[str, Any]
    units: dict[str, str] = field(default_factory=dict)


def step_response(cfg: dict | None = None, loop: str = "speed-frequency", *, before: float | None = None,
                  after: float | None = None, t_step: float | None = None, duration: float | None = None,
                  control_dt: float | None = None, kp: float | None = None, ki: float | None = None,
                  u_min: float | None = None, u_max: float | None = None, band: float = 0.05,
                  window: float = 2.0, kd: float | None = None) -> StepResponse:
    """Run the closed loop from rest with the setpoint stepping from ``before`` to ``after`` at
    ``t_step`` (s) and measure rise time (10-90 %, s), overshoot (% of the step), settling time
    (within ``band`` of the step, s) and steady error (setpoint - mean measured over the last
    ``window`` s, the setpoint's unit).

    The configuration's gait is the CPG's shape (``gait.generator`` need not be ``"cpg"``: the loop
    always runs the CPG, from ``gait.cpg_*``). Speeds in m/s, depths in m (+ down), head pitch in
    degrees (+ nose up); the offset loops' output limits in degrees (radians inside).
    """
    cfg = _config.default_config() if cfg is None else cfg
    if loop not in LOOPS:
        raise ConfigError(f"loop must be one of {', '.join(LOOPS)}, got {loop!r}")
    if loop == "heading":  # a spatial robot's loop: robodolphin.heading (heading in deg, bias limits in deg)
        return heading_response(cfg, before=before, after=after, t_step=t_step, duration=duration,
                                control_dt=control_dt, kp=kp, ki=ki, kd=kd, u_min=u_min, u_max=u_max, band=band,
                                window=window)
    if kd is not None:
        raise ConfigError(f"kd (a derivative gain) is the heading loop's only, not the {loop} loop's")
    d = DEFAULTS[loop]
    control_dt = 0.05 if control_dt is None else control_dt
    before = d["before"] if before is None else before
    after = d["after"] if after is None else after
    kp = d["kp"] if kp is None else kp
    ki = d["ki"] if ki is None else ki
    u_min = d["u_min"] if u_min is None else u_min
    u_max = d["u_max"] if u_max is None else u_max
    t_step = d["t_step"] if t_step is None else t_step
    duration = d["duration"] if duration is None else duration
    offset = d["output"] == "offset"
    lo, hi = {"m/s": (0.0, 10.0), "m": (-100.0, 100.0), "deg": (-90.0, 90.0)}[d["unit"]]
    before = _check("setpoint before", before, lo, hi, d["unit"])
    after = _check("setpoint after", after, lo, hi, d["unit"])
    if offset:
        u_min = _check("u_min", u_min, -90.0, 90.0, "deg")
        u_max = _check("u_max", u_max, -90.0, 90.0, "deg")
    if before == after:
        raise ConfigError("the setpoint must step: before and after are equal")
    duration = _check("duration", duration, 0.0, 1000.0, "s", lo_open=True)
    t_step = _check("step time", t_step, 0.0, duration, "s", lo_open=False)
    control_dt = _check("control_dt", control_dt, 1e-3, 1.0, "s")
    kp = _check("kp", kp, 0.0, 1e6, "")
    ki = _check("ki", ki, 0.0, 1e6, "")
    band = _check("band", band, 0.0, 0.5, "(fraction of the step)", lo_open=True)
    window = _check("window", window, 0.0, duration - t_step, "s", lo_open=True) if duration > t_step else None
    if window is None:
        raise ConfigError("the step time must come before the end of the run (step time < duration)")
    robot = _config.robot(cfg)
    if not isinstance(robot, _core.Robot):
        raise ConfigError("control runs the planar chain: robot.joint_axes must be []")
    cpg = _config.cpg(cfg)
    if control_dt > 0.25 / cpg.frequency:
        raise ConfigError(f"control_dt must be at most a quarter of the CPG period ({0.25 / cpg.frequency:.4g} s "
                          f"at {cpg.frequency:.4g} Hz), got {control_dt:g} s")
    scale = d["scale"]  # the setpoint's unit to the core's (deg to rad)
    out_scale = math.radians(1.0) if offset else 1.0  # the output limits' unit to the core's
    sim = cfg["sim"]
    try:
        raw = _core.run_closed_loop(robot, cpg, loop, kp, ki, u_min * out_scale, u_max * out_scale,
                                    before * scale, after * scale, t_step, control_dt, duration, sim["rtol"], sim["atol"],
                                    sim["integrator"] if sim["integrator"] != "rk4" else "dopri5")
    except ValueError as e:
        raise ConfigError(str(e)) from None
    f = _core.step_figures(raw["t"], raw["measured"], before * scale, after * scale, t_step, band, window)
    f = dict(f)
    f["steady_error"] /= scale
    series = {k: np.asarray(raw[k]) for k in ("t", "setpoint", "measured", "speed", "path_pitch", "depth",
                                             "head_pitch", "x", "y", "theta1", "frequency", "amplitude", "offset")}
    series["setpoint"] = series["setpoint"] / scale
    series["measured"] = series["measured"] / scale
    units = {"t": "s", "setpoint": d["unit"], "measured": d["unit"], "speed": "m/s", "path_pitch": "rad",
             "depth": "m", "head_pitch": "rad",
             "x": "m", "y": "m", "theta1": "rad", "frequency": "Hz", "amplitude": "1", "offset": "rad",
             "rise_time": "s", "overshoot": "%", "settling_time": "s", "steady_error": d["unit"]}
    settings = dict(loop=loop, before=before, after=after, t_step=t_step, duration=duration, control_dt=control_dt,
                    kp=kp, ki=ki, u_min=u_min, u_max=u_max, band=band, window=window, output=d["output"],
                    output_unit=d["output_unit"], rhs_evals=int(raw["rhs_evals"]),
                    measurement="cycle-averaged: the head point's displacement over the last CPG period")
    return StepResponse(loop, series, f, settings, units)


def heading_response(cfg: dict | None = None, **kwargs) -> StepResponse:
    """A spatial robot's heading loop (docs/model.md §19.4): ``robodolphin.heading.run``'s arguments
    (heading setpoints in deg, ``kp`` deg/deg, ``ki`` 1/s, ``kd`` s, bias limits ``u_min``, ``u_max``
    and ``b0`` in deg, ``start``: a ``rd.turn`` result to start on, ``robot``) and its figures."""
    from . import heading

    return StepResponse("heading", *heading.run(cfg, **kwargs))


def step_figure(resp: StepResponse, ax=None):
    """The step response: measured and setpoint over time, and the controller's output below.
    Returns the Figure (draws into ``ax``, a pair of axes, when given)."""
    from .figures._common import _axes_grid

    fig, ax = _axes_grid(ax, 2, 1, 7, 5, sharex=True)
    s, u = resp.series, resp.units
    ax[0].plot(s["t"], s["measured"], label="measured (cycle-averaged)")
    ax[0].step(s["t"], s["setpoint"], where="post", color="k", lw=0.8, ls="--", label="setpoint")
    f = resp.figures
    title = (f"{resp.loop}: rise {f['rise_time']:.2f} s, overshoot {f['overshoot']:.1f} %, "
             f"settling ({100 * f['band']:.0f} %) {f['settling_time']:.2f} s, steady error "
             f"{f['steady_error']:.3g} {u['steady_error']}")
    ax[0].set_title(title, fontsize=9)
    name = {"depth": "depth", "head-pitch": "head pitch", "heading": "heading"}.get(resp.loop, "speed")
    ax[0].set_ylabel(f"{name} ({u['measured']})")
    ax[0].legend(fontsize=8)
    out = resp.settings["output"]
    if out == "bias":  # the heading loop: the yaw joint's scheduled bias and its limits
        ax[1].plot(s["t"], s["bias"], color="C1")
        for lim in (resp.settings["u_min"], resp.settings["u_max"]):
            ax[1].axhline(lim, color="0.5", lw=0.6, ls=":")
        ax[1].set_ylabel("yaw bias (deg)")
    else:
        y = np.degrees(s["offset"][:, 0]) if out == "offset" else s[out]
        ax[1].plot(s["t"], y, color="C1")
        ax[1].set_ylabel(f"CPG {out} ({resp.settings['output_unit']})")
    ax[1].set_xlabel("time (s)")
    return fig


def write_csv(resp: StepResponse, path: str) -> None:
    """The series, one row per control instant, with the units in the header."""
    if resp.loop == "heading":
        from .heading import write_csv as heading_csv

        return heading_csv(resp, path)
    s, u = resp.series, resp.units
    cols = ["t", "setpoint", "measured", "speed", "path_pitch", "depth", "head_pitch", "x", "y", "theta1",
            "frequency", "amplitude"]
    J = s["offset"].shape[1]
    header = [f"{c} ({u[c]})" for c in cols] + [f"offset_{j + 2} (rad)" for j in range(J)]
    data = np.column_stack([s[c] for c in cols] + [s["offset"]])
    np.savetxt(path, data, delimiter=",", header=",".join(header), comments="", fmt="%.10g")
