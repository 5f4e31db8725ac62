"""Benchmark section g: NumPy/SciPy reference vs C++ (benchmarks/README.md)."""

from __future__ import annotations

import numpy_reference as nr
from common import ATOL, RTOL, Setup, _core, fmt_s, median, rel, timed

KEY = 'g_numpy_reference'
TITLE = 'NumPy/SciPy reference vs C++'


def _params_match(cfg: dict, params: dict) -> bool:
    merged = dict(cfg["robot"])
    merged.update(cfg["hydro"])
    return all(merged.get(k) == v for k, v in params.items())


def run(S: Setup, quick: bool, nproc: int = 1) -> dict:
    periods = 10.0 if quick else 60.0
    reps = 2 if quick else 5
    params = nr.load_params()
    out = {"periods": periods, "rtol": RTOL, "atol": ATOL, "method": "solve_ivp DOP853 with events",
           "gait": "fitted default gait (robodolphin.config.gait(cfg), k_amp=1, psi=0)",
           "same_parameters": _params_match(S.cfg, params),
           "variant": "quick (10 periods)" if quick else "full (60 periods)"}
    # C++ core, same process, same run (50 samples per period, like the reference's output)
    _core.simulate(S.robot, S.gait, periods=periods, rtol=RTOL, atol=ATOL)
    walls, cpus = [], []
    for _ in range(reps):
        w, c, cres = timed(_core.simulate, S.robot, S.gait, periods=periods, rtol=RTOL, atol=ATOL,
                        samples_per_period=50)
        walls.append(w)
        cpus.append(c)
    cpp_wall = median(walls)
    # C++ with 400 samples per period for the torque amplitudes (the reference's dense 400)
    dense = _core.simulate(S.robot, S.gait, periods=periods, rtol=RTOL, atol=ATOL, samples_per_period=400)
    model = nr.ReferenceModel(params)
    ref_gait = nr.gait_callable(S.gait_py)
    w_ref, c_ref, (ref, ginfo) = timed(nr.simulate_retrying_guard, model, ref_gait, periods, S.gait_py.omega,
                                rtol=RTOL, atol=ATOL, amp_samples=400)
    cpp_speed = float(dense["mean_speed"])
    cpp_tau = [float(v) for v in dense["torque_amplitude"]]
    out.update({
        "cpp_wall_s_median": cpp_wall, "cpp_wall_s_all": walls, "cpp_rhs_evals": int(cres["rhs_evals"]),
        "cpp_cpu_s_median": median(cpus), "numpy_wall_s": w_ref, "numpy_cpu_s": c_ref,
        "ratio_cpu_time": c_ref / median(cpus) if median(cpus) > 0 else None, "numpy_integration_s": float(ref["integration_time"]),
        "numpy_nfev": int(ref["nfev"]), "numpy_dynamics_evals": int(ref["n_rhs"]),
        "numpy_us_per_dynamics_eval": 1e6 * float(ref["integration_time"]) / max(1, int(ref["n_rhs"])),
        "numpy_segments": int(ref["n_segments"]), "numpy_guard": ginfo["guard"],
        "numpy_failed_guards": ginfo["failed_guards"],
        "ratio_numpy_over_cpp": w_ref / cpp_wall,
        "ratio_integration_only": float(ref["integration_time"]) / cpp_wall,
        "cpp_mean_speed_from_rest": cpp_speed, "numpy_mean_speed_from_rest": float(ref["mean_u1"]),
        "mean_speed_rel_diff": rel(ref["mean_u1"], cpp_speed),
        "cpp_torque_amplitude": cpp_tau,
        "numpy_torque_amplitude": [float(v) for v in ref["torque_amplitudes"]],
        "torque_amplitude_rel_diff": rel(ref["torque_amplitudes"], cpp_tau),
        "last_period_speed_cpp": float(dense["period_mean_speed"][-1]),
        "last_period_speed_numpy": float(ref["period_mean_speeds"][-1]),
    })
    tr = ", ".join(f"{v:.1e}" for v in out["torque_amplitude_rel_diff"])
    note = "" if not ginfo["failed_guards"] else (
        f" [reference needed guard={ginfo['guard']:g}; {len(ginfo['failed_guards'])} offsets hit 'no progress']")
    out["figures"] = [
        [f"NumPy/SciPy reference vs C++, {periods:g} periods, rtol 1e-8",
         f"{fmt_s(w_ref)} vs {fmt_s(cpp_wall)}: ratio {out['ratio_numpy_over_cpp']:.0f}x "
         f"({out['numpy_dynamics_evals']} vs {out['cpp_rhs_evals']} RHS evals, "
         f"{out['numpy_us_per_dynamics_eval']:.0f} us per NumPy RHS){note}"],
        ["  agreement: mean speed from rest",
         f"{out['numpy_mean_speed_from_rest']:.7f} vs {cpp_speed:.7f} m/s (rel {out['mean_speed_rel_diff']:.1e})"],
        ["  agreement: torque amplitudes (last period)",
         " / ".join(f"{a:.4f}" for a in out["numpy_torque_amplitude"]) + " vs "
         + " / ".join(f"{a:.4f}" for a in cpp_tau) + f" N m (rel {tr})"],
    ]
    return out
