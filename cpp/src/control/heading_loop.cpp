// The heading loop (robodolphin/heading.hpp, docs/model.md §19.4): one spatial run, the
// controller called from the run's samples, its commands ramped into the yaw joint's bias.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>

#include "robodolphin/heading.hpp"
#include "robodolphin/simulate.hpp"
#include "robodolphin/spatial_dynamics.hpp"
#include "robodolphin/spatial_pose.hpp"

namespace robodolphin {

namespace {

constexpr int kSub = 4;  // samples per control step for c(t - T)

int point_index(const SpatialModel& m, const std::string& name) {
  for (int i = 0; i < m.points; ++i)
    if (name == m.point_names[i]) return i;
  throw std::invalid_argument("the spatial model has no point " + name);
}

// The nearest multiple of 2 pi to `ref - a` added to a.
double unwrap(double a, double ref) { return a + 2.0 * M_PI * std::round((ref - a) / (2.0 * M_PI)); }

}  // namespace

HeadingLoopResult run_heading_loop(const SpatialRobot& robot, const FourierGait& gait, int yaw_joint,
                                   HeadingController& controller, const SetpointStep& setpoint,
                                   const HeadingLoopOptions& o) {
  const int n = robot.links();
  const SpatialModel& model = robot.model();
  if (yaw_joint < 0 || yaw_joint >= n - 1)
    throw std::invalid_argument("yaw_joint must be in [0, " + std::to_string(n - 2) + "], got " +
                                std::to_string(yaw_joint));
  if (model.joint_axes.at(yaw_joint) != "yaw")
    throw std::invalid_argument("joint " + std::to_string(yaw_joint) + " is a " + model.joint_axes[yaw_joint] +
                                " joint: heading control needs a yaw joint");
  const double T = gait.period();
  if (!std::isfinite(o.control_dt) || o.control_dt < T / 16 * (1 - 1e-12) || o.control_dt > 1.0)
    throw std::invalid_argument("control_dt must be in [T/16, 1] s = [" + std::to_string(T / 16) + ", 1] s, got " +
                                std::to_string(o.control_dt));
  if (!std::isfinite(o.duration) || !(o.duration > 0) || o.duration > 1000)
    throw std::invalid_argument("duration must be in (0, 1000] s, got " + std::to_string(o.duration));
  const long steps = std::max(1L, static_cast<long>(std::llround(o.duration / o.control_dt)));
  if (steps > 100000) throw std::invalid_argument("duration / control_dt must be at most 100000 steps");
  if (!std::isfinite(setpoint.before) || !std::isfinite(setpoint.after) || !std::isfinite(setpoint.t_step))
    throw std::invalid_argument("the heading setpoint step must be finite");
  if (o.integrator != "dopri5" && o.integrator != "dop853")
    throw std::invalid_argument("the heading loop needs a one-step integrator (dopri5 or dop853), got '" +
                                o.integrator + "'");
  const double dt = o.control_dt, duration = steps * dt;

  BiasSchedule schedule;
  schedule.joint = yaw_joint;
  schedule.interval = dt;
  schedule.initial = controller.b0();

  // The mass centre from the model's points: G_1 = O1, G_i (i >= 2) by name.
  const RobotParams& rp = robot.robot();
  std::vector<int> points{point_index(model, "O1")};
  for (int i = 2; i <= n; ++i) points.push_back(point_index(model, "G" + std::to_string(i)));
  double total = 0.0;
  for (int i = 0; i < n; ++i) total += rp.mass[i];
  SpatialDynamics pose(robot);
  pose.set_schedule(&schedule);
  std::vector<double> pos;

  HeadingLoopResult r;
  r.period = T;
  std::vector<double> ts, cx, cz;  // every sample's time and mass centre (x, z)
  long sample = 0;
  double last_heading = setpoint.before, last_head = 0.0;
  auto observe = [&](double t, const double* y) {
    pose.set_pose(t, y, gait);
    pose.positions(pos);
    double c[3] = {0.0, 0.0, 0.0};
    for (int i = 0; i < n; ++i)
      for (int k = 0; k < 3; ++k) c[k] += rp.mass[i] * pos[3 * points[i] + k];
    for (double& v : c) v /= total;
    ts.push_back(t);
    cx.push_back(c[0]);
    cz.push_back(c[2]);
    double b, bd, bdd;
    schedule.eval(t, b, bd, bdd);
    r.bias_peak = std::max(r.bias_peak, std::fabs(b));
    if (sample++ % kSub != 0) return;
    // A control instant: the heading over the last period (since the start before one has passed).
    const bool first = r.t.empty();
    const double span = std::min(T, t);
    double psi = std::numeric_limits<double>::quiet_NaN();
    if (!first && span > 0) {
      const double back = t - span;
      const auto it = std::upper_bound(ts.begin(), ts.end(), back);
      std::size_t i = it == ts.begin() ? 0 : static_cast<std::size_t>(it - ts.begin()) - 1;
      double bx = cx[i], bz = cz[i];
      if (i + 1 < ts.size() && ts[i] < back) {
        const double w = (back - ts[i]) / (ts[i + 1] - ts[i]);
        bx = (1.0 - w) * cx[i] + w * cx[i + 1];
        bz = (1.0 - w) * cz[i] + w * cz[i + 1];
      }
      psi = unwrap(std::atan2(-(c[2] - bz), c[0] - bx), last_heading);
      last_heading = psi;
    }
    const double head = unwrap(quaternion_attitude(y + 3).heading, last_head);
    last_head = head;
    const double sp = setpoint.at(t);
    const double e = std::isnan(psi) ? 0.0 : std::remainder(sp - psi, 2.0 * M_PI);
    double command = schedule.to.empty() ? schedule.initial : schedule.to.back();
    if (!first && r.t.size() <= static_cast<std::size_t>(steps) - 1) {
      const double prev = r.heading.back();
      const double rate = std::isnan(prev) || std::isnan(psi) ? 0.0 : (psi - prev) / dt;
      command = controller.update(e, rate, dt);
      schedule.append(t + dt, command);
    }
    r.t.push_back(t);
    r.setpoint.push_back(sp);
    r.heading.push_back(psi);
    r.error.push_back(std::isnan(psi) ? std::numeric_limits<double>::quiet_NaN() : e);
    r.command.push_back(command);
    r.bias.push_back(b);
    r.com.insert(r.com.end(), c, c + 3);
    r.head_heading.push_back(head);
  };

  SimOptions so;
  so.t0 = 0.0;
  so.y0 = o.y0;
  so.periods = duration / T;
  for (long j = 0; j <= steps * kSub; ++j) so.sample_times.push_back(std::min(duration, j * (dt / kSub)));
  so.rtol = o.rtol;
  so.atol = o.atol;
  so.integrator = o.integrator;
  so.record = false;
  so.dense_figures = false;
  so.schedule = &schedule;
  so.observer = observe;
  const SimResult s = simulate(robot, gait, so);
  r.y_end = s.y_end;
  r.rhs_evals = s.rhs_evals;
  r.steps = s.steps;
  return r;
}

}  // namespace robodolphin
