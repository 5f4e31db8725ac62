"""Figures of the studies beyond the paper: the links study, grids over any keys, the Pareto front."""

from __future__ import annotations

import re
from typing import Sequence

import numpy as np

from .. import style
from ..style import key_label, new_figure, styled
from ._common import OBJECTIVE_LABEL, _axes, _axes_grid, _edges, color_map, legend_below, mark

# Each objective's own output: the variable its figures draw.
OBJECTIVE_VAR = {"steady": "steady_speed", "from-rest": "mean_speed_from_rest",
                 "cost-of-transport": "cost_of_transport", "speed-per-power": "speed_per_power"}
OUTPUT_LABEL = {
    **OBJECTIVE_LABEL,
    "steady_speed": OBJECTIVE_LABEL["steady"],
    "mean_speed_from_rest": OBJECTIVE_LABEL["from-rest"],
    "cost_of_transport": "cost of transport $P / (m g \\bar u_1)$",
    "mean_power_w": "mean joint power (W)",
    "speed_per_power": "steady speed per joint power (m/s per W)",
}


# The variables where smaller is better (the grid's best point is the smallest).
_SMALLER_IS_BETTER = ("cost_of_transport",)


def _grid_best(Z, var: str):
    return np.unravel_index(np.nanargmin(Z) if var in _SMALLER_IS_BETTER else np.nanargmax(Z), Z.shape)


@styled
def grid_map(ds, var: str = "steady_speed", title: str = "", *, ax=None, optimum: dict | None = None):
    """A variable over a 2-D grid of any two keys.

    Each cell is centred on its grid point (the edge cells full width); signed values on a diverging
    scale about 0 with the zero contour, one-signed ones on a sequential scale (``style.color_scale``);
    grid points without a value hatched and named in the legend, which sits under the map.  The axes
    are labelled with the keys' documented names and units (``style.key_label``).

    Args:
        ds: The gridded results (``sweep.run_grid``, ``gridded.read_netcdf``), two dimensions.
        var: The variable drawn.
        title: The axes' title.
        ax: The axes to draw on; default a new figure.
        optimum: ``{key: value}``, starred; default the grid's best point (largest speed, smallest cost).

    Returns:
        The matplotlib Figure (the one of ``ax`` when given).
    """
    da = ds[var]
    if da.ndim != 2:
        raise ValueError(f"grid_map needs a 2-D grid, {var} has dimensions {da.dims}")
    ykey, xkey = da.dims
    x, y, Z = ds[xkey].values, ds[ykey].values, np.asarray(da.values, dtype=float)
    if not np.any(np.isfinite(Z)):
        raise ValueError(f"no point of the grid has a finite {var}")
    fig, ax_ = _axes(ax, 6.4, 4.6)
    status = ds["status"].transpose(ykey, xkey).values if "status" in ds else None
    color_map(ax_, x, y, Z, OUTPUT_LABEL.get(var, f"{var} ({da.attrs.get('units', '')})"), status)
    if optimum is not None:
        px, py = optimum[xkey], optimum[ykey]
    else:
        i, j = _grid_best(Z, var)
        px, py = x[j], y[i]
    mark(ax_, px, py, style.OPTIMUM,
         f"{'optimum' if optimum is not None else 'grid best'}: {_point_text({ykey: py, xkey: px})}")
    ax_.set_xlabel(key_label(xkey))
    ax_.set_ylabel(key_label(ykey))
    legend_below(ax_, ncol=2)
    ax_.set_title(title or OUTPUT_LABEL.get(var, var))
    return fig


def _point_text(point: dict) -> str:
    """``$k_{amp}$ = 1, mass of link 4 = 0.5 kg``: a point of a grid, each key by its symbol (or its
    documented name when the symbol alone would not say which link) and unit."""
    from ..vary import describe

    out = []
    for key, value in point.items():
        try:
            name, unit = describe(key)
        except ValueError:
            name, unit = key, ""
        symbols = re.findall(r"\$[^$]+\$", name)
        short = symbols[0] if symbols and "of link" not in name else name
        u = style.unit_text(unit)
        out.append(f"{short} = {value:.4g}" + (f" {u}" if u else ""))
    return ", ".join(out)


@styled
def grid_lines(ds, title: str = "", *, ax=None):
    """Speed, cost of transport and torque amplitudes along a 1-D grid of any key.

    Args:
        ds: The gridded results, one dimension.
        title: The figure's title.
        ax: Three axes to draw on; default a new figure.

    Returns:
        The matplotlib Figure (the one of ``ax`` when given).
    """
    key = next(iter(ds.dims))
    if len(ds.dims) != 1:
        raise ValueError(f"grid_lines needs a 1-D grid, got dimensions {tuple(ds.dims)}")
    fig, axes = _axes_grid(ax, 3, 1, 6.4, 6.0, sharex=True)
    x = ds[key].values
    a1, a2, a3 = axes
    for var, fmt in (("steady_speed", "o-"), ("mean_speed_from_rest", "s--")):
        if var in ds and np.any(np.isfinite(ds[var].values)):
            a1.plot(x, ds[var].values, fmt, ms=3.5, label=OUTPUT_LABEL[var])
    a1.set_ylabel(r"$\bar u_1$ (m/s)")
    a1.legend(loc="best")
    a2.plot(x, ds["cost_of_transport"].values, "o-", ms=3.5, color=style.joint_color(2))
    if spans_decades(ds["cost_of_transport"].values):
        a2.set_yscale("log")
    a2.set_ylabel("cost of transport" + (" (log)" if a2.get_yscale() == "log" else ""))
    taus = sorted((v for v in ds.data_vars if re.fullmatch(r"tau\d+_amplitude", v)), key=lambda v: int(v[3:-10]))
    for var in taus:
        k = int(var[3:-10])
        a3.plot(x, ds[var].values, "o-", ms=3.5, color=style.joint_color(k - 1), label=rf"$\tau_{{{k}}}$")
    a3.set_ylabel("torque amplitude (N m)")
    a3.legend(loc="best", ncol=min(len(taus), 6))
    a3.set_xlabel(key_label(key))  # the axes keep their margins: the end points' markers are whole
    a1.set_title(title or f"the steady cycle against {key_label(key)}")
    return fig


def spans_decades(values, decades: float = 1.0) -> bool:
    """True when the positive finite values span more than ``decades`` decades (a log axis shows them).

    Args:
        values: The values.
        decades: How many decades (1: the largest more than 10 times the smallest).
    """
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v) & (v > 0)]
    return v.size > 1 and float(v.max()) > 10.0 ** decades * float(v.min())


@styled
def pareto_front(rows: Sequence[dict], front: Sequence[int], reference: Sequence[dict] = (), title: str = "",
                 *, ax=None):
    """Every forward-swimming gait in (steady speed, cost of transport), the non-dominated ones joined.

    The cost of transport is on a log axis when it spans more than a decade (slow gaits' costs grow
    without bound as the speed goes to 0, and would squash the front onto 0).

    Args:
        rows: Sweep rows.
        front: The indices (into ``rows``) of the non-dominated gaits (``pareto.front``).
        reference: Gaits to mark: ``{"label", "steady_speed", "cost_of_transport"}`` each.
        title: The axes' title.
        ax: The axes to draw on; default a new figure.

    Returns:
        The matplotlib Figure (the one of ``ax`` when given).
    """
    fig, ax_ = _axes(ax)
    v = np.array([r["steady_speed"] for r in rows], dtype=float)
    c = np.array([r["cost_of_transport"] for r in rows], dtype=float)
    ok = np.isfinite(v) & np.isfinite(c) & (v > 0)
    ax_.plot(v[ok], c[ok], ".", color="0.6", ms=4, label=f"gaits of the grid ({int(ok.sum())})")
    fv, fc = v[list(front)], c[list(front)]
    ax_.plot(fv, fc, "o-", color=style.joint_color(0), ms=5, lw=1.2, label=f"non-dominated ({len(front)})")
    for k, ref in enumerate(reference):
        ax_.plot(ref["steady_speed"], ref["cost_of_transport"], "D*"[k % 2], mfc="none" if k % 2 == 0 else "gold",
                 mec="k", ms=9, label=style.math_label(ref["label"]), zorder=5)
    if spans_decades(np.concatenate([c[ok], fc])):
        ax_.set_yscale("log")
    ax_.set_xlabel(OBJECTIVE_LABEL["steady"])
    ax_.set_ylabel(OUTPUT_LABEL["cost_of_transport"] + (", log scale" if ax_.get_yscale() == "log" else ""))
    ax_.legend(loc="best")
    ax_.set_title(title or "speed against cost of transport")
    return fig


@styled
def links_study(rows: Sequence[dict], tolerance: float = 0.02, *, ax=None):
    """The links study against N (``robodolphin.links_study``).

    Steady speed with the band of ±``tolerance`` around the longest chain's, cost of transport and
    mean power, torque amplitudes, wave-fit residual.

    Args:
        rows: The rows of ``links_study.run``.
        tolerance: The band's half-width, relative.
        ax: Four axes to draw on; default a new 2 x 2 figure.

    Returns:
        The matplotlib Figure (the one of ``ax`` when given).
    """
    if ax is None:
        fig = new_figure(8.0, 5.8)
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
    a1.set_ylabel(r"$\bar u_1$ (m/s)")
    a1.legend(fontsize=7.5)
    a1.set_title("speed")
    # One axis for both: each as its change relative to the longest chain (a second axis would
    # stretch a 7 % change of the power over the panel's height).
    for var, mk, color, name, unit in (("cost_of_transport", "o-", "C2", "cost of transport", ""),
                                       ("mean_power_w", "s--", "C3", "mean joint power", " W")):
        vals = np.array([r[var] for r in rows], dtype=float)
        base = vals[-1]
        rel = 100.0 * (vals / base - 1.0) if np.isfinite(base) and base != 0 else np.full_like(vals, np.nan)
        a2.plot(n, rel, mk, ms=4 if mk.startswith("s") else 6, color=color,
                label=f"{name} (N = {n[-1]}: {base:.3g}{unit})")
    a2.axhline(0.0, color="0.6", lw=0.6)
    a2.set_ylabel(f"change from N = {n[-1]} (%)")
    a2.legend(fontsize=7.5, loc="best")
    a2.set_title("power, relative to the longest chain")
    a3.plot(n, [r["tau1_amplitude"] for r in rows], "o-", label=r"$\tau_1$ (root joint)")
    a3.plot(n, [r["fluke_joint_torque_amplitude"] for r in rows], "s--", ms=4, label=r"$\tau_{N-1}$ (fluke joint)")
    a3.set_ylabel("torque amplitude (N m)")
    a3.legend(fontsize=7.5)
    a3.set_title("joint torques")
    a4.semilogy(n, [max(r["wave_fit_residual_m"] * 1e3, 1e-9) for r in rows], "o-", color="C4")
    a4.set_ylabel("tail: largest wave-to-chain distance (mm)")
    a4.set_title("wave fit")
    for a in axes:
        a.set_xlabel("links N")
        a.set_xticks(n)
    return fig


@styled
def search_path(trace: Sequence[dict], ds=None, var: str = "steady_speed", title: str = "", *, ax=None,
                start: dict | None = None, optimum: dict | None = None, joined: bool = True):
    """An optimizer's search drawn over its grid: every evaluation in order, the start and the optimum.

    On a 2-D grid the evaluations are drawn over the grid's map (``grid_map``), on a 1-D grid over
    its curve, and without a grid (or with more than two varied keys) as the objective against the
    evaluation's number.  Evaluations are shaded from light (first) to dark (last); ``joined``
    joins them in order (a Nelder-Mead path; CMA-ES draws a population at a time, so its points
    are left apart).  Failed evaluations and those over a torque limit are crosses, and grid points
    over a torque limit are hatched.

    Args:
        trace: The evaluations in order (``optimize``'s or ``gaitopt.optimize_gait``'s ``trace``): the
            keys' values (named as the grid's dimensions), ``value`` (the objective), and optionally
            ``feasible`` and ``generation`` (0 for points of the seed grid, which are not drawn).
        ds: The gridded results of the grid (``gridded.to_dataset``) with one or two dimensions, or None.
        var: The variable of ``ds`` drawn (the objective's own).
        title: The axes' title.
        ax: The axes to draw on; default a new figure.
        start: ``{key: value}``, where the search started (the best grid point); an optional
            ``value`` is its objective.
        optimum: ``{key: value}``, the search's result, starred; an optional ``value`` as for ``start``.
        joined: Join the evaluations in order.

    Returns:
        The matplotlib Figure (the one of ``ax`` when given).
    """
    from matplotlib import colormaps

    pts = [e for e in trace if e.get("generation", 1) != 0]
    ok = np.array([bool(e.get("feasible", True)) and np.isfinite(e.get("value", np.nan)) for e in pts], dtype=bool)
    shade = colormaps["Greys"](np.linspace(0.25, 1.0, len(pts))) if pts else np.zeros((0, 4))
    dims = list(ds[var].dims) if ds is not None else []
    if len(dims) == 2:
        fig = grid_map(ds, var, title, ax=ax, optimum=optimum)
        ax_ = ax if ax is not None else fig.axes[0]
        ykey, xkey = dims
        xy = np.array([[e[xkey], e[ykey]] for e in pts], dtype=float).reshape(-1, 2)
        over = [e for e in trace if e.get("generation", 1) == 0 and not e.get("feasible", True)
                and np.isfinite(e.get("value", np.nan))]
        if over:  # grid points with a value that the search may not take (over a torque limit)
            from matplotlib.patches import Rectangle

            xe, ye = _edges(ds[xkey].values), _edges(ds[ykey].values)
            for n, e in enumerate(over):
                j = int(np.argmin(np.abs(ds[xkey].values - e[xkey])))
                i = int(np.argmin(np.abs(ds[ykey].values - e[ykey])))
                ax_.add_patch(Rectangle((xe[j], ye[i]), xe[j + 1] - xe[j], ye[i + 1] - ye[i], fill=False,
                                        hatch=style.INFEASIBLE["hatch"], ec=style.INFEASIBLE["edge"], lw=0.0,
                                        zorder=2, label=f"grid points over a torque limit ({len(over)})" if n == 0 else None))
        if start is not None:  # a ring under the path and the star (around the star when the search stayed put)
            mark(ax_, start[xkey], start[ykey], style.START,
                 f"start: {_point_text({ykey: start[ykey], xkey: start[xkey]})}", zorder=4.5)
    else:
        fig, ax_ = _axes(ax, 6.4, 4.2)
        if len(dims) == 1:
            key = dims[0]
            ax_.plot(ds[key].values, ds[var].values, "o-", ms=3, color=style.joint_color(0), lw=1.2, label="the grid")
            xy = np.array([[e[key], e["value"]] for e in pts], dtype=float).reshape(-1, 2)
            ax_.set_xlabel(key_label(key))
            for spec, p, name in ((style.START, start, "start"), (style.OPTIMUM, optimum, "optimum")):
                if p is not None:
                    y = p.get("value", _value_at(ds, var, key, p[key]))
                    mark(ax_, p[key], y, spec, f"{name}: {_point_text({key: p[key]})}")
        else:
            xy = np.column_stack([np.arange(1, len(pts) + 1), [e["value"] for e in pts]]).astype(float)
            ax_.set_xlabel("evaluation, in order")
            if optimum is not None and optimum.get("value") is not None:
                ax_.axhline(optimum["value"], color=style.REFERENCE, ls="--", lw=1.0,
                            label=f"optimum: {_point_text({k: v for k, v in optimum.items() if k != 'value'})}")
        ax_.set_ylabel(OUTPUT_LABEL.get(var, var))
        ax_.set_title(title or OUTPUT_LABEL.get(var, var))
    if joined and len(xy) > 1:
        ax_.plot(xy[:, 0], xy[:, 1], "-", color=style.PATH, lw=0.8, alpha=0.7, zorder=4)
    if ok.any():
        ax_.scatter(xy[ok, 0], xy[ok, 1], s=14, c=shade[ok], edgecolors="k", linewidths=0.3, zorder=5,
                    clip_on=False, label=f"the search's evaluations ({int(ok.sum())}), light to dark in order")
    if (~ok).any():
        ax_.plot(xy[~ok, 0], xy[~ok, 1], "x", color=style.FAILED["edge"], ms=5, zorder=5, clip_on=False,
                 label=f"evaluations failed or over a torque limit ({int((~ok).sum())})")
    if len(dims) == 2:
        if ax_.get_legend() is not None:
            ax_.get_legend().remove()
        legend_below(ax_, ncol=2)
    else:
        ax_.legend(loc="best")
    return fig


def _value_at(ds, var: str, key: str, x: float) -> float:
    """``var`` of a 1-D grid at ``x`` (linear between the grid values)."""
    return float(np.interp(x, ds[key].values, ds[var].values))


def optimize_map(rows: Sequence[dict], grid_axes, trace: Sequence[dict], objective: str = "steady",
                 title: str = "", *, ax=None, start: dict | None = None, optimum: dict | None = None,
                 joined: bool = True):
    """The map of an optimization's grid with the path of its search (what ``optimize --out`` draws).

    The grid's rows become a Dataset over the axes with more than one value, and ``search_path``
    draws the objective's own variable over it (a map for two such axes, a curve for one, the
    objective against the evaluation's number otherwise).

    Args:
        rows: The grid's sweep rows, in grid order (the first axis slowest).
        grid_axes: The grid's axes (``vary.Axis``), the keys of ``trace``, ``start`` and ``optimum``.
        trace: The evaluations in order (see ``search_path``).
        objective: ``steady``, ``from-rest``, ``cost-of-transport`` or ``speed-per-power``.
        title: The axes' title.
        ax: The axes to draw on; default a new figure.
        start: ``{key: value}``, where the search started.
        optimum: ``{key: value}``, the search's result.
        joined: Join the evaluations in order (Nelder-Mead; not CMA-ES).

    Returns:
        The matplotlib Figure (the one of ``ax`` when given).
    """
    from .. import gridded
    from ..point import reported_value
    from ..vary import FLUKE_KEYS

    var = OBJECTIVE_VAR[objective]
    keys = [a.key for a in grid_axes]
    joints = sum(1 for c in rows[0] if re.fullmatch(r"tau\d+_amplitude", c)) if rows else 0
    ds = gridded.to_dataset(rows, keys, [a.values for a in grid_axes], joints)
    if var not in ds:  # speed per power is no column: the objective's own values
        ds[var] = (ds["steady_speed"].dims, np.asarray([reported_value(r, objective) for r in rows],
                                                      dtype=float).reshape(ds["steady_speed"].shape),
                   {"units": "m s-1 W-1"})
    free = [a.key for a in grid_axes if len(a.values) > 1]
    ds = ds.squeeze(drop=True)
    if len(free) > 2 or not np.any(np.isfinite(ds[var].values)):
        ds = None

    def keyed(point):  # the fluke keys also by their row names (k_amp, psi_deg), as optimize gives them
        if point is None:
            return None
        out = {k: point[k] if k in point else point[k.split(".", 1)[1]] for k in keys
               if k in point or (k in FLUKE_KEYS and k.split(".", 1)[1] in point)}
        return {**out, **{k: point[k] for k in ("value", "feasible", "generation") if k in point}}

    return search_path([keyed(e) for e in trace], ds, var,
                       title or f"the search over the grid: {OUTPUT_LABEL.get(var, var)}",
                       ax=ax, start=keyed(start), optimum=keyed(optimum), joined=joined)
