"""``--vary``: sweeps over any numeric configuration key, gridded results (xarray / NetCDF)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import robodolphin as rd
from robodolphin import gridded, study, vary
from robodolphin import point as rpoint
from robodolphin import sweep as sw
from helpers import FAST, assert_rows_equal, read_csv, run_cli, run_json


def test_keys_and_elements():
    cfg = rd.load_config()
    assert vary.parse_key("robot.mass[3]") == ("robot", "mass", 3)
    assert vary.parse_key("hydro.alpha_stall_deg") == ("hydro", "alpha_stall_deg", None)
    out = vary.config_of(cfg, ["robot.mass[3]", "hydro.C_N[2]"], [0.5, 2.0])
    assert out["robot"]["mass"] == [7.23, 0.0845, 0.0845, 0.5]  # only that element
    assert out["hydro"]["C_N"] == [0.5, 1.28, 2.0, 1.28]
    assert cfg["robot"]["mass"][3] == 0.4845  # the base is not touched
    # An empty per-joint list stands for the identity; one element of it can be varied.
    out = vary.config_of(cfg, ["gait.amp_factor[1]"], [0.5])
    assert out["gait"]["amp_factor"] == [1.0, 0.5, 1.0]
    for bad, match in (("robot.mass[4]", "out of range"), ("robot.mass", "not a number"),
                       ("hydro.nope", "unknown key"), ("robot.mass[x]", "section.name")):
        with pytest.raises(rd.ConfigError, match=match):
            vary.config_of(cfg, [bad], [1.0])


def test_a_per_link_element_changes_only_that_element_of_the_robot():
    cfg = rd.load_config()
    robot, _ = rpoint.built(vary.config_of(cfg, ["robot.mass[3]"], [0.6]))
    assert robot.robot.mass == [7.23, 0.0845, 0.0845, 0.6]
    assert robot.robot.length == cfg["robot"]["length"] and robot.robot.inertia == cfg["robot"]["inertia"]


def test_joint_factors_and_phases_modify_the_gait_exactly(default_gait):
    cfg = rd.load_config(overrides=["gait.amp_factor=[1.0, 0.5, 1.2]", "gait.phase_deg=[0.0, 30.0, 0.0]"])
    g = rd.config.base_gait(cfg)
    omega = g.omega
    t = np.linspace(0.0, g.period, 7)
    ref = default_gait
    np.testing.assert_allclose(g.theta(t)[:, 0], ref.theta(t)[:, 0], rtol=0, atol=1e-15)
    np.testing.assert_allclose(g.theta(t)[:, 1], 0.5 * ref.theta(t + math.radians(30) / omega)[:, 1],
                               rtol=0, atol=1e-14)
    np.testing.assert_allclose(g.theta(t)[:, 2], 1.2 * ref.theta(t)[:, 2], rtol=0, atol=1e-14)
    # With the fluke modification on top: k_amp a_N theta_N(t + (phi_N + psi)/w).
    full = rd.config.gait(cfg, 2.0, 10.0)
    np.testing.assert_allclose(full.theta(t)[:, 2], 2.4 * ref.theta(t + math.radians(10) / omega)[:, 2],
                               rtol=0, atol=1e-14)
    with pytest.raises(rd.ConfigError, match="gait.amp_factor"):
        rd.config.robot(rd.load_config(overrides=["gait.amp_factor=[1.0, 2.0]"]))


def test_a_sweep_of_alpha_stall_reproduces_the_sensitivity_table():
    cfg = rd.load_config()
    values = dict(study.SENSITIVITY)["hydro.alpha_stall_deg"]
    table = [r for r in study.sensitivity(cfg) if r["key"] == "hydro.alpha_stall_deg"]
    ax = vary.Axis("hydro.alpha_stall_deg", tuple(values))
    settings = sw.settings_from_config(cfg, "steady", both=False)
    ds = sw.run_grid(cfg, [ax], settings, jobs=2, progress=False)
    assert list(ds["hydro.alpha_stall_deg"].values) == list(values)
    for r in table:
        point = ds.sel({"hydro.alpha_stall_deg": r["value"]})
        assert float(point["steady_speed"]) == r["steady_speed"], r  # point for point, bit for bit
        assert [float(point[f"tau{k}_amplitude"]) for k in (1, 2, 3)] == r["torque_amplitude_steady"]


def test_netcdf_round_trips_to_the_csv(tmp_path):
    out = tmp_path / "v"
    run_json(["sweep", *FAST, "--vary", "robot.mass[3]=0.4:0.6:2", "--psi-deg", "0:40:3", "--only-objective",
              "--no-progress", "--out", out, "--json"])
    header, rows = read_csv(out / "sweep.csv")
    assert header[:3] == ["robot.mass[3]", "k_amp", "psi_deg"]
    ds = gridded.read_netcdf(out / "sweep.nc")
    assert ds["steady_speed"].dims == ("robot.mass[3]", "gait.psi_deg")
    assert ds["steady_speed"].attrs["units"] == "m/s" and ds["robot.mass[3]"].attrs["units"] == "kg"
    assert json.loads(ds.attrs["config"])["robot"]["mass"][0] == 7.23
    col = {c: i for i, c in enumerate(header)}
    for r in rows:
        sel = ds.sel({"robot.mass[3]": float(r[col["robot.mass[3]"]]), "gait.psi_deg": float(r[col["psi_deg"]])})
        for c in ("steady_speed", "tau1_amplitude", "mean_power_w", "cost_of_transport"):
            assert float(sel[c]) == float(r[col[c]]), c  # the same 17 digits
        assert str(sel["status"].values) == r[col["status"]]


def test_threads_and_dask_give_identical_numbers_for_a_vary_sweep(tmp_path, cfg_fast):
    pytest.importorskip("dask.distributed")
    axes = [vary.Axis("hydro.C_Dx", (0.0, 0.05)), vary.Axis("gait.psi_deg", (0.0, 30.0))]
    settings = sw.settings_from_config(cfg_fast, "steady")
    pts = vary.grid(axes)
    keys = [a.key for a in axes]
    a = sw.run_sweep(cfg_fast, pts, settings, keys=keys, jobs=2, progress=False)
    b = sw.run_sweep(cfg_fast, pts, settings, keys=keys, jobs=2, progress=False, backend="dask",
                     out_dir=str(tmp_path / "d"))
    c = sw.run_sweep(cfg_fast, pts, settings, keys=keys, jobs=1, progress=False)
    assert_rows_equal(a, b)
    assert_rows_equal(a, c)
    assert [r["hydro.C_Dx"] for r in a] == [0.0, 0.0, 0.05, 0.05]


@pytest.mark.parametrize("vary_arg,needle", [
    ("hydro.e=0.5:1.5:3", "hydro.e"),
    ("robot.mass[3]=-0.1:0.5:2", "robot.mass[3]"),
    ("robot.mass[7]=0.1:0.5:2", "out of range"),
    ("hydro.colour=1:2:2", "hydro.colour"),
    ("hydro.alpha_stall_deg", "KEY=START:STOP:COUNT"),
])
def test_a_bad_value_anywhere_exits_2_before_computing(tmp_path, vary_arg, needle):
    p = run_cli(["sweep", *FAST, "--vary", vary_arg, "--no-progress", "--out", tmp_path / "bad"])
    assert p.returncode == 2, p.stderr
    assert needle in p.stderr and "Traceback" not in p.stderr
    assert not (tmp_path / "bad" / "sweep.sqlite").exists()
