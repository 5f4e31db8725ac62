#include "robodolphin/sweep.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <thread>

#include "robodolphin/integrator.hpp"

namespace robodolphin {

void validate(const SweepOptions& o) {
  if (!(o.from_rest_periods > 0)) throw std::invalid_argument("from_rest_periods must be > 0");
  if (o.threads < 1 || o.threads > 256)
    throw std::invalid_argument("threads must be in [1, 256], got " + std::to_string(o.threads));
  check_options(o.sim);
  validate(o.steady_options);
}

double fluke_amplitude(const FourierGait& gait, int grid) {
  std::vector<double> th(gait.joints()), d1(gait.joints()), d2(gait.joints());
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (int i = 0; i < grid; ++i) {
    gait.eval(gait.period() * i / grid, th.data(), d1.data(), d2.data());
    lo = std::min(lo, th.back());
    hi = std::max(hi, th.back());
  }
  return 0.5 * (hi - lo);
}

std::vector<SweepRecord> sweep(const Robot& robot, const FourierGait& base, const std::vector<SweepPoint>& points,
                               const SweepOptions& opt,
                               const std::function<void(std::size_t, const SweepRecord&)>& finished,
                               const std::atomic<bool>* stop) {
  validate(opt);
  if (base.joints() != robot.links() - 1) throw std::invalid_argument("gait joint count does not match the robot");
  for (const SweepPoint& p : points)
    if (!std::isfinite(p.k_amp) || p.k_amp < 0 || !std::isfinite(p.psi))
      throw std::invalid_argument("sweep points need finite k_amp >= 0 and finite psi");
  std::vector<SweepRecord> out(points.size());
  // Work units: a chain (points sharing a chain id, in the given order) or a
  // single point.  Units are handed to threads dynamically; inside a unit the
  // order is fixed, so the results are the same for any thread count.
  std::vector<std::vector<std::size_t>> units;
  {
    std::vector<std::pair<long, std::size_t>> chained;
    for (std::size_t i = 0; i < points.size(); ++i) {
      if (points[i].chain < 0) units.push_back({i});
      else chained.push_back({points[i].chain, i});
    }
    std::stable_sort(chained.begin(), chained.end(),
                     [](const auto& a, const auto& b) { return a.first < b.first; });
    for (std::size_t j = 0; j < chained.size(); ++j) {
      if (j == 0 || chained[j].first != chained[j - 1].first) units.emplace_back();
      units.back().push_back(chained[j].second);
    }
  }
  std::atomic<std::size_t> next{0};
  auto stopped = [stop]() { return stop != nullptr && stop->load(std::memory_order_relaxed); };
  auto work = [&]() {
    for (;;) {
      const std::size_t u = next.fetch_add(1);
      if (u >= units.size()) return;
      std::vector<double> chain_z, chain_J;  // the previous point's cycle in this chain
      for (const std::size_t i : units[u]) {
        const auto wall0 = std::chrono::steady_clock::now();
        SweepRecord& rec = out[i];
        rec.k_amp = points[i].k_amp;
        rec.psi = points[i].psi;
        rec.mean_speed_from_rest = std::numeric_limits<double>::quiet_NaN();
        if (stopped()) {
          rec.error = "interrupted";
          continue;
        }
        try {
          const FourierGait g = base.with_fluke(rec.k_amp, rec.psi, opt.fluke_reference);
          rec.fluke_amplitude = fluke_amplitude(g);
          std::vector<double> guess, period_speeds;
          double period = 0.0;
          if (opt.from_rest) {
            SimOptions so = opt.sim;
            so.cancel = stop;  // a point in flight stops at once too (and is not reported)
            so.periods = opt.from_rest_periods;
            so.record = false;
            so.y0.clear();
            // A one-step method's last-period figures come from its dense output: no samples needed.
            if (integrator(so.integrator).dense_output && so.dense_figures)
              so.samples_per_period = 1;
            const SimResult r = simulate(robot, g, so);
            rec.mean_speed_from_rest = r.mean_speed;
            rec.torque_amplitude_from_rest = r.torque_amplitude;
            if (!r.period_mean_speed.empty()) rec.last_period_speed_from_rest = r.period_mean_speed.back();
            rec.settle_time = r.settle_time;
            period_speeds = r.period_mean_speed;
            period = r.period;
            guess.assign(r.y_end.begin() + 2, r.y_end.begin() + 2 + steady_size(robot));
          } else if (!chain_z.empty()) {
            guess = chain_z;
          }
          if (opt.steady) {
            SteadyOptions sto = opt.steady_options;
            sto.cancel = stop;
            rec.steady = steady_state(robot, g, sto, guess.empty() ? nullptr : &guess,
                                      chain_J.empty() || opt.from_rest ? nullptr : &chain_J);
            const SteadyResult& st = *rec.steady;
            if (!converged(st.status)) {
              // No cycle to warm the next point from.  A motion without a periodic orbit is a
              // result (its evidence is in the steady result), not an error.
              if (st.status == SteadyStatus::Failed) rec.error = st.message;
              chain_z.clear();
              chain_J.clear();
            } else {
              chain_z = st.z;
              chain_J = st.jacobian;
              if (opt.from_rest) rec.settle_time = settle_time(period_speeds, period, 0.0, st.mean_speed);
            }
          }
        } catch (const std::exception& e) {
          rec.error = e.what();
          chain_z.clear();
          chain_J.clear();
        }
        rec.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
        if (stopped()) {
          // Stopped while this point ran: its figures may be cut short, so it is not a result.
          rec.error = "interrupted";
          continue;
        }
        if (finished) finished(i, rec);
      }
    }
  };
  const int nt = std::min<int>(opt.threads, std::max<std::size_t>(1, units.size()));
  std::vector<std::thread> pool;
  for (int t = 1; t < nt; ++t) pool.emplace_back(work);
  work();
  for (auto& th : pool) th.join();
  return out;
}

}  // namespace robodolphin
