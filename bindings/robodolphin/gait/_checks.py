"""Argument checks shared by the gait modules: each error names the parameter and its valid range."""

from __future__ import annotations

import math
import numbers
from typing import Any

#: Smallest accepted number of samples per period.
MIN_SAMPLES = 8


def _real(name: str, value: Any) -> float:
    """Return ``value`` as a finite float or raise ValueError naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ValueError(f"{name} must be a real number; got {value!r}")
    v = float(value)
    if not math.isfinite(v):
        raise ValueError(f"{name} must be finite; got {value!r}")
    return v


def _integer(name: str, value: Any) -> int:
    if isinstance(value, bool):
        raise ValueError(f"{name} must be an integer; got {value!r}")
    if isinstance(value, numbers.Integral):
        return int(value)
    if isinstance(value, numbers.Real) and math.isfinite(value) and float(value).is_integer():
        return int(value)
    raise ValueError(f"{name} must be an integer; got {value!r}")


def _check_samples(samples: Any, name: str = "samples") -> int:
    m = _integer(name, samples)
    if m < MIN_SAMPLES:
        raise ValueError(f"{name} = {m} is invalid: must be an integer >= {MIN_SAMPLES}")
    return m


def _check_harmonics(harmonics: Any, samples: int | None = None,
                     name: str = "harmonics") -> int:
    h = _integer(name, harmonics)
    if h < 1:
        raise ValueError(f"{name} = {h} is invalid: must be an integer >= 1")
    if samples is not None and not 2 * h < samples:
        raise ValueError(
            f"{name} = {h} is invalid: must be < samples/2 = {samples / 2:g} "
            f"(M = {samples} equispaced samples resolve harmonics below M/2)")
    return h


def _check_lengths(lengths: Any, name: str = "robot_lengths") -> tuple[float, ...]:
    try:
        seq = list(lengths)
    except TypeError:
        raise ValueError(f"{name} must be a list of link lengths; got {lengths!r}") from None
    if len(seq) < 2:
        raise ValueError(f"{name} must have at least 2 links (head + one more) to "
                         f"define a joint; got {len(seq)}")
    out = []
    for i, v in enumerate(seq, start=1):
        x = _real(f"{name}[link {i}]", v)
        if x <= 0:
            raise ValueError(f"{name}[link {i}] = {x!r} is invalid: must be > 0")
        out.append(x)
    return tuple(out)

