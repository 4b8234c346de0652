#pragma once
// Importers for motion formats besides BVH, and one entry point that picks by file type:
//  - glTF/GLB animations (through tinygltf): one clip per animation, on a skeleton made of the
//    scene's nodes (parents before children), sampled at a fixed rate (LINEAR, STEP and
//    CUBICSPLINE samplers);
//  - DeepMimic motion JSON: 44 numbers per keyframe (duration, root position, root rotation
//    w,x,y,z, joint quaternions and hinge angles), variable keyframe durations resampled to a
//    fixed rate; the skeleton comes from the character file (characters/humanoid3d.txt).

#include <engine/anim/clip.hpp>
#include <engine/assets/bvh.hpp>
#include <engine/core/result.hpp>

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace engine::assets {

enum class MotionFormat { bvh, gltf, deepmimic };

struct GltfAnimOptions {
  double fps = 30.0;
};

/// Every animation in a .gltf/.glb file.
core::Result<std::vector<anim::Clip>> gltf_load_animations(const std::filesystem::path& path,
                                                           const GltfAnimOptions& options = {});
/// The node skeleton of a glTF file in its rest (node TRS) pose.
core::Result<anim::Skeleton> gltf_load_skeleton(const std::filesystem::path& path);

struct DeepMimicOptions {
  std::filesystem::path character;  ///< empty: ../characters/humanoid3d.txt or ./humanoid3d.txt
  double fps = 60.0;
};
core::Result<anim::Clip> deepmimic_load(const std::filesystem::path& path, const DeepMimicOptions& options = {});
/// The same from the texts of the motion and character files (the names are used in errors).
core::Result<anim::Clip> deepmimic_parse(std::string_view motion_text, const std::string& motion_name,
                                         std::string_view character_text, const std::string& character_name,
                                         double fps = 60.0);

/// glTF/GLB bytes (told apart by the GLB magic); `file_name` names them in errors and gives the clip
/// names. External buffers and images are read from `base_dir`, relative paths inside it only; with
/// an empty base_dir (bytes with no folder) no file is read.
core::Result<std::vector<anim::Clip>> gltf_parse_animations(std::string_view bytes, const std::string& file_name,
                                                            const std::filesystem::path& base_dir,
                                                            const GltfAnimOptions& options = {});

/// By extension and content: .bvh, .gltf/.glb, DeepMimic JSON (.txt/.json with "Frames").
std::optional<MotionFormat> motion_format_detect(const std::filesystem::path& path);

struct MotionLoadOptions {
  BvhOptions bvh;
  GltfAnimOptions gltf;
  DeepMimicOptions deepmimic;
  std::optional<MotionFormat> format;  ///< force a format
};
/// All clips of a motion file (BVH and DeepMimic give one, glTF one per animation).
core::Result<std::vector<anim::Clip>> motion_load(const std::filesystem::path& path, const MotionLoadOptions& options = {});

}  // namespace engine::assets

namespace engine::assets {
/// Writes `character_path` (a glTF/GLB) to `out_path` (GLB) with `clip` added as an animation named
/// `animation_name`. The clip's joints are matched to the character's nodes by name; the root joint
/// animates translation and rotation, every other joint rotation. Written atomically.
core::Status gltf_write_with_animation(const std::filesystem::path& character_path, const anim::Clip& clip,
                                       const std::string& animation_name, const std::filesystem::path& out_path);
}  // namespace engine::assets
