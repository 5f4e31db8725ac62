"""Symbolic model of the planar N-link dolphin chain (docs/model.md §2-§3).

The robot is data: the number of links and, per link, symbols for mass, length,
z-inertia, mass-centre fraction c_i and hydrodynamic-centre fraction h_i.
Loads are symbols too (a planar force at each hydrodynamic centre, a moment on
each link, a torque at each joint), so the emitted forcing is linear in them
and hand-written hydrodynamics plugs in without regeneration.

Coordinates and speeds are the paper's: q = (x, y, theta_1..theta_N) with
relative joint angles, u = (xdot, ydot, phidot_1..phidot_N) with absolute
angular rates.  Each link frame is oriented from N directly by the absolute
angle phi_i = theta_1 + ... + theta_i; chaining relative rotations instead
makes SymPy expand sin/cos of sums into products, which costs both derivation
time and emitted operations.
"""

from __future__ import annotations

import dataclasses
import operator

import sympy as sp
from sympy.physics import mechanics as me

from .definition import (  # noqa: F401  (the model's names, re-exported)
    MAX_LINKS,
    MIN_LINKS,
    definition_hash,
    load_names,
    model_definition,
    param_names,
)


@dataclasses.dataclass(frozen=True)
class LinkSymbols:
    m: sp.Symbol  # mass, kg
    L: sp.Symbol  # length, m
    I: sp.Symbol  # z-inertia about the mass centre, kg m^2
    c: sp.Symbol  # mass-centre fraction (links >= 2)
    h: sp.Symbol  # hydrodynamic-centre fraction (links >= 2)
    ma: sp.Symbol  # lateral added mass per unit length, kg/m (0: none)


@dataclasses.dataclass
class DolphinModel:
    """Everything the emitter and the tests need about one derived chain."""

    n_links: int
    q: list  # dynamicsymbols
    u: list
    links: list  # LinkSymbols
    params: list  # flat parameter vector order (Symbols)
    loads: list  # flat load vector order (Symbols)
    load_names: list
    mass_matrix: sp.Matrix  # M(q), (N+2)x(N+2)
    forcing: sp.Matrix  # F(q, u, loads)
    points: dict  # name -> (position 2-vector, velocity 2-vector) in N
    kinetic_energy: sp.Expr  # from the bodies, for independent checks
    trig: dict  # sin/cos(phi_i) -> plain symbol, used by the emitter
    phi: list  # phi_i as expressions of q
    # The fluid's kinetic energy T_f = 1/2 u^T A u (quasi-steady added mass, per link)
    # and what it adds to the equations: (M + A) u' = F + F_a.
    fluid_kinetic_energy: sp.Expr = None
    added_mass: sp.Matrix = None  # A(q)
    added_forcing: sp.Matrix = None  # F_a(q, u) = dT_f/dp - A' u, p = (x, y, phi)
    # (these three in the emitter's plain symbols s_i, c_i_, u_i; the next in q, u)
    fluid_kinetic_energy_mechanics: sp.Expr = None

    def forcing_split(self):
        """F = F_v(q, u) + B(q) @ loads, with B = dF/dloads (F is linear in loads)."""
        zero = {s: 0 for s in self.loads}
        f_v = self.forcing.xreplace(zero)
        b = self.forcing.jacobian(sp.Matrix(self.loads))
        return f_v, b


def derive(n_links: int) -> DolphinModel:
    try:
        n_ok = not isinstance(n_links, bool) and operator.index(n_links) == n_links
    except TypeError:
        n_ok = False
    if not n_ok or not (MIN_LINKS <= n_links <= MAX_LINKS):
        raise ValueError(
            f"links must be an integer in [{MIN_LINKS}, {MAX_LINKS}], got {n_links!r}"
        )
    n_links = operator.index(n_links)
    n = n_links
    t = me.dynamicsymbols._t
    x, y = me.dynamicsymbols("x y")
    theta = list(me.dynamicsymbols(f"theta1:{n + 1}"))
    q = [x, y] + theta
    u = list(me.dynamicsymbols(f"u1:{n + 3}"))

    links = [
        LinkSymbols(*sp.symbols(f"m{i} L{i} I{i} c{i} h{i}", positive=True),
                    sp.Symbol(f"ma{i}", nonnegative=True))
        for i in range(1, n + 1)
    ]
    params = []
    for lk in links:
        params += [lk.m, lk.L, lk.I, lk.c, lk.h]
    params += [lk.ma for lk in links]  # after the rigid bodies' (param_names)

    N = me.ReferenceFrame("N")
    phi = [sum(theta[: i + 1]) for i in range(n)]
    frames = []
    for i in range(n):
        A = me.ReferenceFrame(f"A{i + 1}")
        A.orient_axis(N, N.z, phi[i])
        # phidot_i = thetadot_1 + ... + thetadot_i = u_{i+3} by the kinematic equations.
        A.set_ang_vel(N, u[i + 2] * N.z)
        frames.append(A)
    e = [A.x for A in frames]  # forward axis of each link

    origin = me.Point("origin")
    origin.set_vel(N, 0)
    O1 = origin.locatenew("O1", x * N.x + y * N.y)
    O1.set_vel(N, u[0] * N.x + u[1] * N.y)

    def fixed_on(base, name, offset, frame):
        p = base.locatenew(name, offset)
        p.v2pt_theory(base, N, frame)
        return p

    L1 = links[0].L
    nose = fixed_on(O1, "nose", L1 / 2 * e[0], frames[0])
    joints = [fixed_on(O1, "J1", -L1 / 2 * e[0], frames[0])]
    G = [O1]
    H = [O1]
    for i in range(1, n):
        lk = links[i]
        prev = joints[-1]
        G.append(fixed_on(prev, f"G{i + 1}", -lk.c * lk.L * e[i], frames[i]))
        H.append(fixed_on(prev, f"H{i + 1}", -lk.h * lk.L * e[i], frames[i]))
        joints.append(fixed_on(prev, f"J{i + 1}", -lk.L * e[i], frames[i]))

    bodies = []
    for i in range(n):
        lk = links[i]
        inertia = (me.inertia(frames[i], 0, 0, lk.I), G[i])
        bodies.append(me.RigidBody(f"B{i + 1}", G[i], frames[i], lk.m, inertia))

    load_syms = sp.symbols(load_names(n))
    loads = []
    for i in range(n):
        Rx, Ry, T = load_syms[3 * i : 3 * i + 3]
        loads.append((H[i], Rx * N.x + Ry * N.y))
        loads.append((frames[i], T * N.z))
    for k in range(1, n):
        tau = load_syms[3 * n + k - 1]
        loads.append((frames[k], tau * N.z))
        loads.append((frames[k - 1], -tau * N.z))

    thetadot = [sp.diff(th, t) for th in theta]
    kd = [sp.diff(x, t) - u[0], sp.diff(y, t) - u[1], thetadot[0] - u[2]]
    kd += [thetadot[i] - (u[i + 2] - u[i + 1]) for i in range(1, n)]

    kane = me.KanesMethod(N, q_ind=q, u_ind=u, kd_eqs=kd)
    kane.kanes_equations(bodies, loads)
    M = kane.mass_matrix
    F = kane.forcing

    def planar(vec):
        return (vec.dot(N.x), vec.dot(N.y))

    point_list = [("nose", nose), ("O1", O1)]
    point_list += [(f"J{k + 1}", p) for k, p in enumerate(joints)]
    point_list += [(f"G{i + 1}", G[i]) for i in range(1, n)]
    point_list += [(f"H{i + 1}", H[i]) for i in range(1, n)]
    points = {}
    for name, p in point_list:
        pos = planar(p.pos_from(origin))
        vel = planar(p.vel(N))
        points[name] = (pos, vel)

    ke = sum(b.kinetic_energy(N) for b in bodies)

    # Added mass (Kirchhoff's quasi-steady fluid kinetic energy, strip theory per
    # link): the lateral velocity of each link's chord midpoint C_i and its
    # rotation.  T_f is written directly in the emitter's plain symbols
    # (s_i = sin phi_i, c_i = cos phi_i, u_i), where it is a polynomial: with
    # p = (x, y, phi_1..phi_N) the coordinates whose rates are u, Lagrange's
    # equations for T_f add A u' on the left (A = d2 T_f / du2) and
    # F_a = dT_f/dp - A' u on the right, d/dphi_k acting as s_k -> c_k, c_k -> -s_k.
    sv = [sp.Symbol(f"s{i}") for i in range(1, n + 1)]
    cv = [sp.Symbol(f"c{i}_") for i in range(1, n + 1)]
    us = [sp.Symbol(f"u{i}") for i in range(1, n + 3)]
    um = sp.Matrix(us)

    def dot_nn(k, i):  # n_k . n_i = cos(phi_k - phi_i)
        return sv[k] * sv[i] + cv[k] * cv[i]

    # v_perp,i = a_i . u: the lateral velocity of link i's midpoint.
    a = []
    for i in range(n):
        row = [sp.S.Zero] * (n + 2)
        row[0], row[1] = -sv[i], cv[i]
        if i > 0:
            row[2] = -links[0].L / 2 * dot_nn(0, i)
            for k in range(1, i):
                row[k + 2] = -links[k].L * dot_nn(k, i)
            row[i + 2] = -links[i].L / 2
        a.append(sp.Matrix(row))
    w = [lk.ma * lk.L for lk in links]  # lateral added mass of each link, kg
    jr = [lk.ma * lk.L**3 / 12 for lk in links]  # its rotational counterpart about C_i, kg m^2

    def d_phi(expr, k):
        return sp.diff(expr, sv[k]) * cv[k] - sp.diff(expr, cv[k]) * sv[k]

    nu = [(a[i].T * um)[0] for i in range(n)]
    tf = sum(w[i] * nu[i] ** 2 / 2 + jr[i] * us[i + 2] ** 2 / 2 for i in range(n))
    A = sp.zeros(n + 2, n + 2)
    for i in range(n):
        A += w[i] * a[i] * a[i].T
        A[i + 2, i + 2] += jr[i]
    # dT_f/dphi_k = sum_i w_i nu_i (da_i/dphi_k . u);  A' u = sum_i w_i (nudot_i a_i + nu_i adot_i),
    # with adot_i = sum_k u_(k+2) da_i/dphi_k and nudot_i = adot_i . u.
    fa = sp.zeros(n + 2, 1)
    for i in range(n):
        da = [a[i].applyfunc(lambda v, k=k: d_phi(v, k)) for k in range(n)]
        adot = sum((da[k] * us[k + 2] for k in range(n)), sp.zeros(n + 2, 1))
        nudot = (adot.T * um)[0]
        for k in range(n):
            fa[k + 2] += w[i] * nu[i] * (da[k].T * um)[0]
        fa -= w[i] * (nudot * a[i] + nu[i] * adot)

    # The same energy from the mechanics' own kinematics (for the tests): the midpoints' velocities.
    mids = [O1] + [fixed_on(joints[i - 1], f"C{i + 1}", -links[i].L / 2 * e[i], frames[i]) for i in range(1, n)]
    tf_mech = sum(sp.Rational(1, 2) * links[i].ma * links[i].L * mids[i].vel(N).dot(frames[i].y) ** 2
                  + sp.Rational(1, 24) * links[i].ma * links[i].L ** 3 * u[i + 2] ** 2 for i in range(n))

    trig = {}
    for i in range(n):
        trig[sp.sin(phi[i])] = sp.Symbol(f"s{i + 1}")
        trig[sp.cos(phi[i])] = sp.Symbol(f"c{i + 1}_")

    return DolphinModel(
        n_links=n,
        q=q,
        u=u,
        links=links,
        params=params,
        loads=list(load_syms),
        load_names=load_names(n),
        mass_matrix=M,
        forcing=F,
        points=points,
        kinetic_energy=ke,
        trig=trig,
        phi=phi,
        fluid_kinetic_energy=tf,
        added_mass=A,
        added_forcing=fa,
        fluid_kinetic_energy_mechanics=tf_mech,
    )
