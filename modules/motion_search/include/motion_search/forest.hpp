#pragma once
// The confidence-weighted random forest (paper 3.3, 4.1, 4.3), as plain data.
// Training: B trees, each on a bootstrap sample; at each node m candidate features are drawn
// without replacement with probability proportional to their sampling weight (the preset part
// confidence); the split of highest entropy information gain is kept; a node is a leaf when the
// gain is 0 or it holds one sample (or one class). Deterministic for a seed whatever the thread
// count: tree t always uses its own generator seeded from (seed, t), and trees are stored in order.
// Voting: a query goes down every tree; at each node the confidence of the node's feature is
// multiplied into a running weight; the leaf's samples share that weight. Our improvement for
// missing joints: where a node's feature has confidence below `missing_threshold`, the query
// descends both children, each weighted by the share of training samples that went there, instead
// of following a branch chosen by a value the sensor did not see.

#include <engine/core/span2d.hpp>

#include <cstdint>
#include <functional>
#include <span>
#include <vector>

namespace motion_search {

struct ForestParams {
  int trees = 64;
  int candidates = 0;          ///< m; 0 = round(sqrt(features))
  std::uint64_t seed = 1;
  int threads = 0;             ///< 0 = hardware concurrency
  int max_depth = 48;
  std::vector<float> feature_weights;  ///< split-sampling weight per feature; empty = all 1
  /// Bootstrap draws each class equally often (a clip's windows share its draw probability), so
  /// long clips with many windows do not swamp short ones.
  bool balance_classes = true;
  /// Per class, how much more or less often its samples are drawn (empty: all 1). The index
  /// gives each clip 1 / (clips with its label), so every action is drawn equally often however
  /// many clips of it the database holds (fifteen walks do not make walk the answer to everything).
  std::vector<float> class_draw_weight;
};

/// 16 bytes, so a query's walk touches as few cache lines as possible. The two children of a
/// split are adjacent (right = first + 1).
struct ForestNode {
  std::int32_t feature = -1;   ///< split feature, or -1 for a leaf
  float threshold = 0.0f;      ///< go left when value < threshold
  std::uint32_t first = 0;     ///< split: left child (absolute index); leaf: first entry in Forest::leaf_samples
  std::uint32_t count = 0;     ///< training samples (with bootstrap multiplicity) that reached it; a leaf holds them all
};
static_assert(sizeof(ForestNode) == 16);

struct Forest {
  std::uint32_t num_features = 0;
  std::uint32_t num_classes = 0;
  std::vector<std::uint32_t> roots;        ///< one per tree
  std::vector<ForestNode> nodes;
  std::vector<std::uint32_t> leaf_samples; ///< training sample ids held by the leaves
  std::vector<std::uint32_t> sample_class; ///< class of each training sample
};

/// Trains on samples x features with classes; progress(trees_done) is called from worker threads.
Forest forest_train(engine::core::Span2D<const float> samples, std::span<const std::uint32_t> classes,
                    std::uint32_t num_classes, const ForestParams& params,
                    const std::function<void(int)>& progress = {});

enum class MissingRule : std::uint8_t {
  paper,          ///< multiply by the confidence and follow the value's branch
  both_children,  ///< below the threshold, descend both children weighted by training counts
};

/// How the confidences of the tests on a query's path through a tree weight its vote.
enum class PathWeight : std::uint8_t {
  product,  ///< the paper: multiplied together (a deep path of 0.8s counts almost nothing)
  minimum,  ///< the least trusted test on the path
};

struct VoteOptions {
  bool weighted = true;  ///< false: every confidence counts as 1 (the unweighted baseline)
  PathWeight path = PathWeight::product;
  MissingRule missing = MissingRule::both_children;
  float missing_threshold = 0.1f;
};

struct SampleVote {
  std::uint32_t sample;
  float weight;
};

/// Adds each tree's vote to class_scores (size num_classes); appends per-sample votes to
/// sample_votes when given (for the time offset). Scores are summed over trees (not divided).
void forest_vote(std::span<double> class_scores, std::vector<SampleVote>* sample_votes, const Forest& forest,
                 std::span<const float> values, std::span<const float> confidence, const VoteOptions& options);

/// Weighted draw of m distinct indices out of weights (weights <= 0 never drawn), for split
/// candidate sampling; exposed for testing the sampling frequencies.
template <typename Rng>
void weighted_sample_without_replacement(std::vector<int>& out, std::span<const float> weights, int m, Rng& rng);

}  // namespace motion_search

#include <motion_search/detail/weighted_sample.hpp>
