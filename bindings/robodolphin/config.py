"""Configuration: the defaults, TOML files and ``section.key=value`` overrides, and their checks.

The only place that reads configuration files.  A configuration is a dict of
sections ([robot], [hydro], [wave], [gait], [sim]) of keys; every key is declared
once in :mod:`robodolphin.schema` (kind, unit, default, valid range, doc), and
everything here reads it from there: the defaults (:func:`default_config`), the
checks of types, lengths and ranges (:func:`validate`: a ``ConfigError`` naming
the key and its valid range), and the conditions on several keys that the schema
states in words (``Key.rule``).  ``configs/paper.toml`` is the readable preset: its
values are the schema's defaults (``tests/test_schema.py``).
This module also builds what a configuration describes: the immutable C++
``Robot`` (``robot``; a link count without a compiled-in model is built or
loaded from the cache by ``robodolphin.models`` first; C++ checks the body and
the loads' keys again) and the fitted gait (``base_gait``, ``gait``).
"""

from __future__ import annotations

import copy
import dataclasses
import functools
import json
import math
import numbers
import os
import tomllib
from typing import Any, Iterable

from . import _core
from . import models as _models
from . import spatial as _spatial
from . import schema
from .derive.definition import MAX_LINKS
from .gait import _checks
from .gait.fluke import FlukeModification
from .gait.profile import FourierGait, fit_gait
from .gait.wave import WaveParams
from .schema import ConfigError, shown

MAX_CONFIG_BYTES = 1 << 20  # a configuration file is a few kilobytes (--config /dev/zero is not one)

# The C++ core's integrator registry (docs/model.md §6, docs/design/core.md §2), by name.
INTEGRATOR_INFO = {i.name: i for i in _core.integrators()}
INTEGRATORS = tuple(INTEGRATOR_INFO)
# Keys that do not enter the computation (drawing only): not part of what defines a result.
DRAWING_KEYS = tuple(k.name for k in schema.KEYS.values() if k.drawing)
# The body's keys: the fields of the C++ RobotParams.
_ROBOT_KEYS = tuple(k.key for k in schema.KEYS.values() if k.core == "body")

_DEFAULT = schema.defaults()


def check_number(name: str, value: Any, lo: float, hi: float, unit: str, lo_open: bool = False) -> float:
    """``value`` as a float in [lo, hi] (or (lo, hi] with ``lo_open``), else one ConfigError line
    naming ``name``, the range and its unit (a bool, a non-number or a non-finite value too; NumPy's
    numbers are numbers)."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not math.isfinite(value):
        raise ConfigError(f"{name} must be a finite number ({unit}), got {value!r}")
    v = float(value)
    if not ((v > lo) if lo_open else (v >= lo)) or not v <= hi:
        raise ConfigError(f"{name} must be in {'(' if lo_open else '['}{lo:g}, {hi:g}] {unit}, got {value!r}")
    return v


def default_config() -> dict[str, dict[str, Any]]:
    """The paper preset: every key at its default (:mod:`robodolphin.schema`; a fresh copy)."""
    return copy.deepcopy(_DEFAULT)


def _known(section: str) -> tuple[str, ...]:
    return tuple(_DEFAULT[section])


def set_value(cfg: dict, key: str, value: Any) -> None:
    """Set ``section.name`` (e.g. ``hydro.alpha_stall_deg``) in place, after checking the key.

    Args:
        cfg: The configuration.
        key: ``section.name``.
        value: The value (checked when the robot or gait is built).

    Raises:
        ConfigError: The section or the key is unknown.
    """
    if key.count(".") != 1:
        raise ConfigError(f"key {key!r} must be section.name, e.g. hydro.alpha_stall_deg")
    section, name = key.split(".")
    if section not in _DEFAULT:
        raise ConfigError(f"unknown section '{section}' in '{key}' (known: {', '.join(_DEFAULT)})")
    if name not in _known(section):
        raise ConfigError(f"unknown key '{key}' (known in [{section}]: {', '.join(_known(section))})")
    cfg[section][name] = value


def _path(name: str, path: Any) -> str:
    if isinstance(path, bool) or not isinstance(path, (str, os.PathLike)):
        raise ConfigError(f"{name} must be a file path (str or os.PathLike), got {type(path).__name__} {path!r}")
    return os.fspath(path)


def read_toml(path: str | os.PathLike) -> dict[str, Any]:
    """A TOML file's tables; ConfigError naming the file when it cannot be read or is not TOML."""
    p = _path("config path", path)
    try:
        with open(p, "rb") as fh:
            data = fh.read(MAX_CONFIG_BYTES + 1)  # bounded: /dev/zero or a huge file is refused, not read
        if len(data) > MAX_CONFIG_BYTES:
            raise ConfigError(f"config {p}: larger than {MAX_CONFIG_BYTES // 1024} KiB; not a configuration file")
        return tomllib.loads(data.decode("utf-8"))
    except RecursionError:
        raise ConfigError(f"config {p}: nested too deeply to be a configuration") from None
    except tomllib.TOMLDecodeError as e:
        raise ConfigError(f"config {p}: invalid TOML: {e}") from None
    except UnicodeDecodeError as e:
        raise ConfigError(f"config {p}: not a TOML file (not UTF-8 text: byte 0x{e.object[e.start]:02x} "
                          f"at offset {e.start})") from None
    except IsADirectoryError:
        raise ConfigError(f"config {p}: is a directory, not a TOML file") from None
    except OSError as e:
        raise ConfigError(f"config {p}: cannot read: {e.strerror}") from None


def parse_literal(key: str, text: str) -> Any:
    """An override's value: a TOML literal (``1.5``, ``[0.3, 0.1]``, ``"sin"``, ``true``) or JSON; else ConfigError."""
    for parse in (lambda: tomllib.loads(f"v = {text}")["v"], lambda: json.loads(text)):
        try:
            return parse()
        except RecursionError:
            raise ConfigError(f"--set {key}: the value is nested too deeply") from None
        except ValueError:  # (TOMLDecodeError is one) the next reading, or the message below
            pass
    raise ConfigError(f"--set {key}: cannot parse value {shown(text, 60)} as a TOML/JSON literal "
                      "(strings need quotes)")


def apply_overrides(cfg: dict, overrides: Iterable[str]) -> dict:
    """Apply ``section.key=value`` strings (``--set``) to ``cfg`` in place and return it.

    Args:
        cfg: The configuration.
        overrides: The strings; values are TOML literals (``hydro.d=0.02``, ``'robot.mass=[7, 0.1]'``); one
            element of a per-link or per-joint list is named as ``--vary`` names it, 0-based
            (``robot.mass[0]=5``: link 1, the head; ``gait.amp_factor[0]=0.8``: joint 1, theta_2).

    Raises:
        ConfigError: A string is malformed or names an unknown key.
    """
    if isinstance(overrides, (str, bytes)):
        raise ConfigError(f"overrides must be a list of 'section.key=value' strings, got the string {overrides!r}")
    for item in overrides or ():
        if not isinstance(item, str):
            raise ConfigError(f"overrides must be 'section.key=value' strings, got {type(item).__name__} {item!r}")
        if "=" not in item:
            raise ConfigError(f"--set {item!r}: expected key=value, e.g. hydro.d=0.02")
        key, text = item.split("=", 1)
        key = key.strip()
        if key.endswith("]"):  # one element of a per-link or per-joint list, as --vary names it: robot.mass[0]
            _set_element(cfg, key, text.strip())
            continue
        set_value(cfg, key, parse_literal(key, text.strip()))
    return cfg


def _set_element(cfg: dict, key: str, text: str) -> None:
    """``--set section.name[i]=value``: the key language of ``--vary`` (``robodolphin.keys``, 0-based index)."""
    from . import keys as _keys  # keys builds on this module

    try:
        value = float(text)
    except ValueError:
        raise ConfigError(f"--set {key}={text}: one element of a list takes a number") from None
    try:
        _keys.set_value(cfg, key, value)
    except ConfigError as e:
        raise ConfigError(str(e).replace("--vary", "--set")) from None


def load_config(path: str | os.PathLike | None = None, overrides: Iterable[str] = ()) -> dict:
    """The paper preset, updated from a TOML file (if given) and then by the overrides.

    Args:
        path: A TOML configuration; its sections replace the preset's values key by key.
        overrides: ``section.key=value`` strings, e.g. ``"hydro.d=0.02"`` (values are TOML literals).

    Returns:
        The configuration: a dict of sections (``robot``, ``hydro``, ``wave``, ``gait``, ``sim``, ...).

    Raises:
        ConfigError: An unknown key, a bad value or an unreadable file (the message names it).
    """
    cfg = default_config()
    if path is not None:
        path = _path("load_config's path", path)
        data = read_toml(path)
        for section, table in data.items():
            if not isinstance(table, dict):
                raise ConfigError(f"config {os.fspath(path)}: '{section}' must be a [table]")
            for name, value in table.items():
                set_value(cfg, f"{section}.{name}", value)
    apply_overrides(cfg, overrides)
    validate(cfg)
    return cfg


def check_structure(cfg: Any, name: str = "cfg") -> None:
    """A configuration is a dict of the known sections, each a dict of known keys, none missing.

    Args:
        cfg: The configuration.
        name: How the messages name it.

    Raises:
        ConfigError: A section or key is unknown or missing, or ``cfg`` is not a configuration dict.
    """
    if isinstance(cfg, (str, os.PathLike)):
        raise ConfigError(f"{name} must be a configuration dict (from rd.load_config()), got the path {cfg!r}; "
                          "load a file with rd.load_config(path)")
    if not isinstance(cfg, dict):
        raise ConfigError(f"{name} must be a configuration dict (from rd.load_config()), "
                          f"got {type(cfg).__name__}")
    missing = [s for s in _DEFAULT if s not in cfg]
    if missing:
        raise ConfigError(f"{name} is missing the section(s) {', '.join(missing)} "
                          "(start from rd.load_config() or rd.default_config())")
    for section, table in cfg.items():
        if section not in _DEFAULT:
            raise ConfigError(f"unknown section '{section}' (known: {', '.join(_DEFAULT)})")
        if not isinstance(table, dict):
            raise ConfigError(f"[{section}] must be a dict of keys, got {type(table).__name__}")
        for key in table:
            if key not in _DEFAULT[section]:
                raise ConfigError(f"unknown key '{section}.{key}' (known in [{section}]: "
                                  f"{', '.join(_known(section))})")
        gone = [k for k in _DEFAULT[section] if k not in table]
        if gone:
            raise ConfigError(f"[{section}] is missing the key(s) {', '.join(f'{section}.{k}' for k in gone)}")


def links_of(cfg: dict) -> int:
    """The number of links: the length of ``robot.mass`` (a list of 2 to MAX_LINKS numbers)."""
    value = cfg["robot"]["mass"]
    if not isinstance(value, (list, tuple)):
        raise ConfigError(f"robot.mass must be a list of numbers, got {shown(value)}")
    n = len(value)
    if n < 2:
        raise ConfigError(f"robot.mass: the chain needs at least 2 links, got {n}")
    if n > MAX_LINKS:
        raise ConfigError(f"robot.mass: the chain has at most {MAX_LINKS} links (the derivation's limit), got {n}")
    return n


def validate(cfg: dict) -> None:
    """Every key's type, length and range (robodolphin.schema), and the conditions on several keys.

    Raises:
        ConfigError: The first bad key, named with its valid range.
    """
    check_structure(cfg)
    n = links_of(cfg)
    for key in schema.KEYS.values():
        value = cfg[key.section][key.key]
        if key.name == "robot.height" and (value is None or value == key.default):
            # Drawing only: a configuration saved before the key existed has none, and the preset's
            # heights stay when the number of links changes (robodolphin.body.rule_heights).
            if value is not None:
                key.check(value)
            continue
        key.check(value, n)
    g, w, s = cfg["gait"], cfg["wave"], cfg["sim"]
    if not 2 * g["harmonics"] < g["samples"]:
        raise ConfigError(f"gait.harmonics must be < gait.samples / 2 = {g['samples'] / 2:g} (M = {g['samples']} "
                          f"equispaced samples resolve harmonics below M/2), got {g['harmonics']}")
    if not 1 + w["b0"] * w["L"] > 0:
        raise ConfigError(f"wave.b0 must be > -1/wave.L = {-1 / w['L']:.6g} 1/m so that the wave speed "
                          f"C(x) = C_n (1 + b0 x) stays positive along the body, got {shown(w['b0'])}")
    if s["integrator"] == "rk4" and s["rk4_steps_per_period"] % s["samples_per_period"]:
        raise ConfigError(f"sim.rk4_steps_per_period must be a multiple of sim.samples_per_period "
                          f"({s['samples_per_period']}) with the rk4 integrator, got {s['rk4_steps_per_period']}")
    if s["integrator"] == "rk4" and abs(s["periods"] - round(s["periods"])) > 1e-12:  # as C++ checks it
        raise ConfigError(f"sim.periods must be a whole number with the rk4 integrator (its fixed steps end "
                          f"on whole periods), got {shown(s['periods'])}")
    _spatial.validate(cfg, ConfigError)  # robot.joint_axes against the lateral sinusoids (pitch joints: none)


def fluke_values(cfg: dict, k_amp: Any, psi_deg: Any, names: tuple[str, str] = ("gait.k_amp", "gait.psi_deg")
                 ) -> tuple[float, float]:
    """(k_amp, psi_deg) as floats within gait.k_amp's and gait.psi_deg's ranges.

    Args:
        cfg: The configuration (its ``gait.psi_unit`` says what psi_deg counts).
        k_amp: The fluke's amplitude factor.
        psi_deg: The fluke's phase advance (gait.psi_unit's unit).
        names: How the messages name the two.

    Returns:
        ``(k_amp, psi_deg)`` as floats.

    Raises:
        ConfigError: A value is not a number or outside its range.
    """
    k = schema.KEYS["gait.k_amp"].check(k_amp, name=names[0])
    key = schema.KEYS["gait.psi_deg"]
    if cfg["gait"].get("psi_unit") == "samples":  # the same bound, counted in samples
        key = dataclasses.replace(key, unit="samples")
    return k, key.check(psi_deg, name=names[1])


def parameters(cfg: dict) -> "_core.ParamSet":
    """The ``_core.ParamSet`` of a configuration: every key a C++ load reads (``Key.core == "params"``),
    checked (ConfigError naming the key)."""
    n = links_of(cfg)
    out = _core.ParamSet()
    for key in schema.KEYS.values():
        if key.core != "params":
            continue
        value = key.check(cfg[key.section][key.key], n)
        if key.kind == schema.FLAG:
            out.set_flag(key.name, value)
        elif key.kind == schema.CHOICE:
            out.set_choice(key.name, value)
        elif isinstance(value, list):
            out.set_list(key.name, value)
        else:
            out.set_number(key.name, value)
    return out


def params(cfg: dict) -> "tuple[_core.RobotParams, _core.ParamSet]":
    """The C++ parameters of a configuration, validated (ConfigError naming the field)."""
    validate(cfg)
    rp = _core.RobotParams()
    for k in _ROBOT_KEYS:
        setattr(rp, k, [float(v) for v in cfg["robot"][k]])
    ps = parameters(cfg)
    try:
        _core.validate_robot(rp, ps)  # C++'s own checks: the same ranges (tests/test_schema.py)
    except ValueError as e:
        raise ConfigError(str(e)) from None
    return rp, ps


def robot(cfg: dict) -> "_core.Robot | _core.SpatialRobot":
    """The immutable C++ robot of a configuration (validated, errors name the field).

    A link count with no compiled-in model is built (first use) or loaded from
    the cache (robodolphin.models.ensure; progress on stderr), so every caller,
    sweeps and Dask workers included, gets it the same way.  With ``robot.joint_axes``
    it is a ``_core.SpatialRobot`` on the spatial model of those axes (robodolphin.spatial).
    """
    rp, hp = params(cfg)
    if _spatial.joint_axes(cfg) and cfg["actuator"]["model"] != "ideal":  # docs/model.md §16
        raise ConfigError('actuator.model must be "ideal" with robot.joint_axes: actuators drive the planar chain only')
    if _spatial.joint_axes(cfg):
        return _spatial.robot(cfg, rp, hp)
    n = len(rp.mass)
    if n not in _core.available_models():
        _models.ensure(n)
    return _core.Robot(rp, hp)


def fitted_gait(cfg: dict) -> FourierGait:
    """The body-wave fit of a configuration: the robot's chain on the dolphin's wave."""
    g = cfg["gait"]
    try:
        lengths = _checks._check_lengths(cfg["robot"]["length"], name="robot.length")
        samples = _checks._check_samples(g["samples"], name="gait.samples")
        harmonics = _checks._check_harmonics(g["harmonics"], samples, name="gait.harmonics")
        wave = WaveParams.from_dict(cfg["wave"])
    except ValueError as e:
        raise ConfigError(str(e)) from None
    fit = _fit(tuple(float(x) for x in lengths), wave, samples, harmonics)
    # A fresh object per call: the coefficients are read-only and shared, the samples are the caller's.
    return FourierGait(fit.omega, fit.coeffs, copy.deepcopy(fit.samples))


@functools.lru_cache(maxsize=64)
def _fit(lengths: tuple, wave: WaveParams, samples: int, harmonics: int) -> FourierGait:
    # The fit costs about twice a 60-period run (root finding along the wave at every sample), and
    # every simulate() of a configuration needs it; the key is everything the fit reads.
    return fit_gait(lengths, wave, samples=samples, harmonics=harmonics)


def joint_modification(cfg: dict) -> tuple[list[float], list[float]]:
    """(a_j, phi_j in rad) of every prescribed joint from gait.amp_factor / gait.phase_deg."""
    n = len(cfg["robot"]["mass"]) - 1
    g = cfg["gait"]
    amps = [float(v) for v in g["amp_factor"]] or [1.0] * n
    phases = [math.radians(float(v)) for v in g["phase_deg"]] or [0.0] * n
    return amps, phases


def _at_gait_frequency(cfg: dict, fit: FourierGait) -> FourierGait:
    """The fit replayed at ``gait.frequency_hz`` (its joint profiles, amplitudes and phases kept, time scaled: theta(t)
    becomes theta(t f_g / f)); unchanged at 0 (the wave's frequency)."""
    f_g = float(cfg["gait"].get("frequency_hz", 0.0) or 0.0)
    if f_g == 0.0:
        return fit
    omega = 2.0 * math.pi * f_g
    samples = fit.samples
    if samples is not None:  # the fit's instants on the new time scale (its angles unchanged)
        samples = dataclasses.replace(samples, t=samples.t * (fit.omega / omega), omega=omega)
    return FourierGait(omega, fit.coeffs, samples)


def base_gait(cfg: dict) -> FourierGait:
    """The gait before the fluke modification: the fit, with the per-joint factors and phases applied."""
    fit = _at_gait_frequency(cfg, fitted_gait(cfg))
    amps, phases = joint_modification(cfg)
    if not (all(a == 1.0 for a in amps) and all(p == 0.0 for p in phases)):
        try:
            fit = fit.with_joints(amps, phases)
        except ValueError as e:
            raise ConfigError(f"gait.amp_factor/gait.phase_deg: {e}") from None
    return _spatial.apply_gait(cfg, fit)  # the yaw/roll joints' sinusoids and the biases (none: unchanged)


def core_gait(gait: FourierGait) -> "_core.FourierGait":
    """The C++ evaluator of a Python FourierGait (same coefficient layout)."""
    return _core.FourierGait(gait.omega, gait.harmonics, gait.coeffs)


def generated_gait(cfg: dict, core: "_core.FourierGait") -> "_core.FourierGait":
    """The gait ``gait.generator`` makes of the commanded gait ``core``: itself (``"fourier"``), or the
    gait of a CPG driving its shapes (``"cpg"``, docs/model.md §18), whose states the core integrates."""
    g = cfg["gait"]
    if g["generator"] != "cpg":
        return core
    if _spatial.joint_axes(cfg):
        raise ConfigError('gait.generator = "cpg" drives the planar chain only (robot.joint_axes must be [])')
    try:
        cpg = _core.make_cpg(core, parameters(cfg))  # the gait.cpg_* keys, read by C++ (cpp/src/cpg_params.cpp)
    except ValueError as e:
        raise ConfigError(str(e)) from None
    return cpg.gait()


# The drive keys that move the CPG's locked cycle off the fitted gait (docs/model.md §18); the others
# (coupling, rates, start) shape only the way to it.
_CPG_CYCLE_KEYS = (("cpg_frequency_ratio", 1.0), ("cpg_amplitude", 1.0), ("cpg_offset_deg", 0.0))


def require_fitted_cycle(cfg: dict, command: str) -> None:
    """ConfigError when ``gait.generator = "cpg"`` drives a cycle other than the fitted gait and ``command``
    computes on the fitted gait (its steady cycle): refused, never silently substituted. At the default
    drive the CPG's locked cycle is the fitted gait (docs/model.md §18) and nothing is refused."""
    g = cfg["gait"]
    if g.get("generator", "fourier") != "cpg":
        return
    moved = [f"gait.{k} = {g[k]!r}" for k, default in _CPG_CYCLE_KEYS
             if any(float(v) != default for v in (g[k] if isinstance(g[k], (list, tuple)) else [g[k]]))]
    if moved:
        raise ConfigError(f'{command} runs the fitted gait, not the CPG: gait.generator = "cpg" with '
                          f'{", ".join(moved)} is honoured only by rd.simulate and robodolphin control '
                          '(set gait.generator = "fourier", or the default drive; docs/model.md §18)')


def cpg(cfg: dict) -> "_core.Cpg":
    """The CPG of a configuration (docs/model.md §18): the commanded gait's shapes under the
    ``gait.cpg_*`` drive and constants, whatever ``gait.generator`` says. ``cpg.gait()`` is its
    gait; ``cpg.with_drive(frequency=, amplitude=, offset=)`` a new drive (Hz, 1, rad per joint)."""
    core = core_gait(gait(cfg))
    return generated_gait({**cfg, "gait": {**cfg["gait"], "generator": "cpg"}}, core).cpg


def fluke_modification(cfg: dict) -> FlukeModification:
    """What (k_amp, psi_deg) modify in this configuration: gait.fluke_reference, gait.psi_sense,
    gait.psi_unit (docs/model.md §7.5; the defaults are the joint angle, a lead, a phase)."""
    g = cfg["gait"]
    try:
        samples = _checks._check_samples(g["samples"], name="gait.samples")
        return FlukeModification(g["fluke_reference"], g["psi_sense"], g["psi_unit"], samples)
    except ValueError as e:
        raise ConfigError(str(e)) from None


def gait(cfg: dict, k_amp: float | None = None, psi_deg: float | None = None) -> FourierGait:
    """The commanded gait: the fit with the fluke modified by (k_amp, psi) as the configuration reads them.

    Args:
        cfg: The configuration.
        k_amp: The fluke's amplitude factor; default ``gait.k_amp``.
        psi_deg: The fluke's phase advance (deg); default ``gait.psi_deg``.
    """
    g = cfg["gait"]
    k = g["k_amp"] if k_amp is None else k_amp
    p = g["psi_deg"] if psi_deg is None else psi_deg
    k, p = fluke_values(cfg, k, p, ("k_amp", "psi_deg"))
    return fluke_modification(cfg).apply(base_gait(cfg), k, p)
