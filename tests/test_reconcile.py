"""The reconciliation study (robodolphin.reconcile, docs/model.md §13): the band and its overlap, the
verdict, each reading's configuration, a small run against the project's own figures, the command."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import robodolphin as rd
from robodolphin import config as C
from robodolphin import reconcile as R
from robodolphin import study
from helpers import read_csv, run_cli, run_json


# --------------------------------------------------------------------------
# the features' arithmetic
# --------------------------------------------------------------------------
def test_negative_band_interpolates_the_inner_edges():
    psi = [0.0, 10.0, 20.0, 30.0, 40.0]
    assert R.negative_band(psi, [1.0, 0.5, -0.5, -1.0, 1.0]) == [(15.0, 35.0)]
    assert R.negative_band(psi, [-1.0, 1.0, 1.0, 1.0, -3.0]) == [(0.0, 5.0), (32.5, 40.0)]
    assert R.negative_band(psi, [1.0] * 5) == []
    assert R.negative_band(psi, [-1.0, math.nan, -1.0, -1.0, -1.0]) == [(0.0, 0.0), (20.0, 40.0)]
    assert R.negative_band(psi, [1.0, 0.0, -1.0, 1.0, 1.0]) == [(10.0, 25.0)]


def test_overlap_is_intersection_over_union():
    assert R.overlap([(35.0, 103.0)]) == 1.0
    assert R.overlap([]) == 0.0
    assert R.overlap([(35.7, 180.0)]) == pytest.approx((103 - 35.7) / (180 - 35))
    assert R.overlap([(0.0, 35.0), (103.0, 180.0)]) == 0.0
    assert R.overlap([(40.0, 60.0), (80.0, 103.0)]) == pytest.approx(43 / 68)


def _feature(dk, dpsi, band):
    f = {"distance": {"ks1_k_amp": dk, "ks1_psi_deg": dpsi, "band_overlap": R.overlap(band)}}
    return R.judge(f)[1]


def test_verdict_by_the_criterion():
    assert _feature(0.0, -1.9, [(36.0, 100.0)]) == "consistent"
    assert _feature(0.0, -1.9, [(154.0, 180.0)]) == "partly"
    assert _feature(-0.05, 30.0, [(40.0, 100.0)]) == "partly"
    assert _feature(0.0, -25.0, [(78.0, 180.0)]) == "ruled out"
    assert _feature(-0.2, 0.0, [(78.0, 180.0)]) == "ruled out"  # k_amp too far from 1
    assert _feature(0.0, math.nan, []) == "ruled out"
    assert "5 deg" in R.CRITERION and "0.5" in R.CRITERION


def test_a_map_with_many_failed_points_is_unresolved():
    f = {"distance": {"ks1_k_amp": 0.0, "ks1_psi_deg": 0.0, "band_overlap": 1.0}, "map_points": 100}
    assert R.judge({**f, "failed_points": 10})[1] == "consistent"
    assert R.judge({**f, "failed_points": 11})[1] == "unresolved"


def test_points_without_a_periodic_orbit_are_a_finding_not_unresolved():
    """docs/model.md §8.2, §13.3: they do not make a map unresolved; the verdict says their share."""
    f = {"distance": {"ks1_k_amp": 0.0, "ks1_psi_deg": 0.0, "band_overlap": 1.0}, "map_points": 100,
         "failed_points": 2, "no_orbit_points": 21}
    assert R.judge(f)[1] == "consistent"
    assert R._orbit_note(f) == " (no periodic orbit on 21 % of the map)"
    assert R._orbit_note({**f, "no_orbit_points": 0}) == ""
    assert "a finding, not a failure" in R.CRITERION


# --------------------------------------------------------------------------
# the readings
# --------------------------------------------------------------------------
def test_each_reading_changes_only_its_keys():
    cfg = rd.default_config()
    names = set()
    for r in R.SINGLE + R.COMBINED:
        assert r.name not in names and "|" not in r.label
        names.add(r.name)
        rc = r.config(cfg)
        changed = {f"{s}.{k}" for s in cfg for k in cfg[s] if rc[s][k] != cfg[s][k]}
        assert changed <= set(r.parts), (r.name, changed)
        assert (r.objective == "from-rest") == (r.periods is not None)
        if r.periods is not None:
            assert rc["sim"]["periods"] == r.periods
    assert {"model", "pitch", "lag", "samples", "rest20", "rest60", "rest200", "plate_sin", "added_mass"} <= names
    assert R.SINGLE[0].config(cfg) == cfg  # the model's own reading is the configuration as given


def test_the_added_mass_reading_sets_C_a_on_every_link():
    todo = R.readings()
    assert [r.name for r in todo] == [r.name for r in R.SINGLE + R.COMBINED]
    added = next(r for r in todo if r.name == "added_mass")
    default = rd.default_config()
    on = [1.0] * len(default["robot"]["mass"]) if isinstance(default["hydro"]["C_a"], list) else 1.0
    assert added.config(default)["hydro"]["C_a"] == on


def test_unknown_reading_names_are_refused():
    with pytest.raises(C.ConfigError, match="unknown reading"):
        R.readings(["model", "sideways"])


# --------------------------------------------------------------------------
# a small run: the features are the project's own numbers, and a rerun resumes
# --------------------------------------------------------------------------
@pytest.fixture(scope="module")
def small_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("reconcile")
    cfg = rd.default_config()
    # Two readings at a time in their own processes (what a default-size run does); the rerun below
    # (one at a time, here) must give the same features.
    s = R.run(cfg, str(out), size="quick", jobs=2, progress=False, names=["model", "lag+rest60"], concurrent=True)
    return cfg, out, s


def test_small_run_matches_the_project_figures(small_run):
    cfg, out, s = small_run
    model, lag = s["rows"]
    assert (model["name"], lag["name"]) == ("model", "lag+rest60")
    # The model's baseline: the steady cycle of the unmodified gait; lag+rest60's: its 60-period mean from rest.
    pt = study.study_point(cfg, 1.0, 0.0)["summary"]
    assert model["baseline_speed"] == pytest.approx(pt["steady_speed"], rel=1e-7)
    assert lag["baseline_speed"] == pytest.approx(rd.simulate(cfg, periods=60).summary["mean_speed"], rel=1e-9)
    np.testing.assert_allclose(model["torque_before"], [pt[f"tau{k}_amplitude"] for k in (1, 2, 3)], rtol=1e-6)
    # The optimum is refined from the grid, never worse, inside the box.
    for f in (model, lag):
        o = f["ks1_optimum"]
        assert o["speed"] >= o["grid_best"]["speed"] and 0 <= o["k_amp"] <= 1 and 0 <= o["psi_deg"] <= 180
        assert f["distance"]["baseline_speed"] == f["baseline_speed"] - 0.543
        assert f["failed_points"] == 0 and f["distance"]["band_overlap"] < 0.5  # neither band is the paper's
    # So the model's reading (its optimum is the unmodified gait, below) is ruled out, and the lag's
    # (its optimum within 5 deg of the paper's 25 deg, below) is partly consistent.
    assert (model["verdict"], lag["verdict"]) == ("ruled out", "partly")
    assert model["ks_max"] == pytest.approx(study.ks_max(cfg), rel=1e-12)
    # In this model the limit cycle's optimum is the unmodified gait, and psi = 90 deg swims backward.
    assert model["ks1_optimum"]["psi_deg"] < 5 and any(a <= 90 <= b for a, b in model["negative_band_deg"])
    # A lag of about 25 deg is the best 60-period mean from rest.
    assert abs(lag["ks1_optimum"]["psi_deg"] - 25) <= 5 and lag["ks1_optimum"]["speed"] > lag["baseline_speed"]


def test_small_run_writes_its_files_and_resumes(small_run):
    cfg, out, s = small_run
    header, rows = read_csv(out / "reconcile.csv")
    assert header == list(R.CSV_COLUMNS) and [r[0] for r in rows] == ["model", "lag+rest60"]
    doc = json.loads((out / "reconcile.json").read_text())
    assert doc["criterion"] == R.CRITERION and doc["provenance"]["config"] == json.loads(json.dumps(cfg))
    md = (out / "reconcile.md").read_text()
    assert md.startswith("# Readings of the paper") and "| **paper** |" in md and "Criterion:" in md
    assert (out / "model" / "ks1" / "sweep.csv").is_file() and (out / "lag+rest60" / "ksmax" / "sweep.csv").is_file()
    assert s["reading_workers"] == 2
    again = R.run(cfg, str(out), size="quick", jobs=1, progress=False, names=["model", "lag+rest60"], write=False)
    assert again["reading_workers"] == 1
    for a, b in zip(s["rows"], again["rows"]):
        assert {k: v for k, v in a.items() if k != "wall_time_s"} == {k: v for k, v in b.items() if k != "wall_time_s"}


def test_reconcile_command(tmp_path):
    out = tmp_path / "rec"
    s = run_json(["reconcile", "--quick", "--readings", "pitch", "--jobs", "2", "--no-progress", "--out", out])
    assert [r["name"] for r in s["rows"]] == ["pitch"]
    assert s["rows"][0]["ks_max"] == pytest.approx(
        study.ks_max(rd.load_config(overrides=['gait.fluke_reference="pitch"'])), rel=1e-12)
    assert all((out / f"reconcile.{ext}").is_file() for ext in ("csv", "json", "md"))
    p = run_cli(["reconcile", "--quick", "--readings", "nope", "--out", tmp_path / "bad"])
    assert p.returncode == 2 and "unknown reading" in p.stderr and "Traceback" not in p.stderr
