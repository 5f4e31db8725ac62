"""Figures of the study (the paper's Figs. 3-9), drawn with matplotlib's Agg canvas."""

from __future__ import annotations

from typing import Sequence

import numpy as np


def _figure(w=7.0, h=4.2):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(w, h), dpi=110)
    FigureCanvasAgg(fig)
    return fig


def speed_map(rows: Sequence[dict], path: str, objective: str = "steady", title: str = "") -> str:
    """Mean speed over the (k_amp, psi) grid (paper Figs. 3 and 8)."""
    key = "steady_speed" if objective == "steady" else "mean_speed_from_rest"
    ks = sorted({r["k_amp"] for r in rows})
    ps = sorted({r["psi_deg"] for r in rows})
    Z = np.full((len(ks), len(ps)), np.nan)
    for r in rows:
        Z[ks.index(r["k_amp"]), ps.index(r["psi_deg"])] = r[key]
    fig = _figure()
    ax = fig.add_subplot(111)
    if len(ks) > 1 and len(ps) > 1:
        lim = np.nanmax(np.abs(Z)) if np.any(np.isfinite(Z)) else 1.0
        m = ax.pcolormesh(ps, ks, Z, shading="nearest", cmap="RdBu_r", vmin=-lim, vmax=lim)
        if np.nanmin(Z) < 0 < np.nanmax(Z):
            ax.contour(ps, ks, Z, levels=[0.0], colors="k", linewidths=0.8)
        fig.colorbar(m, ax=ax, label=f"{objective} mean speed (m/s)")
        i, j = np.unravel_index(np.nanargmax(Z), Z.shape)
        ax.plot(ps[j], ks[i], "k*", ms=10, label=f"best: k_amp={ks[i]:.3g}, psi={ps[j]:.3g} deg")
        ax.legend(loc="upper right", fontsize=8)
        ax.set_ylabel("k_amp")
    else:
        x = ps if len(ps) > 1 else ks
        ax.plot(x, Z.ravel(), "o-")
        ax.set_ylabel(f"{objective} mean speed (m/s)")
    ax.set_xlabel("psi (deg)")
    ax.set_title(title or f"mean forward speed ({objective})")
    fig.tight_layout()
    fig.savefig(path)
    return path


def speeds_over_time(res, path: str, title: str = "") -> str:
    """u1 and u2 of the head over the run from rest (paper Fig. 5)."""
    fig = _figure(7.0, 4.6)
    ax = fig.add_subplot(211)
    ax.plot(res.t, res.u[:, 0], lw=0.8)
    pm = res.summary["period_mean_speed"]
    T = res.summary["period"]
    ax.step(T * np.arange(1, len(pm) + 1), pm, where="pre", color="C3", lw=1.2, label="period mean")
    ax.set_ylabel("u1 (m/s)")
    ax.legend(fontsize=8)
    ax.set_title(title or "head speeds from rest")
    ax2 = fig.add_subplot(212)
    ax2.plot(res.t, res.u[:, 1], lw=0.8, color="C1")
    ax2.set_ylabel("u2 (m/s)")
    ax2.set_xlabel("t (s)")
    fig.tight_layout()
    fig.savefig(path)
    return path


def tracks(res, path: str, links: int, title: str = "") -> str:
    """Tracks of O1 (head mass centre) and O4/H_N (fluke quarter chord) (paper Fig. 6)."""
    fig = _figure(7.0, 3.6)
    ax = fig.add_subplot(111)
    o1 = res.point("O1")
    hn = res.point(f"H{links}")
    ax.plot(o1[:, 0], o1[:, 1], lw=0.8, label="O1 (head)")
    ax.plot(hn[:, 0], hn[:, 1], lw=0.6, label=f"H{links} (fluke)")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.legend(fontsize=8)
    ax.set_title(title or "tracks")
    fig.tight_layout()
    fig.savefig(path)
    return path


def torques_over_period(curves: dict, path: str, title: str = "") -> str:
    """Joint torques over one steady period, several gaits (paper Fig. 7).

    curves: label -> (t, tau (S, N-1)).
    """
    fig = _figure(7.0, 4.2)
    ax = fig.add_subplot(111)
    styles = ["-", "--", ":"]
    for c, (label, (t, tau)) in enumerate(curves.items()):
        tt = np.asarray(t) - t[0]
        for k in range(tau.shape[1]):
            ax.plot(tt, tau[:, k], styles[c % 3], color=f"C{k}", lw=1.0, label=f"tau{k + 1} {label}")
    ax.set_xlabel("t within the period (s)")
    ax.set_ylabel("joint torque (N m)")
    ax.legend(fontsize=7, ncol=2)
    ax.set_title(title or "joint torques over one steady period")
    fig.tight_layout()
    fig.savefig(path)
    return path


def ks_curve(rows: Sequence[dict], path: str) -> str:
    """Optimized speed against k_s beside amplitude scaling alone (paper Fig. 9)."""
    fig = _figure()
    ax = fig.add_subplot(111)
    ks = [r["k_s"] for r in rows]
    ax.plot(ks, [r["optimized_speed"] for r in rows], "o-", label="optimized (k_amp, psi)")
    ax.plot(ks, [r["scaling_only_speed"] for r in rows], "s--", label="amplitude scaling only (k_amp = k_s, psi = 0)")
    ax.set_xlabel("k_s")
    ax.set_ylabel("steady mean speed (m/s)")
    ax.legend(fontsize=8)
    ax.set_title("speed against the amplitude bound k_s")
    fig.tight_layout()
    fig.savefig(path)
    return path


def joint_angles(gait, path: str, modified=None) -> str:
    from .gait import plot_joint_angles

    return plot_joint_angles(gait, path, modified=modified)
