// The planar 4-link right-hand side of Dynamics::prescribed (cpp/src/dynamics.cpp) for the paper's
// robot with its default loads (head drag, tail plate drag, the fluke, head buoyancy), written once
// on a lane type T: T = double is one point, T = a GCC vector of W doubles is W points in lock-step
// (one shared t, per-lane state, gait and fluke branch).  Included by rhs_scalar.cpp and
// rhs_lanes.cpp inside an unnamed namespace, so each is compiled with its own flags.
//
// Each piece is the core's arithmetic in the core's order: the emitted kinematics_sc and
// mass_forcing_sc (rewritten by template_links.py), hydro.hpp's formulas, gait.cpp's harmonic sums,
// dynamics.cpp's reduce_and_solve<6>; the fluke's branch is chosen per lane by a select instead of a
// branch (both forces are computed).  Not the core: no virtual load classes, no power tracking.

// (the includer includes <cmath> and defines sincos_, atan2_, sqrt_, abs_, select_ for T first)

#include "links4_lanes.hpp"

struct Consts {
  double p[24];
  double k_axial, k_normal, k_plate;          // head axial/normal, tail plate: -1/2 rho A C (kg/m)
  double lift_slope, half_rho_A, pi_e_AR, C_Dx, half_rho, A4, C_N4;
  double m1_g_d;
  Consts() {
    const double m[4] = {7.23, 8.45e-2, 8.45e-2, 0.4845}, L[4] = {0.36, 0.10, 0.10, 0.12},
                 I[4] = {8.9652e-2, 3.26e-5, 3.26e-5, 1.45e-3}, c[4] = {0.5, 0.5, 0.5, 0.25},
                 h[4] = {0.5, 0.5, 0.5, 0.25};
    for (int i = 0; i < 4; ++i) {
      p[5 * i] = m[i]; p[5 * i + 1] = L[i]; p[5 * i + 2] = I[i]; p[5 * i + 3] = c[i]; p[5 * i + 4] = h[i];
      p[20 + i] = 0.0;
    }
    const double rho = 1000.0;
    k_axial = -0.5 * rho * 0.0155 * 0.295;
    k_normal = -0.5 * rho * 6.72e-2 * 0.5;
    k_plate = -0.5 * rho * 4.255e-3 * 1.28;
    const double AR = 2.0, e = 1.0;
    A4 = 3.24e-2; C_N4 = 1.28; C_Dx = 0.02;
    lift_slope = 2.0 * M_PI / (1.0 + 2.0 / AR);
    half_rho = 0.5 * rho;
    half_rho_A = 0.5 * rho * A4;
    pi_e_AR = M_PI * e * AR;
    m1_g_d = 7.23 * 9.81 * 0.01;
  }
};

// The gait of W lanes: per harmonic k two rows of 10 (3 joints x (theta, theta'/w, -theta''/w^2),
// padded), as gait.cpp's table, each entry a lane value (one point's coefficient per lane).
template <class T>
struct LaneGait {
  double omega = 0.0;
  int H = 12;
  T a0[3];
  T table[12 * 20];
};

template <class T>
inline void gait_sums(const LaneGait<T>& g, double c1, double s1, T* a) {
  if constexpr (sizeof(T) == sizeof(double)) {
    harmonic_sums10(g.H, g.table, c1, s1, a);  // the includer's copy of gait.cpp's (AVX2 clone)
  } else {
    for (int i = 0; i < 10; ++i) a[i] = T{};
    double ck = 1.0, sk = 0.0;
    const T* row = g.table;
    for (int k = 1; k <= g.H; ++k, row += 20) {
      const double cn = ck * c1 - sk * s1;
      sk = sk * c1 + ck * s1;
      ck = cn;
      for (int i = 0; i < 10; ++i) a[i] += row[i] * ck + row[10 + i] * sk;
    }
  }
}

// The gait at one time for every lane (c1, s1 shared), or at a time per lane (event location).
template <class T>
inline void gait_eval(const LaneGait<T>& g, double t, T* theta, T* dtheta, T* ddtheta) {
  const double wt = g.omega * t;
  const double c1 = std::cos(wt), s1 = std::sin(wt);  // shared by the lanes: one t
  T a[10];
  gait_sums(g, c1, s1, a);
  const double w2 = g.omega * g.omega;
  for (int j = 0; j < 3; ++j) {
    theta[j] = g.a0[j] + a[3 * j];
    dtheta[j] = g.omega * a[3 * j + 1];
    ddtheta[j] = -w2 * a[3 * j + 2];
  }
}
template <class T, class Tt, class = std::enable_if_t<!std::is_same_v<Tt, double>>>
inline void gait_eval(const LaneGait<T>& g, Tt t, T* theta, T* dtheta, T* ddtheta) {
  const T wt = g.omega * t;
  T c1, s1;
  sincos_(wt, s1, c1);
  T a[10];
  for (int i = 0; i < 10; ++i) a[i] = T{};
  T ck = T{} + 1.0, sk = T{};
  const T* row = g.table;
  for (int k = 1; k <= g.H; ++k, row += 20) {
    const T cn = ck * c1 - sk * s1;
    sk = sk * c1 + ck * s1;
    ck = cn;
    for (int i = 0; i < 10; ++i) a[i] += row[i] * ck + row[10 + i] * sk;
  }
  const double w2 = g.omega * g.omega;
  for (int j = 0; j < 3; ++j) {
    theta[j] = g.a0[j] + a[3 * j];
    dtheta[j] = g.omega * a[3 * j + 1];
    ddtheta[j] = -w2 * a[3 * j + 2];
  }
}

// lift_mask: all-ones lanes (T's comparison result type) take the lift branch, the others the plate
// with sign plate_sign (+1 or -1) per lane.
template <class T, class Mask>
inline void rhs(const Consts& K, const LaneGait<T>& g, double t, const T* y, Mask lift_mask, T plate_sign,
                T* ydot, T* tau) {
  T theta[3], dth[3], ddth[3];
  gait_eval(g, t, theta, dth, ddth);
  T q[6], u[6], b[6];
  q[0] = y[0]; q[1] = y[1]; q[2] = y[2];
  u[0] = y[3]; u[1] = y[4]; u[2] = y[5];
  T rate = y[5], acc = T{};
  b[0] = b[1] = b[2] = T{};
  for (int k = 0; k < 3; ++k) {
    q[3 + k] = theta[k];
    rate += dth[k];
    acc += ddth[k];
    u[3 + k] = rate;
    b[3 + k] = acc;
  }
  T sc[8], vh[8];
  rd_lanes::links4::kinematics_sc(q, u, K.p, sc, vh);
  T loads[15];
  for (int i = 0; i < 15; ++i) loads[i] = T{};
  // e_k = (c, s), n_k = (-s, c); v at H_k = vh[2k], vh[2k+1]
  {  // head drag at O_1
    const T ex = sc[1], ey = sc[0], vx = vh[0], vy = vh[1];
    const T nx = -ey, ny = ex;
    const T vp = vx * ex + vy * ey, vn = vx * nx + vy * ny;
    const T fa = K.k_axial * abs_(vp) * vp;
    const T fn = K.k_normal * abs_(vn) * vn;
    loads[0] += fa * ex + fn * nx;
    loads[1] += fa * ey + fn * ny;
  }
  for (int k = 1; k <= 2; ++k) {  // tail plates at H_2, H_3
    const T ex = sc[2 * k + 1], ey = sc[2 * k], vx = vh[2 * k], vy = vh[2 * k + 1];
    const T nx = -ey, ny = ex;
    const T vn = vx * nx + vy * ny;
    const T f = K.k_plate * abs_(vn) * vn;
    loads[3 * k] += f * nx;
    loads[3 * k + 1] += f * ny;
  }
  loads[2] += -K.m1_g_d * sc[0];  // buoyancy moment (the core: -m1 g d sin(phi_1))
  {  // the fluke at H_4
    const T ex = sc[7], ey = sc[6], vx = vh[6], vy = vh[7];
    const T nx = -ey, ny = ex;
    const T vpar = vx * ex + vy * ey, vperp = vx * nx + vy * ny;
    const T alpha = atan2_(vperp, vpar);
    const T U2 = vx * vx + vy * vy;
    const T hAU = K.half_rho_A * sqrt_(U2);
    const T CL = K.lift_slope * alpha;
    const T CD = CL * CL / K.pi_e_AR + K.C_Dx;
    const T fl = hAU * CL, fd = -hAU * CD;
    const T lx = fl * vy + fd * vx, ly = -fl * vx + fd * vy;
    const T f = K.half_rho * U2 * K.A4 * K.C_N4;
    const T px = -plate_sign * f * nx, py = -plate_sign * f * ny;
    loads[9] += select_(lift_mask, lx, px);
    loads[10] += select_(lift_mask, ly, py);
  }
  T M[36], F[6];
  rd_lanes::links4::mass_forcing_sc(sc, u, K.p, loads, M, F);
  // dynamics.cpp reduce_and_solve<6>
  constexpr int nu = 6;
  T ms0 = T{}, ms1 = T{}, ang_ms = T{}, ang_r = T{}, mb0 = T{}, mb1 = T{};
  for (int c = 2; c < nu; ++c) {
    ms0 += M[c];
    ms1 += M[nu + c];
    mb0 += M[c] * b[c];
    mb1 += M[nu + c] * b[c];
  }
  for (int r = 2; r < nu; ++r) {
    const T* Mr = M + r * nu;
    T mb = T{};
    for (int c = 2; c < nu; ++c) {
      ang_ms += Mr[c];
      mb += Mr[c] * b[c];
    }
    ang_r += F[r] - mb;
  }
  const T i0 = 1.0 / M[0];
  const T l10 = M[1] * i0;
  const T l20 = ms0 * i0;
  const T d1 = M[nu + 1] - l10 * M[1];
  const T i1 = 1.0 / d1;
  const T l21 = (ms1 - l20 * M[1]) * i1;
  const T i2 = 1.0 / (ang_ms - l20 * ms0 - l21 * l21 * d1);
  const T r0 = F[0] - mb0, r1 = F[1] - mb1, r2 = ang_r;
  const T y1 = r1 - l10 * r0, y2 = r2 - l20 * r0 - l21 * y1;
  const T x2 = y2 * i2;
  const T x1 = y1 * i1 - l21 * x2;
  const T x0 = r0 * i0 - l10 * x1 - l20 * x2;
  // the joint torques from the angular rows, as reduce_and_solve
  T ud[nu];
  ud[0] = x0;
  ud[1] = x1;
  for (int c = 2; c < nu; ++c) ud[c] = x2 + b[c];
  T prev = T{};
  for (int i = 0; i < nu - 3; ++i) {
    const T* Mr = M + (2 + i) * nu;
    T res = -F[2 + i];
    for (int c = 0; c < nu; ++c) res += Mr[c] * ud[c];
    tau[i] = prev - res;
    prev = tau[i];
  }
  ydot[0] = u[0];
  ydot[1] = u[1];
  ydot[2] = u[2];
  ydot[3] = x0;
  ydot[4] = x1;
  ydot[5] = x2;
}
