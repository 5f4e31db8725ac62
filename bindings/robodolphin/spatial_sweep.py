"""Sweep points of a spatial robot (docs/model.md §15.9): the run from rest and the steady swim or turn.

The planar sweep is the core's (``_core.sweep``); a spatial chain's point is the same two steps on
the spatial core, ``_core.simulate`` and the quotient steady solver ``_core.steady_state`` (each
releases the GIL), run here on threads: a work unit is a warm-start chain (in order, each steady
solve started from the previous point's cycle and Jacobian, steady-only sweeps) or a single point,
so the numbers never depend on the thread count.  A point's record has the planar record's fields
(``SpatialRecord``), so a row has every planar column, plus the path's (``SPATIAL_COLUMNS``).

The turn is read from the steady solver's symmetry element over one period (the relative periodic
orbit of issue #20): the heading change dpsi and the horizontal displacement d_h of O1 give the
radius of the circle through the start and the end of each period, ``R = d_h / (2 sin(|dpsi| / 2))``
(the chord's), and the rate ``dpsi / T``.  A straight swim (dpsi = 0) has an infinite radius.
"""

from __future__ import annotations

import math
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from typing import Callable, Sequence

from . import _core

# The spatial columns of a row: name, unit, meaning (after the planar columns, in this order).
SPATIAL_COLUMNS = (
    ("heading_change_deg_per_period", "deg", "the head's heading change over one period of the steady cycle "
     "(+: about +y, up; a turn to port)"),
    ("turn_radius_m", "m", "the turn's radius, |d_h| / (2 sin(|dpsi| / 2)) from the steady cycle's heading change "
     "dpsi and O1's horizontal displacement d_h per period; inf when straight"),
    ("turn_radius_body_lengths", "1", "turn_radius_m over the body length (the sum of robot.length)"),
    ("turn_rate_deg_s", "deg/s", "the steady cycle's heading change per period over the period (signed as dpsi)"),
    ("path_speed", "m/s", "O1's displacement per period over the period, on the steady cycle"),
    ("steady_path_pitch_deg", "deg", "the climb angle of O1's displacement per period on the steady cycle (+: up)"),
    ("depth_change_per_period_m", "m", "O1's depth change per period on the steady cycle (+: deeper)"),
    ("head_pitch_deg", "deg", "the head's pitch at gait phase 0 on the steady cycle"),
    ("head_roll_deg", "deg", "the head's roll (bank) at gait phase 0 on the steady cycle"),
    ("heading_change_from_rest_deg", "deg", "the head's heading change over the whole run from rest"),
)
SPATIAL_UNITS = {name: unit for name, unit, _ in SPATIAL_COLUMNS}


@dataclass
class SpatialRecord:
    """One spatial point: the fields of ``_core.SweepRecord`` (``steady`` a ``SpatialSteadyResult``)
    and the run from rest's heading change."""

    k_amp: float
    psi: float
    fluke_amplitude: float = 0.0
    mean_speed_from_rest: float = math.nan
    last_period_speed_from_rest: float = math.nan
    torque_amplitude_from_rest: list = field(default_factory=list)
    settle_time: float = 0.0
    steady: object = None
    wall_time: float = 0.0
    error: str = ""
    heading_change_from_rest: float = math.nan


def turn(heading_change: float, horizontal_displacement: float, period: float) -> tuple[float, float]:
    """(radius in m, rate in rad/s) of a turn from its per-period heading change (rad), O1's
    horizontal displacement per period (m) and the period (s): the circle through the chord."""
    if not (math.isfinite(heading_change) and math.isfinite(horizontal_displacement)):
        return math.nan, math.nan
    s = math.sin(0.5 * abs(heading_change))
    radius = math.inf if s == 0.0 else horizontal_displacement / (2.0 * s)
    return radius, heading_change / period


def spatial_values(rec: SpatialRecord, body_length: float, period: float) -> dict:
    """The spatial columns of a record (NaN where the steady cycle was not found)."""
    st = rec.steady
    out = {name: math.nan for name, _, _ in SPATIAL_COLUMNS}
    out["heading_change_from_rest_deg"] = math.degrees(rec.heading_change_from_rest)
    if st is None or st.status == "failed":
        return out
    radius, rate = turn(st.heading_change, st.horizontal_displacement, period)
    out.update(
        heading_change_deg_per_period=math.degrees(st.heading_change), turn_radius_m=radius,
        turn_radius_body_lengths=radius / body_length, turn_rate_deg_s=math.degrees(rate),
        path_speed=st.path_speed,
        steady_path_pitch_deg=math.degrees(math.atan2(st.climb, st.horizontal_displacement)),
        depth_change_per_period_m=-st.climb, head_pitch_deg=math.degrees(st.z[0]),
        head_roll_deg=math.degrees(st.z[1]),
    )
    return out


def _core_integrator(name: str):
    return next(i for i in _core.integrators() if i.name == name)


def fluke_amplitude(gait: "_core.FourierGait", grid: int = 2000) -> float:
    """Half the peak-to-peak of the last joint's profile on ``grid`` instants (the core sweep's, rad)."""
    T = 2.0 * math.pi / gait.omega
    last = [float(gait.eval(T * i / grid)[0][-1]) for i in range(grid)]
    return 0.5 * (max(last) - min(last))


def _units(points: Sequence[int], chains: Sequence[int] | None) -> list[list[int]]:
    """Work units: each chain's points in order, then every point alone (the core sweep's rule)."""
    if chains is None:
        return [[i] for i in points]
    units, by_chain = [], {}
    for i in points:
        if chains[i] < 0:
            units.append([i])
        else:
            by_chain.setdefault(chains[i], []).append(i)
    return units + [by_chain[c] for c in sorted(by_chain)]


def evaluate(robot: "_core.SpatialRobot", base_gait: "_core.FourierGait", k_amp: Sequence[float],
             psi: Sequence[float], options: "_core.SweepOptions", chains: Sequence[int] | None = None,
             on_point: Callable[[int, SpatialRecord], None] | None = None,
             stop: "_core.StopFlag | None" = None) -> list[SpatialRecord]:
    """The records of the points (k_amp, psi in rad) on ``options.threads`` threads: what ``_core.sweep``
    computes for a planar robot, with the same options (``evaluate.sweep_options``)."""
    n = len(k_amp)
    recs = [SpatialRecord(float(k_amp[i]), float(psi[i])) for i in range(n)]
    warm = chains is not None and not options.from_rest
    so, sto = options.sim, options.steady_options
    # As the core sweep: no samples recorded; a one-step method's last-period figures from its dense output.
    dense = _core_integrator(so.integrator).dense_output and so.dense_figures
    sim_kw = dict(rtol=so.rtol, atol=so.atol, integrator=so.integrator, periods=options.from_rest_periods,
                  samples_per_period=1 if dense else so.samples_per_period, record=False)
    steady_kw = dict(rtol=sto.rtol, atol=sto.atol, tol=sto.tol, integrator=sto.integrator, floquet=sto.floquet)

    def stopped() -> bool:
        return stop is not None and stop.is_set()

    def run_unit(unit: list[int]) -> None:
        z = J = None
        for i in unit:
            rec, t0 = recs[i], time.perf_counter()
            if stopped():
                rec.error = "interrupted"
                continue
            try:
                g = (base_gait.with_fluke_pitch(rec.k_amp, rec.psi) if options.fluke_reference == "pitch"
                     else base_gait.with_fluke(rec.k_amp, rec.psi))
                rec.fluke_amplitude = fluke_amplitude(g)
                guess, speeds, period = (z if warm else None), [], 0.0
                if options.from_rest:
                    r = _core.simulate(robot, g, **sim_kw)
                    rec.mean_speed_from_rest, rec.torque_amplitude_from_rest = r.mean_speed, list(r.torque_amplitude)
                    rec.settle_time, rec.heading_change_from_rest = r.settle_time, r.heading_change
                    speeds, period, guess = list(r.period_mean_speed), r.period, list(r.y_end)
                    rec.last_period_speed_from_rest = speeds[-1] if speeds else math.nan
                if options.steady:
                    st = _core.steady_state(robot, g, guess=guess, jacobian=J if warm else None, **steady_kw)
                    rec.steady = st
                    if st.status == "failed":
                        rec.error, z, J = st.message, None, None
                    else:
                        z, J = list(st.z), list(st.jacobian)
                        if options.from_rest:
                            rec.settle_time = _core.settle_time(speeds, period, 0.0, st.mean_speed)
            except (ValueError, RuntimeError) as e:  # the core's invalid_argument and SimulationError
                rec.error, z, J = str(e), None, None
            rec.wall_time = time.perf_counter() - t0
            if stopped():
                rec.error = "interrupted"
                continue
            if on_point is not None:
                on_point(i, rec)

    units = _units(range(n), chains if warm else None)
    threads = max(1, min(int(options.threads), len(units)))
    if threads == 1:
        for u in units:
            run_unit(u)
    else:
        with ThreadPoolExecutor(max_workers=threads) as pool:
            for f in [pool.submit(run_unit, u) for u in units]:
                f.result()
    return recs
