#include "robodolphin/dynamics.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/Dense>

#include "robodolphin/cpg.hpp"

namespace robodolphin {

using hydro::Vec2;

Dynamics::Dynamics(const Robot& robot) : robot_(robot), model_(robot.model()), n_(robot.links()) {
  const int nu = n_ + 2;
  q_.assign(nu, 0.0);
  u_.assign(nu, 0.0);
  udot_.assign(nu, 0.0);
  tau_.assign(n_ - 1, 0.0);
  loads_.assign(model_.loads, 0.0);
  M_.assign(nu * nu, 0.0);
  F_.assign(nu, 0.0);
  Ma_.assign(nu * nu, 0.0);
  Fa_.assign(nu, 0.0);
  sc_.assign(2 * n_, 0.0);
  vh_.assign(2 * n_, 0.0);
  theta_.assign(n_ - 1, 0.0);
  dtheta_.assign(n_ - 1, 0.0);
  ddtheta_.assign(n_ - 1, 0.0);
  b_.assign(nu, 0.0);
  for (const auto& l : robot.loads()) {
    if (l->applies_force()) force_loads_.push_back(l.get());
    if (l->adds_inertia()) inertia_loads_.push_back(l.get());
  }
  switched_ = &robot.switched();
  switched_link_ = switched_->link();
  fill_.assign(model_.loads, 0.0);
  std::vector<int> written;
  for (const Load* l : force_loads_) l->entries(n_, written);
  switched_->entries(n_, written);
  for (int k : written) fill_.at(k) = -0.0;
  // The arms of the switched load's point H_L: O1 to J1, J_(k-1) to J_k, J_(L-1) to H_L.
  const RobotParams& r = robot.robot();
  const int L = switched_link_;
  arm_.assign(n_, 0.0);
  if (L > 0) {
    arm_[0] = 0.5 * r.length[0];
    for (int k = 1; k < L; ++k) arm_[k] = r.length[k];
    arm_[L] = r.hydro_centre[L] * r.length[L];
  }
  const std::string tip = "J" + std::to_string(n_);
  for (int i = 0; i < model_.points; ++i)
    if (tip == model_.point_names[i]) tip_point_ = i;
  if (tip_point_ < 0) throw std::invalid_argument("the model names no trailing tip " + tip);
  for (const auto& a : robot.actuators()) {
    act_.push_back(a.get());
    act_off_.push_back(2 * nu + actuator_states_);
    actuator_states_ += a->states();
  }
  act_out_.assign(act_.size(), ActuatorOutput{});
  motion_.links = n_;
  motion_.sc = sc_.data();
  motion_.vh = vh_.data();
  motion_.u = u_.data();
}

void Dynamics::check_gait(const FourierGait& gait) const {
  if (gait.joints() != n_ - 1)
    throw std::invalid_argument("gait has " + std::to_string(gait.joints()) + " joints, robot needs " +
                                std::to_string(n_ - 1));
}

void Dynamics::eval_gait(double t, const FourierGait& gait) {
  // The integrator evaluates the RHS and the root functions at the same t.
  if (t != gait_t_ || gait.id() != gait_cached_) {
    gait.eval(t, theta_.data(), dtheta_.data(), ddtheta_.data());
    gait_t_ = t;
    gait_cached_ = gait.id();
  }
}

void Dynamics::eval_cpg(const Cpg& cpg, const double* s) {
  cpg_rates_.resize(cpg.states());
  cpg.output(s, theta_.data(), dtheta_.data(), ddtheta_.data(), cpg_rates_.data());
  gait_cached_ = 0;  // the next plain gait evaluates afresh
}

void Dynamics::set_prescribed_state(double t, const double* y, const FourierGait& gait) {
  if (gait.cpg())
    eval_cpg(*gait.cpg(), y + 6);  // the CPG's states follow the chain's six (docs/model.md §18.3)
  else
    eval_gait(t, gait);
  q_[0] = y[0];
  q_[1] = y[1];
  q_[2] = y[2];
  u_[0] = y[3];
  u_[1] = y[4];
  u_[2] = y[5];
  double rate = y[5], acc = 0.0;
  b_[0] = b_[1] = b_[2] = 0.0;
  for (int k = 0; k < n_ - 1; ++k) {
    q_[3 + k] = theta_[k];
    rate += dtheta_[k];
    acc += ddtheta_[k];
    u_[3 + k] = rate;  // phi_(k+2)' = theta_1' + ... + theta_(k+2)'
    b_[3 + k] = acc;   // phi_(k+2)'' - theta_1''
  }
}

void Dynamics::compute_loads(hydro::Regime regime) {
  model_.kinematics_sc(q_.data(), u_.data(), robot_.p().data(), sc_.data(), vh_.data());
  std::copy(fill_.begin(), fill_.end(), loads_.begin());
  dissipated_ = 0.0;
  PlanarLoads out{loads_.data(), track_power_ ? &dissipated_ : nullptr};
  for (const Load* l : force_loads_) l->apply(motion_, out);
  switched_->apply_switched(motion_, regime, blend_, out, sw_);
}

// The reduced 3x3 solve of prescribed() for nu = N + 2 speeds (NU > 0 fixed
// at compile time so the loops unroll; NU = 0 for any count).
template <int NU>
void Dynamics::reduce_and_solve() {
  const int nu = NU > 0 ? NU : n_ + 2;
  const double* M = M_.data();
  const double* b = b_.data();
  const double* F = F_.data();
  double ms0 = 0.0, ms1 = 0.0, ang_ms = 0.0, ang_r = 0.0, mb0 = 0.0, mb1 = 0.0;
  for (int c = 2; c < nu; ++c) {
    ms0 += M[c];
    ms1 += M[nu + c];
    mb0 += M[c] * b[c];
    mb1 += M[nu + c] * b[c];
  }
  for (int r = 2; r < nu; ++r) {
    const double* Mr = M + r * nu;
    double mb = 0.0;
    for (int c = 2; c < nu; ++c) {
      ang_ms += Mr[c];
      mb += Mr[c] * b[c];
    }
    ang_r += F[r] - mb;
  }
  // LDL^T of A = [[M00, M01, ms0], [M01, M11, ms1], [ms0, ms1, ang_ms]] (SPD), kept for prescribed_pair.
  // The pivots' reciprocals are kept: solve3 then multiplies only.
  Fac& f = fac_;
  f.i0 = 1.0 / M[0];
  f.l10 = M[1] * f.i0;
  f.l20 = ms0 * f.i0;
  const double d1 = M[nu + 1] - f.l10 * M[1];
  f.i1 = 1.0 / d1;
  f.l21 = (ms1 - f.l20 * M[1]) * f.i1;
  f.i2 = 1.0 / (ang_ms - f.l20 * ms0 - f.l21 * f.l21 * d1);
  double a[3];
  solve3(F[0] - mb0, F[1] - mb1, ang_r, a);
  double* ud = udot_.data();
  ud[0] = a[0];
  ud[1] = a[1];
  for (int c = 2; c < nu; ++c) ud[c] = a[2] + b[c];
  // Angular row of link i: (M u' - F)_i = tau_(i-1) - tau_i  (tau_0 = tau_N = 0).
  double prev = 0.0;
  const int n = nu - 2;
  for (int i = 0; i < n - 1; ++i) {
    const double* Mr = M + (2 + i) * nu;
    double res = -F[2 + i];
    for (int c = 0; c < nu; ++c) res += Mr[c] * ud[c];
    tau_[i] = prev - res;
    prev = tau_[i];
    loads_[3 * n + i] = tau_[i];
  }
}

void Dynamics::add_inertia() {
  InertiaTerms t{model_, sc_.data(), u_.data(), robot_.p().data(), M_.data(), F_.data(), Ma_.data(), Fa_.data()};
  for (const Load* l : inertia_loads_) l->add_inertia(t);
}

void Dynamics::prescribed(double t, const double* y, const FourierGait& gait, hydro::Regime regime,
                          double* ydot) {
  set_prescribed_state(t, y, gait);
  compute_loads(regime);
  const double* p = robot_.p().data();
  const int nu = n_ + 2;
  model_.mass_forcing_sc(sc_.data(), u_.data(), p, loads_.data(), M_.data(), F_.data());
  if (!inertia_loads_.empty()) add_inertia();  // else the rigid chain's numbers, bit for bit
  // u' = S a + b with a = (u1', u2', u3') and S = [e1, e2, sum of angular rows].
  // S^T B = 0 for the joint-torque map B, so S^T M S a = S^T (F - M b) is free
  // of the unknown torques: a 3x3 SPD solve instead of an (N+2)-square one.
  // (M S)_{r,2} is the sum of row r over the angular columns; S^T takes rows 0, 1
  // and the sum of the angular rows.  M is exactly symmetric (generated upper
  // triangle, mirrored), so S^T M S takes its first two rows' sums for the third column.
  switch (nu) {
    case 4: reduce_and_solve<4>(); break;
    case 5: reduce_and_solve<5>(); break;
    case 6: reduce_and_solve<6>(); break;
    case 7: reduce_and_solve<7>(); break;
    case 8: reduce_and_solve<8>(); break;
    default: reduce_and_solve<0>(); break;
  }
  ydot[0] = u_[0];
  ydot[1] = u_[1];
  ydot[2] = u_[2];
  ydot[3] = udot_[0];
  ydot[4] = udot_[1];
  ydot[5] = udot_[2];
  if (gait.cpg()) std::copy(cpg_rates_.begin(), cpg_rates_.end(), ydot + 6);
}

void Dynamics::solve3(double r0, double r1, double r2, double* x) const {
  const Fac& f = fac_;
  const double y1 = r1 - f.l10 * r0, y2 = r2 - f.l20 * r0 - f.l21 * y1;
  x[2] = y2 * f.i2;
  x[1] = y1 * f.i1 - f.l21 * x[2];
  x[0] = r0 * f.i0 - f.l10 * x[1] - f.l20 * x[2];
}

void Dynamics::prescribed_pair(double t, const double* y, const FourierGait& gait, hydro::Regime a,
                               hydro::Regime b, double* ydot_a, double* ydot_b, double* rate_a, double* rate_b) {
  prescribed(t, y, gait, a, ydot_a);
  switching_rates(rate_a);
  // Branch b differs only in the switched load's force R_L at H_L: its generalized
  // force changes by V_j . dR with V_j = dv_HL/du_j = e_x, e_y, -l_k n_k (the arms
  // of switching_rates), and the reduced 3x3 system keeps its matrix.
  const Vec2 fb = switched_->force(motion_, b, blend_);
  const double dRx = fb.x - sw_.force.x, dRy = fb.y - sw_.force.y;
  double dang = 0.0;
  for (int k = 0; k <= switched_link_; ++k) dang -= arm_[k] * (-sc_[2 * k] * dRx + sc_[2 * k + 1] * dRy);
  double da[3];
  solve3(dRx, dRy, dang, da);
  const int ny = 6 + gait.cpg_states();
  for (int j = 0; j < ny; ++j) ydot_b[j] = ydot_a[j];
  ydot_b[3] += da[0];
  ydot_b[4] += da[1];
  ydot_b[5] += da[2];
  // switching_rates of branch b from its u' (then a's restored: the workspace
  // stays that of branch a's evaluation).
  const int nu = n_ + 2;
  udot_[0] += da[0];
  udot_[1] += da[1];
  for (int c = 2; c < nu; ++c) udot_[c] += da[2];
  switching_rates(rate_b);
  udot_[0] = ydot_a[3];
  udot_[1] = ydot_a[4];
  for (int c = 2; c < nu; ++c) udot_[c] = ydot_a[5] + b_[c];
}

void Dynamics::set_free_state(const double* y) {
  const int nu = n_ + 2;
  for (int i = 0; i < nu; ++i) {
    q_[i] = y[i];
    u_[i] = y[nu + i];
  }
}

void Dynamics::torque_driven(const double* y, const double* tau, hydro::Regime regime, double* ydot) {
  const int nu = n_ + 2;
  set_free_state(y);
  compute_loads(regime);
  for (int k = 0; k < n_ - 1; ++k) {
    tau_[k] = tau[k];
    loads_[3 * n_ + k] = tau[k];
  }
  const double* p = robot_.p().data();
  model_.mass_forcing_sc(sc_.data(), u_.data(), p, loads_.data(), M_.data(), F_.data());
  if (!inertia_loads_.empty()) add_inertia();  // else the rigid chain's numbers, bit for bit
  Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> M(M_.data(), nu, nu);
  Eigen::Map<const Eigen::VectorXd> F(F_.data(), nu);
  Eigen::Map<Eigen::VectorXd>(udot_.data(), nu) = M.llt().solve(F);
  ydot[0] = u_[0];
  ydot[1] = u_[1];
  ydot[2] = u_[2];
  for (int i = 3; i < nu; ++i) ydot[i] = u_[i] - u_[i - 1];  // theta_i' = phi_i' - phi_(i-1)'
  for (int i = 0; i < nu; ++i) ydot[nu + i] = udot_[i];
}

void Dynamics::switching_rates(double* gdot) const {
  double ax = udot_[0], ay = udot_[1];
  for (int k = 0; k <= switched_link_; ++k) {
    const double s = sc_[2 * k], c = sc_[2 * k + 1];  // e_k = (c, s), n_k = (-s, c)
    const double w = u_[2 + k], wd = udot_[2 + k], l = arm_[k];
    ax -= l * (wd * -s - w * w * c);
    ay -= l * (wd * c - w * w * s);
  }
  const int L = switched_link_;
  switched_->switching_rates(sw_, {ax, ay}, u_[2 + L], sc_[2 * L], sc_[2 * L + 1], gdot);
}

void Dynamics::switching_functions_prescribed(double t, const double* y, const FourierGait& gait, double* g) {
  set_prescribed_state(t, y, gait);
  compute_loads(hydro::Regime::Auto);
  switching_functions(g);
}

void Dynamics::switching_functions_torque(const double* y, double* g) {
  set_free_state(y);
  compute_loads(hydro::Regime::Auto);
  switching_functions(g);
}

double Dynamics::kinetic_energy() const {
  const int nu = n_ + 2;
  double ke = 0.0;
  for (int r = 0; r < nu; ++r)
    for (int c = 0; c < nu; ++c) ke += u_[r] * M_[r * nu + c] * u_[c];
  return 0.5 * ke;
}

double Dynamics::joint_power() const {
  double pw = 0.0;
  for (int k = 0; k < n_ - 1; ++k) pw += tau_[k] * (u_[3 + k] - u_[2 + k]);
  return pw;
}

void Dynamics::joint_power_parts(double& positive, double& absolute) const {
  positive = absolute = 0.0;
  for (int k = 0; k < n_ - 1; ++k) {
    const double p = tau_[k] * (u_[3 + k] - u_[2 + k]);
    positive += std::max(p, 0.0);
    absolute += std::fabs(p);
  }
}

double Dynamics::tip_y() const {
  pos_.resize(2 * model_.points);
  model_.positions(q_.data(), robot_.p().data(), pos_.data());
  return pos_[2 * tip_point_ + 1];
}

double Dynamics::load_power() const {
  double pw = 0.0;
  for (int i = 0; i < n_; ++i)
    pw += loads_[3 * i] * vh_[2 * i] + loads_[3 * i + 1] * vh_[2 * i + 1] + loads_[3 * i + 2] * u_[2 + i];
  return pw;
}

void Dynamics::positions(std::vector<double>& pos) const {
  pos.resize(2 * model_.points);
  model_.positions(q_.data(), robot_.p().data(), pos.data());
}

}  // namespace robodolphin
