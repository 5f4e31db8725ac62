"""Names that moved keep their old import path for one release, with a DeprecationWarning."""

import importlib
import json
from pathlib import Path

import pytest

import robodolphin as rd
from robodolphin import config, figures, provenance, study, writers


@pytest.mark.parametrize("module,name,target", [
    ("robodolphin.gait", "load_config", config.load_config),
    ("robodolphin.gait", "apply_overrides", config.apply_overrides),
    ("robodolphin.gait", "read_toml", config.read_toml),
    ("robodolphin.cli", "study_point", study.study_point),
    ("robodolphin.cli", "ks_study", study.ks_study),
    ("robodolphin.cli", "provenance", provenance.provenance),
    ("robodolphin.cli", "git_revision", provenance.git_revision),
    ("robodolphin.cli", "write_json", writers.write_json),
])
def test_moved_names_warn_and_are_the_new_ones(module, name, target):
    mod = importlib.import_module(module)
    with pytest.warns(DeprecationWarning, match=name):
        assert getattr(mod, name) is target


def test_old_gait_entry_points_still_work(tmp_path, capsys):
    from robodolphin import gait

    with pytest.warns(DeprecationWarning):
        assert gait.main(["--out", str(tmp_path / "g"), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["joints"] == [2, 3, 4]
    with pytest.warns(DeprecationWarning):
        path = gait.plot_joint_angles(gait.fit_gait(), tmp_path / "f.png")
    assert Path(path).read_bytes()[:4] == b"\x89PNG"
    with pytest.warns(DeprecationWarning):
        assert gait.DEFAULT_CONFIG == rd.default_config()


def test_old_distributed_module_warns():
    import sys

    sys.modules.pop("robodolphin.distributed", None)
    with pytest.warns(DeprecationWarning, match="backends.dask"):
        mod = importlib.import_module("robodolphin.distributed")
    assert mod.KILL_ONCE_ENV == "ROBODOLPHIN_TEST_KILL_WORKER_ONCE"


def test_unknown_names_are_still_errors():
    from robodolphin import cli, gait

    with pytest.raises(AttributeError):
        gait.no_such_name  # noqa: B018
    with pytest.raises(AttributeError):
        cli.no_such_name  # noqa: B018


def test_documented_api_is_unchanged():
    cfg = rd.load_config()
    assert rd.config_robot(cfg).links == 4
    assert rd.config_gait(cfg, 1.2, 10).n_joints == 3
    assert rd.model(4).links == 4
    from robodolphin import sweep

    assert callable(sweep.run_sweep) and callable(sweep.optimize)
    assert figures.save is not None
