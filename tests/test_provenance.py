"""robodolphin.provenance: what every result file records about the code that made it."""

import re
import subprocess
import sys
from pathlib import Path

import pytest

from robodolphin import _core, provenance

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from derive.model import definition_hash  # noqa: E402


def test_build_info_names_the_toolchain():
    info = provenance.build_info()
    assert re.fullmatch(r"\d+\.\d+\.\d+", info["sundials"]), info
    assert info["compiler"].split()[0] in ("gcc", "clang") and re.search(r"\d+\.\d+", info["compiler"])
    assert re.fullmatch(r"\d+\.\d+\.\d+", info["eigen"])
    assert info["cxx_standard"] >= 201703


def test_each_compiled_model_carries_the_hash_of_its_definition():
    info = provenance.build_info()
    assert set(info["models"]) == {str(n) for n in _core.available_models()}
    for n, h in info["models"].items():
        assert h == definition_hash(int(n)), n  # recomputed from derive/, not read back from the core


@pytest.mark.skipif(not (REPO / ".git").exists(), reason="needs a git checkout")
def test_git_revision_is_the_checkouts_with_a_dirty_flag():
    head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=REPO, capture_output=True, text=True).stdout.strip()
    dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=REPO,
                           capture_output=True, text=True).stdout.strip()
    assert provenance.git_revision() == head + ("-dirty" if dirty else "")


def test_record_has_versions_command_and_config():
    cfg = {"sim": {"periods": 3}}
    rec = provenance.provenance(cfg, ["simulate", "--json"])
    assert rec["command"] == ["robodolphin", "simulate", "--json"]
    assert rec["config"] is cfg
    for k in ("robodolphin", "numpy", "scipy", "sympy", "python", "git_revision", "date", "core"):
        assert rec[k], k
