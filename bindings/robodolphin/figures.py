"""Figures of the study (the paper's Figs. 3-9).

Each function draws on ``ax`` when given (so a notebook can place and restyle
it) or on a new figure, and returns the matplotlib ``Figure``; saving is the
caller's (:func:`save`).  No pyplot: figures use the Agg canvas, so the global
backend is left alone.
"""

from __future__ import annotations

import os
from typing import Sequence

import numpy as np


def new_figure(w: float = 7.0, h: float = 4.2):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(w, h), dpi=110)
    FigureCanvasAgg(fig)
    return fig


def _axes(ax, w: float = 7.0, h: float = 4.2):
    """(figure, axes): the given axes and its figure, or a new figure with one axes."""
    if ax is not None:
        return ax.figure, ax
    fig = new_figure(w, h)
    return fig, fig.add_subplot(111)


def _finish(fig, own: bool):
    if own:
        fig.tight_layout()
    return fig


def save(fig, path: str | os.PathLike) -> str:
    """Write ``fig`` to ``path`` (the format from its extension) and return the path."""
    path = os.fspath(path)
    fig.savefig(path)
    return path


def speed_map(rows: Sequence[dict], objective: str = "steady", title: str = "", *, ax=None):
    """Mean speed over the (k_amp, psi) grid (paper Figs. 3 and 8)."""
    key = "steady_speed" if objective == "steady" else "mean_speed_from_rest"
    ks = sorted({r["k_amp"] for r in rows})
    ps = sorted({r["psi_deg"] for r in rows})
    Z = np.full((len(ks), len(ps)), np.nan)
    for r in rows:
        Z[ks.index(r["k_amp"]), ps.index(r["psi_deg"])] = r[key]
    fig, ax_ = _axes(ax)
    if len(ks) > 1 and len(ps) > 1:
        lim = np.nanmax(np.abs(Z)) if np.any(np.isfinite(Z)) else 1.0
        m = ax_.pcolormesh(ps, ks, Z, shading="nearest", cmap="RdBu_r", vmin=-lim, vmax=lim)
        if np.nanmin(Z) < 0 < np.nanmax(Z):
            ax_.contour(ps, ks, Z, levels=[0.0], colors="k", linewidths=0.8)
        fig.colorbar(m, ax=ax_, label=f"{objective} mean speed (m/s)")
        i, j = np.unravel_index(np.nanargmax(Z), Z.shape)
        ax_.plot(ps[j], ks[i], "k*", ms=10, label=f"best: k_amp={ks[i]:.3g}, psi={ps[j]:.3g} deg")
        ax_.legend(loc="upper right", fontsize=8)
        ax_.set_ylabel("k_amp")
    else:
        x = ps if len(ps) > 1 else ks
        ax_.plot(x, Z.ravel(), "o-")
        ax_.set_ylabel(f"{objective} mean speed (m/s)")
    ax_.set_xlabel("psi (deg)")
    ax_.set_title(title or f"mean forward speed ({objective})")
    return _finish(fig, ax is None)


def speeds_over_time(res, title: str = "", *, ax=None):
    """u1 and u2 of the head over the run from rest (paper Fig. 5); ``ax``: a pair of axes."""
    if ax is None:
        fig = new_figure(7.0, 4.6)
        ax1, ax2 = fig.add_subplot(211), fig.add_subplot(212)
    else:
        ax1, ax2 = ax
        fig = ax1.figure
    ax1.plot(res.t, res.u[:, 0], lw=0.8)
    pm = res.summary["period_mean_speed"]
    T = res.summary["period"]
    ax1.step(T * np.arange(1, len(pm) + 1), pm, where="pre", color="C3", lw=1.2, label="period mean")
    ax1.set_ylabel("u1 (m/s)")
    ax1.legend(fontsize=8)
    ax1.set_title(title or "head speeds from rest")
    ax2.plot(res.t, res.u[:, 1], lw=0.8, color="C1")
    ax2.set_ylabel("u2 (m/s)")
    ax2.set_xlabel("t (s)")
    return _finish(fig, ax is None)


def tracks(res, links: int | None = None, title: str = "", *, ax=None):
    """Tracks of O1 (head mass centre) and O4/H_N (fluke quarter chord) (paper Fig. 6)."""
    links = links or res.summary["links"]
    fig, ax_ = _axes(ax, 7.0, 3.6)
    o1 = res.point("O1")
    hn = res.point(f"H{links}")
    ax_.plot(o1[:, 0], o1[:, 1], lw=0.8, label="O1 (head)")
    ax_.plot(hn[:, 0], hn[:, 1], lw=0.6, label=f"H{links} (fluke)")
    ax_.set_xlabel("x (m)")
    ax_.set_ylabel("y (m)")
    ax_.legend(fontsize=8)
    ax_.set_title(title or "tracks")
    return _finish(fig, ax is None)


def torques_over_period(curves: dict, title: str = "", *, ax=None):
    """Joint torques over one steady period, several gaits (paper Fig. 7).

    curves: label -> (t, tau (S, N-1)).
    """
    fig, ax_ = _axes(ax)
    styles = ["-", "--", ":"]
    for c, (label, (t, tau)) in enumerate(curves.items()):
        tt = np.asarray(t) - t[0]
        for k in range(tau.shape[1]):
            ax_.plot(tt, tau[:, k], styles[c % 3], color=f"C{k}", lw=1.0, label=f"tau{k + 1} {label}")
    ax_.set_xlabel("t within the period (s)")
    ax_.set_ylabel("joint torque (N m)")
    ax_.legend(fontsize=7, ncol=2)
    ax_.set_title(title or "joint torques over one steady period")
    return _finish(fig, ax is None)


def ks_curve(rows: Sequence[dict], *, ax=None):
    """Optimized speed against k_s beside amplitude scaling alone (paper Fig. 9)."""
    fig, ax_ = _axes(ax)
    ks = [r["k_s"] for r in rows]
    ax_.plot(ks, [r["optimized_speed"] for r in rows], "o-", label="optimized (k_amp, psi)")
    ax_.plot(ks, [r["scaling_only_speed"] for r in rows], "s--",
             label="amplitude scaling only (k_amp = k_s, psi = 0)")
    ax_.set_xlabel("k_s")
    ax_.set_ylabel("steady mean speed (m/s)")
    ax_.legend(fontsize=8)
    ax_.set_title("speed against the amplitude bound k_s")
    return _finish(fig, ax is None)


def joint_angles(gait, modified=None, *, ax=None):
    """theta_2..theta_N (deg) over one period (the paper's Fig. 4).

    Fitted samples (if attached) are drawn as dots; ``modified``'s fluke
    profile is drawn dashed beside the original.
    """
    T = gait.period
    t = np.linspace(0.0, T, 601)
    th = np.degrees(gait.theta(t))
    fig, ax_ = _axes(ax)
    colors = [f"C{i}" for i in range(gait.n_joints)]
    for j, jn in enumerate(gait.joints):
        lab = f"$\\theta_{{{jn}}}$" + (" (fluke)" if j == gait.n_joints - 1 else "")
        ax_.plot(t, th[:, j], color=colors[j], lw=1.6, label=lab)
        if gait.samples is not None:
            ax_.plot(gait.samples.t, np.degrees(gait.samples.theta[:, j]), ".", color=colors[j], ms=3)
    if modified is not None:
        if getattr(modified, "n_joints", None) != gait.n_joints:
            raise ValueError("modified must be a FourierGait with the same joints")
        tm = np.linspace(0.0, modified.period, 601)
        ax_.plot(tm, np.degrees(modified.theta(tm)[:, -1]), "--", color=colors[-1], lw=1.6,
                 label=f"$\\theta'_{{{gait.joints[-1]}}}$ (modified fluke)")
    ax_.axhline(0.0, color="0.6", lw=0.6)
    ax_.set_xlim(0.0, T)
    ax_.set_xlabel("t (s)")
    ax_.set_ylabel("joint angle (deg)")
    ax_.set_title(f"Joint angles over one period (f = {gait.frequency:.3g} Hz)")
    ax_.grid(True, alpha=0.3)
    ax_.legend(loc="best", fontsize=8)
    return _finish(fig, ax is None)


def links_study(rows: Sequence[dict], tolerance: float = 0.02, *, ax=None):
    """The links study against N (robodolphin.links_study): steady speed with the band of
    +-``tolerance`` around the longest chain's, cost of transport and mean power, torque
    amplitudes, wave-fit residual.  ``ax``: four axes (the figure's 2 x 2 by default)."""
    if ax is None:
        fig = new_figure(9.0, 6.4)
        axes = [fig.add_subplot(2, 2, k) for k in range(1, 5)]
    else:
        axes = list(ax)
        fig = axes[0].figure
    n = [r["links"] for r in rows]
    a1, a2, a3, a4 = axes
    v = [r["steady_speed"] for r in rows]
    ref = v[-1]
    if np.isfinite(ref):
        a1.axhspan(ref * (1 - tolerance), ref * (1 + tolerance), color="0.85",
                   label=f"within {tolerance:.0%} of N = {n[-1]}")
    a1.plot(n, v, "o-", label="steady")
    a1.plot(n, [r["mean_speed_from_rest"] for r in rows], "s--", ms=4, label="mean from rest")
    a1.set_ylabel("speed (m/s)")
    a1.legend(fontsize=7)
    a1.set_title("speed")
    a2.plot(n, [r["cost_of_transport"] for r in rows], "o-", color="C2", label="cost of transport")
    a2.set_ylabel("cost of transport")
    twin = a2.twinx()
    twin.plot(n, [r["mean_power_w"] for r in rows], "s--", ms=4, color="C3", label="mean power")
    twin.set_ylabel("mean joint power (W)")
    a2.legend(handles=a2.get_lines() + twin.get_lines(), fontsize=7, loc="center right")
    a2.set_title("power")
    a3.plot(n, [r["tau1_amplitude"] for r in rows], "o-", label="tau1 (root joint)")
    a3.plot(n, [r["fluke_joint_torque_amplitude"] for r in rows], "s--", ms=4, label="tau(N-1) (fluke joint)")
    a3.set_ylabel("torque amplitude (N m)")
    a3.legend(fontsize=7)
    a3.set_title("joint torques")
    a4.semilogy(n, [max(r["wave_fit_residual_m"] * 1e3, 1e-9) for r in rows], "o-", color="C4")
    a4.set_ylabel("tail: largest wave-to-chain distance (mm)")
    a4.set_title("wave fit")
    for a in axes:
        a.set_xlabel("links N")
        a.set_xticks(n)
        a.grid(True, alpha=0.3)
    return _finish(fig, ax is None)
