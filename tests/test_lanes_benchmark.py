"""benchmarks/lanes/template_links.py (the SIMD-lanes measurement, docs/measured.md) still rewrites
the emitted planar kernels term for term: the benchmark measures the emitted code, not a copy."""

import importlib.util
import re
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent


def _template_links():
    spec = importlib.util.spec_from_file_location("template_links", REPO / "benchmarks" / "lanes" / "template_links.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_the_emitted_kernels_become_lane_templates_term_for_term():
    tl = _template_links()
    src = (REPO / "generated" / "links4" / "links4.cpp").read_text()
    for name in tl.FUNCS:
        out = tl.body(src, name)
        assert out.startswith("template <class T>\ninline void " + name + "(")
        assert "const double* __restrict p" in out and not re.search(r"\bdouble\b(?!\* __restrict p)", out)
        original = re.search(r"^void " + name + r"\(.*?\) noexcept \{\n(.*?)^\}\n", src, re.S | re.M).group(1)
        # every assignment of the emitted body is there, right-hand side unchanged (a broadcast
        # lane_<T>(...) around parameter-only entries, one sincos_ call per sin/cos pair)
        rhs_of = lambda text: [m.group(1) for m in re.finditer(r"^\s*(?:const \w+ )?[\w\[\]]+ (?:=|\+=) (.*);$", text, re.M)]
        emitted = [r for r in rhs_of(original) if not r.startswith("std::")]
        templated = [re.sub(r"^lane_<T>\((.*)\)$", r"\1", r) for r in rhs_of(out)]
        assert templated == [("T{}" if r == "0" else r) for r in emitted]
        assert original.count("std::sin(") == original.count("std::cos(") == out.count("sincos_(")
    assert tl.body(src, "kinematics_sc").count("sincos_(") == 4  # the chain's 4 absolute angles
