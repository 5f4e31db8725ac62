// pybind11 module robodolphin._core: the compiled models, the dynamics and the
// simulator.  The Python package (robodolphin/) is the public face; this module
// is private.  Long-running calls release the GIL.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <mutex>
#include <thread>

#include <signal.h>
#include <string>

#include <Eigen/Core>
#include <sundials/sundials_config.h>

#include "robodolphin/dynamics.hpp"
#include "robodolphin/gait.hpp"
#include "robodolphin/model.hpp"
#include "robodolphin/params.hpp"
#include "robodolphin/simulate.hpp"
#include "robodolphin/steady.hpp"

namespace py = pybind11;
using namespace robodolphin;

namespace {

struct StopFlag {
  std::atomic<bool> flag{false};
};

// Ctrl-C during a long call from Python's main thread.  The call runs with the
// GIL released, so Python's own SIGINT handler could only run after it; while
// it runs, a C handler sets a flag that the integrators watch (SimOptions::
// cancel), and on the way out Python's handler is restored and the interruption
// is raised as KeyboardInterrupt.
std::atomic<bool> g_sigint{false};
extern "C" void on_sigint(int) { g_sigint.store(true); }

class CtrlC {
 public:
  CtrlC() {  // with the GIL held
    const py::object threading = py::module_::import("threading");
    if (!threading.attr("current_thread")().is(threading.attr("main_thread")())) return;
    // Only in place of Python's default (KeyboardInterrupt): a program that installed its own
    // SIGINT handler, or ignores SIGINT, keeps it.
    const py::object signal = py::module_::import("signal");
    if (!signal.attr("getsignal")(signal.attr("SIGINT")).is(signal.attr("default_int_handler"))) return;
    struct sigaction sa {};
    sa.sa_handler = on_sigint;
    sigemptyset(&sa.sa_mask);
    g_sigint.store(false);
    installed_ = sigaction(SIGINT, &sa, &previous_) == 0;
  }
  CtrlC(const CtrlC&) = delete;
  CtrlC& operator=(const CtrlC&) = delete;
  ~CtrlC() {
    if (installed_) sigaction(SIGINT, &previous_, nullptr);
  }
  // The flag to watch, or nullptr off the main thread.
  const std::atomic<bool>* flag() const { return installed_ ? &g_sigint : nullptr; }
  // After the call (GIL held): raise KeyboardInterrupt if Ctrl-C came.
  void raise_if_fired() {
    if (installed_ && g_sigint.load()) {
      sigaction(SIGINT, &previous_, nullptr);
      installed_ = false;
      PyErr_SetNone(PyExc_KeyboardInterrupt);
      throw py::error_already_set();
    }
  }

 private:
  bool installed_ = false;
  struct sigaction previous_ {};
};

// Run fn() with the GIL released and Ctrl-C watched; a SimulationError caused
// by the interruption becomes KeyboardInterrupt.
template <class Fn>
auto interruptible(CtrlC& ctrlc, Fn fn) -> decltype(fn()) {
  try {
    py::gil_scoped_release release;
    return fn();
  } catch (const SimulationError&) {
    ctrlc.raise_if_fired();
    throw;
  }
}

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

std::vector<double> vec(const Array& a, std::size_t n, const char* name) {
  if (static_cast<std::size_t>(a.size()) != n)
    throw std::invalid_argument(std::string(name) + " must have " + std::to_string(n) + " entries, got " +
                                std::to_string(a.size()));
  std::vector<double> out(a.data(), a.data() + n);
  for (double v : out)
    if (!std::isfinite(v)) throw std::invalid_argument(std::string(name) + " must be finite (got NaN/inf)");
  return out;
}

py::array_t<double> to_array(const std::vector<double>& v, std::vector<py::ssize_t> shape) {
  py::array_t<double> a(shape);
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

hydro::Regime regime_of(const std::string& s) {
  if (s == "auto") return hydro::Regime::Auto;
  if (s == "lift") return hydro::Regime::Lift;
  if (s == "plate") return hydro::Regime::Plate;
  if (s == "plate+") return hydro::Regime::PlatePos;
  if (s == "plate-") return hydro::Regime::PlateNeg;
  if (s == "blend") return hydro::Regime::Blend;
  throw std::invalid_argument("regime must be 'auto', 'lift', 'plate', 'plate+', 'plate-' or 'blend', got '" + s + "'");
}

std::vector<std::string> names(const char* const* p, int n) { return {p, p + n}; }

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

py::dict result_dict(const SimResult& r, int points) {
  const py::ssize_t S = r.samples, n = r.links, nu = n + 2;
  py::dict d;
  d["t"] = to_array(r.t, {S});
  d["q"] = to_array(r.q, {S, nu});
  d["u"] = to_array(r.u, {S, nu});
  d["udot"] = to_array(r.udot, {S, nu});
  d["tau"] = to_array(r.tau, {S, n - 1});
  d["positions"] = to_array(r.positions, {S, points, 2});
  d["link_force"] = to_array(r.link_force, {S, n, 2});
  d["link_moment"] = to_array(r.link_moment, {S, n});
  d["alpha"] = to_array(r.alpha, {S});
  py::array_t<int> st(S);
  std::copy(r.stalled.begin(), r.stalled.end(), st.mutable_data());
  d["stalled"] = st;
  d["power"] = to_array(r.power, {S});
  d["kinetic_energy"] = to_array(r.kinetic_energy, {S});
  d["load_power"] = to_array(r.load_power, {S});
  d["drag_power"] = to_array(r.drag_power, {S});
  d["period"] = r.period;
  d["duration"] = r.duration;
  d["mean_speed"] = r.mean_speed;
  d["period_mean_speed"] = r.period_mean_speed;
  d["torque_amplitude"] = r.torque_amplitude;
  d["mean_power"] = r.mean_power;
  d["peak_alpha"] = r.peak_alpha;
  d["settle_time"] = r.settle_time;
  d["y_end"] = r.y_end;
  d["rhs_evals"] = r.rhs_evals;
  d["steps"] = r.steps;
  d["stall_switches"] = r.stall_switches;
  d["grazes_found"] = r.grazes_found;
  d["switch_times"] = r.switch_times;
  d["switch_regimes"] = r.switch_regimes;
  d["wall_time"] = r.wall_time;
  return d;
}

SteadyOptions steady_options(double rtol, double atol, double newton_start, double tol, int max_newton,
                             double fd_step, int fallback_periods, int samples_per_period,
                             const std::string& integrator) {
  if (!(rtol > 0 && rtol < 1)) throw std::invalid_argument("steady rtol must be in (0, 1)");
  if (!(atol > 0)) throw std::invalid_argument("steady atol must be > 0");
  if (!(newton_start > 0)) throw std::invalid_argument("newton_start must be > 0");
  if (!(tol > 0)) throw std::invalid_argument("steady tol must be > 0");
  if (max_newton < 0 || fallback_periods < 0) throw std::invalid_argument("iteration limits must be >= 0");
  if (!(fd_step > 0 && fd_step < 0.1)) throw std::invalid_argument("fd_step must be in (0, 0.1)");
  if (samples_per_period < 2) throw std::invalid_argument("samples_per_period must be >= 2");
  SteadyOptions o;
  o.rtol = rtol;
  o.atol = atol;
  o.newton_start = newton_start;
  o.tol = tol;
  o.max_newton = max_newton;
  o.fd_step = fd_step;
  o.fallback_periods = fallback_periods;
  o.samples_per_period = samples_per_period;
  o.integrator = integrator_from_name(integrator);
  if (o.integrator == Integrator::Rk4)
    throw std::invalid_argument("the steady solver needs 'dopri5', 'dop853', 'cvode' or 'arkode', not 'rk4'");
  return o;
}

const char* status_name(SteadyStatus s) {
  switch (s) {
    case SteadyStatus::Newton: return "newton";
    case SteadyStatus::Integration: return "integration";
    default: return "failed";
  }
}

py::dict steady_dict(const SteadyResult& r) {
  py::dict d;
  d["status"] = status_name(r.status);
  d["message"] = r.message;
  d["mean_speed"] = r.mean_speed;
  d["mean_u2"] = r.mean_u2;
  d["z"] = r.z;
  d["torque_amplitude"] = r.torque_amplitude;
  d["mean_power"] = r.mean_power;
  d["peak_alpha"] = r.peak_alpha;
  d["residual"] = r.residual;
  d["iterations"] = r.iterations;
  d["periods_integrated"] = r.periods_integrated;
  d["rhs_evals"] = r.rhs_evals;
  return d;
}

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "robodolphin compiled core (private; use the robodolphin package)";
  // SimulationError carries the time reached as .t_reached (seconds).
  // Leaked on purpose: it must outlive the module's teardown at interpreter exit.
  static auto* sim_error = new py::exception<SimulationError>(m, "SimulationError", PyExc_RuntimeError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const SimulationError& e) {
      const py::object cls = *sim_error;
      py::object err = cls(e.what());
      err.attr("t_reached") = e.t_reached;
      PyErr_SetObject(cls.ptr(), err.ptr());
    }
  });

  // A flag the C++ loops watch: set() from any thread (e.g. a Ctrl-C handler)
  // makes a running sweep take no new points.
  py::class_<StopFlag>(m, "StopFlag")
      .def(py::init<>())
      .def("set", [](StopFlag& f) { f.flag.store(true); })
      .def("clear", [](StopFlag& f) { f.flag.store(false); })
      .def("is_set", [](const StopFlag& f) { return f.flag.load(); });

  m.def("available_models", &available_models);
  m.def("compiled_models", &compiled_models);
  m.def("model_abi_version", &model_abi_version);
  // robodolphin.models builds the library and knows the expected hash; see model.hpp.
  m.def("load_model_library", &load_model_library, py::return_value_policy::reference, py::arg("path"),
        py::arg("links"), py::arg("definition_hash"));
  // What the core was built with, for the provenance of every result.
  m.def("build_info", []() {
    py::dict d;
    d["sundials"] = SUNDIALS_VERSION;
#if defined(__clang__)
    d["compiler"] = std::string("clang ") + __clang_version__;
#elif defined(__GNUC__)
    d["compiler"] = std::string("gcc ") + __VERSION__;
#else
    d["compiler"] = "unknown";
#endif
    d["cxx_standard"] = static_cast<long>(__cplusplus);
    d["eigen"] = std::to_string(EIGEN_WORLD_VERSION) + "." + std::to_string(EIGEN_MAJOR_VERSION) + "." +
                 std::to_string(EIGEN_MINOR_VERSION);
    return d;
  });

  py::class_<GeneratedModel>(m, "GeneratedModel")
      .def_readonly("links", &GeneratedModel::links)
      .def_readonly("coords", &GeneratedModel::coords)
      .def_property_readonly("definition_hash", [](const GeneratedModel& g) { return std::string(g.definition_hash); })
      .def_readonly("origin", &GeneratedModel::origin)
      .def_property_readonly("param_names", [](const GeneratedModel& g) { return names(g.param_names, g.params); })
      .def_property_readonly("load_names", [](const GeneratedModel& g) { return names(g.load_names, g.loads); })
      .def_property_readonly("point_names", [](const GeneratedModel& g) { return names(g.point_names, g.points); })
      .def("mass_matrix",
           [](const GeneratedModel& g, const Array& q, const Array& p) {
             auto qv = vec(q, g.coords, "q"), pv = vec(p, g.params, "p");
             std::vector<double> M(g.coords * g.coords);
             g.mass_matrix(qv.data(), pv.data(), M.data());
             return to_array(M, {g.coords, g.coords});
           },
           py::arg("q"), py::arg("p"))
      .def("forcing",
           [](const GeneratedModel& g, const Array& q, const Array& u, const Array& p, const Array& loads) {
             auto qv = vec(q, g.coords, "q"), uv = vec(u, g.coords, "u"), pv = vec(p, g.params, "p"),
                  lv = vec(loads, g.loads, "loads");
             std::vector<double> F(g.coords);
             g.forcing(qv.data(), uv.data(), pv.data(), lv.data(), F.data());
             return to_array(F, {g.coords});
           },
           py::arg("q"), py::arg("u"), py::arg("p"), py::arg("loads"))
      .def("forcing_velocity",
           [](const GeneratedModel& g, const Array& q, const Array& u, const Array& p) {
             auto qv = vec(q, g.coords, "q"), uv = vec(u, g.coords, "u"), pv = vec(p, g.params, "p");
             std::vector<double> F(g.coords);
             g.forcing_velocity(qv.data(), uv.data(), pv.data(), F.data());
             return to_array(F, {g.coords});
           },
           py::arg("q"), py::arg("u"), py::arg("p"))
      .def("positions",
           [](const GeneratedModel& g, const Array& q, const Array& p) {
             auto qv = vec(q, g.coords, "q"), pv = vec(p, g.params, "p");
             std::vector<double> out(2 * g.points);
             g.positions(qv.data(), pv.data(), out.data());
             return to_array(out, {g.points, 2});
           },
           py::arg("q"), py::arg("p"))
      .def("velocities",
           [](const GeneratedModel& g, const Array& q, const Array& u, const Array& p) {
             auto qv = vec(q, g.coords, "q"), uv = vec(u, g.coords, "u"), pv = vec(p, g.params, "p");
             std::vector<double> out(2 * g.points);
             g.velocities(qv.data(), uv.data(), pv.data(), out.data());
             return to_array(out, {g.points, 2});
           },
           py::arg("q"), py::arg("u"), py::arg("p"))
      .def("added_mass",
           [](const GeneratedModel& g, const Array& q, const Array& u, const Array& p) {
             auto qv = vec(q, g.coords, "q"), uv = vec(u, g.coords, "u"), pv = vec(p, g.params, "p");
             std::vector<double> Ma(g.coords * g.coords), Fa(g.coords);
             g.added_mass(qv.data(), uv.data(), pv.data(), Ma.data(), Fa.data());
             return py::make_tuple(to_array(Ma, {g.coords, g.coords}), to_array(Fa, {g.coords}));
           },
           py::arg("q"), py::arg("u"), py::arg("p"))
      .def("added_mass_sc",
           [](const GeneratedModel& g, const Array& sc, const Array& u, const Array& p) {
             auto sv = vec(sc, 2 * g.links, "sc"), uv = vec(u, g.coords, "u"), pv = vec(p, g.params, "p");
             std::vector<double> Ma(g.coords * g.coords), Fa(g.coords);
             g.added_mass_sc(sv.data(), uv.data(), pv.data(), Ma.data(), Fa.data());
             return py::make_tuple(to_array(Ma, {g.coords, g.coords}), to_array(Fa, {g.coords}));
           },
           py::arg("sc"), py::arg("u"), py::arg("p"))
      .def("kinematics_sc",
           [](const GeneratedModel& g, const Array& q, const Array& u, const Array& p) {
             auto qv = vec(q, g.coords, "q"), uv = vec(u, g.coords, "u"), pv = vec(p, g.params, "p");
             std::vector<double> sc(2 * g.links), vh(2 * g.links);
             g.kinematics_sc(qv.data(), uv.data(), pv.data(), sc.data(), vh.data());
             return py::make_tuple(to_array(sc, {g.links, 2}), to_array(vh, {g.links, 2}));
           },
           py::arg("q"), py::arg("u"), py::arg("p"))
      .def("mass_forcing_sc",
           [](const GeneratedModel& g, const Array& sc, const Array& u, const Array& p, const Array& loads) {
             auto sv = vec(sc, 2 * g.links, "sc"), uv = vec(u, g.coords, "u"), pv = vec(p, g.params, "p"),
                  lv = vec(loads, g.loads, "loads");
             std::vector<double> M(g.coords * g.coords), F(g.coords);
             g.mass_forcing_sc(sv.data(), uv.data(), pv.data(), lv.data(), M.data(), F.data());
             return py::make_tuple(to_array(M, {g.coords, g.coords}), to_array(F, {g.coords}));
           },
           py::arg("sc"), py::arg("u"), py::arg("p"), py::arg("loads"));
  m.def("generated_model", &generated_model, py::return_value_policy::reference, py::arg("links"));

  py::class_<RobotParams>(m, "RobotParams")
      .def(py::init<>())
      .def_readwrite("mass", &RobotParams::mass)
      .def_readwrite("length", &RobotParams::length)
      .def_readwrite("inertia", &RobotParams::inertia)
      .def_readwrite("area", &RobotParams::area)
      .def_readwrite("mass_centre", &RobotParams::mass_centre)
      .def_readwrite("hydro_centre", &RobotParams::hydro_centre);

  py::class_<HydroParams>(m, "HydroParams")
      .def(py::init<>())
      .def_readwrite("rho", &HydroParams::rho)
      .def_readwrite("head_axial_area", &HydroParams::head_axial_area)
      .def_readwrite("C_D1", &HydroParams::C_D1)
      .def_readwrite("C_N", &HydroParams::C_N)
      .def_readwrite("AR", &HydroParams::AR)
      .def_readwrite("e", &HydroParams::e)
      .def_readwrite("C_Dx", &HydroParams::C_Dx)
      .def_readwrite("alpha_stall", &HydroParams::alpha_stall)
      .def_property(
          "plate_model",
          [](const HydroParams& h) { return std::string(h.plate_model == PlateModel::Sin ? "sin" : "paper"); },
          [](HydroParams& h, const std::string& s) {
            if (s == "paper") h.plate_model = PlateModel::Paper;
            else if (s == "sin") h.plate_model = PlateModel::Sin;
            else throw std::invalid_argument("hydro.plate_model must be 'paper' or 'sin', got '" + s + "'");
          })
      .def_readwrite("g", &HydroParams::g)
      .def_readwrite("d", &HydroParams::d)
      .def_readwrite("head_drag", &HydroParams::head_drag)
      .def_readwrite("tail_drag", &HydroParams::tail_drag)
      .def_readwrite("fluke_force", &HydroParams::fluke_force)
      .def_readwrite("buoyancy", &HydroParams::buoyancy)
      .def_readwrite("C_a", &HydroParams::C_a);
  m.def("validate_robot", &validate, py::arg("robot"), py::arg("hydro"));
  m.def("paper_robot_params", &paper_robot_params);
  m.def("paper_hydro_params", &paper_hydro_params);

  py::class_<Robot>(m, "Robot")
      .def(py::init<RobotParams, HydroParams>(), py::arg("robot"), py::arg("hydro"))
      .def(py::init<RobotParams, HydroParams, const GeneratedModel&>(), py::arg("robot"), py::arg("hydro"),
           py::arg("model"))
      .def_property_readonly("links", &Robot::links)
      .def_property_readonly("p", &Robot::p)
      .def_property_readonly("total_mass", &Robot::total_mass)
      .def_property_readonly("total_length", &Robot::total_length)
      .def_property_readonly("lift_slope", &Robot::lift_slope)
      .def_property_readonly("added_mass_per_length", &Robot::added_mass_per_length)
      .def_property_readonly("has_added_mass", &Robot::has_added_mass)
      // Copies: the Robot is immutable (validated once); editing these changes nothing.
      .def_property_readonly("robot", [](const Robot& r) { return r.robot(); })
      .def_property_readonly("hydro", [](const Robot& r) { return r.hydro(); })
      .def_property_readonly("model", &Robot::model, py::return_value_policy::reference_internal);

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
           "k_amp S_N(t + psi / omega); theta_2..theta_{N-1} unchanged (docs/model.md 7.5).");

  // The load models on their own, for hand checks: v and e are 2-vectors in N.
  auto v2 = [](const Array& a, const char* name) {
    auto x = vec(a, 2, name);
    return hydro::Vec2{x[0], x[1]};
  };
  auto tup = [](hydro::Vec2 f) { return py::make_tuple(f.x, f.y); };
  m.def("head_drag",
        [=](const Robot& r, const Array& v, const Array& e) {
          const auto& h = r.hydro();
          return tup(hydro::head_drag(h.rho, h.head_axial_area, h.C_D1, r.robot().area[0], h.C_N[0], v2(v, "v"),
                                      v2(e, "e")));
        },
        py::arg("robot"), py::arg("v"), py::arg("e"));
  m.def("plate_drag",
        [=](const Robot& r, int link, const Array& v, const Array& e) {
          if (link < 2 || link > r.links() - 1)
            throw std::invalid_argument("plate_drag: link must be a tail segment in [2, N-1]");
          const auto& h = r.hydro();
          return tup(hydro::plate_drag(h.rho, r.robot().area[link - 1], h.C_N[link - 1], v2(v, "v"), v2(e, "e")));
        },
        py::arg("robot"), py::arg("link"), py::arg("v"), py::arg("e"));
  m.def("fluke_force",
        [=](const Robot& r, const Array& v, const Array& e, const std::string& regime, double lift_weight) {
          const auto& h = r.hydro();
          const int n = r.links();
          const auto fl = hydro::fluke_force(h, r.lift_slope(), r.robot().area[n - 1], h.C_N[n - 1], v2(v, "v"),
                                             v2(e, "e"), regime_of(regime),
                                             hydro::BlendSpec{hydro::Regime::Lift, hydro::Regime::Plate, lift_weight});
          return py::make_tuple(tup(fl.force), fl.alpha, fl.branch);
        },
        py::arg("robot"), py::arg("v"), py::arg("e"), py::arg("regime") = "auto", py::arg("lift_weight") = 1.0);
  m.def("buoyancy_moment", [](const Robot& r, double phi1) {
    return hydro::buoyancy_moment(r.robot().mass[0], r.hydro().g, r.hydro().d, phi1);
  });

  py::class_<Dynamics>(m, "Dynamics")
      .def(py::init<const Robot&>(), py::arg("robot"), py::keep_alive<1, 2>())
      .def("prescribed",
           [](Dynamics& d, double t, const Array& y, const FourierGait& gait, const std::string& regime,
              double lift_weight) {
             if (gait.joints() != d.links() - 1)
               throw std::invalid_argument("gait has " + std::to_string(gait.joints()) + " joints, robot needs " +
                                           std::to_string(d.links() - 1));
             auto yv = vec(y, 6, "y");
             std::vector<double> ydot(6);
             d.set_blend(hydro::BlendSpec{hydro::Regime::Lift, hydro::Regime::Plate, lift_weight});
             d.prescribed(t, yv.data(), gait, regime_of(regime), ydot.data());
             return evaluation(d, ydot);
           },
           py::arg("t"), py::arg("y"), py::arg("gait"), py::arg("regime") = "auto", py::arg("lift_weight") = 1.0)
      .def("torque_driven",
           [](Dynamics& d, const Array& y, const Array& tau, const std::string& regime) {
             const std::size_t nu = d.speeds();
             auto yv = vec(y, 2 * nu, "y"), tv = vec(tau, d.links() - 1, "tau");
             std::vector<double> ydot(2 * nu);
             d.torque_driven(yv.data(), tv.data(), regime_of(regime), ydot.data());
             return evaluation(d, ydot);
           },
           py::arg("y"), py::arg("tau"), py::arg("regime") = "auto");

  // Micro-benchmarks (benchmarks/run.py): C++-side timing, no Python in the loop.
  m.def(
      "bench_rhs",
      [](const Robot& robot, const FourierGait& gait, long evaluations, const std::string& regime) {
        if (evaluations < 1) throw std::invalid_argument("evaluations must be >= 1");
        if (gait.joints() != robot.links() - 1) throw std::invalid_argument("gait joint count does not match the robot");
        const hydro::Regime r = regime_of(regime);
        double s = 0.0, sink = 0.0;
        {
          py::gil_scoped_release release;
          Dynamics d(robot);
          double y[6] = {0.0, 0.0, 0.05, 0.6, -0.03, 1.3}, ydot[6];
          const double dt = gait.period() / 997.0;
          const auto t0 = std::chrono::steady_clock::now();
          for (long i = 0; i < evaluations; ++i) {
            y[2] = 0.05 + 1e-9 * (i & 1023);  // vary the state so nothing is hoisted
            d.prescribed(dt * (i % 997), y, gait, r, ydot);
            sink += ydot[3];
          }
          s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        }
        return py::make_tuple(1e9 * s / evaluations, sink);
      },
      py::arg("robot"), py::arg("gait"), py::arg("evaluations") = 1000000, py::arg("regime") = "lift");
  m.def(
      "bench_model",
      [](const Robot& robot, long evaluations) {
        if (evaluations < 1) throw std::invalid_argument("evaluations must be >= 1");
        double s = 0.0, sink = 0.0;
        {
          py::gil_scoped_release release;
          const GeneratedModel& g = robot.model();
          std::vector<double> q(g.coords, 0.1), u(g.coords, 0.2), loads(g.loads, 0.3), M(g.coords * g.coords),
              F(g.coords);
          const auto t0 = std::chrono::steady_clock::now();
          for (long i = 0; i < evaluations; ++i) {
            q[2] = 0.1 + 1e-9 * (i & 1023);
            g.mass_matrix(q.data(), robot.p().data(), M.data());
            g.forcing(q.data(), u.data(), robot.p().data(), loads.data(), F.data());
            sink += M[1] + F[0];
          }
          s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        }
        return py::make_tuple(1e9 * s / evaluations, sink);
      },
      py::arg("robot"), py::arg("evaluations") = 1000000);

  m.def(
      "steady_state",
      [](const Robot& robot, const FourierGait& gait, py::object guess, double rtol, double atol, double newton_start,
         double tol, int max_newton, double fd_step, int fallback_periods, int samples_per_period,
         const std::string& integrator) {
        if (gait.joints() != robot.links() - 1) throw std::invalid_argument("gait joint count does not match the robot");
        const SteadyOptions o = steady_options(rtol, atol, newton_start, tol, max_newton, fd_step, fallback_periods,
                                               samples_per_period, integrator);
        std::vector<double> g;
        if (!guess.is_none()) g = vec(guess.cast<Array>(), 4, "guess");
        CtrlC ctrlc;
        SteadyOptions so = o;
        so.cancel = ctrlc.flag();
        const SteadyResult r = interruptible(ctrlc, [&] { return steady_state(robot, gait, so, g.empty() ? nullptr : &g); });
        ctrlc.raise_if_fired();
        return steady_dict(r);
      },
      py::arg("robot"), py::arg("gait"), py::arg("guess") = py::none(), py::arg("rtol") = 1e-9,
      py::arg("atol") = 1e-11, py::arg("newton_start") = 3e-3, py::arg("tol") = 1e-8, py::arg("max_newton") = 25,
      py::arg("fd_step") = 1e-6, py::arg("fallback_periods") = 2000, py::arg("samples_per_period") = 100,
      py::arg("integrator") = "dopri5");

  m.def(
      "sweep",
      [](const Robot& robot, const FourierGait& base, const Array& k_amp, const Array& psi, bool steady,
         bool from_rest, double from_rest_periods, double rtol, double atol, double steady_rtol, double steady_atol,
         double steady_tol, int threads, py::object chain, py::object on_point, py::object stop,
         const std::string& integrator, const std::string& fluke_reference) {
        if (base.joints() != robot.links() - 1) throw std::invalid_argument("gait joint count does not match the robot");
        if (k_amp.size() != psi.size()) throw std::invalid_argument("k_amp and psi need the same length");
        if (!(from_rest_periods > 0)) throw std::invalid_argument("from_rest_periods must be > 0");
        std::vector<SweepPoint> pts(k_amp.size());
        for (py::ssize_t i = 0; i < k_amp.size(); ++i) pts[i] = {k_amp.data()[i], psi.data()[i], -1};
        if (!chain.is_none()) {
          auto c = chain.cast<py::array_t<long, py::array::c_style | py::array::forcecast>>();
          if (c.size() != k_amp.size()) throw std::invalid_argument("chain needs one id per point");
          for (py::ssize_t i = 0; i < c.size(); ++i) pts[i].chain = c.data()[i];
        }
        SweepOptions o;
        o.steady = steady;
        o.from_rest = from_rest;
        o.from_rest_periods = from_rest_periods;
        if (!(rtol > 0 && rtol < 1) || !(atol > 0)) throw std::invalid_argument("rtol must be in (0,1), atol > 0");
        o.sim.rtol = rtol;
        o.sim.atol = atol;
        o.steady_options = steady_options(steady_rtol, steady_atol, 3e-3, steady_tol, 25, 1e-6, 2000, 100, integrator);
        o.sim.integrator = o.steady_options.integrator;
        o.threads = threads;
        if (fluke_reference == "joint") o.fluke_reference = FlukeReference::Joint;
        else if (fluke_reference == "pitch") o.fluke_reference = FlukeReference::Pitch;
        else throw std::invalid_argument("fluke_reference must be \"joint\" or \"pitch\", got \"" + fluke_reference + "\"");
        StopFlag* flag = stop.is_none() ? nullptr : stop.cast<StopFlag*>();
        auto record = [steady](const SweepRecord& r) {
          py::dict d;
          d["k_amp"] = r.k_amp;
          d["psi"] = r.psi;
          d["fluke_amplitude"] = r.fluke_amplitude;
          d["mean_speed_from_rest"] = r.mean_speed_from_rest;
          d["torque_amplitude_from_rest"] = r.torque_amplitude_from_rest;
          d["settle_time"] = r.settle_time;
          d["steady"] = steady ? py::object(steady_dict(r.steady)) : py::object(py::none());
          d["wall_time"] = r.wall_time;
          d["error"] = r.error;
          return d;
        };
        // on_point(index, record) runs on the worker thread that finished the point,
        // holding the GIL; an exception there stops the sweep and is raised here.
        std::function<void(std::size_t, const SweepRecord&)> finished;
        std::exception_ptr failure;
        std::mutex failure_mutex;
        StopFlag own_flag;
        StopFlag* halt = flag ? flag : &own_flag;
        if (!on_point.is_none()) {
          finished = [&](std::size_t i, const SweepRecord& r) {
            py::gil_scoped_acquire gil;
            try {
              on_point(i, record(r));
            } catch (...) {
              std::lock_guard<std::mutex> lock(failure_mutex);
              if (!failure) failure = std::current_exception();
              halt->flag.store(true);
            }
          };
        }
        // From the main thread (not a backend's helper thread), Ctrl-C stops the sweep as the flag does.
        CtrlC ctrlc;
        std::vector<SweepRecord> recs;
        {
          py::gil_scoped_release release;
          std::atomic<bool> done{false};
          std::thread relay;
          if (ctrlc.flag()) {
            relay = std::thread([&] {  // forward Ctrl-C to the sweep's stop flag
              while (!done.load()) {
                if (g_sigint.load()) halt->flag.store(true);
                std::this_thread::sleep_for(std::chrono::milliseconds(20));
              }
            });
          }
          try {
            recs = sweep(robot, base, pts, o, finished, &halt->flag);
          } catch (...) {
            done.store(true);
            if (relay.joinable()) relay.join();
            throw;
          }
          done.store(true);
          if (relay.joinable()) relay.join();
        }
        if (failure) std::rethrow_exception(failure);
        ctrlc.raise_if_fired();
        py::list out;
        for (const auto& r : recs) out.append(record(r));
        return out;
      },
      py::arg("robot"), py::arg("base_gait"), py::arg("k_amp"), py::arg("psi"), py::arg("steady") = true,
      py::arg("from_rest") = true, py::arg("from_rest_periods") = 60.0, py::arg("rtol") = 1e-8,
      py::arg("atol") = 1e-10, py::arg("steady_rtol") = 1e-9, py::arg("steady_atol") = 1e-11,
      py::arg("steady_tol") = 1e-8, py::arg("threads") = 1, py::arg("chain") = py::none(),
      py::arg("on_point") = py::none(), py::arg("stop") = py::none(), py::arg("integrator") = "dopri5",
      py::arg("fluke_reference") = "joint");

  m.def(
      "simulate",
      [](const Robot& robot, const FourierGait& gait, double periods, int samples_per_period,
         std::vector<double> sample_times, double t0, std::vector<double> y0, const std::string& integrator,
         double rtol, double atol, bool adams, long max_steps, int rk4_steps_per_period, bool locate_stall,
         bool record, py::object torque_times, py::object torque_values, bool dense_figures) {
        SimOptions o;
        o.periods = periods;
        o.samples_per_period = samples_per_period;
        o.sample_times = std::move(sample_times);
        o.t0 = t0;
        o.y0 = std::move(y0);
        o.integrator = integrator_from_name(integrator);
        o.dense_figures = dense_figures;
        o.rtol = rtol;
        o.atol = atol;
        o.adams = adams;
        o.max_steps_per_output = max_steps;
        o.rk4_steps_per_period = rk4_steps_per_period;
        o.locate_stall = locate_stall;
        o.record = record;
        TorqueTable table;
        const TorqueTable* tp = nullptr;
        if (!torque_times.is_none()) {
          o.mode = Mode::TorqueDriven;
          Array tt = torque_times.cast<Array>(), tv = torque_values.cast<Array>();
          table.times.assign(tt.data(), tt.data() + tt.size());
          table.values.assign(tv.data(), tv.data() + tv.size());
          table.joints = tv.ndim() == 2 ? static_cast<int>(tv.shape(1)) : 1;
          tp = &table;
        }
        CtrlC ctrlc;
        o.cancel = ctrlc.flag();
        const SimResult r = interruptible(ctrlc, [&] { return simulate(robot, gait, o, tp); });
        ctrlc.raise_if_fired();
        return result_dict(r, robot.model().points);
      },
      py::arg("robot"), py::arg("gait"), py::arg("periods") = 60.0, py::arg("samples_per_period") = 50,
      py::arg("sample_times") = std::vector<double>{}, py::arg("t0") = 0.0, py::arg("y0") = std::vector<double>{},
      py::arg("integrator") = "dopri5", py::arg("rtol") = 1e-8, py::arg("atol") = 1e-10, py::arg("adams") = true,
      py::arg("max_steps") = 200000, py::arg("rk4_steps_per_period") = 4000, py::arg("locate_stall") = true,
      py::arg("record") = true, py::arg("torque_times") = py::none(), py::arg("torque_values") = py::none(),
      py::arg("dense_figures") = true);

  m.def(
      "settle_time",
      [](const std::vector<double>& period_mean_speed, double period, double t0, double reference_speed) {
        if (!(period > 0) || !std::isfinite(period)) throw std::invalid_argument("period must be finite and > 0");
        return settle_time(period_mean_speed, period, t0, reference_speed);
      },
      py::arg("period_mean_speed"), py::arg("period"), py::arg("t0"), py::arg("reference_speed"),
      "Start of the first whole period from which every period's mean speed stays within\n"
      "max(1% of |reference_speed|, 1e-4 m/s) of reference_speed (the limit-cycle speed).");
  m.def("integrators", []() { return std::vector<std::string>{"dopri5", "dop853", "cvode", "arkode", "rk4"}; });
}
