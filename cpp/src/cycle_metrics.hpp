// The figures of a run's last period (docs/model.md §8): torque amplitudes, peak |alpha| and
// mean joint power, from an integrator's dense output (extrema refined on the interpolant) or
// from the recorded samples; the run's summary; the settle time.
#pragma once

#include <cmath>
#include <cstddef>
#include <functional>
#include <vector>

#include "robodolphin/dynamics.hpp"
#include "robodolphin/simulate.hpp"
#include "robodolphin/spatial_dynamics.hpp"

namespace robodolphin {

// The last period's figures from the dense output.
struct CycleFigures {
  std::vector<double> lo, hi;  // per joint: least and greatest torque
  double peak_alpha = 0.0;     // max |alpha|
  double tip_lo = 0.0, tip_hi = 0.0;  // least and greatest y of the trailing tip J_N
  // Integrals over the period: the joint power, its positive and absolute parts joint by
  // joint, and the switched load's force in N: x (the planar fluke's thrust), y and z (the
  // spatial chain's, whose thrust is along the cycle's mean velocity, known only after it).
  double energy = 0.0, positive_energy = 0.0, absolute_energy = 0.0, impulse_x = 0.0, span = 0.0;
  double impulse_y = 0.0, impulse_z = 0.0;
  std::vector<double> amplitude() const {
    std::vector<double> a(lo.size());
    for (std::size_t k = 0; k < a.size(); ++k) a[k] = hi[k] >= lo[k] ? 0.5 * (hi[k] - lo[k]) : 0.0;
    return a;
  }
};

// One accepted step of the last period, up to an event: the part of the step in that period
// and the branch it used.
struct CycleSpan {
  double lo, hi;
  hydro::Regime regime;
  int surface;
};

// The values the figures take at one instant: first those whose extrema are wanted, tau_k,
// -tau_k (k < joints), |alpha|, y_tip, -y_tip (cycle_extrema(joints) of them), then those
// integrated: the joint power, its positive and absolute parts, the switched load's x, y and z
// force in N (kCycleIntegrals of them), last each joint's power p_k (joints of them: where one
// changes sign inside a step, max(p_k, 0) and |p_k| kink there and the parts' quadrature splits
// the step).  Each integral and extremum is summed or refined on its own, so adding one leaves
// the others' values bit for bit.
constexpr int kCycleIntegrals = 6;
inline int cycle_extrema(int joints) { return 2 * joints + 3; }
inline int cycle_value_count(int joints) { return cycle_extrema(joints) + kCycleIntegrals + joints; }

// The figures of merit's values (docs/model.md §8) of the planar chain: the trailing tip's y
// (and -y, for its extrema), the joint power's positive and absolute parts and the fluke's x force.
inline void merit_values(const Dynamics& d, double* extrema, double* integrands) {
  const double tip = d.tip_y();
  extrema[0] = tip;
  extrema[1] = -tip;
  d.joint_power_parts(integrands[0], integrands[1]);
  integrands[2] = d.switched_force().x;
  integrands[3] = integrands[4] = 0.0;  // in the plane: no y thrust is reported, no z
}
// The spatial chain's: the joint power's parts and the fluke's force in N.  Its tip excursion is
// measured across the cycle's mean velocity, known only after the period: the steady solve takes
// it from a recorded period (spatial_steady.cpp), so no extremum here (zeros).
inline void merit_values(const SpatialDynamics& d, double* extrema, double* integrands) {
  extrema[0] = extrema[1] = 0.0;
  d.joint_power_parts(integrands[0], integrands[1]);
  const Vec3 f = d.switched_force_n();
  integrands[2] = f.x;
  integrands[3] = f.y;
  integrands[4] = f.z;
}

// For the planar and the spatial dynamics alike.
template <class Dyn>
void cycle_values(const Dyn& d, double* v) {
  const int nj = d.links() - 1;
  for (int k = 0; k < nj; ++k) {
    v[k] = d.tau()[k];
    v[nj + k] = -d.tau()[k];
  }
  v[2 * nj] = std::fabs(d.alpha());
  double* w = v + cycle_extrema(nj);
  w[0] = d.joint_power();
  merit_values(d, v + 2 * nj + 1, w + 1);
  for (int k = 0; k < nj; ++k) w[kCycleIntegrals + k] = d.joint_power_of(k);
}

// The figures from the spans' interpolants: value_at(i, s, v) fills cycle_values at time s of
// span i (the driver evaluates its dense output there).  Simpson's rule per step for the
// integrals, the power's positive and absolute parts on the pieces of a step between the sign
// changes of the joints' powers (located by Brent on the interpolant: Simpson across the kink
// of |p_k| errs by O(h^2), 1e-5 of P_abs at the default tolerance); extrema from the step's
// three samples, refined by Brent on the interpolant.
void dense_cycle_figures(const std::vector<CycleSpan>& segs, int joints, double T,
                         const std::function<void(std::size_t, double, double*)>& value_at, CycleFigures& out);

// The summary of a run (period speeds, mean speed, settle time, the last period's figures from
// `dense` when given, else from the samples).
// tip_point (J_N among the model's points) and fluke_link (the switched load's link), or -1 (a
// chain without the figures of merit: they are NaN).
void summarize(SimResult& r, const SimOptions& opt, const std::vector<double>& boundary_x, int links,
               const CycleFigures* dense, int tip_point = -1, int fluke_link = -1);

}  // namespace robodolphin
