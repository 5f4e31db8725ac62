"""Configuration: the paper preset, TOML files and ``section.key=value`` overrides.

A configuration is a dict of sections ([robot], [hydro], [wave], [gait],
[sim]).  Unknown sections and keys are refused with a :class:`ConfigError`
naming them; physical ranges are checked where the values are used (the C++
``Robot`` and the gait's ``WaveParams``), whose messages name the field too.
"""

from __future__ import annotations

import copy
import math
import os
import tomllib
from importlib import resources
from typing import Any, Iterable

from . import _core
from . import gait as _gait


class ConfigError(ValueError):
    """A configuration value or key is invalid; the message names the key."""


_PAPER_TOML = resources.files(__package__).joinpath("configs", "paper.toml")

# Integration and study settings that the paper does not fix.
_SIM_DEFAULTS = {
    "periods": 60,             # from-rest run length, gait periods
    "samples_per_period": 50,  # output samples per period
    "rtol": 1e-8,              # integrator relative tolerance
    "atol": 1e-10,             # integrator absolute tolerance
    "integrator": "dopri5",    # "dopri5" | "dop853" | "cvode" (reference) | "rk4" (hard switch)
    "rk4_steps_per_period": 4000,
}

_INTEGRATORS = ("dopri5", "dop853", "cvode", "rk4")

_ROBOT_KEYS = ("mass", "length", "inertia", "area", "mass_centre", "hydro_centre")
_HYDRO_KEYS = (
    "rho", "head_axial_area", "C_D1", "C_N", "AR", "e", "C_Dx", "alpha_stall_deg",
    "plate_model", "g", "d", "head_drag", "tail_drag", "fluke_force", "buoyancy",
)


def _paper() -> dict[str, dict[str, Any]]:
    with _PAPER_TOML.open("rb") as fh:
        cfg = tomllib.load(fh)
    cfg["sim"] = dict(_SIM_DEFAULTS)
    return cfg


_DEFAULT = _paper()


def default_config() -> dict[str, dict[str, Any]]:
    """The paper preset (configs/paper.toml plus the [sim] defaults)."""
    return copy.deepcopy(_DEFAULT)


def _known(section: str) -> tuple[str, ...]:
    return tuple(_DEFAULT[section])


def set_value(cfg: dict, key: str, value: Any) -> None:
    """Set ``section.name`` (e.g. ``hydro.alpha_stall_deg``) after checking the key."""
    if key.count(".") != 1:
        raise ConfigError(f"key {key!r} must be section.name, e.g. hydro.alpha_stall_deg")
    section, name = key.split(".")
    if section not in _DEFAULT:
        raise ConfigError(f"unknown section '{section}' in '{key}' (known: {', '.join(_DEFAULT)})")
    if name not in _known(section):
        raise ConfigError(f"unknown key '{key}' (known in [{section}]: {', '.join(_known(section))})")
    cfg[section][name] = value


def parse_literal(key: str, text: str) -> Any:
    """A TOML literal (``1.5``, ``[0.3, 0.1]``, ``"sin"``, ``true``), or JSON (the gait's parser)."""
    try:
        return _gait._parse_literal(key, text)
    except ValueError as e:
        raise ConfigError(str(e)) from None


def apply_overrides(cfg: dict, overrides: Iterable[str]) -> dict:
    """Apply ``section.key=value`` strings in place; returns cfg."""
    for item in overrides or ():
        if "=" not in item:
            raise ConfigError(f"--set {item!r}: expected key=value, e.g. hydro.d=0.02")
        key, text = item.split("=", 1)
        key = key.strip()
        set_value(cfg, key, parse_literal(key, text.strip()))
    return cfg


def load_config(path: str | os.PathLike | None = None, overrides: Iterable[str] = ()) -> dict:
    """The paper preset, updated from a TOML file (if given) and overrides."""
    cfg = default_config()
    if path is not None:
        try:
            data = _gait.read_toml(path)
        except ValueError as e:
            raise ConfigError(str(e)) from None
        for section, table in data.items():
            if not isinstance(table, dict):
                raise ConfigError(f"config {os.fspath(path)}: '{section}' must be a [table]")
            for name, value in table.items():
                set_value(cfg, f"{section}.{name}", value)
    apply_overrides(cfg, overrides)
    validate(cfg)
    return cfg


def _number(key: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConfigError(f"{key} must be a number, got {value!r}")
    x = float(value)
    if not math.isfinite(x):
        raise ConfigError(f"{key} must be finite, got {value!r}")
    return x


def _numbers(key: str, value: Any, n: int | None) -> list[float]:
    if not isinstance(value, (list, tuple)):
        raise ConfigError(f"{key} must be a list of numbers, got {value!r}")
    out = [_number(f"{key}[{i}]", v) for i, v in enumerate(value)]
    if n is not None and len(out) != n:
        raise ConfigError(
            f"{key} must have one entry per link: robot.mass gives {n} links, {key} has {len(out)}"
        )
    return out


def _flag(key: str, value: Any) -> bool:
    if not isinstance(value, bool):
        raise ConfigError(f"{key} must be true or false, got {value!r}")
    return value


def validate(cfg: dict) -> None:
    """Type and shape checks (ranges are checked by robot() and gait())."""
    r = cfg["robot"]
    n = len(_numbers("robot.mass", r["mass"], None))
    if n < 2:
        raise ConfigError(f"robot.mass: the chain needs at least 2 links, got {n}")
    for k in _ROBOT_KEYS:
        _numbers(f"robot.{k}", r[k], n)
    h = cfg["hydro"]
    _numbers("hydro.C_N", h["C_N"], n)
    for k in ("rho", "head_axial_area", "C_D1", "AR", "e", "C_Dx", "alpha_stall_deg", "g", "d"):
        _number(f"hydro.{k}", h[k])
    for k in ("head_drag", "tail_drag", "fluke_force", "buoyancy"):
        _flag(f"hydro.{k}", h[k])
    if h["plate_model"] not in ("paper", "sin"):
        raise ConfigError(f"hydro.plate_model must be \"paper\" or \"sin\", got {h['plate_model']!r}")
    s = cfg["sim"]
    periods = _number("sim.periods", s["periods"])
    if not 0 < periods <= 1e5:
        raise ConfigError(f"sim.periods must be in (0, 1e5], got {periods}")
    for k in ("rtol", "atol"):
        v = _number(f"sim.{k}", s[k])
        if not 0 < v < 1:
            raise ConfigError(f"sim.{k} must be in (0, 1), got {v}")
    for k in ("samples_per_period", "rk4_steps_per_period"):
        v = s[k]
        if isinstance(v, bool) or not isinstance(v, int) or v < 1:
            raise ConfigError(f"sim.{k} must be a positive integer, got {v!r}")
    if s["integrator"] not in _INTEGRATORS:
        raise ConfigError(f"sim.integrator must be one of {', '.join(map(repr, _INTEGRATORS))}, got {s['integrator']!r}")
    g = cfg["gait"]
    k_amp = _number("gait.k_amp", g["k_amp"])
    if k_amp < 0:
        raise ConfigError(f"gait.k_amp must be >= 0, got {k_amp}")
    _number("gait.psi_deg", g["psi_deg"])


def robot(cfg: dict) -> "_core.Robot":
    """The immutable C++ robot of a configuration (validated, errors name the field)."""
    validate(cfg)
    rp = _core.RobotParams()
    for k in _ROBOT_KEYS:
        setattr(rp, k, [float(v) for v in cfg["robot"][k]])
    h = cfg["hydro"]
    hp = _core.HydroParams()
    for k in _HYDRO_KEYS:
        if k == "alpha_stall_deg":
            hp.alpha_stall = math.radians(float(h[k]))
        elif k == "C_N":
            hp.C_N = [float(v) for v in h[k]]
        else:
            setattr(hp, k, h[k])
    try:
        return _core.Robot(rp, hp)
    except ValueError as e:
        msg = str(e).replace("hydro.alpha_stall (rad)", "hydro.alpha_stall_deg (as radians)")
        raise ConfigError(msg) from None


def base_gait(cfg: dict) -> "_gait.FourierGait":
    """The fitted body-wave gait of a configuration, before the fluke modification."""
    g = cfg["gait"]
    wave = _gait.WaveParams.from_dict(cfg["wave"])
    return _gait.fit_gait(
        [float(v) for v in cfg["robot"]["length"]], wave, samples=g["samples"], harmonics=g["harmonics"]
    )


def core_gait(gait: "_gait.FourierGait") -> "_core.FourierGait":
    """The C++ evaluator of a Python FourierGait (same coefficient layout)."""
    return _core.FourierGait(gait.omega, gait.harmonics, gait.coeffs)


def gait(cfg: dict, k_amp: float | None = None, psi_deg: float | None = None) -> "_gait.FourierGait":
    """The commanded gait: the fit with the fluke modified by (k_amp, psi)."""
    g = cfg["gait"]
    k = g["k_amp"] if k_amp is None else k_amp
    p = g["psi_deg"] if psi_deg is None else psi_deg
    k = _number("k_amp", k)
    p = _number("psi_deg", p)
    if k < 0:
        raise ConfigError(f"k_amp must be >= 0, got {k}")
    return base_gait(cfg).with_fluke(k, math.radians(p))
