// Feedback controllers on a CPG gait (docs/model.md §19), called at a fixed control rate.
//
// The loop (run_closed_loop, cpp/src/control/closed_loop.cpp): from the chain's state at t_k the
// core integrates one control step dt with the CPG's drive held, measures, and the controller
// sets the drive for the next step.  Every measurement is cycle-averaged over the last CPG period
// T = 1/f (before one period has passed, over the time since the start):
//   speed U = |r(t) - r(t - T)| / T (m/s), r = O1's position, and the path pitch gamma =
//   atan2(dy, dx) of that displacement (rad, + climbing);
//   depth = the mean of -y_O1 over the period (m, + down), head pitch = the mean of theta_1 (rad,
//   + nose up), each from the integral of its samples (8 per control step, trapezoidal).
// y is vertically up: the planar chain swims in the vertical plane (docs/model.md §1).  Averaging
// over a whole beat removes the within-cycle surge and heave exactly on a periodic motion, which
// a low-pass filter only attenuates; it delays the measurement by about T/2.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "robodolphin/cpg.hpp"
#include "robodolphin/params.hpp"

namespace robodolphin {

// What a controller reads at a control instant.
struct ControlMeasurement {
  double t = 0.0;            // s
  double speed = 0.0;        // cycle-averaged U, m/s
  double path_pitch = 0.0;   // cycle-averaged gamma, rad
  double depth = 0.0;        // cycle-averaged -y of O1, m
  double head_pitch = 0.0;   // cycle-averaged theta_1, rad
};

// A PI law u = u0 + kp e + ki I, I' = e while u stays inside [u_min, u_max] (conditional
// integration: the integral holds while the output is clamped, so it does not wind up).
struct PiGains {
  double kp = 0.0, ki = 0.0;   // the output's unit per the error's unit (ki: per second)
  double u_min = 0.0, u_max = 0.0;
};

class Controller {
 public:
  virtual ~Controller() = default;
  virtual const char* name() const = 0;
  // The setpoint's unit, the measured quantity of the measurement.
  virtual const char* unit() const = 0;
  virtual double measured(const ControlMeasurement& m) const = 0;
  // The drive for the next step from the measurement, the setpoint and the current drive; dt: s.
  virtual CpgDrive update(const ControlMeasurement& m, double setpoint, const CpgDrive& current, double dt) = 0;
};

// Speed control (m/s) through the CPG's frequency (Hz) or amplitude (1): a PI on the
// cycle-averaged speed, the output about the drive it started with.
class SpeedController : public Controller {
 public:
  enum class Actuate { Frequency, Amplitude };
  // Throws std::invalid_argument naming a bad gain or limit.
  SpeedController(Actuate actuate, PiGains gains, const CpgDrive& start);
  const char* name() const override { return actuate_ == Actuate::Frequency ? "speed-frequency" : "speed-amplitude"; }
  const char* unit() const override { return "m/s"; }
  double measured(const ControlMeasurement& m) const override { return m.speed; }
  CpgDrive update(const ControlMeasurement& m, double setpoint, const CpgDrive& current, double dt) override;

 private:
  Actuate actuate_;
  PiGains g_;
  double u0_, integral_ = 0.0;
};

// Depth (m) or head pitch (rad) control through the joints' offset.  A common offset delta on
// every joint (weights per joint, default all 1) bends the chain: the tail up for delta > 0, which
// pitches the head down and, for a while, turns the path up.  The path's climb then washes out
// (the buoyancy moment restores the body's attitude: docs/model.md §19.2), so the depth moves by
// a finite amount per offset (a lag, which a PI holds) and the path pitch has no steady gain (a
// PI cannot hold it: not offered).  Both plants have a negative gain (delta > 0: shallower, head
// down), so the law is delta = -(kp e + ki I), e = setpoint - measured.
class OffsetController : public Controller {
 public:
  enum class Measure { Depth, HeadPitch };
  OffsetController(Measure measure, PiGains gains, std::vector<double> weights);
  const char* name() const override { return measure_ == Measure::Depth ? "depth" : "head-pitch"; }
  const char* unit() const override { return measure_ == Measure::Depth ? "m" : "rad"; }
  double measured(const ControlMeasurement& m) const override {
    return measure_ == Measure::Depth ? m.depth : m.head_pitch;
  }
  CpgDrive update(const ControlMeasurement& m, double setpoint, const CpgDrive& current, double dt) override;

 private:
  Measure measure_;
  PiGains g_;  // on delta (rad); u_min, u_max: delta's limits
  std::vector<double> w_;
  double integral_ = 0.0;
};

// A step of the setpoint: `before` until t_step, `after` from then (units of the controller).
struct SetpointStep {
  double before = 0.0, after = 0.0, t_step = 0.0;
  double at(double t) const { return t < t_step ? before : after; }
};

struct ClosedLoopOptions {
  double control_dt = 0.05;   // s, in [1e-3, 1]; at most a quarter of the CPG period
  double duration = 20.0;     // s, in (0, 1000]
  double rtol = 1e-8, atol = 1e-10;
  std::string integrator = "dopri5";
};

// Every control instant (the start included).
struct ClosedLoopResult {
  std::vector<double> t, setpoint, measured;  // s; the controller's unit
  std::vector<double> speed, path_pitch;      // m/s, rad (cycle-averaged)
  std::vector<double> depth, head_pitch;      // m, rad (cycle-averaged)
  std::vector<double> x, y, theta1;           // O1 (m) and the head's angle (rad)
  std::vector<double> frequency, amplitude;   // the drive held over the step that starts here, Hz, 1
  std::vector<double> offset;                 // steps x joints, rad
  std::vector<double> y_end;                  // the state at the end (chain's and the CPG's)
  long rhs_evals = 0;
};

// Throws std::invalid_argument for bad options; SimulationError from the integration.
ClosedLoopResult run_closed_loop(const Robot& robot, std::shared_ptr<const Cpg> cpg, Controller& controller,
                                 const SetpointStep& setpoint, const ClosedLoopOptions& options);

// The step response's figures (docs/model.md §19.3) from the measured series after t_step:
//   rise_time: from 10 % to 90 % of the step (s; NaN if never reached),
//   overshoot: the largest excursion beyond `after`, % of |after - before| (>= 0),
//   settling_time: from t_step to the first instant from which every measured value to the end is
//     within band (a fraction of the step) of `after` (s; NaN if there is none),
//   steady_error: after - the mean measured over the last `window` s (the controller's unit).
struct StepFigures {
  double rise_time, overshoot, settling_time, steady_error, band;
  bool settled;
};
StepFigures step_figures(const std::vector<double>& t, const std::vector<double>& measured, const SetpointStep& s,
                         double band = 0.05, double window = 2.0);

}  // namespace robodolphin
