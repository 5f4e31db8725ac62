// The timing loop of one lane type, shared by rhs_scalar.cpp and rhs_lanes.cpp (included inside
// their unnamed namespace after rhs.hpp).
// (the includer includes <chrono>, <cstring>, <vector> outside the unnamed namespace)

template <class T, int W>
T lanes_of(const double* x) {
  T v;
  std::memcpy(&v, x, sizeof(T));
  return v;
}

// Point i's gait: 3 joints, 12 harmonics, smooth made-up coefficients that differ per point (as a
// map's k_amp differs); gait.cpp's table layout.
inline void point_gait(int i, double* a0, double* table) {
  const double scale = 1.0 + 0.05 * i;
  for (int j = 0; j < 3; ++j) a0[j] = 0.01 * (j + 1);
  for (int k = 1; k <= 12; ++k) {
    double* P = table + 20 * (k - 1);
    double* Q = P + 10;
    P[9] = Q[9] = 0.0;
    for (int j = 0; j < 3; ++j) {
      const double a = scale * 0.3 * (j + 1) / (k * k), b = scale * 0.2 / (k * k * k);
      P[3 * j] = a; P[3 * j + 1] = k * b; P[3 * j + 2] = double(k) * k * a;
      Q[3 * j] = b; Q[3 * j + 1] = -k * a; Q[3 * j + 2] = double(k) * k * b;
    }
  }
}

template <class T, class Mask, int W>
double run_lanes(long evals, int points, bool mixed, double* out) {
  const Consts K;
  const int groups = points / W;
  std::vector<LaneGait<T>> gaits(groups);
  std::vector<T> ys(6 * groups), yd(6 * groups), taus(3 * groups);
  std::vector<T> signs(groups);
  std::vector<Mask> lift(groups);
  const double omega = 2.0 * M_PI * 1.3;
  for (int gi = 0; gi < groups; ++gi) {
    double a0[3][W], tab[240][W], y[6][W], sg[W];
    long lm[W];
    for (int l = 0; l < W; ++l) {
      const int i = gi * W + l;
      double pa0[3], ptab[240];
      point_gait(i, pa0, ptab);
      for (int j = 0; j < 3; ++j) a0[j][l] = pa0[j];
      for (int r = 0; r < 240; ++r) tab[r][l] = ptab[r];
      const double y0[6] = {0.0, 0.0, 0.05, 0.6 + 0.001 * i, -0.03, 1.3};
      for (int j = 0; j < 6; ++j) y[j][l] = y0[j];
      const int br = mixed ? i % 4 : 0;  // 0 lift, 1 plate+, 2 lift, 3 plate-
      lm[l] = (br % 2 == 0) ? -1 : 0;
      sg[l] = br == 3 ? -1.0 : 1.0;
    }
    LaneGait<T>& g = gaits[gi];
    g.omega = omega;
    g.H = 12;
    for (int j = 0; j < 3; ++j) g.a0[j] = lanes_of<T, W>(a0[j]);
    for (int r = 0; r < 240; ++r) g.table[r] = lanes_of<T, W>(tab[r]);
    for (int j = 0; j < 6; ++j) ys[6 * gi + j] = lanes_of<T, W>(y[j]);
    signs[gi] = lanes_of<T, W>(sg);
    if constexpr (W == 1) lift[gi] = lm[0] != 0;
    else std::memcpy(&lift[gi], lm, sizeof(Mask));
  }
  const double dt = (2.0 * M_PI / omega) / 997.0;
  double sink = 0.0;
  const auto t0 = std::chrono::steady_clock::now();
  for (long e = 0; e < evals; ++e) {
    const double t = dt * (e % 997);
    const double th = 0.05 + 1e-9 * (e & 1023);  // vary the state so nothing is hoisted
    for (int gi = 0; gi < groups; ++gi) {
      T* y = &ys[6 * gi];
      y[2] = y[2] * 0.0 + th;
      rhs(K, gaits[gi], t, y, lift[gi], signs[gi], &yd[6 * gi], &taus[3 * gi]);
    }
    if constexpr (W == 1) sink += yd[3];
    else sink += yd[3][0];
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (int gi = 0; gi < groups; ++gi)
    for (int l = 0; l < W; ++l) {
      const int i = gi * W + l;
      for (int j = 0; j < 6; ++j) {
        if constexpr (W == 1) out[9 * i + j] = yd[6 * gi + j];
        else out[9 * i + j] = yd[6 * gi + j][l];
      }
      for (int j = 0; j < 3; ++j) {
        if constexpr (W == 1) out[9 * i + 6 + j] = taus[3 * gi + j];
        else out[9 * i + 6 + j] = taus[3 * gi + j][l];
      }
    }
  if (sink == 12345.678) out[0] = sink;  // keep the loop
  return s;
}
