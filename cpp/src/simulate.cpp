#include "robodolphin/simulate.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "robodolphin/cpg.hpp"
#include "robodolphin/integrator.hpp"
#include "cycle_metrics.hpp"
#include "output.hpp"
#include "run.hpp"
#include "system.hpp"
#include "tracking_figures.hpp"

namespace robodolphin {

void TorqueTable::validate(int expected_joints) const {
  if (joints != expected_joints)
    throw std::invalid_argument("torque table must have " + std::to_string(expected_joints) +
                                " joint columns, got " + std::to_string(joints));
  if (times.size() < 2 || values.size() != times.size() * static_cast<std::size_t>(joints))
    throw std::invalid_argument("torque table needs >= 2 rows and times.size() x joints values");
  for (std::size_t i = 0; i < times.size(); ++i) {
    if (!std::isfinite(times[i]) || (i > 0 && !(times[i] > times[i - 1])))
      throw std::invalid_argument("torque table times must be finite and strictly increasing");
  }
  for (double v : values)
    if (!std::isfinite(v)) throw std::invalid_argument("torque table values must be finite");
}

void TorqueTable::eval(double t, double* tau) const {
  const std::size_t n = times.size();
  std::size_t i;
  double w;
  if (t <= times.front()) {
    i = 0;
    w = 0.0;
  } else if (t >= times.back()) {
    i = n - 2;
    w = 1.0;
  } else {
    i = static_cast<std::size_t>(std::upper_bound(times.begin(), times.end(), t) - times.begin()) - 1;
    w = (t - times[i]) / (times[i + 1] - times[i]);
  }
  for (int k = 0; k < joints; ++k)
    tau[k] = (1.0 - w) * values[i * joints + k] + w * values[(i + 1) * joints + k];
}

namespace {

Mode mode_of(const Robot& robot, const TorqueTable* torques) {
  return torques ? Mode::TorqueDriven : robot.tracking() ? Mode::Tracking : Mode::Prescribed;
}

// The entries of the state (tracking: with the quadratures), without a CPG gait's states.
std::size_t state_size(const Robot& robot, Mode mode) {
  const int nu = robot.links() + 2;
  if (mode == Mode::Prescribed) return 6;
  if (mode == Mode::TorqueDriven) return 2 * nu;
  std::size_t states = 0;
  for (const auto& a : robot.actuators()) states += a->states();
  return 2 * nu + states + kTrackingEnergies;
}

std::vector<double> chain_initial_state(const Robot& robot, const FourierGait& gait, const SimOptions& opt, Mode mode);

// The chain's initial state, then a CPG gait's: from y0 when it has them, else the CPG's start
// state at t0 (docs/model.md §18.3).
std::vector<double> initial_state(const Robot& robot, const FourierGait& gait, const SimOptions& opt, Mode mode) {
  std::vector<double> y = chain_initial_state(robot, gait, opt, mode);
  const int nc = mode == Mode::TorqueDriven ? 0 : gait.cpg_states();
  if (nc > 0 && !(opt.y0.size() == state_size(robot, mode) + nc)) {
    y.resize(state_size(robot, mode) + nc, 0.0);
    gait.cpg()->start_state(opt.t0, y.data() + state_size(robot, mode));
  }
  return y;
}

std::vector<double> chain_initial_state(const Robot& robot, const FourierGait& gait, const SimOptions& opt, Mode mode) {
  const std::size_t full = state_size(robot, mode);
  if (!opt.y0.empty()) {
    std::vector<double> y = opt.y0;
    if (y.size() < full) y.resize(full, 0.0);  // a tracking state without its quadratures: they start at 0
    return y;
  }
  if (mode == Mode::Prescribed) return std::vector<double>(6, 0.0);
  const int n = robot.links(), nu = n + 2;
  std::vector<double> th(n - 1), dth(n - 1), ddth(n - 1), y(full, 0.0);
  if (gait.cpg() && mode == Mode::Tracking) {  // the joints at the CPG's start output
    std::vector<double> s(gait.cpg_states());
    gait.cpg()->start_state(opt.t0, s.data());
    gait.cpg()->output(s.data(), th.data(), dth.data(), ddth.data());
  } else {
    gait.eval(opt.t0, th.data(), dth.data(), ddth.data());
  }
  double rate = 0.0;
  for (int k = 0; k < n - 1; ++k) {
    y[3 + k] = th[k];
    rate += dth[k];
    y[nu + 3 + k] = rate;
  }
  return y;
}

void validate(const Robot& robot, const FourierGait& gait, const SimOptions& opt,
              const TorqueTable* torques) {
  const int n = robot.links();
  if (gait.joints() != n - 1)
    throw std::invalid_argument("gait has " + std::to_string(gait.joints()) + " joints; the " +
                                std::to_string(n) + "-link robot needs " + std::to_string(n - 1));
  check_options(opt);
  if (opt.schedule) throw std::invalid_argument("a bias schedule needs a spatial chain (robot.joint_axes)");
  if (opt.ramp.active())
    throw std::invalid_argument("a maneuver ramp needs a spatial chain (robot.joint_axes): the planar chain cannot steer");
  const double T = gait.period(), t_end = opt.t0 + opt.periods * T;
  for (std::size_t i = 0; i < opt.sample_times.size(); ++i) {
    const double t = opt.sample_times[i];
    if (!std::isfinite(t) || t < opt.t0 - 1e-12 || t > t_end + 1e-12 ||
        (i > 0 && !(t > opt.sample_times[i - 1])))
      throw std::invalid_argument("sample_times must increase strictly within [t0, t0 + periods T]");
  }
  const Mode mode = mode_of(robot, torques);
  if (torques && robot.tracking())
    throw std::invalid_argument("a torque table and actuators (actuator.model other than \"ideal\") exclude each "
                                "other: the actuators give the torques");
  const std::size_t ny = state_size(robot, mode);
  if (gait.cpg() && torques)
    throw std::invalid_argument("a torque table and a CPG gait exclude each other: the CPG drives the joints' motion");
  if (!opt.y0.empty()) {
    const std::size_t bare = mode == Mode::Tracking ? ny - kTrackingEnergies : ny;
    // With a CPG gait y0 may also carry its states after the chain's full state.
    const std::size_t with_cpg = gait.cpg() ? ny + gait.cpg_states() : 0;
    if (opt.y0.size() != ny && opt.y0.size() != bare && opt.y0.size() != with_cpg)
      throw std::invalid_argument("initial state y0 must have " + std::to_string(bare) +
                                  (bare != ny ? " or " + std::to_string(ny) : std::string()) +
                                  (with_cpg ? " or " + std::to_string(with_cpg) + " (with the CPG's states)" : std::string()) +
                                  " entries, got " + std::to_string(opt.y0.size()));
    for (double v : opt.y0)
      if (!std::isfinite(v)) throw std::invalid_argument("initial state y0 must be finite (got NaN/inf)");
  }
  if (torques) torques->validate(n - 1);
}

}  // namespace

// The ranges are the configuration schema's (sim.*, bindings/robodolphin/schema.py); tests/test_schema.py
// checks each bound from both sides.
void check_options(const SimOptions& opt) {
  if (!(opt.periods > 0) || !(opt.periods <= 1e5))
    throw std::invalid_argument("periods must be in (0, 100000], got " + std::to_string(opt.periods));
  if (opt.samples_per_period < 1 || opt.samples_per_period > 100000)
    throw std::invalid_argument("samples_per_period must be in [1, 100000], got " +
                                std::to_string(opt.samples_per_period));
  if (!(opt.rtol > 0) || !(opt.rtol < 1))
    throw std::invalid_argument("rtol must be in (0, 1), got " + std::to_string(opt.rtol));
  if (!(opt.atol > 0) || !(opt.atol < 1))
    throw std::invalid_argument("atol must be in (0, 1), got " + std::to_string(opt.atol));
  if (!std::isfinite(opt.t0)) throw std::invalid_argument("t0 must be finite");
  if (opt.max_steps_per_output < 1)
    throw std::invalid_argument("max_steps_per_output must be >= 1, got " + std::to_string(opt.max_steps_per_output));
  const IntegratorInfo& info = integrator(opt.integrator);
  if (info.check) info.check(opt);
  if ((opt.schedule || opt.observer) && opt.integrator != "dopri5" && opt.integrator != "dop853")
    throw std::invalid_argument("a bias schedule or an observer needs a one-step integrator (dopri5 or dop853), got '" +
                                opt.integrator + "'");
}


SimResult simulate(const Robot& robot, const FourierGait& gait, const SimOptions& opt,
                   const TorqueTable* torques) {
  validate(robot, gait, opt, torques);
  const IntegratorInfo& info = integrator(opt.integrator);
  const auto wall0 = std::chrono::steady_clock::now();
  SimResult res;
  res.links = robot.links();
  res.points = robot.model().points;
  res.period = gait.period();
  res.duration = opt.periods * res.period;
  System sys(robot, gait, opt, torques);
  Recorder rec(res, opt.t0 + res.duration - res.period * (1 + 1e-9));
  std::vector<double> boundary_x;
  const std::vector<double> y0 = initial_state(robot, gait, opt, mode_of(robot, torques));
  CycleFigures figures;
  CycleFigures* dense = info.dense_output && opt.dense_figures ? &figures : nullptr;
  const std::vector<Stop> stops = build_stops(opt, res.period);
  Run run{sys, opt, res.period, stops, y0, rec, boundary_x, res, dense};
  info.run(run);
  summarize(res, opt, boundary_x, robot.links(), dense, sys.dyn.tip_point(), sys.dyn.switched().link());
  if (sys.tracking()) {
    bool motor = false;
    for (const auto& a : robot.actuators()) motor = motor || a->has_motor();
    tracking_figures(res, opt.t0 + res.duration, motor);
  }
  res.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return res;
}

}  // namespace robodolphin
