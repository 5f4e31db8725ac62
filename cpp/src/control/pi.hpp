// The PI law the controllers share (robodolphin/control.hpp): u = u0 + kp e + ki I with
// conditional integration (I' = e only while the unclamped output is inside [u_min, u_max], or
// the error drives it back inside).
#pragma once

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "robodolphin/control.hpp"

namespace robodolphin::control {

inline void check_gains(const PiGains& g, const char* what) {
  const std::string w(what);
  if (!std::isfinite(g.kp) || g.kp < 0 || g.kp > 1e6)
    throw std::invalid_argument(w + " kp must be in [0, 1e6], got " + std::to_string(g.kp));
  if (!std::isfinite(g.ki) || g.ki < 0 || g.ki > 1e6)
    throw std::invalid_argument(w + " ki must be in [0, 1e6], got " + std::to_string(g.ki));
  if (!std::isfinite(g.u_min) || !std::isfinite(g.u_max) || !(g.u_min < g.u_max))
    throw std::invalid_argument(w + " output limits must be finite with u_min < u_max, got [" +
                                std::to_string(g.u_min) + ", " + std::to_string(g.u_max) + "]");
}

// One PI update; integral is the controller's memory.
inline double pi_step(const PiGains& g, double u0, double error, double dt, double& integral) {
  const double trial = integral + error * dt;
  const double raw = u0 + g.kp * error + g.ki * trial;
  const bool above = raw > g.u_max, below = raw < g.u_min;
  if (!(above && error > 0) && !(below && error < 0)) integral = trial;
  return std::clamp(u0 + g.kp * error + g.ki * integral, g.u_min, g.u_max);
}

}  // namespace robodolphin::control
