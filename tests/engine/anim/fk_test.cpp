#include <engine/anim/clip.hpp>
#include <engine/anim/euler.hpp>
#include <engine/anim/pose.hpp>

#include <gtest/gtest.h>

using namespace engine::anim;

namespace {
Skeleton chain() {
  SkeletonDesc d;
  d.names = {"root", "mid", "tip"};
  d.parents = {-1, 0, 1};
  d.offsets = {{0, 1, 0}, {1, 0, 0}, {0, 1, 0}};
  return Skeleton::create(d).value();
}
void expect_vec(glm::vec3 a, glm::vec3 b, float tol = 1e-5f) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(a.z, b.z, tol);
}
}  // namespace

TEST(Skeleton, RejectsBadHierarchy) {
  SkeletonDesc d;
  d.names = {"a", "b"};
  d.parents = {1, -1};  // parent after child
  d.offsets = {{0, 0, 0}, {0, 0, 0}};
  EXPECT_FALSE(Skeleton::create(d));
  d.parents = {-1, 0};
  d.names = {"a", "a"};
  EXPECT_FALSE(Skeleton::create(d));
  d.names = {"a", "b"};
  d.offsets[1] = glm::vec3(NAN, 0, 0);
  EXPECT_FALSE(Skeleton::create(d));
}

TEST(Fk, RestPoseIsSumOfOffsets) {
  auto s = chain();
  auto p = global_positions(s, Pose::rest(s));
  expect_vec(p[0], {0, 1, 0});
  expect_vec(p[1], {1, 1, 0});
  expect_vec(p[2], {1, 2, 0});
}

TEST(Fk, HandComputedRotations) {
  // root +90 deg about z: mid = (0,1,0) + Rz90 (1,0,0) = (0,2,0)
  // mid +90 deg about z more: tip = mid + Rz180 (0,1,0) = (0,1,0)
  auto s = chain();
  Pose p = Pose::rest(s);
  p.local_rotations[0] = glm::angleAxis(glm::radians(90.0f), glm::vec3(0, 0, 1));
  p.local_rotations[1] = glm::angleAxis(glm::radians(90.0f), glm::vec3(0, 0, 1));
  auto g = global_positions(s, p);
  expect_vec(g[1], {0, 2, 0});
  expect_vec(g[2], {0, 1, 0});
  // root translation moves everything
  p.local_positions[0] = {2, 1, 3};
  g = global_positions(s, p);
  expect_vec(g[2], {2, 1, 3});
}

TEST(Euler, ChannelOrderMatters) {
  // ZYX: R = Rz * Ry * Rx. x = 90 then z = 90 applied to +y: Rx90 y = z; Ry0; Rz90 z = z.
  glm::quat q = euler_to_quat({'Z', 'Y', 'X'}, {90, 0, 90});
  expect_vec(q * glm::vec3(0, 1, 0), {0, 0, 1});
  // XYZ with the same numbers: Rx90 * Rz90 y = Rx90 (-x) = -x
  glm::quat r = euler_to_quat({'X', 'Y', 'Z'}, {90, 0, 90});
  expect_vec(r * glm::vec3(0, 1, 0), {-1, 0, 0});
}

TEST(Euler, RoundTripEveryOrder) {
  const std::array<std::array<char, 3>, 6> orders = {{{'X', 'Y', 'Z'}, {'X', 'Z', 'Y'}, {'Y', 'X', 'Z'},
                                                     {'Y', 'Z', 'X'}, {'Z', 'X', 'Y'}, {'Z', 'Y', 'X'}}};
  for (const auto& o : orders) {
    glm::vec3 deg(31.0f, -47.0f, 112.0f);
    glm::quat q = euler_to_quat(o, deg);
    glm::vec3 back = quat_to_euler(o, q);
    glm::quat q2 = euler_to_quat(o, back);
    EXPECT_GT(std::abs(glm::dot(q, q2)), 1.0f - 1e-6f) << o[0] << o[1] << o[2];
    EXPECT_NEAR(back.x, deg.x, 1e-3f);
    EXPECT_NEAR(back.y, deg.y, 1e-3f);
    EXPECT_NEAR(back.z, deg.z, 1e-3f);
  }
}

TEST(Clip, SampleInterpolatesWithSlerp) {
  Clip c;
  c.name = "t";
  c.skeleton = chain();
  c.fps = 10.0;
  c.resize(3);
  c.local_rotations(1, 0) = glm::angleAxis(glm::radians(90.0f), glm::vec3(0, 0, 1));
  c.local_positions(1, 0) = {2, 1, 0};
  EXPECT_DOUBLE_EQ(c.duration_s(), 0.2);
  Pose mid = clip_sample(c, 0.05);  // halfway between frame 0 and 1
  float angle = glm::degrees(glm::angle(mid.local_rotations[0]));
  EXPECT_NEAR(angle, 45.0f, 1e-3f);
  expect_vec(mid.local_positions[0], {1, 1, 0});
  Pose clamped = clip_sample(c, 5.0);
  EXPECT_NEAR(glm::angle(clamped.local_rotations[0]), 0.0f, 1e-5f);
}

TEST(Clip, ResampleKeepsDurationAndMotion) {
  Clip c;
  c.name = "t";
  c.skeleton = chain();
  c.fps = 120.0;
  c.resize(241);
  for (std::size_t f = 0; f < c.frames(); ++f)
    c.local_rotations(f, 1) = glm::angleAxis(float(f) / 240.0f, glm::vec3(0, 1, 0));
  Clip r = clip_resample(c, 30.0);
  EXPECT_EQ(r.frames(), 61u);
  EXPECT_DOUBLE_EQ(r.duration_s(), 2.0);
  EXPECT_NEAR(glm::angle(r.local_rotations(30, 1)), 0.5f, 1e-4f);
  EXPECT_TRUE(clip_validate(r).has_value());
}

TEST(Clip, ValidateNamesFrameAndJoint) {
  Clip c;
  c.name = "bad";
  c.skeleton = chain();
  c.resize(4);
  c.local_positions(2, 1).x = NAN;
  auto s = clip_validate(c);
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().message.find("frame 2"), std::string::npos);
  EXPECT_NE(s.error().message.find("mid"), std::string::npos);
}
