"""Figures of spatial runs (docs/model.md §14.1: N's x forward, y up, z to starboard): the 3D track
from above and from the side, and the paths of several runs compared."""

from __future__ import annotations

from typing import Sequence

import numpy as np

from .. import style
from ..style import styled
from ._common import _axes, _axes_grid


def _views(axes, w: float = 6.4, h: float = 5.2):
    fig, (top, side) = _axes_grid(axes, 2, 1, w, h, sharex=True)
    return fig, top, side


def _label(top, side) -> None:
    top.set_ylabel("z (m, to starboard)")
    top.invert_yaxis()  # seen from above with y up: starboard (+z) below the track, as on a chart
    side.set_ylabel("y (m, up)")
    side.set_xlabel("x (m)")
    for ax in (top, side):
        ax.set_aspect("equal", adjustable="datalim")


@styled
def track_3d(res, title: str = "", *, axes=None, body: bool = True):
    """A spatial run's track: O1 and the fluke tip from above (x, z) and from the side (x, y), equal axes.

    Args:
        res: A spatial run (``rd.simulate`` of a configuration with ``robot.joint_axes``).
        title: The figure's title; default one naming the run's heading change and depth change.
        axes: Two axes (top view, side view) to draw on; default a new figure.
        body: Also draw the chain (nose, joints, fluke tip) at the run's last instant.

    Returns:
        The matplotlib Figure.

    Raises:
        ValueError: ``res`` is a planar run.
    """
    pos = res.positions
    if pos.shape[-1] != 3:
        raise ValueError("track_3d draws a spatial run (positions with x, y, z); use figures.tracks for a planar one")
    fig, top, side = _views(axes)
    names = list(res.point_names)
    n = res.tau.shape[1] + 1
    o1, tip = pos[:, names.index("O1")], pos[:, names.index(f"J{n}")]
    for ax, (a, b) in ((top, (0, 2)), (side, (0, 1))):
        ax.plot(o1[:, a], o1[:, b], lw=1.0, color=style.TRACK["head"], label="head centre O1")
        ax.plot(tip[:, a], tip[:, b], lw=0.6, color=style.TRACK["fluke"], label="fluke tip", alpha=0.8)
        if body:
            chain = pos[-1, [names.index(p) for p in ["nose", *(f"J{k}" for k in range(1, n + 1))]]]
            ax.plot(chain[:, a], chain[:, b], "-o", ms=2.5, lw=1.8, color="0.2", label="body at the end")
    _label(top, side)
    top.set_title("from above", fontsize="medium")
    side.set_title("from the side", fontsize="medium")
    side.legend(loc="upper center", bbox_to_anchor=(0.5, -0.3), ncol=3, frameon=False)
    s = res.summary
    fig.suptitle(title or (f"3D track over {res.t[-1] - res.t[0]:.3g} s: heading change "
                           f"{np.degrees(s['heading_change']):.3g} deg, depth change "
                           f"{sum(s['period_depth_change']):.3g} m (+: deeper)"))
    return fig


@styled
def paths_compared(runs: Sequence[tuple[str, object]], title: str = "", *, axes=None):
    """The head's path (O1) of several spatial runs from above and from the side, equal axes.

    Args:
        runs: ``(label, run)`` pairs.
        title: The figure's title.
        axes: Two axes (top view, side view) to draw on; default a new figure.

    Returns:
        The matplotlib Figure.
    """
    fig, top, side = _views(axes, 6.4, 6.0)
    for label, res in runs:
        o1 = res.point("O1")
        line, = top.plot(o1[:, 0], o1[:, 2], lw=1.2, label=label)
        side.plot(o1[:, 0], o1[:, 1], lw=1.2, color=line.get_color())
        for ax, b in ((top, 2), (side, 1)):
            ax.plot(o1[-1, 0], o1[-1, b], "o", ms=3, color=line.get_color())
    _label(top, side)
    top.set_title("from above", fontsize="medium")
    side.set_title("from the side", fontsize="medium")
    top.legend(loc="best", fontsize="small")
    if title:
        fig.suptitle(title)
    return fig


@styled
def turn_lines(ds, title: str = "", *, ax=None):
    """A spatial sweep's steady turns along a 1-D grid of any key: |radius| (body lengths, log) and the rate.

    Args:
        ds: The gridded results of a spatial robot's sweep (``gridded.to_dataset``), one dimension.
        title: The figure's title.
        ax: Two axes to draw on; default a new figure.

    Returns:
        The matplotlib Figure.

    Raises:
        ValueError: Not a 1-D grid, or no turn columns (a planar robot's sweep).
    """
    from ..style import key_label

    if len(ds.dims) != 1 or "turn_rate_deg_s" not in ds:
        raise ValueError("turn_lines draws a 1-D sweep of a spatial robot (its turn_* columns)")
    key = next(iter(ds.dims))
    fig, (a1, a2) = _axes_grid(ax, 2, 1, 6.4, 4.8, sharex=True)
    x = ds[key].values
    radius = ds["turn_radius_body_lengths"].values
    finite = np.isfinite(radius)
    a1.plot(x, np.where(finite, radius, np.nan), "o-", ms=3.5)  # the line breaks at a straight swim
    if finite.any():
        a1.set_yscale("log")
    a1.set_ylabel("turn radius (body lengths)")
    a2.plot(x, ds["turn_rate_deg_s"].values, "o-", ms=3.5, color=style.joint_color(2))
    a2.axhline(0.0, color="0.6", lw=0.8)
    a2.set_ylabel("turn rate (deg/s, +: to port)")
    a2.set_xlabel(key_label(key))
    a1.set_title(title or f"the steady turn against {key_label(key)} (straight: no radius drawn)")
    return fig


@styled
def maneuver_path(result, title: str = "", *, ax=None, t_max: float | None = None):
    """A maneuver's mass-centre path from above, coloured by time, with its one-period mean path.

    Args:
        result: ``rd.maneuver(...)``'s result.
        title: The figure's title; default one naming the heading change and the minimum radius.
        ax: The axes to draw on; default a new figure.
        t_max: Draw the samples up to this time (s); default all.

    Returns:
        The matplotlib Figure.
    """
    from matplotlib.collections import LineCollection

    fig, ax = _axes(ax, 6.4, 5.0)
    s, se = result["summary"], result["series"]
    keep = slice(None) if t_max is None else se["t_s"] <= t_max
    t, x, z = se["t_s"][keep], se["com_x_m"][keep], se["com_z_m"][keep]
    pts = np.column_stack([x, z]).reshape(-1, 1, 2)
    lines = LineCollection(np.concatenate([pts[:-1], pts[1:]], axis=1), array=0.5 * (t[1:] + t[:-1]),
                           cmap="viridis", lw=2.2, zorder=3)
    ax.add_collection(lines)
    ax.plot(se["mean_path_x_m"][keep], se["mean_path_z_m"][keep], lw=0.6, color="k", ls="--", zorder=4,
            label="one-period mean path")
    k = int(np.searchsorted(t, s["t_switch_s"]))
    ax.plot(x[k], z[k], "o", ms=5, color="tab:red", zorder=5, label=f"switch at {s['t_switch_s']:.3g} s")
    fig.colorbar(lines, ax=ax, label="t (s)")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("z (m, to starboard)")
    ax.invert_yaxis()
    ax.set_aspect("equal", adjustable="datalim")
    ax.autoscale_view()
    ax.legend(loc="best", fontsize="small")
    ax.set_title(title or (f"mass centre from above: {s['heading_change_final_deg']:+.0f} deg turned, minimum "
                           f"radius {s['min_radius_m']:.3g} m ({s['min_radius_body_lengths']:.3g} body lengths)"),
                 fontsize="medium")
    return fig


@styled
def maneuver_lines(result, title: str = "", *, ax=None):
    """A maneuver against time: the mean path's heading change and the head's, the speed, and the depth change.

    Args:
        result: ``rd.maneuver(...)``'s result.
        title: The figure's title.
        ax: Three axes to draw on; default a new figure.

    Returns:
        The matplotlib Figure.
    """
    fig, (a1, a2, a3) = _axes_grid(ax, 3, 1, 6.4, 6.4, sharex=True)
    s, se = result["summary"], result["series"]
    t = se["t_s"]
    a1.plot(t, se["heading_change_deg"], lw=1.4, label="mean path")
    a1.plot(t, se["head_heading_change_deg"], lw=0.7, alpha=0.8, label="head")
    for level in (90, 180):
        tt = s[f"time_to_{level}_deg_s"]
        if np.isfinite(tt):
            a1.axvline(s["t_switch_s"] + tt, color="0.6", lw=0.8, ls=":")
    a1.set_ylabel("heading change (deg, +: port)")
    a1.legend(loc="best", fontsize="small")
    a2.plot(t, se["path_speed_m_s"], lw=1.2, color=style.joint_color(2))
    a2.axhline(s["speed_before_m_s"], color="0.6", lw=0.8, ls="--")
    a2.set_ylabel("mean path speed (m/s)")
    a3.plot(t, se["depth_change_m"], lw=1.2, color=style.joint_color(3))
    a3.set_ylabel("depth change (m, +: deeper)")
    a3.set_xlabel("t (s)")
    for a in (a1, a2, a3):
        a.axvspan(s["t_switch_s"], s["t_switch_s"] + s["t_ramp_s"], color="0.85", lw=0)
    a1.set_title(title or "the maneuver against time (shaded: the ramp)", fontsize="medium")
    return fig
