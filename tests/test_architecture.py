"""The package's layout: one concept per module, imports that run one way, a model document of its own.

The import graph is read from the source with ``ast`` (nothing is imported, so
no import side effects): every ``import`` and ``from ... import`` anywhere in a
module, at module level or inside a function, is an edge to the module it
names (``from pkg import name`` is an edge to ``pkg.name`` when that is a
module, else to ``pkg``).
"""

from __future__ import annotations

import ast
import shutil
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
PACKAGE = REPO / "bindings" / "robodolphin"
# derive/ is installed as robodolphin.derive (CMakeLists.txt).
SOURCES = {"robodolphin": PACKAGE, "robodolphin.derive": REPO / "derive"}
MAX_LINES = 500


def modules() -> dict[str, Path]:
    out = {}
    for prefix, root in SOURCES.items():
        for path in sorted(root.rglob("*.py")):
            rel = path.relative_to(root).with_suffix("").parts
            if rel[-1] == "__init__":
                rel = rel[:-1]
            out[".".join((prefix, *rel))] = path
    return out


def is_package(name: str, mods: dict[str, Path]) -> bool:
    return mods[name].name == "__init__.py"


def imports_of(name: str, mods: dict[str, Path]) -> set[str]:
    tree = ast.parse(mods[name].read_text())
    package = name if is_package(name, mods) else name.rpartition(".")[0]
    known = set(mods) | {"robodolphin._core"}
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.split(".")[0] == "robodolphin":
                    out.add(alias.name)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                parts = package.split(".")
                base = ".".join(parts[: len(parts) - node.level + 1])
                if node.module:
                    base = f"{base}.{node.module}"
            else:
                base = node.module or ""
            if base.split(".")[0] != "robodolphin":
                continue
            for alias in node.names:
                sub = f"{base}.{alias.name}"
                out.add(sub if sub in known else base)
    out.discard(name)
    return out


def graph() -> dict[str, set[str]]:
    mods = modules()
    return {m: imports_of(m, mods) for m in mods}


def find_cycle(g: dict[str, set[str]]) -> list[str] | None:
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(n):
        state[n] = 1
        stack.append(n)
        for m in sorted(g.get(n, ())):
            if state.get(m) == 1:
                return stack[stack.index(m):] + [m]
            if state.get(m) is None:
                found = visit(m)
                if found:
                    return found
        stack.pop()
        state[n] = 2
        return None

    for n in sorted(g):
        if state.get(n) is None:
            found = visit(n)
            if found:
                return found
    return None


def test_the_cycle_finder_finds_a_cycle():
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": set()}) is None


def test_no_import_circle_in_the_package():
    g = graph()
    assert "robodolphin.sweep" in g and "robodolphin.cli" in g, sorted(g)
    assert find_cycle(g) is None, " -> ".join(find_cycle(g))


def test_the_edges_the_layout_promises():
    g = graph()
    # Backends receive an evaluator: they import nothing of the package.
    for name in ("robodolphin.backends.threads", "robodolphin.backends.dask"):
        assert g[name] == set(), (name, g[name])
    # The gait package is pure NumPy/SciPy: nothing of it reaches outside it.
    for name, deps in g.items():
        if name == "robodolphin.gait" or name.startswith("robodolphin.gait."):
            assert all(d.startswith("robodolphin.gait") for d in deps), (name, deps)
    # The configuration schema is read by everything and reads only the core (and its keys declared as data,
    # robodolphin.schema_keys, which reads nothing).
    assert g["robodolphin.schema"] == {"robodolphin._core", "robodolphin.schema_keys"}, g["robodolphin.schema"]
    assert g["robodolphin.schema_keys"] == set()
    # Only the command line (and `python -m robodolphin`) imports the command line.
    for name, deps in g.items():
        if not name.startswith("robodolphin.cli") and name != "robodolphin.__main__":
            assert not any(d.startswith("robodolphin.cli") for d in deps), (name, deps)
    assert "robodolphin.study" in g["robodolphin.report"]
    # One configuration reader: nothing but config imports tomllib.
    for name, path in modules().items():
        if name != "robodolphin.config":
            assert "tomllib" not in path.read_text(), name


# The sweep's steps, in order (docs/architecture.md): each imports no step after it, and the vocabularies
# every step speaks (keys, columns, the configuration) import no step at all.
SWEEP_STEPS = ("vary", "request", "plan", "evaluate", "store", "export")
VOCABULARIES = ("keys", "point", "canonical", "config")


def test_the_sweep_runs_one_way():
    g = graph()
    steps = [f"robodolphin.{s}" for s in SWEEP_STEPS]
    for i, name in enumerate(steps):
        later = set(steps[i + 1:]) | {"robodolphin.sweep"}
        assert not g[name] & later, (name, sorted(g[name] & later))
    for name in (f"robodolphin.{v}" for v in VOCABULARIES):
        assert not g[name] & (set(steps) | {"robodolphin.sweep"}), (name, sorted(g[name] & set(steps)))
    # The driver calls the steps; the backends receive an evaluator (above) and the report's sections
    # run behind a driver of their own.
    assert set(steps) <= g["robodolphin.sweep"]
    assert "robodolphin.report_sections" in g["robodolphin.report"]
    assert "robodolphin.report" not in g["robodolphin.report_sections"]


def test_each_module_is_small():
    sizes = {name: len(path.read_text().splitlines()) for name, path in modules().items()}
    big = {n: s for n, s in sizes.items() if s > MAX_LINES}
    assert not big, big


# The C++ core and the bindings, one concern per file (docs/design/core.md §1); generated/ excepted.
CPP_ROOTS = (REPO / "cpp", REPO / "bindings")


def test_each_cpp_file_is_small():
    files = [p for root in CPP_ROOTS for ext in ("*.cpp", "*.hpp", "*.h") for p in root.rglob(ext)]
    assert len(files) > 30 and all("generated" not in p.parts for p in files)
    big = {str(p.relative_to(REPO)): n for p in files if (n := len(p.read_text().splitlines())) > MAX_LINES}
    assert not big, big


def test_the_integrator_registry_is_the_one_list_of_integrators():
    """Every registered integrator runs from Python with its abilities; the configuration accepts
    exactly the registered names; the steady solver exactly the ones with the steady ability."""
    import math

    import robodolphin as rd
    from robodolphin import _core, config

    infos = _core.integrators()
    names = [i.name for i in infos]
    assert names[0] == "dopri5" and len(set(names)) == len(names) >= 5
    assert config.INTEGRATORS == tuple(names)
    cfg = rd.load_config()
    robot = rd.config_robot(cfg)
    gait = rd.config.core_gait(rd.config.gait(cfg))
    fine = _core.simulate(robot, gait, periods=2, samples_per_period=4000, integrator="cvode", rtol=1e-10,
                          atol=1e-12, record=False)
    for info in infos:
        assert isinstance(info.dense_output, bool) and isinstance(info.steady, bool) and info.summary
        assert rd.load_config(overrides=[f'sim.integrator="{info.name}"'])["sim"]["integrator"] == info.name
        r = rd.simulate(cfg, robot=robot, integrator=info.name, periods=2, samples_per_period=100)
        assert abs(r.summary["mean_speed"] - fine.mean_speed) < 2e-3 * abs(fine.mean_speed), info.name
        if info.dense_output:  # the last period's figures from the interpolant: no samples needed
            d = _core.simulate(robot, gait, periods=2, samples_per_period=1, record=False, integrator=info.name)
            assert d.torque_amplitude == pytest.approx(fine.torque_amplitude, rel=2e-6), info.name  # 2e-7
        if info.steady:
            st = _core.steady_state(robot, gait, integrator=info.name, tol=1e-6, fallback_periods=5, max_newton=0)
            assert st.status in ("newton", "integration", "failed") and math.isfinite(st.residual)
        else:
            with pytest.raises(ValueError, match="the steady solver needs"):
                _core.steady_state(robot, gait, integrator=info.name)
    with pytest.raises(rd.ConfigError, match="sim.integrator must be one of " + ", ".join(f'"{n}"' for n in names)):
        rd.load_config(overrides=['sim.integrator="euler"'])
    with pytest.raises(ValueError, match="integrator must be " + ", ".join(f"'{n}'" for n in names[:-1])):
        _core.simulate(robot, gait, periods=1, integrator="euler")


def test_the_model_document_is_in_the_repository():
    doc = REPO / "docs" / "model.md"
    assert doc.is_file() and len(doc.read_text().splitlines()) > 100
    assert "docs/model.md" in (REPO / "README.md").read_text()


@pytest.mark.skipif(shutil.which("git") is None or not (REPO / ".git").exists(), reason="needs a git checkout")
def test_nothing_points_outside_the_repository_for_the_model():
    needle = "shared/" + "SPEC"
    out = subprocess.run(["git", "grep", "-n", needle, "--", ".", ":!tests/test_architecture.py"],
                         cwd=REPO, capture_output=True, text=True)
    assert out.returncode == 1 and out.stdout == "", out.stdout
