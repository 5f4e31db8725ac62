// Heading control of a spatial chain (docs/model.md §19.4): one call runs the loop in C++.
#include "robodolphin/heading.hpp"
#include "robodolphin/simulate.hpp"

#include "bind.hpp"

namespace robodolphin::bind {

void bind_heading(py::module_& m) {
  m.def(
      "run_heading_loop",
      [](const SpatialRobot& robot, const FourierGait& gait, int yaw_joint, double kp, double ki, double b_min,
         double b_max, double b0, double kd, double before, double after, double t_step, double control_dt, double duration,
         std::vector<double> y0, double rtol, double atol, const std::string& integrator) {
        HeadingController c(PiGains{kp, ki, b_min, b_max}, kd, b0);
        HeadingLoopOptions o;
        o.control_dt = control_dt;
        o.duration = duration;
        o.rtol = rtol;
        o.atol = atol;
        o.integrator = integrator;
        o.y0 = std::move(y0);
        const SetpointStep sp{before, after, t_step};
        HeadingLoopResult r;
        {
          py::gil_scoped_release release;
          r = run_heading_loop(robot, gait, yaw_joint, c, sp, o);
        }
        const py::ssize_t S = static_cast<py::ssize_t>(r.t.size());
        py::dict d;
        d["t"] = to_array(r.t, {S});
        d["setpoint"] = to_array(r.setpoint, {S});
        d["heading"] = to_array(r.heading, {S});
        d["error"] = to_array(r.error, {S});
        d["command"] = to_array(r.command, {S});
        d["bias"] = to_array(r.bias, {S});
        d["com"] = to_array(r.com, {S, 3});
        d["head_heading"] = to_array(r.head_heading, {S});
        d["y_end"] = to_array(r.y_end, {static_cast<py::ssize_t>(r.y_end.size())});
        d["period"] = r.period;
        d["rhs_evals"] = r.rhs_evals;
        d["steps"] = r.steps;
        d["bias_peak"] = r.bias_peak;
        return d;
      },
      py::arg("robot"), py::arg("gait"), py::arg("yaw_joint"), py::arg("kp"), py::arg("ki"), py::arg("b_min"),
      py::arg("b_max"), py::arg("b0") = 0.0, py::arg("kd") = 0.0, py::arg("before") = 0.0, py::arg("after") = 0.0, py::arg("t_step") = 0.0,
      py::arg("control_dt") = 0.1, py::arg("duration") = 30.0, py::arg("y0") = std::vector<double>{},
      py::arg("rtol") = 1e-8, py::arg("atol") = 1e-10, py::arg("integrator") = "dopri5",
      "the heading loop (radians; kp in rad/rad, ki in 1/s, kd in s): a PI on the cycle-averaged heading of the mass "
      "centre's path commanding the yaw joint's bias, each command ramped (quintic) over one control step "
      "one step after it is decided, inside one run; returns the series at every control instant");
}

}  // namespace robodolphin::bind
