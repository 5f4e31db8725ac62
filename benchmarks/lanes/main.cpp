// The lanes micro-benchmark (benchmarks/lanes/README.md): RHS evaluations per second per point,
// one point per evaluation against W points in the lanes of one, alternated in one process.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "bench_api.hpp"

int main(int argc, char** argv) {
  long evals = argc > 1 ? std::atol(argv[1]) : 200000;
  int reps = argc > 2 ? std::atoi(argv[2]) : 5;
  if (evals < 1000 || evals > 100000000 || reps < 1 || reps > 100) {
    std::fprintf(stderr, "lanes: evals must be in [1000, 1e8] and repeats in [1, 100]\n");
    return 2;
  }
  const int W = lane_width(), points = 8;  // 8 points: 8 scalar evaluations, 8/W lane evaluations
  std::printf("lanes of %d, lane build flags: %s; %d points x %ld evaluations, %d repeats (medians)\n", W,
              lanes_flags(), points, evals, reps);
  for (int mixed = 0; mixed <= 1; ++mixed) {
    std::vector<double> a(9 * points), b(9 * points), c(9 * points);
    bench_scalar(evals / 10, points, mixed, a.data());  // warm-up
    bench_lanes(evals / 10, points, mixed, 0, b.data());
    std::vector<double> ts, tl, tp;
    bool poly = false;
#ifdef RD_HAVE_POLY
    poly = true;
#endif
    for (int r = 0; r < reps; ++r) {  // alternated: the load is shared alike
      ts.push_back(bench_scalar(evals, points, mixed, a.data()));
      tl.push_back(bench_lanes(evals, points, mixed, 0, b.data()));
      if (poly) tp.push_back(bench_lanes(evals, points, mixed, 1, c.data()));
    }
    auto med = [](std::vector<double> v) {
      std::sort(v.begin(), v.end());
      return v[v.size() / 2];
    };
    const double n = double(evals) * points;
    const double ns_s = 1e9 * med(ts) / n, ns_l = 1e9 * med(tl) / n;
    int same = 0;
    double worst = 0.0;
    for (int i = 0; i < 9 * points; ++i) {
      same += std::memcmp(&a[i], &b[i], sizeof(double)) == 0;
      worst = std::max(worst, std::fabs(b[i] - a[i]) / std::max(std::fabs(a[i]), 1e-300));
    }
    std::printf("%s: scalar %.1f ns/point, lanes (libm per lane) %.1f ns/point: %.2fx; outputs bit-identical %d of %d"
                " (worst rel diff %.1e)\n",
                mixed ? "fluke branches mixed (lift, plate+, lift, plate-)" : "all lanes lift", ns_s, ns_l,
                ns_s / ns_l, same, 9 * points, worst);
    if (poly) {
      double wp = 0.0;
      for (int i = 0; i < 9 * points; ++i) wp = std::max(wp, std::fabs(c[i] - a[i]) / std::max(std::fabs(a[i]), 1e-300));
      const double ns_p = 1e9 * med(tp) / n;
      std::printf("    lanes (AVX2 polynomial sin/cos) %.1f ns/point: %.2fx (worst rel diff %.1e)\n", ns_p,
                  ns_s / ns_p, wp);
    }
  }
  return 0;
}
