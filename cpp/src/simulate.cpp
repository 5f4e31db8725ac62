#include "robodolphin/simulate.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <sstream>

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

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

namespace {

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
  void roots(double t, const double* y, double* g) {
    if (regime == R::Blend) {
      branch_rates(t, y, surface);
      g[0] = gdot_a;
      g[1] = gdot_b;
      g[2] = 1.0;
      return;
    }
    stall(t, y, g);
    for (int k = 0; k < 3; ++k)
      if (kSurface[k].a != regime && kSurface[k].b != regime) g[k] = 1.0;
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

class Cvode {
 public:
  Cvode(System& sys, const SimOptions& opt, double t0, const std::vector<double>& y0) : data_{&sys, {}} {
    check(SUNContext_Create(nullptr, &ctx_), "SUNContext_Create", t0);
    const int n = sys.size();
    y_ = N_VNew_Serial(n, ctx_);
    if (!y_) fail("N_VNew_Serial returned NULL", t0);
    std::copy(y0.begin(), y0.end(), N_VGetArrayPointer(y_));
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
  Cvode(const Cvode&) = delete;
  Cvode& operator=(const Cvode&) = delete;
  ~Cvode() {
    if (mem_) CVodeFree(&mem_);
    if (ls_) SUNLinSolFree(ls_);
    if (A_) SUNMatDestroy(A_);
    if (nls_) SUNNonlinSolFree(nls_);
    if (y_) N_VDestroy(y_);
    if (ctx_) SUNContext_Free(&ctx_);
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
  const double* y() const { return N_VGetArrayPointer(y_); }
  void counters(long& nfe, long& nst) {
    long int a = 0, b = 0;
    check(CVodeGetNumRhsEvals(mem_, &a), "CVodeGetNumRhsEvals", 0);
    check(CVodeGetNumSteps(mem_, &b), "CVodeGetNumSteps", 0);
    nfe += a;
    nst += b;
  }

 private:
  // The one error path of every SUNDIALS call: the flag's name, CVODE's own
  // message and the time reached.
  void check(int flag, const char* call, double t) {
    if (flag >= 0) return;
    std::ostringstream os;
    os.precision(10);
    char* name = CVodeGetReturnFlagName(flag);
    os << "CVODE failed in " << call << " at t = " << t << " s with " << (name ? name : "?");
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
  void* mem_ = nullptr;
  SUNMatrix A_ = nullptr;
  SUNLinearSolver ls_ = nullptr;
  SUNNonlinearSolver nls_ = nullptr;
};

constexpr long kMaxEventsPerStop = 20000;

void run_cvode(System& sys, const SimOptions& opt, const std::vector<Stop>& stops,
               std::vector<double> y0, Recorder& rec, std::vector<double>& boundary_x, SimResult& res) {
  sys.regime = opt.locate_stall ? sys.regime_at(opt.t0, y0.data()) : hydro::Regime::Auto;
  Cvode cv(sys, opt, opt.t0, y0);
  double t = opt.t0;
  long nfe = 0, nst = 0;
  for (const Stop& s : stops) {
    if (s.t > t) {
      int dir[System::kRoots] = {0, 0, 0};
      long events = 0;
      while (cv.advance(s.t, t, dir)) {
        // A chattering pattern that sliding does not capture would restart the
        // solver without end: refuse it with the time reached.
        if (++events > kMaxEventsPerStop)
          throw SimulationError("more than " + std::to_string(kMaxEventsPerStop) +
                                    " stall events before the next output time: the fluke force chatters at t = " +
                                    std::to_string(t) + " s",
                                t);
        const hydro::Regime next = sys.after_root(t, cv.y(), dir);
        if (next != sys.regime) ++res.stall_switches;
        if (res.switch_times.size() < 100000) {
          res.switch_times.push_back(t);
          res.switch_regimes.push_back(next == hydro::Regime::Lift ? 0 : next == hydro::Regime::Blend ? 2 : 1);
        }
        sys.regime = next;
        cv.counters(nfe, nst);  // ReInit resets CVODE's counters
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

void summarize(SimResult& r, const SimOptions& opt, const std::vector<double>& boundary_x, int links) {
  const double T = r.period;
  r.period_mean_speed.clear();
  for (std::size_t k = 1; k < boundary_x.size(); ++k)
    r.period_mean_speed.push_back((boundary_x[k] - boundary_x[k - 1]) / T);
  const double x0 = boundary_x.empty() ? 0.0 : boundary_x.front();
  r.mean_speed = (r.y_end[0] - x0) / r.duration;
  // Settle time: start of the first whole period from which every period's mean
  // speed stays within max(1% of the last period's, 1e-4 m/s) of the last one.
  r.settle_time = opt.t0;
  if (!r.period_mean_speed.empty()) {
    const double last = r.period_mean_speed.back();
    const double tol = std::max(0.01 * std::fabs(last), 1e-4);
    std::size_t k = r.period_mean_speed.size();
    while (k > 0 && std::fabs(r.period_mean_speed[k - 1] - last) <= tol) --k;
    r.settle_time = opt.t0 + k * T;
  }
  // Last-period figures from the recorded samples.
  const int nj = links - 1;
  r.torque_amplitude.assign(nj, 0.0);
  r.mean_power = 0.0;
  const double t_end = opt.t0 + r.duration, t_from = t_end - T - 1e-9 * T;
  if (r.samples == 0 || r.t.back() < t_end - 1e-9 * T || r.t.front() > t_from + 2e-9 * T) {
    // The samples do not span the last period: no amplitude to report.
    r.torque_amplitude.assign(nj, std::numeric_limits<double>::quiet_NaN());
    r.mean_power = std::numeric_limits<double>::quiet_NaN();
    return;
  }
  std::vector<double> lo(nj, 1e300), hi(nj, -1e300);
  double energy = 0.0, span = 0.0;
  for (int s = 0; s < r.samples; ++s) {
    if (r.t[s] < t_from) continue;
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
  if (opt.integrator == Integrator::Cvode)
    run_cvode(sys, opt, build_stops(opt, res.period), y0, rec, boundary_x, res);
  else
    run_rk4(sys, opt, res.period, y0, rec, boundary_x, res);
  summarize(res, opt, boundary_x, robot.links());
  res.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return res;
}

}  // namespace robodolphin
