"""``keys``: every configuration key, its kind, unit, default, valid range and doc (robodolphin.schema)."""

from __future__ import annotations

import fnmatch

from .. import config as _config
from .. import schema
from .common import emit, parser


def matching(pattern: str | None) -> list[schema.Key]:
    """The keys a pattern selects: a section (``hydro``), a glob (``hydro.C_*``) or a word of the name
    or doc (``stall``); every key without one."""
    keys = list(schema.KEYS.values())
    if not pattern:
        return keys
    if pattern in schema.sections():
        return [k for k in keys if k.section == pattern]
    if any(c in pattern for c in "*?["):
        return [k for k in keys if fnmatch.fnmatchcase(k.name, pattern)]
    word = pattern.lower()
    return [k for k in keys if word in k.name.lower() or word in k.doc.lower()]


def cmd_keys(args, argv) -> int:
    keys = matching(args.pattern)
    if not keys:
        raise _config.ConfigError(f"keys: nothing matches {args.pattern!r} (sections: {', '.join(schema.sections())})")
    lines, section = [], None
    for k in keys:
        if k.section != section:
            section = k.section
            lines += ([""] if lines else []) + [f"[{section}]  {schema.section_doc(section)}"]
        unit = "-" if k.unit == "1" else k.unit
        lines.append(f"  {k.name:<28} {k.kind:<9} {unit:<8} default {k.default_text():<28} {k.range_text()}")
        lines.append(f"  {'':<28} {k.doc}" + (f" ({k.rule})" if k.rule else ""))
    emit(args, {"keys": [k.as_dict() for k in keys]}, lines)
    return 0


def add_parsers(sub) -> None:
    p = parser(sub, "keys", "list the configuration keys: kind, unit, default, valid range, what each is",
               "nothing (the keys are printed; --json prints them as data).",
               description="Every configuration key (what --set, --vary and --config files take), from "
                           "the one schema (robodolphin.schema): its kind, unit, default, valid range and "
                           "doc. Give a section (hydro), a glob (hydro.C_*) or a word (stall) to list fewer.")
    p.add_argument("pattern", nargs="?", default=None, metavar="PATTERN",
                   help="a section, a glob of section.key or a word of the name or doc (default: every key)")
    p.add_argument("--json", action="store_true", help="print the keys as JSON on stdout")
    p.set_defaults(func=cmd_keys)
