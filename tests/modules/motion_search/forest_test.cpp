#include <motion_search/forest.hpp>

#include <gtest/gtest.h>

#include <random>

using namespace motion_search;

TEST(WeightedSampling, FrequenciesMatchWeightsChiSquare) {
  std::vector<float> w = {1.0f, 0.5f, 0.25f, 0.0f, 1.0f, 0.75f};
  std::mt19937_64 rng(3);
  std::vector<int> out;
  std::vector<double> count(w.size(), 0);
  const int draws = 40000;
  for (int i = 0; i < draws; ++i) {
    weighted_sample_without_replacement(out, w, 1, rng);
    ASSERT_EQ(out.size(), 1u);
    count[std::size_t(out[0])] += 1;
  }
  EXPECT_EQ(count[3], 0.0);  // weight 0 never drawn
  double total = 0;
  for (float x : w) total += x;
  double chi2 = 0;
  int df = -1;
  for (std::size_t i = 0; i < w.size(); ++i) {
    if (w[i] <= 0) continue;
    double expected = draws * w[i] / total;
    chi2 += (count[i] - expected) * (count[i] - expected) / expected;
    ++df;
  }
  EXPECT_LT(chi2, 18.47);  // chi-square critical value, 4 degrees of freedom, p = 0.001
}

TEST(WeightedSampling, WithoutReplacement) {
  std::vector<float> w(10, 1.0f);
  std::mt19937_64 rng(1);
  std::vector<int> out;
  weighted_sample_without_replacement(out, w, 10, rng);
  std::sort(out.begin(), out.end());
  for (int i = 0; i < 10; ++i) EXPECT_EQ(out[std::size_t(i)], i);
}

namespace {
// Two classes separated on feature 1 only; feature 0 is noise.
void toy(engine::core::Array2D<float>& x, std::vector<std::uint32_t>& y) {
  std::mt19937 rng(5);
  std::normal_distribution<float> n(0, 1);
  x.resize(200, 2);
  y.resize(200);
  for (std::size_t i = 0; i < 200; ++i) {
    y[i] = std::uint32_t(i % 2);
    x(i, 0) = n(rng);
    x(i, 1) = float(y[i]) * 4.0f + 0.3f * n(rng);
  }
}
}  // namespace

TEST(Forest, LearnsSeparableClasses) {
  engine::core::Array2D<float> x;
  std::vector<std::uint32_t> y;
  toy(x, y);
  ForestParams p;
  p.trees = 16;
  auto f = forest_train(x.view(), y, 2, p);
  std::vector<double> s(2);
  std::vector<float> q = {0.0f, 4.1f}, c = {1.0f, 1.0f};
  forest_vote(s, nullptr, f, q, c, {});
  EXPECT_GT(s[1], s[0]);
  EXPECT_NEAR(s[0] + s[1], 16.0, 1e-9);  // full confidence: every tree gives weight 1
}

TEST(Forest, DeterministicWhateverTheThreadCount) {
  engine::core::Array2D<float> x;
  std::vector<std::uint32_t> y;
  toy(x, y);
  ForestParams p;
  p.trees = 12;
  p.threads = 1;
  auto a = forest_train(x.view(), y, 2, p);
  p.threads = 2;
  auto b = forest_train(x.view(), y, 2, p);
  ASSERT_EQ(a.nodes.size(), b.nodes.size());
  for (std::size_t i = 0; i < a.nodes.size(); ++i) {
    EXPECT_EQ(a.nodes[i].feature, b.nodes[i].feature);
    EXPECT_EQ(a.nodes[i].threshold, b.nodes[i].threshold);
    EXPECT_EQ(a.nodes[i].first, b.nodes[i].first);
  }
  EXPECT_EQ(a.leaf_samples, b.leaf_samples);
  p.seed = 2;
  auto c = forest_train(x.view(), y, 2, p);
  EXPECT_NE(a.leaf_samples, c.leaf_samples);
}

TEST(Forest, ConfidenceScalesVotesAndBothChildrenRuleKeepsThem) {
  engine::core::Array2D<float> x;
  std::vector<std::uint32_t> y;
  toy(x, y);
  ForestParams p;
  p.trees = 8;
  auto f = forest_train(x.view(), y, 2, p);
  std::vector<float> q = {0.0f, 4.1f};
  std::vector<double> paper(2), both(2), unweighted(2);
  std::vector<float> c = {1.0f, 0.0f};  // the informative feature is missing
  VoteOptions o;
  o.missing = MissingRule::paper;
  forest_vote(paper, nullptr, f, q, c, o);
  o.missing = MissingRule::both_children;
  forest_vote(both, nullptr, f, q, c, o);
  // paper rule: any path through a feature-1 node gets weight 0
  EXPECT_LT(paper[0] + paper[1], 8.0);
  // both-children: weight is preserved and split by training counts (about even here)
  EXPECT_NEAR(both[0] + both[1], 8.0, 1e-6);
  EXPECT_NEAR(both[0], both[1], 3.0);
  VoteOptions u;
  u.weighted = false;
  forest_vote(unweighted, nullptr, f, q, c, u);
  EXPECT_GT(unweighted[1], unweighted[0]);  // ignores confidence, trusts the value
}
