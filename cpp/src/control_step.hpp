// One control step of a held input by Dormand-Prince 5(4) with the stall switches located (the
// one-step driver's loop of onestep.hpp without outputs): the torque stepper's (stepper.cpp) and
// the CPG stepper's (cpg_stepper.cpp) one loop.  The state carries the chain's (and the CPG's)
// states and the step's quadratures; deriv(s, ds, t) fills every entry and returns false when the
// derivative is not finite.
#pragma once

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "events.hpp"
#include "onestep.hpp"
#include "robodolphin/stepper.hpp"
#include "system.hpp"

namespace robodolphin {

// A stepper's reset: the chain's n state entries from y0 (finite, else std::invalid_argument),
// the step's quadratures after them zeroed.
inline void load_state(std::vector<double>& state, int n, const double* y0) {
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(y0[i])) throw std::invalid_argument("the state must be finite (got NaN/inf)");
  std::copy(y0, y0 + n, state.begin());
  std::fill(state.begin() + n, state.end(), 0.0);
}

// A control step's verdict after its integration (ok: it reached t0 + dt): a step that ended on a
// non-finite chain state (the first n entries) failed too.  A failed step's info carries one message
// naming the stepper (label) and the time reached, and no steps; the caller restores its state.
inline bool control_step_verdict(bool ok, const std::vector<double>& state, int n, double t_end,
                                 const std::string& label, std::string& why, double& when, StepInfo& info) {
  if (ok)
    for (int i = 0; i < n; ++i)
      if (!std::isfinite(state[i])) {
        ok = false;
        why = "non-finite state";
        when = t_end;
      }
  if (!ok) {
    std::ostringstream os;
    os.precision(10);
    os << "control step (" << label << "): " << why << " at t = " << when << " s";
    info.ok = false;
    info.message = os.str();
    info.steps = 0;
  }
  return ok;
}

// Advances state (size entries) from t by dt.  h: the step size, carried in and out.  Returns false
// with why and when on a failure (state untouched then).
template <class Method, class Deriv>
bool dopri5_control_step(System& sys, Method& method, Deriv& deriv, std::vector<double>& state, int size, double t0,
                         double dt, double max_step, long max_steps, double& h, StepInfo& info, std::string& why,
                         double& when) {
  using R = hydro::Regime;
  using State = typename Method::State;
  State y = make_state<State>(size), dy = y, yn = y, dyn = y, yi = y;
  std::copy(state.begin(), state.begin() + size, y.begin());
  long nfe = 0;
  bool finite = true;
  auto f = [&](const State& s, State& ds, double tt) {
    ++nfe;
    if (!deriv(s, ds, tt)) finite = false;
  };
  double t = t0;
  const double t_end = t0 + dt;
  auto fail = [&](const std::string& what, double at) {
    why = what;
    when = at;
    info.rhs_evals = nfe;
    return false;
  };
  // The held input changes at the step's start: a sliding motion continues only while both
  // branches still push into the surface (else it leaves to the side whose flow leaves it).
  if (sys.regime == R::Blend) {
    sys.branch_rates(t, y.data(), sys.surface);
    if (!(sys.gdot_a < 0 && sys.gdot_b > 0)) {
      const SwitchedLoad::Surface& sf = sys.surfaces[sys.surface];
      sys.regime = sys.gdot_a >= 0 ? sf.a : sf.b;
    }
  }
  f(y, dy, t);
  if (!finite) return fail("non-finite derivative", t);
  double g[System::kMaxRoots], gn[System::kMaxRoots], gd[System::kMaxRoots], gdn[System::kMaxRoots];
  sys.cached_roots(g);
  sys.cached_rates(gd);
  const double hmax = std::min(max_step, dt);
  double hh = h;
  long steps = 0, events = 0;
  int bad = 0;
  while (t < t_end) {
    const double room = t_end - t;
    const double want = std::min(hh, hmax);
    const bool last = want >= room;
    const double used = last ? room : want;
    double dts = used;
    finite = true;
    const bool ok = method.attempt(f, t, y, dy, dts, yn, dyn);
    if (!finite) {
      hh = 0.25 * want;
      if (++bad > 60) return fail("non-finite derivative", t);
      continue;
    }
    if (!ok) {
      hh = dts;
      if (!(hh > 1e-14 * std::max(1.0, std::fabs(t)))) return fail("step size underflow", t);
      continue;
    }
    bad = 0;
    const double t_new = last ? t_end : t + used;
    // The step size a last, shortened step suggests says nothing of the next control step.
    hh = last ? std::max(hh, dts) : dts;
    ++steps;
    sys.cached_roots(gn);
    sys.cached_rates(gdn);
    method.accepted(t, t_new, used, y, dy, yn, dyn);
    const StepSwitch sw = first_switch(sys, method, f, yi, t, t_new, g, gn, gd, gdn);
    const double t_stop = sw.t_stop;
    const bool event = sw.event;
    if (event) {
      method.prepare(f).calc(t_stop, yi);
      if (++events > kMaxEventsPerStop)
        return fail("more than " + std::to_string(kMaxEventsPerStop) +
                        " stall events in one control step: the fluke force chatters",
                    t_stop);
      sys.regime = sys.after_root(t_stop, yi.data(), sw.dir);
      y = yi;
      t = t_stop;
      finite = true;
      f(y, dy, t);
      if (!finite) return fail("non-finite derivative", t);
      sys.cached_roots(g);
      sys.cached_rates(gd);
    } else {
      y = yn;
      dy = dyn;
      t = t_new;
      std::copy(gn, gn + sys.roots, g);
      std::copy(gdn, gdn + sys.roots, gd);
    }
    if (steps > max_steps)
      return fail("more than " + std::to_string(max_steps) + " integrator steps in one control step", t);
  }
  std::copy(y.begin(), y.end(), state.begin());
  h = hh;
  info.steps = steps;
  info.rhs_evals = nfe;
  info.events = events;
  return true;
}

// Runs work(first, end) over [0, lanes) on `threads` std::threads (0: one per core), contiguous
// lanes per thread, never more threads than lanes; each lane on one thread from start to end.
template <class Work>
void for_lanes(int lanes, int threads, Work&& work) {
  if (threads < 0 || threads > 256)
    throw std::invalid_argument("threads must be in [0, 256] (0: one per core), got " + std::to_string(threads));
  if (threads == 0) threads = std::max(1u, std::thread::hardware_concurrency());
  threads = std::min(threads, lanes);
  if (threads == 1) {
    work(0, lanes);
    return;
  }
  std::vector<std::thread> pool;
  pool.reserve(threads - 1);
  for (int w = 1; w < threads; ++w) pool.emplace_back(work, w * lanes / threads, (w + 1) * lanes / threads);
  work(0, lanes / threads);
  for (auto& th : pool) th.join();
}

}  // namespace robodolphin
