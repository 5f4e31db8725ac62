// Time integration of the chain.  Three integrators share one ODE (the fluke
// branch frozen between located stall crossings, Filippov sliding on a
// switching surface):
//   Dopri5: the default; Dormand-Prince 5(4) (Boost.Odeint's stepper and its
//     dense output) on a state sized at compile time, the stall crossings
//     located on the dense output (Brent's method on the interpolant) and
//     each step ended at its crossing; a one-step method restarts for free.
//   Cvode: SUNDIALS CVODE (Adams), crossings by its root finding and a
//     re-initialization at each; the reference.
//   Dop853: Hairer's 8(5,3) pair with its 7th-order dense output (tableau from
//     SciPy), in the same loop as Dopri5.
//   Arkode: the Dopri5 tableau through SUNDIALS ARKODE's ERKStep (N_Vectors,
//     its root finding, a re-initialization per crossing): measured, not a default.
//   Rk4: fixed-step RK4 of the hard switch (no location), the check.
#pragma once

#include <atomic>
#include <stdexcept>
#include <string>
#include <vector>

#include "robodolphin/dynamics.hpp"

namespace robodolphin {

class SimulationError : public std::runtime_error {
 public:
  SimulationError(const std::string& what, double t_reached)
      : std::runtime_error(what), t_reached(t_reached) {}
  double t_reached;
};

enum class Integrator { Cvode, Rk4, Dopri5, Dop853, Arkode };
// "dopri5", "dop853", "cvode", "arkode", "rk4"; throws std::invalid_argument naming the choices.
Integrator integrator_from_name(const std::string& name);
const char* integrator_name(Integrator integrator);
enum class Mode { Prescribed, TorqueDriven };

// Joint torques as a table for the torque-driven mode: linear interpolation
// between knots, held constant outside.  values: times.size() x (N-1).
struct TorqueTable {
  std::vector<double> times;
  std::vector<double> values;
  int joints = 0;
  void eval(double t, double* tau) const;
  void validate(int expected_joints) const;
};

struct SimOptions {
  Mode mode = Mode::Prescribed;
  double periods = 60.0;            // duration in gait periods, > 0
  int samples_per_period = 50;      // used when sample_times is empty
  std::vector<double> sample_times; // explicit output times (increasing, >= t0)
  double t0 = 0.0;
  // Initial state; empty means "at rest" (docs/model.md §8): x = y = theta_1 = 0,
  // u_1 = u_2 = u_3 = 0 and the joints at the gait's theta(0), theta'(0).
  // Prescribed: (x, y, theta_1, u_1, u_2, u_3); torque-driven: (q, u).
  std::vector<double> y0;
  Integrator integrator = Integrator::Dopri5;
  double rtol = 1e-8, atol = 1e-10;
  bool adams = true;                // false: BDF with Newton and a dense solver
  long max_steps_per_output = 200000;
  int rk4_steps_per_period = 4000;  // a multiple of samples_per_period
  bool locate_stall = true;         // locate the stall switches (docs/model.md §6); false: the hard switch unlocated
  bool record = true;               // false: keep only the last period's samples (summary)
  // Dopri5: the last period's figures (torque amplitudes, peak |alpha|, mean
  // power) from the dense output (extrema located on the interpolant, power by
  // Boole's rule per step) instead of from the recorded samples.
  bool dense_figures = true;
  // Checked every 256 steps by Dopri5 and RK4 (and at every CVODE output or
  // event): when it reads true the run throws SimulationError("interrupted at t = ...").
  const std::atomic<bool>* cancel = nullptr;
};

struct SimResult {
  int links = 0, samples = 0;
  std::vector<double> t;                         // S
  std::vector<double> q, u, udot;                // S x (N+2)
  std::vector<double> tau;                       // S x (N-1)
  std::vector<double> positions;                 // S x points x 2
  std::vector<double> link_force;                // S x N x 2 (R_i at H_i)
  std::vector<double> link_moment;               // S x N (T_i)
  std::vector<double> alpha;                     // S
  std::vector<int> stalled;                      // S: fluke branch 0 lift, 1 plate, 2 sliding
  std::vector<double> power, kinetic_energy, load_power, drag_power;  // S
  // Summary.
  double period = 0.0, duration = 0.0;
  double mean_speed = 0.0;                       // (x(T_end) - x(t0)) / duration
  std::vector<double> period_mean_speed;         // per whole period
  std::vector<double> torque_amplitude;          // half peak-to-peak over the last period
  double mean_power = 0.0;                       // over the last period, W
  double peak_alpha = 0.0;                       // max |alpha| over the last period, rad
  double settle_time = 0.0;                      // against the last period's speed (settle_time())
  std::vector<double> y_end;                     // final integrator state
  long rhs_evals = 0, steps = 0, stall_switches = 0;
  long grazes_found = 0;  // one-step methods: crossing pairs inside one step, found by the graze check
  // Each located stall event (CVODE, Dopri5) (first 100000): time and the branch after
  // it (0 lift, 1 plate, 2 sliding).
  std::vector<double> switch_times;
  std::vector<int> switch_regimes;
  double wall_time = 0.0;
};

SimResult simulate(const Robot& robot, const FourierGait& gait, const SimOptions& options,
                   const TorqueTable* torques = nullptr);

// Settle time: t0 + k T for the first whole period k from which every period's
// mean speed stays within max(1% of |reference|, 1e-4 m/s) of reference (the
// limit-cycle speed, or the run's last period when that is not known).
double settle_time(const std::vector<double>& period_mean_speed, double period, double t0, double reference);

}  // namespace robodolphin
