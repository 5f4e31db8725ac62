"""``robodolphin gait``: the body-wave fit's servo table, summary and figure from the command line."""

import csv
import json
import math

import numpy as np
import pytest

from robodolphin import gait
from robodolphin.cli import main

LENGTHS = [0.36, 0.10, 0.10, 0.12]


def read_csv(path):
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    return rows[0], np.array(rows[1:], dtype=float)


def run(argv):
    return main(["gait", *map(str, argv)])


def test_writes_files_and_json(tmp_path, capsys, default_gait):
    out = tmp_path / "out"
    assert run(["--out", out, "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    ref = gait.gait_summary(default_gait)
    assert summary["fluke_amplitude_deg"] == pytest.approx(ref["fluke_amplitude_deg"], rel=1e-14)
    assert summary["ks_max"] == pytest.approx(ref["ks_max"], rel=1e-14)
    for name in ("joint_table.csv", "gait.json", "joint_angles.png"):
        assert (out / name).stat().st_size > 0
    doc = json.loads((out / "gait.json").read_text())
    assert doc["config"]["robot"]["length"] == LENGTHS
    assert doc["config"]["gait"]["harmonics"] == gait.DEFAULT_HARMONICS
    assert doc["provenance"]["config"] == doc["config"]
    np.testing.assert_allclose(doc["coefficients"]["coeffs"], default_gait.coeffs, atol=0)


def test_modified_fluke_and_overrides(tmp_path, capsys):
    out = tmp_path / "o"
    assert run(["--out", out, "--k-amp", "2", "--psi-deg", "25",
                "--set", "gait.harmonics=9", "--set", "wave.f=2.0"]) == 0
    text = capsys.readouterr().out
    assert "fluke amplitude" in text
    doc = json.loads((out / "gait.json").read_text())
    assert doc["config"]["wave"]["f"] == 2.0
    assert doc["config"]["gait"]["harmonics"] == 9
    g = gait.FourierGait.from_dict(doc["coefficients"])
    base = gait.FourierGait.from_dict(doc["base_coefficients"])
    assert g.omega == pytest.approx(2 * math.pi * 2.0)
    np.testing.assert_allclose(g.coeffs, base.with_fluke(2.0, math.radians(25)).coeffs, atol=1e-15)
    assert doc["summary"]["commanded_fluke_amplitude_rad"] == pytest.approx(
        2 * doc["summary"]["fluke_amplitude_rad"], rel=1e-12)
    # the servo table holds the commanded (modified) gait
    header, data = read_csv(out / "joint_table.csv")
    np.testing.assert_allclose(data[:, -1], g.theta(data[:, 1])[:, -1], atol=1e-15)


def test_five_link_robot(tmp_path, capsys):
    """Every per-link key takes five entries; the table gets one column pair per joint."""
    five = {"mass": [7.0, 0.08, 0.08, 0.08, 0.48], "length": [0.3, 0.1, 0.1, 0.1, 0.12],
            "inertia": [0.09, 3e-5, 3e-5, 3e-5, 1.4e-3], "area": [0.067, 4e-3, 4e-3, 4e-3, 0.032],
            "mass_centre": [0.5, 0.5, 0.5, 0.5, 0.25], "hydro_centre": [0.5, 0.5, 0.5, 0.5, 0.25]}
    sets = [f"robot.{k}={v}" for k, v in five.items()] + ["hydro.C_N=[0.5, 1.28, 1.28, 1.28, 1.28]"]
    assert run(["--out", tmp_path, "--json", *[a for s in sets for a in ("--set", s)]]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["joints"] == [2, 3, 4, 5]
    header, data = read_csv(tmp_path / "joint_table.csv")
    assert header[-1] == "theta5_rad" and data.shape == (100, 10)


def test_config_file(tmp_path, capsys):
    cfg = tmp_path / "c.toml"
    cfg.write_text("[wave]\nf = 1.5\n[gait]\nsamples = 40\nharmonics = 7\n[hydro]\nrho = 1025.0\n")
    assert run(["--config", cfg, "--out", tmp_path / "o", "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["frequency_hz"] == 1.5 and summary["samples"] == 40
    assert summary["harmonics"] == 7


@pytest.mark.parametrize("argv,key", [
    (["--set", "wave.frequency=2"], "wave.frequency"),
    (["--set", "gait.harmonic=3"], "gait.harmonic"),
    (["--set", "hydro.nope=1000"], "hydro.nope"),
    (["--set", "wave.f=-1"], "wave.f"),
    (["--set", "wave.hn_over_ht=2.5"], "wave.hn_over_ht"),
    (["--set", "gait.samples=5"], "gait.samples"),
    (["--set", "gait.harmonics=50"], "gait.harmonics"),
    (["--set", "robot.length=[0.36, -0.1, 0.1, 0.12]"], "robot.length"),
    (["--set", "wave.f=abc"], "wave.f"),
    (["--set", "wave.f"], "wave.f"),
    (["--k-amp", "-1"], "k_amp"),
])
def test_bad_values_return_2(tmp_path, capsys, argv, key):
    assert run(["--out", tmp_path / "o", *argv]) == 2
    err = capsys.readouterr().err
    assert key in err
    assert not (tmp_path / "o" / "gait.json").exists()


def test_bad_config_file(tmp_path, capsys):
    cfg = tmp_path / "bad.toml"
    cfg.write_text("[wave]\nspeed = 4.3\n")
    assert run(["--config", cfg, "--out", tmp_path]) == 2
    assert "wave.speed" in capsys.readouterr().err
    assert run(["--config", tmp_path / "missing.toml", "--out", tmp_path]) == 2


def test_usage_error_returns_2(capsys):
    assert run([]) == 2  # --out is required
    assert "--out" in capsys.readouterr().err
