#include "system.hpp"

namespace robodolphin {

template <class Dyn>
SystemOf<Dyn>::SystemOf(const typename Traits::Robot& robot, const FourierGait& g, const SimOptions& o,
                        const TorqueTable* tt)
    : dyn(robot), gait(g), opt(o), table(tt),
      mode(tt ? Mode::TorqueDriven : Traits::tracking(robot) ? Mode::Tracking : Mode::Prescribed),
      tau_in(robot.links() - 1, 0.0) {
  Traits::start(dyn, g);
  n = prescribed() ? Traits::kPrescribedState : tracking() ? Traits::tracking_state(dyn) : Traits::torque_state(dyn);
  if (mode != Mode::TorqueDriven) {  // a CPG gait's states after the chain's (docs/model.md §18.3)
    cpg_states = g.cpg_states();
    n += cpg_states;
  }
  scratch.resize(n);
  f_a.resize(n);
  f_b.resize(n);
  const auto& s = robot.switched();
  roots = s.surfaces();
  for (int k = 0; k < roots; ++k) surfaces[k] = s.surface(k);
}

template <class Dyn>
void SystemOf<Dyn>::branch_rates(double t, const double* y, int k) {
  double rate[kMaxRoots], g[kMaxRoots];
  if (prescribed()) {
    double rate_b[kMaxRoots];
    dyn.prescribed_pair(t, y, gait, surfaces[k].a, surfaces[k].b, f_a.data(), f_b.data(), rate, rate_b);
    gdot_a = rate[k];
    gdot_b = rate_b[k];
    dyn.switching_functions(g);
    g_now = g[k];
    return;
  }
  eval(t, y, surfaces[k].a, f_a.data());
  dyn.switching_rates(rate);
  gdot_a = rate[k];
  eval(t, y, surfaces[k].b, f_b.data());
  dyn.switching_rates(rate);
  gdot_b = rate[k];
  dyn.switching_functions(g);
  g_now = g[k];
}

template <class Dyn>
typename SystemOf<Dyn>::R SystemOf<Dyn>::after_root(double t, const double* y, const int* dir) {
  if (regime == R::Blend) {
    // gdot_a reaching 0: branch a stops pushing into the surface, the state
    // leaves into a's side; likewise for b.
    return dir[0] != 0 ? surfaces[surface].a : surfaces[surface].b;
  }
  int k = -1;
  for (int j = 0; j < roots && k < 0; ++j)
    if (dir[j] != 0) k = j;
  if (k < 0) return regime_at(t, y);
  const Surface& s = surfaces[k];
  // s_a > 0: branch a's flow moves into a's side (g > 0); s_b < 0: b's into b's.
  branch_rates(t, y, k);
  if (gdot_a < 0 && gdot_b > 0) {
    surface = k;
    return R::Blend;
  }
  if (gdot_a >= 0 && gdot_b >= 0) return s.a;
  if (gdot_a <= 0 && gdot_b <= 0) return s.b;
  // Both flows leave the surface: keep going the way the crossing went.
  return dir[k] > 0 ? s.a : s.b;
}

template struct SystemOf<Dynamics>;
template struct SystemOf<SpatialDynamics>;

}  // namespace robodolphin
