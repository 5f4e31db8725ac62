"""Start-up (issue 25): `import robodolphin` and the command line's parser load none of the heavy
libraries, the gait fit needs no ``scipy.optimize`` (and finds SciPy's roots bit for bit), and a
command run as its own process keeps Dask out without changing what it writes.

The times themselves are the benchmark's (benchmarks/run.py section o), never asserted here.
"""

import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest

import robodolphin as rd
from robodolphin.gait import _brentq
from robodolphin.gait import fit as _fit

# Loaded only by the commands and functions that need them.
HEAVY = ("matplotlib", "xarray", "h5netcdf", "dask", "distributed", "scipy", "sympy", "pandas", "gymnasium")


def _loaded(code: str) -> dict:
    """Run ``code`` in a fresh interpreter; its last line of stdout is a JSON report of it."""
    report = ("\nimport json, sys\nprint(json.dumps({'heavy': sorted({m.split('.')[0] for m in sys.modules} & "
              f"set({HEAVY!r})), 'modules': sorted(sys.modules)}}))")
    p = subprocess.run([sys.executable, "-c", code + report], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr[-2000:]
    return json.loads(p.stdout.strip().splitlines()[-1])


def test_import_robodolphin_loads_nothing_heavy():
    got = _loaded("import robodolphin")
    assert got["heavy"] == []
    assert "numpy" not in got["modules"] and "robodolphin._core" not in got["modules"]


def test_parser_and_help_load_nothing_heavy():
    got = _loaded("import contextlib, io\nfrom robodolphin import cli\ncli.build_parser()\n"
                  "with contextlib.redirect_stdout(io.StringIO()) as out:\n    code = cli.main(['--help'])\n"
                  "assert code == 0 and 'simulate' in out.getvalue()")
    assert got["heavy"] == []


def test_gait_fit_needs_no_scipy_optimize():
    got = _loaded("import robodolphin as rd\ncfg = rd.load_config()\nrd.config.base_gait(cfg)\n"
                  "rd.config.gait(cfg, 3.0, 20.0)")
    assert "scipy.optimize" not in got["modules"]
    assert [m for m in got["heavy"] if m != "scipy"] == []  # scipy's package only, none of its modules' loads


def test_lazy_names_are_the_public_api():
    """Every public name resolves to the object of the module it comes from; rd.turn and rd.maneuver stay
    the functions even after the submodules of those names were imported; an unknown name is an AttributeError."""
    import robodolphin.maneuver  # noqa: F401  (the import system binds each submodule on the package)
    import robodolphin.turn  # noqa: F401
    from robodolphin import config, sim

    assert rd.turn is sys.modules["robodolphin.turn"].turn and callable(rd.turn)
    assert rd.maneuver is sys.modules["robodolphin.maneuver"].maneuver and callable(rd.maneuver)
    assert rd.simulate is sim.simulate and rd.load_config is config.load_config and rd.config_gait is config.gait
    assert rd.ConfigError is rd.schema.ConfigError
    for name in rd.__all__:
        assert getattr(rd, name) is not None, name
    assert set(rd.__all__) <= set(dir(rd))
    with pytest.raises(AttributeError, match="no_such_name"):
        rd.no_such_name  # noqa: B018


def test_version_fast_path_prints_what_the_parser_prints(capsys):
    from robodolphin import cli

    assert cli.main(["--version"]) == 0
    parser_says = capsys.readouterr().out
    p = subprocess.run([sys.executable, "-c", "import sys; sys.argv = ['robodolphin', '--version']\n"
                        "import _robodolphin_cli; sys.exit(_robodolphin_cli.main())"],
                       capture_output=True, text=True, timeout=60)
    assert p.returncode == 0 and p.stdout == parser_says == f"robodolphin {rd.__version__}\n"


@pytest.mark.parametrize("a, b, f", [
    (0.0, 2.0, lambda x: x * x - 2.0),
    (-0.5, 0.3, lambda x: math.sin(3.0 * x) + 0.2),
    (0.1, 4.0, lambda x: math.log(x) - 0.7 + 1e-3 * x ** 3),
    (0.0, 1.0, lambda x: x ** 9 - 1e-6),  # flat near its root: many bisection steps
])
def test_brentq_is_scipys_bit_for_bit(a, b, f):
    from scipy.optimize import brentq

    for xtol, rtol in ((1e-15, 4 * np.finfo(float).eps), (1e-6, 1e-6)):
        assert _brentq.brentq(f, a, b, xtol, rtol, 200) == brentq(f, a, b, xtol=xtol, rtol=rtol, maxiter=200)


def test_brentq_refuses_as_scipy_does():
    assert _brentq._solver() is not None  # SciPy's C solver itself is used here (not the fallback)
    with pytest.raises(ValueError, match="different signs"):
        _brentq.brentq(lambda x: x * x + 1.0, -1.0, 1.0, 1e-12, 1e-12, 100)
    with pytest.raises(ValueError, match="NaN"):
        _brentq.brentq(lambda x: math.nan if x > 0.1 else -1.0, 0.0, 1.0, 1e-12, 1e-12, 100)
    with pytest.raises(RuntimeError, match="converge"):
        _brentq.brentq(lambda x: x ** 9 - 1e-6, 0.0, 1.0, 1e-15, 1e-15, 3)
    with pytest.raises(ValueError, match="rtol too small"):
        _brentq.brentq(lambda x: x, -1.0, 1.0, 1e-12, 1e-17, 100)


def test_gait_fit_is_the_one_with_scipys_brentq(monkeypatch):
    """The fitted chain and its Fourier gait with SciPy's public brentq are the same, bit for bit
    (the paper's robot, and a steeper wave on a 6-link chain)."""
    from scipy.optimize import brentq

    cases = [((0.36, 0.10, 0.10, 0.12), rd.WaveParams()),
             ((0.2, 0.1, 0.08, 0.08, 0.06, 0.05), rd.WaveParams(ht_over_L=0.2, gamma=2.0))]
    mine = [(_fit.sample_gait(lengths, wave), rd.fit_gait(lengths, wave)) for lengths, wave in cases]
    monkeypatch.setattr(_fit, "brentq", lambda f, a, b, xtol, rtol, maxiter:
                        brentq(f, a, b, xtol=xtol, rtol=rtol, maxiter=maxiter))
    for (lengths, wave), (samples, gait) in zip(cases, mine):
        theirs = _fit.sample_gait(lengths, wave)
        for name in ("t", "theta", "beta", "s", "points"):
            np.testing.assert_array_equal(getattr(samples, name), getattr(theirs, name), err_msg=name)
        assert gait.to_dict() == rd.fit_gait(lengths, wave).to_dict()


def test_standalone_command_keeps_dask_out_and_writes_the_same(tmp_path):
    """`robodolphin sweep --out` as its own process imports no Dask; its sweep.nc holds what the same
    command run in this process (where Dask may load) writes."""
    pytest.importorskip("xarray")
    from robodolphin import cli
    from robodolphin import gridded

    grid = ["sweep", "--k-amp", "1:1:1", "--psi-deg", "0:30:2", "--only-objective", "--no-progress"]
    p = subprocess.run([sys.executable, "-X", "importtime", "-m", "robodolphin", *grid, "--out", str(tmp_path / "a")],
                       capture_output=True, text=True, timeout=120, env={**os.environ, "PYTHONWARNINGS": "ignore"})
    assert p.returncode == 0, p.stderr[-2000:]
    imported = {line.rsplit("|", 1)[1].strip() for line in p.stderr.splitlines() if line.startswith("import time:")}
    # ("dask" itself is listed: the refused import; a loaded Dask would have loaded its submodules)
    assert not {m for m in imported if m.startswith(("dask.", "distributed"))}
    # sweep.nc is written through h5netcdf alone (gridded.write_grid_netcdf): no xarray, no pandas
    assert "h5netcdf" in imported and not {m for m in imported if m.split(".")[0] in ("xarray", "pandas")}
    assert cli.main([*grid, "--out", str(tmp_path / "b")]) == 0
    a, b = gridded.read_netcdf(tmp_path / "a" / "sweep.nc"), gridded.read_netcdf(tmp_path / "b" / "sweep.nc")
    assert set(a.data_vars) == set(b.data_vars) and a.attrs["config"] == b.attrs["config"]
    for name in a.data_vars:
        if name != "wall_time_s":
            assert a[name].attrs == b[name].attrs, name
            np.testing.assert_array_equal(a[name].values, b[name].values, err_msg=name)


def _fill_values(path) -> dict:
    import h5py

    with h5py.File(path, "r") as f:
        return {name: (f[name].dtype.str if f[name].dtype.kind != "O" else "text",
                       repr(np.asarray(f[name].attrs.get("_FillValue", [])).tolist())) for name in f}


def test_sweep_nc_written_without_xarray_reads_back_as_the_dataset(tmp_path):
    """gridded.write_grid_netcdf (h5netcdf alone) writes what xarray's own to_netcdf of to_dataset
    writes, as xarray reads it back (dimensions, coordinates, dtypes, attributes, text), with the same
    stored dtypes and NaN fill values; a point not computed (its row None) is NaN and empty text in both."""
    xr = pytest.importorskip("xarray")
    from robodolphin import gridded, sweep as sw

    cfg = rd.load_config(overrides=["sim.periods=4"])
    settings = sw.settings_from_config(cfg, "steady", both=True)
    rows = sw.run_sweep(cfg, [(1.0, 0.0), (1.0, 40.0), (0.5, 0.0), (0.5, 40.0)], settings, jobs=1, progress=False)
    rows[1] = None
    attrs = {"config": cfg, "settings": {"objective": "steady"}, "keys": ["gait.k_amp", "gait.psi_deg"], "n": 3}
    grid = (rows, ["gait.k_amp", "gait.psi_deg"], [[1.0, 0.5], [0.0, 40.0]], 3, attrs)
    mine = gridded.write_grid_netcdf(*grid, tmp_path / "mine.nc")
    theirs = gridded.write_netcdf(gridded.to_dataset(*grid), tmp_path / "theirs.nc")
    a, b = gridded.read_netcdf(mine), gridded.read_netcdf(theirs)
    xr.testing.assert_identical(a, b)
    status = [[r["status"] for r in rows[:1]] + [""], [r["status"] for r in rows[2:]]]
    assert a["status"].values.tolist() == status and np.isnan(a["steady_speed"].values[0, 1])
    assert _fill_values(mine) == _fill_values(theirs)
