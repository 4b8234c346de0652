#pragma once
// The per-pixel body-part forest (Shotton et al. 2011): each split node compares a depth
// difference f = d(x + u / d(x)) - d(x + v / d(x)) against a threshold, u and v offsets in
// metres on the image plane at the pixel's own depth (so the feature does not change with the
// person's distance); a probe off the image or on no reading (or on the background) reads
// kFarMm. Leaves hold a distribution over the 15 parts. Trained on depth and part-label images
// the renderer draws (tools/bodytrack), stored as a versioned, checksummed file
// (../shared/formats is not involved: only this code writes it).

#include <engine/anim/glm.hpp>
#include <engine/bodytrack/depth.hpp>
#include <engine/core/result.hpp>

#include <array>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

namespace engine::bodytrack {

inline constexpr int kParts = 15;               ///< one region per NiTE joint, BodyJoint order
inline constexpr std::uint8_t kNoPart = 255;    ///< label of a pixel that is not the person
inline constexpr std::uint16_t kFarMm = 10000;  ///< what a probe off the person reads

struct PartNode {
  std::array<std::int16_t, 4> offsets_mm{};  ///< u.x, u.y, v.x, v.y (mm on the image plane at the pixel's depth)
  std::int16_t threshold_mm = 0;
  std::int32_t left = -1;   ///< split: index of the left child (right = left + 1); -1: a leaf
  std::int32_t leaf = -1;   ///< leaf: index into the tree's leaf distributions
};

/// A leaf's vote for where a joint lies from the pixel that reached it (Girshick et al. 2011).
struct JointVote {
  std::uint8_t joint = 0;
  std::uint8_t weight = 0;                  ///< the share of the leaf's pixels that agree, in 1/255
  std::array<std::int16_t, 3> offset_mm{};  ///< image space, from the pixel's point to the joint
};

struct PartTree {
  std::vector<PartNode> nodes;                              ///< nodes[0] is the root
  std::vector<std::array<std::uint8_t, kParts>> leaves;     ///< probabilities in 1/255
  /// votes of leaf i: votes[vote_first[i] .. vote_first[i + 1]) (empty: no votes)
  std::vector<std::uint32_t> vote_first;
  std::vector<JointVote> votes;
};

struct PartForest {
  std::vector<PartTree> trees;
  /// Per part, from the mode of its visible surface to the joint (image space, metres). The z
  /// part is Shotton's push-back (the joint lies behind the surface); x and y take up where a
  /// part's region is not centred on its joint (a head's region is centred above the head joint
  /// of most rigs, a foot's ahead of the ankle).
  std::array<glm::vec3, kParts> joint_offset_m{};
  /// Per part, the probability mass (pixel area in m^2 times probability) of a part seen whole:
  /// the median over training images; confidence is the mass seen over this.
  std::array<float, kParts> full_mass{};
  std::string provenance;  ///< how it was made (the training command and its data)
};

/// Part probabilities at pixel (x, y) of `depth` (which holds only the person: 0 elsewhere), the
/// mean over the trees' leaves, into `out`.
void forest_classify(const PartForest& forest, const DepthFrame& depth, int x, int y, std::span<float, kParts> out);
/// The leaf of `tree` that pixel (x, y) of `depth` reaches (-1 where the pixel holds no reading).
std::int32_t tree_leaf(const PartTree& tree, const DepthFrame& depth, int x, int y);
/// The same, also giving each tree's leaf index at the pixel (-1 where the pixel holds nothing).
void forest_classify(const PartForest& forest, const DepthFrame& depth, int x, int y, std::span<float, kParts> out,
                     std::span<std::int32_t> leaves);

/// A labelled training image: depth of the person alone (0 elsewhere) and a part per pixel.
struct PartImage {
  DepthFrame depth;
  std::vector<std::uint8_t> labels;  ///< per pixel, 0..14 or kNoPart
};

struct ForestTrainOptions {
  int trees = 3;
  int max_depth = 18;
  int min_samples_leaf = 30;
  int pixels_per_image = 600;      ///< person pixels sampled per image (class-balanced-ish: see forest.cpp)
  int candidate_features = 200;    ///< offset pairs tried per node
  int candidate_thresholds = 16;   ///< thresholds tried per offset pair
  int max_split_samples = 4000;    ///< samples a node's split is chosen on (all go down it)
  float max_offset_m = 0.5f;       ///< offsets drawn within this radius
  std::uint64_t seed = 1;
  int threads = 2;
};

/// Trains the forest's trees (not joint_offset_m or full_mass: see tracker.hpp's calibration).
core::Result<PartForest> forest_train(std::span<const PartImage> images, const ForestTrainOptions& options);

/// The file: magic, version, sizes, nodes and leaves, calibration, provenance, FNV-1a checksum.
/// Load validates structure (children after their parent and in range, leaves in range).
core::Status forest_save(const std::filesystem::path& path, const PartForest& forest);
core::Result<PartForest> forest_load(const std::filesystem::path& path);

}  // namespace engine::bodytrack
