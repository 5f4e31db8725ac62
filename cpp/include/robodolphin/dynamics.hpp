// Right-hand sides of the chain's equations (docs/model.md §4), on a per-run
// workspace: a Dynamics holds scratch buffers sized once for its Robot, so an
// evaluation allocates nothing.  Not thread-safe; use one per thread.
#pragma once

#include <limits>
#include <vector>

#include "robodolphin/gait.hpp"
#include "robodolphin/hydro.hpp"
#include "robodolphin/params.hpp"

namespace robodolphin {

class Dynamics {
 public:
  explicit Dynamics(const Robot& robot);

  const Robot& robot() const { return robot_; }
  int links() const { return n_; }
  int speeds() const { return n_ + 2; }

  // Prescribed-gait mode.  y = (x, y, theta_1, u_1, u_2, u_3); the joints
  // theta_2..theta_N follow the gait.  Solves the N+2 equations for
  // u_1', u_2', u_3' and the joint torques.  ydot has 6 entries.
  void prescribed(double t, const double* y, const FourierGait& gait, hydro::Regime regime,
                  double* ydot);

  // Both fixed branches a and b of the fluke force at one state (the sliding
  // blend needs both): a by a full evaluation, b from it by linearity in the
  // fluke force (about a fifth of an evaluation).  rate_a, rate_b: the
  // switching_rates of each (3 entries).  Leaves the workspace of branch a.
  void prescribed_pair(double t, const double* y, const FourierGait& gait, hydro::Regime a, hydro::Regime b,
                       double* ydot_a, double* ydot_b, double* rate_a, double* rate_b);

  // Torque-driven mode.  y = (q, u), 2(N+2) entries; tau has N-1 entries.
  void torque_driven(const double* y, const double* tau, hydro::Regime regime, double* ydot);

  // Switching functions of the fluke force at the state of the last evaluation,
  // smooth in the state (no atan2 branch cut):
  //   g[0] = U sin(alpha - alpha_stall)  (lift | plate, v_perp > 0, at alpha = +alpha_stall),
  //   g[1] = U sin(alpha + alpha_stall)  (lift | plate, v_perp < 0, at alpha = -alpha_stall),
  //   g[2] = v_perp                       (plate sign flip, edge-on backward, alpha = pi).
  // Signed functions instead of |alpha| - alpha_stall, because that one dips
  // through zero twice inside one step as alpha sweeps across 0.
  void switching_functions(double* g) const;
  // Their time derivatives along the motion of the last evaluation (uses its
  // u'): from the fluke hydrodynamic centre's acceleration
  //   a_H = (u_1', u_2') - sum_k l_k (phi_k'' n_k - phi_k'^2 e_k),
  // l_1 = L_1/2, l_k = L_k (tail), l_N = h_N L_N.
  void switching_rates(double* gdot) const;
  void stall_functions_prescribed(double t, const double* y, const FourierGait& gait, double* g);
  void stall_functions_torque(const double* y, double* g);

  // Results of the last evaluation.
  const std::vector<double>& q() const { return q_; }
  const std::vector<double>& u() const { return u_; }
  const std::vector<double>& udot() const { return udot_; }
  const std::vector<double>& tau() const { return tau_; }
  // Loads in the generated order: per link (R_ix, R_iy, T_i), then tau_1..tau_(N-1).
  const std::vector<double>& loads() const { return loads_; }
  const std::vector<double>& mass_matrix() const { return M_; }
  double alpha() const { return alpha_; }
  // Fluke branch of the last evaluation: 0 lift, 1 plate, 2 sliding blend.
  int branch() const { return branch_; }
  bool stalled() const { return branch_ == 1; }
  // The branches and weight used by Regime::Blend.
  void set_blend(const hydro::BlendSpec& b) { blend_ = b; }
  double kinetic_energy() const;   // 1/2 u^T M u (with added mass: the fluid's kinetic energy included)
  double joint_power() const;      // sum tau_k theta_(k+1)'
  double load_power() const;       // sum R_i . v_Hi + T_i phi_i'
  double drag_power() const;       // head + tail drag only (never positive)
  // Positions of every point of the model (2 per point, GeneratedModel order).
  void positions(std::vector<double>& pos) const;

 private:
  void set_prescribed_state(double t, const double* y, const FourierGait& gait);
  // The reduced 3x3 system of the prescribed mode, factored by prescribed().
  struct Fac {
    double i0 = 1, i1 = 1, i2 = 1, l10 = 0, l20 = 0, l21 = 0;  // 1/pivots and the unit-lower factor
  } fac_;
  void solve3(double r0, double r1, double r2, double* x) const;
  template <int NU>
  void reduce_and_solve();
  void compute_loads(hydro::Regime regime);
  void add_added_mass();

  const Robot& robot_;
  const GeneratedModel& model_;
  int n_;
  // sc_: sin/cos of the absolute angles; vh_: velocities of O1, H2..HN.
  std::vector<double> q_, u_, udot_, tau_, loads_, M_, F_, sc_, vh_, theta_, dtheta_, ddtheta_, b_;
  std::vector<double> Ma_, Fa_;  // the added mass's share of M and F (robots with added mass only)
  std::vector<double> drag_force_;  // per link, the drag share of R_i (for drag_power)
  std::vector<double> arm_;         // l_k of switching_rates
  double cos_stall_ = 1.0, sin_stall_ = 0.0;
  double gait_t_ = std::numeric_limits<double>::quiet_NaN();  // time of the cached gait values
  unsigned long gait_cached_ = 0;  // FourierGait::id() of the cached values
  double alpha_ = 0.0;
  int branch_ = 0;
  hydro::BlendSpec blend_;
  double fluke_v_par_ = 0.0, fluke_v_perp_ = 0.0;
};

}  // namespace robodolphin
