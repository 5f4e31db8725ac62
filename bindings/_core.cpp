// pybind11 module robodolphin._core: the compiled models, the robot and its loads, the dynamics
// and the simulator.  The Python package (robodolphin/) is the public face; this module is
// private and thin: the classes and calls are bound in bind_*.cpp, their defaults and checks
// are the C++ core's.  Long-running calls release the GIL.
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <string>

#include <Eigen/Core>
#include <sundials/sundials_config.h>

#include "robodolphin/simulate.hpp"

#include "bind.hpp"

namespace py = pybind11;
using namespace robodolphin;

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
  py::class_<bind::StopFlag>(m, "StopFlag")
      .def(py::init<>())
      .def("set", [](bind::StopFlag& f) { f.flag.store(true); })
      .def("clear", [](bind::StopFlag& f) { f.flag.store(false); })
      .def("is_set", [](const bind::StopFlag& f) { return f.flag.load(); });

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

  bind::bind_model(m);
  bind::bind_robot(m);
  bind::bind_spatial(m);
  bind::bind_actuators(m);
  bind::bind_cpg(m);
  bind::bind_heading(m);
  bind::bind_simulation(m);
  bind::bind_env(m);
}
