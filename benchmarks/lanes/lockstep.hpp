// A dopri5 run of W points in lock-step lanes: one shared t and step (the worst lane's error decides
// acceptance and the next step: the minimum of the lanes' proposals), each lane its own state, gait
// and fluke branch; a stall switch in any lane ends the step for every lane at the earliest located
// crossing (the lanes' states there from the step's dense output).  W = 1 is the one-point run of
// the same code: the peer it is measured against.  Included by rhs_scalar.cpp and rhs_lanes.cpp
// inside their unnamed namespace, after rhs.hpp and driver.hpp.
//
// A prototype for the measurement, not the core's driver: Boost.Odeint's controller law and error
// norm (max |err| / (atol + rtol (|y| + h |y'|))), and its dense output (the 4th-order continuous
// extension), but Illinois regula falsi for the crossing
// (the core: Brent), no graze check, no sliding.

// The fluke's switching functions of docs/model.md §6 (Fluke::switching_functions): g0 = v_perp cos
// a_s - v_par sin a_s, g1 = v_perp cos a_s + v_par sin a_s, g2 = v_perp.
template <class T, class Tt>
inline void switching(const Consts& K, const LaneGait<T>& g, Tt t, const T* y, T* gs) {
  T theta[3], dth[3], ddth[3];
  gait_eval(g, t, theta, dth, ddth);
  T q[6], u[6];
  q[0] = y[0]; q[1] = y[1]; q[2] = y[2];
  u[0] = y[3]; u[1] = y[4]; u[2] = y[5];
  T rate = y[5];
  for (int k = 0; k < 3; ++k) {
    q[3 + k] = theta[k];
    rate += dth[k];
    u[3 + k] = rate;
  }
  T sc[8], vh[8];
  rd_lanes::links4::kinematics_sc(q, u, K.p, sc, vh);
  const T ex = sc[7], ey = sc[6], vx = vh[6], vy = vh[7];
  const T vpar = vx * ex + vy * ey, vperp = -vx * ey + vy * ex;
  const double ca = std::cos(15.0 * M_PI / 180), sa = std::sin(15.0 * M_PI / 180);
  gs[0] = vperp * ca - vpar * sa;
  gs[1] = vperp * ca + vpar * sa;
  gs[2] = vperp;
}

template <class T>
inline double lane(const T& v, int l) {
  if constexpr (sizeof(T) == sizeof(double)) { (void)l; return v; }
  else return v[l];
}
template <class T>
inline void set_lane(T& v, int l, double x) {
  if constexpr (sizeof(T) == sizeof(double)) { (void)l; v = x; }
  else v[l] = x;
}

struct RunStats {
  long steps = 0, rejected = 0, rhs = 0, switches = 0, locate_evals = 0;
};

// regime per lane: 0 lift, 1 plate+, 2 plate-; the surfaces that end each (g > 0 | g < 0 branches
// of Fluke::surface): lift: g0 up -> plate+, g1 down -> plate-; plate+: g0 down -> lift, g2 down ->
// plate-; plate-: g1 up -> lift, g2 up -> plate+.
inline int next_regime(int r, const double* g_old, const double* g_new) {
  if (r == 0) {
    if (g_old[0] <= 0 && g_new[0] > 0) return 1;
    if (g_old[1] >= 0 && g_new[1] < 0) return 2;
  } else if (r == 1) {
    if (g_old[0] >= 0 && g_new[0] < 0) return 0;
    if (g_old[2] >= 0 && g_new[2] < 0) return 2;
  } else {
    if (g_old[1] <= 0 && g_new[1] > 0) return 0;
    if (g_old[2] <= 0 && g_new[2] > 0) return 1;
  }
  return r;
}

template <class T, class Mask, int W>
struct Lockstep {
  const Consts& K;
  const LaneGait<T>& g;
  int regime[W];
  Mask lift;
  T sign;
  RunStats st;
  Lockstep(const Consts& k, const LaneGait<T>& gg) : K(k), g(gg) {
    for (int l = 0; l < W; ++l) regime[l] = 0;
    masks();
  }
  void masks() {
    double s[W];
    long m[W];
    for (int l = 0; l < W; ++l) {
      m[l] = regime[l] == 0 ? -1 : 0;
      s[l] = regime[l] == 2 ? -1.0 : 1.0;
    }
    if constexpr (W == 1) lift = m[0] != 0;
    else std::memcpy(&lift, m, sizeof(Mask));
    std::memcpy(&sign, s, sizeof(T));
  }
  void f(double t, const T* y, T* dy) {
    T tau[3];
    rhs(K, g, t, y, lift, sign, dy, tau);
    ++st.rhs;
  }
  // Boost.Odeint's dopri5 calc_state (Shampine's 4th-order continuous extension from the stages),
  // at one time or at a time per lane.
  template <class Tt>
  static void dense(double t0, double h, const T* y0, const T* const* k, Tt t, T* out) {
    const Tt th = (t - t0) / h;
    const Tt X1 = 5.0 * (2558722523.0 - 31403016.0 * th) / 11282082432.0;
    const Tt X3 = 100.0 * (882725551.0 - 15701508.0 * th) / 32700410799.0;
    const Tt X4 = 25.0 * (443332067.0 - 31403016.0 * th) / 1880347072.0;
    const Tt X5 = 32805.0 * (23143187.0 - 3489224.0 * th) / 199316789632.0;
    const Tt X6 = 55.0 * (29972135.0 - 7076736.0 * th) / 822651844.0;
    const Tt X7 = 10.0 * (7414447.0 - 829305.0 * th) / 29380423.0;
    const Tt tm1 = th - 1.0, th2 = th * th;
    const Tt A = th2 * (3.0 - 2.0 * th), B = th2 * tm1, C = th2 * tm1 * tm1, D = th * tm1 * tm1;
    const Tt b1 = A * (35.0 / 384) - C * X1 + D, b3 = A * (500.0 / 1113) + C * X3, b4 = A * (125.0 / 192) - C * X4,
             b5 = A * (-2187.0 / 6784) + C * X5, b6 = A * (11.0 / 84) - C * X6, b7 = B + C * X7;
    for (int i = 0; i < 6; ++i)
      out[i] = y0[i] + (h * b1) * k[0][i] + (h * b3) * k[2][i] + (h * b4) * k[3][i] + (h * b5) * k[4][i] +
               (h * b6) * k[5][i] + (h * b7) * k[6][i];
  }

  void run(double t_end, double rtol, double atol, T* y) {
    // Dormand-Prince 5(4) tableau
    constexpr double c2 = 1.0 / 5, c3 = 3.0 / 10, c4 = 4.0 / 5, c5 = 8.0 / 9;
    constexpr double a21 = 1.0 / 5, a31 = 3.0 / 40, a32 = 9.0 / 40, a41 = 44.0 / 45, a42 = -56.0 / 15,
                     a43 = 32.0 / 9, a51 = 19372.0 / 6561, a52 = -25360.0 / 2187, a53 = 64448.0 / 6561,
                     a54 = -212.0 / 729, a61 = 9017.0 / 3168, a62 = -355.0 / 33, a63 = 46732.0 / 5247,
                     a64 = 49.0 / 176, a65 = -5103.0 / 18656, b1 = 35.0 / 384, b3 = 500.0 / 1113,
                     b4 = 125.0 / 192, b5 = -2187.0 / 6784, b6 = 11.0 / 84;
    constexpr double e1 = 71.0 / 57600, e3 = -71.0 / 16695, e4 = 71.0 / 1920, e5 = -17253.0 / 339200,
                     e6 = 22.0 / 525, e7 = -1.0 / 40;
    double t = 0.0, h = 1e-4;
    T k1[6], k2[6], k3[6], k4[6], k5[6], k6[6], k7[6], yt[6], yn[6];
    f(t, y, k1);
    T gold[3];
    switching(K, g, t, y, gold);
    while (t < t_end) {
      if (st.steps + st.rejected > 5000000) {  // a guard for the measurement: report, do not hang
        std::fprintf(stderr, "lockstep: more than 5e6 steps by t = %.9g s (h = %.3g s)\n", t, h);
        break;
      }
      if (t + h > t_end) h = t_end - t;
      for (int i = 0; i < 6; ++i) yt[i] = y[i] + h * (a21 * k1[i]);
      f(t + c2 * h, yt, k2);
      for (int i = 0; i < 6; ++i) yt[i] = y[i] + h * (a31 * k1[i] + a32 * k2[i]);
      f(t + c3 * h, yt, k3);
      for (int i = 0; i < 6; ++i) yt[i] = y[i] + h * (a41 * k1[i] + a42 * k2[i] + a43 * k3[i]);
      f(t + c4 * h, yt, k4);
      for (int i = 0; i < 6; ++i) yt[i] = y[i] + h * (a51 * k1[i] + a52 * k2[i] + a53 * k3[i] + a54 * k4[i]);
      f(t + c5 * h, yt, k5);
      for (int i = 0; i < 6; ++i)
        yt[i] = y[i] + h * (a61 * k1[i] + a62 * k2[i] + a63 * k3[i] + a64 * k4[i] + a65 * k5[i]);
      f(t + h, yt, k6);
      for (int i = 0; i < 6; ++i) yn[i] = y[i] + h * (b1 * k1[i] + b3 * k3[i] + b4 * k4[i] + b5 * k5[i] + b6 * k6[i]);
      f(t + h, yn, k7);
      // error: max over components and lanes
      T en = T{};
      for (int i = 0; i < 6; ++i) {
        const T err = h * (e1 * k1[i] + e3 * k3[i] + e4 * k4[i] + e5 * k5[i] + e6 * k6[i] + e7 * k7[i]);
        const T sc = atol + rtol * (abs_(y[i]) + h * abs_(k1[i]));
        const T r = abs_(err) / sc;
        en = select_(r > en, r, en);
      }
      double err = 0.0;
      for (int l = 0; l < W; ++l) err = std::max(err, lane(en, l));
      if (!(err <= 1.0)) {
        h *= std::max(0.9 * std::pow(err, -1.0 / 3.0), 0.2);
        ++st.rejected;
        continue;
      }
      // stall switches in this step: the earliest crossing over the lanes
      T gnew[3];
      switching(K, g, t + h, yn, gnew);
      const T* ks[7] = {k1, k2, k3, k4, k5, k6, k7};
      double t_ev = t + h;
      int ev_lane = -1, ev_regime = 0;
      int target[W];
      bool any = false;
      double go[W][3];
      for (int l = 0; l < W; ++l) {
        for (int i = 0; i < 3; ++i) go[l][i] = lane(gold[i], l);
        const double gn[3] = {lane(gnew[0], l), lane(gnew[1], l), lane(gnew[2], l)};
        target[l] = next_regime(regime[l], go[l], gn);
        any = any || target[l] != regime[l];
      }
      if (any) {
        // Illinois regula falsi on the dense output, every switching lane at once (a time per lane):
        // a on the old branch's side, b past the crossing; the surface is the lane's crossed one.
        T a = T{} + t, b = T{} + (t + h);
        double fa[W], fb[W];
        int surf[W], side[W];
        for (int l = 0; l < W; ++l) {
          side[l] = 0;
          surf[l] = 0;
          if (target[l] == regime[l]) { fa[l] = -1.0; fb[l] = 1.0; continue; }
          const int r = regime[l], q = target[l];
          surf[l] = (r == 0) ? (q == 1 ? 0 : 1) : (r == 1) ? (q == 0 ? 0 : 2) : (q == 0 ? 1 : 2);
          fa[l] = go[l][surf[l]];
          fb[l] = lane(gnew[surf[l]], l);
        }
        const double tol = 1e-13 * (1.0 + std::fabs(t + h));
        for (int it = 0; it < 60; ++it) {
          double width = 0.0;
          for (int l = 0; l < W; ++l)
            if (target[l] != regime[l]) width = std::max(width, lane(b, l) - lane(a, l));
          if (width <= tol) break;
          T m = 0.5 * (a + b);
          for (int l = 0; l < W; ++l) {
            if (target[l] == regime[l]) continue;
            const double al = lane(a, l), bl = lane(b, l);
            if (bl - al <= tol) { set_lane(m, l, bl); continue; }
            double ml = bl - fb[l] * (bl - al) / (fb[l] - fa[l]);
            if (!(ml > al && ml < bl)) ml = 0.5 * (al + bl);
            set_lane(m, l, ml);
          }
          T ym[6], gm[3];
          if constexpr (W == 1) {
            dense(t, h, y, ks, double(m), ym);
            switching(K, g, double(m), ym, gm);
          } else {
            dense(t, h, y, ks, m, ym);
            switching(K, g, m, ym, gm);
          }
          ++st.locate_evals;
          for (int l = 0; l < W; ++l) {
            if (target[l] == regime[l] || lane(b, l) - lane(a, l) <= tol) continue;
            const double fm = lane(gm[surf[l]], l);
            if (fm == 0.0 || (fm > 0) == (fb[l] > 0)) {
              set_lane(b, l, lane(m, l));
              fb[l] = fm;
              if (side[l] == 1) fa[l] *= 0.5;
              side[l] = 1;
            } else {
              set_lane(a, l, lane(m, l));
              fa[l] = fm;
              if (side[l] == -1) fb[l] *= 0.5;
              side[l] = -1;
            }
          }
        }
        for (int l = 0; l < W; ++l)
          if (target[l] != regime[l] && lane(b, l) < t_ev) {
            t_ev = lane(b, l);
            ev_lane = l;
            ev_regime = target[l];
          }
      }
      ++st.steps;
      const double h_used = h;
      if (err < 0.5) h *= 0.9 * std::pow(std::max(err, std::pow(5.0, -5.0)), -1.0 / 5.0);
      if (ev_lane < 0) {
        for (int i = 0; i < 6; ++i) { y[i] = yn[i]; k1[i] = k7[i]; }
        for (int i = 0; i < 3; ++i) gold[i] = gnew[i];
        t += h_used;
      } else {  // every lane to t_ev; the switching lane changes branch
        T ye[6];
        dense(t, h_used, y, ks, t_ev, ye);
        for (int i = 0; i < 6; ++i) y[i] = ye[i];
        t = t_ev;
        regime[ev_lane] = ev_regime;
        ++st.switches;
        masks();
        f(t, y, k1);
        switching(K, g, t, y, gold);
      }
    }
  }
};

// `points` points (a multiple of W) of a map: the paper's gait with the fluke's joint scaled by
// k_amp = 0.6 + 0.8 i / (points - 1), each run from rest for `periods` periods.
template <class T, class Mask, int W>
double run_map(const double* coeffs, double omega, int points, double periods, double rtol, double atol, double* y_out,
               long* counts) {
  const Consts K;
  const int groups = points / W;
  std::vector<LaneGait<T>> gaits(groups);
  for (int gi = 0; gi < groups; ++gi) {
    double a0[3][W], tab[240][W];
    for (int l = 0; l < W; ++l) {
      const int i = gi * W + l;
      const double k_amp = points > 1 ? 0.6 + 0.8 * i / (points - 1) : 1.0;
      for (int j = 0; j < 3; ++j) {
        const double s = j == 2 ? k_amp : 1.0;
        const double* c = coeffs + 25 * j;
        a0[j][l] = s * c[0];
        for (int k = 1; k <= 12; ++k) {
          const double a = s * c[2 * k - 1], b = s * c[2 * k];
          double* P = &tab[20 * (k - 1)][0];
          (void)P;
          tab[20 * (k - 1) + 3 * j][l] = a;
          tab[20 * (k - 1) + 3 * j + 1][l] = k * b;
          tab[20 * (k - 1) + 3 * j + 2][l] = double(k) * k * a;
          tab[20 * (k - 1) + 10 + 3 * j][l] = b;
          tab[20 * (k - 1) + 10 + 3 * j + 1][l] = -k * a;
          tab[20 * (k - 1) + 10 + 3 * j + 2][l] = double(k) * k * b;
        }
      }
      for (int k = 1; k <= 12; ++k) {
        tab[20 * (k - 1) + 9][l] = 0.0;
        tab[20 * (k - 1) + 19][l] = 0.0;
      }
    }
    LaneGait<T>& g = gaits[gi];
    g.omega = omega;
    g.H = 12;
    for (int j = 0; j < 3; ++j) g.a0[j] = lanes_of<T, W>(a0[j]);
    for (int r = 0; r < 240; ++r) g.table[r] = lanes_of<T, W>(tab[r]);
  }
  const double t_end = periods * 2.0 * M_PI / omega;
  for (int c = 0; c < 5; ++c) counts[c] = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (int gi = 0; gi < groups; ++gi) {
    Lockstep<T, Mask, W> ls(K, gaits[gi]);
    T y[6];
    for (int i = 0; i < 6; ++i) y[i] = T{};
    ls.run(t_end, rtol, atol, y);
    for (int l = 0; l < W; ++l)
      for (int i = 0; i < 6; ++i) y_out[6 * (gi * W + l) + i] = lane(y[i], l);
    counts[0] += ls.st.steps;
    counts[1] += ls.st.rejected;
    counts[2] += ls.st.rhs;
    counts[3] += ls.st.switches;
    counts[4] += ls.st.locate_evals;
  }
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
