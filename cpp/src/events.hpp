// Event location of the one-step methods (docs/model.md §6): the crossing test, the graze
// check (a pair of crossings inside one step), and the record of a located event (every driver).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

#include "numerics.hpp"
#include "robodolphin/simulate.hpp"
#include "system.hpp"

namespace robodolphin {

inline bool crosses(double a, double b) { return (a < 0 && b >= 0) || (a > 0 && b <= 0); }

// The cubic Hermite p on s in [0, 1] with p(0) = a0, p'(0) = a1, p(1) = b0,
// p'(1) = b1 (rates times the step): the interior extremum where p comes
// closest to zero or crosses it, if p gets within 10% of min(|a0|, |b0|) of
// zero there or beyond; else -1.
inline double graze_point(double a0, double a1, double b0, double b1) {
  auto p = [&](double s) {
    const double s2 = s * s, s3 = s2 * s;
    return (2 * s3 - 3 * s2 + 1) * a0 + (s3 - 2 * s2 + s) * a1 + (-2 * s3 + 3 * s2) * b0 + (s3 - s2) * b1;
  };
  const double A = 6 * a0 + 3 * a1 - 6 * b0 + 3 * b1, B = -6 * a0 - 4 * a1 + 6 * b0 - 2 * b1, C = a1;
  double roots[2];
  int n = 0;
  if (std::fabs(A) < 1e-14 * (std::fabs(B) + std::fabs(C))) {
    if (B != 0.0) roots[n++] = -C / B;
  } else {
    const double disc = B * B - 4 * A * C;
    if (disc >= 0) {
      const double q = -0.5 * (B + std::copysign(std::sqrt(disc), B));
      roots[n++] = q / A;
      if (q != 0.0) roots[n++] = C / q;
    }
  }
  const double limit = 0.1 * std::min(std::fabs(a0), std::fabs(b0));
  double best = -1.0, closest = std::numeric_limits<double>::infinity();
  for (int i = 0; i < n; ++i) {
    const double s = roots[i];
    if (!(s > 0.0 && s < 1.0)) continue;
    const double v = p(s);
    const double d = (v > 0) == (a0 > 0) ? std::fabs(v) : -std::fabs(v);  // signed distance toward the other side
    if (d <= limit && d < closest) {
      closest = d;
      best = s;
    }
  }
  return best;
}

// A chattering pattern that sliding does not capture would restart the integrator without end:
// more events than this before the next output time are refused with the time reached.
constexpr long kMaxEventsPerStop = 20000;

// A located stall event: the regime taken after it, counted when it changes, and (the first
// 100000) its time and regime code in the result.
template <class Sys>
inline void record_event(Sys& sys, hydro::Regime next, double t, SimResult& res) {
  if (next != sys.regime) ++res.stall_switches;
  if (res.switch_times.size() < 100000) {
    res.switch_times.push_back(t);
    res.switch_regimes.push_back(next == hydro::Regime::Lift ? 0 : next == hydro::Regime::Blend ? 2 : 1);
  }
  sys.regime = next;
}

// The first switch inside an accepted step [t, t1] of a one-step method: every switching function
// whose sign differs at the step's ends (g, g1) is located by Brent on the method's dense output.
// A switching function can also dip through zero and back within one step (the solution grazes the
// stall angle): the cubic Hermite model of g from its values and rates at both ends (gd, gd1) flags
// such a step, and g on the dense output at the model's extremum confirms it (then its first
// crossing is located as usual).  Not while sliding (the exit functions are rates).  dir[k] is the
// side a function located at the first crossing leaves to.  The one place the simulation driver
// (onestep.hpp) and the control-step API (stepper.cpp) find a switch.
struct StepSwitch {
  double t_stop = 0.0;  // the first crossing, or t1 when none
  bool event = false;
  int dir[System::kMaxRoots] = {0, 0, 0, 0};
  long grazes = 0;  // switches found by the graze check
};

template <class Sys, class Method, class F, class State>
StepSwitch first_switch(Sys& sys, Method& method, F& f, State& yi, double t, double t1, const double* g,
                        const double* g1, const double* gd, const double* gd1) {
  StepSwitch out;
  out.t_stop = t1;
  double at[System::kMaxRoots];
  const double tol = 100 * std::numeric_limits<double>::epsilon() * (std::fabs(t1) + (t1 - t));
  // The zero of switching function k in [a, b] (ga, gb of opposite signs), on the dense output.
  auto locate = [&](int k, double a, double b, double ga, double gb) {
    const auto& dense = method.prepare(f);
    auto phi = [&](double s) {
      dense.calc(s, yi);
      double gg[System::kMaxRoots];
      sys.roots_at(s, yi.data(), gg);
      return gg[k];
    };
    return bracket_root(phi, a, b, ga, gb, tol);
  };
  for (int k = 0; k < sys.roots; ++k) {
    at[k] = std::numeric_limits<double>::infinity();
    if (!crosses(g[k], g1[k])) continue;
    at[k] = locate(k, t, t1, g[k], g1[k]);
    if (at[k] < out.t_stop) out.t_stop = at[k];
    out.event = true;
  }
  double gx[System::kMaxRoots] = {0, 0, 0, 0};
  if (sys.regime != hydro::Regime::Blend)
    for (int k = 0; k < sys.roots; ++k) {
      if (crosses(g[k], g1[k]) || g[k] == 0.0) continue;
      const double hs = t1 - t, a0 = g[k], a1 = gd[k] * hs, b0 = g1[k], b1 = gd1[k] * hs;
      const double sx = graze_point(a0, a1, b0, b1);
      if (!(sx > 0.0 && sx < 1.0)) continue;
      const double ts = t + sx * hs;
      method.prepare(f).calc(ts, yi);
      double gg[System::kMaxRoots];
      sys.roots_at(ts, yi.data(), gg);
      if (!crosses(a0, gg[k])) continue;
      at[k] = locate(k, t, ts, a0, gg[k]);
      gx[k] = gg[k];
      if (at[k] < out.t_stop) out.t_stop = at[k];
      out.event = true;
      ++out.grazes;
    }
  if (out.event)
    for (int k = 0; k < sys.roots; ++k) {
      if (!(at[k] <= out.t_stop + tol)) continue;
      const double after = gx[k] != 0.0 ? gx[k] : g1[k];
      out.dir[k] = after > g[k] ? 1 : -1;
    }
  return out;
}

}  // namespace robodolphin
