// Prescribed joint angles theta_2..theta_N as truncated Fourier series
// (docs/model.md §7).  Coefficient layout per joint, shared with robodolphin.gait:
//   [a0, a1, b1, ..., aH, bH],  theta(t) = a0 + sum_k a_k cos(k w t) + b_k sin(k w t).
#pragma once

#include <memory>
#include <string>
#include <vector>

namespace robodolphin {

class Cpg;

// What the fluke modification (k_amp, psi) acts on: the fluke's joint angle theta_N
// (the default) or its pitch relative to the head, theta_2 + ... + theta_N.
enum class FlukeReference { Joint = 0, Pitch = 1 };
// "joint", "pitch"; throws std::invalid_argument naming them.
FlukeReference fluke_reference_from_name(const std::string& name);
const char* fluke_reference_name(FlukeReference reference);

class FourierGait {
 public:
  // coeffs: joints x (2H+1), row-major.  Throws std::invalid_argument on a
  // non-positive or non-finite omega, a size mismatch, or non-finite coefficients.
  FourierGait(double omega, int harmonics, std::vector<double> coeffs);

  int joints() const { return joints_; }
  int harmonics() const { return harmonics_; }
  double omega() const { return omega_; }
  double period() const;
  const std::vector<double>& coeffs() const { return coeffs_; }
  // Unique per constructed profile (copies share it: same coefficients); lets
  // a workspace cache evaluations without trusting object addresses.
  unsigned long id() const { return id_; }

  // theta, theta_dot, theta_ddot of every joint at time t (arrays of joints()).
  // cos/sin(k w t) by the angle-addition recurrence: one sin/cos pair per call.
  void eval(double t, double* theta, double* theta_dot, double* theta_ddot) const noexcept;

  // The last (fluke) joint replaced by k_amp * theta_N(t + psi / omega), exactly on
  // the coefficients; the other joints unchanged.  Throws for k_amp < 0 or non-finite input.
  FourierGait with_fluke(double k_amp, double psi) const;

  // The fluke's pitch relative to the head, S_N = theta_2 + ... + theta_N, replaced by
  // k_amp * S_N(t + psi / omega), with theta_2..theta_{N-1} unchanged:
  //   theta'_N(t) = k_amp S_N(t + psi / omega) - S_{N-1}(t)   (docs/model.md §7.5).
  // Exact on the coefficients; (1, 0) returns the gait unchanged, bit for bit.
  FourierGait with_fluke_pitch(double k_amp, double psi) const;

  // with_fluke or with_fluke_pitch by the reference (gait.fluke_reference).
  FourierGait with_fluke(double k_amp, double psi, FlukeReference reference) const;

  // Every joint's profile plus its constant bias_j (rad; one entry per joint), exactly on the a0
  // coefficients: a joint's offset (gait.bias_deg, docs/model.md §15.10).
  FourierGait with_bias(const std::vector<double>& bias) const;

  // Joint j's (0-based) profile replaced by its own sinusoid amplitude sin(omega t + phase) (rad):
  // a yaw or roll joint's lateral motion (gait.lateral_amp_deg, gait.lateral_phase_deg).
  FourierGait with_sinusoid(int joint, double amplitude, double phase) const;

  // theta_j = amplitude_j sin(omega t + phase_j): one harmonic per joint.
  static FourierGait sinusoids(double omega, const std::vector<double>& amplitude,
                               const std::vector<double>& phase);

  // The gait a CPG generates (docs/model.md §18): its coefficients are the CPG's locked output
  // (omega = 2 pi f), what eval() gives; the prescribed and tracking modes integrate the CPG's
  // states beside the chain's and take the joints' motion from them instead.  The modifications
  // above (with_fluke, ...) return a plain Fourier gait: apply them to the CPG's shape.
  static FourierGait from_cpg(std::shared_ptr<const Cpg> cpg);
  // The CPG (null for a plain Fourier gait) and its state count (0 without).
  const std::shared_ptr<const Cpg>& cpg() const { return cpg_; }
  int cpg_states() const;

 private:
  double omega_;
  int harmonics_;
  int joints_;
  std::vector<double> coeffs_;
  // eval's coefficient table (see gait.cpp): per harmonic two rows of width_ values.
  std::vector<double> table_;
  int width_ = 0;
  unsigned long id_;
  std::shared_ptr<const Cpg> cpg_;
};

}  // namespace robodolphin
