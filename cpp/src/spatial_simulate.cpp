// simulate() of a spatial chain: its checks, its rest state, the registry's spatial run function,
// the summary and the spatial summary (docs/model.md §15.8).
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "robodolphin/heading.hpp"
#include "robodolphin/integrator.hpp"
#include "robodolphin/simulate.hpp"
#include "robodolphin/spatial_pose.hpp"
#include "cycle_metrics.hpp"
#include "output.hpp"
#include "run.hpp"
#include "spatial_merit.hpp"
#include "system.hpp"

namespace robodolphin {
namespace {

std::vector<double> initial_state(const SpatialRobot& robot, const FourierGait& gait, const SimOptions& opt,
                                  bool prescribed) {
  if (!opt.y0.empty()) return opt.y0;
  const int n = robot.links(), nc = n + 6, nu = n + 5;
  std::vector<double> y(prescribed ? SpatialDynamics::kPrescribedState : nc + nu, 0.0);
  y[3] = 1.0;
  if (prescribed) return y;
  std::vector<double> th(n - 1), dth(n - 1), ddth(n - 1);
  gait.eval(opt.t0, th.data(), dth.data(), ddth.data());
  for (int k = 0; k < n - 1; ++k) {
    y[7 + k] = th[k];
    y[nc + 6 + k] = dth[k];
  }
  return y;
}

void validate(const SpatialRobot& robot, const FourierGait& gait, const SimOptions& opt, const TorqueTable* torques) {
  const int n = robot.links();
  if (gait.cpg()) throw std::invalid_argument("a CPG gait (gait.generator = \"cpg\") drives the planar chain only");
  if (gait.joints() != n - 1)
    throw std::invalid_argument("gait has " + std::to_string(gait.joints()) + " joints; the " + std::to_string(n) +
                                "-link robot needs " + std::to_string(n - 1));
  check_options(opt);
  const double T = gait.period(), t_end = opt.t0 + opt.periods * T;
  for (std::size_t i = 0; i < opt.sample_times.size(); ++i) {
    const double t = opt.sample_times[i];
    if (!std::isfinite(t) || t < opt.t0 - 1e-12 || t > t_end + 1e-12 || (i > 0 && !(t > opt.sample_times[i - 1])))
      throw std::invalid_argument("sample_times must increase strictly within [t0, t0 + periods T]");
  }
  const std::size_t ny = torques == nullptr ? SpatialDynamics::kPrescribedState : 2 * n + 11;
  if (!opt.y0.empty()) {
    if (opt.y0.size() != ny)
      throw std::invalid_argument("initial state y0 must have " + std::to_string(ny) + " entries, got " +
                                  std::to_string(opt.y0.size()) +
                                  (torques ? " ((q, u) of the spatial model)" : " ((r, q, v, w): O1, quaternion, v, w)"));
    for (double v : opt.y0)
      if (!std::isfinite(v)) throw std::invalid_argument("initial state y0 must be finite (got NaN/inf)");
    const double q2 = opt.y0[3] * opt.y0[3] + opt.y0[4] * opt.y0[4] + opt.y0[5] * opt.y0[5] + opt.y0[6] * opt.y0[6];
    if (!(q2 >= 0.25 && q2 <= 4.0))
      throw std::invalid_argument("the head's quaternion y0[3:7] must have a norm in [0.5, 2] (a unit quaternion), got " +
                                  std::to_string(std::sqrt(q2)));
  }
  if (torques) torques->validate(n - 1);
  if (opt.schedule) {
    if (torques) throw std::invalid_argument("a bias schedule needs the prescribed mode (no torques)");
    if (opt.schedule->joint < 0 || opt.schedule->joint >= n - 1)
      throw std::invalid_argument("the bias schedule's joint must be in [0, " + std::to_string(n - 2) + "]");
  }
  if (opt.ramp.active()) {
    if (torques) throw std::invalid_argument("a maneuver ramp needs the prescribed mode (no torques)");
    opt.ramp.check(n - 1);
    opt.ramp.check_links(n);
  }
}

double wrap(double a) { return std::remainder(a, 2.0 * M_PI); }

// The spatial summary from the states at the period boundaries and the end state.
void summarize_spatial(SimResult& r, const std::vector<double>& y0, const std::vector<double>& boundary_y) {
  const std::size_t ny = y0.size();
  auto O1 = [](const double* y) { return std::vector<double>{y[0], y[1], y[2]}; };
  r.track_start = O1(y0.data());
  r.track_end = O1(r.y_end.data());
  auto heading = [](const double* y) { return quaternion_attitude(y + 3).heading; };
  r.period_heading_change.clear();
  r.period_depth_change.clear();
  const std::size_t nb = boundary_y.size() / ny;
  double total = 0.0;
  const double* last = y0.data();
  for (std::size_t k = 0; k < nb; ++k) {
    const double* y = boundary_y.data() + k * ny;
    if (k > 0) {
      const double* p = boundary_y.data() + (k - 1) * ny;
      r.period_heading_change.push_back(wrap(heading(y) - heading(p)));
      r.period_depth_change.push_back(-(y[1] - p[1]));
    }
    total += wrap(heading(y) - heading(last));
    last = y;
  }
  total += wrap(heading(r.y_end.data()) - heading(last));
  r.heading_change = total;
  if (nb >= 2) {
    const double* a = boundary_y.data() + (nb - 2) * ny;
    const double* b = boundary_y.data() + (nb - 1) * ny;
    const double dx = b[0] - a[0], dy = b[1] - a[1], dz = b[2] - a[2];
    r.path_heading = std::atan2(-dz, dx);
    r.path_pitch = std::atan2(dy, std::hypot(dx, dz));
  }
  const Attitude end = quaternion_attitude(r.y_end.data() + 3);
  r.head_pitch = end.pitch;
  r.head_roll = end.roll;
}

// Fewer recorded samples per period than this leave the run's tip excursion NaN: K samples fall short of
// the path's diameter by up to about (pi / K)^2 / 4 of it, 1 % at 16 (docs/model.md §15.9).
constexpr int kMinTipSamples = 16;

// The last period's figures of merit (docs/model.md §15.9): the joint power's parts and the fluke's
// mean force from the dense output, or else from the recorded samples spanning the period; the tip's
// excursion (from those samples) and the thrust across and along the run's own direction over its
// last whole period, e = d / |d| with d O1's displacement over it (the period path_heading and
// path_pitch are read from).
void last_period_merit(const SpatialRobot& robot, const SimOptions& opt, const std::vector<double>& y0,
                       const std::vector<double>& boundary_y, const CycleFigures* dense, SimResult& res) {
  const double T = res.period, t_end = opt.t0 + res.duration, t_from = t_end - T - 1e-9 * T;
  if (!(res.duration >= T * (1 - 1e-9))) return;
  int from = 0;
  while (from < res.samples && res.t[from] < t_from) ++from;
  const bool spans = res.samples - from >= 2 && res.t.back() >= t_end - 1e-9 * T && res.t[from] <= t_from + 2e-9 * T;
  if (dense && dense->span > 0) {
    res.mean_positive_power = dense->positive_energy / dense->span;
    res.mean_absolute_power = dense->absolute_energy / dense->span;
    res.fluke_force_mean = {dense->impulse_x / dense->span, dense->impulse_y / dense->span,
                            dense->impulse_z / dense->span};
  } else if (spans) {
    double pos = 0.0, abs = 0.0;
    std::vector<double> force;
    if (sampled_merit_means(res, from, pos, abs, force)) {
      res.mean_positive_power = pos;
      res.mean_absolute_power = abs;
      res.fluke_force_mean = force;
    }
  }
  // The last whole period's displacement: between the last two period boundaries (the start's state
  // before the first).
  const std::size_t ny = y0.size(), nb = boundary_y.size() / ny;
  if (nb == 0) return;
  const double* b = boundary_y.data() + (nb - 1) * ny;
  const double* a = nb >= 2 ? boundary_y.data() + (nb - 2) * ny : y0.data();
  const double d[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
  const double len = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  if (!(len > 0)) return;
  const double e[3] = {d[0] / len, d[1] / len, d[2] / len};
  if (res.fluke_force_mean.size() == 3)
    res.fluke_thrust = res.fluke_force_mean[0] * e[0] + res.fluke_force_mean[1] * e[1] + res.fluke_force_mean[2] * e[2];
  const int per_period = opt.sample_times.empty() ? opt.samples_per_period : res.samples - from - 1;
  if (spans && per_period >= kMinTipSamples)
    res.tip_excursion = tip_excursion_across(res, spatial_tip_point(robot), e, from);
}

}  // namespace

SimResult simulate(const SpatialRobot& robot, const FourierGait& gait, const SimOptions& opt,
                   const TorqueTable* torques) {
  validate(robot, gait, opt, torques);
  const IntegratorInfo& info = integrator(opt.integrator);
  const auto wall0 = std::chrono::steady_clock::now();
  SimResult res;
  res.links = robot.links();
  res.points = robot.model().points;
  res.dim = 3;
  res.period = gait.period();
  res.duration = opt.periods * res.period;
  SpatialSystem sys(robot, gait, opt, torques);
  if (opt.ramp.active()) sys.dyn.set_ramp(&opt.ramp);
  if (opt.schedule) sys.dyn.set_schedule(opt.schedule);
  Recorder rec(res, opt.t0 + res.duration - res.period * (1 + 1e-9));
  std::vector<double> boundary_x, boundary_y;
  const std::vector<double> y0 = initial_state(robot, gait, opt, torques == nullptr);
  CycleFigures figures;
  CycleFigures* dense = info.dense_output && opt.dense_figures ? &figures : nullptr;
  const std::vector<Stop> stops = build_stops(opt, res.period);
  SpatialRun run{sys, opt, res.period, stops, y0, rec, boundary_x, res, dense, &boundary_y};
  info.run_spatial(run);
  summarize(res, opt, boundary_x, robot.links(), dense);
  summarize_spatial(res, y0, boundary_y);
  last_period_merit(robot, opt, y0, boundary_y, dense, res);
  res.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return res;
}

}  // namespace robodolphin
