// A spatial chain's figures of merit from recorded samples (docs/model.md §15.9): the trailing
// tip's excursion across a direction, and the trapezoid means of the joint power's parts and of
// the fluke's force over a window of samples.  The steady solve (spatial_steady.cpp) and the run
// from rest (spatial_simulate.cpp) share them.
#pragma once

#include <vector>

#include "robodolphin/simulate.hpp"
#include "robodolphin/spatial_robot.hpp"

namespace robodolphin {

// The index of the trailing tip J_N among the model's points (throws when the model names none).
int spatial_tip_point(const SpatialRobot& robot);

// The diameter of the tip's recorded path over the samples [from, r.samples), projected on the
// plane normal to the unit vector e: its largest peak-to-peak excursion over the directions in that
// plane (m).  K samples of a smooth closed path fall short of its diameter by at most about
// (pi / K)^2 / 4 of it (a sampled sinusoid's error at its extrema).  NaN with fewer than 2 samples.
double tip_excursion_across(const SimResult& r, int tip, const double* e, int from);

// The means over the samples [from, r.samples) by the trapezoid rule: the joint power's positive and
// absolute parts joint by joint (W) and the switched load's force in N (r.fluke_force; 3 values, N).
// False, nothing written, when the samples span no time.
bool sampled_merit_means(const SimResult& r, int from, double& positive, double& absolute,
                         std::vector<double>& force);

}  // namespace robodolphin
