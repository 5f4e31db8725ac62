// One recorded sample of a spatial chain (SimResult's spatial shapes, robodolphin/simulate.hpp).
#include "output.hpp"

namespace robodolphin {

void record_sample(const SpatialDynamics& d, SimResult& r, std::vector<double>& pos) {
  const int n = d.links();
  r.q.insert(r.q.end(), d.q().begin(), d.q().end());
  r.u.insert(r.u.end(), d.u().begin(), d.u().end());
  r.udot.insert(r.udot.end(), d.udot().begin(), d.udot().end());
  r.tau.insert(r.tau.end(), d.tau().begin(), d.tau().end());
  d.positions(pos);
  r.positions.insert(r.positions.end(), pos.begin(), pos.end());
  const std::vector<double>& R = d.rotations();
  const std::vector<double>& L = d.loads();
  for (int i = 0; i < n; ++i) {
    const double* Ri = R.data() + 9 * i;
    const Vec3 f = rotate(Ri, {L[6 * i], L[6 * i + 1], L[6 * i + 2]});
    const Vec3 m = rotate(Ri, {L[6 * i + 3], L[6 * i + 4], L[6 * i + 5]});
    r.link_force.insert(r.link_force.end(), {f.x, f.y, f.z});
    r.link_moment.insert(r.link_moment.end(), {m.x, m.y, m.z});
  }
  r.rotation.insert(r.rotation.end(), R.begin(), R.end());
  const Vec3 fluke = d.switched_force_n();
  r.fluke_force.insert(r.fluke_force.end(), {fluke.x, fluke.y, fluke.z});
  r.alpha.push_back(d.alpha());
  r.branch.push_back(d.branch());
  r.power.push_back(d.joint_power());
  r.kinetic_energy.push_back(d.kinetic_energy());
  r.load_power.push_back(d.load_power());
  r.drag_power.push_back(d.drag_power());
  ++r.samples;
}

}  // namespace robodolphin
