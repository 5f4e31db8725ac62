"""robodolphin.figures: every figure function returns its Figure and draws on a given ax."""

import math
from pathlib import Path

import numpy as np
import pytest
from matplotlib.figure import Figure

import robodolphin as rd
from robodolphin import figures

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


def _cases(run, gait):
    return {
        "speed_map": lambda ax: figures.speed_map(_rows(), ax=ax),
        "tracks": lambda ax: figures.tracks(run, ax=ax),
        "torques_over_period": lambda ax: figures.torques_over_period({"a": (run.t, run.tau)}, ax=ax),
        "ks_curve": lambda ax: figures.ks_curve(
            [{"k_s": 1.0, "optimized_speed": 0.6, "scaling_only_speed": 0.6},
             {"k_s": 2.0, "optimized_speed": 0.7, "scaling_only_speed": 0.65}], ax=ax),
        "joint_angles": lambda ax: figures.joint_angles(gait, modified=gait.with_fluke(1.5, 0.4), ax=ax),
    }


@pytest.mark.parametrize("name", ["speed_map", "tracks", "torques_over_period", "ks_curve", "joint_angles"])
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
