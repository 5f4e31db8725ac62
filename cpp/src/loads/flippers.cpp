#include "robodolphin/loads/flippers.hpp"

#include <cmath>

#include "robodolphin/loads/keys.hpp"

namespace robodolphin {

Flippers::Flippers(bool on, FlipperParams p) : on_(on), p_(std::move(p)) {
  lift_slope_ = 2.0 * M_PI / (1.0 + 2.0 / p_.AR);
  half_rho_A_ = 0.5 * p_.rho * p_.area;
  pi_e_AR_ = M_PI * p_.e * p_.AR;
  plate_ = -0.5 * p_.rho * p_.area * p_.C_N;
}

double Flippers::deflection(int k, double t, double omega) const {
  const std::vector<double>& c = p_.schedule[k];
  double d = c[0];
  for (std::size_t h = 1; 2 * h < c.size() + 1; ++h) {
    const double x = static_cast<double>(h) * omega * t;
    d += c[2 * h - 1] * std::cos(x) + c[2 * h] * std::sin(x);
  }
  return d;
}

Vec3 Flippers::force(Vec3 v, double delta, double* alpha_out, double* stalled) const {
  const double cd = std::cos(delta), sd = std::sin(delta);
  const double vc = v.x * cd + v.y * sd, vn = -v.x * sd + v.y * cd;
  const double U2 = vc * vc + vn * vn;
  const double alpha = U2 > 0.0 ? std::atan2(vn, vc) : 0.0;
  const double as = p_.alpha_stall;
  const double s = 1.0 / (1.0 + std::exp(-(alpha * alpha - as * as) / (2.0 * as * p_.stall_width)));
  if (alpha_out) *alpha_out = alpha;
  if (stalled) *stalled = s;
  if (U2 == 0.0) return {};
  const double U = std::sqrt(U2);
  // Lifting line in the (chord, normal) plane: lift along rot(-90 deg) v, drag against v (hydro.hpp).
  const double hAU = half_rho_A_ * U, CL = lift_slope_ * alpha;
  const double fl = hAU * CL, fd = -hAU * (CL * CL / pi_e_AR_ + p_.C_Dx);
  const double lc = fl * vn + fd * vc, ln = -fl * vc + fd * vn;
  const double pn = plate_ * U * vn;  // the plate: along n only
  const double Fc = (1.0 - s) * lc, Fn = (1.0 - s) * ln + s * pn;
  return {Fc * cd - Fn * sd, Fc * sd + Fn * cd, 0.0};
}

void Flippers::apply(const SpatialMotion& m, SpatialLoads& out) const {
  const Vec3 v = m.velocity(0), w = m.rate(0);
  for (int k = 0; k < 2; ++k) {
    const Vec3 P = position(k);
    double delta = m.controls ? m.controls[k] : deflection(k, m.t, m.omega);
    if (m.ramp && !m.controls && !m.ramp->flippers.empty()) delta += m.ramp->flippers[k] * m.ramp->value(m.t);
    out.add_force_at(0, force(v + cross(w, P), delta), P);
  }
}

namespace {

const char kSection[] = "flippers";
const ParamSpec kOn = later(flag_param(kSection, "enabled", false, "pectoral flippers on/off (spatial chains)"));
const ParamSpec kX = later(number_param(kSection, "x", "m", 0.05, "starboard flipper's load point along x_1 from O1"));
const ParamSpec kY = later(number_param(kSection, "y", "m", -0.04, "... along y_1 (up) from O1"));
const ParamSpec kZ = later(number_param(kSection, "z", "m", 0.12, "... along z_1 from O1; the port one at -z"));
const ParamSpec kArea = later(above(number_param(kSection, "area", "m^2", 0.006, "planform area of each flipper"), 0.0));
const ParamSpec kAR = later(above(number_param(kSection, "AR", "1", 2.0, "aspect ratio of each flipper"), 0.0));
const ParamSpec kPlate =
    later(at_least(number_param(kSection, "C_N", "1", 1.28, "flat-plate normal-force coefficient above stall"), 0.0));
const ParamSpec kProfile = later(at_least(number_param(kSection, "C_Dx", "1", 0.02, "profile drag coefficient"), 0.0));
const ParamSpec kStall = later(within(number_param(kSection, "alpha_stall_deg", "deg", 15.0, "stall angle"), 0.0,
                                      90.0, true, true));
const ParamSpec kWidth = later(within(
    number_param(kSection, "stall_width_deg", "deg", 2.0, "width of the smooth stall about alpha_stall"), 0.0, 30.0,
    true, false));
const ParamSpec kStarboard = list_param(kSection, "starboard_deg", "deg", {0.0}, true,
                                        "starboard deflection [a0, a1, b1, ...] in the gait's period");
const ParamSpec kPort = list_param(kSection, "port_deg", "deg", {0.0}, true,
                                   "port deflection [a0, a1, b1, ...] in the gait's period");

std::shared_ptr<const SpatialLoad> make(const LoadContext& c) {
  FlipperParams p;
  p.position = {c.number(kX), c.number(kY), c.number(kZ)};
  p.area = c.number(kArea);
  p.AR = c.number(kAR);
  p.C_N = c.number(kPlate);
  p.C_Dx = c.number(kProfile);
  p.e = c.number(keys::e());
  p.rho = c.number(shared_params::rho());
  p.alpha_stall = c.number(kStall) * (M_PI / 180.0);
  p.stall_width = c.number(kWidth) * (M_PI / 180.0);
  const ParamSpec* sched[2] = {&kStarboard, &kPort};
  for (int k = 0; k < 2; ++k) {
    p.schedule[k] = c.params.list(*sched[k]);
    for (double& a : p.schedule[k]) a *= M_PI / 180.0;
  }
  return std::make_shared<Flippers>(c.flag(kOn), std::move(p));
}

const SpatialLoadRegistration registration{
    {"flippers", 45, {kOn, kX, kY, kZ, kArea, kAR, kPlate, kProfile, kStall, kWidth, kStarboard, kPort}, make}};

}  // namespace
}  // namespace robodolphin
