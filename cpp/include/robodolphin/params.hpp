// Robot and hydrodynamic constants (docs/model.md §5, §9).  A Robot is validated once
// at construction and immutable afterwards; per-run state lives in Dynamics.
#pragma once

#include <string>
#include <vector>

#include "robodolphin/model.hpp"

namespace robodolphin {

// Geometry and inertia, one entry per link [head, tail segments..., fluke].
struct RobotParams {
  std::vector<double> mass;          // m_i > 0, kg
  std::vector<double> length;        // L_i > 0, m
  std::vector<double> inertia;       // I_zz,i > 0 about the mass centre, kg m^2
  std::vector<double> area;          // A_i > 0, m^2 (head: normal-drag area A_1)
  std::vector<double> mass_centre;   // c_i in [0, 1]: G_i = J_{i-1} - c_i L_i e_i (head: unused)
  std::vector<double> hydro_centre;  // h_i in [0, 1]: H_i = J_{i-1} - h_i L_i e_i (head: unused)
};

enum class PlateModel { Paper, Sin };

struct HydroParams {
  double rho = 1000.0;              // water density, kg/m^3, > 0
  double head_axial_area = 0.0155;  // A_11, m^2, >= 0
  double C_D1 = 0.295;              // head axial drag coefficient, >= 0
  std::vector<double> C_N;          // per link normal-force coefficient, >= 0
  double AR = 2.0;                  // fluke aspect ratio, > 0
  double e = 1.0;                   // Oswald efficiency, in (0, 1]
  double C_Dx = 0.02;               // fluke profile drag, >= 0
  double alpha_stall = 0.2617993877991494;  // rad, in (0, pi/2)
  PlateModel plate_model = PlateModel::Paper;
  double g = 9.81;                  // m/s^2, >= 0
  double d = 0.01;                  // buoyancy arm, m (any finite sign)
  bool head_drag = true;
  bool tail_drag = true;
  bool fluke_force = true;
  bool buoyancy = true;
  // Added mass (docs/model.md §5.5): per link coefficient C_a,i >= 0 of the lateral added
  // mass per unit length m_a,i = C_a,i rho pi (w_i / 2)^2; empty means 0 on every link.
  std::vector<double> C_a;
};

RobotParams paper_robot_params();
HydroParams paper_hydro_params();

// The checks a Robot makes of its values (no model needed): throws
// std::invalid_argument naming the offending field and its valid range.
void validate(const RobotParams& robot, const HydroParams& hydro);

class Robot {
 public:
  // Throws std::invalid_argument naming the offending field and its valid range.
  // The model is generated_model(links) unless one is given (it must have as
  // many links as the robot; a loaded model library outlives every Robot).
  Robot(RobotParams robot, HydroParams hydro);
  Robot(RobotParams robot, HydroParams hydro, const GeneratedModel& model);

  int links() const { return links_; }
  const GeneratedModel& model() const { return *model_; }
  const RobotParams& robot() const { return robot_; }
  const HydroParams& hydro() const { return hydro_; }
  // Flat parameter vector in the model's param_names order: each name is a
  // per-link quantity and a 1-based link index (m3 = robot.mass[2]); see
  // params.cpp for the quantities a Robot supplies.
  const std::vector<double>& p() const { return p_; }
  double total_mass() const { return total_mass_; }
  double total_length() const { return total_length_; }
  // Lifting-line slope a = 2 pi / (1 + 2 / AR), 1/rad.
  double lift_slope() const { return lift_slope_; }
  // Lateral added mass per unit length of each link, kg/m: C_a,i rho pi (w_i/2)^2 with the
  // width w_i = A_i / L_i of a body link and the span sqrt(AR A_N) of the fluke.
  const std::vector<double>& added_mass_per_length() const { return added_mass_; }
  bool has_added_mass() const { return has_added_mass_; }

 private:
  void init(const GeneratedModel* model);

  RobotParams robot_;
  HydroParams hydro_;
  int links_;
  const GeneratedModel* model_;
  std::vector<double> p_;
  std::vector<double> added_mass_;
  bool has_added_mass_ = false;
  double total_mass_, total_length_, lift_slope_;
};

Robot paper_robot();

}  // namespace robodolphin
