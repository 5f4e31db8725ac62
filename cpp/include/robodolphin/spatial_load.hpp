// The load interface of the spatial chain (docs/design/core.md §3.4, docs/model.md §15): the
// planar interface (load.hpp) in three dimensions.  A spatial load reads a SpatialMotion (per link
// the rotation R_i, [v_Hi]_i, [v_Gi]_i and w_i, which the model's kinematics_sc gives) and adds
// to a SpatialLoads: per link a force at H_i and a moment, both in the link frame A_i (the
// spatial model's loads vector, docs/model.md §14.2).  Spatial load types register themselves
// (SpatialLoadRegistration in their .cpp) with their parameter specs; a SpatialRobot instantiates
// every registered type in `order`.  Keys a planar load declares are read here through
// loads/keys.hpp: each key is declared once.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "robodolphin/hydro.hpp"
#include "robodolphin/load.hpp"
#include "robodolphin/ramp.hpp"
#include "robodolphin/vec3.hpp"

namespace robodolphin {

struct SpatialModel;

// The chain's motion at one evaluation, as a load reads it.
struct SpatialMotion {
  int links = 0;
  double t = 0.0;               // time, s (for scheduled loads)
  double omega = 0.0;           // the gait's angular frequency, rad/s (schedules in its period)
  const double* R = nullptr;    // 9 per link: the rotation of A_i in N, row-major (A_i components to N)
  const double* vh = nullptr;   // 3 per link: velocity of H_i (H_1 = O1) in A_i, m/s
  const double* vg = nullptr;   // 3 per link: velocity of G_i in A_i, m/s
  const double* w = nullptr;    // 3 per link: angular velocity of link i in A_i, rad/s
  // The controller's hook (#21): set per scheduled input (the flippers' deflections, rad) to
  // override the schedules; nullptr: the schedules of the configuration.
  const double* controls = nullptr;
  // A maneuver's ramp on the scheduled inputs (robodolphin/ramp.hpp), or nullptr.
  const InputRamp* ramp = nullptr;
  Vec3 velocity(int i) const { return {vh[3 * i], vh[3 * i + 1], vh[3 * i + 2]}; }
  Vec3 mass_centre_velocity(int i) const { return {vg[3 * i], vg[3 * i + 1], vg[3 * i + 2]}; }
  Vec3 rate(int i) const { return {w[3 * i], w[3 * i + 1], w[3 * i + 2]}; }
  // N's vertical y in A_i components: the second row of R_i.
  Vec3 up(int i) const { return {R[9 * i + 3], R[9 * i + 4], R[9 * i + 5]}; }
  const double* rotation(int i) const { return R + 9 * i; }
};

// Where spatial loads write: the model's loads vector (per link F_i at H_i, T_i, both in A_i, then
// the joint torques) and the power they dissipate.  The entries a load writes start at -0.0, the
// others at +0.0 (as PlanarLoads).
struct SpatialLoads {
  double* loads = nullptr;
  double* dissipated = nullptr;  // when set: add F . v of dissipative forces, W (<= 0; the recorded drag_power)
  void add_force(int i, Vec3 f) {
    loads[6 * i] += f.x;
    loads[6 * i + 1] += f.y;
    loads[6 * i + 2] += f.z;
  }
  void add_moment(int i, Vec3 m) {
    loads[6 * i + 3] += m.x;
    loads[6 * i + 4] += m.y;
    loads[6 * i + 5] += m.z;
  }
  // A force acting at the point H_i + arm (arm in A_i): the force at H_i and its moment about H_i.
  void add_force_at(int i, Vec3 f, Vec3 arm) {
    add_force(i, f);
    add_moment(i, cross(arm, f));
  }
  void add_dissipation(Vec3 f, Vec3 v) {
    if (dissipated) *dissipated += dot(f, v);
  }
};

// An inertia contribution's inputs and outputs: (M + Ma) u' = F + Fa.
struct SpatialInertiaTerms {
  const SpatialModel& model;
  const double* sc;  // (sin, cos) of the joint angles, from kinematics_sc
  const double* u;
  const double* p;   // SpatialRobot::p()
  double* M;         // speeds^2 and speeds entries, added to
  double* F;
  double* Ma;        // scratch of the same sizes
  double* Fa;
};

class SpatialLoad {
 public:
  virtual ~SpatialLoad() = default;
  virtual const char* name() const = 0;
  virtual bool applies_force() const { return false; }
  virtual void apply(const SpatialMotion& /*motion*/, SpatialLoads& /*out*/) const {}
  // The entries of the loads vector apply() adds to (6 i .. 6 i + 2: the force on link i; 6 i + 3
  // .. 6 i + 5: its moment).
  virtual void entries(int /*links*/, std::vector<int>& /*out*/) const {}
  virtual bool adds_inertia() const { return false; }
  virtual void add_inertia(SpatialInertiaTerms& /*terms*/) const {}
  // A model parameter this load owns ("may", "maz" of the added mass).
  virtual bool model_parameter(const std::string& /*prefix*/, int /*link*/, double& /*value*/) const {
    return false;
  }
};

// What a switched spatial load leaves of one evaluation.
struct SpatialSwitchState {
  double alpha = 0.0;                // angle of attack in the plane normal to the span, rad
  int branch = 0;                    // 0 lift, 1 plate, 2 sliding blend
  double v_par = 0.0, v_perp = 0.0;  // the load point's velocity along the chord (x_L) and the normal (y_L)
  Vec3 force;                        // the force it applied, in A_L at H_L
};

// A spatial load with branches separated by switching surfaces (the fluke), acting on one link at
// its H_L as a force in A_L.  The switched system and the event location read only this.
class SpatialSwitchedLoad : public SpatialLoad {
 public:
  using Surface = SwitchedLoad::Surface;
  static constexpr int kMaxSurfaces = SwitchedLoad::kMaxSurfaces;
  virtual int link() const = 0;  // 0-based
  virtual int surfaces() const = 0;
  virtual Surface surface(int k) const = 0;
  virtual void apply_switched(const SpatialMotion& motion, hydro::Regime regime, const hydro::BlendSpec& blend,
                              SpatialLoads& out, SpatialSwitchState& state) const = 0;
  virtual Vec3 force(const SpatialMotion& motion, hydro::Regime regime, const hydro::BlendSpec& blend) const = 0;
  virtual void switching_functions(const SpatialSwitchState& state, double* g) const = 0;
  // Their time derivatives from dv, the rate of the components of [v_HL]_L (the acceleration of
  // H_L minus w_L x v_HL, in A_L).
  virtual void switching_rates(const SpatialSwitchState& state, Vec3 dv, double* gdot) const = 0;
  virtual hydro::Regime hard_branch(const SpatialSwitchState& state) const = 0;
};

struct SpatialLoadType {
  std::string name;
  int order = 0;
  std::vector<ParamSpec> params;  // the configuration keys only this load reads
  std::shared_ptr<const SpatialLoad> (*make)(const LoadContext&) = nullptr;
};

// Registered spatial load types in order.
const std::vector<SpatialLoadType>& spatial_load_types();

struct SpatialLoadRegistration {
  explicit SpatialLoadRegistration(SpatialLoadType type);
};

}  // namespace robodolphin
