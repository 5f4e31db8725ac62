// The control-step API (robodolphin/stepper.hpp, docs/model.md §17): one control step of the
// torque-driven chain with its torques held, by the dopri5 method and the one-step driver's event
// location (onestep.hpp's loop without outputs), and the batch of lanes on threads.
#include "robodolphin/stepper.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <vector>

#include "control_step.hpp"
#include "events.hpp"
#include "integrators/dopri5_method.hpp"
#include "numerics.hpp"
#include "onestep.hpp"
#include "system.hpp"

namespace robodolphin {

namespace {

// The paper's 4-link chain: 2 (4 + 2) + 2 entries in a fixed-size state (the loops unroll, no heap);
// any other chain in a std::vector.  The 4 extra entries are the quadratures (kWork).  Both run the same arithmetic in the same order.
constexpr int kFixedLinks = 4;
using FixedState = std::array<double, 2 * (kFixedLinks + 2) + 4>;

void check_options(const StepperOptions& o, int joints) {
  auto range = [](const char* name, double v, double lo, double hi, bool lo_open) {
    if (!std::isfinite(v) || (lo_open ? !(v > lo) : !(v >= lo)) || !(v <= hi)) {
      std::ostringstream os;
      os << name << " must be in " << (lo_open ? "(" : "[") << lo << ", " << hi << "], got " << v;
      throw std::invalid_argument(os.str());
    }
  };
  range("dt", o.dt, 0.0, 10.0, true);
  if (o.torque_limit.size() != 1 && o.torque_limit.size() != static_cast<std::size_t>(joints))
    throw std::invalid_argument("torque_limit must have 1 or " + std::to_string(joints) + " entries, got " +
                                std::to_string(o.torque_limit.size()));
  for (double v : o.torque_limit) range("torque_limit", v, 0.0, 1e4, true);
  if (!(o.rtol > 0 && o.rtol < 1)) throw std::invalid_argument("rtol must be in (0, 1), got " + std::to_string(o.rtol));
  if (!(o.atol > 0 && o.atol < 1)) throw std::invalid_argument("atol must be in (0, 1), got " + std::to_string(o.atol));
  range("max_step", o.max_step, 0.0, 1.0, true);
  if (o.integrator != "dopri5" && o.integrator != "rk4")
    throw std::invalid_argument("integrator must be 'dopri5' or 'rk4', got '" + o.integrator + "'");
  if (o.substeps < 1 || o.substeps > 100000)
    throw std::invalid_argument("substeps must be in [1, 100000], got " + std::to_string(o.substeps));
  if (o.max_steps < 1 || o.max_steps > 10000000)
    throw std::invalid_argument("max_steps must be in [1, 10000000], got " + std::to_string(o.max_steps));
  range("joint_limit", o.joint_limit, 0.0, M_PI, true);
  range("k_stop", o.k_stop, 0.0, 1e6, false);
  range("c_stop", o.c_stop, 0.0, 1e6, false);
  range("c_joint", o.c_joint, 0.0, 1e6, false);
}

SimOptions sim_options(const StepperOptions& o) {
  SimOptions s;
  s.rtol = o.rtol;
  s.atol = o.atol;
  return s;
}

// The quadratures' entries after the chain's state: the actuators' absolute and net work, the
// stops' work and the joint damping's.
constexpr int kWork = 4;

}  // namespace

struct TorqueStepper::Impl {
  const Robot& robot;
  StepperOptions opt;
  SimOptions sim;
  FourierGait gait;   // unused by the torque-driven chain (the System needs one)
  TorqueTable table;  // two equal rows: the held torques at any t
  System sys;
  int n, joints, nu;
  std::vector<double> limit, tau;
  std::vector<double> y, saved;  // the state and the quadratures (n + 2 entries)
  double t = 0.0, h;
  OdeintDopri5<std::vector<double>> method;
  OdeintDopri5<FixedState> fixed_method;
  std::vector<double> k1, k2, k3, k4, ys;  // rk4's stages
  JointStops stops;

  Impl(const Robot& r, const StepperOptions& o)
      : robot(r), opt(o), sim(sim_options(o)),
        gait(FourierGait::sinusoids(1.0, std::vector<double>(r.links() - 1, 0.0), std::vector<double>(r.links() - 1, 0.0))),
        table(make_table(r.links() - 1)), sys(r, gait, sim, &table), n(sys.size()), joints(r.links() - 1),
        nu(r.links() + 2), tau(joints, 0.0), method(sim, n + kWork), fixed_method(sim, n + kWork) {
    limit = o.torque_limit.size() == 1 ? std::vector<double>(joints, o.torque_limit[0]) : o.torque_limit;
    stops.joints = joints;
    stops.nu = nu;
    stops.limit = o.joint_limit;
    stops.k_stop = o.k_stop;
    stops.c_stop = o.c_stop;
    stops.c_joint = o.c_joint;
    if (stops.active()) sys.stops = &stops;
    y.assign(n + kWork, 0.0);
    saved = k1 = k2 = k3 = k4 = ys = y;
    h = initial_step();
    reset_regime();
  }
  template <class Method>
  bool dopri5(Method& method, StepInfo& info, std::string& why, double& when);
  bool rk4_step(StepInfo& info, std::string& why, double& when);
  bool rk4() const { return opt.integrator == "rk4"; }
  // dopri5: the branch from the hard switch at the state; rk4: the hard switch at every evaluation.
  void reset_regime() { sys.regime = rk4() ? hydro::Regime::Auto : sys.regime_at(0.0, y.data()); }
  // The chain's derivative and the four work rates at s (n + 4 entries); false if not finite.
  template <class S>
  bool deriv(const S& s, S& ds, double tt) {
    const bool ok = sys.rhs(tt, s.data(), ds.data());
    double pa = 0.0, pn = 0.0;
    for (int k = 0; k < joints; ++k) {
      const double p = tau[k] * (s[nu + 3 + k] - s[nu + 2 + k]);  // tau_k theta_(k+1)', theta' = phi_(k+1)' - phi_k'
      pa += std::fabs(p);
      pn += p;
    }
    ds[n] = pa;
    ds[n + 1] = pn;
    if (sys.stops) {
      stops.power(s, ds[n + 2], ds[n + 3]);
    } else {
      ds[n + 2] = ds[n + 3] = 0.0;
    }
    return ok;
  }

  static TorqueTable make_table(int joints) {
    TorqueTable tt;
    tt.times = {0.0, 1.0};
    tt.values.assign(2 * joints, 0.0);
    tt.joints = joints;
    return tt;
  }
  double initial_step() const { return std::min(1e-3, opt.dt); }
};

TorqueStepper::TorqueStepper(const Robot& robot, const StepperOptions& options) {
  if (robot.tracking())
    throw std::invalid_argument("the torque stepper sets the joint torques itself: actuator.model must be \"ideal\"");
  check_options(options, robot.links() - 1);
  impl_ = std::make_unique<Impl>(robot, options);
}
TorqueStepper::~TorqueStepper() = default;
TorqueStepper::TorqueStepper(TorqueStepper&&) noexcept = default;

int TorqueStepper::joints() const { return impl_->joints; }
int TorqueStepper::state_size() const { return impl_->n; }
const StepperOptions& TorqueStepper::options() const { return impl_->opt; }
const std::vector<double>& TorqueStepper::state() const { return impl_->y; }
double TorqueStepper::time() const { return impl_->t; }

void TorqueStepper::reset(const double* y0) {
  Impl& m = *impl_;
  load_state(m.y, m.n, y0);
  m.t = 0.0;
  m.h = m.initial_step();
  std::fill(m.tau.begin(), m.tau.end(), 0.0);
  std::fill(m.table.values.begin(), m.table.values.end(), 0.0);
  m.reset_regime();
}

double TorqueStepper::alpha() {
  Impl& m = *impl_;
  double g[System::kMaxRoots];
  m.sys.dyn.switching_functions_torque(m.y.data(), g);
  return m.sys.dyn.alpha();
}

void TorqueStepper::observation(double* out, bool with_alpha) {
  Impl& m = *impl_;
  const int nu = m.nu;
  const double* y = m.y.data();
  const double c = std::cos(y[2]), s = std::sin(y[2]);
  int k = 0;
  for (int i = 2; i < nu; ++i) out[k++] = y[i];
  out[k++] = c * y[nu] + s * y[nu + 1];
  out[k++] = c * y[nu + 1] - s * y[nu];
  out[k++] = y[nu + 2];
  for (int j = 0; j < m.joints; ++j) out[k++] = y[nu + 3 + j] - y[nu + 2 + j];
  if (with_alpha) out[k++] = alpha();
}

int TorqueStepper::branch() {
  Impl& m = *impl_;
  hydro::Regime r = m.sys.regime;
  if (r == hydro::Regime::Auto) r = m.sys.regime_at(m.t, m.y.data());
  return r == hydro::Regime::Lift ? 0 : r == hydro::Regime::Blend ? 2 : 1;
}

// One control step by dopri5 (control_step.hpp: the one-step driver's loop without outputs): the
// chain's state and quadratures in a State (FixedState or std::vector) for the step.  Returns false
// with why and when on a failure.
template <class Method>
bool TorqueStepper::Impl::dopri5(Method& method, StepInfo& info, std::string& why, double& when) {
  auto d = [this](const auto& s, auto& ds, double tt) { return deriv(s, ds, tt); };
  return dopri5_control_step(sys, method, d, y, n + kWork, t, opt.dt, opt.max_step, opt.max_steps, h, info, why,
                             when);
}

// One control step by classic RK4 in `substeps` equal steps, the fluke's hard switch evaluated at
// every stage (no location; the project's rk4 check does the same).
bool TorqueStepper::Impl::rk4_step(StepInfo& info, std::string& why, double& when) {
  const int m = n + kWork, S = opt.substeps;
  const double hs = opt.dt / S;
  double tt = t;
  for (int s = 0; s < S; ++s) {
    bool ok = deriv(y, k1, tt);
    for (int i = 0; i < m; ++i) ys[i] = y[i] + 0.5 * hs * k1[i];
    ok = deriv(ys, k2, tt + 0.5 * hs) && ok;
    for (int i = 0; i < m; ++i) ys[i] = y[i] + 0.5 * hs * k2[i];
    ok = deriv(ys, k3, tt + 0.5 * hs) && ok;
    for (int i = 0; i < m; ++i) ys[i] = y[i] + hs * k3[i];
    ok = deriv(ys, k4, tt + hs) && ok;
    if (!ok) {
      why = "non-finite derivative";
      when = tt;
      info.rhs_evals = 4L * (s + 1);
      return false;
    }
    for (int i = 0; i < m; ++i) y[i] += hs / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    tt = t + (s + 1) * hs;
  }
  info.steps = S;
  info.rhs_evals = 4L * S;
  return true;
}

StepInfo TorqueStepper::step(const double* tau_in) {
  Impl& m = *impl_;
  StepInfo info;
  for (int k = 0; k < m.joints; ++k) {
    const double lim = m.limit[k];
    const double v = tau_in[k];
    if (!std::isfinite(v)) {
      info.ok = false;
      info.message = "torque " + std::to_string(k + 1) + " is not finite";
      return info;
    }
    if (v > lim || v < -lim) ++info.clipped;
    m.tau[k] = std::min(lim, std::max(-lim, v));
    m.table.values[k] = m.table.values[m.joints + k] = m.tau[k];
  }
  const double x0 = m.y[0];
  const hydro::Regime regime0 = m.sys.regime;
  const int surface0 = m.sys.surface;
  m.saved = m.y;
  std::fill(m.y.begin() + m.n, m.y.end(), 0.0);  // the step's work
  std::string why;
  double when = m.t;
  bool ok;
  if (m.rk4())
    ok = m.rk4_step(info, why, when);
  else if (m.n + kWork == static_cast<int>(std::tuple_size<FixedState>::value))
    ok = m.dopri5(m.fixed_method, info, why, when);
  else
    ok = m.dopri5(m.method, info, why, when);
  if (!control_step_verdict(ok, m.y, m.n, m.t + m.opt.dt, m.opt.integrator, why, when, info)) {
    m.y = m.saved;
    m.sys.regime = regime0;
    m.sys.surface = surface0;
    return info;
  }
  m.t += m.opt.dt;
  info.abs_work = m.y[m.n];
  info.net_work = m.y[m.n + 1];
  info.stop_work = m.y[m.n + 2];
  info.damping_work = m.y[m.n + 3];
  info.dx = m.y[0] - x0;
  return info;
}

StepperBatch::StepperBatch(const Robot& robot, const StepperOptions& options, int lanes) {
  if (lanes < 1 || lanes > 65536)
    throw std::invalid_argument("lanes must be in [1, 65536], got " + std::to_string(lanes));
  lanes_.reserve(lanes);
  for (int i = 0; i < lanes; ++i) lanes_.emplace_back(robot, options);
}

void StepperBatch::step(const double* tau, std::vector<StepInfo>& info, int threads) {
  step(tau, info, threads, nullptr, false);
}

void StepperBatch::step(const double* tau, std::vector<StepInfo>& info, int threads, double* obs, bool with_alpha) {
  const int B = lanes(), J = lanes_.front().joints(), O = lanes_.front().observation_size(with_alpha);
  info.assign(B, StepInfo{});
  // Contiguous lanes per thread; each lane's step depends on that lane alone.
  for_lanes(B, threads, [&](int first, int end) {
    for (int i = first; i < end; ++i) {
      info[i] = lanes_[i].step(tau + static_cast<std::size_t>(i) * J);
      if (obs) lanes_[i].observation(obs + static_cast<std::size_t>(i) * O, with_alpha);
    }
  });
}

}  // namespace robodolphin
