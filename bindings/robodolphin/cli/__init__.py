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
import os
import sys
import traceback
from typing import Sequence

from .. import writers
from .._version import __version__
from ..sim import SimulationError
from ..store import StoreError
from . import actuators, common, control, keys, maneuver, media, model, reconcile, robots, run, studies
from .common import EXIT_USAGE


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="robodolphin",
        description="Kane-method robotic dolphin (Shen et al. 2012): simulate a gait, sweep and optimize "
        "the fluke's amplitude and phase, reproduce the paper's study. Each command takes --config F and "
        "--set section.key=value (`robodolphin keys` lists every key); bad values exit with code 2.",
    )
    parser.add_argument("--version", action="version", version=f"robodolphin {__version__}")
    parser.add_argument("--debug", action="store_true",
                        help=f"show the traceback of an error (anywhere on the line; or set {DEBUG_ENV}=1)")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    run.add_parsers(sub)
    studies.add_parsers(sub)
    reconcile.add_parsers(sub)
    media.add_parsers(sub)
    model.add_parsers(sub)
    robots.add_parsers(sub)
    keys.add_parsers(sub)
    actuators.add_parsers(sub)
    maneuver.add_parsers(sub)
    control.add_parsers(sub)
    return parser


DEBUG_ENV = "ROBODOLPHIN_DEBUG"


def _fail(command: str, kind: str, err: BaseException, debug: bool, shown: BaseException | None = None) -> None:
    """One line naming ``shown`` (default ``err``); with --debug first the traceback of ``err``, the
    exception that was raised (not a message built from it, which has none)."""
    if debug:
        traceback.print_exception(err)
    shown = err if shown is None else shown
    text = " ".join(str(shown).split()) or type(shown).__name__
    print(f"robodolphin {command}: {kind}: {text}", file=sys.stderr)


def main(argv: Sequence[str] | None = None) -> int:
    """Run a command; every expected failure is one line on stderr (tracebacks with --debug).

    Exit codes: 0 success, 2 bad input (usage, configuration, paths, an unreachable
    scheduler, a model that cannot be built), 1 a failed computation or a file that
    cannot be written (the message names it and what was kept), 130 interrupted (the
    message says what was kept).
    """
    standalone = argv is None  # the command is this process (the console script, python -m robodolphin)
    argv = list(sys.argv[1:] if argv is None else argv)
    debug = "--debug" in argv or os.environ.get(DEBUG_ENV, "") not in ("", "0")
    argv = [a for a in argv if a != "--debug"]
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as e:
        return int(e.code) if isinstance(e.code, int) else EXIT_USAGE
    command = args.command
    if hasattr(args, "jobs") and args.jobs is not None and not 1 <= args.jobs <= 256:
        print(f"robodolphin {command}: error: --jobs must be in [1, 256], got {args.jobs}", file=sys.stderr)
        return EXIT_USAGE
    written = writers.mark()
    if standalone and getattr(args, "backend", "threads") != "dask":
        common.without_dask()
    try:
        common.check_backend(args)
        return args.func(args, argv)
    except KeyboardInterrupt as e:
        if debug:
            traceback.print_exception(e)
        # Interrupted carries the command's own account; a bare Ctrl-C gets what is on disk.
        what = str(e) if isinstance(e, common.Interrupted) and str(e) else f"interrupted; {common.kept(args, written)}"
        print(f"\nrobodolphin {command}: {what}", file=sys.stderr)
        return 130
    except ValueError as e:  # ConfigError and every validation error name the key
        _fail(command, "error", e, debug)
        return EXIT_USAGE
    except SimulationError as e:  # the time reached is in the message
        _fail(command, "simulation failed", e, debug)
        return 1
    except RuntimeError as e:  # e.g. nothing to refine: every grid point failed; a StoreError
        if isinstance(e, StoreError) and len(common.stores_under(getattr(args, "out", None))) > 1:
            # A study's one store failed (a full disk): its other stores keep their points.
            _fail(command, "error", e, debug, RuntimeError(f"{e}; {common.kept(args, written)}"))
        else:
            _fail(command, "error", e, debug)
        return 1
    except OSError as e:
        where = f" {e.filename}" if e.filename else ""
        if writers.disk_full(e):
            shown = OSError(f"disk full writing{where} ({e.strerror}); {common.kept(args, written)}")
            _fail(command, "error", e, debug, shown)
        else:
            _fail(command, "error", e, debug, OSError(f"cannot write or read{where}: {e.strerror or e}"))
        return 1
    except Exception as e:  # noqa: BLE001 - a bug: still one line, the traceback on --debug
        hint = "" if debug else " (rerun with --debug for the traceback)"
        _fail(command, "internal error", e, debug, RuntimeError(f"{type(e).__name__}: {e}{hint}"))
        return 1
