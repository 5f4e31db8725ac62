"""Tests of the speed-optimization layer (SPEC §6) and the command line (README).

* the periodic-steady-state solver against long integrations: the cycle
  average of u1 equals the last-period mean of a long run from rest and of a
  long run from a perturbed cycle state; the cycle is periodic, and u2
  averages to zero on it (also forward and reverse swimming);
* sweeps give the same numbers with 1 and 2 threads (both objectives and
  steady-only, where neighbouring points warm-start each other);
* a sweep killed with SIGKILL resumes: nothing finished is recomputed, the
  rows written before the kill are kept byte for byte, and the result equals
  an uninterrupted run; a finished sweep reruns with nothing to compute; a
  different configuration in the same --out is refused with exit code 2;
* the optimizer is never worse than the grid it starts from and stays inside
  its bounds (also when the best grid point is a corner of the box);
* every subcommand end to end through the installed console script, with its
  documented outputs parsed;
* bad input exits with code 2 and names the offending key;
* the Dask backend (LocalCluster, 2 worker processes) equals the threads
  backend and resumes after being killed.

Reference values are recomputed here (integrations, positions, the grid),
never copied from the code under test.
"""

from __future__ import annotations

import csv
import json
import math
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import robodolphin as rd
from robodolphin import _core
from robodolphin import sweep as sw

REPO = Path(__file__).resolve().parents[1]
EXE = str(Path(sys.executable).with_name("robodolphin"))
FAST = ["--set", "sim.periods=10"]  # a 10-period run from rest keeps the CLI runs short
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"

DOC_COLUMNS = [
    "k_amp", "psi_deg", "fluke_amplitude_deg", "steady_speed", "mean_speed_from_rest",
    "tau1_amplitude", "tau2_amplitude", "tau3_amplitude", "mean_power_w", "cost_of_transport",
    "settle_time_s", "mean_u2", "peak_alpha_deg", "status", "newton_iterations", "wall_time_s", "error",
]

# The grid shared by the resume tests (threads and Dask) and their reference run.
GRID_K = "0.5:1:4"
GRID_PSI = "0:50:6"
GRID_TOTAL = 4 * 6
SWEEP_CMD = ["sweep", *FAST, "--k-amp", GRID_K, "--psi-deg", GRID_PSI, "--chunk", "2", "--no-progress", "--json"]


# --------------------------------------------------------------------------
# helpers
# --------------------------------------------------------------------------
def run_cli(args, *, cwd=None, timeout=300):
    return subprocess.run([EXE, *map(str, args)], capture_output=True, text=True, cwd=cwd, timeout=timeout)


def run_ok(args, **kw):
    p = run_cli(args, **kw)
    assert p.returncode == 0, f"robodolphin {' '.join(map(str, args))} exited {p.returncode}:\n{p.stderr}"
    return p


def run_json(args, **kw):
    p = run_ok([*args, "--json"] if "--json" not in args else args, **kw)
    return json.loads(p.stdout)


def is_png(path) -> bool:
    path = Path(path)
    return path.is_file() and path.stat().st_size > 100 and path.read_bytes()[:8] == PNG_MAGIC


def read_csv(path):
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    return rows[0], rows[1:]


def complete_data_lines(text: str) -> list[str]:
    """The data lines of a CSV text that end with a newline (header dropped)."""
    lines = text.splitlines(keepends=True)
    return [ln for ln in lines[1:] if ln.endswith("\n")]


def assert_same_except_wall_time(path_a, path_b):
    ha, ra = read_csv(path_a)
    hb, rb = read_csv(path_b)
    assert ha == hb
    assert len(ra) == len(rb)
    wall = ha.index("wall_time_s")
    for i, (a, b) in enumerate(zip(ra, rb)):
        a2 = [v for j, v in enumerate(a) if j != wall]
        b2 = [v for j, v in enumerate(b) if j != wall]
        assert a2 == b2, f"row {i} differs:\n{a}\n{b}"


def same_value(a, b) -> bool:
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return a == b


def assert_rows_equal(rows_a, rows_b):
    assert len(rows_a) == len(rows_b)
    for i, (a, b) in enumerate(zip(rows_a, rows_b)):
        assert set(a) == set(b)
        diff = {c: (a[c], b[c]) for c in a if c != "wall_time_s" and not same_value(a[c], b[c])}
        assert not diff, f"row {i} ({a['k_amp']}, {a['psi_deg']}) differs: {diff}"


def run_and_kill(args, csv_path: Path, stderr_path: Path, timeout=120) -> str:
    """Start a sweep in its own session, SIGKILL the whole session once sweep.csv
    holds a data row, and return the file's text at the kill."""
    with open(stderr_path, "w") as err:
        proc = subprocess.Popen([EXE, *args], stdout=subprocess.DEVNULL, stderr=err, start_new_session=True)
    pgid = proc.pid
    deadline = time.monotonic() + timeout
    try:
        while proc.poll() is None and time.monotonic() < deadline:
            if csv_path.exists() and len(complete_data_lines(csv_path.read_text())) >= 1:
                os.killpg(pgid, signal.SIGKILL)
                break
            time.sleep(0.003)
        else:
            if proc.poll() is None:
                os.killpg(pgid, signal.SIGKILL)
        proc.wait(timeout=30)
    finally:
        # Reap the whole session (Dask worker processes included).
        t_end = time.monotonic() + 15
        while time.monotonic() < t_end:
            try:
                os.killpg(pgid, signal.SIGKILL)
            except ProcessLookupError:
                break
            time.sleep(0.05)
    assert proc.returncode == -signal.SIGKILL, (
        f"the sweep was not killed midway (exit {proc.returncode}); stderr:\n{stderr_path.read_text()}"
    )
    return csv_path.read_text()


@pytest.fixture(scope="module")
def cfg_fast():
    return rd.load_config(overrides=["sim.periods=10"])


@pytest.fixture(scope="module")
def robot():
    return rd.config.robot(rd.load_config())


@pytest.fixture(scope="module")
def reference_sweep(tmp_path_factory):
    """An uninterrupted CLI sweep of the resume grid (2 threads)."""
    out = tmp_path_factory.mktemp("reference")
    summary = json.loads(run_ok([*SWEEP_CMD, "--jobs", "2", "--out", out]).stdout)
    return out, summary


# --------------------------------------------------------------------------
# 1. steady solver against long integration
# --------------------------------------------------------------------------
STEADY_POINTS = [(1.0, 0.0), (0.5, 25.0), (1.0, 120.0), (3.5, 2.0)]


@pytest.mark.parametrize("k_amp,psi_deg", STEADY_POINTS)
def test_steady_cycle_matches_long_integration(robot, k_amp, psi_deg):
    cfg = rd.load_config()
    g = rd.config.core_gait(rd.config.gait(cfg, k_amp, psi_deg))
    T = 1.0 / cfg["wave"]["f"]
    assert g.period == pytest.approx(T, rel=1e-12)
    st = _core.steady_state(robot, g, rtol=1e-10, atol=1e-12)
    assert st["status"] in ("newton", "integration"), st
    v = st["mean_speed"]
    assert math.isfinite(v) and abs(v) > 0.05
    if psi_deg == 120.0:
        assert v < 0, "psi = 120 deg swims backwards (SPEC §7: negative speeds for psi in (35, 103)+)"
    else:
        assert v > 0
    z = np.asarray(st["z"], dtype=float)
    assert z.shape == (4,)

    # Periodic: one period from (0, 0, z) returns to z; x(T)/T is the cycle average,
    # y(T)/T the mean of u2, which vanishes.
    one = _core.simulate(robot, g, periods=1, record=False, rtol=1e-10, atol=1e-12, y0=[0.0, 0.0, *z])
    y_end = np.asarray(one["y_end"])
    assert np.max(np.abs(y_end[2:] - z)) < 1e-7
    assert one["duration"] == pytest.approx(T, rel=1e-12)
    assert y_end[0] / one["duration"] == pytest.approx(v, rel=1e-7)
    assert abs(y_end[1] / one["duration"]) < 1e-6
    assert abs(st["mean_u2"]) < 1e-6

    # A long run from rest settles onto the same cycle.  (0.5, 25 deg) attracts
    # slowly: about 600 periods to 1e-8; 700 periods cost < 1 s.
    rest = _core.simulate(robot, g, periods=700, record=False, rtol=1e-10, atol=1e-12)
    pm = np.asarray(rest["period_mean_speed"])
    assert len(pm) == 700
    assert pm[-1] == pytest.approx(pm[-2], rel=1e-6), "the long run has not settled"
    assert pm[-1] == pytest.approx(v, rel=1e-4)
    assert np.max(np.abs(np.asarray(rest["y_end"])[2:] - z)) < 1e-4

    # From a perturbed cycle state the flow comes back to the same cycle.
    zp = z * 1.05 + 0.01
    back = _core.simulate(robot, g, periods=300, record=False, rtol=1e-10, atol=1e-12, y0=[0.0, 0.0, *zp])
    assert back["period_mean_speed"][-1] == pytest.approx(v, rel=1e-4)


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


# --------------------------------------------------------------------------
# 3. kill and resume
# --------------------------------------------------------------------------
def test_cli_sweep_killed_resumes_to_the_uninterrupted_result(tmp_path, reference_sweep):
    ref_dir, ref_summary = reference_sweep
    assert ref_summary["points"] == GRID_TOTAL
    assert ref_summary["computed"] == GRID_TOTAL and ref_summary["resumed"] == 0
    out = tmp_path / "killed"
    csv_path = out / "sweep.csv"
    cmd = [*SWEEP_CMD, "--jobs", "1", "--out", str(out)]

    at_kill = run_and_kill(cmd, csv_path, tmp_path / "stderr.txt")
    done_lines = complete_data_lines(at_kill)
    assert at_kill.endswith("\n"), "a killed sweep left a torn row"
    assert 1 <= len(done_lines) < GRID_TOTAL
    header = at_kill.splitlines()[0].split(",")
    assert all(len(next(csv.reader([ln]))) == len(header) for ln in done_lines)

    # The same command resumes and computes only what is missing.
    s = json.loads(run_ok(cmd).stdout)
    assert s["points"] == GRID_TOTAL
    assert s["resumed"] == len(done_lines) > 0
    assert s["computed"] == GRID_TOTAL - len(done_lines) < GRID_TOTAL
    final = csv_path.read_text()
    final_lines = set(complete_data_lines(final))
    assert len(final_lines) == GRID_TOTAL
    for ln in done_lines:
        assert ln in final_lines, f"a row finished before the kill changed: {ln!r}"
    # Equal to the uninterrupted run (which used 2 threads), in grid order.
    assert_same_except_wall_time(csv_path, ref_dir / "sweep.csv")

    # A finished sweep: nothing to compute, the file is unchanged.
    s2 = json.loads(run_ok(cmd).stdout)
    assert s2["computed"] == 0 and s2["resumed"] == GRID_TOTAL
    assert csv_path.read_text() == final

    # Another configuration in the same --out is refused and changes nothing.
    bad = run_cli([*cmd, "--set", "hydro.alpha_stall_deg=14"])
    assert bad.returncode == 2, bad.stderr
    assert str(out) in bad.stderr or "--out" in bad.stderr
    assert "Traceback" not in bad.stderr
    assert csv_path.read_text() == final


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


# --------------------------------------------------------------------------
# 4. the optimizer
# --------------------------------------------------------------------------
def _check_optimum(cfg, rows, objective, bounds, settings, res):
    (k_lo, k_hi), (p_lo, p_hi) = bounds
    grid_vals = [sw.objective_value(r, objective) for r in rows]
    assert k_lo <= res["k_amp"] <= k_hi and p_lo <= res["psi_deg"] <= p_hi
    assert res["speed"] >= max(grid_vals)
    assert res["grid_best"]["speed"] == max(grid_vals)
    assert (res["row"]["k_amp"], res["row"]["psi_deg"]) == (res["k_amp"], res["psi_deg"])
    # The reported speed is what the point really gives.
    robot = rd.config.robot(cfg)
    base = rd.config.core_gait(rd.config.base_gait(cfg))
    again = sw.evaluate_points(robot, base, [(res["k_amp"], res["psi_deg"])], settings)[0]
    assert sw.objective_value(again, objective) == res["speed"]


def test_optimizer_best_grid_point_on_a_corner(cfg_fast):
    settings = sw.settings_from_config(cfg_fast, "steady")
    bounds = ((0.5, 1.0), (0.0, 30.0))
    rows = sw.run_sweep(cfg_fast, sw.grid_points([0.5, 1.0], [0.0, 30.0]), settings, jobs=2, progress=False)
    best = max(rows, key=lambda r: r["steady_speed"])
    assert (best["k_amp"], best["psi_deg"]) == (1.0, 0.0)  # the corner k_amp = k_max, psi = 0
    for objective in ("steady", "from-rest"):
        res = sw.optimize(cfg_fast, rows, objective, bounds, settings, max_evals=15)
        assert res["objective"] == objective
        _check_optimum(cfg_fast, rows, objective, bounds, settings, res)


def test_optimizer_improves_inside_the_box(cfg_fast):
    settings = sw.settings_from_config(cfg_fast, "steady")
    bounds = ((2.0, 4.0), (0.0, 10.0))
    rows = sw.run_sweep(cfg_fast, sw.grid_points([2.0, 3.0, 4.0], [0.0, 10.0]), settings, jobs=2, progress=False)
    res = sw.optimize(cfg_fast, rows, "steady", bounds, settings, max_evals=20)
    _check_optimum(cfg_fast, rows, "steady", bounds, settings, res)
    assert res["evaluations"] >= 1


# --------------------------------------------------------------------------
# 5. every subcommand end to end
# --------------------------------------------------------------------------
def test_cli_simulate_json_and_outputs(tmp_path, cfg_fast):
    out = tmp_path / "sim"
    s = run_json(["simulate", *FAST, "--out", out, "--json"], cwd=REPO)
    for key in ("steady_speed", "mean_speed_from_rest", "torque_amplitude", "settle_time_s",
                "fluke_amplitude_deg", "mean_power_w", "cost_of_transport"):
        assert key in s, key
    assert isinstance(s["torque_amplitude"], list) and len(s["torque_amplitude"]) == 3
    assert all(t > 0 for t in s["torque_amplitude"])
    assert s["steady_status"] in ("newton", "integration")
    # Cross-checks computed here.
    robot = rd.config.robot(cfg_fast)
    gait = rd.config.gait(cfg_fast, 1.0, 0.0)
    st = _core.steady_state(robot, rd.config.core_gait(gait))
    assert s["steady_speed"] == pytest.approx(st["mean_speed"], rel=1e-6)
    assert s["mean_power_w"] > 0
    assert s["cost_of_transport"] == pytest.approx(
        s["mean_power_w"] / (robot.total_mass * 9.81 * abs(s["steady_speed"])), rel=1e-12)
    cg = rd.config.core_gait(gait)
    fluke = [cg.eval(t)[0][-1] for t in np.linspace(0.0, cg.period, 4000, endpoint=False)]
    amp = math.degrees(0.5 * (max(fluke) - min(fluke)))
    assert s["fluke_amplitude_deg"] == pytest.approx(amp, rel=1e-5)
    assert 0 <= s["settle_time_s"] <= 10 / cfg_fast["wave"]["f"] + 1e-9
    assert 0 < s["mean_speed_from_rest"] < s["steady_speed"]  # 10 periods from rest: still accelerating

    header, rows = read_csv(out / "series.csv")
    assert header[:3] == ["t", "x", "y"] and "u1" in header and "tau1" in header
    data = np.array(rows, dtype=float)
    t, x = data[:, 0], data[:, 1]
    assert t[0] == 0.0 and np.all(np.diff(t) > 0)
    assert t[-1] == pytest.approx(10 / cfg_fast["wave"]["f"], rel=1e-9)
    assert x[-1] / t[-1] == pytest.approx(s["mean_speed_from_rest"], rel=1e-9)

    doc = json.loads((out / "summary.json").read_text())
    prov = doc["provenance"]
    assert re.fullmatch(r"[0-9a-f]{40}", prov["git_revision"]), prov["git_revision"]
    for k in ("robodolphin", "numpy", "scipy", "sympy", "python"):
        assert isinstance(prov[k], str) and prov[k]
    assert prov["config"] == json.loads(json.dumps(cfg_fast))
    assert doc["steady_speed"] == s["steady_speed"]
    for png in ("speeds.png", "tracks.png", "torques.png", "joint_angles.png"):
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


def test_cli_report_quick(tmp_path):
    out = tmp_path / "rep"
    run_ok(["report", "--quick", *FAST, "--jobs", "2", "--no-progress", "--out", out])
    md = (out / "report.md").read_text()
    assert md.startswith("# ") and "k_s" in md
    for n in range(3, 10):
        figs = sorted(out.glob(f"fig{n}_*.png"))
        assert figs, f"fig{n} missing"
        assert all(is_png(f) for f in figs)
    doc = json.loads((out / "report.json").read_text())
    assert math.isfinite(doc["baseline"]["steady_speed"])
    assert doc["ks1_optimum"]["speed"] >= doc["ks1_optimum"]["grid_best"]["speed"]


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


# --------------------------------------------------------------------------
# 7. the Dask backend
# --------------------------------------------------------------------------
def _have_dask() -> bool:
    try:
        import dask.distributed  # noqa: F401
    except ImportError:
        return False
    return True


@pytest.mark.skipif(not _have_dask(), reason="dask[distributed] is not installed")
def test_dask_backend_equals_threads_and_resumes_after_kill(tmp_path, reference_sweep):
    ref_dir, _ = reference_sweep
    out = tmp_path / "dask"
    csv_path = out / "sweep.csv"
    cmd = [*SWEEP_CMD, "--backend", "dask", "--jobs", "2", "--out", str(out)]

    at_kill = run_and_kill(cmd, csv_path, tmp_path / "stderr.txt")
    done_lines = complete_data_lines(at_kill)
    assert at_kill.endswith("\n")
    assert 1 <= len(done_lines) < GRID_TOTAL

    s = json.loads(run_ok(cmd).stdout)
    assert s["backend"] == "dask"
    assert s["resumed"] == len(done_lines)
    assert s["computed"] == GRID_TOTAL - len(done_lines)
    final_lines = set(complete_data_lines(csv_path.read_text()))
    assert all(ln in final_lines for ln in done_lines)
    # Every row was computed on a Dask worker; the numbers equal the threads backend's.
    assert_same_except_wall_time(csv_path, ref_dir / "sweep.csv")


def test_dask_worker_dying_mid_chunk_loses_nothing(tmp_path, cfg_fast, monkeypatch):
    """A worker that dies mid-chunk (fault injection: it computes one point and
    exits) has its chunk redone by Dask; the sweep completes with the threads
    backend's numbers and every chunk finished before is kept."""
    from robodolphin import distributed

    marker = tmp_path / "killed"
    monkeypatch.setenv(distributed.KILL_ONCE_ENV, str(marker))
    settings = sw.settings_from_config(cfg_fast, "steady", both=False, chunk=2)
    pts = sw.grid_points([0.5, 1.0], [0.0, 20.0, 40.0, 60.0])
    ref = sw.run_sweep(cfg_fast, pts, settings, jobs=1, progress=False)
    rows = sw.run_sweep(cfg_fast, pts, settings, jobs=2, out_dir=str(tmp_path / "dask"), progress=False,
                        backend="dask")
    assert marker.exists(), "the fault was not injected: no worker died"
    assert_rows_equal(rows, ref)
    assert len(sw.read_rows(str(tmp_path / "dask" / "sweep.csv"))) == len(pts)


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
