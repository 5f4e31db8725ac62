// The control-step API of the torque-driven chain (docs/model.md §17): advance a robot's state
// (q, u) by one control step dt with its joint torques held constant over the step, for a
// reinforcement-learning environment or any controller sampled at a fixed rate.
//
// One TorqueStepper is one environment: its own Dynamics workspace, its state, the fluke's branch
// (frozen between located switching instants, Filippov sliding on a switching surface: the ODE of
// simulate(), cpp/src/system.hpp) and the integrator's step size, carried from step to step.  A
// control step is Dormand-Prince 5(4) (Boost.Odeint's stepper and error control) with the stall
// switches located on its dense output, exactly as the dopri5 driver does, and two quadratures
// carried with the state: the joints' absolute work  int sum_k |tau_k theta_(k+1)'| dt  and their net
// work  int sum_k tau_k theta_(k+1)' dt  (J), and the work of the optional joint stops and joint
// damping (joint_stops.hpp) apart from the actuators'.  A StepperBatch steps B environments in one call on
// std::threads, each lane on its own; the results do not depend on the thread count.
#pragma once

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "robodolphin/params.hpp"

namespace robodolphin {

// Every field is checked by TorqueStepper's constructor (std::invalid_argument naming it and its range).
struct StepperOptions {
  double dt = 0.04;                   // control step, s, in (0, 10]
  std::vector<double> torque_limit;   // per joint (N - 1 entries) or one for all, N m, each in (0, 1e4]
  double rtol = 1e-8, atol = 1e-10;   // the project's tolerances (sim.rtol, sim.atol), each in (0, 1)
  double max_step = 0.025;            // the integrator's largest step, s, in (0, 1]: well under a stall excursion
  long max_steps = 100000;            // integrator steps per control step, in [1, 1e7]
  // "dopri5" (the default: the above, stall switches located) or "rk4": classic RK4 in `substeps`
  // equal steps per control step with the fluke's hard switch at every stage (no location, no error
  // control: as accurate as its step, docs/model.md §17 gives the measured error).
  std::string integrator = "dopri5";
  int substeps = 16;                  // rk4's steps per control step, in [1, 100000]
  // Joint stops and viscous joint damping (cpp/src/joint_stops.hpp, docs/model.md §17 (joint stops)), added to
  // the held torques; all zero (the default here): none, the plain torque-driven chain.
  double joint_limit = M_PI;          // the stops' angle |theta_(k+1)|, rad, in (0, pi]
  double k_stop = 0.0;                // stop stiffness, N m/rad, in [0, 1e6]
  double c_stop = 0.0;                // stop damping, N m s/rad, in [0, 1e6]
  double c_joint = 0.0;               // viscous joint damping, N m s/rad, in [0, 1e6]
};

// What one control step did.
struct StepInfo {
  bool ok = true;               // false: the step failed (message); the state is the last good one
  std::string message;          // why it failed, with the time reached
  double abs_work = 0.0;        // int sum_k |tau_k omega_k| dt over the step, J (omega_k = theta_(k+1)')
  double net_work = 0.0;        // int sum_k tau_k omega_k dt over the step, J
  double stop_work = 0.0;       // int sum_k tau_stop,k omega_k dt over the step, J (the joint stops' work)
  double damping_work = 0.0;    // -int c_joint sum_k omega_k^2 dt over the step, J (<= 0)
  double dx = 0.0;              // x(t + dt) - x(t) of the head's O1, m
  int clipped = 0;              // joints whose requested torque was beyond the limit (then held at it)
  long steps = 0, rhs_evals = 0, events = 0;  // integrator steps, right-hand sides, located stall events
};

class TorqueStepper {
 public:
  // Throws std::invalid_argument for a robot with actuators (the stepper's torques are the
  // joints') or a bad option.
  TorqueStepper(const Robot& robot, const StepperOptions& options);
  ~TorqueStepper();
  TorqueStepper(TorqueStepper&&) noexcept;
  TorqueStepper& operator=(TorqueStepper&&) = delete;
  TorqueStepper(const TorqueStepper&) = delete;

  int joints() const;
  int state_size() const;  // 2 (N + 2): (q, u)
  const StepperOptions& options() const;

  // The state y = (q, u) (state_size() finite entries) and t = 0; the fluke's branch from the hard
  // switch there, the integrator's step size reset.
  void reset(const double* y);
  // One control step of options().dt with tau (joints() entries, N m) clamped to the limit.
  // Does not throw for a failed integration: StepInfo.ok is false and the state stays.
  StepInfo step(const double* tau);

  const std::vector<double>& state() const;
  double time() const;  // s since reset
  // The fluke's angle of attack at the state (rad), and its branch there (0 lift, 1 plate, 2 sliding).
  double alpha();
  int branch();
  // The swim environment's observation at the state (docs/envs.md): theta_1, the joint angles, the
  // head's velocity along and across its axis, phi_1', the joint rates (2N + 2 entries), and alpha
  // after them with with_alpha.
  int observation_size(bool with_alpha) const { return 2 * (joints() + 1) + 2 + int(with_alpha); }
  void observation(double* out, bool with_alpha);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// B environments of the same robot and options.
class StepperBatch {
 public:
  StepperBatch(const Robot& robot, const StepperOptions& options, int lanes);
  int lanes() const { return static_cast<int>(lanes_.size()); }
  TorqueStepper& lane(int i) { return lanes_.at(i); }
  // Every lane one step: tau is lanes x joints (row-major), info gets lanes entries.  threads in
  // [1, 256] (0: std::thread::hardware_concurrency), never more than the lanes; each lane runs
  // on one thread from start to end, so the numbers are the same for any count.
  void step(const double* tau, std::vector<StepInfo>& info, int threads);
  // The same, each lane's observation (lanes x observation_size(with_alpha)) left in obs after its step.
  void step(const double* tau, std::vector<StepInfo>& info, int threads, double* obs, bool with_alpha);

 private:
  std::vector<TorqueStepper> lanes_;
};

}  // namespace robodolphin
