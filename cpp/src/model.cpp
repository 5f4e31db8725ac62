#include "robodolphin/model.hpp"

#include <stdexcept>

#include "rd_models.inc"

namespace robodolphin {
namespace {

#define RD_MODEL(n)                                                                         \
  GeneratedModel{n,                                                                         \
                 generated::links##n::kCoords,                                              \
                 generated::links##n::kParams,                                              \
                 generated::links##n::kLoads,                                               \
                 generated::links##n::kPoints,                                              \
                 generated::links##n::kDefinitionSha256,                                    \
                 generated::links##n::kParamNames,                                          \
                 generated::links##n::kLoadNames,                                           \
                 generated::links##n::kPointNames,                                          \
                 &generated::links##n::mass_matrix,                                         \
                 &generated::links##n::forcing,                                             \
                 &generated::links##n::forcing_velocity,                                    \
                 &generated::links##n::positions,                                           \
                 &generated::links##n::velocities,                                          \
                 &generated::links##n::kinematics_sc,                                       \
                 &generated::links##n::mass_forcing_sc},

const std::vector<GeneratedModel>& registry() {
  static const std::vector<GeneratedModel> models{RD_MODEL_LIST};
  return models;
}
#undef RD_MODEL

}  // namespace

int GeneratedModel::point_index(const std::string& name) const {
  for (int k = 0; k < points; ++k)
    if (name == point_names[k]) return k;
  throw std::invalid_argument("unknown point '" + name + "' of the " + std::to_string(links) +
                              "-link model");
}

std::vector<int> available_models() {
  std::vector<int> out;
  for (const auto& m : registry()) out.push_back(m.links);
  return out;
}

const GeneratedModel& generated_model(int links) {
  std::string have;
  for (const auto& m : registry()) {
    if (m.links == links) return m;
    have += (have.empty() ? "" : ", ") + std::to_string(m.links);
  }
  throw std::invalid_argument("links = " + std::to_string(links) +
                              " has no generated model in this build (available: " + have +
                              "); run `robodolphin derive --links " + std::to_string(links) +
                              " --out generated/links" + std::to_string(links) +
                              "` and rebuild");
}

}  // namespace robodolphin
