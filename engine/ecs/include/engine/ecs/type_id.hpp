#pragma once
// Dense per-type ids, so storages and context slots are vector lookups rather than hash maps.

#include <atomic>
#include <cstddef>

namespace engine::ecs::detail {

inline std::size_t next_type_id() {
  static std::atomic<std::size_t> counter{0};
  return counter.fetch_add(1);
}

template <typename T>
std::size_t type_id() {
  static const std::size_t id = next_type_id();
  return id;
}

}  // namespace engine::ecs::detail
