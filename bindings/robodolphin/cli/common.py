"""What every subcommand shares: options, loading the configuration, the output directory, printing."""

from __future__ import annotations

import argparse
import glob
import json
import os
import sys
from typing import Sequence

from .. import config as _config
from .. import schema
from .. import vary
from .. import request
from ..point import OBJECTIVES
from .. import writers
from ..writers import clean

EXIT_USAGE = 2


class HelpFormatter(argparse.ArgumentDefaultsHelpFormatter):
    """Shows each option's default, unless the help already names it or there is none to show."""

    def _get_help_string(self, action):
        text = action.help or ""
        if "default" in text or action.default in (None, False, [], argparse.SUPPRESS):
            return text
        return super()._get_help_string(action)


def parser(sub, name: str, help: str, writes: str, description: str | None = None) -> argparse.ArgumentParser:
    """A subcommand whose --help shows the defaults and lists the files it writes."""
    return sub.add_parser(name, help=help, description=description or help, formatter_class=HelpFormatter,
                          epilog=f"Writes: {writes}")


def add_format(p: argparse.ArgumentParser) -> None:
    p.add_argument("--format", metavar="svg|pdf", action="append", default=[], choices=("svg", "pdf"),
                   help="also write each figure in this vector format (repeatable; PNG is always written)")


def add_common(p: argparse.ArgumentParser, out_required: bool = False) -> None:
    p.add_argument("--config", metavar="F", help="TOML configuration (default: the paper preset)")
    p.add_argument("--set", metavar="KEY=VALUE", action="append", default=[],
                   help="override a configuration key, e.g. hydro.alpha_stall_deg=12, or one element of a list as "
                        "--vary names it, robot.mass[0]=7 (0-based: link 1, the head; repeatable; "
                        "`robodolphin keys` lists every key with its unit, default and valid range)")
    p.add_argument("--out", metavar="DIR", required=out_required, help="output directory")
    p.add_argument("--json", action="store_true", help="print the summary as JSON on stdout")


# What each objective maximizes (--objective's help names every choice).
OBJECTIVE_HELP = {
    "steady": "the steady (limit-cycle) speed, m/s",
    "from-rest": "the mean speed over the run from rest (sim.periods), m/s",
    "cost-of-transport": "the least cost of transport, mean joint power / (m g speed), of forward swimming",
    "speed-per-power": "steady speed per mean joint power, m/s per W",
    "turn-radius": "the tightest steady turn (a spatial robot), m",
    "turn-rate": "the fastest steady turn (a spatial robot), deg/s",
}


def add_ranges(p: argparse.ArgumentParser, k_default: str | None, psi_default: str, why: str = "") -> None:
    """The grid's options; ``why`` says why the default grid is the size it is (the --psi-deg help)."""
    if k_default is not None:
        p.add_argument("--k-amp", metavar="START:STOP:COUNT", default=None,
                       help=f"k_amp values, inclusive (default {k_default} unless --vary is given)")
    p.add_argument("--psi-deg", metavar="START:STOP:COUNT", default=None,
                   help=f"psi values in degrees, inclusive (default {psi_default} unless --vary is given)"
                        + (f"; {why}" if why else ""))
    p.set_defaults(k_default=k_default, psi_default=psi_default)
    p.add_argument("--vary", metavar="KEY=START:STOP:COUNT", action="append", default=[],
                   help="sweep any numeric configuration key, e.g. hydro.alpha_stall_deg=12:18:7, "
                        "robot.mass[3]=0.4:0.6:5, wave.f=1.5:2.5:5, gait.amp_factor[0]=0.5:1.5:3 "
                        "(0-based index into per-link/per-joint lists: [0] is link 1, the head, or joint 1, "
                        "theta2; repeatable; the first varies slowest; "
                        "`robodolphin keys` lists the keys)")
    p.add_argument("--objective", choices=OBJECTIVES, default="steady",
                   help="what to optimize: " + "; ".join(f"{k}: {OBJECTIVE_HELP[k]}" for k in OBJECTIVES)
                        + " (default steady)")
    p.add_argument("--jobs", type=int, default=os.cpu_count() or 1, help="threads (or Dask workers)")
    p.add_argument("--backend", choices=("threads", "dask"), default="threads",
                   help="threads in this process, or Dask workers (a LocalCluster without --scheduler)")
    p.add_argument("--scheduler", metavar="ADDRESS", help="Dask scheduler address (default: a LocalCluster)")
    p.add_argument("--chunk", type=int, default=None,
                   help="points per chunk: the unit of resume and of Dask work (default: one grid row)")
    p.add_argument("--only-objective", action="store_true",
                   help="compute only the --objective speed (faster; the other column is left empty)")
    p.add_argument("--floquet", action="store_true",
                   help="also compute each cycle's Floquet multipliers and stability (docs/model.md §8.1: "
                        "8 more one-period maps per point at a tighter tolerance; without it those columns "
                        "are empty)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")


def grid(args) -> tuple[list, list]:
    """The grid's axes and its points (parsed, ``vary``), then checked (``request.check_axes``): a bad
    axis is refused before any work."""
    grid_axes = axes(args)
    points = vary.grid(grid_axes)
    request.check_axes(grid_axes)
    return grid_axes, points


def axes(args) -> list:
    """The grid's axes: every --vary, then --k-amp and --psi-deg (given, or the paper's defaults
    when there is no --vary), as parsed (``grid`` checks them)."""
    out = [vary.parse_vary(text) for text in args.vary]
    k_text = getattr(args, "k_amp", None)
    if k_text is None and not args.vary and args.k_default is not None:
        k_text = args.k_default
    p_text = args.psi_deg if args.psi_deg is not None or args.vary else args.psi_default
    if k_text is not None:
        k = vary.parse_values(k_text, "--k-amp")
        bounds = schema.KEYS["gait.k_amp"]
        if not all(bounds.in_range(v) for v in k):
            raise _config.ConfigError(f"--k-amp values must be {bounds.range_text()}, got {k.min():g} to {k.max():g}")
        out.append(vary.Axis("gait.k_amp", tuple(float(v) for v in k)))
    if p_text is not None:
        out.append(vary.Axis("gait.psi_deg", tuple(float(v) for v in vary.parse_values(p_text, "--psi-deg"))))
    return out


def load(args) -> dict:
    return _config.load_config(args.config, args.set)


class Interrupted(KeyboardInterrupt):
    """Ctrl-C, with what was kept: ``str()`` is the sentence the command line prints."""


def prepare_dir(path: str, option: str = "--out") -> str:
    """Create ``path`` (and its parents) and check that files can be written there.

    Called before any computation, so a bad --out costs nothing; ConfigError
    (exit code 2) names the option, the path and what is wrong (a full disk is
    an OSError: exit code 1).
    """
    try:
        return writers.prepare_dir(path, option)
    except writers.PathError as e:
        raise _config.ConfigError(str(e)) from None


def prepare_file(path: str, option: str = "--out") -> str:
    """The same for an output file (its directory created and probed)."""
    try:
        return writers.prepare_file(path, option)
    except writers.PathError as e:
        raise _config.ConfigError(str(e)) from None


def out_dir(args, default: str | None = None) -> str | None:
    out = default if args.out is None else args.out  # --out '' is refused, not taken for "no --out"
    return None if out is None else prepare_dir(out)


def check_backend(args) -> None:
    """--scheduler belongs to the Dask backend: with the threads backend it would be ignored."""
    if getattr(args, "scheduler", None) is not None and getattr(args, "backend", "threads") != "dask":
        raise _config.ConfigError(f"--scheduler {args.scheduler} needs --backend dask (the threads backend "
                                  "runs in this process)")


def without_dask() -> None:
    """Keep Dask out of a command that does not use the Dask backend (in its own process only).

    xarray asks for Dask whenever it is installed: building a Dataset imports ``dask.array``, writing
    one imports ``dask.distributed`` to ask which scheduler runs (together about half a second of a
    one-point `robodolphin sweep --out`). With ``import dask`` failing, xarray takes its path for
    Dask not installed, which is the same for arrays that are all NumPy's: the files are the same.
    Only for a process that is the command: xarray remembers the answer for the process's life.
    """
    if "dask" not in sys.modules:
        sys.modules["dask"] = None  # `import dask` raises ImportError; importlib.util.find_spec gives None


def emit(args, summary: dict, lines: Sequence[str]) -> None:
    if args.json:
        print(json.dumps(clean(summary), indent=2))
    else:
        for line in lines:
            print(line)


def k_psi(args, cfg) -> tuple[float, float]:
    """The gait's (k_amp, psi_deg): the flags, else the configuration's [gait] values."""
    k = cfg["gait"]["k_amp"] if args.k_amp is None else args.k_amp
    p = cfg["gait"]["psi_deg"] if args.psi_deg is None else args.psi_deg
    names = ("gait.k_amp" if args.k_amp is None else "--k-amp (k_amp)",
             "gait.psi_deg" if args.psi_deg is None else "--psi-deg (psi_deg)")
    return _config.fluke_values(cfg, k, p, names)


def stores_under(out: str | None) -> list[str]:
    """The results stores (sweep.sqlite) in ``out`` and up to three levels below it."""
    if not out or not os.path.isdir(out):
        return []
    found = []
    for depth in range(4):
        found += glob.glob(os.path.join(out, *["*"] * depth, "sweep.sqlite"))
    return sorted(found)


def kept(args, written_before: int) -> str:
    """What an interrupted or failed command leaves: the files it wrote (each complete: every file is
    written atomically) and, for the studies, the results stores under --out (resumable)."""
    files = writers.written_since(written_before)
    parts = []
    if files:
        names = [os.path.relpath(f, args.out) if getattr(args, "out", None) and f.startswith(args.out) else f
                 for f in files]
        shown = ", ".join(names[:6]) + (f" and {len(names) - 6} more" if len(names) > 6 else "")
        parts.append(f"kept {shown} (complete; no file is left half-written)")
    stores = stores_under(getattr(args, "out", None))
    if stores:
        where = stores[0] if len(stores) == 1 else f"{len(stores)} results stores under {args.out}"
        parts.append(f"every finished point is kept in {where}; rerun the same command to resume")
    if not parts:
        out = getattr(args, "out", None)
        return "nothing was written" + (f" to {out}" if out else "")
    return "; ".join(parts)
