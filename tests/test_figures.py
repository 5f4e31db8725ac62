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
    }


NAMES = ["speed_map", "tracks", "snapshot_strip", "torques_over_period", "ks_curve", "joint_angles"]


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


def test_the_speed_map_ends_where_the_grid_ends():
    rows = _rows()
    fig = figures.speed_map(rows, optimum={"k_amp": 0.8, "psi_deg": 12.0, "speed": 0.5})
    ax = fig.axes[0]
    assert ax.get_xlim() == (0.0, 60.0) and ax.get_ylim() == (0.5, 1.0)
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert any("optimum" in t and "0.8" in t for t in labels), labels
    assert "psi" in ax.get_xlabel() and "k_{amp}" in ax.get_ylabel()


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
    labels = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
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
    from robodolphin.evaluate import columns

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
    assert ax.get_xlim() == (0.0, 0.06) and ax.get_ylim() == (0.3, 0.7)
    assert "robot.mass[3] (kg)" in ax.get_ylabel()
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
