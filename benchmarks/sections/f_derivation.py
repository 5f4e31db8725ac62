"""Benchmark section f: derivation and emission per N (benchmarks/README.md)."""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile

from common import ROOT, Setup, fmt_s

KEY = 'f_derivation'
TITLE = 'derivation and emission per N'


_DERIVE_SNIPPET = r"""
import json, sys, time
sys.path.insert(0, sys.argv[1])
t0 = time.perf_counter()
import derive.emit as e
t_import = time.perf_counter() - t0
inner = e.derive
spent = {}
def timed_derive(*a, **k):
    t = time.perf_counter()
    try:
        return inner(*a, **k)
    finally:
        spent["derive"] = time.perf_counter() - t
e.derive = timed_derive
t0 = time.perf_counter()
c0 = time.process_time()
m = e.write_model(int(sys.argv[2]), sys.argv[3])
total = time.perf_counter() - t0
cpu = time.process_time() - c0
print(json.dumps({"import_s": t_import, "total_s": total, "cpu_s": cpu, "derive_s": spent.get("derive"),
                  "ops": m["operations_after_cse"], "sympy": m["sympy"]}))
"""


def run(S: Setup, quick: bool, nproc: int = 1) -> dict:
    ns = [2, 3, 4] if quick else [2, 3, 4, 6, 8]
    out = {"method": "derive.emit.write_model(N, tmpdir) in a fresh interpreter per N", "per_N": {}}
    figs = []
    for n in ns:
        with tempfile.TemporaryDirectory() as tmp:
            p = subprocess.run([sys.executable, "-c", _DERIVE_SNIPPET, str(ROOT), str(n), tmp],
                               capture_output=True, text=True)
        if p.returncode != 0:
            raise RuntimeError(f"derivation N={n} failed: {p.stderr.strip()[-2000:]}")
        d = json.loads(p.stdout.strip().splitlines()[-1])
        d["emit_s"] = d["total_s"] - d["derive_s"] if d.get("derive_s") is not None else None
        out["per_N"][str(n)] = d
        ops = d["ops"]
        figs.append([f"derive + emit N = {n}",
                     f"{fmt_s(d['total_s'])} (derive {fmt_s(d['derive_s'])}, emit {fmt_s(d['emit_s'])}); "
                     f"ops after CSE: M {ops.get('mass_matrix')}, F {ops.get('forcing')}, "
                     f"fused M+F {ops.get('mass_forcing_sc')}"])
    out["figures"] = figs
    return out
