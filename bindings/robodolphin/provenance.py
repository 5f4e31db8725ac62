"""Where a result came from: versions, git revision, the compiled model and toolchain.

Every file a command writes carries this record (``provenance`` in its JSON),
so that a number can be traced to the code, the model and the configuration
that produced it.
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
from typing import Sequence

import numpy as np

from . import _core
from ._version import __version__


def _git(args: Sequence[str], where: str) -> subprocess.CompletedProcess | None:
    try:
        out = subprocess.run(["git", *args], cwd=where, capture_output=True, text=True, timeout=5)
    except (OSError, subprocess.SubprocessError):
        return None
    return out if out.returncode == 0 else None


def git_revision() -> str:
    """The checkout's revision, with ``-dirty`` when tracked files differ from it; ``unknown`` outside git.

    The package's own directory is asked first (an editable or in-tree
    install), then the working directory.
    """
    for where in (os.path.dirname(os.path.abspath(__file__)), os.getcwd()):
        head = _git(["rev-parse", "HEAD"], where)
        if head is None:
            continue
        rev = head.stdout.strip()
        status = _git(["status", "--porcelain", "--untracked-files=no"], where)
        if status is not None and status.stdout.strip():
            rev += "-dirty"
        return rev
    return "unknown"


def build_info() -> dict:
    """The compiled core: SUNDIALS version, compiler, each model's definition hash, the runtime-built ones' libraries."""
    info = dict(_core.build_info())
    info["models"] = {str(n): _core.generated_model(n).definition_hash for n in _core.available_models()}
    # Models built at run time (robodolphin.models): the library each was loaded from.
    info["runtime_models"] = {str(n): _core.generated_model(n).origin for n in _core.available_models()
                              if n not in _core.compiled_models()}
    return info


def provenance(cfg: dict | None, argv: Sequence[str] | None) -> dict:
    """The record written beside every result (``config`` is the full resolved configuration)."""
    import scipy
    import sympy

    model = None
    if cfg is not None:
        n = len(cfg.get("robot", {}).get("mass", []))
        if n in _core.available_models():  # the model this configuration runs on, where it came from
            g = _core.generated_model(n)
            model = {"links": n, "definition_hash": g.definition_hash, "origin": g.origin}
    return {
        "robodolphin": __version__,
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "sympy": sympy.__version__,
        "python": sys.version.split()[0],
        "git_revision": git_revision(),
        "core": build_info(),
        "model": model,
        "command": ["robodolphin", *(argv if argv is not None else sys.argv[1:])],
        "date": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
        "config": cfg,
    }
