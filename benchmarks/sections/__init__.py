"""The benchmark sections, in run order: each module has KEY, TITLE and run(S, quick, nproc) -> dict."""

from importlib import import_module

NAMES = ("a_rhs", "b_simulate", "c_sweep_point", "d_full_map", "e_threads", "f_derivation",
         "g_numpy_reference", "h_mujoco", "i_runtime_models", "j_store", "k_integrators", "l_spatial",
         "m_spatial_core", "n_swim_env", "o_startup")


def registry():
    """[(key, title, run)] for every section."""
    out = []
    for name in NAMES:
        mod = import_module(f"sections.{name}")
        out.append((mod.KEY, mod.TITLE, mod.run))
    return out
