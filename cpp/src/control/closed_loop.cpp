// The control loop (docs/model.md §19): one control step of the chain and the CPG at a time, the
// drive held over the step, measured by the head point's displacement over the last CPG period.
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "robodolphin/control.hpp"
#include "robodolphin/gait.hpp"
#include "robodolphin/simulate.hpp"

namespace robodolphin {

namespace {

void check(const ClosedLoopOptions& o, const Cpg& cpg) {
  if (!std::isfinite(o.control_dt) || o.control_dt < 1e-3 || o.control_dt > 1.0)
    throw std::invalid_argument("control_dt must be in [0.001, 1] s, got " + std::to_string(o.control_dt));
  const double T = 1.0 / cpg.drive().frequency;
  if (o.control_dt > 0.25 * T)
    throw std::invalid_argument("control_dt must be at most a quarter of the CPG period (" + std::to_string(0.25 * T) +
                                " s at " + std::to_string(cpg.drive().frequency) + " Hz), got " +
                                std::to_string(o.control_dt));
  if (!std::isfinite(o.duration) || !(o.duration > 0) || o.duration > 1000)
    throw std::invalid_argument("duration must be in (0, 1000] s, got " + std::to_string(o.duration));
  if (o.duration / o.control_dt > 1e6) throw std::invalid_argument("duration / control_dt must be at most 1e6 steps");
}

// r(t - T) from the control instants' positions (linear between them; the start before it).
double back(const std::vector<double>& t, const std::vector<double>& v, double at) {
  if (at <= t.front()) return v.front();
  const auto it = std::upper_bound(t.begin(), t.end(), at);
  const std::size_t i = static_cast<std::size_t>(it - t.begin()) - 1;
  if (i + 1 >= t.size()) return v.back();
  const double w = (at - t[i]) / (t[i + 1] - t[i]);
  return (1.0 - w) * v[i] + w * v[i + 1];
}

}  // namespace

ClosedLoopResult run_closed_loop(const Robot& robot, std::shared_ptr<const Cpg> cpg, Controller& controller,
                                 const SetpointStep& setpoint, const ClosedLoopOptions& o) {
  if (!cpg) throw std::invalid_argument("run_closed_loop needs a CPG");
  check(o, *cpg);
  if (!std::isfinite(setpoint.before) || !std::isfinite(setpoint.after) || !std::isfinite(setpoint.t_step))
    throw std::invalid_argument("the setpoint step must be finite");
  if (cpg->joints() != robot.links() - 1)
    throw std::invalid_argument("the CPG drives " + std::to_string(cpg->joints()) + " joints, the robot has " +
                                std::to_string(robot.links() - 1));
  ClosedLoopResult r;
  const long steps = static_cast<long>(std::llround(o.duration / o.control_dt));
  const int J = cpg->joints();
  constexpr int kSub = 8;  // samples per control step for the depth's and head pitch's integrals
  std::vector<double> y;   // empty: from rest (the chain) and the CPG's start state
  std::vector<double> int_y{0.0}, int_th{0.0};  // integrals of y_O1 and theta_1 from 0 to each instant
  double t = 0.0;
  CpgDrive drive = cpg->drive();
  for (long k = 0;; ++k) {
    // The measurement at t from the instants so far (the start's position when y is empty).
    const double x = y.empty() ? 0.0 : y[0], yy = y.empty() ? 0.0 : y[1], th1 = y.empty() ? 0.0 : y[2];
    r.t.push_back(t);
    r.x.push_back(x);
    r.y.push_back(yy);
    r.theta1.push_back(th1);
    ControlMeasurement m;
    m.t = t;
    const double T = 1.0 / drive.frequency, span = std::min(T, t);
    if (span > 0) {
      const double dx = x - back(r.t, r.x, t - span), dy = yy - back(r.t, r.y, t - span);
      m.speed = std::hypot(dx, dy) / span;
      m.path_pitch = std::atan2(dy, dx);
      m.depth = -(int_y.back() - back(r.t, int_y, t - span)) / span;
      m.head_pitch = (int_th.back() - back(r.t, int_th, t - span)) / span;
    }
    r.speed.push_back(m.speed);
    r.path_pitch.push_back(m.path_pitch);
    r.depth.push_back(m.depth);
    r.head_pitch.push_back(m.head_pitch);
    r.measured.push_back(controller.measured(m));
    r.setpoint.push_back(setpoint.at(t));
    if (k > 0) drive = controller.update(m, setpoint.at(t), drive, o.control_dt);
    r.frequency.push_back(drive.frequency);
    r.amplitude.push_back(drive.amplitude);
    r.offset.insert(r.offset.end(), drive.offset.begin(), drive.offset.begin() + J);
    if (k == steps) break;
    // One control step with the drive held.
    const FourierGait gait = FourierGait::from_cpg(cpg->with_drive(drive));
    const double t1 = (k + 1) * o.control_dt;
    SimOptions so;
    so.t0 = t;
    so.y0 = y;
    so.periods = (t1 - t) / gait.period();
    for (int i = 1; i <= kSub; ++i) so.sample_times.push_back(i == kSub ? t1 : t + (t1 - t) * i / kSub);
    so.rtol = o.rtol;
    so.atol = o.atol;
    so.integrator = o.integrator;
    so.record = true;
    so.dense_figures = false;
    const SimResult s = simulate(robot, gait, so);
    const int nq = robot.links() + 2;
    double iy = int_y.back(), ith = int_th.back(), ta = t, ya = yy, tha = th1;
    for (int i = 0; i < s.samples; ++i) {
      const double tb = s.t[i], yb = s.q[i * nq + 1], thb = s.q[i * nq + 2];
      iy += 0.5 * (tb - ta) * (ya + yb);
      ith += 0.5 * (tb - ta) * (tha + thb);
      ta = tb;
      ya = yb;
      tha = thb;
    }
    int_y.push_back(iy);
    int_th.push_back(ith);
    y = s.y_end;
    r.rhs_evals += s.rhs_evals;
    t = t1;
  }
  r.y_end = y;
  return r;
}

StepFigures step_figures(const std::vector<double>& t, const std::vector<double>& v, const SetpointStep& s,
                         double band, double window) {
  if (t.size() != v.size() || t.size() < 2) throw std::invalid_argument("step_figures needs matching series");
  if (!(band > 0 && band < 1)) throw std::invalid_argument("step_figures band must be in (0, 1)");
  if (!(window > 0)) throw std::invalid_argument("step_figures window must be > 0 s");
  const double nan = std::numeric_limits<double>::quiet_NaN();
  StepFigures f{nan, 0.0, nan, nan, band, false};
  const double step = s.after - s.before;
  if (step == 0.0) throw std::invalid_argument("step_figures needs a step (before != after)");
  double t10 = nan, t90 = nan, peak = 0.0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t[i] < s.t_step) continue;
    const double p = (v[i] - s.before) / step;  // progress, 0 before, 1 at the setpoint
    if (std::isnan(t10) && p >= 0.1) t10 = t[i];
    if (std::isnan(t90) && p >= 0.9) t90 = t[i];
    peak = std::max(peak, p - 1.0);
  }
  f.rise_time = t90 - t10;
  f.overshoot = 100.0 * peak;
  // Settling: the first instant from which every value to the end is within the band.
  double entered = nan;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t[i] < s.t_step) continue;
    if (std::fabs(v[i] - s.after) > band * std::fabs(step))
      entered = nan;
    else if (std::isnan(entered))
      entered = t[i];
  }
  if (!std::isnan(entered)) {
    f.settled = true;
    f.settling_time = entered - s.t_step;
  }
  double sum = 0.0;
  int n = 0;
  for (std::size_t i = 0; i < t.size(); ++i)
    if (t[i] >= t.back() - window && t[i] >= s.t_step) {
      sum += v[i];
      ++n;
    }
  if (n > 0) f.steady_error = s.after - sum / n;
  return f;
}

}  // namespace robodolphin
