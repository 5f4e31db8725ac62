"""The key language of configurations: what ``section.name`` and ``section.name[i]`` name, their units,
setting them.

A key is ``section.name`` (``hydro.alpha_stall_deg``, ``wave.f``) or one element
of a per-link or per-joint list, ``section.name[i]`` with a 0-based index
(``robot.mass[3]`` is the paper robot's fluke, ``hydro.C_N[2]``,
``gait.amp_factor[0]`` the first prescribed joint), or, in the numbering of the
figures and ``--max-torque`` (joint k joins links k and k+1, its angle theta_(k+1)),
``section.name[jointK]`` of a per-joint list and ``section.name[linkK]`` of a per-link
list, K from 1 (``gait.amp_factor[joint1]`` is ``gait.amp_factor[0]``,
``robot.mass[link4]`` is ``robot.mass[3]``; the other kind is refused).  A key keeps
the spelling it was given in every output (a column, a store), so the 0-based
spelling means what it always meant.  Only numeric values can be varied.

``gait.k_amp`` and ``gait.psi_deg`` (the paper's fluke modification) are the
"fluke keys": points that differ only in them share one robot and one fitted
gait, which is what makes them cheap to sweep together.  Every step of a sweep
speaks this language (``robodolphin.sweep``); parsing ``--vary`` text is
``robodolphin.vary``.
"""

from __future__ import annotations

import copy
import functools
import re
from typing import Sequence

from .schema import ConfigError
from . import schema

FLUKE_KEYS = ("gait.k_amp", "gait.psi_deg")

_KEY = re.compile(r"^([a-z_]+)\.([A-Za-z_][A-Za-z0-9_]*)(?:\[(\d+|joint\d+|link\d+)\])?$")
# The numbered spellings: [jointK] of a per-joint list, [linkK] of a per-link list (K from 1).
_NUMBERED = {"joint": schema.PER_JOINT, "link": schema.PER_LINK}
# Lists over the prescribed joints (N-1 entries, or empty for "unmodified").
JOINT_LISTS = {"gait.amp_factor": 1.0, "gait.phase_deg": 0.0,
               # spatial gaits (robodolphin.spatial): every joint's bias, a yaw/roll joint's own sinusoid
               "gait.bias_deg": 0.0, "gait.lateral_amp_deg": 0.0, "gait.lateral_phase_deg": 0.0}

# Schedules as Fourier series in the gait's period, [a0, a1, b1, ...] (the flippers' deflections).
FOURIER_LISTS = ("flippers.starboard_deg", "flippers.port_deg")

@functools.lru_cache(maxsize=256)
def parse_key(key: str) -> tuple[str, str, int | None]:
    """(section, name, index or None); ConfigError for a malformed or unknown key."""
    # Cached: every configuration a sweep or an optimization builds sets its keys through here.
    m = _KEY.match(key.strip())
    if not m:
        raise ConfigError(f"--vary key {key!r} must be section.name, section.name[i] (0-based), section.name[jointK] "
                          "or section.name[linkK] (from 1), e.g. hydro.alpha_stall_deg, robot.mass[3] or robot.mass[link4]")
    section, name, index = m.group(1), m.group(2), m.group(3)
    if f"{section}.{name}" not in schema.KEYS:
        raise ConfigError(f"--vary: unknown key '{section}.{name}' (`robodolphin keys` lists every key)")
    if index is None or index.isdigit():
        return section, name, None if index is None else int(index)
    word = index.rstrip("0123456789")
    number = int(index[len(word):])
    kind = schema.KEYS[f"{section}.{name}"].kind
    if kind != _NUMBERED[word]:
        other = next((w for w, k in _NUMBERED.items() if k == kind), None)
        raise ConfigError(f"--vary {key}: {section}.{name} is not a per-{word} list"
                          + (f": name its element {section}.{name}[{other}K]" if other else
                             f": name its element by its 0-based position, {section}.{name}[i]"))
    if number < 1:
        raise ConfigError(f"--vary {key}: {word}s are numbered from 1 ({section}.{name}[{word}1] is the first)")
    return section, name, number - 1


def _list_for(cfg: dict, section: str, name: str) -> list:
    value = cfg[section][name]
    if not isinstance(value, list):
        raise ConfigError(f"--vary {section}.{name}[i]: {section}.{name} is not a list")
    if not value and f"{section}.{name}" in JOINT_LISTS:
        joints = len(cfg["robot"]["mass"]) - 1
        value = [JOINT_LISTS[f"{section}.{name}"]] * joints
        cfg[section][name] = value
    return value


def set_value(cfg: dict, key: str, value: float) -> None:
    """Set a (possibly indexed) numeric key in place.

    Args:
        cfg: The configuration.
        key: ``section.name`` or ``section.name[i]`` (0-based index into a per-link or per-joint list).
        value: The value.

    Raises:
        ConfigError: A malformed or unknown key, or an index out of range.
    """
    section, name, index = parse_key(key)
    if index is None:
        old = cfg[section][name]
        if isinstance(old, (bool, str, list)):
            raise ConfigError(f"--vary {key}: {section}.{name} is not a number"
                                      + (f" (vary one element: {key}[i])" if isinstance(old, list) else ""))
        cfg[section][name] = float(value)
        return
    lst = _list_for(cfg, section, name)
    if index >= len(lst):
        word = next((w for w in _NUMBERED if f"[{w}" in key), None)
        if word:
            raise ConfigError(f"--vary {key}: {word} {index + 1} is out of range ({section}.{name} has "
                              f"{len(lst)} entries, {word}1..{word}{len(lst)})")
        raise ConfigError(f"--vary {key}: index {index} is out of range ({section}.{name} has "
                                  f"{len(lst)} entries, indices 0..{len(lst) - 1})")
    lst = list(lst)
    lst[index] = float(value)
    cfg[section][name] = lst


def unit(key: str) -> str:
    """The unit of a (possibly indexed) key, from its declaration (e.g. ``kg`` for ``robot.mass[3]``)."""
    section, name, _ = parse_key(key)
    return schema.KEYS[f"{section}.{name}"].unit


def describe(key: str) -> tuple[str, str]:
    """What a (possibly indexed) key is and its unit: ``("mass of link 7", "kg")`` for ``robot.mass[6]``.

    Args:
        key: ``section.name`` or ``section.name[i]`` (0-based index).

    Returns:
        ``(name, unit)``: the declared name (mathtext symbols; for an element, which link or joint),
        and the unit (``"1"`` for a dimensionless key).

    Raises:
        ConfigError: A malformed or unknown key.
    """
    section, name, index = parse_key(key)
    base = f"{section}.{name}"
    declared = schema.KEYS[base]
    text = declared.figure_label
    if index is not None:
        if base in JOINT_LISTS:  # theta_(i+2): the joint lists start at the first prescribed angle
            symbol = {"gait.amp_factor": "a", "gait.phase_deg": r"\phi"}.get(base)
            text = (rf"{text} ${symbol}_{{{index + 2}}}$ of joint {index + 1} ($\theta_{{{index + 2}}}$)" if symbol
                    else rf"{text} of joint {index + 1} ($\theta_{{{index + 2}}}$)")
        elif base in FOURIER_LISTS:  # [a0, a1, b1, a2, ...] over the gait's period
            text = f"{text} {'a0 (constant)' if index == 0 else ('a' if index % 2 else 'b') + str((index + 1) // 2)}"
        else:
            text = f"{text} of link {index + 1}"
    return text, declared.unit


def config_of(cfg: dict, keys: Sequence[str], values: Sequence[float]) -> dict:
    """A copy of ``cfg`` with the keys set to the values.

    Args:
        cfg: The configuration.
        keys: The keys (indexed ones included).
        values: One value per key.

    Returns:
        The new configuration.
    """
    out = copy.deepcopy(cfg)
    for k, v in zip(keys, values):
        set_value(out, k, v)
    return out


def blank(cfg: dict, keys: Sequence[str]) -> dict:
    """A copy of ``cfg`` with the varied values replaced by None: what the points of a sweep share.

    Args:
        cfg: The configuration.
        keys: The varied keys.

    Returns:
        The copy.
    """
    out = copy.deepcopy(cfg)
    for key in keys:
        section, name, index = parse_key(key)
        if index is None:
            out[section][name] = None
        else:
            lst = list(_list_for(out, section, name))
            if index < len(lst):
                lst[index] = None
            out[section][name] = lst
    return out


def fluke_of(cfg: dict, keys: Sequence[str], point: Sequence[float]) -> tuple[float, float]:
    """The point's (k_amp, psi_deg): its own values where varied, else the configuration's.

    Args:
        cfg: The configuration.
        keys: The varied keys.
        point: The point's value of every key.

    Returns:
        (k_amp, psi_deg in deg).
    """
    k = point[keys.index("gait.k_amp")] if "gait.k_amp" in keys else cfg["gait"]["k_amp"]
    p = point[keys.index("gait.psi_deg")] if "gait.psi_deg" in keys else cfg["gait"]["psi_deg"]
    return float(k), float(p)


def group_of(keys: Sequence[str], point: Sequence[float]) -> tuple[float, ...]:
    """The point's values of the non-fluke keys: points with equal groups share robot and gait.

    Args:
        keys: The varied keys.
        point: The point's value of every key.

    Returns:
        The values of the keys that are not fluke keys, in key order.
    """
    return tuple(v for k, v in zip(keys, point) if k not in FLUKE_KEYS)
