#include "robodolphin/spatial_dynamics.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "robodolphin/heading.hpp"
#include "spatial_kinematics.hpp"

namespace robodolphin {

SpatialDynamics::SpatialDynamics(const SpatialRobot& robot)
    : robot_(robot), model_(robot.model()), n_(robot.links()), nu_(robot.links() + 5) {
  const int n = n_, nu = nu_;
  q_.assign(nu + 1, 0.0);
  q_[3] = 1.0;
  u_.assign(nu, 0.0);
  udot_.assign(nu, 0.0);
  tau_.assign(n - 1, 0.0);
  loads_.assign(model_.loads, 0.0);
  M_.assign(nu * nu, 0.0);
  F_.assign(nu, 0.0);
  Ma_.assign(nu * nu, 0.0);
  Fa_.assign(nu, 0.0);
  chol_.assign(nu * nu, 0.0);
  sc_.assign(2 * (n - 1), 0.0);
  RN_.assign(9 * n, 0.0);
  vh_.assign(3 * n, 0.0);
  vg_.assign(3 * n, 0.0);
  w_.assign(3 * n, 0.0);
  th_.assign(n - 1, 0.0);
  thd_.assign(n - 1, 0.0);
  thdd_.assign(n - 1, 0.0);
  for (const auto& l : robot.loads()) {
    if (l->applies_force()) force_loads_.push_back(l.get());
    if (l->adds_inertia()) inertia_loads_.push_back(l.get());
  }
  switched_ = &robot.switched();
  switched_link_ = switched_->link();
  fill_.assign(model_.loads, 0.0);
  std::vector<int> written;
  for (const SpatialLoad* l : force_loads_) l->entries(n, written);
  switched_->entries(n, written);
  for (int k : written) fill_.at(k) = -0.0;
  const RobotParams& r = robot.robot();
  offset_.assign(n, 0.0);
  offset_[0] = -0.5 * r.length[0];
  for (int k = 1; k < n; ++k) offset_[k] = -r.length[k];
  switched_offset_ = switched_link_ > 0 ? -r.hydro_centre[switched_link_] * r.length[switched_link_] : 0.0;
  motion_.links = n;
  motion_.R = RN_.data();
  motion_.vh = vh_.data();
  motion_.vg = vg_.data();
  motion_.w = w_.data();
}

void SpatialDynamics::check_gait(const FourierGait& gait) const {
  if (gait.joints() != n_ - 1)
    throw std::invalid_argument("gait has " + std::to_string(gait.joints()) + " joints, robot needs " +
                                std::to_string(n_ - 1));
}

void SpatialDynamics::set_prescribed_state(double t, const double* y, const FourierGait& gait) {
  if (t != gait_t_ || gait.id() != gait_cached_) {
    gait.eval(t, th_.data(), thd_.data(), thdd_.data());
    if (ramp_ && !ramp_->bias.empty()) {
      double s, s_dot, s_ddot;
      ramp_->blend(t, s, s_dot, s_ddot);
      for (int k = 0; k < n_ - 1; ++k) {
        th_[k] += ramp_->bias[k] * s;
        thd_[k] += ramp_->bias[k] * s_dot;
        thdd_[k] += ramp_->bias[k] * s_ddot;
      }
    }
    if (schedule_ && !schedule_->zero()) {
      double b, b_dot, b_ddot;
      schedule_->eval(t, b, b_dot, b_ddot);
      const int k = schedule_->joint;
      th_[k] += b;
      thd_[k] += b_dot;
      thdd_[k] += b_ddot;
    }
    gait_t_ = t;
    gait_cached_ = gait.id();
  }
  motion_.omega = gait.omega();
  for (int i = 0; i < 7; ++i) q_[i] = y[i];
  for (int i = 0; i < 6; ++i) u_[i] = y[7 + i];
  for (int k = 0; k < n_ - 1; ++k) {
    q_[7 + k] = th_[k];
    u_[6 + k] = thd_[k];
  }
}

void SpatialDynamics::compute_loads(double t, hydro::Regime regime) {
  const double* p = robot_.p().data();
  model_.kinematics_sc(q_.data(), u_.data(), p, sc_.data(), RN_.data(), vh_.data(), vg_.data(), w_.data());
  std::copy(fill_.begin(), fill_.end(), loads_.begin());
  dissipated_ = 0.0;
  motion_.t = t;
  SpatialLoads out{loads_.data(), track_power_ ? &dissipated_ : nullptr};
  for (const SpatialLoad* l : force_loads_) l->apply(motion_, out);
  switched_->apply_switched(motion_, regime, blend_, out, sw_);
}

void SpatialDynamics::add_inertia() {
  SpatialInertiaTerms t{model_, sc_.data(), u_.data(), robot_.p().data(), M_.data(), F_.data(), Ma_.data(),
                        Fa_.data()};
  for (const SpatialLoad* l : inertia_loads_) l->add_inertia(t);
}

void SpatialDynamics::kinematic_rates(const double* y, double* ydot) const {
  // y starts with (r, q); v and w are u_[0..6].  R_1 is the model's (from q / |q|).
  const double* R = RN_.data();
  const double v0 = u_[0], v1 = u_[1], v2 = u_[2], w0 = u_[3], w1 = u_[4], w2 = u_[5];
  ydot[0] = R[0] * v0 + R[1] * v1 + R[2] * v2;
  ydot[1] = R[3] * v0 + R[4] * v1 + R[5] * v2;
  ydot[2] = R[6] * v0 + R[7] * v1 + R[8] * v2;
  const double qw = y[3], qx = y[4], qy = y[5], qz = y[6];
  const double pull = 0.5 * kQuaternionStabilization * (1.0 - (qw * qw + qx * qx + qy * qy + qz * qz));
  ydot[3] = -0.5 * (qx * w0 + qy * w1 + qz * w2) + pull * qw;
  ydot[4] = 0.5 * (qw * w0 + qy * w2 - qz * w1) + pull * qx;
  ydot[5] = 0.5 * (qw * w1 + qz * w0 - qx * w2) + pull * qy;
  ydot[6] = 0.5 * (qw * w2 + qx * w1 - qy * w0) + pull * qz;
}

void SpatialDynamics::head_solve() {
  // LDL^T of the head's block M_hh (symmetric positive definite: the whole chain's inertia for
  // the head's motion), kept for prescribed_pair: L6_ unit lower, P6_ the pivots, D6_ their reciprocals.
  const int nu = nu_;
  const double* M = M_.data();
  for (int j = 0; j < 6; ++j) {
    double d = M[j * nu + j];
    for (int k = 0; k < j; ++k) d -= L6_[j * 6 + k] * L6_[j * 6 + k] * P6_[k];
    P6_[j] = d;
    D6_[j] = 1.0 / d;
    for (int i = j + 1; i < 6; ++i) {
      double s = M[i * nu + j];
      for (int k = 0; k < j; ++k) s -= L6_[i * 6 + k] * L6_[j * 6 + k] * P6_[k];
      L6_[i * 6 + j] = s * D6_[j];
    }
  }
  double rhs[6];
  const int nj = n_ - 1;
  for (int i = 0; i < 6; ++i) {
    double b = F_[i];
    for (int k = 0; k < nj; ++k) b -= M[i * nu + 6 + k] * thdd_[k];
    rhs[i] = b;
  }
  double a[6];
  solve6(rhs, a);
  for (int i = 0; i < 6; ++i) udot_[i] = a[i];
  for (int k = 0; k < nj; ++k) udot_[6 + k] = thdd_[k];
  // The joints' rows: tau_j = (M u' - F_0)_j (the torques enter only these rows, with unit columns).
  for (int j = 0; j < nj; ++j) {
    const double* Mr = M + (6 + j) * nu;
    double t = -F_[6 + j];
    for (int c = 0; c < nu; ++c) t += Mr[c] * udot_[c];
    tau_[j] = t;
    loads_[6 * n_ + j] = t;
  }
}

void SpatialDynamics::solve6(const double* rhs, double* x) const {
  double z[6];
  for (int i = 0; i < 6; ++i) {
    double s = rhs[i];
    for (int k = 0; k < i; ++k) s -= L6_[i * 6 + k] * z[k];
    z[i] = s;
  }
  for (int i = 5; i >= 0; --i) {
    double s = z[i] * D6_[i];
    for (int k = i + 1; k < 6; ++k) s -= L6_[k * 6 + i] * x[k];
    x[i] = s;
  }
}

void SpatialDynamics::prescribed(double t, const double* y, const FourierGait& gait, hydro::Regime regime,
                                 double* ydot) {
  set_prescribed_state(t, y, gait);
  compute_loads(t, regime);
  model_.mass_forcing_sc(sc_.data(), u_.data(), robot_.p().data(), loads_.data(), M_.data(), F_.data());
  if (!inertia_loads_.empty()) add_inertia();
  head_solve();
  kinematic_rates(y, ydot);
  for (int i = 0; i < 6; ++i) ydot[7 + i] = udot_[i];
}

void SpatialDynamics::prescribed_pair(double t, const double* y, const FourierGait& gait, hydro::Regime a,
                                      hydro::Regime b, double* ydot_a, double* ydot_b, double* rate_a,
                                      double* rate_b) {
  prescribed(t, y, gait, a, ydot_a);
  switching_rates(rate_a);
  // Branch b differs only in the fluke's force at H_L: its generalized force on the head's speeds
  // is ([dF]_1, r x [dF]_1), r = H_L - O1 in A_1; the joints' rates are prescribed.
  const int L = switched_link_;
  const Vec3 fb = switched_->force(motion_, b, blend_);
  const Vec3 dF = fb - sw_.force;
  const double* R1 = RN_.data();
  const Vec3 dF1 = rotate_back(R1, rotate(RN_.data() + 9 * L, dF));
  Vec3 r{0.0, 0.0, 0.0};
  for (int k = 0; k < L; ++k) r = r + offset_[k] * Vec3{RN_[9 * k], RN_[9 * k + 3], RN_[9 * k + 6]};
  r = r + switched_offset_ * Vec3{RN_[9 * L], RN_[9 * L + 3], RN_[9 * L + 6]};
  const Vec3 r1 = rotate_back(R1, r), m1 = cross(r1, dF1);
  const double rhs[6] = {dF1.x, dF1.y, dF1.z, m1.x, m1.y, m1.z};
  double da[6];
  solve6(rhs, da);
  for (int j = 0; j < kPrescribedState; ++j) ydot_b[j] = ydot_a[j];
  for (int i = 0; i < 6; ++i) {
    ydot_b[7 + i] += da[i];
    udot_[i] += da[i];
  }
  switching_rates(rate_b);
  for (int i = 0; i < 6; ++i) udot_[i] = ydot_a[7 + i];
}

void SpatialDynamics::torque_driven(double t, const double* y, const double* tau, hydro::Regime regime,
                                    double* ydot) {
  const int nu = nu_, nc = nu_ + 1;
  for (int i = 0; i < nc; ++i) q_[i] = y[i];
  for (int i = 0; i < nu; ++i) u_[i] = y[nc + i];
  compute_loads(t, regime);
  for (int k = 0; k < n_ - 1; ++k) {
    tau_[k] = tau[k];
    loads_[6 * n_ + k] = tau[k];
  }
  model_.mass_forcing_sc(sc_.data(), u_.data(), robot_.p().data(), loads_.data(), M_.data(), F_.data());
  if (!inertia_loads_.empty()) add_inertia();
  // Cholesky M = L L^T in chol_ (lower triangle), then the two triangular solves.
  double* C = chol_.data();
  const double* M = M_.data();
  for (int j = 0; j < nu; ++j) {
    double d = M[j * nu + j];
    for (int k = 0; k < j; ++k) d -= C[j * nu + k] * C[j * nu + k];
    d = std::sqrt(d);
    C[j * nu + j] = d;
    for (int i = j + 1; i < nu; ++i) {
      double s = M[i * nu + j];
      for (int k = 0; k < j; ++k) s -= C[i * nu + k] * C[j * nu + k];
      C[i * nu + j] = s / d;
    }
  }
  double* x = udot_.data();
  for (int i = 0; i < nu; ++i) {
    double s = F_[i];
    for (int k = 0; k < i; ++k) s -= C[i * nu + k] * x[k];
    x[i] = s / C[i * nu + i];
  }
  for (int i = nu - 1; i >= 0; --i) {
    double s = x[i];
    for (int k = i + 1; k < nu; ++k) s -= C[k * nu + i] * x[k];
    x[i] = s / C[i * nu + i];
  }
  kinematic_rates(y, ydot);
  for (int k = 0; k < n_ - 1; ++k) ydot[7 + k] = u_[6 + k];
  for (int i = 0; i < nu; ++i) ydot[nc + i] = udot_[i];
}

void SpatialDynamics::point_acceleration(int link, double s, Vec3& acc, Vec3& rate) const {
  spatial::ChainMotion cm{model_.axis.data(), sc_.data(), offset_.data(), u_.data(), udot_.data()};
  spatial::point_motion(cm, link, s, acc, rate);
}

void SpatialDynamics::switching_rates(double* gdot) const {
  Vec3 acc, dv;
  point_acceleration(switched_link_, switched_offset_, acc, dv);
  switched_->switching_rates(sw_, dv, gdot);
}

void SpatialDynamics::switching_functions_prescribed(double t, const double* y, const FourierGait& gait, double* g) {
  set_prescribed_state(t, y, gait);
  compute_loads(t, hydro::Regime::Auto);
  switching_functions(g);
}

void SpatialDynamics::switching_functions_torque(double t, const double* y, double* g) {
  for (int i = 0; i < nu_ + 1; ++i) q_[i] = y[i];
  for (int i = 0; i < nu_; ++i) u_[i] = y[nu_ + 1 + i];
  compute_loads(t, hydro::Regime::Auto);
  switching_functions(g);
}

double SpatialDynamics::kinetic_energy() const {
  double ke = 0.0;
  for (int r = 0; r < nu_; ++r)
    for (int c = 0; c < nu_; ++c) ke += u_[r] * M_[r * nu_ + c] * u_[c];
  return 0.5 * ke;
}

double SpatialDynamics::joint_power() const {
  double pw = 0.0;
  for (int k = 0; k < n_ - 1; ++k) pw += tau_[k] * u_[6 + k];
  return pw;
}

void SpatialDynamics::joint_power_parts(double& positive, double& absolute) const {
  positive = absolute = 0.0;
  for (int k = 0; k < n_ - 1; ++k) {
    const double p = tau_[k] * u_[6 + k];
    positive += std::max(p, 0.0);
    absolute += std::fabs(p);
  }
}

Vec3 SpatialDynamics::switched_force_n() const { return rotate(RN_.data() + 9 * switched_link_, sw_.force); }

double SpatialDynamics::load_power() const {
  double pw = 0.0;
  for (int i = 0; i < n_; ++i)
    for (int k = 0; k < 3; ++k) pw += loads_[6 * i + k] * vh_[3 * i + k] + loads_[6 * i + 3 + k] * w_[3 * i + k];
  return pw;
}

void SpatialDynamics::momentum(double* out) const { model_.momentum(q_.data(), u_.data(), robot_.p().data(), out); }

void SpatialDynamics::positions(std::vector<double>& pos) const {
  pos.resize(3 * model_.points);
  model_.positions(q_.data(), robot_.p().data(), pos.data());
}

}  // namespace robodolphin
