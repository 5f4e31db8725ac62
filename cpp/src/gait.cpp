#include "robodolphin/gait.hpp"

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
  static std::atomic<unsigned long> next_id{1};
  id_ = next_id++;
}

double FourierGait::period() const { return 2.0 * M_PI / omega_; }

void FourierGait::eval(double t, double* theta, double* theta_dot, double* theta_ddot) const noexcept {
  const int H = harmonics_, W = 2 * H + 1;
  const double wt = omega_ * t;
  const double c1 = std::cos(wt), s1 = std::sin(wt);
  for (int j = 0; j < joints_; ++j) {
    theta[j] = coeffs_[j * W];
    theta_dot[j] = 0.0;
    theta_ddot[j] = 0.0;
  }
  double ck = 1.0, sk = 0.0;
  for (int k = 1; k <= H; ++k) {
    const double cn = ck * c1 - sk * s1;
    sk = sk * c1 + ck * s1;
    ck = cn;
    const double kw = k * omega_, kw2 = kw * kw;
    for (int j = 0; j < joints_; ++j) {
      const double a = coeffs_[j * W + 2 * k - 1], b = coeffs_[j * W + 2 * k];
      const double v = a * ck + b * sk;
      theta[j] += v;
      theta_dot[j] += kw * (b * ck - a * sk);
      theta_ddot[j] -= kw2 * v;
    }
  }
}

FourierGait FourierGait::with_fluke(double k_amp, double psi) const {
  if (!std::isfinite(k_amp) || k_amp < 0)
    throw std::invalid_argument("k_amp must be finite and >= 0, got " + std::to_string(k_amp));
  if (!std::isfinite(psi)) throw std::invalid_argument("psi must be finite");
  std::vector<double> c = coeffs_;
  const int W = 2 * harmonics_ + 1;
  double* f = c.data() + (joints_ - 1) * W;
  f[0] *= k_amp;
  for (int k = 1; k <= harmonics_; ++k) {
    // a cos(k(wt+psi)) + b sin(k(wt+psi)) regrouped on cos(kwt), sin(kwt).
    const double a = f[2 * k - 1], b = f[2 * k];
    const double ck = std::cos(k * psi), sk = std::sin(k * psi);
    f[2 * k - 1] = k_amp * (a * ck + b * sk);
    f[2 * k] = k_amp * (b * ck - a * sk);
  }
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

}  // namespace robodolphin
