#pragma once
// BVH import and export. Import converts at the door: units to metres (detected from the
// skeleton's size unless given), Euler angles in each joint's own channel order to quaternions,
// any joint may carry position channels (Bandai Namco puts 6 on every joint). Leading frames that
// are not motion (cgspeed's synthetic T-pose frame 0, DAZ's rest-pose blend-in) are skipped by
// default. Errors name the file and line.

#include <engine/anim/clip.hpp>
#include <engine/core/result.hpp>

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

namespace engine::assets {

struct BvhOptions {
  std::optional<double> metres_per_unit;  ///< override the unit detection (e.g. 0.01 for cm)
  std::optional<double> fps;              ///< override the file's Frame Time (CMU subject 16 says 30, is 120)
  /// Leading non-motion frames: -1 detects them (a jump much larger than the clip's usual frame step),
  /// 0 keeps every frame, N > 0 skips exactly N.
  int skip_leading_frames = -1;
};

struct BvhInfo {
  double metres_per_unit = 1.0;  ///< the scale applied
  std::size_t skipped_frames = 0;
  std::size_t channels = 0;
  double file_frame_time = 0.0;
};

core::Result<anim::Clip> bvh_parse(std::string_view text, const std::string& file_name, const BvhOptions& options = {},
                                   BvhInfo* info = nullptr);
core::Result<anim::Clip> bvh_load(const std::filesystem::path& path, const BvhOptions& options = {},
                                  BvhInfo* info = nullptr);

/// BVH text for a clip. Root gets 6 channels; other joints 3, or 6 where their translation is
/// animated. Channel order ZYX. Lengths written in `units_per_metre` (100: centimetres).
std::string bvh_write(const anim::Clip& clip, double units_per_metre = 100.0);
core::Status bvh_save(const std::filesystem::path& path, const anim::Clip& clip, double units_per_metre = 100.0);

/// The unit scale the detector would choose for a skeleton whose longest bone path (tip to tip)
/// is `diameter` file units: the candidate (m, cm, mm, CMU ASF units) that puts it nearest 2 m.
double bvh_detect_metres_per_unit(double diameter);

}  // namespace engine::assets
