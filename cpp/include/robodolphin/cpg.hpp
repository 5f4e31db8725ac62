// A central pattern generator (CPG) for the prescribed joints (docs/model.md §18): a chain of
// coupled phase oscillators, Ijspeert-style, with critically damped amplitude and offset dynamics,
// one oscillator per joint, whose phase drives that joint's fitted periodic shape.  Its states are
// integrated as extra ODE states beside the chain's (Dynamics::prescribed and ::tracking):
//
//   theta_i' = 2 pi f + sum_{j = i +- 1} w r_j sin(theta_j - theta_i - phi_ij),  phi_ij = phi_j - phi_i
//   r_i''    = a (a/4 (A - r_i) - r_i')             (amplitude, 1 = the fitted wave's)
//   x_i''    = b (b/4 (X_i - x_i) - x_i'),  X_i = c0_i + delta_i   (offset, rad)
//   q_i      = x_i + r_i g_i(theta_i),   g_i(theta) = the fitted joint profile less its mean, at
//              the phase theta - phi_i, phi_i the phase of its fundamental (atan2(a_1, b_1)).
//
// At the locked state (theta_i = 2 pi f t + phi_i, r_i = A, x_i = X_i, rates 0) the coupling
// vanishes and q_i(t) = X_i + A (c_i(2 pi f t) - c0_i): with f the fitted frequency, A = 1, delta = 0
// the fitted gait exactly.  The drive (f, A, delta) is constant during a run; a new drive (a
// controller's command between control steps) is a new Cpg (with_drive) and a new gait
// (FourierGait::with_cpg) run from the previous run's end state.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "robodolphin/params.hpp"

namespace robodolphin {

class FourierGait;

// What the CPG is driven by (constant during a run).
struct CpgDrive {
  double frequency = 1.0;       // f, Hz, in (0, 20]
  double amplitude = 1.0;       // A, the fitted wave's amplitude = 1, in [0, 10]
  std::vector<double> offset;   // delta_i, rad, per joint (empty: all 0), each in [-pi/2, pi/2]
};

// Its constants.
struct CpgParams {
  double coupling = 20.0;        // w, rad/s, in [0, 1000]
  double amplitude_rate = 10.0;  // a, 1/s, in (0, 1000]: r settles as (1 + a t/2) exp(-a t/2)
  double offset_rate = 10.0;     // b, 1/s, in (0, 1000]
};

// Where a run without the CPG's states in its y0 starts them.
enum class CpgStart { Rest = 0, Locked = 1 };
CpgStart cpg_start_from_name(const std::string& name);  // "rest", "locked"; throws naming them
const char* cpg_start_name(CpgStart start);

class Cpg {
 public:
  // shape: the fitted gait (its coefficients give g_i and c0_i; its own omega is not used).
  // Throws std::invalid_argument naming the parameter and its range.
  Cpg(const FourierGait& shape, CpgParams params, CpgDrive drive, CpgStart start = CpgStart::Rest);

  int joints() const { return joints_; }
  int harmonics() const { return harmonics_; }
  // The state: [theta (J, rad), r (J), r' (J, 1/s), x (J, rad), x' (J, rad/s)].
  int states() const { return 5 * joints_; }
  const CpgDrive& drive() const { return drive_; }
  const CpgParams& params() const { return params_; }
  CpgStart start() const { return start_; }
  const std::vector<double>& phase() const { return phi_; }  // phi_i, rad
  const std::vector<double>& mean() const { return mean_; }   // c0_i, rad
  double omega() const;                                        // 2 pi f, rad/s

  // The same shape and constants under another drive, or another start.
  std::shared_ptr<const Cpg> with_drive(const CpgDrive& drive) const;
  std::shared_ptr<const Cpg> with_start(CpgStart start) const;

  // s' at the state s (states() entries each).
  void rates(const double* s, double* sdot) const;
  // The joint angles q_i, rates q_i' and accelerations q_i'' at the state s (q'' from the
  // oscillator equations, exact: docs/model.md §18.2); sdot: when given, the rates are left there.
  void output(const double* s, double* q, double* qd, double* qdd, double* sdot = nullptr) const;
  // The start state at time t: rest (theta_i = phi_i, r = r' = x = x' = 0: the joints straight and
  // still) or the locked state.
  void start_state(double t, double* s) const;
  void locked_state(double t, double* s) const;
  // The locked output as a Fourier gait (omega = 2 pi f; harmonics scaled by A, means X_i).
  std::vector<double> locked_coefficients() const;

 private:
  // g_i, g_i', g_i'' at theta (coefficients shifted by phi_i: alpha_k cos k theta + beta_k sin k theta).
  void shape(int i, double theta, double& g, double& dg, double& ddg) const;

  int joints_, harmonics_;
  CpgParams params_;
  CpgDrive drive_;
  CpgStart start_;
  std::vector<double> coeffs_;   // the shape's coefficients, joints x (2H + 1)
  std::vector<double> shifted_;  // joints x 2H: (alpha_k, beta_k)
  std::vector<double> phi_, mean_;
};

// The [gait] keys of the CPG (cpp/src/cpg_params.cpp; in parameter_specs()): gait.generator and
// gait.cpg_*.  cpg_selected: gait.generator = "cpg".  make_cpg: the CPG on the shapes of `shape`
// (the commanded gait) under those keys, f = cpg_frequency_ratio x the shape's frequency; throws
// std::invalid_argument naming the key.
std::vector<ParamSpec> cpg_specs();
bool cpg_selected(const ParamSet& params);
std::shared_ptr<const Cpg> make_cpg(const FourierGait& shape, const ParamSet& params);

}  // namespace robodolphin
