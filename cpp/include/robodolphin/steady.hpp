// Periodic steady state (the swimming limit cycle) by shooting, and sweeps of
// the fluke modification (k_amp, psi) over many points on threads.
#pragma once

#include <atomic>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "robodolphin/simulate.hpp"

namespace robodolphin {

struct SteadyOptions {
  double rtol = 1e-9, atol = 1e-11;   // integration of the one-period map (speed to ~2e-8 relative)
  double newton_start = 3e-3;         // follow the flow until |P(z) - z| is below this
  double tol = 1e-8;                  // max-norm of P(z) - z, z = (theta_1, u_1, u_2, u_3)
  int max_newton = 15;
  double fd_step = 1e-6;              // forward-difference step of the Jacobian (relative)
  int fallback_periods = 2000;        // cap on the periods of plain flow (a cycle can take ~1000)
  int samples_per_period = 100;       // CVODE: samples on the converged cycle (torque amplitudes, power)
  // Dopri5 (default): the cycle figures come from its dense output (extrema
  // located on the interpolant); Cvode: from samples_per_period samples.
  Integrator integrator = Integrator::Dopri5;
  const std::atomic<bool>* cancel = nullptr;
};

enum class SteadyStatus { Newton = 0, Integration = 1, Failed = 2 };

struct SteadyResult {
  SteadyStatus status = SteadyStatus::Failed;
  std::string message;
  // The cycle figures are NaN (torque_amplitude empty) unless the status is
  // Newton or Integration.
  double mean_speed = std::numeric_limits<double>::quiet_NaN();  // cycle average of u_1, m/s
  double mean_u2 = std::numeric_limits<double>::quiet_NaN();     // cycle average of u_2, m/s
  std::vector<double> z;    // (theta_1, u_1, u_2, u_3) at the period boundary (gait phase 0)
  std::vector<double> torque_amplitude;  // half peak-to-peak on the cycle, N m
  double mean_power = std::numeric_limits<double>::quiet_NaN();  // cycle mean of sum tau_k theta_(k+1)', W
  double peak_alpha = std::numeric_limits<double>::quiet_NaN();  // max |alpha| on the cycle, rad
  double residual = 0.0;
  std::vector<double> jacobian;  // last 4x4 Jacobian of P(z) - z, row-major (warm starts)
  int iterations = 0;
  double periods_integrated = 0.0;
  long rhs_evals = 0;
};

// guess: optional (theta_1, u_1, u_2, u_3) to start from (warm start); default: rest.
// jacobian: optional 4x4 row-major Jacobian to start Broyden from (e.g. a
// neighbouring point's); without it a finite-difference one is built.
SteadyResult steady_state(const Robot& robot, const FourierGait& gait, const SteadyOptions& options,
                          const std::vector<double>* guess = nullptr,
                          const std::vector<double>* jacobian = nullptr);

struct SweepPoint {
  double k_amp = 1.0, psi = 0.0;  // psi in rad
  // Points of one chain run in order on one thread, each steady solve
  // warm-started from the previous one's cycle (steady-only sweeps); chains
  // are fixed by the caller, so the numbers do not depend on the thread count.
  long chain = -1;                // -1: no warm start from another point
};

struct SweepOptions {
  bool steady = true;             // compute the limit cycle
  bool from_rest = true;          // compute the n-period average from rest
  double from_rest_periods = 60;
  SimOptions sim;                 // from-rest integration settings
  SteadyOptions steady_options;
  int threads = 1;
  // What each point's (k_amp, psi) modifies: the fluke joint (default) or its pitch
  // relative to the head (FourierGait::with_fluke_pitch; gait.fluke_reference).
  FlukeReference fluke_reference = FlukeReference::Joint;
};

struct SweepRecord {
  double k_amp = 0.0, psi = 0.0;
  double fluke_amplitude = 0.0;      // half peak-to-peak of the commanded fluke joint, rad
  double mean_speed_from_rest = 0.0; // NaN when not computed
  std::vector<double> torque_amplitude_from_rest;
  // Settle time of the run from rest: against the limit-cycle speed when the
  // steady state is computed (and converged), else against the run's last period.
  double settle_time = 0.0;
  SteadyResult steady;
  double wall_time = 0.0;
  std::string error;                 // non-empty when the point failed
};

// Every point independent of the others (deterministic for any thread count).
// finished(i) is called from the worker thread that computed point i, right
// after its record is complete (the caller may read out[i] there, e.g. to store
// it).  When *stop becomes true the threads take no new points and return; the
// points not started are marked with the error "interrupted".
std::vector<SweepRecord> sweep(const Robot& robot, const FourierGait& base_gait,
                               const std::vector<SweepPoint>& points, const SweepOptions& options,
                               const std::function<void(std::size_t, const SweepRecord&)>& finished = {},
                               const std::atomic<bool>* stop = nullptr);

// Half peak-to-peak of the last joint's profile, on a fine grid.
double fluke_amplitude(const FourierGait& gait, int grid = 2000);

}  // namespace robodolphin
