#include "robodolphin/steady.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include <Eigen/Dense>

#include "robodolphin/cpg.hpp"
#include "floquet_fill.hpp"
#include "robodolphin/floquet.hpp"
#include "robodolphin/integrator.hpp"
#include "section.hpp"

namespace robodolphin {
namespace {

// Prescribed mode: z = (theta_1, u_1, u_2, u_3), x and y being cyclic; fixed at compile time (the
// sweeps' path).  Tracking mode: z = the tracking state without x, y and the energy quadratures.
constexpr int kZ = 4;
constexpr double kMaxStep = 0.5;
constexpr int kBroydenSteps = 8;
constexpr int kFlowChunk = 30;
// The section's floor (docs/model.md §8.2): a one-period change below max(kSettledFactor tol,
// kSettledFloor) counts as near a periodic orbit (the rest of the rule: section.hpp).
constexpr double kSettledFactor = 1e3, kSettledFloor = 1e-5;

// The entries of z for a robot: kZ, or the tracking state's (q, u, actuator states) less x and y.
int z_size(const Robot& robot) {
  if (!robot.tracking()) return kZ;
  int states = 0;
  for (const auto& a : robot.actuators()) states += a->states();
  return 2 * (robot.links() + 2) - 2 + states;
}

template <int NZ>
struct PeriodMap {
  using Vec = Eigen::Matrix<double, NZ, 1>;
  const Robot& robot;
  const FourierGait& gait;
  SimOptions opt;
  int nz;
  long rhs_evals = 0;
  double periods = 0.0;

  PeriodMap(const Robot& r, const FourierGait& g, const SteadyOptions& so, int n) : robot(r), gait(g), nz(n) {
    opt.periods = 1.0;
    opt.samples_per_period = 1;
    opt.rtol = so.rtol;
    opt.atol = so.atol;
    opt.record = false;
    opt.integrator = so.integrator;
    opt.cancel = so.cancel;
    opt.dense_figures = false;  // the one-period maps need no figures
  }

  SimResult run(const double* z, double n_periods, bool record, int samples, bool figures = false) {
    SimOptions o = opt;
    o.periods = n_periods;
    o.record = record;
    o.samples_per_period = samples;
    o.dense_figures = figures;
    o.y0.assign(2 + nz, 0.0);
    std::copy(z, z + nz, o.y0.begin() + 2);
    SimResult r = simulate(robot, gait, o);
    rhs_evals += r.rhs_evals;
    periods += n_periods;
    return r;
  }

  // P(z); x_end: when given, the distance swum over the period (x(T) from x(0) = 0), m.
  Vec map(const Vec& z, double* x_end = nullptr) {
    const SimResult r = run(z.data(), 1.0, false, 1);
    if (x_end) *x_end = r.y_end[0];
    return Eigen::Map<const Vec>(r.y_end.data() + 2, nz);
  }
};

template <class V>
double max_abs(const V& v) { return v.cwiseAbs().maxCoeff(); }

// Forward-difference Jacobian of R(z) = P(z) - z, given R at z.
template <int NZ>
Eigen::Matrix<double, NZ, NZ> jacobian(PeriodMap<NZ>& pm, const typename PeriodMap<NZ>::Vec& z,
                                        const typename PeriodMap<NZ>::Vec& R, double step) {
  Eigen::Matrix<double, NZ, NZ> J(pm.nz, pm.nz);
  for (int j = 0; j < pm.nz; ++j) {
    typename PeriodMap<NZ>::Vec zj = z;
    const double h = step * std::max(1.0, std::fabs(z[j]));
    zj[j] += h;
    J.col(j) = ((pm.map(zj) - zj) - R) / h;
  }
  return J;
}


// Figures of merit from the converged cycle's period (docs/model.md §8).
void figures_of_merit(const SimResult& c, SteadyResult& out) {
  out.mean_positive_power = c.mean_positive_power;
  out.mean_absolute_power = c.mean_absolute_power;
  out.tip_excursion = c.tip_excursion;
  out.fluke_thrust = c.fluke_thrust;
  const double U = out.mean_speed;
  if (U != 0.0) out.strouhal = c.tip_excursion / (c.period * std::fabs(U));
  if (out.mean_power > 0.0) out.froude_efficiency = c.fluke_thrust * U / out.mean_power;
}

// The monodromy at the converged z and its multipliers (docs/model.md §8.1), at the Floquet
// tolerances.  The maps' cost is kept apart from the solve's (floquet_rhs_evals).
template <int NZ>
void add_floquet(const Robot& robot, const FourierGait& gait, const SteadyOptions& so, int nz, SteadyResult& out) {
  using Vec = typename PeriodMap<NZ>::Vec;
  SteadyOptions fo = so;
  fo.rtol = so.floquet_rtol;
  fo.atol = so.floquet_atol;
  PeriodMap<NZ> fm(robot, gait, fo, nz);
  set_floquet(
      out,
      [&fm, nz](const double* a, double* b) {
        const Vec P = fm.map(Eigen::Map<const Vec>(a, nz));
        std::copy(P.data(), P.data() + nz, b);
      },
      nz, so);
  out.floquet_rhs_evals = fm.rhs_evals;
}

// The indices of the speeds within z (the section's growth test): (u_1, u_2, u_3), or in the
// tracking mode the chain's N + 2 speeds after its N angles.
std::vector<int> section_speeds(const Robot& robot) {
  if (!robot.tracking()) return {1, 2, 3};
  std::vector<int> speeds;
  const int n = robot.links();
  for (int i = 0; i < n + 2; ++i) speeds.push_back(n + i);
  return speeds;
}

// The Poincare section of W periods of flow from `from`: the iterates z_0..z_W into zs and the
// per-period speeds into v.  Stops early (returning false) at a non-finite iterate, or, when
// near > 0, at the first one-period change below it (a flow that comes near a fixed point cannot
// be no-periodic-orbit, docs/model.md §8.2 rule 3).  SimulationError passes through.
template <int NZ>
bool record_section(PeriodMap<NZ>& pm, const typename PeriodMap<NZ>::Vec& from, double T, int W, double near,
                    std::vector<double>& zs, std::vector<double>& v) {
  const int nz = pm.nz;
  zs.assign((W + 1) * nz, 0.0);
  v.assign(W, 0.0);
  typename PeriodMap<NZ>::Vec z = from;
  std::copy(z.data(), z.data() + nz, zs.begin());
  for (int k = 0; k < W; ++k) {
    double x = 0.0;
    const typename PeriodMap<NZ>::Vec Pz = pm.map(z, &x);
    v[k] = x / T;
    std::copy(Pz.data(), Pz.data() + nz, zs.begin() + (k + 1) * nz);
    if (!std::isfinite(max_abs(Pz))) return false;
    if (near > 0 && max_abs(Pz - z) < near) return false;
    z = Pz;
  }
  return true;
}

// After a solve that did not converge: section_periods more periods of flow from where the
// flow was going, their Poincare section and speed spectrum, and the rule of docs/model.md
// §8.2: no-periodic-orbit when the motion stays bounded and keeps moving (its one-period
// change never comes near a fixed point and does not shrink), and Newton came nowhere near one
// either; otherwise the solve stays failed, with the reason added to its message.
template <int NZ>
void classify(PeriodMap<NZ>& pm, const SteadyOptions& so, const typename PeriodMap<NZ>::Vec& from, double T,
              SteadyResult& out) {
  const int W = so.section_periods;
  std::vector<double> zs, v;
  try {
    record_section(pm, from, T, W, 0.0, zs, v);
  } catch (const SimulationError& e) {
    if (so.cancel && so.cancel->load()) throw;
    out.message += std::string(" (the flow after it failed: ") + e.what() + ")";
    return;
  }
  const double floor = std::max(kSettledFactor * so.tol, kSettledFloor);
  const SectionEvidence e = analyze_section(zs, pm.nz, v, section_speeds(pm.robot), floor);
  record_evidence(e, W, out);
  if (const char* why = not_orbitless(e, out.best_residual, floor)) {
    char buf[400];
    std::snprintf(buf, sizeof buf, " (%s: best residual %.3g, smallest one-period change %.3g then %.3g over %d periods)",
                  why, out.best_residual, e.min_change_first, e.min_change_second, W);
    out.message += buf;
    return;
  }
  record_no_orbit(e, W, out);
}

// The early verdict (docs/model.md §8.2): after the first Newton attempt failed, the same
// section and rule, the solve's least residual so far standing for its best.  True (out holds
// the verdict and its evidence) when the rule says no-periodic-orbit; false, out untouched, when
// it does not (the section stops at the first one-period change below the floor, a failed or
// non-finite flow), and the solve goes on as if the section had not been read.
template <int NZ>
bool early_verdict(PeriodMap<NZ>& pm, const SteadyOptions& so, const typename PeriodMap<NZ>::Vec& from, double T,
                   double lowest, SteadyResult& out) {
  const double floor = std::max(kSettledFactor * so.tol, kSettledFloor);
  if (lowest < floor) return false;  // rule 2 already fails
  const int W = so.section_periods;
  std::vector<double> zs, v;
  try {
    if (!record_section(pm, from, T, W, floor, zs, v)) return false;
  } catch (const SimulationError&) {
    if (so.cancel && so.cancel->load()) throw;
    return false;
  }
  const SectionEvidence e = analyze_section(zs, pm.nz, v, section_speeds(pm.robot), floor);
  if (not_orbitless(e, lowest, floor)) return false;
  out.best_residual = lowest;
  record_evidence(e, W, out);
  record_no_orbit(e, W, out);
  return true;
}
template <int NZ>
SteadyResult solve(const Robot& robot, const FourierGait& gait, const SteadyOptions& so,
                   const std::vector<double>* guess, const std::vector<double>* jacobian0, int nz);

}  // namespace

const char* status_name(SteadyStatus s) {
  switch (s) {
    case SteadyStatus::Newton: return "newton";
    case SteadyStatus::Integration: return "integration";
    case SteadyStatus::NoPeriodicOrbit: return "no-periodic-orbit";
    default: return "failed";
  }
}

void validate(const SteadyOptions& o) {
  if (!(o.rtol > 0 && o.rtol < 1)) throw std::invalid_argument("steady rtol must be in (0, 1)");
  if (!(o.atol > 0) || !std::isfinite(o.atol)) throw std::invalid_argument("steady atol must be > 0");
  if (!(o.newton_start > 0) || !std::isfinite(o.newton_start))
    throw std::invalid_argument("newton_start must be > 0");
  if (!(o.tol > 0) || !std::isfinite(o.tol)) throw std::invalid_argument("steady tol must be > 0");
  if (o.max_newton < 0 || o.fallback_periods < 0) throw std::invalid_argument("iteration limits must be >= 0");
  if (!(o.fd_step > 0 && o.fd_step < 0.1)) throw std::invalid_argument("fd_step must be in (0, 0.1)");
  if (o.samples_per_period < 2) throw std::invalid_argument("samples_per_period must be >= 2");
  if (!(o.floquet_step > 0 && o.floquet_step < 0.1)) throw std::invalid_argument("floquet_step must be in (0, 0.1)");
  if (!(o.floquet_rtol > 0 && o.floquet_rtol < 1)) throw std::invalid_argument("floquet_rtol must be in (0, 1)");
  if (!(o.floquet_atol > 0) || !std::isfinite(o.floquet_atol)) throw std::invalid_argument("floquet_atol must be > 0");
  if (!(o.floquet_margin >= 0 && o.floquet_margin < 1)) throw std::invalid_argument("floquet_margin must be in [0, 1)");
  if (o.section_periods != 0 && (o.section_periods < 16 || o.section_periods > 100000))
    throw std::invalid_argument("section_periods must be 0 or in [16, 100000]");
  if (o.tracking_samples < 8 || o.tracking_samples > 100000)
    throw std::invalid_argument("tracking_samples must be in [8, 100000]");
  if (!integrator(o.integrator).steady)
    throw std::invalid_argument("the steady solver needs " + integrator_names(true) + ", not '" + o.integrator +
                                "'");
}

int steady_size(const Robot& robot) { return z_size(robot); }

SteadyResult steady_state(const Robot& robot, const FourierGait& gait, const SteadyOptions& so,
                          const std::vector<double>* guess, const std::vector<double>* jacobian0) {
  validate(so);
  if (gait.joints() != robot.links() - 1) throw std::invalid_argument("gait joint count does not match the robot");
  // A CPG gait's periodic orbit has the CPG at its locked state (docs/model.md §18.4): every
  // period map starts it there at t = 0 and integrates it beside the chain, z the chain's.
  if (gait.cpg() && gait.cpg()->start() != CpgStart::Locked)
    return steady_state(robot, FourierGait::from_cpg(gait.cpg()->with_start(CpgStart::Locked)), so, guess, jacobian0);
  const int nz = z_size(robot);
  if (guess && guess->size() != static_cast<std::size_t>(nz)) {
    if (!robot.tracking()) throw std::invalid_argument("steady-state guess needs (theta_1, u_1, u_2, u_3)");
    throw std::invalid_argument("steady-state guess needs the " + std::to_string(nz) +
                                " entries of the tracking state without x, y and the energies");
  }
  if (!robot.tracking()) return solve<kZ>(robot, gait, so, guess, jacobian0, nz);
  std::vector<double> rest;
  if (!guess) {
    // The state from rest (docs/model.md §4.1) without x, y: the joints on the gait at t = 0.
    const int n = robot.links(), nu = n + 2;
    std::vector<double> th(n - 1), dth(n - 1), ddth(n - 1);
    gait.eval(0.0, th.data(), dth.data(), ddth.data());
    rest.assign(nz, 0.0);
    double rate = 0.0;
    for (int k = 0; k < n - 1; ++k) {
      rest[1 + k] = th[k];
      rate += dth[k];
      rest[nu - 2 + 3 + k] = rate;
    }
    guess = &rest;
  }
  return solve<Eigen::Dynamic>(robot, gait, so, guess, jacobian0, nz);
}

namespace {

template <int NZ>
SteadyResult solve(const Robot& robot, const FourierGait& gait, const SteadyOptions& so,
                   const std::vector<double>* guess, const std::vector<double>* jacobian0, int nz) {
  using Vec = Eigen::Matrix<double, NZ, 1>;
  using Mat = Eigen::Matrix<double, NZ, NZ>;
  using MatR = Eigen::Matrix<double, NZ, NZ, (NZ == 1 ? Eigen::ColMajor : Eigen::RowMajor)>;
  SteadyResult out;
  PeriodMap<NZ> pm(robot, gait, so, nz);
  Vec z = Vec::Zero(nz);
  try {
    if (guess)
      for (int i = 0; i < nz; ++i) z[i] = (*guess)[i];
    // Follow the flow period by period until the one-period change is small
    // enough for Newton (its basin here is ~0.04 in z while the slowest mode
    // contracts by only ~0.86 per period, so the change underestimates the
    // distance ~7x), then Newton on R(z) = P(z) - z with a forward-difference
    // Jacobian and backtracking on |R|: the map is only piecewise smooth
    // (stall switches, sliding).  A failed Newton resumes the flow with a
    // stricter start threshold.
    Vec Pz = pm.map(z), R = Pz - z;
    double res = max_abs(R), start = so.newton_start;
    double lowest = res;  // the least residual reached, flow or Newton
    Vec flow_next = Pz;   // where the flow goes next (the section continues it)
    MatR last_J = MatR::Zero(nz, nz);
    bool by_newton = false;
    int flowed = 0, it = 0, attempts = 0;
    bool early = false;  // the early verdict: no periodic orbit after the first attempt
    int chunk_len = kFlowChunk;
    while (res > so.tol) {
      // Flow at most chunk_len periods before trying Newton anyway: a cycle
      // that attracts slowly, or not at all (Newton also finds an unstable
      // one), would otherwise never get its Newton attempt.  Each failed
      // attempt doubles the next stretch of flow: where the map is too kinked
      // for Newton (sliding entries), the flow is what converges.
      for (int chunk = 0; res > start && chunk < chunk_len && flowed < so.fallback_periods; ++chunk) {
        z = Pz;
        Pz = pm.map(z);
        R = Pz - z;
        res = max_abs(R);
        lowest = std::min(lowest, res);
        flow_next = Pz;
        ++flowed;
      }
      if (res <= so.tol) break;
      // Broyden's method from a forward-difference Jacobian: one map per step
      // after the first.  Steps may raise |R| for a while (the slow mode makes
      // the map nearly singular and a first step often overshoots, then
      // recovers); the best state is kept, and the Jacobian is rebuilt there
      // when two steps in a row end far above the best residual.
      Mat J;
      if (jacobian0 && jacobian0->size() == static_cast<std::size_t>(nz) * nz && it == 0) {
        J = Eigen::Map<const MatR>(jacobian0->data(), nz, nz);
      } else {
        J = jacobian(pm, z, R, so.fd_step);
      }
      Vec best_z = z, best_P = Pz;
      Mat best_J = J;  // the Jacobian that goes with best_z (warm starts)
      double best = res;
      int bad = 0;
      for (int k = 0; k < so.max_newton && res > so.tol; ++k, ++it) {
        Vec dz = J.fullPivLu().solve(-R);
        const double big = max_abs(dz);
        if (!std::isfinite(big)) break;
        if (big > kMaxStep) dz *= kMaxStep / big;  // trust region
        Vec zn, Pn;
        bool ok = false;
        for (int ls = 0; ls < 8 && !ok; ++ls, dz *= 0.5) {
          zn = z + dz;
          try {
            Pn = pm.map(zn);
            ok = std::isfinite(max_abs(Pn));
          } catch (const SimulationError&) {
            ok = false;  // a trial state the integrator cannot follow: shorten the step
          }
        }
        if (!ok) break;
        const Vec Rn = Pn - zn, step = zn - z;
        if (k < kBroydenSteps)
          J += ((Rn - R) - J * step) * step.transpose() / step.squaredNorm();
        else
          J = jacobian(pm, zn, Rn, so.fd_step);  // Broyden stalled: full Newton
        z = zn;
        Pz = Pn;
        R = Rn;
        res = max_abs(R);
        lowest = std::min(lowest, res);
        if (res < best) {
          best = res;
          best_z = z;
          best_P = Pz;
          best_J = J;
          bad = 0;
        } else if (k < kBroydenSteps && res > 4 * best && ++bad >= 2) {
          z = best_z;
          Pz = best_P;
          R = Pz - z;
          res = best;
          J = best_J = jacobian(pm, z, R, so.fd_step);
          bad = 0;
        }
      }
      if (res > best) {
        z = best_z;
        Pz = best_P;
        R = Pz - z;
        res = best;
        J = best_J;
      }
      last_J = J;
      if (res <= so.tol) by_newton = true;
      if (res <= so.tol || flowed >= so.fallback_periods) break;
      // The first attempt failed and the solve would go on: read the section now (docs/model.md
      // §8.2, the early verdict).  A motion that does not settle is told here instead of after
      // fallback_periods of flow; any other flow leaves the solve to go on exactly as before.
      if (++attempts == 1 && so.early_verdict && so.section_periods > 0 &&
          early_verdict(pm, so, flow_next, gait.period(), lowest, out)) {
        early = true;
        break;
      }
      chunk_len *= 2;
      start /= 4;
      if (start < so.tol) start = so.tol;
    }
    out.iterations = it;
    out.residual = res;
    out.best_residual = lowest;
    out.z.assign(z.data(), z.data() + nz);
    if (last_J.squaredNorm() > 0) out.jacobian.assign(last_J.data(), last_J.data() + nz * nz);
    if (res <= so.tol) {
      out.status = by_newton ? SteadyStatus::Newton : SteadyStatus::Integration;
      // Cycle figures from one period on the converged cycle: the one-step
      // methods from their dense output, CVODE from recorded samples.
      const bool dense = integrator(so.integrator).dense_output;
      // A tracking cycle also needs its samples for the tracking figures.
      const int samples = robot.tracking() ? std::max(so.tracking_samples, dense ? 1 : so.samples_per_period)
                          : dense         ? 1
                                          : so.samples_per_period;
      const SimResult c = pm.run(z.data(), 1.0, !dense, samples, dense);
      out.mean_speed = c.mean_speed;
      out.mean_u2 = c.y_end[1] / c.duration;  // y is cyclic: exact cycle average of u_2
      out.peak_alpha = c.peak_alpha;
      out.torque_amplitude = c.torque_amplitude;
      out.mean_power = c.mean_power;
      out.tracking = c.tracking;
      figures_of_merit(c, out);
      if (so.floquet) add_floquet<NZ>(robot, gait, so, nz, out);
    } else if (early) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "; read after the first Newton attempt (%d periods of flow, %d Newton steps)",
                    flowed, it);
      out.message += buf;
    } else {
      out.status = SteadyStatus::Failed;
      char buf[160];
      std::snprintf(buf, sizeof buf, "no periodic steady state: residual %.3g after %d periods of flow and %d Newton steps",
                    res, flowed, it);
      out.message = buf;
      out.best_residual = lowest;
      if (so.section_periods > 0) classify(pm, so, flow_next, gait.period(), out);
    }
  } catch (const SimulationError& e) {
    out.status = SteadyStatus::Failed;
    out.message = e.what();
    out.residual = std::numeric_limits<double>::quiet_NaN();
  }
  out.rhs_evals = pm.rhs_evals;
  out.periods_integrated = pm.periods;
  return out;
}

}  // namespace
}  // namespace robodolphin
