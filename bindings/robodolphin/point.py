"""One study point: what one gait computes, and the columns it reports (docs/model.md, "Speeds and objectives").

A point is a fluke modification (k_amp, psi) of a configuration's fitted gait.  The C++ core
computes it (``_core.sweep``, threads releasing the GIL): the n-period run from rest and the
periodic steady state (shooting, warm-started from the end of the run from rest, or in steady-only
sweeps from the previous point of its warm-start chain), one ``_core.SweepRecord`` per point.  That
record is the one definition of a point: a sweep's rows, ``study.study_point`` (what ``simulate``
prints) and every study read it through ``COLUMNS``.

``COLUMNS`` declares every column once: its name (in ``sweep.csv``, ``sweep.nc``, a study point's
summary and every row), its unit, its meaning and how it is read from the record.  A new column is
one declaration here (beside its field in the C++ record); the CSV header, the NetCDF variables and
their units, the CSV reader's types and the documentation's table follow from it.
"""

from __future__ import annotations

import functools
import json
import math
from dataclasses import dataclass
from types import SimpleNamespace
from typing import Any, Callable, Sequence

from . import _core
from . import config as _config
from . import spatial as _spatial
from . import spatial_sweep as _spatial_sweep
from .keys import FLUKE_KEYS

G = 9.81  # m/s^2, in the cost of transport
OBJECTIVES = ("steady", "from-rest", "cost-of-transport", "speed-per-power", "turn-radius", "turn-rate")
# The objectives of a turn (a spatial robot's steady cycle; robodolphin.spatial_sweep).
TURN_OBJECTIVES = ("turn-radius", "turn-rate")
# What each objective needs: the steady cycle, the run from rest.
_NEEDS_STEADY = ("steady", "cost-of-transport", "speed-per-power", "turn-radius", "turn-rate")
# What a steady status means (docs/model.md §8): a periodic orbit (found by Newton or by the flow), or
# none: the motion stays bounded and never settles (§8.2, a result); ``failed`` is neither.
CONVERGED = ("newton", "integration")
NO_ORBIT = "no-periodic-orbit"
# The planar chain's shooting state z = (theta_1, u_1, u_2, u_3): four Floquet multipliers, and the
# unit of a max norm over z (the residual, the section's spread).
MULTIPLIERS = 4
Z_UNITS = "max over z of rad, m/s, rad/s"


@dataclass(frozen=True)
class SweepSettings:
    """What each point computes; part of a point's identity (a store holding other settings is refused).

    Attributes:
        steady: Compute the steady cycle (the ``steady`` objective).
        from_rest: Compute the run from rest (the ``from-rest`` objective).
        from_rest_periods: The run from rest's length in periods.
        rtol: The run from rest's relative tolerance.
        atol: The run from rest's absolute tolerance.
        steady_rtol: The steady solver's integration tolerance (relative).
        steady_atol: The steady solver's integration tolerance (absolute).
        steady_tol: The shooting's convergence tolerance.
        integrator: A registered integrator with the steady ability (``dopri5``, ``dop853``, ``cvode``,
            ...): the runs from rest's and the steady solver's.
        chunk: Points per chunk, the unit of resume and of Dask work; 0 is one grid row (the points
            sharing every key but the last), within [8, 256]. In steady-only sweeps each run of equal
            values inside a chunk is a warm-start chain, so the chunking is part of what defines the
            numbers (never the thread count).
        floquet: Compute each cycle's Floquet multipliers (docs/model.md §8.1: 8 more one-period maps
            at a tighter tolerance per converged point); off, their columns are NaN and ``stability``
            is empty. Left out of ``as_dict`` when off (stores written before it existed resume).
    """

    steady: bool = True
    from_rest: bool = True
    from_rest_periods: float = 60.0
    rtol: float = 1e-8
    atol: float = 1e-10
    steady_rtol: float = 1e-9
    steady_atol: float = 1e-11
    steady_tol: float = 1e-8
    integrator: str = "dopri5"
    chunk: int = 0
    floquet: bool = False

    def as_dict(self) -> dict:
        """The settings as a dict (stored with the sweep; ``SweepSettings(**d)`` reads it back)."""
        d = dict(self.__dict__)
        if not d["floquet"]:
            del d["floquet"]
        return d


def settings_from_config(cfg: dict, objective: str = "steady", both: bool = True,
                         chunk: int | None = None, floquet: bool = False) -> SweepSettings:
    """The sweep settings of a configuration (its ``[sim]`` tolerances, periods and integrator).

    Args:
        cfg: The configuration.
        objective: ``steady``, ``from-rest``, ``cost-of-transport`` or ``speed-per-power``.
        both: Compute both the steady cycle and the run from rest (the default); False computes
            only what ``objective`` needs (faster: steady-only rows run as warm-start chains).
        chunk: Points per chunk (see ``SweepSettings.chunk``); default one grid row.
        floquet: Compute the Floquet multipliers of every cycle (``SweepSettings.floquet``).

    Returns:
        The settings.

    Raises:
        ConfigError: An unknown objective or a chunk out of [0, 100000].
    """
    if objective not in OBJECTIVES:
        raise _config.ConfigError(f"objective must be one of {', '.join(OBJECTIVES)}, got {objective!r}")
    if objective in TURN_OBJECTIVES and not _spatial.joint_axes(cfg):
        raise _config.ConfigError(f"--objective {objective} needs a spatial robot (robot.joint_axes, e.g. "
                                  "init --axes pitch,yaw,pitch): a planar chain does not turn")
    if chunk is not None and not 0 <= chunk <= 100000:
        raise _config.ConfigError(f"--chunk must be in [0, 100000] (0: one grid row), got {chunk}")
    s = cfg["sim"]
    return SweepSettings(
        steady=both or objective in _NEEDS_STEADY,
        from_rest=both or objective == "from-rest",
        from_rest_periods=float(s["periods"]),
        rtol=float(s["rtol"]),
        atol=float(s["atol"]),
        integrator=str(s["integrator"]),
        chunk=chunk or SweepSettings.chunk,
        floquet=bool(floquet),
    )


def sweep_options(settings: SweepSettings, threads: int = 1, fluke_reference: str = "joint") -> "_core.SweepOptions":
    """The C++ sweep's options for these settings (every other field at the core's default)."""
    o = _core.SweepOptions()
    o.steady, o.from_rest, o.from_rest_periods = settings.steady, settings.from_rest, settings.from_rest_periods
    o.sim.rtol, o.sim.atol = settings.rtol, settings.atol
    o.steady_options.rtol, o.steady_options.atol = settings.steady_rtol, settings.steady_atol
    o.steady_options.tol = settings.steady_tol
    o.steady_options.floquet = settings.floquet
    o.integrator = settings.integrator  # the from-rest runs' and the steady solver's
    o.threads, o.fluke_reference = threads, fluke_reference
    return o


def cost_of_transport(power: float, total_mass: float, speed: float) -> float:
    """The cost of transport: mean joint power over (m_total g |speed|), dimensionless.

    Args:
        power: The mean joint power (W).
        total_mass: The robot's mass (kg).
        speed: The speed (m/s).

    Returns:
        The cost, NaN when the speed is zero or unknown.
    """
    if not speed or not math.isfinite(speed) or not math.isfinite(power):
        return math.nan
    return power / (total_mass * G * abs(speed))


def unsettled(settle_time: float, duration: float, period: float) -> bool:
    """Whether a run from rest never settled: its settle time (``_core.settle_time``: the start of the first
    period from which every period's mean speed stays within 1 % of the reference) is its last period's end."""
    return math.isfinite(settle_time) and settle_time >= duration - 0.5 * period


class Reading:
    """A ``SweepRecord`` as the columns read it: the steady cycle when it was found, the robot's mass."""

    def __init__(self, rec, total_mass: float, path: dict | None = None, run: tuple[float, float] | None = None):
        self.rec = rec
        self.run = run  # the run from rest's (duration, period) in s, when known: its settle time is judged on it
        self.path = path or {}  # a spatial point's path columns (spatial_sweep.spatial_values)
        self.st = rec.steady  # None when the steady cycle is not computed
        self.ok = self.st is not None and self.st.status in CONVERGED
        self.total_mass = total_mass

    @property
    def steady_speed(self) -> float:
        return self.st.mean_speed if self.ok else math.nan

    @property
    def mean_power(self) -> float:
        return self.st.mean_power if self.ok else math.nan

    def torque(self, joint: int) -> float:
        """Joint ``joint``'s (1-based) torque amplitude: on the steady cycle, or over the run's last
        period when only the run from rest is computed."""
        taus = (self.st.torque_amplitude or []) if self.st is not None else (self.rec.torque_amplitude_from_rest or [])
        return taus[joint - 1] if joint <= len(taus) else math.nan

    @property
    def settle_time(self) -> float:
        """The settle time (s), NaN when the run from rest never settled (``unsettled``)."""
        t = self.rec.settle_time
        return math.nan if self.run is not None and unsettled(t, *self.run) else t

    def cost(self) -> float:
        speed = self.steady_speed if self.st is not None else self.rec.mean_speed_from_rest
        return cost_of_transport(self.mean_power, self.total_mass, speed)


@dataclass(frozen=True)
class Column:
    """One column of a point's row.

    Attributes:
        name: The column's name; a per-joint column's has ``{joint}`` (1..N-1) in it.
        unit: Its SI unit (``1``: dimensionless, ``""``: text).
        doc: What it is.
        value: How it is read: ``value(reading)``, or ``value(reading, joint)`` for a per-joint column.
        kind: ``number`` (float, NaN when missing), ``integer`` or ``text``.
        per_joint: One column per joint, ``tau1_amplitude``..``tau(N-1)_amplitude``.
    """

    name: str
    unit: str
    doc: str
    value: Callable[..., Any]
    kind: str = "number"
    per_joint: bool = False

    def names(self, joints: int) -> tuple[str, ...]:
        """The column's names on a chain of ``joints`` joints (a per-joint column once per joint, joint 1 first)."""
        return tuple(self.name.format(joint=k) for k in range(1, joints + 1)) if self.per_joint else (self.name,)


def _from_rest(r: Reading, value: float) -> float:
    return value if math.isfinite(r.rec.mean_speed_from_rest) else math.nan


def _steady(read: Callable) -> Callable:
    """A column read off the steady result (NaN without one; the core leaves NaN where the status has none)."""
    return lambda r: read(r.st) if r.st is not None else math.nan


def _merit(name: str) -> Callable:
    """A figure of merit of the steady cycle (NaN where the chain's steady result has none: a spatial
    chain's Floquet and section columns)."""
    return _steady(lambda st: getattr(st, name, math.nan))


def _multiplier(k: int, part: str) -> Callable:
    def read(st):
        values = getattr(st, "floquet_modulus" if part == "modulus" else "floquet_angle", ())
        if k >= len(values):
            return math.nan
        return values[k] if part == "modulus" else math.degrees(values[k])
    return _steady(read)


# The steady cycle's figures of merit (docs/model.md §8; a spatial chain's in §15.9), its Floquet multipliers (§8.1) and, for a solve
# that did not converge, the evidence of its Poincare section (§8.2).
_MERIT = (
    Column("mean_positive_power_w", "W", "the cycle mean of the joint power's positive part, joint by joint "
           "(docs/model.md §8)", _merit("mean_positive_power")),
    Column("mean_absolute_power_w", "W", "the cycle mean of the joint power's absolute value, joint by joint",
           _merit("mean_absolute_power")),
    Column("tip_excursion_m", "m", "the peak-to-peak lateral (y) excursion of the trailing tip J_N on the cycle "
           "(spatial: across the mean velocity, docs/model.md §15.9)",
           _merit("tip_excursion")),
    Column("fluke_thrust_n", "N", "the cycle mean of the x component of the fluke's hydrodynamic force "
           "(spatial: along the mean velocity)",
           _merit("fluke_thrust")),
    Column("strouhal", "1", "the Strouhal number: tip_excursion_m f / |steady_speed| (spatial: the path speed)",
           _merit("strouhal")),
    Column("froude_efficiency", "1", "fluke_thrust_n steady_speed / mean_power_w (NaN unless the power is > 0; spatial: "
           "the path speed)",
           _merit("froude_efficiency")),
    Column("floquet_max_modulus", "1", "the largest |Floquet multiplier| of the cycle (docs/model.md §8.1; "
           "with --floquet)", _merit("floquet_max_modulus")),
    Column("stability", "", "stable, unstable or marginal, by the Floquet multipliers (empty without --floquet)",
           lambda r: getattr(r.st, "stability", "") if r.st is not None else "", kind="text"),
    *(Column(f"floquet{k + 1}_{part}", unit, f"the {'modulus' if part == 'modulus' else 'angle'} of the "
             f"cycle's Floquet multiplier {k + 1}, by modulus, largest first", _multiplier(k, part))
      for k in range(MULTIPLIERS) for part, unit in (("modulus", "1"), ("angle_deg", "deg"))),
    Column("best_residual", Z_UNITS, "the least |P(z) - z| the steady solve reached (flow or Newton)",
           _merit("best_residual")),
    Column("section_spread", Z_UNITS, "a solve that did not converge: the extent of its Poincare section over "
           "512 more periods (docs/model.md §8.2)", _merit("section_spread")),
    Column("section_frequency", "1/period", "the per-period speed's dominant frequency over that section",
           _merit("section_frequency")),
    Column("section_peak_share", "1", "the share of the per-period speed's variance within 2 bins of that peak",
           _merit("section_peak_share")),
    Column("section_mean_speed", "m/s", "the mean of the per-period speeds over that section",
           _merit("section_mean_speed")),
)


COLUMNS: tuple[Column, ...] = (
    Column("k_amp", "1", "the fluke's amplitude factor", lambda r: r.rec.k_amp),
    Column("psi_deg", "deg", "the fluke's phase advance", lambda r: math.degrees(r.rec.psi)),
    Column("fluke_amplitude_deg", "deg", "half the peak-to-peak angle of the commanded fluke joint",
           lambda r: math.degrees(r.rec.fluke_amplitude)),
    Column("steady_speed", "m/s", "the mean speed on the steady (limit) cycle", lambda r: r.steady_speed),
    Column("mean_speed_from_rest", "m/s", "the mean speed over the run from rest (distance over duration)",
           lambda r: r.rec.mean_speed_from_rest),
    Column("tau{joint}_amplitude", "N m", "the joint's torque amplitude (half peak-to-peak) on the steady cycle, "
           "or over the run's last period when only the run from rest is computed",
           lambda r, joint: r.torque(joint), per_joint=True),
    Column("mean_power_w", "W", "the mean joint power on the steady cycle", lambda r: r.mean_power),
    Column("cost_of_transport", "1", "the mean joint power over (m_total g |speed|)", lambda r: r.cost()),
    # The settle time belongs to the run from rest: none without one.
    Column("settle_time_s", "s", "the start of the first period from which every period's mean speed stays "
           "within 1% of the limit cycle's (docs/model.md §8); NaN when no period of the run from rest is (not "
           "settled: the point's warnings say how far it got)", lambda r: _from_rest(r, r.settle_time)),
    Column("last_period_speed_from_rest", "m/s", "the mean speed over the run from rest's last whole period (how "
           "far it got: against steady_speed, the settling's evidence)", lambda r: r.rec.last_period_speed_from_rest),
    Column("mean_u2", "m/s", "the mean lateral speed u_2 on the steady cycle",
           lambda r: getattr(r.st, "mean_u2", math.nan) if r.ok else math.nan),  # (a spatial cycle has none)
    Column("peak_alpha_deg", "deg", "the largest |angle of attack| of the fluke on the steady cycle",
           lambda r: math.degrees(r.st.peak_alpha) if r.ok else math.nan),
    *_MERIT,
    Column("status", "", "newton or integration (how the steady state was found), no-periodic-orbit (the "
           "motion stays bounded and never settles: a result, docs/model.md §8.2), ok (from rest only), "
           "failed or error", lambda r: r.st.status if r.st is not None else ("error" if r.rec.error else "ok"),
           kind="text"),
    Column("newton_iterations", "1", "the shooting's Newton steps",
           lambda r: r.st.iterations if r.st is not None else 0, kind="integer"),
    Column("wall_time_s", "s", "the point's computing time", lambda r: r.rec.wall_time),
    Column("error", "", "why the point failed (empty when it did not)", lambda r: r.rec.error, kind="text"),
)
# A sweep row's warnings (robodolphin.evidence): filled from the row and its configuration's [warnings] thresholds
# once the row is computed (so a stored row is judged by today's thresholds), the last column.
WARNINGS = Column("warnings", "", "the point's warnings with their evidence, joined by ' | ' (not settled, "
                  "implausible speed, power or tip speed, a joint amplitude below the minimum, an unstable gait; "
                  "docs/model.md §8.3); empty: none", None, kind="text")
# A spatial robot's rows add the path's columns (declared with their computation in robodolphin.spatial_sweep).
SPATIAL_COLUMNS: tuple[Column, ...] = tuple(Column(name, unit, doc, (lambda r, name=name: r.path[name]))
                                            for name, unit, doc in _spatial_sweep.SPATIAL_COLUMNS)
_BY_NAME = {c.name: c for c in COLUMNS + SPATIAL_COLUMNS + (WARNINGS,)}


def columns(joints: int = 3, keys: Sequence[str] = (), spatial: bool = False) -> tuple[str, ...]:
    """A row's columns, in order (sweep.csv's header).

    Args:
        joints: N-1, the number of joints (one torque-amplitude column each; 3 for the paper's robot).
        keys: The varied keys; those other than the fluke's get a column named by the key, first.
        spatial: A spatial robot's rows: the path's columns (``SPATIAL_COLUMNS``) follow.

    Returns:
        The column names.
    """
    return (*(k for k in keys if k not in FLUKE_KEYS), *(n for c in COLUMNS for n in c.names(joints)),
            *(c.name for c in (SPATIAL_COLUMNS if spatial else ())), WARNINGS.name)


def column(name: str) -> Column:
    """The declaration of an output column (``tau2_amplitude`` finds the per-joint ``tau{joint}_amplitude``).

    Raises:
        KeyError: Not a point's column (a varied key's column, for example).
    """
    if name in _BY_NAME:
        return _BY_NAME[name]
    if name.startswith("tau") and name.endswith("_amplitude") and name[3:-10].isdigit():
        return _BY_NAME["tau{joint}_amplitude"]
    raise KeyError(name)


def row(rec, total_mass: float, joints: int, point: tuple[float, float] | None = None,
        path: dict | None = None, run: tuple[float, float] | None = None) -> dict:
    """The row of one point's record.

    Args:
        rec: The point's ``_core.SweepRecord``.
        total_mass: The robot's mass (kg), for the cost of transport.
        joints: N-1, the number of joints.
        point: The (k_amp, psi_deg) asked for: the row keeps them exactly (not radians round-tripped).
        path: A spatial point's path columns (``spatial_sweep.spatial_values``): they follow.
        run: The run from rest's (duration, period) in s: a settle time at its end is NaN (not settled).

    Returns:
        The row: one entry per column of ``columns(joints, spatial=path is not None)``, in that order, the
        ``warnings`` column left out (``robodolphin.evidence`` fills it: its thresholds are the configuration's).
    """
    r = Reading(rec, total_mass, path, run)
    out = {}
    for c in COLUMNS:
        if c.per_joint:
            for k, name in enumerate(c.names(joints), start=1):
                out[name] = c.value(r, k)
        else:
            out[c.name] = c.value(r)
    if path is not None:
        for c in SPATIAL_COLUMNS:
            out[c.name] = c.value(r)
    if point is not None:
        out["k_amp"], out["psi_deg"] = float(point[0]), float(point[1])
    return out


def merit(steady) -> dict:
    """The figures-of-merit columns (``mean_positive_power_w`` .. ``section_mean_speed``, Floquet's included) of a
    steady result, planar or spatial, as a row carries them (NaN where it has none)."""
    r = Reading(SimpleNamespace(steady=steady), math.nan)
    return {c.name: c.value(r) for c in _MERIT}


def torques(row: dict, joints: int | None = None) -> list[float]:
    """A row's torque amplitudes as a list (N m), joint 1 first.

    Args:
        row: A point's row (or a study point's summary).
        joints: The number of joints; default: as many as the row has ``tau*_amplitude`` columns.

    Returns:
        The amplitudes (N m).
    """
    if joints is None:
        joints = sum(1 for k in row if k.startswith("tau") and k.endswith("_amplitude"))
    return [row[f"tau{k}_amplitude"] for k in range(1, joints + 1)]


def objective_value(row: dict, objective: str) -> float:
    """The value to maximize; -inf where it is undefined.

    ``steady`` and ``from-rest``: the speed (m/s). ``cost-of-transport``: minus the cost of
    transport of forward swimming (undefined at zero or negative steady speed).
    ``speed-per-power``: steady speed over mean joint power (m/s per W, forward swimming with
    positive power only). ``turn-radius``: minus the steady turn's radius (m; a straight swim's is
    infinite, undefined here). ``turn-rate``: the steady turn's |rate| (deg/s).

    Args:
        row: A point's row.
        objective: The objective.

    Returns:
        The value.
    """
    def finite(v):
        return v is not None and math.isfinite(v)

    if objective == "from-rest":
        v = row["mean_speed_from_rest"]
        return v if finite(v) else -math.inf
    if objective in TURN_OBJECTIVES:
        # turn-radius: the radius (m) minimized (straight, inf, is the worst); turn-rate: |rate| (deg/s)
        v = row.get("turn_radius_m" if objective == "turn-radius" else "turn_rate_deg_s", math.nan)
        if not finite(v):
            return -math.inf
        return -v if objective == "turn-radius" else abs(v)
    speed = row["steady_speed"]
    if objective == "steady":
        return speed if finite(speed) else -math.inf
    if not finite(speed) or speed <= 0:
        return -math.inf
    if objective == "cost-of-transport":
        cot = row["cost_of_transport"]
        return -cot if finite(cot) else -math.inf
    if objective == "speed-per-power":
        power = row["mean_power_w"]
        return speed / power if finite(power) and power > 0 else -math.inf
    raise ValueError(f"objective must be one of {', '.join(OBJECTIVES)}, got {objective!r}")


def reported_value(row: dict, objective: str) -> float:
    """The objective in its own sense and unit (the cost of transport as a cost, not negated).

    Args:
        row: A point's row.
        objective: The objective.

    Returns:
        The value; NaN where it is undefined.
    """
    v = objective_value(row, objective)
    if not math.isfinite(v):
        return math.nan
    return -v if objective in ("cost-of-transport", "turn-radius") else v


# Large enough for the configurations of a big --vary grid: the validation builds every one once before
# the sweep, and the run then finds them here (a robot and a gait are a few kB).
_CACHE = 4096


@functools.lru_cache(maxsize=_CACHE)
def _built(cfg_json: str):
    cfg = json.loads(cfg_json)
    _config.validate(cfg)
    _config.require_fitted_cycle(cfg, "every sweep point (sweep, optimize, pareto, ks-study, reconcile)")
    return _config.robot(cfg), _config.core_gait(_config.base_gait(cfg))


def built(cfg: dict):
    """(robot, C++ base gait) of a configuration: what its points run on (built once per process, cached by
    the configuration's content)."""
    return _built(json.dumps(cfg, sort_keys=True))
