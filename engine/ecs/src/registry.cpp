#include <engine/ecs/registry.hpp>

#include <limits>

namespace engine::ecs {

Entity Registry::create() {
  std::uint32_t index;
  if (!free_.empty()) {
    index = free_.back();
    free_.pop_back();
  } else {
    ENGINE_ASSERT(generations_.size() < Entity::null_index, "entity index space exhausted");
    index = static_cast<std::uint32_t>(generations_.size());
    generations_.push_back(0);
    live_.push_back(false);
  }
  live_[index] = true;
  ++alive_count_;
  return Entity{index, generations_[index]};
}

bool Registry::destroy(Entity e) {
  if (!alive(e)) return false;
  for (auto& storage : storages_)
    if (storage) storage->remove(e);
  live_[e.index] = false;
  --alive_count_;
  // Retire the slot rather than let its generation wrap back to a value an old handle holds.
  if (generations_[e.index] == std::numeric_limits<std::uint32_t>::max()) return true;
  ++generations_[e.index];
  free_.push_back(e.index);
  return true;
}

}  // namespace engine::ecs
