// Periodic steady state (the swimming limit cycle) by shooting (docs/model.md §8).
#pragma once

#include <atomic>
#include <limits>
#include <string>
#include <vector>

#include "robodolphin/simulate.hpp"

namespace robodolphin {

// The defaults here are the defaults everywhere (the bindings add none); validate() checks them.
struct SteadyOptions {
  double rtol = 1e-9, atol = 1e-11;   // integration of the one-period map (speed to ~2e-8 relative)
  double newton_start = 3e-3;         // follow the flow until |P(z) - z| is below this
  double tol = 1e-8;                  // max-norm of P(z) - z, z = (theta_1, u_1, u_2, u_3)
  int max_newton = 25;                // Newton (Broyden) steps per attempt
  double fd_step = 1e-6;              // forward-difference step of the Jacobian (relative)
  int fallback_periods = 2000;        // cap on the periods of plain flow (a cycle can take ~1000)
  int samples_per_period = 100;       // without dense output: samples on the converged cycle (>= 2)
  // The Floquet multipliers of a converged cycle (docs/model.md §8.1): its monodromy by central
  // differences of the one-period map (2 n maps, n = steady_size), integrated at floquet_rtol/atol (the
  // solver's own tolerance leaves them noisy at 1e-4: rtol / step).  Off by default: only
  // when asked (a study point's summary, sweep --floquet), since it costs 2 n one-period maps
  // (8 for the prescribed chain; a tracking robot's sweep rows keep its 4 largest).
  bool floquet = false;
  double floquet_step = 1e-4;         // relative step of the differences
  double floquet_rtol = 1e-11, floquet_atol = 1e-13;
  double floquet_margin = 1e-4;       // a largest |multiplier| within this of 1 is "marginal"
  // A solve that does not converge: this many more periods of flow, whose Poincare section and
  // per-period speed tell a motion that never settles (no-periodic-orbit) from a failure
  // (docs/model.md §8.2); 0: none (every such solve is failed).  0 or in [16, 100000].
  int section_periods = 512;
  // The early verdict (docs/model.md §8.2), off by default: read that section already after the
  // first Newton attempt fails, and stop there when its rule says no-periodic-orbit (about 30 +
  // 512 periods of flow instead of fallback_periods + 512; any other section is set aside and the
  // solve goes on unchanged).  About 5x cheaper on such points, but bolder: a later Newton attempt
  // may still converge to an unstable cycle there (on the readings' maps, 104 of 9,826 verdicts).
  bool early_verdict = false;
  int tracking_samples = 200;         // tracking runs: samples on the converged cycle for its tracking figures (>= 8)
  // A registered integrator with the steady ability.  With dense output (dopri5, the
  // default) the cycle figures come from the interpolant (extrema located on it); else
  // from samples_per_period samples.
  std::string integrator = "dopri5";
  const std::atomic<bool>* cancel = nullptr;
};

// Newton and Integration: a periodic orbit (by Newton's method, or by the flow alone);
// NoPeriodicOrbit: none found, and the flow keeps moving on a bounded motion that does not
// settle (docs/model.md §8.2: the evidence is in the section_* fields); Failed: anything else
// (an integration error, a motion that grows, a solve that was still settling).
enum class SteadyStatus { Newton = 0, Integration = 1, Failed = 2, NoPeriodicOrbit = 3 };
const char* status_name(SteadyStatus status);  // "newton", "integration", "failed", "no-periodic-orbit"
inline bool converged(SteadyStatus s) { return s == SteadyStatus::Newton || s == SteadyStatus::Integration; }

// Throws std::invalid_argument naming the field and its range.
void validate(const SteadyOptions& options);

struct SteadyResult {
  SteadyStatus status = SteadyStatus::Failed;
  std::string message;
  // The cycle figures are NaN (torque_amplitude empty) unless the status is
  // Newton or Integration.
  double mean_speed = std::numeric_limits<double>::quiet_NaN();  // cycle average of u_1, m/s
  double mean_u2 = std::numeric_limits<double>::quiet_NaN();     // cycle average of u_2, m/s
  // (theta_1, u_1, u_2, u_3) at the period boundary (gait phase 0); tracking runs: the state
  // without x, y and the energies, steady_size(robot) entries.
  std::vector<double> z;
  std::vector<double> torque_amplitude;  // half peak-to-peak on the cycle, N m
  double mean_power = std::numeric_limits<double>::quiet_NaN();  // cycle mean of sum tau_k theta_(k+1)', W
  double peak_alpha = std::numeric_limits<double>::quiet_NaN();  // max |alpha| on the cycle, rad
  // Figures of merit on the cycle (docs/model.md §8): the joint power's positive and absolute
  // parts joint by joint (W), the trailing tip J_N's lateral (y) peak-to-peak (m), the fluke
  // force's mean x component (N), the Strouhal number tip_excursion f / |mean_speed| and the
  // Froude efficiency fluke_thrust mean_speed / mean_power (NaN unless mean_power > 0).
  double mean_positive_power = std::numeric_limits<double>::quiet_NaN();
  double mean_absolute_power = std::numeric_limits<double>::quiet_NaN();
  double tip_excursion = std::numeric_limits<double>::quiet_NaN();
  double fluke_thrust = std::numeric_limits<double>::quiet_NaN();
  double strouhal = std::numeric_limits<double>::quiet_NaN();
  double froude_efficiency = std::numeric_limits<double>::quiet_NaN();
  // The cycle's Floquet multipliers (options.floquet and a periodic orbit; empty otherwise):
  // the monodromy dP/dz (n x n row-major, n = steady_size), the multipliers by modulus, largest first, their
  // angles (rad), and the verdict ("stable", "unstable", "marginal"; "" when not computed).
  std::vector<double> monodromy, floquet_modulus, floquet_angle;
  double floquet_max_modulus = std::numeric_limits<double>::quiet_NaN();
  std::string stability;
  double residual = 0.0;
  double best_residual = std::numeric_limits<double>::quiet_NaN();  // the least |P(z) - z| reached
  // The section recorded after a solve that did not converge (section_periods of flow; 0 when
  // none): its spread and smallest one-period change (max norm, z's units), the per-period
  // speed's dominant frequency (cycles per period) and its share of that speed's variance,
  // and the mean of the per-period speeds (m/s).
  int section_periods = 0;
  double section_spread = std::numeric_limits<double>::quiet_NaN();
  double section_min_change = std::numeric_limits<double>::quiet_NaN();
  double section_frequency = std::numeric_limits<double>::quiet_NaN();
  double section_peak_share = std::numeric_limits<double>::quiet_NaN();
  double section_mean_speed = std::numeric_limits<double>::quiet_NaN();
  TrackingFigures tracking;  // tracking runs: the cycle's tracking figures (docs/model.md §16.5)
  std::vector<double> jacobian;  // last Jacobian of P(z) - z, row-major (warm starts)
  int iterations = 0;
  double periods_integrated = 0.0;  // the solve's, the section's included (not the Floquet maps')
  long rhs_evals = 0;
  long floquet_rhs_evals = 0;       // the Floquet multipliers' monodromy maps
};

// The entries of z for this robot: 4, or in the tracking mode 2 (N + 2) - 2 + the actuators' states.
int steady_size(const Robot& robot);

// Throws std::invalid_argument for bad options or inputs; a run that fails is a Failed result.
// guess: optional z to start from (warm start); default: rest.
// jacobian: optional row-major Jacobian to start Broyden from (e.g. a
// neighbouring point's); without it a finite-difference one is built.
SteadyResult steady_state(const Robot& robot, const FourierGait& gait, const SteadyOptions& options,
                          const std::vector<double>* guess = nullptr,
                          const std::vector<double>* jacobian = nullptr);

}  // namespace robodolphin
