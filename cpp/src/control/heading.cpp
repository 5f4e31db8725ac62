// Heading control's law and its actuation schedule (robodolphin/heading.hpp, docs/model.md §19.4).
#include <cmath>
#include <stdexcept>
#include <string>

#include "pi.hpp"
#include "robodolphin/heading.hpp"
#include "robodolphin/ramp.hpp"

namespace robodolphin {

void BiasSchedule::append(double t_start, double target) {
  const double from_value = to.empty() ? initial : to.back();
  start.push_back(t_start);
  from.push_back(from_value);
  to.push_back(target);
  if (target != 0.0) zero_ = false;
}

void BiasSchedule::eval(double t, double& b, double& b_dot, double& b_ddot) const {
  // The ramp that has started last by t: evaluations come at the latest step, near the back.
  std::size_t i = start.size();
  while (i > 0 && start[i - 1] > t) --i;
  if (i == 0) {
    b = initial;
    b_dot = b_ddot = 0.0;
    return;
  }
  --i;
  // The maneuver ramp's smootherstep (ramp.cpp), one control step long.
  InputRamp ramp;
  ramp.start = start[i];
  ramp.duration = interval;
  double s, s_dot, s_ddot;
  ramp.blend(t, s, s_dot, s_ddot);
  const double d = to[i] - from[i];
  b = from[i] + d * s;
  b_dot = d * s_dot;
  b_ddot = d * s_ddot;
}

HeadingController::HeadingController(PiGains gains, double kd, double b0) : g_(gains), kd_(kd), b0_(b0) {
  control::check_gains(g_, "heading controller");
  if (!std::isfinite(kd) || kd < 0 || kd > 1e6)
    throw std::invalid_argument("heading controller kd must be in [0, 1e6] s, got " + std::to_string(kd));
  const double lim = M_PI / 3;
  if (!(g_.u_min >= -lim && g_.u_max <= lim))
    throw std::invalid_argument("the heading controller's bias limits must be within [-60, 60] deg, got [" +
                                std::to_string(g_.u_min * 180 / M_PI) + ", " + std::to_string(g_.u_max * 180 / M_PI) +
                                "] deg");
  if (!std::isfinite(b0) || b0 < g_.u_min || b0 > g_.u_max)
    throw std::invalid_argument("the heading controller's start bias must be within its limits, got " +
                                std::to_string(b0 * 180 / M_PI) + " deg");
}

double HeadingController::update(double error, double rate, double dt) {
  // b = b0 - (kp e + ki I - kd psi'): the PI about -(b0 + kd psi') with the limits mirrored, then
  // negated (the derivative on the measurement: a setpoint step gives no kick).
  PiGains mirrored = g_;
  mirrored.u_min = -g_.u_max;
  mirrored.u_max = -g_.u_min;
  return -control::pi_step(mirrored, -(b0_ + kd_ * rate), error, dt, integral_);
}

}  // namespace robodolphin
