// The control-step API (robodolphin/stepper.hpp, docs/model.md §17): one environment
// (TorqueStepper) and B of them stepped in one call (StepperBatch), for robodolphin.envs.
// Every step releases the GIL.
#include "robodolphin/cpg_stepper.hpp"
#include "robodolphin/stepper.hpp"

#include "bind.hpp"

namespace robodolphin::bind {
namespace {

// A batch's lane reset from Python (the lane checked, y of the lane's state size) and every lane's
// state as one (lanes, n) array: the torque and the CPG batches alike.
template <class Batch>
void reset_lane(Batch& b, int lane, const Array& y) {
  if (lane < 0 || lane >= b.lanes())
    throw std::invalid_argument("lane must be in [0, " + std::to_string(b.lanes() - 1) + "], got " +
                                std::to_string(lane));
  auto yv = vec(y, b.lane(lane).state_size(), "y");
  b.lane(lane).reset(yv.data());
}

template <class Batch>
py::array_t<double> lane_states(Batch& b) {
  const int B = b.lanes(), n = b.lane(0).state_size();
  py::array_t<double> a({B, n});
  double* out = a.mutable_data();
  for (int i = 0; i < B; ++i) std::copy_n(b.lane(i).state().data(), n, out + static_cast<std::size_t>(i) * n);
  return a;
}

StepperOptions options(double dt, const std::vector<double>& torque_limit, double rtol, double atol, double max_step,
                       long max_steps, const std::string& integrator, int substeps, double joint_limit,
                       double k_stop, double c_stop, double c_joint) {
  StepperOptions o;
  o.dt = dt;
  o.torque_limit = torque_limit;
  o.rtol = rtol;
  o.atol = atol;
  o.max_step = max_step;
  o.max_steps = max_steps;
  o.integrator = integrator;
  o.substeps = substeps;
  o.joint_limit = joint_limit;
  o.k_stop = k_stop;
  o.c_stop = c_stop;
  o.c_joint = c_joint;
  return o;
}

CpgStepperOptions cpg_options(double dt, double base_frequency, bool common_offset, const std::vector<double>& low,
                              const std::vector<double>& high, bool observe_alpha, double rtol, double atol,
                              double max_step, long max_steps) {
  CpgStepperOptions o;
  o.dt = dt;
  o.base_frequency = base_frequency;
  o.common_offset = common_offset;
  o.low = low;
  o.high = high;
  o.observe_alpha = observe_alpha;
  o.rtol = rtol;
  o.atol = atol;
  o.max_step = max_step;
  o.max_steps = max_steps;
  return o;
}

// A batch's StepInfo fields as (lanes,) arrays in a dict (and the messages as a list).
py::dict info_dict(const std::vector<StepInfo>& info) {
  const int B = static_cast<int>(info.size());
  py::array_t<double> abs_work(B), net_work(B), stop_work(B), damping_work(B), dx(B);
  py::array_t<int> clipped(B);
  py::array_t<bool> ok(B);
  py::list messages;
  for (int i = 0; i < B; ++i) {
    abs_work.mutable_data()[i] = info[i].abs_work;
    net_work.mutable_data()[i] = info[i].net_work;
    stop_work.mutable_data()[i] = info[i].stop_work;
    damping_work.mutable_data()[i] = info[i].damping_work;
    dx.mutable_data()[i] = info[i].dx;
    clipped.mutable_data()[i] = info[i].clipped;
    ok.mutable_data()[i] = info[i].ok;
    messages.append(info[i].message);
  }
  py::dict d;
  d["ok"] = ok;
  d["abs_work"] = abs_work;
  d["net_work"] = net_work;
  d["stop_work"] = stop_work;
  d["damping_work"] = damping_work;
  d["dx"] = dx;
  d["clipped"] = clipped;
  d["messages"] = messages;
  return d;
}

}  // namespace

void bind_env(py::module_& m) {
  py::class_<StepInfo>(m, "StepInfo")
      .def_readonly("ok", &StepInfo::ok)
      .def_readonly("message", &StepInfo::message)
      .def_readonly("abs_work", &StepInfo::abs_work, "int sum_k |tau_k omega_k| dt over the step, J")
      .def_readonly("net_work", &StepInfo::net_work, "int sum_k tau_k omega_k dt over the step, J")
      .def_readonly("stop_work", &StepInfo::stop_work, "the joint stops' work int sum_k tau_stop,k omega_k dt, J")
      .def_readonly("damping_work", &StepInfo::damping_work, "the joint damping's work -int c_joint sum omega^2 dt, J")
      .def_readonly("dx", &StepInfo::dx, "x(t + dt) - x(t) of the head's O1, m")
      .def_readonly("clipped", &StepInfo::clipped, "joints whose torque was held at the limit")
      .def_readonly("steps", &StepInfo::steps)
      .def_readonly("rhs_evals", &StepInfo::rhs_evals)
      .def_readonly("events", &StepInfo::events);

  py::class_<TorqueStepper>(m, "TorqueStepper",
                            "One control step of the torque-driven chain with its torques held (docs/model.md 17).")
      .def(py::init([](const Robot& robot, double dt, const std::vector<double>& torque_limit, double rtol, double atol,
                       double max_step, long max_steps, const std::string& integrator, int substeps, double joint_limit,
                       double k_stop, double c_stop, double c_joint) {
             return TorqueStepper(robot, options(dt, torque_limit, rtol, atol, max_step, max_steps, integrator, substeps,
                                                 joint_limit, k_stop, c_stop, c_joint));
           }),
           py::arg("robot"), py::arg("dt"), py::arg("torque_limit"), py::arg("rtol") = 1e-8, py::arg("atol") = 1e-10,
           py::arg("max_step") = 0.025, py::arg("max_steps") = 100000, py::arg("integrator") = "dopri5",
           py::arg("substeps") = 16, py::arg("joint_limit") = M_PI, py::arg("k_stop") = 0.0, py::arg("c_stop") = 0.0,
           py::arg("c_joint") = 0.0, py::keep_alive<1, 2>())
      .def_property_readonly("joints", &TorqueStepper::joints)
      .def_property_readonly("state_size", &TorqueStepper::state_size)
      .def_property_readonly("dt", [](const TorqueStepper& s) { return s.options().dt; })
      .def_property_readonly("time", &TorqueStepper::time, "s since reset")
      .def_property_readonly("branch", [](TorqueStepper& s) { return s.branch(); },
                             "the fluke's branch at the state: 0 lift, 1 plate, 2 sliding")
      .def_property_readonly("state",
                             [](const TorqueStepper& s) {
                               std::vector<double> y(s.state().begin(), s.state().begin() + s.state_size());
                               return to_array(y, {s.state_size()});
                             },
                             "(q, u), 2 (N + 2) entries")
      .def_property_readonly("x", [](const TorqueStepper& s) { return s.state()[0]; }, "the head's O1 x, m")
      .def("alpha", &TorqueStepper::alpha, "the fluke's angle of attack at the state, rad")
      .def("reset",
           [](TorqueStepper& s, const Array& y) {
             auto yv = vec(y, s.state_size(), "y");
             s.reset(yv.data());
           },
           py::arg("y"))
      .def("step",
           [](TorqueStepper& s, const Array& tau) {
             auto tv = vec(tau, s.joints(), "tau");
             py::gil_scoped_release release;
             return s.step(tv.data());
           },
           py::arg("tau"), "one control step with tau (N m) held; a failed step leaves the state (StepInfo.ok)")
      .def("observation",
           [](TorqueStepper& s, bool with_alpha) {
             py::array_t<double> o(s.observation_size(with_alpha));
             s.observation(o.mutable_data(), with_alpha);
             return o;
           },
           py::arg("with_alpha") = false, "the swim environment's observation at the state (docs/envs.md)")
      .def("step_observe",
           [](TorqueStepper& s, const Array& tau, bool with_alpha) {
             auto tv = vec(tau, s.joints(), "tau");
             py::array_t<double> o(s.observation_size(with_alpha));
             double* out = o.mutable_data();
             StepInfo info;
             {
               py::gil_scoped_release release;
               info = s.step(tv.data());
               s.observation(out, with_alpha);
             }
             return py::make_tuple(o, info);
           },
           py::arg("tau"), py::arg("with_alpha") = false,
           "step(tau) and the observation after it in one call: (observation, StepInfo)");

  py::class_<StepperBatch>(m, "StepperBatch", "B TorqueSteppers of one robot, stepped in one call on threads.")
      .def(py::init([](const Robot& robot, int lanes, double dt, const std::vector<double>& torque_limit, double rtol,
                       double atol, double max_step, long max_steps, const std::string& integrator, int substeps,
                       double joint_limit, double k_stop, double c_stop, double c_joint) {
             return std::make_unique<StepperBatch>(robot,
                                                   options(dt, torque_limit, rtol, atol, max_step, max_steps,
                                                           integrator, substeps, joint_limit, k_stop, c_stop, c_joint),
                                                   lanes);
           }),
           py::arg("robot"), py::arg("lanes"), py::arg("dt"), py::arg("torque_limit"), py::arg("rtol") = 1e-8,
           py::arg("atol") = 1e-10, py::arg("max_step") = 0.025, py::arg("max_steps") = 100000,
           py::arg("integrator") = "dopri5", py::arg("substeps") = 16, py::arg("joint_limit") = M_PI,
           py::arg("k_stop") = 0.0, py::arg("c_stop") = 0.0, py::arg("c_joint") = 0.0, py::keep_alive<1, 2>())
      .def_property_readonly("lanes", &StepperBatch::lanes)
      .def_property_readonly("joints", [](StepperBatch& b) { return b.lane(0).joints(); })
      .def_property_readonly("state_size", [](StepperBatch& b) { return b.lane(0).state_size(); })
      .def("reset", &reset_lane<StepperBatch>, py::arg("lane"), py::arg("y"))
      .def("states", &lane_states<StepperBatch>,
           "(lanes, 2 (N + 2)): each lane's (q, u)")
      .def("alpha",
           [](StepperBatch& b) {
             py::array_t<double> a(b.lanes());
             for (int i = 0; i < b.lanes(); ++i) a.mutable_data()[i] = b.lane(i).alpha();
             return a;
           },
           "(lanes,): each lane's fluke angle of attack, rad")
      .def("step",
           [](StepperBatch& b, const Array& tau, int threads, py::object observe) {
             const int B = b.lanes(), J = b.lane(0).joints();
             if (tau.ndim() != 2 || tau.shape(0) != B || tau.shape(1) != J)
               throw std::invalid_argument("tau must be (" + std::to_string(B) + ", " + std::to_string(J) +
                                           ") (lanes, joints), N m");
             std::vector<double> tv(tau.data(), tau.data() + tau.size());
             std::vector<StepInfo> info;
             if (observe.is_none()) {
               {
                 py::gil_scoped_release release;
                 b.step(tv.data(), info, threads);
               }
               return info_dict(info);
             }
             const bool with_alpha = observe.cast<bool>();
             const int O = b.lane(0).observation_size(with_alpha);
             py::array_t<double> obs({B, O});
             double* o = obs.mutable_data();
             {
               py::gil_scoped_release release;
               b.step(tv.data(), info, threads, o, with_alpha);
             }
             py::dict d = info_dict(info);
             d["obs"] = obs;
             return d;
           },
           py::arg("tau"), py::arg("threads") = 1, py::arg("observe") = py::none(),
           "observe: None, or whether the observations (key obs, (lanes, 2N + 2 (+ 1))) carry alpha; "
           "every lane one control step (tau (lanes, joints), N m; non-finite torques fail that lane); a dict of "
           "(lanes,) arrays ok, abs_work (J), net_work (J), stop_work (J), damping_work (J), dx (m), clipped, and messages");

  py::class_<CpgStepper>(m, "CpgStepper",
                         "One control step of the CPG-driven chain with the drive held (docs/model.md 17, the CPG action).")
      .def(py::init([](const Robot& robot, const std::shared_ptr<Cpg>& cpg, double dt, double base_frequency,
                       bool common_offset, const std::vector<double>& low, const std::vector<double>& high,
                       bool observe_alpha, double rtol, double atol, double max_step, long max_steps) {
             return CpgStepper(robot, cpg, cpg_options(dt, base_frequency, common_offset, low, high, observe_alpha,
                                                       rtol, atol, max_step, max_steps));
           }),
           py::arg("robot"), py::arg("cpg"), py::arg("dt"), py::arg("base_frequency"), py::arg("common_offset"),
           py::arg("low"), py::arg("high"), py::arg("observe_alpha") = false, py::arg("rtol") = 1e-8,
           py::arg("atol") = 1e-10, py::arg("max_step") = 0.025, py::arg("max_steps") = 100000,
           py::keep_alive<1, 2>())
      .def_property_readonly("joints", &CpgStepper::joints)
      .def_property_readonly("state_size", &CpgStepper::state_size)
      .def_property_readonly("action_size", &CpgStepper::action_size)
      .def_property_readonly("observation_size", &CpgStepper::observation_size)
      .def_property_readonly("time", &CpgStepper::time, "s since reset")
      .def_property_readonly("state",
                             [](const CpgStepper& s) {
                               std::vector<double> y(s.state().begin(), s.state().begin() + s.state_size());
                               return to_array(y, {s.state_size()});
                             },
                             "(x, y, theta_1, u_1, u_2, u_3, the CPG's states)")
      .def_property_readonly("frequency", [](const CpgStepper& s) { return s.drive_cpg().drive().frequency; },
                             "the drive held: f, Hz")
      .def_property_readonly("amplitude", [](const CpgStepper& s) { return s.drive_cpg().drive().amplitude; })
      .def_property_readonly("offset", [](const CpgStepper& s) { return s.drive_cpg().drive().offset; }, "rad")
      .def_property_readonly("x", [](const CpgStepper& s) { return s.state()[0]; }, "the head's O1 x, m")
      .def("alpha", &CpgStepper::alpha, "the fluke's angle of attack at the state, rad")
      .def("observation",
           [](CpgStepper& s) {
             py::array_t<double> o(s.observation_size());
             s.observation(o.mutable_data());
             return o;
           })
      .def("reset",
           [](CpgStepper& s, const Array& y) {
             auto yv = vec(y, s.state_size(), "y");
             s.reset(yv.data());
             py::array_t<double> o(s.observation_size());
             s.observation(o.mutable_data());
             return o;
           },
           py::arg("y"), "the state y and t = 0; returns the observation")
      .def("step",
           [](CpgStepper& s, const Array& action) {
             auto av = vec(action, s.action_size(), "action");
             py::array_t<double> o(s.observation_size());
             double* out = o.mutable_data();
             StepInfo info;
             {
               py::gil_scoped_release release;
               info = s.step(av.data());
               s.observation(out);
             }
             return py::make_tuple(o, info);
           },
           py::arg("action"), "one control step with the drive held; (observation, StepInfo)");

  py::class_<CpgStepperBatch>(m, "CpgStepperBatch", "B CpgSteppers of one robot, stepped in one call on threads.")
      .def(py::init([](const Robot& robot, const std::shared_ptr<Cpg>& cpg, int lanes, double dt,
                       double base_frequency, bool common_offset, const std::vector<double>& low,
                       const std::vector<double>& high, bool observe_alpha, double rtol, double atol, double max_step,
                       long max_steps) {
             return std::make_unique<CpgStepperBatch>(
                 robot, cpg,
                 cpg_options(dt, base_frequency, common_offset, low, high, observe_alpha, rtol, atol, max_step,
                             max_steps),
                 lanes);
           }),
           py::arg("robot"), py::arg("cpg"), py::arg("lanes"), py::arg("dt"), py::arg("base_frequency"),
           py::arg("common_offset"), py::arg("low"), py::arg("high"), py::arg("observe_alpha") = false,
           py::arg("rtol") = 1e-8, py::arg("atol") = 1e-10, py::arg("max_step") = 0.025,
           py::arg("max_steps") = 100000, py::keep_alive<1, 2>())
      .def_property_readonly("lanes", &CpgStepperBatch::lanes)
      .def_property_readonly("state_size", [](CpgStepperBatch& b) { return b.lane(0).state_size(); })
      .def("reset", &reset_lane<CpgStepperBatch>, py::arg("lane"), py::arg("y"))
      .def("states", &lane_states<CpgStepperBatch>)
      .def("observations",
           [](CpgStepperBatch& b) {
             const int B = b.lanes(), O = b.lane(0).observation_size();
             py::array_t<double> a({B, O});
             for (int i = 0; i < B; ++i) b.lane(i).observation(a.mutable_data() + static_cast<std::size_t>(i) * O);
             return a;
           })
      .def("step",
           [](CpgStepperBatch& b, const Array& actions, int threads) {
             const int B = b.lanes(), A = b.lane(0).action_size(), O = b.lane(0).observation_size();
             if (actions.ndim() != 2 || actions.shape(0) != B || actions.shape(1) != A)
               throw std::invalid_argument("actions must be (" + std::to_string(B) + ", " + std::to_string(A) +
                                           ") (lanes, action entries)");
             std::vector<double> av(actions.data(), actions.data() + actions.size());
             std::vector<StepInfo> info;
             py::array_t<double> obs({B, O});
             double* o = obs.mutable_data();
             {
               py::gil_scoped_release release;
               b.step(av.data(), info, o, threads);
             }
             py::dict d = info_dict(info);
             d["obs"] = obs;
             return d;
           },
           py::arg("actions"), py::arg("threads") = 1,
           "every lane one control step; a dict of (lanes,) arrays as StepperBatch.step's and obs (lanes, observation)");
}

}  // namespace robodolphin::bind
