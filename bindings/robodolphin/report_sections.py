"""The sections of ``robodolphin report``: each computes, draws its figures and writes its tables.

Each section is a function of the report's context (``report.Context``: the configuration, the
grids, where to write, what earlier sections left in ``ctx.data``) returning its part of
``report.json``; beside it, the rows it adds to report.md's first table (``*_headline``) and its own
part of report.md (``*_markdown``), each a function of the whole report.json.  The driver
(``robodolphin.report``) runs them in order, times them, and writes report.json and report.md.
"""

from __future__ import annotations

import math
import os

import numpy as np

from . import added_mass_study
from . import animate
from . import body
from . import figures
from . import gait_study
from . import links_study
from . import maneuver_study
from . import point
from . import reconcile
from . import study
from .paper import PAPER
from .writers import fixed


def _intervals(psi, speed):
    """Contiguous psi ranges (deg) where the speed is negative."""
    out, start, prev = [], None, None
    for p, v in zip(psi, speed):
        if math.isfinite(v) and v < 0:
            if start is None:
                start = p
            prev = p
        elif start is not None:
            out.append((start, prev))
            start = None
    if start is not None:
        out.append((start, prev))
    return out


def _opt_label(opt: dict) -> str:
    return f"{opt['k_amp']:.3g}, {opt['psi_deg']:.3g}°"


def _ref(key_k: str, key_p: str) -> dict:
    k, p = PAPER[key_k], PAPER[key_p]
    return {"k_amp": k, "psi_deg": p, "label": f"paper: ({k:g}, {p:g}°)"}


def _run_of(pt: dict) -> dict:
    """A study point's figures in report.json (the optimum runs)."""
    s = pt["summary"]
    return {"steady_speed": s["steady_speed"], "mean_speed_from_rest": s["mean_speed_from_rest"],
            "torque_amplitude_steady": point.torques(s, pt["robot"].links - 1), "mean_power_w": s["mean_power_w"],
            "cost_of_transport": s["cost_of_transport"]}


# --- the baseline gait (paper Figs. 4-6) -------------------------------------------------------
def baseline(ctx) -> dict:
    cfg = ctx.cfg
    bl = study.study_point(cfg, 1.0, 0.0)
    s = bl["summary"]
    ctx.save(figures.joint_angles(ctx.base_gait), "fig4_joint_angles")
    ctx.save(figures.speeds_over_time(bl["result"], "head speeds from rest, baseline gait",
                                      steady_speed=s["steady_speed"], paper_speed=PAPER["baseline_steady_speed"]),
             "fig5_speeds")
    if bl["cycle"] is not None:
        # The four phases of the stroke, each named and drawn apart in its head's frame.
        cycle_run = study.steady_run(cfg, bl, 1.0, samples_per_period=400)
        geom = body.Geometry.from_config(cfg, cycle_run.point_names)
        ctx.save(figures.stroke_phases(cycle_run, geom,
                                       title="baseline steady cycle: the four phases of the stroke (equal axes)"),
                 "fig6_snapshots")
        ctx.phase("baseline animation")
        clip = animate.clip_of_point(cfg, bl, periods=2, fps=20, speed=0.5, steady=True)
        ctx.files["baseline_swim"] = animate.write(clip, os.path.join(ctx.out, "baseline_swim.gif"), fps=20,
                                                   size=(640, 360), progress=ctx.progress)["file"]
    ctx.data["baseline"] = bl
    return {"baseline": {**_run_of(bl), "settle_time_s": s["settle_time_s"],
                         **{k: s[k] for k in ("mean_u2", "peak_alpha_deg", "fluke_amplitude_deg",
                                              "last_period_speed_from_rest", "periods", "warnings")}}}


def _settle_text(bl: dict) -> str:
    """The settle time, or how far the run got when no period came within 1 % of the steady speed (NaN)."""
    t = bl["settle_time_s"]
    if t is not None and math.isfinite(t):
        return fixed(t, 1)
    reached = bl["last_period_speed_from_rest"] / bl["steady_speed"]
    return (f"not within 1 % in {bl['periods']:g} periods (the last period at {reached:.3f} of the steady "
            "speed)")


def baseline_headline(s: dict) -> list[str]:
    bl, P = s["baseline"], PAPER
    return [
        f"| baseline steady mean speed (m/s) | {P['baseline_steady_speed']} | {fixed(bl['steady_speed'], 4)} |",
        f"| baseline 60-period mean from rest (m/s) | not stated | {fixed(bl['mean_speed_from_rest'], 4)} |",
        f"| baseline settle time (s) | about 20 | {_settle_text(bl)} |",
        f"| baseline torque amplitudes tau1/tau2/tau3 (N m) | {fixed(P['torque_before'])} | "
        f"{fixed(bl['torque_amplitude_steady'])} |",
        f"| fluke amplitude b (deg) | not stated | {fixed(math.degrees(s['fluke_amplitude_b_rad']), 3)} |",
    ]


# --- the k_s = 1 map and its optimum (paper Fig. 3) ----------------------------------------------
def ks1(ctx) -> dict:
    m = study.map_and_optimize(ctx.cfg, ctx.k1, ctx.psi, "steady", ctx.settings, jobs=ctx.jobs,
                               out_dir=os.path.join(ctx.out, "sweep_ks1"), progress=ctx.progress, label="k_s=1")
    rows, opt = m.rows, m.optimum
    ctx.save(figures.speed_map(rows, "steady", "steady-cycle mean speed, $k_s$ = 1", optimum=opt,
                               reference={**_ref("ks1_k_amp", "ks1_psi_deg"),
                                          "negative_psi": PAPER["ks1_negative_psi_deg"]}), "fig3_speed_map_ks1")
    periods = ctx.cfg["sim"]["periods"]
    ctx.save(figures.speed_map(rows, "from-rest", f"mean speed over {float(periods):g} periods from rest, $k_s$ = 1"),
             "fig3_speed_map_ks1_from_rest")
    at_one = [r for r in rows if r["k_amp"] == 1.0]
    best = study.study_point(ctx.cfg, opt["k_amp"], opt["psi_deg"])  # the optimum's run (torques after, Fig. 7)
    ctx.data["ks1"] = {"map": m, "best": best}
    return {
        "ks1_optimum": {k: opt[k] for k in ("k_amp", "psi_deg", "speed", "grid_best", "evaluations")},
        "ks1_optimum_run": _run_of(best),
        "ks1_negative_psi_deg_steady": _intervals([r["psi_deg"] for r in at_one], [r["steady_speed"] for r in at_one]),
        "ks1_negative_psi_deg_from_rest": _intervals([r["psi_deg"] for r in at_one],
                                                     [r["mean_speed_from_rest"] for r in at_one]),
    }


def ks1_headline(s: dict) -> list[str]:
    o1, run1, P = s["ks1_optimum"], s["ks1_optimum_run"], PAPER
    neg = ", ".join(f"[{a:g}, {b:g}]" for a, b in s["ks1_negative_psi_deg_steady"]) or "none"
    neg_r = ", ".join(f"[{a:g}, {b:g}]" for a, b in s["ks1_negative_psi_deg_from_rest"]) or "none"
    return [
        f"| k_s = 1 optimum (k_amp*, psi*) | ({P['ks1_k_amp']}, {P['ks1_psi_deg']} deg) | "
        f"({fixed(o1['k_amp'])}, {fixed(o1['psi_deg'], 2)} deg) |",
        f"| k_s = 1 optimum speed (m/s) | {P['ks1_speed']} | {fixed(o1['speed'], 4)} (steady) |",
        f"| psi with negative speed at k_amp = 1 (deg) | {P['ks1_negative_psi']} | {neg} (steady); {neg_r} (from rest) |",
        f"| torque amplitudes at the k_s = 1 optimum (N m) | {fixed(P['torque_after'])} | "
        f"{fixed(run1['torque_amplitude_steady'])} |",
    ]


# --- the k_s = 0.5 pi / b map and its optimum (paper Fig. 8) -------------------------------------
def ksmax(ctx) -> dict:
    km = np.linspace(0.0, ctx.ks_max, ctx.grid["ksmax_k"])
    m = study.map_and_optimize(ctx.cfg, km, ctx.psi, "steady", ctx.settings, jobs=ctx.jobs,
                               out_dir=os.path.join(ctx.out, "sweep_ksmax"), progress=ctx.progress, label="k_s=max")
    ctx.save(figures.speed_map(m.rows, "steady", rf"steady-cycle mean speed, $k_s = 0.5\pi/b$ = {ctx.ks_max:.2f}",
                               optimum=m.optimum, reference=_ref("ksmax_k_amp", "ksmax_psi_deg")),
             "fig8_speed_map_ksmax")
    best = study.study_point(ctx.cfg, m.optimum["k_amp"], m.optimum["psi_deg"])
    ctx.data["ksmax"] = {"map": m, "best": best}
    return {"ksmax_optimum": {k: m.optimum[k] for k in ("k_amp", "psi_deg", "speed", "grid_best", "evaluations")},
            "ksmax_optimum_run": _run_of(best)}


def ksmax_headline(s: dict) -> list[str]:
    om, P = s["ksmax_optimum"], PAPER
    return [
        f"| k_s = 0.5 pi / b | not stated | {fixed(s['ks_max'], 3)} |",
        f"| k_s = 0.5 pi / b optimum (k_amp*, psi*) | ({P['ksmax_k_amp']}, {P['ksmax_psi_deg']} deg) | "
        f"({fixed(om['k_amp'])}, {fixed(om['psi_deg'], 2)} deg) |",
        f"| k_s = 0.5 pi / b optimum speed (m/s) | not stated | {fixed(om['speed'], 4)} |",
        f"| torque amplitudes at the k_s = 0.5 pi / b optimum (N m) | not stated | "
        f"{fixed(s['ksmax_optimum_run']['torque_amplitude_steady'])} |",
    ]


# --- the joint torques over a period (paper Fig. 7) ----------------------------------------------
def torques(ctx) -> dict:
    curves = {}
    o1, om = ctx.data["ks1"]["map"].optimum, ctx.data["ksmax"]["map"].optimum
    for label, pt in (("baseline", ctx.data["baseline"]),
                      (f"optimum $k_s$ = 1 ({_opt_label(o1)})", ctx.data["ks1"]["best"]),
                      (rf"optimum $k_s = 0.5\pi/b$ ({_opt_label(om)})", ctx.data["ksmax"]["best"])):
        if pt["cycle"] is not None:
            curves[label] = (pt["cycle"].t, pt["cycle"].tau)
    ctx.save(figures.torques_over_period(curves, reference={"paper, baseline": PAPER["torque_before"],
                                                            "paper, optimum $k_s$ = 1": PAPER["torque_after"]}),
             "fig7_torques")
    return {}


# --- the k_s study (paper Fig. 9) --------------------------------------------------------------
def ks_study(ctx) -> dict:
    g = ctx.grid
    rows = study.ks_study(ctx.cfg, np.linspace(1.0, ctx.ks_max, g["ks_count"]), np.linspace(0.0, 180.0, g["ks_psi"]),
                          g["ks_k"], "steady", ctx.jobs, os.path.join(ctx.out, "ks_study"), ctx.progress)
    ctx.save(figures.ks_curve(rows), "fig9_ks_study")
    return {"ks_study": rows}


def ks_study_markdown(s: dict) -> list[str]:
    return ["## k_s study (paper Fig. 9)", "",
            "| k_s | optimized speed (m/s) | k_amp* | psi* (deg) | amplitude scaling only (m/s) |",
            "|---|---|---|---|---|",
            *[f"| {r['k_s']:.3f} | {r['optimized_speed']:.4f} | {r['k_amp']:.3f} | {r['psi_deg']:.2f} | "
              f"{r['scaling_only_speed']:.4f} |" for r in s["ks_study"]]]


# --- sensitivity to the values the paper leaves unstated ----------------------------------------
def sensitivity(ctx) -> dict:
    return {"sensitivity": study.sensitivity(ctx.cfg)}


def sens_sentence(rows) -> str:
    speeds = [r["steady_speed"] for r in rows if math.isfinite(r["steady_speed"])]
    if not speeds:
        return "No sensitivity run converged."
    lo, hi = min(speeds), max(speeds)
    p = PAPER["baseline_steady_speed"]
    inside = "contains" if lo <= p <= hi else "does not contain"
    return (f"Varying one unstated value at a time over the range below moves the baseline steady speed "
            f"between {lo:.3f} and {hi:.3f} m/s, a range that {inside} the paper's {p} m/s.")


def sensitivity_markdown(s: dict) -> list[str]:
    return ["## Sensitivity to the assumed values (baseline gait, steady cycle)", "",
            sens_sentence(s["sensitivity"]), "",
            "| value changed | to | steady speed (m/s) | torque amplitudes (N m) |",
            "|---|---|---|---|",
            *[f"| `{r['key']}` | {r['value']:g} | {fixed(r['steady_speed'], 4)} | {fixed(r['torque_amplitude_steady'])} |"
              for r in s["sensitivity"]]]


# --- how many links (Fig. 10, beyond the paper) --------------------------------------------------
def links(ctx) -> dict:
    usable, skipped = links_study.buildable(ctx.links, ctx.progress)
    rows = links_study.run(ctx.cfg, usable, jobs=ctx.jobs, progress=ctx.progress) if usable else []
    if rows:
        ctx.save(figures.links_study(rows), "fig10_links_study")
    return {"links_study": {"rows": rows, "enough_links": links_study.enough_links(rows) if rows else None,
                            "tolerance": links_study.TOLERANCE, "skipped": {str(k): v for k, v in skipped.items()}}}


def links_markdown(s: dict) -> list[str]:
    """The links study's section of report.md."""
    ls = s["links_study"]
    lines = ["## How many links? (beyond the paper)", "",
             "The same body wave (k_amp = 1, psi = 0) on chains of N links with the paper robot's head, fluke,",
             "total length and mass (the `init --like paper` rule: the 0.20 m tail cut into N - 2 equal",
             "segments; N = 2 joins tail and fluke), each with its own wave fit (`fig10_links_study.png`).", ""]
    rows = ls["rows"]
    if rows:
        lines += [links_study.answer(rows, ls["tolerance"]), "", *links_study.markdown_table(rows)]
    else:
        lines.append("No link count could be simulated.")
    if ls["skipped"]:
        first = next(iter(ls["skipped"].values()))
        lines += ["", f"Skipped N = {', '.join(ls['skipped'])}: {first}"]
    return lines


# --- the whole gait under the baseline's torques, and the Pareto front (Fig. 11) ----------------
def gait(ctx) -> dict:
    map_rows = ctx.data["ks1"]["map"].rows + ctx.data["ksmax"]["map"].rows
    sec = gait_study.run(ctx.cfg, ctx.ks_max, map_rows, ctx.out, ctx.size, ctx.jobs, ctx.progress)
    ctx.save(figures.pareto_front(map_rows, sec.pop("front_index"), study.reference_gaits(ctx.cfg),
                                  "the two speed maps: speed against cost of transport"), "fig11_pareto")
    return {"gait_study": sec}


def gait_markdown(s: dict) -> list[str]:
    return gait_study.markdown(s["gait_study"])


# --- added mass on against off (Fig. 12) ---------------------------------------------------------
def added_mass(ctx) -> dict:
    sec = added_mass_study.run(ctx.cfg, ctx.k1, ctx.psi, ctx.out, ctx.jobs, ctx.progress)
    rows = sec.pop("rows")
    ctx.save(figures.speed_map(rows, "steady", f"steady-cycle mean speed with added mass ($C_a$ = {sec['C_a']:g}), "
                               "$k_s$ = 1", optimum=sec["optimum"], reference=_ref("ks1_k_amp", "ks1_psi_deg")),
             "fig12_speed_map_added_mass")
    return {"added_mass": sec}


def added_mass_markdown(s: dict) -> list[str]:
    negative = ", ".join(f"{a:g} to {b:g}" for a, b in s["ks1_negative_psi_deg_steady"]) or "none"
    return added_mass_study.markdown(s["added_mass"], {"baseline": s["baseline"], "optimum": s["ks1_optimum"],
                                                       "negative": negative})


# --- the readings of the paper (docs/model.md §13) ------------------------------------------------
def readings(ctx) -> dict:
    rec = reconcile.run(ctx.cfg, os.path.join(ctx.out, "reconcile"), size=ctx.size, jobs=ctx.jobs,
                        progress=ctx.progress, argv=ctx.argv)
    return {"reconcile": {k: v for k, v in rec.items() if k != "paper"}}


def readings_markdown(s: dict) -> list[str]:
    return reconcile.markdown(s["reconcile"])


# --- turning: the baseline with a yaw joint at the peduncle (issue #20 item 4; Figs. 13-14) -------
def turning(ctx) -> dict:
    sec, figs = maneuver_study.run(ctx.cfg, ctx.size)
    for name, fig in figs.items():
        ctx.save(fig, name)
    return {"turning": sec}


def turning_markdown(s: dict) -> list[str]:
    return maneuver_study.markdown(s["turning"])
