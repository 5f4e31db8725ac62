"""The links study: how many joints does the robot need? (``robodolphin links-study``, beyond the paper)

The same dolphin body wave on chains of N links of the same total length and
mass, built by the ``init --like paper`` rule (``robodolphin.robots``:
the paper's head and fluke, the tail cut into N - 2 equal segments).  Each
chain gets its own link-based fit of the wave and is simulated with the same
gait settings (by default the baseline k_amp = 1, psi = 0): the run from rest
and the steady cycle, as ``robodolphin simulate`` computes them.

Per N: the steady speed, the 60-period mean from rest, the mean joint power,
the cost of transport, the torque amplitudes (the root joint's and the
largest), the fluke amplitude and the wave-fit residual: the largest distance
between the body wave and the tail (links 2..N-1, the part the rule cuts; the
head and the fluke are the same links for every N) over the fitted instants
(``robodolphin.gait.fit.chain_deviation``; the Fourier profile's own
residual at the fit's samples is ``fourier_residual_rad``).  The answer
to "how many joints are enough" is ``enough_links``: the smallest N from
which on every steady speed is within ``tolerance`` (2%) of the speed of the
longest chain in the study.
"""

from __future__ import annotations

import concurrent.futures
import math
import time
from typing import Sequence

from . import config as _config
from . import models as _models
from . import point
from . import robots
from . import study
from .derive.definition import MAX_LINKS, MIN_LINKS
from .gait.export import gait_summary
from .gait.fit import chain_deviation

TOLERANCE = 0.02  # "within 2% of the speed of many links"


def parse_links(text: str) -> list[int]:
    """``START:STOP`` (inclusive), a comma list ``2,4,6`` or one number; each in [2, 12]."""
    try:
        if ":" in text:
            a, b = text.split(":")
            values = list(range(int(a), int(b) + 1))
        else:
            values = [int(v) for v in text.split(",")]
    except ValueError:
        values = []
    if not values or any(not MIN_LINKS <= v <= MAX_LINKS for v in values):
        raise _config.ConfigError(f"--links must be START:STOP (inclusive), a list like 2,4,6 or one number, "
                                  f"each in [{MIN_LINKS}, {MAX_LINKS}], got {text!r}")
    return sorted(set(values))


def _point(cfg: dict, k_amp: float, psi_deg: float, periods: float | None, model: str) -> dict:
    t0 = time.perf_counter()
    pt = study.study_point(cfg, k_amp, psi_deg, periods=periods)
    s = pt["summary"]
    base = _config.base_gait(cfg)
    g = gait_summary(base)
    n = len(cfg["robot"]["mass"])
    taus = [float(v) for v in point.torques(s, n - 1)]
    return {
        "links": n,
        "joints": n - 1,
        "steady_speed": s["steady_speed"],
        "mean_speed_from_rest": s["mean_speed_from_rest"],
        "mean_power_w": s["mean_power_w"],
        "cost_of_transport": s["cost_of_transport"],
        "torque_amplitude_steady": taus,
        "tau1_amplitude": taus[0] if taus else math.nan,
        "max_torque_amplitude": max(taus) if taus else math.nan,
        "fluke_joint_torque_amplitude": taus[-1] if taus else math.nan,
        "fluke_amplitude_deg": s["fluke_amplitude_deg"],
        # The tail, the part the rule cuts (links 2..N-1; N = 2: the joined tail and fluke).
        "wave_fit_residual_m": float(chain_deviation(base.samples)[1:max(2, n - 1)].max()),
        "fourier_residual_rad": g["fit_residual_rad"],
        "status": s["status"],
        "model": model,
        "wall_time_s": time.perf_counter() - t0,
    }


def buildable(links: Sequence[int], progress: bool = True) -> tuple[list[int], dict[int, str]]:
    """The link counts whose model can be had here, and why the others cannot.

    Args:
        links: The link counts asked for.
        progress: Say on stderr what is built.

    Returns:
        ``(usable, skipped)``: the link counts compiled in, cached or buildable here, and
        ``{N: why}`` for the others (no C++ compiler, a failed build).
    """
    usable, skipped = [], {}
    for n in links:
        try:
            _models.ensure(n, progress=progress)
        except _models.ModelBuildError as e:
            skipped[n] = str(e)
        else:
            usable.append(n)
    return usable, skipped


def run(cfg: dict | None, links: Sequence[int], *, k_amp: float = 1.0, psi_deg: float = 0.0,
        periods: float | None = None, jobs: int = 1, progress: bool = True) -> list[dict]:
    """The links study: the same body wave on the ``--like paper`` chains of each N.

    The models are built (or loaded from the cache) first, one after another, then the chains
    are simulated on ``jobs`` threads (the core releases the GIL).

    Args:
        cfg: The configuration: its robot is the model of every chain (``robots.like_robot``: its head, fluke,
            total length and mass kept, its tail cut into N - 2 equal segments), its hydro, wave, gait and sim
            sections are used; default the paper preset.
        links: The link counts N, each in [2, 12].
        k_amp: The fluke's amplitude factor.
        psi_deg: The fluke's phase advance (deg).
        periods: The run from rest's length in periods; default ``sim.periods``.
        jobs: Threads.
        progress: Say on stderr what is built and show a progress bar.

    Returns:
        One row per N (ascending): ``links``, ``steady_speed``, ``speed_ratio`` (over the longest
        chain's), ``mean_power_w``, ``cost_of_transport``, ``torque_amplitude_steady``,
        ``wave_fit_residual_m``, ...
    """
    links = sorted(set(int(n) for n in links))
    # The configuration's own robot is the model of every chain (its head, fluke, total length and mass): the
    # paper preset's gives the paper robot's chains.
    cfgs = [robots.config_like(cfg, n, like="paper" if cfg is None else "robot") for n in links]
    kinds = ["compiled-in" if _models.ensure(n, progress=progress).source == "compiled-in" else "runtime"
             for n in links]
    with concurrent.futures.ThreadPoolExecutor(max_workers=max(1, jobs)) as pool:
        rows = list(pool.map(lambda ck: _point(ck[0], k_amp, psi_deg, periods, ck[1]), zip(cfgs, kinds)))
    ref = rows[-1]["steady_speed"]
    for r in rows:
        r["speed_ratio"] = r["steady_speed"] / ref if math.isfinite(ref) and ref != 0 else math.nan
    return rows


def robot_text(cfg: dict | None) -> str:
    """Which robot the chains are like: the paper's, or the configuration's (its head, fluke, length and mass)."""
    r = (cfg or _config.default_config())["robot"]
    if cfg is None or all(r[k] == _config.default_config()["robot"][k] for k in robots.BODY_KEYS):
        return "the paper robot"
    return (f"the configuration's {len(r['mass'])}-link robot (head {r['mass'][0]:.4g} kg, fluke {r['mass'][-1]:.4g} kg, "
            f"total length {sum(r['length']):.4g} m, mass {sum(r['mass']):.4g} kg)")


def enough_links(rows: Sequence[dict], tolerance: float = TOLERANCE) -> int | None:
    """The smallest N from which on every steady speed is within ``tolerance`` of the longest chain's.

    Args:
        rows: The rows of ``run``, ascending in N.
        tolerance: The relative band.

    Returns:
        That N, or None when the longest chain has no steady speed.
    """
    if not rows or not math.isfinite(rows[-1]["speed_ratio"]):
        return None
    best = rows[-1]["links"]
    for r in reversed(rows):
        if math.isfinite(r["speed_ratio"]) and abs(r["speed_ratio"] - 1.0) <= tolerance:
            best = r["links"]
        else:
            break
    return best


COLUMNS = ("links", "joints", "steady_speed", "speed_ratio", "mean_speed_from_rest", "mean_power_w",
           "cost_of_transport", "tau1_amplitude", "fluke_joint_torque_amplitude", "max_torque_amplitude",
           "fluke_amplitude_deg",
           "wave_fit_residual_m", "fourier_residual_rad", "status", "model", "wall_time_s")


def table_rows(rows: Sequence[dict]) -> list[list]:
    """The rows as lists in ``COLUMNS`` order (links_study.csv)."""
    return [[r[c] for c in COLUMNS] for r in rows]


def markdown_table(rows: Sequence[dict]) -> list[str]:
    """The rows as a Markdown table (the report's "How many links?" section), one line per list entry."""
    lines = ["| N | steady speed (m/s) | / longest chain | mean power (W) | cost of transport | "
             "torque amplitude tau1 / fluke joint tau(N-1) (N m) | tail wave-fit residual (mm) |",
             "|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['links']} | {r['steady_speed']:.4f} | {r['speed_ratio']:.4f} | "
                     f"{r['mean_power_w']:.3f} | {r['cost_of_transport']:.4f} | {r['tau1_amplitude']:.3f} / "
                     f"{r['fluke_joint_torque_amplitude']:.3f} | {r['wave_fit_residual_m'] * 1e3:.3f} |")
    return lines


def answer(rows: Sequence[dict], tolerance: float = TOLERANCE) -> str:
    """One sentence: the smallest N whose steady speed is within ``tolerance`` of the longest chain's.

    Args:
        rows: The rows of ``run``, ascending in N.
        tolerance: The relative band.

    Returns:
        The sentence.
    """
    n = enough_links(rows, tolerance)
    longest = rows[-1]["links"]
    if n is None:
        return f"The {longest}-link chain has no steady speed, so the study gives no answer."
    return (f"From N = {n} links ({n - 1} joints) on, the steady speed is within {tolerance:.0%} of the "
            f"{longest}-link chain's ({rows[-1]['steady_speed']:.4f} m/s).")
