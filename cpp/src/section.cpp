#include "section.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace robodolphin {
namespace {

// |z_a - z_b|_inf of two iterates.
double change(const std::vector<double>& z, int n, int a, int b) {
  double m = 0.0;
  for (int i = 0; i < n; ++i) m = std::max(m, std::fabs(z[a * n + i] - z[b * n + i]));
  return m;
}

}  // namespace

SectionEvidence analyze_section(const std::vector<double>& z, int n, const std::vector<double>& v,
                                const std::vector<int>& speeds, double floor) {
  SectionEvidence e;
  const int W = static_cast<int>(v.size());
  e.periods = W;
  for (double x : z) e.finite = e.finite && std::isfinite(x);
  for (double x : v) e.finite = e.finite && std::isfinite(x);
  if (!e.finite || W < 4 || static_cast<int>(z.size()) != (W + 1) * n) {
    e.finite = false;
    return e;
  }
  for (int i = 0; i < n; ++i) {
    double lo = z[i], hi = z[i];
    for (int k = 1; k <= W; ++k) {
      lo = std::min(lo, z[k * n + i]);
      hi = std::max(hi, z[k * n + i]);
    }
    e.spread = std::max(e.spread, hi - lo);
  }
  const double inf = std::numeric_limits<double>::infinity();
  e.min_change = e.min_change_first = e.min_change_second = inf;
  for (int k = 0; k < W; ++k) {
    const double c = change(z, n, k + 1, k);
    e.min_change = std::min(e.min_change, c);
    double& half = k < W / 2 ? e.min_change_first : e.min_change_second;
    half = std::min(half, c);
  }
  // Growth: the mean over each half of max_i |speed_i| (a mean, so that a burst in one half
  // of a bounded motion does not count).
  double grow[2] = {0.0, 0.0};
  for (int k = 1; k <= W; ++k) {
    double m = 0.0;
    for (int i : speeds) m = std::max(m, std::fabs(z[k * n + i]));
    grow[k > W / 2] += m;
  }
  e.growing = grow[1] > kGrowth * grow[0];
  // A subharmonic: the section returns after q periods (checked over the last quarter).
  for (int q = 2; q <= kMaxReturn && q < W / 4 && e.return_periods == 0; ++q) {
    double worst = 0.0;
    for (int k = W - W / 4; k + q <= W; ++k) worst = std::max(worst, change(z, n, k + q, k));
    if (worst <= floor) e.return_periods = q;
  }
  // The periodogram of the per-period speed (mean removed, Hann window): its highest bin
  // above 0, refined by a parabola through the log powers of it and its neighbours.
  double mean = 0.0;
  for (double x : v) mean += x;
  mean /= W;
  e.mean_speed = mean;
  std::vector<double> wv(W);
  for (int k = 0; k < W; ++k) wv[k] = (v[k] - mean) * (0.5 - 0.5 * std::cos(2 * M_PI * k / W));
  const int nb = W / 2;
  std::vector<double> P(nb + 1, 0.0);
  double total = 0.0;
  for (int b = 1; b <= nb; ++b) {
    double re = 0.0, im = 0.0;
    for (int k = 0; k < W; ++k) {
      // The angle reduced modulo W before the trigonometry: exact arguments for every k b.
      const double a = 2 * M_PI * static_cast<double>((static_cast<long>(k) * b) % W) / W;
      re += wv[k] * std::cos(a);
      im -= wv[k] * std::sin(a);
    }
    P[b] = re * re + im * im;
    total += P[b];
  }
  if (!(total > 0)) return e;
  int top = 1;
  for (int b = 2; b <= nb; ++b)
    if (P[b] > P[top]) top = b;
  double peak = 0.0;
  for (int b = std::max(1, top - 2); b <= std::min(nb, top + 2); ++b) peak += P[b];
  e.peak_share = peak / total;
  double shift = 0.0;
  if (top > 1 && top < nb && P[top - 1] > 0 && P[top + 1] > 0) {
    const double a = std::log(P[top - 1]), b = std::log(P[top]), c = std::log(P[top + 1]);
    const double den = a - 2 * b + c;
    if (den < 0) shift = std::clamp(0.5 * (a - c) / den, -0.5, 0.5);
  }
  e.frequency = (top + shift) / W;
  return e;
}

const char* not_orbitless(const SectionEvidence& e, double best_residual, double floor) {
  if (!e.finite) return "the flow after it left the finite numbers";
  if (e.growing) return "the flow after it grows";
  if (best_residual < floor) return "Newton came within reach of a periodic orbit it did not resolve";
  if (e.min_change < floor) return "the flow after it came near a periodic orbit";
  if (e.min_change_second < kShrinking * e.min_change_first) return "the flow after it was still settling";
  return nullptr;
}

void record_evidence(const SectionEvidence& e, int W, SteadyResult& out) {
  out.section_periods = W;
  out.section_spread = e.spread;
  out.section_min_change = e.min_change;
  out.section_frequency = e.frequency;
  out.section_peak_share = e.peak_share;
  out.section_mean_speed = e.mean_speed;
}

void record_no_orbit(const SectionEvidence& e, int W, SteadyResult& out) {
  out.status = SteadyStatus::NoPeriodicOrbit;
  char buf[400];
  const bool one = e.peak_share >= kOneFrequency;
  std::snprintf(buf, sizeof buf,
                "no periodic orbit: over %d more periods the period map's iterates spread over %.3g without settling "
                "(smallest one-period change %.3g); the per-period speed swings at %.4g cycles per period (%.0f%% of "
                "its variance: %s) about a mean of %.4g m/s; best residual %.3g",
                W, e.spread, e.min_change, e.frequency, 100 * e.peak_share,
                one ? "one frequency, quasi-periodic" : "a broad spectrum, irregular", e.mean_speed, out.best_residual);
  out.message = buf;
  if (e.return_periods > 0) {
    std::snprintf(buf, sizeof buf, "; the section repeats every %d periods (a period-%d T orbit, not one of period T)",
                  e.return_periods, e.return_periods);
    out.message += buf;
  }
}

}  // namespace robodolphin
