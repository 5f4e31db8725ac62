// Right-hand sides of the chain's equations (docs/model.md §4), on a per-run
// workspace: a Dynamics holds scratch buffers sized once for its Robot, so an
// evaluation allocates nothing.  Not thread-safe; use one per thread.
#pragma once

#include <limits>
#include <vector>

#include "robodolphin/actuator.hpp"
#include "robodolphin/gait.hpp"
#include "robodolphin/load.hpp"
#include "robodolphin/params.hpp"

namespace robodolphin {

class Cpg;

class Dynamics {
 public:
  explicit Dynamics(const Robot& robot);

  const Robot& robot() const { return robot_; }
  int links() const { return n_; }
  int speeds() const { return n_ + 2; }

  // Throws std::invalid_argument unless the gait drives this robot's N - 1 joints.
  void check_gait(const FourierGait& gait) const;

  // Prescribed-gait mode.  y = (x, y, theta_1, u_1, u_2, u_3); the joints
  // theta_2..theta_N follow the gait.  Solves the N+2 equations for
  // u_1', u_2', u_3' and the joint torques.  ydot has 6 entries.  A CPG gait (gait.cpg()): y and
  // ydot have its states after those six, and the joints follow its output (docs/model.md §18).
  void prescribed(double t, const double* y, const FourierGait& gait, hydro::Regime regime,
                  double* ydot);

  // Both fixed branches a and b of the switched load (the fluke) at one state (the
  // sliding blend needs both): a by a full evaluation, b from it by linearity in
  // that load's force (about a fifth of an evaluation).  rate_a, rate_b: the
  // switching_rates of each.  Leaves the workspace of branch a.
  void prescribed_pair(double t, const double* y, const FourierGait& gait, hydro::Regime a, hydro::Regime b,
                       double* ydot_a, double* ydot_b, double* rate_a, double* rate_b);

  // Torque-driven mode.  y = (q, u), 2(N+2) entries; tau has N-1 entries.
  void torque_driven(const double* y, const double* tau, hydro::Regime regime, double* ydot);

  // Tracking mode (a robot with actuators; actuator.hpp, docs/model.md §16.1).  y = (q, u, the
  // actuators' states in joint order, the kTrackingEnergies quadratures), tracking_size() entries:
  // each joint's torque from its actuator, closing its loop on the gait's angle and rate at t; the
  // rotors' reflected inertias on the joints' relative rates in M; M u' = F by Cholesky as in the
  // torque-driven mode.  ydot has tracking_size() entries; a CPG gait's states follow them (y and
  // ydot have tracking_size() + gait.cpg_states() entries) and give the reference.
  void tracking(double t, const double* y, const FourierGait& gait, hydro::Regime regime, double* ydot);
  int tracking_size() const { return 2 * (n_ + 2) + actuator_states_ + kTrackingEnergies; }
  int actuator_states() const { return actuator_states_; }
  // The last tracking evaluation's reference angles (theta_ref, per joint) and actuator outputs.
  const std::vector<double>& reference() const { return theta_; }
  const std::vector<ActuatorOutput>& actuator_outputs() const { return act_out_; }

  // The switched load's switching functions at the state of the last evaluation
  // (robodolphin/loads/fluke.hpp lists the fluke's), and how many there are.
  const SwitchedLoad& switched() const { return *switched_; }
  void switching_functions(double* g) const { switched_->switching_functions(sw_, g); }
  // Their time derivatives along the motion of the last evaluation (uses its
  // u'): from the acceleration of the switched load's point H_L (link L)
  //   a_H = (u_1', u_2') - sum_{k <= L} l_k (phi_k'' n_k - phi_k'^2 e_k),
  // l_1 = L_1/2, l_k = L_k (k < L), l_L = h_L L_L.
  void switching_rates(double* gdot) const;
  // The branch the hard switch takes at the state of the last evaluation.
  hydro::Regime hard_branch() const { return switched_->hard_branch(sw_); }
  // Evaluate at (t, y) with the hard switch and leave the switching functions in g.
  void switching_functions_prescribed(double t, const double* y, const FourierGait& gait, double* g);
  void switching_functions_torque(const double* y, double* g);

  // Results of the last evaluation.
  const std::vector<double>& q() const { return q_; }
  const std::vector<double>& u() const { return u_; }
  const std::vector<double>& udot() const { return udot_; }
  const std::vector<double>& tau() const { return tau_; }
  // Loads in the generated order: per link (R_ix, R_iy, T_i), then tau_1..tau_(N-1).
  const std::vector<double>& loads() const { return loads_; }
  const std::vector<double>& mass_matrix() const { return M_; }
  double alpha() const { return sw_.alpha; }
  // Fluke branch of the last evaluation: 0 lift, 1 plate, 2 sliding blend.
  int branch() const { return sw_.branch; }
  // The branches and weight used by Regime::Blend.
  void set_blend(const hydro::BlendSpec& b) { blend_ = b; }
  double kinetic_energy() const;   // 1/2 u^T M u (with added mass: the fluid's kinetic energy included)
  double joint_power() const;      // sum tau_k theta_(k+1)'
  // The joint power's parts joint by joint: sum_k max(tau_k theta_(k+1)', 0) and sum_k |tau_k theta_(k+1)'|, W.
  void joint_power_parts(double& positive, double& absolute) const;
  // Joint k's power tau_k theta_(k+1)' alone, W (the figures split a step where it changes sign).
  double joint_power_of(int k) const { return tau_[k] * (u_[3 + k] - u_[2 + k]); }
  // The switched load's force at the last evaluation (the blend while sliding), frame N, N.
  hydro::Vec2 switched_force() const { return sw_.force; }
  // The lateral (y) position of the chain's trailing tip J_N at the last evaluation, m.
  double tip_y() const;
  int tip_point() const { return tip_point_; }  // J_N's index among the model's points
  double load_power() const;       // sum R_i . v_Hi + T_i phi_i'
  // The dissipative loads' (drag) power at the last evaluation, never positive; computed only
  // while power tracking is on (the default; the integrators turn it off between outputs).
  double drag_power() const { return dissipated_; }
  void set_power_tracking(bool on) { track_power_ = on; }
  // Positions of every point of the model (2 per point, GeneratedModel order).
  void positions(std::vector<double>& pos) const;

 private:
  void set_prescribed_state(double t, const double* y, const FourierGait& gait);
  void eval_gait(double t, const FourierGait& gait);  // theta_, dtheta_, ddtheta_ at t (cached)
  void eval_cpg(const Cpg& cpg, const double* s);     // theta_, dtheta_, ddtheta_ from the CPG's state s
  void set_free_state(const double* y);                // q_, u_ from y = (q, u)
  // The reduced 3x3 system of the prescribed mode, factored by prescribed().
  struct Fac {
    double i0 = 1, i1 = 1, i2 = 1, l10 = 0, l20 = 0, l21 = 0;  // 1/pivots and the unit-lower factor
  } fac_;
  void solve3(double r0, double r1, double r2, double* x) const;
  template <int NU>
  void reduce_and_solve();
  void compute_loads(hydro::Regime regime);
  void add_inertia();

  const Robot& robot_;
  const GeneratedModel& model_;
  int n_;
  // sc_: sin/cos of the absolute angles; vh_: velocities of O1, H2..HN.
  std::vector<double> q_, u_, udot_, tau_, loads_, M_, F_, sc_, vh_, theta_, dtheta_, ddtheta_, b_;
  std::vector<double> cpg_rates_;  // the CPG's state rates at the last evaluation (a CPG gait)
  std::vector<double> Ma_, Fa_;  // scratch of the inertia contributions (the added mass)
  std::vector<double> arm_;      // l_k of switching_rates
  int tip_point_ = -1;           // J_N among the model's points
  mutable std::vector<double> pos_;  // scratch of tip_y
  // The active loads, in application order; the switched one; the inertia contributions.
  std::vector<const Load*> force_loads_, inertia_loads_;
  const SwitchedLoad* switched_;
  int switched_link_;
  PlanarMotion motion_;
  SwitchState sw_;
  std::vector<double> fill_;  // the loads vector before the loads add: -0.0 where one writes, +0.0 elsewhere
  // The actuators (none: the ideal one), the offsets of their states in y, their last outputs.
  std::vector<const Actuator*> act_;
  std::vector<int> act_off_;
  std::vector<ActuatorOutput> act_out_;
  int actuator_states_ = 0;
  double dissipated_ = 0.0;
  bool track_power_ = true;
  double gait_t_ = std::numeric_limits<double>::quiet_NaN();  // time of the cached gait values
  unsigned long gait_cached_ = 0;  // FourierGait::id() of the cached values
  hydro::BlendSpec blend_;
};

}  // namespace robodolphin
