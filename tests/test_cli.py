"""Every subcommand end to end through the installed console script, with its documented outputs
parsed; a sweep killed with SIGKILL resumes to the uninterrupted result; bad input exits with code 2
and names the offending key."""

from __future__ import annotations

import json
import math
import random
import re

import numpy as np
import pytest

import robodolphin as rd
from robodolphin import _core, report
from helpers import (
    DOC_COLUMNS, FAST, GRID_TOTAL, REPO, SWEEP_CMD, assert_same_except_wall_time, is_png, read_csv, run_and_kill,
    run_cli, run_json, run_ok, stored_points,
)


# --------------------------------------------------------------------------
# 3. kill and resume
# --------------------------------------------------------------------------
def test_cli_sweep_killed_resumes_to_the_uninterrupted_result(tmp_path, reference_sweep):
    """SIGKILL at several random moments of the same sweep: every point committed before a
    kill stays as it was, each rerun computes exactly the missing points, and the final
    results equal an uninterrupted run (which used 2 threads)."""
    ref_dir, ref_summary = reference_sweep
    assert ref_summary["points"] == GRID_TOTAL
    assert ref_summary["computed"] == GRID_TOTAL and ref_summary["resumed"] == 0
    out = tmp_path / "killed"
    cmd = [*SWEEP_CMD, "--jobs", "1", "--out", str(out)]
    rng = random.Random(20261214)
    kept: dict = {}
    for attempt in range(3):
        target = len(kept) + rng.randint(1, 4)
        at_kill = run_and_kill(cmd, out, tmp_path / f"stderr{attempt}.txt", min_points=target,
                               delay=rng.uniform(0.0, 0.05))
        assert len(kept) < len(at_kill) < GRID_TOTAL
        assert all(at_kill[h] == row for h, row in kept.items()), "a committed point changed"
        kept = at_kill

    # The same command resumes and computes only what is missing.
    s = json.loads(run_ok(cmd).stdout)
    assert s["points"] == GRID_TOTAL
    assert s["resumed"] == len(kept) > 0
    assert s["computed"] == GRID_TOTAL - len(kept)
    final = stored_points(out)
    assert len(final) == GRID_TOTAL and all(final[h] == row for h, row in kept.items())
    csv_path = out / "sweep.csv"
    assert_same_except_wall_time(csv_path, ref_dir / "sweep.csv")

    # A finished sweep: nothing to compute, the export is the same.
    text = csv_path.read_text()
    s2 = json.loads(run_ok(cmd).stdout)
    assert s2["computed"] == 0 and s2["resumed"] == GRID_TOTAL
    assert csv_path.read_text() == text

    # Another configuration in the same --out is refused and changes nothing.
    bad = run_cli([*cmd, "--set", "hydro.alpha_stall_deg=14"])
    assert bad.returncode == 2, bad.stderr
    assert str(out) in bad.stderr or "--out" in bad.stderr
    assert "Traceback" not in bad.stderr
    assert stored_points(out) == final and csv_path.read_text() == text


# --------------------------------------------------------------------------
# 5. every subcommand end to end
# --------------------------------------------------------------------------
def test_cli_simulate_json_and_outputs(tmp_path, cfg_fast):
    out = tmp_path / "sim"
    s = run_json(["simulate", *FAST, "--out", out, "--json"], cwd=REPO)
    # The columns of a sweep row, by the same names (robodolphin.point), and what the run adds.
    assert list(s)[:len(DOC_COLUMNS)] == DOC_COLUMNS
    for key in ("periods", "period_s", "period_mean_speed", "torque_amplitude_from_rest", "rhs_evals"):
        assert key in s, key
    assert all(s[f"tau{k}_amplitude"] > 0 for k in (1, 2, 3))
    assert s["status"] in ("newton", "integration") and s["error"] == ""
    # Cross-checks computed here.
    robot = rd.config.robot(cfg_fast)
    gait = rd.config.gait(cfg_fast, 1.0, 0.0)
    st = _core.steady_state(robot, rd.config.core_gait(gait))
    assert s["steady_speed"] == pytest.approx(st["mean_speed"], rel=5e-9)  # both Newton-converged: 5.1e-10
    assert s["mean_power_w"] > 0
    assert s["cost_of_transport"] == pytest.approx(
        s["mean_power_w"] / (robot.total_mass * 9.81 * abs(s["steady_speed"])), rel=1e-12)
    cg = rd.config.core_gait(gait)
    fluke = [cg.eval(t)[0][-1] for t in np.linspace(0.0, cg.period, 4000, endpoint=False)]
    amp = math.degrees(0.5 * (max(fluke) - min(fluke)))
    assert s["fluke_amplitude_deg"] == pytest.approx(amp, rel=2e-6)  # 4000 samples of the fluke: 2.6e-7
    # 10 periods from rest: still accelerating, so no settle time (JSON null) and a warning saying how far it got.
    assert s["settle_time_s"] is None and s["last_period_speed_from_rest"] < 0.95 * s["steady_speed"]
    assert [w.split(":")[0] for w in s["warnings"]] == ["not settled"]
    assert 0 < s["mean_speed_from_rest"] < s["steady_speed"]

    header, rows = read_csv(out / "series.csv")
    # Every column names its unit (issue 24 item 3); the fluke's force is there.
    assert header[:3] == ["t_s", "x_m", "y_m"] and "u1_m_s" in header and "tau1_n_m" in header
    assert {"theta1_rad", "u3_rad_s", "u1dot_m_s2", "u3dot_rad_s2", "alpha_rad", "J4_x_m", "fluke_force_x_n",
            "power_w"} <= set(header)
    data = np.array(rows, dtype=float)
    t, x = data[:, 0], data[:, 1]
    assert t[0] == 0.0 and np.all(np.diff(t) > 0)
    assert t[-1] == pytest.approx(10 / cfg_fast["wave"]["f"], rel=1e-9)
    assert x[-1] / t[-1] == pytest.approx(s["mean_speed_from_rest"], rel=1e-9)

    doc = json.loads((out / "summary.json").read_text())
    prov = doc["provenance"]
    assert re.fullmatch(r"[0-9a-f]{40}(-dirty)?", prov["git_revision"]), prov["git_revision"]
    for k in ("robodolphin", "numpy", "scipy", "sympy", "python"):
        assert isinstance(prov[k], str) and prov[k]
    assert prov["config"] == json.loads(json.dumps(cfg_fast))
    assert doc["steady_speed"] == s["steady_speed"]
    for png in ("speeds.png", "tracks.png", "torques.png", "phase_portrait.png", "joint_angles.png"):
        assert is_png(out / png), png


def test_cli_sweep_writes_the_documented_csv(reference_sweep):
    out, summary = reference_sweep
    header, rows = read_csv(out / "sweep.csv")
    assert header == DOC_COLUMNS
    k = np.linspace(0.5, 1.0, 4)
    p = np.linspace(0.0, 50.0, 6)
    got = [(float(r[0]), float(r[1])) for r in rows]
    assert got == [(a, b) for a in k for b in p]  # grid order
    col = {c: i for i, c in enumerate(header)}
    for r in rows:
        assert r[col["status"]] in ("newton", "integration"), r
        assert math.isfinite(float(r[col["steady_speed"]]))
        assert math.isfinite(float(r[col["mean_speed_from_rest"]]))
        assert r[col["error"]] == ""
    best = max(rows, key=lambda r: float(r[col["steady_speed"]]))
    assert summary["best"]["speed"] == float(best[col["steady_speed"]])
    meta = json.loads((out / "sweep.json").read_text())
    assert {"config", "settings", "provenance"} <= set(meta)
    assert is_png(out / "speed_map.png")


def test_cli_optimize_json(tmp_path):
    s = run_json(["optimize", *FAST, "--k-amp", "0.5:1:2", "--psi-deg", "0:30:2", "--jobs", "2",
                  "--no-progress", "--out", tmp_path / "opt", "--json"])
    assert 0.5 <= s["k_amp"] <= 1.0 and 0.0 <= s["psi_deg"] <= 30.0
    assert math.isfinite(s["speed"]) and s["speed"] >= s["grid_best"]["speed"]
    assert json.loads((tmp_path / "opt" / "optimum.json").read_text())["speed"] == s["speed"]
    assert is_png(tmp_path / "opt" / "optimize_map.png")


def test_cli_ks_study_json(tmp_path):
    s = run_json(["ks-study", *FAST, "--ks", "1:2:2", "--k-amp-count", "2", "--psi-deg", "0:30:2",
                  "--jobs", "2", "--no-progress", "--out", tmp_path / "ks", "--json"])
    rows = s["rows"]
    assert [r["k_s"] for r in rows] == [1.0, 2.0]
    for r in rows:
        assert 0.0 <= r["k_amp"] <= r["k_s"] and 0.0 <= r["psi_deg"] <= 30.0
        # (k_s, 0) is on the grid, so optimizing cannot lose to amplitude scaling alone.
        assert r["optimized_speed"] >= r["scaling_only_speed"]
    best = max(rows, key=lambda r: r["optimized_speed"])
    assert (s["k_amp"], s["psi_deg"], s["speed"]) == (best["k_amp"], best["psi_deg"], best["optimized_speed"])
    assert s["ks_max"] > 2
    assert (tmp_path / "ks" / "ks_study.csv").is_file()
    assert is_png(tmp_path / "ks" / "ks_study.png")


def test_cli_derive(tmp_path):
    out = tmp_path / "der"
    run_ok(["derive", "--links", "3", "--out", out])
    for name in ("links3.cpp", "links3.hpp"):
        text = (out / name).read_text()
        assert text.startswith("// DO NOT EDIT"), name
        assert len(text) > 1000
    assert "links3.hpp" in (out / "links3.cpp").read_text()


def test_cli_gait(tmp_path):
    out = tmp_path / "gait"
    s = run_json(["gait", "--out", out, "--json"])
    assert s["fluke_amplitude_deg"] == pytest.approx(
        rd.gait.gait_summary(rd.config.base_gait(rd.load_config()))["fluke_amplitude_deg"], rel=1e-12)
    assert 5 < s["fluke_amplitude_deg"] < 30
    assert is_png(out / "joint_angles.png")
    header, rows = read_csv(out / "joint_table.csv")
    assert len(rows) >= 10


def test_cli_report_quick(quick_report):
    out = quick_report
    md = (out / "report.md").read_text()
    assert md.startswith("# ") and "k_s" in md
    for n in (*range(3, 10), 11):
        figs = sorted(out.glob(f"fig{n}_*.png"))
        assert figs, f"fig{n} missing"
        assert all(is_png(f) for f in figs)
    doc = json.loads((out / "report.json").read_text())
    assert math.isfinite(doc["baseline"]["steady_speed"])
    assert doc["ks1_optimum"]["speed"] >= doc["ks1_optimum"]["grid_best"]["speed"]
    # The whole gait and the fluke alone, under the baseline's torques: neither loses to the baseline.
    g = doc["gait_study"]
    limits = list(g["limits"].values())
    for name in ("fluke_only", "whole_gait"):
        assert g[name]["steady_speed"] >= g["baseline"]["steady_speed"]
        assert all(t <= lim for t, lim in zip(g[name]["torque_amplitude_steady"], limits))
    assert "## The whole gait against the fluke alone" in md and "## Speed against efficiency" in md
    # The readings of the paper: every reading's row.
    from robodolphin import reconcile

    rec = doc["reconcile"]
    assert [r["name"] for r in rec["rows"]] == [r.name for r in reconcile.readings()]
    assert "## Readings of the paper" in md and "| **paper** |" in md
    assert (out / "reconcile" / "reconcile.csv").is_file()
    assert doc["sections"] == list(report.NAMES) and set(doc["timing_s"]) >= set(report.NAMES)
    # Turning (issue #20 item 4): the bias curve, the fastest tight turn, the C-turn, the dolphins' row.
    tr = doc["turning"]
    assert tr["curve"][0]["bias_deg"] == 0 and tr["curve"][0]["turn_radius_m"] is None  # straight: inf, null in JSON
    assert all(r["turn_rate_deg_s"] < 0 for r in tr["curve"][1:])  # a positive bias turns to starboard
    best = tr["fastest_tight"]
    assert best is None or (best["turn_radius_body_lengths"] <= tr["tight_body_lengths"] and best["within_torque_limits"])
    assert tr["c_turn"]["speed_before_m_s"] == pytest.approx(tr["curve"][0]["speed_along_path_m_s"], rel=1e-9)
    assert "## Turning" in md and "| live dolphins (issue #20) |" in md
    assert is_png(out / "fig13_turn_vs_bias.png") and is_png(out / "fig14_c_turn.png")


def test_cli_report_runs_the_sections_asked_for(tmp_path):
    """A section alone (and the sections it needs): its part of report.json and report.md, nothing else."""
    assert [s.name for s in report.selected(["torques"])] == ["baseline", "ks1", "ksmax", "torques"]
    out = tmp_path / "rep"
    run_ok(["report", "--quick", *FAST, "--sections", "sensitivity", "--no-progress", "--out", out])
    doc = json.loads((out / "report.json").read_text())
    assert doc["sections"] == ["sensitivity"] and "baseline" not in doc and len(doc["sensitivity"]) == 11
    md = (out / "report.md").read_text()
    assert "## Sensitivity to the assumed values" in md and "| quantity | paper |" not in md
    p = run_cli(["report", "--sections", "baseline,nonsense", "--out", tmp_path / "bad"])
    assert p.returncode == 2 and "--sections: unknown section(s) nonsense" in p.stderr and "known: baseline" in p.stderr
    assert not (tmp_path / "bad").exists()


# --------------------------------------------------------------------------
# 6. bad input
# --------------------------------------------------------------------------
SW = ["sweep", *FAST, "--k-amp", "1", "--psi-deg", "0", "--no-progress"]
BAD = [
    (["--set", "hydro.nope=1"], "hydro.nope"),
    (["--set", "robot.mass=[1,2]"], "robot."),   # the chain has 2 links; another robot key is too long
    (["--set", "robot.length=[0.3,0.1]"], "robot.length"),
    (["--k-amp", "1:0:x"], "--k-amp"),
    (["--psi-deg", "abc"], "--psi-deg"),
    (["--jobs", "0"], "--jobs"),
    (["--set", "sim.rtol=-1"], "sim.rtol"),
    (["--objective", "bogus"], "--objective"),
    (["--set", 'hydro.plate_model="x"'], "hydro.plate_model"),
]


@pytest.mark.parametrize("extra,key", BAD, ids=[" ".join(b[0]) for b in BAD])
def test_bad_sweep_input_exits_2_naming_the_key(tmp_path, extra, key):
    out = tmp_path / "bad"
    p = run_cli([*SW, "--out", out, *extra])
    assert p.returncode == 2, (p.returncode, p.stderr)
    assert key in p.stderr, p.stderr
    assert "Traceback" not in p.stderr
    assert not (out / "sweep.csv").exists()


def test_bad_robot_mass_length_names_a_per_link_key(tmp_path):
    p = run_cli([*SW, "--out", tmp_path / "bad", "--set", "robot.mass=[1,2]"])
    assert p.returncode == 2
    assert re.search(r"robot\.(mass|length)", p.stderr) and "link" in p.stderr, p.stderr


def test_oversized_work_is_refused_at_once(tmp_path):
    """A grid or a recording too large for the machine is refused with the limit named."""
    p = run_cli([*SW, "--out", tmp_path / "big", "--k-amp", "0:1:100000", "--psi-deg", "0:180:100000"])
    assert p.returncode == 2 and "points" in p.stderr and "Traceback" not in p.stderr, p.stderr
    p = run_cli([*SW, "--out", tmp_path / "big2", "--k-amp", "0:1:1000000"])
    assert p.returncode == 2 and "--k-amp" in p.stderr, p.stderr
    p = run_cli(["simulate", "--periods", "1e5"])
    assert p.returncode == 2 and "samples_per_period" in p.stderr, p.stderr


def test_bad_simulate_k_amp_exits_2():
    p = run_cli(["simulate", "--k-amp", "-1"])
    assert p.returncode == 2, p.stderr
    assert "--k-amp" in p.stderr and "Traceback" not in p.stderr
