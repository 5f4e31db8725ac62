"""robodolphin.figures: every figure function returns its Figure and draws on a given ax."""

import math
from pathlib import Path

import numpy as np
import pytest
from matplotlib.figure import Figure

import robodolphin as rd
from robodolphin import body, figures, style

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def short_run():
    cfg = rd.load_config(overrides=["sim.periods=3"])
    return rd.simulate(cfg)


@pytest.fixture(scope="module")
def cycle_point():
    """The baseline's 2-period run from rest and its steady cycle (``study.study_point``)."""
    from robodolphin import study

    return study.study_point(rd.load_config(overrides=["sim.periods=2"]), 1.0, 0.0)


def _rows():
    rows = []
    for k in (0.5, 1.0):
        for p in (0.0, 30.0, 60.0):
            v = k * math.cos(math.radians(p)) - 0.3
            rows.append({"k_amp": k, "psi_deg": p, "steady_speed": v, "mean_speed_from_rest": 0.5 * v})
    return rows


def _geometry(run):
    return body.Geometry.from_config(run.config, run.point_names)


def _cases(run, gait):
    return {
        "speed_map": lambda ax: figures.speed_map(_rows(), ax=ax, optimum={"k_amp": 1.0, "psi_deg": 10.0},
                                                  reference={"k_amp": 1.0, "psi_deg": 25.0, "label": "paper"}),
        "tracks": lambda ax: figures.tracks(run, ax=ax, periods=2, geometry=_geometry(run)),
        "snapshot_strip": lambda ax: figures.snapshot_strip(run, _geometry(run), count=4, ax=ax),
        "torques_over_period": lambda ax: figures.torques_over_period({"a": (run.t, run.tau)}, ax=ax),
        "ks_curve": lambda ax: figures.ks_curve(
            [{"k_s": 1.0, "optimized_speed": 0.6, "scaling_only_speed": 0.6},
             {"k_s": 2.0, "optimized_speed": 0.7, "scaling_only_speed": 0.65}], ax=ax),
        "joint_angles": lambda ax: figures.joint_angles(gait, modified=gait.with_fluke(1.5, 0.4), ax=ax),
        "stroke_phases": lambda ax: figures.stroke_phases(run, _geometry(run), ax=ax),
        "search_path": lambda ax: figures.search_path([{"value": 0.5}, {"value": 0.6}], ax=ax,
                                                      optimum={"value": 0.6}),
    }


NAMES = ["speed_map", "tracks", "snapshot_strip", "torques_over_period", "ks_curve", "joint_angles", "stroke_phases",
         "search_path"]


@pytest.mark.parametrize("name", NAMES)
def test_returns_a_figure_and_uses_the_given_ax(name, short_run, default_gait, tmp_path):
    draw = _cases(short_run, default_gait)[name]
    fig = draw(None)
    assert isinstance(fig, Figure) and fig.axes
    host = figures.new_figure()
    ax = host.add_subplot(121)
    assert draw(ax) is host
    assert ax.lines or ax.collections
    path = figures.save(fig, tmp_path / f"{name}.png")
    data = Path(path).read_bytes()
    assert data[:8] == PNG_MAGIC and len(data) > 5000


def test_speeds_over_time_takes_a_pair_of_axes(short_run):
    fig = figures.speeds_over_time(short_run)
    assert isinstance(fig, Figure) and len(fig.axes) == 2
    host = figures.new_figure()
    a, b = host.add_subplot(211), host.add_subplot(212)
    assert figures.speeds_over_time(short_run, ax=(a, b)) is host
    np.testing.assert_array_equal(a.lines[0].get_ydata(), short_run.u[:, 0])
    np.testing.assert_array_equal(b.lines[0].get_ydata(), short_run.u[:, 1])


def test_joint_angles_refuses_a_gait_with_other_joints(default_gait):
    other = rd.FourierGait(default_gait.omega, default_gait.coeffs[:2])
    with pytest.raises(ValueError, match="same joints"):
        figures.joint_angles(default_gait, modified=other)


def test_the_speed_map_ends_half_a_cell_beyond_the_grid():
    rows = _rows()
    fig = figures.speed_map(rows, optimum={"k_amp": 0.8, "psi_deg": 12.0, "speed": 0.5})
    ax = fig.axes[0]
    assert ax.get_xlim() == (-15.0, 75.0) and ax.get_ylim() == (0.25, 1.25)
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert any("optimum" in t and "0.8" in t for t in labels), labels
    assert ax.get_xlabel() == style.key_label("gait.psi_deg") and ax.get_ylabel() == style.key_label("gait.k_amp")


def test_tracks_and_snapshots_have_equal_axes(short_run):
    g = _geometry(short_run)
    for fig in (figures.tracks(short_run), figures.snapshot_strip(short_run, g, count=3)):
        assert fig.axes[0].get_aspect() == 1.0
    labels = [t.get_text() for t in figures.tracks(short_run).axes[0].get_legend().get_texts()]
    assert not any(name in " ".join(labels) for name in ("O1", "H4")), labels


def test_coinciding_gaits_are_drawn_once(short_run):
    r = short_run
    fig = figures.torques_over_period({"baseline": (r.t, r.tau), "optimum": (r.t, r.tau.copy())})
    ax = fig.axes[0]
    assert len([ln for ln in ax.lines if len(ln.get_xdata()) > 2]) == r.tau.shape[1]
    texts = [t.get_text() for leg in ax.get_children() if hasattr(leg, "get_texts") for t in leg.get_texts()]
    assert "baseline = optimum" in texts and len(texts) == r.tau.shape[1] + 1


def test_speeds_draw_the_reference_lines(short_run):
    fig = figures.speeds_over_time(short_run, steady_speed=0.61, paper_speed=0.543)
    labels = [t.get_text() for t in fig.axes[1].get_legend().get_texts()]  # under the lower axes
    assert any("0.610" in t for t in labels) and any("0.543" in t for t in labels)


@pytest.mark.parametrize("fmt", ["svg", "pdf"])
def test_vector_formats_beside_the_png(tmp_path, fmt, default_gait):
    fig = figures.joint_angles(default_gait)
    files = figures.save_all(fig, tmp_path / "angles", [fmt])
    assert files == [str(tmp_path / "angles.png"), str(tmp_path / f"angles.{fmt}")]
    assert (tmp_path / "angles.png").read_bytes()[:8] == PNG_MAGIC
    head = (tmp_path / f"angles.{fmt}").read_bytes()[:200]
    assert (b"<svg" in head or b"<?xml" in head) if fmt == "svg" else head.startswith(b"%PDF")
    with pytest.raises(ValueError, match="--format"):
        figures.save(fig, tmp_path / "x.png", ["tiff"])


def test_pngs_are_written_at_the_style_dpi(tmp_path, default_gait):
    from PIL import Image

    fig = figures.joint_angles(default_gait)
    path = figures.save(fig, tmp_path / "a.png")
    with Image.open(path) as im:
        w, _ = im.size
    assert w > 0.8 * fig.get_figwidth() * style.DPI


def _dataset(keys, values):
    from robodolphin import gridded, vary
    from robodolphin.point import columns

    axes = [vary.Axis(k, tuple(v)) for k, v in zip(keys, values)]
    rows = []
    for p in vary.grid(axes):
        v = 0.6 - 0.01 * sum(p)
        row = {c: 0.0 for c in columns(3, keys)}
        row.update(dict(zip(keys, p)), steady_speed=v, mean_speed_from_rest=0.5 * v, cost_of_transport=0.02 + 0.001 * p[0],
                   status="newton", error="", tau1_amplitude=1.0, tau2_amplitude=0.7, tau3_amplitude=0.2)
        rows.append(row)
    return gridded.to_dataset(rows, keys, values, 3), rows


def test_grid_map_of_any_two_keys_covers_the_grid():
    ds, _ = _dataset(["robot.mass[3]", "hydro.C_Dx"], [[0.3, 0.5, 0.7], [0.0, 0.02, 0.04, 0.06]])
    fig = figures.grid_map(ds, "steady_speed")
    assert isinstance(fig, Figure)
    ax = fig.axes[0]
    np.testing.assert_allclose(ax.get_xlim(), (-0.01, 0.07))
    np.testing.assert_allclose(ax.get_ylim(), (0.2, 0.8))
    assert ax.get_ylabel() == style.key_label("robot.mass[3]") == "mass of link 4 (kg)"
    host = figures.new_figure()
    assert figures.grid_map(ds, "cost_of_transport", ax=host.add_subplot(111)) is host


def test_grid_lines_and_pareto_front():
    from robodolphin import pareto

    ds, rows = _dataset(["hydro.alpha_stall_deg"], [[12.0, 15.0, 18.0]])
    fig = figures.grid_lines(ds)
    assert isinstance(fig, Figure) and len(fig.axes) == 3
    np.testing.assert_array_equal(fig.axes[0].lines[0].get_xdata(), [12.0, 15.0, 18.0])
    host = figures.new_figure()
    axes = [host.add_subplot(3, 1, k) for k in (1, 2, 3)]
    assert figures.grid_lines(ds, ax=axes) is host
    front = pareto.front(rows)
    fig = figures.pareto_front(rows, front, [{"label": "baseline", "steady_speed": 0.45, "cost_of_transport": 0.03}])
    assert isinstance(fig, Figure)
    line = fig.axes[0].lines[1]
    np.testing.assert_array_equal(line.get_xdata(), [rows[i]["steady_speed"] for i in front])


# --- issue 24: the figures a builder reads ---------------------------------------------------

from robodolphin.figures._common import _edges  # noqa: E402


def _marker_points(ax):
    """Every point drawn with a marker on the axes: (x, y) in data coordinates."""
    pts = []
    for ln in ax.lines:
        if ln.get_marker() not in (None, "None", "", " "):
            pts += list(zip(np.asarray(ln.get_xdata(), dtype=float), np.asarray(ln.get_ydata(), dtype=float)))
    for col in ax.collections:
        if hasattr(col, "get_offsets") and type(col).__name__ == "PathCollection":
            pts += [tuple(p) for p in np.asarray(col.get_offsets(), dtype=float)]
    return pts


def _strictly_inside(ax, pts):
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    return [p for p in pts if not (x0 < p[0] < x1 and y0 < p[1] < y1)]


def _corner_rows():
    """A 3 x 4 (k_amp, psi) grid whose best point is its corner (1, 0), signed speeds, one failed point."""
    rows = []
    for k in (0.0, 0.5, 1.0):
        for p in (0.0, 60.0, 120.0, 180.0):
            v = k * math.cos(math.radians(p)) - 0.1
            rows.append({"k_amp": k, "psi_deg": p, "steady_speed": v, "mean_speed_from_rest": 0.5 * v,
                         "status": "newton"})
    rows[6].update(steady_speed=math.nan, status="failed")  # (0.5, 120)
    return rows


def test_markers_at_the_grid_corner_lie_inside_the_axes():
    rows = _corner_rows()
    fig = figures.speed_map(rows, optimum={"k_amp": 1.0, "psi_deg": 0.0, "speed": 0.9},
                            reference={"k_amp": 1.0, "psi_deg": 180.0, "label": "paper's k_s = 1 optimum"})
    ax = fig.axes[0]
    pts = _marker_points(ax)
    assert (0.0, 1.0) in pts and (180.0, 1.0) in pts
    assert not _strictly_inside(ax, pts)
    ds, _ = _dataset(["robot.mass[3]", "hydro.C_Dx"], [[0.3, 0.5, 0.7], [0.0, 0.02, 0.04]])
    ax = figures.grid_map(ds, "steady_speed", optimum={"robot.mass[3]": 0.7, "hydro.C_Dx": 0.0}).axes[0]
    assert not _strictly_inside(ax, _marker_points(ax)) and _marker_points(ax)


def test_points_without_a_periodic_orbit_are_marked_apart_from_failed_ones():
    from matplotlib.patches import Rectangle

    rows = _corner_rows()
    for i in (7, 11):  # (0.5, 180) and (1, 180): no periodic orbit (docs/model.md §8.2)
        rows[i].update(steady_speed=math.nan, status="no-periodic-orbit")
    ax = figures.speed_map(rows).axes[0]
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert any(t.startswith("no periodic orbit") and "(2 points)" in t for t in labels), labels
    assert any(t.startswith("no value (1 point") and "no steady cycle found" in t for t in labels), labels
    hatches = [p.get_hatch() for p in ax.patches if isinstance(p, Rectangle)]
    assert hatches.count(style.NO_ORBIT["hatch"]) == 2 and hatches.count(style.FAILED["hatch"]) == 1


def test_edge_cells_are_centred_on_the_grid_values():
    np.testing.assert_allclose(_edges([0.0, 0.5, 1.0]), [-0.25, 0.25, 0.75, 1.25])
    np.testing.assert_allclose(_edges([0.0, 1.0, 3.0]), [-0.5, 0.5, 2.0, 4.0])  # unequal steps
    ax = figures.speed_map(_corner_rows()).axes[0]
    mesh = next(c for c in ax.collections if type(c).__name__ == "QuadMesh")
    xy = mesh.get_coordinates()  # (rows + 1, columns + 1, 2): the cells' corners
    np.testing.assert_allclose(xy[0, :, 0], [-30.0, 30.0, 90.0, 150.0, 210.0])
    np.testing.assert_allclose(xy[:, 0, 1], [-0.25, 0.25, 0.75, 1.25])
    centres = 0.5 * (xy[0, 1:, 0] + xy[0, :-1, 0])
    np.testing.assert_allclose(centres, [0.0, 60.0, 120.0, 180.0])


def test_one_rule_picks_sequential_or_diverging_colours():
    for values in ([0.1, 0.5], [0.0, 0.3], [[0.2, np.nan], [0.4, 0.6]], [-0.5, -0.1], [-0.2, 0.0]):
        assert style.color_scale(values).kind == "sequential", values
        assert style.color_scale(values).cmap == (style.SEQUENTIAL if np.nanmin(values) >= 0
                                                  else style.SEQUENTIAL_NEGATIVE)
    s = style.color_scale([-0.34, 0.0, 0.092, np.nan])
    assert s.kind == "diverging" and s.cmap == style.DIVERGING
    # White at 0, each side scaled to its own extreme (a 0.092 m/s optimum is in full colour).
    assert float(s.norm(0.0)) == 0.5 and float(s.norm(-0.34)) == 0.0 and float(s.norm(0.092)) == 1.0
    sliver = style.color_scale([-1.0, 1e-4])  # a tiny positive value stays pale
    assert sliver.kind == "diverging" and 0.5 < float(sliver.norm(1e-4)) < 0.501
    # The maps follow it: a --vary map of all-positive speeds is sequential, a signed one diverging.
    ds, _ = _dataset(["robot.mass[3]", "hydro.C_Dx"], [[0.3, 0.5, 0.7], [0.0, 0.02, 0.04]])
    mesh = figures.grid_map(ds, "steady_speed").axes[0].collections[0]
    assert mesh.get_cmap().name == style.SEQUENTIAL
    mesh = figures.speed_map(_corner_rows()).axes[0].collections[0]
    assert mesh.get_cmap().name == style.DIVERGING


def test_axis_labels_come_from_the_documented_key_names():
    assert style.key_label("robot.mass[6]") == "mass of link 7 (kg)"
    assert style.key_label("robot.inertia[0]") == "moment of inertia of link 1 (kg m²)"
    assert style.key_label("hydro.alpha_stall_deg") == r"stall angle $\alpha_{stall}$ (deg)"
    assert style.key_label("gait.amp_factor[0]") == r"amplitude factor $a_{2}$ of joint 1 ($\theta_{2}$)"
    assert style.key_label("wave.f") == "wave frequency $f$ (Hz)"
    assert style.key_label("no.such_key") == "no.such_key"
    ds, _ = _dataset(["hydro.alpha_stall_deg"], [[12.0, 15.0, 18.0]])
    assert figures.grid_lines(ds).axes[2].get_xlabel() == style.key_label("hydro.alpha_stall_deg")
    ds, _ = _dataset(["wave.f", "robot.mass[3]"], [[1.0, 2.0], [0.3, 0.5, 0.7]])
    ax = figures.grid_map(ds, "cost_of_transport").axes[0]
    assert (ax.get_xlabel(), ax.get_ylabel()) == (style.key_label("robot.mass[3]"), style.key_label("wave.f"))
    assert "robot.mass" not in " ".join(t.get_text() for t in ax.get_legend().get_texts())


def _below_the_axes(fig, ax, legend):
    fig.canvas.draw()
    return legend.get_window_extent().y1 <= ax.get_window_extent().y0


def test_legends_sit_outside_the_data(short_run):
    fig = figures.speed_map(_corner_rows(), optimum={"k_amp": 1.0, "psi_deg": 0.0})
    ax = fig.axes[0]
    assert _below_the_axes(fig, ax, ax.get_legend())
    r = short_run
    fig = figures.torques_over_period({"a": (r.t, r.tau), "b": (r.t, 2 * r.tau)})
    ax = fig.axes[0]
    legends = [c for c in ax.get_children() if type(c).__name__ == "Legend"]
    assert len(legends) == 2 and all(_below_the_axes(fig, ax, leg) for leg in legends)
    fig = figures.speeds_over_time(r, steady_speed=0.6)
    assert fig.axes[0].get_legend() is None and _below_the_axes(fig, fig.axes[1], fig.axes[1].get_legend())


def test_failed_points_are_hatched_and_named():
    ax = figures.speed_map(_corner_rows()).axes[0]
    hatched = [p for p in ax.patches if p.get_hatch()]
    assert len(hatched) == 1
    x, y = hatched[0].get_xy()
    assert (x + 0.5 * hatched[0].get_width(), y + 0.5 * hatched[0].get_height()) == (120.0, 0.5)
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert "no value (1 point: no steady cycle found)" in labels, labels


def test_the_pareto_axis_is_logarithmic_when_the_costs_span_decades():
    from robodolphin import pareto

    def rows(costs):
        return [{"steady_speed": 0.1 * (i + 1), "cost_of_transport": c, "k_amp": 1.0, "psi_deg": 0.0}
                for i, c in enumerate(costs)]

    wide = rows([8.8, 0.9, 0.05, 0.02, 0.03])
    ref = [{"label": "paper's k_s = 1 optimum", "steady_speed": 0.3, "cost_of_transport": 0.04}]
    ax = figures.pareto_front(wide, pareto.front(wide), ref).axes[0]
    assert ax.get_yscale() == "log"
    assert any("$k_s$" in t.get_text() for t in ax.get_legend().get_texts())
    narrow = rows([0.05, 0.03, 0.02, 0.025])
    assert figures.pareto_front(narrow, pareto.front(narrow)).axes[0].get_yscale() == "linear"
    assert figures.spans_decades([0.01, 0.2]) and not figures.spans_decades([0.01, 0.09, np.nan, -5.0])


def test_the_links_study_has_one_axis_per_panel():
    rows = [{"links": n, "steady_speed": 0.6, "mean_speed_from_rest": 0.3, "cost_of_transport": c,
             "mean_power_w": p, "tau1_amplitude": 1.1, "fluke_joint_torque_amplitude": 0.24,
             "wave_fit_residual_m": 1e-3 / n} for n, c, p in ((2, 0.044, 0.835), (3, 0.019, 0.86), (4, 0.019, 0.895))]
    fig = figures.links_study(rows)
    assert len(fig.axes) == 4  # no twin axes
    power = fig.axes[1]
    for ln, (a, b) in zip(power.lines, ((0.044, 0.019), (0.835, 0.895))):
        np.testing.assert_allclose(ln.get_ydata()[0], 100.0 * (a / b - 1.0))  # relative to the longest chain
        assert ln.get_ydata()[-1] == 0.0


def test_the_search_path_is_drawn_over_the_grid_inside_the_axes():
    from robodolphin import vary

    from robodolphin import point

    rows = _corner_rows()
    for r in rows:  # every other column of a sweep row: text empty, numbers 0
        r.update({c: "" if point.column(c).kind == "text" else 0.0 for c in point.columns(3) if c not in r})
    axes = [vary.Axis("gait.k_amp", (0.0, 0.5, 1.0)), vary.Axis("gait.psi_deg", (0.0, 60.0, 120.0, 180.0))]
    trace = [{"k_amp": 1.0, "psi_deg": 0.0, "value": 0.9}, {"k_amp": 0.95, "psi_deg": 5.0, "value": 0.85},
             {"k_amp": 1.0, "psi_deg": 3.0, "value": math.nan}]
    fig = figures.optimize_map(rows, axes, trace, "steady", start={"k_amp": 1.0, "psi_deg": 0.0},
                               optimum={"k_amp": 1.0, "psi_deg": 0.0, "speed": 0.9})
    ax = fig.axes[0]
    path = next(ln for ln in ax.lines if ln.get_linestyle() == "-" and len(ln.get_xdata()) == 3)
    np.testing.assert_array_equal(path.get_xdata(), [0.0, 5.0, 3.0])  # psi along x, in order
    np.testing.assert_array_equal(path.get_ydata(), [1.0, 0.95, 1.0])
    labels = " ".join(t.get_text() for t in ax.get_legend().get_texts())
    assert "start" in labels and "optimum" in labels and "failed" in labels
    assert not _strictly_inside(ax, _marker_points(ax))
    host = figures.new_figure()
    assert figures.search_path(trace, None, ax=host.add_subplot(111)) is host  # no grid: value by evaluation
    # CMA-ES: the seeds are the grid (not drawn as points); a seed over a torque limit is hatched.
    seeds = [{"k_amp": 0.5, "psi_deg": 60.0, "value": 0.4, "generation": 0, "feasible": False}]
    ax = figures.optimize_map(rows, axes, seeds + [{**e, "generation": 1} for e in trace], "steady",
                              joined=False).axes[0]
    over = [p for p in ax.patches if p.get_hatch() == style.INFEASIBLE["hatch"]]
    assert len(over) == 1 and over[0].get_x() + 0.5 * over[0].get_width() == 60.0
    assert not any(len(ln.get_xdata()) == 3 and ln.get_linestyle() == "-" for ln in ax.lines)  # not joined


def test_the_phase_portrait_of_the_cycle(cycle_point):
    pt = cycle_point
    fig = figures.phase_portrait(pt["cycle"], pt["result"])
    a1, a2 = fig.axes
    c = pt["cycle"]
    steady = next(ln for ln in a1.lines if ln.get_label() == "steady cycle")
    np.testing.assert_allclose(steady.get_xdata(), np.degrees(c.q[:, 2]))
    np.testing.assert_allclose(steady.get_ydata(), np.degrees(c.u[:, 2]))
    np.testing.assert_allclose(a2.lines[1].get_xdata(), c.u[:, 0])
    host = figures.new_figure()
    pair = (host.add_subplot(121), host.add_subplot(122))
    assert figures.phase_portrait(c, ax=pair) is host


def test_the_four_phases_of_the_stroke_are_named_in_order(cycle_point):
    from robodolphin import study

    cfg = rd.load_config(overrides=["sim.periods=2"])
    run = study.steady_run(cfg, cycle_point, 1.0, samples_per_period=200)
    idx, t0 = figures.stroke_events(run)
    T = run.summary["period"]
    phase = ((run.t[idx] - t0) / T) % 1.0
    assert phase[0] == 0.0 and np.all(np.diff(phase) > 0)  # top, downstroke, bottom, upstroke in turn
    s = run.point("H4")[:, 1] - run.point("O1")[:, 1]
    window = run.t >= run.t[-1] - run.summary["period"] - 1e-12
    assert s[idx[0]] == s[window].max() and s[idx[2]] == s[window].min()
    fig = figures.stroke_phases(run, _geometry(run))
    texts = [t.get_text() for t in fig.axes[0].texts]
    for n, name in enumerate(figures.robot.STROKE_PHASES):
        assert any(t.startswith(f"{n + 1}. {name}") for t in texts), texts
    assert any(t.endswith(" N") for t in texts)  # the force arrows' scale
    assert fig.axes[0].get_aspect() == 1.0


def test_gif_frame_delays_give_the_stated_rate(tmp_path):
    from PIL import Image

    from robodolphin import animate, video

    delays = video.gif_delays_cs(6, 30.0)  # 1/30 s is no whole number of centiseconds
    assert set(delays) == {3, 4} and sum(delays) == 20
    assert video.gif_delays_cs(4, 100.0) == [2, 2, 2, 2]       # browsers slow delays under 2 cs
    cfg = rd.load_config(overrides=["sim.periods=1"])
    res = rd.simulate(cfg)
    clip = animate.from_result(res, times=animate.frame_times(0.0, 0.2, fps=30.0))
    s = animate.write(clip, tmp_path / "c.gif", fps=30.0, size=(64, 64), progress=False)
    with Image.open(tmp_path / "c.gif") as im:
        delays = []
        for k in range(im.n_frames):
            im.seek(k)
            delays.append(im.info["duration"])
    assert len(delays) == s["frames"] == 6
    assert s["fps"] == pytest.approx(len(delays) / (sum(delays) / 1000.0), rel=1e-12)
    assert s["fps"] == pytest.approx(30.0, rel=1e-12) and s["fps_requested"] == 30.0


def test_the_animation_shows_its_force_scale_and_a_real_title(tmp_path, short_run):
    import json

    from robodolphin import animate

    short_run.save(tmp_path / "run")
    (tmp_path / "run" / "summary.json").write_text(json.dumps({"period_s": short_run.summary["period"],
                                                               "k_amp": 1.0, "psi_deg": 0.0}))
    clip = animate.clip_from_dir(tmp_path / "run", periods=1, fps=5)
    assert "saved run" not in clip.title and "$k_{amp}$ = 1" in clip.title and "run/" in clip.title
    frames = animate._Frames(clip, (128, 96))
    assert any(t.get_text().startswith("fluke force ") and t.get_text().endswith(" N") for t in frames.ax.texts)
