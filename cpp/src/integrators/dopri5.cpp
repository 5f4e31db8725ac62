// Dormand-Prince 5(4) with dense output (Boost.Odeint) for the one-step driver: the default
// integrator.
#include <array>
#include <vector>

#include "../onestep.hpp"
#include "dopri5_method.hpp"

namespace robodolphin {
namespace {

template <class Dyn>
void run_chain(RunOf<Dyn>& run) {
  constexpr int K = ChainTraits<Dyn>::kPrescribedState;
  if (run.sys.size() == K)
    run_onestep<OdeintDopri5<std::array<double, K>>>(run);
  else
    run_onestep<OdeintDopri5<std::vector<double>>>(run);
}

}  // namespace

void run_dopri5(Run& run) { run_chain(run); }
void run_dopri5_spatial(SpatialRun& run) { run_chain(run); }

}  // namespace robodolphin
