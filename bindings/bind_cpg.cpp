// The CPG gait generator (docs/model.md §18): its drive, its states and outputs, and the gait it
// generates.
#include "robodolphin/control.hpp"
#include "robodolphin/cpg.hpp"
#include "robodolphin/simulate.hpp"
#include "robodolphin/gait.hpp"

#include "bind.hpp"

namespace robodolphin::bind {

namespace {

std::shared_ptr<Cpg> mutable_ptr(std::shared_ptr<const Cpg> c) { return std::const_pointer_cast<Cpg>(std::move(c)); }

std::vector<double> state_of(const Cpg& c, const Array& s) { return vec(s, c.states(), "cpg state"); }

}  // namespace

void bind_cpg(py::module_& m) {
  py::class_<Cpg, std::shared_ptr<Cpg>>(m, "Cpg",
                                        "Coupled phase oscillators with amplitude and offset dynamics driving the "
                                        "joints' fitted shapes (docs/model.md §18)")
      .def(py::init([](const FourierGait& shape, double frequency, double amplitude, std::vector<double> offset,
                       double coupling, double amplitude_rate, double offset_rate, const std::string& start) {
             CpgDrive d{frequency, amplitude, std::move(offset)};
             CpgParams p{coupling, amplitude_rate, offset_rate};
             return std::make_shared<Cpg>(shape, p, d, cpg_start_from_name(start));
           }),
           py::arg("shape"), py::arg("frequency"), py::arg("amplitude") = 1.0,
           py::arg("offset") = std::vector<double>{}, py::arg("coupling") = CpgParams{}.coupling,
           py::arg("amplitude_rate") = CpgParams{}.amplitude_rate, py::arg("offset_rate") = CpgParams{}.offset_rate,
           py::arg("start") = "rest",
           "shape: the fitted gait; frequency f (Hz), amplitude A (1 = the fit's), offset delta (rad per joint), "
           "coupling w (rad/s), amplitude_rate a and offset_rate b (1/s), start \"rest\" or \"locked\"")
      .def("with_drive",
           [](const Cpg& c, py::object frequency, py::object amplitude, py::object offset) {
             CpgDrive d = c.drive();
             if (!frequency.is_none()) d.frequency = frequency.cast<double>();
             if (!amplitude.is_none()) d.amplitude = amplitude.cast<double>();
             if (!offset.is_none()) d.offset = offset.cast<std::vector<double>>();
             return mutable_ptr(c.with_drive(d));
           },
           py::arg("frequency") = py::none(), py::arg("amplitude") = py::none(), py::arg("offset") = py::none(),
           "the same CPG under another drive (the arguments left out kept)")
      .def("with_start", [](const Cpg& c, const std::string& s) { return mutable_ptr(c.with_start(cpg_start_from_name(s))); },
           py::arg("start"))
      .def_property_readonly("joints", &Cpg::joints)
      .def_property_readonly("states", &Cpg::states)
      .def_property_readonly("frequency", [](const Cpg& c) { return c.drive().frequency; })
      .def_property_readonly("amplitude", [](const Cpg& c) { return c.drive().amplitude; })
      .def_property_readonly("offset", [](const Cpg& c) { return c.drive().offset; })
      .def_property_readonly("coupling", [](const Cpg& c) { return c.params().coupling; })
      .def_property_readonly("amplitude_rate", [](const Cpg& c) { return c.params().amplitude_rate; })
      .def_property_readonly("offset_rate", [](const Cpg& c) { return c.params().offset_rate; })
      .def_property_readonly("start", [](const Cpg& c) { return std::string(cpg_start_name(c.start())); })
      .def_property_readonly("phase", &Cpg::phase, "phi_i, rad")
      .def_property_readonly("mean", &Cpg::mean, "the fit's joint means c0_i, rad")
      .def("rates",
           [](const Cpg& c, const Array& s) {
             const auto x = state_of(c, s);
             std::vector<double> d(c.states());
             c.rates(x.data(), d.data());
             return to_array(d, {c.states()});
           },
           py::arg("s"))
      .def("output",
           [](const Cpg& c, const Array& s) {
             const auto x = state_of(c, s);
             const int J = c.joints();
             std::vector<double> q(J), qd(J), qdd(J);
             c.output(x.data(), q.data(), qd.data(), qdd.data());
             return py::make_tuple(to_array(q, {J}), to_array(qd, {J}), to_array(qdd, {J}));
           },
           py::arg("s"), "(q, q', q'') of the joints at the state s (rad, rad/s, rad/s^2)")
      .def("start_state",
           [](const Cpg& c, double t) {
             std::vector<double> s(c.states());
             c.start_state(t, s.data());
             return to_array(s, {c.states()});
           },
           py::arg("t") = 0.0)
      .def("locked_state",
           [](const Cpg& c, double t) {
             std::vector<double> s(c.states());
             c.locked_state(t, s.data());
             return to_array(s, {c.states()});
           },
           py::arg("t") = 0.0)
      .def("gait", [](const std::shared_ptr<Cpg>& c) { return FourierGait::from_cpg(c); },
           "the gait it generates: the prescribed and tracking modes integrate its states");

  m.def("make_cpg", [](const FourierGait& shape, const ParamSet& params) { return mutable_ptr(make_cpg(shape, params)); },
        py::arg("shape"), py::arg("params"),
        "the CPG of the gait.cpg_* keys on the shapes of `shape` (docs/model.md §18)");

  // The feedback loop (docs/model.md §19): one call runs the whole closed loop in C++.
  m.def(
      "run_closed_loop",
      [](const Robot& robot, const std::shared_ptr<Cpg>& cpg, const std::string& loop, double kp, double ki,
         double u_min, double u_max, double before, double after, double t_step, double control_dt, double duration,
         double rtol, double atol, const std::string& integrator, std::vector<double> weights) {
        PiGains g{kp, ki, u_min, u_max};
        std::unique_ptr<Controller> c;
        if (loop == "speed-frequency")
          c = std::make_unique<SpeedController>(SpeedController::Actuate::Frequency, g, cpg->drive());
        else if (loop == "speed-amplitude")
          c = std::make_unique<SpeedController>(SpeedController::Actuate::Amplitude, g, cpg->drive());
        else if (loop == "depth")
          c = std::make_unique<OffsetController>(OffsetController::Measure::Depth, g, weights);
        else if (loop == "head-pitch")
          c = std::make_unique<OffsetController>(OffsetController::Measure::HeadPitch, g, weights);
        else
          throw std::invalid_argument("loop must be \"speed-frequency\", \"speed-amplitude\", \"depth\" or "
                                      "\"head-pitch\", got \"" + loop + "\"");
        ClosedLoopOptions o;
        o.control_dt = control_dt;
        o.duration = duration;
        o.rtol = rtol;
        o.atol = atol;
        o.integrator = integrator;
        const SetpointStep sp{before, after, t_step};
        ClosedLoopResult r;
        {
          py::gil_scoped_release release;
          r = run_closed_loop(robot, cpg, *c, sp, o);
        }
        const py::ssize_t S = static_cast<py::ssize_t>(r.t.size());
        py::dict d;
        d["t"] = to_array(r.t, {S});
        d["setpoint"] = to_array(r.setpoint, {S});
        d["measured"] = to_array(r.measured, {S});
        d["speed"] = to_array(r.speed, {S});
        d["path_pitch"] = to_array(r.path_pitch, {S});
        d["depth"] = to_array(r.depth, {S});
        d["head_pitch"] = to_array(r.head_pitch, {S});
        d["x"] = to_array(r.x, {S});
        d["y"] = to_array(r.y, {S});
        d["theta1"] = to_array(r.theta1, {S});
        d["frequency"] = to_array(r.frequency, {S});
        d["amplitude"] = to_array(r.amplitude, {S});
        d["offset"] = to_array(r.offset, {S, static_cast<py::ssize_t>(cpg->joints())});
        d["y_end"] = to_array(r.y_end, {static_cast<py::ssize_t>(r.y_end.size())});
        d["rhs_evals"] = r.rhs_evals;
        d["unit"] = std::string(c->unit());
        return d;
      },
      py::arg("robot"), py::arg("cpg"), py::arg("loop"), py::arg("kp"), py::arg("ki"), py::arg("u_min"),
      py::arg("u_max"), py::arg("before"), py::arg("after"), py::arg("t_step"), py::arg("control_dt"),
      py::arg("duration"), py::arg("rtol") = 1e-8, py::arg("atol") = 1e-10, py::arg("integrator") = "dopri5",
      py::arg("weights") = std::vector<double>{});
  m.def(
      "step_figures",
      [](const Array& t, const Array& v, double before, double after, double t_step, double band, double window) {
        const std::vector<double> tt(t.data(), t.data() + t.size()), vv(v.data(), v.data() + v.size());
        const StepFigures f = step_figures(tt, vv, SetpointStep{before, after, t_step}, band, window);
        py::dict d;
        d["rise_time"] = f.rise_time;
        d["overshoot"] = f.overshoot;
        d["settling_time"] = f.settling_time;
        d["steady_error"] = f.steady_error;
        d["band"] = f.band;
        d["settled"] = f.settled;
        return d;
      },
      py::arg("t"), py::arg("measured"), py::arg("before"), py::arg("after"), py::arg("t_step"), py::arg("band") = 0.05,
      py::arg("window") = 2.0);
}

}  // namespace robodolphin::bind
