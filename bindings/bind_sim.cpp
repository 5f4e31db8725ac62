// Simulation, shooting and sweeps: their options and results as classes (the defaults and the
// checks are C++'s), the integrator registry, and the calls (GIL released, Ctrl-C watched).
#include <exception>
#include <functional>
#include <mutex>

#include "robodolphin/integrator.hpp"
#include "robodolphin/simulate.hpp"
#include "robodolphin/spatial_steady.hpp"
#include "robodolphin/steady.hpp"
#include "robodolphin/sweep.hpp"

#include "bind.hpp"
#include "ctrlc.hpp"

namespace robodolphin::bind {
namespace {

template <class T>
py::object options_arg(const py::object& given) {
  return given.is_none() ? py::cast(T()) : given;
}

void bind_options(py::module_& m) {
  py::class_<IntegratorInfo>(m, "IntegratorInfo")
      .def_property_readonly("name", [](const IntegratorInfo& i) { return std::string(i.name); })
      .def_readonly("dense_output", &IntegratorInfo::dense_output)
      .def_readonly("steady", &IntegratorInfo::steady)
      .def_property_readonly("summary", [](const IntegratorInfo& i) { return std::string(i.summary); })
      .def("__repr__", [](const IntegratorInfo& i) { return std::string("<IntegratorInfo ") + i.name + ">"; });
  m.def("integrators", &integrators, py::return_value_policy::reference, "The integrator registry, in order.");

  py::class_<InputRamp>(m, "InputRamp",
                        "A maneuver's ramp (docs/model.md §15.12): bias (rad per joint), flippers (rad, starboard and "
                        "port) and buoyancy (N per link, up) added times s((t - start) / duration), s the quintic "
                        "smootherstep.")
      .def(py::init<>())
      .def(py::init([](double start, double duration, std::vector<double> bias, std::vector<double> flippers,
                       std::vector<double> buoyancy) {
             InputRamp r;
             r.start = start;
             r.duration = duration;
             r.bias = std::move(bias);
             r.flippers = std::move(flippers);
             r.buoyancy = std::move(buoyancy);
             return r;
           }),
           py::arg("start"), py::arg("duration"), py::arg("bias") = std::vector<double>{},
           py::arg("flippers") = std::vector<double>{}, py::arg("buoyancy") = std::vector<double>{})
      .def_readwrite("start", &InputRamp::start)
      .def_readwrite("duration", &InputRamp::duration)
      .def_readwrite("bias", &InputRamp::bias)
      .def_readwrite("flippers", &InputRamp::flippers)
      .def_readwrite("buoyancy", &InputRamp::buoyancy)
      .def_property_readonly("active", &InputRamp::active)
      .def("value", &InputRamp::value, py::arg("t"), "s at time t (1)")
      .def(
          "blend",
          [](const InputRamp& r, double t) {
            double s, sd, sdd;
            r.blend(t, s, sd, sdd);
            return py::make_tuple(s, sd, sdd);
          },
          py::arg("t"), "(s, ds/dt, d2s/dt2) at time t (1, 1/s, 1/s^2)");
  py::class_<SimOptions>(m, "SimOptions")
      .def(py::init<>())
      .def(py::init<const SimOptions&>())
      .def_readwrite("periods", &SimOptions::periods)
      .def_readwrite("samples_per_period", &SimOptions::samples_per_period)
      .def_readwrite("sample_times", &SimOptions::sample_times)
      .def_readwrite("t0", &SimOptions::t0)
      .def_readwrite("y0", &SimOptions::y0)
      .def_readwrite("integrator", &SimOptions::integrator)
      .def_readwrite("rtol", &SimOptions::rtol)
      .def_readwrite("atol", &SimOptions::atol)
      .def_readwrite("adams", &SimOptions::adams)
      .def_readwrite("max_steps_per_output", &SimOptions::max_steps_per_output)
      .def_readwrite("rk4_steps_per_period", &SimOptions::rk4_steps_per_period)
      .def_readwrite("locate_stall", &SimOptions::locate_stall)
      .def_readwrite("record", &SimOptions::record)
      .def_readwrite("dense_figures", &SimOptions::dense_figures)
      .def_readwrite("ramp", &SimOptions::ramp);
  m.def("check_options", &check_options, py::arg("options"));

  py::class_<TorqueTable>(m, "TorqueTable")
      .def(py::init([](const Array& times, const Array& values) {
             TorqueTable t;
             t.times.assign(times.data(), times.data() + times.size());
             t.values.assign(values.data(), values.data() + values.size());
             t.joints = values.ndim() == 2 ? static_cast<int>(values.shape(1)) : 1;
             return t;
           }),
           py::arg("times"), py::arg("values"), "times (S,), values (S, N-1) joint torques, N m");

  py::class_<SteadyOptions>(m, "SteadyOptions")
      .def(py::init<>())
      .def_readwrite("rtol", &SteadyOptions::rtol)
      .def_readwrite("atol", &SteadyOptions::atol)
      .def_readwrite("newton_start", &SteadyOptions::newton_start)
      .def_readwrite("tol", &SteadyOptions::tol)
      .def_readwrite("max_newton", &SteadyOptions::max_newton)
      .def_readwrite("fd_step", &SteadyOptions::fd_step)
      .def_readwrite("fallback_periods", &SteadyOptions::fallback_periods)
      .def_readwrite("samples_per_period", &SteadyOptions::samples_per_period)
      .def_readwrite("floquet", &SteadyOptions::floquet)
      .def_readwrite("floquet_step", &SteadyOptions::floquet_step)
      .def_readwrite("floquet_rtol", &SteadyOptions::floquet_rtol)
      .def_readwrite("floquet_atol", &SteadyOptions::floquet_atol)
      .def_readwrite("floquet_margin", &SteadyOptions::floquet_margin)
      .def_readwrite("section_periods", &SteadyOptions::section_periods)
      .def_readwrite("early_verdict", &SteadyOptions::early_verdict)
      .def_readwrite("tracking_samples", &SteadyOptions::tracking_samples)
      .def_readwrite("integrator", &SteadyOptions::integrator);

  py::class_<SweepOptions>(m, "SweepOptions")
      .def(py::init<>())
      .def_readwrite("steady", &SweepOptions::steady)
      .def_readwrite("from_rest", &SweepOptions::from_rest)
      .def_readwrite("from_rest_periods", &SweepOptions::from_rest_periods)
      .def_readwrite("sim", &SweepOptions::sim)
      .def_readwrite("steady_options", &SweepOptions::steady_options)
      .def_readwrite("threads", &SweepOptions::threads)
      .def_property(
          "fluke_reference", [](const SweepOptions& o) { return std::string(fluke_reference_name(o.fluke_reference)); },
          [](SweepOptions& o, const std::string& s) { o.fluke_reference = fluke_reference_from_name(s); })
      .def_property(
          "integrator", [](const SweepOptions& o) { return o.sim.integrator; },
          &SweepOptions::use_integrator, "the integrator of both the from-rest runs and the steady solver");
}

void bind_results(py::module_& m) {
  py::class_<SimResult> sim(m, "SimResult");
  Fields<SimResult> f(sim);
  const auto S = [](const SimResult& r) { return static_cast<py::ssize_t>(r.samples); };
  // The planar chain's (dim 2) and a spatial chain's (dim 3) shapes (robodolphin/simulate.hpp).
  const auto coords = [](const SimResult& r) { return static_cast<py::ssize_t>(r.links + (r.dim == 3 ? 6 : 2)); };
  const auto speeds = [](const SimResult& r) { return static_cast<py::ssize_t>(r.links + (r.dim == 3 ? 5 : 2)); };
  // The time series (S samples), in the order robodolphin.sim keeps them.
  f.add("t", [S](const SimResult& r) { return to_array(r.t, {S(r)}); })
      .add("q", [S, coords](const SimResult& r) { return to_array(r.q, {S(r), coords(r)}); })
      .add("u", [S, speeds](const SimResult& r) { return to_array(r.u, {S(r), speeds(r)}); })
      .add("udot", [S, speeds](const SimResult& r) { return to_array(r.udot, {S(r), speeds(r)}); })
      .add("tau", [S](const SimResult& r) { return to_array(r.tau, {S(r), r.links - 1}); })
      .add("positions", [S](const SimResult& r) { return to_array(r.positions, {S(r), r.points, r.dim}); })
      .add("link_force", [S](const SimResult& r) { return to_array(r.link_force, {S(r), r.links, r.dim}); })
      .add("link_moment", [S](const SimResult& r) {
        return r.dim == 3 ? to_array(r.link_moment, {S(r), r.links, 3}) : to_array(r.link_moment, {S(r), r.links});
      })
      .add("alpha", [S](const SimResult& r) { return to_array(r.alpha, {S(r)}); })
      .add("power", [S](const SimResult& r) { return to_array(r.power, {S(r)}); })
      .add("kinetic_energy", [S](const SimResult& r) { return to_array(r.kinetic_energy, {S(r)}); })
      .add("load_power", [S](const SimResult& r) { return to_array(r.load_power, {S(r)}); })
      .add("drag_power", [S](const SimResult& r) { return to_array(r.drag_power, {S(r)}); })
      .add("branch", [S](const SimResult& r) {
        py::array_t<int> a(S(r));
        std::copy(r.branch.begin(), r.branch.end(), a.mutable_data());
        return a;
      });
  const std::vector<std::string> series = f.names();
  // The summary, in the order robodolphin.sim keeps it; then the rest.
  f.member("period", &SimResult::period)
      .member("duration", &SimResult::duration)
      .member("mean_speed", &SimResult::mean_speed)
      .member("period_mean_speed", &SimResult::period_mean_speed)
      .member("torque_amplitude", &SimResult::torque_amplitude)
      .member("mean_power", &SimResult::mean_power)
      .member("settle_time", &SimResult::settle_time)
      .member("rhs_evals", &SimResult::rhs_evals)
      .member("steps", &SimResult::steps)
      .member("stall_switches", &SimResult::stall_switches)
      .member("wall_time", &SimResult::wall_time)
      .member("links", &SimResult::links)
      .member("y_end", &SimResult::y_end)
      .member("mean_positive_power", &SimResult::mean_positive_power)
      .member("mean_absolute_power", &SimResult::mean_absolute_power)
      .member("tip_excursion", &SimResult::tip_excursion)
      .member("fluke_thrust", &SimResult::fluke_thrust);
  std::vector<std::string> summary(f.names().begin() + series.size(), f.names().end());
  f.member("samples", &SimResult::samples)
      .member("points", &SimResult::points)
      .member("peak_alpha", &SimResult::peak_alpha)
      .member("grazes_found", &SimResult::grazes_found)
      .member("switch_times", &SimResult::switch_times)
      .member("switch_regimes", &SimResult::switch_regimes)
      .member("dim", &SimResult::dim);
  // A spatial chain's extra series and summary (robodolphin.sim adds them when dim is 3).
  const std::size_t spatial_from = f.names().size();
  f.add("rotation", [S](const SimResult& r) {
     if (r.dim != 3) return to_array(std::vector<double>{}, {0});
     return to_array(r.rotation, {S(r), r.links, 3, 3});
   })
      .member("track_start", &SimResult::track_start)
      .member("track_end", &SimResult::track_end)
      .member("heading_change", &SimResult::heading_change)
      .member("path_heading", &SimResult::path_heading)
      .member("path_pitch", &SimResult::path_pitch)
      .member("head_pitch", &SimResult::head_pitch)
      .member("head_roll", &SimResult::head_roll)
      .member("period_heading_change", &SimResult::period_heading_change)
      .member("period_depth_change", &SimResult::period_depth_change);
  const std::size_t spatial_to = f.names().size();
  // Tracking runs (docs/model.md §16): their series (empty otherwise) and the last period's figures.
  const auto J = [S](const SimResult& r) { return std::vector<py::ssize_t>{S(r), r.samples ? r.links - 1 : 0}; };
  f.add("theta_ref", [J](const SimResult& r) { return to_array(r.theta_ref, r.theta_ref.empty() ? std::vector<py::ssize_t>{0, 0} : J(r)); })
      .add("current", [J](const SimResult& r) { return to_array(r.current, r.current.empty() ? std::vector<py::ssize_t>{0, 0} : J(r)); })
      .add("voltage", [J](const SimResult& r) { return to_array(r.voltage, r.voltage.empty() ? std::vector<py::ssize_t>{0, 0} : J(r)); })
      .add("at_limit", [J](const SimResult& r) {
        py::array_t<int> a(r.at_limit.empty() ? std::vector<py::ssize_t>{0, 0} : J(r));
        std::copy(r.at_limit.begin(), r.at_limit.end(), a.mutable_data());
        return a;
      })
      .add("electrical_power", [](const SimResult& r) { return to_array(r.electrical_power, {static_cast<py::ssize_t>(r.electrical_power.size())}); })
      .add("copper_loss", [](const SimResult& r) { return to_array(r.copper_loss, {static_cast<py::ssize_t>(r.copper_loss.size())}); })
      .add("friction_loss", [](const SimResult& r) { return to_array(r.friction_loss, {static_cast<py::ssize_t>(r.friction_loss.size())}); })
      .add("energy", [](const SimResult& r) {
        return to_array(r.energy, {static_cast<py::ssize_t>(r.energy.size() / kTrackingEnergies), kTrackingEnergies});
      })
      .add("tracking", [](const SimResult& r) { return r.tracking.valid ? py::cast(r.tracking) : py::none(); });
  sim.attr("TRACKING_SERIES") = py::make_tuple("theta_ref", "current", "voltage", "at_limit", "electrical_power",
                                               "copper_loss", "friction_loss", "energy");
  f.finish();
  sim.attr("SERIES") = py::tuple(py::cast(series));
  sim.attr("SUMMARY") = py::tuple(py::cast(summary));
  sim.attr("SPATIAL_SERIES") = py::make_tuple("rotation");
  sim.attr("SPATIAL_SUMMARY") = py::tuple(py::cast(
      std::vector<std::string>(f.names().begin() + spatial_from + 1, f.names().begin() + spatial_to)));

  py::class_<SteadyResult> steady(m, "SteadyResult");
  Fields<SteadyResult>(steady)
      .add("status", [](const SteadyResult& r) { return std::string(status_name(r.status)); })
      .member("message", &SteadyResult::message)
      .member("mean_speed", &SteadyResult::mean_speed)
      .member("mean_u2", &SteadyResult::mean_u2)
      .member("z", &SteadyResult::z)
      .member("torque_amplitude", &SteadyResult::torque_amplitude)
      .member("mean_power", &SteadyResult::mean_power)
      .member("peak_alpha", &SteadyResult::peak_alpha)
      .member("mean_positive_power", &SteadyResult::mean_positive_power)
      .member("mean_absolute_power", &SteadyResult::mean_absolute_power)
      .member("tip_excursion", &SteadyResult::tip_excursion)
      .member("fluke_thrust", &SteadyResult::fluke_thrust)
      .member("strouhal", &SteadyResult::strouhal)
      .member("froude_efficiency", &SteadyResult::froude_efficiency)
      .member("monodromy", &SteadyResult::monodromy)
      .member("floquet_modulus", &SteadyResult::floquet_modulus)
      .member("floquet_angle", &SteadyResult::floquet_angle)
      .member("floquet_max_modulus", &SteadyResult::floquet_max_modulus)
      .member("stability", &SteadyResult::stability)
      .add("tracking", [](const SteadyResult& r) { return r.tracking.valid ? py::cast(r.tracking) : py::none(); })
      .member("residual", &SteadyResult::residual)
      .member("best_residual", &SteadyResult::best_residual)
      .member("section_periods", &SteadyResult::section_periods)
      .member("section_spread", &SteadyResult::section_spread)
      .member("section_min_change", &SteadyResult::section_min_change)
      .member("section_frequency", &SteadyResult::section_frequency)
      .member("section_peak_share", &SteadyResult::section_peak_share)
      .member("section_mean_speed", &SteadyResult::section_mean_speed)
      .member("jacobian", &SteadyResult::jacobian)
      .member("iterations", &SteadyResult::iterations)
      .member("periods_integrated", &SteadyResult::periods_integrated)
      .member("rhs_evals", &SteadyResult::rhs_evals)
      .member("floquet_rhs_evals", &SteadyResult::floquet_rhs_evals)
      .finish(true);

  py::class_<SpatialSteadyResult> spatial_steady(m, "SpatialSteadyResult");
  Fields<SpatialSteadyResult>(spatial_steady)
      .add("status", [](const SpatialSteadyResult& r) { return std::string(status_name(r.status)); })
      .member("message", &SpatialSteadyResult::message)
      .member("mean_speed", &SpatialSteadyResult::mean_speed)
      .member("path_speed", &SpatialSteadyResult::path_speed)
      .member("heading_change", &SpatialSteadyResult::heading_change)
      .member("displacement", &SpatialSteadyResult::displacement)
      .member("climb", &SpatialSteadyResult::climb)
      .member("horizontal_displacement", &SpatialSteadyResult::horizontal_displacement)
      .member("z", &SpatialSteadyResult::z)
      .member("y0", &SpatialSteadyResult::y0)
      .member("torque_amplitude", &SpatialSteadyResult::torque_amplitude)
      .member("mean_power", &SpatialSteadyResult::mean_power)
      .member("peak_alpha", &SpatialSteadyResult::peak_alpha)
      .member("mean_positive_power", &SpatialSteadyResult::mean_positive_power)
      .member("mean_absolute_power", &SpatialSteadyResult::mean_absolute_power)
      .member("tip_excursion", &SpatialSteadyResult::tip_excursion)
      .member("fluke_force", &SpatialSteadyResult::fluke_force)
      .member("fluke_thrust", &SpatialSteadyResult::fluke_thrust)
      .member("strouhal", &SpatialSteadyResult::strouhal)
      .member("froude_efficiency", &SpatialSteadyResult::froude_efficiency)
      .member("monodromy", &SpatialSteadyResult::monodromy)
      .member("floquet_modulus", &SpatialSteadyResult::floquet_modulus)
      .member("floquet_angle", &SpatialSteadyResult::floquet_angle)
      .member("floquet_max_modulus", &SpatialSteadyResult::floquet_max_modulus)
      .member("stability", &SpatialSteadyResult::stability)
      .member("residual", &SpatialSteadyResult::residual)
      .member("jacobian", &SpatialSteadyResult::jacobian)
      .member("iterations", &SpatialSteadyResult::iterations)
      .member("periods_integrated", &SpatialSteadyResult::periods_integrated)
      .member("rhs_evals", &SpatialSteadyResult::rhs_evals)
      .member("floquet_rhs_evals", &SpatialSteadyResult::floquet_rhs_evals)
      .member("merit_rhs_evals", &SpatialSteadyResult::merit_rhs_evals)
      .finish(true);

  py::class_<SweepRecord> record(m, "SweepRecord");
  Fields<SweepRecord>(record)
      .member("k_amp", &SweepRecord::k_amp)
      .member("psi", &SweepRecord::psi)
      .member("fluke_amplitude", &SweepRecord::fluke_amplitude)
      .member("mean_speed_from_rest", &SweepRecord::mean_speed_from_rest)
      .member("torque_amplitude_from_rest", &SweepRecord::torque_amplitude_from_rest)
      .member("last_period_speed_from_rest", &SweepRecord::last_period_speed_from_rest)
      .member("settle_time", &SweepRecord::settle_time)
      .member("steady", &SweepRecord::steady)
      .member("wall_time", &SweepRecord::wall_time)
      .member("error", &SweepRecord::error)
      .finish(true);
}

}  // namespace

void bind_simulation(py::module_& m) {
  bind_options(m);
  bind_results(m);

  m.def(
      "simulate",
      [](const Robot& robot, const FourierGait& gait, py::object options, py::object torques, py::kwargs kw) {
        const SimOptions given = options_arg<SimOptions>(options).cast<SimOptions>();
        SimOptions o = with_kwargs(given, kw, "simulate");
        const TorqueTable* table = torques.is_none() ? nullptr : &torques.cast<const TorqueTable&>();
        CtrlC ctrlc;
        o.cancel = ctrlc.flag();
        SimResult r = interruptible(ctrlc, [&] { return simulate(robot, gait, o, table); });
        ctrlc.raise_if_fired();
        return r;
      },
      py::arg("robot"), py::arg("gait"), py::arg("options") = py::none(), py::arg("torques") = py::none(),
      "simulate(robot, gait, options=None, torques=None, **fields): a SimResult; keyword arguments set "
      "SimOptions fields; a TorqueTable makes the run torque-driven.");

  m.def(
      "simulate",
      [](const SpatialRobot& robot, const FourierGait& gait, py::object options, py::object torques, py::kwargs kw) {
        const SimOptions given = options_arg<SimOptions>(options).cast<SimOptions>();
        SimOptions o = with_kwargs(given, kw, "simulate");
        const TorqueTable* table = torques.is_none() ? nullptr : &torques.cast<const TorqueTable&>();
        CtrlC ctrlc;
        o.cancel = ctrlc.flag();
        SimResult r = interruptible(ctrlc, [&] { return simulate(robot, gait, o, table); });
        ctrlc.raise_if_fired();
        return r;
      },
      py::arg("robot"), py::arg("gait"), py::arg("options") = py::none(), py::arg("torques") = py::none(),
      "The same for a spatial chain (a SimResult of dim 3).");

  m.def(
      "steady_state",
      [](const SpatialRobot& robot, const FourierGait& gait, py::object guess, py::object options,
         py::object jacobian, py::kwargs kw) {
        SteadyOptions so = with_kwargs(options_arg<SteadyOptions>(options).cast<SteadyOptions>(), kw, "steady_state");
        std::vector<double> g, J;
        if (!guess.is_none()) g = guess.cast<std::vector<double>>();
        if (!jacobian.is_none()) J = jacobian.cast<std::vector<double>>();
        CtrlC ctrlc;
        so.cancel = ctrlc.flag();
        SpatialSteadyResult r = interruptible(ctrlc, [&] {
          return steady_state(robot, gait, so, g.empty() ? nullptr : &g, J.empty() ? nullptr : &J);
        });
        ctrlc.raise_if_fired();
        return r;
      },
      py::arg("robot"), py::arg("gait"), py::arg("guess") = py::none(), py::arg("options") = py::none(),
      py::arg("jacobian") = py::none(),
      "steady_state(spatial_robot, gait, guess=None, options=None, jacobian=None, **fields): a "
      "SpatialSteadyResult (the quotient by heading and translation, docs/model.md 15.9).");

  m.def(
      "steady_state",
      [](const Robot& robot, const FourierGait& gait, py::object guess, py::object options, py::kwargs kw) {
        SteadyOptions so = with_kwargs(options_arg<SteadyOptions>(options).cast<SteadyOptions>(), kw, "steady_state");
        std::vector<double> g;
        if (!guess.is_none()) g = guess.cast<std::vector<double>>();
        CtrlC ctrlc;
        so.cancel = ctrlc.flag();
        SteadyResult r = interruptible(ctrlc, [&] { return steady_state(robot, gait, so, g.empty() ? nullptr : &g); });
        ctrlc.raise_if_fired();
        return r;
      },
      py::arg("robot"), py::arg("gait"), py::arg("guess") = py::none(), py::arg("options") = py::none(),
      "steady_state(robot, gait, guess=None, options=None, **fields): a SteadyResult; keyword arguments set "
      "SteadyOptions fields.");

  m.def(
      "sweep",
      [](const Robot& robot, const FourierGait& base, const Array& k_amp, const Array& psi, py::object options,
         py::object chain, py::object on_point, py::object stop, py::kwargs kw) {
        const SweepOptions o = with_kwargs(options_arg<SweepOptions>(options).cast<SweepOptions>(), kw, "sweep");
        if (k_amp.size() != psi.size()) throw std::invalid_argument("k_amp and psi need the same length");
        std::vector<SweepPoint> pts(k_amp.size());
        for (py::ssize_t i = 0; i < k_amp.size(); ++i) pts[i] = {k_amp.data()[i], psi.data()[i], -1};
        if (!chain.is_none()) {
          auto c = chain.cast<py::array_t<long, py::array::c_style | py::array::forcecast>>();
          if (c.size() != k_amp.size()) throw std::invalid_argument("chain needs one id per point");
          for (py::ssize_t i = 0; i < c.size(); ++i) pts[i].chain = c.data()[i];
        }
        StopFlag own_flag;
        StopFlag* halt = stop.is_none() ? &own_flag : stop.cast<StopFlag*>();
        // on_point(index, record) runs on the worker thread that finished the point,
        // holding the GIL; an exception there stops the sweep and is raised here.
        std::function<void(std::size_t, const SweepRecord&)> finished;
        std::exception_ptr failure;
        std::mutex failure_mutex;
        if (!on_point.is_none()) {
          finished = [&](std::size_t i, const SweepRecord& r) {
            py::gil_scoped_acquire gil;
            try {
              on_point(i, r);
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
          SigintRelay relay(ctrlc, &halt->flag);
          recs = sweep(robot, base, pts, o, finished, &halt->flag);
        }
        if (failure) std::rethrow_exception(failure);
        ctrlc.raise_if_fired();
        return recs;
      },
      py::arg("robot"), py::arg("base_gait"), py::arg("k_amp"), py::arg("psi"), py::arg("options") = py::none(),
      py::arg("chain") = py::none(), py::arg("on_point") = py::none(), py::arg("stop") = py::none(),
      "sweep(robot, base_gait, k_amp, psi, options=None, chain=None, on_point=None, stop=None, **fields): "
      "a list of SweepRecord; keyword arguments set SweepOptions fields.");

  m.def(
      "settle_time",
      &settle_time,
      py::arg("period_mean_speed"), py::arg("period"), py::arg("t0"), py::arg("reference_speed"),
      "Start of the first whole period from which every period's mean speed stays within\n"
      "max(1% of |reference_speed|, 1e-4 m/s) of reference_speed (the limit-cycle speed).");
}

}  // namespace robodolphin::bind
