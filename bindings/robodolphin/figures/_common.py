"""What the figure modules share: axis labels, axes creation, the grid's cell edges."""

from __future__ import annotations

from typing import Sequence

import numpy as np

from ..style import new_figure

# Axis labels: the symbol, what it is, the unit.
U1 = r"$u_1$, forward speed $\dot x$ (m/s)"
U2 = r"$u_2$, lateral speed $\dot y$ (m/s)"
K_AMP = r"$k_{amp}$, fluke amplitude factor"
PSI = r"$\psi$, fluke phase advance (deg)"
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


def _edges(v: Sequence[float]) -> np.ndarray:
    """Cell edges for centres ``v`` clipped to [v[0], v[-1]]: the map ends where the grid ends."""
    v = np.asarray(v, dtype=float)
    mid = 0.5 * (v[1:] + v[:-1])
    return np.concatenate([[v[0]], mid, [v[-1]]])
