"""robodolphin.gait.export: the servo joint table and the gait summary."""

import csv
import json
import math

import numpy as np
import pytest

from robodolphin import gait

LENGTHS = [0.36, 0.10, 0.10, 0.12]
LR = sum(LENGTHS)


# --------------------------------------------------------------------------
# export and figure
# --------------------------------------------------------------------------
def read_csv(path):
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    return rows[0], np.array(rows[1:], dtype=float)


def test_joint_table_from_profile(default_gait, tmp_path):
    g = default_gait
    p = gait.write_joint_table(g, tmp_path / "table.csv")
    header, data = read_csv(p)
    assert header == ["i", "t_s", "theta2_deg", "theta3_deg", "theta4_deg",
                      "theta2_rad", "theta3_rad", "theta4_rad"]
    assert data.shape == (100, 8)
    np.testing.assert_array_equal(data[:, 0], np.arange(100))
    np.testing.assert_allclose(data[:, 1], g.samples.t, rtol=1e-15)
    np.testing.assert_allclose(data[:, 5:], g.theta(g.samples.t), rtol=0, atol=1e-15)
    np.testing.assert_allclose(data[:, 2:5], np.degrees(data[:, 5:]), rtol=1e-14)
    # smooth profile vs samples: different only by the truncation error
    assert np.max(np.abs(data[:, 5:] - g.samples.theta)) < gait.TRUNCATION_ERROR_BOUND
    # another M
    _, d2 = read_csv(gait.write_joint_table(g, tmp_path / "t2.csv", samples=20))
    assert d2.shape == (20, 8)


def test_joint_table_from_samples(default_gait, tmp_path):
    gs = default_gait.samples
    _, data = read_csv(gait.write_joint_table(gs, tmp_path / "s.csv"))
    np.testing.assert_array_equal(data[:, 5:], gs.theta)  # repr round-trips exactly


def test_summary(default_gait):
    s = gait.gait_summary(default_gait)
    amp = default_gait.amplitudes()
    b = amp[-1]
    assert s["fluke_amplitude_rad"] == b
    assert s["fluke_amplitude_deg"] == pytest.approx(math.degrees(b), rel=1e-15)
    assert s["ks_max"] == pytest.approx(0.5 * math.pi / b, rel=1e-15)
    assert s["joints"] == [2, 3, 4]
    np.testing.assert_allclose(s["amplitude_deg"], np.degrees(amp), rtol=1e-15)
    np.testing.assert_allclose(s["phase_deg"], np.degrees(default_gait.phases()), rtol=1e-15)
    assert 5.0 < s["fluke_amplitude_deg"] < 30.0  # a plausible fluke swing
    json.dumps(s)  # JSON-serializable
    assert gait.gait_summary(default_gait.with_fluke(0.0, 0.0))["ks_max"] is None
