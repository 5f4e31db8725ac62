// The emitted equations of motion of one chain length, behind function pointers
// so the core can pick the model at run time from the robot's link count.
#pragma once

#include <string>
#include <vector>

namespace robodolphin {

struct GeneratedModel {
  int links;
  int coords;  // N + 2: q = (x, y, theta_1..theta_N)
  int params;  // 5 per link: m, L, I, c, h
  int loads;   // 3 per link (R_ix, R_iy at H_i, T_i) then N - 1 joint torques
  int points;
  const char* definition_hash;  // sha256 of the model definition the code was derived from
  const char* const* param_names;
  const char* const* load_names;
  const char* const* point_names;
  void (*mass_matrix)(const double* q, const double* p, double* M) noexcept;
  void (*forcing)(const double* q, const double* u, const double* p, const double* loads,
                  double* F) noexcept;
  void (*forcing_velocity)(const double* q, const double* u, const double* p, double* F) noexcept;
  void (*positions)(const double* q, const double* p, double* pos) noexcept;
  void (*velocities)(const double* q, const double* u, const double* p, double* vel) noexcept;
  // The right-hand side's pair: sc = (sin phi_i, cos phi_i) and the velocities of
  // O1, H2..HN in one pass, then M and F together from sc.
  void (*kinematics_sc)(const double* q, const double* u, const double* p, double* sc, double* vh) noexcept;
  void (*mass_forcing_sc)(const double* sc, const double* u, const double* p, const double* loads, double* M,
                          double* F) noexcept;

  // Index of a named point ("nose", "O1", "J1".., "G2".., "H2"..); throws if absent.
  int point_index(const std::string& name) const;
};

// The compiled model for `links` links; throws std::invalid_argument naming the
// available link counts when that model was not generated into this build.
const GeneratedModel& generated_model(int links);
std::vector<int> available_models();

}  // namespace robodolphin
