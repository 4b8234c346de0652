// index_rank's list as a user reads it: score non-increasing in every RankMode, label_score the sum
// of the label's clip_scores, clip_score the forest's own vote, offsets the best window, and the
// per-thread scratch buffers giving the same answers across indexes of different sizes.

#include <motion_search/motion_index.hpp>

#include <engine/anim/body_map.hpp>
#include <engine/anim/kinect_sim.hpp>

#include "test_support.hpp"

#include <gtest/gtest.h>

#include <map>

using namespace motion_search;
using namespace engine;

namespace {
std::filesystem::path library() { return test::source_dir() / "assets" / "motion"; }

MotionIndex build_index(std::initializer_list<const char*> subjects, int trees) {
  auto sources = load_clip_sources({library() / "clips"}, {}).value();
  std::vector<ClipSource> keep;
  for (auto& s : sources)
    for (const char* want : subjects)
      if (s.subject == want) keep.push_back(std::move(s));
  IndexSettings st;
  st.forest.trees = trees;
  return index_build(std::move(keep), st).value();
}

const MotionIndex& index12() {
  static MotionIndex idx = build_index({"1", "2"}, 24);
  return idx;
}

// Query windows: performer 3 through the Kinect simulator (votes spread over several labels).
std::vector<QueryFeatures> queries(const MotionIndex& idx) {
  std::vector<QueryFeatures> out;
  auto sources = load_clip_sources({library() / "clips"}, {}).value();
  std::uint64_t seed = 1;
  for (const auto& s : sources) {
    if (s.subject != "3") continue;
    auto clip = anim::clip_resample(s.clip, 30.0);
    anim::KinectSimOptions ko;
    ko.seed = seed++;
    auto stream = anim::kinect_simulate(clip, anim::body_map_auto(clip.skeleton).value(), ko);
    auto q = query_features(idx, stream.frames, 0.2, {});
    if (q) out.push_back(std::move(*q));
  }
  return out;
}

// Offsets computed the slow, obvious way: every per-sample vote summed per window, best per clip.
std::map<std::uint32_t, double> reference_offsets(const MotionIndex& idx, const QueryFeatures& q) {
  std::vector<double> scores(idx.clips.size(), 0.0);
  std::vector<SampleVote> votes;
  forest_vote(scores, &votes, idx.forest, q.values, q.confidence, {});
  std::map<std::uint32_t, double> per_window;
  for (const auto& v : votes) per_window[idx.sample_window[v.sample]] += v.weight;
  std::map<std::uint32_t, std::pair<double, std::uint32_t>> best;
  for (const auto& [w, sum] : per_window) {
    auto c = idx.windows[w].clip;
    auto it = best.find(c);
    if (it == best.end() || sum > it->second.first) best[c] = {sum, w};
  }
  std::map<std::uint32_t, double> out;
  for (const auto& [c, b] : best) out[c] = idx.windows[b.second].start_s;
  return out;
}
}  // namespace

TEST(MotionRanking, ScoresNonIncreasingAndLabelScoreIsTheSumOfItsClips) {
  const auto& idx = index12();
  auto qs = queries(idx);
  ASSERT_GE(qs.size(), 8u);
  const double trees = double(idx.forest.roots.size());
  int label_mode_reorders = 0;
  for (const auto& q : qs) {
    // the forest's own votes, independently of index_rank
    std::vector<double> votes(idx.clips.size(), 0.0);
    forest_vote(votes, nullptr, idx.forest, q.values, q.confidence, {});
    for (RankMode mode : {RankMode::clip, RankMode::label}) {
      QueryOptions o;
      o.rank = mode;
      o.top = idx.clips.size();
      auto full = index_rank(idx, q, o);
      ASSERT_EQ(full.ranking.size(), idx.clips.size());
      std::map<std::string, double> label_sum;
      std::vector<bool> listed(idx.clips.size(), false);
      for (const auto& e : full.ranking) {
        ASSERT_LT(e.clip, idx.clips.size());
        EXPECT_FALSE(listed[e.clip]) << "clip listed twice";
        listed[e.clip] = true;
        EXPECT_NEAR(e.clip_score, votes[e.clip] / trees, 1e-12);
        label_sum[idx.clips[e.clip].label] += e.clip_score;
      }
      std::map<std::string, bool> seen;
      for (std::size_t k = 0; k < full.ranking.size(); ++k) {
        const auto& e = full.ranking[k];
        const auto& label = idx.clips[e.clip].label;
        if (k > 0) {
          EXPECT_LE(e.score, full.ranking[k - 1].score) << "rank " << k + 1;
        }
        EXPECT_NEAR(e.label_score, label_sum[label], 1e-9) << label;
        EXPECT_GE(e.label_score + 1e-12, e.clip_score);
        if (mode == RankMode::clip) {
          EXPECT_EQ(e.score, e.clip_score);
        } else {
          // a label's first entry stands for the label, its other clips for themselves
          EXPECT_EQ(e.score, seen[label] ? e.clip_score : e.label_score) << "rank " << k + 1 << " " << label;
          label_mode_reorders += !seen[label] && e.label_score > e.clip_score;
          seen[label] = true;
        }
        EXPECT_GE(e.score, 0.0);
        EXPECT_LE(e.score, 1.0 + 1e-9);
      }
      // the default top 5 is the head of the full list
      o.top = 5;
      auto top5 = index_rank(idx, q, o);
      ASSERT_EQ(top5.ranking.size(), 5u);
      auto offsets = reference_offsets(idx, q);
      for (std::size_t k = 0; k < 5; ++k) {
        EXPECT_EQ(top5.ranking[k].clip, full.ranking[k].clip);
        EXPECT_EQ(top5.ranking[k].score, full.ranking[k].score);
        auto it = offsets.find(top5.ranking[k].clip);
        EXPECT_NEAR(top5.ranking[k].offset_s, it == offsets.end() ? 0.0 : it->second, 1e-6);
      }
    }
  }
  EXPECT_GT(label_mode_reorders, 0) << "no query had a label with more than one voted clip";
}

TEST(MotionRanking, ScratchBuffersGiveTheSameAnswersAcrossIndexes) {
  const auto& a = index12();
  static MotionIndex b = build_index({"1", "2", "3", "4"}, 8);
  auto qa = queries(a);
  auto qb = queries(b);
  ASSERT_FALSE(qa.empty());
  ASSERT_FALSE(qb.empty());
  QueryOptions o;
  auto first = index_rank(a, qa[0], o);
  for (int round = 0; round < 3; ++round) {
    (void)index_rank(b, qb[std::size_t(round) % qb.size()], o);
    auto again = index_rank(a, qa[0], o);
    ASSERT_EQ(again.ranking.size(), first.ranking.size());
    for (std::size_t k = 0; k < first.ranking.size(); ++k) {
      EXPECT_EQ(again.ranking[k].clip, first.ranking[k].clip);
      EXPECT_EQ(again.ranking[k].score, first.ranking[k].score);
      EXPECT_EQ(again.ranking[k].offset_s, first.ranking[k].offset_s);
      EXPECT_EQ(again.ranking[k].label_score, first.ranking[k].label_score);
    }
  }
}
