#include "robodolphin/ramp.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace robodolphin {

void InputRamp::check(int joints) const {
  if (!active()) return;
  if (!std::isfinite(start)) throw std::invalid_argument("ramp start (t_switch) must be finite");
  if (!(duration > 0) || !std::isfinite(duration))
    throw std::invalid_argument("ramp duration (t_ramp) must be finite and > 0 s, got " + std::to_string(duration));
  if (!bias.empty() && bias.size() != static_cast<std::size_t>(joints))
    throw std::invalid_argument("ramp bias needs one entry per joint (" + std::to_string(joints) + "), got " +
                                std::to_string(bias.size()));
  if (!flippers.empty() && flippers.size() != 2)
    throw std::invalid_argument("ramp flippers needs 2 entries (starboard, port), got " +
                                std::to_string(flippers.size()));
  for (double v : bias)
    if (!std::isfinite(v)) throw std::invalid_argument("ramp bias must be finite");
  for (double v : flippers)
    if (!std::isfinite(v)) throw std::invalid_argument("ramp flippers must be finite");
  for (double v : buoyancy)
    if (!std::isfinite(v)) throw std::invalid_argument("ramp buoyancy must be finite");
}

void InputRamp::check_links(int links) const {
  if (!buoyancy.empty() && buoyancy.size() != static_cast<std::size_t>(links))
    throw std::invalid_argument("ramp buoyancy needs one entry per link (" + std::to_string(links) + "), got " +
                                std::to_string(buoyancy.size()));
}

void InputRamp::blend(double t, double& s, double& s_dot, double& s_ddot) const {
  const double x = (t - start) / duration;
  if (!(x > 0.0)) {
    s = s_dot = s_ddot = 0.0;
  } else if (x >= 1.0) {
    s = 1.0;
    s_dot = s_ddot = 0.0;
  } else {
    const double x2 = x * x, r = 1.0 / duration;
    s = x2 * x * (10.0 + x * (-15.0 + 6.0 * x));
    s_dot = 30.0 * x2 * (1.0 - x) * (1.0 - x) * r;
    s_ddot = 60.0 * x * (1.0 - x) * (1.0 - 2.0 * x) * r * r;
  }
}

double InputRamp::value(double t) const {
  double s, sd, sdd;
  blend(t, s, sd, sdd);
  return s;
}

}  // namespace robodolphin
