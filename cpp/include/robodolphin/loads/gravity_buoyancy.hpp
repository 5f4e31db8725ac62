// Gravity and buoyancy on every link of a spatial chain (docs/model.md §15.5).  Link i's weight
// m_i g acts down at G_i, its buoyancy rho V_i g up at its centre of buoyancy B_i = G_i + b_i; with
// Y_i = [y]_i, N's vertical in A_i (the second row of R_i), at H_i in A_i:
//   F_i = (rho V_i - m_i) g Y_i,
//   T_i = (G_i - H_i) x F_i + b_i x (rho V_i g Y_i),   G_i - H_i = (h_i - c_i) L_i x_i (0 for the head).
// m_i > 0 kg (robot.mass), g >= 0 m/s^2 (hydro.g), rho > 0 kg/m^3 (hydro.rho), V_i >= 0 m^3
// (hydro.volume; [] = the rule V_i = m_i / rho: every link neutrally buoyant, as the planar model
// assumes), b_i = (hydro.cb_x[i], hydro.cb_y[i], 0) m in A_i ([] = the rule: (0, hydro.d) for the
// head, 0 for the other links).  With the rules this is the planar head buoyancy moment of §5.4 in
// pitch, -m_1 g d sin(phi_1), and its roll twin; net buoyancy (a volume above or below the rule)
// makes the robot rise or sink.  hydro.buoyancy = false: no weight and no buoyancy (they cancel).
// A maneuver's ramp (robodolphin/ramp.hpp) adds dB_i s(t) Y_i at B_i (a volume change rho g dV_i):
//   dF_i = dB_i s Y_i,   dT_i = ((G_i - H_i) + b_i) x dF_i.
#pragma once

#include <vector>

#include "robodolphin/spatial_load.hpp"

namespace robodolphin {

class GravityBuoyancy : public SpatialLoad {
 public:
  struct Link {
    double net = 0.0;      // (rho V - m) g, N: the net upward force
    double buoyant = 0.0;  // rho V g, N
    Vec3 arm;              // G_i - H_i in A_i, m
    Vec3 centre;           // b_i = B_i - G_i in A_i, m
  };
  GravityBuoyancy(bool on, std::vector<Link> links);
  const char* name() const override { return "gravity_buoyancy"; }
  // On even when no link is active, for a maneuver's buoyancy ramp (which adds nothing otherwise).
  bool applies_force() const override { return on_; }
  void apply(const SpatialMotion& m, SpatialLoads& out) const override;
  void entries(int links, std::vector<int>& out) const override;
  // Link i's (force, moment) at H_i in A_i for N's vertical Y in A_i.
  void wrench(int i, Vec3 Y, Vec3& force, Vec3& moment) const;
  const std::vector<Link>& links() const { return links_; }

 private:
  bool on_;
  std::vector<Link> links_;
  std::vector<int> active_;
};

}  // namespace robodolphin
