"""C++ emitter for a derived DolphinModel.

Every emitted function works on flat arrays (q, u, p, loads) so that geometry
changes at run time without regeneration.  sin/cos of the absolute link angles
are computed once in each function's preamble and the expressions are written
in terms of them; common subexpressions are eliminated with sympy.cse.
"""

from __future__ import annotations

import hashlib
import json
import pathlib

import sympy as sp
from sympy.printing.cxx import CXX17CodePrinter

from .model import DolphinModel, definition_hash, derive, param_names

GENERATOR = "python -m derive"


class _Printer(CXX17CodePrinter):
    """Small integer powers as products: std::pow is a library call."""

    def _print_Pow(self, expr):
        base, ex = expr.as_base_exp()
        if ex.is_Integer and 2 <= int(ex) <= 4:
            b = self.parenthesize(base, 100)
            return "*".join([b] * int(ex))
        if ex == -1:
            return f"1.0/{self.parenthesize(base, 100)}"
        return super()._print_Pow(expr)


_printer = _Printer()


def _cxx(expr) -> str:
    return _printer.doprint(expr)


class _Plain:
    """Maps the model's dynamicsymbols to plain symbols and trig of the
    absolute angles to the preamble's s_i / c_i symbols."""

    def __init__(self, model: DolphinModel):
        n = model.n_links
        self.model = model
        self.q_syms = [sp.Symbol("x"), sp.Symbol("y")] + [
            sp.Symbol(f"theta{i}") for i in range(1, n + 1)
        ]
        self.u_syms = [sp.Symbol(f"u{i}") for i in range(1, n + 3)]
        self.dyn = dict(zip(model.q, self.q_syms))
        self.dyn.update(dict(zip(model.u, self.u_syms)))
        theta = self.q_syms[2:]
        self.phi = [sum(theta[: i + 1]) for i in range(n)]
        self.s = [sp.Symbol(f"s{i}") for i in range(1, n + 1)]
        self.c = [sp.Symbol(f"c{i}_") for i in range(1, n + 1)]
        self.state_symbols = sorted(
            set(self.q_syms[:2] + self.u_syms + self.s + self.c + list(model.loads)), key=str
        )
        self.trig = {}
        for i in range(n):
            self.trig[sp.sin(self.phi[i])] = self.s[i]
            self.trig[sp.cos(self.phi[i])] = self.c[i]
        self._collected: dict = {}

    def collected(self, expr):
        """_collect(expr), once per expression (M and F appear in several functions)."""
        out = self._collected.get(expr)
        if out is None:
            out = self._collected[expr] = _collect(expr, self.state_symbols)
        return out

    def __call__(self, expr):
        e = sp.sympify(expr).xreplace(self.dyn).xreplace(self.trig)
        leftover = e.free_symbols & set(self.q_syms[2:])
        if leftover:
            raise RuntimeError(f"angles left outside sin/cos(phi_i): {leftover}")
        return e


def _collect_reference(expr, state_symbols):
    """What :func:`_collect` computes, by SymPy's own collect (slow: its pattern
    matching was 90% of the emission time at N = 8).  Kept for the test that
    checks the two agree expression for expression."""
    return sp.collect(sp.expand(expr), state_symbols, sp.factor_terms)


def _collect(expr, state_symbols):
    """Group each expression by the state (sin/cos, speeds, loads) so that the
    coefficients are mostly parameter-only: CSE then shares those coefficients,
    which cuts the operation count by ~20% (N=4) to ~40% (N=8) over plain CSE.

    This is ``sp.collect(sp.expand(expr), state_symbols, sp.factor_terms)``,
    computed directly and giving the identical expression (the emitted code
    does not change; tests/test_derivation.py checks the two).  For an
    expanded sum, SymPy's collect keys each term by the power of the *first*
    symbol of ``state_symbols`` (in list order) that the term contains, sums
    the rest of each term under its key, applies factor_terms to each sum, and
    leaves terms without any of the symbols in one sum under the key 1.  An
    expression that is not a sum comes back unchanged.
    """
    e = sp.expand(expr)
    if not e.is_Add:
        return e
    rank = {s: k for k, s in enumerate(state_symbols)}
    groups: dict = {}
    disliked = []
    for term in e.args:
        factors = sp.Mul.make_args(term)
        best, where = None, None
        for j, f in enumerate(factors):
            base = f.base if f.is_Pow else f
            k = rank.get(base)
            if k is not None and (best is None or k < best):
                best, where = k, j
        if where is None:
            disliked.append(term)
            continue
        key = factors[where]
        rest = sp.Mul(*(f for j, f in enumerate(factors) if j != where))
        groups.setdefault(key, []).append(rest)
    collected = {k: sp.Add(*v) for k, v in groups.items()}
    if disliked:
        collected[sp.S.One] = sp.Add(*disliked)
    return sp.Add(*[k * sp.factor_terms(v) for k, v in collected.items()])


def _cse(exprs):
    replacements, reduced = sp.cse(exprs, symbols=sp.numbered_symbols("w"))
    ops = sum(sp.count_ops(v) for _, v in replacements) + sum(
        sp.count_ops(r) for r in reduced
    )
    return replacements, reduced, int(ops)


class _Function:
    def __init__(self, name, signature, inputs, outputs, doc, epilogue="", trig="q", collect=True):
        self.name = name
        # collect: expand and group by state monomials before CSE (pays for M and F); the
        # added mass is built factored (sums over links of a_i a_i^T), which CSE keeps cheaper.
        self.collect = collect
        self.epilogue = epilogue
        self.trig = trig  # "q": sin/cos of phi_i computed from q; "sc": read from the sc array
        self.signature = signature
        self.inputs = inputs  # list of (symbol, c++ access)
        self.outputs = outputs  # list of (c++ lvalue, expr)
        self.doc = doc
        self.ops = 0

    def render(self, plain: _Plain) -> str:
        exprs = [plain.collected(e) if self.collect else plain(e) for _, e in self.outputs]
        replacements, reduced, self.ops = _cse(exprs)
        used = set()
        for _, v in replacements:
            used |= v.free_symbols
        for r in reduced:
            used |= r.free_symbols
        lines = [f"// {self.doc}", f"void {self.name}({self.signature}) noexcept {{"]
        for sym, access in self.inputs:
            if sym in used:
                lines.append(f"  const double {sym} = {access};")
        n = plain.model.n_links
        need_phi = any(plain.s[i] in used or plain.c[i] in used for i in range(n))
        if self.trig == "sc":
            for i in range(n):
                if plain.s[i] in used:
                    lines.append(f"  const double {plain.s[i]} = sc[{2 * i}];")
                if plain.c[i] in used:
                    lines.append(f"  const double {plain.c[i]} = sc[{2 * i + 1}];")
        elif need_phi:
            # phi_i = theta_1 + ... + theta_i; every absolute angle up to the last used one.
            last = max(i for i in range(n) if plain.s[i] in used or plain.c[i] in used)
            lines.append("  double phi = q[2];")
            for i in range(last + 1):
                if i > 0:
                    lines.append(f"  phi += q[{i + 2}];")
                if plain.s[i] in used:
                    lines.append(f"  const double {plain.s[i]} = std::sin(phi);")
                if plain.c[i] in used:
                    lines.append(f"  const double {plain.c[i]} = std::cos(phi);")
        for sym, value in replacements:
            lines.append(f"  const double {sym} = {_cxx(value)};")
        for (lhs, _), r in zip(self.outputs, reduced):
            lines.append(f"  {lhs} = {_cxx(r)};")
        if self.epilogue:
            lines.append(self.epilogue)
        lines.append("}")
        return "\n".join(lines)


def _banner(n_links: int, out_rel: str) -> str:
    return (
        "// DO NOT EDIT: generated by robodolphin's symbolic derivation.\n"
        f"// Command: {GENERATOR} --links {n_links} --out {out_rel}\n"
        f"// SymPy {sp.__version__}; model definition sha256 {definition_hash(n_links)}\n"
        "// Edit derive/ and regenerate instead.\n"
    )


def emit_model(model: DolphinModel, out_rel: str):
    """Return ({filename: text}, stats) for one model."""
    n = model.n_links
    ns = f"links{n}"
    plain = _Plain(model)
    nq = n + 2
    pnames = param_names(n)
    psyms = model.params
    lsyms = model.loads
    q_in = [(s, f"q[{i}]") for i, s in enumerate(plain.q_syms[:2])]
    u_in = [(s, f"u[{i}]") for i, s in enumerate(plain.u_syms)]
    p_in = [(s, f"p[{i}]") for i, s in enumerate(psyms)]
    l_in = [(s, f"loads[{i}]") for i, s in enumerate(lsyms)]

    M = model.mass_matrix.applyfunc(plain)
    F = model.forcing.applyfunc(plain)
    Fv = F.xreplace({s: 0 for s in lsyms})

    upper = [(f"M[{i * nq + j}]", M[i, j]) for i in range(nq) for j in range(i, nq)]
    mirror = "\n".join(
        f"  M[{j * nq + i}] = M[{i * nq + j}];" for i in range(nq) for j in range(i + 1, nq)
    )
    names = list(model.points)
    kin_out = []
    for k, name in enumerate(names):
        pos, vel = model.points[name]
        kin_out += [(f"pos[{2 * k}]", plain(pos[0])), (f"pos[{2 * k + 1}]", plain(pos[1]))]
    vel_out = []
    for k, name in enumerate(names):
        pos, vel = model.points[name]
        vel_out += [(f"vel[{2 * k}]", plain(vel[0])), (f"vel[{2 * k + 1}]", plain(vel[1]))]

    # The right-hand side's pair: sin/cos of the absolute angles once, the
    # hydrodynamic centres' velocities, then M and F together (one CSE).
    hydro_names = ["O1"] + [f"H{i}" for i in range(2, n + 1)]
    sc_out = []
    for i in range(n):
        sc_out += [(f"sc[{2 * i}]", plain.s[i]), (f"sc[{2 * i + 1}]", plain.c[i])]
    vh_out = []
    for k, name in enumerate(hydro_names):
        vel = model.points[name][1]
        vh_out += [(f"vh[{2 * k}]", plain(vel[0])), (f"vh[{2 * k + 1}]", plain(vel[1]))]
    mf_out = upper + [(f"F[{i}]", F[i]) for i in range(nq)]
    # Added mass (the fluid's kinetic energy): apart from M and F, so that the core
    # adds it only when some link has added mass (and is bit for bit unchanged without).
    Am = model.added_mass.applyfunc(plain)
    am_out = [(f"Ma[{i * nq + j}]", Am[i, j]) for i in range(nq) for j in range(i, nq)]
    am_out += [(f"Fa[{i}]", plain(model.added_forcing[i])) for i in range(nq)]
    am_mirror = mirror.replace("M[", "Ma[")

    funcs = [
        _Function(
            "mass_matrix",
            "const double* q, const double* p, double* M",
            q_in + p_in,
            upper,
            "M(q), row-major (N+2)x(N+2): the upper triangle is evaluated, the lower mirrors it.",
            epilogue=mirror,
        ),
        _Function(
            "forcing",
            "const double* q, const double* u, const double* p, const double* loads, double* F",
            q_in + u_in + p_in + l_in,
            [(f"F[{i}]", F[i]) for i in range(nq)],
            "F(q, u, loads) of M(q) u' = F, loads ordered as kLoadNames.",
        ),
        _Function(
            "forcing_velocity",
            "const double* q, const double* u, const double* p, double* F",
            q_in + u_in + p_in,
            [(f"F[{i}]", Fv[i]) for i in range(nq)],
            "Velocity-product part of F (all loads zero).",
        ),
        _Function(
            "positions",
            "const double* q, const double* p, double* pos",
            q_in + p_in,
            kin_out,
            "Positions (x, y) in N of the points in kPointNames, flat [2*kPoints].",
        ),
        _Function(
            "velocities",
            "const double* q, const double* u, const double* p, double* vel",
            q_in + u_in + p_in,
            vel_out,
            "Velocities (x, y) in N of the points in kPointNames, flat [2*kPoints].",
        ),
        _Function(
            "kinematics_sc",
            "const double* q, const double* u, const double* p, double* sc, double* vh",
            q_in + u_in + p_in,
            sc_out + vh_out,
            "sc = (sin phi_i, cos phi_i) per link [2N]; vh = velocities of O1, H2..HN [2N].",
        ),
        _Function(
            "mass_forcing_sc",
            "const double* sc, const double* u, const double* p, const double* loads, double* M, double* F",
            u_in + p_in + l_in,
            mf_out,
            "M (upper triangle evaluated, lower mirrored) and F from sc of kinematics_sc.",
            epilogue=mirror,
            trig="sc",
        ),
        _Function(
            "added_mass",
            "const double* q, const double* u, const double* p, double* Ma, double* Fa",
            q_in + u_in + p_in,
            am_out,
            "Added mass: Ma (upper triangle evaluated, lower mirrored) and Fa of (M + Ma) u' = F + Fa.",
            epilogue=am_mirror,
            collect=False,
        ),
        _Function(
            "added_mass_sc",
            "const double* sc, const double* u, const double* p, double* Ma, double* Fa",
            u_in + p_in,
            am_out,
            "added_mass from sc of kinematics_sc.",
            epilogue=am_mirror,
            trig="sc",
            collect=False,
        ),
    ]
    bodies = [f.render(plain) for f in funcs]

    def carr(items):
        return "{" + ", ".join(f'"{s}"' for s in items) + "}"

    banner = _banner(n, out_rel)
    header = f"""{banner}#pragma once

namespace robodolphin::generated::{ns} {{

inline constexpr int kLinks = {n};
inline constexpr int kCoords = {nq};   // q = (x, y, theta_1..theta_N)
inline constexpr int kSpeeds = {nq};   // u = (xdot, ydot, phidot_1..phidot_N)
inline constexpr int kParams = {len(pnames)};  // per link: m, L, I, c, h; then ma per link (added mass, kg/m)
inline constexpr int kLoads = {len(lsyms)};   // per link: R_ix, R_iy (at H_i), T_i; then tau_1..tau_(N-1)
inline constexpr int kPoints = {len(names)};
// sha256 of derive.model.model_definition({n}): what this code was derived from.
inline constexpr const char* kDefinitionSha256 = "{definition_hash(n)}";
inline constexpr const char* kParamNames[kParams] = {carr(pnames)};
inline constexpr const char* kLoadNames[kLoads] = {carr(model.load_names)};
inline constexpr const char* kPointNames[kPoints] = {carr(names)};

void mass_matrix(const double* q, const double* p, double* M) noexcept;
void forcing(const double* q, const double* u, const double* p, const double* loads, double* F) noexcept;
void forcing_velocity(const double* q, const double* u, const double* p, double* F) noexcept;
void positions(const double* q, const double* p, double* pos) noexcept;
void velocities(const double* q, const double* u, const double* p, double* vel) noexcept;
void kinematics_sc(const double* q, const double* u, const double* p, double* sc, double* vh) noexcept;
void mass_forcing_sc(const double* sc, const double* u, const double* p, const double* loads, double* M,
                     double* F) noexcept;
void added_mass(const double* q, const double* u, const double* p, double* Ma, double* Fa) noexcept;
void added_mass_sc(const double* sc, const double* u, const double* p, double* Ma, double* Fa) noexcept;

}}  // namespace robodolphin::generated::{ns}
"""
    source = (
        f"{banner}#include \"{ns}.hpp\"\n\n#include <cmath>\n\n"
        f"namespace robodolphin::generated::{ns} {{\n\n"
        + "\n\n".join(bodies)
        + f"\n\n}}  // namespace robodolphin::generated::{ns}\n"
    )
    stats = {f.name: f.ops for f in funcs}
    return {f"{ns}.hpp": header, f"{ns}.cpp": source}, stats


def emit_abi(n_links: int, out_rel: str) -> dict[str, str]:
    """{linksN_abi.cpp: text}: the model's C ABI entry point (robodolphin/model_abi.h).

    A separate file, so the compiled-in models (generated/linksN: the .hpp and
    .cpp that emit_model writes) are unchanged: robodolphin.models compiles it
    beside them into a model library built at run time.
    """
    ns = f"links{n_links}"
    text = f"""{_banner(n_links, out_rel)}// The C ABI table of this model, for a model library loaded by the core.
#include "robodolphin/model_abi.h"
#include "{ns}.hpp"

namespace {{

namespace g = robodolphin::generated::{ns};

const rd_model_abi kTable = {{
    RD_MODEL_ABI_VERSION, static_cast<int>(sizeof(rd_model_abi)),
    g::kLinks, g::kCoords, g::kParams, g::kLoads, g::kPoints,
    g::kDefinitionSha256, g::kParamNames, g::kLoadNames, g::kPointNames,
    &g::mass_matrix, &g::forcing, &g::forcing_velocity, &g::positions, &g::velocities,
    &g::kinematics_sc, &g::mass_forcing_sc, &g::added_mass, &g::added_mass_sc,
}};

}}  // namespace

extern "C" __attribute__((visibility("default"))) const rd_model_abi* RD_MODEL_ENTRY(void) {{ return &kTable; }}
"""
    return {f"{ns}_abi.cpp": text}


def write_model(n_links: int, out_dir, out_rel: str | None = None):
    """Derive, emit and write one model; update the manifest beside it."""
    out = pathlib.Path(out_dir)
    if out_rel is None:
        out_rel = str(out_dir)
    model = derive(n_links)
    files, stats = emit_model(model, out_rel)
    out.mkdir(parents=True, exist_ok=True)
    for name, text in files.items():
        (out / name).write_text(text)
    manifest = {
        "links": n_links,
        "generator": f"{GENERATOR} --links {n_links} --out {out_rel}",
        "sympy": sp.__version__,
        "model_definition_sha256": definition_hash(n_links),
        "operations_after_cse": stats,
        "files": {
            name: hashlib.sha256(text.encode()).hexdigest() for name, text in sorted(files.items())
        },
    }
    (out / "manifest.json").write_text(json.dumps(manifest, indent=2, sort_keys=True) + "\n")
    return manifest
