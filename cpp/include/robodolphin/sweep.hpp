// Sweeps of the fluke modification (k_amp, psi) over many points on threads: per point the run
// from rest and the steady cycle (docs/model.md §8).
#pragma once

#include <atomic>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "robodolphin/steady.hpp"

namespace robodolphin {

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
  // The one integrator of both the from-rest runs and the steady solver.
  void use_integrator(const std::string& name) { sim.integrator = steady_options.integrator = name; }
};

// Throws std::invalid_argument naming the field and its range.
void validate(const SweepOptions& options);

struct SweepRecord {
  double k_amp = 0.0, psi = 0.0;
  double fluke_amplitude = 0.0;      // half peak-to-peak of the commanded fluke joint, rad
  double mean_speed_from_rest = 0.0; // NaN when not computed
  // The run from rest's last whole period's mean speed, m/s (NaN when not computed): how far it got.
  double last_period_speed_from_rest = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> torque_amplitude_from_rest;
  // Settle time of the run from rest: against the limit-cycle speed when the
  // steady state is computed (and converged), else against the run's last period.
  double settle_time = 0.0;
  std::optional<SteadyResult> steady;  // when the options ask for it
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
