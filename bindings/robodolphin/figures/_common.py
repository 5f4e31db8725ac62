"""What the figure modules share: axis labels, axes creation, the grid's cells, maps, legends."""

from __future__ import annotations

from collections import Counter
from typing import Sequence

import numpy as np

from .. import style
from ..point import NO_ORBIT
from ..style import key_label, new_figure

# Axis labels: the symbol, what it is, the unit.
U1 = r"$u_1$, forward speed $\dot x$ (m/s)"
U2 = r"$u_2$, lateral speed $\dot y$ (m/s)"
K_AMP = key_label("gait.k_amp")
PSI = key_label("gait.psi_deg")
OBJECTIVE_LABEL = {
    "steady": r"steady-cycle mean $\bar u_1$ (m/s)",
    "from-rest": r"mean $\bar u_1$ of the run from rest (m/s)",
}


def _axes(ax, w: float = 6.4, h: float = 3.8):
    """(figure, axes): the given axes and its figure, or a new figure with one axes."""
    if ax is not None:
        return ax.figure, ax
    fig = new_figure(w, h)
    return fig, fig.add_subplot(111)


def _axes_grid(ax, rows: int, cols: int = 1, w: float = 6.4, h: float = 3.8, **subplots):
    """(figure, axes list): the given axes and their figure, or a new figure with a rows x cols grid.

    ``subplots`` goes to ``Figure.subplots`` (``sharex=True``, ...).
    """
    if ax is not None:
        axes = list(ax)
        return axes[0].figure, axes
    fig = new_figure(w, h)
    return fig, list(np.ravel(fig.subplots(rows, cols, **subplots)))


def _edges(v: Sequence[float]) -> np.ndarray:
    """Cell edges for the grid values ``v``: each cell centred on its value, the edges halfway between
    neighbours, the outer edges half a step beyond the first and the last value (full-width edge cells)."""
    v = np.asarray(v, dtype=float)
    if v.size < 2:
        raise ValueError("cell edges need at least two grid values")
    mid = 0.5 * (v[1:] + v[:-1])
    return np.concatenate([[v[0] - (mid[0] - v[0])], mid, [v[-1] + (v[-1] - mid[-1])]])


def _renderer(fig):
    """A renderer for measuring text (the figure's own canvas, or an Agg one)."""
    get = getattr(fig.canvas, "get_renderer", None)
    if get is not None:
        return get()
    return fig._get_renderer()


def legend_below(ax, handles=None, *, loc: str = "upper center", x: float = 0.5, **kwargs):
    """A legend under the axes' x-axis label (outside the data, whatever the axes' size).

    The drop below the axes is measured on the axis's tick labels and label (so set the x label first);
    constrained layout then makes room for the legend.

    Args:
        ax: The axes.
        handles: The legend's handles; default the axes' labelled artists.
        loc: Which corner of the legend sits at the anchor.
        x: The anchor's horizontal position in axes fractions.
        **kwargs: Passed to ``Axes.legend`` (``ncol``, ``title``, ...).

    Returns:
        The legend.
    """
    from matplotlib.transforms import ScaledTranslation

    fig = ax.figure
    r = _renderer(fig)
    below = ax.get_window_extent(r).y0 - ax.xaxis.get_tightbbox(r).y0
    drop = max(below, 0.0) / fig.dpi + 0.06  # inches
    trans = ax.transAxes + ScaledTranslation(0.0, -drop, fig.dpi_scale_trans)
    kw = {"frameon": False, "borderaxespad": 0.0, **kwargs}
    if handles is not None:
        kw["handles"] = handles
    return ax.legend(loc=loc, bbox_to_anchor=(x, 0.0), bbox_transform=trans, **kw)


# What a row's status says about a grid point without a value (robodolphin.point's status column).
_WHY = {"failed": "no steady cycle found", "error": "the run failed"}


def color_map(ax, x, y, Z, label: str, statuses=None):
    """A map of ``Z`` (rows over ``y``, columns over ``x``) with full-width cells and its colour bar.

    The colours follow ``style.color_scale`` (sequential for one-signed values, diverging about 0
    with the zero contour for signed ones); the axes end at the outer cells' edges, half a step beyond
    the grid, so a marker at a grid value lies inside them.  Cells without a finite value are hatched
    and get a legend entry naming why (``statuses``: the rows' ``status``, one per cell, when known).

    Args:
        ax: The axes.
        x: The column values.
        y: The row values.
        Z: The values (len(y), len(x)).
        label: The colour bar's label.
        statuses: The cells' statuses (same shape as Z) to name the failed ones, or None.

    Returns:
        ``(mesh, scale)``: the QuadMesh and the ``style.ColorScale``.
    """
    from matplotlib.patches import Rectangle

    x, y, Z = np.asarray(x, dtype=float), np.asarray(y, dtype=float), np.asarray(Z, dtype=float)
    xe, ye = _edges(x), _edges(y)
    scale = style.color_scale(Z)
    mesh = ax.pcolormesh(xe, ye, np.ma.masked_invalid(Z), shading="flat", cmap=scale.cmap, norm=scale.norm,
                         rasterized=True)
    if scale.kind == "diverging":
        ax.contour(x, y, Z, levels=[0.0], colors="k", linewidths=0.8)
        ax.plot([], [], "k-", lw=0.8, label=r"$\bar u_1 = 0$" if "u_1" in label else "zero")
    ax.figure.colorbar(mesh, ax=ax, label=label)
    bad = np.argwhere(~np.isfinite(Z))
    if statuses is not None and len(bad):
        # Points without a periodic orbit are a result (docs/model.md §8.2): hatched apart, their own entry.
        st = np.asarray(statuses)
        orbitless = [(i, j) for i, j in bad if str(st[i, j]) == NO_ORBIT]
        for n, (i, j) in enumerate(orbitless):
            ax.add_patch(Rectangle((xe[j], ye[i]), xe[j + 1] - xe[j], ye[i + 1] - ye[i], fill=False,
                                   hatch=style.NO_ORBIT["hatch"], ec=style.NO_ORBIT["edge"], lw=0.0, zorder=2,
                                   label=(f"{style.NO_ORBIT['label']} ({len(orbitless)} "
                                          f"point{'s' * (len(orbitless) > 1)})") if n == 0 else None))
        bad = np.array([(i, j) for i, j in bad if str(st[i, j]) != NO_ORBIT], dtype=int).reshape(-1, 2)
    if len(bad):
        why = ""
        if statuses is not None:
            counts = Counter(str(np.asarray(statuses)[i, j]) or "?" for i, j in bad)
            why = ", ".join(f"{n} {_WHY.get(s, f'status {s}')}" if len(counts) > 1 else _WHY.get(s, f"status {s}")
                            for s, n in counts.most_common())
        for n, (i, j) in enumerate(bad):
            ax.add_patch(Rectangle((xe[j], ye[i]), xe[j + 1] - xe[j], ye[i + 1] - ye[i], fill=False,
                                   hatch=style.FAILED["hatch"], ec=style.FAILED["edge"], lw=0.0, zorder=2,
                                   label=(f"{style.FAILED['label']} ({len(bad)} point{'s' * (len(bad) > 1)}"
                                          + (f": {why})" if why else ")")) if n == 0 else None))
    ax.set_xlim(xe[0], xe[-1])
    ax.set_ylim(ye[0], ye[-1])
    ax.grid(False)
    return mesh, scale


def mark(ax, x: float, y: float, spec: dict, label: str | None = None, **kwargs):
    """A marker (``style.OPTIMUM``, ``style.START``) at (x, y), drawn whole even on the axes' edge."""
    return ax.plot([x], [y], ls="none", label=label, **{"clip_on": False, "zorder": 6, **spec, **kwargs})[0]
