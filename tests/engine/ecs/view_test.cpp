#include <engine/ecs/registry.hpp>

#include <gtest/gtest.h>

#include <set>
#include <type_traits>

using namespace engine::ecs;

namespace {
struct Position {
  float x = 0;
};
struct Velocity {
  float dx = 0;
};
struct Tag {};
}  // namespace

TEST(View, SingleAndMultiType) {
  Registry r;
  std::set<std::uint32_t> both;
  for (int i = 0; i < 10; ++i) {
    Entity e = r.create();
    r.emplace<Position>(e, float(i));
    if (i % 2 == 0) {
      r.emplace<Velocity>(e, 1.0f);
      both.insert(e.index);
    }
  }
  EXPECT_EQ(r.view<Position>().count(), 10u);
  std::set<std::uint32_t> seen;
  r.view<Position, const Velocity>().each([&](Entity e, Position& p, const Velocity& v) {
    p.x += v.dx;
    seen.insert(e.index);
  });
  EXPECT_EQ(seen, both);
  float sum = 0;
  r.view<const Position>().each([&](const Position& p) { sum += p.x; });
  EXPECT_FLOAT_EQ(sum, 45.0f + 5.0f);
}

TEST(View, ConstMeansReadOnly) {
  Registry r;
  Entity e = r.create();
  r.emplace<Position>(e, 1.0f);
  auto v = r.view<const Position>();
  static_assert(std::is_same_v<decltype(v.get<Position>(e)), const Position&>);
  auto w = r.view<Position>();
  static_assert(std::is_same_v<decltype(w.get<Position>(e)), Position&>);
  EXPECT_EQ(v.get<Position>(e).x, 1.0f);
}

TEST(View, RemoveCurrentDuringIteration) {
  Registry r;
  for (int i = 0; i < 100; ++i) r.emplace<Position>(r.create(), float(i));
  int visits = 0;
  r.view<Position>().each([&](Entity e, Position&) {
    ++visits;
    r.remove<Position>(e);
  });
  EXPECT_EQ(visits, 100);
  EXPECT_EQ(r.count<Position>(), 0u);
}

TEST(View, DestroyOthersDuringIterationNeverVisitsThem) {
  Registry r;
  std::vector<Entity> all;
  for (int i = 0; i < 50; ++i) {
    Entity e = r.create();
    r.emplace<Position>(e, float(i));
    r.emplace<Velocity>(e);
    all.push_back(e);
  }
  std::set<std::uint32_t> visited;
  r.view<Position, Velocity>().each([&](Entity e, Position& p, Velocity&) {
    EXPECT_TRUE(r.alive(e));
    EXPECT_TRUE(visited.insert(e.index).second) << "visited twice";
    // each visited entity destroys the entity 25 slots later, which must then be skipped
    if (p.x < 25) r.destroy(all[std::size_t(p.x) + 25]);
  });
  EXPECT_EQ(visited.size(), 25u);
  EXPECT_EQ(r.count<Position>(), 25u);
  // after compaction the survivors are still addressable
  for (int i = 0; i < 25; ++i) EXPECT_EQ(r.get<Position>(all[std::size_t(i)]).x, float(i));
}

TEST(View, AddDuringIterationNotVisited) {
  Registry r;
  for (int i = 0; i < 10; ++i) r.emplace<Position>(r.create());
  int visits = 0;
  r.view<Position>().each([&](Position&) {
    ++visits;
    r.emplace<Position>(r.create());
  });
  EXPECT_EQ(visits, 10);
  EXPECT_EQ(r.count<Position>(), 20u);
}

TEST(View, EmptyTagComponentsAndMissingStorage) {
  Registry r;
  Entity e = r.create();
  r.emplace<Tag>(e);
  EXPECT_EQ((r.view<Tag, Position>().count()), 0u);
  EXPECT_EQ(r.view<Tag>().count(), 1u);
}

TEST(View, NestedIterationLocksBoth) {
  Registry r;
  for (int i = 0; i < 5; ++i) r.emplace<Position>(r.create(), float(i));
  int pairs = 0;
  r.view<Position>().each([&](Entity a, Position&) {
    r.view<const Position>().each([&](Entity b, const Position&) {
      if (a != b) ++pairs;
    });
    r.remove<Position>(a);
  });
  EXPECT_EQ(pairs, 4 + 3 + 2 + 1 + 0);
}
