"""The sweep's results on disk: ``sweep.csv`` and ``sweep.json`` in an output directory.

Finished chunks are appended and synced, so a sweep that is killed keeps
every finished row; rerunning the same command resumes.  A row cut off by a
crash, or malformed, is not taken as finished.  When every point is done the
CSV is rewritten in grid order, so the file does not depend on the thread
count or backend.
"""

from __future__ import annotations

import csv
import json
import math
import os
from typing import Any, Iterable

from .config import ConfigError
from .evaluate import columns
from .writers import write_csv


def _key(k_amp: float, psi_deg: float) -> tuple[str, str]:
    return (repr(float(k_amp)), repr(float(psi_deg)))


def _fmt(v: Any) -> str:
    if isinstance(v, float):
        return repr(v)
    return str(v)


def _repair_tail(path: str) -> None:
    """Drop a last line cut off mid-write (no newline): it is not a finished row,
    and the next append must start on a line of its own."""
    with open(path, "rb+") as fh:
        data = fh.read()
        if data and not data.endswith(b"\n"):
            fh.truncate(data.rfind(b"\n") + 1)


_STATUSES = ("newton", "integration", "failed", "error", "ok")


def read_rows(path: str, joints: int = 3) -> list[dict]:
    """The finished rows of a sweep.csv; incomplete or malformed lines are skipped."""
    cols = columns(joints)
    if not os.path.exists(path):
        return []
    _repair_tail(path)
    rows = []
    with open(path, newline="") as fh:
        reader = csv.reader(fh)
        header = next(reader, None)
        if header != list(cols):
            raise ConfigError(f"{path} is not a sweep.csv of this version and robot (unexpected header)")
        for fields in reader:
            if len(fields) != len(cols):
                continue
            r = dict(zip(cols, fields))
            if r["status"] not in _STATUSES:
                continue
            row: dict[str, Any] = {}
            try:
                for c in cols:
                    v = r[c]
                    if c in ("status", "error"):
                        row[c] = v
                    elif c == "newton_iterations":
                        row[c] = int(v) if v else 0
                    else:
                        row[c] = float(v) if v != "" else math.nan
            except ValueError:
                continue
            rows.append(row)
    return rows


class SweepStore:
    """sweep.csv + sweep.json in an output directory; appends finished chunks."""

    def __init__(self, out_dir: str, meta: dict, joints: int = 3):
        self.dir = out_dir
        self.columns = columns(joints)
        os.makedirs(out_dir, exist_ok=True)
        self.csv = os.path.join(out_dir, "sweep.csv")
        self.meta_path = os.path.join(out_dir, "sweep.json")
        fingerprint = {k: meta[k] for k in ("config", "settings", "points")}
        if os.path.exists(self.meta_path):
            with open(self.meta_path) as fh:
                old = json.load(fh)
            if {k: old.get(k) for k in ("config", "settings", "points")} != json.loads(json.dumps(fingerprint)):
                raise ConfigError(
                    f"--out {out_dir} holds a sweep with a different configuration, settings or grid; "
                    "use a new directory (or delete sweep.json and sweep.csv)"
                )
        else:
            with open(self.meta_path, "w") as fh:
                json.dump(meta, fh, indent=2)
                fh.write("\n")
        self.rows = {(_key(r["k_amp"], r["psi_deg"])): r for r in read_rows(self.csv, joints)}
        if not os.path.exists(self.csv):
            with open(self.csv, "w", newline="") as fh:
                csv.writer(fh).writerow(self.columns)

    def done(self, point) -> bool:
        return _key(*point) in self.rows

    def append(self, rows: Iterable[dict]) -> None:
        rows = list(rows)
        with open(self.csv, "a", newline="") as fh:
            w = csv.writer(fh)
            for r in rows:
                w.writerow([_fmt(r[c]) for c in self.columns])
            fh.flush()
            os.fsync(fh.fileno())
        for r in rows:
            self.rows[_key(r["k_amp"], r["psi_deg"])] = r

    def finish(self, points) -> list[dict]:
        """Rewrite sweep.csv in point order (the same file whatever the backend)."""
        ordered = [self.rows[_key(*p)] for p in points]
        write_csv(self.csv, self.columns, ([_fmt(r[c]) for c in self.columns] for r in ordered))
        return ordered
