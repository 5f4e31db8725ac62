"""Actuators (docs/model.md §16): tracking runs and their figures, the feasibility map, and a DC
motor's constants from a servo's datasheet.

With ``actuator.model`` other than ``"ideal"`` the C++ core runs every simulation, steady state and
sweep in the tracking mode: the torque-driven chain with one actuator per joint closing its loop on
the gait's reference angles.  This module turns those runs into what a robot builder asks: can
the servo follow the gait (tracking error, phase lag, time at the limit), what does it cost
(current, electrical power, electrical cost of transport) and how much speed does it lose
against the ideal gait.
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from . import _core
from . import config as _config
from . import schema
from .point import cost_of_transport, settings_from_config, sweep_options
from .style import joint_color, new_figure, styled

MODELS = tuple(schema.KEYS["actuator.model"].choices)


def is_tracking(cfg: dict) -> bool:
    """Whether the configuration's joints have actuators (``actuator.model`` other than ``"ideal"``).

    Args:
        cfg: The configuration.
    """
    return cfg["actuator"]["model"] != "ideal"


def dc_motor_from_datasheet(*, gear_ratio: float, voltage: float, stall_torque: float, stall_current: float,
                            no_load_speed_rpm: float, standby_current: float = 0.0,
                            coulomb_friction: float = 0.0, viscous_friction: float = 0.0,
                            friction_smoothing: float = 1.0) -> dict:
    """The DC motor's constants (``[actuator]`` keys) from a geared servo's datasheet (docs/model.md §16.4).

    The sheet gives the stall torque and current and the no-load speed at the output, at one voltage.
    The friction it does not give is assumed at the output (``coulomb_friction``, N m;
    ``viscous_friction``, N m s/rad) and moved to the motor shaft (/G, /G^2).  Then

    - the winding's resistance from the stall current less the electronics' standby current:
      R = V / (I_s - I_0) (at stall the back-EMF is zero);
    - the torque constant K (= K_t = K_e) from the no-load speed, where the motor's torque only
      balances its friction, K (V - K w_0) / R = b w_0 + tau_c tanh(w_0 / w_s), the larger root;
    - the gear efficiency from the stall torque on the driving branch (the joint creeping
      forward): tau_s = eta G (K I - tau_c).

    Args:
        gear_ratio: G, motor turns per output turn.
        voltage: The sheet's supply voltage, V.
        stall_torque: N m at the output.
        stall_current: A, as the sheet gives it (the servo's whole draw).
        no_load_speed_rpm: The output's no-load speed, rev/min.
        standby_current: The electronics' draw, A, subtracted from the stall current.
        coulomb_friction: Assumed Coulomb friction at the output, N m.
        viscous_friction: Assumed viscous friction at the output, N m s/rad.
        friction_smoothing: w_s, rad/s at the motor shaft (``actuator.friction_smoothing``).

    Returns:
        ``torque_constant``, ``resistance``, ``gear_ratio``, ``gear_efficiency``, ``viscous_friction``,
        ``coulomb_friction`` (motor shaft) and ``supply_voltage``.

    Raises:
        ValueError: Inconsistent figures (no real K, or an efficiency outside (0, 1]).
    """
    G, V = float(gear_ratio), float(voltage)
    for name, v in (("gear_ratio", G), ("voltage", V), ("stall_torque", stall_torque),
                    ("stall_current", stall_current), ("no_load_speed_rpm", no_load_speed_rpm)):
        if not (math.isfinite(v) and v > 0):
            raise ValueError(f"{name} must be finite and > 0, got {v!r}")
    current = stall_current - standby_current
    if not current > 0:
        raise ValueError(f"standby_current must be below stall_current, got {standby_current} and {stall_current}")
    R = V / current
    w0 = no_load_speed_rpm * 2 * math.pi / 60 * G
    tau_c, b = coulomb_friction / G, viscous_friction / G**2
    friction = b * w0 + tau_c * math.tanh(w0 / friction_smoothing)
    disc = V * V - 4 * w0 * R * friction
    if disc < 0:
        raise ValueError("the assumed friction exceeds what the no-load speed allows (no real torque constant)")
    K = (V + math.sqrt(disc)) / (2 * w0)
    eta = stall_torque / (G * (K * current - tau_c))
    if not 0 < eta <= 1:
        raise ValueError(f"the stall torque implies a gear efficiency of {eta:.4g}, outside (0, 1]")
    return {"torque_constant": K, "resistance": R, "gear_ratio": G, "gear_efficiency": eta,
            "viscous_friction": b, "coulomb_friction": tau_c, "supply_voltage": V}


def datasheet_point(motor: dict, voltage: float) -> dict:
    """What the motor model gives where a datasheet measures (the driving branch, tanh ~ 1).

    Args:
        motor: The motor's constants (``dc_motor_from_datasheet``'s keys).
        voltage: The supply voltage, V.

    Returns:
        ``stall_torque`` (N m) and ``stall_current`` (A), and ``no_load_speed_rpm`` at the output.
    """
    K, R, G = motor["torque_constant"], motor["resistance"], motor["gear_ratio"]
    eta, b, tau_c = motor["gear_efficiency"], motor["viscous_friction"], motor["coulomb_friction"]
    current = voltage / R
    wm = (K * voltage / R - tau_c) / (K * K / R + b)
    return {"stall_torque": eta * G * (K * current - tau_c), "stall_current": current,
            "no_load_speed_rpm": wm / G * 60 / (2 * math.pi)}


def dynamixel_position_gain(p_gain: float, supply_voltage: float, pwm_max: float = 885.0,
                            pulses_per_rev: int = 4096) -> float:
    """A DYNAMIXEL X's Position P Gain (control-table units) as ``actuator.motor_kp`` (V/rad).

    ROBOTIS's e-Manual: K_P = P Gain / 128 maps the position error in encoder pulses to the PWM
    output, whose full scale ``pwm_max`` is the supply voltage (the constant includes the sampling
    time, and ROBOTIS calls the loop's details proprietary: a reading, not a measurement).

    Args:
        p_gain: The control table's Position P Gain (900 by default on the XH430-W350).
        supply_voltage: V.
        pwm_max: The PWM value of 100 % duty (885).
        pulses_per_rev: The encoder's pulses per output revolution (4096).

    Returns:
        The proportional gain from the joint's angle error to the motor's voltage, V/rad.
    """
    return p_gain / 128.0 * (supply_voltage / pwm_max) / (2 * math.pi / pulses_per_rev)


def torque_envelope(robot: "_core.Robot", omegas: Sequence[float]) -> np.ndarray:
    """Each joint's torque-speed envelope: its largest |torque| at the given joint rates.

    Args:
        robot: A robot with actuators.
        omegas: Joint rates, rad/s.

    Returns:
        (joints, len(omegas)), N m.
    """
    return np.array([[a.torque_bound(float(w)) for w in omegas] for a in robot.actuators])


def tracking_summary(robot: "_core.Robot", steady: "_core.SteadyResult", ideal_speed: float) -> dict:
    """The tracking table of a steady cycle, in degrees, amperes and watts (docs/model.md §16.5).

    Args:
        robot: The robot (with actuators).
        steady: Its steady state in the tracking mode.
        ideal_speed: The steady speed of the same gait with ideal actuators, m/s.

    Returns:
        Per joint ``rms_error_deg``, ``peak_error_deg``, ``phase_lag_deg``, ``limit_fraction``,
        ``speed_limit_fraction``, ``peak_torque_nm``, ``peak_current_a``; and ``steady_speed``,
        ``ideal_speed``, ``speed_ratio``, ``mean_joint_power_w``, ``mean_electrical_power_w``,
        ``peak_electrical_power_w``, ``mean_copper_loss_w``, ``mean_friction_loss_w``,
        ``cost_of_transport`` (mechanical) and ``electrical_cost_of_transport``; ``status``.
        NaN where the steady state failed or the actuator has no motor.
    """
    nj = robot.links - 1
    nan = [math.nan] * nj
    t = steady.tracking
    ok = steady.status != "failed" and t is not None
    speed = steady.mean_speed if ok else math.nan

    def deg(v):
        return [math.degrees(x) for x in v] if ok else nan

    p_el = t.mean_electrical_power if ok else math.nan
    p_mech = t.mean_joint_power if ok else math.nan
    return {
        "status": steady.status,
        "rms_error_deg": deg(t.rms_error if ok else nan),
        "peak_error_deg": deg(t.peak_error if ok else nan),
        "phase_lag_deg": deg(t.phase_lag if ok else nan),
        "limit_fraction": list(t.limit_fraction) if ok else nan,
        "speed_limit_fraction": list(t.speed_limit_fraction) if ok else nan,
        "peak_torque_nm": list(t.peak_torque) if ok else nan,
        "peak_current_a": list(t.peak_current) if ok else nan,
        "steady_speed": speed,
        "ideal_speed": ideal_speed,
        "speed_ratio": speed / ideal_speed if ideal_speed and math.isfinite(ideal_speed) else math.nan,
        "mean_joint_power_w": p_mech,
        "mean_electrical_power_w": p_el,
        "peak_electrical_power_w": t.peak_electrical_power if ok else math.nan,
        "mean_copper_loss_w": t.mean_copper_loss if ok else math.nan,
        "mean_friction_loss_w": t.mean_friction_loss if ok else math.nan,
        "cost_of_transport": cost_of_transport(p_mech, robot.total_mass, speed),
        "electrical_cost_of_transport": cost_of_transport(p_el, robot.total_mass, speed),
    }


def ideal_config(cfg: dict) -> dict:
    """The same configuration with ideal actuators (the gait followed exactly).

    Args:
        cfg: The configuration (not changed).
    """
    out = {s: dict(t) for s, t in cfg.items()}
    out["actuator"]["model"] = "ideal"
    return out


def ideal_speed(cfg: dict, gait: "_core.FourierGait", integrator: str) -> float:
    """The steady speed of a gait with ideal actuators (the joints on the gait exactly).

    Args:
        cfg: The configuration (its actuators are replaced by ideal ones).
        gait: The core gait.
        integrator: The steady solver's integrator.

    Returns:
        The steady speed, m/s (NaN when no steady state is found).
    """
    st = _core.steady_state(_config.robot(ideal_config(cfg)), gait, integrator=integrator)
    return st.mean_speed if st.status != "failed" else math.nan


def tracking_point(cfg: dict, k_amp: float | None = None, psi_deg: float | None = None,
                   steady_integrator: str | None = None) -> dict:
    """The steady cycle of one gait with the configuration's actuators, against the ideal gait's.

    Args:
        cfg: A configuration with ``actuator.model`` other than ``"ideal"``.
        k_amp: The fluke's amplitude factor; default ``gait.k_amp``.
        psi_deg: The fluke's phase advance; default ``gait.psi_deg``.
        steady_integrator: The steady solver's integrator; default ``sim.integrator`` (dopri5).

    Returns:
        ``summary`` (``tracking_summary``), ``steady`` (the tracking steady state), ``ideal`` (the ideal
        one), ``robot``.

    Raises:
        ConfigError: The actuators are ideal, or a value is out of range.
    """
    if not is_tracking(cfg):
        raise _config.ConfigError('tracking_point needs actuator.model other than "ideal"')
    robot = _config.robot(cfg)
    gait = _config.core_gait(_config.gait(cfg, k_amp, psi_deg))
    method = steady_integrator or cfg["sim"]["integrator"]
    if not _config.INTEGRATOR_INFO[method].steady:
        method = _core.SteadyOptions().integrator
    st = _core.steady_state(robot, gait, integrator=method)
    ideal = _core.steady_state(_config.robot(ideal_config(cfg)), gait, integrator=method)
    ideal_speed = ideal.mean_speed if ideal.status != "failed" else math.nan
    return {"summary": tracking_summary(robot, st, ideal_speed), "steady": st, "ideal": ideal, "robot": robot}


def tracking_lines(summary: dict) -> list[str]:
    """The tracking table as text lines (what ``robodolphin simulate`` prints).

    Args:
        summary: ``tracking_summary``'s dict.

    Returns:
        The lines, without newlines.
    """
    s = summary
    lines = ["  joint  rms_err_deg  peak_err_deg  lag_deg  at_limit  peak_tau_Nm  peak_I_A"]
    for k in range(len(s["rms_error_deg"])):
        lines.append(f"  {k + 2:5d}  {s['rms_error_deg'][k]:11.3f}  {s['peak_error_deg'][k]:12.3f}  "
                     f"{s['phase_lag_deg'][k]:7.2f}  {s['limit_fraction'][k]:8.3f}  {s['peak_torque_nm'][k]:11.3f}  "
                     f"{s['peak_current_a'][k]:8.3f}")
    lines.append(f"  steady speed {s['steady_speed']:.4f} m/s against the ideal gait's {s['ideal_speed']:.4f} m/s "
                 f"({100 * s['speed_ratio']:.1f} %)")
    lines.append(f"  mean joint power {s['mean_joint_power_w']:.3f} W (CoT {s['cost_of_transport']:.4f}); "
                 f"electrical {s['mean_electrical_power_w']:.3f} W, peak {s['peak_electrical_power_w']:.3f} W "
                 f"(CoT {s['electrical_cost_of_transport']:.4f}); copper {s['mean_copper_loss_w']:.3f} W, "
                 f"friction and gear {s['mean_friction_loss_w']:.3f} W")
    return lines


def feasibility_map(cfg: dict, k_amp_values: Sequence[float], psi_deg_values: Sequence[float],
                    max_error_deg: float, threads: int = 1):
    """Where the configuration's actuators track the gait within ``max_error_deg`` (docs/model.md §16.6).

    A steady-only sweep of the tracking mode over the grid (each k_amp row a warm-start chain);
    a point is feasible when its steady cycle converged and every joint's peak tracking error is
    within ``max_error_deg``.

    Args:
        cfg: A configuration with actuators.
        k_amp_values: The fluke's amplitude factors.
        psi_deg_values: The fluke's phase advances, deg (in ``gait.psi_unit``).
        max_error_deg: The largest peak tracking error accepted, deg (> 0).
        threads: C++ threads (the numbers do not depend on it).

    Returns:
        An xarray Dataset over (k_amp, psi_deg): ``steady_speed`` (m/s), ``ideal_speed`` (m/s),
        ``peak_error_deg`` and ``rms_error_deg`` (the worst joint), ``limit_fraction`` (the worst
        joint), ``mean_electrical_power_w``, ``feasible`` (bool), ``status``; attrs ``max_error_deg``.
    """
    import xarray as xr

    if not is_tracking(cfg):
        raise _config.ConfigError('the feasibility map needs actuator.model other than "ideal"')
    if not (math.isfinite(max_error_deg) and max_error_deg > 0):
        raise _config.ConfigError(f"max_error_deg must be finite and > 0, got {max_error_deg!r}")
    _config.require_fitted_cycle(cfg, "feasibility")
    ks = np.asarray(k_amp_values, dtype=float)
    ps = np.asarray(psi_deg_values, dtype=float)
    for k in ks:
        for p in ps:
            _config.fluke_values(cfg, k, p)
    fluke = _config.fluke_modification(cfg)
    settings = settings_from_config(cfg, "steady", both=False)
    kk, pp = np.meshgrid(ks, ps, indexing="ij")
    chain = np.repeat(np.arange(ks.size) * ps.size, ps.size).astype(np.int64)
    out = {}
    for label, c in (("tracking", cfg), ("ideal", ideal_config(cfg))):
        robot = _config.robot(c)
        base = _config.core_gait(_config.base_gait(c))
        out[label] = (robot, _core.sweep(robot, base, kk.ravel(), fluke.psi_rad(pp.ravel()),
                                         sweep_options(settings, threads, fluke.reference), chain=chain))
    robot, recs = out["tracking"]
    ideal = [r.steady.mean_speed if r.steady.status != "failed" else math.nan for r in out["ideal"][1]]
    rows = [tracking_summary(robot, r.steady, v) for r, v in zip(recs, ideal)]
    shape = (ks.size, ps.size)

    def grid(f):
        return (("k_amp", "psi_deg"), np.array([f(r) for r in rows], dtype=float).reshape(shape))

    ds = xr.Dataset(
        {
            "steady_speed": grid(lambda r: r["steady_speed"]),
            "ideal_speed": grid(lambda r: r["ideal_speed"]),
            "peak_error_deg": grid(lambda r: max(r["peak_error_deg"])),
            "rms_error_deg": grid(lambda r: max(r["rms_error_deg"])),
            "limit_fraction": grid(lambda r: max(r["limit_fraction"])),
            "mean_electrical_power_w": grid(lambda r: r["mean_electrical_power_w"]),
            "status": (("k_amp", "psi_deg"), np.array([r["status"] for r in rows]).reshape(shape)),
        },
        coords={"k_amp": ks, "psi_deg": ps},
        attrs={"max_error_deg": float(max_error_deg), "actuator": cfg["actuator"]["model"]},
    )
    ds["feasible"] = (ds["status"] != "failed") & (ds["peak_error_deg"] <= max_error_deg)
    for name, unit in (("steady_speed", "m/s"), ("ideal_speed", "m/s"), ("peak_error_deg", "deg"),
                       ("rms_error_deg", "deg"), ("limit_fraction", "1"), ("mean_electrical_power_w", "W")):
        ds[name].attrs["units"] = unit
    return ds


@styled
def feasibility_figure(ds, ax=None):
    """The feasibility map: the peak tracking error over (k_amp, psi), the feasible region outlined.

    Args:
        ds: ``feasibility_map``'s Dataset.
        ax: The axes to draw on; default a new figure.

    Returns:
        The matplotlib Figure (the one of ``ax`` when given).
    """
    if ax is None:
        ax = new_figure().add_subplot()
    fig = ax.figure
    err = ds["peak_error_deg"].values
    mesh = ax.pcolormesh(ds["psi_deg"].values, ds["k_amp"].values, err, shading="nearest", cmap="viridis")
    fig.colorbar(mesh, ax=ax, label="peak tracking error (deg, worst joint)")
    feasible = ds["feasible"].values
    if feasible.any() and not feasible.all() and min(feasible.shape) > 1:  # a contour needs a 2-D grid
        ax.contour(ds["psi_deg"].values, ds["k_amp"].values, feasible.astype(float), levels=[0.5], colors="w")
    kk, pp = np.meshgrid(ds["k_amp"].values, ds["psi_deg"].values, indexing="ij")
    ax.plot(pp[feasible], kk[feasible], "w.", ms=4, label=f"within {ds.attrs['max_error_deg']:g} deg")
    ax.set_xlabel("psi (deg)")
    ax.set_ylabel("k_amp")
    ax.set_title(f"{ds.attrs['actuator']}: where the joints track the gait")
    if feasible.any():
        ax.legend(loc="upper right")
    return fig


@styled
def tracking_figure(cycle, ax=None):
    """Each joint's angle against the gait's reference over one period of a tracking run (degrees).

    Args:
        cycle: A tracking run's ``SimulationResult`` (e.g. one period on the steady cycle), with
            ``theta_ref`` among its series.
        ax: The axes to draw on; default a new figure.

    Returns:
        The matplotlib Figure (the one of ``ax`` when given).
    """
    if "theta_ref" not in cycle.series:
        raise ValueError("tracking_figure needs a tracking run (actuator.model other than \"ideal\")")
    if ax is None:
        ax = new_figure().add_subplot()
    t = np.asarray(cycle.t) - cycle.t[0]
    theta, ref = np.degrees(cycle.q[:, 3:]), np.degrees(cycle.theta_ref)
    for k in range(ref.shape[1]):
        c = joint_color(k)
        ax.plot(t, ref[:, k], color=c, ls="--", lw=1.0)
        ax.plot(t, theta[:, k], color=c, label=f"theta{k + 2}")
    ax.plot([], [], color="0.4", ls="--", lw=1.0, label="gait (reference)")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("joint angle (deg)")
    ax.set_title("joints against the gait's reference")
    ax.legend(loc="upper right", fontsize="small", ncols=2)
    return ax.figure


__all__ = [
    "MODELS", "datasheet_point", "dc_motor_from_datasheet", "dynamixel_position_gain", "feasibility_figure",
    "feasibility_map", "ideal_config", "is_tracking", "torque_envelope", "tracking_lines", "tracking_point",
    "tracking_figure", "tracking_summary",
]
