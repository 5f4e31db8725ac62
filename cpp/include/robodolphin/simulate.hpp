// Time integration of the chain (docs/model.md §6): the options, the result and simulate().
// The integrators are registered in cpp/src/integrators.cpp (robodolphin/integrator.hpp); they
// share one ODE, the fluke branch frozen between located switching instants with Filippov
// sliding on a switching surface (cpp/src/system.hpp):
//   dopri5: the default; Dormand-Prince 5(4) (Boost.Odeint's stepper and its dense output),
//     the crossings located on the dense output (Brent's method on the interpolant) and each
//     step ended at its crossing; a one-step method restarts for free.
//   dop853: Hairer's 8(5,3) pair with its 7th-order dense output, in the same driver.
//   cvode: SUNDIALS CVODE (Adams), crossings by its root finding and a re-initialization at
//     each; the reference.
//   arkode: the Dopri5 tableau through SUNDIALS ARKODE's ERKStep: measured, not a default.
//   rk4: fixed-step RK4 of the hard switch (no location), the check.
#pragma once

#include <atomic>
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "robodolphin/actuator.hpp"
#include "robodolphin/dynamics.hpp"
#include "robodolphin/ramp.hpp"
#include "robodolphin/spatial_robot.hpp"

namespace robodolphin {

struct BiasSchedule;  // robodolphin/heading.hpp

class SimulationError : public std::runtime_error {
 public:
  SimulationError(const std::string& what, double t_reached)
      : std::runtime_error(what), t_reached(t_reached) {}
  double t_reached;
};

// Prescribed joint angles (the gait), joint torques from a TorqueTable, or joint torques from the
// robot's actuators tracking the gait (docs/model.md §16).
enum class Mode { Prescribed, TorqueDriven, Tracking };

// Joint torques as a table for the torque-driven mode: linear interpolation
// between knots, held constant outside.  values: times.size() x (N-1).
struct TorqueTable {
  std::vector<double> times;
  std::vector<double> values;
  int joints = 0;
  void eval(double t, double* tau) const;
  void validate(int expected_joints) const;
};

// The defaults here are the defaults everywhere (the bindings add none); check_options() and
// simulate() check every field.
struct SimOptions {
  double periods = 60.0;            // duration in gait periods, > 0
  int samples_per_period = 50;      // used when sample_times is empty
  std::vector<double> sample_times; // explicit output times (increasing, >= t0)
  double t0 = 0.0;
  // Initial state; empty means "at rest" (docs/model.md §8): x = y = theta_1 = 0,
  // u_1 = u_2 = u_3 = 0 and the joints at the gait's theta(0), theta'(0).
  // Prescribed: (x, y, theta_1, u_1, u_2, u_3); torque-driven: (q, u); tracking: (q, u, the
  // actuators' states), or that and the kTrackingEnergies quadratures (which otherwise start at 0).
  std::vector<double> y0;
  std::string integrator = "dopri5";  // a registered name (robodolphin/integrator.hpp)
  double rtol = 1e-8, atol = 1e-10;
  bool adams = true;                // false: BDF with Newton and a dense solver
  long max_steps_per_output = 200000;
  int rk4_steps_per_period = 4000;  // a multiple of samples_per_period
  bool locate_stall = true;         // locate the stall switches (docs/model.md §6); false: the hard switch unlocated
  bool record = true;               // false: keep only the last period's samples (summary)
  // An integrator with dense output: the last period's figures (torque amplitudes,
  // peak |alpha|, mean power) from the interpolant (extrema located on it, the
  // power by Simpson's rule per step) instead of from the recorded samples.
  bool dense_figures = true;
  // Checked every 256 steps by the one-step methods and RK4 (and at every SUNDIALS output
  // or event): when it reads true the run throws SimulationError("interrupted at t = ...").
  const std::atomic<bool>* cancel = nullptr;
  // A maneuver (spatial chains, prescribed mode; robodolphin/ramp.hpp): inactive (empty) by default.
  InputRamp ramp;
  // The heading loop's hooks (robodolphin/heading.hpp; spatial chains, prescribed mode, one-step
  // integrators): a joint's bias schedule added to the gait's angles (nullptr: none), and a function
  // called at every sample with (t, y) there, before the integration goes on (empty: none).
  const BiasSchedule* schedule = nullptr;
  std::function<void(double, const double*)> observer;
};

// A spatial chain's run (dim = 3) has its own shapes: q S x (N+6), u and udot S x (N+5),
// positions S x points x 3, link_force and link_moment S x N x 3 (in N, the force at H_i and the
// moment about it), rotation S x N x 9, and the spatial summary below.
struct SimResult {
  int links = 0, samples = 0, points = 0;        // points: named points of the model
  int dim = 2;                                   // 2: the planar chain, 3: a spatial chain
  std::vector<double> t;                         // S
  std::vector<double> q, u, udot;                // S x (N+2)
  std::vector<double> tau;                       // S x (N-1)
  std::vector<double> positions;                 // S x points x 2
  std::vector<double> link_force;                // S x N x 2 (R_i at H_i)
  std::vector<double> link_moment;               // S x N (T_i)
  std::vector<double> rotation;                  // spatial: S x N x 9, each link's A_i in N (row-major)
  std::vector<double> alpha;                     // S
  std::vector<int> branch;                       // S: fluke branch 0 lift, 1 plate, 2 sliding
  std::vector<double> power, kinetic_energy, load_power, drag_power;  // S
  // Tracking runs (docs/model.md §16), per sample (empty otherwise): the gait's reference angles,
  // the motors' currents (A) and voltages (V) (NaN without a motor), the limit flags (bit 0: torque
  // or voltage limit, bit 1: speed command clamped), the electrical power, copper loss and friction
  // and gear loss (W, summed over the joints) and the kTrackingEnergies quadratures (J, from t0).
  std::vector<double> theta_ref, current, voltage;  // S x (N-1)
  std::vector<int> at_limit;                        // S x (N-1)
  std::vector<double> electrical_power, copper_loss, friction_loss;  // S
  std::vector<double> energy;                       // S x kTrackingEnergies
  TrackingFigures tracking;                         // the last period's
  // Summary.
  double period = 0.0, duration = 0.0;
  double mean_speed = 0.0;                       // (x(T_end) - x(t0)) / duration
  std::vector<double> period_mean_speed;         // per whole period
  std::vector<double> torque_amplitude;          // half peak-to-peak over the last period
  double mean_power = 0.0;                       // over the last period, W
  double peak_alpha = 0.0;                       // max |alpha| over the last period, rad
  // Over the last period (docs/model.md §8): the joint power's positive and absolute parts joint
  // by joint, W; the trailing tip J_N's peak-to-peak y, m; the fluke force's mean x component, N.
  double mean_positive_power = 0.0, mean_absolute_power = 0.0, tip_excursion = 0.0, fluke_thrust = 0.0;
  double settle_time = 0.0;                      // against the last period's speed (settle_time())
  std::vector<double> y_end;                     // final integrator state
  long rhs_evals = 0, steps = 0, stall_switches = 0;
  long grazes_found = 0;  // one-step methods: crossing pairs inside one step, found by the graze check
  // Each located stall event (first 100000): time and the branch after it (0 lift, 1 plate,
  // 2 sliding).
  std::vector<double> switch_times;
  std::vector<int> switch_regimes;
  double wall_time = 0.0;
  // The spatial summary (docs/model.md §15.8; NaN or empty for the planar chain).
  std::vector<double> track_start, track_end;    // O1 in N at the start and the end, m
  double heading_change = std::numeric_limits<double>::quiet_NaN();  // the head's, start to end (unwrapped), rad
  double path_heading = std::numeric_limits<double>::quiet_NaN();    // of O1's horizontal move, last period, rad
  double path_pitch = std::numeric_limits<double>::quiet_NaN();      // climb angle of that move, rad
  double head_pitch = std::numeric_limits<double>::quiet_NaN();      // the head's pitch at the end, rad
  double head_roll = std::numeric_limits<double>::quiet_NaN();       // the head's roll at the end, rad
  std::vector<double> period_heading_change;     // per whole period, rad
  std::vector<double> period_depth_change;       // per whole period, m (+: deeper, -y)
  // The fluke force's mean over the last period, in N (3 entries), N, from the dense output (empty
  // without it); with mean_positive_power and mean_absolute_power filled from it.  The spatial steady
  // solve's thrust is its component along the cycle's mean velocity (docs/model.md §15.9).
  std::vector<double> fluke_force_mean;
  // A spatial chain's samples (empty for the planar chain): the switched load's (the fluke's) force
  // in N at each sample, S x 3, N (its recorded link_force adds every load on the fluke's link).
  std::vector<double> fluke_force;
};

// The checks of the options alone (no robot or gait needed): throws std::invalid_argument
// naming the field and its range.  simulate() runs them and the rest.
void check_options(const SimOptions& options);

// Prescribed mode without torques; torque-driven with them (the gait then only sets the
// initial joint state).
SimResult simulate(const Robot& robot, const FourierGait& gait, const SimOptions& options,
                   const TorqueTable* torques = nullptr);
// A spatial chain (spatial_simulate.cpp): prescribed y = (r, q, v, w), 13 entries; torque-driven
// y = (q, u) of the spatial model.  The rest state: r = 0, q = (1, 0, 0, 0), v = w = 0, the joints
// at the gait's theta(0), theta'(0).
SimResult simulate(const SpatialRobot& robot, const FourierGait& gait, const SimOptions& options,
                   const TorqueTable* torques = nullptr);

// Settle time: t0 + k T for the first whole period k from which every period's
// mean speed stays within max(1% of |reference|, 1e-4 m/s) of reference (the
// limit-cycle speed, or the run's last period when that is not known).
double settle_time(const std::vector<double>& period_mean_speed, double period, double t0, double reference);

}  // namespace robodolphin
