"""The paper's figures: speed maps (Figs. 3, 8), speeds from rest (5), torques (7), the k_s study (9),
joint angles (4)."""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from .. import style
from ..style import styled
from ._common import K_AMP, OBJECTIVE_LABEL, PSI, U1, U2, _axes, _axes_grid, color_map, legend_below, mark



def _grid(rows: Sequence[dict], key: str):
    ks = sorted({r["k_amp"] for r in rows})
    ps = sorted({r["psi_deg"] for r in rows})
    Z = np.full((len(ks), len(ps)), np.nan)
    status = np.full((len(ks), len(ps)), "", dtype=object)
    for r in rows:
        i, j = ks.index(r["k_amp"]), ps.index(r["psi_deg"])
        Z[i, j] = r[key]
        status[i, j] = str(r.get("status", ""))
    return ks, ps, Z, status


@styled
def speed_map(rows: Sequence[dict], objective: str = "steady", title: str = "", *, ax=None,
              optimum: dict | None = None, reference: dict | None = None):
    """Mean forward speed over the (k_amp, psi) grid (paper Figs. 3 and 8).

    Each cell is centred on its grid point (the edge cells full width, ``color_map``); signed speeds
    on a diverging scale about 0 with the zero contour, one-signed ones on a sequential scale; grid
    points without a speed hatched and named in the legend, which sits under the map.

    Args:
        rows: Sweep rows (``sweep.run_sweep``), each with ``k_amp``, ``psi_deg`` and the speeds.
        objective: Which speed is drawn: ``steady`` or ``from-rest``.
        title: The axes' title.
        ax: The axes to draw on; default a new figure.
        optimum: ``{"k_amp", "psi_deg", "speed"}``, the refined optimum the report states, starred;
            default the grid's best point.
        reference: ``{"k_amp", "psi_deg", "label"}`` (e.g. the paper's optimum), drawn as an open
            diamond; its optional ``negative_psi`` (lo, hi) as a bar at ``k_amp`` (where the
            paper's speed is negative).

    Returns:
        The matplotlib Figure (the one of ``ax`` when given).
    """
    key = "steady_speed" if objective == "steady" else "mean_speed_from_rest"
    ks, ps, Z, status = _grid(rows, key)
    fig, ax_ = _axes(ax, 6.4, 4.6)
    label = OBJECTIVE_LABEL.get(objective, f"{objective} mean speed (m/s)")
    if len(ks) > 1 and len(ps) > 1:
        color_map(ax_, ps, ks, Z, label, status)
        if optimum is not None:
            mark(ax_, optimum["psi_deg"], optimum["k_amp"], style.OPTIMUM,
                 rf"optimum: $k_{{amp}}$ = {optimum['k_amp']:.3g}, $\psi$ = {optimum['psi_deg']:.3g}°"
                 + (f", {optimum['speed']:.3f} m/s" if optimum.get("speed") is not None else ""))
        elif np.any(np.isfinite(Z)):
            i, j = np.unravel_index(np.nanargmax(Z), Z.shape)
            mark(ax_, ps[j], ks[i], style.OPTIMUM,
                 rf"grid best: $k_{{amp}}$ = {ks[i]:.3g}, $\psi$ = {ps[j]:.3g}°, {Z[i, j]:.3f} m/s")
        if reference is not None:
            mark(ax_, reference["psi_deg"], reference["k_amp"], style.REFERENCE_GAIT,
                 style.math_label(reference.get("label", "reference")))
            if reference.get("negative_psi") is not None:  # (lo, hi) at k_amp: where the paper has u1 < 0
                lo, hi = reference["negative_psi"]
                ax_.plot([lo, hi], [reference["k_amp"]] * 2, "-", color=style.PAPER_COLOR, lw=5, clip_on=False,
                         solid_capstyle="butt", zorder=4,
                         label=rf"paper: $\bar u_1 < 0$ for $\psi$ in ({lo:g}°, {hi:g}°)")
        ax_.set_ylabel(K_AMP)
        ax_.set_xlabel(PSI)
        legend_below(ax_, ncol=2)
    else:
        x = ps if len(ps) > 1 else ks
        ax_.plot(x, Z.ravel(), "o-")
        ax_.set_ylabel(label)
        ax_.set_xlabel(PSI if len(ps) > 1 or len(ks) == 1 else K_AMP)
    ax_.set_title(title or label)
    return fig


@styled
def speeds_over_time(res, title: str = "", *, ax=None, steady_speed: float | None = None,
                     paper_speed: float | None = None):
    """u1 and u2 of the head over the run from rest (paper Fig. 5).

    The period means are dots at the middle of each period.

    Args:
        res: The run (``SimulationResult``).
        title: The figure's title.
        ax: A pair of axes (u1, u2) to draw on; default a new figure.
        steady_speed: The steady cycle's mean speed (m/s), drawn as a reference line.
        paper_speed: The paper's speed (m/s), drawn as a reference line.

    Returns:
        The matplotlib Figure (the one of ``ax`` when given).
    """
    fig, (ax1, ax2) = _axes_grid(ax, 2, 1, 6.4, 4.4, sharex=True)
    ax1.plot(res.t, res.u[:, 0], lw=0.7, color=style.joint_color(0), label=r"$u_1(t)$")
    pm = np.asarray(res.summary["period_mean_speed"])
    T = res.summary["period"]
    ax1.plot(T * (np.arange(len(pm)) + 0.5), pm, "o", color="k", ms=2.2, label="mean over each period")
    if steady_speed is not None and math.isfinite(steady_speed):
        ax1.axhline(steady_speed, color=style.REFERENCE, ls="--", lw=1.0,
                    label=f"steady-cycle mean {steady_speed:.3f} m/s")
    if paper_speed is not None:
        ax1.axhline(paper_speed, color=style.PAPER_COLOR, ls=":", lw=1.4, label=f"paper: {paper_speed:g} m/s")
    ax1.set_ylabel(U1)
    ax1.set_title(title or "head speeds from rest")
    ax2.plot(res.t, res.u[:, 1], lw=0.7, color=style.joint_color(1))
    ax2.set_ylabel(U2)
    ax2.set_xlabel("t (s)")
    ax2.set_xlim(res.t[0], res.t[-1])
    legend_below(ax2, ax1.get_legend_handles_labels()[0], ncol=2)  # under the data, not over it
    return fig


def _same(a, b) -> bool:
    """Two (t, tau) curves that coincide (the torques; the times are each curve's own)."""
    xa, xb = a[1], b[1]
    return np.shape(xa) == np.shape(xb) and np.allclose(xa, xb, rtol=1e-6, atol=1e-9)


@styled
def torques_over_period(curves: dict, title: str = "", *, ax=None, reference: dict | None = None):
    """Joint torques over one steady period, for several gaits (paper Fig. 7).

    Colours are the joints, line styles the gaits; gaits whose curves coincide are drawn once
    under a joined label.

    Args:
        curves: Label -> ``(t, tau)``, with ``tau`` (S, N-1) in N m.
        title: The axes' title.
        ax: The axes to draw on; default a new figure.
        reference: Label -> amplitudes (N m), drawn as ± ticks at the period's end.

    Returns:
        The matplotlib Figure (the one of ``ax`` when given).
    """
    from matplotlib.lines import Line2D

    merged: list[tuple[list[str], tuple]] = []
    for label, curve in curves.items():
        for labels, c in merged:
            if _same(c, curve):
                labels.append(label)
                break
        else:
            merged.append(([label], curve))
    fig, ax_ = _axes(ax)
    styles = ["-", "--", ":", "-."]
    joints = 0
    period = 0.0
    for c, (labels, (t, tau)) in enumerate(merged):
        tt = np.asarray(t) - t[0]
        period = max(period, float(tt[-1]))
        joints = max(joints, tau.shape[1])
        for k in range(tau.shape[1]):
            ax_.plot(tt, tau[:, k], styles[c % len(styles)], color=style.joint_color(k), lw=1.3)
    handles = [Line2D([], [], color=style.joint_color(k), lw=2.0, label=rf"joint {k + 1}: $\tau_{{{k + 1}}}$")
               for k in range(joints)]  # joint k's torque (docs/command-line.md: the one numbering)
    gait_handles = [Line2D([], [], color="0.2", ls=styles[c % len(styles)], lw=1.3,
                           label=" = ".join(style.math_label(lab) for lab in labels))
                    for c, (labels, _) in enumerate(merged) if any(labels)]
    marks = ("_", "x", "+", "1")
    for j, (label, amps) in enumerate((reference or {}).items()):
        x = period * (1.03 + 0.03 * j)
        mk = marks[j % len(marks)]
        for k, a in enumerate(amps):
            ax_.plot([x, x], [a, -a], mk, color=style.joint_color(k), ms=8, mew=2.0, clip_on=False)
        gait_handles.append(Line2D([], [], color="0.2", marker=mk, ls="none", ms=8, mew=2.0,
                                   label=f"{style.math_label(label)}: ± amplitude"))
    ax_.axhline(0.0, color="0.6", lw=0.6)
    ax_.set_xlim(0.0, period * (1.0 + 0.05 * bool(reference) + 0.03 * len(reference or ())))
    ax_.set_xlabel("t within the steady period (s)")
    ax_.set_ylabel(r"joint torque $\tau_k$ (N m)")
    # Both legends under the axes: the curves fill the period, peaks included.
    leg = legend_below(ax_, handles, loc="upper left", x=0.0, ncol=max(1, min(joints, 4)), title="joint")
    if gait_handles:
        ax_.add_artist(leg)
        legend_below(ax_, gait_handles, loc="upper right", x=1.0, title="gait")
    ax_.set_title(title or "joint torques over one steady period")
    return fig


@styled
def ks_curve(rows: Sequence[dict], *, ax=None, title: str = ""):
    """Optimized speed against k_s beside amplitude scaling alone (paper Fig. 9).

    Args:
        rows: The rows of ``study.ks_study``.
        ax: The axes to draw on; default a new figure.
        title: The axes' title.

    Returns:
        The matplotlib Figure (the one of ``ax`` when given).
    """
    fig, ax_ = _axes(ax)
    ks = [r["k_s"] for r in rows]
    ax_.plot(ks, [r["optimized_speed"] for r in rows], "o-", label=r"optimized ($k_{amp}$, $\psi$)")
    ax_.plot(ks, [r["scaling_only_speed"] for r in rows], "s--",
             label=r"amplitude scaling only ($k_{amp} = k_s$, $\psi$ = 0)")
    ax_.set_xlabel(r"$k_s$, bound on the fluke amplitude factor")
    ax_.set_ylabel(OBJECTIVE_LABEL["steady"])
    ax_.legend(loc="best")
    ax_.set_title(title or r"speed against the amplitude bound $k_s$")
    return fig


@styled
def joint_angles(gait, modified=None, *, ax=None):
    """theta_2..theta_N (deg) over one period (the paper's Fig. 4).

    Fitted samples (if attached to the gait) are drawn as dots.

    Args:
        gait: The fitted gait (``FourierGait``).
        modified: A modified gait whose fluke profile is drawn dashed beside the original.
        ax: The axes to draw on; default a new figure.

    Returns:
        The matplotlib Figure (the one of ``ax`` when given).
    """
    T = gait.period
    t = np.linspace(0.0, T, 601)
    th = np.degrees(gait.theta(t))
    fig, ax_ = _axes(ax)
    colors = [style.joint_color(i) for i in range(gait.n_joints)]
    for j, jn in enumerate(gait.joints):
        lab = f"joint {j + 1}: $\\theta_{{{jn}}}$" + (" (fluke)" if j == gait.n_joints - 1 else "")
        ax_.plot(t, th[:, j], color=colors[j], lw=1.6, label=lab)
        if gait.samples is not None:
            ax_.plot(gait.samples.t, np.degrees(gait.samples.theta[:, j]), ".", color=colors[j], ms=3)
    if modified is not None:
        if getattr(modified, "n_joints", None) != gait.n_joints:
            raise ValueError("modified must be a FourierGait with the same joints")
        tm = np.linspace(0.0, modified.period, 601)
        ax_.plot(tm, np.degrees(modified.theta(tm)[:, -1]), "--", color=colors[-1], lw=1.6,
                 label=f"$\\theta'_{{{gait.joints[-1]}}}$ (modified fluke)")
    if gait.samples is not None:
        ax_.plot([], [], ".", color="0.3", ms=4, label="fitted samples")
    ax_.axhline(0.0, color="0.6", lw=0.6)
    ax_.set_xlim(0.0, T)
    ax_.set_xlabel("t (s)")
    ax_.set_ylabel(r"relative joint angle $\theta_i$ (deg)")
    ax_.set_title(f"Joint angles over one period (f = {gait.frequency:.3g} Hz)")
    ax_.legend(loc="best")
    return fig
