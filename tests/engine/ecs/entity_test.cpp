#include <engine/ecs/registry.hpp>

#include <gtest/gtest.h>

using namespace engine::ecs;

namespace {
struct Position {
  float x = 0, y = 0;
};
}  // namespace

TEST(Entity, CreateDestroyAlive) {
  Registry r;
  Entity a = r.create();
  Entity b = r.create();
  EXPECT_NE(a, b);
  EXPECT_TRUE(r.alive(a));
  EXPECT_EQ(r.alive_count(), 2u);
  EXPECT_TRUE(r.destroy(a));
  EXPECT_FALSE(r.alive(a));
  EXPECT_FALSE(r.destroy(a));  // double destroy is a no-op
  EXPECT_EQ(r.alive_count(), 1u);
  EXPECT_FALSE(r.alive(null_entity));
}

TEST(Entity, StaleHandleDetectedNotAliased) {
  Registry r;
  Entity a = r.create();
  r.emplace<Position>(a, 1.0f, 2.0f);
  r.destroy(a);
  Entity b = r.create();  // reuses a's slot
  EXPECT_EQ(b.index, a.index);
  EXPECT_NE(b.generation, a.generation);
  EXPECT_FALSE(r.alive(a));
  EXPECT_TRUE(r.alive(b));
  r.emplace<Position>(b, 5.0f, 6.0f);
  EXPECT_EQ(r.try_get<Position>(a), nullptr);  // old handle never sees the new occupant
  EXPECT_FALSE(r.has<Position>(a));
  EXPECT_FALSE(r.remove<Position>(a));
  EXPECT_EQ(r.get<Position>(b).x, 5.0f);
}

TEST(Entity, DestroyRemovesComponents) {
  Registry r;
  Entity a = r.create();
  r.emplace<Position>(a);
  r.emplace<int>(a, 3);
  r.destroy(a);
  EXPECT_EQ(r.count<Position>(), 0u);
  EXPECT_EQ(r.count<int>(), 0u);
}

TEST(Entity, EmplaceReplacesExisting) {
  Registry r;
  Entity a = r.create();
  r.emplace<Position>(a, 1.0f, 1.0f);
  r.emplace<Position>(a, 2.0f, 3.0f);
  EXPECT_EQ(r.count<Position>(), 1u);
  EXPECT_EQ(r.get<Position>(a).y, 3.0f);
}

TEST(Entity, EmplaceOnDeadEntityAsserts) {
  Registry r;
  Entity a = r.create();
  r.destroy(a);
  EXPECT_THROW(r.emplace<Position>(a), engine::core::FatalError);
}
