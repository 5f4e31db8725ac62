// W points per evaluation in the lanes of a GCC vector (W = RD_LANES: 4 or 8), compiled with the
// flags given (portable baseline, -mavx2 -mfma, -mavx512f ...).  sin/cos and atan2 lane by lane
// through libm (the scalar path's numbers), or sin/cos by an AVX2 polynomial (trig = 1).
#include <chrono>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <type_traits>
#include <cstring>
#include <vector>
#include <cstring>

#ifdef __AVX2__
#include <immintrin.h>
#endif

#include "bench_api.hpp"

#ifndef RD_LANES
#define RD_LANES 4
#endif
#ifndef RD_FLAGS
#define RD_FLAGS "?"
#endif

namespace {

constexpr int W = RD_LANES;
typedef double V __attribute__((vector_size(8 * W)));
typedef long VM __attribute__((vector_size(8 * W)));

int g_trig = 0;

#ifdef __AVX2__
#include "sincos4_poly.hpp"
#endif

inline void sincos_(V x, V& s, V& c) {
#ifdef __AVX2__
  if (g_trig == 1) {
    for (int h = 0; h < W; h += 4) {
      double xs[4], ss[4], cs[4];
      for (int l = 0; l < 4; ++l) xs[l] = x[h + l];
      __m256d sv, cv;
      sincos4_poly(_mm256_loadu_pd(xs), &sv, &cv);
      _mm256_storeu_pd(ss, sv);
      _mm256_storeu_pd(cs, cv);
      for (int l = 0; l < 4; ++l) { s[h + l] = ss[l]; c[h + l] = cs[l]; }
    }
    return;
  }
#endif
  double xs[W], ss[W], cs[W];
  std::memcpy(xs, &x, sizeof(V));
  for (int l = 0; l < W; ++l) ::sincos(xs[l], &ss[l], &cs[l]);
  std::memcpy(&s, ss, sizeof(V));
  std::memcpy(&c, cs, sizeof(V));
}
inline V atan2_(V y, V x) {
  double ys[W], xs[W], r[W];
  std::memcpy(ys, &y, sizeof(V));
  std::memcpy(xs, &x, sizeof(V));
  for (int l = 0; l < W; ++l) r[l] = std::atan2(ys[l], xs[l]);
  V v;
  std::memcpy(&v, r, sizeof(V));
  return v;
}
inline V sqrt_(V x) {
  double xs[W];
  std::memcpy(xs, &x, sizeof(V));
  for (int l = 0; l < W; ++l) xs[l] = __builtin_sqrt(xs[l]);
  V v;
  std::memcpy(&v, xs, sizeof(V));
  return v;
}
inline V abs_(V x) {
  const VM m = (VM)x & ~((VM){} + (long)0x8000000000000000UL);
  return (V)m;
}
inline V select_(VM m, V a, V b) { return m ? a : b; }

void harmonic_sums10(int, const double*, double, double, double*) {}  // scalar only

#include "rhs.hpp"
#include "driver.hpp"
#include "lockstep.hpp"

}  // namespace

double bench_lanes(long evals, int points, bool mixed, int trig, double* out) {
  g_trig = trig;
  return run_lanes<V, VM, W>(evals, points, mixed, out);
}
int lane_width() { return W; }
const char* lanes_flags() { return RD_FLAGS; }
double run_lanes(const double* coeffs, double omega, int points, double periods, double rtol, double atol,
                 int trig, double* y_out, long* counts) {
  g_trig = trig;
  return run_map<V, VM, W>(coeffs, omega, points, periods, rtol, atol, y_out, counts);
}
