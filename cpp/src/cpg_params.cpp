// The CPG's configuration keys, section [gait] (docs/model.md §18), and the CPG they make.
#include <cmath>
#include <stdexcept>
#include <string>

#include "robodolphin/cpg.hpp"
#include "robodolphin/gait.hpp"
#include "robodolphin/load.hpp"

namespace robodolphin {
namespace {

ParamSpec choice(const char* key, std::vector<std::string> choices, const char* doc) {
  ParamSpec s = choice_param("gait", key, std::move(choices), doc);
  s.omit_at_default = true;  // keys added after results were stored: the configuration it was
  return s;
}

ParamSpec number(const char* key, const char* unit, double def, double lo, double hi, bool lo_open, const char* doc) {
  return later(within(number_param("gait", key, unit, def, doc), lo, hi, lo_open, false));
}

const ParamSpec kGenerator = choice("generator", {"fourier", "cpg"},
                                    "\"fourier\": the fitted Fourier gait; \"cpg\": coupled phase oscillators driving "
                                    "the fitted shapes, integrated beside the chain (docs/model.md §18)");
const ParamSpec kRatio = number("cpg_frequency_ratio", "1", 1.0, 0.0, 10.0, true,
                                "CPG drive frequency f / the commanded gait's (wave.f or gait.frequency_hz; f at "
                                "most 20 Hz)");
const ParamSpec kAmplitude = number("cpg_amplitude", "1", 1.0, 0.0, 10.0, false,
                                    "CPG drive amplitude A (1 = the fitted wave's)");
const ParamSpec kOffset = [] {
  ParamSpec s = number("cpg_offset_deg", "deg", 0.0, -90.0, 90.0, false,
                       "per joint 2..N: CPG drive offset delta_i added to the fitted mean");
  s.kind = ParamSpec::Kind::PerJoint;
  s.broadcast = true;
  return s;
}();
const ParamSpec kCoupling = number("cpg_coupling", "rad/s", CpgParams{}.coupling, 0.0, 1000.0, false,
                                   "CPG phase coupling w between neighbouring joints");
const ParamSpec kAmplitudeRate = number("cpg_amplitude_rate", "1/s", CpgParams{}.amplitude_rate, 0.0, 1000.0, true,
                                        "CPG amplitude rate a (critically damped, time constant 2/a)");
const ParamSpec kOffsetRate = number("cpg_offset_rate", "1/s", CpgParams{}.offset_rate, 0.0, 1000.0, true,
                                     "CPG offset rate b (critically damped, time constant 2/b)");
const ParamSpec kStart = choice("cpg_start", {"rest", "locked"},
                                "\"rest\": the CPG starts with r = 0 and the joints straight; \"locked\": on its "
                                "locked cycle (the fitted gait)");

}  // namespace

std::vector<ParamSpec> cpg_specs() {
  return {kGenerator, kRatio, kAmplitude, kOffset, kCoupling, kAmplitudeRate, kOffsetRate, kStart};
}

bool cpg_selected(const ParamSet& params) { return params.choice(kGenerator) == "cpg"; }

std::shared_ptr<const Cpg> make_cpg(const FourierGait& shape, const ParamSet& params) {
  const double f = params.number(kRatio) * shape.omega() / (2.0 * M_PI);
  if (!(f <= 20.0))
    throw std::invalid_argument("gait.cpg_frequency_ratio gives f = " + std::to_string(f) +
                                " Hz; at most 20 Hz (ratio x wave.f <= 20)");
  CpgDrive d{f, params.number(kAmplitude), params.per_joint(kOffset, shape.joints())};
  for (double& o : d.offset) o *= M_PI / 180.0;
  const CpgParams p{params.number(kCoupling), params.number(kAmplitudeRate), params.number(kOffsetRate)};
  return std::make_shared<Cpg>(shape, p, d, cpg_start_from_name(params.choice(kStart)));
}

}  // namespace robodolphin
