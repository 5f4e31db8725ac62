"""--version, and each subcommand's --help: the files it writes and its defaults."""

import pytest

import robodolphin as rd
from helpers import run_ok

COMMANDS = ["simulate", "gait", "sweep", "optimize", "ks-study", "report", "animate", "reconcile", "feasibility",
            "maneuver"]


def test_version():
    p = run_ok(["--version"])
    assert p.stdout.strip() == f"robodolphin {rd.__version__}"


@pytest.mark.parametrize("command", COMMANDS)
def test_help_lists_the_files_written_and_the_defaults(command):
    text = " ".join(run_ok([command, "--help"]).stdout.split())
    assert "Writes:" in text, text
    assert "default" in text
    if command == "animate":
        for shown in ("(default: 5.0)", "(default: 30.0)", "(default: 1.0)", "(default: 960x540)", ".mp4", ".gif"):
            assert shown in text, shown
    if command == "sweep":
        assert "sweep.csv" in text and "default 0:1:21" in text
    if command == "report":
        assert "baseline_swim.gif" in text and "fig6_snapshots.png" in text and "reconcile/" in text
    if command == "reconcile":
        assert "reconcile.csv" in text and "reconcile.md" in text and "rest60" in text
