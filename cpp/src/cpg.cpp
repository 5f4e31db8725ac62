#include "robodolphin/cpg.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "robodolphin/gait.hpp"

namespace robodolphin {

namespace {

void check_range(const char* name, double v, double lo, double hi, bool open_lo, const char* unit) {
  const bool ok = std::isfinite(v) && (open_lo ? v > lo : v >= lo) && v <= hi;
  if (!ok)
    throw std::invalid_argument(std::string(name) + " must be in " + (open_lo ? "(" : "[") + std::to_string(lo) +
                                ", " + std::to_string(hi) + "] " + unit + ", got " + std::to_string(v));
}

void check(const CpgParams& p, const CpgDrive& d, int joints) {
  check_range("cpg frequency", d.frequency, 0.0, 20.0, true, "Hz");
  check_range("cpg amplitude", d.amplitude, 0.0, 10.0, false, "(1 = the fitted wave's)");
  if (!d.offset.empty() && d.offset.size() != static_cast<std::size_t>(joints))
    throw std::invalid_argument("cpg offset needs one entry per joint (" + std::to_string(joints) + ") or none, got " +
                                std::to_string(d.offset.size()));
  for (double o : d.offset) {
    if (!std::isfinite(o) || std::fabs(o) > M_PI / 2)
      throw std::invalid_argument("cpg offset must be in [-pi/2, pi/2] rad per joint, got " + std::to_string(o));
  }
  check_range("cpg coupling", p.coupling, 0.0, 1000.0, false, "rad/s");
  check_range("cpg amplitude_rate", p.amplitude_rate, 0.0, 1000.0, true, "1/s");
  check_range("cpg offset_rate", p.offset_rate, 0.0, 1000.0, true, "1/s");
}

}  // namespace

CpgStart cpg_start_from_name(const std::string& name) {
  if (name == "rest") return CpgStart::Rest;
  if (name == "locked") return CpgStart::Locked;
  throw std::invalid_argument("cpg start must be \"rest\" or \"locked\", got \"" + name + "\"");
}

const char* cpg_start_name(CpgStart start) { return start == CpgStart::Locked ? "locked" : "rest"; }

Cpg::Cpg(const FourierGait& shape, CpgParams params, CpgDrive drive, CpgStart start)
    : joints_(shape.joints()), harmonics_(shape.harmonics()), params_(params), drive_(std::move(drive)),
      start_(start), coeffs_(shape.coeffs()) {
  if (harmonics_ < 1) throw std::invalid_argument("a CPG needs a gait of at least one harmonic");
  check(params_, drive_, joints_);
  if (drive_.offset.empty()) drive_.offset.assign(joints_, 0.0);
  const int H = harmonics_, W = 2 * H + 1;
  phi_.assign(joints_, 0.0);
  mean_.assign(joints_, 0.0);
  shifted_.assign(static_cast<std::size_t>(joints_) * 2 * H, 0.0);
  for (int i = 0; i < joints_; ++i) {
    const double* c = coeffs_.data() + i * W;
    mean_[i] = c[0];
    // The fundamental a_1 cos + b_1 sin = |c_1| sin(w t + phi_i); a joint without one keeps phi_i = 0.
    phi_[i] = (c[1] == 0.0 && c[2] == 0.0) ? 0.0 : std::atan2(c[1], c[2]);
    // g_i(theta) = sum a_k cos k(theta - phi_i) + b_k sin k(theta - phi_i) = sum alpha_k cos k theta + beta_k sin k theta.
    for (int k = 1; k <= H; ++k) {
      const double a = c[2 * k - 1], b = c[2 * k], ck = std::cos(k * phi_[i]), sk = std::sin(k * phi_[i]);
      shifted_[i * 2 * H + 2 * (k - 1)] = a * ck - b * sk;
      shifted_[i * 2 * H + 2 * (k - 1) + 1] = a * sk + b * ck;
    }
  }
}

double Cpg::omega() const { return 2.0 * M_PI * drive_.frequency; }

std::shared_ptr<const Cpg> Cpg::with_drive(const CpgDrive& drive) const {
  check(params_, drive, joints_);
  auto c = std::make_shared<Cpg>(*this);
  c->drive_ = drive;
  if (c->drive_.offset.empty()) c->drive_.offset.assign(joints_, 0.0);
  return c;
}

std::shared_ptr<const Cpg> Cpg::with_start(CpgStart start) const {
  auto c = std::make_shared<Cpg>(*this);
  c->start_ = start;
  return c;
}

void Cpg::shape(int i, double theta, double& g, double& dg, double& ddg) const {
  const int H = harmonics_;
  const double* ab = shifted_.data() + i * 2 * H;
  const double c1 = std::cos(theta), s1 = std::sin(theta);
  double ck = 1.0, sk = 0.0;
  g = dg = ddg = 0.0;
  for (int k = 1; k <= H; ++k) {
    const double cn = ck * c1 - sk * s1;
    sk = sk * c1 + ck * s1;
    ck = cn;
    const double v = ab[2 * k - 2] * ck + ab[2 * k - 1] * sk;
    g += v;
    dg += k * (ab[2 * k - 1] * ck - ab[2 * k - 2] * sk);
    ddg -= double(k) * k * v;
  }
}

void Cpg::rates(const double* s, double* sdot) const {
  const int J = joints_;
  const double* th = s;
  const double* r = s + J;
  const double* rd = s + 2 * J;
  const double* x = s + 3 * J;
  const double* xd = s + 4 * J;
  const double w0 = omega(), w = params_.coupling, a = params_.amplitude_rate, b = params_.offset_rate;
  for (int i = 0; i < J; ++i) {
    double dth = w0;
    // Nearest neighbours; sin(theta_j - theta_i - (phi_j - phi_i)) is 0 at the lock.
    if (i > 0) dth += w * r[i - 1] * std::sin((th[i - 1] - th[i]) - (phi_[i - 1] - phi_[i]));
    if (i + 1 < J) dth += w * r[i + 1] * std::sin((th[i + 1] - th[i]) - (phi_[i + 1] - phi_[i]));
    sdot[i] = dth;
    sdot[J + i] = rd[i];
    sdot[2 * J + i] = a * (0.25 * a * (drive_.amplitude - r[i]) - rd[i]);
    sdot[3 * J + i] = xd[i];
    sdot[4 * J + i] = b * (0.25 * b * (mean_[i] + drive_.offset[i] - x[i]) - xd[i]);
  }
}

void Cpg::output(const double* s, double* q, double* qd, double* qdd, double* sdot) const {
  const int J = joints_;
  double local[5 * 16];
  std::vector<double> heap;
  double* d = sdot;
  if (!d) {
    if (5 * J <= 5 * 16) {
      d = local;
    } else {
      heap.resize(5 * J);
      d = heap.data();
    }
  }
  rates(s, d);
  const double* th = s;
  const double* r = s + J;
  const double* rd = s + 2 * J;
  const double w = params_.coupling;
  for (int i = 0; i < J; ++i) {
    // theta_i'' = sum_j w (r_j' sin D_ij + r_j cos D_ij (theta_j' - theta_i')), D_ij = theta_j - theta_i - phi_ij.
    double ddth = 0.0;
    for (int j = i - 1; j <= i + 1; j += 2) {
      if (j < 0 || j >= J) continue;
      const double D = (th[j] - th[i]) - (phi_[j] - phi_[i]);
      ddth += w * (rd[j] * std::sin(D) + r[j] * std::cos(D) * (d[j] - d[i]));
    }
    double g, dg, ddg;
    shape(i, th[i], g, dg, ddg);
    const double dth = d[i];
    q[i] = s[3 * J + i] + r[i] * g;
    qd[i] = s[4 * J + i] + rd[i] * g + r[i] * dg * dth;
    qdd[i] = d[4 * J + i] + d[2 * J + i] * g + 2.0 * rd[i] * dg * dth + r[i] * (ddg * dth * dth + dg * ddth);
  }
}

void Cpg::locked_state(double t, double* s) const {
  const int J = joints_;
  const double w0 = omega();
  for (int i = 0; i < J; ++i) {
    s[i] = w0 * t + phi_[i];
    s[J + i] = drive_.amplitude;
    s[2 * J + i] = 0.0;
    s[3 * J + i] = mean_[i] + drive_.offset[i];
    s[4 * J + i] = 0.0;
  }
}

void Cpg::start_state(double t, double* s) const {
  if (start_ == CpgStart::Locked) {
    locked_state(t, s);
    return;
  }
  const int J = joints_;
  for (int i = 0; i < 5 * J; ++i) s[i] = 0.0;
  for (int i = 0; i < J; ++i) s[i] = phi_[i];
}

std::vector<double> Cpg::locked_coefficients() const {
  std::vector<double> c = coeffs_;
  const int W = 2 * harmonics_ + 1;
  for (int i = 0; i < joints_; ++i) {
    c[i * W] = mean_[i] + drive_.offset[i];
    for (int k = 1; k < W; ++k) c[i * W + k] *= drive_.amplitude;
  }
  return c;
}

}  // namespace robodolphin
