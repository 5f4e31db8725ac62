// The entry points of the two translation units (each compiled with its own flags).
#pragma once

// Evaluate the RHS `evals` times for each of `points` points (points a multiple of the lane width),
// the state varied per evaluation as bindings/_bench.cpp's bench_rhs; returns seconds.  out receives
// the last ydot and tau of every point (6 + 3 per point) for the bit-for-bit check.
// mixed: the fluke's branch per point alternates lift / plate+ / lift / plate- (else all lift).
// trig: 0 libm per lane, 1 the AVX2 polynomial sincos (lanes only).
double bench_scalar(long evals, int points, bool mixed, double* out);
double bench_lanes(long evals, int points, bool mixed, int trig, double* out);
int lane_width();
const char* lanes_flags();

// A map's points run from rest in lock-step lanes (lockstep.hpp): coeffs the paper's gait (3 joints
// x 25), omega rad/s; y_out 6 per point; counts: steps, rejected, RHS (lane-)evaluations, switches,
// locating evaluations, summed over the groups.  Returns seconds.
double run_scalar(const double* coeffs, double omega, int points, double periods, double rtol, double atol,
                  double* y_out, long* counts);
double run_lanes(const double* coeffs, double omega, int points, double periods, double rtol, double atol,
                 int trig, double* y_out, long* counts);
