"""Helpers shared by the sweep, CLI and backend tests: running the console script, comparing results."""

from __future__ import annotations

import contextlib
import csv
import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
EXE = str(Path(sys.executable).with_name("robodolphin"))
FAST = ["--set", "sim.periods=10"]  # a 10-period run from rest keeps the CLI runs short
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"

DOC_COLUMNS = [
    "k_amp", "psi_deg", "fluke_amplitude_deg", "steady_speed", "mean_speed_from_rest",
    "tau1_amplitude", "tau2_amplitude", "tau3_amplitude", "mean_power_w", "cost_of_transport",
    "settle_time_s", "last_period_speed_from_rest", "mean_u2", "peak_alpha_deg", "mean_positive_power_w", "mean_absolute_power_w", "tip_excursion_m",
    "fluke_thrust_n", "strouhal",
    "froude_efficiency", "floquet_max_modulus", "stability",
    *(f"floquet{k}_{part}" for k in range(1, 5) for part in ("modulus", "angle_deg")),
    "best_residual", "section_spread", "section_frequency", "section_peak_share", "section_mean_speed",
    "status", "newton_iterations", "wall_time_s", "error", "warnings",
]

# The grid shared by the resume tests (threads and Dask) and their reference run.
GRID_K = "0.5:1:4"
GRID_PSI = "0:50:6"
GRID_TOTAL = 4 * 6
SWEEP_CMD = ["sweep", *FAST, "--k-amp", GRID_K, "--psi-deg", GRID_PSI, "--chunk", "2", "--no-progress", "--json"]


def run_process(args, *, cwd=None, timeout=300):
    """The console script in a process of its own: for what needs one (its start-up and exit, signals,
    a crash that must not take the test down, state that must not be this process's)."""
    return subprocess.run([EXE, *map(str, args)], capture_output=True, text=True, cwd=cwd, timeout=timeout)


def run_cli(args, *, cwd=None):
    """The command line the console script runs (``robodolphin.cli.main``), in this process: the same
    exit code, stdout and stderr as ``run_process`` without an interpreter's start-up (most commands
    take less time than the start-up).  Warnings are printed on stderr, as the console script does."""
    import io
    import warnings

    from robodolphin import cli

    out, err = io.StringIO(), io.StringIO()
    with contextlib.ExitStack() as stack:
        if cwd is not None:
            stack.enter_context(contextlib.chdir(cwd))
        stack.enter_context(contextlib.redirect_stdout(out))
        stack.enter_context(contextlib.redirect_stderr(err))
        stack.enter_context(warnings.catch_warnings())
        warnings.simplefilter("default")
        rc = cli.main([str(a) for a in args])
    return subprocess.CompletedProcess([EXE, *map(str, args)], rc, out.getvalue(), err.getvalue())


def run_ok(args, **kw):
    p = run_cli(args, **kw)
    assert p.returncode == 0, f"robodolphin {' '.join(map(str, args))} exited {p.returncode}:\n{p.stderr}"
    return p


def run_json(args, **kw):
    p = run_ok([*args, "--json"] if "--json" not in args else args, **kw)
    return json.loads(p.stdout)


def is_png(path) -> bool:
    path = Path(path)
    return path.is_file() and path.stat().st_size > 100 and path.read_bytes()[:8] == PNG_MAGIC


def read_csv(path):
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    return rows[0], rows[1:]


def complete_data_lines(text: str) -> list[str]:
    """The data lines of a CSV text that end with a newline (header dropped)."""
    lines = text.splitlines(keepends=True)
    return [ln for ln in lines[1:] if ln.endswith("\n")]


def assert_same_except_wall_time(path_a, path_b):
    ha, ra = read_csv(path_a)
    hb, rb = read_csv(path_b)
    assert ha == hb
    assert len(ra) == len(rb)
    wall = ha.index("wall_time_s")
    for i, (a, b) in enumerate(zip(ra, rb)):
        a2 = [v for j, v in enumerate(a) if j != wall]
        b2 = [v for j, v in enumerate(b) if j != wall]
        assert a2 == b2, f"row {i} differs:\n{a}\n{b}"


def same_value(a, b) -> bool:
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return a == b


def assert_rows_equal(rows_a, rows_b):
    assert len(rows_a) == len(rows_b)
    for i, (a, b) in enumerate(zip(rows_a, rows_b)):
        assert set(a) == set(b)
        diff = {c: (a[c], b[c]) for c in a if c != "wall_time_s" and not same_value(a[c], b[c])}
        assert not diff, f"row {i} ({a['k_amp']}, {a['psi_deg']}) differs: {diff}"


def stored_points(out: Path) -> dict[str, dict]:
    """point_hash -> row of every point committed to DIR/sweep.sqlite (read by plain sqlite3)."""
    import sqlite3

    path = Path(out) / "sweep.sqlite"
    if not path.exists():
        return {}
    db = sqlite3.connect(f"file:{path}?mode=ro", uri=True, timeout=10)
    try:
        return {h: json.loads(r) for h, r in db.execute("SELECT point_hash, row FROM points")}
    except sqlite3.OperationalError:  # the schema is not there yet
        return {}
    finally:
        db.close()


def run_and_kill(args, out: Path, stderr_path: Path, timeout=120, min_points=1, delay=0.0) -> dict[str, dict]:
    """Start a sweep in its own session, SIGKILL the whole session once its store
    holds ``min_points`` finished points (then ``delay`` seconds more), and return
    the stored points at the kill."""
    with open(stderr_path, "w") as err:
        proc = subprocess.Popen([EXE, *map(str, args)], stdout=subprocess.DEVNULL, stderr=err,
                                start_new_session=True)
    pgid = proc.pid
    deadline = time.monotonic() + timeout
    try:
        while proc.poll() is None and time.monotonic() < deadline:
            if len(stored_points(out)) >= min_points:
                time.sleep(delay)
                os.killpg(pgid, signal.SIGKILL)
                break
            time.sleep(0.003)
        else:
            if proc.poll() is None:
                os.killpg(pgid, signal.SIGKILL)
        proc.wait(timeout=30)
    finally:
        # Reap the whole session (Dask worker processes included).
        t_end = time.monotonic() + 15
        while time.monotonic() < t_end:
            try:
                os.killpg(pgid, signal.SIGKILL)
            except ProcessLookupError:
                break
            time.sleep(0.05)
    assert proc.returncode == -signal.SIGKILL, (
        f"the sweep was not killed midway (exit {proc.returncode}); stderr:\n{stderr_path.read_text()}"
    )
    return stored_points(out)


def energy_balance_residual(res, jump, reach: int = 2) -> tuple[float, int]:
    """The worst relative residual of KE(t_k+2) - KE(t_k) = integral of (joint power + load power)
    (Simpson over two samples, relative to the integral of the absolute powers), and how many windows
    were tested. A window starting at k is skipped where any of jump[k : k + reach] is set (a load
    may jump there, which Simpson's rule cannot integrate)."""
    import numpy as np

    t, ke = res.t, res.kinetic_energy
    pw = res.power + res.load_power
    apw = np.abs(res.power) + np.abs(res.load_power)
    worst, tested = 0.0, 0
    for k in range(0, len(t) - 2, 2):
        if any(jump[k : k + reach]):
            continue
        h = t[k + 2] - t[k]
        integral = h / 6 * (pw[k] + 4 * pw[k + 1] + pw[k + 2])
        scale = h / 6 * (apw[k] + 4 * apw[k + 1] + apw[k + 2])
        worst = max(worst, abs(ke[k + 2] - ke[k] - integral) / scale)
        tested += 1
    return worst, tested


def discontinuity_mask(res):
    """True between samples k and k+1 when the fluke force may jump there:
    a change of branch or a sign flip of v_perp on the plate (alpha wraps at +-pi)."""
    import numpy as np

    return (res.branch[1:] != res.branch[:-1]) | (np.abs(np.diff(res.alpha)) > math.pi)


def have_dask() -> bool:
    """Whether dask.distributed is importable (the Dask backend's tests are skipped otherwise)."""
    try:
        import dask.distributed  # noqa: F401  (probe only)
    except ImportError:
        return False
    return True


def momenta(robot, q, u):
    """Linear momentum, angular momentum about the mass centre, the mass centre, and natural scales
    of the first two (the links' mass centres: O1 for the head, G2..GN for the others)."""
    import numpy as np

    n = robot.links
    m, inertia = np.asarray(robot.robot.mass), np.asarray(robot.robot.inertia)
    names = list(robot.model.point_names)
    gi = [names.index("O1")] + [names.index(f"G{i}") for i in range(2, n + 1)]
    pos = robot.model.positions(q, robot.p)[gi]
    vel = robot.model.velocities(q, u, robot.p)[gi]
    P = (m[:, None] * vel).sum(0)
    rc = (m[:, None] * pos).sum(0) / m.sum()
    d = pos - rc
    H = (m * (d[:, 0] * vel[:, 1] - d[:, 1] * vel[:, 0])).sum() + (inertia * u[2:]).sum()
    speed = np.linalg.norm(vel, axis=1)
    return P, H, rc, (m * speed).sum(), (m * speed * np.linalg.norm(d, axis=1)).sum() + (inertia * np.abs(u[2:])).sum()


# --------------------------------------------------------------------------
# hostile cases (issue 22): one line on stderr, small disks, read-only directories, processes
# --------------------------------------------------------------------------
def error_lines(stderr: str) -> list[str]:
    return [ln for ln in stderr.splitlines() if ln.strip() and not ln.startswith("notice:")]


def assert_one_line(p, code: int, *needles: str) -> str:
    """A CompletedProcess (or (returncode, stderr)) that failed with ``code`` and one line on stderr
    naming every needle, without a traceback; returns the line."""
    rc, err = (p.returncode, p.stderr) if hasattr(p, "returncode") else p
    assert rc == code, (rc, err[-3000:])
    assert "Traceback" not in err and "internal error" not in err, err
    lines = error_lines(err)
    assert len(lines) == 1, err
    for n in needles:
        assert n in lines[0], (n, lines[0])
    return lines[0]


def run_main(capsys, args) -> tuple[int, str]:
    """robodolphin's command line in this process: (exit code, stderr)."""
    from robodolphin import cli

    rc = cli.main([str(a) for a in args])
    return rc, capsys.readouterr().err


def _mount(args) -> bool:
    import shutil

    if os.geteuid() != 0 or shutil.which("mount") is None:
        return False
    return subprocess.run(["mount", *args], capture_output=True).returncode == 0


@contextlib.contextmanager
def small_disk(path: Path, size: str, readonly: bool = False):
    """A tmpfs of ``size`` (e.g. "24k") mounted at ``path`` (read-only when asked): a real full disk or
    read-only file system, as CI (root on Debian) has them.  Skipped where mounting is not allowed."""
    import pytest

    path = Path(path)
    path.mkdir(parents=True, exist_ok=True)
    opts = f"size={size}" + (",ro" if readonly else "")
    if not _mount(["-t", "tmpfs", "-o", opts, "tmpfs", str(path)]):
        pytest.skip("needs root and the right to mount a small tmpfs (a full disk, a read-only directory)")
    try:
        yield path
    finally:
        subprocess.run(["umount", "-l", str(path)], capture_output=True)


def resize_disk(path: Path, size: str) -> None:
    assert _mount(["-o", f"remount,size={size}", str(path)]), f"cannot resize the tmpfs at {path}"


def processes_with(text: str) -> list[tuple[int, str]]:
    """Live processes (not zombies) whose command line contains ``text``: (pid, command line)."""
    out = []
    for d in Path("/proc").glob("[0-9]*"):
        try:
            cmd = (d / "cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
            state = (d / "stat").read_text().rsplit(")", 1)[1].split()[0]
        except OSError:
            continue
        if text in cmd and state != "Z" and int(d.name) != os.getpid():
            out.append((int(d.name), cmd))
    return out


def wait_for(predicate, timeout: float = 60.0, every: float = 0.01) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(every)
    return False


def stall_once(marker: str, evaluate, first_index: int, chunk: list) -> list:
    """A Dask chunk for the worker-death test: the first worker to start a chunk after the first one
    computes one point, writes its pid to ``marker`` and waits there to be killed (the test sends
    SIGKILL to that pid); every other call, the chunk's rerun on another worker included, is
    ``evaluate`` itself.  A module-level function, so Dask pickles it by name."""
    if first_index > 0:
        try:
            fd = os.open(marker, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
        except FileExistsError:
            pass
        else:
            evaluate(first_index, chunk[:1])
            os.write(fd, str(os.getpid()).encode())
            os.close(fd)
            time.sleep(300)
            raise RuntimeError("the test did not kill this worker")
    return evaluate(first_index, chunk)
