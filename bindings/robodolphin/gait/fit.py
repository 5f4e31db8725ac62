"""Link-based fit of the robot's chain onto the body wave (docs/model.md, "Gait").

Geometry and sign convention
----------------------------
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
*down*).  This agrees with the model's ``J_k = J_{k-1} - L_k e_k``.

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
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from ._brentq import brentq  # scipy.optimize.brentq's solver, without importing scipy.optimize
from ._checks import _check_lengths, _check_samples, _real
from .wave import DEFAULT_ROBOT_LENGTHS, RobotWave, WaveParams

#: Number of fitted instants per period (M).
DEFAULT_SAMPLES = 100

_SCAN_POINTS = 128  # bracketing scan points per link along the curve


@dataclass(frozen=True, eq=False)
class GaitSamples:
    """The link-based fit at M equispaced instants of one period (docs/model.md §7.3).

    Attributes:
        t: (M,) the instants ``m T / M`` (s).
        theta: (M, N-1) the joint angles theta_2..theta_N (rad).
        beta: (M, N) the link chord angles beta_1..beta_N in the body frame (rad).
        s: (M, N+1) the arc positions of the chain points (nose, joints 1..N-1, tail tip) (m).
        points: (M, N+1, 2) the chain points (X, Y) = (-s, y(s, t)) in the body frame (m).
        omega: The angular frequency (rad/s).
        lengths: The link lengths L_1..L_N (m).
        body_length: The length of the curve the chain was fitted on (m).
        wave: The wave parameters.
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
        """M, the number of fitted instants."""
        return int(self.t.shape[0])

    @property
    def period(self) -> float:
        """The period ``2 pi / omega`` (s)."""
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
    """The chain's points on the wave at time ``t``.

    Point 0 is the nose, point i the rear end of link i (X = -s, Y = y(s, t)).

    Args:
        robot_lengths: The link lengths L_1..L_N (m).
        wave: The body wave's parameters.
        t: The time (s).
        body_length: The length of the curve (m); default ``sum(robot_lengths)``.

    Returns:
        The points (N+1, 2), in m.
    """
    lengths = _check_lengths(robot_lengths)
    rw = RobotWave(wave, sum(lengths) if body_length is None else body_length)
    s, Y = _chain_at(rw, lengths, _real("t", t))
    return np.column_stack([-s, Y])


def sample_gait(robot_lengths: Sequence[float] = DEFAULT_ROBOT_LENGTHS,
                wave: WaveParams = WaveParams(), samples: int = DEFAULT_SAMPLES,
                body_length: float | None = None) -> GaitSamples:
    """The link-based fit at ``samples`` instants ``t_m = m T / M`` (docs/model.md §7.3).

    Args:
        robot_lengths: The link lengths L_1..L_N (m).
        wave: The body wave's parameters.
        samples: M, at least 8.
        body_length: The length of the curve (m); default ``sum(robot_lengths)``.

    Returns:
        The fitted joint angles and chain points at each instant.

    Raises:
        ValueError: M < 8 (naming ``samples``), or a link cannot be placed on the curve (naming it).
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


def chain_deviation(samples: GaitSamples, points_per_link: int = 64) -> np.ndarray:
    """The wave-fit residual of a link-based fit, per link.

    The chain's points lie on the curve by construction; between them each link is a chord, and
    this is the largest distance from the curve to its chord (the sagitta) over the fitted
    instants, sampled at ``points_per_link`` points along each link. It shrinks as the links get
    shorter.

    Args:
        samples: The link-based fit (``sample_gait``).
        points_per_link: The points sampled along each link.

    Returns:
        The largest distance (m) of each link, shape (N,).
    """
    rw = RobotWave(samples.wave, samples.body_length)
    n = len(samples.lengths)
    worst = np.zeros(n)
    frac = np.linspace(0.0, 1.0, points_per_link + 1)
    for m, t in enumerate(samples.t):
        s, pts = samples.s[m], samples.points[m]
        for i in range(n):
            q = s[i] + frac * (s[i + 1] - s[i])
            px, py = -q, rw.y(q, float(t))
            (ax, ay), (bx, by) = pts[i], pts[i + 1]
            dx, dy = bx - ax, by - ay
            dist = np.abs(dx * (py - ay) - dy * (px - ax)) / math.hypot(dx, dy)
            worst[i] = max(worst[i], float(dist.max()))
    return worst
