// Thousands of random create/destroy/add/remove operations (some performed inside view
// iteration), checked after every step batch against a brute-force model of the world.

#include <engine/ecs/registry.hpp>

#include <gtest/gtest.h>

#include <map>
#include <optional>
#include <random>
#include <set>

using namespace engine::ecs;

namespace {
struct A {
  int v = 0;
};
struct B {
  int v = 0;
};
struct C {
  int v = 0;
};

struct ModelEntity {
  std::optional<int> a, b, c;
};

class RandomWorld {
 public:
  explicit RandomWorld(unsigned seed) : rng_(seed) {}

  void step() {
    int op = pick(0, 99);
    if (op < 20 || handles_.empty()) {
      Entity e = reg_.create();
      ASSERT_FALSE(model_.count(key(e)));
      model_[key(e)] = {};
      handles_.push_back(e);
    } else if (op < 30) {
      Entity e = any_handle();
      bool was_alive = model_.count(key(e)) > 0;
      EXPECT_EQ(reg_.destroy(e), was_alive);
      model_.erase(key(e));
    } else if (op < 60) {
      Entity e = any_handle();
      if (!model_.count(key(e))) {
        EXPECT_FALSE(reg_.alive(e));
        return;
      }
      int which = pick(0, 2), val = pick(0, 1000);
      auto& m = model_[key(e)];
      if (which == 0) reg_.emplace<A>(e, val), m.a = val;
      if (which == 1) reg_.emplace<B>(e, val), m.b = val;
      if (which == 2) reg_.emplace<C>(e, val), m.c = val;
    } else if (op < 80) {
      Entity e = any_handle();
      bool alive = model_.count(key(e)) > 0;
      int which = pick(0, 2);
      auto* m = alive ? &model_[key(e)] : nullptr;
      bool removed = which == 0 ? reg_.remove<A>(e) : which == 1 ? reg_.remove<B>(e) : reg_.remove<C>(e);
      bool expected = false;
      if (m) {
        auto& slot = which == 0 ? m->a : which == 1 ? m->b : m->c;
        expected = slot.has_value();
        slot.reset();
      }
      EXPECT_EQ(removed, expected);
    } else {
      mutate_during_iteration();
    }
  }

  // Walk A+B; randomly remove B from / destroy visited or unvisited entities mid-walk.
  void mutate_during_iteration() {
    std::set<std::uint64_t> visited;
    reg_.view<A, B>().each([&](Entity e, A& a, B& b) {
      auto it = model_.find(key(e));
      ASSERT_NE(it, model_.end()) << "view visited a dead entity";
      ASSERT_TRUE(it->second.a && it->second.b) << "view visited an entity lacking a component";
      EXPECT_EQ(a.v, *it->second.a);
      EXPECT_EQ(b.v, *it->second.b);
      EXPECT_TRUE(visited.insert(key(e)).second) << "visited twice";
      int r = pick(0, 9);
      if (r == 0) {
        reg_.remove<B>(e);
        it->second.b.reset();
      } else if (r == 1) {
        reg_.destroy(e);
        model_.erase(it);
      } else if (r == 2 && !handles_.empty()) {
        Entity other = any_handle();
        if (reg_.destroy(other)) model_.erase(key(other));
      } else if (r == 3) {
        a.v += 1;
        *it->second.a += 1;
      }
    });
  }

  void check() {
    ASSERT_EQ(reg_.alive_count(), model_.size());
    std::size_t na = 0, nb = 0, nc = 0, nab = 0, nabc = 0, nbc = 0;
    for (auto& [k, m] : model_) {
      na += m.a.has_value();
      nb += m.b.has_value();
      nc += m.c.has_value();
      nab += m.a && m.b;
      nbc += m.b && m.c;
      nabc += m.a && m.b && m.c;
    }
    EXPECT_EQ(reg_.count<A>(), na);
    EXPECT_EQ(reg_.count<B>(), nb);
    EXPECT_EQ(reg_.count<C>(), nc);
    check_view<A>(na, [](const ModelEntity& m) { return m.a.has_value(); });
    std::size_t seen = 0;
    reg_.view<const A, const B>().each([&](Entity e, const A& a, const B& b) {
      ++seen;
      auto& m = model_.at(key(e));
      EXPECT_EQ(a.v, m.a.value());
      EXPECT_EQ(b.v, m.b.value());
    });
    EXPECT_EQ(seen, nab);
    EXPECT_EQ((reg_.view<B, const C>().count()), nbc);
    seen = 0;
    reg_.view<const C, A, const B>().each([&](Entity e, const C& c, A&, const B&) {
      ++seen;
      EXPECT_EQ(c.v, model_.at(key(e)).c.value());
    });
    EXPECT_EQ(seen, nabc);
    // every handle ever issued agrees with the model about liveness
    for (Entity h : handles_) EXPECT_EQ(reg_.alive(h), model_.count(key(h)) > 0);
  }

 private:
  template <typename T, typename Has>
  void check_view(std::size_t expected, Has has) {
    std::size_t n = 0;
    reg_.view<const T>().each([&](Entity e, const T&) {
      ++n;
      EXPECT_TRUE(has(model_.at(key(e))));
    });
    EXPECT_EQ(n, expected);
  }
  static std::uint64_t key(Entity e) { return (std::uint64_t(e.generation) << 32) | e.index; }
  int pick(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng_); }
  Entity any_handle() { return handles_[std::size_t(pick(0, int(handles_.size()) - 1))]; }

  std::mt19937 rng_;
  Registry reg_;
  std::map<std::uint64_t, ModelEntity> model_;
  std::vector<Entity> handles_;
};
}  // namespace

class EcsRandomOps : public ::testing::TestWithParam<unsigned> {};

TEST_P(EcsRandomOps, MatchesBruteForceModel) {
  RandomWorld world(GetParam());
  for (int batch = 0; batch < 60; ++batch) {
    for (int i = 0; i < 100; ++i) {
      world.step();
      if (HasFatalFailure()) return;
    }
    world.check();
    if (HasFailure()) return;
  }
}

INSTANTIATE_TEST_SUITE_P(Seeds, EcsRandomOps, ::testing::Values(1u, 2u, 3u, 42u, 1234u));
