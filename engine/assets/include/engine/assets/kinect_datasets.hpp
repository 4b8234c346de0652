#pragma once
// Converters from the public Kinect skeleton datasets to body streams, each with its traps
// handled (see ../shared/data/README.md):
//  - UTKinect-Action3D: frame numbers jump (only tracked frames kept; time = frame / 30), about 3%
//    of rows repeat a frame number (the first is kept), NaN segments become confidence 0. Action
//    segments from labels.csv are kept as `# segment: class start_s end_s` comments.
//  - MSR Action3D: its own 20-joint order, real per-joint confidence, 15 fps; an all-zero file is
//    an error; joints at exactly (0,0,0) are missing.
//  - MSRC-12: time in microseconds, w = 0 rows (no skeleton) become all joints confidence 0,
//    gesture tags from the .tagstream (ticks converted to the csv clock) as `# tag: t_s` comments.
// Kinect SDK joints map to NiTE as head = Head, neck = ShoulderCenter, torso = Spine,
// hand = Hand, foot = Ankle (mocap "Foot" joints are ankles, and so is NiTE's foot).
// Positions stay in camera space (metres, y up, z from the sensor, x toward the subject's right).

#include <engine/anim/body.hpp>
#include <engine/core/result.hpp>

#include <filesystem>
#include <string>
#include <string_view>

namespace engine::assets {

enum class KinectDataset { utkinect, msr3d, msrc12 };

core::Result<anim::BodyStream> utkinect_load(const std::filesystem::path& path);
core::Result<anim::BodyStream> msr3d_load(const std::filesystem::path& path);
core::Result<anim::BodyStream> msrc12_load(const std::filesystem::path& path);

/// The same from a file's text, `file_name` naming it in errors and in the `file` meta. What needs
/// the file's folder (labels.csv segments and labels, MSRC-12's .tagstream) is added by the *_load
/// functions only.
core::Result<anim::BodyStream> utkinect_parse(std::string_view text, const std::string& file_name);
core::Result<anim::BodyStream> msr3d_parse(std::string_view text, const std::string& file_name);
core::Result<anim::BodyStream> msrc12_parse(std::string_view text, const std::string& file_name);
/// Adds the gesture tags of a .tagstream text to a stream msrc12_parse made (as `# tag: t_s`).
core::Status msrc12_add_tags(anim::BodyStream& stream, std::string_view tagstream_text, const std::string& tags_file_name);

/// From the file name and contents; nullopt when it is none of them.
std::optional<KinectDataset> kinect_dataset_detect(const std::filesystem::path& path);

/// The file read as `dataset` (utkinect_load, msr3d_load or msrc12_load).
core::Result<anim::BodyStream> kinect_dataset_load(const std::filesystem::path& path, KinectDataset dataset);

/// A recording of skeletons, whichever way it was written: one of the datasets above (detected as
/// kinect_dataset_detect does, read by its *_load) or else a body stream CSV (body_stream_load).
/// What `mosearch query`, the demo's `--stream` and the viewer read, so a user can give them a
/// dataset's file as it is, without converting it first.
core::Result<anim::BodyStream> skeleton_recording_load(const std::filesystem::path& path);

}  // namespace engine::assets
