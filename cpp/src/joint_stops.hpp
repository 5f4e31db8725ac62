// Joint stops and viscous joint damping of the torque-driven planar chain: a force element of the
// control-step API only (docs/model.md §17 (joint stops); the stepper sets it, every other path leaves
// SystemOf::stops null and is unchanged).
//
// Per joint k with angle theta = theta_(k+1) (rad) and rate omega = theta_(k+1)' (rad/s), the
// torque added to the joint's actuator torque is  tau_stop(theta, omega) - c_joint omega  with
//
//   d = theta - theta_lim > 0 (beyond the upper stop):   tau_stop = -max(0, k_stop d + c_stop r(d) omega)
//   d = -theta_lim - theta > 0 (beyond the lower stop):  tau_stop = +max(0, k_stop d - c_stop r(d) omega)
//   |theta| <= theta_lim:                                tau_stop = 0
//   r(d) = min(1, d / kRamp)
//
// theta_lim in (0, pi] rad, k_stop in [0, 1e6] N m/rad, c_stop in [0, 1e6] N m s/rad, c_joint in
// [0, 1e6] N m s/rad.  Why this form: the spring part is zero at the limit; the damper is ramped in
// over the first kRamp of penetration, so the torque is continuous in (theta, omega) everywhere (a
// damper switched on at the limit would jump by c_stop omega there, a discontinuity dopri5 can only
// step through by rejections); the max(0, .) keeps the stop from pulling the joint back in when it
// leaves fast (a stop pushes, never holds).  It is C0, not C1: the kinks at d = 0 and d = kRamp cost
// a rejected step or two, no chattering.  Power: sum_k tau_stop omega (the spring's part returns what
// it stored, the damper's is <= 0) and -c_joint sum_k omega^2 <= 0, integrated by the stepper as
// quadratures apart from the actuators' work.
#pragma once

#include <algorithm>
#include <cmath>

namespace robodolphin {

struct JointStops {
  static constexpr double kRamp = 0.01;  // rad: the damper's ramp-in depth (0.57 deg)
  int joints = 0, nu = 0;                // joints N - 1; speeds N + 2 (y = (q, u), theta_(k+1) = q[3 + k])
  double limit = M_PI, k_stop = 0.0, c_stop = 0.0, c_joint = 0.0;

  bool active() const { return k_stop > 0.0 || c_stop > 0.0 || c_joint > 0.0; }

  static double stop(double theta, double omega, double lim, double k, double c) {
    double d = theta - lim;
    if (d > 0.0) return -std::max(0.0, k * d + c * std::min(1.0, d / kRamp) * omega);
    d = -lim - theta;
    if (d > 0.0) return std::max(0.0, k * d - c * std::min(1.0, d / kRamp) * omega);
    return 0.0;
  }
  double angle(const double* y, int k) const { return y[3 + k]; }
  double rate(const double* y, int k) const { return y[nu + 3 + k] - y[nu + 2 + k]; }

  // tau (joints entries, N m) += the stops' and the damping's torques at the state y.
  void add(const double* y, double* tau) const {
    for (int k = 0; k < joints; ++k) {
      const double w = rate(y, k);
      tau[k] += stop(angle(y, k), w, limit, k_stop, c_stop) - c_joint * w;
    }
  }
  // Their powers at y, W: the stops' sum_k tau_stop omega and the damping's -c_joint sum_k omega^2.
  template <class S>
  void power(const S& y, double& p_stop, double& p_damp) const {
    p_stop = p_damp = 0.0;
    for (int k = 0; k < joints; ++k) {
      const double w = y[nu + 3 + k] - y[nu + 2 + k];
      p_stop += stop(y[3 + k], w, limit, k_stop, c_stop) * w;
      p_damp -= c_joint * w * w;
    }
  }
};

}  // namespace robodolphin
