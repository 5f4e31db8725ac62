"""The ``robodolphin`` command line: argument parsing and printing only.

Every subcommand takes ``--config F`` (TOML; the paper preset is built in)
and ``--set section.key=value`` overrides, writes into ``--out DIR`` and
prints a short summary (``--json``: the summary as JSON on stdout).  Bad
arguments or configuration values exit with code 2 and name the key.  The
computations live in the package's modules (:mod:`robodolphin.study`,
:mod:`robodolphin.sweep`, :mod:`robodolphin.report`, ...).
"""

from __future__ import annotations

import argparse
import sys
import warnings
from typing import Sequence

from . import model, robots, run, studies
from .common import EXIT_USAGE


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="robodolphin",
        description="Kane-method robotic dolphin (Shen et al. 2012): simulate a gait, sweep and optimize "
        "the fluke's amplitude and phase, reproduce the paper's study. Each command takes --config F and "
        "--set section.key=value; bad values exit with code 2.",
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    run.add_parsers(sub)
    studies.add_parsers(sub)
    model.add_parsers(sub)
    robots.add_parsers(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    argv = list(sys.argv[1:] if argv is None else argv)
    try:
        args = parser.parse_args(argv)
    except SystemExit as e:
        return int(e.code) if isinstance(e.code, int) else EXIT_USAGE
    if hasattr(args, "jobs") and args.jobs is not None and not 1 <= args.jobs <= 256:
        print(f"robodolphin {args.command}: error: --jobs must be in [1, 256], got {args.jobs}", file=sys.stderr)
        return EXIT_USAGE
    try:
        return args.func(args, argv)
    except ValueError as e:  # ConfigError and every validation error name the key
        print(f"robodolphin {args.command}: error: {e}", file=sys.stderr)
        return EXIT_USAGE
    except RuntimeError as e:  # SimulationError: the time reached is in the message
        print(f"robodolphin {args.command}: simulation failed: {e}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(f"\nrobodolphin {args.command}: interrupted; finished results are kept in --out", file=sys.stderr)
        return 130


# --- names that moved out of the command line (kept for one release) -----------------

_MOVED = {
    "study_point": ("robodolphin.study", "study_point"),
    "ks_study": ("robodolphin.study", "ks_study"),
    "provenance": ("robodolphin.provenance", "provenance"),
    "git_revision": ("robodolphin.provenance", "git_revision"),
    "write_json": ("robodolphin.writers", "write_json"),
}


def __getattr__(name: str):
    if name in _MOVED:
        module, attr = _MOVED[name]
        warnings.warn(f"robodolphin.cli.{name} is deprecated and will be removed in the next release; "
                      f"use {module}.{attr}", DeprecationWarning, stacklevel=2)
        import importlib

        return getattr(importlib.import_module(module), attr)
    raise AttributeError(f"module 'robodolphin.cli' has no attribute {name!r}")
