// The evidence of a motion that does not settle onto a periodic orbit (docs/model.md §8.2):
// the Poincare section of the flow (the period-map iterates z_0..z_W) and the spectrum of the
// per-period mean speed, and the rule that reads them.
#pragma once

#include <string>
#include <vector>

#include "robodolphin/steady.hpp"

namespace robodolphin {

struct SectionEvidence {
  int periods = 0;            // W, the iterates recorded
  double spread = 0.0;        // max_i (max_k z_k,i - min_k z_k,i), the section's extent (max norm)
  double min_change = 0.0;    // min_k |z_(k+1) - z_k|_inf over the window
  double min_change_first = 0.0, min_change_second = 0.0;  // the same over each half
  double frequency = 0.0;     // the per-period speed's dominant frequency, cycles per period, [0, 0.5]
  double peak_share = 0.0;    // the share of the speed's variance within 2 bins of that peak
  double mean_speed = 0.0;    // the mean of the per-period speeds, m/s
  int return_periods = 0;     // q in [2, kMaxReturn] whose return |z_(k+q) - z_k| stays below the floor, or 0
  bool finite = true;         // every iterate finite
  bool growing = false;       // the speeds grow: the mean of max_i |u_i| over the second half > kGrowth x the first's
};

constexpr int kMaxReturn = 16;
constexpr double kGrowth = 4.0;

// speeds: indices (within an iterate of n entries) of the state's speeds (for the growth test).
// floor: the one-period change that counts as settled (also the subharmonic's return).
SectionEvidence analyze_section(const std::vector<double>& z, int n, const std::vector<double>& v,
                                const std::vector<int>& speeds, double floor);

// The rest of the rule (docs/model.md §8.2): a second half whose smallest change is below kShrinking
// times the first half's is still settling; a speed spectrum with kOneFrequency of its variance at
// one peak is called quasi-periodic.
constexpr double kShrinking = 0.25, kOneFrequency = 0.9;

// The rule on a recorded section: nullptr when the motion has no periodic orbit, else why the solve
// stays failed.  best_residual: the least |P(z) - z| the solve reached; floor: the settled change.
const char* not_orbitless(const SectionEvidence& e, double best_residual, double floor);

// The section's evidence into out (its section_* fields), W the periods it spans.
void record_evidence(const SectionEvidence& e, int W, SteadyResult& out);

// The no-periodic-orbit verdict and its message (out.best_residual already set).
void record_no_orbit(const SectionEvidence& e, int W, SteadyResult& out);

}  // namespace robodolphin
