// The lanes run benchmark (benchmarks/lanes/README.md): a map's points from rest, one point per run
// against W points in lock-step lanes, alternated in one process.
//   run GAIT_FILE [points] [periods] [repeats]
// GAIT_FILE: omega (rad/s) then the gait's 3 x 25 Fourier coefficients, whitespace-separated.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <vector>

#include "bench_api.hpp"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: run GAIT_FILE [points] [periods] [repeats]\n");
    return 2;
  }
  std::ifstream in(argv[1]);
  double omega = 0.0;
  std::vector<double> c(75);
  in >> omega;
  for (double& x : c) in >> x;
  if (!in || !(omega > 0)) {
    std::fprintf(stderr, "run: GAIT_FILE must hold omega > 0 and 75 coefficients\n");
    return 2;
  }
  const int W = lane_width();
  const int points = argc > 2 ? std::atoi(argv[2]) : 8;
  const double periods = argc > 3 ? std::atof(argv[3]) : 60.0;
  const int reps = argc > 4 ? std::atoi(argv[4]) : 3;
  if (points < W || points % W != 0 || points > 4096 || !(periods > 0 && periods <= 1000) || reps < 1 || reps > 50) {
    std::fprintf(stderr, "run: points must be a multiple of %d in [%d, 4096], periods in (0, 1000], repeats in [1, 50]\n",
                 W, W);
    return 2;
  }
  const double rtol = 1e-8, atol = 1e-10;
  std::printf("lanes of %d (%s); %d points (k_amp 0.6..1.4), %.0f periods from rest, rtol %g atol %g, %d repeats (medians)\n",
              W, lanes_flags(), points, periods, rtol, atol, reps);
  std::vector<double> ys(6 * points), yl(6 * points), yp(6 * points);
  long cs[5], cl[5], cp[5];
  bool poly = false;
#ifdef RD_HAVE_POLY
  poly = true;
#endif
  std::vector<double> ts, tl, tp;
  for (int r = 0; r < reps; ++r) {
    ts.push_back(run_scalar(c.data(), omega, points, periods, rtol, atol, ys.data(), cs));
    tl.push_back(run_lanes(c.data(), omega, points, periods, rtol, atol, 0, yl.data(), cl));
    if (poly) tp.push_back(run_lanes(c.data(), omega, points, periods, rtol, atol, 1, yp.data(), cp));
  }
  auto med = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  auto report = [&](const char* name, double s, const long* k, const std::vector<double>& y, int width) {
    double worst = 0.0;
    for (int i = 0; i < points; ++i) {  // x and xdot: the distance and speed
      for (int j : {0, 3}) {
        const double a = ys[6 * i + j], b = y[6 * i + j];
        worst = std::max(worst, std::fabs(b - a) / std::max(std::fabs(a), 1e-300));
      }
    }
    std::printf("%-34s %8.2f ms/point  steps/point %7.1f  rejected %5.1f  RHS evals/point %8.1f  switches/point %5.1f"
                "  locating evals/point %6.1f  x, xdot vs one-point run: worst rel %.1e\n",
                name, 1e3 * s / points, double(k[0]) * width / points, double(k[1]) * width / points,
                double(k[2]) * width / points, double(k[3]) / points, double(k[4]) * width / points, worst);
  };
  report("one point per run (scalar)", med(ts), cs, ys, 1);
  report("lanes, libm per lane", med(tl), cl, yl, W);
  if (poly) report("lanes, AVX2 polynomial sin/cos", med(tp), cp, yp, W);
  std::printf("speed-up per point: libm lanes %.2fx", med(ts) / med(tl));
  if (poly) std::printf(", polynomial lanes %.2fx", med(ts) / med(tp));
  std::printf("\n");
  return 0;
}
