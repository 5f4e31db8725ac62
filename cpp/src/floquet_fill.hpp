// The steady solvers' one Floquet tail (docs/model.md §8.1, §15.9): a converged result's monodromy
// and multipliers from its one-period map at out.z.  The planar solver (steady.cpp) and the spatial
// one (spatial_steady.cpp) differ only in the map they pass.
#pragma once

#include <string>

#include "robodolphin/floquet.hpp"
#include "robodolphin/simulate.hpp"
#include "robodolphin/steady.hpp"

namespace robodolphin {

// Out: a steady result (z, monodromy, floquet_modulus, floquet_angle, floquet_max_modulus,
// stability, message).  n: the map's dimension.  A failed integration of the map leaves no
// multipliers and says why in out.message (the cycle itself stands); a cancel is rethrown.
template <class Out>
void set_floquet(Out& out, const PeriodMapFn& map, int n, const SteadyOptions& so) {
  try {
    out.monodromy = monodromy(map, out.z, so.floquet_step);
    const Floquet f = floquet_multipliers(out.monodromy, n, so.floquet_margin);
    out.floquet_modulus = f.modulus;
    out.floquet_angle = f.angle;
    out.floquet_max_modulus = f.max_modulus;
    out.stability = f.stability;
  } catch (const SimulationError& e) {
    if (so.cancel && so.cancel->load()) throw;
    out.monodromy.clear();
    out.message = std::string("no Floquet multipliers: ") + e.what();
  }
}

}  // namespace robodolphin
