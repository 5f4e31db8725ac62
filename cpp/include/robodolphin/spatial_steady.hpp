// Steady swimming of a spatial chain by shooting on the quotient by the symmetries (docs/model.md
// §15.9).  Translations and turns about the vertical map motions onto motions (gravity is
// vertical, the water at rest and isotropic), so a straight swim is a periodic orbit only up to
// them, and a steady turn is a relative periodic orbit: after one period the state is the same up
// to a rotation about the vertical and a translation.  The map is shot on the quotient
//   z = (pitch, roll, v, w) at gait phase 0   (8 numbers: the head's attitude without its heading,
//        R_1 = R_y(heading) R_z(pitch) R_x(roll); its velocity and angular velocity in A_1),
// started from r = 0 and heading 0, and returns with the fixed point the symmetry's element over a
// period: the heading change and the displacement in the frame of the start heading (the
// relative periodic orbit of issue #20's turn solver: the turn's radius is |d_h| / (2 sin(dpsi/2))
// with d_h the horizontal displacement).  Prescribed mode.
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "robodolphin/steady.hpp"
#include "robodolphin/spatial_robot.hpp"

namespace robodolphin {

struct SpatialSteadyResult {
  SteadyStatus status = SteadyStatus::Failed;
  std::string message;
  std::vector<double> z;   // (pitch, roll, v_1, v_2, v_3, w_1, w_2, w_3) at phase 0: rad, m/s, rad/s
  std::vector<double> y0;  // the 13-entry state there, with r = 0 and heading 0
  // Per period on the cycle (NaN unless converged):
  double heading_change = std::numeric_limits<double>::quiet_NaN();  // rad (+: about +y)
  std::vector<double> displacement;  // O1's, in the frame of the start heading (x forward, y up), m
  double climb = std::numeric_limits<double>::quiet_NaN();                    // displacement[1], m
  double horizontal_displacement = std::numeric_limits<double>::quiet_NaN();  // |(dx, dz)|, m
  double mean_speed = std::numeric_limits<double>::quiet_NaN();   // dx / T, m/s (the planar steady speed)
  double path_speed = std::numeric_limits<double>::quiet_NaN();   // |displacement| / T, m/s
  std::vector<double> torque_amplitude;  // half peak-to-peak on the cycle, N m
  double mean_power = std::numeric_limits<double>::quiet_NaN();   // W
  double peak_alpha = std::numeric_limits<double>::quiet_NaN();   // the fluke's max |alpha|, rad
  // Figures of merit on the cycle (docs/model.md §15.9; the planar ones of §8 in 3D), NaN unless
  // converged: the joint power's positive and absolute parts' means, summed joint by joint (W); the
  // trailing tip J_N's excursion across the mean velocity e = displacement / |displacement|: the
  // diameter of its path over the period projected on the plane normal to e (m, from recorded
  // samples); the fluke force's mean in N (3, N) and its component along e (N; NaN without dense
  // output); the Strouhal number tip_excursion / (T path_speed) and the Froude efficiency
  // fluke_thrust path_speed / mean_power (NaN unless mean_power > 0).
  double mean_positive_power = std::numeric_limits<double>::quiet_NaN();
  double mean_absolute_power = std::numeric_limits<double>::quiet_NaN();
  double tip_excursion = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> fluke_force;
  double fluke_thrust = std::numeric_limits<double>::quiet_NaN();
  double strouhal = std::numeric_limits<double>::quiet_NaN();
  double froude_efficiency = std::numeric_limits<double>::quiet_NaN();
  // The cycle's Floquet multipliers (options.floquet and a periodic orbit; empty otherwise), as the
  // planar SteadyResult's: the quotient map's monodromy dP/dz (8 x 8 row-major), the multipliers by
  // modulus, largest first, their angles (rad) and the verdict ("" when not computed).
  std::vector<double> monodromy, floquet_modulus, floquet_angle;
  double floquet_max_modulus = std::numeric_limits<double>::quiet_NaN();
  std::string stability;
  double residual = 0.0;                 // max norm of P(z) - z (angles wrapped)
  std::vector<double> jacobian;          // the last 8 x 8 Jacobian of P(z) - z, row-major (warm starts)
  int iterations = 0;
  double periods_integrated = 0.0;
  long rhs_evals = 0;
  long floquet_rhs_evals = 0;  // the Floquet multipliers' monodromy maps, apart from rhs_evals
  long merit_rhs_evals = 0;  // the recorded period of the tip's path (dense output only), apart from rhs_evals
};

// The quotient coordinates of a 13-entry prescribed state (r and the heading dropped), and the
// state of z with r = 0 and heading 0.
std::vector<double> spatial_quotient(const std::vector<double>& y);
std::vector<double> spatial_state(const std::vector<double>& z);

// guess: optional z (8) or a whole 13-entry state (its quotient is taken), e.g. the end of a run
// from rest; jacobian: optional 8 x 8 row-major (a neighbour's).  Throws std::invalid_argument for
// bad options or inputs; a solve that fails is a Failed result with a message.
SpatialSteadyResult steady_state(const SpatialRobot& robot, const FourierGait& gait, const SteadyOptions& options,
                                 const std::vector<double>* guess = nullptr,
                                 const std::vector<double>* jacobian = nullptr);

}  // namespace robodolphin
