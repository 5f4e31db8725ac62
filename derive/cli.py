"""Command line of the generator, shared by `python -m derive` and `robodolphin derive`."""

from __future__ import annotations

import argparse
import sys
import time

from .definition import MAX_LINKS, MIN_LINKS


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--links", type=int, default=4, help=f"number of links N ({MIN_LINKS}..{MAX_LINKS})")
    parser.add_argument("--out", required=True, help="output directory, e.g. generated/links4")
    parser.add_argument("--json", action="store_true", help="print the manifest as JSON")


def run(args) -> int:
    import json

    from .emit import write_model

    if not (MIN_LINKS <= args.links <= MAX_LINKS):
        print(f"error: --links must be in [{MIN_LINKS}, {MAX_LINKS}], got {args.links}", file=sys.stderr)
        return 2
    t0 = time.perf_counter()
    manifest = write_model(args.links, args.out)
    manifest["wall_time_s"] = round(time.perf_counter() - t0, 3)
    if args.json:
        print(json.dumps(manifest, indent=2, sort_keys=True))
    else:
        ops = manifest["operations_after_cse"]
        print(f"links={args.links} -> {args.out} in {manifest['wall_time_s']} s; ops after CSE: {ops}")
    return 0


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m derive", description=__doc__)
    add_arguments(parser)
    return run(parser.parse_args(argv))
