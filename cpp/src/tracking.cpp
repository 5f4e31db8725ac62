// The tracking mode of the planar chain (docs/model.md §16.1): the torque-driven equations with
// each joint's torque from its actuator, which closes its loop on the gait's reference.
#include <Eigen/Dense>

#include "robodolphin/cpg.hpp"
#include "robodolphin/dynamics.hpp"

#include <algorithm>

namespace robodolphin {

void Dynamics::tracking(double t, const double* y, const FourierGait& gait, hydro::Regime regime, double* ydot) {
  const int nu = n_ + 2;
  set_free_state(y);
  if (gait.cpg())
    eval_cpg(*gait.cpg(), y + tracking_size());  // the CPG's states after the quadratures
  else
    eval_gait(t, gait);
  compute_loads(regime);
  double p_el = 0.0, p_cu = 0.0, p_fr = 0.0;
  for (std::size_t j = 0; j < act_.size(); ++j) {
    // Joint j turns link j + 1 against link j: theta_(j+2) = q[3 + j], its rate phi' difference.
    const JointSignals s{q_[3 + j], u_[3 + j] - u_[2 + j], theta_[j], dtheta_[j]};
    ActuatorOutput& out = act_out_[j];
    act_[j]->evaluate(s, y + act_off_[j], out, ydot + act_off_[j]);
    tau_[j] = out.tau;
    loads_[3 * n_ + j] = out.tau;
    p_el += out.electrical_power;
    p_cu += out.copper_loss;
    p_fr += out.friction_loss;
  }
  const double* p = robot_.p().data();
  model_.mass_forcing_sc(sc_.data(), u_.data(), p, loads_.data(), M_.data(), F_.data());
  if (!inertia_loads_.empty()) add_inertia();
  // A rotor turning G theta' relative to link j adds 1/2 G^2 J (u_(j+3) - u_(j+2))^2 to the kinetic
  // energy (the armature model: its own absolute rate, 1/G of that, is neglected); in M that is
  // +J_a on both diagonal entries and -J_a off the diagonal, constant, so F gets nothing.
  for (std::size_t j = 0; j < act_.size(); ++j) {
    const double Ja = act_[j]->armature();
    if (Ja == 0.0) continue;
    const int a = 2 + static_cast<int>(j), b = a + 1;
    M_[a * nu + a] += Ja;
    M_[b * nu + b] += Ja;
    M_[a * nu + b] -= Ja;
    M_[b * nu + a] -= Ja;
  }
  Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> M(M_.data(), nu, nu);
  Eigen::Map<const Eigen::VectorXd> F(F_.data(), nu);
  Eigen::Map<Eigen::VectorXd>(udot_.data(), nu) = M.llt().solve(F);
  ydot[0] = u_[0];
  ydot[1] = u_[1];
  ydot[2] = u_[2];
  for (int i = 3; i < nu; ++i) ydot[i] = u_[i] - u_[i - 1];
  for (int i = 0; i < nu; ++i) ydot[nu + i] = udot_[i];
  double* e = ydot + 2 * nu + actuator_states_;
  e[0] = p_el;
  e[1] = p_cu;
  e[2] = p_fr;
  e[3] = joint_power();
  e[4] = load_power();
  if (gait.cpg()) std::copy(cpg_rates_.begin(), cpg_rates_.end(), ydot + tracking_size());
}

}  // namespace robodolphin
