// Heading control of a spatial chain through a yaw joint's bias (docs/model.md §19.4), at a fixed
// control rate inside ONE continuous integration of the spatial model.
//
// Measurement: the cycle-averaged heading psi of the mass centre's path, the heading of the
// trailing one-period mean path's velocity: with c the chain's mass centre in N (y up),
//   dc = c(t) - c(t - T),   psi = atan2(-dc_z, dc_x)   (rad, + towards port, as the head's heading),
// unwrapped from instant to instant (docs/model.md §15.12 reads the centred mean path; this is the
// same path's heading T/2 later, the causal reading).  Before one period has passed, over the time
// since the start.  c(t - T) is interpolated linearly between samples kSub per control step.
//
// The law (HeadingController): e = wrap(psi_set - psi) in (-pi, pi], and
//   b = clamp(b0 - (kp e + ki I - kd psi'), b_min, b_max),   I' = e while b is not clamped
// (the PI of control.hpp, conditional integration, with a derivative on the measurement:
// psi' = (psi_k - psi_(k-1)) / dt, 0 at the first update).  A positive yaw bias bends the chain to
// starboard and turns the path to starboard, psi decreasing (rd.turn), so the law's sign is
// negative: a heading to port (e > 0) asks for a negative bias.  kp in rad of bias per rad of
// heading error, ki per second, kd in seconds.
//
// Actuation (BiasSchedule): the command b_k computed at the control instant t_k is ramped in over
// [t_k + dt, t_k + 2 dt] by the quintic smootherstep of robodolphin/ramp.hpp, from the previous
// command:  b(t) = b_(k-1) + (b_k - b_(k-1)) s((t - t_k - dt) / dt).  The prescribed yaw angle is
// C2 (s' = s'' = 0 at both ends).  The one-interval delay is what makes the loop one continuous
// integration: the one-step driver's steps are at most T/16 <= dt long and the command is decided
// when a step first passes t_k, so no stage of any step has used a bias that was not yet decided
// (a steady, causal computation delay of one control step, as on a sampled controller applying its
// command at the next tick).  With the gains 0 (and b0 = 0) the bias stays exactly 0 and the run
// is the open-loop run bit for bit.
#pragma once

#include <vector>

#include "robodolphin/control.hpp"
#include "robodolphin/gait.hpp"
#include "robodolphin/spatial_robot.hpp"

namespace robodolphin {

// A joint's bias as a chain of quintic ramps, one per control step (appended as the loop runs).
struct BiasSchedule {
  int joint = 0;          // 0-based, the yaw joint
  double interval = 0.0;  // dt, s: each ramp's duration
  double initial = 0.0;   // b0, rad: before the first ramp
  // Ramp i runs over [start[i], start[i] + interval] from `from[i]` to `to[i]` (rad); the starts
  // increase by `interval`, from[i] = to[i - 1].
  std::vector<double> start, from, to;

  void append(double t_start, double target);
  // The bias and its first two time derivatives at t (rad, rad/s, rad/s^2).
  void eval(double t, double& b, double& b_dot, double& b_ddot) const;
  // Whether the bias is exactly 0 at every time (no addition is made then).
  bool zero() const { return zero_ && initial == 0.0; }

 private:
  bool zero_ = true;
};

class HeadingController {
 public:
  // gains: kp (1), ki (1/s), u_min, u_max: the bias's limits (rad, within [-pi/3, pi/3]); kd (s);
  // b0 the bias about which the law acts (rad, within the limits).  Throws std::invalid_argument.
  HeadingController(PiGains gains, double kd, double b0);
  // The bias command (rad) from the heading error (rad, wrapped) and the measured heading's rate
  // (rad/s) over a control step dt (s).
  double update(double error, double rate, double dt);
  const PiGains& gains() const { return g_; }
  double kd() const { return kd_; }
  double b0() const { return b0_; }

 private:
  PiGains g_;
  double kd_, b0_, integral_ = 0.0;
};

struct HeadingLoopOptions {
  double control_dt = 0.1;  // s, in [T/16, 1] (T the gait period)
  double duration = 30.0;   // s, in (0, 1000]
  double rtol = 1e-8, atol = 1e-10;
  std::string integrator = "dopri5";  // a one-step method: dopri5 or dop853
  std::vector<double> y0;   // the head's state (13 entries); empty: at rest
};

// Every control instant (the start included); the samples kSub per control step in `sample_*`.
struct HeadingLoopResult {
  std::vector<double> t, setpoint, heading;  // s; rad (heading: measured, unwrapped)
  std::vector<double> error;                 // wrap(setpoint - heading), rad
  std::vector<double> command;               // b_k decided at t (rad; b0 at the start)
  std::vector<double> bias;                  // the yaw joint's scheduled bias at t (rad)
  std::vector<double> com;                   // steps x 3: the mass centre in N (m)
  std::vector<double> head_heading;          // the head's heading at t (rad, unwrapped)
  std::vector<double> y_end;
  double period = 0.0;
  long rhs_evals = 0, steps = 0;
  double bias_peak = 0.0;  // max |b(t)| over the run's samples (rad)
};

// Throws std::invalid_argument for bad options (named, with the range); SimulationError from the
// integration.  The setpoint is a heading (rad).
HeadingLoopResult run_heading_loop(const SpatialRobot& robot, const FourierGait& gait, int yaw_joint,
                                   HeadingController& controller, const SetpointStep& setpoint,
                                   const HeadingLoopOptions& options);

}  // namespace robodolphin
