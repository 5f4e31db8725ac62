// The robot: its body, its parameters (the loads' specs and values), its loads' formulas for
// hand checks, the gait, and the dynamics' single evaluations.
#include "robodolphin/cpg.hpp"
#include "robodolphin/dynamics.hpp"
#include "robodolphin/gait.hpp"
#include "robodolphin/load.hpp"
#include "robodolphin/loads/buoyancy.hpp"
#include "robodolphin/loads/fluke.hpp"
#include "robodolphin/loads/head_drag.hpp"
#include "robodolphin/loads/tail_drag.hpp"
#include "robodolphin/params.hpp"

#include "bind.hpp"

namespace robodolphin::bind {
namespace {

const char* kind_name(ParamSpec::Kind k) {
  switch (k) {
    case ParamSpec::Kind::Number: return "number";
    case ParamSpec::Kind::PerLink: return "per_link";
    case ParamSpec::Kind::Flag: return "flag";
    case ParamSpec::Kind::List: return "list";
    case ParamSpec::Kind::PerJoint: return "per_joint";
    default: return "choice";
  }
}

py::object value_of(const ParamValue& v) {
  if (v.is_list) return py::cast(v.list);
  switch (v.kind) {
    case ParamSpec::Kind::Flag: return py::bool_(v.number != 0.0);
    case ParamSpec::Kind::Choice: return py::str(v.text);
    default: return py::float_(v.number);
  }
}

py::object default_of(const ParamSpec& s) {
  if (!s.has_default) return py::none();
  if (s.has_list_default) return py::cast(s.list_default);
  ParamValue v;
  v.kind = s.kind;
  v.number = s.number;
  v.text = s.choice;
  return value_of(v);
}

template <class L>
const L& load_of(const Robot& r, const char* name) {
  const L* l = r.find_load<L>();
  if (!l) throw std::invalid_argument(std::string("the robot has no load ") + name);
  return *l;
}

hydro::Vec2 v2(const Array& a, const char* name) {
  auto x = vec(a, 2, name);
  return hydro::Vec2{x[0], x[1]};
}

py::tuple tup(hydro::Vec2 f) { return py::make_tuple(f.x, f.y); }

py::dict evaluation(const Dynamics& d, const std::vector<double>& ydot) {
  const int n = d.links(), nu = n + 2;
  py::dict out;
  out["ydot"] = to_array(ydot, {static_cast<py::ssize_t>(ydot.size())});
  out["q"] = to_array(d.q(), {nu});
  out["u"] = to_array(d.u(), {nu});
  out["udot"] = to_array(d.udot(), {nu});
  out["tau"] = to_array(d.tau(), {n - 1});
  out["loads"] = to_array(d.loads(), {static_cast<py::ssize_t>(d.loads().size())});
  out["mass_matrix"] = to_array(d.mass_matrix(), {nu, nu});
  out["alpha"] = d.alpha();
  out["branch"] = d.branch();
  out["kinetic_energy"] = d.kinetic_energy();
  out["joint_power"] = d.joint_power();
  out["load_power"] = d.load_power();
  out["drag_power"] = d.drag_power();
  return out;
}

}  // namespace

void bind_robot(py::module_& m) {
  py::class_<RobotParams>(m, "RobotParams")
      .def(py::init<>())
      .def_readwrite("mass", &RobotParams::mass)
      .def_readwrite("length", &RobotParams::length)
      .def_readwrite("inertia", &RobotParams::inertia)
      .def_readwrite("area", &RobotParams::area)
      .def_readwrite("mass_centre", &RobotParams::mass_centre)
      .def_readwrite("hydro_centre", &RobotParams::hydro_centre);

  py::class_<ParamSpec>(m, "ParamSpec")
      .def_readonly("section", &ParamSpec::section)
      .def_readonly("key", &ParamSpec::key)
      .def_property_readonly("name", &ParamSpec::name)
      .def_property_readonly("kind", [](const ParamSpec& s) { return kind_name(s.kind); })
      .def_readonly("unit", &ParamSpec::unit)
      .def_property_readonly("default", &default_of)
      .def_readonly("choices", &ParamSpec::choices)
      .def_readonly("lo", &ParamSpec::lo)
      .def_readonly("hi", &ParamSpec::hi)
      .def_readonly("lo_open", &ParamSpec::lo_open)
      .def_readonly("hi_open", &ParamSpec::hi_open)
      .def_property_readonly("range_text", &ParamSpec::range_text)
      .def_readonly("broadcast", &ParamSpec::broadcast)
      .def_readonly("omit_at_default", &ParamSpec::omit_at_default)
      .def_readonly("allow_empty", &ParamSpec::allow_empty)
      .def_readonly("fourier", &ParamSpec::fourier)
      .def_readonly("doc", &ParamSpec::doc)
      .def("__repr__", [](const ParamSpec& s) { return "<ParamSpec " + s.name() + " " + s.unit + ">"; });
  m.def("parameter_specs", &parameter_specs, "Every configuration key a load reads, in load order.");
  m.def("spatial_parameter_specs", &spatial_parameter_specs, "The keys only a spatial robot reads.");

  py::class_<ParamSet>(m, "ParamSet")
      .def(py::init<>())
      .def("set_number", &ParamSet::set_number, py::arg("key"), py::arg("value"))
      .def("set_list", &ParamSet::set_list, py::arg("key"), py::arg("values"))
      .def("set_flag", &ParamSet::set_flag, py::arg("key"), py::arg("value"))
      .def("set_choice", &ParamSet::set_choice, py::arg("key"), py::arg("value"))
      .def("keys", &ParamSet::keys)
      .def("__contains__", &ParamSet::has)
      .def("__getitem__", [](const ParamSet& p, const std::string& key) {
        const ParamValue* v = p.value(key);
        if (!v) throw py::key_error(key);
        return value_of(*v);
      });
  m.def("check_parameters", &check_parameters, py::arg("params"), py::arg("links"));
  m.def("validate_robot", &validate, py::arg("robot"), py::arg("params"));
  m.def("paper_robot_params", &paper_robot_params);
  m.def("paper_parameters", &paper_parameters);

  py::class_<Robot> robot_class(m, "Robot");
  robot_class
      .def(py::init<RobotParams, ParamSet>(), py::arg("robot"), py::arg("params"))
      .def(py::init<RobotParams, ParamSet, const GeneratedModel&>(), py::arg("robot"), py::arg("params"),
           py::arg("model"))
      .def_property_readonly("links", &Robot::links)
      .def_property_readonly("p", &Robot::p)
      .def("model_parameter", &Robot::model_parameter, py::arg("prefix"))
      .def_property_readonly("total_mass", &Robot::total_mass)
      .def_property_readonly("total_length", &Robot::total_length)
      // Copies: the Robot is immutable (validated once); editing these changes nothing.
      .def_property_readonly("robot", [](const Robot& r) { return r.robot(); })
      .def_property_readonly("params", [](const Robot& r) { return r.params(); })
      .def_property_readonly("model", &Robot::model, py::return_value_policy::reference_internal);
  def_loads<Robot>(robot_class);

  py::class_<FourierGait>(m, "FourierGait")
      .def(py::init([](double omega, int harmonics, const Array& coeffs) {
             return FourierGait(omega, harmonics, std::vector<double>(coeffs.data(), coeffs.data() + coeffs.size()));
           }),
           py::arg("omega"), py::arg("harmonics"), py::arg("coeffs"))
      .def_static("sinusoids", &FourierGait::sinusoids, py::arg("omega"), py::arg("amplitude"), py::arg("phase"))
      .def_property_readonly("omega", &FourierGait::omega)
      .def_property_readonly("harmonics", &FourierGait::harmonics)
      .def_property_readonly("joints", &FourierGait::joints)
      .def_property_readonly("period", &FourierGait::period)
      .def_property_readonly("cpg",
                             [](const FourierGait& g) -> py::object {
                               if (!g.cpg()) return py::none();
                               return py::cast(std::const_pointer_cast<Cpg>(g.cpg()));
                             },
                             "the CPG that generates it (docs/model.md §18), or None")
      .def_property_readonly("cpg_states", &FourierGait::cpg_states)
      .def_property_readonly("coeffs",
                             [](const FourierGait& g) {
                               return to_array(g.coeffs(), {g.joints(), 2 * g.harmonics() + 1});
                             })
      .def("eval",
           [](const FourierGait& g, double t) {
             std::vector<double> a(g.joints()), b(g.joints()), c(g.joints());
             g.eval(t, a.data(), b.data(), c.data());
             return py::make_tuple(to_array(a, {g.joints()}), to_array(b, {g.joints()}), to_array(c, {g.joints()}));
           },
           py::arg("t"))
      .def("with_fluke", py::overload_cast<double, double>(&FourierGait::with_fluke, py::const_), py::arg("k_amp"),
           py::arg("psi"))
      .def("with_fluke_pitch", &FourierGait::with_fluke_pitch, py::arg("k_amp"), py::arg("psi"),
           "The fluke's pitch relative to the head, S_N = theta_2 + ... + theta_N, replaced by "
           "k_amp S_N(t + psi / omega); theta_2..theta_{N-1} unchanged (docs/model.md 7.5).")
      .def("with_bias", &FourierGait::with_bias, py::arg("bias"), "every joint plus its constant bias (rad)")
      .def("with_sinusoid", &FourierGait::with_sinusoid, py::arg("joint"), py::arg("amplitude"), py::arg("phase"),
           "joint (0-based) replaced by amplitude sin(omega t + phase) (rad)");

  // The loads' formulas on their own, for hand checks: v and e are 2-vectors in N.
  m.def("head_drag",
        [](const Robot& r, const Array& v, const Array& e) {
          return tup(load_of<HeadDrag>(r, "head_drag").force(v2(v, "v"), v2(e, "e")));
        },
        py::arg("robot"), py::arg("v"), py::arg("e"));
  m.def("plate_drag",
        [](const Robot& r, int link, const Array& v, const Array& e) {
          if (link < 2 || link > r.links() - 1)
            throw std::invalid_argument("plate_drag: link must be a tail segment in [2, N-1]");
          return tup(load_of<TailDrag>(r, "tail_drag").force(link - 1, v2(v, "v"), v2(e, "e")));
        },
        py::arg("robot"), py::arg("link"), py::arg("v"), py::arg("e"));
  m.def("fluke_force",
        [](const Robot& r, const Array& v, const Array& e, const std::string& regime, double lift_weight) {
          const auto fl = hydro::fluke_force(load_of<Fluke>(r, "fluke").constants(), v2(v, "v"), v2(e, "e"),
                                             hydro::regime_from_name(regime),
                                             hydro::BlendSpec{hydro::Regime::Lift, hydro::Regime::Plate, lift_weight});
          return py::make_tuple(tup(fl.force), fl.alpha, fl.branch);
        },
        py::arg("robot"), py::arg("v"), py::arg("e"), py::arg("regime") = "auto", py::arg("lift_weight") = 1.0);
  m.def("buoyancy_moment",
        [](const Robot& r, double phi1) { return load_of<Buoyancy>(r, "buoyancy").moment(std::sin(phi1)); },
        py::arg("robot"), py::arg("phi1"));

  py::class_<Dynamics>(m, "Dynamics")
      .def(py::init<const Robot&>(), py::arg("robot"), py::keep_alive<1, 2>())
      .def("prescribed",
           [](Dynamics& d, double t, const Array& y, const FourierGait& gait, const std::string& regime,
              double lift_weight) {
             d.check_gait(gait);
             auto yv = vec(y, 6, "y");
             std::vector<double> ydot(6);
             d.set_blend(hydro::BlendSpec{hydro::Regime::Lift, hydro::Regime::Plate, lift_weight});
             d.prescribed(t, yv.data(), gait, hydro::regime_from_name(regime), ydot.data());
             return evaluation(d, ydot);
           },
           py::arg("t"), py::arg("y"), py::arg("gait"), py::arg("regime") = "auto", py::arg("lift_weight") = 1.0)
      .def("torque_driven",
           [](Dynamics& d, const Array& y, const Array& tau, const std::string& regime) {
             const std::size_t nu = d.speeds();
             auto yv = vec(y, 2 * nu, "y"), tv = vec(tau, d.links() - 1, "tau");
             std::vector<double> ydot(2 * nu);
             d.torque_driven(yv.data(), tv.data(), hydro::regime_from_name(regime), ydot.data());
             return evaluation(d, ydot);
           },
           py::arg("y"), py::arg("tau"), py::arg("regime") = "auto");
}

}  // namespace robodolphin::bind
