// A run's output instants (the samples and the period boundaries, merged) and the recorder
// that samples the dynamics there.
#pragma once

#include <vector>

#include "robodolphin/simulate.hpp"
#include "system.hpp"

namespace robodolphin {

// Output and period-boundary instants, merged.
struct Stop {
  double t;
  bool sample, boundary;
};

// The stops of a run: the samples (on the grid of samples_per_period, or sample_times), every
// whole period's boundary, and the run's end.
std::vector<Stop> build_stops(const SimOptions& opt, double T);

// One sample of every output of the dynamics' last evaluation (output.cpp, spatial_output.cpp).
void record_sample(const Dynamics& d, SimResult& r, std::vector<double>& pos);
void record_sample(const SpatialDynamics& d, SimResult& r, std::vector<double>& pos);
// A tracking run's sample (docs/model.md §16): the references, the actuators' outputs and the
// energy quadratures (kTrackingEnergies entries of the state); the spatial chain has none.
void record_tracking(const Dynamics& d, SimResult& r, const double* energies);
inline void record_tracking(const SpatialDynamics&, SimResult&, const double*) {}

// The recorded samples of a run: every output of the dynamics at a stop (with recording off,
// only the last period's, for the summary).
struct Recorder {
  SimResult& r;
  std::vector<double> pos;
  double keep_from;  // without full recording, only the last period is kept (for the summary)
  Recorder(SimResult& res, double keep) : r(res), keep_from(keep) {}
  template <class Sys>
  void sample(Sys& sys, double t, const double* y) {
    sys.rhs(t, y, sys.scratch.data(), true);
    r.t.push_back(t);
    record_sample(sys.dyn, r, pos);
    if (sys.tracking()) record_tracking(sys.dyn, r, y + sys.size() - sys.cpg_states - kTrackingEnergies);
  }
};

}  // namespace robodolphin
