"""Gait: fit Romanenko's dolphin body wave onto the robot's link chain (SPEC §5).

Pure Python + NumPy/SciPy; imports nothing else from the package, so it works
standalone (``python -m robodolphin.gait --out DIR`` or ``main([...])``).
matplotlib (figure) and tomllib (config files) are imported only when needed.

The wave
--------
Romanenko's body wave of the dolphin (x from the beak backward, in metres of
the dolphin's body of length L)::

    h(x,t) = h_t [hn/ht - 1 + (2 - hn/ht)^((x/L)^gamma)] sin(w t - k(x) x),
    k(x) = w / C(x),  C(x) = C_n (1 + b0 x),  C_n = Cn_over_U * U,  w = 2 pi f.

The envelope ``h_t [...]`` equals ``h_n = hn_over_ht * h_t`` at the nose and
``h_t`` at the tail.  The wave travels backward (phase lag grows with x).

Mapping onto the robot (SPEC §5): the robot's body length is
``L_r = sum(L_i)``.  A robot point at arc position ``s`` behind the nose takes
``xi = s / L_r``; the wave *phase* uses the dolphin's dimensional ``x = xi L``,
the *amplitude* scales with the robot, ``h_t = ht_over_L * L_r``, and the
frequency stays ``f``.  The robot's wave is the graph ``y(s, t)`` over the
robot's straight axis, ``0 <= s <= L_r`` (:class:`RobotWave`,
:func:`robot_wave_y`, :func:`robot_wave_slope`).

Geometry and sign convention (SPEC §1)
--------------------------------------
Angles are counter-clockwise about ``z0 = x0 x y0`` (x0 forward, y0 up).  In
the body frame used for the fit the nose is at the origin and the robot's axis
points backward along ``-x0``: the body point at arc position ``s`` sits at
``X = -s, Y = y(s, t)``.  Link i runs from chain point ``P_{i-1}`` (its front
end; ``P_0`` is the nose) to ``P_i`` (its rear end; ``P_N`` is the tail tip).
Its forward axis ``e_i = (cos beta_i, sin beta_i)`` points from its rear end
to its front end, so::

    beta_i = atan2(Y_{i-1} - Y_i, X_{i-1} - X_i)      (~0 for a straight body)

and the prescribed joint angles are ``theta_i = beta_i - beta_{i-1}``,
i = 2..N (the head's angle is free, not prescribed).  ``theta_i > 0`` means
link i is rotated counter-clockwise relative to link i-1 (seen with y0 up and
x0 to the right, i.e. nose to the right: the rear part of the body bends
*down*).  Example: if the curve rises toward the tail behind link i-1's rear
end, link i's rear end is higher than its front end, ``e_i`` points forward
and down, ``beta_i < 0``.  This agrees with SPEC §1, where
``J_k = J_{k-1} - L_k e_k``.

Link-based fitting
------------------
At M instants ``t_m = m T / M`` (m = 0..M-1, ``T = 1/f``) the nose is put on
the curve at ``s = 0`` and each next chain point is the *first* point of the
curve behind the previous one at chord distance ``L_i`` (bracketed by a scan
along the curve, then ``scipy.optimize.brentq`` to ~1e-15 m in s).  Because
the chord is never shorter than its projection on the axis, ``s_i - s_{i-1}
<= L_i``, so with the default ``body_length = sum(L_i)`` a point always
exists, however steep the wave; the fit fails (``ValueError`` naming the link)
only when the curve ends first, i.e. when a ``body_length`` shorter than the
chain is given.

Smooth periodic profiles
------------------------
:class:`FourierGait` holds, for each joint j = 2..N (row j-2), the
coefficients ``[a0, a1, b1, a2, b2, ..., aH, bH]`` (shape ``(N-1, 2H+1)``,
the layout the C++ core consumes) of::

    theta_j(t) = a0 + sum_{k=1..H} (a_k cos(k w t) + b_k sin(k w t)),

with exact first and second derivatives.  :meth:`FourierGait.fit` takes the
DFT of the M equispaced samples and keeps H < M/2 harmonics.  Because
``y(s, t + T/2) = -y(s, t)`` the samples are odd under a half-period shift:
only odd harmonics are present (even ones are ~1e-17).

Truncation error (max over joints and sample instants of
``|profile(t_m) - sample_m|``), default robot ``L = [0.36, 0.10, 0.10,
0.12]``, default wave, M = 100 (even H adds only a ~1e-17 even harmonic, so
H = 2n behaves as H = 2n - 1)::

    H   =  3       5       7       9       11/12   13      15      17      21
    err =  4.5e-4  2.9e-5  2.2e-6  1.7e-7  1.4e-8  1.3e-9  1.2e-10 1.1e-11 9.3e-14 rad

The fundamental of the fluke joint is 0.279 rad and each further odd
harmonic is ~10x smaller.  The default ``DEFAULT_HARMONICS = 12`` (the value
in configs/paper.toml) reproduces the samples to 1.4e-8 rad (8e-7 deg), far
below any servo resolution; :data:`TRUNCATION_ERROR_BOUND` = 3e-8 rad is the
bound the tests hold it to.  The measured value of a fit is
:meth:`FourierGait.fit_residual`.  H = (M-1)/2 (odd M) interpolates the
samples exactly.

Fluke modification (SPEC §5): ``theta'_N(t) = k_amp theta_N(t + psi / w)``,
applied exactly on the coefficients by :meth:`FourierGait.with_fluke`.

Amplitude and phase definitions
-------------------------------
* amplitude of joint j: half its peak-to-peak over one period, from a fine
  grid (>= 2048 points) with each extremum polished by Newton steps on
  ``theta_dot = 0``, so exact to rounding;
* phase of joint j: ``phi_j`` in (-180°, 180°] such that the fundamental
  harmonic is ``a1 cos(wt) + b1 sin(wt) = c1 sin(w t + phi_j)``,
  ``phi_j = atan2(a1, b1)``.  It is a phase *lead* relative to
  ``sin(w t)``; with a backward-travelling wave the joints further back have
  smaller (more negative) phases.
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import json
import math
import numbers
import os
import sys
import time
from dataclasses import dataclass
from typing import Any, Iterable, Mapping, Sequence

import numpy as np
from scipy.optimize import brentq

__all__ = [
    "DEFAULT_ROBOT_LENGTHS",
    "DEFAULT_SAMPLES",
    "DEFAULT_HARMONICS",
    "TRUNCATION_ERROR_BOUND",
    "DEFAULT_CONFIG",
    "WaveParams",
    "RobotWave",
    "robot_wave_y",
    "robot_wave_slope",
    "GaitSamples",
    "chain_points",
    "sample_gait",
    "FourierGait",
    "fit_gait",
    "write_joint_table",
    "gait_summary",
    "plot_joint_angles",
    "load_config",
    "apply_overrides",
    "add_gait_arguments",
    "gait_command",
    "main",
]

#: Link lengths of the paper's robot (Table 1): head, two tail segments, fluke.
DEFAULT_ROBOT_LENGTHS: tuple[float, ...] = (0.36, 0.10, 0.10, 0.12)
#: Number of fitted instants per period (M).
DEFAULT_SAMPLES = 100
#: Harmonics kept in each joint profile (see the truncation table above).
DEFAULT_HARMONICS = 12
#: Bound on max |profile - samples| at the sample instants for the default
#: robot, wave, samples and harmonics (measured 1.43e-8 rad).
TRUNCATION_ERROR_BOUND = 3e-8
#: Smallest accepted number of samples per period.
MIN_SAMPLES = 8

_SCAN_POINTS = 128  # bracketing scan points per link along the curve


# --------------------------------------------------------------------------
# validation helpers
# --------------------------------------------------------------------------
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


# --------------------------------------------------------------------------
# the wave
# --------------------------------------------------------------------------
_POSITIVE = {
    "U": "dolphin swimming speed, m/s",
    "Cn_over_U": "wave speed at the nose over swimming speed",
    "ht_over_L": "tail amplitude over body length",
    "gamma": "envelope exponent",
    "f": "tail-beat frequency, Hz",
    "L": "dolphin body length, m",
}


@dataclass(frozen=True)
class WaveParams:
    """Romanenko's body-wave parameters (defaults: Tursiops truncatus, SPEC §5).

    Attributes mirror the ``[wave]`` section of the configuration.  All are
    validated on construction (``ValueError`` names the parameter as
    ``wave.<name>`` and its valid range).
    """

    U: float = 4.3             #: swimming speed, m/s
    hn_over_ht: float = 0.21   #: nose amplitude / tail amplitude, in (0, 2)
    b0: float = 0.23           #: wave-speed growth, 1/m (C = C_n (1 + b0 x))
    gamma: float = 4.2         #: envelope exponent
    ht_over_L: float = 0.112   #: tail amplitude / body length
    Cn_over_U: float = 0.97    #: wave speed at the nose / U
    f: float = 2.22            #: frequency, Hz
    L: float = 2.2             #: dolphin body length, m

    def __post_init__(self) -> None:
        for fld in dataclasses.fields(self):
            name = fld.name
            v = _real(f"wave.{name}", getattr(self, name))
            object.__setattr__(self, name, v)
            if name in _POSITIVE and not v > 0:
                raise ValueError(
                    f"wave.{name} = {v!r} is invalid: must be in (0, inf) "
                    f"({_POSITIVE[name]})")
        r = self.hn_over_ht
        if not 0 < r < 2:
            raise ValueError(
                f"wave.hn_over_ht = {r!r} is invalid: must be in (0, 2) "
                "(the envelope base 2 - hn/ht must be positive)")
        if not 1 + self.b0 * self.L > 0:
            raise ValueError(
                f"wave.b0 = {self.b0!r} is invalid: must be > -1/L = {-1 / self.L:.6g} 1/m "
                "so that the wave speed C(x) = C_n (1 + b0 x) stays positive along the body")

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "WaveParams":
        """Build from a ``[wave]`` table; missing keys take the defaults.

        An unknown key raises ``ValueError`` naming it.
        """
        if not isinstance(d, Mapping):
            raise ValueError(f"[wave] must be a table of parameters; got {d!r}")
        known = [f.name for f in dataclasses.fields(cls)]
        for key in d:
            if key not in known:
                raise ValueError(f"unknown wave parameter 'wave.{key}' "
                                 f"(known: {', '.join(known)})")
        return cls(**dict(d))

    def to_dict(self) -> dict[str, float]:
        return dataclasses.asdict(self)

    # derived quantities ---------------------------------------------------
    @property
    def omega(self) -> float:
        """Angular frequency ``2 pi f``, rad/s."""
        return 2.0 * math.pi * self.f

    @property
    def period(self) -> float:
        return 1.0 / self.f

    @property
    def C_n(self) -> float:
        """Wave speed at the nose, m/s."""
        return self.Cn_over_U * self.U

    def envelope(self, xi: Any) -> np.ndarray:
        """Normalized envelope ``hn/ht - 1 + (2 - hn/ht)^(xi^gamma)``, xi = x/L in [0, 1].

        Equals ``hn/ht`` at the nose (xi = 0) and 1 at the tail (xi = 1).
        """
        xi = np.asarray(xi, dtype=float)
        r = self.hn_over_ht
        return r - 1.0 + (2.0 - r) ** (xi ** self.gamma)

    def phase(self, x: Any) -> np.ndarray:
        """Phase lag ``k(x) x = w x / (C_n (1 + b0 x))`` at dolphin position x (m)."""
        x = np.asarray(x, dtype=float)
        return self.omega * x / (self.C_n * (1.0 + self.b0 * x))

    def h(self, x: Any, t: Any) -> np.ndarray:
        """The dolphin's own wave h(x, t) in metres (x in [0, L], broadcasting)."""
        x = np.asarray(x, dtype=float)
        t = np.asarray(t, dtype=float)
        ht = self.ht_over_L * self.L
        return ht * self.envelope(x / self.L) * np.sin(self.omega * t - self.phase(x))


@dataclass(frozen=True)
class RobotWave:
    """The body wave mapped onto a robot of length ``body_length`` (SPEC §5).

    ``y(s, t)`` is the lateral (vertical, +y0) displacement of the body point
    at arc position ``s`` behind the nose, ``0 <= s <= body_length``.
    """

    wave: WaveParams
    body_length: float

    def __post_init__(self) -> None:
        if not isinstance(self.wave, WaveParams):
            raise ValueError(f"wave must be a WaveParams; got {type(self.wave).__name__}")
        v = _real("body_length", self.body_length)
        if v <= 0:
            raise ValueError(f"body_length = {v!r} is invalid: must be > 0")
        object.__setattr__(self, "body_length", v)

    @property
    def h_t(self) -> float:
        """Tail amplitude of the robot's wave, ``ht_over_L * L_r`` (m)."""
        return self.wave.ht_over_L * self.body_length

    @property
    def h_n(self) -> float:
        """Nose amplitude of the robot's wave, ``hn_over_ht * h_t`` (m)."""
        return self.wave.hn_over_ht * self.h_t

    def amplitude(self, s: Any) -> np.ndarray:
        """Amplitude envelope in metres at arc position s."""
        return self.h_t * self.wave.envelope(np.asarray(s, dtype=float) / self.body_length)

    def y(self, s: Any, t: Any) -> np.ndarray:
        """Displacement y(s, t) (m); s and t broadcast."""
        s = np.asarray(s, dtype=float)
        t = np.asarray(t, dtype=float)
        w = self.wave
        x = s / self.body_length * w.L
        return self.amplitude(s) * np.sin(w.omega * t - w.phase(x))

    def slope(self, s: Any, t: Any) -> np.ndarray:
        """dy/ds (dimensionless); s and t broadcast."""
        s = np.asarray(s, dtype=float)
        t = np.asarray(t, dtype=float)
        w = self.wave
        Lr = self.body_length
        xi = s / Lr
        x = xi * w.L
        r = w.hn_over_ht
        g = w.gamma
        base = 2.0 - r
        env = r - 1.0 + base ** (xi ** g)
        # d env / d xi = base^(xi^g) ln(base) g xi^(g-1); its limit at xi = 0
        # is 0 for gamma > 1, ln(base) for gamma = 1 and infinite for gamma < 1.
        with np.errstate(divide="ignore", invalid="ignore"):
            denv = base ** (xi ** g) * math.log(base) * g * xi ** (g - 1.0)
        if g > 1.0:
            denv = np.where(xi == 0.0, 0.0, denv)
        elif g == 1.0:
            denv = np.where(xi == 0.0, math.log(base), denv)
        dphase_dx = w.omega / (w.C_n * (1.0 + w.b0 * x) ** 2)
        arg = w.omega * t - w.phase(x)
        dy_dxi = self.h_t * (denv * np.sin(arg) - env * np.cos(arg) * dphase_dx * w.L)
        return dy_dxi / Lr

    def _scalar_y(self, t: float):
        """A fast scalar s -> y(s, t) closure (math module) for the root finder."""
        w = self.wave
        ht = self.h_t
        r = w.hn_over_ht
        base = 2.0 - r
        g = w.gamma
        inv_lr = 1.0 / self.body_length
        L = w.L
        om = w.omega
        cn = w.C_n
        b0 = w.b0
        wt = om * t
        sin = math.sin

        def y(s: float) -> float:
            xi = s * inv_lr
            x = xi * L
            return ht * (r - 1.0 + base ** (xi ** g)) * sin(wt - om * x / (cn * (1.0 + b0 * x)))

        return y


def robot_wave_y(s: Any, t: Any, wave: WaveParams = WaveParams(),
                 body_length: float = sum(DEFAULT_ROBOT_LENGTHS)) -> np.ndarray:
    """Robot-mapped wave y(s, t) in metres (see :class:`RobotWave`)."""
    return RobotWave(wave, body_length).y(s, t)


def robot_wave_slope(s: Any, t: Any, wave: WaveParams = WaveParams(),
                     body_length: float = sum(DEFAULT_ROBOT_LENGTHS)) -> np.ndarray:
    """Slope dy/ds of the robot-mapped wave (see :class:`RobotWave`)."""
    return RobotWave(wave, body_length).slope(s, t)


# --------------------------------------------------------------------------
# link-based fitting
# --------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class GaitSamples:
    """Result of the link-based fit at M equispaced instants of one period.

    Attributes
    ----------
    t : (M,) instants ``m T / M``, s.
    theta : (M, N-1) joint angles theta_2..theta_N, rad.
    beta : (M, N) link chord angles beta_1..beta_N in the body frame, rad.
    s : (M, N+1) arc positions of the chain points (nose, joints 1..N-1,
        tail tip), m.
    points : (M, N+1, 2) chain points (X, Y) = (-s, y(s, t)) in the body frame.
    omega : angular frequency, rad/s.
    lengths : link lengths L_1..L_N.
    body_length : length of the curve the chain was fitted on.
    wave : the wave parameters.
    """

    t: np.ndarray
    theta: np.ndarray
    beta: np.ndarray
    s: np.ndarray
    points: np.ndarray
    omega: float
    lengths: tuple[float, ...]
    body_length: float
    wave: WaveParams

    @property
    def samples(self) -> int:
        return int(self.t.shape[0])

    @property
    def period(self) -> float:
        return 2.0 * math.pi / self.omega


def _chain_at(rw: RobotWave, lengths: Sequence[float], t: float,
              scan: int = _SCAN_POINTS) -> tuple[np.ndarray, np.ndarray]:
    """Arc positions and Y of the chain points at time t (internal)."""
    yfun = rw._scalar_y(t)
    s_end = rw.body_length
    n = len(lengths)
    s = np.empty(n + 1)
    Y = np.empty(n + 1)
    s[0] = 0.0
    Y[0] = yfun(0.0)
    w = rw.wave
    for i, Li in enumerate(lengths, start=1):
        sp, yp = float(s[i - 1]), float(Y[i - 1])

        def d(q: float, sp=sp, yp=yp, Li=Li) -> float:
            return math.hypot(q - sp, yfun(q) - yp) - Li

        s_hi = min(sp + Li, s_end)
        # Scan along the curve for the first point at chord distance >= L_i.
        grid = np.linspace(sp, s_hi, scan + 1)[1:]
        xg = grid / rw.body_length * w.L
        yg = rw.h_t * w.envelope(grid / rw.body_length) * np.sin(w.omega * t - w.phase(xg))
        dg = np.hypot(grid - sp, yg - yp) - Li
        hit = np.flatnonzero(dg >= 0.0)
        if hit.size == 0:
            d_end = d(s_hi)
            if d_end >= -1e-13 * Li:  # chain ends (to rounding) exactly at the curve's end
                root = s_hi
            else:
                raise ValueError(
                    f"link {i} (length {Li:g} m) does not fit on the body wave at "
                    f"t = {t:.6g} s: the curve ends at s = {s_end:g} m, only "
                    f"{Li + d_end:.6g} m from the link's front end at s = {sp:.6g} m "
                    f"(the wave is too steep or the links are too long for a body "
                    f"of length {s_end:g} m)")
        else:
            j = int(hit[0])
            b = float(grid[j])
            a = sp if j == 0 else float(grid[j - 1])
            if dg[j] == 0.0:
                root = b
            else:
                root = brentq(d, a, b, xtol=1e-15, rtol=4 * np.finfo(float).eps,
                              maxiter=200)
        s[i] = root
        Y[i] = yfun(root)
    return s, Y


def chain_points(robot_lengths: Sequence[float], wave: WaveParams = WaveParams(),
                 t: float = 0.0, body_length: float | None = None) -> np.ndarray:
    """Chain points (X, Y) of shape (N+1, 2) on the wave at time t.

    Point 0 is the nose, point i the rear end of link i (X = -s, Y = y(s, t)).
    ``body_length`` defaults to ``sum(robot_lengths)`` (SPEC §5).
    """
    lengths = _check_lengths(robot_lengths)
    rw = RobotWave(wave, sum(lengths) if body_length is None else body_length)
    s, Y = _chain_at(rw, lengths, _real("t", t))
    return np.column_stack([-s, Y])


def sample_gait(robot_lengths: Sequence[float] = DEFAULT_ROBOT_LENGTHS,
                wave: WaveParams = WaveParams(), samples: int = DEFAULT_SAMPLES,
                body_length: float | None = None) -> GaitSamples:
    """Link-based fit at ``samples`` instants ``t_m = m T / M`` (SPEC §5).

    Raises ValueError naming ``samples`` if M < 8, naming the link if a link
    cannot be placed on the curve.
    """
    lengths = _check_lengths(robot_lengths)
    if not isinstance(wave, WaveParams):
        raise ValueError(f"wave must be a WaveParams; got {type(wave).__name__}")
    M = _check_samples(samples)
    rw = RobotWave(wave, sum(lengths) if body_length is None else body_length)
    n = len(lengths)
    t = np.arange(M) * (wave.period / M)
    S = np.empty((M, n + 1))
    Yall = np.empty((M, n + 1))
    for m in range(M):
        S[m], Yall[m] = _chain_at(rw, lengths, float(t[m]))
    X = -S
    # beta_i = atan2(Y_front - Y_rear, X_front - X_rear); front = point i-1.
    beta = np.arctan2(Yall[:, :-1] - Yall[:, 1:], X[:, :-1] - X[:, 1:])
    theta = np.diff(beta, axis=1)
    pts = np.stack([X, Yall], axis=-1)
    for a in (t, theta, beta, S, pts):
        a.flags.writeable = False
    return GaitSamples(t=t, theta=theta, beta=beta, s=S, points=pts, omega=wave.omega,
                       lengths=lengths, body_length=rw.body_length, wave=wave)


# --------------------------------------------------------------------------
# smooth periodic profiles
# --------------------------------------------------------------------------
class FourierGait:
    """Truncated Fourier series of the prescribed joint angles theta_2..theta_N.

    ``coeffs[j]`` = ``[a0, a1, b1, ..., aH, bH]`` of joint j+2 with
    ``theta(t) = a0 + sum_k a_k cos(k w t) + b_k sin(k w t)``.

    ``samples`` (optional) is the :class:`GaitSamples` the series was fitted
    to; :meth:`with_fluke` returns a gait without samples.
    """

    def __init__(self, omega: float, coeffs: Any, samples: GaitSamples | None = None):
        om = _real("omega", omega)
        if om <= 0:
            raise ValueError(f"omega = {om!r} is invalid: must be > 0")
        c = np.array(coeffs, dtype=float)
        if c.ndim == 1:
            c = c[None, :]
        if c.ndim != 2 or c.shape[0] < 1 or c.shape[1] < 3 or c.shape[1] % 2 != 1:
            raise ValueError(
                "coeffs must have shape (N-1, 2H+1) with H >= 1 harmonics "
                f"([a0, a1, b1, ..., aH, bH] per joint); got shape {np.shape(coeffs)}")
        if not np.all(np.isfinite(c)):
            raise ValueError("coeffs must be finite")
        c.flags.writeable = False
        self._omega = om
        self._coeffs = c
        self.samples = samples

    # basic properties -----------------------------------------------------
    @property
    def omega(self) -> float:
        return self._omega

    @property
    def coeffs(self) -> np.ndarray:
        """Read-only array (N-1, 2H+1): [a0, a1, b1, ..., aH, bH] per joint."""
        return self._coeffs

    @property
    def harmonics(self) -> int:
        return (self._coeffs.shape[1] - 1) // 2

    @property
    def n_joints(self) -> int:
        """Number of prescribed joints, N-1."""
        return self._coeffs.shape[0]

    @property
    def joints(self) -> list[int]:
        """Joint numbers 2..N of the profiles (SPEC §1 numbering of theta_i)."""
        return list(range(2, self.n_joints + 2))

    @property
    def period(self) -> float:
        return 2.0 * math.pi / self._omega

    @property
    def frequency(self) -> float:
        return self._omega / (2.0 * math.pi)

    def __repr__(self) -> str:
        return (f"FourierGait(omega={self._omega!r}, harmonics={self.harmonics}, "
                f"n_joints={self.n_joints})")

    # evaluation -----------------------------------------------------------
    def _eval(self, t: Any, order: int) -> np.ndarray:
        t = np.asarray(t, dtype=float)
        H = self.harmonics
        k = np.arange(1, H + 1, dtype=float)
        kw = k * self._omega
        ph = t[..., None] * kw  # shape t.shape + (H,)
        c, s = np.cos(ph), np.sin(ph)
        a = self._coeffs[:, 1::2]  # (J, H)
        b = self._coeffs[:, 2::2]
        if order == 0:
            out = c @ a.T + s @ b.T + self._coeffs[:, 0]
        elif order == 1:
            out = (-s * kw) @ a.T + (c * kw) @ b.T
        else:
            kw2 = kw * kw
            out = -((c * kw2) @ a.T + (s * kw2) @ b.T)
        return out

    def theta(self, t: Any) -> np.ndarray:
        """Joint angles (rad), shape ``np.shape(t) + (N-1,)``."""
        return self._eval(t, 0)

    def theta_dot(self, t: Any) -> np.ndarray:
        """First time derivative (rad/s), shape ``np.shape(t) + (N-1,)``."""
        return self._eval(t, 1)

    def theta_ddot(self, t: Any) -> np.ndarray:
        """Second time derivative (rad/s²), shape ``np.shape(t) + (N-1,)``."""
        return self._eval(t, 2)

    # fitting --------------------------------------------------------------
    @classmethod
    def fit(cls, samples: Any, omega: float | None = None,
            harmonics: int = DEFAULT_HARMONICS) -> "FourierGait":
        """Fit by DFT of M equispaced samples ``theta(m T / M)``, m = 0..M-1.

        ``samples``: array (M, J) (or (M,) for one joint) or a
        :class:`GaitSamples` (then ``omega`` defaults to its own and it is
        attached as ``.samples``).  ``harmonics`` must satisfy 1 <= H < M/2.
        """
        gs = samples if isinstance(samples, GaitSamples) else None
        if gs is not None:
            data = np.asarray(gs.theta, dtype=float)
            if omega is None:
                omega = gs.omega
        else:
            data = np.asarray(samples, dtype=float)
        if omega is None:
            raise ValueError("omega is required when fitting a plain array of samples")
        if data.ndim == 1:
            data = data[:, None]
        if data.ndim != 2:
            raise ValueError(f"samples must have shape (M, N-1); got {data.shape}")
        if not np.all(np.isfinite(data)):
            raise ValueError("samples must be finite")
        M = _check_samples(data.shape[0])
        H = _check_harmonics(harmonics, M)
        F = np.fft.rfft(data, axis=0) / M  # (M//2+1, J)
        coeffs = np.empty((data.shape[1], 2 * H + 1))
        coeffs[:, 0] = F[0].real
        coeffs[:, 1::2] = 2.0 * F[1:H + 1].real.T
        coeffs[:, 2::2] = -2.0 * F[1:H + 1].imag.T
        return cls(omega, coeffs, samples=gs)

    def fit_residual(self) -> float:
        """max |theta(t_m) - sample_m| over joints and the sample instants (rad)."""
        if self.samples is None:
            raise ValueError("this gait has no attached samples (fit it from GaitSamples)")
        return float(np.max(np.abs(self.theta(self.samples.t) - self.samples.theta)))

    # amplitude / phase ----------------------------------------------------
    def _extremum(self, j: int, t0: float, sign: float, dt: float) -> float:
        """Polish a grid extremum of joint j by Newton steps on theta_dot = 0."""
        best = float(self.theta(t0)[j])
        t = t0
        for _ in range(8):
            d1 = float(self.theta_dot(t)[j])
            d2 = float(self.theta_ddot(t)[j])
            if sign * d2 >= 0.0:  # not concave toward the extremum: stop
                break
            step = -d1 / d2
            if abs(step) > dt:
                break
            t += step
            v = float(self.theta(t)[j])
            if sign * (v - best) > 0:
                best = v
            if abs(step) < 1e-15 * self.period:
                break
        return best

    def extrema(self) -> tuple[np.ndarray, np.ndarray]:
        """(max, min) of each joint over one period (rad)."""
        n = max(2048, 64 * (self.harmonics + 1))
        tg = np.arange(n) * (self.period / n)
        th = self.theta(tg)
        dt = self.period / n
        mx = np.empty(self.n_joints)
        mn = np.empty(self.n_joints)
        for j in range(self.n_joints):
            mx[j] = self._extremum(j, float(tg[np.argmax(th[:, j])]), +1.0, dt)
            mn[j] = self._extremum(j, float(tg[np.argmin(th[:, j])]), -1.0, dt)
        return mx, mn

    def amplitudes(self) -> np.ndarray:
        """Half peak-to-peak of each joint over one period (rad), shape (N-1,)."""
        mx, mn = self.extrema()
        return 0.5 * (mx - mn)

    def phases(self) -> np.ndarray:
        """Phase (rad, in (-pi, pi]) of each joint's fundamental harmonic.

        ``phi_j = atan2(a1, b1)``, so that ``a1 cos(wt) + b1 sin(wt) =
        c1 sin(wt + phi_j)`` (a lead relative to ``sin(wt)``).
        """
        return np.arctan2(self._coeffs[:, 1], self._coeffs[:, 2])

    # fluke modification ---------------------------------------------------
    def with_fluke(self, k_amp: float, psi: float) -> "FourierGait":
        """New gait with ``theta'_N(t) = k_amp theta_N(t + psi / w)`` (exact on coefficients).

        ``k_amp >= 0``; ``psi`` (rad) any finite value; other joints untouched.
        """
        k = _real("k_amp", k_amp)
        if k < 0:
            raise ValueError(f"k_amp = {k!r} is invalid: must be >= 0")
        p = _real("psi", psi)
        c = self._coeffs.copy()
        H = self.harmonics
        kk = np.arange(1, H + 1) * p
        cs, sn = np.cos(kk), np.sin(kk)
        a = c[-1, 1::2].copy()
        b = c[-1, 2::2].copy()
        # cos(kwt + k psi) = cos cos(k psi) - sin sin(k psi); sin(...) = sin cos + cos sin
        c[-1, 1::2] = k * (a * cs + b * sn)
        c[-1, 2::2] = k * (b * cs - a * sn)
        c[-1, 0] = k * c[-1, 0]
        return FourierGait(self._omega, c)

    # serialization --------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        return {
            "omega": self._omega,
            "harmonics": self.harmonics,
            "joints": self.joints,
            "layout": "[a0, a1, b1, ..., aH, bH]: theta_j(t) = a0 + sum_k a_k cos(k w t) + b_k sin(k w t)",
            "coeffs": self._coeffs.tolist(),
        }

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "FourierGait":
        return cls(d["omega"], d["coeffs"])


def fit_gait(robot_lengths: Sequence[float] = DEFAULT_ROBOT_LENGTHS,
             wave: WaveParams = WaveParams(), samples: int = DEFAULT_SAMPLES,
             harmonics: int = DEFAULT_HARMONICS,
             body_length: float | None = None) -> FourierGait:
    """Link-based fit (:func:`sample_gait`) then Fourier fit; samples in ``.samples``."""
    M = _check_samples(samples)
    H = _check_harmonics(harmonics, M)
    gs = sample_gait(robot_lengths, wave, M, body_length=body_length)
    return FourierGait.fit(gs, gs.omega, H)


# --------------------------------------------------------------------------
# export
# --------------------------------------------------------------------------
def write_joint_table(gait_or_samples: FourierGait | GaitSamples, path: str | os.PathLike,
                      samples: int | None = None) -> str:
    """Write the servo table CSV ``i,t_s,theta2_deg..thetaN_deg,theta2_rad..thetaN_rad``.

    * :class:`FourierGait`: rows i = 0..M-1 are the *smooth profile*
      evaluated at ``t_i = i T / M``; M = ``samples`` if given, else the
      attached samples' M, else 100.
    * :class:`GaitSamples`: rows are the *fitted samples* themselves.

    Returns the path written.
    """
    if isinstance(gait_or_samples, GaitSamples):
        if samples is not None:
            raise ValueError("samples must not be given with GaitSamples (their own M is used)")
        t = np.asarray(gait_or_samples.t)
        th = np.asarray(gait_or_samples.theta)
    elif isinstance(gait_or_samples, FourierGait):
        g = gait_or_samples
        if samples is None:
            M = g.samples.samples if g.samples is not None else DEFAULT_SAMPLES
        else:
            M = _check_samples(samples)
        t = np.arange(M) * (g.period / M)
        th = g.theta(t)
    else:
        raise ValueError("write_joint_table needs a FourierGait or GaitSamples; got "
                         f"{type(gait_or_samples).__name__}")
    J = th.shape[1]
    header = (["i", "t_s"] + [f"theta{j}_deg" for j in range(2, J + 2)]
              + [f"theta{j}_rad" for j in range(2, J + 2)])
    path = os.fspath(path)
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(header)
        deg = np.degrees(th)
        for i in range(len(t)):
            w.writerow([i, repr(float(t[i]))] + [repr(float(v)) for v in deg[i]]
                       + [repr(float(v)) for v in th[i]])
    return path


def gait_summary(gait: FourierGait) -> dict[str, Any]:
    """Summary dict: fluke amplitude b (deg, rad), per-joint amplitude/phase, ks_max.

    ``ks_max = 0.5 pi / b`` (the k_s letting the fluke reach 90°, SPEC §5), or
    None when b = 0.  Lists run over ``joints`` = [2, ..., N].
    """
    if not isinstance(gait, FourierGait):
        raise ValueError(f"gait_summary needs a FourierGait; got {type(gait).__name__}")
    amp = gait.amplitudes()
    ph = gait.phases()
    b = float(amp[-1])
    out: dict[str, Any] = {
        "joints": gait.joints,
        "frequency_hz": gait.frequency,
        "omega_rad_s": gait.omega,
        "period_s": gait.period,
        "harmonics": gait.harmonics,
        "fluke_amplitude_deg": math.degrees(b),
        "fluke_amplitude_rad": b,
        "amplitude_deg": [math.degrees(float(v)) for v in amp],
        "amplitude_rad": [float(v) for v in amp],
        "phase_deg": [math.degrees(float(v)) for v in ph],
        "mean_deg": [math.degrees(float(v)) for v in gait.coeffs[:, 0]],
        "ks_max": (0.5 * math.pi / b) if b > 0 else None,
        "phase_definition": "fundamental harmonic = c1 sin(w t + phase)",
    }
    if gait.samples is not None:
        out["samples"] = gait.samples.samples
        out["fit_residual_rad"] = gait.fit_residual()
    return out


# --------------------------------------------------------------------------
# figure
# --------------------------------------------------------------------------
def plot_joint_angles(gait: FourierGait, path: str | os.PathLike,
                      modified: FourierGait | None = None) -> str:
    """PNG of theta_2..theta_N (deg) over one period (the paper's Fig. 4).

    Fitted samples (if attached) are drawn as dots; ``modified``'s fluke
    profile is drawn dashed beside the original.  Uses the Agg canvas
    directly (no pyplot, the global backend is left alone).
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    T = gait.period
    t = np.linspace(0.0, T, 601)
    th = np.degrees(gait.theta(t))
    fig = Figure(figsize=(7.0, 4.2), dpi=120)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    colors = [f"C{i}" for i in range(gait.n_joints)]
    for j, jn in enumerate(gait.joints):
        lab = f"$\\theta_{{{jn}}}$" + (" (fluke)" if j == gait.n_joints - 1 else "")
        ax.plot(t, th[:, j], color=colors[j], lw=1.6, label=lab)
        if gait.samples is not None:
            ax.plot(gait.samples.t, np.degrees(gait.samples.theta[:, j]), ".",
                    color=colors[j], ms=3)
    if modified is not None:
        if not isinstance(modified, FourierGait) or modified.n_joints != gait.n_joints:
            raise ValueError("modified must be a FourierGait with the same joints")
        tm = np.linspace(0.0, modified.period, 601)
        ax.plot(tm, np.degrees(modified.theta(tm)[:, -1]), "--", color=colors[-1], lw=1.6,
                label=f"$\\theta'_{{{gait.joints[-1]}}}$ (modified fluke)")
    ax.axhline(0.0, color="0.6", lw=0.6)
    ax.set_xlim(0.0, T)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("joint angle (deg)")
    ax.set_title(f"Joint angles over one period (f = {gait.frequency:.3g} Hz)")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    fig.tight_layout()
    path = os.fspath(path)
    fig.savefig(path, format="png")
    return path


# --------------------------------------------------------------------------
# configuration and CLI
# --------------------------------------------------------------------------
#: The gait-relevant part of configs/paper.toml, embedded.
DEFAULT_CONFIG: dict[str, dict[str, Any]] = {
    "robot": {"length": list(DEFAULT_ROBOT_LENGTHS)},
    "wave": WaveParams().to_dict(),
    "gait": {"samples": DEFAULT_SAMPLES, "harmonics": DEFAULT_HARMONICS,
             "k_amp": 1.0, "psi_deg": 0.0},
}
_GAIT_KEYS = ("samples", "harmonics", "k_amp", "psi_deg")
# [robot] keys of the project's configuration; only `length` affects the gait.
_ROBOT_KEYS = ("mass", "length", "inertia", "area", "mass_centre", "hydro_centre")
_SECTIONS = ("robot", "wave", "gait")


def _copy_default() -> dict[str, dict[str, Any]]:
    return {sec: dict(tab) for sec, tab in DEFAULT_CONFIG.items()}


def read_toml(path: str | os.PathLike) -> dict[str, Any]:
    """A TOML file's tables; ValueError naming the file when unreadable or invalid."""
    import tomllib
    try:
        with open(path, "rb") as fh:
            return tomllib.load(fh)
    except tomllib.TOMLDecodeError as e:
        raise ValueError(f"config {os.fspath(path)}: invalid TOML: {e}") from None
    except OSError as e:
        raise ValueError(f"config {os.fspath(path)}: cannot read: {e.strerror}") from None


def load_config(path: str | os.PathLike | None = None) -> dict[str, dict[str, Any]]:
    """Gait configuration: defaults updated from a TOML file if given.

    [wave] and [gait] keys are checked (unknown -> ValueError naming it);
    other [robot] keys and other sections are ignored (they belong to the
    dynamics).
    """
    cfg = _copy_default()
    if path is None:
        return cfg
    data = read_toml(path)
    for sec in _SECTIONS:
        if sec not in data:
            continue
        tab = data[sec]
        if not isinstance(tab, dict):
            raise ValueError(f"config [{sec}] must be a table")
        if sec == "robot":
            if "length" in tab:
                cfg["robot"]["length"] = tab["length"]
            continue
        for key, val in tab.items():
            _set_key(cfg, sec, key, val)
    return cfg


def _set_key(cfg: dict, sec: str, key: str, val: Any) -> None:
    if sec == "wave":
        known = [f.name for f in dataclasses.fields(WaveParams)]
    elif sec == "gait":
        known = list(_GAIT_KEYS)
    elif sec == "robot":
        known = list(_ROBOT_KEYS)
    else:
        raise ValueError(f"unknown section '{sec}' in '{sec}.{key}': the gait uses "
                         f"only {', '.join(_SECTIONS)}")
    if key not in known:
        raise ValueError(f"unknown key '{sec}.{key}' (known in [{sec}]: {', '.join(known)})")
    cfg[sec][key] = val


def _parse_literal(key: str, text: str) -> Any:
    import tomllib
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        pass
    try:
        return json.loads(text)
    except ValueError:
        raise ValueError(f"--set {key}: cannot parse value {text!r} as a TOML/JSON "
                         "literal (strings need quotes)") from None


def apply_overrides(cfg: dict[str, dict[str, Any]], overrides: Iterable[str]) -> dict:
    """Apply ``section.key=value`` strings (value a TOML/JSON literal) in place."""
    for item in overrides or ():
        if "=" not in item:
            raise ValueError(f"--set {item!r}: expected key=value, e.g. wave.f=2.0")
        key, text = item.split("=", 1)
        key = key.strip()
        if key.count(".") != 1:
            raise ValueError(f"--set {item!r}: key must be section.name, e.g. wave.f or "
                             "gait.harmonics")
        sec, name = key.split(".")
        _set_key(cfg, sec, name, _parse_literal(key, text.strip()))
    return cfg


def _resolve(cfg: dict[str, dict[str, Any]]) -> dict[str, Any]:
    """Validate a configuration; return typed values (ValueError names the key)."""
    raw = cfg["robot"]["length"]
    if isinstance(raw, (str, bytes, dict)):
        raise ValueError(f"robot.length must be a list of link lengths; got {raw!r}")
    lengths = _check_lengths(raw, name="robot.length")
    wave = WaveParams.from_dict(cfg["wave"])
    g = cfg["gait"]
    M = _check_samples(g["samples"], name="gait.samples")
    H = _check_harmonics(g["harmonics"], M, name="gait.harmonics")
    k_amp = _real("gait.k_amp", g["k_amp"])
    if k_amp < 0:
        raise ValueError(f"gait.k_amp = {k_amp!r} is invalid: must be >= 0")
    psi_deg = _real("gait.psi_deg", g["psi_deg"])
    return {"lengths": lengths, "wave": wave, "samples": M, "harmonics": H,
            "k_amp": k_amp, "psi_deg": psi_deg}


def add_gait_arguments(parser: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """Add the ``gait`` command's options to an argparse (sub)parser."""
    parser.add_argument("--config", metavar="F", default=None,
                        help="TOML configuration (sections [robot], [wave], [gait]); "
                             "default: the built-in configs/paper.toml values")
    parser.add_argument("--set", metavar="KEY=VALUE", action="append", default=[],
                        dest="set",
                        help="override a value, e.g. wave.f=2.0, gait.harmonics=9, "
                             "robot.length=[0.3,0.1,0.1,0.12] (TOML/JSON literal); repeatable")
    parser.add_argument("--k-amp", metavar="K", type=float, default=None, dest="k_amp",
                        help="fluke amplitude factor k_amp >= 0 (default: gait.k_amp)")
    parser.add_argument("--psi-deg", metavar="P", type=float, default=None, dest="psi_deg",
                        help="fluke phase advance psi in degrees (default: gait.psi_deg)")
    parser.add_argument("--out", metavar="DIR", required=True,
                        help="output directory (joint_table.csv, gait.json, joint_angles.png)")
    parser.add_argument("--json", action="store_true",
                        help="print the summary as JSON on stdout")
    return parser


def gait_command(args: argparse.Namespace) -> int:
    """Run the gait command; bad values raise ValueError naming the key."""
    cfg = load_config(args.config)
    apply_overrides(cfg, getattr(args, "set", None) or [])
    if getattr(args, "k_amp", None) is not None:
        cfg["gait"]["k_amp"] = args.k_amp
    if getattr(args, "psi_deg", None) is not None:
        cfg["gait"]["psi_deg"] = args.psi_deg
    r = _resolve(cfg)
    t0 = time.perf_counter()
    base = fit_gait(r["lengths"], r["wave"], r["samples"], r["harmonics"])
    fit_time = time.perf_counter() - t0
    psi = math.radians(r["psi_deg"])
    cmd = base.with_fluke(r["k_amp"], psi)
    modified = r["k_amp"] != 1.0 or r["psi_deg"] != 0.0

    out = os.fspath(args.out)
    os.makedirs(out, exist_ok=True)
    table = write_joint_table(cmd, os.path.join(out, "joint_table.csv"), samples=r["samples"])
    png = plot_joint_angles(base, os.path.join(out, "joint_angles.png"),
                            modified=cmd if modified else None)
    summary = gait_summary(base)
    summary["k_amp"] = r["k_amp"]
    summary["psi_deg"] = r["psi_deg"]
    csum = gait_summary(cmd)
    summary["commanded_fluke_amplitude_deg"] = csum["fluke_amplitude_deg"]
    summary["commanded_fluke_amplitude_rad"] = csum["fluke_amplitude_rad"]
    summary["commanded_fluke_phase_deg"] = csum["phase_deg"][-1]
    resolved_cfg = {
        "robot": {"length": list(r["lengths"])},
        "wave": r["wave"].to_dict(),
        "gait": {"samples": r["samples"], "harmonics": r["harmonics"],
                 "k_amp": r["k_amp"], "psi_deg": r["psi_deg"]},
    }
    doc = {
        "summary": summary,
        "commanded": csum,
        "coefficients": cmd.to_dict(),
        "base_coefficients": base.to_dict(),
        "config": resolved_cfg,
        "joint_table": "smooth commanded profile evaluated at t_i = i T / M",
    }
    jpath = os.path.join(out, "gait.json")
    with open(jpath, "w") as fh:
        json.dump(doc, fh, indent=2)
        fh.write("\n")
    summary["files"] = {"joint_table": table, "gait_json": jpath, "figure": png}

    if getattr(args, "json", False):
        print(json.dumps(summary, indent=2))
    else:
        n = len(r["lengths"])
        print(f"gait: N = {n} links, f = {r['wave'].f:g} Hz, M = {r['samples']} samples, "
              f"H = {r['harmonics']} harmonics, fit residual "
              f"{summary['fit_residual_rad']:.2e} rad ({fit_time:.3f} s)")
        print("joint   amplitude_deg   phase_deg")
        for jn, a, p in zip(summary["joints"], summary["amplitude_deg"], summary["phase_deg"]):
            print(f"theta{jn:<3d} {a:12.4f}   {p:10.3f}")
        ks = summary["ks_max"]
        print(f"fluke amplitude b = {summary['fluke_amplitude_deg']:.4f} deg "
              f"({summary['fluke_amplitude_rad']:.6f} rad); ks_max = 0.5 pi / b = "
              + (f"{ks:.4f}" if ks is not None else "n/a"))
        if modified:
            print(f"commanded fluke: k_amp = {r['k_amp']:g}, psi = {r['psi_deg']:g} deg -> "
                  f"amplitude {csum['fluke_amplitude_deg']:.4f} deg")
        print(f"wrote {table}, {jpath}, {png}")
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """Standalone entry: ``python -m robodolphin.gait --out DIR [...]``.

    Returns 0 on success, 2 (message on stderr) for a bad value or usage,
    1 for a file-system error.
    """
    parser = argparse.ArgumentParser(
        prog="robodolphin gait",
        description="Fit the dolphin body wave onto the robot's joints (SPEC §5).")
    add_gait_arguments(parser)
    try:
        args = parser.parse_args(argv)
    except SystemExit as e:  # argparse usage error or --help
        return int(e.code) if isinstance(e.code, int) else 2
    try:
        return gait_command(args)
    except ValueError as e:
        print(f"robodolphin gait: error: {e}", file=sys.stderr)
        return 2
    except OSError as e:
        print(f"robodolphin gait: error: {e}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
