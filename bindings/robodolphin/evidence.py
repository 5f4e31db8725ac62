"""Warnings with their evidence: what a result says about itself that its numbers alone do not.

A result that did not settle, that no robot could deliver, whose optimum sits on the grid's edge or
whose map jumps between neighbouring points carries a warning that names the evidence (the numbers,
the points, the threshold).  Every threshold is a ``[warnings]`` configuration key
(``robodolphin.schema``; ``robodolphin keys``): reporting only, they change no number and are not part
of a result's identity.  The definitions are docs/model.md §8.3.

Two kinds:

* a point's warnings (``point_warnings``): not settled, implausible speed, power or tip speed, a joint
  amplitude below a servo's deadband, an unstable cycle; a sweep row carries them in its ``warnings``
  column (joined by ``"; "``), a study point's summary as a list;
* a grid's warnings (``grid_warnings``): the optimum on the grid's boundary, a steep change or a switch
  of regime between neighbouring points.

``emit`` prints them on stderr, one line each (``warning: ...``).
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass
from typing import Sequence

from . import config as _config
from . import point as _point

#: How many neighbouring-point warnings a grid reports (the largest first); the rest are counted.
MAX_NEIGHBOUR_WARNINGS = 3
SEP = " | "  # between a row's warnings (a warning's own text may hold "; ")


@dataclass(frozen=True)
class Limits:
    """What a point's warnings are measured against: its robot, its gait and the ``[warnings]`` thresholds.

    Attributes:
        body_length: The robot's length, the sum of ``robot.length`` (m).
        total_mass: The robot's mass (kg).
        frequency: The gait's frequency (Hz).
        duration: The run from rest's length (s).
        joint_amplitude_deg: The base gait's joint amplitudes, joints 1..N-1 (angles theta_2..theta_N), half
            peak-to-peak (deg); a point's fluke joint is its row's ``fluke_amplitude_deg``.
        max_unsettled_gap, max_body_lengths_per_s, max_power_per_kg, max_tip_speed, min_joint_amplitude_deg,
            steep_change, max_alpha_jump_deg: The ``[warnings]`` keys.
    """

    body_length: float
    total_mass: float
    frequency: float
    duration: float
    joint_amplitude_deg: tuple[float, ...]
    max_unsettled_gap: float
    max_body_lengths_per_s: float
    max_power_per_kg: float
    max_tip_speed: float
    min_joint_amplitude_deg: float
    steep_change: float
    max_alpha_jump_deg: float


def limits(cfg: dict, periods: float | None = None) -> Limits:
    """The limits of a configuration's points.

    Args:
        cfg: The configuration.
        periods: The run from rest's length in periods; default ``sim.periods``.

    Returns:
        The limits.
    """
    w = cfg["warnings"]
    base = _config.base_gait(cfg)
    n = float(cfg["sim"]["periods"] if periods is None else periods)
    return Limits(
        body_length=float(sum(cfg["robot"]["length"])), total_mass=float(sum(cfg["robot"]["mass"])),
        frequency=1.0 / base.period, duration=n * base.period,
        joint_amplitude_deg=tuple(math.degrees(float(a)) for a in base.amplitudes()),
        **{k: float(w[k]) for k in ("max_unsettled_gap", "max_body_lengths_per_s", "max_power_per_kg", "max_tip_speed",
                                    "min_joint_amplitude_deg", "steep_change", "max_alpha_jump_deg")})


def _finite(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def tip_speed(row: dict, frequency: float) -> float:
    """The fluke tip's lateral speed amplitude, pi f times its peak-to-peak excursion (m/s; a sinusoid's peak)."""
    a = row.get("tip_excursion_m", math.nan)
    return math.pi * frequency * a if _finite(a) else math.nan


def point_warnings(row: dict, lim: Limits, joint_amplitude_deg: Sequence[float] | None = None) -> list[str]:
    """A point's warnings, each with its evidence.

    Args:
        row: The point's row (``point.row``) or a study point's summary.
        lim: Its limits (``limits``).
        joint_amplitude_deg: The commanded gait's joint amplitudes, joints 1..N-1 (deg); default the base
            gait's with the row's ``fluke_amplitude_deg`` for the fluke joint.

    Returns:
        The warnings (empty when there is nothing to say).
    """
    out = []
    speed = row.get("steady_speed", math.nan)
    converged = row.get("status") in _point.CONVERGED
    last = row.get("last_period_speed_from_rest", math.nan)
    if (converged and math.isnan(row.get("settle_time_s", 0.0)) and _finite(last) and _finite(speed) and speed
            and abs(last / speed - 1.0) > lim.max_unsettled_gap):
        periods = lim.duration * lim.frequency
        out.append(f"not settled: after {periods:g} periods ({lim.duration:.3g} s) from rest the last period swam "
                   f"{last:.4g} m/s, {last / speed:.3f} of the steady {speed:.4g} m/s (settle_time_s is NaN; "
                   f"warnings.max_unsettled_gap = {lim.max_unsettled_gap:g}): the from-rest figures are not the "
                   "cycle's; run more periods (sim.periods)")
    if _finite(speed) and abs(speed) / lim.body_length > lim.max_body_lengths_per_s:
        out.append(f"implausible speed: {speed:.4g} m/s is {abs(speed) / lim.body_length:.3g} body lengths/s "
                   f"(body {lim.body_length:.4g} m; warnings.max_body_lengths_per_s = {lim.max_body_lengths_per_s:g})")
    power = row.get("mean_absolute_power_w", math.nan)
    if not _finite(power):
        power = abs(row.get("mean_power_w", math.nan))
    if _finite(power) and power / lim.total_mass > lim.max_power_per_kg:
        out.append(f"implausible power: {power:.4g} W of joint power is {power / lim.total_mass:.3g} W/kg of the "
                   f"{lim.total_mass:.4g} kg robot (warnings.max_power_per_kg = {lim.max_power_per_kg:g})")
    v_tip = tip_speed(row, lim.frequency)
    if _finite(v_tip) and v_tip > lim.max_tip_speed:
        out.append(f"implausible tip speed: the fluke tip moves {row['tip_excursion_m']:.4g} m peak to peak at "
                   f"{lim.frequency:.4g} Hz, {v_tip:.3g} m/s (warnings.max_tip_speed = {lim.max_tip_speed:g})")
    amps = list(joint_amplitude_deg) if joint_amplitude_deg is not None else [
        *lim.joint_amplitude_deg[:-1], row.get("fluke_amplitude_deg", lim.joint_amplitude_deg[-1])]
    small = [(j, a) for j, a in enumerate(amps, start=1) if 0.0 < a < lim.min_joint_amplitude_deg]
    if small:
        which = ", ".join(f"joint {j} (theta{j + 1}) {a:.3g} deg" for j, a in small)
        out.append(f"joint amplitude below the minimum: {which} (warnings.min_joint_amplitude_deg = "
                   f"{lim.min_joint_amplitude_deg:g}: a servo's deadband)")
    if row.get("stability") == "unstable":
        out.append(f"unstable gait: the steady cycle's largest Floquet multiplier has modulus "
                   f"{row.get('floquet_max_modulus', math.nan):.4g} > 1 (docs/model.md §8.1): a small disturbance "
                   "grows, and the robot leaves this cycle")
    return out


def point_text(row: dict, lim: Limits) -> str:
    """A sweep row's ``warnings`` column: its warnings joined by ``"; "`` (empty: none)."""
    return SEP.join(point_warnings(row, lim))


def _axes_of(rows: Sequence[dict], keys: Sequence[str]) -> list[tuple[str, list[float]]]:
    """The grid's axes as (row column, sorted values): the varied keys' columns (k_amp and psi_deg by their names)."""
    names = [{"gait.k_amp": "k_amp", "gait.psi_deg": "psi_deg"}.get(k, k) for k in keys]
    return [(n, sorted({float(r[n]) for r in rows if n in r})) for n in names]


def _where(row: dict, axes) -> str:
    return ", ".join(f"{n} = {row[n]:g}" for n, _ in axes)


def boundary_warning(best: dict, rows: Sequence[dict], keys: Sequence[str], what: str = "the optimum") -> list[str]:
    """A warning when a point (the grid's best, a refined optimum) lies on the grid's boundary.

    Args:
        best: The point (a row, or a dict holding the axes' columns).
        rows: The grid's rows (its extent).
        keys: The grid's varied keys.
        what: How the warning names the point.

    Returns:
        One warning naming every axis whose first or last value the point takes (axes of at least 3
        values: a 2-value axis is all boundary), or none.
    """
    edges = []
    for name, values in _axes_of(rows, keys):
        if len(values) < 3 or name not in best:
            continue
        v = float(best[name])
        span = values[-1] - values[0]
        if abs(v - values[0]) <= 1e-9 * max(span, 1.0):
            edges.append(f"{name} = {v:g} is the grid's smallest {name}")
        elif abs(v - values[-1]) <= 1e-9 * max(span, 1.0):
            edges.append(f"{name} = {v:g} is the grid's largest {name}")
    if not edges:
        return []
    return [f"{what} is on the grid's boundary ({'; '.join(edges)}): the true optimum may lie outside the grid; "
            "widen it"]


def neighbour_warnings(rows: Sequence[dict], keys: Sequence[str], lim: Limits) -> list[str]:
    """Steep changes and switches of regime between neighbouring grid points.

    Neighbours differ in one axis by one step.  A steep change: steady speeds differing by more than
    ``warnings.steep_change`` times the grid's largest |steady speed|; a switch of regime: the fluke's peak
    angles of attack differing by more than ``warnings.max_alpha_jump_deg``, or one point with a periodic
    orbit and its neighbour without.  The largest ``MAX_NEIGHBOUR_WARNINGS`` of each kind are reported, the rest
    counted.

    Args:
        rows: The grid's rows (any order).
        keys: The varied keys.
        lim: The limits (the thresholds).

    Returns:
        The warnings.
    """
    axes = _axes_of(rows, keys)
    names = [n for n, _ in axes]
    if not rows or any(n not in rows[0] for n in names):
        return []
    at = {tuple(float(r[n]) for n in names): r for r in rows}
    speeds = [abs(r["steady_speed"]) for r in rows if _finite(r.get("steady_speed"))]
    top = max(speeds, default=0.0)
    found: list[tuple[float, str]] = []
    for pos, r in at.items():
        for a, (name, values) in enumerate(axes):
            i = values.index(pos[a])
            if i + 1 >= len(values):
                continue
            q = at.get(pos[:a] + (values[i + 1],) + pos[a + 1:])
            if q is None:
                continue
            pair = f"between ({_where(r, axes)}) and ({_where(q, axes)})"
            v0, v1 = r.get("steady_speed"), q.get("steady_speed")
            if _finite(v0) and _finite(v1) and top > 0 and abs(v1 - v0) > lim.steep_change * top:
                found.append((abs(v1 - v0) / top, f"steep change {pair}: the steady speed goes from {v0:.4g} to "
                              f"{v1:.4g} m/s, {abs(v1 - v0) / top:.2f} of the grid's largest {top:.4g} m/s "
                              f"(warnings.steep_change = {lim.steep_change:g})"))
            a0, a1 = r.get("peak_alpha_deg"), q.get("peak_alpha_deg")
            if _finite(a0) and _finite(a1) and abs(a1 - a0) > lim.max_alpha_jump_deg:
                found.append((abs(a1 - a0) / lim.max_alpha_jump_deg,
                              f"regime switch {pair}: the fluke's peak angle of attack goes from {a0:.3g} to {a1:.3g} "
                              f"deg (warnings.max_alpha_jump_deg = {lim.max_alpha_jump_deg:g})"))
            c0, c1 = r.get("status") in _point.CONVERGED, q.get("status") in _point.CONVERGED
            if c0 != c1 and _point.NO_ORBIT in (r.get("status"), q.get("status")):
                found.append((1.0, f"regime switch {pair}: status {r.get('status')} then {q.get('status')} (a "
                              "periodic orbit on one side, none on the other)"))
    out = []
    for kind in ("steep change", "regime switch"):
        of_kind = sorted((x for x in found if x[1].startswith(kind)), key=lambda x: -x[0])
        out += [text for _, text in of_kind[:MAX_NEIGHBOUR_WARNINGS]]
        if len(of_kind) > MAX_NEIGHBOUR_WARNINGS:
            out.append(f"{kind}: {len(of_kind) - MAX_NEIGHBOUR_WARNINGS} more between neighbouring points")
    return out


def grid_warnings(rows: Sequence[dict], keys: Sequence[str], objective: str, lim: Limits) -> list[str]:
    """A grid's warnings: its best point (by ``objective``) on the boundary, and its neighbours' jumps.

    Args:
        rows: The grid's rows.
        keys: The varied keys.
        objective: The objective (``point.OBJECTIVES``).
        lim: The limits (of the configuration: the thresholds).

    Returns:
        The warnings.
    """
    out = []
    ranked = [r for r in rows if math.isfinite(_point.objective_value(r, objective))]
    if ranked:
        best = max(ranked, key=lambda r: _point.objective_value(r, objective))
        out += boundary_warning(best, rows, keys, f"the grid's best point by {objective}")
    return out + neighbour_warnings(rows, keys, lim)


def annotate(rows: Sequence[dict | None], lims: Sequence[Limits]) -> None:
    """Fill each row's ``warnings`` column (in place) from its limits (one per row; a None row is skipped)."""
    for r, lim in zip(rows, lims):
        if r is not None:
            r["warnings"] = point_text(r, lim)


def row_warnings(rows: Sequence[dict]) -> list[str]:
    """The point warnings of a grid's rows, summarized: how many points carry each kind, and the first's text."""
    kinds: dict[str, list[str]] = {}
    for r in rows:
        for w in filter(None, (r.get("warnings") or "").split(SEP)):
            kinds.setdefault(w.split(":")[0], []).append(w)
    return [(f"{len(ws)} points: {ws[0]}" if len(ws) > 1 else ws[0]) for ws in kinds.values()]


def stability_note(rows: Sequence[dict]) -> str | None:
    """What a grid says of its cycles' stability when their Floquet multipliers were not computed (sweep without
    ``--floquet``): a note naming how many cycles went unchecked, or None when every cycle has its verdict (or
    there is no cycle).  Without the multipliers no row can carry an "unstable gait" warning (§8.3)."""
    cycles = [r for r in rows if r.get("status") in _point.CONVERGED]
    unchecked = sum(1 for r in cycles if not r.get("stability"))
    if not unchecked:
        return None
    return (f"stability not checked: {unchecked} of the {len(cycles)} steady cycles have no Floquet multipliers "
            "(sweep --floquet computes them, docs/model.md §8.1), so an unstable cycle carries no 'unstable gait' "
            "warning here")


def emit(warnings: Sequence[str], stream=None) -> None:
    """Print each warning on stderr, one line each."""
    stream = sys.stderr if stream is None else stream
    for w in warnings:
        print(f"warning: {w}", file=stream)
