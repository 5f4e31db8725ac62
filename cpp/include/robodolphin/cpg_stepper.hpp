// The control-step API of the CPG-driven chain (docs/model.md §17 (the CPG action)): advance the prescribed chain
// and its CPG (docs/model.md §18) by one control step dt with the CPG's drive held, for a
// reinforcement-learning environment whose action is the drive.
//
// The action is a = (rho, A, delta_1..delta_m) with rho the frequency ratio (f = rho f_0, f_0 the
// fitted gait's frequency, Hz), A the amplitude (1 = the fitted wave's) and delta the joint offsets
// in degrees: one common to every joint (m = 1) or one per joint (m = N - 1); each entry is clamped
// to the Box [low, high] (counted in StepInfo.clipped).  The state is the prescribed mode's
// y = (x, y, theta_1, u_1, u_2, u_3, the CPG's 5 (N - 1) states) and carries over from step to
// step (with the fluke's branch and the integrator's step size), so a constant action is one
// continuous CPG run.  The step is control_step.hpp's Dormand-Prince loop with the stall switches
// located, and two quadratures ride with the state: int sum_k |tau_k theta_(k+1)'| dt and
// int sum_k tau_k theta_(k+1)' dt (J), tau the torques the prescribed motion takes.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "robodolphin/cpg.hpp"
#include "robodolphin/params.hpp"
#include "robodolphin/stepper.hpp"

namespace robodolphin {

struct CpgStepperOptions {
  double dt = 0.04;                  // control step, s, in (0, 10]
  double rtol = 1e-8, atol = 1e-10;  // each in (0, 1)
  double max_step = 0.025;           // s, in (0, 1]
  long max_steps = 100000;           // per control step, in [1, 1e7]
  double base_frequency = 1.0;       // f_0, Hz, in (0, 20]: the fitted gait's
  bool common_offset = true;         // one offset for all joints (else one per joint)
  // The action's Box (action_size() entries each): rho in (0, 10] with rho f_0 <= 20 Hz, A in
  // [0, 10], delta in [-90, 90] deg; low <= high entry by entry.
  std::vector<double> low, high;
  bool observe_alpha = false;        // observation(): the fluke's angle of attack after the body state
};

class CpgStepper {
 public:
  // cpg: the CPG (its shapes and constants; its own drive is replaced by each action's).  Throws
  // std::invalid_argument for a robot with actuators, a CPG of another joint count or a bad option.
  CpgStepper(const Robot& robot, std::shared_ptr<const Cpg> cpg, const CpgStepperOptions& options);
  ~CpgStepper();
  CpgStepper(CpgStepper&&) noexcept;
  CpgStepper& operator=(CpgStepper&&) = delete;
  CpgStepper(const CpgStepper&) = delete;

  int joints() const;
  int state_size() const;   // 6 + 5 (N - 1)
  int action_size() const;  // 2 + (1 or N - 1)
  // 2N + 2 (+ 1 with alpha) + 3 (N - 1): the body state as the torque env's, then cos and sin of
  // each oscillator's phase and its amplitude r_i.
  int observation_size() const;
  const CpgStepperOptions& options() const;

  // The state (state_size() finite entries) and t = 0; the held drive reset to the CPG's own.
  void reset(const double* y);
  // One control step of options().dt with the action (action_size() entries) clamped to the Box.
  // Does not throw for a failed integration or a non-finite action: StepInfo.ok is false, the state stays.
  StepInfo step(const double* action);
  // The observation at the state (observation_size() entries).
  void observation(double* out);

  const std::vector<double>& state() const;
  double time() const;
  double alpha();  // the fluke's angle of attack at the state, rad
  const Cpg& drive_cpg() const;  // the CPG under the drive last held

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// B CPG environments of one robot and options, stepped in one call on threads (the numbers do not
// depend on the thread count).
class CpgStepperBatch {
 public:
  CpgStepperBatch(const Robot& robot, std::shared_ptr<const Cpg> cpg, const CpgStepperOptions& options, int lanes);
  int lanes() const { return static_cast<int>(lanes_.size()); }
  CpgStepper& lane(int i) { return lanes_.at(i); }
  // actions: lanes x action_size (row-major); obs: lanes x observation_size, filled after the step.
  void step(const double* actions, std::vector<StepInfo>& info, double* obs, int threads);

 private:
  std::vector<CpgStepper> lanes_;
};

}  // namespace robodolphin
