"""Python face of the simulator: run a configuration, get NumPy arrays back."""

from __future__ import annotations

import csv
import dataclasses
import json
import os
from typing import Any, Sequence

import numpy as np

from . import _core
from . import config as _config
from . import schema
from . import spatial as _spatial
from .gait.profile import FourierGait as _FourierGait
from .writers import atomic_open

SimulationError = _core.SimulationError
MAX_SAMPLES = 2_000_000  # recorded samples per run (each holds ~60 numbers)


# The unit of every series (series.npz holds them as the JSON text ``units``); a mixed vector names each part.
SERIES_UNITS = {
    "t": "s", "q": "planar: m (x, y), rad (theta_i); spatial: m (x, y, z of O1), 1 (the head's quaternion "
    "qw, qx, qy, qz), rad (theta_2..)", "u": "planar: m/s (u_1, u_2), rad/s; spatial: m/s (v in A_1), rad/s (w in "
    "A_1, theta_dot_2..)", "udot": "the rates of u: m/s^2, rad/s^2", "tau": "N m", "positions": "m",
    "link_force": "N", "link_moment": "N m", "alpha": "rad", "branch": "1 (0 lift, 1 plate, 2 sliding)",
    "power": "W", "kinetic_energy": "J", "load_power": "W", "drag_power": "W",
    "rotation": "1 (R_i of each link, [v]_N = R_i [v]_i)",
    "quaternion": "1 (each link's frame in N, (w, x, y, z), scalar first, w >= 0)",
}


# Summary keys renamed so that one name has one meaning (issue 24): the old name raises a KeyError naming the new.
RENAMED = {"torque_amplitude": "torque_amplitude_from_rest"}


class Summary(dict):
    """A run's summary: a dict whose renamed keys (``RENAMED``) raise a KeyError that names the new key."""

    def __missing__(self, key):
        if key in RENAMED:
            raise KeyError(f"{key!r} was renamed {RENAMED[key]!r} (over the last period of the run from rest; the "
                           "steady cycle's amplitudes are study_point's tau1_amplitude.. and torque_amplitude_steady)")
        raise KeyError(key)


@dataclasses.dataclass
class SimulationResult:
    """Time series at the sample times plus the run's summary.

    Every series is also an attribute (``res.tau`` is ``res.series["tau"]``). S is the number of
    samples, N the number of links.

    Attributes:
        series: The arrays by name: ``t`` (S,) time (s); ``q``/``u``/``udot`` (S, N+2) coordinates,
            speeds and their rates (docs/model.md §3.1); ``tau`` (S, N-1) joint torques (N m);
            ``positions`` (S, points, 2) in the order of ``point_names`` (m); ``link_force``
            (S, N, 2) the force at each hydrodynamic centre (N); ``link_moment`` (S, N) (N m);
            ``alpha`` (S,) the fluke's angle of attack (rad); ``branch`` (S,) the fluke's branch
            (0 lift, 1 plate, 2 sliding on the stall boundary); ``power`` (S,) the joint power
            sum tau_k theta'_(k+1) (W); ``kinetic_energy`` (J), ``load_power`` and ``drag_power`` (W).
            Tracking runs (``actuator.model`` not ``"ideal"``, docs/model.md §16) add ``theta_ref``
            (S, N-1) the gait's angles (rad), ``current`` (A) and ``voltage`` (V) (S, N-1; NaN without
            a motor), ``at_limit`` (S, N-1; bit 0 torque or voltage limit, bit 1 speed command),
            ``electrical_power``, ``copper_loss``, ``friction_loss`` (S,) (W) and ``energy`` (S, 5)
            (J from the start: electrical, copper, friction and gear, joint work, loads' work).
        summary: The run's figures: ``mean_speed`` (m/s, the distance swum over the duration), ``period_mean_speed``
            (m/s, one per period), ``torque_amplitude_from_rest`` (N m, one per joint, half
            peak-to-peak over the last period of the run from rest; the old name ``torque_amplitude`` raises a
            KeyError naming it), ``mean_power`` (W), ``settle_time`` (s), ``rhs_evals``, ``steps``,
            ``stall_switches``, ``wall_time`` (s), ``period`` and ``duration`` (s); tracking runs add
            ``tracking``, the last period's figures (``_core.TrackingFigures`` fields, rad, A, W; None
            when the samples do not span it).
        point_names: The names of the tracked points (nose, O1, J1.., G2.., H2..).
        config: The configuration the run was made with (written by ``save`` as config.json).
    """

    series: dict[str, np.ndarray]
    summary: dict[str, Any]
    point_names: list[str]
    config: dict | None = None

    def __getattr__(self, name):
        # Only called for missing attributes; guard the fields themselves so
        # copy and pickle (which probe before __init__ ran) work.
        if name.startswith("__") or name in ("series", "summary", "point_names", "config"):
            raise AttributeError(name)
        try:
            return self.series[name]
        except KeyError:
            raise AttributeError(name) from None

    def point(self, name: str) -> np.ndarray:
        """The track of a named point.

        Args:
            name: One of ``point_names``: ``nose``, ``O1``, ``J1``..``JN`` (``JN`` the fluke's trailing
                tip), ``G2``.. (mass centres), ``H2``.. (hydrodynamic centres).

        Returns:
            The positions (S, 2), in m.

        Raises:
            ValueError: ``name`` is not a point of this model.
        """
        return self.series["positions"][:, self.point_names.index(name), :]

    def save(self, out_dir: str | os.PathLike) -> dict[str, str]:
        """Write the run into a directory (created if needed).

        Each file is written atomically (a temporary file, fsync'd, renamed over the name): on a full
        disk none is left truncated under its name, and the OSError names the file.

        Args:
            out_dir: The directory.

        Returns:
            The files written, by kind: ``npz`` (series.npz, every array), ``csv`` (series.csv, the flat
            columns of ``flat_columns``), ``summary`` (summary.json) and, when the configuration is
            known, ``config`` (config.json).
        """
        out = os.fspath(out_dir)
        os.makedirs(out, exist_ok=True)
        files = {
            "npz": os.path.join(out, "series.npz"),
            "csv": os.path.join(out, "series.csv"),
            "summary": os.path.join(out, "summary.json"),
        }
        units = {k: v for k, v in SERIES_UNITS.items() if k in self.series}
        with atomic_open(files["npz"], "wb") as fh:
            np.savez_compressed(fh, **self.series, point_names=np.array(self.point_names),
                                units=np.array(json.dumps(units)))
        cols, data = self.flat_columns()
        with atomic_open(files["csv"], newline="") as fh:
            w = csv.writer(fh)
            w.writerow(cols)
            w.writerows(np.column_stack(data).tolist())
        with atomic_open(files["summary"]) as fh:
            json.dump(self.summary, fh, indent=2)
            fh.write("\n")
        if self.config is not None:
            files["config"] = os.path.join(out, "config.json")
            with atomic_open(files["config"]) as fh:
                json.dump(self.config, fh, indent=2)
                fh.write("\n")
        return files

    def flat_columns(self):
        """The series as flat CSV columns: their names, each with its unit as a suffix, and their arrays.

        Returns:
            ``(names, arrays)``: ``t_s``, ``x_m``, ``y_m``, ``theta1_rad``.., ``u1_m_s``, ``u2_m_s``,
            ``u3_rad_s``.., their rates (``u1dot_m_s2``, ``u3dot_rad_s2``..), ``tau1_n_m``.. (joint k's
            torque, joint k between links k and k+1), the x and y (m) of the nose, O1, the fluke tip JN and
            the fluke's hydrodynamic centre HN (``JN_x_m``, ...), the fluke's hydrodynamic force
            (``fluke_force_x_n``, ``fluke_force_y_n``, in N), then ``alpha_rad`` (the fluke's angle of
            attack), ``branch`` (0 lift, 1 plate, 2 sliding), ``power_w``, ``kinetic_energy_j``,
            ``load_power_w``, ``drag_power_w``; each array (S,).  A spatial chain's: ``x_m, y_m, z_m``, the
            head's quaternion ``qw, qx, qy, qz`` (1), ``theta2_rad``.., ``v1_m_s``.., ``w1_rad_s``..,
            ``thetadot2_rad_s``.., and x, y, z of each point.  Every position of every point is in series.npz.
        """
        s = self.series
        spatial = s["positions"].shape[-1] == 3
        n = s["tau"].shape[1] + 1
        cols, data = ["t_s"], [s["t"]]
        if spatial:  # a spatial chain (docs/model.md §14.1): O1, the head's quaternion, the joints
            qn = ["x_m", "y_m", "z_m", "qw", "qx", "qy", "qz"] + [f"theta{i}_rad" for i in range(2, n + 1)]
            un = (["v1_m_s", "v2_m_s", "v3_m_s", "w1_rad_s", "w2_rad_s", "w3_rad_s"]
                  + [f"thetadot{i}_rad_s" for i in range(2, n + 1)])
        else:
            qn = ["x_m", "y_m"] + [f"theta{i}_rad" for i in range(1, n + 1)]
            un = ["u1_m_s", "u2_m_s"] + [f"u{i + 2}_rad_s" for i in range(1, n + 1)]
        rates = [c.replace("_m_s", "dot_m_s2", 1) if c.endswith("_m_s") else c.replace("_rad_s", "dot_rad_s2", 1)
                 for c in un]
        for names, key in ((qn, "q"), (un, "u"), (rates, "udot")):
            cols += names
            data += list(s[key].T)
        cols += [f"tau{k}_n_m" for k in range(1, n)]
        data += list(s["tau"].T)
        for name in ("nose", "O1", f"J{n}", f"H{n}"):
            k = self.point_names.index(name)
            for c, axis in enumerate("xyz"[: s["positions"].shape[-1]]):
                cols.append(f"{name}_{axis}_m")
                data.append(s["positions"][:, k, c])
        for c, axis in enumerate("xyz"[: s["link_force"].shape[-1]]):
            cols.append(f"fluke_force_{axis}_n")
            data.append(s["link_force"][:, -1, c])
        for key, name in (("alpha", "alpha_rad"), ("branch", "branch"), ("power", "power_w"),
                          ("kinetic_energy", "kinetic_energy_j"), ("load_power", "load_power_w"),
                          ("drag_power", "drag_power_w")):
            cols.append(name)
            data.append(s[key])
        return cols, data


def _check_array(name: str, value, size: int | None = None) -> list[float]:
    a = np.asarray(value, dtype=float).ravel()
    if size is not None and a.size != size:
        raise ValueError(f"{name} must have {size} entries, got {a.size}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be finite (got NaN or inf)")
    return a.tolist()


def simulate(
    cfg: dict | None = None,
    *,
    robot: "_core.Robot | None" = None,
    gait: "_FourierGait | _core.FourierGait | None" = None,
    periods: float | None = None,
    k_amp: float | None = None,
    psi_deg: float | None = None,
    samples_per_period: int | None = None,
    sample_times: Sequence[float] | None = None,
    y0: Sequence[float] | None = None,
    t0: float = 0.0,
    integrator: str | None = None,
    rtol: float | None = None,
    atol: float | None = None,
    rk4_steps_per_period: int | None = None,
    torques: tuple[Sequence[float], Any] | None = None,
    locate_stall: bool = True,
    ramp: "_core.InputRamp | None" = None,
) -> SimulationResult:
    """Simulate the robot swimming with a prescribed gait (or given joint torques).

    Starts at rest (docs/model.md §4.1) unless ``y0`` is given. The GIL is released while the C++
    core runs, and Ctrl-C stops it within milliseconds (``KeyboardInterrupt``).

    Args:
        cfg: A configuration (``rd.load_config()``); default the paper preset.
        robot: The C++ robot to use instead of the one ``cfg`` builds.
        gait: The gait to use instead of the one ``cfg`` builds (a fitted ``FourierGait``).
        periods: The run's length in gait periods; default ``sim.periods``.
        k_amp: The fluke's amplitude factor; default ``gait.k_amp``.
        psi_deg: The fluke's phase advance (deg); default ``gait.psi_deg``.
        samples_per_period: Recorded samples per period; default ``sim.samples_per_period``.
        sample_times: Explicit sample times (s, increasing) instead of ``samples_per_period``.
        y0: The initial state: (x, y, theta_1, u_1, u_2, u_3) in prescribed mode, (q, u) in
            torque-driven mode; with ``gait.generator = "cpg"`` optionally followed by the CPG's
            5 (N - 1) states (a previous run's ``y_end``), else they start at ``gait.cpg_start``.
        t0: The start time (s).
        integrator: One of ``config.INTEGRATORS`` (``dopri5``, ``dop853``, ``cvode``, ``rk4``); default
            ``sim.integrator``.
        rtol: The relative tolerance; default ``sim.rtol``.
        atol: The absolute tolerance; default ``sim.atol``.
        rk4_steps_per_period: The fixed RK4 steps per period (``integrator="rk4"`` only).
        torques: ``(times, values)`` switches to the torque-driven mode: values (len(times), N-1)
            in N m, interpolated linearly; the gait then only sets the initial joint state.
        locate_stall: Locate each stall switch (docs/model.md §6; the default); False integrates the
            hard switch unlocated.
        ramp: A maneuver's ramp of the steering inputs (``_core.InputRamp``; a spatial robot in prescribed
            mode; docs/model.md §15.12, ``robodolphin.maneuver``); default none.

    Returns:
        The time series and the summary.

    Raises:
        ConfigError: A configuration value is out of range (the message names it).
        ValueError: A bad argument (the message names it and its valid range).
        SimulationError: The integration failed; ``t_reached`` is the time reached (s).
    """
    cfg = _config.default_config() if cfg is None else cfg
    _config.check_structure(cfg)
    sim = cfg["sim"]
    if robot is None:
        robot = _config.robot(cfg)
    elif not isinstance(robot, (_core.Robot, _core.SpatialRobot)):
        raise ValueError(f"robot must be a robodolphin Robot (rd.config_robot(cfg)), got {type(robot).__name__}")
    from_config = gait is None
    if gait is None:
        gait = _config.gait(cfg, k_amp, psi_deg)
    elif k_amp is not None or psi_deg is not None:
        raise ValueError("k_amp/psi_deg modify the configuration's gait; pass them without gait=")
    if isinstance(gait, _FourierGait):
        core_gait = _config.core_gait(gait)
        if from_config:
            core_gait = _config.generated_gait(cfg, core_gait)  # gait.generator (docs/model.md §18)
    elif isinstance(gait, _core.FourierGait):
        core_gait = gait
    else:
        raise ValueError(f"gait must be a FourierGait (rd.config_gait(cfg)), got {type(gait).__name__}")
    if core_gait.joints != robot.links - 1:
        raise ValueError(
            f"gait has {core_gait.joints} joints; the {robot.links}-link robot needs {robot.links - 1}"
        )
    # The arguments override the [sim] keys: each is checked as its key is (robodolphin.schema).
    given = {"periods": periods, "samples_per_period": samples_per_period, "rk4_steps_per_period": rk4_steps_per_period,
             "rtol": rtol, "atol": atol, "integrator": integrator}
    kwargs: dict[str, Any] = {name: schema.KEYS[f"sim.{name}"].check(sim[name] if value is None else value, name=name)
                              for name, value in given.items()}
    periods, spp = kwargs["periods"], kwargs["samples_per_period"]
    kwargs.update(t0=schema.finite("t0", t0), locate_stall=bool(locate_stall))
    if sample_times is None:
        if periods * spp > MAX_SAMPLES:
            raise ValueError(
                f"periods x samples_per_period = {periods * spp:.0f} recorded samples; at most {MAX_SAMPLES} "
                "(lower samples_per_period or pass sample_times)"
            )
    else:
        st = np.asarray(sample_times, dtype=float)
        if st.ndim != 1 or st.size == 0:
            raise ValueError(f"sample_times must be a non-empty 1-D sequence of times (s), got shape {st.shape}")
        if st.size > MAX_SAMPLES:
            raise ValueError(f"sample_times has {st.size} entries; at most {MAX_SAMPLES} recorded samples")
        kwargs["sample_times"] = _check_array("sample_times", st)
    if y0 is not None:
        kwargs["y0"] = _check_array("y0", y0)
    if torques is not None:
        if not isinstance(torques, (tuple, list)) or len(torques) != 2:
            raise ValueError("torques must be a pair (times (S,), values (S, N-1))")
        times, values = torques
        tt = np.asarray(times, dtype=float)
        tv = np.asarray(values, dtype=float)
        if tv.ndim == 1:
            tv = tv[:, None]
        if tt.ndim != 1 or tv.ndim != 2 or tv.shape[0] != tt.size:
            raise ValueError(f"torques: times must be (S,) and values (S, N-1); got {tt.shape} and {tv.shape}")
        kwargs["torques"] = _core.TorqueTable(tt, tv)
    if ramp is not None:
        if not isinstance(ramp, _core.InputRamp):
            raise ValueError(f"ramp must be a robodolphin._core.InputRamp, got {type(ramp).__name__}")
        kwargs["ramp"] = ramp
    raw = _core.simulate(robot, core_gait, **kwargs)
    # The names of the series and of the summary are the bound SimResult's (one list, bindings/).
    series = {k: getattr(raw, k) for k in _core.SimResult.SERIES}
    summary = Summary((RENAMED.get(k, k), getattr(raw, k)) for k in _core.SimResult.SUMMARY)
    if raw.dim == 3:  # a spatial chain: each link's rotation, the 3D track, heading, pitch and roll
        series.update({k: getattr(raw, k) for k in _core.SimResult.SPATIAL_SERIES})
        series["quaternion"] = _spatial.quaternions(series["rotation"])  # every link's frame, every sample
        summary.update({k: getattr(raw, k) for k in _core.SimResult.SPATIAL_SUMMARY})
    if raw.dim == 2 and robot.tracking:  # a tracking run (docs/model.md §16): its series, and the last period's figures
        series.update({k: getattr(raw, k) for k in _core.SimResult.TRACKING_SERIES})
        summary["tracking"] = None if raw.tracking is None else dict(raw.tracking)
    return SimulationResult(series, summary, list(robot.model.point_names), config=cfg)
