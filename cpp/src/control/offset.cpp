// Depth and head-pitch control through the joints' offset (docs/model.md §19.2).
#include <cmath>

#include "pi.hpp"

namespace robodolphin {

OffsetController::OffsetController(Measure measure, PiGains gains, std::vector<double> weights)
    : measure_(measure), g_(gains), w_(std::move(weights)) {
  control::check_gains(g_, measure == Measure::Depth ? "depth controller" : "head-pitch controller");
  if (!(g_.u_min >= -M_PI / 2 && g_.u_max <= M_PI / 2))
    throw std::invalid_argument("the offset limits must be within [-pi/2, pi/2] rad");
  for (double w : w_)
    if (!std::isfinite(w) || std::fabs(w) > 1)
      throw std::invalid_argument("the offset weights must be in [-1, 1], got " + std::to_string(w));
}

CpgDrive OffsetController::update(const ControlMeasurement& m, double setpoint, const CpgDrive& current, double dt) {
  CpgDrive d = current;
  // delta = -(kp e + ki I): the PI on -e with the limits mirrored, then negated.
  PiGains mirrored = g_;
  mirrored.u_min = -g_.u_max;
  mirrored.u_max = -g_.u_min;
  const double delta = -control::pi_step(mirrored, 0.0, setpoint - measured(m), dt, integral_);
  const std::size_t J = d.offset.size();
  if (!w_.empty() && w_.size() != J)
    throw std::invalid_argument("the offset weights need one entry per joint (" + std::to_string(J) + ")");
  for (std::size_t i = 0; i < J; ++i) d.offset[i] = delta * (w_.empty() ? 1.0 : w_[i]);
  return d;
}

}  // namespace robodolphin
