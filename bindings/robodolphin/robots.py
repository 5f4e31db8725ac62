"""N-link robots: the ``--like paper`` rule and the commented configuration file (``robodolphin init``).

The rule (``like_paper``), for N = 2..12 links, keeps the paper robot's head,
its total length (0.68 m) and its total mass (7.8835 kg):

* N >= 3: link 1 is the paper's head and link N the paper's fluke, unchanged.
  The paper's tail (links 2..3: two equal segments, 0.20 m and 0.169 kg in
  all) is cut into N - 2 equal segments.  Each is the paper's tail segment
  scaled by s = 2 / (N - 2) along the body: length, mass and plate area
  scale with s, the inertia with s^3 (I ~ m L^2, the paper's shape kept),
  c = h = 0.5 and C_N = 1.28 stay.  N = 4 is the paper's robot exactly.
* N = 2: the tail and the fluke are one rigid link (0.32 m, 0.6535 kg): its
  mass centre and inertia are those of the pieces (parallel axes), its
  hydrodynamic centre is the fluke's quarter chord (the fluke force acts
  there) and its area and C_N are the fluke's.  The tail's plate drag is
  lost: in the model the last link carries only the fluke force.

``like_robot`` applies the same rule to a configuration's own robot (its head,
fluke, total length and mass kept; ``links-study --config``).  Everything else
(hydrodynamics, body wave, gait fit, integration) is the given configuration's
(the paper preset by default).  ``toml_text``
writes a complete configuration with every per-link value on its own line and
its unit in a comment; the file loads with ``--config`` unchanged.
"""

from __future__ import annotations

import math
import os
from typing import Any

from . import body as _body
from . import config as _config
from . import spatial as _spatial
from . import schema
from .derive.definition import MAX_LINKS, MIN_LINKS
from .writers import atomic_open

LIKES = ("paper",)

# The body's per-link keys (the fields of the C++ RobotParams), in the schema's order.
_BODY = tuple(k.key for k in schema.KEYS.values() if k.core == "body")
BODY_KEYS = _BODY


def check_links(links: Any) -> int:
    """``links`` as an int in [2, 12]; ConfigError naming ``--links`` otherwise."""
    if isinstance(links, bool) or not isinstance(links, int) or not MIN_LINKS <= links <= MAX_LINKS:
        raise _config.ConfigError(f"--links must be an integer in [{MIN_LINKS}, {MAX_LINKS}], got {links!r}")
    return links


def _pieces(cfg: dict) -> tuple[dict, list[dict], dict, list[float]]:
    """A robot as (head, tail segments, fluke, the tail's C_N), each piece a dict of its per-link values."""
    r, cn = cfg["robot"], cfg["hydro"]["C_N"]
    links = len(r["mass"])
    cn = [float(cn)] * links if isinstance(cn, (int, float)) else list(cn)
    pieces = [{k: r[k][i] for k in _BODY} for i in range(links)]
    return pieces[0], pieces[1:-1], pieces[-1], [cn[0], *cn[1:-1], cn[-1]]


def _paper_pieces() -> tuple[dict, list[dict], dict, list[float]]:
    """The paper robot as (head, tail segments, fluke, C_N per link)."""
    return _pieces(_config.default_config())


def like_paper(links: int) -> dict[str, list[float]]:
    """The ``[robot]`` arrays and ``hydro.C_N`` of the N-link robot like the paper's.

    The paper's head, fluke, total length (0.68 m) and total mass (7.8835 kg) are kept and its
    0.20 m tail is cut into N - 2 equal segments, each a scaled copy of the paper's (length, mass
    and area scale with the segment, the inertia with its cube); N = 2 joins tail and fluke into
    one rigid link.

    Args:
        links: The number of links, 2 to 12.

    Returns:
        The per-link lists by key (``length``, ``mass``, ``inertia``, ..., ``C_N``).
    """
    return _like(*_paper_pieces(), check_links(links))


def like_robot(cfg: dict, links: int) -> dict[str, list[float]]:
    """The ``[robot]`` arrays and ``hydro.C_N`` of the N-link robot like ``cfg``'s own (``links-study --config``).

    The same rule as ``like_paper`` on the configuration's robot: its head and fluke kept, its tail (links
    2..N'-1, unequal segments allowed) cut into N - 2 equal segments of the same total length, mass and
    plate area; each segment's inertia is k m L^2 with the tail's k = sum I_i / sum m_i L_i^2 (a tail of
    equal segments: the paper rule's scaled copy), its mass and hydrodynamic centres the tail's
    mass- and area-weighted means, its C_N the tail's length-weighted mean.  Total length and mass are
    kept.

    Args:
        cfg: The configuration whose robot is the model.
        links: The number of links, 2 to 12.

    Returns:
        The per-link lists by key.

    Raises:
        ConfigError: ``links`` is out of range, or the robot has no tail to cut (2 links) and N > 2.
    """
    n = check_links(links)
    head, tail, fluke, cn = _pieces(cfg)
    if not tail and n > 2:
        raise _config.ConfigError(f"links-study --config: the configuration's robot has 2 links (no tail segment to "
                                  f"cut into the {n}-link chain's {n - 2}); give a robot of at least 3 links")
    return _like(head, tail, fluke, cn, n)


def _like(head: dict, tail: list[dict], fluke: dict, cn: list[float], n: int) -> dict[str, list[float]]:
    """The rule of ``like_paper``/``like_robot`` on given pieces (C_N per link of the model robot)."""
    cn_head, cn_tail, cn_fluke = cn[0], cn[1:-1], cn[-1]
    if n >= 3 and all(t == tail[0] for t in tail) and len(set(cn_tail)) == 1:
        seg = tail[0]  # equal segments (the paper's): each new one a scaled copy
        s = len(tail) / (n - 2)
        part = dict(seg, mass=seg["mass"] * s, length=seg["length"] * s, area=seg["area"] * s,
                    inertia=seg["inertia"] * s ** 3)
        chain = [head] + [part] * (n - 2) + [fluke]
        c_n = [cn_head] + [cn_tail[0]] * (n - 2) + [cn_fluke]
    elif n >= 3:
        m, length, area = (sum(t[k] for t in tail) for k in ("mass", "length", "area"))
        k_shape = sum(t["inertia"] for t in tail) / sum(t["mass"] * t["length"] ** 2 for t in tail)
        ms, ls = m / (n - 2), length / (n - 2)
        part = {"mass": ms, "length": ls, "area": area / (n - 2), "inertia": k_shape * ms * ls ** 2,
                "mass_centre": sum(t["mass"] * t["mass_centre"] for t in tail) / m,
                "hydro_centre": sum(t["area"] * t["hydro_centre"] for t in tail) / area}
        chain = [head] + [part] * (n - 2) + [fluke]
        c_n = [cn_head] + [sum(t["length"] * c for t, c in zip(tail, cn_tail)) / length] * (n - 2) + [cn_fluke]
    else:
        # One rigid link from J1: the tail segments, then the fluke.
        pieces, x0, xs = tail + [fluke], 0.0, []
        for p in pieces:
            xs.append(x0 + p["mass_centre"] * p["length"])
            x0 += p["length"]
        m = sum(p["mass"] for p in pieces)
        g = sum(p["mass"] * x for p, x in zip(pieces, xs)) / m
        inertia = sum(p["inertia"] + p["mass"] * (x - g) ** 2 for p, x in zip(pieces, xs))
        h = (x0 - fluke["length"] + fluke["hydro_centre"] * fluke["length"]) / x0
        chain = [head, {"mass": m, "length": x0, "inertia": inertia, "area": fluke["area"],
                        "mass_centre": g / x0, "hydro_centre": h}]
        c_n = [cn_head, cn_fluke]
    out = {k: [float(p[k]) for p in chain] for k in _BODY}
    out["C_N"] = [float(v) for v in c_n]
    return out


def config_like(cfg: dict | None, links: int, like: str = "paper", axes=None) -> dict:
    """A configuration with an N-link robot made by a rule (what ``robodolphin init`` writes).

    Args:
        cfg: The configuration whose other sections are kept (hydro, wave, gait, sim, and every other
            key of hydro but C_N); default the paper preset.  Its ``[robot]`` is replaced: with
            ``like="paper"`` by the paper robot's N-link chain, whatever robot ``cfg`` holds.
        links: The number of links, 2 to 12.
        like: The rule: ``paper`` (the paper's head, fluke, length and mass; ``like_paper``) or
            ``robot`` (``cfg``'s own head, fluke, total length and mass; ``like_robot``).
        axes: The joint axes of a spatial robot (``"pitch,yaw,pitch"`` or a list, one per joint from
            the head, docs/model.md §15); None: the planar chain.

    Returns:
        A new configuration: ``cfg``'s sections with its ``[robot]`` (and the per-link ``hydro.C_N``)
        replaced by the rule's N-link robot, with ``robot.joint_axes`` set to ``axes`` (or []).

    Raises:
        ConfigError: ``links`` or ``like`` is out of range.
    """
    if like not in (*LIKES, "robot"):
        raise _config.ConfigError(f"--like must be one of {', '.join(LIKES)}, got {like!r}")
    out = _config.default_config() if cfg is None else {k: dict(v) for k, v in cfg.items()}
    values = like_paper(links) if like == "paper" else like_robot(out, links)
    for k in _BODY:
        out["robot"][k] = values[k]
    out["hydro"]["C_N"] = values["C_N"]
    out["robot"]["height"] = _body.link_heights(out)  # the given heights when they fit N, else the rule
    out["robot"]["joint_axes"] = [] if axes is None else list(check_axes(axes, links))
    _config.validate(out)
    return out


def check_axes(axes: Any, links: int) -> tuple[str, ...]:
    """``--axes`` as one axis per joint, in order from the head.

    Args:
        axes: ``"pitch,yaw,pitch"`` or a list of axis names (pitch, yaw, roll).
        links: The chain's number of links (one axis per joint: ``links - 1``).

    Returns:
        The axes, one per joint.

    Raises:
        ConfigError: naming ``--axes`` and the valid choices.
    """
    names = [a.strip() for a in axes.split(",")] if isinstance(axes, str) else list(axes)
    if len(names) != links - 1 or any(a not in _spatial.AXES for a in names):
        raise _config.ConfigError(f"--axes must name one joint axis ({', '.join(_spatial.AXES)}) per joint, "
                                  f"{links - 1} for {links} links, in order from the head, got {axes!r}")
    return tuple(names)


def role(i: int, n: int) -> str:
    """What a link of a chain is.

    Args:
        i: The link, 1-based.
        n: The number of links.

    Returns:
        ``head``, ``tail segment k of n-2``, ``fluke``, or ``tail and fluke (one link)`` when n = 2.
    """
    if i == 1:
        return "head"
    if i == n:
        return "fluke" if n > 2 else "tail and fluke (one link)"
    return f"tail segment {i - 1} of {n - 2}"


def _num(x: Any) -> str:
    if isinstance(x, bool):
        return "true" if x else "false"
    if isinstance(x, int):
        return str(x)
    if isinstance(x, float):
        if not math.isfinite(x):
            raise ValueError(f"cannot write {x!r} to TOML")
        return repr(float(f"{x:.12g}"))
    if isinstance(x, str):
        return '"' + x.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(x, (list, tuple)):
        return "[" + ", ".join(_num(v) for v in x) + "]"
    raise ValueError(f"cannot write {x!r} to TOML")


def _comment(key: schema.Key) -> str:
    """A key's comment: its doc, unit and valid range (robodolphin.schema)."""
    unit = "" if key.unit == "1" else f", {key.unit}"
    valid = key.range_text()
    if valid == "finite" or key.kind == schema.FLAG or (
            key.kind == schema.CHOICE and all(f'"{c}"' in key.doc for c in key.choices)):
        return f"{key.doc}{unit}"
    return f"{key.doc}{unit}; {valid}"


def _array(name: str, values, key: schema.Key) -> list[str]:
    n = len(values)
    symbol = key.symbol or key.key
    unit = "dimensionless" if key.unit == "1" else key.unit
    lines = [f"{name} = [  # {symbol}, {unit}: {key.doc}; {key.range_text()}"]
    for i, v in enumerate(values, start=1):
        item = f"  {_num(v)},"
        lines.append(f"{item:<24}  # link {i}, {role(i, n)}: {unit}")
    lines.append("]")
    return lines


def toml_text(cfg: dict, title: str) -> str:
    """A complete configuration as commented TOML (it loads back to the same values, to 12 digits).

    Every key has its doc, unit and valid range in a comment (robodolphin.schema); every per-link
    value is on its own line.

    Args:
        cfg: The configuration.
        title: The file's first comment line.

    Returns:
        The TOML text.
    """
    r = cfg["robot"]
    n = len(r["mass"])
    total_l, total_m = sum(r["length"]), sum(r["mass"])
    lines = [
        f"# robodolphin configuration: {title}.",
        f"# {n} links, total length {total_l:.6g} m, total mass {total_m:.6g} kg. Arrays run over the links:",
        "# [head, tail segments..., fluke]; every per-link value has its unit in a comment.",
        "# Run it with `robodolphin simulate --config FILE` (or sweep, report, ...); a link count the",
        "# package has no compiled-in model for is derived and compiled on first use and cached",
        "# (`robodolphin models list`). `robodolphin keys` lists every key; docs/model.md has the model.",
    ]
    spatial = bool(_spatial.joint_axes(cfg))
    for section, table in cfg.items():
        body = []
        for k, v in table.items():
            key = schema.KEYS[f"{section}.{k}"]
            if not spatial and (key.spatial or (key.identity_neutral and not any(v))):
                continue  # a planar robot's file: no spatial keys that say nothing
            if key.name == "robot.height":
                v = _body.link_heights(cfg)
            if key.kind == schema.PER_LINK and isinstance(v, (list, tuple)) and v:
                body += _array(k, v, key)
                continue
            item = f"{k} = {_num(v)}"
            body.append(f"{item:<24}  # {_comment(key)}")
        if body:
            lines += ["", f"[{section}]  # {schema.section_doc(section)}", *body]
    return "\n".join(lines) + "\n"


def rule_text(links: int) -> str:
    """One line on how the ``--like paper`` robot of ``links`` links was made."""
    if links == 2:
        return "the paper robot's head, then its tail and fluke as one rigid link (robodolphin.robots)"
    if links == 4:
        return "the paper robot itself (Shen et al. 2012, Table 1)"
    return (f"the paper robot's head and fluke, its 0.20 m tail cut into {links - 2} equal segments "
            "(robodolphin.robots)")


def write(path: str | os.PathLike, links: int, like: str = "paper", *, cfg: dict | None = None,
          force: bool = False, axes=None) -> dict:
    """Write the N-link configuration as commented TOML (``robodolphin init``).

    Args:
        path: The file to write.
        links: The number of links, 2 to 12.
        like: The rule (``paper``).
        cfg: The configuration whose other sections are kept; default the paper preset.
        force: Overwrite an existing file.
        axes: The joint axes of a spatial robot (``--axes``), one per joint; None: planar.

    Returns:
        The configuration as it loads back from the file.

    Raises:
        ConfigError: Bad ``links``/``like``, or ``path`` exists and ``force`` is not given.
    """
    path = os.fspath(path)
    if os.path.exists(path) and not force:
        raise _config.ConfigError(f"--out {path} exists; pass --force to overwrite it")
    c = config_like(cfg, links, like, axes)
    kind = f"a spatial {links}-link robot (joints {','.join(c['robot']['joint_axes'])})" if axes else f"a {links}-link robot"
    text = toml_text(c, f"{kind} like the paper's: {rule_text(links)}")
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    with atomic_open(path) as fh:
        fh.write(text)
    return _config.load_config(path)
