#include "robodolphin/params.hpp"

#include <cctype>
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

// The per-link quantities a Robot supplies to a model, by the prefix of the
// model's parameter names (m3 is the mass of link 3).  A derivation that adds a
// per-link parameter needs only a new row here and the field that holds it.
struct PerLink {
  const char* prefix;
  std::vector<double> RobotParams::*field;
};
constexpr PerLink kPerLink[] = {
    {"m", &RobotParams::mass},         {"L", &RobotParams::length},       {"I", &RobotParams::inertia},
    {"c", &RobotParams::mass_centre}, {"h", &RobotParams::hydro_centre},
};

double param_value(const RobotParams& r, const std::string& name, int links) {
  std::size_t cut = name.find_first_of("0123456789");
  const std::string prefix = name.substr(0, cut);
  int link = 0;
  if (cut != std::string::npos && name.find_first_not_of("0123456789", cut) == std::string::npos)
    link = std::stoi(name.substr(cut));
  std::string known;
  for (const auto& q : kPerLink) {
    known += (known.empty() ? "" : ", ") + std::string(q.prefix);
    if (prefix == q.prefix && link >= 1 && link <= links) return (r.*q.field)[link - 1];
  }
  throw std::invalid_argument("the " + std::to_string(links) + "-link model needs parameter '" + name +
                              "', which Robot does not supply (it supplies, per link i = 1.." +
                              std::to_string(links) + ": " + known + ")");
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
  init(nullptr);
}

Robot::Robot(RobotParams robot, HydroParams hydro, const GeneratedModel& model)
    : robot_(std::move(robot)), hydro_(std::move(hydro)) {
  init(&model);
}

void validate(const RobotParams& robot, const HydroParams& hydro) {
  const std::size_t n = robot.mass.size();
  if (n < 2) throw std::invalid_argument("robot.mass: links must be >= 2, got " + std::to_string(n));
  check_vector(robot.mass, "robot.mass", n, false, false);
  check_vector(robot.length, "robot.length", n, false, false);
  check_vector(robot.inertia, "robot.inertia", n, false, false);
  check_vector(robot.area, "robot.area", n, false, false);
  // The head's fractions are placeholders (G_1 = H_1 = O_1) but must still be sane.
  check_vector(robot.mass_centre, "robot.mass_centre", n, true, true);
  check_vector(robot.hydro_centre, "robot.hydro_centre", n, true, true);
  check_vector(hydro.C_N, "hydro.C_N", n, true, false);
  const HydroParams& h = hydro;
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
  if (!h.C_a.empty()) check_vector(h.C_a, "hydro.C_a", n, true, false);
}

void Robot::init(const GeneratedModel* model) {
  validate(robot_, hydro_);
  const std::size_t n = robot_.mass.size();
  links_ = static_cast<int>(n);
  if (model != nullptr && model->links != links_)
    throw std::invalid_argument("the model has " + std::to_string(model->links) + " links, robot.mass gives " +
                                std::to_string(links_));
  model_ = model != nullptr ? model : &generated_model(links_);
  added_mass_.assign(n, 0.0);
  has_added_mass_ = false;
  for (std::size_t i = 0; i < n && !hydro_.C_a.empty(); ++i) {
    const double w = i + 1 < n ? robot_.area[i] / robot_.length[i] : std::sqrt(hydro_.AR * robot_.area[i]);
    added_mass_[i] = hydro_.C_a[i] * hydro_.rho * M_PI * 0.25 * w * w;
    has_added_mass_ = has_added_mass_ || added_mass_[i] > 0.0;
  }
  p_.clear();
  p_.reserve(model_->params);
  for (int k = 0; k < model_->params; ++k) {
    const std::string name = model_->param_names[k];
    if (name.rfind("ma", 0) == 0 && name.size() > 2 && std::isdigit(static_cast<unsigned char>(name[2]))) {
      const int link = std::stoi(name.substr(2));
      if (link < 1 || link > links_) throw std::invalid_argument("model parameter '" + name + "' names no link");
      p_.push_back(added_mass_[link - 1]);
    } else {
      p_.push_back(param_value(robot_, name, links_));
    }
  }
  total_mass_ = total_length_ = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    total_mass_ += robot_.mass[i];
    total_length_ += robot_.length[i];
  }
  lift_slope_ = 2.0 * M_PI / (1.0 + 2.0 / hydro_.AR);
}

Robot paper_robot() { return Robot(paper_robot_params(), paper_hydro_params()); }

}  // namespace robodolphin
