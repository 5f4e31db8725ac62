#include "robodolphin/simulate.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <sstream>

#include <arkode/arkode_erkstep.h>
#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <boost/numeric/odeint/algebra/array_algebra.hpp>
#include <boost/numeric/odeint/stepper/controlled_runge_kutta.hpp>
#include <boost/numeric/odeint/stepper/runge_kutta_dopri5.hpp>

#include "dop853_tableau.hpp"

namespace robodolphin {

void TorqueTable::validate(int expected_joints) const {
  if (joints != expected_joints)
    throw std::invalid_argument("torque table must have " + std::to_string(expected_joints) +
                                " joint columns, got " + std::to_string(joints));
  if (times.size() < 2 || values.size() != times.size() * static_cast<std::size_t>(joints))
    throw std::invalid_argument("torque table needs >= 2 rows and times.size() x joints values");
  for (std::size_t i = 0; i < times.size(); ++i) {
    if (!std::isfinite(times[i]) || (i > 0 && !(times[i] > times[i - 1])))
      throw std::invalid_argument("torque table times must be finite and strictly increasing");
  }
  for (double v : values)
    if (!std::isfinite(v)) throw std::invalid_argument("torque table values must be finite");
}

void TorqueTable::eval(double t, double* tau) const {
  const std::size_t n = times.size();
  std::size_t i;
  double w;
  if (t <= times.front()) {
    i = 0;
    w = 0.0;
  } else if (t >= times.back()) {
    i = n - 2;
    w = 1.0;
  } else {
    i = static_cast<std::size_t>(std::upper_bound(times.begin(), times.end(), t) - times.begin()) - 1;
    w = (t - times[i]) / (times[i + 1] - times[i]);
  }
  for (int k = 0; k < joints; ++k)
    tau[k] = (1.0 - w) * values[i * joints + k] + w * values[(i + 1) * joints + k];
}

Integrator integrator_from_name(const std::string& name) {
  if (name == "dopri5") return Integrator::Dopri5;
  if (name == "dop853") return Integrator::Dop853;
  if (name == "arkode") return Integrator::Arkode;
  if (name == "cvode") return Integrator::Cvode;
  if (name == "rk4") return Integrator::Rk4;
  throw std::invalid_argument("integrator must be 'dopri5', 'dop853', 'cvode', 'arkode' or 'rk4', got '" + name + "'");
}

const char* integrator_name(Integrator integrator) {
  switch (integrator) {
    case Integrator::Dopri5: return "dopri5";
    case Integrator::Dop853: return "dop853";
    case Integrator::Arkode: return "arkode";
    case Integrator::Cvode: return "cvode";
    default: return "rk4";
  }
}

double settle_time(const std::vector<double>& pms, double period, double t0, double reference) {
  if (pms.empty() || !std::isfinite(reference)) return t0;
  const double tol = std::max(0.01 * std::fabs(reference), 1e-4);
  std::size_t k = pms.size();
  while (k > 0 && std::fabs(pms[k - 1] - reference) <= tol) --k;
  return t0 + k * period;
}

namespace {

void check_cancel(const SimOptions& opt, double t) {
  if (opt.cancel && opt.cancel->load(std::memory_order_relaxed)) {
    std::ostringstream os;
    os.precision(10);
    os << "interrupted at t = " << t << " s";
    throw SimulationError(os.str(), t);
  }
}

// The ODE seen by an integrator: the state, the fluke branch frozen between
// located switching instants, and Filippov sliding on a switching surface.
//
// The fluke force switches on three surfaces (Dynamics::switching_functions):
// lift | plate at alpha = +-alpha_stall, and the plate's sign flip at
// v_perp = 0 when the fluke moves edge-on backward.  A pure branch is kept
// while CVODE integrates; a root of the branch's bounding surfaces stops the
// step and the branch on the other side is chosen.  When both neighbouring
// branches push the state into the surface (with the defaults the lift branch
// drives |alpha| past alpha_stall while the plate branch drives it back, and
// the paper's plate force pins v_perp = 0 like dry friction) the hard switch
// chatters; its small-step limit, to which the RK4 reference converges, is
// Filippov's solution: the force is w F_a + (1 - w) F_b with w chosen so that
// the state stays on the surface.  w is exact because the state derivative is
// affine in the fluke force at a fixed state.
struct System {
  using R = hydro::Regime;
  struct Surface {
    R a, b;        // branch on the side where g > 0, and where g < 0
  };
  // Surfaces 0..2 of Dynamics::switching_functions, with the branch on each side.
  static constexpr Surface kSurface[3] = {{R::PlatePos, R::Lift}, {R::Lift, R::PlateNeg}, {R::PlatePos, R::PlateNeg}};

  Dynamics dyn;
  const FourierGait& gait;
  const SimOptions& opt;
  const TorqueTable* table;
  R regime = R::Lift;
  int surface = 0;  // while sliding (regime == Blend)
  double gdot_a = 0.0, gdot_b = 0.0;
  std::vector<double> tau_in, scratch, f_a, f_b;
  int n;

  // Baumgarte-style pull back onto the surface while sliding (1/s): keeps
  // integration error from drifting the state off g = 0.
  static constexpr double kSlideStabilization = 200.0;

  System(const Robot& robot, const FourierGait& g, const SimOptions& o, const TorqueTable* tt)
      : dyn(robot), gait(g), opt(o), table(tt), tau_in(robot.links() - 1, 0.0) {
    n = opt.mode == Mode::Prescribed ? 6 : 2 * dyn.speeds();
    scratch.resize(n);
    f_a.resize(n);
    f_b.resize(n);
  }

  int size() const { return n; }

  void eval(double t, const double* y, R r, double* ydot) {
    if (opt.mode == Mode::Prescribed) {
      dyn.prescribed(t, y, gait, r, ydot);
    } else {
      table->eval(t, tau_in.data());
      dyn.torque_driven(y, tau_in.data(), r, ydot);
    }
  }

  void stall(double t, const double* y, double* g) {
    if (opt.mode == Mode::Prescribed)
      dyn.stall_functions_prescribed(t, y, gait, g);
    else
      dyn.stall_functions_torque(y, g);
  }

  // dg_k/dt under both branches bordering surface k (fills f_a, f_b) and g_k.
  double g_now = 0.0;
  void branch_rates(double t, const double* y, int k) {
    double rate[3], g[3];
    if (opt.mode == Mode::Prescribed) {
      double rate_b[3];
      dyn.prescribed_pair(t, y, gait, kSurface[k].a, kSurface[k].b, f_a.data(), f_b.data(), rate, rate_b);
      gdot_a = rate[k];
      gdot_b = rate_b[k];
      dyn.switching_functions(g);
      g_now = g[k];
      return;
    }
    eval(t, y, kSurface[k].a, f_a.data());
    dyn.switching_rates(rate);
    gdot_a = rate[k];
    eval(t, y, kSurface[k].b, f_b.data());
    dyn.switching_rates(rate);
    gdot_b = rate[k];
    dyn.switching_functions(g);
    g_now = g[k];
  }

  // Returns false when the derivative is not finite.  While sliding, the
  // derivative is the blend of the two branches' (exact: affine in the fluke
  // force); outputs = true also leaves the blended loads and torques in dyn.
  bool rhs(double t, const double* y, double* ydot, bool outputs = false) {
    if (regime != R::Blend) {
      eval(t, y, regime, ydot);
    } else {
      branch_rates(t, y, surface);
      const double denom = gdot_a - gdot_b;
      double w = denom != 0.0 ? (-kSlideStabilization * g_now - gdot_b) / denom : 0.5;
      w = std::min(1.0, std::max(0.0, w));
      if (outputs) {
        dyn.set_blend({kSurface[surface].a, kSurface[surface].b, w});
        eval(t, y, R::Blend, ydot);
      } else {
        for (int i = 0; i < n; ++i) ydot[i] = w * f_a[i] + (1.0 - w) * f_b[i];
      }
    }
    for (int i = 0; i < n; ++i)
      if (!std::isfinite(ydot[i])) return false;
    return true;
  }

  // Root functions: the surfaces bounding the current branch (the others are
  // held at a constant so they cannot fire); while sliding, the two branches'
  // rates (sliding ends when either stops pushing into the surface).
  static constexpr int kRoots = 3;
  // Sets the entries of the surfaces that do not bound the current branch to value.
  void hold_others(double* g, double value) const {
    for (int k = 0; k < kRoots; ++k)
      if (kSurface[k].a != regime && kSurface[k].b != regime) g[k] = value;
  }
  void roots(double t, const double* y, double* g) {
    if (regime == R::Blend) {
      branch_rates(t, y, surface);
      g[0] = gdot_a;
      g[1] = gdot_b;
      g[2] = 1.0;
      return;
    }
    stall(t, y, g);
    hold_others(g, 1.0);
  }

  // The root functions at the state of the last rhs() call (no evaluation):
  // Dopri5 reads them after its last stage, which is the step's end (FSAL).
  void cached_roots(double* g) const {
    if (regime == R::Blend) {
      g[0] = gdot_a;
      g[1] = gdot_b;
      g[2] = 1.0;
      return;
    }
    dyn.switching_functions(g);
    hold_others(g, 1.0);
  }

  // Rates of the root functions at the last rhs() call (for the graze check
  // of the one-step methods): dg/dt of the bounding surfaces, 0 for the others;
  // all 0 while sliding (no check there).
  void cached_rates(double* r) const {
    r[0] = r[1] = r[2] = 0.0;
    if (regime == R::Blend) return;
    dyn.switching_rates(r);
    hold_others(r, 0.0);
  }

  // The branch the hard switch picks at (t, y).
  R regime_at(double t, const double* y) {
    double g[3];
    stall(t, y, g);
    if (std::fabs(dyn.alpha()) < dyn.robot().hydro().alpha_stall) return R::Lift;
    return g[2] >= 0 ? R::PlatePos : R::PlateNeg;
  }

  // The branch after a located root (dir: CVODE's crossing directions).
  R after_root(double t, const double* y, const int* dir) {
    if (regime == R::Blend) {
      // gdot_a reaching 0: branch a stops pushing into the surface, the state
      // leaves into a's side; likewise for b.
      return dir[0] != 0 ? kSurface[surface].a : kSurface[surface].b;
    }
    int k = -1;
    for (int j = 0; j < 3 && k < 0; ++j)
      if (dir[j] != 0) k = j;
    if (k < 0) return regime_at(t, y);
    const Surface& s = kSurface[k];
    // s_a > 0: branch a's flow moves into a's side (g > 0); s_b < 0: b's into b's.
    branch_rates(t, y, k);
    if (gdot_a < 0 && gdot_b > 0) {
      surface = k;
      return R::Blend;
    }
    if (gdot_a >= 0 && gdot_b >= 0) return s.a;
    if (gdot_a <= 0 && gdot_b <= 0) return s.b;
    // Both flows leave the surface: keep going the way the crossing went.
    return dir[k] > 0 ? s.a : s.b;
  }
};

struct Recorder {
  SimResult& r;
  std::vector<double> pos;
  double keep_from;  // without full recording, only the last period is kept (for the summary)
  Recorder(SimResult& res, double keep) : r(res), keep_from(keep) {}

  void sample(System& sys, double t, const double* y) {
    sys.rhs(t, y, sys.scratch.data(), true);
    const Dynamics& d = sys.dyn;
    const int n = d.links();
    r.t.push_back(t);
    r.q.insert(r.q.end(), d.q().begin(), d.q().end());
    r.u.insert(r.u.end(), d.u().begin(), d.u().end());
    r.udot.insert(r.udot.end(), d.udot().begin(), d.udot().end());
    r.tau.insert(r.tau.end(), d.tau().begin(), d.tau().end());
    d.positions(pos);
    r.positions.insert(r.positions.end(), pos.begin(), pos.end());
    for (int i = 0; i < n; ++i) {
      r.link_force.push_back(d.loads()[3 * i]);
      r.link_force.push_back(d.loads()[3 * i + 1]);
      r.link_moment.push_back(d.loads()[3 * i + 2]);
    }
    r.alpha.push_back(d.alpha());
    r.stalled.push_back(d.branch());
    r.power.push_back(d.joint_power());
    r.kinetic_energy.push_back(d.kinetic_energy());
    r.load_power.push_back(d.load_power());
    r.drag_power.push_back(d.drag_power());
    ++r.samples;
  }
};

// Output and period-boundary instants, merged.
struct Stop {
  double t;
  bool sample, boundary;
};

std::vector<Stop> build_stops(const SimOptions& opt, double T) {
  const double t_end = opt.t0 + opt.periods * T;
  std::vector<Stop> stops;
  if (opt.sample_times.empty()) {
    const long count = static_cast<long>(std::floor(opt.periods * opt.samples_per_period + 1e-9));
    for (long i = 0; i <= count; ++i) stops.push_back({opt.t0 + i * T / opt.samples_per_period, true, false});
  } else {
    for (double t : opt.sample_times) stops.push_back({t, true, false});
  }
  const long whole = static_cast<long>(std::floor(opt.periods + 1e-9));
  for (long k = 0; k <= whole; ++k) stops.push_back({opt.t0 + k * T, false, true});
  // The run always ends at t_end (a sample there too on the default grid).
  stops.push_back({t_end, opt.sample_times.empty(), false});
  std::stable_sort(stops.begin(), stops.end(), [](const Stop& a, const Stop& b) { return a.t < b.t; });
  // Merge coincident instants (within 1e-9 T), but never two requested samples.
  // The merged stop keeps t_end, else a requested sample time, exactly.
  std::vector<Stop> merged;
  const double tol = 1e-9 * T;
  const bool requested = !opt.sample_times.empty();
  for (const Stop& s : stops) {
    if (!merged.empty()) {
      Stop& last = merged.back();
      if (std::fabs(last.t - s.t) <= tol && !(requested && last.sample && s.sample)) {
        if (s.t == t_end || last.t == t_end) last.t = t_end;
        else if (requested && s.sample) last.t = s.t;
        last.sample |= s.sample;
        last.boundary |= s.boundary;
        continue;
      }
    }
    merged.push_back(s);
  }
  return merged;
}

void validate(const Robot& robot, const FourierGait& gait, const SimOptions& opt,
              const TorqueTable* torques) {
  const int n = robot.links();
  if (gait.joints() != n - 1)
    throw std::invalid_argument("gait has " + std::to_string(gait.joints()) + " joints; the " +
                                std::to_string(n) + "-link robot needs " + std::to_string(n - 1));
  if (!(opt.periods > 0) || !std::isfinite(opt.periods) || opt.periods > 1e6)
    throw std::invalid_argument("periods must be in (0, 1e6], got " + std::to_string(opt.periods));
  if (opt.samples_per_period < 1 || opt.samples_per_period > 100000)
    throw std::invalid_argument("samples_per_period must be in [1, 100000], got " +
                                std::to_string(opt.samples_per_period));
  if (!(opt.rtol > 0) || !(opt.rtol < 1) || !std::isfinite(opt.rtol))
    throw std::invalid_argument("rtol must be in (0, 1), got " + std::to_string(opt.rtol));
  if (!(opt.atol > 0) || !std::isfinite(opt.atol))
    throw std::invalid_argument("atol must be finite and > 0, got " + std::to_string(opt.atol));
  if (!std::isfinite(opt.t0)) throw std::invalid_argument("t0 must be finite");
  const double T = gait.period(), t_end = opt.t0 + opt.periods * T;
  for (std::size_t i = 0; i < opt.sample_times.size(); ++i) {
    const double t = opt.sample_times[i];
    if (!std::isfinite(t) || t < opt.t0 - 1e-12 || t > t_end + 1e-12 ||
        (i > 0 && !(t > opt.sample_times[i - 1])))
      throw std::invalid_argument("sample_times must increase strictly within [t0, t0 + periods T]");
  }
  const std::size_t ny = opt.mode == Mode::Prescribed ? 6 : 2 * (n + 2);
  if (!opt.y0.empty()) {
    if (opt.y0.size() != ny)
      throw std::invalid_argument("initial state y0 must have " + std::to_string(ny) + " entries, got " +
                                  std::to_string(opt.y0.size()));
    for (double v : opt.y0)
      if (!std::isfinite(v)) throw std::invalid_argument("initial state y0 must be finite (got NaN/inf)");
  }
  if (opt.mode == Mode::TorqueDriven) {
    if (!torques) throw std::invalid_argument("torque-driven mode needs a torque table");
    torques->validate(n - 1);
  }
  if (opt.integrator == Integrator::Rk4) {
    if (!opt.sample_times.empty())
      throw std::invalid_argument("the RK4 reference samples on its step grid: leave sample_times empty");
    if (opt.rk4_steps_per_period < 1 || opt.rk4_steps_per_period % opt.samples_per_period != 0)
      throw std::invalid_argument("rk4_steps_per_period must be a positive multiple of samples_per_period");
    if (std::fabs(opt.periods - std::round(opt.periods)) > 1e-12)
      throw std::invalid_argument("the RK4 reference needs a whole number of periods");
  }
}

std::vector<double> initial_state(const Robot& robot, const FourierGait& gait, const SimOptions& opt) {
  if (!opt.y0.empty()) return opt.y0;
  if (opt.mode == Mode::Prescribed) return std::vector<double>(6, 0.0);
  const int n = robot.links(), nu = n + 2;
  std::vector<double> th(n - 1), dth(n - 1), ddth(n - 1), y(2 * nu, 0.0);
  gait.eval(opt.t0, th.data(), dth.data(), ddth.data());
  double rate = 0.0;
  for (int k = 0; k < n - 1; ++k) {
    y[3 + k] = th[k];
    rate += dth[k];
    y[nu + 3 + k] = rate;
  }
  return y;
}

// --- CVODE ------------------------------------------------------------------

struct CvodeData {
  System* sys;
  std::string message;
};

int cv_rhs(sunrealtype t, N_Vector y, N_Vector ydot, void* data) {
  auto* d = static_cast<CvodeData*>(data);
  // A non-finite derivative is recoverable once: CVODE retries with a smaller step.
  return d->sys->rhs(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot)) ? 0 : 1;
}

int cv_root(sunrealtype t, N_Vector y, sunrealtype* g, void* data) {
  auto* d = static_cast<CvodeData*>(data);
  d->sys->roots(t, N_VGetArrayPointer(y), g);
  for (int k = 0; k < System::kRoots; ++k)
    if (!std::isfinite(g[k])) return -1;
  return 0;
}

void cv_error_handler(int, const char* module, const char* function, char* msg, void* data) {
  auto* d = static_cast<CvodeData*>(data);
  d->message = std::string(module) + "/" + function + ": " + msg;
}

// What both SUNDIALS drivers share: the context and state vector (freed after the derived class
// has freed its solver memory), the RHS's data, and the one error path of every SUNDIALS call.
class SundialsRun {
 public:
  SundialsRun(const SundialsRun&) = delete;
  SundialsRun& operator=(const SundialsRun&) = delete;
  const double* y() const { return N_VGetArrayPointer(y_); }

 protected:
  using FlagName = char* (*)(long int);
  SundialsRun(System& sys, double t0, const std::vector<double>& y0, const char* solver, FlagName flag_name)
      : data_{&sys, {}}, solver_(solver), flag_name_(flag_name) {
    check(SUNContext_Create(nullptr, &ctx_), "SUNContext_Create", t0);
    y_ = N_VNew_Serial(sys.size(), ctx_);
    if (!y_) fail("N_VNew_Serial returned NULL", t0);
    std::copy(y0.begin(), y0.end(), N_VGetArrayPointer(y_));
  }
  ~SundialsRun() {
    if (y_) N_VDestroy(y_);
    if (ctx_) SUNContext_Free(&ctx_);
  }
  // The flag's name, the solver's own message and the time reached.
  void check(int flag, const char* call, double t) {
    if (flag >= 0) return;
    std::ostringstream os;
    os.precision(10);
    char* name = flag_name_(flag);
    os << solver_ << " failed in " << call << " at t = " << t << " s with " << (name ? name : "?");
    std::free(name);
    if (!data_.message.empty()) os << ": " << data_.message;
    throw SimulationError(os.str(), t);
  }
  [[noreturn]] void fail(const char* what, double t) {
    throw SimulationError(std::string("SUNDIALS: ") + what, t);
  }

  CvodeData data_;
  SUNContext ctx_ = nullptr;
  N_Vector y_ = nullptr;

 private:
  const char* solver_;
  FlagName flag_name_;
};

class Cvode : public SundialsRun {
 public:
  Cvode(System& sys, const SimOptions& opt, double t0, const std::vector<double>& y0)
      : SundialsRun(sys, t0, y0, "CVODE", CVodeGetReturnFlagName) {
    const int n = sys.size();
    mem_ = CVodeCreate(opt.adams ? CV_ADAMS : CV_BDF, ctx_);
    if (!mem_) fail("CVodeCreate returned NULL", t0);
    check(CVodeSetErrHandlerFn(mem_, cv_error_handler, &data_), "CVodeSetErrHandlerFn", t0);
    check(CVodeInit(mem_, cv_rhs, t0, y_), "CVodeInit", t0);
    check(CVodeSetUserData(mem_, &data_), "CVodeSetUserData", t0);
    check(CVodeSStolerances(mem_, opt.rtol, opt.atol), "CVodeSStolerances", t0);
    check(CVodeSetMaxNumSteps(mem_, opt.max_steps_per_output), "CVodeSetMaxNumSteps", t0);
    if (opt.adams) {
      // Non-stiff: fixed-point iteration needs no Jacobian (no extra RHS calls).
      nls_ = SUNNonlinSol_FixedPoint(y_, 0, ctx_);
      if (!nls_) fail("SUNNonlinSol_FixedPoint returned NULL", t0);
      check(CVodeSetNonlinearSolver(mem_, nls_), "CVodeSetNonlinearSolver", t0);
    } else {
      A_ = SUNDenseMatrix(n, n, ctx_);
      if (!A_) fail("SUNDenseMatrix returned NULL", t0);
      ls_ = SUNLinSol_Dense(y_, A_, ctx_);
      if (!ls_) fail("SUNLinSol_Dense returned NULL", t0);
      check(CVodeSetLinearSolver(mem_, ls_, A_), "CVodeSetLinearSolver", t0);
    }
    if (opt.locate_stall) check(CVodeRootInit(mem_, System::kRoots, cv_root), "CVodeRootInit", t0);
  }
  ~Cvode() {
    if (mem_) CVodeFree(&mem_);
    if (ls_) SUNLinSolFree(ls_);
    if (A_) SUNMatDestroy(A_);
    if (nls_) SUNNonlinSolFree(nls_);
  }

  // Advance to tout; returns true when a stall root stopped the step first,
  // with the crossing directions of both switching functions in dir.
  bool advance(double tout, double& t, int* dir) {
    std::fill(dir, dir + System::kRoots, 0);
    const int flag = CVode(mem_, tout, y_, &t, CV_NORMAL);
    if (flag == CV_ROOT_RETURN) {
      check(CVodeGetRootInfo(mem_, dir), "CVodeGetRootInfo", t);
      return true;
    }
    check(flag, "CVode", t);
    return false;
  }
  void reinit(double t) { check(CVodeReInit(mem_, t, y_), "CVodeReInit", t); }
  void counters(long& nfe, long& nst) {
    long int a = 0, b = 0;
    check(CVodeGetNumRhsEvals(mem_, &a), "CVodeGetNumRhsEvals", 0);
    check(CVodeGetNumSteps(mem_, &b), "CVodeGetNumSteps", 0);
    nfe += a;
    nst += b;
  }

 private:
  void* mem_ = nullptr;
  SUNMatrix A_ = nullptr;
  SUNLinearSolver ls_ = nullptr;
  SUNNonlinearSolver nls_ = nullptr;
};

constexpr long kMaxEventsPerStop = 20000;

// A located stall event: the regime taken after it, counted when it changes, and (the first
// 100000) its time and regime code in the result.
void record_event(System& sys, hydro::Regime next, double t, SimResult& res) {
  if (next != sys.regime) ++res.stall_switches;
  if (res.switch_times.size() < 100000) {
    res.switch_times.push_back(t);
    res.switch_regimes.push_back(next == hydro::Regime::Lift ? 0 : next == hydro::Regime::Blend ? 2 : 1);
  }
  sys.regime = next;
}

// --- ARKODE ERKStep (measured alternative) -------------------------------------
// The same Dormand-Prince 5(4) tableau as dopri5, through SUNDIALS' explicit
// Runge-Kutta module with its root finding and a re-initialization at each
// located crossing: the library cost of a one-step method on N_Vectors.

class Arkode : public SundialsRun {
 public:
  Arkode(System& sys, const SimOptions& opt, double t0, const std::vector<double>& y0)
      : SundialsRun(sys, t0, y0, "ARKODE", ERKStepGetReturnFlagName) {
    mem_ = ERKStepCreate(cv_rhs, t0, y_, ctx_);
    if (!mem_) fail("ERKStepCreate returned NULL", t0);
    check(ERKStepSetErrHandlerFn(mem_, cv_error_handler, &data_), "ERKStepSetErrHandlerFn", t0);
    check(ERKStepSetUserData(mem_, &data_), "ERKStepSetUserData", t0);
    check(ERKStepSetTableNum(mem_, ARKODE_DORMAND_PRINCE_7_4_5), "ERKStepSetTableNum", t0);
    check(ERKStepSStolerances(mem_, opt.rtol, opt.atol), "ERKStepSStolerances", t0);
    check(ERKStepSetMaxNumSteps(mem_, opt.max_steps_per_output), "ERKStepSetMaxNumSteps", t0);
    if (opt.locate_stall) check(ERKStepRootInit(mem_, System::kRoots, cv_root), "ERKStepRootInit", t0);
  }
  ~Arkode() {
    if (mem_) ERKStepFree(&mem_);
  }
  bool advance(double tout, double& t, int* dir) {
    std::fill(dir, dir + System::kRoots, 0);
    const int flag = ERKStepEvolve(mem_, tout, y_, &t, ARK_NORMAL);
    if (flag == ARK_ROOT_RETURN) {
      check(ERKStepGetRootInfo(mem_, dir), "ERKStepGetRootInfo", t);
      return true;
    }
    check(flag, "ERKStepEvolve", t);
    return false;
  }
  void reinit(double t) { check(ERKStepReInit(mem_, cv_rhs, t, y_), "ERKStepReInit", t); }
  void counters(long& nfe, long& nst) {
    long int a = 0, b = 0;
    check(ERKStepGetNumRhsEvals(mem_, &a), "ERKStepGetNumRhsEvals", 0);
    check(ERKStepGetNumSteps(mem_, &b), "ERKStepGetNumSteps", 0);
    nfe += a;
    nst += b;
  }

 private:
  void* mem_ = nullptr;
};

// The loop over outputs and located events, for either SUNDIALS module (Cvode, Arkode).
template <class Solver>
void run_sundials(System& sys, const SimOptions& opt, const std::vector<Stop>& stops, std::vector<double> y0,
                  Recorder& rec, std::vector<double>& boundary_x, SimResult& res) {
  sys.regime = opt.locate_stall ? sys.regime_at(opt.t0, y0.data()) : hydro::Regime::Auto;
  Solver cv(sys, opt, opt.t0, y0);
  double t = opt.t0;
  long nfe = 0, nst = 0;
  for (const Stop& s : stops) {
    check_cancel(opt, t);
    if (s.t > t) {
      int dir[System::kRoots] = {0, 0, 0};
      long events = 0;
      while (cv.advance(s.t, t, dir)) {
        check_cancel(opt, t);
        // A chattering pattern that sliding does not capture would restart the
        // solver without end: refuse it with the time reached.
        if (++events > kMaxEventsPerStop)
          throw SimulationError("more than " + std::to_string(kMaxEventsPerStop) +
                                    " stall events before the next output time: the fluke force chatters at t = " +
                                    std::to_string(t) + " s",
                                t);
        record_event(sys, sys.after_root(t, cv.y(), dir), t, res);
        cv.counters(nfe, nst);  // ReInit resets the solver's counters
        cv.reinit(t);
      }
    }
    const double* y = s.t > opt.t0 ? cv.y() : y0.data();
    if (s.sample && (opt.record || s.t >= rec.keep_from)) rec.sample(sys, s.t, y);
    if (s.boundary) boundary_x.push_back(y[0]);
  }
  res.y_end.assign(cv.y(), cv.y() + sys.size());
  cv.counters(nfe, nst);
  res.rhs_evals = nfe;
  res.steps = nst;
}

// --- RK4 reference of the hard switch ----------------------------------------

// The hard switch makes the fluke force chatter from stage to stage while the
// motion slides on the stall boundary, so the loads at a grid point are not
// those that moved the state.  A recorded sample therefore carries the
// stage-weighted (1, 2, 2, 1)/6 averages over the step that starts at it of
// everything affine in the fluke force (u', torques, link loads, power):
// exactly what the RK4 update used.
struct StageAverage {
  std::vector<double> udot, tau, loads;
  double power = 0.0, load_power = 0.0, drag_power = 0.0;
  void clear(const Dynamics& d) {
    udot.assign(d.udot().size(), 0.0);
    tau.assign(d.tau().size(), 0.0);
    loads.assign(d.loads().size(), 0.0);
    power = load_power = drag_power = 0.0;
  }
  void add(const Dynamics& d, double w) {
    for (std::size_t i = 0; i < udot.size(); ++i) udot[i] += w * d.udot()[i];
    for (std::size_t i = 0; i < tau.size(); ++i) tau[i] += w * d.tau()[i];
    for (std::size_t i = 0; i < loads.size(); ++i) loads[i] += w * d.loads()[i];
    power += w * d.joint_power();
    load_power += w * d.load_power();
    drag_power += w * d.drag_power();
  }
  void patch(SimResult& r, int links) const {
    const int s = r.samples - 1, nu = links + 2, nj = links - 1;
    std::copy(udot.begin(), udot.end(), r.udot.begin() + s * nu);
    std::copy(tau.begin(), tau.end(), r.tau.begin() + s * nj);
    for (int i = 0; i < links; ++i) {
      r.link_force[(s * links + i) * 2] = loads[3 * i];
      r.link_force[(s * links + i) * 2 + 1] = loads[3 * i + 1];
      r.link_moment[s * links + i] = loads[3 * i + 2];
    }
    r.power[s] = power;
    r.load_power[s] = load_power;
    r.drag_power[s] = drag_power;
  }
};

void run_rk4(System& sys, const SimOptions& opt, double T, std::vector<double> y, Recorder& rec,
             std::vector<double>& boundary_x, SimResult& res) {
  sys.regime = hydro::Regime::Auto;
  const int n = sys.size();
  const long per = opt.rk4_steps_per_period;
  const long every = per / opt.samples_per_period;
  const long total = std::lround(opt.periods) * per;
  const double h = T / per;
  std::vector<double> k1(n), k2(n), k3(n), k4(n), tmp(n);
  StageAverage avg;
  auto eval = [&](double t, const double* yy, double* out, double w) {
    if (!sys.rhs(t, yy, out))
      throw SimulationError("RK4: non-finite derivative at t = " + std::to_string(t), t);
    avg.add(sys.dyn, w);
  };
  int last_branch = 0;
  for (long step = 0; step <= total; ++step) {
    const double t = opt.t0 + step * h;
    if ((step & 255) == 0) check_cancel(opt, t);
    const bool sampled = step % every == 0 && (opt.record || t >= rec.keep_from);
    if (sampled) rec.sample(sys, t, y.data());
    if (step % per == 0) boundary_x.push_back(y[0]);
    avg.clear(sys.dyn);
    eval(t, y.data(), k1.data(), 1.0 / 6);
    if (step > 0 && sys.dyn.branch() != last_branch) ++res.stall_switches;
    last_branch = sys.dyn.branch();
    for (int i = 0; i < n; ++i) tmp[i] = y[i] + 0.5 * h * k1[i];
    eval(t + 0.5 * h, tmp.data(), k2.data(), 2.0 / 6);
    for (int i = 0; i < n; ++i) tmp[i] = y[i] + 0.5 * h * k2[i];
    eval(t + 0.5 * h, tmp.data(), k3.data(), 2.0 / 6);
    for (int i = 0; i < n; ++i) tmp[i] = y[i] + h * k3[i];
    eval(t + h, tmp.data(), k4.data(), 1.0 / 6);
    if (sampled) avg.patch(res, sys.dyn.links());
    if (step == total) break;  // the last step's stages only complete the final sample
    for (int i = 0; i < n; ++i) y[i] += h / 6.0 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
  }
  res.rhs_evals = 4 * total;
  res.steps = total;
  res.y_end = y;
}

// --- Dormand-Prince 5(4) with dense output (Boost.Odeint) ---------------------

// The last period's figures from the dense output.
struct CycleFigures {
  std::vector<double> lo, hi;  // per joint: least and greatest torque
  double peak_alpha = 0.0;     // max |alpha|
  double energy = 0.0, span = 0.0;
  std::vector<double> amplitude() const {
    std::vector<double> a(lo.size());
    for (std::size_t k = 0; k < a.size(); ++k) a[k] = hi[k] >= lo[k] ? 0.5 * (hi[k] - lo[k]) : 0.0;
    return a;
  }
};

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

// Brent's zero-in on [a, b] (f(a) = fa and f(b) = fb of opposite signs, or
// fb = 0).  Returns the end of the final bracket (width <= tol) on which f has
// the sign of fb or is zero: the state there is past the crossing, so a
// restart from it does not find the same root again.
template <class F>
double bracket_root(F&& f, double a, double b, double fa, double fb, double tol) {
  if (fb == 0) return b;
  const bool new_positive = fb > 0;
  const double eps = std::numeric_limits<double>::epsilon();
  double c = a, fc = fa, d = b - a, e = d;
  for (int it = 0; it < 200; ++it) {
    if ((fb > 0 && fc > 0) || (fb < 0 && fc < 0)) {
      c = a;
      fc = fa;
      d = e = b - a;
    }
    if (std::fabs(fc) < std::fabs(fb)) {
      a = b; b = c; c = a;
      fa = fb; fb = fc; fc = fa;
    }
    const double tol1 = 2 * eps * std::fabs(b) + 0.5 * tol, xm = 0.5 * (c - b);
    if (std::fabs(xm) <= tol1 || fb == 0) break;
    if (std::fabs(e) >= tol1 && std::fabs(fa) > std::fabs(fb)) {
      const double s = fb / fa;
      double p, q;
      if (a == c) {
        p = 2 * xm * s;
        q = 1 - s;
      } else {
        const double qq = fa / fc, r = fb / fc;
        p = s * (2 * xm * qq * (qq - r) - (b - a) * (r - 1));
        q = (qq - 1) * (r - 1) * (s - 1);
      }
      if (p > 0) q = -q;
      else p = -p;
      if (2 * p < std::min(3 * xm * q - std::fabs(tol1 * q), std::fabs(e * q))) {
        e = d;
        d = p / q;
      } else {
        d = xm;
        e = d;
      }
    } else {
      d = xm;
      e = d;
    }
    a = b;
    fa = fb;
    b += std::fabs(d) > tol1 ? d : (xm > 0 ? tol1 : -tol1);
    fb = f(b);
  }
  if (fb == 0 || (fb > 0) == new_positive) return b;
  return c;
}

// Brent's minimization of -f on [a, b] (the greatest value of f there, ends
// excluded; the caller knows f at the ends).
template <class F>
double brent_max(F&& f, double a, double b, double tol) {
  const double cgold = 0.3819660112501051, eps = 1e-10;
  double x = a + cgold * (b - a), w = x, v = x;
  double fx = -f(x), fw = fx, fv = fx, d = 0.0, e = 0.0;
  for (int it = 0; it < 60; ++it) {
    const double xm = 0.5 * (a + b), tol1 = eps * std::fabs(x) + tol / 3, tol2 = 2 * tol1;
    if (std::fabs(x - xm) <= tol2 - 0.5 * (b - a)) break;
    bool golden = true;
    if (std::fabs(e) > tol1) {
      double r = (x - w) * (fx - fv), q = (x - v) * (fx - fw), p = (x - v) * q - (x - w) * r;
      q = 2 * (q - r);
      if (q > 0) p = -p;
      q = std::fabs(q);
      const double etemp = e;
      e = d;
      if (!(std::fabs(p) >= std::fabs(0.5 * q * etemp) || p <= q * (a - x) || p >= q * (b - x))) {
        d = p / q;
        const double u = x + d;
        if (u - a < tol2 || b - u < tol2) d = xm - x >= 0 ? tol1 : -tol1;
        golden = false;
      }
    }
    if (golden) {
      e = x >= xm ? a - x : b - x;
      d = cgold * e;
    }
    const double u = std::fabs(d) >= tol1 ? x + d : x + (d >= 0 ? tol1 : -tol1);
    const double fu = -f(u);
    if (fu <= fx) {
      if (u >= x) a = x;
      else b = x;
      v = w; fv = fw;
      w = x; fw = fx;
      x = u; fx = fu;
    } else {
      if (u < x) a = u;
      else b = u;
      if (fu <= fw || w == x) {
        v = w; fv = fw;
        w = u; fw = fu;
      } else if (fu <= fv || v == x || v == w) {
        v = u; fv = fu;
      }
    }
  }
  return -fx;
}

// The one-step methods behind run_onestep.  A method attempts a step of size
// dt from (t, y, y'); on acceptance it fills (yn, yn') and sets dt to the next
// step's size, on rejection dt to the retry's.  Its Dense (after prepare())
// interpolates the last accepted step.

// Dormand-Prince 5(4): Boost.Odeint's stepper, error control (max norm of
// err / (atol + rtol (|y| + h |y'|))) and dense output (Shampine's 4th-order
// continuous extension, free: it reuses the stages).
template <int NY>
struct OdeintDopri5 {
  using State = std::array<double, NY>;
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
  explicit OdeintDopri5(const SimOptions& opt) : ctrl(Checker(opt.atol, opt.rtol, 1.0, 1.0)) {}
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
  static constexpr double kStagesPerStep = 6;
};

// Dormand-Prince 8(5,3) (Hairer's DOP853, as in SciPy): 12 stages, error
// estimate from the 5th- and 3rd-order embedded pairs (RMS norm of
// err / (atol + rtol max(|y|, |yn|))), 7th-order dense output for 3 more
// stages, computed only for the steps that need it.
template <int NY>
struct Dop853 {
  using State = std::array<double, NY>;
  struct Dense {
    double t0 = 0.0, h = 1.0;
    State y0;
    State F[dop853::kInterpolatorPower];
    void calc(double s, State& out) const {
      const double x = (s - t0) / h;
      out.fill(0.0);
      for (int i = 0; i < dop853::kInterpolatorPower; ++i) {
        const State& Fi = F[dop853::kInterpolatorPower - 1 - i];
        const double m = i % 2 == 0 ? x : 1.0 - x;
        for (int j = 0; j < NY; ++j) out[j] = (out[j] + Fi[j]) * m;
      }
      for (int j = 0; j < NY; ++j) out[j] += y0[j];
    }
  };
  double rtol, atol;
  bool rejected = false, ready = false;
  State K[dop853::kStagesExtended];
  State y1;
  Dense dense;
  explicit Dop853(const SimOptions& opt) : rtol(opt.rtol), atol(opt.atol) {}

  template <class F>
  bool attempt(F& f, double t, const State& y, const State& dy, double& dt, State& yn, State& dyn) {
    using namespace dop853;
    K[0] = dy;
    State tmp;
    for (int s = 1; s < kStages; ++s) {
      for (int j = 0; j < NY; ++j) {
        double acc = 0.0;
        for (int r = 0; r < s; ++r) acc += A[s][r] * K[r][j];
        tmp[j] = y[j] + dt * acc;
      }
      f(tmp, K[s], t + C[s] * dt);
    }
    for (int j = 0; j < NY; ++j) {
      double acc = 0.0;
      for (int r = 0; r < kStages; ++r) acc += B[r] * K[r][j];
      yn[j] = y[j] + dt * acc;
    }
    f(yn, K[kStages], t + dt);
    dyn = K[kStages];
    double e5 = 0.0, e3 = 0.0;
    for (int j = 0; j < NY; ++j) {
      double a5 = 0.0, a3 = 0.0;
      for (int r = 0; r <= kStages; ++r) {
        a5 += E5[r] * K[r][j];
        a3 += E3[r] * K[r][j];
      }
      const double sc = atol + rtol * std::max(std::fabs(y[j]), std::fabs(yn[j]));
      a5 /= sc;
      a3 /= sc;
      e5 += a5 * a5;
      e3 += a3 * a3;
    }
    const double err = (e5 == 0.0 && e3 == 0.0) ? 0.0 : std::fabs(dt) * e5 / std::sqrt((e5 + 0.01 * e3) * NY);
    if (!(err < 1.0)) {
      rejected = true;
      dt *= std::isfinite(err) ? std::max(0.2, 0.9 * std::pow(err, -1.0 / 8)) : 0.2;
      return false;
    }
    double factor = err == 0.0 ? 10.0 : std::min(10.0, 0.9 * std::pow(err, -1.0 / 8));
    if (rejected) factor = std::min(1.0, factor);
    rejected = false;
    dt *= factor;
    return true;
  }
  void accepted(double t, double /*t1*/, double h, const State& y, const State&, const State& yn, const State&) {
    dense.t0 = t;
    dense.h = h;
    dense.y0 = y;
    y1 = yn;
    ready = false;
  }
  template <class F>
  const Dense& prepare(F& f) {
    using namespace dop853;
    if (ready) return dense;
    const double h = dense.h;
    const State& y0 = dense.y0;
    State tmp;
    for (int s = kStages + 1; s < kStagesExtended; ++s) {
      for (int j = 0; j < NY; ++j) {
        double acc = 0.0;
        for (int r = 0; r < s; ++r) acc += A[s][r] * K[r][j];
        tmp[j] = y0[j] + h * acc;
      }
      f(tmp, K[s], dense.t0 + C[s] * h);
    }
    for (int j = 0; j < NY; ++j) {
      const double d = y1[j] - y0[j];
      dense.F[0][j] = d;
      dense.F[1][j] = h * K[0][j] - d;
      dense.F[2][j] = 2 * d - h * (K[kStages][j] + K[0][j]);
    }
    for (int i = 0; i < kInterpolatorPower - 3; ++i)
      for (int j = 0; j < NY; ++j) {
        double acc = 0.0;
        for (int r = 0; r < kStagesExtended; ++r) acc += D[i][r] * K[r][j];
        dense.F[3 + i][j] = h * acc;
      }
    ready = true;
    return dense;
  }
  static constexpr double kStagesPerStep = 12;
};

// One main stepping loop for the one-step methods: the fluke branch frozen
// between located crossings (Brent on the dense output, the step ended at the
// crossing, the method restarted there at no cost), outputs interpolated.
template <int NY, class Method>
void run_onestep(System& sys, const SimOptions& opt, double T, const std::vector<Stop>& stops,
                 const std::vector<double>& y0v, Recorder& rec, std::vector<double>& boundary_x, SimResult& res,
                 CycleFigures* figures) {
  using State = std::array<double, NY>;
  using Dense = typename Method::Dense;
  // One accepted step of the last period: its interpolant and the branch it used.
  struct Segment {
    double lo, hi;  // the part of the step in the last period, up to an event
    Dense dense;
    hydro::Regime regime;
    int surface;
  };
  const char* name = integrator_name(opt.integrator);
  Method method(opt);
  long nfe = 0;
  bool finite = true;
  auto f = [&](const State& y, State& dy, double t) {
    ++nfe;
    if (!sys.rhs(t, y.data(), dy.data())) finite = false;
  };
  State y{}, dy{}, yn{}, dyn{}, yi{};
  std::copy(y0v.begin(), y0v.end(), y.begin());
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
  double g[System::kRoots], gn[System::kRoots], gd[System::kRoots], gdn[System::kRoots];
  sys.cached_roots(g);
  sys.cached_rates(gd);

  std::size_t next = 0;
  auto emit = [&](const Stop& s, const double* ys) {
    if (s.sample && (opt.record || s.t >= rec.keep_from)) rec.sample(sys, s.t, ys);
    if (s.boundary) boundary_x.push_back(ys[0]);
  };
  while (next < stops.size() && stops[next].t <= t) emit(stops[next++], y.data());

  std::vector<Segment> segs;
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
    int dir[System::kRoots] = {0, 0, 0};
    if (opt.locate_stall) {
      double at[System::kRoots];
      const double tol = 100 * std::numeric_limits<double>::epsilon() * (std::fabs(t_new) + (t_new - t));
      // The zero of switching function k in [a, b] (ga, gb of opposite signs), on the dense output.
      auto locate = [&](int k, double a, double b, double ga, double gb) {
        const Dense& dense = method.prepare(f);
        auto phi = [&](double s) {
          dense.calc(s, yi);
          double gg[System::kRoots];
          sys.roots(s, yi.data(), gg);
          return gg[k];
        };
        return bracket_root(phi, a, b, ga, gb, tol);
      };
      for (int k = 0; k < System::kRoots; ++k) {
        at[k] = std::numeric_limits<double>::infinity();
        if (!crosses(g[k], gn[k])) continue;
        at[k] = locate(k, t, t_new, g[k], gn[k]);
        if (at[k] < t_stop) t_stop = at[k];
        event = true;
      }
      // A switching function can dip through zero and back within one step (the
      // solution grazes the stall angle): the cubic Hermite model of g from its
      // values and rates at both ends flags such a step, and g on the dense
      // output at the model's extremum confirms it (then the first crossing is
      // located as usual).  Not while sliding (the exit functions are rates).
      double gx[System::kRoots] = {0, 0, 0};
      if (sys.regime != hydro::Regime::Blend)
        for (int k = 0; k < System::kRoots; ++k) {
          if (crosses(g[k], gn[k]) || g[k] == 0.0) continue;
          const double hs = t_new - t, a0 = g[k], a1 = gd[k] * hs, b0 = gn[k], b1 = gdn[k] * hs;
          const double sx = graze_point(a0, a1, b0, b1);
          if (!(sx > 0.0 && sx < 1.0)) continue;
          const double ts = t + sx * hs;
          method.prepare(f).calc(ts, yi);
          double gg[System::kRoots];
          sys.roots(ts, yi.data(), gg);
          if (!crosses(a0, gg[k])) continue;
          at[k] = locate(k, t, ts, a0, gg[k]);
          gx[k] = gg[k];
          if (at[k] < t_stop) t_stop = at[k];
          event = true;
          ++res.grazes_found;
        }
      if (event)
        for (int k = 0; k < System::kRoots; ++k) {
          if (!(at[k] <= t_stop + tol)) continue;
          const double after = gx[k] != 0.0 ? gx[k] : gn[k];
          dir[k] = after > g[k] ? 1 : -1;
        }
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
    if (figures && t_stop > t_from)
      segs.push_back({std::max(t, t_from), t_stop, method.prepare(f), sys.regime, sys.surface});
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
      std::copy(gn, gn + System::kRoots, g);
      std::copy(gdn, gdn + System::kRoots, gd);
    }
    if (++since_stop > opt.max_steps_per_output)
      fail("more than " + std::to_string(opt.max_steps_per_output) + " steps before the next output time", t);
    if ((steps & 255) == 0) check_cancel(opt, t);
  }
  res.y_end.assign(y.begin(), y.end());
  res.rhs_evals = nfe;
  res.steps = steps;

  if (!figures || segs.empty()) return;
  // Figures of the last period: torques, |alpha| and joint power at both ends
  // and the middle of every step (Simpson's rule for the energy), then the
  // extrema refined on the interpolant (Brent) around the best samples.
  const int nj = sys.dyn.links() - 1, nq = 2 * nj + 1;
  auto value_at = [&](const Segment& sg, double s, double* v) {
    sys.regime = sg.regime;
    sys.surface = sg.surface;
    State ys;
    sg.dense.calc(s, ys);
    sys.rhs(s, ys.data(), sys.scratch.data(), true);
    const Dynamics& d = sys.dyn;
    for (int k = 0; k < nj; ++k) {
      v[k] = d.tau()[k];
      v[nj + k] = -d.tau()[k];
    }
    v[2 * nj] = std::fabs(d.alpha());
    v[2 * nj + 1] = d.joint_power();
  };
  const int nv = nq + 1;
  std::vector<double> vals(segs.size() * 3 * nv);
  std::vector<double> best(nq, -std::numeric_limits<double>::infinity()), worst(nq, std::numeric_limits<double>::infinity());
  figures->energy = figures->span = 0.0;
  for (std::size_t i = 0; i < segs.size(); ++i) {
    const Segment& sg = segs[i];
    double* v = &vals[i * 3 * nv];
    const double w = sg.hi - sg.lo;
    // The step's start is the previous step's end when no event separates them.
    if (i > 0 && segs[i - 1].hi == sg.lo && segs[i - 1].regime == sg.regime && segs[i - 1].surface == sg.surface)
      std::copy(v - nv, v, v);
    else
      value_at(sg, sg.lo, v);
    value_at(sg, sg.lo + 0.5 * w, v + nv);
    value_at(sg, sg.hi, v + 2 * nv);
    figures->energy += w / 6 * (v[nq] + 4 * v[nv + nq] + v[2 * nv + nq]);
    figures->span += w;
    for (int j = 0; j < 3; ++j)
      for (int q = 0; q < nq; ++q) {
        best[q] = std::max(best[q], v[j * nv + q]);
        worst[q] = std::min(worst[q], v[j * nv + q]);
      }
  }
  std::vector<double> scratch(nv);
  for (int q = 0; q < nq; ++q) {
    // The two best local maxima of the samples (within 1% of the range of the
    // best): the parabola through the step's three samples says whether the
    // maximum is inside the step (then Brent on the interpolant around its
    // vertex) or at an end of it (a sample already: the one-sided limit at a
    // stall event, where the torques jump, or the function rises to the end).
    const double margin = 0.01 * (best[q] - worst[q]);
    std::vector<std::pair<double, std::size_t>> cand;  // (value, segment)
    for (std::size_t i = 0; i < segs.size(); ++i) {
      const double* v = &vals[i * 3 * nv];
      const double x = std::max(v[q], std::max(v[nv + q], v[2 * nv + q]));
      if (x >= best[q] - margin) cand.push_back({x, i});
    }
    std::sort(cand.begin(), cand.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
    if (cand.size() > 2) cand.resize(2);
    double top = best[q];
    for (const auto& c : cand) {
      const Segment& sg = segs[c.second];
      const double* v = &vals[c.second * 3 * nv];
      const double y0 = v[q], y1 = v[nv + q], y2 = v[2 * nv + q], w = sg.hi - sg.lo;
      const double curv = y0 - 2 * y1 + y2;
      if (!(w > 0) || !(curv < 0)) continue;  // no interior maximum
      const double vertex = sg.lo + 0.5 * w + 0.25 * w * (y0 - y2) / curv;
      if (!(vertex > sg.lo && vertex < sg.hi)) continue;
      const double a = std::max(sg.lo, vertex - 0.25 * w), b = std::min(sg.hi, vertex + 0.25 * w);
      auto fq = [&](double s) {
        value_at(sg, s, scratch.data());
        return scratch[q];
      };
      top = std::max(top, brent_max(fq, a, b, 1e-8 * T));
    }
    best[q] = top;
  }
  figures->lo.assign(nj, 0.0);
  figures->hi.assign(nj, 0.0);
  for (int k = 0; k < nj; ++k) {
    figures->hi[k] = best[k];
    figures->lo[k] = -best[nj + k];
  }
  figures->peak_alpha = best[2 * nj];
}

void summarize(SimResult& r, const SimOptions& opt, const std::vector<double>& boundary_x, int links,
               const CycleFigures* dense) {
  const double T = r.period;
  r.period_mean_speed.clear();
  for (std::size_t k = 1; k < boundary_x.size(); ++k)
    r.period_mean_speed.push_back((boundary_x[k] - boundary_x[k - 1]) / T);
  const double x0 = boundary_x.empty() ? 0.0 : boundary_x.front();
  r.mean_speed = (r.y_end[0] - x0) / r.duration;
  // Settle time against the last period's speed (the sweep and the steady
  // solver's callers measure it against the limit cycle's with settle_time()).
  r.settle_time = r.period_mean_speed.empty() ? opt.t0
                                              : settle_time(r.period_mean_speed, T, opt.t0, r.period_mean_speed.back());
  // Last-period figures from the recorded samples.
  const int nj = links - 1;
  r.torque_amplitude.assign(nj, 0.0);
  r.mean_power = 0.0;
  const double t_end = opt.t0 + r.duration, t_from = t_end - T - 1e-9 * T;
  if (dense && r.duration >= T * (1 - 1e-9) && dense->span > 0) {
    r.torque_amplitude = dense->amplitude();
    r.mean_power = dense->energy / dense->span;
    r.peak_alpha = dense->peak_alpha;
    return;
  }
  if (r.samples == 0 || r.t.back() < t_end - 1e-9 * T || r.t.front() > t_from + 2e-9 * T) {
    // The samples do not span the last period: no amplitude to report.
    r.torque_amplitude.assign(nj, std::numeric_limits<double>::quiet_NaN());
    r.mean_power = std::numeric_limits<double>::quiet_NaN();
    r.peak_alpha = std::numeric_limits<double>::quiet_NaN();
    return;
  }
  std::vector<double> lo(nj, 1e300), hi(nj, -1e300);
  double energy = 0.0, span = 0.0;
  r.peak_alpha = 0.0;
  for (int s = 0; s < r.samples; ++s) {
    if (r.t[s] < t_from) continue;
    r.peak_alpha = std::max(r.peak_alpha, std::fabs(r.alpha[s]));
    for (int k = 0; k < nj; ++k) {
      lo[k] = std::min(lo[k], r.tau[s * nj + k]);
      hi[k] = std::max(hi[k], r.tau[s * nj + k]);
    }
    if (s > 0 && r.t[s - 1] >= t_from) {
      const double dt = r.t[s] - r.t[s - 1];
      energy += 0.5 * dt * (r.power[s] + r.power[s - 1]);
      span += dt;
    }
  }
  for (int k = 0; k < nj; ++k) r.torque_amplitude[k] = hi[k] >= lo[k] ? 0.5 * (hi[k] - lo[k]) : 0.0;
  r.mean_power = span > 0 ? energy / span : 0.0;
}

}  // namespace

SimResult simulate(const Robot& robot, const FourierGait& gait, const SimOptions& opt,
                   const TorqueTable* torques) {
  validate(robot, gait, opt, torques);
  const auto wall0 = std::chrono::steady_clock::now();
  SimResult res;
  res.links = robot.links();
  res.period = gait.period();
  res.duration = opt.periods * res.period;
  System sys(robot, gait, opt, torques);
  Recorder rec(res, opt.t0 + res.duration - res.period * (1 + 1e-9));
  std::vector<double> boundary_x;
  std::vector<double> y0 = initial_state(robot, gait, opt);
  CycleFigures figures;
  CycleFigures* dense = nullptr;
  if (opt.integrator == Integrator::Cvode) {
    run_sundials<Cvode>(sys, opt, build_stops(opt, res.period), y0, rec, boundary_x, res);
  } else if (opt.integrator == Integrator::Arkode) {
    run_sundials<Arkode>(sys, opt, build_stops(opt, res.period), y0, rec, boundary_x, res);
  } else if (opt.integrator == Integrator::Rk4) {
    run_rk4(sys, opt, res.period, y0, rec, boundary_x, res);
  } else {
    if (opt.dense_figures) dense = &figures;
    const std::vector<Stop> stops = build_stops(opt, res.period);
    const bool dop = opt.integrator == Integrator::Dop853;
    switch (sys.size()) {
#define RD_ONESTEP(NY)                                                                          \
  case NY:                                                                                      \
    if (dop) run_onestep<NY, Dop853<NY>>(sys, opt, res.period, stops, y0, rec, boundary_x, res, dense); \
    else run_onestep<NY, OdeintDopri5<NY>>(sys, opt, res.period, stops, y0, rec, boundary_x, res, dense); \
    break;
      RD_ONESTEP(6) RD_ONESTEP(8) RD_ONESTEP(10) RD_ONESTEP(12) RD_ONESTEP(14) RD_ONESTEP(16) RD_ONESTEP(18)
      RD_ONESTEP(20)
#undef RD_ONESTEP
      default:
        throw std::invalid_argument(std::string(integrator_name(opt.integrator)) +
                                    " is compiled for states of 6 to 20 entries (torque-driven chains of 2 to 8 links); "
                                    "use integrator 'cvode' for this one (" + std::to_string(sys.size()) + ")");
    }
  }
  summarize(res, opt, boundary_x, robot.links(), dense);
  res.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return res;
}

}  // namespace robodolphin
