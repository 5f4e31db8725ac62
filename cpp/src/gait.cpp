#include "robodolphin/gait.hpp"

#include "robodolphin/cpg.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <stdexcept>
#include <string>

namespace robodolphin {

FourierGait::FourierGait(double omega, int harmonics, std::vector<double> coeffs)
    : omega_(omega), harmonics_(harmonics), coeffs_(std::move(coeffs)) {
  if (!std::isfinite(omega) || omega <= 0)
    throw std::invalid_argument("gait omega must be finite and > 0 rad/s, got " + std::to_string(omega));
  if (harmonics < 0) throw std::invalid_argument("gait harmonics must be >= 0");
  const std::size_t width = 2 * static_cast<std::size_t>(harmonics) + 1;
  if (coeffs_.empty() || coeffs_.size() % width != 0)
    throw std::invalid_argument("gait coefficients must be joints x (2*harmonics+1) = k x " +
                                std::to_string(width) + ", got " + std::to_string(coeffs_.size()));
  for (double c : coeffs_)
    if (!std::isfinite(c)) throw std::invalid_argument("gait coefficients must be finite");
  joints_ = static_cast<int>(coeffs_.size() / width);
  // Per harmonic k two rows of width_ (3 J rounded up to even) values, the
  // coefficients of cos(k w t) and sin(k w t) in (theta_j, theta_j'/w, -theta_j''/w^2):
  //   P = (a, k b, k^2 a) and Q = (b, -k a, k^2 b) for each joint j.
  width_ = (3 * joints_ + 1) / 2 * 2;
  table_.assign(2 * static_cast<std::size_t>(harmonics) * width_, 0.0);
  for (int k = 1; k <= harmonics; ++k) {
    double* P = table_.data() + 2 * static_cast<std::size_t>(k - 1) * width_;
    double* Q = P + width_;
    for (int j = 0; j < joints_; ++j) {
      const double a = coeffs_[j * width + 2 * k - 1], b = coeffs_[j * width + 2 * k];
      P[3 * j] = a;
      P[3 * j + 1] = k * b;
      P[3 * j + 2] = double(k) * k * a;
      Q[3 * j] = b;
      Q[3 * j + 1] = -k * a;
      Q[3 * j + 2] = double(k) * k * b;
    }
  }
  static std::atomic<unsigned long> next_id{1};
  id_ = next_id++;
}

double FourierGait::period() const { return 2.0 * M_PI / omega_; }

namespace {

// acc[i] += sum_k P_k[i] cos(k w t) + Q_k[i] sin(k w t) over i < W (W > 0 fixed
// at compile time: one short vectorizable loop per harmonic).
template <int Wc>
void harmonic_sums(int H, int Wr, const double* __restrict row, double c1, double s1, double* __restrict out) {
  const int W = Wc > 0 ? Wc : Wr;
  double acc[Wc > 0 ? Wc : 1];
  double* a = Wc > 0 ? acc : out;  // a local array the compiler keeps in registers
  for (int i = 0; i < W; ++i) a[i] = 0.0;
  double ck = 1.0, sk = 0.0;
  for (int k = 1; k <= H; ++k, row += 2 * W) {
    const double cn = ck * c1 - sk * s1;
    sk = sk * c1 + ck * s1;
    ck = cn;
    for (int i = 0; i < W; ++i) a[i] += row[i] * ck + row[W + i] * sk;
  }
  if (Wc > 0)
    for (int i = 0; i < W; ++i) out[i] = a[i];
}

// The 3-joint chain's width (10), also compiled for AVX2 and picked at run time
// (gait.cpp is compiled without FMA contraction: both versions round alike).
__attribute__((target_clones("avx2", "default"))) void harmonic_sums10(int H, const double* __restrict row,
                                                                        double c1, double s1,
                                                                        double* __restrict out) {
  double a[10] = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
  double ck = 1.0, sk = 0.0;
  for (int k = 1; k <= H; ++k, row += 20) {
    const double cn = ck * c1 - sk * s1;
    sk = sk * c1 + ck * s1;
    ck = cn;
    for (int i = 0; i < 10; ++i) a[i] += row[i] * ck + row[10 + i] * sk;
  }
  for (int i = 0; i < 10; ++i) out[i] = a[i];
}

}  // namespace

void FourierGait::eval(double t, double* theta, double* theta_dot, double* theta_ddot) const noexcept {
  const int H = harmonics_, W = 2 * H + 1, J = joints_;
  const double wt = omega_ * t;
  const double c1 = std::cos(wt), s1 = std::sin(wt);
  // theta = a0 + sum v_k, theta' = w sum k (b_k c_k - a_k s_k), theta'' = -w^2 sum k^2 v_k,
  // v_k = a_k c_k + b_k s_k, with cos/sin(k w t) by the angle-addition recurrence.
  constexpr int kMax = 48;
  double stack[kMax];
  std::vector<double> heap;
  double* acc = stack;
  if (width_ > kMax) {
    heap.assign(width_, 0.0);
    acc = heap.data();
  }
  const double* row = table_.data();
  switch (width_) {
    case 4: harmonic_sums<4>(H, width_, row, c1, s1, acc); break;
    case 6: harmonic_sums<6>(H, width_, row, c1, s1, acc); break;
    case 10: harmonic_sums10(H, row, c1, s1, acc); break;
    case 12: harmonic_sums<12>(H, width_, row, c1, s1, acc); break;
    case 16: harmonic_sums<16>(H, width_, row, c1, s1, acc); break;
    default: harmonic_sums<0>(H, width_, row, c1, s1, acc); break;
  }
  const double w2 = omega_ * omega_;
  for (int j = 0; j < J; ++j) {
    theta[j] = coeffs_[j * W] + acc[3 * j];
    theta_dot[j] = omega_ * acc[3 * j + 1];
    theta_ddot[j] = -w2 * acc[3 * j + 2];
  }
}

namespace {

// c[0..W) <- k (c shifted by psi): a cos(k(wt+psi)) + b sin(k(wt+psi)) regrouped on cos(kwt), sin(kwt).
void shift_series(double* f, int harmonics, double k_amp, double psi) {
  f[0] *= k_amp;
  for (int k = 1; k <= harmonics; ++k) {
    const double a = f[2 * k - 1], b = f[2 * k];
    const double ck = std::cos(k * psi), sk = std::sin(k * psi);
    f[2 * k - 1] = k_amp * (a * ck + b * sk);
    f[2 * k] = k_amp * (b * ck - a * sk);
  }
}

void check_fluke_modification(double k_amp, double psi) {
  if (!std::isfinite(k_amp) || k_amp < 0)
    throw std::invalid_argument("k_amp must be finite and >= 0, got " + std::to_string(k_amp));
  if (!std::isfinite(psi)) throw std::invalid_argument("psi must be finite");
}

}  // namespace

FourierGait FourierGait::with_fluke(double k_amp, double psi) const {
  check_fluke_modification(k_amp, psi);
  std::vector<double> c = coeffs_;
  shift_series(c.data() + (joints_ - 1) * (2 * harmonics_ + 1), harmonics_, k_amp, psi);
  return FourierGait(omega_, harmonics_, std::move(c));
}

FourierGait FourierGait::with_fluke_pitch(double k_amp, double psi) const {
  check_fluke_modification(k_amp, psi);
  if (k_amp == 1.0 && psi == 0.0) return *this;
  const int W = 2 * harmonics_ + 1;
  // S_{N-1} = theta_2 + ... + theta_{N-1}, summed in joint order from 0 (as robodolphin.gait does).
  std::vector<double> prev(W, 0.0), s(W);
  for (int j = 0; j + 1 < joints_; ++j)
    for (int i = 0; i < W; ++i) prev[i] += coeffs_[j * W + i];
  const double* f = coeffs_.data() + (joints_ - 1) * W;
  for (int i = 0; i < W; ++i) s[i] = prev[i] + f[i];  // S_N
  shift_series(s.data(), harmonics_, k_amp, psi);
  std::vector<double> c = coeffs_;
  double* out = c.data() + (joints_ - 1) * W;
  for (int i = 0; i < W; ++i) out[i] = s[i] - prev[i];
  return FourierGait(omega_, harmonics_, std::move(c));
}

FourierGait FourierGait::with_fluke(double k_amp, double psi, FlukeReference reference) const {
  return reference == FlukeReference::Pitch ? with_fluke_pitch(k_amp, psi) : with_fluke(k_amp, psi);
}

FourierGait FourierGait::with_bias(const std::vector<double>& bias) const {
  if (bias.size() != static_cast<std::size_t>(joints_))
    throw std::invalid_argument("gait bias needs one entry per joint (" + std::to_string(joints_) + "), got " +
                                std::to_string(bias.size()));
  std::vector<double> c = coeffs_;
  const int W = 2 * harmonics_ + 1;
  for (int j = 0; j < joints_; ++j) {
    if (!std::isfinite(bias[j])) throw std::invalid_argument("gait bias must be finite");
    c[j * W] += bias[j];
  }
  return FourierGait(omega_, harmonics_, std::move(c));
}

FourierGait FourierGait::with_sinusoid(int joint, double amplitude, double phase) const {
  if (joint < 0 || joint >= joints_)
    throw std::invalid_argument("joint must be in [0, " + std::to_string(joints_ - 1) + "], got " +
                                std::to_string(joint));
  if (!std::isfinite(amplitude) || !std::isfinite(phase))
    throw std::invalid_argument("the sinusoid's amplitude and phase must be finite");
  if (harmonics_ < 1) throw std::invalid_argument("a sinusoid needs a gait of at least one harmonic");
  std::vector<double> c = coeffs_;
  const int W = 2 * harmonics_ + 1;
  std::fill(c.begin() + joint * W, c.begin() + (joint + 1) * W, 0.0);
  c[joint * W + 1] = amplitude * std::sin(phase);
  c[joint * W + 2] = amplitude * std::cos(phase);
  return FourierGait(omega_, harmonics_, std::move(c));
}

FourierGait FourierGait::sinusoids(double omega, const std::vector<double>& amplitude,
                                   const std::vector<double>& phase) {
  if (amplitude.size() != phase.size() || amplitude.empty())
    throw std::invalid_argument("sinusoid gait: amplitude and phase need one entry per joint");
  std::vector<double> c;
  for (std::size_t j = 0; j < amplitude.size(); ++j)
    c.insert(c.end(), {0.0, amplitude[j] * std::sin(phase[j]), amplitude[j] * std::cos(phase[j])});
  return FourierGait(omega, 1, std::move(c));
}

FourierGait FourierGait::from_cpg(std::shared_ptr<const Cpg> cpg) {
  if (!cpg) throw std::invalid_argument("from_cpg needs a CPG");
  FourierGait g(cpg->omega(), cpg->harmonics(), cpg->locked_coefficients());
  g.cpg_ = std::move(cpg);
  return g;
}

int FourierGait::cpg_states() const { return cpg_ ? cpg_->states() : 0; }

FlukeReference fluke_reference_from_name(const std::string& name) {
  if (name == "joint") return FlukeReference::Joint;
  if (name == "pitch") return FlukeReference::Pitch;
  throw std::invalid_argument("fluke_reference must be \"joint\" or \"pitch\", got \"" + name + "\"");
}

const char* fluke_reference_name(FlukeReference reference) {
  return reference == FlukeReference::Pitch ? "pitch" : "joint";
}

}  // namespace robodolphin
