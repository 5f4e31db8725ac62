#include "robodolphin/loads/gravity_buoyancy.hpp"

#include "robodolphin/loads/keys.hpp"

namespace robodolphin {

GravityBuoyancy::GravityBuoyancy(bool on, std::vector<Link> links) : on_(on), links_(std::move(links)) {
  for (std::size_t i = 0; i < links_.size(); ++i) {
    const Link& l = links_[i];
    const bool moment = (l.net != 0.0 && (l.arm.x != 0.0 || l.arm.y != 0.0 || l.arm.z != 0.0)) ||
                        (l.buoyant != 0.0 && (l.centre.x != 0.0 || l.centre.y != 0.0 || l.centre.z != 0.0));
    if (l.net != 0.0 || moment) active_.push_back(static_cast<int>(i));
  }
}

void GravityBuoyancy::wrench(int i, Vec3 Y, Vec3& force, Vec3& moment) const {
  const Link& l = links_[i];
  force = l.net * Y;
  moment = cross(l.arm, force) + cross(l.centre, l.buoyant * Y);
}

void GravityBuoyancy::apply(const SpatialMotion& m, SpatialLoads& out) const {
  for (int i : active_) {
    Vec3 f, t;
    wrench(i, m.up(i), f, t);
    out.add_force(i, f);
    out.add_moment(i, t);
  }
  if (m.ramp && !m.ramp->buoyancy.empty()) {
    const double s = m.ramp->value(m.t);
    for (std::size_t i = 0; i < links_.size(); ++i) {
      const double db = m.ramp->buoyancy[i];
      if (db == 0.0) continue;
      const Link& l = links_[i];
      const Vec3 f = (db * s) * m.up(static_cast<int>(i));
      out.add_force(static_cast<int>(i), f);
      out.add_moment(static_cast<int>(i), cross(l.arm + l.centre, f));
    }
  }
}

void GravityBuoyancy::entries(int, std::vector<int>& out) const {
  for (int i : active_)
    for (int k = 0; k < 6; ++k) out.push_back(6 * i + k);
}

namespace {

const ParamSpec kVolume = at_least(
    rule_param("hydro", "volume", "m^3", "displaced volume per link; [] = m_i / rho (each link neutrally buoyant)"),
    0.0);
const ParamSpec kCentreX =
    rule_param("hydro", "cb_x", "m", "centre of buoyancy B_i - G_i along x_i, per link; [] = 0");
const ParamSpec kCentreY = rule_param(
    "hydro", "cb_y", "m", "centre of buoyancy B_i - G_i along y_i (up), per link; [] = hydro.d for the head, 0 else");

std::shared_ptr<const SpatialLoad> make(const LoadContext& c) {
  const int n = c.links;
  const double g = c.number(shared_params::g()), rho = c.number(shared_params::rho());
  const std::vector<double> V = c.per_link(kVolume), bx = c.per_link(kCentreX), by = c.per_link(kCentreY);
  std::vector<GravityBuoyancy::Link> links(n);
  for (int i = 0; i < n; ++i) {
    GravityBuoyancy::Link& l = links[i];
    const double m = c.body.mass[i];
    // The rule's buoyancy is the weight exactly (rho (m / rho) may round away from m).
    const double buoyant_mass = V.empty() ? m : rho * V[i];
    l.buoyant = buoyant_mass * g;
    l.net = V.empty() ? 0.0 : (buoyant_mass - m) * g;
    if (i > 0) l.arm = {(c.body.hydro_centre[i] - c.body.mass_centre[i]) * c.body.length[i], 0.0, 0.0};
    l.centre = {bx.empty() ? 0.0 : bx[i], by.empty() ? (i == 0 ? c.number(keys::d()) : 0.0) : by[i], 0.0};
  }
  return std::make_shared<GravityBuoyancy>(c.flag(keys::buoyancy()), std::move(links));
}

const SpatialLoadRegistration registration{{"gravity_buoyancy", 50, {kVolume, kCentreX, kCentreY}, make}};

}  // namespace
}  // namespace robodolphin
