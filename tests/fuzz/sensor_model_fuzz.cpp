// Sensor model files (.sensor: sensor_model_parse, which sensor_model_load reads files through).
// A model that parses must hold every value inside the ranges the format states, and its AR(1)
// coefficients must be finite, so a simulation through it cannot produce NaN bodies.
#include <engine/anim/sensor_model.hpp>

#include "fuzz_support.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>

using namespace engine;

namespace {
void require(bool ok, const char* what) {
  if (!ok) {
    std::fprintf(stderr, "fuzz check failed: a parsed sensor model has %s\n", what);
    std::abort();
  }
}
}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  fuzz::quiet_logs();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string name = "fuzz/model.sensor";
  auto m = anim::sensor_model_parse(fuzz::as_text(data, size), name);
  if (!m) {
    fuzz::check_error(m.error(), name);
    return 0;
  }
  fuzz::check_name(m->name);
  require(m->fps > 0 && m->fps <= 1000, "an fps outside (0, 1000]");
  const auto& p = m->placement;
  require(p.shoulder_width_ratio > 0.2 && p.shoulder_width_ratio < 5 && p.hip_width_ratio > 0.2 && p.hip_width_ratio < 5,
          "a width ratio outside (0.2, 5)");
  for (double v : {p.hand_offset, p.foot_offset, p.head_offset}) require(v >= -1 && v <= 2, "a limb offset outside [-1, 2]");
  for (double v : {p.neck_offset, p.torso_offset}) require(v >= -1 && v <= 1, "a trunk offset outside [-1, 1]");
  require(m->body_loss_share >= 0 && m->body_loss_share < 1 && m->body_loss_mean_s > 0, "a body loss out of range");
  require(m->inferred_jitter_scale >= 0.1 && m->inferred_jitter_scale <= 20, "an inferred jitter scale outside [0.1, 20]");
  for (std::size_t j = 0; j < anim::kBodyJoints; ++j) {
    const auto& jm = m->joints[j];
    require(jm.jitter_m >= 0 && jm.jitter_m <= 1 && jm.jitter_lag1 >= 0 && jm.jitter_lag1 <= 0.999, "a joint jitter out of range");
    require(jm.loss_share >= 0 && jm.inferred_share >= 0 && jm.loss_share + jm.inferred_share < 1, "joint shares out of range");
    require(jm.loss_mean_s > 0 && jm.inferred_mean_s > 0 && jm.inferred_confidence >= 0 && jm.inferred_confidence <= 1,
            "a joint run length or confidence out of range");
    for (double fps : {15.0, 30.0, 120.0}) require(std::isfinite(m->jitter_coefficient(j, fps)), "a non-finite AR(1) coefficient");
  }
  return 0;
}
