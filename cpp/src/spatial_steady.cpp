#include "robodolphin/spatial_steady.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "floquet_fill.hpp"
#include "robodolphin/floquet.hpp"
#include "robodolphin/integrator.hpp"
#include "robodolphin/simulate.hpp"
#include "robodolphin/spatial_dynamics.hpp"
#include "robodolphin/spatial_model.hpp"
#include "robodolphin/spatial_pose.hpp"
#include "shooting.hpp"
#include "spatial_merit.hpp"

namespace robodolphin {
namespace {

constexpr int kZ = 8;
using Z = shooting::Vec<kZ>;
using J = shooting::Mat<kZ>;

Z quotient_of(const double* y) {
  const Attitude a = quaternion_attitude(y + 3);
  Z z;
  z << a.pitch, a.roll, y[7], y[8], y[9], y[10], y[11], y[12];
  return z;
}

std::vector<double> state_of(const double* z) {
  std::vector<double> y(SpatialDynamics::kPrescribedState, 0.0);
  Attitude a;
  a.pitch = z[0];
  a.roll = z[1];
  attitude_quaternion(a, y.data() + 3);
  for (int i = 0; i < 6; ++i) y[7 + i] = z[2 + i];
  return y;
}

struct QuotientMap {
  const SpatialRobot& robot;
  const FourierGait& gait;
  SimOptions opt;
  long rhs_evals = 0;
  double periods = 0.0;

  QuotientMap(const SpatialRobot& r, const FourierGait& g, const SteadyOptions& so) : robot(r), gait(g) {
    opt.periods = 1.0;
    opt.samples_per_period = 1;
    opt.rtol = so.rtol;
    opt.atol = so.atol;
    opt.record = false;
    opt.integrator = so.integrator;
    opt.cancel = so.cancel;
    opt.dense_figures = false;
  }
  SimResult run(const Z& z, bool record, int samples, bool figures) {
    SimOptions o = opt;
    o.record = record;
    o.samples_per_period = samples;
    o.dense_figures = figures;
    o.y0 = state_of(z.data());
    SimResult r = simulate(robot, gait, o);
    rhs_evals += r.rhs_evals;
    periods += 1.0;
    return r;
  }
  Z operator()(const Z& z) { return quotient_of(run(z, false, 1, false).y_end.data()); }
};

// Samples of the tip's path on the cycle when the figures come from dense output: the diameter
// of K samples of a smooth closed path is short of the path's by at most about r (pi / K)^2 / 2
// (r its half-width: the sampled sinusoid's error at its extrema), 5e-6 relative at K = 1000.
constexpr int kTipSamples = 1000;

// The figures of merit of the converged cycle (docs/model.md §15.9).  c: its period as run for the
// figures (dense output or recorded samples); path: a recorded period of it (c itself without dense
// output).
void figures_of_merit(const SpatialRobot& robot, const SimResult& c, const SimResult& path, bool dense,
                      SpatialSteadyResult& out) {
  const Vec3 d{out.displacement[0], out.displacement[1], out.displacement[2]};
  const double len = std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
  const double T = c.duration, U = out.path_speed;
  if (dense) {
    out.mean_positive_power = c.mean_positive_power;
    out.mean_absolute_power = c.mean_absolute_power;
    out.fluke_force = c.fluke_force_mean;
  } else if (c.samples >= 2) {
    // The trapezoid rule on the samples, the fluke's force from its own record (c.fluke_force).
    double pos = 0.0, abs = 0.0;
    std::vector<double> force;
    if (sampled_merit_means(c, 0, pos, abs, force)) {
      out.mean_positive_power = pos;
      out.mean_absolute_power = abs;
      out.fluke_force = force;
    }
  }
  if (!(len > 0)) return;
  const double e[3] = {d.x / len, d.y / len, d.z / len};
  if (out.fluke_force.size() == 3)
    out.fluke_thrust = out.fluke_force[0] * e[0] + out.fluke_force[1] * e[1] + out.fluke_force[2] * e[2];
  // The tip's path projected on the plane normal to e, and its diameter (the largest peak-to-peak
  // excursion over the directions in that plane).
  if (path.samples >= 2) out.tip_excursion = tip_excursion_across(path, spatial_tip_point(robot), e, 0);
  if (U > 0) out.strouhal = out.tip_excursion / (T * U);
  if (out.mean_power > 0) out.froude_efficiency = out.fluke_thrust * U / out.mean_power;
}

// The cycle's Floquet multipliers (docs/model.md §15.9): the monodromy of the quotient map at the
// converged z by central differences (16 one-period maps) at the Floquet tolerances, as the planar
// solver's (steady.cpp).  The symmetries' directions (translation, heading) are quotiented out, so
// the 8 multipliers are the cycle's nontrivial ones.  The maps' cost is kept apart (floquet_rhs_evals).
void add_floquet(const SpatialRobot& robot, const FourierGait& gait, const SteadyOptions& so, SpatialSteadyResult& out) {
  SteadyOptions fo = so;
  fo.rtol = so.floquet_rtol;
  fo.atol = so.floquet_atol;
  QuotientMap fm(robot, gait, fo);
  // z + (P(z) - z) with the angles' differences wrapped: P continuous in z across +-pi.
  set_floquet(
      out,
      [&fm](const double* a, double* b) {
        const Z za = Eigen::Map<const Z>(a);
        Z d = fm(za) - za;
        d[0] = std::remainder(d[0], 2.0 * M_PI);
        d[1] = std::remainder(d[1], 2.0 * M_PI);
        const Z P = za + d;
        std::copy(P.data(), P.data() + kZ, b);
      },
      kZ, so);
  out.floquet_rhs_evals = fm.rhs_evals;
}

}  // namespace

std::vector<double> spatial_quotient(const std::vector<double>& y) {
  if (y.size() != static_cast<std::size_t>(SpatialDynamics::kPrescribedState))
    throw std::invalid_argument("a spatial prescribed state has 13 entries (r, q, v, w), got " +
                                std::to_string(y.size()));
  const Z z = quotient_of(y.data());
  return {z.data(), z.data() + kZ};
}

std::vector<double> spatial_state(const std::vector<double>& z) {
  if (z.size() != kZ)
    throw std::invalid_argument("the spatial quotient has 8 entries (pitch, roll, v, w), got " +
                                std::to_string(z.size()));
  return state_of(z.data());
}

SpatialSteadyResult steady_state(const SpatialRobot& robot, const FourierGait& gait, const SteadyOptions& so,
                                 const std::vector<double>* guess, const std::vector<double>* jacobian0) {
  validate(so);
  if (gait.joints() != robot.links() - 1) throw std::invalid_argument("gait joint count does not match the robot");
  Z z = Z::Zero();
  if (guess) {
    if (guess->size() == static_cast<std::size_t>(SpatialDynamics::kPrescribedState))
      z = quotient_of(guess->data());
    else if (guess->size() == kZ)
      z = Eigen::Map<const Z>(guess->data());
    else
      throw std::invalid_argument("steady-state guess needs the quotient (pitch, roll, v, w) or a 13-entry state");
    if (!z.allFinite()) throw std::invalid_argument("steady-state guess must be finite");
  }
  J J0;
  const J* j0 = nullptr;
  if (jacobian0 && !jacobian0->empty()) {
    if (jacobian0->size() != kZ * kZ) throw std::invalid_argument("steady-state jacobian needs 8 x 8 entries");
    J0 = Eigen::Map<const Eigen::Matrix<double, kZ, kZ, Eigen::RowMajor>>(jacobian0->data());
    j0 = &J0;
  }
  SpatialSteadyResult out;
  QuotientMap map(robot, gait, so);
  // P(z) - z with the angles' differences wrapped to (-pi, pi].
  auto difference = [](const Z& Pz, const Z& zz) {
    Z d = Pz - zz;
    d[0] = std::remainder(d[0], 2.0 * M_PI);
    d[1] = std::remainder(d[1], 2.0 * M_PI);
    return d;
  };
  try {
    const shooting::Outcome<kZ> o = shooting::solve<kZ>(map, difference, so, z, j0);
    out.iterations = o.iterations;
    out.residual = o.residual;
    out.z.assign(o.z.data(), o.z.data() + kZ);
    out.y0 = state_of(o.z.data());
    if (o.jacobian.squaredNorm() > 0) {
      const Eigen::Matrix<double, kZ, kZ, Eigen::RowMajor> Jr = o.jacobian;
      out.jacobian.assign(Jr.data(), Jr.data() + kZ * kZ);
    }
    if (o.residual <= so.tol) {
      out.status = o.by_newton ? SteadyStatus::Newton : SteadyStatus::Integration;
      const bool dense = integrator(so.integrator).dense_output;
      const SimResult c = dense ? map.run(o.z, false, 1, true) : map.run(o.z, true, so.samples_per_period, false);
      const double* ye = c.y_end.data();
      out.heading_change = quaternion_attitude(ye + 3).heading;
      out.displacement = {ye[0], ye[1], ye[2]};
      out.climb = ye[1];
      out.horizontal_displacement = std::hypot(ye[0], ye[2]);
      out.mean_speed = ye[0] / c.duration;
      out.path_speed = std::sqrt(ye[0] * ye[0] + ye[1] * ye[1] + ye[2] * ye[2]) / c.duration;
      out.torque_amplitude = c.torque_amplitude;
      out.mean_power = c.mean_power;
      out.peak_alpha = c.peak_alpha;
      // The tip's path: a recorded period apart from the figures' run, which stays as it was.
      // Its cost is kept apart from the solve's (merit_rhs_evals).
      if (dense) {
        const long evals = map.rhs_evals;
        const double periods = map.periods;
        const SimResult path = map.run(o.z, true, std::max(kTipSamples, so.samples_per_period), false);
        out.merit_rhs_evals = map.rhs_evals - evals;
        map.rhs_evals = evals;
        map.periods = periods;
        figures_of_merit(robot, c, path, true, out);
      } else {
        figures_of_merit(robot, c, c, false, out);
      }
      if (so.floquet) add_floquet(robot, gait, so, out);
    } else {
      out.status = SteadyStatus::Failed;
      char buf[200];
      std::snprintf(buf, sizeof buf,
                    "no relative periodic orbit: residual %.3g after %d periods of flow and %d Newton steps",
                    o.residual, o.flowed, o.iterations);
      out.message = buf;
    }
  } catch (const SimulationError& e) {
    out.status = SteadyStatus::Failed;
    out.message = e.what();
    out.residual = std::numeric_limits<double>::quiet_NaN();
  }
  out.rhs_evals = map.rhs_evals;
  out.periods_integrated = map.periods;
  return out;
}

}  // namespace robodolphin
