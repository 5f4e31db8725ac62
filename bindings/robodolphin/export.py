"""Step 6 of a sweep (parse, validate, plan, run, store, **export**): the files read from the store.

``sweep.csv`` (the finished rows in grid order, every float with all its digits), ``sweep.json``
(the configuration, settings, provenance and how far the sweep got) and, for a full grid that
completed, ``sweep.nc`` (the gridded results, ``robodolphin.gridded``).  Each file is written
atomically (a temporary file renamed over the old one).  The exports are written from the rows read
back from the store, and the store never reads them: a CSV edited, truncated, deleted or filled
with garbage cannot change a result.  ``read_csv_rows`` reads a ``sweep.csv`` back for analysis.
"""

from __future__ import annotations

import csv
import math
import os
import shutil
from typing import Any, Sequence

from .config import ConfigError
from .point import column, columns
from .store import StoreError
from .writers import cell, write_csv, write_json

CSV_NAME = "sweep.csv"
META_NAME = "sweep.json"
NETCDF_NAME = "sweep.nc"


def write_table(out_dir: str, cols: Sequence[str], rows: Sequence[dict | None], meta: dict, store_path: str) -> None:
    """Write sweep.csv (the finished rows, in grid order) and sweep.json, each atomically.

    Args:
        out_dir: The sweep directory.
        cols: The columns (``point.columns``).
        rows: The rows in grid order, None for a point not finished.
        meta: sweep.json's document (configuration, settings, provenance).
        store_path: The store, named when a file cannot be written (its points are kept there).

    Raises:
        StoreError: A file could not be written (the message names it and what was kept).
    """
    path, meta_path = os.path.join(out_dir, CSV_NAME), os.path.join(out_dir, META_NAME)
    if os.path.exists(path) and not os.path.exists(meta_path):
        # A CSV this sweep did not write: keep it rather than overwrite it silently.
        shutil.copy2(path, path + ".bak")
    try:
        write_csv(path, cols, ([cell(r[c]) for c in cols] for r in rows if r is not None))
        write_json(meta_path, meta)
    except OSError as e:
        raise StoreError(f"cannot write the export {e.filename or path}: {e.strerror or e}; "
                         f"every finished point is kept in {store_path}") from None


def write(out_dir: str, cols: Sequence[str], rows: Sequence[dict | None], meta: dict, store_path: str,
          grid: tuple | None = None, written: list | None = None) -> list[str]:
    """Every export: sweep.csv and sweep.json, then with ``grid`` sweep.nc.

    Args:
        out_dir: The sweep directory.
        cols: The columns (``point.columns``).
        rows: The rows in grid order, None for a point not finished.
        meta: sweep.json's document.
        store_path: The store (named when a file cannot be written).
        grid: ``(keys, each key's values, joints, attributes)`` of a full grid: sweep.nc is written too.
        written: Receives each file's name as it is written (what was exported when a later one failed).

    Returns:
        The names written.

    Raises:
        StoreError: sweep.csv or sweep.json could not be written.
        OSError: sweep.nc could not be written.
    """
    written = [] if written is None else written
    write_table(out_dir, cols, rows, meta, store_path)
    written += [CSV_NAME, META_NAME]
    if grid is not None:
        write_grid(out_dir, rows, *grid)
        written.append(NETCDF_NAME)
    return written


def write_grid(out_dir: str, rows: Sequence[dict | None], keys: Sequence[str], axes_values: Sequence[Sequence[float]],
               joints: int, attrs: dict) -> str:
    """Write sweep.nc: the rows of a full grid as a NetCDF-4 file (``robodolphin.gridded``)."""
    from .gridded import write_grid_netcdf

    return write_grid_netcdf(rows, keys, axes_values, joints, attrs, os.path.join(out_dir, NETCDF_NAME))


def read_csv_rows(path: str, joints: int = 3, keys: Sequence[str] = ()) -> list[dict]:
    """The rows of an exported sweep.csv (for reading results; the store never reads it back).

    Args:
        path: The CSV file.
        joints: N-1, the number of joints.
        keys: The varied keys.

    Returns:
        One dict per row: each column by its declared kind (``point.COLUMNS``): text as text,
        integers as int, numbers (and the varied keys) as floats, NaN for an empty cell.

    Raises:
        ConfigError: The header is not this version's and robot's.
    """
    cols = columns(joints, keys)
    with open(path, newline="") as fh:
        if next(csv.reader(fh), None) == list(columns(joints, keys, spatial=True)):  # a spatial robot's sweep
            cols = columns(joints, keys, spatial=True)
    kinds = {}
    for c in cols:
        try:
            kinds[c] = column(c).kind
        except KeyError:
            kinds[c] = "number"  # a varied key's column
    rows = []
    with open(path, newline="") as fh:
        reader = csv.reader(fh)
        header = next(reader, None)
        if header != list(cols):
            raise ConfigError(f"{path} is not a sweep.csv of this version and robot (unexpected header)")
        for fields in reader:
            r = dict(zip(cols, fields))
            row: dict[str, Any] = {}
            for c in cols:
                v = r.get(c, "")
                if kinds[c] == "text":
                    row[c] = v
                elif kinds[c] == "integer":
                    row[c] = int(v) if v else 0
                else:
                    row[c] = float(v) if v != "" else math.nan
            rows.append(row)
    return rows
