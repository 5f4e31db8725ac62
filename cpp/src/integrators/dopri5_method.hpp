// Dormand-Prince 5(4) with dense output (Boost.Odeint): the method of the one-step driver's
// dopri5 (integrators/dopri5.cpp) and of the control-step API (stepper.cpp), one definition.
#pragma once

#include <boost/numeric/odeint/algebra/array_algebra.hpp>
#include <boost/numeric/odeint/stepper/controlled_runge_kutta.hpp>
#include <boost/numeric/odeint/stepper/runge_kutta_dopri5.hpp>

#include "robodolphin/simulate.hpp"

namespace robodolphin {

// Dormand-Prince 5(4): Boost.Odeint's stepper, error control (max norm of
// err / (atol + rtol (|y| + h |y'|))) and dense output (Shampine's 4th-order
// continuous extension, free: it reuses the stages).
template <class S>
struct OdeintDopri5 {
  using State = S;
  using Stepper = boost::numeric::odeint::runge_kutta_dopri5<State>;
  using Checker = boost::numeric::odeint::default_error_checker<
      typename Stepper::value_type, typename Stepper::algebra_type, typename Stepper::operations_type>;
  using Controlled = boost::numeric::odeint::controlled_runge_kutta<Stepper, Checker>;
  struct Dense {
    Stepper stepper;  // holds the stages k3..k6
    State y0, dy0, y1, dy1;
    double t0 = 0.0, t1 = 0.0;
    void calc(double s, State& out) const { stepper.calc_state(s, out, y0, dy0, t0, y1, dy1, t1); }
  };
  Controlled ctrl;
  Dense dense;
  OdeintDopri5(const SimOptions& opt, int /*size*/) : ctrl(Checker(opt.atol, opt.rtol, 1.0, 1.0)) {}
  template <class F>
  bool attempt(F& f, double t, const State& y, const State& dy, double& dt, State& yn, State& dyn) {
    double tt = t;
    return ctrl.try_step(f, y, dy, tt, yn, dyn, dt) == boost::numeric::odeint::success;
  }
  // The accepted step [t, t1] (t1 = its end, exactly t_end for the last).
  void accepted(double t, double t1, double /*h*/, const State& y, const State& dy, const State& yn, const State& dyn) {
    dense.stepper = ctrl.stepper();
    dense.y0 = y;
    dense.dy0 = dy;
    dense.y1 = yn;
    dense.dy1 = dyn;
    dense.t0 = t;
    dense.t1 = t1;
  }
  template <class F>
  const Dense& prepare(F&) { return dense; }
};

}  // namespace robodolphin
