#include "robodolphin/params.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace robodolphin {
namespace {

[[noreturn]] void refuse(const std::string& field, const std::string& range, double value) {
  std::ostringstream os;
  os.precision(17);
  os << field << " must be " << range << ", got " << value;
  throw std::invalid_argument(os.str());
}

void check_vector(const std::vector<double>& v, const char* name, std::size_t n, bool zero_ok,
                  bool unit, std::size_t first = 0) {
  if (v.size() != n)
    throw std::invalid_argument(std::string(name) + " must have one entry per link (" +
                                std::to_string(n) + "), got " + std::to_string(v.size()));
  for (std::size_t i = first; i < n; ++i) {
    const std::string field = std::string(name) + "[" + std::to_string(i) + "]";
    const double x = v[i];
    if (!std::isfinite(x)) refuse(field, "finite", x);
    if (unit) {
      if (x < 0.0 || x > 1.0) refuse(field, "in [0, 1]", x);
    } else if (zero_ok ? x < 0.0 : x <= 0.0) {
      refuse(field, zero_ok ? ">= 0" : "> 0", x);
    }
  }
}

void check_scalar(double x, const char* name, const char* range, bool ok) {
  if (!std::isfinite(x) || !ok) refuse(name, range, x);
}

}  // namespace

RobotParams paper_robot_params() {
  return RobotParams{{7.23, 8.45e-2, 8.45e-2, 0.4845},       {0.36, 0.10, 0.10, 0.12},
                     {8.9652e-2, 3.26e-5, 3.26e-5, 1.45e-3}, {6.72e-2, 4.255e-3, 4.255e-3, 3.24e-2},
                     {0.5, 0.5, 0.5, 0.25},                  {0.5, 0.5, 0.5, 0.25}};
}

HydroParams paper_hydro_params() {
  HydroParams h;
  h.C_N = {0.5, 1.28, 1.28, 1.28};
  return h;
}

Robot::Robot(RobotParams robot, HydroParams hydro) : robot_(std::move(robot)), hydro_(std::move(hydro)) {
  const std::size_t n = robot_.mass.size();
  if (n < 2) throw std::invalid_argument("robot.mass: links must be >= 2, got " + std::to_string(n));
  check_vector(robot_.mass, "robot.mass", n, false, false);
  check_vector(robot_.length, "robot.length", n, false, false);
  check_vector(robot_.inertia, "robot.inertia", n, false, false);
  check_vector(robot_.area, "robot.area", n, false, false);
  // The head's fractions are placeholders (G_1 = H_1 = O_1) but must still be sane.
  check_vector(robot_.mass_centre, "robot.mass_centre", n, true, true);
  check_vector(robot_.hydro_centre, "robot.hydro_centre", n, true, true);
  check_vector(hydro_.C_N, "hydro.C_N", n, true, false);
  const HydroParams& h = hydro_;
  check_scalar(h.rho, "hydro.rho", "> 0", h.rho > 0);
  check_scalar(h.head_axial_area, "hydro.head_axial_area", ">= 0", h.head_axial_area >= 0);
  check_scalar(h.C_D1, "hydro.C_D1", ">= 0", h.C_D1 >= 0);
  check_scalar(h.AR, "hydro.AR", "> 0", h.AR > 0);
  check_scalar(h.e, "hydro.e", "in (0, 1]", h.e > 0 && h.e <= 1);
  check_scalar(h.C_Dx, "hydro.C_Dx", ">= 0", h.C_Dx >= 0);
  check_scalar(h.alpha_stall, "hydro.alpha_stall (rad)", "in (0, pi/2)",
               h.alpha_stall > 0 && h.alpha_stall < M_PI / 2);
  check_scalar(h.g, "hydro.g", ">= 0", h.g >= 0);
  check_scalar(h.d, "hydro.d", "finite", true);

  links_ = static_cast<int>(n);
  model_ = &generated_model(links_);
  p_.reserve(5 * n);
  total_mass_ = total_length_ = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    p_.insert(p_.end(), {robot_.mass[i], robot_.length[i], robot_.inertia[i], robot_.mass_centre[i],
                         robot_.hydro_centre[i]});
    total_mass_ += robot_.mass[i];
    total_length_ += robot_.length[i];
  }
  lift_slope_ = 2.0 * M_PI / (1.0 + 2.0 / h.AR);
}

Robot paper_robot() { return Robot(paper_robot_params(), paper_hydro_params()); }

}  // namespace robodolphin
