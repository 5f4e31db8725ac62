#include "cycle_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

#include "numerics.hpp"

namespace robodolphin {

double settle_time(const std::vector<double>& pms, double period, double t0, double reference) {
  if (!(period > 0) || !std::isfinite(period)) throw std::invalid_argument("period must be finite and > 0");
  if (pms.empty() || !std::isfinite(reference)) return t0;
  const double tol = std::max(0.01 * std::fabs(reference), 1e-4);
  std::size_t k = pms.size();
  while (k > 0 && std::fabs(pms[k - 1] - reference) <= tol) --k;
  return t0 + k * period;
}

void dense_cycle_figures(const std::vector<CycleSpan>& segs, int joints, double T,
                         const std::function<void(std::size_t, double, double*)>& value_at, CycleFigures& out) {
  // Figures of the last period: torques, |alpha| and joint power at both ends
  // and the middle of every step (Simpson's rule for the energy), then the
  // extrema refined on the interpolant (Brent) around the best samples.
  const int nj = joints, nq = cycle_extrema(nj);
  const int nv = cycle_value_count(nj), np = nq + kCycleIntegrals;  // np: joint 0's power
  constexpr int kPositive = 1, kAbsolute = 2;  // the power's parts among the integrals (0: the power)
  std::vector<double> vals(segs.size() * 3 * nv);
  std::vector<double> roots, probe(nv), a(nv), b(nv), c(nv);
  std::vector<double> best(nq, -std::numeric_limits<double>::infinity()), worst(nq, std::numeric_limits<double>::infinity());
  out.energy = out.positive_energy = out.absolute_energy = out.impulse_x = out.span = 0.0;
  out.impulse_y = out.impulse_z = 0.0;
  double* integral[kCycleIntegrals] = {&out.energy,    &out.positive_energy, &out.absolute_energy,
                                       &out.impulse_x, &out.impulse_y,       &out.impulse_z};
  for (std::size_t i = 0; i < segs.size(); ++i) {
    const CycleSpan& sg = segs[i];
    double* v = &vals[i * 3 * nv];
    const double w = sg.hi - sg.lo;
    // The step's start is the previous step's end when no event separates them.
    if (i > 0 && segs[i - 1].hi == sg.lo && segs[i - 1].regime == sg.regime && segs[i - 1].surface == sg.surface)
      std::copy(v - nv, v, v);
    else
      value_at(i, sg.lo, v);
    value_at(i, sg.lo + 0.5 * w, v + nv);
    value_at(i, sg.hi, v + 2 * nv);
    // Where a joint's power p_k changes sign inside the step, max(p_k, 0) and |p_k| kink there
    // and Simpson's rule across the kink errs by O(w^2): the crossings, located on the
    // interpolant, split the step into pieces on which every part is smooth.
    const double mid = sg.lo + 0.5 * w, tol = 1e-10 * T;
    roots.clear();
    for (int k = 0; k < nj && w > 0; ++k) {
      auto pk = [&](double s) {
        value_at(i, s, probe.data());
        return probe[np + k];
      };
      const double p0 = v[np + k], p1 = v[nv + np + k], p2 = v[2 * nv + np + k];
      if (p0 * p1 < 0) roots.push_back(bracket_root(pk, sg.lo, mid, p0, p1, tol));
      if (p1 * p2 < 0) roots.push_back(bracket_root(pk, mid, sg.hi, p1, p2, tol));
      const double curv = p0 - 2 * p1 + p2;
      if (p0 * p1 > 0 && p1 * p2 > 0 && curv != 0) {
        // One sign at the three nodes: two crossings inside show as the parabola through
        // them reaching the other sign between; the interpolant there decides.
        const double vertex = mid + 0.25 * w * (p0 - p2) / curv;
        const double peak = p1 - (p2 - p0) * (p2 - p0) / (8 * curv);
        if (vertex > sg.lo && vertex < sg.hi && (peak > 0) != (p1 > 0)) {
          const double pv = pk(vertex);
          if (pv * p1 < 0) {
            roots.push_back(bracket_root(pk, sg.lo, vertex, p0, pv, tol));
            roots.push_back(bracket_root(pk, vertex, sg.hi, pv, p2, tol));
          }
        }
      }
    }
    roots.erase(std::remove_if(roots.begin(), roots.end(), [&](double r) { return !(r > sg.lo && r < sg.hi); }),
                roots.end());
    std::sort(roots.begin(), roots.end());
    roots.erase(std::unique(roots.begin(), roots.end()), roots.end());
    double split_abs = 0.0;  // |p|'s integral over the pieces
    if (!roots.empty()) {
      std::copy(v, v + nv, a.begin());
      double s0 = sg.lo;
      for (std::size_t j = 0; j <= roots.size(); ++j) {
        const double s1 = j < roots.size() ? roots[j] : sg.hi;
        if (j < roots.size())
          value_at(i, s1, b.data());
        else
          std::copy(v + 2 * nv, v + 3 * nv, b.begin());
        value_at(i, s0 + 0.5 * (s1 - s0), c.data());
        split_abs += (s1 - s0) / 6 * (a[nq + kAbsolute] + 4 * c[nq + kAbsolute] + b[nq + kAbsolute]);
        a.swap(b);
        s0 = s1;
      }
    }
    double step[kCycleIntegrals];
    for (int m = 0; m < kCycleIntegrals; ++m) step[m] = w / 6 * (v[nq + m] + 4 * v[nv + nq + m] + v[2 * nv + nq + m]);
    if (!roots.empty()) {
      // max(p, 0) = (|p| + p) / 2 joint by joint, and p is smooth: the positive part from the
      // two, so that P = 2 P+ - P_abs holds to rounding as without a split.
      step[kAbsolute] = split_abs;
      step[kPositive] = 0.5 * (split_abs + step[0]);
    }
    for (int m = 0; m < kCycleIntegrals; ++m) *integral[m] += step[m];
    out.span += w;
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
      const CycleSpan& sg = segs[c.second];
      const double* v = &vals[c.second * 3 * nv];
      const double y0 = v[q], y1 = v[nv + q], y2 = v[2 * nv + q], w = sg.hi - sg.lo;
      const double curv = y0 - 2 * y1 + y2;
      if (!(w > 0) || !(curv < 0)) continue;  // no interior maximum
      const double vertex = sg.lo + 0.5 * w + 0.25 * w * (y0 - y2) / curv;
      if (!(vertex > sg.lo && vertex < sg.hi)) continue;
      const double a = std::max(sg.lo, vertex - 0.25 * w), b = std::min(sg.hi, vertex + 0.25 * w);
      auto fq = [&](double s) {
        value_at(c.second, s, scratch.data());
        return scratch[q];
      };
      top = std::max(top, brent_max(fq, a, b, 1e-8 * T));
    }
    best[q] = top;
  }
  out.lo.assign(nj, 0.0);
  out.hi.assign(nj, 0.0);
  for (int k = 0; k < nj; ++k) {
    out.hi[k] = best[k];
    out.lo[k] = -best[nj + k];
  }
  out.peak_alpha = best[2 * nj];
  out.tip_hi = best[2 * nj + 1];
  out.tip_lo = -best[2 * nj + 2];
}

void summarize(SimResult& r, const SimOptions& opt, const std::vector<double>& boundary_x, int links,
               const CycleFigures* dense, int tip_point, int fluke_link) {
  const double T = r.period;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const bool merit = tip_point >= 0 && fluke_link >= 0;  // the planar chain's figures of merit
  r.mean_positive_power = r.mean_absolute_power = r.tip_excursion = r.fluke_thrust = nan;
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
    if (merit) {
      r.mean_positive_power = dense->positive_energy / dense->span;
      r.mean_absolute_power = dense->absolute_energy / dense->span;
      r.tip_excursion = dense->tip_hi - dense->tip_lo;
      r.fluke_thrust = dense->impulse_x / dense->span;
    }
    return;
  }
  if (r.samples == 0 || r.t.back() < t_end - 1e-9 * T || r.t.front() > t_from + 2e-9 * T) {
    // The samples do not span the last period: no amplitude to report.
    r.torque_amplitude.assign(nj, nan);
    r.mean_power = nan;
    r.peak_alpha = nan;
    return;
  }
  std::vector<double> lo(nj, 1e300), hi(nj, -1e300);
  double energy = 0.0, span = 0.0;
  // The new figures by the same trapezoid rule: the joint power's parts joint by joint, the
  // trailing tip's y, and the switched link's x force (the switched load is the only load on
  // that link: docs/model.md §5).
  const int nu = links + 2, np = r.points, tip = tip_point, sl = fluke_link;
  auto parts = [&](int s, double& pos, double& abs) {
    pos = abs = 0.0;
    for (int k = 0; k < nj; ++k) {
      const double p = r.tau[s * nj + k] * (r.u[s * nu + 3 + k] - r.u[s * nu + 2 + k]);
      pos += std::max(p, 0.0);
      abs += std::fabs(p);
    }
  };
  double pos_e = 0.0, abs_e = 0.0, imp = 0.0, tip_lo = 1e300, tip_hi = -1e300;
  r.peak_alpha = 0.0;
  for (int s = 0; s < r.samples; ++s) {
    if (r.t[s] < t_from) continue;
    r.peak_alpha = std::max(r.peak_alpha, std::fabs(r.alpha[s]));
    for (int k = 0; k < nj; ++k) {
      lo[k] = std::min(lo[k], r.tau[s * nj + k]);
      hi[k] = std::max(hi[k], r.tau[s * nj + k]);
    }
    if (merit) {
      const double ty = r.positions[(s * np + tip) * 2 + 1];
      tip_lo = std::min(tip_lo, ty);
      tip_hi = std::max(tip_hi, ty);
    }
    if (s > 0 && r.t[s - 1] >= t_from) {
      const double dt = r.t[s] - r.t[s - 1];
      energy += 0.5 * dt * (r.power[s] + r.power[s - 1]);
      span += dt;
      if (!merit) continue;
      double p0, a0, p1, a1;
      parts(s - 1, p0, a0);
      parts(s, p1, a1);
      pos_e += 0.5 * dt * (p0 + p1);
      abs_e += 0.5 * dt * (a0 + a1);
      imp += 0.5 * dt * (r.link_force[(s * links + sl) * 2] + r.link_force[((s - 1) * links + sl) * 2]);
    }
  }
  for (int k = 0; k < nj; ++k) r.torque_amplitude[k] = hi[k] >= lo[k] ? 0.5 * (hi[k] - lo[k]) : 0.0;
  r.mean_power = span > 0 ? energy / span : 0.0;
  if (merit && span > 0) {
    r.mean_positive_power = pos_e / span;
    r.mean_absolute_power = abs_e / span;
    r.fluke_thrust = imp / span;
  }
  if (merit && tip_hi >= tip_lo) r.tip_excursion = tip_hi - tip_lo;
}

}  // namespace robodolphin
