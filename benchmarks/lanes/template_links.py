#!/usr/bin/env python
"""Rewrite the emitted planar kinematics_sc and mass_forcing_sc (generated/linksN/linksN.cpp) as
templates on the lane type T, for the lanes micro-benchmark (benchmarks/lanes/README.md).

    python template_links.py ../../generated/links4/links4.cpp out.hpp

Text-only: every local becomes `auto` (a lane value where it depends on the state, a double where it
depends on the parameters only, so the parameters' products stay scalar and are hoisted), the state
pointers become T, the parameters stay double, and each sin/cos pair of the chain's angles becomes one
call of rd_lanes::sincos_(phi, s, c), which the benchmark defines per lane type.  The arithmetic is
the emitted code's, term for term: a lane's numbers are the scalar code's when both are compiled
without FMA contraction (the benchmark checks that bit for bit).
"""

import re
import sys

FUNCS = ("kinematics_sc", "mass_forcing_sc")


def body(src: str, name: str) -> str:
    m = re.search(r"^void " + name + r"\((.*?)\) noexcept \{\n(.*?)^\}\n", src, re.S | re.M)
    if not m:
        raise SystemExit(f"no function {name} in the emitted code")
    args, text = m.group(1), m.group(2)
    args = re.sub(r"\bdouble\* (?!p\b)", "T* ", args)
    args = args.replace("const double* p", "const double* __restrict p")
    # sin/cos pairs of one angle -> one sincos_ call
    text = re.sub(r"const double (s\d+) = std::sin\((\w+)\);\n\s*const double (c\d+_) = std::cos\(\2\);",
                  r"T \1, \3; sincos_(\2, \1, \3);", text)
    if "std::sin" in text or "std::cos" in text:
        raise SystemExit(f"{name}: an unpaired sin/cos the rewrite does not know")
    text = re.sub(r"\bconst double\b", "const auto", text)
    text = re.sub(r"\bdouble phi\b", "T phi", text)
    text = re.sub(r"(\w+\[\d+\]) = 0;", r"\1 = T{};", text)
    # an output entry that depends on the parameters only: broadcast to the lanes
    text = re.sub(r"^(\s*[A-Za-z]\w*\[\d+\]) = (?!T\{\})(.*);$", r"\1 = lane_<T>(\2);", text, flags=re.M)
    if re.search(r"\bdouble\b", text):
        raise SystemExit(f"{name}: a double left in the body")
    return f"template <class T>\ninline void {name}({args}) noexcept {{\n{text}}}\n"


def main() -> int:
    src_path, out_path = sys.argv[1], sys.argv[2]
    src = open(src_path).read()
    n = re.search(r"namespace robodolphin::generated::(links\d+)", src).group(1)
    out = ["// Written by benchmarks/lanes/template_links.py from " + src_path + ": do not edit.",
           "#pragma once", "", f"namespace rd_lanes::{n} {{", "",
           "// A value broadcast to the lanes of T (exact: a copy).",
           "template <class T, class S>",
           "inline T lane_(S x) noexcept {",
           "  if constexpr (sizeof(S) == sizeof(T)) { return x; }",
           "  else { T v; for (unsigned l = 0; l < sizeof(T) / sizeof(double); ++l) v[l] = x; return v; }",
           "}", ""]
    for f in FUNCS:
        out.append(body(src, f))
    out.append(f"}}  // namespace rd_lanes::{n}\n")
    open(out_path, "w").write("\n".join(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
