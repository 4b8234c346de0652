// The body-part forest: the depth-difference feature, training (greedy information-gain splits
// on a random subset of each node's pixels, leaf distributions from all of them), and the file.

#include <engine/bodytrack/forest.hpp>

#include <engine/core/fs.hpp>
#include <engine/core/text.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>
#include <random>
#include <thread>

namespace engine::bodytrack {
namespace {

using core::ErrorCode;
using core::fail;

// What the probe at pixel (x, y) + offset (mm on the image plane at depth z_m) reads.
// Rounds to nearest for |v| < 16384 without a library call (truncation of a positive number).
inline int round_px(float v) { return int(v + 16384.5f) - 16384; }

inline int probe(const DepthFrame& d, int x, int y, float sx, float sy, std::int16_t ox, std::int16_t oy) {
  int px = x + round_px(float(ox) * sx), py = y + round_px(float(oy) * sy);
  if (px < 0 || py < 0 || px >= d.intrinsics.width || py >= d.intrinsics.height) return kFarMm;
  std::uint16_t v = d.mm[std::size_t(py) * std::size_t(d.intrinsics.width) + std::size_t(px)];
  return v == 0 ? kFarMm : v;
}

// The feature of node `n` at a person pixel of depth `z_mm`.
inline int feature(const DepthFrame& d, int x, int y, std::uint16_t z_mm, const std::array<std::int16_t, 4>& o) {
  // pixels per mm on the image plane at depth z: f / z
  float sx = d.intrinsics.fx / float(z_mm), sy = d.intrinsics.fy / float(z_mm);
  return probe(d, x, y, sx, sy, o[0], o[1]) - probe(d, x, y, sx, sy, o[2], o[3]);
}

std::int32_t leaf_index_at(const PartTree& tree, const DepthFrame& d, int x, int y, std::uint16_t z) {
  std::size_t n = 0;
  for (;;) {
    const PartNode& node = tree.nodes[n];
    if (node.left < 0) return node.leaf;
    n = std::size_t(node.left) + (feature(d, x, y, z, node.offsets_mm) < node.threshold_mm ? 0u : 1u);
  }
}

struct Sample {
  std::uint32_t image;
  std::uint16_t x, y;
  std::uint8_t label;
  float sx, sy;  // pixels per mm on the image plane at this pixel's depth
};

using Histogram = std::array<double, kParts>;

double entropy(const Histogram& h) {
  double n = 0, e = 0;
  for (double c : h) n += c;
  if (n <= 0) return 0;
  for (double c : h)
    if (c > 0) e -= c / n * std::log2(c / n);
  return e;
}

class TreeTrainer {
 public:
  TreeTrainer(std::span<const PartImage> images, const ForestTrainOptions& o, std::vector<double> class_weight, std::uint64_t seed)
      : images_(images), o_(o), weight_(std::move(class_weight)), rng_(seed) {}

  PartTree train(std::vector<Sample> samples) {
    samples_ = std::move(samples);
    tree_.nodes.assign(1, PartNode{});
    grow(0, 0, samples_.size(), 0);
    return std::move(tree_);
  }

 private:
  Histogram histogram(std::size_t begin, std::size_t end) const {
    Histogram h{};
    for (std::size_t i = begin; i < end; ++i) h[samples_[i].label] += weight_[samples_[i].label];
    return h;
  }

  void make_leaf(std::size_t node, std::size_t begin, std::size_t end) {
    Histogram h = histogram(begin, end);
    double n = std::accumulate(h.begin(), h.end(), 0.0);
    std::array<std::uint8_t, kParts> leaf{};
    for (int c = 0; c < kParts; ++c) leaf[std::size_t(c)] = std::uint8_t(std::lround(n > 0 ? 255.0 * h[std::size_t(c)] / n : 0.0));
    tree_.nodes[node].left = -1;
    tree_.nodes[node].leaf = std::int32_t(tree_.leaves.size());
    tree_.leaves.push_back(leaf);
  }

  int value(const Sample& s, const std::array<std::int16_t, 4>& o) const {
    const DepthFrame& d = images_[s.image].depth;
    return probe(d, s.x, s.y, s.sx, s.sy, o[0], o[1]) - probe(d, s.x, s.y, s.sx, s.sy, o[2], o[3]);
  }

  // Depth-first; the depth is bounded by max_depth, so the recursion is too.
  void grow(std::size_t node, std::size_t begin, std::size_t end, int depth) {
    const std::size_t n = end - begin;
    Histogram h = histogram(begin, end);
    int classes = 0;
    for (double c : h) classes += c > 0 ? 1 : 0;
    if (depth >= o_.max_depth || n < std::size_t(2 * o_.min_samples_leaf) || classes <= 1) return make_leaf(node, begin, end);

    // the split is chosen on at most max_split_samples of the node's samples
    std::vector<std::size_t> subset(n);
    std::iota(subset.begin(), subset.end(), begin);
    if (n > std::size_t(o_.max_split_samples)) {
      for (std::size_t i = 0; i < std::size_t(o_.max_split_samples); ++i)
        std::swap(subset[i], subset[i + std::uniform_int_distribution<std::size_t>(0, n - 1 - i)(rng_)]);
      subset.resize(std::size_t(o_.max_split_samples));
    }
    Histogram hs{};
    for (std::size_t i : subset) hs[samples_[i].label] += weight_[samples_[i].label];
    const double total = std::accumulate(hs.begin(), hs.end(), 0.0), parent_entropy = entropy(hs);

    const float r = o_.max_offset_m * 1000.0f;
    std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
    auto offset = [&] {
      for (;;) {  // uniform in the disc of radius r
        float a = unit(rng_), b = unit(rng_);
        if (a * a + b * b <= 1.0f) return std::pair<std::int16_t, std::int16_t>(std::int16_t(a * r), std::int16_t(b * r));
      }
    };
    double best_gain = 1e-6;
    std::array<std::int16_t, 4> best_o{};
    std::int16_t best_t = 0;
    std::vector<int> values(subset.size());
    std::vector<int> thresholds(std::size_t(o_.candidate_thresholds));
    std::vector<Histogram> bins(thresholds.size() + 1);
    for (int f = 0; f < o_.candidate_features; ++f) {
      auto [ux, uy] = offset();
      // half the candidates compare against the pixel itself (v = 0), as Shotton's features allow
      auto [vx, vy] = (f % 2 == 0) ? std::pair<std::int16_t, std::int16_t>(0, 0) : offset();
      std::array<std::int16_t, 4> o = {ux, uy, vx, vy};
      for (std::size_t i = 0; i < subset.size(); ++i) values[i] = value(samples_[subset[i]], o);
      for (auto& t : thresholds) {
        t = values[std::uniform_int_distribution<std::size_t>(0, values.size() - 1)(rng_)];
        t = std::clamp(t + std::uniform_int_distribution<int>(-30, 30)(rng_), -32000, 32000);
      }
      std::sort(thresholds.begin(), thresholds.end());
      for (auto& b : bins) b.fill(0.0);
      for (std::size_t i = 0; i < subset.size(); ++i) {
        // bin k: values in [t_{k-1}, t_k); a value goes left of threshold t when below it
        std::size_t k = std::size_t(std::upper_bound(thresholds.begin(), thresholds.end(), values[i]) - thresholds.begin());
        const auto label = samples_[subset[i]].label;
        bins[k][label] += weight_[label];
      }
      Histogram left{};
      for (std::size_t t = 0; t < thresholds.size(); ++t) {
        for (int c = 0; c < kParts; ++c) left[std::size_t(c)] += bins[t][std::size_t(c)];
        if (t + 1 < thresholds.size() && thresholds[t + 1] == thresholds[t]) continue;
        Histogram right{};
        double nl = 0;
        for (int c = 0; c < kParts; ++c) {
          right[std::size_t(c)] = hs[std::size_t(c)] - left[std::size_t(c)];
          nl += left[std::size_t(c)];
        }
        double nr = total - nl;
        if (nl <= 0 || nr <= 0) continue;
        double gain = parent_entropy - (nl / total) * entropy(left) - (nr / total) * entropy(right);
        if (gain > best_gain) {
          best_gain = gain;
          best_o = o;
          // thresholds[t] is the upper end of bin t: values below thresholds[t] + 1 went left
          best_t = std::int16_t(std::clamp(thresholds[t] + 1, -32000, 32000));
        }
      }
    }
    if (best_gain <= 1e-6) return make_leaf(node, begin, end);

    auto mid = std::partition(samples_.begin() + std::ptrdiff_t(begin), samples_.begin() + std::ptrdiff_t(end),
                              [&](const Sample& s) { return value(s, best_o) < best_t; });
    const std::size_t split = std::size_t(mid - samples_.begin());
    if (split - begin < std::size_t(o_.min_samples_leaf) || end - split < std::size_t(o_.min_samples_leaf))
      return make_leaf(node, begin, end);
    const std::size_t left = tree_.nodes.size();
    tree_.nodes.resize(left + 2);
    tree_.nodes[node].offsets_mm = best_o;
    tree_.nodes[node].threshold_mm = best_t;
    tree_.nodes[node].left = std::int32_t(left);
    grow(left, begin, split, depth + 1);
    grow(left + 1, split, end, depth + 1);
  }

  std::span<const PartImage> images_;
  const ForestTrainOptions& o_;
  std::vector<double> weight_;
  std::mt19937_64 rng_;
  std::vector<Sample> samples_;
  PartTree tree_;
};

constexpr char kMagic[8] = {'E', 'N', 'G', 'P', 'A', 'R', 'T', 'S'};
/// 2: each tree's leaves are followed by their joint votes (version 1 files, which have none,
/// are still read).
constexpr std::uint32_t kVersion = 2;
static_assert(sizeof(JointVote) == 8);

class Writer {
 public:
  template <typename T>
  void put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    out.append(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  std::string out;
};

class Reader {
 public:
  Reader(std::string_view bytes, const std::string& file) : bytes_(bytes), file_(file) {}
  template <typename T>
  core::Status get(T& v, std::string_view field) {
    if (pos_ + sizeof(T) > bytes_.size())
      return fail(ErrorCode::parse_error, "{}: the file ends inside {} (byte {})", file_, field, pos_);
    std::memcpy(&v, bytes_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return {};
  }
  core::Status get_bytes(void* dst, std::size_t n, std::string_view field) {
    if (n > bytes_.size() - pos_) return fail(ErrorCode::parse_error, "{}: the file ends inside {} (byte {})", file_, field, pos_);
    std::memcpy(dst, bytes_.data() + pos_, n);
    pos_ += n;
    return {};
  }
  std::size_t left() const { return bytes_.size() - pos_; }

 private:
  std::string_view bytes_;
  const std::string& file_;
  std::size_t pos_ = 0;
};

static_assert(std::is_trivially_copyable_v<PartNode> && sizeof(PartNode) == 20);
static_assert(sizeof(glm::vec3) == 12);

}  // namespace

void forest_classify(const PartForest& forest, const DepthFrame& depth, int x, int y, std::span<float, kParts> out) {
  forest_classify(forest, depth, x, y, out, {});
}

std::int32_t tree_leaf(const PartTree& tree, const DepthFrame& depth, int x, int y) {
  const std::uint16_t z = depth.at(x, y);
  return z == 0 || tree.nodes.empty() ? -1 : leaf_index_at(tree, depth, x, y, z);
}

void forest_classify(const PartForest& forest, const DepthFrame& depth, int x, int y, std::span<float, kParts> out,
                     std::span<std::int32_t> leaves) {
  std::fill(out.begin(), out.end(), 0.0f);
  std::fill(leaves.begin(), leaves.end(), -1);
  const std::uint16_t z = depth.at(x, y);
  if (z == 0 || forest.trees.empty()) return;
  for (std::size_t t = 0; t < forest.trees.size(); ++t) {
    const auto& tree = forest.trees[t];
    const std::int32_t li = leaf_index_at(tree, depth, x, y, z);
    if (t < leaves.size()) leaves[t] = li;
    const auto& leaf = tree.leaves[std::size_t(li)];
    for (int c = 0; c < kParts; ++c) out[std::size_t(c)] += float(leaf[std::size_t(c)]);
  }
  const float s = 1.0f / (255.0f * float(forest.trees.size()));
  for (auto& v : out) v *= s;
}

core::Result<PartForest> forest_train(std::span<const PartImage> images, const ForestTrainOptions& o) {
  if (images.empty()) return fail(ErrorCode::invalid_argument, "forest_train: no training images");
  if (o.trees < 1 || o.trees > 64 || o.max_depth < 1 || o.max_depth > 30 || o.min_samples_leaf < 1 || o.pixels_per_image < 1 ||
      o.candidate_features < 1 || o.candidate_thresholds < 1 || o.max_split_samples < 2 || !(o.max_offset_m > 0.0f) ||
      o.max_offset_m > 30.0f)
    return fail(ErrorCode::invalid_argument, "forest_train: options out of range");
  for (std::size_t i = 0; i < images.size(); ++i) {
    ENGINE_TRY_STATUS(depth_frame_check(images[i].depth, fmt::format("training image {}", i)));
    if (images[i].labels.size() != images[i].depth.mm.size())
      return fail(ErrorCode::invalid_argument, "training image {}: {} labels for {} pixels", i, images[i].labels.size(),
                  images[i].depth.mm.size());
  }
  // Each tree samples its own pixels from every image (the trees differ by their data as well as
  // by their random features). Parts are weighted by inverse frequency so that hands and feet,
  // a few percent of a body's pixels, count in the splits as much as the torso does.
  std::vector<std::vector<Sample>> per_tree(std::size_t(o.trees));
  std::array<double, kParts> count{};
  for (int t = 0; t < o.trees; ++t) {
    std::mt19937_64 rng(o.seed * 7919u + std::uint64_t(t) * 104729u);
    auto& out = per_tree[std::size_t(t)];
    std::vector<std::uint32_t> person;
    for (std::size_t i = 0; i < images.size(); ++i) {
      const auto& im = images[i];
      person.clear();
      for (std::size_t p = 0; p < im.labels.size(); ++p)
        if (im.labels[p] < kParts && im.depth.mm[p] != 0) person.push_back(std::uint32_t(p));
      if (person.empty()) continue;
      std::size_t take = std::min(person.size(), std::size_t(o.pixels_per_image));
      for (std::size_t k = 0; k < take; ++k) {
        std::swap(person[k], person[k + std::uniform_int_distribution<std::size_t>(0, person.size() - 1 - k)(rng)]);
        std::uint32_t p = person[k];
        const float z = im.depth.mm[p];
        Sample s{std::uint32_t(i), std::uint16_t(p % std::uint32_t(im.depth.width())), std::uint16_t(p / std::uint32_t(im.depth.width())),
                 im.labels[p], im.depth.intrinsics.fx / z, im.depth.intrinsics.fy / z};
        out.push_back(s);
        if (t == 0) count[s.label] += 1;
      }
    }
  }
  if (per_tree[0].empty()) return fail(ErrorCode::invalid_argument, "forest_train: the training images hold no labelled person pixels");
  std::vector<double> weight(kParts, 0.0);
  double total = std::accumulate(count.begin(), count.end(), 0.0);
  for (int c = 0; c < kParts; ++c) weight[std::size_t(c)] = count[std::size_t(c)] > 0 ? total / (kParts * count[std::size_t(c)]) : 0.0;

  PartForest forest;
  forest.trees.resize(std::size_t(o.trees));
  auto work = [&](int t) {
    TreeTrainer trainer(images, o, weight, o.seed * 31u + std::uint64_t(t));
    forest.trees[std::size_t(t)] = trainer.train(std::move(per_tree[std::size_t(t)]));
  };
  const int threads = std::clamp(o.threads, 1, o.trees);
  for (int t0 = 0; t0 < o.trees; t0 += threads) {
    std::vector<std::thread> pool;
    for (int t = t0; t < std::min(o.trees, t0 + threads); ++t) pool.emplace_back(work, t);
    for (auto& th : pool) th.join();
  }
  return forest;
}

core::Status forest_save(const std::filesystem::path& path, const PartForest& forest) {
  for (std::size_t t = 0; t < forest.trees.size(); ++t) {
    const auto& tree = forest.trees[t];
    if (!tree.votes.empty() && (tree.vote_first.size() != tree.leaves.size() + 1 || tree.vote_first.back() != tree.votes.size()))
      return fail(ErrorCode::invalid_argument, "{}: tree {}: its vote index does not match its {} leaves and {} votes", path.string(), t,
                  tree.leaves.size(), tree.votes.size());
  }
  Writer w;
  w.out.append(kMagic, sizeof(kMagic));
  w.put(kVersion);
  w.put(std::uint32_t(kParts));
  w.put(std::uint32_t(forest.trees.size()));
  for (const auto& t : forest.trees) {
    w.put(std::uint32_t(t.nodes.size()));
    w.put(std::uint32_t(t.leaves.size()));
    for (const auto& n : t.nodes) w.put(n);
    for (const auto& l : t.leaves) w.put(l);
    // a tree without votes writes a count of 0 and no table (its loader reads no table then)
    const bool votes = !t.votes.empty();
    w.put(std::uint32_t(votes ? t.votes.size() : 0));
    if (votes) {
      for (auto v : t.vote_first) w.put(v);
      for (const auto& v : t.votes) w.put(v);
    }
  }
  w.put(forest.joint_offset_m);
  w.put(forest.full_mass);
  w.put(std::uint32_t(forest.provenance.size()));
  w.out += forest.provenance;
  w.put(core::fnv1a64(w.out));
  return core::write_file_atomic(path, w.out);
}

core::Result<PartForest> forest_load(const std::filesystem::path& path) {
  ENGINE_TRY(bytes, core::read_file(path, std::uint64_t(64) << 20));
  const std::string file = path.string();
  if (bytes.size() < sizeof(kMagic) + 8 || std::memcmp(bytes.data(), kMagic, sizeof(kMagic)) != 0)
    return fail(ErrorCode::parse_error, "{}: not a body-part forest file (no ENGPARTS magic)", file);
  std::uint64_t stored = 0;
  std::memcpy(&stored, bytes.data() + bytes.size() - 8, 8);
  if (core::fnv1a64(std::string_view(bytes).substr(0, bytes.size() - 8)) != stored)
    return fail(ErrorCode::parse_error, "{}: checksum mismatch (the file is damaged or truncated)", file);
  Reader r(std::string_view(bytes).substr(sizeof(kMagic), bytes.size() - sizeof(kMagic) - 8), file);
  std::uint32_t version = 0, parts = 0, trees = 0;
  ENGINE_TRY_STATUS(r.get(version, "the version"));
  if (version < 1 || version > kVersion)
    return fail(ErrorCode::unsupported, "{}: forest format version {}, this build reads 1 to {}", file, version, kVersion);
  ENGINE_TRY_STATUS(r.get(parts, "the part count"));
  if (parts != kParts) return fail(ErrorCode::unsupported, "{}: {} parts, this build has {}", file, parts, kParts);
  ENGINE_TRY_STATUS(r.get(trees, "the tree count"));
  if (trees < 1 || trees > 64) return fail(ErrorCode::parse_error, "{}: field trees: {} (1..64)", file, trees);
  PartForest f;
  f.trees.resize(trees);
  for (std::uint32_t t = 0; t < trees; ++t) {
    std::uint32_t nodes = 0, leaves = 0;
    ENGINE_TRY_STATUS(r.get(nodes, "a node count"));
    ENGINE_TRY_STATUS(r.get(leaves, "a leaf count"));
    if (nodes < 1 || std::uint64_t(nodes) * sizeof(PartNode) > r.left() || leaves < 1 || leaves > nodes)
      return fail(ErrorCode::parse_error, "{}: tree {}: {} nodes and {} leaves do not fit the file", file, t, nodes, leaves);
    auto& tree = f.trees[t];
    tree.nodes.resize(nodes);
    ENGINE_TRY_STATUS(r.get_bytes(tree.nodes.data(), std::size_t(nodes) * sizeof(PartNode), "the nodes"));
    tree.leaves.resize(leaves);
    ENGINE_TRY_STATUS(r.get_bytes(tree.leaves.data(), std::size_t(leaves) * kParts, "the leaves"));
    // children come after their parent and inside the tree, so a walk always ends at a leaf
    for (std::uint32_t n = 0; n < nodes; ++n) {
      const auto& node = tree.nodes[n];
      if (node.left >= 0 ? (std::uint32_t(node.left) <= n || std::uint64_t(node.left) + 1 >= nodes)
                         : (node.left != -1 || node.leaf < 0 || std::uint32_t(node.leaf) >= leaves))
        return fail(ErrorCode::parse_error, "{}: tree {} node {}: child {} / leaf {} out of range", file, t, n, node.left, node.leaf);
    }
    if (version < 2) continue;
    std::uint32_t votes = 0;
    ENGINE_TRY_STATUS(r.get(votes, "a vote count"));
    if (votes == 0) continue;
    // at most one vote per joint and leaf, and the whole table inside the file
    if (std::uint64_t(votes) > std::uint64_t(leaves) * kParts ||
        (std::uint64_t(leaves) + 1) * 4 + std::uint64_t(votes) * sizeof(JointVote) > r.left())
      return fail(ErrorCode::parse_error, "{}: tree {}: {} votes over {} leaves do not fit the file", file, t, votes, leaves);
    tree.vote_first.resize(std::size_t(leaves) + 1);
    ENGINE_TRY_STATUS(r.get_bytes(tree.vote_first.data(), tree.vote_first.size() * 4, "the vote index"));
    tree.votes.resize(votes);
    ENGINE_TRY_STATUS(r.get_bytes(tree.votes.data(), std::size_t(votes) * sizeof(JointVote), "the votes"));
    if (tree.vote_first.front() != 0 || tree.vote_first.back() != votes)
      return fail(ErrorCode::parse_error, "{}: tree {}: the vote index does not span its {} votes", file, t, votes);
    for (std::size_t l = 0; l < leaves; ++l) {
      if (tree.vote_first[l + 1] < tree.vote_first[l] || tree.vote_first[l + 1] - tree.vote_first[l] > std::uint32_t(kParts))
        return fail(ErrorCode::parse_error, "{}: tree {} leaf {}: vote index {} then {}", file, t, l, tree.vote_first[l], tree.vote_first[l + 1]);
      // one vote per joint, in joint order
      for (std::uint32_t v = tree.vote_first[l] + 1; v < tree.vote_first[l + 1]; ++v)
        if (tree.votes[v].joint <= tree.votes[v - 1].joint)
          return fail(ErrorCode::parse_error, "{}: tree {} leaf {}: votes for joints {} then {}", file, t, l, int(tree.votes[v - 1].joint),
                      int(tree.votes[v].joint));
    }
    for (std::size_t v = 0; v < votes; ++v)
      if (tree.votes[v].joint >= kParts || tree.votes[v].weight == 0)
        return fail(ErrorCode::parse_error, "{}: tree {} vote {}: joint {} weight {}", file, t, v, int(tree.votes[v].joint),
                    int(tree.votes[v].weight));
  }
  ENGINE_TRY_STATUS(r.get(f.joint_offset_m, "joint_offset_m"));
  ENGINE_TRY_STATUS(r.get(f.full_mass, "full_mass"));
  for (int c = 0; c < kParts; ++c)
    if (!std::isfinite(f.joint_offset_m[std::size_t(c)].x) || !std::isfinite(f.joint_offset_m[std::size_t(c)].y) ||
        !std::isfinite(f.joint_offset_m[std::size_t(c)].z) || glm::length(f.joint_offset_m[std::size_t(c)]) > 1.0f ||
        !std::isfinite(f.full_mass[std::size_t(c)]) || f.full_mass[std::size_t(c)] < 0.0f)
      return fail(ErrorCode::parse_error, "{}: part {} calibration is not finite or out of range", file, c);
  std::uint32_t prov = 0;
  ENGINE_TRY_STATUS(r.get(prov, "the provenance length"));
  if (prov > r.left()) return fail(ErrorCode::parse_error, "{}: provenance length {} runs past the file", file, prov);
  f.provenance.resize(prov);
  ENGINE_TRY_STATUS(r.get_bytes(f.provenance.data(), prov, "the provenance"));
  f.provenance = core::name_sanitize(f.provenance);
  if (r.left() != 0) return fail(ErrorCode::parse_error, "{}: {} bytes after the provenance", file, r.left());
  return f;
}

}  // namespace engine::bodytrack
