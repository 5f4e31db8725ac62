"""The configuration schema (robodolphin.schema) is the one declaration of every key: the Python
checks follow it, C++ and the gait library agree with it at every bound, and the preset, the
commented files, the key listing and the figures' labels are made from it."""

from __future__ import annotations

import json
import math
import re
import tomllib
from pathlib import Path

import pytest

import robodolphin as rd
from robodolphin import _core, cli, config, gait, robots, schema, style, vary
from robodolphin.gait import _checks
from robodolphin.gait.fluke import FLUKE_REFERENCES, PSI_SENSES, PSI_UNITS

REPO = Path(__file__).resolve().parents[1]
NUMERIC = [k for k in schema.KEYS.values() if k.numeric]


def bounds(key: schema.Key) -> list[tuple[str, float, float]]:
    """(which, just inside, just outside) for each finite bound of a key."""
    out = []
    if key.kind == schema.INTEGER:
        step = lambda x, d: int(x) + d  # noqa: E731
    else:
        step = lambda x, d: math.nextafter(x, d * math.inf)  # noqa: E731
    lo = int(key.lo) if key.kind == schema.INTEGER and math.isfinite(key.lo) else key.lo
    hi = int(key.hi) if key.kind == schema.INTEGER and math.isfinite(key.hi) else key.hi
    if math.isfinite(key.lo):
        out.append(("lo", step(lo, +1) if key.lo_open else lo, lo if key.lo_open else step(lo, -1)))
    if math.isfinite(key.hi):
        out.append(("hi", step(hi, -1) if key.hi_open else hi, hi if key.hi_open else step(hi, +1)))
    return out


def cases(keys):
    return [pytest.param(k, which, inside, outside, id=f"{k.name}-{which}")
            for k in keys for which, inside, outside in bounds(k)]


def test_every_key_is_declared_once_with_what_it_needs():
    assert list(schema.sections()) == ["robot", "hydro", "wave", "gait", "sim", "flippers", "actuator", "warnings"]
    assert len(schema.KEYS) == len({(k.section, k.key) for k in schema.KEYS.values()}) > 40
    for k in schema.KEYS.values():
        assert k.doc and k.unit and k.kind in schema.KINDS, k.name
        assert (k.kind in (schema.CHOICE, schema.JOINT_CHOICES)) == bool(k.choices), k.name
        if k.kind == schema.CHOICE:
            assert k.default in k.choices, k.name
        elif k.kind == schema.JOINT_CHOICES:
            assert all(v in k.choices for v in k.default), k.name
        elif k.numeric:
            values = k.default if isinstance(k.default, list) else [k.default]
            assert all(k.in_range(v) for v in values), k.name
    # The loads' keys are the core's ParamSpecs as they are.
    specs = {s.name: s for s in _core.parameter_specs()}
    assert {k.name for k in schema.KEYS.values() if k.core == "params"} == set(specs)
    for name, s in specs.items():
        k = schema.KEYS[name]
        assert (k.kind, k.unit, k.doc, k.lo, k.hi, k.lo_open, k.hi_open, k.broadcast, k.allow_empty, k.fourier,
                k.omit_at_default) == (s.kind, s.unit, s.doc, s.lo, s.hi, s.lo_open, s.hi_open, s.broadcast,
                                       s.allow_empty, s.fourier, s.omit_at_default), name
        assert s.default is None or k.default == s.default, name
    assert {k.name for k in schema.KEYS.values() if k.spatial} == {s.name for s in _core.spatial_parameter_specs()}
    assert schema.KEYS["sim.integrator"].choices == config.INTEGRATORS


def test_the_defaults_are_the_schemas_and_the_preset_file_agrees():
    assert rd.default_config() == schema.defaults() and rd.default_config() is not rd.default_config()
    with open(REPO / "configs" / "paper.toml", "rb") as fh:
        preset = tomllib.load(fh)
    for section, table in preset.items():
        for key, value in table.items():
            assert value == schema.get(f"{section}.{key}").default, f"{section}.{key}"
    assert rd.load_config(REPO / "configs" / "paper.toml") == rd.default_config()
    # C++'s own paper robot (its tests and benchmarks) is the same robot.
    body = _core.paper_robot_params()
    for k in schema.KEYS.values():
        if k.core == "body":
            assert list(getattr(body, k.key)) == k.default, k.name
    assert _core.paper_parameters()["hydro.C_N"] == schema.KEYS["hydro.C_N"].default


# --------------------------------------------------------------------------
# C++ checks the same ranges: every bound, from both sides
# --------------------------------------------------------------------------
def _per_link(old, value: float, n: int) -> list:
    """A per-link list with its last entry ``value`` (every entry, for a list left to its rule, [])."""
    if not isinstance(old, list):
        old = [old] * n
    return [*old[:-1], value] if old else [value] * n


def _core_check(key: schema.Key, value: float) -> None:
    """The C++ check of ``key`` = ``value`` (the last link's entry of a list), everything else at its default."""
    cfg = rd.default_config()
    n = len(cfg["robot"]["mass"])
    if key.core == "body":
        rp = _core.RobotParams()
        for k in schema.KEYS.values():
            if k.core == "body":
                setattr(rp, k.key, list(cfg["robot"][k.key]))
        setattr(rp, key.key, [*cfg["robot"][key.key][:-1], value])
        _core.validate_robot(rp, config.parameters(cfg))
    elif key.core == "params":
        ps = config.parameters(cfg)
        if key.kind == schema.PER_LINK:
            ps.set_list(key.name, _per_link(cfg[key.section][key.key], value, n))
            if key.broadcast:  # one number for every link, checked as such too
                ps2 = config.parameters(cfg)
                ps2.set_number(key.name, value)
                _core.check_parameters(ps2, n)
        elif key.kind == schema.LIST:
            ps.set_list(key.name, [value])
        elif key.kind == schema.PER_JOINT:  # an actuator's key: the last joint's entry, and one number for all
            ps.set_list(key.name, [key.default] * (n - 2) + [value])
            ps2 = config.parameters(cfg)
            ps2.set_number(key.name, value)
            _core.check_parameters(ps2, n)
        else:
            ps.set_number(key.name, value)
        _core.check_parameters(ps, n)
    else:
        opts = _core.SimOptions()
        if key.key == "rk4_steps_per_period":
            opts.integrator, opts.samples_per_period = "rk4", 1
        setattr(opts, key.key, value)
        _core.check_options(opts)


CORE_NUMERIC = [k for k in NUMERIC if k.core]


@pytest.mark.parametrize("key,which,inside,outside", cases(CORE_NUMERIC))
def test_the_core_accepts_each_bound_just_inside_and_refuses_it_just_outside(key, which, inside, outside):
    _core_check(key, inside)
    with pytest.raises(ValueError, match=key.key):
        _core_check(key, outside)


def test_the_core_checks_what_the_schema_says_it_checks():
    assert {k.core for k in schema.KEYS.values()} == set(schema.CORE_CHECKS)
    assert len(cases(CORE_NUMERIC)) >= 20
    for key in CORE_NUMERIC:
        if key.kind != schema.INTEGER:
            for bad in (math.nan, math.inf, -math.inf):
                with pytest.raises(ValueError, match=key.key):
                    _core_check(key, bad)
    for name in [*config.INTEGRATORS, "euler"]:
        opts = _core.SimOptions()
        opts.integrator, opts.samples_per_period = name, 1
        if name in config.INTEGRATORS:
            _core.check_options(opts)
        else:
            with pytest.raises(ValueError, match="integrator"):
                _core.check_options(opts)
    for k in schema.KEYS.values():
        if k.core == "params" and k.kind == schema.CHOICE:
            ps = config.parameters(rd.default_config())
            ps.set_choice(k.name, "nope")
            with pytest.raises(ValueError, match=k.name):
                _core.check_parameters(ps, 4)


# --------------------------------------------------------------------------
# the Python checks are the schema's (and the gait library agrees)
# --------------------------------------------------------------------------
def _with(key: schema.Key, value: float) -> dict:
    cfg = rd.default_config()
    n = len(cfg["robot"]["mass"])
    if key.kind == schema.PER_LINK:
        value = _per_link(cfg[key.section][key.key], value, n)
    elif key.kind == schema.LIST:
        value = [value]
    elif key.kind == schema.PER_JOINT:
        first = key.default if not isinstance(key.default, list) else key.default[0] if key.default else 1.0
        value = [first] * (n - 2) + [value]
        if key.key.startswith("lateral_"):  # only yaw and roll joints take their own sinusoid
            cfg["robot"]["joint_axes"] = ["yaw"] * (n - 1)
    if key.name == "gait.samples":  # the rule harmonics < samples / 2, kept out of the way
        cfg["gait"]["harmonics"] = 1
    if key.name == "gait.harmonics":
        cfg["gait"]["samples"] = 10_000
    cfg[key.section][key.key] = value
    return cfg


@pytest.mark.parametrize("key,which,inside,outside", cases(NUMERIC))
def test_the_configuration_accepts_each_bound_just_inside_and_refuses_it_just_outside(key, which, inside, outside):
    config.validate(_with(key, inside))
    with pytest.raises(rd.ConfigError, match=key.name.replace(".", r"\.") + r"(\[\d+\])? must be "
                       + key.range_text().replace("(", r"\(").replace("[", r"\[").replace(")", r"\)")
                       .replace("]", r"\]")):
        config.validate(_with(key, outside))


def test_the_conditions_on_several_keys_are_checked():
    for overrides, needle in ((["gait.harmonics=50"], "gait.harmonics must be < gait.samples / 2"),
                              (["wave.b0=-0.5"], "wave.b0 must be > -1/wave.L"),
                              (['sim.integrator="rk4"', "sim.rk4_steps_per_period=4001"], "a multiple of"),
                              (['sim.integrator="rk4"', "sim.periods=2.5"], "whole number")):
        with pytest.raises(rd.ConfigError, match=needle):
            rd.load_config(overrides=overrides)
    for name in ("gait.harmonics", "wave.b0", "sim.rk4_steps_per_period"):
        assert schema.KEYS[name].rule


@pytest.mark.parametrize("key,which,inside,outside", cases([k for k in NUMERIC if k.section == "wave"]))
def test_the_gait_library_checks_the_wave_as_the_schema_does(key, which, inside, outside):
    gait.WaveParams(**{key.key: inside})
    with pytest.raises(ValueError, match=key.name):
        gait.WaveParams(**{key.key: outside})


def test_the_gait_library_has_the_schemas_defaults_and_bounds():
    d = schema.defaults()
    assert gait.WaveParams().to_dict() == d["wave"]
    assert (gait.DEFAULT_SAMPLES, gait.DEFAULT_HARMONICS) == (d["gait"]["samples"], d["gait"]["harmonics"])
    assert list(gait.DEFAULT_ROBOT_LENGTHS) == d["robot"]["length"]
    samples, harmonics = schema.KEYS["gait.samples"], schema.KEYS["gait.harmonics"]
    assert (_checks.MIN_SAMPLES, _checks.MAX_SAMPLES, 1, _checks.MAX_HARMONICS) == (
        samples.lo, samples.hi, harmonics.lo, harmonics.hi)
    assert (FLUKE_REFERENCES, PSI_SENSES, PSI_UNITS) == tuple(
        schema.KEYS[f"gait.{k}"].choices for k in ("fluke_reference", "psi_sense", "psi_unit"))


# --------------------------------------------------------------------------
# what is made from it
# --------------------------------------------------------------------------
def test_robodolphin_keys_lists_every_key(capsys):
    assert cli.main(["keys", "--json"]) == 0
    listed = json.loads(capsys.readouterr().out)["keys"]
    assert [k["name"] for k in listed] == list(schema.KEYS)
    rho = next(k for k in listed if k["name"] == "hydro.rho")
    assert (rho["unit"], rho["default"], rho["range"]) == ("kg/m^3", 1000.0, "> 0")
    assert cli.main(["keys", "hydro.C_*"]) == 0
    text = capsys.readouterr().out
    assert "hydro.C_D1" in text and "hydro.rho" not in text and "normal-force" in text
    assert cli.main(["keys", "stall"]) == 0 and "hydro.alpha_stall_deg" in capsys.readouterr().out
    assert cli.main(["keys", "nothing_like_this"]) == 2
    assert "nothing matches" in capsys.readouterr().err
    for command in ("simulate", "sweep"):  # --help says where the keys are listed
        with pytest.raises(SystemExit):
            cli.build_parser().parse_args([command, "--help"])
        assert "`robodolphin keys` lists every key" in " ".join(capsys.readouterr().out.split())


def test_init_comments_every_key_with_its_doc_unit_and_range(tmp_path):
    text = robots.toml_text(rd.default_config(), "test")
    lines, section = {}, None
    for line in text.splitlines():
        if line.startswith("["):
            section = line[1:].split("]")[0]
        elif " = " in line and not line.startswith(" "):
            lines[f"{section}.{line.split(' = ')[0]}"] = line
    # a planar robot's file: every key but the spatial ones that say nothing
    planar = [k for k in schema.KEYS.values() if not (k.spatial or (k.identity_neutral and not any(k.default)))]
    assert list(lines) == [k.name for k in planar]
    for k in planar:
        assert k.doc in lines[k.name], (k.name, lines[k.name])
        if k.unit != "1":
            assert k.unit in lines[k.name], (k.name, lines[k.name])
    path = tmp_path / "c.toml"
    path.write_text(text)
    assert rd.load_config(path) == rd.default_config()


def test_labels_and_units_of_varied_keys_are_the_schemas():
    for k in NUMERIC:
        name, unit = vary.describe(k.name)
        assert unit == k.unit == vary.unit(k.name) and name == k.figure_label, k.name
        assert style.key_label(k.name).startswith(k.figure_label)
    assert vary.describe("robot.mass[3]") == ("mass of link 4", "kg")
    assert style.key_label("robot.inertia[0]") == "moment of inertia of link 1 (kg m\u00b2)"


def _model_tables() -> list[tuple[str, list[str], list[str]]]:
    """(section heading, header cells, row cells) of every docs/model.md table whose first column is keys."""
    out, heading, header = [], "", None
    for line in (REPO / "docs" / "model.md").read_text().splitlines():
        if line.startswith("#"):
            heading, header = line, None
        elif line.startswith("|"):
            cells = [c.strip() for c in line.strip("|").split("|")]
            if header is None:
                header = cells
            elif not set(line) <= set("|-: ") and header[0].startswith("key"):
                out.append((heading, header, cells))
        else:
            header = None
    return out


def _literal(text: str):
    text = text.replace("`", "").replace("−", "-")
    for pattern in (r"\[[^\]]*\]", r'"[^"]*"', r"\btrue\b|\bfalse\b", r"-?\d+(?:\.\d+)?(?:e-?\d+)?"):
        m = re.search(pattern, text)
        if m:
            return json.loads(m[0])
    return None


def test_the_model_documents_tables_agree_with_the_schema():
    """docs/model.md's tables of keys (§5 loads, §7.1 wave, §9 defaults) give each key's schema unit,
    default and valid range."""
    section_of = {"## 5.": "hydro", "### 7.1": "wave", "### 9.1": "robot", "### 9.2": "sim"}
    seen = set()
    for heading, header, cells in _model_tables():
        section = next((s for h, s in section_of.items() if heading.startswith(h)), None)
        if section is None:  # another section's table (the spatial chains' keys, §15)
            continue
        names = [n.split("] ")[-1] for n in re.findall(r"`([^`]+)`", cells[0])]
        for name in names:
            full = name if "." in name else f"{'hydro' if name == 'C_N' and '[hydro]' in cells[0] else section}.{name}"
            key = schema.get(full)
            seen.add(key.name)
            col = dict(zip(header, cells))
            if "head" in col:  # §9.1: one column per link
                values = [_literal(col[c]) for c in ("head", "2", "3", "fluke")]
                assert values == key.default, (key.name, values)
            elif _literal(col["default"]) is not None and "Table 1" not in col["default"]:
                assert _literal(col["default"]) == key.default, (key.name, col["default"])
            valid = (col.get("valid range") or col.get("valid")).replace("≥", ">=").replace("≤", "<=").replace("−", "-")
            if key.kind == schema.FLAG:
                assert "true" in valid and "false" in valid, key.name
            elif key.kind == schema.CHOICE:
                assert all(f'"{c}"' in valid for c in key.choices), (key.name, valid)
            elif not key.rule or key.range_text() != "finite":
                want = key.range_text().removeprefix("an integer ").removeprefix("in ")
                assert want in valid, (key.name, want, valid)
            if "unit" in col:
                unit = col["unit"].replace("²", "^2").replace("³", "^3").replace("–", "1")
                assert unit == key.unit, (key.name, unit)
    every = {k.name for k in schema.KEYS.values() if k.section in ("robot", "hydro", "wave", "sim")
             and not k.spatial and not k.identity_neutral}
    assert every <= seen, sorted(every - seen)
