#include <motion_search/forest.hpp>

#include <motion_search/seeds.hpp>

#include <engine/core/assert.hpp>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstring>
#include <numeric>
#include <random>
#include <thread>

namespace motion_search {
namespace {

struct TreeBuild {
  std::vector<ForestNode> nodes;          // indices local to the tree
  std::vector<std::uint32_t> leaf_samples;
};

// Float to an unsigned key with the same order (flip the sign bit of positives, all bits of negatives).
inline std::uint32_t sortable(float f) {
  std::uint32_t u;
  std::memcpy(&u, &f, 4);
  return (u & 0x80000000u) ? ~u : (u | 0x80000000u);
}
inline float unsortable(std::uint32_t k) {
  std::uint32_t u = (k & 0x80000000u) ? (k & 0x7fffffffu) : ~k;
  float f;
  std::memcpy(&f, &u, 4);
  return f;
}

// Sorts (key << 32 | class) words by key: LSD radix, three 11-bit digits, for large nodes (the
// split search's hot spot); std::sort for small ones.
void sort_keys(std::vector<std::uint64_t>& v, std::vector<std::uint64_t>& tmp) {
  if (v.size() < 384) {
    std::sort(v.begin(), v.end());
    return;
  }
  tmp.resize(v.size());
  for (int pass = 0; pass < 3; ++pass) {
    const int shift = 32 + 11 * pass;
    std::array<std::uint32_t, 2048> hist{};
    for (auto x : v) ++hist[(x >> shift) & 2047u];
    std::uint32_t sum = 0;
    for (auto& h : hist) {
      std::uint32_t c = h;
      h = sum;
      sum += c;
    }
    for (auto x : v) tmp[hist[(x >> shift) & 2047u]++] = x;
    v.swap(tmp);
  }
}

// n log n, with 0 log 0 = 0: entropy bookkeeping by sums of c log c keeps each split scan O(1) per step.
inline double xlogx(double x) { return x > 0 ? x * std::log(x) : 0.0; }

class TreeBuilder {
 public:
  TreeBuilder(engine::core::Span2D<const float> x, std::span<const std::uint32_t> y, std::uint32_t classes,
              const ForestParams& p, std::span<const float> feature_weights, int m, std::uint64_t seed)
      : x_(x), y_(y), classes_(classes), p_(p), weights_(feature_weights), m_(m), rng_(seed) {}

  TreeBuild build(std::span<const double> draw_cdf) {
    const std::size_t n = x_.rows();
    std::vector<std::uint32_t> idx(n);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (std::size_t i = 0; i < n; ++i) {
      double r = u(rng_) * draw_cdf.back();
      idx[i] = std::uint32_t(std::upper_bound(draw_cdf.begin(), draw_cdf.end(), r) - draw_cdf.begin());
      if (idx[i] >= n) idx[i] = std::uint32_t(n - 1);
    }
    counts_l_.assign(classes_, 0);
    counts_r_.assign(classes_, 0);
    TreeBuild out;
    struct Task {
      std::size_t begin, end;
      int node, depth;
    };
    out.nodes.push_back({});
    std::vector<Task> stack{{0, n, 0, 0}};
    std::vector<std::uint64_t> column, scratch;
    std::vector<int> candidates;
    while (!stack.empty()) {
      Task t = stack.back();
      stack.pop_back();
      ForestNode& node = out.nodes[std::size_t(t.node)];
      node.count = std::uint32_t(t.end - t.begin);
      int best_f = -1;
      float best_thr = 0;
      double best_gain = 1e-12;
      if (t.end - t.begin > 1 && t.depth < p_.max_depth && !pure(idx, t.begin, t.end)) {
        weighted_sample_without_replacement(candidates, weights_, m_, rng_);
        const double nn = double(t.end - t.begin);
        std::fill(counts_r_.begin(), counts_r_.end(), 0);
        for (std::size_t i = t.begin; i < t.end; ++i) ++counts_r_[y_[idx[i]]];
        double parent_sum = 0;
        for (auto c : counts_r_) parent_sum += xlogx(double(c));
        const double parent_h = std::log(nn) - parent_sum / nn;
        for (int f : candidates) {
          column.clear();
          for (std::size_t i = t.begin; i < t.end; ++i)
            column.push_back((std::uint64_t(sortable(x_(idx[i], std::size_t(f)))) << 32) | y_[idx[i]]);
          sort_keys(column, scratch);
          if ((column.front() >> 32) == (column.back() >> 32)) continue;
          std::fill(counts_l_.begin(), counts_l_.end(), 0);
          std::vector<std::uint32_t> right = counts_r_;
          double sum_l = 0, sum_r = parent_sum;
          for (std::size_t k = 0; k + 1 < column.size(); ++k) {
            auto c = std::uint32_t(column[k] & 0xffffffffu);
            sum_l += xlogx(double(counts_l_[c] + 1)) - xlogx(double(counts_l_[c]));
            sum_r += xlogx(double(right[c] - 1)) - xlogx(double(right[c]));
            ++counts_l_[c];
            --right[c];
            if ((column[k] >> 32) == (column[k + 1] >> 32)) continue;
            double nl = double(k + 1), nr = nn - nl;
            double h = (nl * std::log(nl) - sum_l + nr * std::log(nr) - sum_r) / nn;
            double gain = parent_h - h;
            if (gain > best_gain) {
              best_gain = gain;
              best_f = f;
              float lo = unsortable(std::uint32_t(column[k] >> 32)), hi = unsortable(std::uint32_t(column[k + 1] >> 32));
              best_thr = 0.5f * (lo + hi);
              if (!(best_thr > lo)) best_thr = hi;  // float midpoint rounding
            }
          }
        }
      }
      if (best_f < 0) {
        node.feature = -1;
        node.first = std::uint32_t(out.leaf_samples.size());
        for (std::size_t i = t.begin; i < t.end; ++i) out.leaf_samples.push_back(idx[i]);
        continue;
      }
      auto mid = std::partition(idx.begin() + long(t.begin), idx.begin() + long(t.end),
                                [&](std::uint32_t s) { return x_(s, std::size_t(best_f)) < best_thr; });
      std::size_t split = std::size_t(mid - idx.begin());
      int left = int(out.nodes.size()), right_node = left + 1;
      out.nodes.push_back({});
      out.nodes.push_back({});
      ForestNode& parent = out.nodes[std::size_t(t.node)];  // re-take: push_back may move
      parent.feature = best_f;
      parent.threshold = best_thr;
      parent.first = std::uint32_t(left);
      stack.push_back({split, t.end, right_node, t.depth + 1});
      stack.push_back({t.begin, split, left, t.depth + 1});
    }
    return out;
  }

 private:
  bool pure(const std::vector<std::uint32_t>& idx, std::size_t b, std::size_t e) const {
    for (std::size_t i = b + 1; i < e; ++i)
      if (y_[idx[i]] != y_[idx[b]]) return false;
    return true;
  }
  engine::core::Span2D<const float> x_;
  std::span<const std::uint32_t> y_;
  std::uint32_t classes_;
  const ForestParams& p_;
  std::span<const float> weights_;
  int m_;
  std::mt19937_64 rng_;
  std::vector<std::uint32_t> counts_l_, counts_r_;
};

}  // namespace

Forest forest_train(engine::core::Span2D<const float> samples, std::span<const std::uint32_t> classes,
                    std::uint32_t num_classes, const ForestParams& params, const std::function<void(int)>& progress) {
  ENGINE_ASSERT(samples.rows() == classes.size() && samples.rows() > 0, "forest_train: samples and classes differ");
  const std::size_t nf = samples.cols();
  std::vector<float> fw = params.feature_weights;
  if (fw.empty()) fw.assign(nf, 1.0f);
  ENGINE_ASSERT(fw.size() == nf, "forest_train: one weight per feature");
  int positive = int(std::count_if(fw.begin(), fw.end(), [](float w) { return w > 0; }));
  int m = params.candidates > 0 ? params.candidates : std::max(1, int(std::lround(std::sqrt(double(nf)))));
  m = std::min(m, std::max(positive, 1));

  ENGINE_ASSERT(params.class_draw_weight.empty() || params.class_draw_weight.size() == num_classes,
                "forest_train: one draw weight per class");
  // bootstrap draw distribution: uniform over samples, or uniform over classes
  std::vector<double> cdf(samples.rows());
  std::vector<std::uint32_t> per_class(num_classes, 0);
  for (auto c : classes) ++per_class[c];
  double acc = 0;
  for (std::size_t i = 0; i < samples.rows(); ++i) {
    double w = params.class_draw_weight.empty() ? 1.0 : double(params.class_draw_weight[classes[i]]);
    acc += params.balance_classes ? w / double(per_class[classes[i]]) : w;
    cdf[i] = acc;
  }

  const int trees = std::max(1, params.trees);
  std::vector<TreeBuild> built(static_cast<std::size_t>(trees));
  std::atomic<int> next{0}, done{0};
  int threads = params.threads > 0 ? params.threads : int(std::max(1u, std::thread::hardware_concurrency()));
  threads = std::min(threads, trees);
  auto worker = [&] {
    for (int t = next++; t < trees; t = next++) {
      // tree t's generator depends only on (seed, t): the forest is the same for any thread count
      std::seed_seq seq{std::uint32_t(params.seed), std::uint32_t(params.seed >> 32), std::uint32_t(t), kTreeSeedSalt};
      std::array<std::uint32_t, 2> s{};
      seq.generate(s.begin(), s.end());
      TreeBuilder b(samples, classes, num_classes, params, fw, m, (std::uint64_t(s[0]) << 32) | s[1]);
      built[std::size_t(t)] = b.build(cdf);
      int d = ++done;
      if (progress) progress(d);
    }
  };
  std::vector<std::thread> pool;
  for (int i = 1; i < threads; ++i) pool.emplace_back(worker);
  worker();
  for (auto& th : pool) th.join();

  Forest f;
  f.num_features = std::uint32_t(nf);
  f.num_classes = num_classes;
  f.sample_class.assign(classes.begin(), classes.end());
  for (auto& tb : built) {
    auto base = std::int32_t(f.nodes.size());
    auto leaf_base = std::uint32_t(f.leaf_samples.size());
    f.roots.push_back(std::uint32_t(base));
    for (auto n : tb.nodes) {
      n.first += n.feature >= 0 ? std::uint32_t(base) : leaf_base;
      f.nodes.push_back(n);
    }
    f.leaf_samples.insert(f.leaf_samples.end(), tb.leaf_samples.begin(), tb.leaf_samples.end());
  }
  return f;
}

namespace {
void descend(std::span<double> scores, std::vector<SampleVote>* votes, const Forest& f, std::uint32_t node_index,
             double weight, double trust, std::span<const float> x, std::span<const float> c, const VoteOptions& o) {
  // weight: the share of the vote that reached this node (both-children splits); trust: the
  // confidence of the tests on the way, their product (the paper) or the least of them
  for (;;) {
    const ForestNode& n = f.nodes[node_index];
    if (n.feature < 0) {
      if (n.count == 0 || weight * trust <= 0) return;
      const double share = weight * trust / double(n.count);
      // a leaf's samples mostly share one class: add each run of them in a register and store
      // once (the same additions in the same order as one store per sample, without waiting on
      // the store before each add)
      const std::uint32_t* ids = f.leaf_samples.data() + n.first;
      if (votes) votes->reserve(votes->size() + n.count);
      for (std::uint32_t k = 0; k < n.count;) {
        const std::uint32_t cls = f.sample_class[ids[k]];
        double acc = scores[cls];
        do {
          acc += share;
          if (votes) votes->push_back({ids[k], float(share)});
          ++k;
        } while (k < n.count && f.sample_class[ids[k]] == cls);
        scores[cls] = acc;
      }
      return;
    }
    float conf = o.weighted ? c[std::size_t(n.feature)] : 1.0f;
    if (o.weighted && o.missing == MissingRule::both_children && conf < o.missing_threshold) {
      const ForestNode& l = f.nodes[n.first];
      const ForestNode& r = f.nodes[n.first + 1];
      double total = double(l.count) + double(r.count);
      if (total > 0) {
        descend(scores, votes, f, n.first, weight * double(l.count) / total, trust, x, c, o);
        descend(scores, votes, f, n.first + 1, weight * double(r.count) / total, trust, x, c, o);
      }
      return;
    }
    if (o.path == PathWeight::product)
      weight *= conf;  // (folded into the weight, exactly as the paper's running product)
    else
      trust = std::min(trust, double(conf));
    node_index = x[std::size_t(n.feature)] < n.threshold ? n.first : n.first + 1;
  }
}
}  // namespace

void forest_vote(std::span<double> class_scores, std::vector<SampleVote>* sample_votes, const Forest& forest,
                 std::span<const float> values, std::span<const float> confidence, const VoteOptions& options) {
  ENGINE_ASSERT(class_scores.size() >= forest.num_classes, "forest_vote: class_scores too small");
  ENGINE_ASSERT(values.size() >= forest.num_features && confidence.size() >= forest.num_features,
                "forest_vote: feature vector too small");
  for (std::uint32_t root : forest.roots) descend(class_scores, sample_votes, forest, root, 1.0, 1.0, values, confidence, options);
}

}  // namespace motion_search
