// The control-step API of the CPG-driven chain (robodolphin/cpg_stepper.hpp, docs/model.md §17 (the CPG action)):
// the prescribed chain and its CPG's states in one ODE, the drive held over a control step, by
// control_step.hpp's Dormand-Prince loop; the observation in C++.
#include "robodolphin/cpg_stepper.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "control_step.hpp"
#include "integrators/dopri5_method.hpp"
#include "robodolphin/gait.hpp"
#include "system.hpp"

namespace robodolphin {

namespace {

constexpr int kWork = 2;  // the quadratures after the state: int sum |tau omega| dt, int sum tau omega dt

void range(const std::string& name, double v, double lo, double hi, bool lo_open, const char* unit) {
  if (!std::isfinite(v) || (lo_open ? !(v > lo) : !(v >= lo)) || !(v <= hi)) {
    std::ostringstream os;
    os << name << " must be in " << (lo_open ? "(" : "[") << lo << ", " << hi << "]" << unit << ", got " << v;
    throw std::invalid_argument(os.str());
  }
}

void check_options(const CpgStepperOptions& o, int joints) {
  range("dt", o.dt, 0.0, 10.0, true, " s");
  if (!(o.rtol > 0 && o.rtol < 1)) throw std::invalid_argument("rtol must be in (0, 1), got " + std::to_string(o.rtol));
  if (!(o.atol > 0 && o.atol < 1)) throw std::invalid_argument("atol must be in (0, 1), got " + std::to_string(o.atol));
  range("max_step", o.max_step, 0.0, 1.0, true, " s");
  if (o.max_steps < 1 || o.max_steps > 10000000)
    throw std::invalid_argument("max_steps must be in [1, 10000000], got " + std::to_string(o.max_steps));
  range("base_frequency", o.base_frequency, 0.0, 20.0, true, " Hz");
  const std::size_t A = 2 + (o.common_offset ? 1 : joints);
  if (o.low.size() != A || o.high.size() != A)
    throw std::invalid_argument("the action's low and high bounds need " + std::to_string(A) + " entries each");
  for (std::size_t i = 0; i < A; ++i) {
    const char* what = i == 0 ? "the frequency ratio's bounds" : i == 1 ? "the amplitude's bounds" : "the offset's bounds";
    if (i == 0) {
      range(what, o.low[i], 0.0, 10.0, true, "");
      range(what, o.high[i], 0.0, std::min(10.0, 20.0 / o.base_frequency), true, " (f <= 20 Hz)");
    } else if (i == 1) {
      range(what, o.low[i], 0.0, 10.0, false, "");
      range(what, o.high[i], 0.0, 10.0, false, "");
    } else {
      range(what, o.low[i], -90.0, 90.0, false, " deg");
      range(what, o.high[i], -90.0, 90.0, false, " deg");
    }
    if (!(o.low[i] <= o.high[i])) throw std::invalid_argument(std::string(what) + ": low must be <= high");
  }
}

SimOptions sim_options(const CpgStepperOptions& o) {
  SimOptions s;
  s.rtol = o.rtol;
  s.atol = o.atol;
  return s;
}

}  // namespace

struct CpgStepper::Impl {
  const Robot& robot;
  CpgStepperOptions opt;
  SimOptions sim;
  std::shared_ptr<const Cpg> base, held;  // the given CPG; the CPG under the drive held
  FourierGait gait;                       // from_cpg(held): the System reads it by reference
  System sys;
  int n, joints, actions;
  std::vector<double> y, saved;           // the state and the quadratures
  std::vector<double> q, qd, qdd;         // the CPG's output (observation)
  std::vector<double> act;                // the clamped action
  double t = 0.0, h;
  OdeintDopri5<std::vector<double>> method;

  Impl(const Robot& r, std::shared_ptr<const Cpg> c, const CpgStepperOptions& o)
      : robot(r), opt(o), sim(sim_options(o)), base(c), held(c), gait(FourierGait::from_cpg(c)),
        sys(r, gait, sim, nullptr), n(sys.size()), joints(r.links() - 1),
        actions(2 + (o.common_offset ? 1 : r.links() - 1)), q(joints), qd(joints), qdd(joints), act(actions),
        method(sim, n + kWork) {
    y.assign(n + kWork, 0.0);
    saved = y;
    h = initial_step();
    sys.regime = sys.regime_at(0.0, y.data());
  }
  double initial_step() const { return std::min(1e-3, opt.dt); }
  // The chain's and the CPG's derivative and the two work rates (the prescribed motion's torques;
  // while sliding the blended evaluation, whose torques are the blend's).
  bool deriv(const std::vector<double>& s, std::vector<double>& ds, double tt) {
    const bool ok = sys.rhs(tt, s.data(), ds.data(), sys.regime == hydro::Regime::Blend);
    double pos, abs;
    sys.dyn.joint_power_parts(pos, abs);
    ds[n] = abs;
    ds[n + 1] = sys.dyn.joint_power();
    return ok;
  }
};

CpgStepper::CpgStepper(const Robot& robot, std::shared_ptr<const Cpg> cpg, const CpgStepperOptions& options) {
  if (robot.tracking())
    throw std::invalid_argument("the CPG stepper prescribes the joints' motion: actuator.model must be \"ideal\"");
  if (!cpg) throw std::invalid_argument("the CPG stepper needs a CPG");
  if (cpg->joints() != robot.links() - 1)
    throw std::invalid_argument("the CPG drives " + std::to_string(cpg->joints()) + " joints, the robot has " +
                                std::to_string(robot.links() - 1));
  check_options(options, robot.links() - 1);
  impl_ = std::make_unique<Impl>(robot, std::move(cpg), options);
}
CpgStepper::~CpgStepper() = default;
CpgStepper::CpgStepper(CpgStepper&&) noexcept = default;

int CpgStepper::joints() const { return impl_->joints; }
int CpgStepper::state_size() const { return impl_->n; }
int CpgStepper::action_size() const { return impl_->actions; }
int CpgStepper::observation_size() const {
  return 2 * (impl_->joints + 1) + 2 + int(impl_->opt.observe_alpha) + 3 * impl_->joints;
}
const CpgStepperOptions& CpgStepper::options() const { return impl_->opt; }
const std::vector<double>& CpgStepper::state() const { return impl_->y; }
double CpgStepper::time() const { return impl_->t; }
const Cpg& CpgStepper::drive_cpg() const { return *impl_->held; }

void CpgStepper::reset(const double* y0) {
  Impl& m = *impl_;
  load_state(m.y, m.n, y0);
  m.t = 0.0;
  m.h = m.initial_step();
  if (m.held != m.base) {
    m.held = m.base;
    m.gait = FourierGait::from_cpg(m.base);
  }
  m.sys.regime = m.sys.regime_at(0.0, m.y.data());
}

double CpgStepper::alpha() {
  Impl& m = *impl_;
  double g[System::kMaxRoots];
  m.sys.dyn.switching_functions_prescribed(m.t, m.y.data(), m.gait, g);
  return m.sys.dyn.alpha();
}

StepInfo CpgStepper::step(const double* action) {
  Impl& m = *impl_;
  StepInfo info;
  std::vector<double>& a = m.act;
  const int A = m.actions;
  for (int i = 0; i < A; ++i) {
    const double v = action[i];
    if (!std::isfinite(v)) {
      info.ok = false;
      info.message = "action " + std::to_string(i) + " is not finite";
      return info;
    }
    if (v > m.opt.high[i] || v < m.opt.low[i]) ++info.clipped;
    a[i] = std::min(m.opt.high[i], std::max(m.opt.low[i], v));
  }
  CpgDrive d;
  d.frequency = a[0] * m.opt.base_frequency;
  d.amplitude = a[1];
  d.offset.resize(m.joints);
  for (int k = 0; k < m.joints; ++k) d.offset[k] = std::min(M_PI / 2, std::max(-M_PI / 2, a[2 + (m.opt.common_offset ? 0 : k)] * (M_PI / 180.0)));
  const CpgDrive& cur = m.held->drive();
  const bool same = d.frequency == cur.frequency && d.amplitude == cur.amplitude && d.offset == cur.offset;
  std::shared_ptr<const Cpg> held0 = m.held;
  std::optional<FourierGait> gait0;
  const hydro::Regime regime0 = m.sys.regime;
  const int surface0 = m.sys.surface;
  if (!same) {
    try {
      m.held = m.base->with_drive(d);
    } catch (const std::exception& e) {
      info.ok = false;
      info.message = e.what();
      return info;
    }
    gait0.emplace(m.gait);
    m.gait = FourierGait::from_cpg(m.held);
    // A new frequency changes the phase rates 2 pi f at once, so the joint rates and the fluke's
    // velocity jump: its branch is picked afresh by the hard switch at the state, as at a run's start
    // (the branch carried over may no longer hold there: a sliding motion off its surface).
    if (d.frequency != cur.frequency) m.sys.regime = m.sys.regime_at(m.t, m.y.data());
  }
  const double x0 = m.y[0];
  m.saved = m.y;
  std::fill(m.y.begin() + m.n, m.y.end(), 0.0);
  std::string why;
  double when = m.t;
  auto deriv = [&m](const std::vector<double>& s, std::vector<double>& ds, double tt) { return m.deriv(s, ds, tt); };
  bool ok = dopri5_control_step(m.sys, m.method, deriv, m.y, m.n + kWork, m.t, m.opt.dt, m.opt.max_step,
                                m.opt.max_steps, m.h, info, why, when);
  if (!control_step_verdict(ok, m.y, m.n, m.t + m.opt.dt, "cpg", why, when, info)) {
    m.y = m.saved;
    m.sys.regime = regime0;
    m.sys.surface = surface0;
    if (gait0) {
      m.held = held0;
      m.gait = *gait0;
    }
    return info;
  }
  m.t += m.opt.dt;
  info.abs_work = m.y[m.n];
  info.net_work = m.y[m.n + 1];
  info.dx = m.y[0] - x0;
  return info;
}

void CpgStepper::observation(double* out) {
  Impl& m = *impl_;
  const int J = m.joints;
  const double* y = m.y.data();
  const double* s = y + 6;  // the CPG's state: theta (J), r (J), r' (J), x (J), x' (J)
  m.held->output(s, m.q.data(), m.qd.data(), m.qdd.data());
  const double c = std::cos(y[2]), sn = std::sin(y[2]);
  int k = 0;
  out[k++] = y[2];
  for (int j = 0; j < J; ++j) out[k++] = m.q[j];
  out[k++] = c * y[3] + sn * y[4];
  out[k++] = c * y[4] - sn * y[3];
  out[k++] = y[5];
  for (int j = 0; j < J; ++j) out[k++] = m.qd[j];
  if (m.opt.observe_alpha) out[k++] = alpha();
  for (int j = 0; j < J; ++j) out[k++] = std::cos(s[j]);
  for (int j = 0; j < J; ++j) out[k++] = std::sin(s[j]);
  for (int j = 0; j < J; ++j) out[k++] = s[J + j];
}

CpgStepperBatch::CpgStepperBatch(const Robot& robot, std::shared_ptr<const Cpg> cpg, const CpgStepperOptions& options,
                                 int lanes) {
  if (lanes < 1 || lanes > 65536)
    throw std::invalid_argument("lanes must be in [1, 65536], got " + std::to_string(lanes));
  lanes_.reserve(lanes);
  for (int i = 0; i < lanes; ++i) lanes_.emplace_back(robot, cpg, options);
}

void CpgStepperBatch::step(const double* actions, std::vector<StepInfo>& info, double* obs, int threads) {
  const int B = lanes(), A = lanes_.front().action_size(), O = lanes_.front().observation_size();
  info.assign(B, StepInfo{});
  for_lanes(B, threads, [&](int first, int end) {
    for (int i = first; i < end; ++i) {
      info[i] = lanes_[i].step(actions + static_cast<std::size_t>(i) * A);
      lanes_[i].observation(obs + static_cast<std::size_t>(i) * O);
    }
  });
}

}  // namespace robodolphin
