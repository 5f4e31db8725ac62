// Speed control through the CPG's frequency or amplitude (docs/model.md §19.1).
#include "pi.hpp"

namespace robodolphin {

SpeedController::SpeedController(Actuate actuate, PiGains gains, const CpgDrive& start)
    : actuate_(actuate), g_(gains), u0_(actuate == Actuate::Frequency ? start.frequency : start.amplitude) {
  control::check_gains(g_, "speed controller");
  if (actuate_ == Actuate::Frequency && !(g_.u_min > 0 && g_.u_max <= 20))
    throw std::invalid_argument("speed controller frequency limits must be within (0, 20] Hz");
  if (actuate_ == Actuate::Amplitude && !(g_.u_min >= 0 && g_.u_max <= 10))
    throw std::invalid_argument("speed controller amplitude limits must be within [0, 10]");
  u0_ = std::clamp(u0_, g_.u_min, g_.u_max);
}

CpgDrive SpeedController::update(const ControlMeasurement& m, double setpoint, const CpgDrive& current, double dt) {
  CpgDrive d = current;
  const double u = control::pi_step(g_, u0_, setpoint - m.speed, dt, integral_);
  if (actuate_ == Actuate::Frequency)
    d.frequency = u;
  else
    d.amplitude = u;
  return d;
}

}  // namespace robodolphin
