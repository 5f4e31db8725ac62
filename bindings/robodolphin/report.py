"""``robodolphin report``: the paper's study end to end (docs/model.md, "Speed optimization").

The report is a list of sections (``SECTIONS``), each a function with its own figures and tables
(``robodolphin.report_sections``): the baseline gait, the k_s = 1 and k_s = 0.5 pi / b maps with
their refined optima, the torques over a period, the k_s study, the sensitivity table, and beyond the
paper the links study (link counts without a compiled-in model are built on first use, and skipped
with a note when this machine has no C++ compiler), the whole-gait study, added mass, and the
readings of the paper (``robodolphin.reconcile``, under ``reconcile/``).  A small driver (``run``)
runs the sections asked for (``--sections``; a section's inputs from others are run too), times each,
and writes ``report.json`` and ``report.md`` from their parts.  Sweeps are stored under the output
directory and resume when the command is rerun.
"""

from __future__ import annotations

import math
import os
import time
from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np

from . import config as _config
from . import figures
from . import point
from . import report_sections as S
from . import style
from . import study
from .gait.export import gait_summary
from .progress import phase
from .provenance import provenance
from .writers import atomic_open, fixed, write_json

GRIDS = {
    # (k_amp count for k_s = 1, psi count, k_amp count for ks_max, ks values, ks k-count, ks psi count)
    "quick": (3, 5, 3, 2, 3, 4),
    "default": (11, 46, 17, 6, 6, 19),
    "full": (21, 181, 33, 8, 9, 37),
}
# Link counts of the links study: quick needs only the compiled-in models.
LINKS = {"quick": (2, 3, 4), "default": tuple(range(2, 9)), "full": tuple(range(2, 13))}


@dataclass(frozen=True)
class Section:
    """One section of the report.

    Attributes:
        name: Its name (``report --sections``, its entry in ``timing_s``).
        title: What it is, in the run-time line.
        run: ``run(ctx)``: computes, draws its figures (``ctx.save``), leaves what later sections use in
            ``ctx.data[name]`` and returns its part of report.json.
        needs: The sections whose ``ctx.data`` it reads (run first, whether asked for or not).
        headline: Its rows of report.md's first table (paper against this project), from report.json.
        markdown: Its part of report.md, from report.json.
        figures: Its rows of report.md's table of figures: (order, what, files).
    """

    name: str
    title: str
    run: Callable
    needs: tuple[str, ...] = ()
    headline: Callable[[dict], list[str]] | None = None
    markdown: Callable[[dict], list[str]] | None = None
    figures: tuple[tuple[int, str, str], ...] = ()


SECTIONS: tuple[Section, ...] = (
    Section("baseline", "baseline", S.baseline, headline=S.baseline_headline, figures=(
        (4, "Fig. 4 (joint angles)", "`fig4_joint_angles.png`"),
        (5, "Fig. 5 (u1, u2 over 60 periods)", "`fig5_speeds.png`"),
        (6, "Fig. 6 (tracks of O1 and O4)", "`fig6_snapshots.png` (the four phases of the stroke on the steady "
            "cycle, with the fluke's path and force, equal axes), `baseline_swim.gif`"))),
    Section("ks1", "k_s = 1 map", S.ks1, headline=S.ks1_headline, figures=(
        (3, "Fig. 3 (speed map, k_s = 1)", "`fig3_speed_map_ks1.png`, `fig3_speed_map_ks1_from_rest.png`"),)),
    Section("ksmax", "k_s = max map", S.ksmax, headline=S.ksmax_headline, figures=(
        (8, "Fig. 8 (speed map, k_s = 0.5 pi / b)", "`fig8_speed_map_ksmax.png`"),)),
    Section("torques", "torques", S.torques, needs=("baseline", "ks1", "ksmax"), figures=(
        (7, "Fig. 7 (joint torques over a period)", "`fig7_torques.png`"),)),
    Section("ks_study", "k_s study", S.ks_study, markdown=S.ks_study_markdown, figures=(
        (9, "Fig. 9 (k_s study)", "`fig9_ks_study.png`"),)),
    Section("sensitivity", "sensitivity", S.sensitivity, markdown=S.sensitivity_markdown),
    Section("links_study", "links study", S.links, markdown=S.links_markdown, figures=(
        (10, "beyond the paper: the links study", "`fig10_links_study.png`"),)),
    Section("gait_study", "whole-gait optimization", S.gait, needs=("ks1", "ksmax"), markdown=S.gait_markdown,
            figures=((11, "beyond the paper: speed against cost of transport", "`fig11_pareto.png`"),)),
    Section("added_mass", "added mass", S.added_mass, needs=("baseline", "ks1"), markdown=S.added_mass_markdown,
            figures=((12, "beyond the paper: the k_s = 1 map with added mass", "`fig12_speed_map_added_mass.png`"),)),
    Section("reconcile", "readings of the paper", S.readings, markdown=S.readings_markdown),
    Section("turning", "turning (yaw joint)", S.turning, markdown=S.turning_markdown, figures=(
        (13, "beyond the paper: steady turns against the yaw bias", "`fig13_turn_vs_bias.png`"),
        (14, "beyond the paper: a C-turn from above, coloured by time", "`fig14_c_turn.png`"))),
)
NAMES = tuple(s.name for s in SECTIONS)


@dataclass
class Context:
    """What every section reads: the configuration, the grids, where to write; what sections leave."""

    cfg: dict
    out: str
    size: str
    jobs: int
    progress: bool
    formats: Sequence[str]
    argv: Sequence[str] | None
    links: tuple[int, ...]
    files: dict = field(default_factory=dict)
    data: dict = field(default_factory=dict)

    def __post_init__(self):
        kc1, pc, kcm, nks, kks, pks = GRIDS[self.size]
        self.grid = {"ks1_k": kc1, "psi": pc, "ksmax_k": kcm, "ks_count": nks, "ks_k": kks, "ks_psi": pks}
        self.settings = point.settings_from_config(self.cfg, "steady")  # both objectives: the report's maps
        _config.require_fitted_cycle(self.cfg, "report")
        self.base_gait = _config.base_gait(self.cfg)
        self.b = study.fluke_b(self.cfg)  # the fluke joint's amplitude (or its pitch's, gait.fluke_reference)
        self.ks_max = 0.5 * math.pi / self.b
        self.psi = np.linspace(0.0, 180.0, pc)
        self.k1 = np.linspace(0.0, 1.0, kc1)

    def save(self, fig, name: str) -> None:
        """Write a figure as ``OUT/name.png`` (and the vector formats asked for), noted in ``files``."""
        paths = figures.save_all(fig, os.path.join(self.out, f"{name}.png"), self.formats)
        self.files[name] = paths[0]
        for extra in paths[1:]:
            self.files[f"{name}_{os.path.splitext(extra)[1][1:]}"] = extra

    def phase(self, what: str) -> None:
        phase(f"report: {what}", self.progress)


def selected(names: Sequence[str] | None) -> list[Section]:
    """The sections to run, in report order: those named and those they need (all by default).

    Raises:
        ConfigError: An unknown section name (the message lists the known ones).
    """
    if names is None:
        return list(SECTIONS)
    names = [n.strip() for n in names if n.strip()]
    bad = [n for n in names if n not in NAMES]
    if bad or not names:
        raise _config.ConfigError(f"--sections: unknown section(s) {', '.join(bad) or '(none given)'}; "
                                  f"known: {', '.join(NAMES)}")
    by_name = {s.name: s for s in SECTIONS}
    want: set[str] = set()

    def add(n: str) -> None:
        if n not in want:
            want.add(n)
            for d in by_name[n].needs:
                add(d)

    for n in names:
        add(n)
    return [s for s in SECTIONS if s.name in want]


def run(cfg: dict, out: str, *, quick: bool = False, full: bool = False, jobs: int = 1,
        progress: bool = True, argv=None, formats=(), links=None, sections: Sequence[str] | None = None) -> dict:
    """Run the report's sections and write ``report.json`` and ``report.md`` into ``out``.

    Args:
        cfg: The configuration.
        out: The output directory.
        quick: Small grids (a smoke run).
        full: The paper's full grids.
        jobs: Threads.
        progress: Show progress on stderr.
        argv: The command line, for the provenance.
        formats: Vector formats written beside each PNG (``svg``, ``pdf``).
        links: The links study's link counts (default ``LINKS`` of the grid size).
        sections: The sections to run (``NAMES``; those they need are run too); default all.

    Returns:
        report.json's document (without its provenance).
    """
    t_start = time.perf_counter()
    todo = selected(sections)
    os.makedirs(out, exist_ok=True)
    style.check_formats(formats)
    size = "quick" if quick else "full" if full else "default"
    ctx = Context(cfg, out, size, jobs, progress, formats, argv, tuple(LINKS[size] if links is None else links))
    gsum = gait_summary(ctx.base_gait)
    kc1, pc, kcm, nks, kks, pks = GRIDS[size]
    summary: dict = {
        "fluke_amplitude_b_rad": ctx.b,
        "ks_max": ctx.ks_max,
        "gait": {k: gsum[k] for k in ("amplitude_deg", "phase_deg")},
        "grid": {"k_s=1": [kc1, pc], "k_s=max": [kcm, pc], "ks_study": [nks, kks, pks]},
    }
    timing = {}
    for sec in todo:
        ctx.phase(sec.title)
        t0 = time.perf_counter()
        summary.update(sec.run(ctx))
        timing[sec.name] = time.perf_counter() - t0
    maps = [ctx.data[n]["map"] for n in ("ks1", "ksmax") if n in ctx.data]
    timing["total"] = time.perf_counter() - t_start
    timing["per_sweep_point"] = sum(m.sweep_s for m in maps) / max(1, sum(len(m.rows) for m in maps))
    summary.update(sections=[s.name for s in todo], timing_s=timing, jobs=jobs, files=ctx.files)
    write_json(os.path.join(out, "report.json"), {**summary, "provenance": provenance(cfg, argv)})
    with atomic_open(os.path.join(out, "report.md")) as fh:
        fh.write(markdown(summary))
    return summary


def markdown(s: dict) -> str:
    """report.md: the headline table, each section's part, the figures, why the numbers differ, the run time."""
    ran = [sec for sec in SECTIONS if sec.name in s["sections"]]
    parts = [["# robodolphin report: Shen et al. (2012) reproduced", "",
              "All numbers below were computed by this run (`report.json` has them in full); the paper's",
              "values are quoted from the paper (docs/model.md lists them) for comparison only."]]
    headline = [row for sec in ran if sec.headline for row in sec.headline(s)]
    if headline:
        parts.append(["| quantity | paper | this project |", "|---|---|---|", *headline])
    parts += [sec.markdown(s) for sec in ran if sec.markdown]
    figure_rows = sorted(f for sec in ran for f in sec.figures)
    if figure_rows:
        lines = ["## Figures", ""]
        if "baseline_swim" in s["files"]:
            lines += ["The baseline gait on its steady cycle (two periods at half speed; `robodolphin animate` makes",
                      "such movies of any gait, as MP4 or GIF):", "",
                      "![the baseline gait swimming](baseline_swim.gif)", "",
                      "![the four phases of the stroke on the steady cycle](fig6_snapshots.png)", ""]
        parts.append([*lines, "| paper | file |", "|---|---|", *[f"| {what} | {files} |" for _, what, files in
                                                                 figure_rows]])
    if "baseline" in s:
        parts.append(_why(s["baseline"]))
    t = s["timing_s"]
    each = ", ".join(f"{sec.title} {t[sec.name]:.1f} s" for sec in ran)
    per_point = (f"; {t['per_sweep_point'] * 1e3:.1f} ms per sweep point with both objectives"
                 if {"ks1", "ksmax"} & set(s["sections"]) else "")
    parts.append([f"Run time: {t['total']:.1f} s on {s['jobs']} thread(s) ({each}{per_point}).", ""])
    return "\n".join(line for i, part in enumerate(parts) for line in ([""] if i else []) + part)


def _why(bl: dict) -> list[str]:
    return [
        "## Why the numbers differ from the paper's",
        "",
        "- The paper leaves the stall angle, the Oswald factor, the fluke's profile drag and the",
        "  buoyancy arm unstated; the model assumes alpha_stall = 15 deg, e = 1, C_Dx = 0.02, d = 0.01 m.",
        "  The steady cycle slides along the stall boundary (peak |alpha| = "
        f"{fixed(bl['peak_alpha_deg'], 3)} deg here), so the speed depends directly on alpha_stall.",
        "- The body wave is mapped onto the robot as docs/model.md defines (phase in the dolphin's metres,",
        "  amplitude scaled to the robot); the paper does not state its mapping, and the fluke amplitude b",
        "  it fitted is not given.",
        "- The hard stall switch is integrated exactly: crossings are located on the integrator's dense",
        "  output (Dormand-Prince 5(4) by default; CVODE's root finding with `sim.integrator = \"cvode\"`)",
        "  and sliding along the switching surface follows Filippov's convention (the small-step limit of",
        "  the hard switch, checked against a fixed-step RK4 run). The paper does not say how it",
        "  integrated the discontinuity.",
        "- `steady` is the limit cycle found by shooting; the paper's 'from rest' figure averages the",
        "  transient too, which is why the two differ.",
    ]


def summary_lines(s: dict, out: str) -> list[str]:
    """What the command prints: the headline figures of the sections that ran, the time, the file."""
    parts = []
    if "baseline" in s:
        bl = s["baseline"]
        parts.append(f"baseline steady {bl['steady_speed']:.4f} m/s, from rest {bl['mean_speed_from_rest']:.4f} m/s")
    if "ks1_optimum" in s:
        o1 = s["ks1_optimum"]
        parts.append(f"k_s=1 optimum k_amp={o1['k_amp']:.3f} psi={o1['psi_deg']:.2f} deg -> {o1['speed']:.4f} m/s")
    if "ksmax_optimum" in s:
        om = s["ksmax_optimum"]
        parts.append(f"k_s=max ({s['ks_max']:.2f}) optimum k_amp={om['k_amp']:.3f} psi={om['psi_deg']:.2f} deg -> "
                     f"{om['speed']:.4f} m/s")
    parts.append(f"{', '.join(s['sections'])}: {s['timing_s']['total']:.1f} s; wrote {os.path.join(out, 'report.md')}")
    return [f"report: {parts[0]}", *(f"  {p}" for p in parts[1:])]
