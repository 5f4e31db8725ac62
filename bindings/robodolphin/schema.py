"""The configuration schema: every key's kind, unit, default, valid range and doc, declared once.

A configuration is a dict of sections (``[robot]``, ``[hydro]``, ``[wave]``, ``[gait]``,
``[sim]``) of keys.  Each key is one :class:`Key` here, in :data:`KEYS` (by ``section.key``, in
the order a configuration file lists them).  Everything that describes or checks a key reads it
from this table: the configuration's defaults and checks (``robodolphin.config``), the
commented file ``robodolphin init`` writes, ``robodolphin keys`` and the ``--help`` texts, the
units and names of varied keys (``robodolphin.vary``, ``style.key_label``) and the documentation's
configuration reference (generated when the site is built).

Two kinds of declaration make the table:

* the keys the C++ loads read (``[hydro]`` today) are declared in C++, as ``ParamSpec``s beside the
  code that reads them (docs/design/core.md §3.2), and taken from ``_core.parameter_specs()`` as
  they are (a new load's keys appear here with no Python change; :data:`_PRESENTATION` may give
  one a figure label);
* every other key is declared below (``_DECLARED``): the body (``[robot]``), the wave, the gait,
  the integration settings.  Some of them are checked by C++ as well (the body by the ``Robot``,
  ``[sim]`` by ``check_options``): ``Key.core`` says where, and ``tests/test_schema.py`` checks
  that C++ accepts every bound just inside and refuses it just outside.

Adding a key: one ``Key`` in ``_DECLARED`` (or one ``ParamSpec`` in the C++ load that reads it).
A condition on several keys (``gait.harmonics < gait.samples / 2``) is written in ``Key.rule``
and checked by ``config.validate``.
"""

from __future__ import annotations

import copy
import math
import numbers
import re
from dataclasses import dataclass, field
from typing import Any

from . import _core
from . import schema_keys as _schema_keys

INF = math.inf


class ConfigError(ValueError):
    """A configuration value or key is invalid; the message names the key."""


# Kinds of value.
NUMBER, INTEGER, PER_LINK, PER_JOINT, FLAG, CHOICE = "number", "integer", "per_link", "per_joint", "flag", "choice"
LIST, JOINT_CHOICES = "list", "joint_choices"
KINDS = (NUMBER, INTEGER, PER_LINK, PER_JOINT, FLAG, CHOICE, LIST, JOINT_CHOICES)
# Sections left out of a result's identity while every key in them is at its default (each key
# omit_at_default): sections added after results were stored without them, so those still resume
# (robodolphin.canonical.numbers_part).  [flippers] is not one: identities have held it, emptied.
OMIT_EMPTY_SECTIONS = ("actuator", "warnings")
# Where C++ checks a key as well: "params" (a load's ParamSpec: the Robot's ParamSet), "body" (a
# RobotParams field, checked by the Robot), "options" (a SimOptions field, checked by check_options).
CORE_CHECKS = ("", "params", "body", "options")

SECTIONS = {
    "robot": "the chain, one entry per link [head, tail segments..., fluke] (docs/model.md §9.1: the paper's "
             "Table 1)",
    "hydro": "hydrodynamics: the loads' parameters (docs/model.md §5)",
    "wave": "Romanenko's body wave, Tursiops truncatus (docs/model.md §7.1)",
    "gait": "the gait fitted to the wave, and the fluke modification (docs/model.md §7.3-§7.5)",
    "sim": "integration settings (docs/model.md §9.2; not in the paper)",
    "flippers": "pectoral flippers of a spatial robot (docs/model.md §15.4)",
    "actuator": "the joints' actuators: ideal (the gait prescribed), a position servo or a DC motor "
                "(docs/model.md §16)",
    "warnings": "the thresholds of a result's warnings (robodolphin.evidence, docs/model.md §8.3); reporting only",
}


def shown(value: Any, limit: int = 40) -> str:
    """``repr(value)`` for a message, cut to ``limit`` characters (a 400-digit integer is named by its size).

    Args:
        value: The value.
        limit: The longest text.

    Returns:
        The text.
    """
    if isinstance(value, int) and not isinstance(value, bool) and abs(value) >= 10**limit:
        return f"an integer of {len(str(abs(value)))} digits"
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def number_text(x: float) -> str:
    """A bound as it reads best and reads back exactly: 100000, 1e-08, 0.05, -360."""
    if isinstance(x, float) and x.is_integer() and abs(x) < 1e16:
        return str(int(x))
    return repr(x)


@dataclass(frozen=True)
class Key:
    """One configuration key.

    Attributes:
        section: The section (``hydro``).
        key: The key within it (``C_D1``).
        kind: One of :data:`KINDS`: ``number``, ``integer``, ``per_link`` (one number per link),
            ``per_joint`` (one number per prescribed joint, or empty), ``flag``, ``choice``, ``list``
            (numbers, any length of at least 1) or ``joint_choices`` (one of ``choices`` per joint,
            or empty).
        unit: The SI unit of the value (``"1"``: dimensionless).
        default: The default (a fresh copy is handed out by :func:`defaults`).
        doc: One line on what it is.
        lo: The smallest valid value (of every entry of a list); ``-inf``: unbounded.
        hi: The largest valid value; ``inf``: unbounded.
        lo_open: ``lo`` itself is refused.
        hi_open: ``hi`` itself is refused.
        choices: The valid values of a ``choice``.
        broadcast: A ``per_link`` (``per_joint``) key may be one number for every link (joint); a
            ``per_joint`` key that broadcasts is never empty.
        allow_empty: A ``per_link`` key may be ``[]`` (its rule applies: the doc says which).
        fourier: A ``list`` is a Fourier series ``[a0, a1, b1, ..., aH, bH]`` (an odd length).
        spatial: Read by spatial robots only (a planar robot's file leaves it out).
        identity_neutral: Left out of a result's identity while ``[]`` or all zero (a spatial key
            that says nothing: the planar configuration it was).
        omit_at_default: Left out of a result's identity while at its default (a key added after
            results were stored, so they still resume).
        drawing: Changes no number: drawing or reporting only (left out of a result's identity, never varied).
        core: Where C++ checks the key as well (:data:`CORE_CHECKS`; ``""``: Python only).
        rule: A condition involving other keys, in words (checked by ``config.validate``).
        symbol: The model document's symbol, plain text (``m_i``).
        label: A figure's axis label (mathtext); default the doc.
    """

    section: str
    key: str
    kind: str
    unit: str = "1"
    default: Any = None
    doc: str = ""
    lo: float = -INF
    hi: float = INF
    lo_open: bool = False
    hi_open: bool = False
    choices: tuple[str, ...] = ()
    broadcast: bool = False
    allow_empty: bool = False
    fourier: bool = False
    spatial: bool = False
    identity_neutral: bool = False
    omit_at_default: bool = False
    drawing: bool = False
    core: str = ""
    rule: str = ""
    symbol: str = ""
    label: str = field(default="")

    @property
    def name(self) -> str:
        """``section.key``."""
        return f"{self.section}.{self.key}"

    @property
    def numeric(self) -> bool:
        """Its values (or its list's entries) are numbers: it can be varied."""
        return self.kind in (NUMBER, INTEGER, PER_LINK, PER_JOINT, LIST)

    @property
    def figure_label(self) -> str:
        """A figure's axis label: the declared label (mathtext), else the doc."""
        return self.label or self.doc or self.name

    def range_text(self) -> str:
        """The valid values in words: ``> 0``, ``in (0, 1]``, ``"paper" or "sin"``, ``true or false``."""
        if self.kind == FLAG:
            return "true or false"
        if self.kind in (CHOICE, JOINT_CHOICES):
            quoted = [f'"{c}"' for c in self.choices]
            text = " or ".join(quoted) if len(quoted) <= 2 else "one of " + ", ".join(quoted)
            return text if self.kind == CHOICE else f"each {text}"
        lo, hi = math.isfinite(self.lo), math.isfinite(self.hi)
        if lo and hi:
            text = (f"in {'(' if self.lo_open else '['}{number_text(self.lo)}, {number_text(self.hi)}"
                    f"{')' if self.hi_open else ']'}")
        elif lo:
            text = f"{'>' if self.lo_open else '>='} {number_text(self.lo)}"
        elif hi:
            text = f"{'<' if self.hi_open else '<='} {number_text(self.hi)}"
        else:
            text = "finite"
        return f"an integer {text}" if self.kind == INTEGER else text

    def default_text(self) -> str:
        """The default as a configuration file writes it (``1000.0``, ``[0.5, 1.28]``, ``"paper"``, ``true``)."""
        return _literal(self.default)

    def as_dict(self) -> dict[str, Any]:
        """The declaration as plain values (``robodolphin keys --json``, the documentation)."""
        return {"name": self.name, "section": self.section, "key": self.key, "kind": self.kind,
                "unit": self.unit, "default": copy.deepcopy(self.default), "default_text": self.default_text(),
                "range": self.range_text(), "lo": self.lo, "hi": self.hi, "lo_open": self.lo_open,
                "hi_open": self.hi_open, "choices": list(self.choices), "broadcast": self.broadcast,
                "allow_empty": self.allow_empty, "fourier": self.fourier, "spatial": self.spatial,
                "drawing": self.drawing, "core": self.core, "rule": self.rule, "symbol": self.symbol,
                "doc": self.doc}

    def in_range(self, x: float) -> bool:
        """Whether a number (or a list's entry) is valid."""
        if not isinstance(x, numbers.Integral) and not math.isfinite(x):  # (an int of 400 digits is finite)
            return False
        if (x <= self.lo) if self.lo_open else (x < self.lo):
            return False
        return not ((x >= self.hi) if self.hi_open else (x > self.hi))

    def check(self, value: Any, links: int | None = None, name: str | None = None) -> Any:
        """The value, checked: its type, its length (``links`` links), its range.

        Args:
            value: The value.
            links: The number of links (for per-link and per-joint lists; None: any length).
            name: How the message names it (default ``section.key``).

        Returns:
            The value as a float, an int, a list of floats, a bool or a str.

        Raises:
            ConfigError: The message names the key, what is valid and what was given.
        """
        name = name or self.name
        if self.kind == FLAG:
            if not isinstance(value, bool):
                raise ConfigError(f"{name} must be true or false, got {shown(value)}")
            return value
        if self.kind == CHOICE:
            if not isinstance(value, str) or value not in self.choices:
                raise ConfigError(f"{name} must be {self.range_text()}, got {shown(value)}")
            return value
        if self.kind == INTEGER:
            if isinstance(value, bool) or not isinstance(value, numbers.Integral) or not self.in_range(value):
                raise ConfigError(f"{name} must be {self.range_text()}, got {shown(value)}")
            return int(value)
        if self.kind == NUMBER or (self.kind in (PER_LINK, PER_JOINT) and self.broadcast
                                   and not isinstance(value, (list, tuple))):
            return self._number(name, value)
        if self.kind == JOINT_CHOICES:
            if not isinstance(value, (list, tuple)):
                raise ConfigError(f"{name} must be a list ({self.range_text()}), one per joint, or [], got {shown(value)}")
            if links is not None and value and len(value) != links - 1:
                raise ConfigError(f"{name} must be [] or name one axis per joint (robot.mass gives {links} links, "
                                  f"so {links - 1} joints), got {len(value)}")
            for i, v in enumerate(value):
                if not isinstance(v, str) or v not in self.choices:
                    raise ConfigError(f"{name}[{i}] must be {self.range_text()[5:]}, got {shown(v)}")
            return list(value)
        if not isinstance(value, (list, tuple)):
            raise ConfigError(f"{name} must be a list of numbers, got {shown(value)}")
        if self.kind == LIST and (not value or (self.fourier and len(value) % 2 == 0)):
            need = "an odd number of entries [a0, a1, b1, ..., aH, bH]" if self.fourier else "at least one entry"
            raise ConfigError(f"{name} must have {need}, got {len(value)}")
        if self.kind == PER_LINK and self.allow_empty and not value:
            return []
        if links is not None:
            if self.kind == PER_LINK and len(value) != links:
                raise ConfigError(f"{name} must have one entry per link: robot.mass gives {links} links, "
                                  f"{name} has {len(value)}")
            if self.kind == PER_JOINT and self.broadcast and len(value) != links - 1:  # an actuator's key: never []
                raise ConfigError(f"{name} must have one entry per joint (or one number for all): robot.mass gives "
                                  f"{links} links, {name} has {len(value)}")
            if self.kind == PER_JOINT and value and len(value) != links - 1:
                raise ConfigError(f"{name} must be empty or have one entry per prescribed joint (robot.mass gives "
                                  f"{links} links, so {links - 1} joints), got {len(value)}")
        return [self._number(f"{name}[{i}]", v) for i, v in enumerate(value)]

    def _number(self, name: str, value: Any) -> float:
        x = finite(name, value)
        if not self.in_range(x):
            raise ConfigError(f"{name} must be {self.range_text()}{_unit_suffix(self.unit)}, got {shown(value)}")
        return x


def _unit_suffix(unit: str) -> str:
    return "" if unit in ("1", "") else f" {unit}"


def _literal(x: Any) -> str:
    if x is None:
        return "none"
    if isinstance(x, bool):
        return "true" if x else "false"
    if isinstance(x, str):
        return f'"{x}"'
    if isinstance(x, (list, tuple)):
        return "[" + ", ".join(_literal(v) for v in x) + "]"
    return repr(x)


def finite(name: str, value: Any) -> float:
    """A number as a finite float.

    Args:
        name: How the message names it.
        value: The value.

    Returns:
        The float.

    Raises:
        ConfigError: Not a real number, or not finite (the message names ``name``).
    """
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ConfigError(f"{name} must be a number, got {shown(value)}")
    try:
        x = float(value)
    except OverflowError:  # an integer beyond the doubles (e.g. 400 digits)
        x = math.inf
    if not math.isfinite(x):
        raise ConfigError(f"{name} must be finite, got {shown(value)}")
    return x


_RANGE = re.compile(r"^(?:(?P<op>>=|>|<=|<)\s*(?P<x>\S+)|(?P<lb>[\[(])\s*(?P<lo>[^,\s]+)\s*,\s*(?P<hi>[^\])\s]+)\s*"
                    r"(?P<rb>[\])]))$")


def _range(text: str) -> dict:
    """``"> 0"``, ``">= 0"``, ``"(0, 1e5]"``, ``"[8, 10000]"`` (or ``""``: finite) as Key fields."""
    if not text:
        return {}
    m = _RANGE.match(text.strip())
    if not m:
        raise ValueError(f"bad range {text!r}")
    if m["op"]:
        x = float(m["x"])
        return {">": dict(lo=x, lo_open=True), ">=": dict(lo=x), "<": dict(hi=x, hi_open=True), "<=": dict(hi=x)}[m["op"]]
    return dict(lo=float(m["lo"]), hi=float(m["hi"]), lo_open=m["lb"] == "(", hi_open=m["rb"] == ")")


def _key(name: str, kind: str, unit: str, default: Any, doc: str, range: str = "", **extra) -> Key:
    section, key = name.split(".")
    return Key(section, key, kind, unit, default, doc, **_range(range), **extra)


# The paper's robot (Shen et al. 2012, Table 1): [head, tail segment 2, tail segment 3, fluke].
_DECLARED = [
    _key("robot.mass", PER_LINK, "kg", [7.23, 8.45e-2, 8.45e-2, 0.4845], "link mass", "> 0",
         symbol="m_i", label="mass", core="body"),
    _key("robot.length", PER_LINK, "m", [0.36, 0.10, 0.10, 0.12], "link length", "> 0",
         symbol="L_i", label="length", core="body"),
    _key("robot.inertia", PER_LINK, "kg m^2", [8.9652e-2, 3.26e-5, 3.26e-5, 1.45e-3],
         "moment of inertia about the link's mass centre", "> 0", symbol="I_zz,i", label="moment of inertia",
         core="body"),
    _key("robot.area", PER_LINK, "m^2", [6.72e-2, 4.255e-3, 4.255e-3, 3.24e-2],
         "head: normal-drag area; tail: plate area; fluke: planform area", "> 0", symbol="A_i", label="area",
         core="body"),
    _key("robot.mass_centre", PER_LINK, "1", [0.5, 0.5, 0.5, 0.25],
         "fraction of L_i: G_i = J_{i-1} - c_i L_i e_i (head: unused, G_1 = O_1)", "[0, 1]", symbol="c_i",
         label="mass-centre position", core="body"),
    _key("robot.hydro_centre", PER_LINK, "1", [0.5, 0.5, 0.5, 0.25],
         "fraction of L_i: H_i = J_{i-1} - h_i L_i e_i, where the link's load acts (head: unused, H_1 = O_1)",
         "[0, 1]", symbol="h_i", label="hydrodynamic-centre position", core="body"),
    _key("robot.height", PER_LINK, "m", [0.187, 0.0426, 0.0426, 0.0144],
         "drawing only (not in the dynamics): body depth of head and tail, foil thickness of the fluke", "> 0",
         symbol="height_i", label="drawn height", drawing=True,
         rule="the preset's heights are kept for another link count (the drawing then uses the rule of "
              "robodolphin.body.rule_heights)"),
    _key("robot.joint_axes", JOINT_CHOICES, "1", [], "a spatial robot (docs/model.md §15): one joint axis per "
         'joint from the head, "pitch" (the planar joints), "yaw" or "roll"; [] = the planar chain',
         choices=("pitch", "yaw", "roll"), identity_neutral=True),
    # [hydro]: the loads' ParamSpecs (C++), inserted here.
    _key("wave.U", NUMBER, "m/s", 4.3, "dolphin swimming speed", "> 0", label="dolphin speed $U$"),
    _key("wave.hn_over_ht", NUMBER, "1", 0.21, "nose amplitude / tail amplitude (the envelope base 2 - hn/ht > 0)",
         "(0, 2)", label="nose / tail wave amplitude $h_n/h_t$"),
    _key("wave.b0", NUMBER, "1/m", 0.23, "wave-speed growth along the body: C(x) = C_n (1 + b0 x)",
         label="wave-speed growth $b_0$", rule="> -1/wave.L (the wave speed stays positive along the body)"),
    _key("wave.gamma", NUMBER, "1", 4.2, "envelope exponent", "> 0", label=r"wave envelope exponent $\gamma$"),
    _key("wave.ht_over_L", NUMBER, "1", 0.112, "tail amplitude / body length", "> 0",
         label="tail wave amplitude / body length $h_t/L$"),
    _key("wave.Cn_over_U", NUMBER, "1", 0.97, "wave speed at the nose / U", "> 0",
         label="nose wave speed / dolphin speed $C_n/U$"),
    _key("wave.f", NUMBER, "Hz", 2.22, "tail-beat frequency", "> 0", label="wave frequency $f$"),
    _key("wave.L", NUMBER, "m", 2.2, "dolphin body length", "> 0", label="dolphin body length $L$"),
    _key("gait.samples", INTEGER, "1", 100, "M instants per period for the link-based fit", "[8, 10000]",
         symbol="M"),
    _key("gait.harmonics", INTEGER, "1", 12, "Fourier harmonics kept in each joint profile", "[1, 500]",
         rule="< gait.samples / 2 (M equispaced samples resolve harmonics below M/2)"),
    _key("gait.k_amp", NUMBER, "1", 1.0, "fluke amplitude factor (past 100 the joint turns many times over)",
         "[0, 100]", label="$k_{amp}$, fluke amplitude factor"),
    _key("gait.psi_deg", NUMBER, "deg", 0.0, "fluke phase advance, in gait.psi_unit's unit (one period each way)",
         "[-360, 360]", label=r"$\psi$, fluke phase advance"),
    _key("gait.fluke_reference", CHOICE, "1", "joint", 'what k_amp and psi modify: "joint": the fluke\'s joint '
         'angle theta_N; "pitch": its pitch relative to the head, theta_2 + ... + theta_N (docs/model.md §7.5)',
         choices=("joint", "pitch")),
    _key("gait.psi_sense", CHOICE, "1", "lead", '"lead": theta(t + psi/w); "lag": theta(t - psi/w)',
         choices=("lead", "lag")),
    _key("gait.psi_unit", CHOICE, "1", "phase", '"phase": psi_deg is a phase in degrees; "samples": psi_deg '
         'counts fit samples of T/M, a phase of 2 pi psi_deg / M', choices=("phase", "samples")),
    _key("gait.amp_factor", PER_JOINT, "1", [], "per prescribed joint 1..N-1 (theta_2..theta_N): theta_j -> a_j theta_j(t + phi_j/w); "
         "[] = all 1", ">= 0", label="amplitude factor"),
    _key("gait.phase_deg", PER_JOINT, "deg", [], "per prescribed joint 1..N-1 (theta_2..theta_N): phi_j; [] = all 0",
         label="phase advance"),
    _key("gait.bias_deg", PER_JOINT, "deg", [], "per joint 1..N-1 (theta_2..theta_N): a constant offset; [] = all 0", "[-180, 180]",
         label="joint bias", identity_neutral=True),
    _key("gait.lateral_amp_deg", PER_JOINT, "deg", [], "per joint 1..N-1 (theta_2..theta_N): a yaw or roll joint's own amp "
         "sin(w t + phase); [] = 0", "[0, 180]", label="lateral amplitude", identity_neutral=True,
         rule="0 for the pitch joints (the fitted wave drives them)"),
    _key("gait.lateral_phase_deg", PER_JOINT, "deg", [], "per joint 1..N-1 (theta_2..theta_N): that sinusoid's phase; [] = 0",
         "[-360, 360]", label="lateral phase", identity_neutral=True,
         rule="0 for the pitch joints (the fitted wave drives them)"),
    _key("sim.periods", NUMBER, "1", 60, "from-rest run length, gait periods", "(0, 1e5]", label="periods from rest", core="options"),
    _key("sim.samples_per_period", INTEGER, "1", 50, "output samples per period", "[1, 1e5]", core="options"),
    _key("sim.rtol", NUMBER, "1", 1e-8, "integrator relative tolerance", "(0, 1)", label="relative tolerance", core="options"),
    _key("sim.atol", NUMBER, "1", 1e-10, "integrator absolute tolerance", "(0, 1)", label="absolute tolerance", core="options"),
    _key("sim.integrator", CHOICE, "1", "dopri5", "the integrator: the core's registry (docs/model.md §6)",
         choices=tuple(i.name for i in _core.integrators()), core="options"),
    _key("sim.rk4_steps_per_period", INTEGER, "1", 4000, "fixed steps per period of the rk4 reference", "[1, 1e8]",
         core="options", rule="with the rk4 integrator: a multiple of sim.samples_per_period, and sim.periods whole"),
]
_DECLARED += [_key(*k[:6], **k[6]) for k in _schema_keys.KEYS]  # [warnings], gait.frequency_hz: as data apart

# What the C++ declarations leave to the presentation: a figure label (mathtext) and the model
# document's symbol, for the keys that have one (a key without gets its doc as its label).
_PRESENTATION = {
    "hydro.rho": dict(label=r"water density $\rho$", symbol="rho"),
    "hydro.head_axial_area": dict(label="head frontal area $A_{11}$", symbol="A_11"),
    "hydro.C_D1": dict(label="head axial drag coefficient $C_{D1}$", symbol="C_D1"),
    "hydro.C_N": dict(label="normal-force coefficient $C_N$", symbol="C_N,i"),
    "hydro.AR": dict(label="fluke aspect ratio AR", symbol="AR"),
    "hydro.e": dict(label="Oswald efficiency $e$", symbol="e"),
    "hydro.C_Dx": dict(label="fluke profile drag coefficient $C_{Dx}$", symbol="C_Dx"),
    "hydro.alpha_stall_deg": dict(label=r"stall angle $\alpha_{stall}$", symbol="alpha_stall"),
    "hydro.g": dict(label="gravity $g$", symbol="g"),
    "hydro.d": dict(label="buoyancy arm $d$", symbol="d"),
    "hydro.C_a": dict(label="added-mass coefficient $C_a$", symbol="C_a,i"),
    "hydro.C_f": dict(label="skin-friction coefficient $C_f$", symbol="C_f"),
    "flippers.starboard_deg": dict(label="starboard flipper deflection"),
    "flippers.port_deg": dict(label="port flipper deflection"),
}
# The paper robot's normal-force coefficients (its Table 1): the C++ spec has no default (the value
# belongs to the body), the preset has these.
_CORE_DEFAULTS = {"hydro.C_N": [0.5, 1.28, 1.28, 1.28]}


def _from_spec(spec, spatial: bool) -> Key:
    """A Key from a load's C++ ParamSpec (as it is)."""
    extra = _PRESENTATION.get(spec.name, {})
    default = _CORE_DEFAULTS.get(spec.name, spec.default)
    if spec.kind == FLAG or spec.kind == CHOICE:
        bounds = {}
    else:
        bounds = dict(lo=spec.lo, hi=spec.hi, lo_open=spec.lo_open, hi_open=spec.hi_open)
    return Key(spec.section, spec.key, spec.kind, spec.unit, default, spec.doc, choices=tuple(spec.choices),
               broadcast=spec.broadcast, allow_empty=spec.allow_empty, fourier=spec.fourier, spatial=spatial,
               omit_at_default=spec.omit_at_default, core="params", **bounds, **extra)


def _table() -> dict[str, Key]:
    # Sections in SECTIONS' order (a section only C++ declares comes last); in each, the keys
    # declared here, then the core's in the order of its loads.
    only_spatial = {s.name for s in _core.spatial_parameter_specs()}
    core = [_from_spec(s, s.name in only_spatial) for s in _core.parameter_specs()]
    order = list(dict.fromkeys([*SECTIONS, *(k.section for k in core)]))
    keys = [k for section in order for k in (*_DECLARED, *core) if k.section == section]
    out = {k.name: k for k in keys}
    twice = sorted({k.name for k in keys if sum(j.name == k.name for j in keys) > 1})
    if twice:
        raise RuntimeError(f"configuration keys declared twice: {', '.join(twice)}")
    for k in keys:
        if k.kind not in KINDS or k.core not in CORE_CHECKS or (k.kind in (CHOICE, JOINT_CHOICES)) != bool(k.choices):
            raise RuntimeError(f"{k.name}: bad declaration {k}")
    return out


#: Every key by ``section.key``, in the order a configuration lists them.
KEYS: dict[str, Key] = _table()


def sections() -> tuple[str, ...]:
    """The sections in order."""
    return tuple(dict.fromkeys(k.section for k in KEYS.values()))


def section_keys(section: str) -> tuple[str, ...]:
    """The keys of a section (without the section), in order."""
    return tuple(k.key for k in KEYS.values() if k.section == section)


def section_doc(section: str) -> str:
    """What a section holds (a section only C++ declares: named by its keys' loads)."""
    return SECTIONS.get(section, f"[{section}]: parameters of the core's loads")


def defaults() -> dict[str, dict[str, Any]]:
    """The default configuration (the paper's robot and the model's defaults): a fresh copy."""
    out: dict[str, dict[str, Any]] = {}
    for k in KEYS.values():
        out.setdefault(k.section, {})[k.key] = copy.deepcopy(k.default)
    return out


def get(name: str) -> Key:
    """The Key of ``section.key``; ConfigError for an unknown key."""
    try:
        return KEYS[name]
    except KeyError:
        raise ConfigError(f"unknown key '{name}' (`robodolphin keys` lists every key)") from None
