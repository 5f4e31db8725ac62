// A maneuver's ramp (docs/model.md §15.12): steering inputs moved from their configured values by
// `delta` over [start, start + duration] inside the right-hand side, as a continuous function of
// time (not a restart with new parameters):
//   input(t) = configured(t) + delta s(x),   x = clamp((t - start) / duration, 0, 1),
//   s(x) = 10 x^3 - 15 x^4 + 6 x^5   (the quintic smootherstep).
// s is C2: s' = s'' = 0 at both ends.  A joint bias enters the prescribed joint angles, whose
// second derivative is in the head's equations (M_hh a = F_h - M_hj theta''), so a C1 ramp (the
// cubic smoothstep) would make the right-hand side jump at the ramp's ends; with s the joints'
// accelerations, and so the right-hand side, stay continuous.  Spatial chains, prescribed mode.
#pragma once

#include <vector>

namespace robodolphin {

struct InputRamp {
  double start = 0.0;     // t_switch, s (finite)
  double duration = 0.0;  // t_ramp, s (> 0 when the ramp is active)
  // Per joint, rad, added to theta_j (gait.bias_deg's change); empty: the gait is not ramped.
  std::vector<double> bias;
  // The flippers' deflection change (starboard, port), rad, added to their schedules; empty: none.
  std::vector<double> flippers;
  // Per link, N: the net buoyancy's change rho g dV_i (hydro.volume's), up at B_i; empty: none.
  std::vector<double> buoyancy;

  bool active() const { return !bias.empty() || !flippers.empty() || !buoyancy.empty(); }
  // Throws std::invalid_argument naming the field and its range (joints: the gait's).
  void check(int joints) const;
  void check_links(int links) const;
  // s and its time derivatives at t (1/s, 1/s^2).
  void blend(double t, double& s, double& s_dot, double& s_ddot) const;
  double value(double t) const;
};

}  // namespace robodolphin
