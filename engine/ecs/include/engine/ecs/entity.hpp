#pragma once
// Entity handle: a slot index plus the slot's generation. Destroying an entity bumps the
// generation, so an old handle to a reused slot is detected as dead instead of aliasing the
// new occupant. A slot whose generation would wrap is retired, never reused.

#include <cstdint>
#include <functional>
#include <limits>

namespace engine::ecs {

struct Entity {
  static constexpr std::uint32_t null_index = std::numeric_limits<std::uint32_t>::max();

  std::uint32_t index = null_index;
  std::uint32_t generation = 0;

  constexpr bool is_null() const { return index == null_index; }
  friend constexpr bool operator==(Entity, Entity) = default;
};

inline constexpr Entity null_entity{};

}  // namespace engine::ecs

template <>
struct std::hash<engine::ecs::Entity> {
  std::size_t operator()(engine::ecs::Entity e) const noexcept {
    return std::hash<std::uint64_t>{}((std::uint64_t(e.generation) << 32) | e.index);
  }
};
