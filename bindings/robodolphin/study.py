"""What the studies compute: one study point, a map and its optimum, the k_s study, the sensitivity table.

These are the computations behind ``robodolphin simulate``, ``ks-study``, ``reconcile`` and
``report`` (docs/model.md, "Speed optimization"); the CLI only parses and prints, the report only
arranges and draws.  A study point is the C++ sweep's point (``robodolphin.point``: the same
record, the same columns) with the runs its figures draw; "sweep a map, then refine its best point"
is ``map_and_optimize``.
"""

from __future__ import annotations

import copy
import math
import os
import time
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from . import _core
from . import config as _config
from . import evaluate
from . import evidence
from . import point
from . import spatial as _spatial
from . import schema
from . import sweep as _sweep
from . import vary
from .optimize import optimize
from .sim import simulate

# The values the model assumes (the paper does not state them), each varied alone.
SENSITIVITY = (
    ("hydro.alpha_stall_deg", (12.0, 15.0, 18.0)),
    ("hydro.C_Dx", (0.0, 0.02, 0.05)),
    ("hydro.e", (0.8, 1.0)),
    ("hydro.d", (0.005, 0.01, 0.02)),
)


def steady_integrator(cfg: dict) -> str:
    """The integrator of the steady solver: the configuration's, but one the steady solver may not
    use (the RK4 reference: no located switches) is replaced by the solver's default."""
    method = cfg["sim"]["integrator"]
    return method if _config.INTEGRATOR_INFO[method].steady else _core.SteadyOptions().integrator


def point_options(cfg: dict, periods: float, samples_per_period: int) -> "_core.SweepOptions":
    """The C++ sweep's options of one study point: the steady cycle and the configuration's run from
    rest (its integrator, tolerances, samples per period and RK4 steps: the run ``simulate`` makes),
    the steady solver on ``steady_integrator``.

    Args:
        cfg: The configuration.
        periods: The run from rest's length in periods.
        samples_per_period: Recorded samples per period of the run from rest.

    Returns:
        The ``_core.SweepOptions``.
    """
    sim = cfg["sim"]
    settings = point.SweepSettings(steady=True, from_rest=True, from_rest_periods=periods,
                                   rtol=float(sim["rtol"]), atol=float(sim["atol"]), integrator=str(sim["integrator"]))
    o = point.sweep_options(settings, 1, _config.fluke_modification(cfg).reference)
    o.steady_options.integrator = steady_integrator(cfg)
    o.steady_options.floquet = True  # a study point carries its cycle's Floquet multipliers (docs/model.md §8.1)
    o.sim.samples_per_period = samples_per_period
    o.sim.rk4_steps_per_period = int(sim["rk4_steps_per_period"])
    return o


def study_point(cfg: dict, k_amp: float, psi_deg: float, periods: float | None = None,
                samples_per_period: int | None = None, cycle_samples: int = 2000) -> dict:
    """One gait end to end: the sweep's point (the run from rest, the steady cycle), and its figures' runs.

    What ``robodolphin simulate`` prints and draws.  The numbers are the C++ sweep's for this point
    (``robodolphin.point``: the same record and columns as a row of ``sweep.csv``); the runs are
    recorded for the figures.

    Args:
        cfg: The configuration.
        k_amp: The fluke's amplitude factor.
        psi_deg: The fluke's phase advance (deg).
        periods: The run from rest's length in periods; default ``sim.periods``.
        samples_per_period: Recorded samples per period of the run from rest; default ``sim.samples_per_period``.
        cycle_samples: Samples over the steady cycle's period (dense: its torques are drawn from it).

    Returns:
        A dict: ``summary`` (the point's row, ``point.columns``: ``steady_speed``,
        ``mean_speed_from_rest``, ``tau1_amplitude``.. on the steady cycle, ``mean_power_w``,
        ``cost_of_transport``, ``settle_time_s``, ``status``, ...; and of the recorded run from rest
        ``periods``, ``period_s``, ``period_mean_speed``, ``torque_amplitude_from_rest`` (N m, per joint),
        ``rhs_evals``, ``stall_switches``; ``warnings``, a list of the point's warnings with their evidence,
        ``robodolphin.evidence``), ``result`` (the run from rest, a ``SimulationResult``),
        ``cycle`` (one period on the steady cycle, or None when no steady state was found),
        ``record`` (the ``_core.SweepRecord``), ``robot``, ``gait`` and ``steady_z`` (the steady
        solver's z, or None).
    """
    sim = cfg["sim"]
    # Each checked as its [sim] key is (robodolphin.schema).
    n = schema.KEYS["sim.periods"].check(sim["periods"] if periods is None else periods, name="periods")
    spp = schema.KEYS["sim.samples_per_period"].check(
        sim["samples_per_period"] if samples_per_period is None else samples_per_period, name="samples_per_period")
    _config.require_fitted_cycle(cfg, "the study point (simulate, links-study, animate --steady: its steady cycle)")
    robot = _config.robot(cfg)
    g = _config.gait(cfg, k_amp, psi_deg)
    res = simulate(cfg, robot=robot, gait=g, periods=n, samples_per_period=spp)
    if _spatial.is_spatial(robot):
        return _spatial_point(cfg, robot, g, res, k_amp, psi_deg, cycle_samples)
    fluke = _config.fluke_modification(cfg)
    rec = _core.sweep(robot, _config.core_gait(_config.base_gait(cfg)), np.array([float(k_amp)]),
                      fluke.psi_rad(np.array([float(psi_deg)])), point_options(cfg, n, spp))[0]
    row = point.row(rec, robot.total_mass, robot.links - 1, (k_amp, psi_deg),
                    run=(res.summary["duration"], res.summary["period"]))
    cycle = None
    if rec.steady is not None and rec.steady.status in point.CONVERGED:
        cycle = simulate(cfg, robot=robot, gait=g, periods=1, samples_per_period=cycle_samples,
                         y0=[0.0, 0.0, *rec.steady.z])
    rest = {
        "periods": res.summary["duration"] / res.summary["period"],
        "period_s": res.summary["period"],
        "period_mean_speed": res.summary["period_mean_speed"],
        # The steady cycle's (tau1_amplitude.. as a list) and the run from rest's last period's: one name each.
        "torque_amplitude_steady": point.torques(row, robot.links - 1),
        "torque_amplitude_from_rest": res.summary["torque_amplitude_from_rest"],
        "rhs_evals": res.summary["rhs_evals"],
        "stall_switches": res.summary["stall_switches"],
    }
    # The row's columns, its warnings (the last column of a sweep row; here a list), then the run's figures.
    summary = {**row, "warnings": _warnings(cfg, n, {**row, **rest}, g, res) + _cpg_start_warning(cfg), **rest}
    if rec.steady is not None and rec.steady.message:
        # Why there is no cycle: a failure's reason, or the evidence of a motion that never settles (§8.2).
        summary["steady_message"] = rec.steady.message
    if robot.tracking and rec.steady is not None:  # actuators on the joints (docs/model.md §16): the cycle's table
        from . import actuators

        ideal = actuators.ideal_speed(cfg, _config.core_gait(g), steady_integrator(cfg))
        summary["tracking"] = actuators.tracking_summary(robot, rec.steady, ideal)
    steady_z = list(rec.steady.z) if cycle is not None else None
    return {"summary": summary, "result": res, "cycle": cycle, "record": rec, "gait": g, "robot": robot,
            "steady_z": steady_z}


def _warnings(cfg: dict, periods: float, summary: dict, g, res) -> list[str]:
    """A study point's warnings (``robodolphin.evidence``), with its commanded gait's joint amplitudes."""
    return evidence.point_warnings(summary, evidence.limits(cfg, periods),
                                   joint_amplitude_deg=[math.degrees(float(a)) for a in g.amplitudes()])


def _cpg_start_warning(cfg: dict) -> list[str]:
    """The one thing a study point does not honour at the CPG's default drive: its start. The steady cycle is the
    CPG's locked cycle (the fitted gait, require_fitted_cycle), and so is the run from rest with gait.cpg_start =
    "locked"; from "rest" the CPG ramps up, which the point's run (the fitted gait imposed from rest) is not."""
    g = cfg["gait"]
    if g["generator"] != "cpg" or g["cpg_start"] != "rest":
        return []
    return ['gait.generator = "cpg", gait.cpg_start = "rest": the run from rest here (its from-rest columns and '
            'figures) is the fitted gait imposed from rest, not the CPG\'s start; the steady cycle is the CPG\'s '
            'locked cycle. rd.simulate runs the CPG\'s start (docs/model.md §18)']


def _fluke_amplitude_deg(cg, grid: int = 2000) -> float:
    """The fluke_amplitude_deg column for a gait the C++ sweep does not run: half the peak-to-peak angle of the
    commanded last joint sampled as cpp/src/sweep.cpp's fluke_amplitude samples it."""
    th = [cg.eval(cg.period * i / grid)[0][-1] for i in range(grid)]
    return math.degrees(0.5 * (max(th) - min(th)))


def _spatial_point(cfg, robot, g, res, k_amp: float, psi_deg: float, cycle_samples: int) -> dict:
    """study_point of a spatial robot: the run from rest, then the steady swim on the quotient by heading and
    translation (docs/model.md §15.9), warm-started from the run's end (the C++ sweep runs planar robots only); the
    planar point's columns by the same names, plus the path's figures."""
    # floquet: a study point carries its cycle's Floquet multipliers, as the planar one (docs/model.md §15.9).
    st = _spatial.steady_state(robot, _config.core_gait(g), guess=res.summary["y_end"],
                               integrator=steady_integrator(cfg), floquet=True)
    ok = st.status != "failed"
    cycle = simulate(cfg, robot=robot, gait=g, periods=1, samples_per_period=cycle_samples, y0=st.y0) if ok else None
    speed, power = (st.mean_speed, st.mean_power) if ok else (math.nan, math.nan)
    joints = robot.links - 1
    torques = st.torque_amplitude if ok else [math.nan] * joints
    # The columns of a planar point (robodolphin.point.COLUMNS) by the same names and meanings, then the path's.
    summary = {
        "k_amp": k_amp, "psi_deg": psi_deg, "fluke_amplitude_deg": _fluke_amplitude_deg(_config.core_gait(g)),
        "steady_speed": speed, "mean_speed_from_rest": res.summary["mean_speed"],
        **{f"tau{j + 1}_amplitude": float(torques[j]) for j in range(joints)},
        "mean_power_w": power, "cost_of_transport": point.cost_of_transport(power, robot.total_mass, speed),
        "settle_time_s": _spatial_settle(res, speed if ok else None),
        "last_period_speed_from_rest": (res.summary["period_mean_speed"][-1] if len(res.summary["period_mean_speed"])
                                        else math.nan),
        "peak_alpha_deg": math.degrees(st.peak_alpha) if ok else math.nan,
        **point.merit(st), "status": st.status,
        "newton_iterations": st.iterations, "wall_time_s": res.summary["wall_time"], "error": "",
        "joint_axes": list(robot.joint_axes), "periods": res.summary["duration"] / res.summary["period"],
        "torque_amplitude_steady": [float(t) for t in torques],
        "torque_amplitude_from_rest": res.summary["torque_amplitude_from_rest"],
        "steady_path_speed": st.path_speed, "steady_heading_change_deg_per_period": math.degrees(st.heading_change),
        "steady_displacement_per_period_m": st.displacement, "steady_climb_per_period_m": st.climb,
        "steady_pitch_deg": math.degrees(st.z[0]), "steady_roll_deg": math.degrees(st.z[1]),
        # The turn from the cycle's symmetry element (robodolphin.spatial_sweep.turn): inf when straight.
        **_turn_summary(st, res.summary["period"], robot.total_length, ok),
        "track_start_m": res.summary["track_start"], "track_end_m": res.summary["track_end"],
        "heading_change_deg": math.degrees(res.summary["heading_change"]),
        "path_heading_deg": math.degrees(res.summary["path_heading"]),
        "path_pitch_deg": math.degrees(res.summary["path_pitch"]),
        "period_depth_change_m": res.summary["period_depth_change"],
        "period_s": res.summary["period"], "period_mean_speed": res.summary["period_mean_speed"],
        "rhs_evals": res.summary["rhs_evals"], "stall_switches": res.summary["stall_switches"],
    }
    # the steady turn's figures (docs/model.md §15.11): radius, rate, bank, ... of the relative periodic orbit
    from .turn import turn_figures

    tf = turn_figures(st, res.summary["period"], float(sum(cfg["robot"]["length"])), cycle)
    for key in ("straight", "turn_radius_m", "turn_radius_body_lengths", "turn_rate_deg_s", "speed_along_path_m_s",
                "climb_rate_m_s", "mean_bank_deg", "mean_pitch_deg"):
        summary[f"steady_{key}"] = tf[key]
    summary["warnings"] = _warnings(cfg, summary["periods"], summary, g, res)
    if st.message:
        summary["steady_message"] = st.message
    return {"summary": summary, "result": res, "cycle": cycle, "gait": g, "robot": robot}


def _spatial_settle(res, speed: float | None) -> float:
    """A spatial run's settle time against its steady speed (or its own last period's without one); NaN unsettled."""
    s = res.summary
    t = _core.settle_time(s["period_mean_speed"], s["period"], 0.0, speed) if speed is not None else s["settle_time"]
    return math.nan if point.unsettled(t, s["duration"], s["period"]) else t


def _turn_summary(st, period: float, body_length: float, ok: bool) -> dict:
    from .spatial_sweep import turn

    radius, rate = turn(st.heading_change, st.horizontal_displacement, period) if ok else (math.nan, math.nan)
    return {"steady_turn_radius_m": radius, "steady_turn_radius_body_lengths": radius / body_length,
            "steady_turn_rate_deg_s": math.degrees(rate)}


def steady_run(cfg: dict, point: dict, periods: float, samples_per_period: int | None = None,
               sample_times=None):
    """A run that starts on a study point's steady cycle.

    Args:
        cfg: The configuration.
        point: The study point (``study_point``).
        periods: The run's length in periods.
        samples_per_period: Recorded samples per period.
        sample_times: Explicit sample times (s) instead.

    Returns:
        The run (``SimulationResult``), or None when the point has no steady cycle.
    """
    c = point["cycle"]
    if c is None:
        return None
    if c.positions.shape[-1] == 3:  # a spatial cycle: (r, quaternion, v, w) at its start
        y0 = [*map(float, c.q[0, :7]), *map(float, c.u[0, :6])]
    else:
        y0 = [0.0, 0.0, float(c.q[0, 2]), *map(float, c.u[0, :3])]
    if getattr(point["robot"], "tracking", False):  # actuators: the whole state (q, u, their states) less x, y
        y0 = [0.0, 0.0, *point["steady_z"]]
    return simulate(cfg, robot=point["robot"], gait=point["gait"], periods=periods,
                    samples_per_period=samples_per_period, sample_times=sample_times, y0=y0)


def bounds(k_vals: Sequence[float], p_vals: Sequence[float]) -> tuple[tuple[float, float], tuple[float, float]]:
    """The optimizer's box, the grid's extent: ``((k_min, k_max), (psi_min, psi_max))``.

    Args:
        k_vals: The grid's k_amp values.
        p_vals: The grid's psi values (deg).

    Returns:
        The box.
    """
    return (float(min(k_vals)), float(max(k_vals))), (float(min(p_vals)), float(max(p_vals)))


def fluke_b(cfg: dict) -> float:
    """b (rad): the amplitude of what k_amp scales, the fluke joint or, with gait.fluke_reference =
    "pitch", the fluke's pitch relative to the head (docs/model.md §7.5)."""
    return _config.fluke_modification(cfg).amplitude(_config.base_gait(cfg))


def ks_max(cfg: dict) -> float:
    """0.5 pi / b: the k_s that lets the amplitude b of what k_amp scales reach 90 degrees."""
    return 0.5 * math.pi / fluke_b(cfg)


@dataclass(frozen=True)
class Map:
    """A (k_amp, psi) map and its refined optimum (``map_and_optimize``).

    Attributes:
        k_amp: The map's k_amp values.
        psi_deg: Its psi values (deg).
        rows: Its sweep rows, k_amp varying slowest.
        optimum: The refined optimum (``optimize.optimize``).
        sweep_s: The sweep's wall time (s), the refinement left out.
    """

    k_amp: tuple[float, ...]
    psi_deg: tuple[float, ...]
    rows: list
    optimum: dict
    sweep_s: float


def map_and_optimize(cfg: dict, k_vals: Sequence[float], psi_vals: Sequence[float], objective: str,
                     settings: "point.SweepSettings", *, jobs: int = 1, out_dir: str | None = None,
                     progress: bool = True, backend: str = "threads", scheduler: str | None = None,
                     label: str = "sweep", meta_extra: dict | None = None, max_evals: int = 60) -> Map:
    """The paper's method: sweep the (k_amp, psi) grid, then refine its best point within the grid's extent.

    Args:
        cfg: The configuration.
        k_vals: The k_amp values.
        psi_vals: The psi values (deg).
        objective: The objective maximized (``steady``, ``from-rest``).
        settings: The sweep settings (of the map and of the refinement's evaluations).
        jobs: Threads (or Dask workers).
        out_dir: The map's resumable store and exports, or None.
        progress: Show progress bars.
        backend: ``threads`` or ``dask``.
        scheduler: The Dask scheduler's address (None: a LocalCluster).
        label: The progress bar's label.
        meta_extra: Entries added to the map's ``sweep.json``.
        max_evals: The most evaluations of the refinement.

    Returns:
        The map and its optimum.
    """
    t0 = time.perf_counter()
    rows = _sweep.run_sweep(cfg, vary.grid_points(k_vals, psi_vals), settings, jobs=jobs, out_dir=out_dir,
                            progress=progress, backend=backend, scheduler=scheduler, label=label,
                            meta_extra=meta_extra)
    sweep_s = time.perf_counter() - t0
    opt = optimize(cfg, rows, objective, bounds(k_vals, psi_vals), settings, max_evals=max_evals, progress=progress)
    return Map(tuple(float(v) for v in k_vals), tuple(float(v) for v in psi_vals), rows, opt, sweep_s)


def ks_study(cfg: dict, ks_values, psi_vals, k_count: int, objective: str, jobs: int, out: str | None,
             progress: bool, backend: str = "threads", scheduler: str | None = None,
             settings: "point.SweepSettings | None" = None) -> list[dict]:
    """The k_s study (paper Fig. 9): for each k_s, sweep k_amp in [0, k_s] x psi and refine the best point.

    Args:
        cfg: The configuration.
        ks_values: The amplitude bounds k_s.
        psi_vals: The phase advances of each grid (deg).
        k_count: The number of k_amp values in [0, k_s].
        objective: The objective maximized (``steady``, ``from-rest``, ...).
        jobs: Threads (or Dask workers).
        out: A directory for the resumable sweeps (one per k_s), or None.
        progress: Show progress bars.
        backend: ``threads`` or ``dask``.
        scheduler: The Dask scheduler's address (None: a LocalCluster).
        settings: The sweep settings; default from ``cfg`` and ``objective``.

    Returns:
        One row per k_s: ``k_s``, the refined optimum's ``optimized_speed``, ``k_amp`` and
        ``psi_deg``, and ``scaling_only_speed``, the objective at k_amp = k_s, psi = 0 (amplitude
        scaling alone).
    """
    settings = settings or point.settings_from_config(cfg, objective)
    rows = []
    for i, ks in enumerate(ks_values):
        m = map_and_optimize(cfg, np.linspace(0.0, ks, k_count), psi_vals, objective, settings, jobs=jobs,
                             out_dir=os.path.join(out, f"ks_{i:02d}") if out else None, progress=progress,
                             backend=backend, scheduler=scheduler, label=f"k_s={ks:.3g}",
                             meta_extra={"k_s": float(ks)})
        opt = m.optimum
        scale = evaluate.rows_at(cfg, [(float(ks), 0.0)], settings)[0]
        rows.append({
            "k_s": float(ks), "optimized_speed": opt["speed"], "k_amp": opt["k_amp"], "psi_deg": opt["psi_deg"],
            "scaling_only_speed": point.objective_value(scale, objective),
        })
    return rows


# The paper's two named gaits of the k_s = 1 study: its baseline and its reported optimum.
PAPER_GAITS = (("baseline", 1.0, 0.0), ("paper's k_s = 1 optimum", 1.0, 25.0))


def reference_gaits(cfg: dict) -> list[dict]:
    """This model's steady speed and cost of transport at the paper's baseline and optimum gaits."""
    settings = point.settings_from_config(cfg, "steady", both=False)
    rows = evaluate.rows_at(cfg, [(k, p) for _, k, p in PAPER_GAITS], settings)
    joints = len(cfg["robot"]["mass"]) - 1
    return [{"label": label, "k_amp": k, "psi_deg": p, "steady_speed": r["steady_speed"],
             "cost_of_transport": r["cost_of_transport"], "torque_amplitude_steady": point.torques(r, joints)}
            for (label, k, p), r in zip(PAPER_GAITS, rows)]


def sensitivity(cfg: dict) -> list[dict]:
    """Baseline steady speed and torque amplitudes with one assumed value changed."""
    rows = []
    for key, values in SENSITIVITY:
        section, name = key.split(".")
        for v in values:
            c = copy.deepcopy(cfg)
            c[section][name] = v
            st = _core.steady_state(_config.robot(c), _config.core_gait(_config.gait(c, 1.0, 0.0)),
                                    integrator=steady_integrator(c))
            rows.append({"key": key, "value": v, "steady_speed": st.mean_speed,
                         "torque_amplitude_steady": st.torque_amplitude, "status": st.status})
    return rows
