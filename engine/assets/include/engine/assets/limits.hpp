#pragma once
// Limits every importer checks sizes taken from a file against before it allocates or recurses.
// A real capture is far inside each of them; a file outside one is an error naming the file and
// the field, never an allocation the machine cannot make or a recursion past the stack.

#include <cstddef>

namespace engine::assets {

/// Joints (or glTF nodes) in one skeleton. The largest real rigs (faces, hands) have a few hundred.
inline constexpr std::size_t kMaxJoints = 10000;
/// Depth of a joint hierarchy (root = 0). Real rigs are under 50 deep.
inline constexpr std::size_t kMaxJointDepth = 256;
/// Frames x joints of one imported clip (pose data is 28 bytes per joint-frame: about 0.9 GiB).
/// A 30-minute 120 fps capture of a 150-joint rig is 32.4 M.
inline constexpr std::size_t kMaxClipJointFrames = std::size_t(1) << 25;
/// Clip duration (seconds) that resampling importers (glTF, DeepMimic) accept: one day.
inline constexpr double kMaxClipDurationS = 86400.0;
/// Frame rates (BVH Frame Time, resampling fps): 1 frame per minute up to 10 kHz.
inline constexpr double kMinFrameRate = 1.0 / 60.0;
inline constexpr double kMaxFrameRate = 10000.0;
/// Nesting of arrays and objects in a JSON document (glTF, DeepMimic) before it is parsed.
/// glTF's own schema needs under 10; extras and extensions rarely more than a few more.
inline constexpr int kMaxJsonDepth = 128;
/// Elements of a glTF accessor with no bufferView (all zeros, so nothing in the file bounds them).
inline constexpr std::size_t kMaxUnbackedAccessorElements = std::size_t(1) << 24;
/// Pixels of one decoded glTF texture (16384 x 16384).
inline constexpr std::size_t kMaxTexturePixels = std::size_t(1) << 28;
/// Key times and values all the animation channels of one glTF file read together (channels may
/// share one accessor, so without a total a file's size does not bound it): 256 MiB of floats.
inline constexpr std::size_t kMaxAnimationValues = std::size_t(1) << 26;
/// labels.csv columns, and the length of a column's name (every row keeps every column by name).
inline constexpr std::size_t kMaxLabelColumns = 1000;
inline constexpr std::size_t kMaxLabelColumnName = 200;
/// Bytes of one external file a .gltf names (buffers, images).
inline constexpr std::size_t kMaxExternalFileBytes = std::size_t(1) << 30;

}  // namespace engine::assets
