#pragma once
// The file formats a performer's motion is read from, by the names users give them: one table
// that mosearch's --format, the samples' help and the importers' own messages all list from, and
// motion_format_detect reads the extensions of. Adding a format is one row here and its reader.

#include <engine/assets/kinect_datasets.hpp>
#include <engine/assets/motion_import.hpp>
#include <engine/core/result.hpp>

#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace engine::assets {

/// A named input format: a motion file (clips on a skeleton, `motion` set) or a Kinect dataset
/// recording (a 15-joint body stream, `dataset` set).
struct InputFormat {
  std::string_view name;                     ///< as --format takes it: "bvh", "msr3d", ...
  std::string_view title;                    ///< for people: "BVH", "MSR Action3D"
  std::span<const std::string_view> extensions;  ///< lower case, with the dot
  std::optional<MotionFormat> motion;
  std::optional<KinectDataset> dataset;
};

/// Every format: the motion files first, then the Kinect datasets.
std::span<const InputFormat> input_formats();
/// The format named `name`, or null (also for "auto", which means: detect it from the file).
const InputFormat* input_format_find(std::string_view name);
/// A file's extension in lower case, with its dot (".txt" of "Joints_walk.TXT"), as formats list them.
std::string extension_lower(const std::filesystem::path& path);
/// The values of a --format option: "auto", then every format's name.
std::vector<std::string> input_format_names();
/// The motion file formats for help and messages: "BVH .bvh, glTF .gltf/.glb/.vrm, DeepMimic .txt/.json".
std::string motion_formats_text();

/// The body stream files of a folder (assets/motion/streams): regular *.csv files but labels.csv,
/// sorted by name. An error names the folder when it cannot be listed.
core::Result<std::vector<std::filesystem::path>> body_stream_files(const std::filesystem::path& dir);

}  // namespace engine::assets
