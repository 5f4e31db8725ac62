"""Benchmark section b: one 60-period run from rest (benchmarks/README.md)."""

from __future__ import annotations

from common import ATOL, RTOL, Setup, _core, fmt_s, median, timed

KEY = 'b_simulate'
TITLE = 'one 60-period run from rest'


def run(S: Setup, quick: bool, nproc: int = 1) -> dict:
    reps = 3 if quick else 7
    periods = 60.0
    out = {"periods": periods, "repeats": reps, "simulated_seconds": periods * S.period, "runs": {}}
    figs = []
    for label, rtol, atol in (("rtol1e-8", RTOL, ATOL), ("rtol1e-6", 1e-6, ATOL)):
        walls, cpus, cwalls, res = [], [], [], None
        _core.simulate(S.robot, S.gait, periods=periods, rtol=rtol, atol=atol)  # warm-up
        for _ in range(reps):
            w, c, res = timed(_core.simulate, S.robot, S.gait, periods=periods, rtol=rtol, atol=atol)
            walls.append(w)
            cpus.append(c)
            cwalls.append(float(res["wall_time"]))
        m = median(walls)
        out["runs"][label] = {
            "rtol": rtol, "atol": atol,
            "wall_s_median": m, "wall_s_min": min(walls), "wall_s_all": walls,
            "cpu_s_median": median(cpus), "core_wall_s_median": median(cwalls),
            "rhs_evals": int(res["rhs_evals"]), "steps": int(res["steps"]),
            "stall_switches": res["stall_switches"],
            "mean_speed_from_rest": float(res["mean_speed"]),
            "ms_per_simulated_second": 1e3 * m / (periods * S.period),
            "ns_per_rhs_eval_overall": 1e9 * m / max(1, int(res["rhs_evals"])),
        }
        r = out["runs"][label]
        figs.append([f"60-period run from rest, rtol {rtol:g}",
                     f"{fmt_s(m)} (median of {reps}), {r['rhs_evals']} RHS evals, "
                     f"{r['ms_per_simulated_second']:.2f} ms per simulated s"])
    a, b = out["runs"]["rtol1e-8"], out["runs"]["rtol1e-6"]
    out["mean_speed_rel_diff_1e-6_vs_1e-8"] = abs(b["mean_speed_from_rest"] - a["mean_speed_from_rest"]) / abs(
        a["mean_speed_from_rest"])
    figs.append(["mean speed from rest, rtol 1e-8 / 1e-6",
                 f"{a['mean_speed_from_rest']:.6f} / {b['mean_speed_from_rest']:.6f} m/s "
                 f"(rel. diff {out['mean_speed_rel_diff_1e-6_vs_1e-8']:.1e})"])
    out["figures"] = figs
    return out
