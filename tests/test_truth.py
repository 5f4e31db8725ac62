"""Issue 24: warnings with their evidence, one meaning per name, units in the outputs, links-study --config,
the gait frequency at fixed joint amplitudes, and the help texts."""

import argparse
import json
import math

import numpy as np
import pytest

import robodolphin as rd
from helpers import run_cli, run_json
from robodolphin import config, evidence, links_study, robots, study
from robodolphin import sweep as rsweep
from robodolphin.writers import clean


SPATIAL_PERIODS = 60  # the default run from rest


def _kinds(warnings):
    return {w.split(":")[0] for w in warnings}


# --- warnings: each fires on a case built for it, none on the paper's robot ---------------------------------------

def test_the_paper_robot_carries_no_warning():
    # simulate's point and the report's baseline point: (1, 0) of the paper preset over its 60 periods.
    s = study.study_point(rd.load_config(), 1.0, 0.0)["summary"]
    assert s["warnings"] == [] and s["stability"] == "stable"
    # It does not come within 1 % of the steady speed in 60 periods (0.98 of it): no settle time, and no
    # warning (the gap is under warnings.max_unsettled_gap).
    assert math.isnan(s["settle_time_s"])
    assert abs(s["last_period_speed_from_rest"] / s["steady_speed"] - 1) < 0.05
    # the sweep's unrecorded run and the recorded one agree to their tolerance
    assert s["last_period_speed_from_rest"] == pytest.approx(s["period_mean_speed"][-1], rel=1e-9)


def test_a_run_that_did_not_settle_says_how_far_it_got():
    s = study.study_point(rd.load_config(), 1.0, 0.0, periods=5)["summary"]
    assert math.isnan(s["settle_time_s"])
    [w] = [w for w in s["warnings"] if w.startswith("not settled")]
    reached = s["period_mean_speed"][-1] / s["steady_speed"]
    assert reached < 0.95 and f"{reached:.3f} of the steady" in w and "after 5 periods" in w
    # A longer run settles: a settle time, no warning.
    s = study.study_point(rd.load_config(), 1.0, 0.0, periods=120)["summary"]
    assert 0 < s["settle_time_s"] < 120 / 2.22 and s["warnings"] == []


def test_an_implausible_gait_is_flagged_with_its_evidence():
    # 20 Hz on the paper robot: kW of joint power, a 10 m/s fluke tip, an unstable cycle.
    s = study.study_point(rd.load_config(overrides=["wave.f=20"]), 1.0, 0.0, periods=10)["summary"]
    kinds = _kinds(s["warnings"])
    assert {"implausible power", "implausible tip speed", "unstable gait"} <= kinds, s["warnings"]
    power = next(w for w in s["warnings"] if w.startswith("implausible power"))
    assert f"{s['mean_absolute_power_w'] / 7.8835:.3g} W/kg" in power
    assert s["stability"] == "unstable" and s["floquet_max_modulus"] > 1
    # 45 Hz: faster than 3 body lengths per second as well.
    s = study.study_point(rd.load_config(overrides=["wave.f=45"]), 1.0, 0.0, periods=10)["summary"]
    assert abs(s["steady_speed"]) / 0.68 > 3 and "implausible speed" in _kinds(s["warnings"]), s["warnings"]


def test_a_joint_amplitude_below_a_servos_deadband_is_flagged():
    # --set of one element of a per-joint list, as --vary names it: joint 2 (theta_3) at 2 % of its amplitude.
    cfg = rd.load_config(overrides=["gait.amp_factor[1]=0.02"])
    assert cfg["gait"]["amp_factor"] == [1.0, 0.02, 1.0]
    s = study.study_point(cfg, 1.0, 0.0, periods=3)["summary"]
    [w] = [w for w in s["warnings"] if w.startswith("joint amplitude")]
    amp = math.degrees(float(config.gait(cfg, 1.0, 0.0).amplitudes()[1]))
    assert f"joint 2 (theta3) {amp:.3g} deg" in w and "joint 1" not in w and "joint 3" not in w


def test_thresholds_are_configuration_keys_outside_the_identity():
    for name in ("max_unsettled_gap", "max_body_lengths_per_s", "max_power_per_kg", "max_tip_speed",
                 "min_joint_amplitude_deg", "steep_change", "max_alpha_jump_deg"):
        key = rd.schema.KEYS[f"warnings.{name}"]
        assert key.unit and key.doc and key.range_text() != "finite"
    with pytest.raises(rd.ConfigError, match="warnings.max_tip_speed"):
        config.validate(rd.load_config(overrides=["warnings.max_tip_speed=-1"]))
    from robodolphin.canonical import numbers_part

    assert numbers_part(rd.load_config()) == numbers_part(rd.load_config(overrides=["warnings.max_tip_speed=0.1"]))
    # A lower threshold flags the paper robot's 0.64 m/s tip.
    s = study.study_point(rd.load_config(overrides=["warnings.max_tip_speed=0.5"]), 1.0, 0.0, periods=3)["summary"]
    assert "implausible tip speed" in _kinds(s["warnings"])


@pytest.fixture(scope="module")
def corner_grid():
    """k_amp 0.4..1 x psi 0..150 deg, steady only: the best point at k_amp = 1 (the grid's edge), and the
    negative-speed band (psi about 35-103 deg) between neighbours."""
    cfg = rd.load_config()
    axes = [rd.vary.Axis("gait.k_amp", (0.4, 0.7, 1.0)), rd.vary.Axis("gait.psi_deg", (0.0, 50.0, 100.0, 150.0))]
    settings = rsweep.settings_from_config(cfg, "steady", both=False)
    rows = rsweep.run_sweep(cfg, rd.vary.grid(axes), settings, progress=False)
    return cfg, rows


def test_the_grid_boundary_and_the_jumps_between_neighbours_are_flagged(corner_grid):
    cfg, rows = corner_grid
    ws = evidence.grid_warnings(rows, rsweep.FLUKE_KEYS, "steady", evidence.limits(cfg))
    best = max(rows, key=lambda r: r["steady_speed"])
    assert best["k_amp"] == 1.0
    assert any("boundary" in w and "k_amp = 1 is the grid's largest k_amp" in w for w in ws), ws
    steep = [w for w in ws if w.startswith("steep change between")]
    assert steep, ws
    # The worst jump is named with its two points and its size.
    pairs = [(a, b) for a in rows for b in rows
             if (a["k_amp"] == b["k_amp"] and b["psi_deg"] - a["psi_deg"] == 50.0)
             or (a["psi_deg"] == b["psi_deg"] and round(b["k_amp"] - a["k_amp"], 9) == 0.3)]
    a, b = max(pairs, key=lambda p: abs(p[1]["steady_speed"] - p[0]["steady_speed"]))
    assert f"(k_amp = {a['k_amp']:g}, psi_deg = {a['psi_deg']:g}) and (k_amp = {b['k_amp']:g}, " \
           f"psi_deg = {b['psi_deg']:g})" in steep[0]
    # Every row carries its warnings column (here: none).
    assert all(r["warnings"] == "" for r in rows)
    # A grid with its best point inside says nothing of a boundary.
    inner = [r for r in rows if r["psi_deg"] in (0.0, 50.0)] + [
        dict(rows[0], k_amp=0.7, psi_deg=-50.0, steady_speed=-1.0)]
    assert not any("boundary" in w for w in evidence.grid_warnings(inner, rsweep.FLUKE_KEYS, "steady",
                                                                   evidence.limits(cfg)) if "psi_deg" in w)


def test_a_regime_switch_names_the_angle_of_attack_jump():
    lim = evidence.limits(rd.load_config())
    rows = [{"k_amp": 1.0, "psi_deg": p, "steady_speed": 0.23, "peak_alpha_deg": a, "status": "newton"}
            for p, a in ((0.0, 15.0), (10.0, 54.0), (20.0, 55.0))]
    [w] = evidence.neighbour_warnings(rows, rsweep.FLUKE_KEYS, lim)
    assert w.startswith("regime switch between (k_amp = 1, psi_deg = 0) and (k_amp = 1, psi_deg = 10)")
    assert "from 15 to 54 deg" in w


def test_cli_prints_the_warnings_on_stderr_and_in_the_json(tmp_path):
    p = run_cli(["simulate", "--periods", "5", "--json"])
    assert p.returncode == 0, p.stderr
    s = json.loads(p.stdout)
    assert s["warnings"] and any(line.startswith("warning: not settled") for line in p.stderr.splitlines())
    p = run_cli(["sweep", "--set", "sim.periods=5", "--k-amp", "0.5:1:2", "--psi-deg", "0:20:3", "--no-progress",
                 "--out", str(tmp_path / "s"), "--json"])
    assert p.returncode == 0, p.stderr
    s = json.loads(p.stdout)
    assert any("not settled" in w for w in s["warnings"]) and "warning: " in p.stderr
    # Without --floquet the sweep says that it did not check the cycles' stability (not a warning: a note).
    assert s["stability_note"].startswith("stability not checked: 6 of the 6 steady cycles")
    assert s["stability_note"] in p.stdout or s["stability_note"] not in " ".join(s["warnings"])
    header = (tmp_path / "s" / "sweep.csv").read_text().splitlines()[0].split(",")
    assert header[-1] == "warnings"
    import xarray

    ds = xarray.open_dataset(tmp_path / "s" / "sweep.nc")
    assert "not settled" in str(ds["warnings"].values.ravel()[0])


def test_optimize_and_pareto_flag_an_optimum_on_the_grids_edge():
    # The steady speed grows with k_amp and falls with psi here: the best point is the grid's corner (1, 0).
    grid = ["--k-amp", "0.5:1:3", "--psi-deg", "0:20:3", "--no-progress"]
    s = run_json(["optimize", *grid, "--only-objective"])
    assert any(w.startswith("the refined optimum is on the grid's boundary (k_amp = 1 is the grid's largest")
               for w in s["warnings"]), s["warnings"]
    s = run_json(["pareto", *grid])
    assert any("boundary" in w and "psi_deg = 0 is the grid's smallest psi_deg" in w for w in s["warnings"])


# --- spatial robots: the same warnings -----------------------------------------------------------------------------

def _spatial(axes, overrides=()):
    cfg = robots.config_like(None, len(axes) + 1, axes=axes)
    config.apply_overrides(cfg, list(overrides))
    config.validate(cfg)
    return cfg


MERIT = ("mean_positive_power_w", "mean_absolute_power_w", "tip_excursion_m", "fluke_thrust_n", "strouhal",
         "froude_efficiency", "floquet_max_modulus")


@pytest.mark.parametrize("axes", [("pitch", "pitch", "pitch"), ("pitch", "yaw", "pitch")])
def test_the_default_spatial_robots_carry_every_figure_and_only_the_true_warnings(axes):
    """The paper robot's spatial chains at (1, 0) over the default 60 periods: every figure of merit, and none of
    the plausibility warnings.  Their straight swim is weakly unstable out of its plane (a roll-yaw pair of
    multipliers of modulus 1.005 and 1.003, test_spatial_merit.py checks it against a run), which the point says;
    the yaw + pitch chain is also 0.69 of its steady speed after 60 periods (its slowest in-plane multiplier,
    0.997, sets the approach), which it says too."""
    s = study.study_point(_spatial(axes), 1.0, 0.0, periods=SPATIAL_PERIODS)["summary"]
    for k in MERIT:
        assert math.isfinite(s[k]), k
    expected = {"unstable gait"} | ({"not settled"} if "yaw" in axes else set())
    assert _kinds(s["warnings"]) == expected, s["warnings"]
    assert s["stability"] == "unstable" and 1 < s["floquet_max_modulus"] < 1.006


def test_an_implausible_spatial_gait_is_flagged_with_its_evidence():
    # 20 Hz on the pitch-only spatial chain, as on the planar robot: kW of joint power, a fast tip, an unstable cycle.
    s = study.study_point(_spatial(("pitch",) * 3, ["wave.f=20"]), 1.0, 0.0, periods=10)["summary"]
    kinds = _kinds(s["warnings"])
    assert {"implausible power", "implausible tip speed", "unstable gait"} <= kinds, s["warnings"]
    assert s["stability"] == "unstable" and s["floquet_max_modulus"] > 1


def test_a_spatial_grid_flags_its_boundary_its_jumps_and_its_unchecked_stability():
    cfg = _spatial(("pitch", "yaw", "pitch"))
    axes = [rd.vary.Axis("gait.k_amp", (1.0,)), rd.vary.Axis("gait.psi_deg", (0.0, 50.0, 100.0))]
    settings = rsweep.settings_from_config(cfg, "steady", both=False)
    rows = rsweep.run_sweep(cfg, rd.vary.grid(axes), settings, progress=False)
    assert all(r["status"] in ("newton", "integration") for r in rows) and all(r["warnings"] == "" for r in rows)
    ws = evidence.grid_warnings(rows, rsweep.FLUKE_KEYS, "steady", evidence.limits(cfg))
    assert any("boundary" in w and "psi_deg = 0 is the grid's smallest psi_deg" in w for w in ws), ws
    assert any(w.startswith("steep change between (k_amp = 1, psi_deg = 0) and (k_amp = 1, psi_deg = 50)")
               for w in ws), ws
    assert evidence.stability_note(rows).startswith("stability not checked: 3 of the 3")
    # optimize's refinement of it: the refined optimum stays on the edge psi = 0, and is flagged.
    opt = rsweep.optimize(cfg, rows, "steady", study.bounds([1.0], [0.0, 50.0, 100.0]), settings, max_evals=3)
    [w] = evidence.boundary_warning(opt["row"], rows, rsweep.FLUKE_KEYS, "the refined optimum")
    assert "psi_deg = 0 is the grid's smallest" in w


# --- one meaning per name -----------------------------------------------------------------------------------------

def test_python_summary_and_cli_json_carry_the_same_keys_and_values():
    s = study.study_point(rd.load_config(overrides=["sim.periods=5"]), 1.0, 0.0)["summary"]
    j = run_json(["simulate", "--set", "sim.periods=5"])
    assert list(j) == list(s)
    expected = clean(s)
    for k in s:
        if k != "wall_time_s":
            assert j[k] == expected[k], k
    assert j["torque_amplitude_steady"] == [j[f"tau{k}_amplitude"] for k in (1, 2, 3)]
    res = rd.simulate(rd.load_config(), periods=5)
    assert j["torque_amplitude_from_rest"] == list(res.summary["torque_amplitude_from_rest"])
    with pytest.raises(KeyError, match="torque_amplitude_from_rest"):
        res.summary["torque_amplitude"]


def test_set_takes_indexed_keys_as_vary_does():
    cfg = rd.load_config(overrides=["robot.mass[0]=7.0", "hydro.C_N[2]=1.1"])
    assert cfg["robot"]["mass"][0] == 7.0 and cfg["hydro"]["C_N"][2] == 1.1
    with pytest.raises(rd.ConfigError, match=r"--set robot.mass\[9\]: index 9 is out of range"):
        rd.load_config(overrides=["robot.mass[9]=1"])
    with pytest.raises(rd.ConfigError, match="takes a number"):
        rd.load_config(overrides=["robot.mass[0]=heavy"])
    p = run_cli(["simulate", "--set", "robot.mass[12]=1"])
    assert p.returncode == 2 and "index 12" in p.stderr


# --- units --------------------------------------------------------------------------------------------------------

def test_series_files_carry_their_units(tmp_path):
    res = rd.simulate(rd.load_config(), periods=1, samples_per_period=10)
    res.save(tmp_path)
    with np.load(tmp_path / "series.npz") as z:
        units = json.loads(str(z["units"]))
        assert set(units) == set(res.series) and units["alpha"] == "rad"
    cols, data = res.flat_columns()
    unitless = {"branch"}
    assert all(c in unitless or c.rsplit("_", 1)[-1] in ("s", "m", "rad", "m", "n", "w", "j", "s2")
               or c.endswith(("_n_m",)) for c in cols), cols
    # The fluke's force is the last link's hydrodynamic force.
    np.testing.assert_array_equal(data[cols.index("fluke_force_y_n")], res.link_force[:, -1, 1])
    np.testing.assert_array_equal(data[cols.index("alpha_rad")], res.alpha)


# --- links-study --config ------------------------------------------------------------------------------------------

USER_ROBOT = """
[robot]
mass = [5.0, 0.30, 0.20, 0.15, 0.10, 0.08, 0.6]
length = [0.30, 0.08, 0.07, 0.06, 0.05, 0.04, 0.14]
inertia = [0.05, 2e-4, 1e-4, 6e-5, 3e-5, 1.5e-5, 2e-3]
area = [0.05, 0.004, 0.0035, 0.003, 0.0025, 0.002, 0.04]
mass_centre = [0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.25]
hydro_centre = [0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.25]
height = [0.15, 0.04, 0.035, 0.03, 0.025, 0.02, 0.012]
[hydro]
C_N = [0.5, 1.28, 1.28, 1.28, 1.28, 1.28, 1.28]
"""


def test_links_study_uses_the_configurations_robot(tmp_path):
    f = tmp_path / "robot.toml"
    f.write_text(USER_ROBOT)
    cfg = rd.load_config(f)
    r = cfg["robot"]
    for n in (2, 3, 5):
        c = robots.config_like(cfg, n, like="robot")["robot"]
        assert len(c["mass"]) == n
        assert math.isclose(sum(c["mass"]), sum(r["mass"]), rel_tol=1e-12)
        assert math.isclose(sum(c["length"]), sum(r["length"]), rel_tol=1e-12)
        assert c["mass"][0] == r["mass"][0] and c["length"][0] == r["length"][0]
        if n > 2:
            assert c["mass"][-1] == r["mass"][-1] and c["area"][-1] == r["area"][-1]
    # The paper preset's own robot gives the paper rule's chains exactly.
    assert robots.config_like(rd.load_config(), 5, like="robot") == robots.config_like(rd.load_config(), 5)
    s = run_json(["links-study", "--config", str(f), "--links", "3", "--periods", "3"])
    assert "the configuration's 7-link robot (head 5 kg" in s["robot"]
    paper = run_json(["links-study", "--links", "3", "--periods", "3"])
    assert paper["robot"] == "the paper robot"
    assert s["rows"][0]["steady_speed"] != paper["rows"][0]["steady_speed"]
    two = tmp_path / "two.toml"
    two.write_text("[robot]\nmass = [7.0, 0.6]\nlength = [0.36, 0.3]\ninertia = [0.09, 0.002]\narea = [0.07, 0.03]\n"
                   "mass_centre = [0.5, 0.3]\nhydro_centre = [0.5, 0.3]\nheight = [0.19, 0.02]\n"
                   "[hydro]\nC_N = [0.5, 1.28]\n")
    p = run_cli(["links-study", "--config", str(two), "--links", "3"])
    assert p.returncode == 2 and "2 links" in p.stderr


# --- the gait's frequency at fixed joint amplitudes ----------------------------------------------------------------

def test_gait_frequency_keeps_the_joint_amplitudes():
    base = config.base_gait(rd.load_config())
    g = config.base_gait(rd.load_config(overrides=["gait.frequency_hz=1.5"]))
    np.testing.assert_array_equal(g.amplitudes(), base.amplitudes())
    assert g.period == pytest.approx(1 / 1.5, rel=1e-15) and g.fit_residual() == pytest.approx(base.fit_residual(), rel=1e-6)
    w = config.base_gait(rd.load_config(overrides=["wave.f=1.5"]))
    assert not np.allclose(w.amplitudes(), base.amplitudes(), rtol=1e-3)  # wave.f changes the wave itself
    # At the wave's own frequency it is the default gait, bit for bit.
    same = rd.load_config(overrides=["gait.frequency_hz=2.22"])
    a = study.study_point(same, 1.0, 0.0, periods=3)["summary"]
    b = study.study_point(rd.load_config(), 1.0, 0.0, periods=3)["summary"]
    assert a["steady_speed"] == b["steady_speed"] and a["mean_speed_from_rest"] == b["mean_speed_from_rest"]


# --- help texts -----------------------------------------------------------------------------------------------------

def test_every_subcommand_has_a_description_and_a_writes_list():
    from robodolphin.cli import build_parser

    sub = next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    assert len(sub.choices) >= 16
    for name, p in sub.choices.items():
        assert p.description and len(p.description) > 20, name
        assert (p.epilog or "").startswith("Writes: "), name
        text = p.format_help()
        assert "(default: None)" not in text, name
    objective = next(a for a in sub.choices["sweep"]._actions if a.dest == "objective")
    assert all(c in objective.help for c in objective.choices)
    for name, grid in (("sweep", "21 x 181"), ("optimize", "11 x 37"), ("pareto", "11 x 19")):
        assert grid in " ".join(sub.choices[name].format_help().split()), name


def test_elements_are_named_in_the_joints_and_links_own_numbering_too():
    """gait.amp_factor[joint1] is gait.amp_factor[0], robot.mass[link4] robot.mass[3] (for --set and --vary alike);
    the 0-based spelling keeps its meaning, the wrong kind and a repeated element are refused."""
    a = rd.load_config(overrides=["gait.amp_factor[joint2]=0.5", "robot.mass[link4]=0.5"])
    b = rd.load_config(overrides=["gait.amp_factor[1]=0.5", "robot.mass[3]=0.5"])
    assert a == b and a["gait"]["amp_factor"] == [1.0, 0.5, 1.0] and a["robot"]["mass"][3] == 0.5
    assert rd.vary.describe("gait.amp_factor[joint1]") == rd.vary.describe("gait.amp_factor[0]")
    assert rd.vary.parse_vary("gait.amp_factor[joint1]=0.5:1.5:3").key == "gait.amp_factor[joint1]"
    for bad, match in (("robot.mass[joint1]=1", r"not a per-joint list: name its element robot.mass\[linkK\]"),
                       ("gait.amp_factor[link1]=1", r"not a per-link list"),
                       ("gait.amp_factor[joint0]=1", "joints are numbered from 1"),
                       ("gait.amp_factor[joint4]=1", r"joint 4 is out of range .*joint1..joint3")):
        with pytest.raises(rd.ConfigError, match=match):
            rd.load_config(overrides=[bad])
    from robodolphin import request

    with pytest.raises(rd.ConfigError, match="given twice"):
        request.check_axes([rd.vary.Axis("gait.amp_factor[0]", (1.0, 2.0)), rd.vary.Axis("gait.amp_factor[joint1]", (1.0,))])
    p = run_cli(["sweep", "--vary", "robot.mass[joint1]=1:2:2", "--plan", "--out", "unused"])
    assert p.returncode == 2 and "robot.mass[linkK]" in p.stderr
