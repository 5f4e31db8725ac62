#include "robodolphin/params.hpp"

#include <cctype>
#include <charconv>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "robodolphin/actuator.hpp"
#include "robodolphin/cpg.hpp"
#include "robodolphin/load.hpp"
#include "robodolphin/spatial_load.hpp"
#include "robodolphin/spatial_robot.hpp"

namespace robodolphin {
namespace {

[[noreturn]] void refuse(const std::string& field, const std::string& range, double value) {
  std::ostringstream os;
  os.precision(17);
  os << field << " must be " << range << ", got " << value;
  throw std::invalid_argument(os.str());
}

void check_vector(const std::vector<double>& v, const char* name, std::size_t n, bool zero_ok, bool unit) {
  if (v.size() != n)
    throw std::invalid_argument(std::string(name) + " must have one entry per link (" + std::to_string(n) +
                                "), got " + std::to_string(v.size()));
  for (std::size_t i = 0; i < n; ++i) {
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

// The per-link body quantities a Robot supplies to a model, by the prefix of the model's
// parameter names (m3 is the mass of link 3).  A per-link parameter a derivation adds is either
// a body quantity (a row here and the RobotParams field that holds it, and the configuration key
// of that field) or a load's (Load::model_parameter, as the added mass supplies ma_i).
struct PerLink {
  const char* prefix;
  std::vector<double> RobotParams::*field;
};
constexpr PerLink kPerLink[] = {
    {"m", &RobotParams::mass},         {"L", &RobotParams::length},       {"I", &RobotParams::inertia},
    {"c", &RobotParams::mass_centre}, {"h", &RobotParams::hydro_centre},
};

const char* kind_name(ParamSpec::Kind k) {
  switch (k) {
    case ParamSpec::Kind::Number: return "a number";
    case ParamSpec::Kind::PerLink: return "a list of numbers, one per link";
    case ParamSpec::Kind::Flag: return "true or false";
    case ParamSpec::Kind::List: return "a list of numbers";
    case ParamSpec::Kind::PerJoint: return "a list of numbers, one per joint";
    default: return "a string";
  }
}

ParamSpec shared(const char* key, const char* unit, double def, const char* doc) {
  return number_param("hydro", key, unit, def, doc);
}

}  // namespace

// The shortest text that reads back as x.
static std::string shortest(double x) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, r.ptr);
}

std::string ParamSpec::range_text() const {
  std::ostringstream os;
  const auto lo = shortest(this->lo), hi = shortest(this->hi);
  const bool has_lo = std::isfinite(this->lo), has_hi = std::isfinite(this->hi);
  if (has_lo && has_hi)
    os << "in " << (lo_open ? "(" : "[") << lo << ", " << hi << (hi_open ? ")" : "]");
  else if (has_lo)
    os << (lo_open ? "> " : ">= ") << lo;
  else if (has_hi)
    os << (hi_open ? "< " : "<= ") << hi;
  else
    os << "finite";
  return os.str();
}

bool ParamSpec::in_range(double x) const {
  if (!std::isfinite(x)) return false;
  if (lo_open ? !(x > lo) : !(x >= lo)) return false;
  if (hi_open ? !(x < hi) : !(x <= hi)) return false;
  return true;
}

void ParamSet::set_number(const std::string& key, double value) {
  Value v;
  v.kind = ParamSpec::Kind::Number;
  v.number = value;
  values_[key] = std::move(v);
}
void ParamSet::set_list(const std::string& key, std::vector<double> values) {
  Value v;
  v.kind = ParamSpec::Kind::PerLink;
  v.list = std::move(values);
  v.is_list = true;
  values_[key] = std::move(v);
}
void ParamSet::set_flag(const std::string& key, bool value) {
  Value v;
  v.kind = ParamSpec::Kind::Flag;
  v.number = value ? 1.0 : 0.0;
  values_[key] = std::move(v);
}
void ParamSet::set_choice(const std::string& key, std::string value) {
  Value v;
  v.kind = ParamSpec::Kind::Choice;
  v.text = std::move(value);
  values_[key] = std::move(v);
}

std::vector<std::string> ParamSet::keys() const {
  std::vector<std::string> out;
  for (const auto& kv : values_) out.push_back(kv.first);
  return out;
}

const ParamValue* ParamSet::value(const std::string& key) const {
  const auto it = values_.find(key);
  return it == values_.end() ? nullptr : &it->second;
}

const ParamSet::Value* ParamSet::find(const ParamSpec& spec) const {
  const auto it = values_.find(spec.name());
  if (it != values_.end()) return &it->second;
  if (!spec.has_default) throw std::invalid_argument(spec.name() + " is required (no default)");
  return nullptr;
}

double ParamSet::number(const ParamSpec& spec) const {
  const Value* v = find(spec);
  return v ? v->number : spec.number;
}

std::vector<double> ParamSet::per_link(const ParamSpec& spec, int links) const {
  const Value* v = find(spec);
  if (v && v->is_list) return v->list;
  if (!v && spec.has_list_default) return spec.list_default;
  return std::vector<double>(links, v ? v->number : spec.number);
}

std::vector<double> ParamSet::list(const ParamSpec& spec) const {
  const Value* v = find(spec);
  if (v && v->is_list) return v->list;
  return v ? std::vector<double>{v->number} : spec.list_default;
}

bool ParamSet::flag(const ParamSpec& spec) const {
  const Value* v = find(spec);
  return (v ? v->number : spec.number) != 0.0;
}

std::string ParamSet::choice(const ParamSpec& spec) const {
  const Value* v = find(spec);
  return v ? v->text : spec.choice;
}

void ParamSet::check(const std::vector<ParamSpec>& specs, int links) const {
  for (const auto& kv : values_) {
    bool known = false;
    for (const ParamSpec& s : specs) known = known || s.name() == kv.first;
    if (!known) throw std::invalid_argument("unknown parameter '" + kv.first + "'");
  }
  for (const ParamSpec& s : specs) {
    const std::string name = s.name();
    const auto it = values_.find(name);
    if (it == values_.end()) {
      if (!s.has_default) throw std::invalid_argument(name + " is required (no default)");
      continue;
    }
    const Value& v = it->second;
    using K = ParamSpec::Kind;
    const bool listed = s.kind == K::PerLink || s.kind == K::PerJoint;
    const bool kind_ok = v.kind == s.kind || (listed && s.broadcast && v.kind == K::Number) ||
                         ((s.kind == K::List || s.kind == K::PerJoint) && v.is_list);
    if (!kind_ok) throw std::invalid_argument(name + " must be " + kind_name(s.kind));
    if (s.kind == K::Number || (listed && !v.is_list)) {
      if (!s.in_range(v.number)) refuse(name, s.range_text(), v.number);
    } else if (s.kind == K::List) {
      if (v.list.empty() || (s.fourier && v.list.size() % 2 == 0))
        throw std::invalid_argument(name + " must have " +
                                    (s.fourier ? std::string("an odd number of entries [a0, a1, b1, ..., aH, bH]")
                                               : std::string("at least one entry")) +
                                    ", got " + std::to_string(v.list.size()));
      for (std::size_t i = 0; i < v.list.size(); ++i)
        if (!s.in_range(v.list[i])) refuse(name + "[" + std::to_string(i) + "]", s.range_text(), v.list[i]);
    } else if (listed) {
      if (v.list.empty() && s.allow_empty) continue;
      const int want = s.kind == K::PerLink ? links : links - 1;
      const char* per = s.kind == K::PerLink ? "link" : "joint";
      if (v.list.size() != static_cast<std::size_t>(want))
        throw std::invalid_argument(name + " must have one entry per " + per + " (" + std::to_string(want) +
                                    "), got " + std::to_string(v.list.size()));
      for (std::size_t i = 0; i < v.list.size(); ++i)
        if (!s.in_range(v.list[i])) refuse(name + "[" + std::to_string(i) + "]", s.range_text(), v.list[i]);
    } else if (s.kind == ParamSpec::Kind::Choice) {
      bool ok = false;
      std::string list;
      for (const std::string& c : s.choices) {
        ok = ok || c == v.text;
        list += (list.empty() ? "'" : ", '") + c + "'";
      }
      if (!ok) throw std::invalid_argument(name + " must be one of " + list + ", got '" + v.text + "'");
    }
  }
}

namespace shared_params {
const ParamSpec& rho() {
  static const ParamSpec s = above(shared("rho", "kg/m^3", 1000.0, "water density"), 0.0);
  return s;
}
const ParamSpec& C_N() {
  static const ParamSpec s = [] {
    ParamSpec x = at_least(shared("C_N", "1", 0.0,
                                  "normal-force coefficients: head (sphere), tail plates, fluke plate C_N4"),
                           0.0);
    x.kind = ParamSpec::Kind::PerLink;
    x.has_default = false;
    return x;
  }();
  return s;
}
const ParamSpec& AR() {
  static const ParamSpec s = above(shared("AR", "1", 2.0, "fluke aspect ratio"), 0.0);
  return s;
}
const ParamSpec& g() {
  static const ParamSpec s = at_least(shared("g", "m/s^2", 9.81, "gravity"), 0.0);
  return s;
}
}  // namespace shared_params

std::vector<ParamSpec> parameter_specs() {
  std::vector<ParamSpec> out = {shared_params::rho(), shared_params::C_N(), shared_params::AR(), shared_params::g()};
  for (const LoadType& t : load_types()) out.insert(out.end(), t.params.begin(), t.params.end());
  const std::vector<ParamSpec> actuators = actuator_specs();
  out.insert(out.end(), actuators.begin(), actuators.end());
  const std::vector<ParamSpec> cpg = cpg_specs();  // the CPG's [gait] keys (docs/model.md §18)
  out.insert(out.end(), cpg.begin(), cpg.end());
  // The spatial chain's keys (docs/model.md §15): read by SpatialRobot, accepted (unused) by Robot.
  for (const ParamSpec& s : spatial_parameter_specs()) out.push_back(s);
  return out;
}

std::vector<ParamSpec> spatial_parameter_specs() {
  std::vector<ParamSpec> out = spatial_body_specs();
  for (const SpatialLoadType& t : spatial_load_types()) out.insert(out.end(), t.params.begin(), t.params.end());
  return out;
}

void check_parameters(const ParamSet& params, int links) { params.check(parameter_specs(), links); }

RobotParams paper_robot_params() {
  return RobotParams{{7.23, 8.45e-2, 8.45e-2, 0.4845},       {0.36, 0.10, 0.10, 0.12},
                     {8.9652e-2, 3.26e-5, 3.26e-5, 1.45e-3}, {6.72e-2, 4.255e-3, 4.255e-3, 3.24e-2},
                     {0.5, 0.5, 0.5, 0.25},                  {0.5, 0.5, 0.5, 0.25}};
}

ParamSet paper_parameters() {
  ParamSet p;
  p.set_list(shared_params::C_N().name(), {0.5, 1.28, 1.28, 1.28});
  return p;
}

void validate(const RobotParams& robot, const ParamSet& params) {
  const std::size_t n = robot.mass.size();
  if (n < 2) throw std::invalid_argument("robot.mass: links must be >= 2, got " + std::to_string(n));
  check_vector(robot.mass, "robot.mass", n, false, false);
  check_vector(robot.length, "robot.length", n, false, false);
  check_vector(robot.inertia, "robot.inertia", n, false, false);
  check_vector(robot.area, "robot.area", n, false, false);
  // The head's fractions are placeholders (G_1 = H_1 = O_1) but must still be sane.
  check_vector(robot.mass_centre, "robot.mass_centre", n, true, true);
  check_vector(robot.hydro_centre, "robot.hydro_centre", n, true, true);
  check_parameters(params, static_cast<int>(n));
}

Robot::Robot(RobotParams robot, ParamSet params) : robot_(std::move(robot)), params_(std::move(params)) {
  init(nullptr);
}

Robot::Robot(RobotParams robot, ParamSet params, const GeneratedModel& model)
    : robot_(std::move(robot)), params_(std::move(params)) {
  init(&model);
}

void Robot::init(const GeneratedModel* model) {
  validate(robot_, params_);
  const std::size_t n = robot_.mass.size();
  links_ = static_cast<int>(n);
  if (model != nullptr && model->links != links_)
    throw std::invalid_argument("the model has " + std::to_string(model->links) + " links, robot.mass gives " +
                                std::to_string(links_));
  model_ = model != nullptr ? model : &generated_model(links_);
  const LoadContext context{robot_, params_, links_};
  loads_.clear();
  switched_ = nullptr;
  for (const LoadType& t : load_types()) {
    loads_.push_back(t.make(context));
    if (const auto* s = dynamic_cast<const SwitchedLoad*>(loads_.back().get())) {
      if (switched_) throw std::logic_error("the planar chain takes one switched load, got two");
      switched_ = s;
    }
  }
  if (!switched_) throw std::logic_error("the planar chain needs a switched load (the fluke)");
  actuators_ = make_actuators(params_, links_);
  p_.clear();
  p_.reserve(model_->params);
  for (int k = 0; k < model_->params; ++k) {
    const std::string name = model_->param_names[k];
    const std::size_t cut = name.find_first_of("0123456789");
    const std::string prefix = name.substr(0, cut);
    int link = 0;
    if (cut != std::string::npos && cut > 0 && name.find_first_not_of("0123456789", cut) == std::string::npos)
      link = std::stoi(name.substr(cut));
    if (link < 1 || link > links_) throw std::invalid_argument("model parameter '" + name + "' names no link");
    bool found = false;
    double value = 0.0;
    std::string known;
    for (const auto& q : kPerLink) {
      known += (known.empty() ? "" : ", ") + std::string(q.prefix);
      if (prefix == q.prefix) {
        value = (robot_.*q.field)[link - 1];
        found = true;
      }
    }
    for (std::size_t j = 0; j < loads_.size() && !found; ++j) found = loads_[j]->model_parameter(prefix, link, value);
    if (!found)
      throw std::invalid_argument("the " + std::to_string(links_) + "-link model needs parameter '" + name +
                                  "', which neither the body (per link i = 1.." + std::to_string(links_) + ": " +
                                  known + ") nor a load supplies");
    p_.push_back(value);
  }
  total_mass_ = total_length_ = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    total_mass_ += robot_.mass[i];
    total_length_ += robot_.length[i];
  }
}

std::vector<double> Robot::model_parameter(const std::string& prefix) const {
  std::vector<double> out(links_, 0.0);
  bool any = false;
  for (int k = 0; k < model_->params; ++k) {
    const std::string name = model_->param_names[k];
    if (name.compare(0, prefix.size(), prefix) != 0 || name.size() == prefix.size()) continue;
    const std::string rest = name.substr(prefix.size());
    if (rest.find_first_not_of("0123456789") != std::string::npos) continue;
    const int link = std::stoi(rest);
    if (link >= 1 && link <= links_) {
      out[link - 1] = p_[k];
      any = true;
    }
  }
  if (!any) throw std::invalid_argument("the model has no parameters named " + prefix + "1.." + prefix +
                                        std::to_string(links_));
  return out;
}

Robot paper_robot() { return Robot(paper_robot_params(), paper_parameters()); }

}  // namespace robodolphin
