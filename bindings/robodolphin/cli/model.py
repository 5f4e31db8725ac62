"""``derive``: the symbolic derivation of an N-link chain (planar, or spatial with --axes), emitted as C++."""

from __future__ import annotations

import argparse

from .. import config as _config
from .common import parser, prepare_dir


def cmd_derive(args, argv) -> int:
    from ..derive import cli as derive_cli

    if args.config or args.set:
        raise _config.ConfigError("derive takes no --config/--set: the derivation is symbolic")
    try:
        derive_cli.resolve(args)
    except ValueError as e:
        raise _config.ConfigError(str(e)) from None
    prepare_dir(args.out)
    return derive_cli.run(args)


def add_parsers(sub) -> None:
    from ..derive import cli as derive_cli

    p = parser(sub, "derive", "derive and emit the equations for N links (spatial with --axes)",
               "into --out DIR: linksN.hpp and linksN.cpp (the generated C++ equations of motion: mass matrix, "
               "forcing, velocities, positions, each with its DO-NOT-EDIT banner) and manifest.json (the "
               "definition's hash, the operation counts after common-subexpression elimination, the time); a "
               "spatial chain's files are named by its axes.",
               description="Derive the equations of motion of an N-link chain symbolically (SymPy, Kane's method; "
                           "docs/model.md §3) and emit them as C++ (generated/ holds the package's 2-, 3- and "
                           "4-link models; other link counts are built and cached on first use).")
    derive_cli.add_arguments(p)
    p.add_argument("--config", help=argparse.SUPPRESS)
    p.add_argument("--set", action="append", default=[], help=argparse.SUPPRESS)
    p.set_defaults(func=cmd_derive)
