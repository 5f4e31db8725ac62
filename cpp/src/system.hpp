// The ODE an integrator sees (docs/model.md §6): the state, the switched load's branch frozen
// between located switching instants, and Filippov sliding on a switching surface.
//
// The switched load (the fluke: robodolphin/loads/fluke.hpp) has switching surfaces g_k = 0, each
// with the branch on either side.  A pure branch is kept while the integrator steps; a root of
// the branch's bounding surfaces stops the step and the branch on the other side is chosen.
// When both neighbouring branches push the state into the surface (with the defaults the lift
// branch drives |alpha| past alpha_stall while the plate branch drives it back, and the paper's
// plate force pins v_perp = 0 like dry friction) the hard switch chatters; its small-step limit,
// to which the RK4 reference converges, is Filippov's solution: the force is w F_a + (1 - w) F_b
// with w chosen so that the state stays on the surface.  w is exact because the state derivative
// is affine in the switched load's force at a fixed state.
#pragma once

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "joint_stops.hpp"
#include "robodolphin/dynamics.hpp"
#include "robodolphin/simulate.hpp"
#include "robodolphin/spatial_dynamics.hpp"

namespace robodolphin {

// What the switched system needs of a chain's dynamics beyond their shared members: its robot
// type, the size of its prescribed-mode state, and its torque-driven calls (the spatial chain's
// scheduled loads read the time).
template <class Dyn>
struct ChainTraits;
template <>
struct ChainTraits<Dynamics> {
  using Robot = robodolphin::Robot;
  static constexpr int kPrescribedState = 6;
  static void torque(Dynamics& d, double, const double* y, const double* tau, hydro::Regime r, double* ydot) {
    d.torque_driven(y, tau, r, ydot);
  }
  static void torque_roots(Dynamics& d, double, const double* y, double* g) { d.switching_functions_torque(y, g); }
  static void start(Dynamics&, const FourierGait&) {}
  static int torque_state(const Dynamics& d) { return 2 * d.speeds(); }
  // The tracking mode (actuators on the joints, docs/model.md §16.1).
  static bool tracking(const Robot& r) { return r.tracking(); }
  static void track(Dynamics& d, double t, const double* y, const FourierGait& g, hydro::Regime r, double* ydot) {
    d.tracking(t, y, g, r, ydot);
  }
  static int tracking_state(const Dynamics& d) { return d.tracking_size(); }
};
template <>
struct ChainTraits<SpatialDynamics> {
  using Robot = SpatialRobot;
  static constexpr int kPrescribedState = SpatialDynamics::kPrescribedState;
  static void torque(SpatialDynamics& d, double t, const double* y, const double* tau, hydro::Regime r,
                     double* ydot) {
    d.torque_driven(t, y, tau, r, ydot);
  }
  static void torque_roots(SpatialDynamics& d, double t, const double* y, double* g) {
    d.switching_functions_torque(t, y, g);
  }
  static void start(SpatialDynamics& d, const FourierGait& g) { d.set_schedule_frequency(g.omega()); }
  static int torque_state(const SpatialDynamics& d) { return d.state_size(false); }
  // No actuators on a spatial chain yet: never the tracking mode.
  static bool tracking(const SpatialRobot&) { return false; }
  static void track(SpatialDynamics&, double, const double*, const FourierGait&, hydro::Regime, double*) {
    throw std::logic_error("the spatial chain has no tracking mode");
  }
  static int tracking_state(const SpatialDynamics&) { return 0; }
};

template <class Dyn>
struct SystemOf {
  using R = hydro::Regime;
  using Surface = SwitchedLoad::Surface;
  using Traits = ChainTraits<Dyn>;
  static constexpr int kMaxRoots = SwitchedLoad::kMaxSurfaces;

  Dyn dyn;
  const FourierGait& gait;
  const SimOptions& opt;
  const TorqueTable* table;  // torque-driven mode when set
  const JointStops* stops = nullptr;  // the control-step API's joint stops and damping (joint_stops.hpp), added to the table's torques
  Mode mode;                 // Prescribed, TorqueDriven (table) or Tracking (the robot's actuators)
  R regime = R::Lift;
  int surface = 0;  // while sliding (regime == Blend)
  double gdot_a = 0.0, gdot_b = 0.0, g_now = 0.0;
  std::vector<double> tau_in, scratch, f_a, f_b;
  int n;
  int cpg_states = 0;          // a CPG gait's states, the last ones of the state
  int roots;                   // the switched load's surfaces
  Surface surfaces[kMaxRoots];
  bool track_power = false;    // the dissipated power at every evaluation, not only at outputs

  // Baumgarte-style pull back onto the surface while sliding (1/s): keeps
  // integration error from drifting the state off g = 0.
  static constexpr double kSlideStabilization = 200.0;

  SystemOf(const typename Traits::Robot& robot, const FourierGait& g, const SimOptions& o, const TorqueTable* tt);

  int size() const { return n; }
  bool prescribed() const { return mode == Mode::Prescribed; }
  bool tracking() const { return mode == Mode::Tracking; }

  void eval(double t, const double* y, R r, double* ydot) {
    if (prescribed()) {
      dyn.prescribed(t, y, gait, r, ydot);
    } else if (tracking()) {
      Traits::track(dyn, t, y, gait, r, ydot);
    } else {
      table->eval(t, tau_in.data());
      if (stops) stops->add(y, tau_in.data());
      Traits::torque(dyn, t, y, tau_in.data(), r, ydot);
    }
  }

  void stall(double t, const double* y, double* g) {
    if (prescribed())
      dyn.switching_functions_prescribed(t, y, gait, g);
    else
      Traits::torque_roots(dyn, t, y, g);
  }

  // dg_k/dt under both branches bordering surface k (fills f_a, f_b) and g_k.
  void branch_rates(double t, const double* y, int k);

  // Returns false when the derivative is not finite.  While sliding, the
  // derivative is the blend of the two branches' (exact: affine in the switched
  // load's force); outputs = true also leaves the blended loads and torques in dyn.
  bool rhs(double t, const double* y, double* ydot, bool outputs = false) {
    dyn.set_power_tracking(outputs || track_power);
    if (regime != R::Blend) {
      eval(t, y, regime, ydot);
    } else {
      branch_rates(t, y, surface);
      const double denom = gdot_a - gdot_b;
      double w = denom != 0.0 ? (-kSlideStabilization * g_now - gdot_b) / denom : 0.5;
      w = std::min(1.0, std::max(0.0, w));
      if (outputs) {
        dyn.set_blend({surfaces[surface].a, surfaces[surface].b, w});
        eval(t, y, R::Blend, ydot);
      } else {
        for (int i = 0; i < n; ++i) ydot[i] = w * f_a[i] + (1.0 - w) * f_b[i];
      }
    }
    for (int i = 0; i < n; ++i)
      if (!std::isfinite(ydot[i])) return false;
    return true;
  }

  // Root functions: the surfaces bounding the current branch (the others are
  // held at a constant so they cannot fire); while sliding, the two branches'
  // rates (sliding ends when either stops pushing into the surface).
  void hold_others(double* g, double value) const {
    for (int k = 0; k < roots; ++k)
      if (surfaces[k].a != regime && surfaces[k].b != regime) g[k] = value;
  }
  void sliding_roots(double* g) const {
    g[0] = gdot_a;
    g[1] = gdot_b;
    for (int k = 2; k < roots; ++k) g[k] = 1.0;
  }
  void roots_at(double t, const double* y, double* g) {
    if (regime == R::Blend) {
      branch_rates(t, y, surface);
      sliding_roots(g);
      return;
    }
    stall(t, y, g);
    hold_others(g, 1.0);
  }

  // The root functions at the state of the last rhs() call (no evaluation):
  // a one-step method reads them after its last stage, which is the step's end (FSAL).
  void cached_roots(double* g) const {
    if (regime == R::Blend) {
      sliding_roots(g);
      return;
    }
    dyn.switching_functions(g);
    hold_others(g, 1.0);
  }

  // Rates of the root functions at the last rhs() call (for the graze check
  // of the one-step methods): dg/dt of the bounding surfaces, 0 for the others;
  // all 0 while sliding (no check there).
  void cached_rates(double* r) const {
    for (int k = 0; k < roots; ++k) r[k] = 0.0;
    if (regime == R::Blend) return;
    dyn.switching_rates(r);
    hold_others(r, 0.0);
  }

  // The branch the hard switch picks at (t, y).
  R regime_at(double t, const double* y) {
    double g[kMaxRoots];
    stall(t, y, g);
    return dyn.hard_branch();
  }

  // The branch after a located root (dir: the crossing directions, SUNDIALS' convention).
  R after_root(double t, const double* y, const int* dir);
};

using System = SystemOf<Dynamics>;
using SpatialSystem = SystemOf<SpatialDynamics>;

}  // namespace robodolphin
