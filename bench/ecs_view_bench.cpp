// Iterating a two-component view over 1,000,000 entities against a plain std::vector loop over
// the same data. Reported per entity (items_per_second -> ns/entity in docs/BENCHMARKS.md).

#include <engine/ecs/registry.hpp>

#include <benchmark/benchmark.h>

#include <vector>

namespace {
struct Position {
  float x, y, z;
};
struct Velocity {
  float x, y, z;
};
constexpr int kEntities = 1'000'000;

void BM_EcsView2(benchmark::State& state) {
  engine::ecs::Registry reg;
  for (int i = 0; i < kEntities; ++i) {
    auto e = reg.create();
    reg.emplace<Position>(e, float(i), 0.f, 0.f);
    reg.emplace<Velocity>(e, 1.f, 2.f, 3.f);
  }
  auto view = reg.view<Position, const Velocity>();
  for (auto _ : state) {
    view.each([](Position& p, const Velocity& v) {
      p.x += v.x * 0.016f;
      p.y += v.y * 0.016f;
      p.z += v.z * 0.016f;
    });
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * kEntities);
}
BENCHMARK(BM_EcsView2)->Unit(benchmark::kMillisecond);

// Same, but half the entities lack Velocity and the order of the two storages differs,
// so the view really has to test membership.
void BM_EcsView2Sparse(benchmark::State& state) {
  engine::ecs::Registry reg;
  for (int i = 0; i < kEntities; ++i) {
    auto e = reg.create();
    reg.emplace<Position>(e, float(i), 0.f, 0.f);
    if (i % 2 == 0) reg.emplace<Velocity>(e, 1.f, 2.f, 3.f);
  }
  auto view = reg.view<Position, const Velocity>();
  for (auto _ : state) {
    view.each([](Position& p, const Velocity& v) { p.x += v.x * 0.016f; });
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * kEntities / 2);
}
BENCHMARK(BM_EcsView2Sparse)->Unit(benchmark::kMillisecond);

void BM_PlainVectors(benchmark::State& state) {
  std::vector<Position> pos(kEntities);
  std::vector<Velocity> vel(kEntities, Velocity{1.f, 2.f, 3.f});
  for (int i = 0; i < kEntities; ++i) pos[std::size_t(i)] = {float(i), 0.f, 0.f};
  for (auto _ : state) {
    for (std::size_t i = 0; i < pos.size(); ++i) {
      pos[i].x += vel[i].x * 0.016f;
      pos[i].y += vel[i].y * 0.016f;
      pos[i].z += vel[i].z * 0.016f;
    }
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * kEntities);
}
BENCHMARK(BM_PlainVectors)->Unit(benchmark::kMillisecond);
}  // namespace

BENCHMARK_MAIN();
