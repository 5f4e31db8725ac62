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


def test_git_revision_is_the_one_the_package_was_built_from():
    rev = provenance.git_revision()
    assert re.fullmatch(r"[0-9a-f]{40}(-dirty)?|unknown", rev), rev
    if (REPO / ".git").exists():  # built from this checkout: a commit of it
        assert rev != "unknown"
        found = subprocess.run(["git", "cat-file", "-e", rev.removesuffix("-dirty") + "^{commit}"], cwd=REPO,
                               capture_output=True)
        assert found.returncode == 0, rev


def test_git_revision_ignores_the_working_directorys_repository(tmp_path, monkeypatch):
    """A command run inside the user's own repository must not record that repository's revision."""
    env = {"GIT_AUTHOR_NAME": "t", "GIT_AUTHOR_EMAIL": "t@t", "GIT_COMMITTER_NAME": "t",
           "GIT_COMMITTER_EMAIL": "t@t", "PATH": __import__("os").environ["PATH"], "HOME": str(tmp_path)}
    subprocess.run(["git", "init", "-q"], cwd=tmp_path, check=True, env=env)
    (tmp_path / "f").write_text("x")
    subprocess.run(["git", "add", "f"], cwd=tmp_path, check=True, env=env)
    subprocess.run(["git", "commit", "-qm", "x"], cwd=tmp_path, check=True, env=env)
    theirs = subprocess.run(["git", "rev-parse", "HEAD"], cwd=tmp_path, capture_output=True, text=True,
                            env=env).stdout.strip()
    before = provenance.git_revision()
    monkeypatch.chdir(tmp_path)
    assert provenance.git_revision() == before
    assert not provenance.git_revision().startswith(theirs)


def test_record_has_versions_command_and_config():
    cfg = {"sim": {"periods": 3}}
    rec = provenance.provenance(cfg, ["simulate", "--json"])
    assert rec["command"] == ["robodolphin", "simulate", "--json"]
    assert rec["config"] is cfg
    for k in ("robodolphin", "numpy", "scipy", "sympy", "python", "git_revision", "date", "core"):
        assert rec[k], k
