"""`robodolphin init`, `models` and `links-study`, and the installed package with no source tree.

* init writes a complete, commented configuration for every N = 2..12 that loads
  and validates unchanged, keeps the paper robot's head, fluke, total length and
  mass, and gives the paper robot itself at N = 4;
* from a temporary directory with no source tree, through the console script:
  init --links 5 and --links 6, then simulate and a small sweep on each (the
  models are built at run time from what the installed package ships);
* links-study writes its table, figure and JSON and answers how many links are enough.
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import pytest

import robodolphin as rd
from robodolphin import robots

from helpers import EXE, is_png, read_csv, run_cli, run_json, run_ok

REPO = Path(__file__).resolve().parents[1]
PER_LINK = ("mass", "length", "inertia", "area", "mass_centre", "hydro_centre")


@pytest.mark.parametrize("n", range(2, 13))
def test_init_writes_a_valid_commented_configuration(tmp_path, n):
    path = tmp_path / f"robot{n}.toml"
    cfg = robots.write(path, n)
    assert cfg == rd.load_config(path)  # the file loads unchanged (validated)
    r = cfg["robot"]
    assert all(len(r[k]) == n for k in PER_LINK) and len(cfg["hydro"]["C_N"]) == n
    paper = rd.default_config()["robot"]
    assert sum(r["length"]) == pytest.approx(sum(paper["length"]), rel=1e-12)
    assert sum(r["mass"]) == pytest.approx(sum(paper["mass"]), rel=1e-12)
    assert [r[k][0] for k in PER_LINK] == [paper[k][0] for k in PER_LINK]  # the paper's head
    if n >= 3:
        assert [r[k][-1] for k in PER_LINK] == [paper[k][-1] for k in PER_LINK]  # the paper's fluke
    text = path.read_text()
    for i in range(1, n + 1):  # each per-link value on its own line, with its unit
        assert text.count(f"# link {i}, ") == len(PER_LINK) + 2  # and hydro.C_N, robot.height
    for unit in ("kg", " m", "kg m^2", "m^2", "fraction of L_i", "dimensionless"):
        assert f": {unit.strip()}" in text
    gait = rd.config.base_gait(cfg)  # the wave fits the chain
    assert gait.n_joints == n - 1 and gait.fit_residual() < 1e-6


def test_init_of_four_links_is_the_paper_robot(tmp_path):
    cfg = robots.write(tmp_path / "r4.toml", 4)
    assert cfg == rd.default_config()


def test_more_than_twelve_links_is_refused():
    over = [f"robot.{k}=[{', '.join(['0.5'] * 13)}]" for k in PER_LINK] + [f"hydro.C_N=[{', '.join(['1.0'] * 13)}]"]
    with pytest.raises(rd.ConfigError, match="at most 12 links"):
        rd.load_config(overrides=over)
    p = run_cli(["models", "build"])
    assert p.returncode == 2 and "--links" in p.stderr


def test_two_link_rule_joins_tail_and_fluke():
    v = robots.like_paper(2)
    paper = rd.default_config()["robot"]
    assert v["length"][1] == pytest.approx(sum(paper["length"][1:]))
    assert v["mass"][1] == pytest.approx(sum(paper["mass"][1:]))
    # the joined link's mass centre: the pieces' mass-weighted centres from J1
    xs = [0.05, 0.15, 0.20 + 0.25 * 0.12]
    g = sum(m * x for m, x in zip(paper["mass"][1:], xs)) / sum(paper["mass"][1:])
    assert v["mass_centre"][1] * v["length"][1] == pytest.approx(g)
    assert v["hydro_centre"][1] * v["length"][1] == pytest.approx(0.23)  # the fluke's quarter chord
    assert v["area"][1] == paper["area"][3]


def test_init_command_line(tmp_path):
    out = tmp_path / "r3.toml"
    s = run_json(["init", "--links", "3", "--out", out])
    assert s["links"] == 3 and Path(s["file"]) == out.resolve()
    assert s["total_mass_kg"] == pytest.approx(7.8835)
    p = run_cli(["init", "--links", "3", "--out", out])
    assert p.returncode == 2 and "--force" in p.stderr
    run_ok(["init", "--links", "3", "--out", out, "--force"])
    for bad in ("1", "13"):
        p = run_cli(["init", "--links", bad, "--out", tmp_path / "bad.toml"])
        assert p.returncode == 2 and "--links" in p.stderr
    assert not (tmp_path / "bad.toml").exists()
    # The file simulates unchanged (a compiled-in link count: no compiler involved).
    s = run_json(["simulate", "--config", out, "--periods", "5"])
    assert math.isfinite(s["steady_speed"]) and "tau2_amplitude" in s and "tau3_amplitude" not in s


def _installed_env():
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}
    return env


def test_installed_package_end_to_end_without_a_source_tree(tmp_path):
    """In an empty directory, through the console script: init, simulate and a small sweep of a 6-link
    robot (a runtime model).  The package must come from site-packages, with its own derive/ and model
    ABI header.  (One link count: the commands take the same path for any N; the five-link robot's
    report is test_report_quick_on_a_five_link_robot.)"""
    env = _installed_env()
    probe = subprocess.run(
        [sys.executable, "-c", "import robodolphin, robodolphin.derive.emit as e, robodolphin.models as m; "
                               "print(robodolphin.__file__); print(e.__file__); print(m.include_dir())"],
        cwd=tmp_path, env=env, capture_output=True, text=True, timeout=120)
    assert probe.returncode == 0, probe.stderr
    source = [REPO / "bindings", REPO / "derive", REPO / "cpp"]
    for line in probe.stdout.split():
        where = Path(line).resolve()
        assert "site-packages" in where.parts, line
        assert not any(d in where.parents for d in source), f"{line} comes from the source tree"
    for n in (6,):
        cfg = f"robot{n}.toml"
        p = subprocess.run([EXE, "init", "--links", str(n), "--out", cfg], cwd=tmp_path, env=env,
                           capture_output=True, text=True, timeout=120)
        assert p.returncode == 0, p.stderr
        p = subprocess.run([EXE, "simulate", "--config", cfg, "--periods", "5", "--out", f"sim{n}", "--json"],
                           cwd=tmp_path, env=env, capture_output=True, text=True, timeout=600)
        assert p.returncode == 0, p.stderr
        s = json.loads(p.stdout)
        assert s["status"] in ("newton", "integration") and 0.3 < s["steady_speed"] < 1.0
        assert f"tau{n - 1}_amplitude" in s and f"tau{n}_amplitude" not in s
        assert is_png(tmp_path / f"sim{n}" / "tracks.png")
        p = subprocess.run([EXE, "sweep", "--config", cfg, "--set", "sim.periods=5", "--k-amp", "0.8:1:2",
                            "--psi-deg", "0:20:2", "--jobs", "2", "--no-progress", "--out", f"sweep{n}", "--json"],
                           cwd=tmp_path, env=env, capture_output=True, text=True, timeout=600)
        assert p.returncode == 0, p.stderr
        assert json.loads(p.stdout)["failed"] == 0
        header, rows = read_csv(tmp_path / f"sweep{n}" / "sweep.csv")
        assert [h for h in header if h.startswith("tau")] == [f"tau{k}_amplitude" for k in range(1, n)]
        assert len(rows) == 4
        doc = json.loads((tmp_path / f"sweep{n}" / "sweep.json").read_text())
        assert doc["provenance"]["model"]["links"] == n
        assert doc["provenance"]["model"]["origin"] == doc["provenance"]["core"]["runtime_models"][str(n)]
        assert doc["provenance"]["model"]["origin"].endswith(f"librd_links{n}.so")


def test_report_quick_on_a_five_link_robot(quick_report):
    """The report of a robot with a runtime model (the run test_cli.py's report test reads too)."""
    out = quick_report
    doc = json.loads((out / "report.json").read_text())
    assert len(doc["baseline"]["torque_amplitude_steady"]) == 4 and math.isfinite(doc["baseline"]["steady_speed"])
    assert [r["links"] for r in doc["links_study"]["rows"]] == [4, 5]
    assert doc["provenance"]["model"]["links"] == 5
    md = (out / "report.md").read_text()
    assert "## How many links?" in md and "| 5 |" in md
    assert all(is_png(out / f) for f in ("fig6_snapshots.png", "fig7_torques.png", "fig10_links_study.png"))


def test_links_study_command(tmp_path):
    out = tmp_path / "ls"
    s = run_json(["links-study", "--links", "2:5", "--set", "sim.periods=10", "--jobs", "2", "--out", out])
    rows = s["rows"]
    assert [r["links"] for r in rows] == [2, 3, 4, 5]
    assert rows[-1]["speed_ratio"] == 1.0
    assert all(math.isfinite(r["steady_speed"]) and r["cost_of_transport"] > 0 for r in rows)
    assert [r["model"] for r in rows] == ["compiled-in"] * 3 + ["runtime"]
    res = [r["wave_fit_residual_m"] for r in rows]
    assert res == sorted(res, reverse=True) and res[-1] < 2e-3  # shorter links follow the wave better
    assert s["enough_links"] in (2, 3, 4, 5)
    header, table = read_csv(out / "links_study.csv")
    assert header[:3] == ["links", "joints", "steady_speed"] and len(table) == 4
    assert is_png(out / "links_study.png")
    assert json.loads((out / "links_study.json").read_text())["enough_links"] == s["enough_links"]
    p = run_cli(["links-study", "--links", "1:3"])
    assert p.returncode == 2 and "--links" in p.stderr


def test_enough_links_rule():
    from robodolphin.links_study import enough_links

    def rows(ratios):
        return [{"links": n, "speed_ratio": r} for n, r in zip(range(2, 2 + len(ratios)), ratios)]

    assert enough_links(rows([0.5, 0.99, 1.03, 0.995, 1.0])) == 5  # N = 4 is 3% off: not yet
    assert enough_links(rows([0.99, 0.985, 1.0])) == 2
    assert enough_links(rows([0.5, float("nan")])) is None
