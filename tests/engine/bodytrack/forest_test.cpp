// The body-part forest and the tracker's steps on synthetic depth built here: a figure of known
// parts, a room with a floor, a wall and a person-sized column; the forest file's validation;
// the sensor artefacts' quantisation against the disparity formula.

#include <engine/bodytrack/tracker.hpp>
#include <engine/core/fs.hpp>
#include <engine/core/text.hpp>

#include <test_support.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <cstring>
#include <random>
#include <set>

using namespace engine;
using namespace engine::bodytrack;

namespace {

// A "figure" of two stacked boxes facing the sensor at depth z: the upper one is part 0, the
// lower one part 1, each 0.4 m wide and 0.5 m tall, its centre at (x, 0) metres.
PartImage figure(float x_m, float z_m) {
  PartImage im;
  im.depth.intrinsics = DepthIntrinsics::kinect_v1(160, 120);
  const auto& k = im.depth.intrinsics;
  im.depth.mm.assign(std::size_t(k.width) * std::size_t(k.height), 0);
  im.labels.assign(im.depth.mm.size(), kNoPart);
  for (int y = 0; y < k.height; ++y)
    for (int u = 0; u < k.width; ++u) {
      glm::vec3 ray = depth_to_camera(k, float(u), float(y), z_m * 1000.0f);
      if (std::abs(ray.x - x_m) > 0.2f || std::abs(ray.y) > 0.5f) continue;
      std::size_t i = std::size_t(y) * std::size_t(k.width) + std::size_t(u);
      im.depth.mm[i] = std::uint16_t(z_m * 1000.0f);
      im.labels[i] = ray.y > 0.0f ? 0 : 1;
    }
  return im;
}

std::vector<PartImage> figures(int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> x(-0.4f, 0.4f), z(1.5f, 3.5f);
  std::vector<PartImage> out;
  for (int i = 0; i < n; ++i) out.push_back(figure(x(rng), z(rng)));
  return out;
}

ForestTrainOptions small_options() {
  ForestTrainOptions o;
  o.trees = 2;
  o.max_depth = 12;
  o.pixels_per_image = 200;
  o.candidate_features = 80;
  o.min_samples_leaf = 10;
  o.max_offset_m = 0.7f;  // every pixel of the 1 m figure can reach beyond its top or bottom
  return o;
}

double accuracy(const PartForest& f, const std::vector<PartImage>& images) {
  std::size_t right = 0, n = 0;
  std::array<float, kParts> p{};
  for (const auto& im : images)
    for (int y = 0; y < im.depth.height(); ++y)
      for (int x = 0; x < im.depth.width(); ++x) {
        auto label = im.labels[std::size_t(y) * std::size_t(im.depth.width()) + std::size_t(x)];
        if (label == kNoPart) continue;
        forest_classify(f, im.depth, x, y, p);
        right += std::size_t(std::max_element(p.begin(), p.end()) - p.begin()) == label ? 1 : 0;
        ++n;
      }
  return double(right) / double(n);
}

// Every n-th pixel of the image holding someone gets the same part probabilities from both forests.
void expect_same_answers(const PartForest& f, const PartForest& g, const PartImage& im, int step) {
  std::array<float, kParts> a{}, b{};
  for (int y = 0; y < im.depth.height(); y += step)
    for (int x = 0; x < im.depth.width(); x += step) {
      if (im.depth.at(x, y) == 0) continue;
      forest_classify(f, im.depth, x, y, a);
      forest_classify(g, im.depth, x, y, b);
      ASSERT_EQ(a, b) << "pixel " << x << ", " << y;
    }
}

}  // namespace

TEST(PartForest, LearnsThePartsOfAFigureAtAnyDistance) {
  auto train = figures(60, 1), test = figures(20, 2);
  auto forest = forest_train(train, small_options());
  ASSERT_TRUE(forest) << forest.error().to_string();
  // upper and lower halves differ only in what lies above and below: depth-difference probes see it
  EXPECT_GT(accuracy(*forest, test), 0.9);
}

TEST(PartForest, TrainingIsDeterministic) {
  auto train = figures(20, 3);
  auto a = forest_train(train, small_options()), b = forest_train(train, small_options());
  ASSERT_TRUE(a && b);
  const auto dir = test::temp_dir();
  ASSERT_TRUE(forest_save(dir / "a.forest", *a));
  ASSERT_TRUE(forest_save(dir / "b.forest", *b));
  EXPECT_EQ(*core::read_file(dir / "a.forest"), *core::read_file(dir / "b.forest"));
}

TEST(PartForest, SaveLoadKeepsEveryAnswer) {
  auto train = figures(20, 4);
  auto forest = forest_train(train, small_options());
  ASSERT_TRUE(forest);
  forest->joint_offset_m[3] = glm::vec3(0.01f, -0.02f, 0.042f);
  forest->full_mass[5] = 0.0123f;
  forest->provenance = "test";
  const auto path = test::temp_dir() / "f.forest";
  ASSERT_TRUE(forest_save(path, *forest));
  auto loaded = forest_load(path);
  ASSERT_TRUE(loaded) << loaded.error().to_string();
  EXPECT_EQ(loaded->joint_offset_m[3], glm::vec3(0.01f, -0.02f, 0.042f));
  EXPECT_EQ(loaded->full_mass[5], 0.0123f);
  EXPECT_EQ(loaded->provenance, "test");
  expect_same_answers(*forest, *loaded, train.front(), 3);
}

// Files of format version 1 (before the offset votes: no vote table after each tree's leaves)
// are still read, as forests without votes.
TEST(PartForest, VersionOneFilesWithoutVotesAreStillRead) {
  auto train = figures(10, 6);
  auto forest = forest_train(train, small_options());
  ASSERT_TRUE(forest);
  const auto dir = test::temp_dir();
  ASSERT_TRUE(forest_save(dir / "v2.forest", *forest));
  std::string v2 = *core::read_file(dir / "v2.forest");
  std::string v1 = v2.substr(0, v2.size() - 8);
  const std::uint32_t one = 1;
  std::memcpy(v1.data() + 8, &one, 4);
  std::size_t at = 8 + 4 * 3;  // magic, version, parts, trees
  for (const auto& t : forest->trees) {
    at += 8 + t.nodes.size() * sizeof(PartNode) + t.leaves.size() * kParts;
    std::uint32_t votes = 1;
    std::memcpy(&votes, v1.data() + at, 4);
    ASSERT_EQ(votes, 0u) << "a forest without votes writes a zero vote count";
    v1.erase(at, 4);
  }
  const std::uint64_t sum = core::fnv1a64(v1);
  v1.append(reinterpret_cast<const char*>(&sum), 8);
  ASSERT_TRUE(core::write_file_atomic(dir / "v1.forest", v1));
  auto loaded = forest_load(dir / "v1.forest");
  ASSERT_TRUE(loaded) << loaded.error().to_string();
  expect_same_answers(*forest, *loaded, train[0], 4);
  for (const auto& t : loaded->trees) EXPECT_TRUE(t.vote_first.empty() && t.votes.empty());
}

TEST(PartForest, LoadRefusesDamagedFilesNamingThem) {
  auto train = figures(10, 5);
  auto forest = forest_train(train, small_options());
  ASSERT_TRUE(forest);
  const auto dir = test::temp_dir();
  ASSERT_TRUE(forest_save(dir / "good.forest", *forest));
  const std::string good = *core::read_file(dir / "good.forest");

  auto expect_error = [&](const std::string& bytes, const std::string& name, const std::string& says) {
    ASSERT_TRUE(core::write_file_atomic(dir / name, bytes));
    auto r = forest_load(dir / name);
    ASSERT_FALSE(r) << name;
    EXPECT_NE(r.error().message.find(name), std::string::npos) << r.error().message;
    EXPECT_NE(r.error().message.find(says), std::string::npos) << r.error().message;
  };
  std::string flipped = good;
  flipped[flipped.size() / 2] ^= 0x40;
  expect_error(flipped, "flipped.forest", "checksum");
  expect_error(good.substr(0, good.size() - 100), "short.forest", "checksum");
  expect_error("not a forest at all, just text", "text.forest", "magic");
  // right checksum, wrong content: the root's child points back at the root
  std::string loop = good.substr(0, good.size() - 8);
  const std::size_t root = 8 + 4 * 3 + 4 * 2;  // magic, version, parts, trees, then nodes and leaves of tree 0
  std::int32_t back = 0;
  std::memcpy(loop.data() + root + offsetof(PartNode, left), &back, 4);
  std::uint64_t sum = core::fnv1a64(loop);
  loop.append(reinterpret_cast<const char*>(&sum), 8);
  expect_error(loop, "loop.forest", "out of range");
}

// Offset votes (Girshick et al. 2011): the figure's two joints lie 10 cm behind its surface,
// the upper one 8 cm left of its box's middle, where no pixel of either part is. After the votes
// are calibrated on figures at other places and distances, every pixel votes for the joints near
// it and the joints of new figures are found where they are; the saved file keeps every vote.
TEST(PartForest, OffsetVotesFindJointsThatNoPixelLiesOn) {
  auto truth_of = [](float x_m, float z_m) {
    std::array<glm::vec3, kParts> j{};
    for (auto& v : j) v = glm::vec3(0.0f, 5.0f, 0.0f);  // parts the figure lacks: far from every pixel
    j[0] = body_from_image(glm::vec3(x_m - 0.08f, 0.25f, z_m + 0.10f));
    j[1] = body_from_image(glm::vec3(x_m, -0.25f, z_m + 0.10f));
    return j;
  };
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<float> ux(-0.4f, 0.4f), uz(1.5f, 3.5f);
  std::vector<PartImage> train;
  std::vector<std::array<glm::vec3, kParts>> joints;
  for (int i = 0; i < 60; ++i) {
    const float x = ux(rng), z = uz(rng);
    train.push_back(figure(x, z));
    joints.push_back(truth_of(x, z));
  }
  auto forest = forest_train(train, small_options());
  ASSERT_TRUE(forest);
  ASSERT_TRUE(tracker_calibrate_votes(*forest, train, joints));
  std::size_t votes = 0;
  for (const auto& t : forest->trees) {
    ASSERT_EQ(t.vote_first.size(), t.leaves.size() + 1);
    votes += t.votes.size();
    for (const auto& v : t.votes) EXPECT_LT(v.joint, 2) << "a vote for a joint no pixel is near";
  }
  EXPECT_GT(votes, 0u);
  TrackerOptions with, without;
  without.offset_votes = false;
  double err_with = 0, err_without = 0;
  for (int i = 0; i < 10; ++i) {
    const float x = ux(rng), z = uz(rng);
    const PartImage im = figure(x, z);
    const auto truth = truth_of(x, z);
    auto pw = part_proposals(*forest, im.depth, with), po = part_proposals(*forest, im.depth, without);
    for (int c = 0; c < 2; ++c) {
      const glm::vec3 t = image_from_body(truth[std::size_t(c)]);
      const float ew = glm::length(pw.mode[std::size_t(c)] + forest->joint_offset_m[std::size_t(c)] - t);
      EXPECT_LT(ew, 0.04f) << "figure " << i << " joint " << c;
      err_with += ew;
      err_without += glm::length(po.mode[std::size_t(c)] + forest->joint_offset_m[std::size_t(c)] - t);
    }
  }
  // without votes the joint is the part's surface mode (joint_offset_m is not calibrated here: 0)
  EXPECT_LT(err_with, 0.5 * err_without);
  // with the offsets calibrated as well (a voted joint is held as its mode less the part's offset,
  // and the offset is added back): the joints are still found where they are
  {
    PartForest calibrated = *forest;
    ASSERT_TRUE(tracker_calibrate(calibrated, train, joints));
    EXPECT_GT(glm::length(calibrated.joint_offset_m[0]), 0.05f) << "the upper joint lies 13 cm from its surface";
    for (int i = 0; i < 5; ++i) {
      const float x = ux(rng), z = uz(rng);
      const PartImage im = figure(x, z);
      const auto truth = truth_of(x, z);
      auto pp = part_proposals(calibrated, im.depth, with);
      for (int c = 0; c < 2; ++c)
        EXPECT_LT(glm::length(pp.mode[std::size_t(c)] + calibrated.joint_offset_m[std::size_t(c)] - image_from_body(truth[std::size_t(c)])),
                  0.04f)
            << "calibrated, figure " << i << " joint " << c;
    }
  }
  const auto path = test::temp_dir() / "votes.forest";
  ASSERT_TRUE(forest_save(path, *forest));
  auto loaded = forest_load(path);
  ASSERT_TRUE(loaded) << loaded.error().to_string();
  for (std::size_t t = 0; t < forest->trees.size(); ++t) {
    EXPECT_EQ(loaded->trees[t].vote_first, forest->trees[t].vote_first);
    ASSERT_EQ(loaded->trees[t].votes.size(), forest->trees[t].votes.size());
    for (std::size_t v = 0; v < forest->trees[t].votes.size(); ++v) {
      EXPECT_EQ(loaded->trees[t].votes[v].joint, forest->trees[t].votes[v].joint);
      EXPECT_EQ(loaded->trees[t].votes[v].weight, forest->trees[t].votes[v].weight);
      EXPECT_EQ(loaded->trees[t].votes[v].offset_mm, forest->trees[t].votes[v].offset_mm);
    }
  }
  // a file may hold votes for some trees only: those vote, the others only classify
  {
    PartForest some = *forest;
    some.trees[1].vote_first.clear();
    some.trees[1].votes.clear();
    const auto sp = test::temp_dir() / "some.forest";
    ASSERT_TRUE(forest_save(sp, some));
    auto back = forest_load(sp);
    ASSERT_TRUE(back) << back.error().to_string();
    EXPECT_TRUE(back->trees[1].votes.empty());
    const PartImage im = figure(0.1f, 2.5f);
    const auto truth = truth_of(0.1f, 2.5f);
    auto pp = part_proposals(*back, im.depth, with);  // (under ASan: no read past a tree's empty table)
    for (int c = 0; c < 2; ++c) {
      const float e = glm::length(pp.mode[std::size_t(c)] + back->joint_offset_m[std::size_t(c)] - image_from_body(truth[std::size_t(c)]));
      EXPECT_TRUE(std::isfinite(e));
      EXPECT_LT(e, 0.15f) << "joint " << c;  // one tree's votes, or its part's surface mode
    }
  }
  // a vote table whose content is wrong under a right checksum is refused, naming the file
  auto damaged = [&](auto&& edit, const std::string& name, const std::string& says) {
    PartForest f = *forest;
    edit(f);
    const auto p = test::temp_dir() / name;
    ASSERT_TRUE(forest_save(p, f));
    auto r = forest_load(p);
    ASSERT_FALSE(r) << name;
    EXPECT_NE(r.error().message.find(name), std::string::npos) << r.error().message;
    EXPECT_NE(r.error().message.find(says), std::string::npos) << r.error().message;
  };
  damaged([](PartForest& f) { f.trees[0].votes.back().joint = kParts; }, "joint.forest", "joint 15");
  damaged([](PartForest& f) { f.trees[0].votes.back().weight = 0; }, "weight.forest", "weight 0");
  damaged([](PartForest& f) { std::swap(f.trees[0].vote_first[1], f.trees[0].vote_first[f.trees[0].vote_first.size() - 2]); },
          "order.forest", "tree 0 leaf ");
  damaged(
      [](PartForest& f) {
        auto& t = f.trees[0];
        for (std::size_t l = 0; l + 1 < t.vote_first.size(); ++l)
          if (t.vote_first[l + 1] - t.vote_first[l] >= 2) {
            t.votes[t.vote_first[l] + 1].joint = t.votes[t.vote_first[l]].joint;  // two votes for one joint
            return;
          }
        FAIL() << "no leaf with two votes";
      },
      "twice.forest", "votes for joints");
  // a vote index that does not match its votes is not written at all
  PartForest bad = *forest;
  bad.trees[0].vote_first.pop_back();
  EXPECT_FALSE(forest_save(test::temp_dir() / "bad.forest", bad));
  EXPECT_FALSE(std::filesystem::exists(test::temp_dir() / "bad.forest"));
}

TEST(PersonSegment, KeepsThePersonDropsFloorWallAndSmallThings) {
  // a sensor 1 m above a level floor, a wall 4 m away, a 1.7 m column (0.45 m wide, 0.3 m deep)
  // standing on the floor 2.5 m away, and a 0.25 m box on the floor 1.6 m away (too small)
  DepthFrame f;
  f.intrinsics = DepthIntrinsics::kinect_v1(320, 240);
  const auto& k = f.intrinsics;
  f.mm.assign(std::size_t(k.width) * std::size_t(k.height), 0);
  std::vector<std::uint8_t> truth(f.mm.size(), 0);  // 1: person
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u) {
      glm::vec3 dir = depth_to_camera(k, float(u), float(v), 1000.0f);  // the ray at z = 1 m
      float z = 4.0f;                                                    // the wall
      if (dir.y < 0.0f) z = std::min(z, 1.0f / -dir.y);                  // the floor at y = -1
      int what = 0;
      float zp = 2.5f;  // the column's front face
      glm::vec3 p = dir * zp;
      if (std::abs(p.x) < 0.225f && p.y > -1.0f && p.y < 0.7f && zp < z) z = zp, what = 1;
      float zb = 1.6f;
      glm::vec3 b = dir * zb;
      if (std::abs(b.x - 0.6f) < 0.125f && b.y > -1.0f && b.y < -0.75f && zb < z) z = zb, what = 2;
      std::size_t i = std::size_t(v) * std::size_t(k.width) + std::size_t(u);
      f.mm[i] = std::uint16_t(z * 1000.0f);
      truth[i] = std::uint8_t(what);
    }
  auto person = person_segment(f);
  ASSERT_TRUE(person.has_value());
  std::size_t kept = 0, people = 0, wrong = 0;
  for (std::size_t i = 0; i < f.mm.size(); ++i) {
    people += truth[i] == 1 ? 1 : 0;
    if (person->mm[i] == 0) continue;
    if (truth[i] == 1) ++kept;
    else ++wrong;
  }
  ASSERT_GT(people, 1000u);
  // the column's lowest 4 cm are on the floor's band and go with it
  EXPECT_GT(double(kept) / double(people), 0.95);
  EXPECT_EQ(wrong, 0u);

  // the same room with nobody in it
  for (std::size_t i = 0; i < f.mm.size(); ++i)
    if (truth[i] == 1) {
      glm::vec3 dir = depth_to_camera(k, float(i % std::size_t(k.width)), float(i / std::size_t(k.width)), 1000.0f);
      f.mm[i] = std::uint16_t(std::min(4.0f, dir.y < 0.0f ? 1.0f / -dir.y : 4.0f) * 1000.0f);
    }
  EXPECT_FALSE(person_segment(f).has_value());
}

TEST(PersonSegment, LegsCutOffByLostPixelsStayWithTheBody) {
  // no floor in view; an upper body (0.4 m wide, 0 to 0.8 m in camera y) 2.5 m away, legs
  // (0.46 m wide, -0.9 to -0.02 m: more pixels than the upper body, as legs seen from the side in a
  // stride can be) 2.55 m away, and between them a band of lost pixels (2 cm, 2 pixels), so they
  // are two regions.
  // The legs' middle lies half a metre below the upper body, but they reach it and join. A
  // person-sized box 1.5 m to the side does not.
  DepthFrame f;
  f.intrinsics = DepthIntrinsics::kinect_v1(320, 240);
  const auto& k = f.intrinsics;
  f.mm.assign(std::size_t(k.width) * std::size_t(k.height), 0);
  std::vector<std::uint8_t> truth(f.mm.size(), 0);  // 1: the person, 2: the other box
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u) {
      const glm::vec3 dir = depth_to_camera(k, float(u), float(v), 1000.0f);
      const std::size_t i = std::size_t(v) * std::size_t(k.width) + std::size_t(u);
      auto at = [&](float z) { return dir * z; };
      if (glm::vec3 p = at(2.5f); std::abs(p.x) < 0.2f && p.y > 0.0f && p.y < 0.8f) f.mm[i] = 2500, truth[i] = 1;
      else if (glm::vec3 q = at(2.55f); std::abs(q.x) < 0.23f && q.y > -0.9f && q.y < -0.02f) f.mm[i] = 2550, truth[i] = 1;
      else if (glm::vec3 r = at(2.6f); std::abs(r.x - 1.7f) < 0.2f && r.y > -0.9f && r.y < 0.7f) f.mm[i] = 2600, truth[i] = 2;
    }
  auto person = person_segment(f);
  ASSERT_TRUE(person.has_value());
  std::size_t body = 0, kept = 0, legs = 0, legs_kept = 0, other = 0;
  for (std::size_t i = 0; i < f.mm.size(); ++i) {
    const bool is_leg = truth[i] == 1 && f.mm[i] == 2550;
    body += truth[i] == 1, legs += is_leg;
    if (person->mm[i] == 0) continue;
    kept += truth[i] == 1, legs_kept += is_leg, other += truth[i] == 2;
  }
  ASSERT_GT(legs, 500u);
  EXPECT_EQ(legs_kept, legs);
  EXPECT_EQ(kept, body);
  EXPECT_EQ(other, 0u);
}

// A frame of boxes facing the sensor (no floor in view): each box its depth, x centre, half
// width and y range in camera metres; 1-based box index per pixel in `truth`.
struct Box {
  float z, x, half_w, y0, y1;
};
DepthFrame boxes_frame(const std::vector<Box>& boxes, std::vector<std::uint8_t>& truth) {
  DepthFrame f;
  f.intrinsics = DepthIntrinsics::kinect_v1(320, 240);
  const auto& k = f.intrinsics;
  f.mm.assign(std::size_t(k.width) * std::size_t(k.height), 0);
  truth.assign(f.mm.size(), 0);
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u) {
      const glm::vec3 dir = depth_to_camera(k, float(u), float(v), 1000.0f);
      const std::size_t i = std::size_t(v) * std::size_t(k.width) + std::size_t(u);
      for (std::size_t b = 0; b < boxes.size(); ++b) {
        const glm::vec3 p = dir * boxes[b].z;
        if (std::abs(p.x - boxes[b].x) < boxes[b].half_w && p.y > boxes[b].y0 && p.y < boxes[b].y1 &&
            (f.mm[i] == 0 || boxes[b].z * 1000.0f < float(f.mm[i]))) {
          f.mm[i] = std::uint16_t(boxes[b].z * 1000.0f);
          truth[i] = std::uint8_t(b + 1);
        }
      }
    }
  return f;
}

TEST(PersonSegment, ASmallPersonCutInTwoByADepthJumpIsOnePerson) {
  // a child 1.1 m tall, 2.8 m away: the upper body (0.55 m) 12 cm in front of the legs (0.55 m),
  // a depth jump that parts them, so neither half alone is 0.6 m tall
  std::vector<std::uint8_t> truth;
  DepthFrame f = boxes_frame({{2.80f, 0.0f, 0.17f, 0.0f, 0.55f}, {2.92f, 0.0f, 0.15f, -0.55f, 0.0f}}, truth);
  auto person = person_segment(f);
  ASSERT_TRUE(person.has_value());
  std::size_t body = 0, kept = 0;
  for (std::size_t i = 0; i < f.mm.size(); ++i) body += truth[i] != 0, kept += truth[i] != 0 && person->mm[i] != 0;
  ASSERT_GT(body, 1000u);
  EXPECT_EQ(kept, body);
  // one half alone is not a person, nor is a 0.4 m box
  EXPECT_FALSE(person_segment(boxes_frame({{2.80f, 0.0f, 0.17f, 0.0f, 0.55f}}, truth)).has_value());
  EXPECT_FALSE(person_segment(boxes_frame({{2.0f, 0.5f, 0.2f, -0.5f, -0.1f}}, truth)).has_value());
}

TEST(PersonSegment, ACrouchingPersonIsKeptWhereTheLastFrameHadThem) {
  // crouched: 0.45 m tall and 0.4 m wide, 2.5 m away, one region
  std::vector<std::uint8_t> truth;
  const DepthFrame f = boxes_frame({{2.5f, 0.0f, 0.2f, -0.9f, -0.45f}}, truth);
  EXPECT_FALSE(person_segment(f).has_value());  // nobody was followed: not a person's size
  const glm::vec3 torso_before(0.0f, -0.3f, 2.55f);  // the last frame's torso, still standing
  auto person = person_segment(f, {}, &torso_before);
  ASSERT_TRUE(person.has_value());
  std::size_t body = 0, kept = 0;
  for (std::size_t i = 0; i < f.mm.size(); ++i) body += truth[i] != 0, kept += truth[i] != 0 && person->mm[i] != 0;
  EXPECT_EQ(kept, body);
  // the same region 1.5 m to the side of where the person was is not them
  const glm::vec3 elsewhere(1.5f, -0.3f, 2.55f);
  EXPECT_FALSE(person_segment(f, {}, &elsewhere).has_value());
}

TEST(DepthArtifacts, QuantisationStepGrowsWithTheSquareOfDistance) {
  // a flat wall at z: the depth values that come out are the disparity steps d = round(8 f b / z)
  // mapped back, so neighbouring levels differ by about z^2 / (8 f b)
  DepthArtifacts a;
  a.noise_disparity = 1.0f;  // spread the values over several levels
  a.edge_drop = 0.0f;
  for (float z : {1.0f, 3.0f}) {
    DepthFrame f;
    f.intrinsics = DepthIntrinsics::kinect_v1(64, 48);
    f.mm.assign(64 * 48, std::uint16_t(z * 1000.0f));
    depth_sensor_artifacts(f, 7, a);
    std::set<std::uint16_t> levels;
    for (std::size_t i = 0; i < f.mm.size(); ++i) {
      int x = int(i % 64), y = int(i / 64);
      if (x == 0 || y == 0 || x == 63 || y == 47) continue;  // the image border counts as an edge
      if (f.mm[i] != 0) levels.insert(f.mm[i]);
    }
    ASSERT_GE(levels.size(), 3u);
    std::vector<int> v(levels.begin(), levels.end());
    const double expected_step_mm = (z * 1000.0) * (z * 1000.0) / (8.0 * 580.0 * 75.0);
    double step = double(v[v.size() / 2 + 1] - v[v.size() / 2]);
    EXPECT_NEAR(step, expected_step_mm, expected_step_mm * 0.15 + 1.0) << "z = " << z;
  }
}

// A person standing 3 m from the sensor, arms hanging (metres; only distances between modes
// count), one mode per part at its joint, with the bone lengths of a 1.7 m adult (torso-neck
// 0.25 m).
std::array<std::vector<PartMode>, kParts> standing_modes() {
  using J = anim::BodyJoint;
  std::array<glm::vec3, kParts> at{};
  at[std::size_t(J::torso)] = {0.0f, 0.0f, 3.0f};
  at[std::size_t(J::neck)] = {0.0f, 0.25f, 3.0f};
  at[std::size_t(J::head)] = {0.0f, 0.49f, 3.0f};
  at[std::size_t(J::left_shoulder)] = {-0.21f, 0.25f, 3.0f};
  at[std::size_t(J::right_shoulder)] = {0.21f, 0.25f, 3.0f};
  at[std::size_t(J::left_elbow)] = {-0.25f, -0.14f, 3.0f};   // arms hanging
  at[std::size_t(J::right_elbow)] = {0.25f, -0.14f, 3.0f};
  at[std::size_t(J::left_hand)] = {-0.27f, -0.50f, 3.0f};
  at[std::size_t(J::right_hand)] = {0.27f, -0.50f, 3.0f};
  at[std::size_t(J::left_hip)] = {-0.1f, -0.48f, 3.0f};
  at[std::size_t(J::right_hip)] = {0.1f, -0.48f, 3.0f};
  at[std::size_t(J::left_knee)] = {-0.11f, -0.97f, 3.0f};
  at[std::size_t(J::right_knee)] = {0.11f, -0.97f, 3.0f};
  at[std::size_t(J::left_foot)] = {-0.12f, -1.40f, 3.0f};
  at[std::size_t(J::right_foot)] = {0.12f, -1.40f, 3.0f};
  std::array<std::vector<PartMode>, kParts> modes;
  for (std::size_t j = 0; j < kParts; ++j) modes[j] = {{at[j], 1.0f}};
  return modes;
}

TEST(SkeletonModes, AHandModeOnTheOtherArmLosesToAWeakerOneOnItsOwnForearm) {
  using J = anim::BodyJoint;
  const std::array<glm::vec3, kParts> no_offset{};
  auto modes = standing_modes();
  // one mode per part: the only choice
  for (int k : choose_part_modes(modes, no_offset)) EXPECT_EQ(k, 0);
  // the left hand's densest mode lies on the right hand (left and right mixed up), a weaker one
  // (half its density) at the end of the left forearm
  auto& lh = modes[std::size_t(J::left_hand)];
  const glm::vec3 own = lh[0].p;
  lh = {{modes[std::size_t(J::right_hand)][0].p, 2.0f}, {own, 1.0f}};
  auto chosen = choose_part_modes(modes, no_offset);
  EXPECT_EQ(chosen[std::size_t(J::left_hand)], 1);
  EXPECT_EQ(chosen[std::size_t(J::right_hand)], 0);
  // a forearm 1.75x too long costs less than a mode a quarter as dense: the densest is kept
  lh[0].density = 4.0f;
  EXPECT_EQ(choose_part_modes(modes, no_offset)[std::size_t(J::left_hand)], 0);
  lh[0].density = 2.0f;
  // a kick: the right leg raised towards the sensor, and the left knee's densest mode on the
  // raised right knee; the left foot, still on the floor, is too far from it for a shank
  modes[std::size_t(J::right_knee)][0].p = {0.11f, -0.60f, 2.55f};
  modes[std::size_t(J::right_foot)][0].p = {0.12f, -0.95f, 2.30f};
  auto& lk = modes[std::size_t(J::left_knee)];
  const glm::vec3 knee = lk[0].p;
  lk = {{modes[std::size_t(J::right_knee)][0].p, 2.0f}, {knee, 1.0f}};
  chosen = choose_part_modes(modes, no_offset);
  EXPECT_EQ(chosen[std::size_t(J::left_knee)], 1);
  EXPECT_EQ(chosen[std::size_t(J::right_knee)], 0);
  // (standing with the legs together, both knees are a thigh from either hip and a shank above
  // either foot: lengths cannot tell them apart there, and the densest mode is kept)
  auto still = standing_modes();
  auto& sk = still[std::size_t(J::left_knee)];
  sk = {{still[std::size_t(J::right_knee)][0].p, 2.0f}, {sk[0].p, 1.0f}};
  EXPECT_EQ(choose_part_modes(still, no_offset)[std::size_t(J::left_knee)], 0);
  // a second mode only slightly off its joint (3 cm) does not beat a far denser one on it
  auto& head = modes[std::size_t(J::head)];
  head = {{head[0].p, 1.0f}, {head[0].p + glm::vec3(0.0f, 0.03f, 0.0f), 0.2f}};
  chosen = choose_part_modes(modes, no_offset);
  EXPECT_EQ(chosen[std::size_t(J::head)], 0);
}

TEST(SkeletonModes, WithoutATorsoOrNeckEveryPartKeepsItsDensestMode) {
  using J = anim::BodyJoint;
  auto modes = standing_modes();
  auto& lh = modes[std::size_t(J::left_hand)];
  lh = {{modes[std::size_t(J::right_hand)][0].p, 3.0f}, {lh[0].p, 1.0f}};
  modes[std::size_t(J::neck)].clear();
  for (int k : choose_part_modes(modes, {})) EXPECT_EQ(k, 0);
  // a torso-neck distance no person has (2 m): no scale to judge bones by
  modes = standing_modes();
  modes[std::size_t(J::left_hand)] = {{modes[std::size_t(J::right_hand)][0].p, 3.0f}, {modes[std::size_t(J::left_hand)][0].p, 1.0f}};
  modes[std::size_t(J::neck)][0].p.y = 2.0f;
  for (int k : choose_part_modes(modes, {})) EXPECT_EQ(k, 0);
}
