// Pitch control through the joints' offset (docs/model.md §18.2).
#include <cmath>

#include "pi.hpp"

namespace robodolphin {

PitchController::PitchController(PiGains gains, std::vector<double> weights) : g_(gains), w_(std::move(weights)) {
  control::check_gains(g_, "pitch controller");
  if (!(g_.u_min >= -M_PI / 2 && g_.u_max <= M_PI / 2))
    throw std::invalid_argument("pitch controller offset limits must be within [-pi/2, pi/2] rad");
  for (double w : w_)
    if (!std::isfinite(w) || std::fabs(w) > 1)
      throw std::invalid_argument("pitch controller weights must be in [-1, 1], got " + std::to_string(w));
}

CpgDrive PitchController::update(const ControlMeasurement& m, double setpoint, const CpgDrive& current, double dt) {
  CpgDrive d = current;
  const double delta = control::pi_step(g_, 0.0, setpoint - m.path_pitch, dt, integral_);
  const std::size_t J = d.offset.size();
  if (!w_.empty() && w_.size() != J)
    throw std::invalid_argument("pitch controller weights need one entry per joint (" + std::to_string(J) + ")");
  for (std::size_t i = 0; i < J; ++i) d.offset[i] = delta * (w_.empty() ? 1.0 : w_[i]);
  return d;
}

}  // namespace robodolphin
