"""``scipy.optimize.brentq`` without importing ``scipy.optimize`` (the gait fit's one root finder).

Importing ``scipy.optimize`` loads most of SciPy (special functions, linear algebra, sparse
matrices): half a second or more, which every command that fits a gait would pay at start-up
(`robodolphin simulate`). ``brentq`` itself is SciPy's C solver in the extension module
``scipy.optimize._zeros``; this module loads that extension alone and calls it exactly as
``scipy.optimize.brentq`` does, so the roots are SciPy's, bit for bit (tests/test_startup.py
compares them). Where the extension is not found or its call differs (another SciPy layout),
the public ``scipy.optimize.brentq`` is used instead: slower to import, the same roots.
"""

from __future__ import annotations

import functools
import glob
import importlib.machinery
import importlib.util
import math
import os
from typing import Callable

_NAME = "scipy.optimize._zeros"


@functools.lru_cache(maxsize=1)
def _solver() -> Callable | None:
    """SciPy's C ``_brentq`` (loaded once), or None when it cannot be loaded or does not answer as expected."""
    try:
        spec = importlib.util.find_spec("scipy")  # finds the package; imports nothing of it
        paths = sorted(glob.glob(os.path.join(os.path.dirname(spec.origin), "optimize", "_zeros.*")))
        paths = [p for p in paths if p.endswith(tuple(importlib.machinery.EXTENSION_SUFFIXES))]
        if not paths:
            return None
        loader = importlib.machinery.ExtensionFileLoader(_NAME, paths[0])
        module = importlib.util.module_from_spec(importlib.util.spec_from_file_location(_NAME, paths[0], loader=loader))
        loader.exec_module(module)
        solve = module._brentq
        # The call scipy.optimize.brentq makes: (f, a, b, xtol, rtol, maxiter, args, full_output, disp).
        root = solve(lambda x: x * x - 2.0, 0.0, 2.0, 1e-15, 1e-15, 100, (), False, True)
        return solve if abs(root - math.sqrt(2.0)) < 1e-14 else None
    except Exception:  # noqa: BLE001 - any other layout of SciPy: the public function instead
        return None


def brentq(f: Callable[[float], float], a: float, b: float, xtol: float, rtol: float, maxiter: int) -> float:
    """A root of ``f`` in [a, b] (f(a), f(b) of opposite signs): ``scipy.optimize.brentq(f, a, b, xtol=xtol,
    rtol=rtol, maxiter=maxiter)``, with its checks (ValueError for a bad tolerance, a NaN value of ``f``
    or no sign change; RuntimeError when it does not converge in ``maxiter`` iterations)."""
    solve = _solver()
    if solve is None:
        from scipy.optimize import brentq as public

        return public(f, a, b, xtol=xtol, rtol=rtol, maxiter=maxiter)
    if xtol <= 0:
        raise ValueError(f"xtol too small ({xtol:g} <= 0)")
    if rtol < 4 * 2.220446049250313e-16:
        raise ValueError(f"rtol too small ({rtol:g} < {4 * 2.220446049250313e-16:g})")

    def checked(x: float) -> float:  # scipy.optimize.brentq's own wrapper: a NaN stops the solver
        fx = f(x)
        if math.isnan(fx):
            raise ValueError(f"The function value at x={x} is NaN; solver cannot continue.")
        return fx

    return solve(checked, a, b, xtol, rtol, int(maxiter), (), False, True)
