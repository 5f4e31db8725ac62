"""Spatial robots downstream (issue #19 items 4-5, #20 item 2): the gait keys through --set, --vary,
optimize and pareto; sweeps with the path's columns, the store, threads and a Dask worker's chunk with
identical numbers; the turn read from the steady cycle, checked against the motion itself; series.npz's
quaternions; the MJCF export against the core's numbers (and MuJoCo's, when installed)."""

from __future__ import annotations

import json
import math
import xml.etree.ElementTree as ET

import numpy as np
import pytest

import robodolphin as rd
from robodolphin import evaluate, point, study, vary
from robodolphin import sweep as sw
from helpers import read_csv, run_cli, run_json

AXES = '["pitch", "yaw", "pitch"]'
FAST = [f"robot.joint_axes={AXES}", "sim.periods=4"]


@pytest.fixture(scope="module")
def cfg():
    return rd.load_config(overrides=FAST)


@pytest.fixture(scope="module")
def steady_settings(cfg):
    return sw.settings_from_config(cfg, "turn-rate", both=False)


def test_the_spatial_gait_keys_are_varied_element_by_element(cfg):
    c = vary.config_of(cfg, ["gait.bias_deg[1]", "gait.lateral_amp_deg[1]", "gait.lateral_phase_deg[1]",
                             "flippers.starboard_deg[0]"], [5.0, 3.0, 90.0, -4.0])
    assert c["gait"]["bias_deg"] == [0.0, 5.0, 0.0] and c["gait"]["lateral_amp_deg"] == [0.0, 3.0, 0.0]
    assert c["gait"]["lateral_phase_deg"] == [0.0, 90.0, 0.0] and c["flippers"]["starboard_deg"] == [-4.0]
    rd.config.validate(c)
    assert vary.describe("gait.bias_deg[1]") == (r"joint bias of joint 2 ($\theta_{3}$)", "deg")
    assert vary.describe("flippers.port_deg[2]") == ("port flipper deflection b1", "deg")
    # the bias shifts the yaw joint by exactly its value; the lateral sinusoid is the yaw joint's own
    g0, g = rd.config.core_gait(rd.config.gait(cfg)), rd.config.core_gait(rd.config.gait(c))
    for t in np.linspace(0.0, g.period, 7):
        th0, th = g0.eval(t)[0], g.eval(t)[0]
        assert th[0] == pytest.approx(th0[0], abs=1e-15) and th[2] == pytest.approx(th0[2], abs=1e-15)
        want = math.radians(5.0) + math.radians(3.0) * math.sin(g.omega * t + math.radians(90.0))
        assert th[1] == pytest.approx(want, abs=1e-12)
    with pytest.raises(rd.ConfigError, match=r"gait.lateral_amp_deg\[0\].*pitch joint"):
        rd.config.validate(vary.config_of(cfg, ["gait.lateral_amp_deg[0]"], [2.0]))


def test_turn_objectives_need_a_spatial_robot():
    with pytest.raises(rd.ConfigError, match="turn-radius needs a spatial robot"):
        sw.settings_from_config(rd.load_config(), "turn-radius")


def test_a_pitch_only_spatial_sweep_is_the_planar_sweep():
    """The planar chain as the spatial special case, through the whole sweep (run from rest, warm starts, rows)."""
    planar = rd.load_config(overrides=["sim.periods=3"])
    spat = rd.load_config(overrides=["sim.periods=3", 'robot.joint_axes=["pitch", "pitch", "pitch"]'])
    pts = [(1.0, 0.0), (1.0, 25.0)]
    for both in (True, False):  # from rest and steady (independent points), then steady-only (a warm-start chain)
        st = sw.settings_from_config(planar, "steady", both=both)
        a = sw.run_sweep(planar, pts, st, progress=False)
        b = sw.run_sweep(spat, pts, st, progress=False)
        for ra, rb in zip(a, b):
            for k in ("steady_speed", "tau1_amplitude", "tau3_amplitude", "mean_power_w", "fluke_amplitude_deg"):
                assert rb[k] == pytest.approx(ra[k], rel=1e-6), k
            if both:
                assert rb["mean_speed_from_rest"] == pytest.approx(ra["mean_speed_from_rest"], rel=1e-6)
                # 3 periods from rest settle in neither (NaN in both), or in both alike
                assert rb["settle_time_s"] == pytest.approx(ra["settle_time_s"], rel=1e-9, abs=1e-9, nan_ok=True)
            assert rb["turn_radius_m"] > 1e6 and abs(rb["heading_change_deg_per_period"]) < 1e-9


def test_the_turn_radius_is_the_circle_the_steady_motion_draws(cfg):
    """R = d_h / (2 sin(|dpsi|/2)) and dpsi / T, against O1's positions over three steady periods: each
    period end lies on one circle of that radius (fitted here), and the heading turns by dpsi each period."""
    c = vary.config_of(cfg, ["gait.bias_deg[1]"], [6.0])
    pt = study.study_point(c, 1.0, 0.0, periods=4, samples_per_period=5)
    s = pt["summary"]
    assert s["status"] in ("newton", "integration")
    T = s["period_s"]
    y0 = pt["cycle"].q[0, :7].tolist() + pt["cycle"].u[0, :6].tolist()  # (r, quaternion, v, w)
    run = rd.simulate(c, robot=pt["robot"], gait=pt["gait"], periods=3, samples_per_period=1, y0=y0)
    ends = run.q[:, [0, 2]]  # O1 in the horizontal plane at each period's start
    A = np.column_stack([2 * ends[:, 0], 2 * ends[:, 1], np.ones(len(ends))])
    (cx, cz, k), *_ = np.linalg.lstsq(A, (ends ** 2).sum(axis=1), rcond=None)
    radius = math.sqrt(k + cx * cx + cz * cz)
    np.testing.assert_allclose(np.hypot(ends[:, 0] - cx, ends[:, 1] - cz), radius, rtol=1e-6)  # one circle
    assert s["steady_turn_radius_m"] == pytest.approx(radius, rel=1e-5)
    assert s["steady_turn_rate_deg_s"] == pytest.approx(s["steady_heading_change_deg_per_period"] / T, rel=1e-12)
    heading = np.degrees(run.summary["period_heading_change"])
    np.testing.assert_allclose(heading, s["steady_heading_change_deg_per_period"], rtol=1e-5)
    assert s["steady_turn_radius_body_lengths"] == pytest.approx(radius / sum(c["robot"]["length"]), rel=1e-5)


def test_a_spatial_sweep_maps_the_turn_against_the_bias_mirrored_and_the_same_on_any_backend(cfg, steady_settings,
                                                                                               tmp_path):
    keys, pts = ["gait.bias_deg[1]"], [(-5.0,), (0.0,), (5.0,)]
    rows = sw.run_sweep(cfg, pts, steady_settings, keys=keys, jobs=2, out_dir=str(tmp_path / "s"), progress=False)
    left, straight, right = rows
    for r in rows:
        assert r["status"] in ("newton", "integration"), r["error"]
    # the zero bias swims straight: no heading change, an infinite radius
    assert abs(straight["heading_change_deg_per_period"]) < 1e-9 and straight["turn_radius_m"] > 1e6
    # a mirrored bias is a mirrored turn: equal radius, opposite rate, equal speed and torques
    assert left["turn_rate_deg_s"] == pytest.approx(-right["turn_rate_deg_s"], rel=1e-7)
    assert left["turn_radius_m"] == pytest.approx(right["turn_radius_m"], rel=1e-7)
    assert abs(right["turn_rate_deg_s"]) > 1.0
    for k in ("steady_speed", "tau1_amplitude", "tau2_amplitude", "path_speed"):
        assert left[k] == pytest.approx(right[k], rel=1e-6), k
    for r in rows:  # a yaw bias turns in the horizontal plane (to the shooting's tolerance, 1e-8)
        assert abs(r["depth_change_per_period_m"]) < 1e-8 and abs(r["steady_path_pitch_deg"]) < 1e-5
    # the store holds the rows; a rerun resumes every point; one thread and a Dask worker's chunk agree exactly
    stats = {}
    again = sw.run_sweep(cfg, pts, steady_settings, keys=keys, jobs=1, out_dir=str(tmp_path / "s"), progress=False,
                         stats=stats)
    assert stats["resumed"] == 3 and stats["computed"] == 0
    one = sw.run_sweep(cfg, pts, steady_settings, keys=keys, jobs=1, progress=False)
    plan = sw.plan_sweep(cfg, pts, steady_settings, keys=keys)  # what a Dask worker is handed, chunk by chunk
    chunk = [r for first, tasks in plan.tasks() for _, r in evaluate.compute_chunk(
        plan.groups, plan.keys, plan.settings.as_dict(), first, tasks)]
    for a, b, c_, d in zip(rows, again, one, chunk):
        for col in point.columns(3, keys, spatial=True):
            if col != "wall_time_s":
                assert json.dumps(a[col]) == json.dumps(b[col]) == json.dumps(c_[col]) == json.dumps(d[col]), col
    header, _ = read_csv(tmp_path / "s" / "sweep.csv")
    assert header == list(point.columns(3, keys, spatial=True)) and "turn_radius_m" in header
    back = sw.read_csv_rows(str(tmp_path / "s" / "sweep.csv"), 3, keys)
    assert back[2]["turn_rate_deg_s"] == pytest.approx(right["turn_rate_deg_s"], rel=1e-12)
    # the gridded form (sweep.nc's) carries the path's columns with their units, and the turn's figure draws them
    from robodolphin import figures, gridded

    ds = gridded.to_dataset(rows, keys, [[p[0] for p in pts]], 3)
    xr = pytest.importorskip("xarray")  # sweep.nc's writer (h5netcdf alone) gives the same Dataset back
    stored = gridded.read_netcdf(gridded.write_grid_netcdf(rows, keys, [[p[0] for p in pts]], 3, {}, tmp_path / "t.nc"))
    xr.testing.assert_identical(stored, ds)
    assert ds["turn_rate_deg_s"].attrs["units"] == "deg/s" and ds["turn_radius_m"].attrs["units"] == "m"
    fig = figures.turn_lines(ds)
    np.testing.assert_array_equal(fig.axes[1].lines[0].get_ydata(), [r["turn_rate_deg_s"] for r in rows])
    assert np.isnan(fig.axes[0].lines[0].get_ydata()).tolist() == [False, True, False]  # straight: no radius


def _cli(capsys, args) -> tuple[int, str, str]:
    """The command line in this process (the console script's main): exit code, stdout, stderr."""
    from robodolphin import cli

    capsys.readouterr()
    code = cli.main([str(a) for a in args])
    out, err = capsys.readouterr()
    return code, out, err


def test_the_cli_sweeps_optimizes_and_ranks_the_spatial_keys(tmp_path, capsys):
    """--set, sweep --vary, optimize --objective turn-rate --max-torque and pareto on the spatial gait keys."""
    base = ["--set", f"robot.joint_axes={AXES}", "--set", "sim.periods=3", "--no-progress", "--json"]

    def run_json(args):
        code, out, err = _cli(capsys, args)
        assert code == 0, err
        return json.loads(out)

    s = run_json(["sweep", *base, "--only-objective", "--objective", "turn-rate", "--vary", "gait.bias_deg[1]=0:6:2",
                  "--vary", "flippers.starboard_deg[0]=0:5:2", "--set", "flippers.enabled=true",
                  "--out", tmp_path / "sweep"])
    assert s["points"] == 4 and s["failed"] == 0
    header, rows = read_csv(tmp_path / "sweep" / "sweep.csv")
    assert header[:2] == ["gait.bias_deg[1]", "flippers.starboard_deg[0]"] and "turn_rate_deg_s" in header
    opt = run_json(["optimize", *base, "--objective", "turn-rate", "--vary", "gait.lateral_amp_deg[1]=0:10:2",
                    "--vary", "gait.bias_deg[1]=2:8:2", "--max-torque", "1=5", "--generations", "1",
                    "--population", "4"])
    assert opt["objective"] == "turn-rate" and opt["value"] > 0 and opt["torque_amplitude_steady"][0] <= 5
    p = run_json(["pareto", *base, "--vary", "gait.lateral_phase_deg[1]=0:90:2", "--set",
                  "gait.lateral_amp_deg=[0, 4, 0]"])
    assert p["points"] == 2
    code, _, err = _cli(capsys, ["optimize", "--objective", "turn-radius", "--vary", "gait.k_amp=0.5:1:2",
                                 "--no-progress"])
    assert code == 2 and "needs a spatial robot" in err and "Traceback" not in err


def test_series_npz_holds_every_links_quaternion_with_units(cfg, tmp_path):
    c = vary.config_of(cfg, ["gait.bias_deg[1]", "gait.bias_deg[0]"], [8.0, 3.0])
    res = rd.simulate(c, periods=1, samples_per_period=20)
    res.save(tmp_path)
    with np.load(tmp_path / "series.npz") as z:
        quat, rot, q = z["quaternion"], z["rotation"], z["q"]
        units = json.loads(str(z["units"]))
    assert quat.shape == rot.shape[:2] + (4,) and units["quaternion"].startswith("1") and units["positions"] == "m"
    head = q[:, 3:7] / np.linalg.norm(q[:, 3:7], axis=1, keepdims=True)
    np.testing.assert_allclose(np.abs(np.sum(head * quat[:, 0], axis=1)), 1.0, atol=1e-12)  # the same rotation
    # each link's quaternion rotates back to its matrix (docs/model.md §14.1's R of q)
    w, x, y, zq = np.moveaxis(quat, -1, 0)
    R = np.stack([np.stack([1 - 2 * (y * y + zq * zq), 2 * (x * y - w * zq), 2 * (x * zq + w * y)], -1),
                  np.stack([2 * (x * y + w * zq), 1 - 2 * (x * x + zq * zq), 2 * (y * zq - w * x)], -1),
                  np.stack([2 * (x * zq - w * y), 2 * (y * zq + w * x), 1 - 2 * (x * x + y * y)], -1)], -2)
    np.testing.assert_allclose(R, rot, atol=1e-12)
    assert np.any(np.abs(quat[:, 1:, 2]) > 1e-3)  # the yawed links are not in the plane


def test_export_mjcf_writes_the_cores_links_joints_and_inertias(tmp_path):
    out = tmp_path / "robot.xml"
    s = run_json(["export-mjcf", "--set", 'robot.joint_axes=["pitch", "yaw", "roll"]', "--out", out])
    cfg = rd.load_config(overrides=['robot.joint_axes=["pitch", "yaw", "roll"]'])
    robot = rd.config_robot(cfg)
    assert s["joint_axes"] == ["pitch", "yaw", "roll"] and s["total_mass_kg"] == pytest.approx(robot.total_mass)
    root = ET.parse(out).getroot()
    bodies = root.findall(".//body")
    assert [b.get("name") for b in bodies] == ["link1", "link2", "link3", "link4"]
    axes = [tuple(map(float, j.get("axis").split())) for j in root.findall(".//joint")]
    assert axes == [(0, 0, 1), (0, 1, 0), (1, 0, 0)] and root.find(".//freejoint") is not None
    inert = [b.find("inertial") for b in bodies]
    mass = [float(i.get("mass")) for i in inert]
    diag = np.array([[float(v) for v in i.get("diaginertia").split()] for i in inert])
    assert mass == robot.model_parameter("m")
    np.testing.assert_array_equal(diag, np.column_stack([robot.model_parameter(p) for p in ("Ixx", "Iyy", "Izz")]))
    np.testing.assert_array_equal(diag[:, 2], cfg["robot"]["inertia"])  # I_zz is the planar inertia
    bad = run_cli(["export-mjcf", "--out", tmp_path / "planar.xml"])
    assert bad.returncode == 2 and "needs a spatial robot" in bad.stderr
    mujoco = pytest.importorskip("mujoco")  # the bench extra
    m = mujoco.MjModel.from_xml_path(str(out))
    assert m.nbody == 5 and m.njnt == 4 and m.nv == 9
    assert sum(m.body_mass) == pytest.approx(robot.total_mass, rel=1e-12)
    np.testing.assert_allclose(m.body_inertia[1:], diag, rtol=1e-12)
    np.testing.assert_allclose(m.jnt_axis[1:], np.array(axes), atol=0)
    # The mass matrix at a general pose against the spatial model's (an independent algorithm: MuJoCo's CRB).
    rng = np.random.default_rng(3)
    theta = rng.uniform(-0.6, 0.6, 3)
    quat = rng.normal(size=4)
    quat /= np.linalg.norm(quat)
    d = mujoco.MjData(m)
    d.qpos[:] = [0.1, -0.2, 0.3, *quat, *theta]
    mujoco.mj_forward(m, d)
    M_mj = np.zeros((m.nv, m.nv))
    try:
        mujoco.mj_fullM(m, d, M_mj)  # MuJoCo 4
    except TypeError:
        mujoco.mj_fullM(m, M_mj, d.qM)  # MuJoCo 3
    # MuJoCo's free joint: linear velocity in N, angular in the body frame; ours: both in A_1.
    Rq = spatial_rotation(quat)
    T = np.eye(9)
    T[:3, :3] = Rq
    q = np.array([0.1, -0.2, 0.3, *quat, *theta])
    M = np.asarray(robot.model.mass_matrix(q, np.asarray(robot.p))).reshape(9, 9)
    np.testing.assert_allclose(T.T @ M_mj @ T, M, rtol=1e-10, atol=1e-12)


def spatial_rotation(q):
    w, x, y, z = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def test_the_3d_track_figure_and_the_animation_draw_the_runs_points(cfg, tmp_path):
    from robodolphin import animate, figures, spatial_animate

    c = vary.config_of(cfg, ["gait.bias_deg[1]"], [8.0])
    res = rd.simulate(c, periods=1, samples_per_period=12)
    fig = figures.track_3d(res)
    top, side = fig.axes[:2]
    o1 = res.point("O1")
    np.testing.assert_array_equal(top.lines[0].get_xydata(), o1[:, [0, 2]])  # from above: x, z
    np.testing.assert_array_equal(side.lines[0].get_xydata(), o1[:, [0, 1]])  # from the side: x, y
    with pytest.raises(ValueError, match="spatial run"):
        figures.track_3d(rd.simulate(rd.load_config(), periods=0.2, samples_per_period=10))
    clip = spatial_animate.from_result(res, title="test")
    assert clip.chain.shape == (res.t.size, 5, 3) and clip.heading[0] == pytest.approx(0.0, abs=1e-9)
    s = animate.write(clip, tmp_path / "turn.gif", fps=10, size=(320, 180), progress=False)
    assert s["frames"] == res.t.size and (tmp_path / "turn.gif").stat().st_size > 1000
