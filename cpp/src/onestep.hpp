// THE driver of the one-step methods (docs/model.md §6): the switched load's branch frozen
// between located crossings (Brent on the method's dense output, the step ended at the
// crossing, the method restarted there at no cost), a graze check for crossing pairs inside one
// step, outputs interpolated, and the last period's figures from the interpolants.
//
// A method (integrators/dopri5.cpp, integrators/dop853.cpp) provides
//   using State;  // std::array<double, K> (a prescribed mode: 6 planar, 13 spatial) or std::vector<double>
//   struct Dense { void calc(double t, State& out) const; };  // copyable
//   Method(const SimOptions&, int size);
//   bool attempt(f, t, y, dy, dt, yn, dyn);  // a step of dt from (t, y, y'): on acceptance
//       (true) fills (yn, yn') and sets dt to the next step's size, on rejection dt to the retry's
//   void accepted(t, t1, h, y, dy, yn, dyn);  // the accepted step [t, t1] (t1 exactly t_end last)
//   const Dense& prepare(f);                  // the interpolant of the last accepted step
// and its run functions are run_onestep<Method> of the planar and of the spatial Run (the chain's
// dynamics are the system's template parameter).  Both state types run the same arithmetic in the
// same order: the fixed size only lets the loops unroll.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "events.hpp"
#include "numerics.hpp"
#include "run.hpp"

namespace robodolphin {

template <class State>
struct StateMaker {
  static State make(int n) { return State(n, 0.0); }  // std::vector<double>
};
template <std::size_t K>
struct StateMaker<std::array<double, K>> {
  static std::array<double, K> make(int) { return {}; }
};
template <class State>
State make_state(int n) {
  return StateMaker<State>::make(n);
}

// One main stepping loop for the one-step methods: the fluke branch frozen
// between located crossings (Brent on the dense output, the step ended at the
// crossing, the method restarted there at no cost), outputs interpolated.
template <class Method, class Dyn>
void run_onestep(RunOf<Dyn>& run) {
  using State = typename Method::State;
  using Dense = typename Method::Dense;
  auto& sys = run.sys;
  const SimOptions& opt = run.opt;
  const double T = run.T;
  const std::vector<Stop>& stops = run.stops;
  Recorder& rec = run.rec;
  SimResult& res = run.res;
  const int ny = sys.size();
  const char* name = opt.integrator.c_str();
  Method method(opt, ny);
  long nfe = 0;
  bool finite = true;
  auto f = [&](const State& y, State& dy, double t) {
    ++nfe;
    if (!sys.rhs(t, y.data(), dy.data())) finite = false;
  };
  State y = make_state<State>(ny), dy = y, yn = y, dyn = y, yi = y;
  std::copy(run.y0.begin(), run.y0.end(), y.begin());
  double t = opt.t0;
  const double t_end = stops.back().t, t_from = t_end - T;
  auto fail = [&](const std::string& what, double when) {
    std::ostringstream os;
    os.precision(10);
    os << name << ": " << what << " at t = " << when << " s";
    throw SimulationError(os.str(), when);
  };
  sys.regime = opt.locate_stall ? sys.regime_at(t, y.data()) : hydro::Regime::Auto;
  f(y, dy, t);
  if (!finite) fail("non-finite derivative", t);
  double g[System::kMaxRoots], gn[System::kMaxRoots], gd[System::kMaxRoots], gdn[System::kMaxRoots];
  sys.cached_roots(g);
  sys.cached_rates(gd);

  std::size_t next = 0;
  auto emit = [&](const Stop& s, const double* ys) {
    if (s.sample && (opt.record || s.t >= rec.keep_from)) rec.sample(sys, s.t, ys);
    if (s.boundary) record_boundary(run, ys);
    if (s.sample && opt.observer) opt.observer(s.t, ys);
  };
  while (next < stops.size() && stops[next].t <= t) emit(stops[next++], y.data());

  // The steps of the last period: their spans and interpolants.
  std::vector<CycleSpan> segs;
  std::vector<Dense> dense_of;
  const double hmax = T / 16;  // steps much shorter than a stall excursion (no crossing pair missed)
  double h = 1e-3 * T;
  long steps = 0, since_stop = 0, events = 0;
  int bad = 0;
  while (t < t_end) {
    const double room = t_end - t;
    const double want = std::min(h, hmax);
    const bool last = want >= room;
    const double used = last ? room : want;
    double dt = used;
    finite = true;
    const bool ok = method.attempt(f, t, y, dy, dt, yn, dyn);
    if (!finite) {
      // A trial stage left the region where the loads are finite: shorten the step.
      h = 0.25 * want;
      if (++bad > 60) fail("non-finite derivative", t);
      continue;
    }
    if (!ok) {
      h = dt;
      if (!(h > 1e-14 * std::max(1.0, std::fabs(t)))) fail("step size underflow", t);
      continue;
    }
    bad = 0;
    const double t_new = last ? t_end : t + used;
    h = last ? std::max(h, dt) : dt;
    ++steps;
    sys.cached_roots(gn);  // the last stage evaluated at (t_new, yn)
    sys.cached_rates(gdn);
    method.accepted(t, t_new, used, y, dy, yn, dyn);

    double t_stop = t_new;
    bool event = false;
    int dir[System::kMaxRoots] = {0, 0, 0, 0};
    if (opt.locate_stall) {
      const StepSwitch sw = first_switch(sys, method, f, yi, t, t_new, g, gn, gd, gdn);
      t_stop = sw.t_stop;
      event = sw.event;
      std::copy(sw.dir, sw.dir + System::kMaxRoots, dir);
      res.grazes_found += sw.grazes;
    }
    // Outputs in (t, t_stop] from the interpolant (the step's end exactly).
    while (next < stops.size() && stops[next].t <= t_stop) {
      const Stop& s = stops[next++];
      if (!event && s.t == t_new) {
        emit(s, yn.data());
      } else {
        method.prepare(f).calc(s.t, yi);
        emit(s, yi.data());
      }
      since_stop = 0;
      events = 0;
    }
    if (run.figures && t_stop > t_from) {
      segs.push_back({std::max(t, t_from), t_stop, sys.regime, sys.surface});
      dense_of.push_back(method.prepare(f));
    }
    if (event) {
      method.prepare(f).calc(t_stop, yi);
      if (++events > kMaxEventsPerStop)
        fail("more than " + std::to_string(kMaxEventsPerStop) +
                 " stall events before the next output time: the fluke force chatters",
             t_stop);
      record_event(sys, sys.after_root(t_stop, yi.data(), dir), t_stop, res);
      y = yi;
      t = t_stop;
      finite = true;
      f(y, dy, t);
      if (!finite) fail("non-finite derivative", t);
      sys.cached_roots(g);
      sys.cached_rates(gd);
    } else {
      y = yn;
      dy = dyn;
      t = t_new;
      std::copy(gn, gn + sys.roots, g);
      std::copy(gdn, gdn + sys.roots, gd);
    }
    if (++since_stop > opt.max_steps_per_output)
      fail("more than " + std::to_string(opt.max_steps_per_output) + " steps before the next output time", t);
    if ((steps & 255) == 0) check_cancel(opt, t);
  }
  res.y_end.assign(y.begin(), y.end());
  res.rhs_evals = nfe;
  res.steps = steps;

  if (!run.figures || segs.empty()) return;
  State ys = make_state<State>(ny);
  dense_cycle_figures(
      segs, sys.dyn.links() - 1, T,
      [&](std::size_t i, double s, double* v) {
        sys.regime = segs[i].regime;
        sys.surface = segs[i].surface;
        dense_of[i].calc(s, ys);
        sys.rhs(s, ys.data(), sys.scratch.data(), true);
        cycle_values(sys.dyn, v);
      },
      *run.figures);
}

}  // namespace robodolphin
