// Right-hand sides of a spatial chain's equations (docs/model.md §14.9, §15.7) on a per-run
// workspace, beside the planar Dynamics with the members the switched system uses.  Scratch
// buffers are sized once for the robot: an evaluation allocates nothing.  Not thread-safe.
//
// Prescribed mode: y = (r, q, v, w) (13 entries: O1 in N, the head's quaternion, its velocity
// and angular velocity in A_1); the joints follow the gait.  The head's accelerations solve the
// 6x6 system M_hh a = F_h - M_hj theta'' (F with tau = 0) and the torques are outputs,
// tau = M_jh a + M_jj theta'' - F_j.  Torque-driven mode: y = (q, u) of the model (2N + 11
// entries), M u' = F by Cholesky.  In both, the quaternion follows
//   q' = 1/2 q (x) (0, w) + 1/2 lambda (1 - |q|^2) q,   lambda = kQuaternionStabilization,
// whose second term makes |q| = 1 attracting without changing the rotation (the model uses q/|q|).
#pragma once

#include <limits>
#include <vector>

#include "robodolphin/gait.hpp"
#include "robodolphin/spatial_robot.hpp"

namespace robodolphin {

struct BiasSchedule;  // robodolphin/heading.hpp

class SpatialDynamics {
 public:
  // 1/s: the quaternion's norm error decays as exp(-lambda t) (d|q|^2/dt = lambda (1 - |q|^2) |q|^2),
  // 0.1 s to 1/e here, slow beside the integrators' steps and fast beside a gait period (0.45 s
  // for the paper's robot).
  static constexpr double kQuaternionStabilization = 10.0;
  static constexpr int kPrescribedState = 13;

  explicit SpatialDynamics(const SpatialRobot& robot);

  const SpatialRobot& robot() const { return robot_; }
  int links() const { return n_; }
  int speeds() const { return nu_; }
  int coords() const { return nu_ + 1; }
  int state_size(bool prescribed) const { return prescribed ? kPrescribedState : 2 * nu_ + 1; }

  void check_gait(const FourierGait& gait) const;
  // The gait's angular frequency, for the scheduled loads of the torque-driven mode.
  void set_schedule_frequency(double omega) { motion_.omega = omega; }
  // The controller's hook: per scheduled input (flippers: starboard, port deflection, rad), or
  // nullptr for the schedules.  The array must outlive the evaluations.
  void set_controls(const double* controls) { motion_.controls = controls; }
  // A maneuver's ramp (robodolphin/ramp.hpp; prescribed mode): its bias on the gait's joint angles
  // and its flipper deflections.  nullptr: none.  The ramp must outlive the evaluations.
  void set_ramp(const InputRamp* ramp) {
    ramp_ = ramp && ramp->active() ? ramp : nullptr;
    motion_.ramp = ramp_;
    gait_t_ = std::numeric_limits<double>::quiet_NaN();
  }

  // The heading loop's bias schedule (robodolphin/heading.hpp; prescribed mode), added to its joint's
  // angle after the ramp; nullptr: none.  It must outlive the evaluations; ramps appended to it
  // must start after every time evaluated so far (the cached angles stay valid).
  void set_schedule(const BiasSchedule* schedule) {
    schedule_ = schedule;
    gait_t_ = std::numeric_limits<double>::quiet_NaN();
  }
  // The prescribed state at t alone (joint angles with the ramp and the schedule), for positions().
  void set_pose(double t, const double* y, const FourierGait& gait) { set_prescribed_state(t, y, gait); }

  void prescribed(double t, const double* y, const FourierGait& gait, hydro::Regime regime, double* ydot);
  // Both fixed branches a and b of the fluke at one state: a by a full evaluation, b from it by
  // linearity in the fluke's force (its generalized force on the head by the head's Jacobian of
  // H_N, the head's factorization reused).  Leaves the workspace of branch a.
  void prescribed_pair(double t, const double* y, const FourierGait& gait, hydro::Regime a, hydro::Regime b,
                       double* ydot_a, double* ydot_b, double* rate_a, double* rate_b);
  void torque_driven(double t, const double* y, const double* tau, hydro::Regime regime, double* ydot);

  const SpatialSwitchedLoad& switched() const { return *switched_; }
  void switching_functions(double* g) const { switched_->switching_functions(sw_, g); }
  // Their rates along the motion of the last evaluation, from the acceleration of H_L.
  void switching_rates(double* gdot) const;
  hydro::Regime hard_branch() const { return switched_->hard_branch(sw_); }
  void switching_functions_prescribed(double t, const double* y, const FourierGait& gait, double* g);
  void switching_functions_torque(double t, const double* y, double* g);

  // Results of the last evaluation.
  const std::vector<double>& q() const { return q_; }
  const std::vector<double>& u() const { return u_; }
  const std::vector<double>& udot() const { return udot_; }
  const std::vector<double>& tau() const { return tau_; }
  // Per link (F_i at H_i, T_i) in A_i, then tau_1..tau_(N-1).
  const std::vector<double>& loads() const { return loads_; }
  const std::vector<double>& mass_matrix() const { return M_; }
  const std::vector<double>& rotations() const { return RN_; }  // 9 per link, A_i in N
  const std::vector<double>& link_velocities() const { return vh_; }
  const std::vector<double>& link_rates() const { return w_; }
  double alpha() const { return sw_.alpha; }
  int branch() const { return sw_.branch; }
  void set_blend(const hydro::BlendSpec& b) { blend_ = b; }
  // The acceleration of the point s x_L on link L (0-based), and the rate of its velocity's
  // components in A_L (a - w_L x v), both in A_L, from the last evaluation's u and u'.
  void point_acceleration(int link, double s, Vec3& acceleration, Vec3& component_rate) const;
  double kinetic_energy() const;   // 1/2 u^T M u (with added mass: the fluid's included)
  double joint_power() const;      // sum tau_k theta_(k+1)'
  // The joint power's positive and absolute parts joint by joint: sum max(p_k, 0), sum |p_k|.
  void joint_power_parts(double& positive, double& absolute) const;
  // Joint k's power tau_k theta_k' alone, W (the figures split a step where it changes sign).
  double joint_power_of(int k) const { return tau_[k] * u_[6 + k]; }
  // The switched load's (the fluke's) force of the last evaluation, in N.
  Vec3 switched_force_n() const;
  double load_power() const;       // sum F_i . v_Hi + T_i . w_i
  double drag_power() const { return dissipated_; }
  void set_power_tracking(bool on) { track_power_ = on; }
  // Linear and angular momentum about N's origin, in N (the model's momentum(); body only).
  void momentum(double* out) const;
  void positions(std::vector<double>& pos) const;  // 3 per point of the model, in N

 private:
  void set_prescribed_state(double t, const double* y, const FourierGait& gait);
  void compute_loads(double t, hydro::Regime regime);
  void add_inertia();
  void head_solve();  // the 6x6 factorization and a, the torques
  void solve6(const double* rhs, double* x) const;
  void kinematic_rates(const double* y, double* ydot) const;  // r', q' from y (13 or 2N + 11 layout)

  const SpatialRobot& robot_;
  const SpatialModel& model_;
  int n_, nu_;
  std::vector<double> q_, u_, udot_, tau_, loads_, M_, F_, Ma_, Fa_, sc_, RN_, vh_, vg_, w_, thdd_, th_, thd_;
  std::vector<double> fill_, chol_;  // the loads vector before the loads add; the full Cholesky's factor
  double L6_[36] = {0}, P6_[6] = {0}, D6_[6] = {0};  // the head's LDL^T: unit lower L, pivots, 1 / pivots
  std::vector<const SpatialLoad*> force_loads_, inertia_loads_;
  const SpatialSwitchedLoad* switched_;
  int switched_link_;
  std::vector<double> offset_;  // d_k: the offset of J_k from link k's origin along x_k (d_0 = -L_1/2)
  double switched_offset_ = 0.0;  // H_L from link L's origin along x_L
  SpatialMotion motion_;
  SpatialSwitchState sw_;
  double dissipated_ = 0.0;
  bool track_power_ = true;
  double gait_t_ = std::numeric_limits<double>::quiet_NaN();
  unsigned long gait_cached_ = 0;
  const InputRamp* ramp_ = nullptr;
  const BiasSchedule* schedule_ = nullptr;
  hydro::BlendSpec blend_;
};

}  // namespace robodolphin
