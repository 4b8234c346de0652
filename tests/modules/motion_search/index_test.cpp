#include <motion_search/motion_index.hpp>
#include <motion_search/retriever.hpp>

#include <engine/anim/body_map.hpp>
#include <engine/anim/kinect_sim.hpp>
#include <engine/assets/body_stream_io.hpp>
#include <engine/core/fs.hpp>
#include <engine/core/text.hpp>

#include <fmt/format.h>

#include "test_support.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <memory>
#include <random>
#include <functional>
#include <set>

using namespace motion_search;
using namespace engine;

namespace {
std::filesystem::path library() { return test::source_dir() / "assets" / "motion"; }

// An index over performers 1 and 2 of the embedded library (20 clips), built once.
const MotionIndex& small_index() {
  static MotionIndex index = [] {
    auto sources = load_clip_sources({library() / "clips"}, {}).value();
    std::vector<ClipSource> keep;
    for (auto& s : sources)
      if (s.subject == "1" || s.subject == "2") keep.push_back(std::move(s));
    IndexSettings st;
    st.forest.trees = 32;
    return index_build(std::move(keep), st).value();
  }();
  return index;
}

anim::BodyStream clean_stream(const std::string& clip_file) {
  auto sources = load_clip_sources({library() / "clips" / clip_file}, {}).value();
  auto clip = anim::clip_resample(sources.front().clip, 30.0);
  return anim::clip_to_body_stream(clip, anim::body_map_auto(clip.skeleton).value());
}

std::uint32_t clip_id(const MotionIndex& idx, const std::string& name) {
  for (std::uint32_t i = 0; i < idx.clips.size(); ++i)
    if (idx.clips[i].name == name) return i;
  ADD_FAILURE() << "no clip " << name;
  return 0;
}
}  // namespace

TEST(MotionIndex, LabelsFromCsvAndFileNames) {
  EXPECT_EQ(label_from_file_name("p3_walk.bvh"), "walk");
  EXPECT_EQ(label_from_file_name("dataset-1_bow_happy_001.bvh"), "dataset_bow_happy");
  EXPECT_EQ(label_from_file_name("02_01.bvh"), "02_01");
  EXPECT_EQ(label_from_file_name("s3_jumping_jacks.bvh"), "jumping_jacks");
  auto sources = load_clip_sources({library() / "clips"}, {}).value();
  ASSERT_EQ(sources.size(), 40u);
  for (const auto& s : sources) EXPECT_FALSE(s.subject.empty());  // from assets/motion/labels.csv
}

// found by a hostile-input sweep (2026-12-25): labels that named no input, or gave a clip two
// classes, were ignored or taken last; a clip file given twice was indexed twice; a file name
// with a byte that is not UTF-8 gave an index its own reader refused
TEST(MotionIndex, LabelsThatMatchNothingOrDisagreeAreRefusedAndEachFileIsIndexedOnce) {
  const auto dir = test::temp_dir();
  std::filesystem::create_directories(dir / "clips");
  for (const char* f : {"p1_walk.bvh", "p1_kick.bvh"}) std::filesystem::copy_file(library() / "clips" / f, dir / "clips" / f);
  ASSERT_TRUE(core::write_file_atomic(dir / "elsewhere.csv", "file,class\nclips/p9_walk.bvh,walk\n"));
  auto none = load_clip_sources({dir / "clips"}, {dir / "elsewhere.csv"});
  ASSERT_FALSE(none);
  EXPECT_NE(none.error().message.find("elsewhere.csv: none of its 1 row names one of the 2 motion files given"), std::string::npos)
      << none.error().message;
  ASSERT_TRUE(core::write_file_atomic(dir / "two.csv", "file,class\nclips/p1_walk.bvh,walk\nclips/p1_walk.bvh,run\n"));
  auto two = load_clip_sources({dir / "clips"}, {dir / "two.csv"});
  ASSERT_FALSE(two);
  EXPECT_NE(two.error().message.find("two.csv:3: 'p1_walk.bvh' is labelled 'run' here and 'walk' on line 2"), std::string::npos)
      << two.error().message;
  // the same file through a folder, by name and through a link: one clip
  std::filesystem::create_symlink(dir / "clips" / "p1_walk.bvh", dir / "link.bvh");
  auto once = load_clip_sources({dir / "clips", dir / "clips" / "p1_walk.bvh", dir / "link.bvh"}, {});
  ASSERT_TRUE(once) << once.error().message;
  EXPECT_EQ(once->size(), 2u);

  // a Latin-1 byte and a tab in a file name: the index names the clip printably and reads back
  std::filesystem::copy_file(library() / "clips" / "p1_bow.bvh", dir / "clips" / "p1_b\xf6w\t.bvh");
  auto sources = load_clip_sources({dir / "clips"}, {});
  ASSERT_TRUE(sources) << sources.error().message;
  IndexSettings st;
  st.forest.trees = 2;
  auto idx = index_build(std::move(*sources), st);
  ASSERT_TRUE(idx) << idx.error().message;
  std::set<std::string> names;
  for (const auto& c : idx->clips) names.insert(c.name);
  EXPECT_TRUE(names.count("p1_b\\xf6w\\x09")) << *names.begin();
  ASSERT_TRUE(index_save(dir / "x.idx", *idx));
  auto back = index_load(dir / "x.idx");
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(back->clips.size(), 3u);
}

TEST(MotionIndex, EveryPartAtConfidenceZeroIsRefused) {
  auto sources = load_clip_sources({library() / "clips" / "p1_walk.bvh", library() / "clips" / "p1_kick.bvh"}, {}).value();
  IndexSettings st;
  st.forest.trees = 2;
  st.part_confidence.fill(0.0f);
  auto idx = index_build(std::move(sources), st);
  ASSERT_FALSE(idx);
  EXPECT_NE(idx.error().message.find("every body part's preset confidence is 0"), std::string::npos) << idx.error().message;
}

TEST(MotionIndex, WindowsFollowEq2AndShortClipsStillGetOne) {
  const auto& idx = small_index();
  for (std::uint32_t c = 0; c < idx.clips.size(); ++c) {
    std::size_t n = 0;
    for (const auto& w : idx.windows) n += w.clip == c;
    double L = idx.clips[c].duration_s;
    std::size_t expected = std::size_t(idx.settings.alpha) * std::size_t(std::floor(L / idx.settings.window_s + 1e-9));
    EXPECT_NEAR(double(n), double(std::max<std::size_t>(expected, 1)), double(idx.settings.alpha)) << idx.clips[c].name;
  }
  // a clip shorter than T
  auto sources = load_clip_sources({library() / "clips" / "p1_run.bvh", library() / "clips" / "p1_walk.bvh"}, {}).value();
  sources[0].clip = anim::clip_slice(sources[0].clip, 0, 30);  // 1 s of running
  IndexSettings st;
  st.forest.trees = 8;
  auto idx2 = index_build(sources, st).value();
  std::size_t short_windows = 0;
  for (const auto& w : idx2.windows) short_windows += w.clip == 0;
  EXPECT_GE(short_windows, 1u);
}

TEST(MotionIndex, QueryCutFromDatabaseClipRanksItFirst) {
  const auto& idx = small_index();
  for (const char* name : {"p2_wave", "p1_kick", "p2_bow", "p1_run"}) {
    auto stream = clean_stream(std::string(name) + ".bvh");
    QueryOptions o;
    auto r = index_query(idx, stream.frames, 1.0, o);
    ASSERT_TRUE(r) << r.error().message;
    ASSERT_FALSE(r->ranking.empty());
    EXPECT_EQ(idx.clips[r->ranking[0].clip].name, name);
    EXPECT_GE(r->ranking[0].offset_s, 0.0);
    EXPECT_LE(r->ranking[0].offset_s, idx.clips[r->ranking[0].clip].duration_s);
  }
}

TEST(MotionIndex, OffsetPointsAtTheMatchingPhase) {
  const auto& idx = small_index();
  auto stream = clean_stream("p2_bow.bvh");
  auto id = clip_id(idx, "p2_bow");
  // the window that starts closest to 2.0 s in the database: querying exactly it must return it
  double target = -1;
  for (const auto& w : idx.windows)
    if (w.clip == id && (target < 0 || std::abs(w.start_s - 2.0) < std::abs(target - 2.0))) target = w.start_s;
  auto r = index_query(idx, stream.frames, target, {}).value();
  ASSERT_EQ(r.ranking[0].clip, id);
  EXPECT_NEAR(r.ranking[0].offset_s, target, 0.35);
}

TEST(MotionIndex, MissingJointGarbageDoesNotChangeRanking) {
  const auto& idx = small_index();
  auto stream = clean_stream("p1_punch.bvh");
  auto a = stream.frames, b = stream.frames;
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> g(-100, 100);
  for (std::size_t i = 0; i < a.size(); ++i) {
    for (auto* f : {&a[i], &b[i]}) f->confidence[std::size_t(anim::BodyJoint::left_hand)] = 0.0f;
    a[i][anim::BodyJoint::left_hand] = glm::vec3(g(rng), g(rng), g(rng));
    b[i][anim::BodyJoint::left_hand] = glm::vec3(NAN, 1e6f, -3.0f);
  }
  auto ra = index_query(idx, a, 0.5, {}).value(), rb = index_query(idx, b, 0.5, {}).value();
  ASSERT_EQ(ra.ranking.size(), rb.ranking.size());
  for (std::size_t k = 0; k < ra.ranking.size(); ++k) {
    EXPECT_EQ(ra.ranking[k].clip, rb.ranking[k].clip);
    EXPECT_DOUBLE_EQ(ra.ranking[k].score, rb.ranking[k].score);
  }
  EXPECT_EQ(ra.joint_confidence[std::size_t(anim::BodyJoint::left_hand)], 0.0f);
}

TEST(MotionIndex, SaveLoadRoundTripGivesIdenticalResults) {
  const auto& idx = small_index();
  auto path = test::temp_dir() / "idx.bin";
  ASSERT_TRUE(index_save(path, idx));
  auto back = index_load(path);
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(index_serialize(*back), index_serialize(idx));
  auto stream = clean_stream("p2_throw.bvh");
  auto r1 = index_query(idx, stream.frames, 0.3, {}).value();
  auto r2 = index_query(*back, stream.frames, 0.3, {}).value();
  for (std::size_t k = 0; k < r1.ranking.size(); ++k) {
    EXPECT_EQ(r1.ranking[k].clip, r2.ranking[k].clip);
    EXPECT_DOUBLE_EQ(r1.ranking[k].score, r2.ranking[k].score);
    EXPECT_DOUBLE_EQ(r1.ranking[k].offset_s, r2.ranking[k].offset_s);
  }
}

TEST(MotionIndex, CorruptTruncatedAndForeignFilesRejected) {
  const auto& idx = small_index();
  std::string bytes = index_serialize(idx);
  auto flipped = bytes;
  flipped[bytes.size() / 2] ^= 0x40;
  auto r = index_deserialize(flipped, "flipped.idx");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("checksum"), std::string::npos);
  EXPECT_FALSE(index_deserialize(bytes.substr(0, bytes.size() - 100), "cut.idx"));
  EXPECT_FALSE(index_deserialize(bytes.substr(0, 10), "tiny.idx"));
  auto foreign = index_deserialize("HIERARCHY\nROOT Hips\n{ ... a BVH file, not an index ... }", "walk.bvh");
  ASSERT_FALSE(foreign);
  EXPECT_NE(foreign.error().message.find("magic"), std::string::npos);
  EXPECT_FALSE(index_load("/no/such.idx"));
}

TEST(MotionIndex, ShortWindowsAreAnsweredAndReportHowMuchWasUsable) {
  const auto& idx = small_index();
  auto stream = clean_stream("p1_walk.bvh");
  // 5 frames at 30 Hz: a sixth of a 2 s window
  std::vector<anim::BodyFrame> few(stream.frames.begin(), stream.frames.begin() + 5);
  auto r = index_query(idx, few, -1, {});
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_FALSE(r->ranking.empty());
  EXPECT_EQ(r->usable.frames, 5u);
  EXPECT_EQ(r->usable.body_frames, 5u);
  EXPECT_NEAR(r->usable.coverage, 5.0 / 30.0 / idx.settings.window_s, 1e-3);
  // half of the frames without a body
  auto gappy = std::vector<anim::BodyFrame>(stream.frames.begin(), stream.frames.begin() + 60);
  for (std::size_t i = 0; i < gappy.size(); i += 2) gappy[i].confidence.fill(0.0f);
  auto g = index_query(idx, gappy, 0.0, {});
  ASSERT_TRUE(g) << g.error().message;
  EXPECT_NEAR(g->usable.body_fraction, 0.5, 1e-9);
}

TEST(MotionIndex, FramesAtUnevenTimesWeighEachMomentOfTheWindowEqually) {
  // A sensor that saves only the frames it tracked (UTKinect) or runs at 15 fps (MSR Action3D):
  // the window is resampled to the index's rate, so its features weigh each moment equally, as
  // the database windows' do, not each frame.
  const auto& idx = small_index();
  auto stream = clean_stream("p1_punch.bvh");
  const auto& all = stream.frames;
  ASSERT_GE(all.size(), 70u);
  const double t0 = all[5].time_s, T = idx.settings.window_s;
  std::vector<anim::BodyFrame> full, uneven, half_rate;
  for (std::size_t i = 5; i < all.size() && all[i].time_s < t0 + T; ++i) {
    full.push_back(all[i]);
    // every frame of the first half second, then one in four
    if (all[i].time_s < t0 + 0.5 || (i - 5) % 4 == 0) uneven.push_back(all[i]);
    if ((i - 5) % 2 == 0) half_rate.push_back(all[i]);
  }
  auto f = query_features(idx, full, t0, {}).value();
  auto u = query_features(idx, uneven, t0, {}).value();
  auto h = query_features(idx, half_rate, t0, {}).value();
  EXPECT_EQ(u.usable.frames, uneven.size());  // what was captured, not the resampled count
  // the same window's features weighed per frame, as they were before resampling
  const auto scale = body_scale_estimate(uneven).value();
  FrameFeatures ff;
  frame_features_into(ff, uneven, scale, layout_normalise(idx.settings.layout));
  const std::size_t nf = feature_table(idx.settings.layout).size();
  std::vector<float> per_frame(nf), per_frame_conf(nf);
  WindowOptions wo;
  wo.layout = idx.settings.layout;
  window_features(per_frame, per_frame_conf, ff, 0, uneven.size(), wo);
  double d_uneven = 0, d_per_frame = 0, d_half = 0;
  const auto& table = feature_table(idx.settings.layout);
  for (std::size_t k = 0; k < nf; ++k) {
    if (table[k].kind != FeatureKind::mean) continue;
    d_uneven += std::abs(u.values[k] - f.values[k]);
    d_per_frame += std::abs(per_frame[k] - f.values[k]);
    d_half += std::abs(h.values[k] - f.values[k]);
  }
  EXPECT_GT(d_per_frame, 0.05);  // the frames' uneven times matter in this window
  EXPECT_LT(d_uneven, 0.5 * d_per_frame) << "uneven " << d_uneven << ", per frame " << d_per_frame;
  EXPECT_LT(d_half, 0.5 * d_per_frame) << "half rate " << d_half;

  // A second of lost tracking inside a slow window is not bridged by a straight line: with the
  // right hand held still before and raised after, the interpolated hand would sweep the gap;
  // its mean stays that of the frames that were seen, weighed by the time they cover.
  std::vector<anim::BodyFrame> lost;
  for (std::size_t i = 0; i < half_rate.size(); ++i) {
    const double t = half_rate[i].time_s - t0;
    if (t > 0.5 && t < 1.5) continue;
    auto frame = half_rate[i];
    const auto rh = std::size_t(anim::BodyJoint::right_hand), rs = std::size_t(anim::BodyJoint::right_shoulder);
    frame.positions[rh] = frame.positions[rs] + glm::vec3(0.0f, t < 1.0 ? -0.5f : 0.5f, 0.0f);
    lost.push_back(frame);
  }
  auto l = query_features(idx, lost, t0, {}).value();
  auto feature = [&](std::string_view name) {
    for (std::size_t k = 0; k < nf; ++k)
      if (table[k].name == name) return k;
    ADD_FAILURE() << "no feature " << name;
    return std::size_t(0);
  };
  // held at -h and +h (arm lengths) for about equal times: the spread is h; a straight line across
  // the gap would add a second of samples in between and lower it to about 0.82 h
  const double held = 0.5 / body_scale_estimate(lost).value().arm[1];
  const float spread = l.values[feature("rhand_pos_y_std")];
  EXPECT_NEAR(spread, held, 0.06 * held) << "spread " << spread << ", held at +-" << held;
  EXPECT_LT(std::abs(l.values[feature("rhand_pos_y")]), 0.15 * held);
}

TEST(MotionIndex, OnlyAWindowWithNoBodyIsRefused) {
  const auto& idx = small_index();
  auto stream = clean_stream("p1_walk.bvh");
  auto lost = stream.frames;
  for (auto& f : lost) f.confidence.fill(0.0f);
  auto r = index_query(idx, lost, -1, {});
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("no body"), std::string::npos) << r.error().message;
  // MSR Action3D's tracker: neck, torso and feet never tracked; the rest is enough
  auto partial = stream.frames;
  for (auto& f : partial)
    for (auto j : {anim::BodyJoint::neck, anim::BodyJoint::torso, anim::BodyJoint::left_foot, anim::BodyJoint::right_foot})
      f.confidence[std::size_t(j)] = 0.0f;
  auto p = index_query(idx, partial, -1, {});
  ASSERT_TRUE(p) << p.error().message;
  EXPECT_GT(p->usable.height_m, 0.5);
}

TEST(MotionIndex, HeldOutPerformerSimulatedKinectFindsTheClass) {
  const auto& idx = small_index();
  int correct = 0, total = 0;
  for (const char* cls : {"walk", "run", "jump", "crouch", "kick", "punch", "wave", "throw", "bow", "jumping_jacks"}) {
    auto s = assets::body_stream_load(library() / "streams" / (std::string("p5_") + cls + ".csv")).value();
    auto r = index_query(idx, s.frames, -1, {}).value();
    correct += idx.clips[r.ranking[0].clip].label == cls;
    ++total;
  }
  EXPECT_GE(correct, 8) << correct << "/" << total;
}

// The fused backend (retriever.hpp, forest+knn): distinct labels, each scored by the reciprocal
// of its rank in the forest's label order and in kNN's, computed here from the two rankings; and
// it still finds the held-out performer's actions.
TEST(Retriever, FusedRanksEachLabelByItsReciprocalRanksInTheForestAndKnn) {
  auto idx = std::make_shared<const MotionIndex>(small_index());
  auto fused = retriever_make("forest+knn", idx).value();
  auto knn = retriever_make("knn", idx).value();
  int correct = 0;
  for (const char* cls : {"walk", "run", "jump", "crouch", "kick", "punch", "wave", "throw", "bow", "jumping_jacks"}) {
    SCOPED_TRACE(cls);
    auto s = assets::body_stream_load(library() / "streams" / (std::string("p5_") + cls + ".csv")).value();
    QueryOptions all;
    all.top = idx->clips.size();
    auto f = retriever_query(*fused, *idx, s.frames, -1, all).value();
    auto forest = index_query(*idx, s.frames, -1, all).value();
    auto near = retriever_query(*knn, *idx, s.frames, -1, all).value();
    // the forest: a label's rank is how many labels have more vote; no vote, no forest term
    std::map<std::string, double> vote;
    for (const auto& e : forest.ranking) vote.emplace(idx->clips[e.clip].label, e.label_score);
    auto forest_term = [&](const std::string& l) {
      if (vote.at(l) <= 0) return 0.0;
      int above = 0;
      for (const auto& [m, v] : vote) above += v > vote.at(l);
      return 0.5 / (1 + above);
    };
    std::map<std::string, int> rk;  // kNN: place among distinct labels
    for (const auto& e : near.ranking) rk.emplace(idx->clips[e.clip].label, int(rk.size()));
    ASSERT_EQ(f.ranking.size(), vote.size());  // one entry per label
    std::set<std::string> seen;
    for (std::size_t i = 0; i < f.ranking.size(); ++i) {
      const auto& e = f.ranking[i];
      const std::string& l = idx->clips[e.clip].label;
      EXPECT_TRUE(seen.insert(l).second) << l << " twice";
      EXPECT_NEAR(e.score, forest_term(l) + 0.5 / (1 + rk.at(l)), 1e-12) << l;
      EXPECT_DOUBLE_EQ(e.label_score, vote.at(l)) << "label_score stays the forest's vote";
      if (e.clip_score == 0) {  // a label the forest gave no clip vote is shown by kNN's nearest clip
        for (const auto& n : near.ranking)
          if (idx->clips[n.clip].label == l) {
            EXPECT_EQ(e.clip, n.clip) << l;
            break;
          }
      }
      if (i > 0) {
        EXPECT_LE(f.ranking[i].score, f.ranking[i - 1].score);
      }
    }
    QueryOptions three;
    three.top = 3;
    auto f3 = retriever_query(*fused, *idx, s.frames, -1, three).value();
    ASSERT_EQ(f3.ranking.size(), 3u);
    for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(f3.ranking[i].clip, f.ranking[i].clip);
    correct += idx->clips[f.ranking[0].clip].label == cls;
  }
  EXPECT_GE(correct, 8);
}

// With every joint the forest needs missing (the paper's rule: no vote at all), the fused ranking
// is kNN's label order, not the labels' alphabetical order.
TEST(Retriever, FusedWithNoForestVoteFollowsKnn) {
  auto idx = std::make_shared<const MotionIndex>(small_index());
  auto fused = retriever_make("forest+knn", idx).value();
  auto knn = retriever_make("knn", idx).value();
  auto s = assets::body_stream_load(library() / "streams" / "p5_kick.csv").value();
  for (auto& fr : s.frames)
    for (std::size_t j = 0; j < fr.confidence.size(); ++j)
      if (j != std::size_t(anim::BodyJoint::head) && j != std::size_t(anim::BodyJoint::neck) &&
          j != std::size_t(anim::BodyJoint::torso))
        fr.confidence[j] = 0;
  QueryOptions o;
  o.top = idx->clips.size();
  o.vote.missing = MissingRule::paper;
  auto forest = index_query(*idx, s.frames, -1, o);
  if (!forest) GTEST_SKIP() << "refused: " << forest.error().message;
  for (const auto& e : forest->ranking) ASSERT_EQ(e.label_score, 0.0) << "the forest still voted";
  auto f = retriever_query(*fused, *idx, s.frames, -1, o).value();
  auto n = retriever_query(*knn, *idx, s.frames, -1, o).value();
  std::vector<std::string> knn_labels;
  for (const auto& e : n.ranking)
    if (std::find(knn_labels.begin(), knn_labels.end(), idx->clips[e.clip].label) == knn_labels.end())
      knn_labels.push_back(idx->clips[e.clip].label);
  ASSERT_EQ(f.ranking.size(), knn_labels.size());
  for (std::size_t i = 0; i < knn_labels.size(); ++i) EXPECT_EQ(idx->clips[f.ranking[i].clip].label, knn_labels[i]);
}

// ---- found while fuzzing the index reader (docs/RELIABILITY.md, "Fuzzing") -------------------------
// Files whose checksum is right but whose content is wrong: each must be refused with a message
// naming the file and what is wrong, never walked (a loop, an endless recursion, a read outside).

namespace {
std::string refusal(const MotionIndex& bad) {
  auto r = index_deserialize(index_serialize(bad), "crafted.idx");
  if (r) return "accepted";
  EXPECT_EQ(r.error().message.rfind("crafted.idx: inconsistent index: ", 0), 0u) << r.error().message;
  return r.error().message;
}
std::size_t first_split(const MotionIndex& idx) {
  for (std::size_t i = 0; i < idx.forest.nodes.size(); ++i)
    if (idx.forest.nodes[i].feature >= 0) return i;
  ADD_FAILURE() << "no split node";
  return 0;
}
}  // namespace

TEST(MotionIndexFuzz, ForestNodePointingBackIsRefused) {
  MotionIndex bad = small_index();
  const std::size_t s = first_split(bad);
  bad.forest.nodes[s].first = std::uint32_t(s);  // its own child: the walk never ended
  EXPECT_NE(refusal(bad).find("forest node " + std::to_string(s) + " has children"), std::string::npos);
}

TEST(MotionIndexFuzz, ForestNodeReachedTwiceIsRefused) {
  // two splits sharing children: the both-children walk doubles per level (exponential time)
  MotionIndex bad = small_index();
  const std::size_t root = bad.forest.roots[0];
  ASSERT_GE(bad.forest.nodes[root].feature, 0);
  const std::uint32_t left = bad.forest.nodes[root].first;
  bad.forest.roots[1] = left;  // a second tree starting inside the first
  EXPECT_NE(refusal(bad).find("is reached twice"), std::string::npos);
}

TEST(MotionIndexFuzz, NonFiniteThresholdIsRefused) {
  MotionIndex bad = small_index();
  const std::size_t s = first_split(bad);
  bad.forest.nodes[s].threshold = std::numeric_limits<float>::quiet_NaN();
  EXPECT_NE(refusal(bad).find("forest node " + std::to_string(s) + " has a non-finite threshold"), std::string::npos);
}

TEST(MotionIndexFuzz, LeavesHoldingMoreThanTheirSamplesAreRefused) {
  MotionIndex bad = small_index();
  for (auto& n : bad.forest.nodes)
    if (n.feature < 0) n.first = 0, n.count = std::uint32_t(bad.forest.leaf_samples.size());  // every leaf: all samples
  EXPECT_NE(refusal(bad).find("the forest's leaves hold"), std::string::npos);
}

// found by a hostile-input sweep (2026-12-25): files with a valid checksum whose values were
// nonsense answered with every score 0, no result or the wrong clip
TEST(MotionIndexFuzz, NonsenseValuesUnderAValidChecksumAreRefused) {
  struct Case {
    std::function<void(MotionIndex&)> spoil;
    std::string says;
  };
  const std::vector<Case> cases = {
      {[](MotionIndex& m) { m.samples(3, 2) = std::numeric_limits<float>::quiet_NaN(); }, "a sample's feature is not finite"},
      {[](MotionIndex& m) {
         for (auto& n : m.forest.nodes)
           if (n.feature < 0) {
             n.count = 0;
             break;
           }
       },
       "holds no sample"},
      {[](MotionIndex& m) { m.settings.fps = 1e-300; }, "fps 1e-300 is below 1"},
      {[](MotionIndex& m) { m.settings.part_confidence[2] = std::numeric_limits<float>::quiet_NaN(); },
       "the left_arm part's confidence nan is not in [0, 1]"},
      {[](MotionIndex& m) { m.settings.time_confidence = {{1.0, 0.5, 0.0f}}; }, "time confidence 1-0.5=0 is not a finite span"},
      {[](MotionIndex& m) { m.sample_kind[0] = 200; }, "a sample is of unknown kind 200"},
      {[](MotionIndex& m) { m.clips[3].name = m.clips[1].name; }, "the name '" + small_index().clips[1].name + "' is another clip's"},
  };
  for (const auto& c : cases) {
    MotionIndex bad = small_index();
    c.spoil(bad);
    EXPECT_NE(refusal(bad).find(c.says), std::string::npos) << c.says << ": " << refusal(bad);
  }
}

TEST(MotionIndexFuzz, WindowLongerThanTheCaptureOrItsClipIsRefused) {
  MotionIndex bad = small_index();
  bad.windows[0].length_s = 1e30f;
  EXPECT_NE(refusal(bad).find("window 0 ("), std::string::npos);
}

TEST(MotionIndexFuzz, NamesThatAreNotPrintableUtf8AreRefused) {
  {
    MotionIndex bad = small_index();
    bad.clips[3].label = "walk\xff";
    EXPECT_NE(refusal(bad).find("clip 3: name, label or subject is empty or not printable UTF-8"), std::string::npos);
  }
  {
    MotionIndex bad = small_index();
    bad.clips[2].path = std::string("clips/a\0b.bvh", 13);
    EXPECT_NE(refusal(bad).find("clip 2: path holds a NUL byte"), std::string::npos);
  }
  EXPECT_TRUE(index_deserialize(index_serialize(small_index()), "good.idx"));
}

namespace {
// A grossly wrong sensor, for the sensed-copy tests: arms and legs exchanged (each hand where its
// foot is, each elbow at its knee, each shoulder at its hip, and back).
anim::BodyStream limbs_exchanged(anim::BodyStream s) {
  using J = anim::BodyJoint;
  const std::pair<J, J> pairs[] = {{J::left_hand, J::left_foot},   {J::right_hand, J::right_foot}, {J::left_elbow, J::left_knee},
                                   {J::right_elbow, J::right_knee}, {J::left_shoulder, J::left_hip}, {J::right_shoulder, J::right_hip}};
  for (auto& f : s.frames)
    for (auto [a, b] : pairs) {
      std::swap(f.positions[std::size_t(a)], f.positions[std::size_t(b)]);
      std::swap(f.confidence[std::size_t(a)], f.confidence[std::size_t(b)]);
    }
  return s;
}
}  // namespace

// Sensed copies (ClipSource::sensed, what `bodytrack copies` makes: the clips as the depth
// tracker followed them) are trained on as the sensor's own copies of the same windows. Through a
// sensor that exchanges arms and legs, performer 3's moves are found only by an index that was
// given the database clips through that sensor too.
TEST(MotionIndex, SensedCopiesTeachTheForestWhatASensorMakesOfEachClip) {
  auto sources = load_clip_sources({library() / "clips"}, {}).value();
  std::vector<ClipSource> train;
  std::vector<anim::BodyStream> queries;
  std::vector<std::string> labels;
  for (auto& s : sources) {
    if (s.subject == "1" || s.subject == "2") {
      train.push_back(s);
    } else if (s.subject == "3") {
      queries.push_back(limbs_exchanged(clean_stream(std::filesystem::path(s.path).filename().string())));
      labels.push_back(s.label);
    }
  }
  ASSERT_EQ(train.size(), 20u);
  ASSERT_EQ(queries.size(), 10u);
  IndexSettings st;
  st.forest.trees = 32;
  st.sensor_copies = 0;
  auto plain = index_build(train, st).value();
  std::size_t copy_frames = 0;
  for (auto& s : train) {
    auto clip = anim::clip_resample(s.clip, 30.0);
    s.sensed.push_back(limbs_exchanged(anim::clip_to_body_stream(clip, anim::body_map_auto(clip.skeleton).value())));
    copy_frames += s.sensed.back().frames.size();
  }
  ASSERT_GT(copy_frames, 0u);
  auto taught = index_build(train, st).value();
  // every window gained one sample, of the sensor kind
  ASSERT_EQ(taught.windows.size(), plain.windows.size());
  EXPECT_EQ(taught.samples.rows(), plain.samples.rows() + plain.windows.size());
  EXPECT_EQ(std::count(taught.sample_kind.begin(), taught.sample_kind.end(), std::uint8_t(SampleKind::sensor)), std::ptrdiff_t(plain.windows.size()));
  int found_plain = 0, found_taught = 0;
  for (std::size_t q = 0; q < queries.size(); ++q) {
    auto a = index_query(plain, queries[q].frames, -1, {}).value();
    auto b = index_query(taught, queries[q].frames, -1, {}).value();
    found_plain += plain.clips[a.ranking[0].clip].label == labels[q];
    found_taught += taught.clips[b.ranking[0].clip].label == labels[q];
  }
  EXPECT_GE(found_taught, 8) << "with the copies";
  EXPECT_LE(found_plain, found_taught - 3) << "without: " << found_plain << ", with: " << found_taught;

  // a copy with times out of order is refused, naming the clip and the copy
  auto bad = train;
  bad[3].sensed.front().frames[5].time_s = -1.0;
  auto refused = index_build(bad, st);
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.error().message.find(bad[3].path + ": sensed copy 1: frame 5: time goes backwards"), std::string::npos)
      << refused.error().message;
  // and so is one that runs past its clip (a copy of another clip, or of another version of it)
  auto longer = train;
  auto& frames = longer[4].sensed.front().frames;
  frames.push_back(frames.back());
  frames.back().time_s += 1.0;
  longer[4].sensed.front().set_meta("file", "copies/long.csv");
  refused = index_build(longer, st);
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.error().message.find(longer[4].path + ": sensed copy 1 (copies/long.csv): frame " + std::to_string(frames.size() - 1)),
            std::string::npos)
      << refused.error().message;
  EXPECT_NE(refused.error().message.find("lies outside the clip"), std::string::npos) << refused.error().message;
}

// The copies' folder: each file names its clip in its comments, and is attached by the clip file's
// folder and name and the clip's name (so a data folder may move); copies of other clips are
// counted, a file that names no clip is an error naming it.
TEST(MotionIndex, SensedCopiesAreFoundByTheClipTheyName) {
  auto sources = load_clip_sources({library() / "clips"}, {}).value();
  const auto dir = test::temp_dir();
  auto copy_of = [&](const std::string& clip_path, const std::string& animation) {
    anim::BodyStream s = clean_stream("p1_walk.bvh");
    s.frames.resize(10);
    s.set_meta("clip", clip_path);
    s.set_meta("animation", animation);
    return assets::body_stream_write(s);
  };
  const auto& walk = *std::find_if(sources.begin(), sources.end(), [](const ClipSource& s) {
    return std::filesystem::path(s.path).filename() == "p1_walk.bvh";
  });
  // the same clip named from another place the data folder once was
  ASSERT_TRUE(core::write_file_atomic(dir / "a.csv", copy_of("/elsewhere/clips/p1_walk.bvh", walk.clip.name.empty() ? "p1_walk" : walk.clip.name)));
  ASSERT_TRUE(core::write_file_atomic(dir / "b.csv", copy_of("/elsewhere/other/p1_walk.bvh", "p1_walk")));  // another folder
  ASSERT_TRUE(core::write_file_atomic(dir / "c.csv", copy_of("/elsewhere/clips/p1_walk.bvh", "p1_run")));   // another clip
  ASSERT_TRUE(core::write_file_atomic(dir / "notes.txt", std::string("not a copy")));
  auto got = sensed_copies_attach(sources, dir).value();
  EXPECT_EQ(got.files, 3u);
  EXPECT_EQ(got.attached, 1u);
  EXPECT_EQ(got.unmatched, 2u);
  EXPECT_EQ(got.clips, 1u);
  for (const auto& s : sources) EXPECT_EQ(s.sensed.size(), &s == &walk ? 1u : 0u) << s.path;
  EXPECT_EQ(walk.sensed.front().frames.size(), 10u);

  anim::BodyStream unnamed = clean_stream("p1_walk.bvh");
  unnamed.frames.resize(3);
  ASSERT_TRUE(core::write_file_atomic(dir / "d.csv", assets::body_stream_write(unnamed)));
  auto refused = sensed_copies_attach(sources, dir);
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.error().message.find((dir / "d.csv").string() + ": a sensed copy names its clip"), std::string::npos)
      << refused.error().message;
  EXPECT_FALSE(sensed_copies_attach(sources, dir / "missing"));
  std::filesystem::remove(dir / "d.csv");

  // the clips named as a user may name them: "clips/." and a bare file name from inside the folder
  // resolve to the same folder and file as the copy's resolved path
  auto dotted = load_clip_sources({library() / "clips" / "."}, {}).value();
  auto got_dotted = sensed_copies_attach(dotted, dir).value();
  EXPECT_EQ(got_dotted.attached, 1u);
  // one file named twice is loaded once; two sources a copy could not tell apart (one file held
  // twice, as a caller may build the list itself) are an error naming both
  auto twice = load_clip_sources({library() / "clips" / "p1_walk.bvh", library() / "clips" / "." / "p1_walk.bvh"}, {}).value();
  ASSERT_EQ(twice.size(), 1u);
  twice.push_back(twice.front());
  auto ambiguous = sensed_copies_attach(twice, dir);
  ASSERT_FALSE(ambiguous);
  EXPECT_NE(ambiguous.error().message.find("a sensed copy cannot tell them apart"), std::string::npos) << ambiguous.error().message;

  // a copy that records the clip file's bytes is attached while they are the same, refused once
  // the file changed (a walk's copy must not train what is now another clip)
  const auto versions = test::temp_dir() / "versions";
  std::filesystem::create_directories(versions / "clips");
  const auto walk_file = versions / "clips" / "p1_walk.bvh";
  std::filesystem::copy_file(library() / "clips" / "p1_walk.bvh", walk_file);
  auto recorded = [&](const std::string& hash) {
    anim::BodyStream c = clean_stream("p1_walk.bvh");
    c.frames.resize(10);
    c.set_meta("clip", walk_file.string());
    c.set_meta("animation", "p1_walk");
    c.set_meta("clip_fnv1a64", hash);
    return assets::body_stream_write(c);
  };
  const auto copies = versions / "copies";
  std::filesystem::create_directories(copies);
  const std::string hash = fmt::format("{:016x}", core::fnv1a64(core::read_file(walk_file).value()));
  ASSERT_TRUE(core::write_file_atomic(copies / "walk.csv", recorded(hash)));
  auto same = load_clip_sources({walk_file}, {}).value();
  EXPECT_EQ(sensed_copies_attach(same, copies).value().attached, 1u);
  std::filesystem::copy_file(library() / "clips" / "p2_kick.bvh", walk_file, std::filesystem::copy_options::overwrite_existing);
  auto changed = load_clip_sources({walk_file}, {}).value();
  auto stale = sensed_copies_attach(changed, copies);
  ASSERT_FALSE(stale);
  EXPECT_NE(stale.error().message.find("a copy of another version of " + walk_file.string()), std::string::npos) << stale.error().message;
}
