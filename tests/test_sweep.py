"""Sweeps (robodolphin.sweep and its store): thread-count independence, resume after a kill (the file
state a kill leaves), torn and malformed rows, another grid refused, another chain length."""

from __future__ import annotations

import math

import numpy as np
import pytest

import robodolphin as rd
from robodolphin import sweep as sw
from helpers import assert_rows_equal, assert_same_except_wall_time


# --------------------------------------------------------------------------
# 2. thread-count independence
# --------------------------------------------------------------------------
@pytest.mark.parametrize("both", [True, False], ids=["both-objectives", "steady-only"])
def test_sweep_same_numbers_with_1_and_2_threads(cfg_fast, both):
    settings = sw.settings_from_config(cfg_fast, "steady", both=both)
    pts = sw.grid_points([0.5, 1.0], [0.0, 20.0, 40.0, 60.0])
    r1 = sw.run_sweep(cfg_fast, pts, settings, jobs=1, progress=False)
    r2 = sw.run_sweep(cfg_fast, pts, settings, jobs=2, progress=False)
    assert [(r["k_amp"], r["psi_deg"]) for r in r1] == pts
    assert_rows_equal(r1, r2)
    for r in r1:
        assert r["status"] in ("newton", "integration"), r
        assert math.isfinite(r["steady_speed"])
        assert math.isfinite(r["mean_speed_from_rest"]) == both
    # The C++ sweep entry alone, without chains, is thread-count independent too.
    robot = rd.config.robot(cfg_fast)
    base = rd.config.core_gait(rd.config.base_gait(cfg_fast))
    assert_rows_equal(sw.evaluate_points(robot, base, pts, settings, threads=1),
                      sw.evaluate_points(robot, base, pts, settings, threads=2))


def test_resume_of_a_steady_only_sweep_keeps_the_numbers(tmp_path, cfg_fast):
    """Steady-only sweeps warm-start neighbouring points; a resumed run must
    still give the uninterrupted numbers.  The interruption is the file state
    a kill leaves: sweep.json and the first rows of sweep.csv."""
    settings = sw.settings_from_config(cfg_fast, "steady", both=False)
    pts = sw.grid_points([0.5, 1.0], list(np.linspace(0.0, 50.0, 6)))
    full_dir = tmp_path / "full"
    stats: dict = {}
    full = sw.run_sweep(cfg_fast, pts, settings, jobs=2, out_dir=str(full_dir), progress=False, stats=stats)
    assert stats == {"computed": len(pts), "resumed": 0}
    part = tmp_path / "part"
    part.mkdir()
    (part / "sweep.json").write_text((full_dir / "sweep.json").read_text())
    text = (full_dir / "sweep.csv").read_text()
    lines = text.splitlines(keepends=True)
    (part / "sweep.csv").write_text("".join(lines[: 1 + 8]))
    stats = {}
    resumed = sw.run_sweep(cfg_fast, pts, settings, jobs=1, out_dir=str(part), progress=False, stats=stats)
    assert stats["computed"] + stats["resumed"] == len(pts)
    assert 0 < stats["resumed"] <= 8
    assert_rows_equal(resumed, full)
    assert_same_except_wall_time(part / "sweep.csv", full_dir / "sweep.csv")


def test_a_torn_last_row_is_recomputed_not_trusted(tmp_path, cfg_fast):
    """A crash mid-append leaves a last line without its newline: it is not a
    finished row.  The resumed sweep recomputes that chunk and ends equal to
    the uninterrupted one; malformed rows elsewhere are not trusted either."""
    settings = sw.settings_from_config(cfg_fast, "steady", both=False, chunk=2)
    pts = sw.grid_points([1.0], [0.0, 10.0, 20.0, 30.0])
    full_dir = tmp_path / "full"
    full = sw.run_sweep(cfg_fast, pts, settings, jobs=1, out_dir=str(full_dir), progress=False)
    torn = tmp_path / "torn"
    torn.mkdir()
    (torn / "sweep.json").write_text((full_dir / "sweep.json").read_text())
    lines = (full_dir / "sweep.csv").read_text().splitlines(keepends=True)
    (torn / "sweep.csv").write_text("".join(lines[:4]) + lines[4][:60])  # rows 1-3 whole, row 4 cut
    stats: dict = {}
    again = sw.run_sweep(cfg_fast, pts, settings, jobs=1, out_dir=str(torn), progress=False, stats=stats)
    assert stats == {"computed": 2, "resumed": 2}
    assert_rows_equal(again, full)
    assert_same_except_wall_time(torn / "sweep.csv", full_dir / "sweep.csv")
    # A whole line with a wrong field count or status is skipped as well.
    bad = lines[0] + lines[1] + lines[2].replace(",newton,", ",garbage,") + "1.0,2.0\n"
    (torn / "sweep.csv").write_text(bad)
    assert [r["psi_deg"] for r in sw.read_rows(str(torn / "sweep.csv"))] == [0.0]


def test_resume_with_another_grid_is_refused(tmp_path, cfg_fast):
    """Rows of one grid must not be mixed into (or dropped for) another."""
    settings = sw.settings_from_config(cfg_fast, "steady", both=False)
    out = str(tmp_path / "sw")
    sw.run_sweep(cfg_fast, sw.grid_points([1.0], [0.0, 15.0, 30.0]), settings, out_dir=out, progress=False)
    before = (tmp_path / "sw" / "sweep.csv").read_text()
    with pytest.raises(rd.ConfigError, match="grid"):
        sw.run_sweep(cfg_fast, sw.grid_points([1.0], [0.0]), settings, out_dir=out, progress=False)
    assert (tmp_path / "sw" / "sweep.csv").read_text() == before


THREE_LINKS = [
    "robot.mass=[7.23, 0.169, 0.4845]", "robot.length=[0.36, 0.20, 0.12]",
    "robot.inertia=[8.9652e-2, 6.5e-4, 1.45e-3]", "robot.area=[6.72e-2, 8.51e-3, 3.24e-2]",
    "robot.mass_centre=[0.5, 0.5, 0.25]", "robot.hydro_centre=[0.5, 0.5, 0.25]",
    "hydro.C_N=[0.5, 1.28, 1.28]", "sim.periods=10",
]


def test_three_link_robot_sweeps_with_one_torque_column_per_joint(tmp_path):
    """Another chain length (links3 is compiled in) end to end: the CSV has tau1, tau2
    and no tau3, and it resumes like the default one."""
    cfg = rd.load_config(overrides=THREE_LINKS)
    settings = sw.settings_from_config(cfg, "steady", both=False)
    pts = sw.grid_points([1.0], [0.0, 20.0])
    out = str(tmp_path / "three")
    rows = sw.run_sweep(cfg, pts, settings, out_dir=out, progress=False)
    header = (tmp_path / "three" / "sweep.csv").read_text().splitlines()[0].split(",")
    assert header == list(sw.columns(2)) and "tau3_amplitude" not in header
    assert all(r["status"] == "newton" and math.isfinite(r["tau2_amplitude"]) for r in rows)
    stats: dict = {}
    again = sw.run_sweep(cfg, pts, settings, out_dir=out, progress=False, stats=stats)
    assert stats == {"computed": 0, "resumed": 2}
    assert_rows_equal(again, rows)
