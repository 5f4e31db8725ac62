"""The limit cycle: its phase portrait (what ``robodolphin simulate --out`` draws as phase_portrait.png)."""

from __future__ import annotations

import numpy as np

from .. import style
from ..style import styled
from ._common import U1, U2, _axes_grid, legend_below

# How far beyond the cycle each plane reaches, as a fraction of the cycle's extent: the cycle fills
# the plane, and the approach from rest enters from outside it.
MARGIN = 0.6


def _frame(ax, x, y):
    for a, v, setter in ((0, x, ax.set_xlim), (1, y, ax.set_ylim)):
        lo, hi = float(np.min(v)), float(np.max(v))
        pad = MARGIN * (hi - lo) or 0.05 * max(abs(lo), 1e-9)
        setter(lo - pad, hi + pad)


@styled
def phase_portrait(cycle, approach=None, title: str = "", *, ax=None):
    """The steady cycle in two phase planes: the head's pitch against its rate, and u1 against u2.

    The head's pitch ``theta_1`` and its rate ``u_3`` (deg, deg/s) and the head's speeds ``u_1``,
    ``u_2`` (m/s) over the limit cycle, with its start (gait phase 0, where the shooting solver's
    section lies) marked; the run from rest is drawn faint, approaching the cycle.  Each plane is
    framed on the cycle (the approach enters from outside the frame).

    Args:
        cycle: At least one period on the steady cycle (``study.study_point(...)["cycle"]``).
        approach: The run from rest (``study.study_point(...)["result"]``), or None.
        title: The figure's title.
        ax: A pair of axes (pitch plane, speed plane) to draw on; default a new figure.

    Returns:
        The matplotlib Figure (the one of ``ax`` when given).
    """
    fig, (a1, a2) = _axes_grid(ax, 1, 2, 6.4, 3.4)
    q, u = np.asarray(cycle.q), np.asarray(cycle.u)
    pitch, rate = np.degrees(q[:, 2]), np.degrees(u[:, 2])
    color = style.joint_color(0)
    if approach is not None:
        qa, ua = np.asarray(approach.q), np.asarray(approach.u)
        a1.plot(np.degrees(qa[:, 2]), np.degrees(ua[:, 2]), color="0.6", lw=0.4, alpha=0.6,
                label=f"run from rest ({approach.t[-1] - approach.t[0]:.3g} s), approaching the cycle")
        a2.plot(ua[:, 0], ua[:, 1], color="0.6", lw=0.4, alpha=0.6)
    a1.plot(pitch, rate, color=color, lw=1.6, label="steady cycle")
    a1.plot(pitch[0], rate[0], "o", color="k", ms=4, zorder=5, label="gait phase 0 (the shooting section)")
    a2.plot(u[:, 0], u[:, 1], color=color, lw=1.6)
    a2.plot(u[0, 0], u[0, 1], "o", color="k", ms=4, zorder=5)
    n = len(pitch)
    for a, x, y in ((a1, pitch, rate), (a2, u[:, 0], u[:, 1])):  # the direction of travel
        i = n // 8
        a.annotate("", xy=(x[i + 1], y[i + 1]), xytext=(x[i], y[i]),
                   arrowprops={"arrowstyle": "-|>", "color": color, "lw": 1.6, "mutation_scale": 14})
    _frame(a1, pitch, rate)
    _frame(a2, u[:, 0], u[:, 1])
    a1.set_xlabel(r"head pitch $\theta_1$ (deg)")
    a1.set_ylabel(r"pitch rate $\dot\theta_1 = u_3$ (deg/s)")
    a2.set_xlabel(U1)
    a2.set_ylabel(U2)
    a1.set_title("head pitch")
    a2.set_title("head speeds")
    handles = a1.get_legend_handles_labels()[0]
    if ax is None:  # the figure is this one's: one legend under both planes
        fig.legend(handles=handles, loc="outside lower center", ncol=2, frameon=False)
    else:
        legend_below(a1, handles, loc="upper left", x=0.0)
    if title:
        fig.suptitle(title)
    return fig
