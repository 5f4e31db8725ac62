"""Where a result came from: versions, git revision, the compiled model and toolchain.

Every file a command writes carries this record (``provenance`` in its JSON),
so that a number can be traced to the code, the model and the configuration
that produced it.
"""

from __future__ import annotations

import sys
import time
from typing import Sequence

import numpy as np

from . import _core
from ._version import __version__


def git_revision() -> str:
    """The git revision the installed package was built from, with ``-dirty`` when tracked files
    differed from it; ``unknown`` when it was built outside a git checkout.

    Recorded at build time (cmake/git_revision.cmake), so it names the code that
    runs, never the repository of whatever directory the command runs in.
    """
    try:
        from ._build_revision import GIT_REVISION
    except ImportError:  # a source tree used without building (robodolphin not installed)
        return "unknown"
    return GIT_REVISION


def build_info() -> dict:
    """The compiled core: SUNDIALS version, compiler, each model's definition hash, the runtime-built ones' libraries."""
    info = dict(_core.build_info())
    info["models"] = {str(n): _core.generated_model(n).definition_hash for n in _core.available_models()}
    # Models built at run time (robodolphin.models): the library each was loaded from.
    info["runtime_models"] = {str(n): _core.generated_model(n).origin for n in _core.available_models()
                              if n not in _core.compiled_models()}
    return info


def provenance(cfg: dict | None, argv: Sequence[str] | None) -> dict:
    """The record written beside every result.

    Args:
        cfg: The full resolved configuration (recorded as ``config``), or None.
        argv: The command line's arguments, or None.

    Returns:
        A dict: the versions (``robodolphin``, ``numpy``, ``scipy``, ``sympy``, ``python``),
        ``git_revision``, ``core`` (``build_info``), ``model`` (the configuration's model: its
        definition hash and origin), ``command`` (``robodolphin`` and ``argv``, default
        ``sys.argv``), ``date`` and ``config``.
    """
    import importlib.metadata  # here: the command line's start-up does not pay for it

    model = None
    if cfg is not None:
        n = len(cfg.get("robot", {}).get("mass", []))
        if n in _core.available_models():  # the model this configuration runs on, where it came from
            g = _core.generated_model(n)
            model = {"links": n, "definition_hash": g.definition_hash, "origin": g.origin}
    return {
        "robodolphin": __version__,
        "numpy": np.__version__,
        # Their installed versions, read without importing them (SymPy alone takes about a second to import).
        "scipy": importlib.metadata.version("scipy"),
        "sympy": importlib.metadata.version("sympy"),
        "python": sys.version.split()[0],
        "git_revision": git_revision(),
        "core": build_info(),
        "model": model,
        "command": ["robodolphin", *(argv if argv is not None else sys.argv[1:])],
        "date": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
        "config": cfg,
    }
