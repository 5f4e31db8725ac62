"""Spatial robots from the configuration and the command line (docs/model.md §15): opting in with
robot.joint_axes, init --axes, the results' shapes and summary, and a planar configuration's
identity unchanged by the new keys."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import robodolphin as rd
from robodolphin import canonical, schema
from helpers import run_cli, run_json


def test_a_planar_configuration_is_the_configuration_it_was():
    cfg = rd.load_config()
    part = canonical.numbers_part(cfg)
    assert "joint_axes" not in part["robot"] and "flippers" in cfg and cfg["flippers"]["enabled"] is False
    for key in ("bias_deg", "lateral_amp_deg", "lateral_phase_deg"):
        assert key not in part["gait"]
    for key in schema.KEYS.values():  # every spatial key at its default is left out
        if key.spatial:
            assert key.key not in part.get(key.section, {}), key.name
    zeros = rd.load_config(overrides=["gait.bias_deg=[0, 0, 0]"])
    assert canonical.digest(canonical.numbers_part(zeros)) == canonical.digest(part)
    sp = rd.load_config(overrides=['robot.joint_axes=["pitch", "pitch", "pitch"]'])
    assert canonical.numbers_part(sp)["robot"]["joint_axes"] == ["pitch"] * 3
    assert canonical.digest(canonical.numbers_part(sp)) != canonical.digest(part)


def test_a_spatial_run_has_3d_shapes_and_a_spatial_summary():
    cfg = rd.load_config(overrides=['robot.joint_axes=["pitch", "yaw", "pitch"]', "gait.bias_deg=[0, 5, 0]"])
    res = rd.simulate(cfg, periods=3, samples_per_period=10)
    S, n = res.t.size, 4
    assert res.q.shape == (S, n + 6) and res.u.shape == (S, n + 5) and res.udot.shape == (S, n + 5)
    assert res.positions.shape == (S, 3 * n, 3) and res.link_force.shape == (S, n, 3)
    assert res.link_moment.shape == (S, n, 3) and res.rotation.shape == (S, n, 3, 3)
    R = res.rotation.reshape(-1, 3, 3)
    np.testing.assert_allclose(R @ R.transpose(0, 2, 1), np.broadcast_to(np.eye(3), R.shape), atol=1e-12)
    s = res.summary
    np.testing.assert_array_equal(s["track_end"], res.q[-1, :3])
    assert len(s["period_heading_change"]) == 3 and len(s["period_depth_change"]) == 3
    assert s["heading_change"] == pytest.approx(sum(s["period_heading_change"]), abs=1e-12)
    np.testing.assert_allclose(res.point("O1"), res.q[:, :3], rtol=0, atol=1e-14)
    cols, data = res.flat_columns()
    assert cols[:8] == ["t_s", "x_m", "y_m", "z_m", "qw", "qx", "qy", "qz"] and "nose_z_m" in cols
    assert "fluke_force_z_n" in cols and "w1dot_rad_s2" in cols
    assert len(cols) == len(data)


def test_init_with_axes_writes_a_spatial_robot_and_without_stays_planar(tmp_path):
    out = tmp_path / "spatial.toml"
    s = run_json(["init", "--links", "4", "--like", "paper", "--axes", "pitch,yaw,pitch", "--out", out])
    assert s["joint_axes"] == ["pitch", "yaw", "pitch"]
    cfg = rd.load_config(out)
    assert cfg["robot"]["joint_axes"] == ["pitch", "yaw", "pitch"]
    assert isinstance(rd.config_robot(cfg), rd._core.SpatialRobot)
    assert "[flippers]" in out.read_text()
    planar = tmp_path / "planar.toml"
    run_json(["init", "--links", "4", "--out", planar])
    text = planar.read_text()
    assert rd.load_config(planar)["robot"]["joint_axes"] == [] and "joint_axes" not in text and "[flippers]" not in text
    p = run_cli(["init", "--links", "4", "--axes", "pitch,yaw", "--out", tmp_path / "bad.toml"])
    assert p.returncode == 2 and "--axes must name one joint axis" in p.stderr and "Traceback" not in p.stderr
    # simulate takes the spatial configuration: the run from rest and the steady swim on the quotient
    d = run_json(["simulate", "--config", out, "--set", "sim.periods=8", "--set", "gait.bias_deg=[0, 4, 0]",
                  "--out", tmp_path / "run"])
    assert d["joint_axes"] == ["pitch", "yaw", "pitch"] and d["status"] in ("newton", "integration")
    assert abs(d["steady_heading_change_deg_per_period"]) > 0.01
    saved = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert saved["steady_speed"] == pytest.approx(d["steady_speed"], rel=0, abs=0)
    # with the steady turn's figures: the radius and rate from the solver's heading change and displacement
    period = d["period_s"]
    dpsi = math.radians(d["steady_heading_change_deg_per_period"])
    dx, _, dz = d["steady_displacement_per_period_m"]
    assert not d["steady_straight"]
    assert d["steady_turn_rate_deg_s"] == pytest.approx(math.degrees(dpsi) / period, rel=1e-12)
    assert d["steady_turn_radius_m"] == pytest.approx(math.hypot(dx, dz) / (2 * abs(math.sin(dpsi / 2))), rel=1e-12)
    assert d["steady_turn_radius_body_lengths"] == pytest.approx(d["steady_turn_radius_m"] / sum(cfg["robot"]["length"]))
    human = run_cli(["simulate", "--config", out, "--set", "sim.periods=8", "--set", "gait.bias_deg=[0, 4, 0]"])
    assert human.returncode == 0 and "steady turn: radius" in human.stdout and "deg/s" in human.stdout
