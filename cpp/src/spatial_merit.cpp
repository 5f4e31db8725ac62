#include "spatial_merit.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "robodolphin/spatial_model.hpp"

namespace robodolphin {

int spatial_tip_point(const SpatialRobot& robot) {
  const SpatialModel& m = robot.model();
  const std::string tip = "J" + std::to_string(robot.links());
  for (int i = 0; i < m.points; ++i)
    if (tip == m.point_names[i]) return i;
  throw std::invalid_argument("the spatial model names no trailing tip " + tip);
}

double tip_excursion_across(const SimResult& r, int tip, const double* e, int from) {
  const int np = r.points, n = r.samples - from;
  if (n < 2) return std::numeric_limits<double>::quiet_NaN();
  std::vector<double> p(3 * static_cast<std::size_t>(n));
  for (int s = 0; s < n; ++s) {
    const double* x = r.positions.data() + (static_cast<std::size_t>(s + from) * np + tip) * 3;
    const double along = x[0] * e[0] + x[1] * e[1] + x[2] * e[2];
    for (int k = 0; k < 3; ++k) p[3 * s + k] = x[k] - along * e[k];
  }
  double diameter2 = 0.0;
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      const double dx = p[3 * i] - p[3 * j], dy = p[3 * i + 1] - p[3 * j + 1], dz = p[3 * i + 2] - p[3 * j + 2];
      diameter2 = std::max(diameter2, dx * dx + dy * dy + dz * dz);
    }
  return std::sqrt(diameter2);
}

bool sampled_merit_means(const SimResult& r, int from, double& positive, double& absolute,
                         std::vector<double>& force) {
  const int nj = r.links - 1, nu = r.links + 5;
  auto parts = [&](int s, double& pos, double& abs) {
    pos = abs = 0.0;
    for (int k = 0; k < nj; ++k) {
      const double p = r.tau[s * nj + k] * r.u[s * nu + 6 + k];
      pos += std::max(p, 0.0);
      abs += std::fabs(p);
    }
  };
  const bool forces = r.fluke_force.size() == 3 * static_cast<std::size_t>(r.samples);
  double pe = 0.0, ae = 0.0, f[3] = {0.0, 0.0, 0.0};
  for (int s = from + 1; s < r.samples; ++s) {
    double p0, a0, p1, a1;
    parts(s - 1, p0, a0);
    parts(s, p1, a1);
    const double dt = r.t[s] - r.t[s - 1];
    pe += 0.5 * dt * (p0 + p1);
    ae += 0.5 * dt * (a0 + a1);
    if (forces)
      for (int k = 0; k < 3; ++k) f[k] += 0.5 * dt * (r.fluke_force[3 * (s - 1) + k] + r.fluke_force[3 * s + k]);
  }
  if (r.samples - from < 2) return false;
  const double span = r.t[r.samples - 1] - r.t[from];
  if (!(span > 0)) return false;
  positive = pe / span;
  absolute = ae / span;
  force.clear();
  if (forces) force = {f[0] / span, f[1] / span, f[2] / span};
  return true;
}

}  // namespace robodolphin
