#include <engine/ecs/registry.hpp>

#include <gtest/gtest.h>

#include <string>

using namespace engine::ecs;

namespace {
struct Gravity {
  float g = 9.81f;
};
struct Hit {
  int damage = 0;
};
struct Counted {
  static inline int alive = 0;
  Counted() { ++alive; }
  ~Counted() { --alive; }
};
}  // namespace

TEST(Context, PerWorldResources) {
  Registry a, b;
  a.ctx().emplace<Gravity>(Gravity{1.0f});
  EXPECT_TRUE(a.ctx().contains<Gravity>());
  EXPECT_FALSE(b.ctx().contains<Gravity>());  // no global state shared between worlds
  EXPECT_EQ(a.ctx().get<Gravity>().g, 1.0f);
  a.ctx().emplace<Gravity>(Gravity{2.0f});
  EXPECT_EQ(a.ctx().find<Gravity>()->g, 2.0f);
  EXPECT_TRUE(a.ctx().erase<Gravity>());
  EXPECT_EQ(a.ctx().find<Gravity>(), nullptr);
}

TEST(Context, OwnsAndDestroys) {
  {
    Registry r;
    r.ctx().emplace<Counted>();
    EXPECT_EQ(Counted::alive, 1);
  }
  EXPECT_EQ(Counted::alive, 0);
}

TEST(Events, PostAndDrainInOrder) {
  Registry r;
  r.events<Hit>().post(Hit{1});
  r.events<Hit>().emplace(Hit{2});
  std::vector<int> seen;
  std::size_t n = r.events<Hit>().drain([&](Hit& h) { seen.push_back(h.damage); });
  EXPECT_EQ(n, 2u);
  EXPECT_EQ(seen, (std::vector<int>{1, 2}));
  EXPECT_TRUE(r.events<Hit>().empty());
}

TEST(Events, PostedWhileDrainingWaitForNextDrain) {
  Registry r;
  auto& q = r.events<Hit>();
  q.post(Hit{1});
  int first = 0;
  q.drain([&](Hit& h) {
    ++first;
    q.post(Hit{h.damage + 1});
  });
  EXPECT_EQ(first, 1);
  EXPECT_EQ(q.size(), 1u);
  auto rest = q.take();
  ASSERT_EQ(rest.size(), 1u);
  EXPECT_EQ(rest[0].damage, 2);
}
