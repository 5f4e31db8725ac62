// One point per evaluation: T = double, compiled with the project's flags (CMakeLists.txt: Release,
// -O3, the portable x86-64 baseline; the gait's sums with gait.cpp's AVX2 clone).
#include <chrono>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <type_traits>
#include <cstring>
#include <vector>

#include "bench_api.hpp"

namespace {

inline void sincos_(double x, double& s, double& c) {
  s = std::sin(x);  // GCC makes the pair one sincos call, as in the core
  c = std::cos(x);
}
inline double atan2_(double y, double x) { return std::atan2(y, x); }
inline double sqrt_(double x) { return std::sqrt(x); }
inline double abs_(double x) { return std::fabs(x); }
inline double select_(bool m, double a, double b) { return m ? a : b; }

// gait.cpp's harmonic_sums10, verbatim
__attribute__((target_clones("avx2", "default"))) void harmonic_sums10(int H, const double* __restrict row,
                                                                        double c1, double s1,
                                                                        double* __restrict out) {
  double a[10] = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
  double ck = 1.0, sk = 0.0;
  for (int k = 1; k <= H; ++k, row += 20) {
    const double cn = ck * c1 - sk * s1;
    sk = sk * c1 + ck * s1;
    ck = cn;
    for (int i = 0; i < 10; ++i) a[i] += row[i] * ck + row[10 + i] * sk;
  }
  for (int i = 0; i < 10; ++i) out[i] = a[i];
}

#include "rhs.hpp"
#include "driver.hpp"
#include "lockstep.hpp"

}  // namespace

double bench_scalar(long evals, int points, bool mixed, double* out) {
  return run_lanes<double, bool, 1>(evals, points, mixed, out);
}

double run_scalar(const double* coeffs, double omega, int points, double periods, double rtol, double atol,
                  double* y_out, long* counts) {
  return run_map<double, bool, 1>(coeffs, omega, points, periods, rtol, atol, y_out, counts);
}
