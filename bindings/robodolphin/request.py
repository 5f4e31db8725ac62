"""Step 2 of a sweep (parse, **validate**, plan, run, store, export): every input checked before any work.

``check`` takes what was parsed (``robodolphin.vary``: the keys and their points) and the settings
and returns a ``Request``: the same values, checked, with what the later steps need from the
configuration (the number of joints, the code version that defines the numbers).  A bad input is
one ``ConfigError`` naming the option or the key and its values: a key a sweep cannot vary, points
that repeat or do not match the keys, too many points, a backend that does not exist, and any
point's configuration that does not build (each distinct configuration's robot and gait are built
here, and cached for the run).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

from . import config as _config
from . import keys as _keys
from ._version import __version__
from .backends import BACKENDS
from . import point
from .canonical import digest
from .point import SweepSettings, built
from .keys import FLUKE_KEYS
from .vary import MAX_POINTS, Axis


@dataclass(frozen=True)
class Request:
    """A sweep's inputs, checked.

    Attributes:
        cfg: The configuration.
        keys: The varied keys.
        points: The points, each one value per key, distinct.
        settings: What each point computes.
        joints: N-1, the number of joints (the torque columns).
        code: The code that defines the numbers: the package version and the model's definition hash.
    """

    cfg: dict
    keys: tuple[str, ...]
    points: tuple[tuple[float, ...], ...]
    settings: SweepSettings
    joints: int
    code: str


def check_varied(key: str) -> None:
    """A key a sweep can vary: not the sweep's own settings, not a drawing-only key.

    Raises:
        ConfigError: A malformed or unknown key, or one a sweep cannot vary.
    """
    section, name, _ = _keys.parse_key(key)
    if section == "sim":
        raise _config.ConfigError(f"--vary {key}: [sim] holds the sweep's own settings (one value per sweep); "
                                  "run one sweep per value, with --set")
    if f"{section}.{name}" in _config.DRAWING_KEYS:
        raise _config.ConfigError(f"--vary {key}: {section}.{name} is drawing only and changes no number")


def check_axes(axes: Sequence[Axis]) -> None:
    """ConfigError when the axes repeat a key or a value, or vary a key a sweep cannot vary (the grid's
    size is bounded where it is built, ``vary.grid``)."""
    keys = [a.key for a in axes]
    if len(set(keys)) != len(keys) or len(set(map(_keys.parse_key, keys))) != len(keys):  # [0] is [joint1]
        raise _config.ConfigError(f"--vary: a key is given twice ({', '.join(keys)})")
    for a in axes:
        check_varied(a.key)
        if len(set(a.values)) != len(a.values):
            raise _config.ConfigError(f"{a.key}: the values repeat ({', '.join(f'{v:g}' for v in a.values)}); "
                                      "give COUNT 1 for a single value")


def check_backend(jobs: int, backend: str, scheduler: str | None) -> None:
    """Where the sweep runs: ``jobs`` threads or workers (>= 1), a known backend, a scheduler only for Dask.

    Args:
        jobs: Threads (threads backend) or local workers (Dask).
        backend: ``threads`` or ``dask``.
        scheduler: A Dask scheduler's address, or None.

    Raises:
        ConfigError: The option that is wrong, and its valid values.
    """
    if jobs < 1:
        raise _config.ConfigError(f"--jobs must be >= 1, got {jobs}")
    if backend not in BACKENDS:
        raise _config.ConfigError(f"--backend must be threads or dask, got {backend!r}")
    if scheduler is not None and backend != "dask":
        raise _config.ConfigError(f"--scheduler {scheduler} needs --backend dask (the threads backend runs in this "
                                  "process)")


def check(cfg: dict, keys: Sequence[str], points: Sequence[Sequence[float]], settings: SweepSettings, *,
          jobs: int = 1, backend: str = "threads", scheduler: str | None = None) -> Request:
    """The request of a sweep: where it runs, its keys, its points and every point's configuration checked.

    Args:
        cfg: The configuration.
        keys: The varied keys (``robodolphin.keys``).
        points: The points, each a value of every key.
        settings: What each point computes (``point.settings_from_config``).
        jobs: Threads, or Dask workers.
        backend: ``threads`` or ``dask``.
        scheduler: The Dask scheduler's address, or None.

    Returns:
        The request.

    Raises:
        ConfigError: A bad backend option, a key a sweep cannot vary, points that do not match the keys or
            repeat, too many points, or a point whose configuration does not build (the message names its
            keys and values).
    """
    check_backend(jobs, backend, scheduler)
    keys = tuple(str(k) for k in keys)
    for k in keys:
        check_varied(k)
    points = tuple(tuple(float(v) for v in p) for p in points)
    if any(len(p) != len(keys) for p in points):
        raise _config.ConfigError(f"every point needs one value per key ({', '.join(keys)})")
    if len(set(points)) != len(points):
        raise _config.ConfigError("the points must be distinct (a grid axis repeats a value)")
    if len(points) > MAX_POINTS:
        raise _config.ConfigError(f"{len(points)} points; at most {MAX_POINTS} per sweep")
    check_configurations(cfg, keys, points)
    robot = _config.robot(cfg)
    # The row's columns too: a point stored by code whose rows had other columns is computed again.
    return Request(cfg, keys, points, settings, robot.links - 1,
                   f"robodolphin {__version__}; model {robot.model.definition_hash}; "
                   f"rows {digest(list(point.columns(robot.links - 1)))[:16]}")


def check_configurations(cfg: dict, keys: Sequence[str], points: Sequence[Sequence[float]]) -> None:
    """Build the robot and gait of every distinct configuration of the points (cached for the run), and
    check every point's fluke values: a bad value anywhere is a ConfigError naming its keys and values.

    Args:
        cfg: The configuration.
        keys: The varied keys.
        points: The points, each a value of every key.

    Raises:
        ConfigError: A point whose configuration cannot be built, naming its keys and values.
    """
    other = [k for k in keys if k not in FLUKE_KEYS]
    for values in dict.fromkeys(_keys.group_of(keys, p) for p in points):
        try:
            built(_keys.config_of(cfg, other, values))
        except ValueError as e:
            where = ", ".join(f"{k}={v:g}" for k, v in zip(other, values))
            raise _config.ConfigError(f"--vary {where}: {e}" if where else str(e)) from None
    for p in points:
        _config.fluke_values(cfg, *_keys.fluke_of(cfg, keys, p))
