"""Gridded results: a sweep's rows as an xarray Dataset, and its NetCDF file.

One dimension per varied key (named by the key, e.g. ``hydro.alpha_stall_deg``
or ``robot.mass[3]``, with the grid's values as its coordinate), one variable
per output column (``status`` and ``error`` as strings), units in each
variable's ``units`` attribute, and the configuration, settings and
provenance as JSON text in the dataset's attributes.  ``sweep.nc`` is written
with h5netcdf (NetCDF-4/HDF5), atomically, by ``write_grid_netcdf`` straight from
the rows (no xarray or pandas import; xarray reads it back as ``to_dataset``'s
Dataset).
"""

from __future__ import annotations

import io
import json
import math
import os
from typing import Sequence

import numpy as np

from . import keys as _keys
from .point import column, columns
from .writers import atomic_open


def _grid(rows: Sequence[dict | None], keys: Sequence[str], axes_values: Sequence[Sequence[float]],
          joints: int):
    """The grid's coordinates and variables as NumPy arrays: ``(coords, data)``, each name mapped to
    ``(dimensions, array, attributes)`` (what ``to_dataset`` and ``write_grid_netcdf`` both write)."""
    keys = list(keys)
    shape = tuple(len(v) for v in axes_values)
    if math.prod(shape) != len(rows):
        raise ValueError(f"{len(rows)} rows do not fill a grid of shape {shape}")
    coords = {k: (k, np.asarray(v, dtype=float), {"units": _keys.unit(k), "key": k})
              for k, v in zip(keys, axes_values)}
    data = {}
    spatial = any(r is not None and "turn_radius_m" in r for r in rows)  # a spatial robot's rows
    for col in columns(joints, keys, spatial):
        if col in keys:
            continue
        if col in ("k_amp", "psi_deg") and f"gait.{col}" in keys:
            continue
        declared = column(col)  # its kind and unit (robodolphin.point.COLUMNS)
        if declared.kind == "text":
            arr = np.array([("" if r is None else str(r[col])) for r in rows], dtype=object).reshape(shape)
        else:
            arr = np.array([(math.nan if r is None else float(r[col])) for r in rows], dtype=float).reshape(shape)
        data[col] = (keys, arr, {"units": declared.unit})
    return coords, data


def _attr(value):
    return value if isinstance(value, (str, int, float)) else json.dumps(value, allow_nan=True)


def to_dataset(rows: Sequence[dict | None], keys: Sequence[str], axes_values: Sequence[Sequence[float]],
               joints: int, attrs: dict | None = None):
    """The rows of a full grid as an xarray Dataset.

    Args:
        rows: The rows in grid order (first key slowest), None for a point not computed.
        keys: The grid's keys, one dimension each.
        axes_values: Each key's values.
        joints: N-1, the number of joints (the torque variables).
        attrs: The Dataset's attributes (configuration, settings).

    Returns:
        The Dataset: every output column a variable with its unit.
    """
    import xarray as xr

    coords, data = _grid(rows, keys, axes_values, joints)
    ds = xr.Dataset(data, coords=coords)
    for name, value in (attrs or {}).items():
        ds.attrs[name] = _attr(value)
    return ds


def write_grid_netcdf(rows: Sequence[dict | None], keys: Sequence[str], axes_values: Sequence[Sequence[float]],
                      joints: int, attrs: dict | None, path: str | os.PathLike) -> str:
    """Write the rows of a full grid as ``sweep.nc`` without building a Dataset, atomically.

    The file holds what ``write_netcdf(to_dataset(...))`` writes, as xarray reads it back (the same
    dimensions, coordinates, variables, dtypes, attributes and NaN fill values; a test compares the
    two with ``xarray.testing.assert_identical``), written through h5netcdf alone: a command that
    writes a sweep's files then never imports xarray and pandas (about 0.4 s of a one-point sweep).

    Args:
        rows: The rows in grid order (first key slowest), None for a point not computed.
        keys: The grid's keys, one dimension each.
        axes_values: Each key's values.
        joints: N-1, the number of joints (the torque variables).
        attrs: The file's global attributes (configuration, settings, provenance).
        path: The file.

    Returns:
        The path written.
    """
    import h5netcdf

    coords, data = _grid(rows, keys, axes_values, joints)
    buf = io.BytesIO()
    with h5netcdf.File(buf, "w") as f:
        f.dimensions = {name: len(values) for name, (_, values, _) in coords.items()}
        for name, (dims, arr, var_attrs) in [*coords.items(), *data.items()]:
            dims = (dims,) if isinstance(dims, str) else tuple(dims)
            if arr.dtype == object:  # text: variable-length strings, no fill value (as xarray writes them)
                var = f.create_variable(name, dims, dtype=_text_dtype())
                var[...] = arr
            else:
                var = f.create_variable(name, dims, dtype="f8", fillvalue=math.nan)
                var[...] = arr
            for k, v in var_attrs.items():
                var.attrs[k] = v
        for name, value in (attrs or {}).items():
            f.attrs[name] = _attr(value)
    path = os.fspath(path)
    with atomic_open(path, "wb") as fh:
        fh.write(buf.getvalue())
    return path


def _text_dtype():
    """HDF5's variable-length UTF-8 string type (xarray's encoding of a text variable)."""
    import h5py

    return h5py.string_dtype("utf-8")


def write_netcdf(ds, path: str | os.PathLike) -> str:
    """Write a Dataset as NetCDF-4 (h5netcdf), atomically.

    Args:
        ds: The Dataset.
        path: The file.

    Returns:
        The path written.
    """
    path = os.fspath(path)
    with atomic_open(path, "wb") as fh:
        fh.write(ds.to_netcdf(engine="h5netcdf"))
    return path


def read_netcdf(path: str | os.PathLike):
    """A ``sweep.nc`` read back as an xarray Dataset (loaded into memory; the file is closed)."""
    import xarray as xr

    with xr.open_dataset(os.fspath(path), engine="h5netcdf") as ds:
        return ds.load()
